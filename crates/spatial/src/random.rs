//! Seeded random models and states for tests, benchmarks and `rigidtree bench`.
//!
//! A small SplitMix64 generator keeps this usable without `std` and reproducible across
//! platforms: the same seed gives the same model everywhere.
use crate::algebra::{Inertia, Transform};
use crate::model::{
    rotation_from_rpy, BodySpec, Joint, JointKind, JointLimits, Model, ModelBuilder,
};
use alloc::format;
use alloc::vec::Vec;
#[allow(unused_imports)] // sqrt, sin_cos without std
use nalgebra::ComplexField;
use nalgebra::{Matrix3, Vector3};

/// SplitMix64: a tiny, fast, seedable generator (not for cryptography).
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    /// A generator from a seed.
    pub fn new(seed: u64) -> Self {
        Rng(seed ^ 0x9E37_79B9_7F4A_7C15)
    }
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }
    /// Uniform integer in [0, n).
    pub fn below(&mut self, n: usize) -> usize {
        (self.uniform() * n as f64) as usize % n.max(1)
    }
    /// A vector with components uniform in [−s, s).
    pub fn vector3(&mut self, s: f64) -> Vector3<f64> {
        Vector3::new(self.range(-s, s), self.range(-s, s), self.range(-s, s))
    }
    /// n values uniform in [−s, s).
    pub fn vec(&mut self, n: usize, s: f64) -> Vec<f64> {
        (0..n).map(|_| self.range(-s, s)).collect()
    }
}

/// What kind of random tree to make.
#[derive(Clone, Debug)]
pub struct TreeOptions {
    /// Probability that a body's parent is the previous body (a chain); otherwise uniform.
    pub chain_probability: f64,
    /// Probability of a prismatic joint.
    pub prismatic_probability: f64,
    /// Probability that an axis is ±x, ±y or ±z (the fast paths) rather than general.
    pub aligned_axis_probability: f64,
}

impl Default for TreeOptions {
    fn default() -> Self {
        TreeOptions {
            chain_probability: 0.5,
            prismatic_probability: 0.15,
            aligned_axis_probability: 0.5,
        }
    }
}

/// A random physically valid inertia: mass in [0.2, 2) kg, CoM within 0.2 m, principal moments
/// that satisfy the triangle inequality, randomly rotated.
pub fn random_inertia(rng: &mut Rng) -> Inertia {
    let mass = rng.range(0.2, 2.0);
    let com = rng.vector3(0.2);
    // Principal moments from a random point-mass distribution satisfy the triangle inequality.
    let (a, b, c) = (
        rng.range(0.01, 0.1),
        rng.range(0.01, 0.1),
        rng.range(0.01, 0.1),
    );
    let d = Matrix3::from_diagonal(&Vector3::new(b + c, a + c, a + b)) * mass;
    let r = rotation_from_rpy(
        rng.range(-3.0, 3.0),
        rng.range(-1.5, 1.5),
        rng.range(-3.0, 3.0),
    );
    Inertia::from_com(mass, com, r * d * r.transpose())
}

fn random_axis(rng: &mut Rng, aligned_probability: f64) -> Vector3<f64> {
    if rng.uniform() < aligned_probability {
        let mut v = Vector3::zeros();
        v[rng.below(3)] = if rng.uniform() < 0.5 { -1.0 } else { 1.0 };
        v
    } else {
        loop {
            let v = rng.vector3(1.0);
            if v.norm() > 0.2 {
                return v / v.norm();
            }
        }
    }
}

/// A random tree of `n` bodies with names `link{i}` / `joint{i}` and a massive root `base`.
pub fn random_tree(seed: u64, n: usize, options: &TreeOptions) -> Model {
    let mut rng = Rng::new(seed);
    let mut builder = ModelBuilder::new("base").root_inertia(random_inertia(&mut rng));
    for i in 0..n {
        let parent = if i == 0 {
            "base".into()
        } else if rng.uniform() < options.chain_probability {
            format!("link{}", i - 1)
        } else {
            match rng.below(i + 1) {
                0 => "base".into(),
                k => format!("link{}", k - 1),
            }
        };
        let kind = if rng.uniform() < options.prismatic_probability {
            JointKind::Prismatic
        } else {
            JointKind::Revolute
        };
        let joint = Joint::with_kind(
            kind,
            random_axis(&mut rng, options.aligned_axis_probability),
        )
        .expect("non-zero axis");
        let rotation = rotation_from_rpy(
            rng.range(-3.0, 3.0),
            rng.range(-1.5, 1.5),
            rng.range(-3.0, 3.0),
        );
        let placement = Transform::from_pose(&rotation, &rng.vector3(0.5));
        builder.push_body(BodySpec {
            name: format!("link{i}"),
            joint_name: format!("joint{i}"),
            joint,
            parent,
            placement,
            inertia: random_inertia(&mut rng),
            limits: JointLimits::default(),
        });
    }
    builder.build().expect("a random tree is valid")
}

