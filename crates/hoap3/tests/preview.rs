//! Cart-table ZMP preview controller: Kajita's published gains, HOAP-3
//! footstep tracking, the cart-table identity and Riccati convergence.

use approx::assert_relative_eq;
use hoap3::walk::preview::{dare_residual, PreviewController, PreviewParams, RiccatiOptions};
use nalgebra::Vector3;

/// HOAP-3 gait setting: CoM height 0.32 m, preview 0.75 s, Q_e = 1, Q_x = 0.
fn hoap3(dt: f64, r: f64) -> PreviewController {
    let params = PreviewParams::new(dt, 0.32, 0.75).with_weights(1.0, 0.0, r);
    PreviewController::new(&params).expect("HOAP-3 design")
}

/// Footstep ZMP reference sampled at `dt`: 1 s double support at the origin,
/// eight 0.5 s single-support phases alternating laterally ±0.039 m and
/// advancing 0.08 m per step (the first one in place), then 2 s back on the
/// mid-line. Returns `(x_ref, y_ref, jump sample indices)`.
fn footstep_reference(dt: f64) -> (Vec<f64>, Vec<f64>, Vec<usize>) {
    let n = |t: f64| (t / dt).round() as usize;
    let mut x = vec![0.0; n(1.0)];
    let mut y = vec![0.0; n(1.0)];
    let mut jumps = Vec::new();
    for step in 0..8 {
        jumps.push(x.len());
        let xs = 0.08 * step as f64;
        let ys = if step % 2 == 0 { 0.039 } else { -0.039 };
        x.extend(std::iter::repeat_n(xs, n(0.5)));
        y.extend(std::iter::repeat_n(ys, n(0.5)));
    }
    jumps.push(x.len());
    let x_end = *x.last().unwrap();
    x.extend(std::iter::repeat_n(x_end, n(2.0)));
    y.extend(std::iter::repeat_n(0.0, n(2.0)));
    (x, y, jumps)
}

/// Largest |p − p_ref| over both axes, skipping samples within
/// `half_window` seconds of a reference jump.
fn tracking_error(dt: f64, r: f64, half_window: f64) -> f64 {
    let ctrl = hoap3(dt, r);
    let (x_ref, y_ref, jumps) = footstep_reference(dt);
    let tr = ctrl.run_xy(&x_ref, &y_ref);
    let mut worst: f64 = 0.0;
    for k in 0..x_ref.len() {
        let near_jump = jumps
            .iter()
            .any(|&j| (k as f64 - j as f64).abs() * dt < half_window);
        if !near_jump {
            worst = worst
                .max((tr.x.zmp[k] - x_ref[k]).abs())
                .max((tr.y.zmp[k] - y_ref[k]).abs());
        }
    }
    // The walk ends at rest above the final ZMP.
    let last = x_ref.len() - 1;
    assert!((tr.x.pos[last] - x_ref[last]).abs() < 1e-3);
    assert!(tr.y.pos[last].abs() < 1e-3);
    assert!(tr.x.vel[last].abs() < 1e-3 && tr.y.vel[last].abs() < 1e-3);
    worst
}

#[test]
fn oracle_kajita_hrp2_gains() {
    let ctrl = PreviewController::new(&PreviewParams::kajita_hrp2()).unwrap();
    let eps = 5e-5; // published values have 5 significant digits
    assert_relative_eq!(ctrl.gi(), 618.70, max_relative = eps);
    let gx = ctrl.gx();
    assert_relative_eq!(gx[0], 72719.4, max_relative = eps);
    assert_relative_eq!(gx[1], 21549.6, max_relative = eps);
    assert_relative_eq!(gx[2], 177.01, max_relative = eps);
    let gd = ctrl.gd();
    assert_eq!(gd.len(), 320);
    for (g, want) in gd.iter().zip([-618.70, -777.51, -952.26, -1082.28]) {
        assert_relative_eq!(*g, want, max_relative = eps);
    }
    // The preview gains stay negative and have died out by the horizon.
    assert!(gd.iter().all(|&g| g < 0.0));
    let peak = gd.iter().fold(0.0_f64, |m, g| m.max(g.abs()));
    assert!(gd[gd.len() - 1].abs() < 1e-2 * peak);
}

