//! Centroidal dynamics: `A_G q̇` against the sum of the body momenta, `ḣ_G` against finite
//! differences of `h_G` along a trajectory, and Newton–Euler for the whole robot on a fixed base.
use nalgebra::{DMatrix, DVector, Vector3};
use spatial::algorithms::zmp::support_wrench;
use spatial::random::{humanoid_tree, random_state, random_tree, Rng, TreeOptions};
use spatial::*;

/// Random trees (prismatic and general axes included), a humanoid and HOAP-3.
fn models() -> Vec<(String, Model)> {
    let mut models: Vec<(String, Model)> = (0..12)
        .map(|seed| {
            (
                format!("random_tree({seed})"),
                random_tree(seed, 3 + seed as usize, &TreeOptions::default()),
            )
        })
        .collect();
    models.push(("humanoid_tree(3)".into(), humanoid_tree(3)));
    let hoap3 = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/hoap3.urdf");
    models.push(("hoap3.urdf".into(), model::urdf::from_file(hoap3).unwrap()));
    models
}

fn force_vec(f: &Force) -> DVector<f64> {
    DVector::from_column_slice(f.to_vector().as_slice())
}

/// `Σ ⁰Xᵢ* Iᵢ vᵢ` from the RNEA's body-frame velocities and the forward-kinematics poses, moved
/// to the centre of mass of `center_of_mass`.
fn sum_of_body_momenta(model: &Model, q: &[f64], qd: &[f64]) -> Force {
    let mut data = Data::new(model);
    let zero = vec![0.0; model.nv()];
    rnea(model, &mut data, q, qd, &zero, None);
    let velocities = data.velocities().to_vec();
    let c = center_of_mass(model, &mut data, q);
    let mut h = Force::ZERO;
    for (i, body) in model.bodies().iter().enumerate() {
        let local = body.inertia.mul_motion(&velocities[i]);
        h += data.body_poses()[i]
            .to_transform()
            .transpose_apply_force(&local);
    }
    Force::new(h.angular - c.cross(&h.linear), h.linear)
}

#[test]
fn matrix_times_velocity_is_the_sum_of_the_body_momenta() {
    for (name, model) in models() {
        let mut data = Data::new(&model);
        let mut rng = Rng::new(7);
        for _ in 0..5 {
            let (q, qd, _) = random_state(&mut rng, model.nv());
            let want = sum_of_body_momenta(&model, &q, &qd);
            let a = ccrba(&model, &mut data, &q).clone();
            assert_eq!(a.shape(), (6, model.nv()));
            let ag_qd = &a * DVector::from_column_slice(&qd);
            let h = centroidal_momentum(&model, &mut data, &q, &qd);
            let scale = want.to_vector().norm().max(1.0);
            let err_matrix = (&ag_qd - force_vec(&want)).norm() / scale;
            let err_momentum = (force_vec(&h) - force_vec(&want)).norm() / scale;
            assert!(err_matrix < 1e-12, "{name}: A_G q̇ off by {err_matrix:e}");
            assert!(err_momentum < 1e-12, "{name}: h_G off by {err_momentum:e}");
            // The centre of mass and its velocity p / m.
            let c = center_of_mass(&model, &mut data, &q);
            centroidal_momentum(&model, &mut data, &q, &qd);
            assert!((data.centroidal_com() - c).norm() < 1e-14 * c.norm().max(1.0));
            let cd = data.com_velocity();
            let p = data.centroidal_momentum().linear;
            assert!((cd * model.total_mass() - p).norm() < 1e-13 * p.norm().max(1.0));
            // The allocating form agrees bit for bit.
            assert_eq!(centroidal_momentum_matrix(&model, &q), a);
        }
    }
}

