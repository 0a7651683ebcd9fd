//! The SIMD lane path of `spatial::batch` against a loop of single scalar calls: random trees
//! (1–40 bodies, revolute and prismatic, general and aligned axes), trees with quarter-turn
//! placements (the CRBA's fast path with every axis, sign and kind of offset) and the humanoid,
//! every batch function, both lane widths, batch sizes that leave tails, and singular samples
//! in a lane.
//!
//! - τ (RNEA), C, G and q̈ by the ABA: **bit for bit**. The lane kernels perform the scalar
//!   operations in the scalar order without FMA, and share the scalar path's sin/cos.
//! - H (CRBA): normwise, `‖H_a − H_b‖max ≤ 1e−13 ‖H_b‖max` per sample (a = lanes, b = the
//!   scalar reference). The lanes use the scalar CRBA's formulation (canonical body frames,
//!   world coordinates) but with FMAs, so they round differently; the world-frame
//!   intermediate values are of size m·|p|² with |p| the distance from the root (≫ ‖H‖).
//! - q̈ by CRBA + LᵀDL (its C by the fused RNEA, which is faster): the normwise backward error
//!   that the difference leaves in the scalar equation `H q̈ = τ − C`,
//!   `‖H (q̈_a − q̈_b)‖∞ / (‖H‖∞ ‖q̈_b‖∞ + ‖τ‖∞ + ‖C‖∞) ≤ 1e−13`, and the forward difference that
//!   it allows, `‖q̈_a − q̈_b‖∞ ≤ 1e−13 κ∞(H) (‖q̈_b‖∞ + (‖τ‖∞ + ‖C‖∞) / ‖H‖∞)`.
//! - The RNEA derivatives `[∂τ/∂q, ∂τ/∂q̇, H]`: every entry within `1e−13` of the sample's
//!   largest entry; the ABA derivatives `[∂q̈/∂q, ∂q̈/∂q̇, H⁻¹]` within `1e−13 κ∞(H)` of it (the
//!   lanes differ from the per-call files in FMAs and summation order only). Measured over 120
//!   random and 20 quarter-turn trees and the humanoid: 3.8e−15 and 8.3e−16 κ∞(H).
//!
//! Measured over 96,000 random samples (3,000 random trees of 1–30 bodies with random options
//! and 3,000 [`common::quarter_turn_tree`]s, 16 states each, the inputs of [`inputs`], 8 lanes): H
//! 2.9e−15 = 13 ε, FD backward 9.3e−15 = 42 ε, FD forward 42 ε of its scale (the body-frame
//! lane CRBA before it: the same within 1 ε). Earlier, over 640,000 random samples, τ, C, G and
//! the ABA bit for bit throughout.
//!
//! The backend is an argument of every batch call. Where the CPU cannot run the lane backends
//! (not x86-64, or no AVX2 + FMA) the lane comparisons are skipped loudly (a `SKIPPED` line
//! naming the reason) and only the scalar backend is compared; with `RIGIDTREE_REQUIRE_LANES=1`
//! they fail instead. `backends_under_test` prints which backends ran (`--nocapture`).
mod common;
use spatial::batch::Backend;
use spatial::batch::{self, BatchError, ForwardMethod};
use spatial::model::{BodySpec, Joint, JointLimits, ModelBuilder};
use spatial::random::{humanoid_tree, random_tree, Rng, TreeOptions};
use spatial::{
    aba, crba, forward_dynamics_crba, gravity_torques, nonlinear_effects, rnea, Data,
    DynamicsError, Inertia, Model, Transform,
};

/// The lane backends this CPU runs, with their widths: both, or none (then a loud `SKIPPED`
/// line for `test`, or a failure with `RIGIDTREE_REQUIRE_LANES=1`).
fn lane_backends(test: &str) -> Vec<(Backend, usize)> {
    if Backend::Lanes8.resolve() == Backend::Lanes8 {
        return WIDTHS.to_vec();
    }
    let reason = "this CPU cannot run the SIMD lane backends (they need x86-64 with AVX2 and FMA)";
    assert!(
        std::env::var_os("RIGIDTREE_REQUIRE_LANES").is_none(),
        "{test}: {reason}, and RIGIDTREE_REQUIRE_LANES is set"
    );
    eprintln!("SKIPPED {test} (lane backends): {reason}; only the scalar backend is compared");
    Vec::new()
}

