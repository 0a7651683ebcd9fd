//! Multibody ZMP: static CoM projection, and the cart-table formula for a point mass.
use nalgebra::{Matrix3, Vector3};
use spatial::algorithms::zmp::{support_wrench, zmp};
use spatial::model::{BodySpec, Joint, JointLimits, ModelBuilder};
use spatial::random::{random_tree, Rng, TreeOptions};
use spatial::{center_of_mass, Data, Inertia, Transform};

#[test]
fn static_zmp_is_the_ground_projection_of_the_centre_of_mass() {
    for seed in 0..20 {
        let model = random_tree(seed, 12, &TreeOptions::default());
        let n = model.dof();
        let mut data = Data::new(&model);
        let q = Rng::new(seed).vec(n, 1.0);
        let z = vec![0.0; n];
        let com = center_of_mass(&model, &mut data, &q);
        let w = support_wrench(&model, &mut data, &q, &z, &z);
        assert!((w.linear - Vector3::new(0.0, 0.0, 9.81 * model.total_mass())).norm() < 1e-11);
        let p = zmp(
            &model,
            &mut data,
            &q,
            &z,
            &z,
            &Vector3::new(0.0, 0.0, -0.3),
            &Vector3::z(),
        )
        .unwrap();
        assert!(
            (p - Vector3::new(com.x, com.y, -0.3)).norm() < 1e-12,
            "seed {seed}: {p:?} vs {com:?}"
        );
    }
}

#[test]
fn a_point_mass_on_three_sliders_gives_the_cart_table_zmp() {
    // x, y, z prismatic joints carry a 3 kg point mass: p = x − z ẍ / (z̈ + g).
    let slider = |name: &str, parent: &str, axis: Vector3<f64>, mass: f64| BodySpec {
        name: name.into(),
        joint_name: format!("{name}_joint"),
        joint: Joint::prismatic(axis).unwrap(),
        parent: parent.into(),
        placement: Transform::IDENTITY,
        inertia: Inertia::from_com(mass, Vector3::zeros(), Matrix3::zeros()),
        limits: JointLimits::default(),
    };
    let model = ModelBuilder::new("ground")
        .body(slider("sx", "ground", Vector3::x(), 0.0))
        .body(slider("sy", "sx", Vector3::y(), 0.0))
        .body(slider("sz", "sy", Vector3::z(), 3.0))
        .build()
        .unwrap();
    let mut data = Data::new(&model);
    let (q, qd, qdd) = ([0.1, -0.05, 0.32], [0.3, 0.1, 0.0], [1.5, -0.7, 0.4]);
    let p = zmp(
        &model,
        &mut data,
        &q,
        &qd,
        &qdd,
        &Vector3::zeros(),
        &Vector3::z(),
    )
    .unwrap();
    let k = q[2] / (qdd[2] + 9.81);
    assert!((p.x - (q[0] - k * qdd[0])).abs() < 1e-15);
    assert!((p.y - (q[1] - k * qdd[1])).abs() < 1e-15);
    assert_eq!(p.z, 0.0);
    // Free fall: no normal force, no ZMP.
    assert!(zmp(
        &model,
        &mut data,
        &q,
        &qd,
        &[0.0, 0.0, -9.81],
        &Vector3::zeros(),
        &Vector3::z()
    )
    .is_err());
}
