//! Kajita cart-table ZMP preview walking for the 23-DoF HOAP-3 (`hoap3::walk`), checked
//! with real numbers. Each check recomputes its quantity with the engine (forward
//! kinematics, centre of mass, multibody ZMP on the re-rooted models) rather than trusting the
//! generator's diagnostics, and prints the measured figure.
//!
//! With `RIGIDTREE_REGENERATE=1`, `committed_walk_csv_matches_generator` rewrites `data/walk.csv`
//! instead of comparing it.

#![allow(clippy::needless_range_loop)] // index loops read better in numerical checks

mod common;

use hoap3::models::{hoap3, hoap3_left, hoap3_right, joint_order};
use hoap3::walk::{
    generate_committed_csv, walk, GaitParams, Phase, Side, WalkError, WalkResult, SOLE_HALF_EXTENTS,
};
use nalgebra::{Matrix3, Vector3};
use spatial::algorithms::zmp::zmp;
use spatial::{center_of_mass, forward_kinematics, pose_of, Data, Model};
use std::path::Path;
use std::sync::OnceLock;
use std::time::Instant;

/// The default walk, generated once for all tests.
fn default_walk() -> &'static WalkResult {
    static WALK: OnceLock<WalkResult> = OnceLock::new();
    WALK.get_or_init(|| {
        let start = Instant::now();
        let w = walk(&GaitParams::default()).expect("default walk");
        println!(
            "default walk: {} samples ({:.3} s) generated in {:.2?} ({} leg Newton, {} CoM iterations)",
            w.trajectory.len(),
            w.trajectory.time.last().unwrap(),
            start.elapsed(),
            w.iterations.0,
            w.iterations.1
        );
        w
    })
}

/// The support-rooted models and their index maps from the trajectory's column order.
struct Rooted {
    right: Model,
    left: Model,
    /// `left_cols[i]`: the trajectory column of the left model's joint i.
    left_cols: Vec<usize>,
}

impl Rooted {
    fn new(names: &[String]) -> Rooted {
        let right = hoap3_right().unwrap();
        let left = hoap3_left().unwrap();
        assert_eq!(
            joint_order(&right),
            names,
            "columns are hoap3_right's joint order"
        );
        let left_cols = joint_order(&left)
            .iter()
            .map(|n| names.iter().position(|m| m == n).unwrap())
            .collect();
        Rooted {
            right,
            left,
            left_cols,
        }
    }

    /// The model rooted at `side` and the row `v` in its joint order.
    fn pick(&self, side: Side, v: &[f64]) -> (&Model, Vec<f64>) {
        match side {
            Side::Right => (&self.right, v.to_vec()),
            Side::Left => (&self.left, self.left_cols.iter().map(|&c| v[c]).collect()),
        }
    }
}

fn side_of(root: &str) -> Side {
    match root {
        "R_FOOT" => Side::Right,
        "L_FOOT" => Side::Left,
        other => panic!("unexpected root {other}"),
    }
}

#[test]
fn default_parameters() {
    let p = GaitParams::default();
    assert_eq!(p.steps, 12);
    assert_eq!(p.step_length, 0.08);
    assert_eq!(p.preview_time, 0.75);
    assert_eq!(p.com_height, 0.29);
    assert_eq!(p.dt, 0.001);
    assert_eq!(p.swing_height, 0.02);
    assert_eq!((p.single_support, p.double_support), (0.8, 0.2));
    assert_eq!(p.first_swing, Side::Left);
    let w = default_walk();
    assert_eq!(w.plan.swings.len(), 13, "12 steps + the closing step");
    let xs: Vec<f64> = w.plan.swings.iter().map(|s| s.to.x).collect();
    for (i, x) in xs.iter().enumerate() {
        let want = 0.08 * (i.min(11) + 1) as f64;
        assert!((x - want).abs() < 1e-15, "swing {i} lands at {x}");
    }
    assert_eq!(w.trajectory.len(), 15801);
}

