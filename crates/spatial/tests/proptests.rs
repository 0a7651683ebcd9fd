//! Property tests (proptest) of the algorithms on random trees: random seed, 1–30 bodies, random
//! tree options (chain, prismatic and aligned-axis probabilities anywhere in [0, 1]) and bounded
//! random states (q ∈ [−π, π], q̇, q̈ ∈ [−3, 3]).
//!
//! Tolerances are relative to the reference, scaled by its size and at least 1:
//! `rel(a, b) = max|a − b| / max(1, max|b|)`.
//! - forward dynamics (ABA and CRBA + LᵀDL) of RNEA's τ give back q̈: rel ≤ 1e-10;
//! - H q̈ + C = RNEA: rel ≤ 1e-12 (relative to τ); LᵀDL rebuilds H: rel ≤ 1e-12;
//! - H is exactly symmetric and positive definite (Cholesky succeeds, smallest eigenvalue > 0);
//! - re-rooting at a random link and back at `base`: RNEA and CRBA by joint name within 1e-12,
//!   ABA within max(1e-12, 100 · cond(H) · ε), C = 100 as in tests/edge_cases.rs (its q̈ is a
//!   solve: 1e-12 alone fails for about one case in 3000, at cond(H) ≈ 1e4, with ABA off by up to
//!   1.8e-12 while RNEA and CRBA agree to 5e-16);
//! - a model with locked joints = the full model with those joints held still (RNEA and H's block
//!   of the free joints, 1e-12);
//! - `spatial::batch` = a loop of single calls, per sample (the documented bounds of its
//!   SIMD-lane path; everything bit for bit with the scalar backend): τ, C, G and the ABA's q̈
//!   bit for bit; H normwise, `‖ΔH‖max ≤ 1e-13 ‖H‖max`; the CRBA + LᵀDL q̈ as a normwise
//!   backward error `‖H Δq̈‖∞ / (‖H‖∞ ‖q̈‖∞ + ‖τ‖∞ + ‖C‖∞) ≤ 1e-13` and as the forward error
//!   that allows, `‖Δq̈‖∞ ≤ 1e-13 κ∞(H) (‖q̈‖∞ + (‖τ‖∞ + ‖C‖∞) / ‖H‖∞)`. (At 512 cases the old
//!   1e-14 bound failed on τ, 1.4e-14; see tests/simd.rs for the measured worst cases.)
//!
//! The run is deterministic (fixed proptest seed, 256 cases per property) unless
//! `PROPTEST_RNG_SEED` or `PROPTEST_CASES` are set; failures are not persisted to files: a
//! failure prints the shrunk case (seed, size, options, state), to be kept as a plain regression
//! test.
use nalgebra::{DMatrix, DVector};
use proptest::prelude::*;
use proptest::sample::Index;
use proptest::test_runner::RngSeed;
use spatial::batch::{self, ForwardMethod};
use spatial::model::{lock::lock, reroot::reroot};
use spatial::random::{random_tree, Rng, TreeOptions};
use spatial::{
    aba, crba, forward_dynamics_crba, gravity_torques, ltdl, ltdl_factors, nonlinear_effects, rnea,
    Data, Model,
};
use std::f64::consts::PI;

const CASES: u32 = 256;
const SEED: u64 = 0x5EED_0008;

fn config() -> ProptestConfig {
    // `default()` reads the PROPTEST_* environment variables.
    let mut config = ProptestConfig::default();
    if std::env::var_os("PROPTEST_CASES").is_none() {
        config.cases = CASES;
    }
    if std::env::var_os("PROPTEST_RNG_SEED").is_none() {
        config.rng_seed = RngSeed::Fixed(SEED);
    }
    config.failure_persistence = None;
    config
}

/// max |a − b| / max(1, max |b|).
fn rel(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let scale = b.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
        / scale
}

/// A random tree: (seed, bodies, options).
#[derive(Clone, Debug)]
struct Tree {
    seed: u64,
    n: usize,
    options: TreeOptions,
}

