//! The upper-body dance (`hoap3::dance`): the committed `data/dance.csv`, hand tracking by forward
//! kinematics of the CSV, joint limits, the effect of the null-space term, determinism, the
//! consistency of q, q̇, q̈, and the reachability and smoothness of the hand targets.
//!
//! With `RIGIDTREE_REGENERATE=1`, `committed_dance_csv_matches_generator` rewrites
//! `data/dance.csv` instead of comparing it.

#![allow(clippy::needless_range_loop)] // index loops read better in numerical checks

mod common;

use hoap3::dance::*;
use hoap3::models::{hoap3_upper, joint_order};
use hoap3::trajectory::JointTrajectory;
use spatial::{forward_kinematics, pose_of, Data, Model};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

fn csv_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/dance.csv")
}

fn model() -> &'static Model {
    static M: OnceLock<Model> = OnceLock::new();
    M.get_or_init(|| hoap3_upper().expect("hoap3_upper"))
}

/// The dance at the default parameters, once per test binary.
fn run() -> &'static DanceResult {
    static R: OnceLock<DanceResult> = OnceLock::new();
    R.get_or_init(|| dance(&DanceParams::default()).unwrap_or_else(|e| panic!("dance: {e}")))
}

/// The same dance with the null-space term off (k_l = 0), same start posture.
fn run_without_null_space() -> &'static DanceResult {
    static R: OnceLock<DanceResult> = OnceLock::new();
    R.get_or_init(|| {
        dance(&DanceParams {
            limit_gain_kl: 0.0,
            ..DanceParams::default()
        })
        .unwrap_or_else(|e| panic!("dance k_l = 0: {e}"))
    })
}

/// The generated CSV bytes (identical to `data/dance.csv` when the committed-file test passes).
fn csv_bytes() -> &'static Vec<u8> {
    static B: OnceLock<Vec<u8>> = OnceLock::new();
    B.get_or_init(|| generate_committed_csv().unwrap_or_else(|e| panic!("generator: {e}")))
}

/// The CSV parsed back: header and rows of numbers.
struct Csv {
    header: Vec<String>,
    rows: Vec<Vec<f64>>,
}

impl Csv {
    fn time(&self, k: usize) -> f64 {
        self.rows[k][0]
    }
    fn q(&self, k: usize) -> &[f64] {
        &self.rows[k][1..9]
    }
    fn qd(&self, k: usize) -> &[f64] {
        &self.rows[k][9..17]
    }
    fn qdd(&self, k: usize) -> &[f64] {
        &self.rows[k][17..25]
    }
}

fn csv() -> &'static Csv {
    static C: OnceLock<Csv> = OnceLock::new();
    C.get_or_init(|| {
        let text = std::str::from_utf8(csv_bytes()).expect("UTF-8");
        let mut lines = text.lines();
        let header: Vec<String> = lines
            .next()
            .expect("header")
            .split(',')
            .map(String::from)
            .collect();
        let rows: Vec<Vec<f64>> = lines
            .enumerate()
            .map(|(i, l)| {
                l.split(',')
                    .map(|f| {
                        f.parse::<f64>()
                            .unwrap_or_else(|e| panic!("line {}: {f:?}: {e}", i + 2))
                    })
                    .collect()
            })
            .collect();
        Csv { header, rows }
    })
}