#[test]
fn default_step_width_is_the_sole_spacing_at_zero() {
    let model = hoap3().unwrap();
    let mut data = Data::new(&model);
    forward_kinematics(&model, &mut data, &vec![0.0; model.dof()]);
    let at = |n: &str| pose_of(&model, &data, model.locate(n).unwrap()).translation;
    // WAIST: robot left = −z. Hips at ±0.039, soles 5 mm further out.
    let hips = at("R_LR").z - at("L_LR").z;
    let soles = at("R_FOOT").z - at("L_FOOT").z;
    println!("hip spacing {hips:.4} m, sole spacing {soles:.4} m");
    assert!((hips - 0.078).abs() < 1e-12);
    assert!((soles - GaitParams::default().step_width).abs() < 1e-12);
}

#[test]
fn cart_zmp_tracks_reference() {
    let w = default_walk();
    let d = &w.diagnostics;
    let dt = w.params.dt;
    let jumps = w.plan.zmp_jumps();
    assert_eq!(jumps.len(), 14);
    let mut worst: f64 = 0.0;
    let mut worst_anywhere: f64 = 0.0;
    for k in 0..d.cart_zmp.len() {
        let e = d.cart_zmp[k] - d.zmp_reference[k];
        let e = e.x.abs().max(e.y.abs());
        worst_anywhere = worst_anywhere.max(e);
        if jumps
            .iter()
            .all(|&j| (k as f64 - j as f64).abs() * dt > 0.1)
        {
            worst = worst.max(e);
        }
    }
    println!(
        "cart-table ZMP tracking: max |p − p_ref| = {:.3} mm outside ±0.1 s of the {} jumps \
         ({:.1} mm anywhere)",
        worst * 1e3,
        jumps.len(),
        worst_anywhere * 1e3
    );
    assert!(worst < 3e-3);
    // The cart-table identity p = x − (z_c/g) ẍ.
    for k in 0..d.cart_zmp.len() {
        let p = d.com_reference[k] - d.com_acceleration[k] * (w.params.com_height / 9.81);
        assert!((p.xy() - d.cart_zmp[k].xy()).norm() < 1e-12);
    }
}

#[test]
fn multibody_zmp_stays_inside_support_sole() {
    let w = default_walk();
    let tr = &w.trajectory;
    let d = &w.diagnostics;
    let rooted = Rooted::new(&tr.joint_names);
    let mut data_r = Data::new(&rooted.right);
    let mut data_l = Data::new(&rooted.left);
    let roots = tr.root.as_ref().unwrap();
    let (mut gap_ss, mut gap_all, mut k_gap) = (0.0f64, 0.0f64, 0);
    let mut margin = f64::INFINITY;
    let mut k_margin = 0;
    let mut ss_samples = 0;
    for k in 0..tr.len() {
        let side = side_of(&roots[k]);
        let (model, q) = rooted.pick(side, &tr.q[k]);
        let (_, qd) = rooted.pick(side, &tr.qd[k]);
        let (_, qdd) = rooted.pick(side, &tr.qdd[k]);
        let data = match side {
            Side::Right => &mut data_r,
            Side::Left => &mut data_l,
        };
        // On the sole plane z = 0 of the root (support sole) frame.
        let local = zmp(model, data, &q, &qd, &qdd, &Vector3::zeros(), &Vector3::z())
            .expect("the support pushes");
        assert!(local.z.abs() < 1e-15);
        let world = d.feet[k][side.index()] + local;
        assert!((world - d.multibody_zmp[k]).norm() < 1e-12, "sample {k}");
        let gap = (world - d.cart_zmp[k]).norm();
        if gap > gap_all {
            gap_all = gap;
            k_gap = k;
        }
        if let Phase::SingleSupport(s) = d.phase[k] {
            assert_eq!(s, side, "root = support foot in single support");
            ss_samples += 1;
            gap_ss = gap_ss.max(gap);
            let m =
                (SOLE_HALF_EXTENTS[0] - local.x.abs()).min(SOLE_HALF_EXTENTS[1] - local.y.abs());
            if m < margin {
                margin = m;
                k_margin = k;
            }
        }
    }
    println!(
        "multibody ZMP ({ss_samples} single-support samples): min distance to the sole edges \
         {:.1} mm (t = {:.3} s); max |cart ZMP − multibody ZMP| {:.1} mm in single support, \
         {:.1} mm overall (t = {:.3} s, {:?})",
        margin * 1e3,
        tr.time[k_margin],
        gap_ss * 1e3,
        gap_all * 1e3,
        tr.time[k_gap],
        d.phase[k_gap]
    );
    assert!(margin > 0.02, "multibody ZMP within 20 mm of a sole edge");
    // The pendulum is close to the full model, but not equal: about 1 cm.
    assert!(gap_ss < 0.015 && gap_all < 0.015);
}