impl Tree {
    fn model(&self) -> Model {
        random_tree(self.seed, self.n, &self.options)
    }
}

fn tree() -> impl Strategy<Value = Tree> {
    (
        any::<u64>(),
        1..=30usize,
        0.0..=1.0f64,
        0.0..=1.0f64,
        0.0..=1.0f64,
    )
        .prop_map(|(seed, n, chain, prismatic, aligned)| Tree {
            seed,
            n,
            options: TreeOptions {
                chain_probability: chain,
                prismatic_probability: prismatic,
                aligned_axis_probability: aligned,
            },
        })
}

/// A state (q, q̇, q̈) for `n` joints.
type State = (Vec<f64>, Vec<f64>, Vec<f64>);

fn state(n: usize) -> impl Strategy<Value = State> {
    (
        prop::collection::vec(-PI..PI, n),
        prop::collection::vec(-3.0..3.0f64, n),
        prop::collection::vec(-3.0..3.0f64, n),
    )
}

fn tree_and_state() -> impl Strategy<Value = (Tree, State)> {
    tree().prop_flat_map(|t| {
        let n = t.n;
        (Just(t), state(n))
    })
}

/// Matches the joints of `a` to those of `b` by name: `map[i]` = index in `b` of joint i of `a`.
fn joint_map(a: &Model, b: &Model) -> Vec<usize> {
    a.joint_names()
        .map(|j| b.joint_index(j).expect("same joints"))
        .collect()
}

fn permute(v: &[f64], map: &[usize]) -> Vec<f64> {
    let mut out = vec![0.0; v.len()];
    for (i, &j) in map.iter().enumerate() {
        out[j] = v[i];
    }
    out
}

/// The relative differences of RNEA, CRBA and ABA between two models of the same joints (matched
/// by name) at a state given in `a`'s order, and cond(H) of `a` there.
fn dynamics_difference(a: &Model, b: &Model, (q, qd, qdd): &State) -> ([f64; 3], f64) {
    let map = joint_map(a, b);
    let (qb, qdb, qddb) = (permute(q, &map), permute(qd, &map), permute(qdd, &map));
    let (mut da, mut db) = (Data::new(a), Data::new(b));
    let ta = rnea(a, &mut da, q, qd, qdd, None).to_vec();
    let tb = rnea(b, &mut db, &qb, &qdb, &qddb, None).to_vec();
    let by_rnea = rel(&permute(&ta, &map), &tb);
    let ha = crba(a, &mut da, q).clone();
    let hb = crba(b, &mut db, &qb).clone();
    let n = a.dof();
    let mut ha_in_b = DMatrix::zeros(n, n);
    for i in 0..n {
        for j in 0..n {
            ha_in_b[(map[i], map[j])] = ha[(i, j)];
        }
    }
    let by_crba = rel(ha_in_b.as_slice(), hb.as_slice());
    let aa = aba(a, &mut da, q, qd, &ta, None).unwrap().to_vec();
    let ab = aba(b, &mut db, &qb, &qdb, &tb, None).unwrap().to_vec();
    let by_aba = rel(&permute(&aa, &map), &ab);
    ([by_rnea, by_crba, by_aba], cond(&ha))
}

