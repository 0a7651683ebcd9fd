//! Contact wrenches of the two soles over the whole walk (`hoap3::contacts`), checked against
//! the engine: the balance with the total support wrench, the RNEA with the other sole's wrench
//! as an external force, the re-rooted models of the paper's method in single support, the
//! multibody ZMP and Newton's law for the vertical force.

#![allow(clippy::needless_range_loop)]

use hoap3::contacts::{
    contact_torques, distribute, distribute_trajectory, Constraint, ContactError, ContactParams,
    ContactRow, Contacts, OnInfeasible, Pyramid,
};
use hoap3::models::{hoap3_left, hoap3_right};
use hoap3::trajectory::JointTrajectory;
use hoap3::walk::{walk, GaitParams, WalkResult, SOLE_HALF_EXTENTS};
use nalgebra::Vector3;
use spatial::algorithms::zmp::{support_wrench, zmp, zmp_of_wrench};
use spatial::{forward_kinematics, pose_of, rnea, Data, Force, Location, Model, Motion};
use std::sync::OnceLock;

/// The default walk (1 kHz) and its 200 Hz rows (those of `data/walk.csv`) with their contacts.
struct Walk {
    full: WalkResult,
    rows: JointTrajectory,
    contacts: Vec<Contacts>,
    /// The 1 kHz sample index of each row.
    sample: Vec<usize>,
}

fn the_walk() -> &'static Walk {
    static WALK: OnceLock<Walk> = OnceLock::new();
    WALK.get_or_init(|| {
        let params = GaitParams::default();
        let full = walk(&params).expect("default walk");
        let stride = params.csv_stride;
        let rows = full.trajectory.decimate(stride);
        let sample: Vec<usize> = (0..rows.len()).map(|r| r * stride).collect();
        let contacts = sample
            .iter()
            .map(|&k| Contacts::from(full.diagnostics.phase[k]))
            .collect();
        Walk {
            full,
            rows,
            contacts,
            sample,
        }
    })
}

fn distributions() -> &'static Vec<ContactRow> {
    static D: OnceLock<Vec<ContactRow>> = OnceLock::new();
    D.get_or_init(|| {
        let w = the_walk();
        let m = Models::new();
        let start = std::time::Instant::now();
        let d = distribute_trajectory(
            [&m.model[0], &m.model[1]],
            &w.rows,
            &w.contacts,
            &ContactParams::default(),
        )
        .expect("every row admissible");
        println!(
            "{} rows distributed and their torques computed in {:.2?} ({} in double support)",
            d.len(),
            start.elapsed(),
            w.contacts.iter().filter(|&&c| c == Contacts::Both).count()
        );
        d
    })
}

/// `hoap3-right` and `hoap3-left`, their workspaces, and the rows in each model's joint order.
struct Models {
    model: [Model; 2],
    data: [Data; 2],
    /// `cols[s][i]`: the trajectory column of model s's joint i.
    cols: [Vec<usize>; 2],
}

impl Models {
    fn new() -> Models {
        let model = [hoap3_right().unwrap(), hoap3_left().unwrap()];
        let tr = &the_walk().rows;
        let cols = [0, 1].map(|s| {
            model[s]
                .joint_names()
                .map(|n| tr.joint_index(n).unwrap())
                .collect()
        });
        Models {
            data: [Data::new(&model[0]), Data::new(&model[1])],
            model,
            cols,
        }
    }

    /// Row `r`'s (q, q̇, q̈) in model `s`'s joint order.
    fn row(&self, s: usize, r: usize) -> [Vec<f64>; 3] {
        let tr = &the_walk().rows;
        let pick = |v: &Vec<f64>| self.cols[s].iter().map(|&j| v[j]).collect();
        [pick(&tr.q[r]), pick(&tr.qd[r]), pick(&tr.qdd[r])]
    }