#[test]
fn joints_within_urdf_limits() {
    let w = default_walk();
    let tr = &w.trajectory;
    let model = hoap3_right().unwrap();
    let mut worst = (f64::INFINITY, String::new());
    let mut peak_qd = (0.0f64, String::new());
    for (c, body) in model.bodies().iter().enumerate() {
        let [lo, hi] = body.limits.position.unwrap();
        let vmax = body.limits.velocity.unwrap();
        let (mut min, mut max, mut qd_max) = (f64::INFINITY, f64::NEG_INFINITY, 0.0f64);
        for k in 0..tr.len() {
            let q = tr.q[k][c];
            assert!(
                q >= lo && q <= hi,
                "{} = {q} outside [{lo}, {hi}]",
                body.joint_name
            );
            min = min.min(q);
            max = max.max(q);
            qd_max = qd_max.max(tr.qd[k][c].abs());
        }
        assert!(qd_max <= vmax, "{}: |q̇| {qd_max} > {vmax}", body.joint_name);
        let margin = (min - lo).min(hi - max);
        if max > min {
            println!(
                "{:22} [{:7.2}, {:7.2}]° within [{:7.2}, {:7.2}]°: margin {:5.2}°, peak |q̇| {:.2} rad/s",
                body.joint_name,
                min.to_degrees(),
                max.to_degrees(),
                lo.to_degrees(),
                hi.to_degrees(),
                margin.to_degrees(),
                qd_max
            );
            if margin < worst.0 {
                worst = (margin, body.joint_name.clone());
            }
        }
        if qd_max > peak_qd.0 {
            peak_qd = (qd_max, body.joint_name.clone());
        }
    }
    println!(
        "smallest joint-limit margin of a moving joint: {:.2}° ({}); peak |q̇| {:.2} rad/s ({}, \
         limit 5 rad/s)",
        worst.0.to_degrees(),
        worst.1,
        peak_qd.0,
        peak_qd.1
    );
    // Knees stay bent, well above the 5° URDF limit and the 15° `min_knee`.
    let kn = tr.joint_index("R_LFE_R_KN_joint").unwrap();
    let kl = tr.joint_index("L_LFE_L_KN_joint").unwrap();
    let knee_min =
        tr.q.iter()
            .map(|q| q[kn].min(q[kl]))
            .fold(f64::INFINITY, f64::min);
    println!("smallest knee angle {:.1}°", knee_min.to_degrees());
    // Held joints are exactly constant: hip yaws, chest, head, arms.
    for (name, value) in [
        ("WAIST_R_LR_joint", 0.0),
        ("WAIST_L_LR_joint", 0.0),
        ("WAIST_CHEST_joint", 0.0),
        ("CHEST_H_PAN_joint", 0.0),
        ("H_PAN_H_TILT_joint", 0.0),
        ("CHEST_R_SFE_joint", hoap3::walk::REST_ARM_POSTURE[0]),
        ("L_SFE_L_SAA_joint", -hoap3::walk::REST_ARM_POSTURE[1]),
        ("L_SHR_L_EB_joint", hoap3::walk::REST_ARM_POSTURE[3]),
    ] {
        let c = tr.joint_index(name).unwrap();
        for k in 0..tr.len() {
            assert_eq!(
                (tr.q[k][c], tr.qd[k][c], tr.qdd[k][c]),
                (value, 0.0, 0.0),
                "{name}"
            );
        }
    }
    assert!(knee_min > 20f64.to_radians());
}