#[test]
fn centre_of_mass_velocity_is_the_derivative_of_the_centre_of_mass() {
    for (name, model) in models() {
        let mut data = Data::new(&model);
        let (q, qd, _) = random_state(&mut Rng::new(3), model.nv());
        centroidal_momentum(&model, &mut data, &q, &qd);
        let cd = data.com_velocity();
        let at = |t: f64| -> Vector3<f64> {
            let qt: Vec<f64> = q.iter().zip(&qd).map(|(a, b)| a + t * b).collect();
            center_of_mass(&model, &mut Data::new(&model), &qt)
        };
        let h = 1e-4;
        let d = |h: f64| (at(h) - at(-h)) / (2.0 * h);
        let richardson = (d(h / 2.0) * 4.0 - d(h)) / 3.0;
        let err = (richardson - cd).norm() / cd.norm().max(1e-3);
        assert!(err < 1e-8, "{name}: ċ off by {err:e} (relative)");
    }
}

#[test]
fn rate_is_the_derivative_of_the_momentum_along_a_trajectory() {
    for (name, model) in models() {
        let mut data = Data::new(&model);
        let mut rng = Rng::new(11);
        for _ in 0..3 {
            let (q, qd, qdd) = random_state(&mut rng, model.nv());
            let rate = force_vec(&centroidal_momentum_rate(&model, &mut data, &q, &qd, &qdd));
            // h_G along q(t) = q + t q̇ + t²/2 q̈, q̇(t) = q̇ + t q̈.
            let mut at = |t: f64| {
                let qt: Vec<f64> = (0..q.len())
                    .map(|k| q[k] + t * qd[k] + 0.5 * t * t * qdd[k])
                    .collect();
                let qdt: Vec<f64> = (0..q.len()).map(|k| qd[k] + t * qdd[k]).collect();
                force_vec(&centroidal_momentum(&model, &mut data, &qt, &qdt))
            };
            let h = 1e-3;
            let mut d = |h: f64| (at(h) - at(-h)) / (2.0 * h);
            let (dh, dh2) = (d(h), d(h / 2.0));
            let richardson = (dh2 * 4.0 - dh) / 3.0;
            let err = (&richardson - &rate).norm() / rate.norm().max(1.0);
            assert!(err < 1e-8, "{name}: ḣ_G off by {err:e} (relative)");
        }
    }
}

#[test]
fn rate_at_rest_is_the_matrix_times_the_acceleration() {
    // q̇ = 0 removes Ȧ_G q̇: ḣ_G = A_G q̈.
    for (name, model) in models() {
        let mut data = Data::new(&model);
        let (q, _, qdd) = random_state(&mut Rng::new(5), model.nv());
        let zero = vec![0.0; model.nv()];
        let rate = force_vec(&centroidal_momentum_rate(
            &model, &mut data, &q, &zero, &qdd,
        ));
        let a: DMatrix<f64> = ccrba(&model, &mut data, &q).clone();
        let want = a * DVector::from_column_slice(&qdd);
        let err = (&rate - &want).norm() / want.norm().max(1.0);
        assert!(err < 1e-12, "{name}: off by {err:e}");
    }
}

#[test]
fn fixed_base_rate_is_gravity_plus_the_support_wrench_about_the_centre_of_mass() {
    // Newton–Euler for the whole robot: ḣ_G = [0; m g] + W moved to G, W the wrench the support
    // exerts on the root (root coordinates, about the root origin).
    for (name, model) in models() {
        let mut data = Data::new(&model);
        let mut rng = Rng::new(13);
        for _ in 0..5 {
            let (q, qd, qdd) = random_state(&mut rng, model.nv());
            let rate = centroidal_momentum_rate(&model, &mut data, &q, &qd, &qdd);
            let c = data.centroidal_com();
            let w = support_wrench(&model, &mut data, &q, &qd, &qdd);
            let want = Force::new(
                w.angular - c.cross(&w.linear),
                w.linear + model.gravity() * model.total_mass(),
            );
            let err =
                (force_vec(&rate) - force_vec(&want)).norm() / force_vec(&want).norm().max(1.0);
            assert!(err < 1e-10, "{name}: off by {err:e}");
        }
    }
}