/// The 2-norm condition number of a symmetric positive definite matrix.
fn cond(h: &DMatrix<f64>) -> f64 {
    let e = h.symmetric_eigenvalues();
    e.max() / e.min()
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn aba_inverts_rnea((tree, (q, qd, qdd)) in tree_and_state()) {
        let model = tree.model();
        let mut data = Data::new(&model);
        let tau = rnea(&model, &mut data, &q, &qd, &qdd, None).to_vec();
        let back = aba(&model, &mut data, &q, &qd, &tau, None).unwrap().to_vec();
        let e = rel(&back, &qdd);
        prop_assert!(e <= 1e-10, "ABA(RNEA(q̈)) differs from q̈ by {:e}", e);
    }

    #[test]
    fn crba_ltdl_forward_dynamics_inverts_rnea((tree, (q, qd, qdd)) in tree_and_state()) {
        let model = tree.model();
        let mut data = Data::new(&model);
        let tau = rnea(&model, &mut data, &q, &qd, &qdd, None).to_vec();
        let back = forward_dynamics_crba(&model, &mut data, &q, &qd, &tau, None)
            .unwrap()
            .to_vec();
        let e = rel(&back, &qdd);
        prop_assert!(e <= 1e-10, "FD_CRBA(RNEA(q̈)) differs from q̈ by {:e}", e);
    }

    #[test]
    fn mass_matrix_times_qdd_plus_bias_is_rnea((tree, (q, qd, qdd)) in tree_and_state()) {
        let model = tree.model();
        let mut data = Data::new(&model);
        let tau = rnea(&model, &mut data, &q, &qd, &qdd, None).to_vec();
        let c = nonlinear_effects(&model, &mut data, &q, &qd, None).to_vec();
        let h = crba(&model, &mut data, &q).clone();
        let hq = &h * DVector::from_column_slice(&qdd) + DVector::from_column_slice(&c);
        let e = rel(hq.as_slice(), &tau);
        prop_assert!(e <= 1e-12, "H q̈ + C differs from RNEA by {:e}", e);
    }

    #[test]
    fn mass_matrix_is_symmetric_positive_definite((tree, (q, _, _)) in tree_and_state()) {
        let model = tree.model();
        let mut data = Data::new(&model);
        let h = crba(&model, &mut data, &q).clone();
        prop_assert_eq!(&h, &h.transpose(), "H is not exactly symmetric");
        prop_assert!(h.clone().cholesky().is_some(), "Cholesky of H fails");
        let smallest = h.symmetric_eigenvalues().min();
        prop_assert!(smallest > 0.0, "smallest eigenvalue of H is {:e}", smallest);
    }

    #[test]
    fn ltdl_rebuilds_the_mass_matrix((tree, (q, _, _)) in tree_and_state()) {
        let model = tree.model();
        let n = model.dof();
        let mut data = Data::new(&model);
        let h = crba(&model, &mut data, &q).clone();
        ltdl(&model, &mut data).unwrap();
        let (l, d) = ltdl_factors(&model, &data);
        for i in 0..n {
            prop_assert!(d[i] > 0.0, "pivot {} is {:e}", i, d[i]);
        }
        let rebuilt = l.transpose() * DMatrix::from_diagonal(&d) * &l;
        let e = rel(rebuilt.as_slice(), h.as_slice());
        prop_assert!(e <= 1e-12, "LᵀDL differs from H by {:e}", e);
    }

    #[test]
    fn reroot_and_back_gives_the_same_dynamics(
        (tree, s) in tree_and_state(),
        at in any::<Index>(),
    ) {
        let model = tree.model();
        let target = format!("link{}", at.index(model.dof()));
        let there = reroot(&model, &target).unwrap();
        prop_assert_eq!(there.root_name(), target.as_str());
        let back = reroot(&there, "base").unwrap();
        let ([by_rnea, by_crba, by_aba], c) = dynamics_difference(&model, &back, &s);
        prop_assert!(
            by_rnea.max(by_crba) <= 1e-12,
            "round trip through {} differs by {:e} (RNEA), {:e} (CRBA)", target, by_rnea, by_crba
        );
        // ABA's q̈ is a solve: its round-off is amplified by cond(H) (≈ 1e4 at worst here).
        let aba_tol = f64::max(1e-12, 100.0 * c * f64::EPSILON);
        prop_assert!(
            by_aba <= aba_tol,
            "round trip through {}: ABA differs by {:e} > {:e} (cond(H) {:e})",
            target, by_aba, aba_tol, c
        );
        prop_assert!((back.gravity() - model.gravity()).norm() <= 1e-12);
        prop_assert!((there.total_mass() - model.total_mass()).abs() <= 1e-12);
        // The re-rooted model is a tree like any other.
        let (q, qd, qdd) = &s;
        let map = joint_map(&model, &there);
        let (q, qd, qdd) = (permute(q, &map), permute(qd, &map), permute(qdd, &map));
        let mut data = Data::new(&there);
        let tau = rnea(&there, &mut data, &q, &qd, &qdd, None).to_vec();
        let a = aba(&there, &mut data, &q, &qd, &tau, None).unwrap().to_vec();
        let e = rel(&a, &qdd);
        prop_assert!(e <= 1e-10, "re-rooted at {}: ABA(RNEA(q̈)) off by {:e}", target, e);
    }

    #[test]
    fn locked_model_is_the_full_model_held_still(
        (tree, (q, qd, qdd)) in tree_and_state(),
        locked in prop::collection::vec(any::<bool>(), 30),
        values in prop::collection::vec(-PI..PI, 30),
    ) {
        let model = tree.model();
        let n = model.dof();
        let joints: Vec<(String, f64)> = (0..n)
            .filter(|&i| locked[i])
            .map(|i| (format!("joint{i}"), values[i]))
            .collect();
        let reduced = lock(&model, &joints).unwrap();
        prop_assert_eq!(reduced.dof() + joints.len(), n);
        prop_assert!((reduced.total_mass() - model.total_mass()).abs() <= 1e-12);
        // Full state: locked joints at their values, still; free joints as drawn.
        let (mut qf, mut qdf, mut qddf) = (q.clone(), qd.clone(), qdd.clone());
        for (name, v) in &joints {
            let i = model.joint_index(name).unwrap();
            qf[i] = *v;
            qdf[i] = 0.0;
            qddf[i] = 0.0;
        }
        let free: Vec<usize> = reduced
            .joint_names()
            .map(|j| model.joint_index(j).unwrap())
            .collect();
        let pick = |v: &[f64]| free.iter().map(|&i| v[i]).collect::<Vec<f64>>();
        let (qr, qdr, qddr) = (pick(&qf), pick(&qdf), pick(&qddf));
        let mut df = Data::new(&model);
        let mut dr = Data::new(&reduced);
        let full = rnea(&model, &mut df, &qf, &qdf, &qddf, None).to_vec();
        let red = rnea(&reduced, &mut dr, &qr, &qdr, &qddr, None).to_vec();
        let e = rel(&red, &pick(&full));
        prop_assert!(e <= 1e-12, "locked RNEA differs by {:e}", e);
        let hf = crba(&model, &mut df, &qf).clone();
        let hr = crba(&reduced, &mut dr, &qr).clone();
        let mut block = Vec::new(); // column-major, as `hr.as_slice()`
        for &c in &free {
            for &r in &free {
                block.push(hf[(r, c)]);
            }
        }
        let e = rel(hr.as_slice(), &block);
        prop_assert!(e <= 1e-12, "locked H differs from the free block of H by {:e}", e);
    }

    #[test]
    fn batch_equals_a_loop_of_single_calls(
        tree in tree(),
        samples in 0..=140usize,
        state_seed in any::<u64>(),
    ) {
        let model = tree.model();
        let n = model.dof();
        let mut rng = Rng::new(state_seed);
        let q = rng.vec(samples * n, PI);
        let qd = rng.vec(samples * n, 3.0);
        let qdd = rng.vec(samples * n, 3.0);
        let mut tau = vec![0.0; samples * n];
        batch::inverse_dynamics_batch(&model, batch::Backend::Auto, &q, &qd, &qdd, &mut tau);
        let mut c = vec![0.0; samples * n];
        batch::nonlinear_effects_batch(&model, batch::Backend::Auto, &q, &qd, &mut c);
        let mut g = vec![0.0; samples * n];
        batch::gravity_torques_batch(&model, batch::Backend::Auto, &q, &mut g);
        let mut h = vec![0.0; samples * n * n];
        batch::mass_matrix_batch(&model, batch::Backend::Auto, &q, &mut h);
        let mut by_aba = vec![0.0; samples * n];
        batch::forward_dynamics_batch(&model, batch::Backend::Auto, ForwardMethod::Aba, &q, &qd, &tau, &mut by_aba).unwrap();
        let mut by_crba = vec![0.0; samples * n];
        batch::forward_dynamics_batch(&model, batch::Backend::Auto, ForwardMethod::Crba, &q, &qd, &tau, &mut by_crba)
            .unwrap();
        // With SIMD lanes (x86-64 with AVX2 and FMA): τ, C, G and the ABA's q̈ bit for bit;
        // H normwise to 1e-13; the CRBA's q̈ to 1e-13 as a normwise backward error
        // ‖H (q̈_batch − q̈)‖∞ / (‖H‖∞ ‖q̈‖∞ + ‖τ‖∞ + ‖C‖∞) and as the forward error that allows,
        // relative to κ∞(H) (‖q̈‖∞ + (‖τ‖∞ + ‖C‖∞) / ‖H‖∞) (as in tests/simd.rs). The scalar
        // backend is bit for bit everywhere.
        const BATCH_TOL: f64 = 1e-13;
        let norm = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let same_bits = |a: &[f64], b: &[f64]| {
            a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits())
        };
        let mut data = Data::new(&model);
        for k in 0..samples {
            let r = k * n..(k + 1) * n;
            let (qk, qdk, qddk) = (&q[r.clone()], &qd[r.clone()], &qdd[r.clone()]);
            let tk = &tau[r.clone()];
            let ck = nonlinear_effects(&model, &mut data, qk, qdk, None).to_vec();
            let hk = crba(&model, &mut data, qk).clone();
            for (what, single, batched) in [
                ("RNEA", rnea(&model, &mut data, qk, qdk, qddk, None).to_vec(), tk),
                ("C", ck.clone(), &c[r.clone()]),
                ("G", gravity_torques(&model, &mut data, qk).to_vec(), &g[r.clone()]),
                ("ABA", aba(&model, &mut data, qk, qdk, tk, None).unwrap().to_vec(), &by_aba[r.clone()]),
            ] {
                prop_assert!(
                    same_bits(batched, &single),
                    "sample {}: batch {} is not bit for bit: {:?} vs {:?}", k, what, batched, single
                );
            }
            // H is symmetric: row-major batch block = column-major matrix.
            let hb = &h[k * n * n..(k + 1) * n * n];
            let dh = hb.iter().zip(hk.as_slice()).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            let e = if dh == 0.0 { 0.0 } else { dh / norm(hk.as_slice()) };
            prop_assert!(e <= BATCH_TOL, "sample {}: batch CRBA differs by {:e} of max|H|", k, e);
            let single = forward_dynamics_crba(&model, &mut data, qk, qdk, tk, None).unwrap().to_vec();
            let batched = &by_crba[r.clone()];
            let inf = |m: &DMatrix<f64>| m.row_iter().map(|row| row.abs().sum()).fold(0.0, f64::max);
            let h_norm = inf(&hk);
            let diff = DVector::from_iterator(n, batched.iter().zip(&single).map(|(a, b)| a - b));
            let residual = norm((&hk * &diff).as_slice());
            let e = residual / (h_norm * norm(&single) + norm(tk) + norm(&ck));
            prop_assert!(e <= BATCH_TOL, "sample {}: batch FD_CRBA backward error {:e}", k, e);
            // The forward error this backward error allows: ‖Δq̈‖ ≤ ‖H⁻¹‖ ‖H Δq̈‖.
            let kappa = h_norm * inf(&hk.clone().try_inverse().unwrap());
            let scale = norm(&single) + (norm(tk) + norm(&ck)) / h_norm;
            let e = norm(diff.as_slice()) / (kappa * scale);
            prop_assert!(
                norm(diff.as_slice()) == 0.0 || e <= BATCH_TOL,
                "sample {}: batch FD_CRBA forward error {:e} (κ∞ = {:e})", k, e, kappa
            );
        }
    }
}
