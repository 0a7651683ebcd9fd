//! Closed-form cases: a single pendulum and a planar double pendulum.
use approx::assert_relative_eq;
use nalgebra::{Matrix3, Vector3};
use spatial::model::{BodySpec, Joint, JointLimits, ModelBuilder};
use spatial::{
    aba, crba, forward_dynamics_crba, gravity_torques, rnea, Data, Inertia, Model, Transform,
};

const G: f64 = 9.81;

/// Pendulum about the world y axis; rod along the body's −z of length l, point mass m plus a
/// rotational inertia `i_c` about the CoM around y. q = 0 hangs straight down.
fn pendulum(m: f64, l: f64, i_c: f64) -> Model {
    ModelBuilder::new("world")
        .revolute(
            "bob",
            "hinge",
            "world",
            Transform::IDENTITY,
            Vector3::y(),
            Inertia::from_com(
                m,
                Vector3::new(0.0, 0.0, -l),
                Matrix3::from_diagonal(&Vector3::new(i_c, i_c, i_c)),
            ),
        )
        .unwrap()
        .build()
        .unwrap()
}

#[test]
fn single_pendulum_closed_form() {
    let (m, l, ic) = (1.7, 0.45, 0.013);
    let model = pendulum(m, l, ic);
    let mut data = Data::new(&model);
    for &(q, qd, qdd) in &[
        (0.3, -1.2, 2.5),
        (-2.0, 0.7, -0.4),
        (std::f64::consts::FRAC_PI_2, 3.0, 0.0),
    ] {
        // Rotating +q about +y moves the bob (at −l z) towards −x: the gravity torque is
        // τ = (I_c + m l²) q̈ + m g l sin q.
        let expected = (ic + m * l * l) * qdd + m * G * l * f64::sin(q);
        let tau = rnea(&model, &mut data, &[q], &[qd], &[qdd], None)[0];
        assert_relative_eq!(tau, expected, max_relative = 1e-14, epsilon = 1e-14);
        let h = crba(&model, &mut data, &[q])[(0, 0)];
        assert_relative_eq!(h, ic + m * l * l, max_relative = 1e-14);
        let a = aba(&model, &mut data, &[q], &[qd], &[tau], None).unwrap()[0];
        assert_relative_eq!(a, qdd, max_relative = 1e-12, epsilon = 1e-12);
        let a = forward_dynamics_crba(&model, &mut data, &[q], &[qd], &[tau], None).unwrap()[0];
        assert_relative_eq!(a, qdd, max_relative = 1e-12, epsilon = 1e-12);
    }
}

/// Planar double pendulum in the x–z plane, joints about +y, point masses at the link tips,
/// q measured from the downward vertical. Textbook H, C, G.
#[test]
fn double_pendulum_closed_form() {
    let (m1, m2, l1, l2) = (1.3, 0.8, 0.6, 0.4);
    let point = |m: f64, l: f64| Inertia::from_com(m, Vector3::new(0.0, 0.0, -l), Matrix3::zeros());
    let model = ModelBuilder::new("world")
        .body(BodySpec {
            name: "upper".into(),
            joint_name: "shoulder".into(),
            joint: Joint::revolute(Vector3::y()).unwrap(),
            parent: "world".into(),
            placement: Transform::IDENTITY,
            inertia: point(m1, l1),
            limits: JointLimits::default(),
        })
        .body(BodySpec {
            name: "lower".into(),
            joint_name: "elbow".into(),
            joint: Joint::revolute(Vector3::y()).unwrap(),
            parent: "upper".into(),
            placement: Transform::new(Matrix3::identity(), Vector3::new(0.0, 0.0, -l1)),
            inertia: point(m2, l2),
            limits: JointLimits::default(),
        })
        .build()
        .unwrap();
    let mut data = Data::new(&model);
    let (q1, q2, qd1, qd2, qdd1, qdd2) = (0.4, -0.9, 1.1, -0.6, 0.3, 2.0);
    let c2 = f64::cos(q2);
    let s2 = f64::sin(q2);
    let h11 = (m1 + m2) * l1 * l1 + m2 * l2 * l2 + 2.0 * m2 * l1 * l2 * c2;
    let h12 = m2 * l2 * l2 + m2 * l1 * l2 * c2;
    let h22 = m2 * l2 * l2;
    let h = crba(&model, &mut data, &[q1, q2]).clone();
    assert_relative_eq!(h[(0, 0)], h11, max_relative = 1e-14);
    assert_relative_eq!(h[(0, 1)], h12, max_relative = 1e-14);
    assert_relative_eq!(h[(1, 0)], h12, max_relative = 1e-14);
    assert_relative_eq!(h[(1, 1)], h22, max_relative = 1e-14);
    let g1 = (m1 + m2) * G * l1 * f64::sin(q1) + m2 * G * l2 * f64::sin(q1 + q2);
    let g2 = m2 * G * l2 * f64::sin(q1 + q2);
    let g = gravity_torques(&model, &mut data, &[q1, q2]).to_vec();
    assert_relative_eq!(g[0], g1, max_relative = 1e-14);
    assert_relative_eq!(g[1], g2, max_relative = 1e-14);
    let c1 = -m2 * l1 * l2 * s2 * (2.0 * qd1 * qd2 + qd2 * qd2);
    let c2v = m2 * l1 * l2 * s2 * qd1 * qd1;
    let tau = rnea(
        &model,
        &mut data,
        &[q1, q2],
        &[qd1, qd2],
        &[qdd1, qdd2],
        None,
    )
    .to_vec();
    assert_relative_eq!(
        tau[0],
        h11 * qdd1 + h12 * qdd2 + c1 + g1,
        max_relative = 1e-13
    );
    assert_relative_eq!(
        tau[1],
        h12 * qdd1 + h22 * qdd2 + c2v + g2,
        max_relative = 1e-13
    );
}