#[test]
fn a_single_prismatic_body_has_momentum_m_v() {
    // One 2 kg body sliding along x at 0.5 m/s with acceleration 3 m/s²: h_G = [0; 1, 0, 0],
    // ḣ_G = [0; 6, 0, 0] (the root link is massless).
    use nalgebra::Matrix3;
    use spatial::model::{BodySpec, JointLimits};
    let model = ModelBuilder::new("ground")
        .body(BodySpec {
            name: "slider".into(),
            joint_name: "x".into(),
            joint: Joint::prismatic(Vector3::x()).unwrap(),
            parent: "ground".into(),
            placement: Transform::IDENTITY,
            inertia: Inertia::from_com(
                2.0,
                Vector3::new(0.0, 0.1, 0.0),
                Matrix3::identity() * 0.01,
            ),
            limits: JointLimits::default(),
        })
        .build()
        .unwrap();
    let mut data = Data::new(&model);
    let rate = centroidal_momentum_rate(&model, &mut data, &[0.2], &[0.5], &[3.0]);
    let h = data.centroidal_momentum();
    assert!(
        (h.to_vector() - Force::new(Vector3::zeros(), Vector3::new(1.0, 0.0, 0.0)).to_vector())
            .norm()
            < 1e-15
    );
    assert!(
        (rate.to_vector() - Force::new(Vector3::zeros(), Vector3::new(6.0, 0.0, 0.0)).to_vector())
            .norm()
            < 1e-15
    );
    assert!((data.centroidal_com() - Vector3::new(0.2, 0.1, 0.0)).norm() < 1e-15);
    assert!((data.com_velocity() - Vector3::new(0.5, 0.0, 0.0)).norm() < 1e-15);
}

#[test]
fn floating_rate_is_gravity_plus_the_external_wrenches_about_the_centre_of_mass() {
    // Newton–Euler for a free robot: with no base actuation (τ_base = 0) and external forces
    // f_b on the base and the bodies (body coordinates), the accelerations of the ABA make
    // ḣ_G = [0; m g] + Σ_b (⁰X_b* f_b moved to G). Also ḣ_G = A_G q̈ + Ȧ_G q̇ is checked against
    // the derivative of h_G along the motion elsewhere; here the identity the dynamics imply.
    let mut models: Vec<(String, Model)> = (0..8)
        .map(|seed| {
            (
                format!("random_tree({seed}) floating"),
                random_tree(40 + seed, seed as usize * 3, &TreeOptions::default())
                    .with_floating_base()
                    .unwrap(),
            )
        })
        .collect();
    models.push((
        "humanoid_tree(3) floating".into(),
        humanoid_tree(3).with_floating_base().unwrap(),
    ));
    let hoap3 = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/hoap3.urdf");
    models.push((
        "hoap3.urdf floating".into(),
        model::urdf::from_file(hoap3)
            .unwrap()
            .with_floating_base()
            .unwrap(),
    ));
    let mut rng = Rng::new(21);
    for (name, model) in models {
        let mut data = Data::new(&model);
        for _ in 0..5 {
            let (q, qd, mut tau) = spatial::random::random_model_state(&model, &mut rng);
            tau[..6].iter_mut().for_each(|t| *t = 0.0);
            let f_ext: Vec<Force> = (0..model.bodies().len() + 1)
                .map(|_| Force::new(rng.vector3(2.0), rng.vector3(5.0)))
                .collect();
            let qdd = aba(&model, &mut data, &q, &qd, &tau, Some(&f_ext))
                .unwrap()
                .to_vec();
            // World poses of the base and the bodies at q.
            forward_kinematics(&model, &mut data, &q);
            let mut total = data
                .base_pose()
                .to_transform()
                .transpose_apply_force(&f_ext[0]);
            for (i, f) in f_ext[1..].iter().enumerate() {
                total += data.body_poses()[i].to_transform().transpose_apply_force(f);
            }
            let rate = centroidal_momentum_rate(&model, &mut data, &q, &qd, &qdd);
            let c = data.centroidal_com();
            let want = Force::new(
                total.angular - c.cross(&total.linear),
                total.linear + model.gravity() * model.total_mass(),
            );
            let err =
                (force_vec(&rate) - force_vec(&want)).norm() / force_vec(&want).norm().max(1.0);
            assert!(err < 1e-10, "{name}: off by {err:e}");
        }
    }
}