/// A humanoid-shaped tree with axes along x, y or z, fixed at a sole: a support leg of 6 joints
/// from the root, then (from the pelvis) the other leg of 6, the waist, two arms of 4 and two
/// head joints: 23 DoF, like HOAP-3 in single support.
pub fn humanoid_tree(seed: u64) -> Model {
    let mut rng = Rng::new(seed);
    let mut builder = ModelBuilder::new("support_sole").root_inertia(random_inertia(&mut rng));
    let mut add = |builder: &mut ModelBuilder,
                   name: &str,
                   parent: &str,
                   axis: usize,
                   offset: Vector3<f64>| {
        let mut a = Vector3::zeros();
        a[axis] = 1.0;
        builder.push_body(BodySpec {
            name: name.into(),
            joint_name: format!("{name}_joint"),
            joint: Joint::revolute(a).unwrap(),
            parent: parent.into(),
            placement: Transform::new(Matrix3::identity(), offset),
            inertia: random_inertia(&mut rng),
            limits: JointLimits::default(),
        });
    };
    let (x, y, z) = (0, 1, 2);
    let up = |h: f64| Vector3::new(0.0, 0.0, h);
    let chain: [(&str, &str, usize, Vector3<f64>); 23] = [
        ("s_ankle_roll", "support_sole", x, up(0.04)),
        ("s_ankle_pitch", "s_ankle_roll", y, up(0.0)),
        ("s_knee", "s_ankle_pitch", y, up(0.105)),
        ("s_hip_pitch", "s_knee", y, up(0.105)),
        ("s_hip_roll", "s_hip_pitch", x, up(0.0)),
        ("pelvis", "s_hip_roll", z, Vector3::new(0.0, 0.039, 0.055)),
        ("f_hip_yaw", "pelvis", z, Vector3::new(0.0, 0.039, -0.055)),
        ("f_hip_roll", "f_hip_yaw", x, up(0.0)),
        ("f_hip_pitch", "f_hip_roll", y, up(0.0)),
        ("f_knee", "f_hip_pitch", y, up(-0.105)),
        ("f_ankle_pitch", "f_knee", y, up(-0.105)),
        ("f_ankle_roll", "f_ankle_pitch", x, up(0.0)),
        ("chest", "pelvis", y, up(0.0)),
        (
            "r_shoulder_pitch",
            "chest",
            y,
            Vector3::new(0.0, -0.111, 0.125),
        ),
        ("r_shoulder_roll", "r_shoulder_pitch", x, up(0.0)),
        ("r_upper_arm_yaw", "r_shoulder_roll", z, up(-0.111)),
        ("r_elbow", "r_upper_arm_yaw", y, up(0.0)),
        (
            "l_shoulder_pitch",
            "chest",
            y,
            Vector3::new(0.0, 0.111, 0.125),
        ),
        ("l_shoulder_roll", "l_shoulder_pitch", x, up(0.0)),
        ("l_upper_arm_yaw", "l_shoulder_roll", z, up(-0.111)),
        ("l_elbow", "l_upper_arm_yaw", y, up(0.0)),
        ("head_pan", "chest", z, up(0.125)),
        ("head_tilt", "head_pan", y, up(0.103)),
    ];
    for (name, parent, axis, offset) in chain {
        add(&mut builder, name, parent, axis, offset);
    }
    builder.build().expect("the humanoid tree is valid")
}

/// A random state `(q, q̇, q̈)` with components uniform in [−1, 1).
pub fn random_state(rng: &mut Rng, dof: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    (rng.vec(dof, 1.0), rng.vec(dof, 1.0), rng.vec(dof, 1.0))
}

/// A random configuration of `model`: joints uniform within their position limits (else in
/// [−1, 1)), and with a floating base a position in [−1, 1)³ and a uniformly distributed unit
/// quaternion (Shoemake's method). Length nq.
pub fn random_configuration(model: &Model, rng: &mut Rng) -> Vec<f64> {
    let mut q = Vec::with_capacity(model.nq());
    if model.is_floating() {
        q.extend_from_slice(&random_base_pose(rng));
    }
    for b in model.bodies() {
        q.push(match b.limits.position {
            Some([lo, hi]) if lo.is_finite() && hi.is_finite() && lo < hi => rng.range(lo, hi),
            _ => rng.range(-1.0, 1.0),
        });
    }
    q
}

/// A random floating-base pose `[x, y, z, qx, qy, qz, qw]`: a position uniform in [−1, 1)³ and
/// a uniformly distributed unit quaternion (Shoemake's method).
pub fn random_base_pose(rng: &mut Rng) -> [f64; 7] {
    let p = rng.vector3(1.0);
    let (u1, u2, u3) = (rng.uniform(), rng.uniform(), rng.uniform());
    let tau = 2.0 * core::f64::consts::PI;
    let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
    let (s2, c2) = (tau * u2).sin_cos();
    let (s3, c3) = (tau * u3).sin_cos();
    [p.x, p.y, p.z, a * s2, a * c2, b * s3, b * c3]
}

/// A random state `(q, q̇, q̈)` of `model`: [`random_configuration`], and q̇, q̈ with nv
/// components uniform in [−1, 1).
pub fn random_model_state(model: &Model, rng: &mut Rng) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let q = random_configuration(model, rng);
    (q, rng.vec(model.nv(), 1.0), rng.vec(model.nv(), 1.0))
}