fn hand_positions(model: &Model, data: &mut Data, q: &[f64]) -> [[f64; 3]; 2] {
    forward_kinematics(model, data, q);
    ["R_HAND", "L_HAND"].map(|name| {
        let t = pose_of(model, data, model.locate(name).expect(name)).translation;
        [t[0], t[1], t[2]]
    })
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

// ---------------------------------------------------------------------------------------------
// Committed file and format
// ---------------------------------------------------------------------------------------------

#[test]
fn committed_dance_csv_matches_generator() {
    let bytes = csv_bytes();
    common::compare_or_regenerate(&csv_path(), bytes);
    assert!(
        bytes.len() < 3_000_000,
        "dance.csv is {} bytes",
        bytes.len()
    );
}

#[test]
fn csv_layout_time_grid_and_joint_order() {
    let c = csv();
    let names = joint_order(model());
    let mut expected = vec!["time".to_string()];
    for prefix in ["q", "qd", "qdd"] {
        expected.extend(names.iter().map(|n| format!("{prefix}:{n}")));
    }
    assert_eq!(c.header, expected);
    assert_eq!(
        &names[..4],
        &hoap3::models::RIGHT_ARM.map(String::from)[..],
        "right arm first"
    );
    assert_eq!(&names[4..], &hoap3::models::LEFT_ARM.map(String::from)[..]);
    let rate = DanceParams::default().rate_hz;
    assert_eq!(rate, 100.0);
    let expected_rows = (dance_duration() * rate).round() as usize + 1;
    assert_eq!(c.rows.len(), expected_rows);
    for (k, row) in c.rows.iter().enumerate() {
        assert_eq!(row.len(), 25);
        assert_eq!(row[0], k as f64 / rate, "time of row {k}");
    }
    assert_eq!(c.time(c.rows.len() - 1), dance_duration());
    println!(
        "{} rows, t = 0 … {} s at {rate} Hz",
        c.rows.len(),
        dance_duration()
    );
}

// ---------------------------------------------------------------------------------------------
// Tracking, limits, null space
// ---------------------------------------------------------------------------------------------

#[test]
fn hand_tracking_error_below_1mm() {
    // Targets rebuilt from the public pieces: hands at the rest posture → keyframes → splines.
    let m = model();
    let mut data = Data::new(m);
    let rest = hand_positions(m, &mut data, &REST_POSTURE);
    let curves = TargetCurves::new(&keyframes(HandPair {
        right: rest[0],
        left: rest[1],
    }));
    let c = csv();
    let mut worst = [(0.0f64, 0.0f64); 2];
    let mut sum = [0.0; 2];
    for k in 0..c.rows.len() {
        let t = c.time(k);
        let target = curves.eval(t);
        assert_eq!(target, run().targets[k], "targets of the result at t = {t}");
        let hands = hand_positions(m, &mut data, c.q(k));
        for s in 0..2 {
            let e = dist(hands[s], target.position[s]);
            sum[s] += e;
            if e > worst[s].0 {
                worst[s] = (e, t);
            }
        }
    }
    for (s, name) in ["right", "left"].iter().enumerate() {
        println!(
            "{name} hand: max tracking error {:.3e} m at t = {} s, mean {:.3e} m",
            worst[s].0,
            worst[s].1,
            sum[s] / c.rows.len() as f64
        );
        assert!(worst[s].0 < 1e-3, "{name} hand error {} m", worst[s].0);
    }
    // The result's own diagnostic agrees with the CSV.
    let max = worst[0].0.max(worst[1].0);
    assert!((run().max_tracking_error - max).abs() < 1e-12);
    // In fact far below 1 mm: the second-order step leaves ≈ 0.04 mm.
    assert!(max < 1e-4, "max tracking error {max} m");
}

#[test]
fn every_joint_within_its_limits_and_velocity_limit() {
    let m = model();
    let c = csv();
    let names = joint_order(m);
    for j in 0..8 {
        let body = &m.bodies()[m.joint_index(&names[j]).unwrap()];
        let [lo, hi] = body.limits.position.unwrap();
        let vmax = body.limits.velocity.unwrap();
        let (mut qmin, mut qmax, mut vpeak, mut apeak) =
            (f64::INFINITY, f64::NEG_INFINITY, 0.0f64, 0.0f64);
        for k in 0..c.rows.len() {
            let q = c.q(k)[j];
            qmin = qmin.min(q);
            qmax = qmax.max(q);
            vpeak = vpeak.max(c.qd(k)[j].abs());
            apeak = apeak.max(c.qdd(k)[j].abs());
        }
        println!(
            "{:20} q {:7.2}…{:7.2}° (limits {:7.2}…{:7.2}°), margin {:.3}, peak |q̇| {:.2} rad/s, \
             peak |q̈| {:.1} rad/s²",
            names[j],
            qmin.to_degrees(),
            qmax.to_degrees(),
            lo.to_degrees(),
            hi.to_degrees(),
            run().limits.joint_min_margin[j],
            vpeak,
            apeak
        );
        assert!(qmin >= lo && qmax <= hi, "{} leaves its limits", names[j]);
        assert!(vpeak < vmax, "{} exceeds its velocity limit", names[j]);
    }
    assert!(run().limits.within_limits);
    assert!(run().limits.min_margin > 0.04);
}

#[test]
fn null_space_term_keeps_joints_further_from_limits() {
    let with = &run().limits;
    let without = &run_without_null_space().limits;
    let show = |name: &str, l: &LimitMetrics| {
        println!(
            "{name}: min normalised margin {:.4} ({} at t = {} s), mean cost Σ((q−q̄)/range)² = \
             {:.4}, within limits: {}",
            l.min_margin, l.min_margin_joint, l.min_margin_time, l.mean_cost, l.within_limits
        );
        println!(
            "    per joint: {:?}",
            l.joint_min_margin
                .iter()
                .map(|m| (m * 1e4).round() / 1e4)
                .collect::<Vec<_>>()
        );
    };
    show(
        &format!("k_l = {}", DanceParams::default().limit_gain_kl),
        with,
    );
    show("k_l = 0", without);
    // Same start posture, same hands (both track to < 0.1 mm), different elbows.
    assert_eq!(run().start_posture, run_without_null_space().start_posture);
    assert!(run_without_null_space().max_tracking_error < 1e-4);
    assert!(with.within_limits);
    assert!(
        !without.within_limits,
        "without the null-space term the dance leaves the limits"
    );
    assert!(with.min_margin > without.min_margin + 0.05);
    assert!(with.mean_cost < without.mean_cost - 0.01);
    // The shoulder rolls (SAA), the joints that come closest, all gain margin.
    for j in [1, 5] {
        assert!(with.joint_min_margin[j] > without.joint_min_margin[j] + 0.03);
    }
}

#[test]
fn dance_is_deterministic() {
    let a = dance(&DanceParams::default()).unwrap();
    let b = dance(&DanceParams::default()).unwrap();
    assert_eq!(&a, run());
    assert_eq!(a, b);
    assert_eq!(&a.trajectory.to_csv_bytes(), csv_bytes());
}

// ---------------------------------------------------------------------------------------------
// q, q̇, q̈ consistency
// ---------------------------------------------------------------------------------------------

/// Whether sample time `t` is on a keyframe knot (where the cubic targets' jerk jumps).
fn on_knot(t: f64) -> bool {
    let x = t / KNOT_INTERVAL;
    (x - x.round()).abs() < 1e-9
}

/// Differences of a trajectory against its own q̇ and q̈ (rad/s, rad/s²): central difference of
/// q vs q̇; central difference of q̇ vs q̈ off and on the knots; second difference of q vs q̈;
/// the trapezoid rule `q̇_{k+1} − q̇_k` vs `h (q̈_k + q̈_{k+1})/2`.
struct Consistency {
    dq: f64,
    dqd_off_knots: f64,
    dqd_on_knots: f64,
    d2q: f64,
    trapezoid: f64,
    peak_qd: f64,
    peak_qdd: f64,
}

fn consistency(t: &JointTrajectory, h: f64) -> Consistency {
    let n = t.len();
    let mut c = Consistency {
        dq: 0.0,
        dqd_off_knots: 0.0,
        dqd_on_knots: 0.0,
        d2q: 0.0,
        trapezoid: 0.0,
        peak_qd: 0.0,
        peak_qdd: 0.0,
    };
    for k in 0..n {
        for j in 0..8 {
            c.peak_qd = c.peak_qd.max(t.qd[k][j].abs());
            c.peak_qdd = c.peak_qdd.max(t.qdd[k][j].abs());
            if k + 1 < n {
                let trap = t.qd[k + 1][j] - t.qd[k][j] - 0.5 * h * (t.qdd[k][j] + t.qdd[k + 1][j]);
                c.trapezoid = c.trapezoid.max(trap.abs());
            }
            if k == 0 || k + 1 == n {
                continue;
            }
            let v = (t.q[k + 1][j] - t.q[k - 1][j]) / (2.0 * h);
            c.dq = c.dq.max((v - t.qd[k][j]).abs());
            let a = ((t.qd[k + 1][j] - t.qd[k - 1][j]) / (2.0 * h) - t.qdd[k][j]).abs();
            if on_knot(t.time[k]) {
                c.dqd_on_knots = c.dqd_on_knots.max(a);
            } else {
                c.dqd_off_knots = c.dqd_off_knots.max(a);
            }
            let a2 = (t.q[k + 1][j] - 2.0 * t.q[k][j] + t.q[k - 1][j]) / (h * h);
            c.d2q = c.d2q.max((a2 - t.qdd[k][j]).abs());
        }
    }
    c
}

#[test]
fn velocities_and_accelerations_consistent_with_positions() {
    let c = csv();
    let h = 1.0 / DanceParams::default().rate_hz;
    let n = c.rows.len();
    // The CSV read back as a trajectory.
    let t = JointTrajectory {
        time: (0..n).map(|k| c.time(k)).collect(),
        joint_names: joint_order(model()),
        q: (0..n).map(|k| c.q(k).to_vec()).collect(),
        qd: (0..n).map(|k| c.qd(k).to_vec()).collect(),
        qdd: (0..n).map(|k| c.qdd(k).to_vec()).collect(),
        root: None,
    };
    // 1. The integrator's step, exactly as written: q_{k+1} = q_k + h q̇_k + h²/2 q̈_k.
    let mut step = 0.0f64;
    for k in 0..n - 1 {
        for j in 0..8 {
            let predicted = t.q[k][j] + h * t.qd[k][j] + 0.5 * h * h * t.qdd[k][j];
            step = step.max((t.q[k + 1][j] - predicted).abs());
        }
    }
    // 2. Finite differences.
    let s = consistency(&t, h);
    let pct = |x: f64, peak: f64| 100.0 * x / peak;
    println!(
        "peaks |q̇| {:.3} rad/s, |q̈| {:.2} rad/s²; Taylor-step residual {step:.1e} rad\n\
         |Δq/2h − q̇|      ≤ {:.2e} rad/s   ({:.3}% of peak |q̇|)\n\
         |Δ²q/h² − q̈|     ≤ {:.2e} rad/s²  ({:.3}% of peak |q̈|)\n\
         |Δq̇/2h − q̈|     ≤ {:.2e} rad/s²  ({:.3}%) off the knots, {:.2e} ({:.2}%) on them\n\
         trapezoid q̇ − ∫q̈ ≤ {:.2e} rad/s   ({:.3}% of h · peak |q̈|)",
        s.peak_qd,
        s.peak_qdd,
        s.dq,
        pct(s.dq, s.peak_qd),
        s.d2q,
        pct(s.d2q, s.peak_qdd),
        s.dqd_off_knots,
        pct(s.dqd_off_knots, s.peak_qdd),
        s.dqd_on_knots,
        pct(s.dqd_on_knots, s.peak_qdd),
        s.trapezoid,
        pct(s.trapezoid, h * s.peak_qdd),
    );
    assert!(step < 1e-14, "Taylor step residual {step}");
    assert!(s.dq < 1e-3 * s.peak_qd);
    assert!(s.d2q < 0.01 * s.peak_qdd);
    assert!(s.dqd_off_knots < 0.01 * s.peak_qdd);
    // On a knot the targets' jerk jumps (cubic splines): the central difference straddles the
    // jump and differs from q̈ by up to h · Δq⃛ / 4.
    assert!(s.dqd_on_knots < 0.1 * s.peak_qdd);
    assert!(s.trapezoid < 0.01 * h * s.peak_qdd);
}

#[test]
fn analytic_acceleration_is_the_derivative_of_the_ik_law() {
    // At 1 kHz the differences shrink as h² off the knots (smooth pieces) and as h on them (the
    // targets' jerk jumps): q̈ is the exact derivative of the velocity field, not an O(h)
    // approximation of it.
    let fine = dance(&DanceParams {
        rate_hz: 1000.0,
        ..DanceParams::default()
    })
    .unwrap();
    let coarse = consistency(&run().trajectory, 0.01);
    let s = consistency(&fine.trajectory, 0.001);
    println!(
        "|Δq̇/2h − q̈| off the knots: {:.2e} (100 Hz) → {:.2e} rad/s² (1 kHz); on the knots: {:.2e} → \
         {:.2e}; max tracking error {:.2e} → {:.2e} m",
        coarse.dqd_off_knots,
        s.dqd_off_knots,
        coarse.dqd_on_knots,
        s.dqd_on_knots,
        run().max_tracking_error,
        fine.max_tracking_error
    );
    assert!(s.dqd_off_knots < coarse.dqd_off_knots / 50.0);
    assert!(s.dqd_on_knots < coarse.dqd_on_knots / 5.0);
    assert!(fine.max_tracking_error < run().max_tracking_error / 50.0);
}

// ---------------------------------------------------------------------------------------------
// Start posture, targets, workspace
// ---------------------------------------------------------------------------------------------

#[test]
fn start_posture_is_consistent_with_the_first_target_and_at_rest() {
    let r = run();
    let m = model();
    let mut data = Data::new(m);
    let start = hand_positions(m, &mut data, &r.start_posture);
    let rest = hand_positions(m, &mut data, &REST_POSTURE);
    for s in 0..2 {
        assert!(dist(start[s], r.targets[0].position[s]) < 1e-12);
        assert!(dist(rest[s], r.targets[0].position[s]) < 1e-15);
        assert_eq!(r.targets[0].velocity[s], [0.0; 3]);
    }
    assert_eq!(r.trajectory.q[0], r.start_posture);
    let moved = (0..8)
        .map(|j| (r.start_posture[j] - REST_POSTURE[j]).abs())
        .fold(0.0, f64::max);
    let qd0 = r.trajectory.qd[0]
        .iter()
        .fold(0.0f64, |a, v| a.max(v.abs()));
    println!(
        "start posture {:?} (settled in {} steps, ≤ {:.4} rad from the rest posture), |q̇(0)| ≤ {qd0:.1e}",
        r.start_posture, r.settle_steps, moved
    );
    assert!(moved < 0.05);
    assert!(qd0 < 1e-9);
    // The last sample is nearly at rest: the targets are still for the last 1.5 s and the
    // null-space motion decays (time constant ≈ 0.6 s).
    let last = r.trajectory.qd.last().unwrap();
    let qd_end = last.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    println!("|q̇(end)| ≤ {qd_end:.2e} rad/s");
    assert!(qd_end < 0.01, "{last:?}");
}

#[test]
fn workspace_constants_match_the_model() {
    let m = model();
    let mut data = Data::new(m);
    forward_kinematics(m, &mut data, &REST_POSTURE);
    for (side, arm) in [hoap3::models::RIGHT_ARM, hoap3::models::LEFT_ARM]
        .iter()
        .enumerate()
    {
        let sfe = m.joint_index(arm[0]).unwrap();
        let shr = m.joint_index(arm[2]).unwrap();
        let eb = m.joint_index(arm[3]).unwrap();
        let o = data.body_poses()[sfe].translation;
        assert!(dist([o[0], o[1], o[2]], shoulder(side)) < 1e-12);
        let e = data.body_poses()[eb].translation;
        assert!((dist([e[0], e[1], e[2]], shoulder(side)) - UPPER_ARM).abs() < 1e-12);
        // The SHR axis passes through the shoulder centre (spherical shoulder).
        let axis = data.body_poses()[shr].rotation * m.bodies()[shr].joint.axis();
        let r = data.body_poses()[shr].translation - o;
        assert!(axis.cross(&r).norm() < 1e-12);
        // Reach shell: elbow straight and at its flexion limit.
        for (elbow, radius) in [(0.0, reach_max()), (ELBOW_FLEXION_LIMIT, reach_min())] {
            let mut q = REST_POSTURE;
            q[eb] = elbow;
            let hands = hand_positions(m, &mut data, &q);
            assert!((dist(hands[side], shoulder(side)) - radius).abs() < 1e-12);
        }
        assert_eq!(
            m.bodies()[eb].limits.position.unwrap()[0],
            ELBOW_FLEXION_LIMIT
        );
    }
    println!(
        "reach shell {:.4} … {:.4} m; right hand y ≤ {:.4} m",
        reach_min(),
        reach_max(),
        inward_reach_limit()
    );
}

#[test]
fn hand_targets_are_reachable_c2_and_start_and_end_at_rest() {
    let r = run();
    let mut d_range = [f64::INFINITY, 0.0f64];
    let (mut vpeak, mut apeak) = (0.0f64, 0.0f64);
    for (k, t) in r.targets.iter().enumerate() {
        for s in 0..2 {
            if let Err(e) = check_target(s, t.position[s]) {
                panic!("target {s} at t = {}: {e}", k as f64 / 100.0);
            }
            let d = dist(t.position[s], shoulder(s));
            d_range = [d_range[0].min(d), d_range[1].max(d)];
            vpeak = vpeak.max(dist(t.velocity[s], [0.0; 3]));
            apeak = apeak.max(dist(t.acceleration[s], [0.0; 3]));
        }
    }
    println!(
        "shoulder–hand distance {:.4} … {:.4} m (shell {:.4} … {:.4}); peak hand speed {:.3} m/s, \
         acceleration {:.2} m/s²",
        d_range[0],
        d_range[1],
        reach_min(),
        reach_max(),
        vpeak,
        apeak
    );
    // Through every keyframe, C² at every knot, zero velocity at both ends.
    let curves = TargetCurves::new(&r.keyframes);
    let eps = 1e-7;
    for (j, key) in r.keyframes.iter().enumerate() {
        let tk = j as f64 * KNOT_INTERVAL;
        let at = curves.eval(tk);
        for s in 0..2 {
            assert!(dist(at.position[s], key.hand(s)) < 1e-14, "key {j}");
        }
        if j == 0 || j + 1 == r.keyframes.len() {
            for s in 0..2 {
                assert_eq!(at.velocity[s], [0.0; 3]);
            }
            continue;
        }
        let (a, b) = (curves.eval(tk - eps), curves.eval(tk + eps));
        for s in 0..2 {
            assert!(dist(a.position[s], b.position[s]) < 2.0 * vpeak * eps + 1e-12);
            assert!(dist(a.velocity[s], b.velocity[s]) < 2.0 * apeak * eps + 1e-9);
            assert!(
                dist(a.acceleration[s], b.acceleration[s]) < 1e-4,
                "C² at key {j}"
            );
        }
    }
    assert_eq!(r.targets.len(), r.trajectory.len());
}

#[test]
fn clamped_spline_interpolates_and_converges() {
    // y = 1 − cos(2π t/T) has zero slope at both ends; the clamped spline through its values
    // converges as h⁴ (value) and h² (second derivative).
    let f = |t: f64| [1.0 - (t * std::f64::consts::PI).cos(), 0.0, 0.0];
    let mut errors = Vec::new();
    for n in [8usize, 16, 32] {
        let h = 2.0 / n as f64;
        let y: Vec<f64> = (0..=n).map(|i| f(i as f64 * h)[0]).collect();
        let s = ClampedSpline::new(h, &y);
        assert_eq!(s.end(), 2.0);
        let (mut ev, mut ea) = (0.0f64, 0.0f64);
        for i in 0..=400 {
            let t = i as f64 * 0.005;
            let [v, _, a] = s.eval(t);
            let pi = std::f64::consts::PI;
            ev = ev.max((v - f(t)[0]).abs());
            ea = ea.max((a - pi * pi * (t * pi).cos()).abs());
        }
        for i in 0..=n {
            assert!((s.eval(i as f64 * h)[0] - y[i]).abs() < 1e-15);
        }
        assert_eq!(s.eval(0.0)[1], 0.0);
        assert_eq!(s.eval(2.0)[1], 0.0);
        errors.push((ev, ea));
    }
    println!("clamped spline errors (value, q̈) at h = 1/4, 1/8, 1/16: {errors:?}");
    assert!(errors[2].0 < errors[1].0 / 12.0 && errors[1].0 < errors[0].0 / 12.0);
    assert!(errors[2].1 < errors[1].1 / 3.0);
}

#[test]
fn twelve_primitives_documented_and_keyed() {
    let p = primitives();
    assert_eq!(p.len(), 12);
    let mut names: Vec<&str> = p.iter().map(|x| x.name).collect();
    names.sort();
    names.dedup();
    assert_eq!(names.len(), 12, "unique names");
    let total: f64 = p.iter().map(|x| x.duration()).sum();
    assert_eq!(total, dance_duration());
    assert!((30.0..=60.0).contains(&total));
    let keys = &run().keyframes;
    assert_eq!(keys.len(), 1 + p.iter().map(|x| x.knots).sum::<usize>());
    // The dance returns to the rest pose.
    assert_eq!(keys.last(), keys.first());
    let mut t = 0.0;
    println!("| # | primitive | start (s) | duration (s) | what the hands do |");
    for (i, x) in p.iter().enumerate() {
        assert!(!x.description.is_empty() && x.knots > 0);
        println!(
            "| {} | {} | {:.2} | {:.2} | {} |",
            i + 1,
            x.name,
            t,
            x.duration(),
            x.description
        );
        t += x.duration();
    }
}

#[test]
fn bad_parameters_are_rejected() {
    let bad = [
        DanceParams {
            rate_hz: 0.0,
            ..DanceParams::default()
        },
        DanceParams {
            gain_k: -1.0,
            ..DanceParams::default()
        },
        DanceParams {
            gain_k: 250.0, // h K = 2.5: the step would be unstable
            ..DanceParams::default()
        },
        DanceParams {
            limit_gain_kl: -1.0,
            ..DanceParams::default()
        },
        DanceParams {
            damping: f64::NAN,
            ..DanceParams::default()
        },
    ];
    for p in bad {
        match dance(&p) {
            Err(DanceError::BadParameter(what)) => println!("rejected: {what}"),
            other => panic!("{p:?} gave {:?}", other.map(|r| r.max_tracking_error)),
        }
    }
}

#[test]
fn damped_pseudo_inverse_still_tracks() {
    // λ = 1 mm of damping (σ_min over the dance is ≈ 37 mm): tracking degrades only slightly.
    let r = dance(&DanceParams {
        damping: 1e-3,
        ..DanceParams::default()
    })
    .unwrap();
    println!(
        "λ = 1 mm: max tracking error {:.3e} m (λ = 0: {:.3e}); σ_min = {:.4} m",
        r.max_tracking_error,
        run().max_tracking_error,
        run().min_singular_value
    );
    assert!(r.max_tracking_error < 1e-3);
    assert!(run().min_singular_value > 0.02);
    let _: &JointTrajectory = &r.trajectory;
}