    /// Torques of model `s` back in the trajectory's joint order.
    fn to_rows(&self, s: usize, tau: &[f64]) -> Vec<f64> {
        let mut t = vec![0.0; tau.len()];
        for (i, &j) in self.cols[s].iter().enumerate() {
            t[j] = tau[i];
        }
        t
    }
}

/// The wrench the root of `model` transmits after an RNEA with external forces (root
/// coordinates, about the root origin): `I₀ a₀ + Σ_{λ(i)=0} X_up,iᵀ fᵢ`, recomputed here from
/// the engine's joint forces.
fn root_wrench(model: &Model, data: &Data) -> Force {
    let a0 = Motion::new(Vector3::zeros(), -model.gravity());
    let mut w = model.root_inertia().mul_motion(&a0);
    for i in 0..model.dof() {
        if model.parent(i).is_none() {
            w += data.transforms()[i].transpose_apply_force(&data.joint_forces()[i]);
        }
    }
    w
}

fn norm6(w: &Force) -> f64 {
    (w.angular.norm_squared() + w.linear.norm_squared()).sqrt()
}

/// The largest |a − b| over the largest |b|.
fn rel_gap(a: &[f64], b: &[f64]) -> f64 {
    let peak = b.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
        / peak
}

#[test]
fn wrenches_balance_the_total_and_respect_the_constraints() {
    let w = the_walk();
    let rows = distributions();
    let mut m = Models::new();
    let mut f_ext = vec![Force::ZERO; 23];
    let [a, b] = SOLE_HALF_EXTENTS;
    let mu = 0.7 / std::f64::consts::SQRT_2;
    let (mut worst_balance, mut worst_rnea, mut worst_zmp) = (0.0f64, 0.0f64, 0.0f64);
    let mut min_fz = f64::INFINITY;
    let mut worst_edge = f64::INFINITY; // smallest CoP margin to its sole's edge (m)
    for (r, row) in rows.iter().enumerate() {
        let d = &row.distribution;
        let s = row.root;
        let [q, qd, qdd] = m.row(s, r);
        let (model, data) = (&m.model[s], &mut m.data[s]);
        let scale = norm6(&d.total);
        // Balance, with the engine's transforms: w_root + X_oᵀ w_other = W.
        forward_kinematics(model, data, &q);
        let other = model.frame_index(["L_FOOT", "R_FOOT"][s]).unwrap();
        let x_o = pose_of(model, data, Location::Frame(other)).to_transform();
        let sum = d.wrenches[s] + x_o.transpose_apply_force(&d.wrenches[1 - s]);
        worst_balance = worst_balance.max(norm6(&(sum - d.total)) / scale);
        // The RNEA with the other sole's wrench on its foot leaves exactly the root sole's
        // wrench at the root.
        contact_torques(model, data, &q, &qd, &qdd, d, &mut f_ext).unwrap();
        worst_rnea = worst_rnea.max(norm6(&(root_wrench(model, data) - d.wrenches[s])) / scale);
        // Global CoP of the two sole wrenches = the multibody ZMP (root sole plane).
        let z = zmp(model, data, &q, &qd, &qdd, &Vector3::zeros(), &Vector3::z()).unwrap();
        let cop = zmp_of_wrench(&sum, &Vector3::zeros(), &Vector3::z()).unwrap();
        worst_zmp = worst_zmp.max((z - cop).norm());
        for sole in 0..2 {
            let f = d.wrenches[sole].linear;
            let loaded = match w.contacts[r] {
                Contacts::Both => true,
                Contacts::Right => sole == 0,
                Contacts::Left => sole == 1,
            };
            if !loaded {
                assert_eq!(d.wrenches[sole], Force::ZERO);
                continue;
            }
            min_fz = min_fz.min(f.z);
            assert!(
                f.x.abs() <= mu * f.z + 1e-9 && f.y.abs() <= mu * f.z + 1e-9,
                "row {r}"
            );
            if f.z > 1e-6 {
                let [cx, cy] = d.centre_of_pressure(sole).unwrap();
                worst_edge = worst_edge.min((a - cx.abs()).min(b - cy.abs()));
            }
        }
    }
    println!(
        "balance {worst_balance:.1e}, root wrench after RNEA with f_ext {worst_rnea:.1e} (relative); \
         global CoP − multibody ZMP {worst_zmp:.1e} m; min f_z {min_fz:.3} N; smallest CoP margin \
         to a sole edge {:.2e} mm",
        worst_edge * 1e3
    );
    assert!(worst_balance < 1e-9);
    assert!(worst_rnea < 1e-9);
    assert!(worst_zmp < 1e-9);
    assert!(min_fz >= -1e-9);
    assert!(worst_edge >= -1e-9);
}

