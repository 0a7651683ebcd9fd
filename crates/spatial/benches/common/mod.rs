//! Shared pieces of the criterion benchmarks (`cargo bench -p spatial`): the benchmark models,
//! seeded states and the criterion settings. Each `benches/<algorithm>.rs` includes this module
//! with `mod common;`.
#![allow(dead_code)] // every bench uses a different subset

use criterion::Criterion;
use spatial::model::{BodySpec, Joint, JointLimits, ModelBuilder};
use spatial::random::{humanoid_tree, random_inertia, random_state, Rng};
use spatial::{Model, Transform};
use std::path::PathBuf;
use std::time::Duration;

/// Samples per batch benchmark (reported per sample through `Throughput::Elements`).
pub const BATCH: usize = 10_000;

/// Distinct states that the single-call benchmarks cycle through (small enough for L2).
pub const SINGLE_STATES: usize = 256;

/// Criterion settings that keep `cargo bench -p spatial` to a few minutes on 2 cores.
pub fn config() -> Criterion {
    Criterion::default()
        .sample_size(20)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2))
        .configure_from_args()
}

/// x, y, z as axis indices.
const X: usize = 0;
const Y: usize = 1;
const Z: usize = 2;

/// A tree of revolute joints about x, y or z given as `(name, parent, axis, offset)` rows, with
/// seeded random inertias (the same recipe as [`humanoid_tree`]).
fn axis_tree(seed: u64, root: &str, rows: &[(&str, &str, usize, [f64; 3])]) -> Model {
    let mut rng = Rng::new(seed);
    let mut builder = ModelBuilder::new(root).root_inertia(random_inertia(&mut rng));
    for &(name, parent, axis, offset) in rows {
        let mut a = nalgebra::Vector3::zeros();
        a[axis] = 1.0;
        builder.push_body(BodySpec {
            name: name.into(),
            joint_name: format!("{name}_joint"),
            joint: Joint::revolute(a).expect("unit axis"),
            parent: parent.into(),
            placement: Transform::new(
                nalgebra::Matrix3::identity(),
                nalgebra::Vector3::new(offset[0], offset[1], offset[2]),
            ),
            inertia: random_inertia(&mut rng),
            limits: JointLimits::default(),
        });
    }
    builder.build().expect("a valid tree")
}

/// 8 DoF: root = chest, two 4-DoF arms (shoulder pitch y, shoulder roll x, upper-arm yaw z,
/// elbow y), like the HOAP-3 upper body fixed at the chest.
pub fn two_arm_tree(seed: u64) -> Model {
    axis_tree(
        seed,
        "chest",
        &[
            ("r_shoulder_pitch", "chest", Y, [0.0, -0.111, 0.125]),
            ("r_shoulder_roll", "r_shoulder_pitch", X, [0.0, 0.0, 0.0]),
            ("r_upper_arm_yaw", "r_shoulder_roll", Z, [0.0, 0.0, -0.111]),
            ("r_elbow", "r_upper_arm_yaw", Y, [0.0, 0.0, 0.0]),
            ("l_shoulder_pitch", "chest", Y, [0.0, 0.111, 0.125]),
            ("l_shoulder_roll", "l_shoulder_pitch", X, [0.0, 0.0, 0.0]),
            ("l_upper_arm_yaw", "l_shoulder_roll", Z, [0.0, 0.0, -0.111]),
            ("l_elbow", "l_upper_arm_yaw", Y, [0.0, 0.0, 0.0]),
        ],
    )
}

/// 34 DoF: the [`humanoid_tree`] shape fixed at a sole, with a toe joint on each foot, a
/// 3-DoF waist, 7-DoF arms (3-DoF wrists) and a 3-DoF neck. The same shape as
/// `benches/compare_pinocchio/gen_urdf.py --shape humanoid34`.
pub fn humanoid34_tree(seed: u64) -> Model {
    axis_tree(
        seed,
        "support_sole",
        &[
            ("s_toe", "support_sole", Y, [0.03, 0.0, 0.0]),
            ("s_ankle_roll", "s_toe", X, [-0.03, 0.0, 0.04]),
            ("s_ankle_pitch", "s_ankle_roll", Y, [0.0, 0.0, 0.0]),
            ("s_knee", "s_ankle_pitch", Y, [0.0, 0.0, 0.105]),
            ("s_hip_pitch", "s_knee", Y, [0.0, 0.0, 0.105]),
            ("s_hip_roll", "s_hip_pitch", X, [0.0, 0.0, 0.0]),
            ("pelvis", "s_hip_roll", Z, [0.0, 0.039, 0.055]),
            ("f_hip_yaw", "pelvis", Z, [0.0, 0.039, -0.055]),
            ("f_hip_roll", "f_hip_yaw", X, [0.0, 0.0, 0.0]),
            ("f_hip_pitch", "f_hip_roll", Y, [0.0, 0.0, 0.0]),
            ("f_knee", "f_hip_pitch", Y, [0.0, 0.0, -0.105]),
            ("f_ankle_pitch", "f_knee", Y, [0.0, 0.0, -0.105]),
            ("f_ankle_roll", "f_ankle_pitch", X, [0.0, 0.0, 0.0]),
            ("f_toe", "f_ankle_roll", Y, [0.03, 0.0, -0.04]),
            ("waist_yaw", "pelvis", Z, [0.0, 0.0, 0.05]),
            ("waist_roll", "waist_yaw", X, [0.0, 0.0, 0.0]),
            ("chest", "waist_roll", Y, [0.0, 0.0, 0.0]),
            ("r_shoulder_pitch", "chest", Y, [0.0, -0.111, 0.125]),
            ("r_shoulder_roll", "r_shoulder_pitch", X, [0.0, 0.0, 0.0]),
            ("r_upper_arm_yaw", "r_shoulder_roll", Z, [0.0, 0.0, -0.111]),
            ("r_elbow", "r_upper_arm_yaw", Y, [0.0, 0.0, 0.0]),
            ("r_wrist_yaw", "r_elbow", Z, [0.0, 0.0, -0.1]),
            ("r_wrist_pitch", "r_wrist_yaw", Y, [0.0, 0.0, 0.0]),
            ("r_wrist_roll", "r_wrist_pitch", X, [0.0, 0.0, -0.03]),
            ("l_shoulder_pitch", "chest", Y, [0.0, 0.111, 0.125]),
            ("l_shoulder_roll", "l_shoulder_pitch", X, [0.0, 0.0, 0.0]),
            ("l_upper_arm_yaw", "l_shoulder_roll", Z, [0.0, 0.0, -0.111]),
            ("l_elbow", "l_upper_arm_yaw", Y, [0.0, 0.0, 0.0]),
            ("l_wrist_yaw", "l_elbow", Z, [0.0, 0.0, -0.1]),
            ("l_wrist_pitch", "l_wrist_yaw", Y, [0.0, 0.0, 0.0]),
            ("l_wrist_roll", "l_wrist_pitch", X, [0.0, 0.0, -0.03]),
            ("head_pan", "chest", Z, [0.0, 0.0, 0.125]),
            ("head_tilt", "head_pan", Y, [0.0, 0.0, 0.103]),
            ("head_roll", "head_tilt", X, [0.0, 0.0, 0.0]),
        ],
    )
}