#[test]
fn backends_under_test() {
    let lanes = lane_backends("backends_under_test");
    let names: Vec<&str> = lanes.iter().map(|(b, _)| b.name()).collect();
    eprintln!(
        "tests/simd.rs compares these batch backends with the scalar loop: scalar{}{}",
        if names.is_empty() { "" } else { ", " },
        names.join(", ")
    );
    eprintln!("Backend::Auto runs as: {}", Backend::Auto.resolve().name());
    assert_ne!(Backend::Auto.resolve(), Backend::Auto);
    assert_eq!(Backend::Scalar.resolve(), Backend::Scalar);
}

/// Normwise bound of H and of the CRBA forward dynamics (see the module documentation).
const TOL: f64 = 1e-13;
const WIDTHS: [(Backend, usize); 2] = [(Backend::Lanes4, 4), (Backend::Lanes8, 8)];

/// Max over samples of `max |a − b| / max |b|` (rows `width` wide; 0 where both are 0).
fn max_rel(a: &[f64], b: &[f64], width: usize) -> f64 {
    assert_eq!(a.len(), b.len());
    a.chunks(width)
        .zip(b.chunks(width))
        .map(|(x, y)| {
            let scale = max_abs(y);
            let diff = x
                .iter()
                .zip(y)
                .fold(0.0f64, |m, (p, q)| m.max((p - q).abs()));
            if diff == 0.0 {
                0.0
            } else {
                diff / scale
            }
        })
        .fold(0.0, f64::max)
}

/// The number of values whose bits differ (NaN = NaN).
fn bits_differ(a: &[f64], b: &[f64]) -> usize {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .filter(|(x, y)| !(x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan())))
        .count()
}

