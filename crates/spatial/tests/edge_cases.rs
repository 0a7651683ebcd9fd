//! Numerical edge cases: near-singular configurations (HOAP-3 in right support with stretched
//! knees and aligned leg axes), very light and very heavy links (mass ratio 1e6), and long chains
//! (200 bodies). In each, RNEA, CRBA + LᵀDL and ABA must agree: with τ = RNEA(q, q̇, q̈),
//! both ABA(q, q̇, τ) and the CRBA forward dynamics give back q̈ to
//!
//! `max|q̈' − q̈| / max(1, max|q̈|) ≤ C · cond(H) · ε`, with C = 100 and cond(H) = λmax / λmin
//! (H is symmetric positive definite: its 2-norm condition number, from its eigenvalues).
//!
//! A forward solve with H loses up to cond(H) · (backward error) in accuracy; the backward error
//! of these O(n) recursions is a small multiple of ε, times ‖τ‖ / (‖H‖ ‖q̈‖) where gravity and
//! velocity terms dominate τ. The largest error/(cond(H)·ε) seen in these cases is 0.63, and 14
//! over 6,000 random trees and states of the property tests' distribution: C = 100. Every case
//! prints n, cond(H), both errors and their ratio to cond(H)·ε
//! (`cargo test --test edge_cases -- --nocapture`); docs/FUZZING.md lists the figures.
use nalgebra::{DMatrix, Vector3};
use spatial::model::{lock::lock, reroot::reroot, urdf};
use spatial::random::{random_tree, Rng, TreeOptions};
use spatial::{aba, crba, forward_dynamics_crba, rnea, Data, Inertia, Model};

/// The constant C of the tolerance C · cond(H) · ε.
const C: f64 = 100.0;

/// max |a − b| / max(1, max |b|).
fn rel(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
        / scale
}

fn cond(h: &DMatrix<f64>) -> f64 {
    let e = h.symmetric_eigenvalues();
    assert!(
        e.min() > 0.0,
        "H is not positive definite: λmin = {:e}",
        e.min()
    );
    e.max() / e.min()
}

/// The figures of one case.
struct Figures {
    cond: f64,
    aba: f64,
    crba: f64,
}

impl Figures {
    /// The errors relative to cond(H) · ε (must be ≤ C).
    fn ratio(&self) -> f64 {
        self.aba.max(self.crba) / (self.cond * f64::EPSILON)
    }
}

/// Checks the agreement at one state and prints the figures.
fn check(name: &str, model: &Model, q: &[f64], qd: &[f64], qdd: &[f64]) -> Figures {
    let mut data = Data::new(model);
    let tau = rnea(model, &mut data, q, qd, qdd, None).to_vec();
    assert!(tau.iter().all(|t| t.is_finite()), "{name}: τ not finite");
    let h = crba(model, &mut data, q).clone();
    let c = cond(&h);
    let by_aba = aba(model, &mut data, q, qd, &tau, None)
        .unwrap_or_else(|e| panic!("{name}: ABA failed: {e}"))
        .to_vec();
    let by_crba = forward_dynamics_crba(model, &mut data, q, qd, &tau, None)
        .unwrap_or_else(|e| panic!("{name}: CRBA forward dynamics failed: {e}"))
        .to_vec();
    let f = Figures {
        cond: c,
        aba: rel(&by_aba, qdd),
        crba: rel(&by_crba, qdd),
    };
    let tol = C * c * f64::EPSILON;
    println!(
        "{name:<58} n = {:>3}  cond(H) = {:9.3e}  ABA {:9.3e}  CRBA {:9.3e}  max/(cond·ε) = {:9.3e}",
        model.dof(),
        f.cond,
        f.aba,
        f.crba,
        f.ratio()
    );
    assert!(
        f.aba <= tol && f.crba <= tol,
        "{name}: ABA off by {:e}, CRBA off by {:e}, tolerance {C} · cond(H) · ε = {tol:e} (cond {c:e})",
        f.aba,
        f.crba
    );
    f
}

fn worst(name: &str, figures: &[Figures]) {
    let e = figures
        .iter()
        .map(|f| f.aba.max(f.crba))
        .fold(0.0, f64::max);
    let c = figures.iter().map(|f| f.cond).fold(0.0, f64::max);
    let r = figures.iter().map(Figures::ratio).fold(0.0, f64::max);
    println!("== {name}: worst relative error {e:.3e}, largest cond(H) {c:.3e}, largest error/(cond·ε) {r:.3}");
}