/// `models/hoap3.urdf` (26 DoF, fixed at WAIST).
pub fn hoap3() -> Model {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../models/hoap3.urdf");
    spatial::model::urdf::from_file(&path)
        .unwrap_or_else(|e| panic!("cannot load {}: {e}", path.display()))
}

/// The benchmark models, labelled `name/DoF`.
pub fn models() -> Vec<(String, Model)> {
    let mut out = vec![
        ("two_arm".to_string(), two_arm_tree(7)),
        ("humanoid".to_string(), humanoid_tree(7)),
        ("hoap3".to_string(), hoap3()),
        ("humanoid34".to_string(), humanoid34_tree(7)),
    ];
    for (name, model) in &mut out {
        *name = format!("{name}/{}", model.dof());
    }
    out
}

/// `count` seeded states, each `(q, q̇, x)` with x = q̈ or τ, as flat row-major arrays
/// (the layout of [`spatial::batch`]).
pub struct States {
    pub dof: usize,
    pub count: usize,
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub x: Vec<f64>,
}

impl States {
    pub fn new(dof: usize, count: usize, seed: u64) -> States {
        let mut rng = Rng::new(seed);
        let (mut q, mut qd, mut x) = (Vec::new(), Vec::new(), Vec::new());
        for _ in 0..count {
            let (a, b, c) = random_state(&mut rng, dof);
            q.extend(a);
            qd.extend(b);
            x.extend(c);
        }
        States {
            dof,
            count,
            q,
            qd,
            x,
        }
    }

    /// The k-th state as slices `(q, q̇, x)`.
    #[inline]
    pub fn get(&self, k: usize) -> (&[f64], &[f64], &[f64]) {
        let r = k * self.dof..(k + 1) * self.dof;
        (&self.q[r.clone()], &self.qd[r.clone()], &self.x[r])
    }
}

/// Benchmarks one algorithm on every model: `<group>/single/<model>` (one call on a state
/// cycled from [`SINGLE_STATES`]) and `<group>/batch/<model>` ([`BATCH`] samples through
/// `spatial::batch` on the default rayon pool, reported per sample).
///
/// `single(model, data, q, qd, x)` runs one call and returns a value that depends on the result;
/// `batch(model, states, out)` runs the batch into `out`, `out_width(dof)` values per sample.
pub fn bench_algorithm(
    c: &mut Criterion,
    group: &str,
    single: impl Fn(&Model, &mut spatial::Data, &[f64], &[f64], &[f64]) -> f64,
    batch: impl Fn(&Model, &States, &mut [f64]),
    out_width: impl Fn(usize) -> usize,
) {
    use criterion::{BenchmarkId, SamplingMode, Throughput};
    use std::hint::black_box;
    let models = models();
    {
        let mut g = c.benchmark_group(format!("{group}/single"));
        for (name, model) in &models {
            let states = States::new(model.dof(), SINGLE_STATES, 1);
            let mut data = spatial::Data::new(model);
            g.throughput(Throughput::Elements(1));
            g.bench_function(BenchmarkId::from_parameter(name), |b| {
                let mut k = 0;
                b.iter(|| {
                    let (q, qd, x) = states.get(k);
                    k = (k + 1) % SINGLE_STATES;
                    black_box(single(model, &mut data, black_box(q), qd, x))
                })
            });
        }
        g.finish();
    }
    {
        let mut g = c.benchmark_group(format!("{group}/batch"));
        // One batch takes 10–100 ms: flat sampling keeps 10 samples within the 2 s.
        g.sample_size(10).sampling_mode(SamplingMode::Flat);
        for (name, model) in &models {
            let states = States::new(model.dof(), BATCH, 2);
            let mut out = vec![0.0; BATCH * out_width(model.dof())];
            g.throughput(Throughput::Elements(BATCH as u64));
            g.bench_function(BenchmarkId::from_parameter(name), |b| {
                b.iter(|| {
                    batch(model, black_box(&states), &mut out);
                    black_box(out[0])
                })
            });
        }
        g.finish();
    }
}