/// Max over samples of `‖a − b‖∞ / (κ∞(H) (‖b‖∞ + (‖τ‖∞ + ‖C‖∞) / ‖H‖∞))` with the scalar H
/// (row-major per sample), C and the input τ: the forward error that a backward error (as in
/// [`max_residual`]) allows, `‖Δq̈‖ ≤ ‖H⁻¹‖ ‖H Δq̈‖`.
fn max_forward(a: &[f64], b: &[f64], h: &[f64], c: &[f64], tau: &[f64], n: usize) -> f64 {
    let mut worst = 0.0f64;
    for k in 0..a.len() / n {
        let r = k * n..(k + 1) * n;
        let hk = nalgebra::DMatrix::from_row_slice(n, n, &h[k * n * n..(k + 1) * n * n]);
        let norm = |m: &nalgebra::DMatrix<f64>| {
            m.row_iter().map(|row| row.abs().sum()).fold(0.0, f64::max)
        };
        let norm_h = norm(&hk);
        let kappa = norm_h * norm(&hk.clone().try_inverse().expect("regular H"));
        let diff = a[r.clone()]
            .iter()
            .zip(&b[r.clone()])
            .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
        let scale = max_abs(&b[r.clone()]) + (max_abs(&tau[r.clone()]) + max_abs(&c[r])) / norm_h;
        if diff > 0.0 {
            worst = worst.max(diff / (kappa * scale));
        }
    }
    worst
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

/// Max over samples of the backward error of the accelerations `a` against the scalar `b`:
/// `‖H (a − b)‖∞ / (‖H‖∞ ‖b‖∞ + ‖τ‖∞ + ‖C‖∞)` with the scalar H (row-major n × n per sample),
/// C and the input τ.
fn max_residual(a: &[f64], b: &[f64], h: &[f64], c: &[f64], tau: &[f64], n: usize) -> f64 {
    let mut worst = 0.0f64;
    for k in 0..a.len() / n {
        let r = k * n..(k + 1) * n;
        let hk = &h[k * n * n..(k + 1) * n * n];
        let (ak, bk) = (&a[r.clone()], &b[r.clone()]);
        let mut res = 0.0f64;
        let mut norm_h = 0.0f64;
        for i in 0..n {
            let row = &hk[i * n..(i + 1) * n];
            let dot: f64 = row
                .iter()
                .zip(ak.iter().zip(bk))
                .map(|(h, (x, y))| h * (x - y))
                .sum();
            res = res.max(dot.abs());
            norm_h = norm_h.max(row.iter().map(|x| x.abs()).sum());
        }
        let scale = norm_h * max_abs(bk) + max_abs(&tau[r.clone()]) + max_abs(&c[r]);
        if res > 0.0 {
            worst = worst.max(res / scale);
        }
    }
    worst
}

/// Every batch output for one set of inputs.
#[derive(Debug)]
struct Outputs {
    tau: Vec<f64>,
    nle: Vec<f64>,
    grav: Vec<f64>,
    h: Vec<f64>,
    fd_aba: Vec<f64>,
    fd_crba: Vec<f64>,
}

fn batch_outputs(
    model: &Model,
    backend: Backend,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    tau_in: &[f64],
) -> Outputs {
    let n = model.dof();
    let s = q.len() / n;
    let mut o = Outputs {
        tau: vec![0.0; s * n],
        nle: vec![0.0; s * n],
        grav: vec![0.0; s * n],
        h: vec![0.0; s * n * n],
        fd_aba: vec![0.0; s * n],
        fd_crba: vec![0.0; s * n],
    };
    batch::inverse_dynamics_batch(model, backend, q, qd, qdd, &mut o.tau);
    batch::nonlinear_effects_batch(model, backend, q, qd, &mut o.nle);
    batch::gravity_torques_batch(model, backend, q, &mut o.grav);
    batch::mass_matrix_batch(model, backend, q, &mut o.h);
    batch::forward_dynamics_batch(
        model,
        backend,
        ForwardMethod::Aba,
        q,
        qd,
        tau_in,
        &mut o.fd_aba,
    )
    .unwrap();
    batch::forward_dynamics_batch(
        model,
        backend,
        ForwardMethod::Crba,
        q,
        qd,
        tau_in,
        &mut o.fd_crba,
    )
    .unwrap();
    o
}

/// The same quantities by single scalar calls.
fn loop_outputs(model: &Model, q: &[f64], qd: &[f64], qdd: &[f64], tau_in: &[f64]) -> Outputs {
    let n = model.dof();
    let mut d = Data::new(model);
    let mut o = Outputs {
        tau: vec![],
        nle: vec![],
        grav: vec![],
        h: vec![],
        fd_aba: vec![],
        fd_crba: vec![],
    };
    for k in 0..q.len() / n {
        let r = k * n..(k + 1) * n;
        let (q, qd, qdd, t) = (&q[r.clone()], &qd[r.clone()], &qdd[r.clone()], &tau_in[r]);
        o.tau
            .extend_from_slice(rnea(model, &mut d, q, qd, qdd, None));
        o.nle
            .extend_from_slice(nonlinear_effects(model, &mut d, q, qd, None));
        o.grav.extend_from_slice(gravity_torques(model, &mut d, q));
        o.h.extend_from_slice(crba(model, &mut d, q).as_slice());
        o.fd_aba
            .extend_from_slice(aba(model, &mut d, q, qd, t, None).unwrap());
        o.fd_crba
            .extend_from_slice(forward_dynamics_crba(model, &mut d, q, qd, t, None).unwrap());
    }
    o
}

/// The number of values of each bit-exact output of `a` that differ from the scalar `b`.
fn exact_differences(a: &Outputs, b: &Outputs) -> [(&'static str, usize); 4] {
    [
        ("rnea", bits_differ(&a.tau, &b.tau)),
        ("nonlinear_effects", bits_differ(&a.nle, &b.nle)),
        ("gravity_torques", bits_differ(&a.grav, &b.grav)),
        ("fd_aba", bits_differ(&a.fd_aba, &b.fd_aba)),
    ]
}

/// The normwise differences of the other outputs (see the module documentation), `(name,
/// value)`; `tau` is the input of the forward dynamics.
fn differences(a: &Outputs, b: &Outputs, tau: &[f64], n: usize) -> [(&'static str, f64); 3] {
    [
        ("mass_matrix", max_rel(&a.h, &b.h, n * n)),
        (
            "fd_crba backward",
            max_residual(&a.fd_crba, &b.fd_crba, &b.h, &b.nle, tau, n),
        ),
        (
            "fd_crba forward / cond",
            max_forward(&a.fd_crba, &b.fd_crba, &b.h, &b.nle, tau, n),
        ),
    ]
}

/// Random inputs for `samples` states; τ = RNEA(q, q̇, q̈) so that q̈ stays moderate.
fn inputs(model: &Model, samples: usize, seed: u64) -> [Vec<f64>; 4] {
    let n = model.dof();
    let mut rng = Rng::new(seed);
    let q = rng.vec(samples * n, 3.0);
    let qd = rng.vec(samples * n, 1.0);
    let qdd = rng.vec(samples * n, 1.0);
    let mut tau = vec![0.0; samples * n];
    let mut d = Data::new(model);
    for k in 0..samples {
        let r = k * n..(k + 1) * n;
        let t = rnea(
            model,
            &mut d,
            &q[r.clone()],
            &qd[r.clone()],
            &qdd[r.clone()],
            None,
        );
        tau[r].copy_from_slice(t);
    }
    [q, qd, qdd, tau]
}

/// Checks every lane width against the scalar loop; returns the worst difference.
fn check(model: &Model, samples: usize, seed: u64, what: &str) -> f64 {
    let n = model.dof();
    let [q, qd, qdd, tau] = inputs(model, samples, seed);
    let reference = loop_outputs(model, &q, &qd, &qdd, &tau);
    let mut worst = 0.0f64;
    for (backend, _) in lane_backends(what) {
        let lanes = batch_outputs(model, backend, &q, &qd, &qdd, &tau);
        for (name, d) in exact_differences(&lanes, &reference) {
            assert_eq!(d, 0, "{what}, {backend:?}, {name}: {d} values differ");
        }
        for (name, d) in differences(&lanes, &reference, &tau, n) {
            assert!(
                d <= TOL,
                "{what}, {backend:?}, {name}: relative difference {d:e} > {TOL:e}"
            );
            worst = worst.max(d);
        }
    }
    // The scalar backend is the loop, bit for bit.
    let scalar = batch_outputs(model, Backend::Scalar, &q, &qd, &qdd, &tau);
    for (name, d) in exact_differences(&scalar, &reference) {
        assert_eq!(d, 0, "{what}, scalar backend, {name}");
    }
    assert_eq!(bits_differ(&scalar.h, &reference.h), 0, "{what}, scalar H");
    assert_eq!(
        bits_differ(&scalar.fd_crba, &reference.fd_crba),
        0,
        "{what}, scalar FD"
    );
    worst
}

#[test]
fn lanes_match_scalar_on_random_trees() {
    let kinds = [
        ("general axes", 0.0, 0.0),
        ("aligned axes", 1.0, 0.0),
        ("mixed axes, prismatic", 0.5, 0.3),
        ("aligned axes, prismatic", 1.0, 0.5),
    ];
    let mut worst = 0.0f64;
    for bodies in 1..=40 {
        for (k, &(what, aligned, prismatic)) in kinds.iter().enumerate() {
            let options = TreeOptions {
                chain_probability: 0.5,
                prismatic_probability: prismatic,
                aligned_axis_probability: aligned,
            };
            let seed = 1000 + 10 * bodies as u64 + k as u64;
            let model = random_tree(seed, bodies, &options);
            // 37: one block, 4 groups of 8 (9 of 4) and a tail.
            let d = check(&model, 37, seed, &format!("{bodies} bodies, {what}"));
            worst = worst.max(d);
        }
    }
    eprintln!("random trees: worst relative difference {worst:e}");
}

/// H and the CRBA forward dynamics on [`common::quarter_turn_tree`]s, every lane width against the
/// scalar loop. (Only these: on such trees the exact kernels can give −0 where the scalar path
/// gives +0, see `simd/spatial.rs`, which `check` counts as a difference.)
#[test]
fn lanes_match_scalar_on_quarter_turn_trees() {
    let mut worst = 0.0f64;
    for seed in 0..60u64 {
        let model = common::quarter_turn_tree(5000 + seed);
        let n = model.dof();
        let [q, qd, qdd, tau] = inputs(&model, 37, seed);
        let reference = loop_outputs(&model, &q, &qd, &qdd, &tau);
        for (backend, _) in lane_backends("lanes_match_scalar_on_quarter_turn_trees") {
            let lanes = batch_outputs(&model, backend, &q, &qd, &qdd, &tau);
            for (name, d) in differences(&lanes, &reference, &tau, n) {
                assert!(
                    d <= TOL,
                    "quarter-turn tree {seed}, {backend:?}, {name}: {d:e} > {TOL:e}"
                );
                worst = worst.max(d);
            }
        }
    }
    eprintln!("quarter-turn trees: worst relative difference {worst:e}");
}

#[test]
fn lanes_match_scalar_on_the_humanoid() {
    let model = humanoid_tree(1);
    // Several parallel blocks and a tail of 3 (1003 = 15·64 + 43 = 15·64 + 5·8 + 3).
    let worst = check(&model, 1003, 7, "humanoid");
    eprintln!("humanoid: worst relative difference {worst:e}");
}

#[test]
fn every_batch_size_and_its_tail() {
    let model = random_tree(77, 9, &TreeOptions::default());
    let n = model.dof();
    for samples in (1..=20).chain([63, 64, 65, 71, 127, 129, 200]) {
        let [q, qd, qdd, tau] = inputs(&model, samples, samples as u64);
        let reference = loop_outputs(&model, &q, &qd, &qdd, &tau);
        for (backend, width) in lane_backends("every_batch_size_and_its_tail") {
            let lanes = batch_outputs(&model, backend, &q, &qd, &qdd, &tau);
            for (name, d) in exact_differences(&lanes, &reference) {
                assert_eq!(d, 0, "{samples} samples, {backend:?}, {name}");
            }
            for (name, d) in differences(&lanes, &reference, &tau, n) {
                assert!(d <= TOL, "{samples} samples, {backend:?}, {name}: {d:e}");
            }
            // Within the first block, the samples after the last whole group are the scalar
            // tail: bit-identical.
            if samples <= 64 {
                let tail = samples - samples % width..samples;
                let r = tail.start * n..tail.end * n;
                assert_eq!(lanes.tau[r.clone()], reference.tau[r.clone()]);
                assert_eq!(lanes.fd_aba[r.clone()], reference.fd_aba[r.clone()]);
                assert_eq!(lanes.fd_crba[r.clone()], reference.fd_crba[r]);
                let r = tail.start * n * n..tail.end * n * n;
                assert_eq!(lanes.h[r.clone()], reference.h[r]);
            }
        }
    }
}

/// Base → "spin" (revolute z, massless body) → "tilt" (revolute x, a rod along its y axis
/// through the joint). The inertia about the spin axis is `I cos² q_tilt`: singular at
/// `q_tilt = π/2`, regular at 0.
fn spin_tilt() -> Model {
    let mut b = ModelBuilder::new("base").root_inertia(Inertia::from_com(
        1.0,
        Default::default(),
        nalgebra::Matrix3::identity() * 0.1,
    ));
    b.push_body(BodySpec {
        name: "spinner".into(),
        joint_name: "spin".into(),
        joint: Joint::revolute(nalgebra::Vector3::z()).unwrap(),
        parent: "base".into(),
        placement: Transform::IDENTITY,
        inertia: Inertia::ZERO,
        limits: JointLimits::default(),
    });
    b.push_body(BodySpec {
        name: "rod".into(),
        joint_name: "tilt".into(),
        joint: Joint::revolute(nalgebra::Vector3::x()).unwrap(),
        parent: "spinner".into(),
        placement: Transform::IDENTITY,
        inertia: Inertia::from_com(
            1.0,
            Default::default(),
            nalgebra::Matrix3::from_diagonal(&nalgebra::Vector3::new(0.1, 0.0, 0.1)),
        ),
        limits: JointLimits::default(),
    });
    b.build().unwrap()
}

#[test]
fn a_singular_sample_in_a_lane_is_named() {
    let model = spin_tilt();
    let spin = DynamicsError::SingularInertia {
        joint: "spin".into(),
    };
    // (samples, singular samples, expected first)
    let cases: [(usize, &[usize], usize); 6] = [
        (40, &[13, 30], 13),
        (40, &[31, 8], 8),
        (40, &[0], 0),
        (37, &[36], 36), // in the tail
        (300, &[250, 150], 150),
        (300, &[299], 299),
    ];
    let mut backends: Vec<Backend> = lane_backends("a_singular_sample_in_a_lane_is_named")
        .into_iter()
        .map(|(b, _)| b)
        .collect();
    backends.push(Backend::Scalar);
    for backend in backends {
        for &(samples, singular, first) in &cases {
            let mut rng = Rng::new(samples as u64);
            let mut q = rng.vec(samples * 2, 1.0);
            let qd = rng.vec(samples * 2, 1.0);
            let tau = rng.vec(samples * 2, 1.0);
            for &s in singular {
                q[2 * s + 1] = std::f64::consts::FRAC_PI_2;
            }
            let mut out = vec![0.0; samples * 2];
            for method in [ForwardMethod::Aba, ForwardMethod::Crba] {
                let err =
                    batch::forward_dynamics_batch(&model, backend, method, &q, &qd, &tau, &mut out)
                        .unwrap_err();
                assert_eq!(
                    err,
                    BatchError {
                        sample: first,
                        error: spin.clone()
                    },
                    "{backend:?}, {method:?}, {samples} samples, singular {singular:?}"
                );
                assert!(err.to_string().contains("\"spin\""), "{err}");
            }
            // Without the singular samples the batch succeeds and matches the loop.
            for &s in singular {
                q[2 * s + 1] = 0.3;
            }
            let mut d = Data::new(&model);
            for method in [ForwardMethod::Aba, ForwardMethod::Crba] {
                batch::forward_dynamics_batch(&model, backend, method, &q, &qd, &tau, &mut out)
                    .unwrap();
                for k in 0..samples {
                    let r = 2 * k..2 * k + 2;
                    let (q, qd, t) = (&q[r.clone()], &qd[r.clone()], &tau[r.clone()]);
                    let single = match method {
                        ForwardMethod::Aba => aba(&model, &mut d, q, qd, t, None),
                        ForwardMethod::Crba => {
                            forward_dynamics_crba(&model, &mut d, q, qd, t, None)
                        }
                    }
                    .unwrap()
                    .to_vec();
                    match method {
                        ForwardMethod::Aba => {
                            assert_eq!(bits_differ(&out[r], &single), 0, "{backend:?} sample {k}")
                        }
                        ForwardMethod::Crba => assert!(
                            max_rel(&out[r], &single, 2) <= TOL,
                            "{backend:?} sample {k}"
                        ),
                    }
                }
            }
        }
    }
}

#[test]
fn large_angles_and_special_values() {
    // Joint angles beyond the polynomial sin/cos range (|q| > 1e5) take libm's sin and cos in
    // both paths, lane by lane; NaN propagates like the scalar path's. Everything else is bit
    // for bit.
    let model = humanoid_tree(2);
    let n = model.dof();
    let samples = 16;
    let mut rng = Rng::new(3);
    let mut q = rng.vec(samples * n, 1.0);
    let qd = rng.vec(samples * n, 1.0);
    let qdd = rng.vec(samples * n, 1.0);
    for (k, v) in q.iter_mut().enumerate() {
        match k % 7 {
            0 => *v *= 1e6,
            1 => *v *= 3e4,
            2 => *v += 100.0 * std::f64::consts::PI,
            _ => {}
        }
    }
    q[5 * n + 2] = f64::NAN;
    let mut d = Data::new(&model);
    let mut reference = vec![];
    for k in 0..samples {
        let r = k * n..(k + 1) * n;
        reference.extend_from_slice(rnea(
            &model,
            &mut d,
            &q[r.clone()],
            &qd[r.clone()],
            &qdd[r],
            None,
        ));
    }
    for (backend, _) in lane_backends("large_angles_and_special_values") {
        let mut tau = vec![0.0; samples * n];
        batch::inverse_dynamics_batch(&model, backend, &q, &qd, &qdd, &mut tau);
        for k in 0..samples {
            let r = k * n..(k + 1) * n;
            if k == 5 {
                for (a, b) in tau[r.clone()].iter().zip(&reference[r]) {
                    assert_eq!(a.is_nan(), b.is_nan(), "{backend:?}");
                }
            } else {
                let d = bits_differ(&tau[r.clone()], &reference[r]);
                assert_eq!(d, 0, "{backend:?} sample {k}");
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[test]
fn width_one_lane_kernels_give_the_per_call_bits() {
    // The prototype of docs/ARCHITECTURE.md's decision: the lane RNEA and ABA at width 1 (a
    // plain f64, no CPU feature needed) are the per-call algorithms bit for bit.
    let mut models: Vec<Model> = (0..40)
        .map(|seed| random_tree(seed, 1 + seed as usize % 30, &TreeOptions::default()))
        .collect();
    models.push(humanoid_tree(3));
    for (m, model) in models.iter().enumerate() {
        let n = model.dof();
        let [q, qd, qdd, tau] = inputs(model, 8, 500 + m as u64);
        let mut data = Data::new(model);
        let mut kernels = spatial::GenericKernels::new(model);
        for k in 0..8 {
            let r = k * n..(k + 1) * n;
            let (q, qd) = (&q[r.clone()], &qd[r.clone()]);
            let want = rnea(model, &mut data, q, qd, &qdd[r.clone()], None).to_vec();
            let got = kernels.rnea(q, qd, &qdd[r.clone()]).to_vec();
            assert_eq!(bits_differ(&got, &want), 0, "model {m}, sample {k}: RNEA");
            let want = aba(model, &mut data, q, qd, &tau[r.clone()], None)
                .unwrap()
                .to_vec();
            let got = kernels.aba(q, qd, &tau[r]).unwrap().to_vec();
            assert_eq!(bits_differ(&got, &want), 0, "model {m}, sample {k}: ABA");
        }
    }
}

/// The three n × n blocks of every sample of a derivative batch: the worst over samples of
/// `max |a − b|` per block over the sample's largest entry `max |b|` (of all three blocks: a
/// block can be zero analytically, e.g. `∂τ/∂q̇` of one revolute joint, and hold rounding only).
fn block_differences(a: &[f64], b: &[f64], n: usize) -> [f64; 3] {
    let mut worst = [0.0f64; 3];
    for (x, y) in a.chunks_exact(3 * n * n).zip(b.chunks_exact(3 * n * n)) {
        let scale = max_abs(y);
        for (k, w) in worst.iter_mut().enumerate() {
            let r = k * n * n..(k + 1) * n * n;
            let d = x[r.clone()]
                .iter()
                .zip(&y[r])
                .fold(0.0f64, |m, (p, q)| m.max((p - q).abs()));
            *w = w.max(if d == 0.0 { 0.0 } else { d / scale });
        }
    }
    worst
}

/// The RNEA and ABA derivative batches in lanes against the scalar backend (a loop of single
/// calls, bit for bit): `∂τ/∂q`, `∂τ/∂q̇`, H within [`DERIVATIVE_TOL`] of their max entry per
/// sample; `∂q̈/∂q`, `∂q̈/∂q̇`, H⁻¹ within `DERIVATIVE_TOL · κ∞(H)`-scaled bounds.
fn check_derivatives(model: &Model, samples: usize, seed: u64, what: &str) -> [f64; 6] {
    let n = model.dof();
    let [q, qd, qdd, tau] = inputs(model, samples, seed);
    let mut reference = vec![0.0; samples * 3 * n * n];
    batch::rnea_derivatives_batch(model, Backend::Scalar, &q, &qd, &qdd, &mut reference);
    let mut reference_fd = vec![0.0; samples * 3 * n * n];
    batch::aba_derivatives_batch(model, Backend::Scalar, &q, &qd, &tau, &mut reference_fd)
        .expect("regular");
    // κ∞(H) of every sample (from the scalar H and H⁻¹ blocks).
    let kappa: Vec<f64> = reference
        .chunks_exact(3 * n * n)
        .zip(reference_fd.chunks_exact(3 * n * n))
        .map(|(r, f)| {
            let norm = |m: &[f64]| {
                m.chunks_exact(n)
                    .map(|row| row.iter().map(|x| x.abs()).sum::<f64>())
                    .fold(0.0, f64::max)
            };
            norm(&r[2 * n * n..]) * norm(&f[2 * n * n..])
        })
        .collect();
    let mut worst = [0.0f64; 6];
    for (backend, _) in lane_backends(what) {
        let mut lanes = vec![f64::NAN; samples * 3 * n * n];
        batch::rnea_derivatives_batch(model, backend, &q, &qd, &qdd, &mut lanes);
        for (k, d) in block_differences(&lanes, &reference, n)
            .into_iter()
            .enumerate()
        {
            assert!(
                d <= DERIVATIVE_TOL,
                "{what}, {backend:?}, RNEA derivatives block {k}: {d:e} > {DERIVATIVE_TOL:e}"
            );
            worst[k] = worst[k].max(d);
        }
        let mut lanes = vec![f64::NAN; samples * 3 * n * n];
        batch::aba_derivatives_batch(model, backend, &q, &qd, &tau, &mut lanes).expect("regular");
        for (s, (x, y)) in lanes
            .chunks_exact(3 * n * n)
            .zip(reference_fd.chunks_exact(3 * n * n))
            .enumerate()
        {
            let d = block_differences(x, y, n);
            for (k, d) in d.into_iter().enumerate() {
                let bound = DERIVATIVE_TOL * kappa[s];
                assert!(
                    d <= bound,
                    "{what}, {backend:?}, sample {s}, ABA derivatives block {k}: {d:e} > {bound:e} (κ∞(H) = {:e})",
                    kappa[s]
                );
                worst[3 + k] = worst[3 + k].max(d / kappa[s]);
            }
        }
    }
    worst
}

/// Tolerance of the lane derivatives (see [`check_derivatives`]).
const DERIVATIVE_TOL: f64 = 1e-13;

#[test]
fn derivative_lanes_match_scalar() {
    let kinds = [
        ("general axes", 0.0, 0.0),
        ("aligned axes", 1.0, 0.0),
        ("mixed axes, prismatic", 0.5, 0.3),
    ];
    let mut worst = [0.0f64; 6];
    let mut fold = |d: [f64; 6]| {
        for (w, d) in worst.iter_mut().zip(d) {
            *w = w.max(d);
        }
    };
    for bodies in 1..=40 {
        for (k, &(what, aligned, prismatic)) in kinds.iter().enumerate() {
            let options = TreeOptions {
                chain_probability: 0.5,
                prismatic_probability: prismatic,
                aligned_axis_probability: aligned,
            };
            let seed = 7000 + 10 * bodies as u64 + k as u64;
            let model = random_tree(seed, bodies, &options);
            fold(check_derivatives(
                &model,
                21,
                seed,
                &format!("{bodies} bodies, {what}"),
            ));
        }
    }
    for seed in 0..20u64 {
        let model = common::quarter_turn_tree(9000 + seed);
        fold(check_derivatives(&model, 13, seed, "quarter-turn tree"));
    }
    fold(check_derivatives(&humanoid_tree(1), 203, 3, "humanoid"));
    eprintln!("derivative lanes: worst relative differences (∂τ/∂q, ∂τ/∂q̇, H; ∂q̈/∂q, ∂q̈/∂q̇, H⁻¹ over κ∞(H)) {worst:?}");
}