#[test]
fn feet_reach_planned_footholds_and_pelvis_stays_level() {
    let w = default_walk();
    let tr = &w.trajectory;
    let d = &w.diagnostics;
    let rooted = Rooted::new(&tr.joint_names);
    let mut data_r = Data::new(&rooted.right);
    let mut data_l = Data::new(&rooted.left);
    let roots = tr.root.as_ref().unwrap();
    // WAIST axes in the world (x forward, y left, z up): WAIST x forward, y up, z right.
    let r0 = Matrix3::new(1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0);
    let (mut foothold_err, mut path_err, mut tilt, mut pelvis_tilt) =
        (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let mut pelvis_err = 0.0f64;
    for k in 0..tr.len() {
        let side = side_of(&roots[k]);
        let (model, q) = rooted.pick(side, &tr.q[k]);
        let data = match side {
            Side::Right => &mut data_r,
            Side::Left => &mut data_l,
        };
        forward_kinematics(model, data, &q);
        let root_at = d.feet[k][side.index()];
        assert_eq!(root_at.z, 0.0, "the root sole is on the ground");
        let other = side.other();
        let pose = pose_of(model, data, model.locate(other.sole_frame()).unwrap());
        let world = root_at + pose.translation;
        let err = (world - d.feet[k][other.index()]).norm();
        path_err = path_err.max(err);
        if matches!(d.phase[k], Phase::DoubleSupport) {
            foothold_err = foothold_err.max(err);
        }
        tilt = tilt.max((pose.rotation - Matrix3::identity()).norm());
        let waist = pose_of(model, data, model.locate("WAIST").unwrap());
        pelvis_tilt = pelvis_tilt.max((waist.rotation - r0).norm());
        pelvis_err = pelvis_err.max((root_at + waist.translation - d.pelvis[k]).norm());
    }
    // The footholds themselves.
    for s in &w.plan.swings {
        let k = s.touch_down;
        assert_eq!(d.feet[k][s.foot.index()], s.to);
        assert_eq!(d.feet[s.lift_off][s.foot.index()], s.from);
    }
    println!(
        "max foothold error (double support) {foothold_err:.2e} m, swing path error {path_err:.2e} m, \
         sole tilt {tilt:.1e}, pelvis tilt {pelvis_tilt:.1e}, pelvis position {pelvis_err:.1e} m"
    );
    assert!(foothold_err < 1e-3 && path_err < 1e-3);
    assert!(
        foothold_err < 1e-10,
        "the IK is exact, far below the 1 mm requirement"
    );
    assert!(tilt < 1e-10 && pelvis_tilt < 1e-10 && pelvis_err < 1e-10);
}

#[test]
fn whole_body_com_follows_the_preview_path() {
    let w = default_walk();
    let tr = &w.trajectory;
    let d = &w.diagnostics;
    let rooted = Rooted::new(&tr.joint_names);
    let mut data_r = Data::new(&rooted.right);
    let mut data_l = Data::new(&rooted.left);
    let roots = tr.root.as_ref().unwrap();
    let mut worst = 0.0f64;
    for k in (0..tr.len()).step_by(7) {
        let side = side_of(&roots[k]);
        let (model, q) = rooted.pick(side, &tr.q[k]);
        let data = match side {
            Side::Right => &mut data_r,
            Side::Left => &mut data_l,
        };
        let c = d.feet[k][side.index()] + center_of_mass(model, data, &q);
        worst = worst.max((c - d.com_reference[k]).norm());
        assert_eq!(d.com_reference[k].z, w.params.com_height);
    }
    println!("max |CoM − preview CoM| {worst:.1e} m");
    assert!(worst < 1e-9);
}

#[test]
fn velocities_and_accelerations_are_consistent_with_positions() {
    let w = default_walk();
    let tr = &w.trajectory;
    let n = tr.len();
    let nj = tr.joint_names.len();
    // Integration at 1 ms. On each interval a cubic satisfies exactly
    // q(k+1) − q(k) = h/2 (q̇ₖ + q̇ₖ₊₁) − h²/12 (q̈ₖ₊₁ − q̈ₖ) (corrected trapezoid) and, with q̈
    // linear, q̇(k+1) − q̇(k) = h/2 (q̈ₖ + q̈ₖ₊₁): integrate q̇ and q̈ over the whole walk with
    // these rules and compare with q and q̇. The plain trapezoid (error h³/12 q⃛) is checked too.
    let (mut drift_q, mut drift_qd, mut drift_trap) = (0.0f64, 0.0f64, 0.0f64);
    let (mut step_q, mut step_trap) = (0.0f64, 0.0f64);
    for c in 0..nj {
        let (mut iq, mut iqd, mut itrap) = (tr.q[0][c], tr.qd[0][c], tr.q[0][c]);
        for k in 1..n {
            let h = tr.time[k] - tr.time[k - 1];
            let trap = 0.5 * h * (tr.qd[k - 1][c] + tr.qd[k][c]);
            let dq = trap - h * h / 12.0 * (tr.qdd[k][c] - tr.qdd[k - 1][c]);
            let dqd = 0.5 * h * (tr.qdd[k - 1][c] + tr.qdd[k][c]);
            step_q = step_q.max((tr.q[k][c] - tr.q[k - 1][c] - dq).abs());
            step_trap = step_trap.max((tr.q[k][c] - tr.q[k - 1][c] - trap).abs());
            iq += dq;
            iqd += dqd;
            itrap += trap;
            drift_q = drift_q.max((iq - tr.q[k][c]).abs());
            drift_qd = drift_qd.max((iqd - tr.qd[k][c]).abs());
            drift_trap = drift_trap.max((itrap - tr.q[k][c]).abs());
        }
    }
    println!(
        "1 kHz: cubic-exact rule per step {step_q:.1e} rad, cumulative drift over the walk \
         {drift_q:.1e} rad and {drift_qd:.1e} rad/s; plain trapezoid per step {step_trap:.1e} rad, \
         drift {drift_trap:.1e} rad"
    );
    assert!(step_q < 1e-12 && drift_q < 1e-10 && drift_qd < 1e-9);
    assert!(step_trap < 1e-6 && drift_trap < 1e-4);

    // The same on the 200 Hz CSV samples (Simpson over pairs of 5 ms intervals).
    let csv = tr.decimate(w.params.csv_stride);
    let mut worst_q = 0.0f64;
    let mut worst_qd = 0.0f64;
    for c in 0..nj {
        for k in (2..csv.len()).step_by(2) {
            let h = csv.time[k] - csv.time[k - 2];
            let s = |v: &Vec<Vec<f64>>| h / 6.0 * (v[k - 2][c] + 4.0 * v[k - 1][c] + v[k][c]);
            worst_q = worst_q.max((csv.q[k][c] - csv.q[k - 2][c] - s(&csv.qd)).abs());
            worst_qd = worst_qd.max((csv.qd[k][c] - csv.qd[k - 2][c] - s(&csv.qdd)).abs());
        }
    }
    println!("200 Hz Simpson over 10 ms: {worst_q:.1e} rad, {worst_qd:.1e} rad/s");
    assert!(worst_q < 1e-6 && worst_qd < 1e-3);

    // The swing sole is at rest at lift-off and touch-down: J q̇ = 0 there.
    let rooted = Rooted::new(&tr.joint_names);
    let mut worst_v = 0.0f64;
    for s in &w.plan.swings {
        for k in [s.lift_off, s.touch_down] {
            let (model, q) = rooted.pick(s.support, &tr.q[k]);
            let (_, qd) = rooted.pick(s.support, &tr.qd[k]);
            let mut data = Data::new(model);
            forward_kinematics(model, &mut data, &q);
            let mut j = nalgebra::DMatrix::zeros(6, model.dof());
            spatial::frame_jacobian(
                model,
                &data,
                model.locate(s.foot.sole_frame()).unwrap(),
                &mut j,
            );
            let v = &j * nalgebra::DVector::from_column_slice(&qd);
            worst_v = worst_v.max(v.norm());
        }
    }
    println!("swing sole speed at lift-off / touch-down: {worst_v:.1e} (m/s, rad/s)");
    assert!(worst_v < 1e-5);
}

#[test]
fn joint_rates_reproduce_cart_com_motion_and_swing_velocity() {
    // q̇ and q̈ against quantities the generator knows analytically: the cart's CoM velocity and
    // acceleration (the IK holds the whole-body CoM on the cart path, at constant height) and the
    // swing-path derivative. With q(t + ε) ≈ q + ε q̇ + ε²/2 q̈:
    //   ċ ≈ [c(q + ε q̇) − c(q − ε q̇)] / 2ε,
    //   c̈ ≈ [c(q + ε q̇ + ε²/2 q̈) − 2 c(q) + c(q − ε q̇ + ε²/2 q̈)] / ε².
    use hoap3::walk::swing::{bump8, smoothstep7};
    let w = default_walk();
    let tr = &w.trajectory;
    let d = &w.diagnostics;
    let rooted = Rooted::new(&tr.joint_names);
    // One workspace per support model (a Data belongs to the model it was made for).
    let (mut data_right, mut data_left) = (Data::new(&rooted.right), Data::new(&rooted.left));
    let roots = tr.root.as_ref().unwrap();
    let (mut err_v, mut err_a, mut peak_v, mut peak_a) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let eps = 1e-3;
    for k in (0..tr.len()).step_by(5) {
        let side = side_of(&roots[k]);
        let (model, q) = rooted.pick(side, &tr.q[k]);
        let (_, qd) = rooted.pick(side, &tr.qd[k]);
        let (_, qdd) = rooted.pick(side, &tr.qdd[k]);
        let data = if data_right.is_for(model) {
            &mut data_right
        } else {
            &mut data_left
        };
        let mut com = |a: f64, b: f64| {
            let qq: Vec<f64> = (0..q.len())
                .map(|i| q[i] + a * qd[i] + b * qdd[i])
                .collect();
            center_of_mass(model, data, &qq)
        };
        let v = (com(eps, 0.0) - com(-eps, 0.0)) / (2.0 * eps);
        let b = eps * eps / 2.0;
        let a = (com(eps, b) - 2.0 * com(0.0, 0.0) + com(-eps, b)) / (eps * eps);
        err_v = err_v.max((v - d.com_velocity[k]).norm());
        err_a = err_a.max((a - d.com_acceleration[k]).norm());
        peak_v = peak_v.max(d.com_velocity[k].norm());
        peak_a = peak_a.max(d.com_acceleration[k].norm());
    }
    println!(
        "CoM from q̇: max error {err_v:.1e} m/s (peak {peak_v:.3}); from q̈: {err_a:.1e} m/s² \
         (peak {peak_a:.3})"
    );
    assert!(err_v < 1e-5 * peak_v.max(1.0) && err_a < 2e-3 * peak_a);

    // Swing sole velocity J q̇ against d/dt of the planned path.
    let mut err_s = 0.0f64;
    let mut peak_s = 0.0f64;
    for s in &w.plan.swings {
        let t_ss = (s.touch_down - s.lift_off) as f64 * w.params.dt;
        for k in (s.lift_off..=s.touch_down).step_by(3) {
            let tau = (k - s.lift_off) as f64 / (s.touch_down - s.lift_off) as f64;
            let mut want = (s.to - s.from) * (smoothstep7(tau)[1] / t_ss);
            want.z = w.params.swing_height * bump8(tau)[1] / t_ss;
            let (model, q) = rooted.pick(s.support, &tr.q[k]);
            let (_, qd) = rooted.pick(s.support, &tr.qd[k]);
            let mut dd = Data::new(model);
            forward_kinematics(model, &mut dd, &q);
            let mut j = nalgebra::DMatrix::zeros(6, model.dof());
            spatial::frame_jacobian(
                model,
                &dd,
                model.locate(s.foot.sole_frame()).unwrap(),
                &mut j,
            );
            let v = &j * nalgebra::DVector::from_column_slice(&qd);
            let lin = Vector3::new(v[3], v[4], v[5]);
            let ang = Vector3::new(v[0], v[1], v[2]);
            err_s = err_s.max((lin - want).norm()).max(ang.norm());
            peak_s = peak_s.max(want.norm());
        }
    }
    println!("swing sole velocity from q̇: max error {err_s:.1e} m/s (peak {peak_s:.3} m/s)");
    assert!(err_s < 1e-5);
}

#[test]
fn starts_and_ends_at_rest() {
    let w = default_walk();
    let tr = &w.trajectory;
    let peak = |k: usize| {
        tr.qd[k]
            .iter()
            .chain(&tr.qdd[k])
            .fold(0.0f64, |m, v| m.max(v.abs()))
    };
    let (first, last) = (peak(0), peak(tr.len() - 1));
    println!("max |q̇|, |q̈| at t = 0: {first:.1e}; at the end: {last:.1e}");
    assert!(first < 1e-9);
    assert!(last < 1e-3);
}

#[test]
fn root_column_follows_the_support_rule() {
    let w = default_walk();
    let roots = w.trajectory.root.as_ref().unwrap();
    let plan = &w.plan;
    // Before the first ZMP shift: the first support foot (right).
    assert!(roots[..plan.swings[0].zmp_switch]
        .iter()
        .all(|r| r == "R_FOOT"));
    for (i, s) in plan.swings.iter().enumerate() {
        let end = plan
            .swings
            .get(i + 1)
            .map_or(plan.final_switch, |n| n.zmp_switch);
        // The root is the support foot from the middle of the preceding double support to the
        // middle of the next one.
        assert_eq!(s.zmp_switch, s.lift_off - 100);
        assert!(roots[s.zmp_switch..end]
            .iter()
            .all(|r| r == s.support.sole_frame()));
    }
    // After the closing step: its support foot.
    let last = plan.swings.last().unwrap().support.sole_frame();
    assert!(roots[plan.final_switch..].iter().all(|r| r == last));
    assert_eq!(last, "R_FOOT");
}

#[test]
fn walk_is_deterministic() {
    let a = default_walk();
    let b = walk(&GaitParams::default()).unwrap();
    assert!(a.trajectory == b.trajectory, "same trajectory bit for bit");
    assert!(a.diagnostics == b.diagnostics);
}

#[test]
fn infeasible_com_height_is_an_error() {
    // The paper's 0.32 m: above the straight-leg CoM height.
    let err = walk(&GaitParams {
        com_height: 0.32,
        ..GaitParams::default()
    })
    .unwrap_err();
    println!("0.32 m: {err}");
    match &err {
        WalkError::ComHeightInfeasible {
            requested,
            straight_leg,
            ..
        } => {
            assert_eq!(*requested, 0.32);
            assert!((0.305..0.315).contains(straight_leg), "{straight_leg}");
        }
        other => panic!("expected ComHeightInfeasible, got {other:?}"),
    }
    // Below the straight-leg height but with the knees straightening beyond `min_knee`.
    let err = walk(&GaitParams {
        com_height: 0.30,
        ..GaitParams::default()
    })
    .unwrap_err();
    println!("0.30 m: {err}");
    assert!(matches!(err, WalkError::ComHeightInfeasible { .. }));
    assert!(err.to_string().contains("knee"));
    // Bad parameters are errors too.
    for p in [
        GaitParams {
            dt: 0.0,
            ..GaitParams::default()
        },
        GaitParams {
            com_height: f64::NAN,
            ..GaitParams::default()
        },
        GaitParams {
            initial_stand: 0.5,
            ..GaitParams::default()
        },
        GaitParams {
            steps: 0,
            ..GaitParams::default()
        },
    ] {
        assert!(matches!(walk(&p), Err(WalkError::InvalidParameter { .. })));
    }
}

#[test]
fn other_parameters_work() {
    // A faster, lower gait with the right foot first and a shorter preview.
    let p = GaitParams {
        steps: 4,
        com_height: 0.27,
        single_support: 0.6,
        double_support: 0.15,
        first_swing: Side::Right,
        swing_height: 0.015,
        ..GaitParams::default()
    };
    let w = walk(&p).unwrap();
    assert_eq!(w.plan.swings.len(), 5);
    assert_eq!(w.plan.swings[0].foot, Side::Right);
    assert_eq!(w.trajectory.root.as_ref().unwrap()[0], "L_FOOT");
    let apex = w
        .diagnostics
        .feet
        .iter()
        .map(|f| f[0].z.max(f[1].z))
        .fold(0.0, f64::max);
    assert!((apex - 0.015).abs() < 1e-6);
}

#[test]
fn committed_walk_csv_matches_generator() {
    let start = Instant::now();
    let bytes = generate_committed_csv().unwrap();
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/walk.csv");
    println!("walk.csv generated in {:.2?}", start.elapsed());
    assert!(bytes.len() < 5_000_000);
    let text = std::str::from_utf8(&bytes).unwrap();
    let header = text.lines().next().unwrap();
    assert!(header.starts_with("time,root,q:"));
    assert_eq!(header.split(',').count(), 1 + 3 * 23 + 1);
    common::compare_or_regenerate(&path, &bytes);
}

/// The largest sample-to-sample change of each joint's q̈ in the committed 200 Hz file, relative
/// to that joint's q̈ range: `max_k |q̈(k+1) − q̈(k)| / (max q̈ − min q̈)`, and the worst joint.
fn worst_qdd_step(tr: &hoap3::trajectory::JointTrajectory) -> (f64, f64, String, f64) {
    let mut worst = (0.0, 0.0, String::new(), 0.0);
    for (c, name) in tr.joint_names.iter().enumerate() {
        let col: Vec<f64> = tr.qdd.iter().map(|r| r[c]).collect();
        let (lo, hi) = col
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        if hi - lo < 1e-9 {
            continue; // a joint at rest (hip yaw, chest, head, arms)
        }
        for k in 0..col.len() - 1 {
            let step = (col[k + 1] - col[k]).abs();
            if step / (hi - lo) > worst.0 {
                worst = (step / (hi - lo), step, name.clone(), tr.time[k + 1]);
            }
        }
    }
    worst
}

#[test]
fn joint_accelerations_have_no_jumps() {
    let w = default_walk();
    let tr = w.trajectory.decimate(w.params.csv_stride);
    let (rel, step, joint, t) = worst_qdd_step(&tr);
    println!(
        "largest q̈ change between 5 ms samples: {step:.3} rad/s² = {:.2} % of the q̈ range \
         ({joint}, t = {t:.3} s)",
        rel * 1e2
    );
    // With the piecewise-constant ZMP reference this was 27.9 % (5.25 rad/s², the hip and ankle
    // rolls at t = 2.9 s) and 6.9 rad/s² on the hip pitch at touch-down.
    assert!(rel < QDD_STEP_BOUND, "{rel} for {joint} at t = {t}");
    // A jump would show the same change at 1 ms as at 5 ms; a continuous q̈ changes about five
    // times less per 1 ms sample than per 5 ms one.
    let (rel_1k, step_1k, joint_1k, t_1k) = worst_qdd_step(&w.trajectory);
    println!(
        "largest q̈ change between 1 ms samples: {step_1k:.4} rad/s² = {:.3} % ({joint_1k}, t = {t_1k:.3} s)",
        rel_1k * 1e2
    );
    assert!(rel_1k < rel / 4.0, "1 ms: {rel_1k}, 5 ms: {rel}");
}

/// Bound on the largest sample-to-sample change of every `qdd:` column of `data/walk.csv`
/// (200 Hz) relative to the column's range.
const QDD_STEP_BOUND: f64 = 0.07;