#[test]
fn hoap3_footstep_tracking_1ms() {
    // T = 1 ms, R = 1e-6: 2.70 mm worst case, reached ~20 ms after a step
    // enters the 0.75 s preview window (horizon truncation, not R).
    let err = tracking_error(0.001, 1e-6, 0.05);
    assert!(err < 3e-3, "worst ZMP tracking error {err} m");
}

#[test]
fn hoap3_footstep_tracking_5ms() {
    // T = 5 ms needs R = 1e-7 for 3 mm with ±0.05 s exclusion (2.68 mm);
    // with R = 1e-6 the error is 3.46 mm at 0.05–0.1 s from a jump and
    // 2.62 mm outside ±0.1 s.
    let err = tracking_error(0.005, 1e-7, 0.05);
    assert!(err < 3e-3, "worst ZMP tracking error {err} m");
    let err = tracking_error(0.005, 1e-6, 0.1);
    assert!(err < 3e-3, "worst ZMP tracking error {err} m");
}

#[test]
fn cart_table_identity_and_integration() {
    let dt = 0.005;
    let ctrl = hoap3(dt, 1e-6);
    let (x_ref, y_ref, _) = footstep_reference(dt);
    let tr = ctrl.run_xy(&x_ref, &y_ref);
    let zg = 0.32 / 9.81;
    for axis in [&tr.x, &tr.y] {
        assert_eq!(axis.len(), x_ref.len());
        assert_eq!(axis.dt, dt);
        for k in 0..axis.len() {
            let p = axis.pos[k] - zg * axis.acc[k];
            assert!((axis.zmp[k] - p).abs() <= 1e-12, "sample {k}");
        }
        // Exact jerk integration between samples.
        for k in 0..axis.len() - 1 {
            let (x, v, a, u) = (axis.pos[k], axis.vel[k], axis.acc[k], axis.jerk[k]);
            let x1 = x + v * dt + a * dt * dt / 2.0 + u * dt.powi(3) / 6.0;
            let v1 = v + a * dt + u * dt * dt / 2.0;
            let a1 = a + u * dt;
            assert!((axis.pos[k + 1] - x1).abs() <= 1e-12);
            assert!((axis.vel[k + 1] - v1).abs() <= 1e-12);
            assert!((axis.acc[k + 1] - a1).abs() <= 1e-12);
        }
    }
}

#[test]
fn dare_residual_is_small() {
    for ctrl in [
        PreviewController::new(&PreviewParams::kajita_hrp2()).unwrap(),
        hoap3(0.005, 1e-6),
        hoap3(0.001, 1e-6),
    ] {
        assert!(ctrl.dare_residual() < 1e-9, "{}", ctrl.dare_residual());
        // Independent evaluation from the exposed matrices.
        let (a, b, q) = ctrl.augmented();
        let p = ctrl.riccati_solution();
        let pb = p * b;
        let s = ctrl.params().r + b.dot(&pb);
        let atpb = a.transpose() * pb;
        let res = q + a.transpose() * p * a - atpb * atpb.transpose() / s - p;
        assert!(res.norm() / p.norm() < 1e-9);
        assert_relative_eq!(
            dare_residual(p, &a, &b, &q, ctrl.params().r),
            ctrl.dare_residual()
        );
    }
}

