//! The floating-base entry point of the contact distribution (`hoap3::contacts::distribute_floating`)
//! on every row of the walk (`data/walk.csv`'s rows, 200 Hz), each row put in `hoap3-floating`
//! coordinates with its `root` sole at rest at its foothold: in single support it is the paper's
//! method (the re-rooted `hoap3-right` / `hoap3-left`); in every row the sole wrenches balance the
//! momentum rate and gravity, respect the contact constraints, and their global CoP is the
//! engine's multibody ZMP.

#![allow(clippy::needless_range_loop)]

use hoap3::contacts::{
    distribute_floating, distribute_trajectory, floating_state_on_sole, load_transfer_weights,
    sole_motion, ContactParams, Contacts, FloatingDistribution,
};
use hoap3::models::{hoap3_floating, hoap3_left, hoap3_right};
use hoap3::walk::{walk, GaitParams, SOLE_HALF_EXTENTS};
use nalgebra::{Matrix3, Vector3};
use spatial::algorithms::zmp::support_wrench;
use spatial::{centroidal_momentum_rate, rnea, Data, Force, Model, Pose};

fn norm6(w: &Force) -> f64 {
    (w.angular.norm_squared() + w.linear.norm_squared()).sqrt()
}

/// Column of each of `model`'s joints in `names`.
fn columns(model: &Model, names: &[String]) -> Vec<usize> {
    model
        .joint_names()
        .map(|n| names.iter().position(|c| c == n).unwrap())
        .collect()
}

struct Row {
    contacts: Contacts,
    root: usize,
    /// The floating state and its distribution.
    state: [Vec<f64>; 3],
    dist: FloatingDistribution,
    /// The engine's multibody ZMP of the walk (re-rooted model, world).
    zmp: Vector3<f64>,
    time: f64,
}

fn rows() -> &'static Vec<Row> {
    static ROWS: std::sync::OnceLock<Vec<Row>> = std::sync::OnceLock::new();
    ROWS.get_or_init(|| {
        let params = GaitParams::default();
        let full = walk(&params).expect("default walk");
        let stride = params.csv_stride;
        let tr = full.trajectory.decimate(stride);
        let fl = hoap3_floating().unwrap();
        let cols = columns(&fl, &tr.joint_names);
        let contacts: Vec<Contacts> = (0..tr.len())
            .map(|r| Contacts::from(full.diagnostics.phase[r * stride]))
            .collect();
        let weights = load_transfer_weights(&contacts);
        let mut data = Data::new(&fl);
        let start = std::time::Instant::now();
        let mut out = Vec::with_capacity(tr.len());
        for r in 0..tr.len() {
            let k = r * stride;
            let root = match tr.root.as_ref().unwrap()[r].as_str() {
                "R_FOOT" => 0,
                _ => 1,
            };
            let pick = |v: &Vec<f64>| cols.iter().map(|&j| v[j]).collect::<Vec<f64>>();
            let (q, qd, qdd) = (pick(&tr.q[r]), pick(&tr.qd[r]), pick(&tr.qdd[r]));
            // The root sole is level and unrotated at its foothold.
            let pose = Pose::new(Matrix3::identity(), full.diagnostics.feet[k][root]);
            let (q, v, a) =
                floating_state_on_sole(&fl, &mut data, [&q, &qd, &qdd], root, &pose).unwrap();
            let dist = distribute_floating(
                &fl,
                &mut data,
                &q,
                &v,
                &a,
                contacts[r],
                weights[r],
                &ContactParams::default(),
            )
            .unwrap_or_else(|e| panic!("row {r}: {e}"));
            out.push(Row {
                contacts: contacts[r],
                root,
                state: [q, v, a],
                dist,
                zmp: full.diagnostics.multibody_zmp[k],
                time: tr.time[r],
            });
        }
        println!(
            "{} rows in floating-base coordinates distributed in {:.2?}",
            out.len(),
            start.elapsed()
        );
        out
    })
}