#[test]
fn single_support_is_the_paper_method() {
    let w = the_walk();
    let rows = distributions();
    let mut m = Models::new();
    let (mut worst_tau, mut worst_wrench, mut count) = (0.0f64, 0.0f64, [0usize; 2]);
    for (r, row) in rows.iter().enumerate() {
        let s = match w.contacts[r] {
            Contacts::Both => continue,
            Contacts::Right => 0,
            Contacts::Left => 1,
        };
        assert_eq!(row.root, s);
        count[s] += 1;
        let [q, qd, qdd] = m.row(s, r);
        let paper = rnea(&m.model[s], &mut m.data[s], &q, &qd, &qdd, None).to_vec();
        let paper = m.to_rows(s, &paper);
        worst_tau = worst_tau.max(rel_gap(&row.torques, &paper));
        let sole = support_wrench(&m.model[s], &mut m.data[s], &q, &qd, &qdd);
        worst_wrench =
            worst_wrench.max(norm6(&(row.distribution.wrenches[s] - sole)) / norm6(&sole));
    }
    println!(
        "single support ({} right, {} left rows): torques vs the re-rooted models {worst_tau:.1e}, \
         sole wrench vs the re-rooted root's {worst_wrench:.1e} (relative)",
        count[0], count[1]
    );
    assert!(count[0] > 1000 && count[1] > 900);
    assert!(worst_tau < 1e-9);
    assert!(worst_wrench < 1e-9);
}

#[test]
fn double_support_torques_agree_on_both_models() {
    // Both soles are at rest in double support, so the model welded at either one is exact: the
    // right model with the left wrench on the left foot and the left model with the right
    // wrench on the right foot give the same torques, up to the data's own inconsistency: q̇
    // and q̈ come from a cubic spline through the 1 kHz postures (exact to O(T²)), so the other
    // sole of a root model is not exactly at rest (the CoM acceleration recomputed from q̈
    // matches the cart's to 1.9e-5 m/s², tests/walk.rs). Measured: 1.1e-5 of the peak torque.
    // Against the paper's method (the root model alone, one sole carrying everything): the
    // largest gap.
    let w = the_walk();
    let rows = distributions();
    let mut m = Models::new();
    let mut f_ext = vec![Force::ZERO; 23];
    let (mut worst, mut gap, mut at, mut ds, mut both_loaded) = (0.0f64, 0.0f64, 0, 0, 0);
    for (r, row) in rows.iter().enumerate() {
        if w.contacts[r] != Contacts::Both {
            continue;
        }
        ds += 1;
        let d = &row.distribution;
        let total = d.normal_force(0) + d.normal_force(1);
        if d.normal_force(0) > 0.05 * total && d.normal_force(1) > 0.05 * total {
            both_loaded += 1;
        }
        let o = 1 - row.root;
        let [q, qd, qdd] = m.row(o, r);
        let tau = contact_torques(&m.model[o], &mut m.data[o], &q, &qd, &qdd, d, &mut f_ext)
            .unwrap()
            .to_vec();
        worst = worst.max(rel_gap(&m.to_rows(o, &tau), &row.torques));
        let s = row.root;
        let [q, qd, qdd] = m.row(s, r);
        let paper = rnea(&m.model[s], &mut m.data[s], &q, &qd, &qdd, None).to_vec();
        let paper = m.to_rows(s, &paper);
        for (a, b) in row.torques.iter().zip(&paper) {
            if (a - b).abs() > gap {
                gap = (a - b).abs();
                at = r;
            }
        }
    }
    println!(
        "double support: {ds} rows, {both_loaded} with both soles carrying > 5 % of the weight; \
         torques on the two models agree to {worst:.1e} (relative); largest |τ_contact − \
         τ_paper| {gap:.3} N·m (t = {:.3} s)",
        w.rows.time[at]
    );
    assert!(worst < 3e-5);
    assert!(both_loaded > ds / 2);
    assert!(gap > 0.1);
}

