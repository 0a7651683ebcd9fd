//! Shared helpers of the integration tests.
#![allow(dead_code)]
use nalgebra::DMatrix;

/// max |a − b| / max(1, max |b|): relative error of a vector against a reference.
pub fn rel_err(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let scale = b.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
        / scale
}

/// Relative error of a matrix against a reference (max-norm).
pub fn rel_err_mat(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    rel_err(a.as_slice(), b.as_slice())
}

use spatial::{aba, crba, rnea, Data, Model};

/// For each joint of `a`, its index in `b` (by name).
pub fn joint_map(a: &Model, b: &Model) -> Vec<usize> {
    a.joint_names()
        .map(|n| {
            b.joint_index(n)
                .unwrap_or_else(|| panic!("joint {n} missing"))
        })
        .collect()
}

/// Permutes a vector given in `a`'s joint order into `b`'s.
pub fn to_order(v: &[f64], map: &[usize]) -> Vec<f64> {
    let mut out = vec![0.0; v.len()];
    for (i, &j) in map.iter().enumerate() {
        out[j] = v[i];
    }
    out
}

/// Max relative difference of RNEA, CRBA and ABA between two models of the same joints (matched
/// by name) at the state (q, q̇, q̈) given in `a`'s order.
pub fn dynamics_difference(a: &Model, b: &Model, q: &[f64], qd: &[f64], qdd: &[f64]) -> f64 {
    let map = joint_map(a, b);
    let (qb, qdb, qddb) = (to_order(q, &map), to_order(qd, &map), to_order(qdd, &map));
    let mut da = Data::new(a);
    let mut db = Data::new(b);
    let ta = rnea(a, &mut da, q, qd, qdd, None).to_vec();
    let tb = rnea(b, &mut db, &qb, &qdb, &qddb, None).to_vec();
    let mut worst = rel_err(&to_order(&ta, &map), &tb);
    let ha = crba(a, &mut da, q).clone();
    let hb = crba(b, &mut db, &qb).clone();
    let n = a.dof();
    let mut ha_b = nalgebra::DMatrix::zeros(n, n);
    for i in 0..n {
        for j in 0..n {
            ha_b[(map[i], map[j])] = ha[(i, j)];
        }
    }
    worst = worst.max(rel_err_mat(&ha_b, &hb));
    let aa = aba(a, &mut da, q, qd, &ta, None).unwrap().to_vec();
    let ab = aba(b, &mut db, &qb, &qdb, &tb, None).unwrap().to_vec();
    worst.max(rel_err(&to_order(&aa, &map), &ab))
}

/// A random tree whose placements mix the identity, signed axis permutations (as URDF quarter
/// turns give, with rpy rounding) and general rotations; ±x/±y/±z and general axes, revolute
/// and prismatic joints; placement offsets zero, along one axis, or general. In the canonical
/// body frames of the CRBA this exercises its fast path (a revolute joint about `σ e_k`, σ = ±1,
/// every k and kind of offset) next to the general one.
pub fn quarter_turn_tree(seed: u64) -> Model {
    use nalgebra::{Matrix3, Vector3};
    use spatial::model::{rotation_about, BodySpec, Joint, JointLimits, ModelBuilder};
    use spatial::random::{random_inertia, Rng};
    use spatial::Transform;
    let mut rng = Rng::new(seed);
    let quarter = |rng: &mut Rng| {
        let mut r = Matrix3::identity();
        for axis in [Vector3::x(), Vector3::y(), Vector3::z()] {
            let turns = rng.below(4) as f64;
            r *= rotation_about(&axis, turns * std::f64::consts::FRAC_PI_2);
        }
        r
    };
    let n = 2 + rng.below(24);
    let mut builder = ModelBuilder::new("base").root_inertia(random_inertia(&mut rng));
    for i in 0..n {
        let parent = if i == 0 || rng.uniform() < 0.2 {
            "base".to_string()
        } else {
            format!("b{}", rng.below(i))
        };
        let rotation = match rng.below(5) {
            0 => Matrix3::identity(),
            1..=3 => quarter(&mut rng),
            _ => rotation_about(&rng.vector3(1.0).normalize(), rng.range(-3.0, 3.0)),
        };
        let mut axis = Vector3::zeros();
        if rng.uniform() < 0.85 {
            axis[rng.below(3)] = if rng.uniform() < 0.5 { 1.0 } else { -1.0 };
        } else {
            axis = rng.vector3(1.0);
        }
        let joint = if rng.uniform() < 0.1 {
            Joint::prismatic(axis).unwrap()
        } else {
            Joint::revolute(axis).unwrap()
        };
        let offset = match rng.below(3) {
            0 => Vector3::zeros(),
            1 => {
                let mut v = Vector3::zeros();
                v[rng.below(3)] = rng.range(-0.3, 0.3);
                v
            }
            _ => rng.vector3(0.3),
        };
        builder.push_body(BodySpec {
            name: format!("b{i}"),
            joint_name: format!("j{i}"),
            joint,
            parent,
            placement: Transform::from_pose(&rotation, &offset),
            inertia: random_inertia(&mut rng),
            limits: JointLimits::default(),
        });
    }
    builder.build().unwrap()
}