#[test]
fn single_support_is_the_paper_method() {
    let params = GaitParams::default();
    let full = walk(&params).unwrap();
    let tr = full.trajectory.decimate(params.csv_stride);
    let fl = hoap3_floating().unwrap();
    let fixed = [hoap3_right().unwrap(), hoap3_left().unwrap()];
    let mut fdata = [Data::new(&fixed[0]), Data::new(&fixed[1])];
    let fixed_cols = fixed.each_ref().map(|m| columns(m, &tr.joint_names));
    // Floating joint i is fixed-model joint map[s][i].
    let map: [Vec<usize>; 2] = fixed.each_ref().map(|m| {
        fl.joint_names()
            .map(|n| m.joint_index(n).unwrap())
            .collect()
    });
    let (mut worst_tau, mut worst_w, mut worst_base) = (0.0f64, 0.0f64, 0.0f64);
    let mut n = [0; 2];
    for (r, row) in rows().iter().enumerate() {
        let s = match row.contacts {
            Contacts::Right => 0,
            Contacts::Left => 1,
            Contacts::Both => continue,
        };
        assert_eq!(s, row.root, "row {r}: the root is the stance sole");
        n[s] += 1;
        let pick = |v: &Vec<f64>| fixed_cols[s].iter().map(|&j| v[j]).collect::<Vec<f64>>();
        let (q, qd, qdd) = (pick(&tr.q[r]), pick(&tr.qd[r]), pick(&tr.qdd[r]));
        let tau = rnea(&fixed[s], &mut fdata[s], &q, &qd, &qdd, None).to_vec();
        let w = support_wrench(&fixed[s], &mut fdata[s], &q, &qd, &qdd);
        let peak = tau.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let joints = row.dist.joint_torques();
        for (i, &j) in map[s].iter().enumerate() {
            worst_tau = worst_tau.max((joints[i] - tau[j]).abs() / peak);
        }
        worst_w = worst_w.max(norm6(&(row.dist.wrenches[s] - w)) / norm6(&w));
        assert_eq!(row.dist.wrenches[1 - s], Force::ZERO, "row {r}");
        let base = row.dist.tau[..6].iter().fold(0.0f64, |m, x| m.max(x.abs()));
        worst_base = worst_base.max(base / norm6(&w));
    }
    println!(
        "single support ({} right, {} left rows): torques vs the re-rooted model {worst_tau:.1e} \
         of the row's peak, sole wrench vs its root's {worst_w:.1e}, base residual {worst_base:.1e} \
         (relative)",
        n[0], n[1]
    );
    assert_eq!(n, [1113, 954]);
    assert!(worst_tau < 1e-9, "{worst_tau:e}");
    assert!(worst_w < 1e-9, "{worst_w:e}");
    assert!(worst_base < 1e-9, "{worst_base:e}");
}