// ---------------------------------------------------------------------------------------------
// HOAP-3 in right support, built as crates/hoap3/src/models.rs builds `hoap3-right`: the URDF
// (root WAIST, up +y), wrists and head roll locked at 0, re-rooted at the right sole R_FOOT.
// ---------------------------------------------------------------------------------------------

fn hoap3_right() -> Model {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/hoap3.urdf");
    let whole = urdf::from_file(path)
        .unwrap()
        .with_gravity(Vector3::new(0.0, -9.81, 0.0));
    let locked: Vec<(String, f64)> = ["R_EB_R_WR_joint", "L_EB_L_WR_joint", "H_TILT_H_ROLL_joint"]
        .iter()
        .map(|j| (j.to_string(), 0.0))
        .collect();
    reroot(&lock(&whole, &locked).unwrap(), "R_FOOT").unwrap()
}

const KNEES: [&str; 2] = ["R_LFE_R_KN_joint", "L_LFE_L_KN_joint"];

#[test]
fn hoap3_right_support_with_stretched_knees() {
    let model = hoap3_right();
    assert_eq!(model.dof(), 23);
    let n = model.dof();
    let knees: Vec<usize> = KNEES
        .iter()
        .map(|k| model.joint_index(k).unwrap())
        .collect();
    let mut rng = Rng::new(3);
    let mut figures = Vec::new();
    for knee in [0.0, 1e-8, -1e-8] {
        // Every joint at 0 but the knees: the leg axes are aligned (hip, knee and ankle pitch
        // parallel, the leg straight), the arms hang straight.
        let mut q = vec![0.0; n];
        for &k in &knees {
            q[k] = knee;
        }
        let (qd, qdd) = (rng.vec(n, 1.0), rng.vec(n, 1.0));
        figures.push(check(
            &format!("hoap3-right, q = 0 but knees = {knee:e}"),
            &model,
            &q,
            &qd,
            &qdd,
        ));
        figures.push(check(
            &format!("hoap3-right, q = 0 but knees = {knee:e}, at rest"),
            &model,
            &q,
            &vec![0.0; n],
            &qdd,
        ));
        // A random posture with the knees stretched.
        let mut q = rng.vec(n, 1.0);
        for &k in &knees {
            q[k] = knee;
        }
        figures.push(check(
            &format!("hoap3-right, random posture, knees = {knee:e}"),
            &model,
            &q,
            &qd,
            &qdd,
        ));
    }
    worst("HOAP-3 right support", &figures);
}

// ---------------------------------------------------------------------------------------------
// Light and heavy links.
// ---------------------------------------------------------------------------------------------

fn scaled(inertia: &Inertia, s: f64) -> Inertia {
    Inertia::new(
        inertia.mass * s,
        inertia.first_moment * s,
        inertia.rotational * s,
    )
}

/// The tree with the inertias of the chosen links multiplied by `s`.
fn with_scaled_links(model: &Model, links: &[usize], s: f64) -> Model {
    let mut m = model.clone();
    for &i in links {
        let body = &model.bodies()[i];
        m = m
            .with_inertia(&body.name, scaled(&body.inertia, s))
            .unwrap();
    }
    m
}

#[test]
fn mass_ratio_of_a_million() {
    let mut figures = Vec::new();
    for seed in 1..=6u64 {
        let model = random_tree(seed, 30, &TreeOptions::default());
        let n = model.dof();
        let mut rng = Rng::new(seed);
        // Every third link a million times heavier; and the leaves a million times lighter.
        let every_third: Vec<usize> = (0..n).step_by(3).collect();
        let leaves: Vec<usize> = (0..n).filter(|&i| model.subtree_end(i) == i + 1).collect();
        let heavy = with_scaled_links(&model, &every_third, 1e6);
        let light = with_scaled_links(&model, &leaves, 1e-6);
        let inner: Vec<usize> = (0..n).filter(|i| !leaves.contains(i)).collect();
        let heavy_tips = with_scaled_links(&model, &inner, 1e-6);
        for (what, m) in [
            ("every third link ×1e6", &heavy),
            ("leaves ×1e-6", &light),
            ("inner links ×1e-6 (heavy leaves)", &heavy_tips),
        ] {
            let (q, qd, qdd) = (rng.vec(n, 1.0), rng.vec(n, 1.0), rng.vec(n, 1.0));
            figures.push(check(
                &format!("random tree {seed} (30), {what}"),
                m,
                &q,
                &qd,
                &qdd,
            ));
        }
    }
    worst("mass ratio 1e6", &figures);
}