#[test]
fn gains_do_not_change_with_more_iterations() {
    for params in [
        PreviewParams::kajita_hrp2(),
        PreviewParams::new(0.005, 0.32, 0.75),
    ] {
        let base = PreviewController::new(&params).unwrap();
        let more = PreviewController::with_options(
            &params,
            &RiccatiOptions {
                extra_iter: 5000,
                ..RiccatiOptions::default()
            },
        )
        .unwrap();
        assert_eq!(more.riccati_iterations(), base.riccati_iterations() + 5000);
        let tol = 1e-10;
        assert_relative_eq!(base.gi(), more.gi(), max_relative = tol);
        for j in 0..3 {
            assert_relative_eq!(base.gx()[j], more.gx()[j], max_relative = tol);
        }
        let scale = base.gd()[0].abs();
        for (g0, g1) in base.gd().iter().zip(more.gd()) {
            assert!((g0 - g1).abs() <= tol * scale);
        }
        // A looser tolerance already gives the same gains to ~1e-9.
        let loose = PreviewController::with_options(
            &params,
            &RiccatiOptions {
                tol: 1e-12,
                ..RiccatiOptions::default()
            },
        )
        .unwrap();
        assert!(loose.riccati_iterations() < base.riccati_iterations());
        assert_relative_eq!(base.gi(), loose.gi(), max_relative = 1e-9);
    }
}

#[test]
fn stepper_matches_run() {
    let dt = 0.005;
    let ctrl = hoap3(dt, 1e-6);
    let (x_ref, _, _) = footstep_reference(dt);
    let x0 = Vector3::new(0.01, -0.02, 0.1);
    let tr = ctrl.run_from(x0, 0.0, &x_ref);
    let mut st = ctrl.stepper(x0, 0.0);
    for k in 0..x_ref.len() {
        assert_eq!(st.state(), Vector3::new(tr.pos[k], tr.vel[k], tr.acc[k]));
        assert_eq!(st.zmp(), tr.zmp[k]);
        let s = st.step(&x_ref[k..]);
        assert_eq!(s, tr.sample(k));
    }
    // `run` starts at rest above the first reference sample.
    let tr = ctrl.run(&x_ref);
    assert_eq!((tr.pos[0], tr.vel[0], tr.acc[0]), (x_ref[0], 0.0, 0.0));
}

#[test]
fn constant_reference_keeps_cart_at_rest() {
    let ctrl = hoap3(0.005, 1e-6);
    let p0 = 0.05;
    let tr = ctrl.run(&vec![p0; 1000]);
    for k in 0..tr.len() {
        assert!((tr.zmp[k] - p0).abs() < 1e-12, "sample {k}");
        assert!((tr.pos[k] - p0).abs() < 1e-12 && tr.jerk[k].abs() < 1e-9);
    }
    // The literal law with a zero error sum kicks the cart: the finite
    // horizon leaves G_x,pos + Σ G_d ≠ 0.
    let kicked = ctrl.run_from(Vector3::new(p0, 0.0, 0.0), 0.0, &vec![p0; 1000]);
    let worst = kicked
        .zmp
        .iter()
        .fold(0.0_f64, |m, p| m.max((p - p0).abs()));
    assert!(worst > 1e-3, "{worst}");
    // ... and the integral action removes the offset in the end.
    assert!((kicked.zmp[999] - p0).abs() < 1e-4);
}

#[test]
fn shifted_reference_gives_shifted_trajectory() {
    // Starting at rest (equilibrium error sum) makes `run` translation
    // invariant: run(p_ref + c) = run(p_ref) + c.
    let ctrl = hoap3(0.005, 1e-6);
    let (x_ref, _, _) = footstep_reference(0.005);
    let c = 0.3;
    let shifted: Vec<f64> = x_ref.iter().map(|p| p + c).collect();
    let (a, b) = (ctrl.run(&x_ref), ctrl.run(&shifted));
    for k in 0..a.len() {
        assert!((b.pos[k] - a.pos[k] - c).abs() < 1e-9, "sample {k}");
        assert!((b.zmp[k] - a.zmp[k] - c).abs() < 1e-9, "sample {k}");
        assert!((b.vel[k] - a.vel[k]).abs() < 1e-9);
    }
}