#[test]
fn every_row_balances_momentum_and_respects_the_contacts() {
    let fl = hoap3_floating().unwrap();
    let mut data = Data::new(&fl);
    let m = fl.total_mass();
    assert!((m - 8.8026).abs() < 1e-4, "{m}");
    let g = 9.81;
    let [a, b] = SOLE_HALF_EXTENTS;
    let mu = 0.7 / std::f64::consts::SQRT_2;
    let (mut worst_momentum, mut worst_total, mut worst_zmp, mut worst_fz) =
        (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let (mut min_fz, mut min_margin, mut worst_base, mut max_zdd) =
        (f64::INFINITY, f64::INFINITY, 0.0f64, 0.0f64);
    let mut still = (0.0f64, 0.0f64);
    for (r, row) in rows().iter().enumerate() {
        let [q, v, qdd] = &row.state;
        let d = &row.dist;
        let sum = d.world_sum();
        let scale = norm6(&d.total);
        worst_total = worst_total.max(norm6(&(sum - d.total)) / scale);
        // Newton–Euler of the whole robot: ḣ_G = Σ wrenches about G + [0; m g].
        let hdot = centroidal_momentum_rate(&fl, &mut data, q, v, qdd);
        let c = data.centroidal_com();
        let about_g = Force::new(sum.angular - c.cross(&sum.linear), sum.linear);
        let gravity = Force::new(Vector3::zeros(), Vector3::new(0.0, 0.0, -m * g));
        worst_momentum = worst_momentum.max(norm6(&(hdot - about_g - gravity)) / scale);
        // Total vertical force m g + m z̈_CoM.
        let zdd = hdot.linear.z / m;
        max_zdd = max_zdd.max(zdd.abs());
        let fz = d.normal_force(0) + d.normal_force(1);
        worst_fz = worst_fz.max((fz - m * (g + zdd)).abs() / (m * g));
        // Global CoP = the multibody ZMP (both on the ground z = 0).
        let cop = d.centre_of_pressure_world(0.0).unwrap();
        worst_zmp = worst_zmp.max((cop - row.zmp).norm());
        worst_base = worst_base.max(d.tau[..6].iter().fold(0.0f64, |s, x| s.max(x.abs())) / scale);
        for (s, on) in row.contacts.on_ground().into_iter().enumerate() {
            if !on {
                assert_eq!(d.wrenches[s], Force::ZERO);
                continue;
            }
            let f = d.wrenches[s].linear;
            min_fz = min_fz.min(f.z);
            assert!(f.z >= -1e-9, "row {r} (t = {}): f_z {}", row.time, f.z);
            assert!(
                f.x.abs() <= mu * f.z + 1e-9 && f.y.abs() <= mu * f.z + 1e-9,
                "row {r}: friction"
            );
            let n = d.wrenches[s].angular;
            // |c_x| ≤ a, |c_y| ≤ b as |n_y| ≤ a f_z, |n_x| ≤ b f_z.
            assert!(
                n.y.abs() <= a * f.z + 1e-9 && n.x.abs() <= b * f.z + 1e-9,
                "row {r}: CoP outside sole {s}"
            );
            if f.z > 1e-6 {
                let [cx, cy] = d.centre_of_pressure(s).unwrap();
                min_margin = min_margin.min((a - cx.abs()).min(b - cy.abs()));
            }
        }
        // The root sole is at rest by construction.
        let root_only = [Contacts::Right, Contacts::Left][row.root];
        let (sv, sa) = sole_motion(&fl, &mut data, q, v, qdd, root_only).unwrap();
        still = (still.0.max(sv), still.1.max(sa));
    }
    println!(
        "every row: Σ X_sᵀ w_s − W {worst_total:.1e}, ḣ_G − Σ w − m g {worst_momentum:.1e}, base \
         residual {worst_base:.1e} (relative to |W|); global CoP − multibody ZMP {worst_zmp:.1e} m; \
         Σ f_z − m (g + z̈_CoM) {:.1e} N (max |z̈_CoM| {max_zdd:.1e} m/s²); min f_z {min_fz:.2e} N; \
         smallest CoP margin {:.2e} mm; root sole |v| {:.1e}, |a| {:.1e}",
        worst_fz * m * g,
        min_margin * 1e3,
        still.0,
        still.1
    );
    assert!(worst_total < 1e-9, "{worst_total:e}");
    assert!(worst_momentum < 1e-9, "{worst_momentum:e}");
    assert!(worst_base < 1e-9, "{worst_base:e}");
    assert!(worst_zmp < 1e-9, "{worst_zmp:e}");
    assert!(worst_fz < 1e-9, "{worst_fz:e}");
    assert!(min_margin > -1e-9, "{min_margin:e}");
    assert!(still.0 < 1e-9 && still.1 < 1e-9, "{still:?}");
}

/// In double support the floating entry point solves the same QP as the fixed-base
/// `distribute_trajectory` (the same total, the same weights). Both eliminate one sole's wrench
/// by the balance: the floating one always the right sole's, the fixed-base one its root's. On
/// rows welded at `R_FOOT` the two are the same computation (to rounding); on rows welded at
/// `L_FOOT` the same QP in other variables, equal to the interior-point solver's accuracy.
#[test]
fn double_support_matches_the_fixed_base_distribution() {
    let params = GaitParams::default();
    let full = walk(&params).unwrap();
    let tr = full.trajectory.decimate(params.csv_stride);
    let fixed = [hoap3_right().unwrap(), hoap3_left().unwrap()];
    let fl = hoap3_floating().unwrap();
    let cols = columns(&fl, &tr.joint_names);
    let rows = rows();
    let contacts: Vec<Contacts> = rows.iter().map(|r| r.contacts).collect();
    let fixed_rows = distribute_trajectory(
        [&fixed[0], &fixed[1]],
        &tr,
        &contacts,
        &ContactParams::default(),
    )
    .unwrap();
    // [rows with root R_FOOT, rows with root L_FOOT]
    let (mut worst_w, mut worst_tau, mut n) = ([0.0f64; 2], [0.0f64; 2], 0);
    for (r, row) in rows.iter().enumerate() {
        if row.contacts != Contacts::Both {
            continue;
        }
        n += 1;
        let f = &fixed_rows[r];
        let k = row.root;
        let scale = norm6(&row.dist.total);
        for s in 0..2 {
            let gap = norm6(&(row.dist.wrenches[s] - f.distribution.wrenches[s])) / scale;
            worst_w[k] = worst_w[k].max(gap);
        }
        let peak = f.torques.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for (i, &j) in cols.iter().enumerate() {
            let gap = (row.dist.joint_torques()[i] - f.torques[j]).abs() / peak;
            worst_tau[k] = worst_tau[k].max(gap);
        }
    }
    println!(
        "double support ({n} rows) vs the fixed-base distribution: root R_FOOT (same \
         variables): wrenches {:.1e} of |W|, torques {:.1e} of the row's peak; root L_FOOT \
         (other variables): {:.1e}, {:.1e}",
        worst_w[0], worst_tau[0], worst_w[1], worst_tau[1]
    );
    assert_eq!(n, 1094);
    assert!(
        worst_w[0] < 1e-12 && worst_tau[0] < 1e-12,
        "{worst_w:?} {worst_tau:?}"
    );
    assert!(
        worst_w[1] < 1e-5 && worst_tau[1] < 1e-4,
        "{worst_w:?} {worst_tau:?}"
    );
}

#[test]
fn contacts_fields_parse_and_print() {
    for c in [Contacts::Right, Contacts::Left, Contacts::Both] {
        assert_eq!(Contacts::parse(c.field()).unwrap(), c);
    }
    assert_eq!(
        Contacts::parse(" L_FOOT + R_FOOT ").unwrap(),
        Contacts::Both
    );
    let e = Contacts::parse("R_FOOT+HAND").unwrap_err().to_string();
    assert!(e.contains("unknown contact frame `HAND`"), "{e}");
    let e = Contacts::parse("").unwrap_err().to_string();
    assert!(e.contains("empty contacts field"), "{e}");
    let e = Contacts::parse("R_FOOT+R_FOOT").unwrap_err().to_string();
    assert!(e.contains("named twice"), "{e}");
}

#[test]
fn a_fixed_base_model_is_refused() {
    let m = hoap3_right().unwrap();
    let mut data = Data::new(&m);
    let z = vec![0.0; m.nv()];
    let e = distribute_floating(
        &m,
        &mut data,
        &z,
        &z,
        &z,
        Contacts::Both,
        [1.0, 1.0],
        &ContactParams::default(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("fixed base"), "{e}");
}