// ---------------------------------------------------------------------------------------------
// Long chains.
// ---------------------------------------------------------------------------------------------

#[test]
fn chains_of_200_bodies() {
    let options = TreeOptions {
        chain_probability: 1.0,
        ..TreeOptions::default()
    };
    let mut figures = Vec::new();
    for seed in 1..=4u64 {
        let model = random_tree(seed, 200, &options);
        assert_eq!(model.depth(199), 200, "a chain");
        let n = model.dof();
        let mut rng = Rng::new(seed);
        let (q, qd, qdd) = (rng.vec(n, 1.0), rng.vec(n, 1.0), rng.vec(n, 1.0));
        figures.push(check(
            &format!("chain {seed} (200 bodies)"),
            &model,
            &q,
            &qd,
            &qdd,
        ));
        figures.push(check(
            &format!("chain {seed} (200 bodies), q = 0"),
            &model,
            &vec![0.0; n],
            &qd,
            &qdd,
        ));
    }
    // Revolute only, every axis along ±x, ±y or ±z (parallel axes are common).
    let planar = TreeOptions {
        chain_probability: 1.0,
        prismatic_probability: 0.0,
        aligned_axis_probability: 1.0,
    };
    let model = random_tree(9, 200, &planar);
    let mut rng = Rng::new(9);
    let n = model.dof();
    let (q, qd, qdd) = (rng.vec(n, 1.0), rng.vec(n, 1.0), rng.vec(n, 1.0));
    figures.push(check(
        "chain 9 (200 bodies), revolute, aligned axes",
        &model,
        &q,
        &qd,
        &qdd,
    ));
    worst("200-body chains", &figures);
}

// ---------------------------------------------------------------------------------------------
// Regression: deeply nested URDF elements.
// ---------------------------------------------------------------------------------------------

/// A valid URDF (one link) with `depth` nested unknown elements inside `<gazebo>`.
fn nested_urdf(depth: usize) -> String {
    let mut text = String::from(r#"<robot name="r"><link name="base"/><gazebo>"#);
    text.push_str(&"<x>".repeat(depth));
    text.push_str(&"</x>".repeat(depth));
    text.push_str("</gazebo></robot>");
    text
}

/// `urdf::from_str` must return an error (or a model), never crash. urdf-rs 0.10 walks the
/// document recursively (`urdf_rs::funcs::convert_versioned`, then serde-xml-rs), so elements
/// nested 3,000–5,000 deep (a 35 KB file) overflowed a 2 MiB thread stack (Rust's default for
/// spawned threads) and aborted the process. Fixed by `check_nesting` in
/// crates/spatial/src/model/urdf.rs (more than 256 levels is an error). The fuzz targets cannot
/// reach it (inputs ≤ 23 KB, and libFuzzer runs on the 8 MiB main stack). The parse runs in a
/// child process so that an abort fails this test instead of killing the test binary.
#[test]
fn deeply_nested_urdf_is_an_error_not_a_stack_overflow() {
    const CHILD: &str = "RIGIDTREE_NESTED_URDF_CHILD";
    const NAME: &str = "deeply_nested_urdf_is_an_error_not_a_stack_overflow";
    if std::env::var_os(CHILD).is_some() {
        for depth in [100, 1_000, 10_000, 100_000] {
            let text = nested_urdf(depth);
            let result = std::thread::Builder::new()
                .stack_size(2 << 20)
                .spawn(move || urdf::from_str(&text).map(|m| m.dof()))
                .unwrap()
                .join()
                .expect("no panic");
            println!("depth {depth}: {result:?}");
            if depth > 256 {
                assert!(result.is_err(), "{depth} levels imported");
            }
        }
        return;
    }
    // `--include-ignored`: the child must run this test whether it is ignored or not.
    let out = std::process::Command::new(std::env::current_exe().unwrap())
        .args(["--include-ignored", "--exact", NAME, "--nocapture"])
        .env(CHILD, "1")
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success() && stdout.contains("depth 100000: Err"),
        "urdf::from_str crashed or accepted a deeply nested URDF ({}):\n{stdout}{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn moderately_nested_urdf_imports() {
    // Whatever nesting bound the fix picks must stay far above real files (< 10 levels).
    let text = nested_urdf(50);
    let model = urdf::from_str(&text).unwrap();
    assert_eq!(model.dof(), 0);
}
