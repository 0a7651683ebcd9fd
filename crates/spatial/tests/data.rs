//! A `Data` knows the model it was made for: every algorithm refuses the workspace of another
//! model with a panic that names the algorithm, and accepts that of a clone.
use spatial::random::{humanoid_tree, random_tree, TreeOptions};
use spatial::{Data, Location, Model};
use std::panic::{catch_unwind, AssertUnwindSafe};

/// The panic message of `f`, which must panic.
fn panic_message(f: impl FnOnce()) -> String {
    let err = catch_unwind(AssertUnwindSafe(f)).expect_err("should panic");
    err.downcast_ref::<String>()
        .cloned()
        .or_else(|| err.downcast_ref::<&str>().map(|s| s.to_string()))
        .unwrap_or_default()
}

/// A call whose result the test does not read.
fn ignore<T>(_: T) {}

/// An algorithm call on a workspace.
type Call<'a> = Box<dyn Fn(&mut Data) + 'a>;

fn zeros(m: &Model) -> Vec<f64> {
    vec![0.0; m.dof()]
}

#[test]
fn the_data_of_another_model_is_refused_by_every_algorithm() {
    // Same shape (23 DoF, same tree), other inertias: only the identity tells them apart.
    let (a, b) = (humanoid_tree(1), humanoid_tree(2));
    assert_eq!(a.dof(), b.dof());
    let mut data = Data::new(&a);
    assert!(data.is_for(&a) && !data.is_for(&b));
    let z = zeros(&b);
    let calls: Vec<(&str, Call)> = vec![
        (
            "rnea",
            Box::new(|d| ignore(spatial::rnea(&b, d, &z, &z, &z, None))),
        ),
        (
            "nonlinear_effects",
            Box::new(|d| ignore(spatial::nonlinear_effects(&b, d, &z, &z, None))),
        ),
        (
            "gravity_torques",
            Box::new(|d| ignore(spatial::gravity_torques(&b, d, &z))),
        ),
        ("crba", Box::new(|d| ignore(spatial::crba(&b, d, &z)))),
        ("ltdl", Box::new(|d| ignore(spatial::ltdl(&b, d)))),
        (
            "ltdl_solve",
            Box::new(|d| spatial::ltdl_solve(&b, d, &mut z.clone())),
        ),
        (
            "ltdl_factors",
            Box::new(|d| ignore(spatial::ltdl_factors(&b, d))),
        ),
        (
            "forward_dynamics_crba",
            Box::new(|d| ignore(spatial::forward_dynamics_crba(&b, d, &z, &z, &z, None))),
        ),
        (
            "aba",
            Box::new(|d| ignore(spatial::aba(&b, d, &z, &z, &z, None))),
        ),
        (
            "forward_kinematics",
            Box::new(|d| spatial::forward_kinematics(&b, d, &z)),
        ),
        (
            "pose_of",
            Box::new(|d| ignore(spatial::pose_of(&b, d, Location::Body(0)))),
        ),
        (
            "point_jacobian",
            Box::new(|d| {
                let mut j = nalgebra::DMatrix::zeros(6, b.dof());
                let p = nalgebra::Vector3::zeros();
                spatial::point_jacobian(&b, d, Location::Body(3), &p, &mut j)
            }),
        ),
        (
            "kinetic_energy",
            Box::new(|d| ignore(spatial::kinetic_energy(&b, d, &z, &z))),
        ),
        (
            "center_of_mass",
            Box::new(|d| ignore(spatial::center_of_mass(&b, d, &z))),
        ),
        (
            "support_wrench",
            Box::new(|d| ignore(spatial::algorithms::zmp::support_wrench(&b, d, &z, &z, &z))),
        ),
    ];
    for (name, call) in &calls {
        let msg = panic_message(|| call(&mut data));
        assert!(
            msg.starts_with(&format!("{name}: this Data was made for another model")),
            "{name}: {msg}"
        );
        assert!(msg.contains("Data::new(&model)"), "{msg}");
    }
    // The workspace is still good for its own model.
    let za = zeros(&a);
    spatial::rnea(&a, &mut data, &za, &za, &za, None);
    spatial::aba(&a, &mut data, &za, &za, &za, None).unwrap();
}

#[test]
fn a_clone_is_the_same_model_a_transformed_one_is_not() {
    let a = random_tree(4, 7, &TreeOptions::default());
    let mut data = Data::new(&a);
    let clone = a.clone();
    let z = zeros(&a);
    assert!(data.is_for(&clone));
    let tau = spatial::rnea(&clone, &mut data, &z, &z, &z, None).to_vec();
    assert_eq!(tau, spatial::rnea(&a, &mut Data::new(&a), &z, &z, &z, None));
    let heavier = a.with_gravity(nalgebra::Vector3::new(0.0, 0.0, -20.0));
    assert!(!data.is_for(&heavier));
    let msg = panic_message(|| ignore(spatial::gravity_torques(&heavier, &mut data, &z)));
    assert!(
        msg.starts_with("gravity_torques: this Data was made for another model"),
        "{msg}"
    );
    // A different shape is refused before anything is read.
    let bigger = random_tree(4, 9, &TreeOptions::default());
    let zb = zeros(&bigger);
    let msg = panic_message(|| ignore(spatial::crba(&bigger, &mut data, &zb)));
    assert!(
        msg.starts_with("crba: this Data was made for another model"),
        "{msg}"
    );
}

#[test]
fn accessors_read_the_results() {
    let m = humanoid_tree(5);
    let mut data = Data::new(&m);
    let q: Vec<f64> = (0..m.dof()).map(|i| 0.1 * i as f64).collect();
    let tau = spatial::rnea(&m, &mut data, &q, &q, &q, None).to_vec();
    assert_eq!(data.tau(), &tau[..]);
    assert_eq!(data.transforms().len(), m.dof());
    assert_eq!(data.velocities().len(), m.dof());
    assert_eq!(data.accelerations().len(), m.dof());
    // τ_i = S_iᵀ f_i.
    for (i, b) in m.bodies().iter().enumerate() {
        assert_eq!(b.joint.project(&data.joint_forces()[i]), tau[i]);
    }
    let h = spatial::crba(&m, &mut data, &q).clone();
    assert_eq!(data.mass_matrix(), &h);
    let qdd = spatial::aba(&m, &mut data, &q, &q, &tau, None)
        .unwrap()
        .to_vec();
    assert_eq!(data.qdd(), &qdd[..]);
    spatial::forward_kinematics(&m, &mut data, &q);
    assert_eq!(data.body_poses().len(), m.dof());
    assert_eq!(data.frame_poses().len(), m.frames().len());
    let last = m.dof() - 1;
    assert_eq!(
        spatial::pose_of(&m, &data, Location::Body(last)).translation,
        data.body_poses()[last].translation
    );
}