#[test]
fn total_vertical_force_is_newton() {
    // f_z = m g + m z̈_CoM, with z̈_CoM by central differences of the whole-body CoM of the
    // generator's postures (world frame) at 1 kHz; both soles are level, so their f_z are
    // world-vertical.
    let w = the_walk();
    let rows = distributions();
    let m = hoap3_right().unwrap().total_mass();
    assert!((m - 8.8026).abs() < 5e-5, "mass {m}");
    let com = &w.full.diagnostics.com;
    let dt = w.full.params.dt;
    let (mut worst, mut peak_zdd) = (0.0f64, 0.0f64);
    for (r, row) in rows.iter().enumerate() {
        let k = w.sample[r];
        if k == 0 || k + 1 >= com.len() {
            continue;
        }
        let zdd = (com[k + 1].z - 2.0 * com[k].z + com[k - 1].z) / (dt * dt);
        peak_zdd = peak_zdd.max(zdd.abs());
        let d = &row.distribution;
        let fz = d.normal_force(0) + d.normal_force(1);
        worst = worst.max((fz - m * (9.81 + zdd)).abs());
    }
    println!(
        "total vertical force − m (g + z̈_CoM): {worst:.2e} N (m g = {:.4} N, peak |z̈_CoM| \
         {peak_zdd:.1e} m/s²)",
        m * 9.81
    );
    assert!(worst < 1e-3 * m * 9.81);
}

#[test]
fn infeasible_rows_are_reported_or_relaxed() {
    let w = the_walk();
    let m = Models::new();
    let models = [&m.model[0], &m.model[1]];
    // With μ = 0.01 the horizontal forces the walk needs are out of reach.
    let strict = ContactParams {
        friction: 0.01,
        ..ContactParams::default()
    };
    let err = distribute_trajectory(models, &w.rows, &w.contacts, &strict).unwrap_err();
    println!("{err}");
    assert_eq!(
        err.error,
        ContactError::Infeasible {
            constraint: Constraint::Friction
        }
    );
    assert!(err
        .to_string()
        .starts_with(&format!("row {} (t = ", err.row)));
    let relaxed = ContactParams {
        on_infeasible: OnInfeasible::Relax,
        ..strict
    };
    let d = distribute_trajectory(models, &w.rows, &w.contacts, &relaxed).unwrap();
    assert_eq!(d[err.row].distribution.relaxed, Some(Constraint::Friction));
    let flagged = d
        .iter()
        .filter(|r| r.distribution.relaxed.is_some())
        .count();
    println!("μ = 0.01, relaxed: {flagged} of {} rows flagged", d.len());
    // A double-support row with 0.2 mm soles: the CoP cannot be held.
    let r = w.rows.time.iter().position(|&t| t >= 1.9).unwrap();
    assert_eq!(w.contacts[r], Contacts::Both);
    let tiny = ContactParams {
        sole_half_extents: [1e-4, 1e-4],
        pyramid: Pyramid::Outer,
        ..ContactParams::default()
    };
    let right = &m.model[0];
    let mut data = Data::new(right);
    let [q, qd, qdd] = m.row(0, r);
    let e = distribute(right, &mut data, &q, &qd, &qdd, Contacts::Both, &tiny);
    println!("row {r} with 0.2 mm soles: {e:?}");
    assert_eq!(
        e.unwrap_err(),
        ContactError::Infeasible {
            constraint: Constraint::CentreOfPressure
        }
    );
    // The root sole must be on the ground.
    assert!(matches!(
        distribute(
            right,
            &mut data,
            &q,
            &qd,
            &qdd,
            Contacts::Left,
            &ContactParams::default()
        ),
        Err(ContactError::Model(_))
    ));
    // A model not welded at a sole.
    let whole = hoap3::models::hoap3().unwrap();
    let mut dw = Data::new(&whole);
    let z = vec![0.0; whole.dof()];
    assert!(matches!(
        distribute(
            &whole,
            &mut dw,
            &z,
            &z,
            &z,
            Contacts::Both,
            &ContactParams::default()
        ),
        Err(ContactError::Model(_))
    ));
}

#[test]
fn torques_through_lift_off_and_touch_down() {
    // The largest change of any joint torque between two 5 ms rows: the contact model against
    // the paper's method (the `root` column's model alone, which switches the loaded sole in the
    // middle of each double support).
    let w = the_walk();
    let rows = distributions();
    let mut m = Models::new();
    let paper: Vec<Vec<f64>> = (0..rows.len())
        .map(|r| {
            let s = if w.rows.root.as_ref().unwrap()[r] == "L_FOOT" {
                1
            } else {
                0
            };
            let [q, qd, qdd] = m.row(s, r);
            let t = rnea(&m.model[s], &mut m.data[s], &q, &qd, &qdd, None).to_vec();
            m.to_rows(s, &t)
        })
        .collect();
    let step = |tau: &dyn Fn(usize) -> Vec<f64>| {
        let mut worst = (0.0f64, 0usize, 0usize);
        for r in 1..rows.len() {
            let (a, b) = (tau(r - 1), tau(r));
            for j in 0..a.len() {
                if (b[j] - a[j]).abs() > worst.0 {
                    worst = ((b[j] - a[j]).abs(), r, j);
                }
            }
        }
        worst
    };
    let contact = step(&|r| rows[r].torques.clone());
    let paper_step = step(&|r| paper[r].clone());
    let name = |j: usize| w.rows.joint_names[j].clone();
    println!(
        "largest torque change between 5 ms rows: contact model {:.3} N·m ({}, t = {:.3} s); \
         paper's method {:.3} N·m ({}, t = {:.3} s)",
        contact.0,
        name(contact.2),
        w.rows.time[contact.1],
        paper_step.0,
        name(paper_step.2),
        w.rows.time[paper_step.1]
    );
    // Normal force on the sole about to lift off / just touched down.
    let mut edge = 0.0f64;
    for r in 1..rows.len() {
        if (w.contacts[r] == Contacts::Both) != (w.contacts[r - 1] == Contacts::Both) {
            let d = if w.contacts[r] == Contacts::Both {
                &rows[r]
            } else {
                &rows[r - 1]
            };
            let unloaded = d
                .distribution
                .normal_force(0)
                .min(d.distribution.normal_force(1));
            edge = edge.max(unloaded);
        }
    }
    println!("largest normal force on a sole at the double-support row next to a lift-off or touch-down: {edge:.3} N");
    // With the load-transfer weights the lifting sole is unloaded before lift-off and the
    // landing one loaded from zero (≈ 1e-3 N on the double-support row next to it): measured
    // 0.271 N·m (hip roll, t = 1.875 s, smooth, mid load transfer) against 4.545 N·m for the
    // paper's method (knee, at the root switch in mid double support).
    assert!(edge < 5e-3);
    assert!(contact.0 < 0.3 && paper_step.0 > 4.0);
}
