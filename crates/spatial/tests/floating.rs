//! The floating base: configuration space (nq ≠ nv), and every algorithm with a free-flyer at
//! the root, on seeded random trees, a single free body and the humanoid tree.
mod common;
use common::{rel_err, rel_err_mat};
use nalgebra::{DMatrix, DVector, Vector3};
use spatial::model::configuration::QUATERNION_TOLERANCE;
use spatial::random::{
    humanoid_tree, random_configuration, random_model_state, random_tree, Rng, TreeOptions,
};
use spatial::*;

/// Floating random trees of 0 to 30 joints, and the floating humanoid tree.
fn floating_models() -> Vec<Model> {
    let mut models: Vec<Model> = [0usize, 1, 2, 5, 12, 30]
        .iter()
        .enumerate()
        .map(|(k, &n)| {
            random_tree(100 + k as u64, n, &TreeOptions::default())
                .with_floating_base()
                .unwrap()
        })
        .collect();
    models.push(humanoid_tree(3).with_floating_base().unwrap());
    models
}

#[test]
fn dimensions_names_and_neutral() {
    let fixed = humanoid_tree(3);
    let m = fixed.with_floating_base().unwrap();
    let n = fixed.dof();
    assert_eq!((m.nq(), m.nv(), m.dof()), (n + 7, n + 6, n + 6));
    assert!(m.is_floating() && !fixed.is_floating());
    assert_eq!(m.floating_joint_name(), Some("root_joint"));
    assert_eq!(m.q_index(0), 7);
    assert_eq!(m.v_index(0), 6);
    let names = m.configuration_names();
    assert_eq!(
        &names[..7],
        [
            "root_joint:x",
            "root_joint:y",
            "root_joint:z",
            "root_joint:qx",
            "root_joint:qy",
            "root_joint:qz",
            "root_joint:qw"
        ]
    );
    assert_eq!(names[7], fixed.joint_names().next().unwrap());
    assert_eq!(m.velocity_names()[0], "root_joint:wx");
    assert_eq!(m.velocity_names()[5], "root_joint:vz");
    assert_eq!(m.effort_names()[3], "root_joint:fx");
    let q0 = m.neutral();
    assert_eq!(q0.len(), n + 7);
    assert_eq!(&q0[..7], [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0]);
    assert!(
        m.with_floating_base().is_err(),
        "a second free-flyer is refused"
    );
    assert_eq!(m.with_fixed_base(), fixed);
}

#[test]
fn integrate_and_difference_are_inverse() {
    let mut rng = Rng::new(5);
    for m in floating_models() {
        for _ in 0..20 {
            let q = random_configuration(&m, &mut rng);
            // Rotation angles below π (|ω| < √3), where the logarithm is the principal one.
            let v: Vec<f64> = rng.vec(m.nv(), 1.0);
            let q1 = m.integrate(&q, &v, 1.0);
            let norm: f64 = q1[3..7].iter().map(|x| x * x).sum::<f64>().sqrt();
            assert!((norm - 1.0).abs() < 1e-15);
            let back = m.difference(&q, &q1);
            assert!(rel_err(&back, &v) < 1e-12, "{:e}", rel_err(&back, &v));
            // And the other way: integrate(q0, difference(q0, q1)) = q1 (up to the quaternion's sign).
            let q2 = random_configuration(&m, &mut rng);
            let mut again = m.integrate(&q, &m.difference(&q, &q2), 1.0);
            if again[3..7]
                .iter()
                .zip(&q2[3..7])
                .map(|(a, b)| a * b)
                .sum::<f64>()
                < 0.0
            {
                again[3..7].iter_mut().for_each(|x| *x = -*x);
            }
            assert!(rel_err(&again, &q2) < 1e-12, "{:e}", rel_err(&again, &q2));
        }
    }
}

#[test]
fn integrate_is_the_exponential_of_a_constant_twist() {
    // Half a step twice is one step (a one-parameter subgroup), and tiny rotations use the series.
    let m = humanoid_tree(3).with_floating_base().unwrap();
    let mut rng = Rng::new(9);
    for scale in [1.0, 1e-6, 1e-9] {
        let q = random_configuration(&m, &mut rng);
        let v: Vec<f64> = rng.vec(m.nv(), scale);
        let one = m.integrate(&q, &v, 1.0);
        let two = m.integrate(&m.integrate(&q, &v, 0.5), &v, 0.5);
        assert!(rel_err(&two, &one) < 1e-14, "{:e}", rel_err(&two, &one));
        let back = m.difference(&q, &one);
        assert!(
            rel_err(&back, &v) < 1e-10 * scale + 4e-16,
            "{scale}: {:e}",
            rel_err(&back, &v)
        );
    }
    // A pure translation in the base frame moves the origin by R v.
    let mut q = m.neutral();
    q[3..7].copy_from_slice(&[
        0.0,
        0.0,
        (0.25f64 * std::f64::consts::PI).sin(),
        (0.25f64 * std::f64::consts::PI).cos(),
    ]);
    let mut v = vec![0.0; m.nv()];
    v[3] = 1.0; // along base x = world y after the 90° yaw
    let q1 = m.integrate(&q, &v, 1.0);
    assert!((q1[0]).abs() < 1e-15 && (q1[1] - 1.0).abs() < 1e-15 && q1[2].abs() < 1e-15);
}

#[test]
fn quaternions_off_unit_norm_are_refused() {
    let m = humanoid_tree(3).with_floating_base().unwrap();
    let mut q = m.neutral();
    q[6] = 2.0;
    let e = m.check_configuration(&q).unwrap_err().to_string();
    assert!(e.contains("root_joint") && e.contains("norm 2"), "{e}");
    q[6] = 1.0 + 0.5 * QUATERNION_TOLERANCE;
    assert!(m.check_configuration(&q).is_ok());
    q[6] = 1.0 + 2.0 * QUATERNION_TOLERANCE;
    assert!(m.check_configuration(&q).is_err());
    let r = std::panic::catch_unwind(|| {
        let mut data = Data::new(&m);
        let mut q = m.neutral();
        q[6] = 2.0;
        rnea(
            &m,
            &mut data,
            &q,
            &vec![0.0; m.nv()],
            &vec![0.0; m.nv()],
            None,
        )
        .to_vec()
    });
    assert!(r.is_err(), "the RNEA refuses a quaternion of norm 2");
    let mut q = m.neutral();
    q[3..7].copy_from_slice(&[1.0, 1.0, 1.0, 1.0]);
    m.normalize(&mut q);
    assert_eq!(&q[3..7], [0.5, 0.5, 0.5, 0.5]);
}

#[test]
fn inverse_and_forward_dynamics_agree() {
    // H q̈ + C = RNEA; ABA(RNEA(q̈)) = q̈; FD by the CRBA = ABA; H symmetric positive definite;
    // LᵀDL rebuilds H; T = ½ q̇ᵀ H q̇. External forces on the base and the bodies.
    let mut rng = Rng::new(11);
    for m in floating_models() {
        let mut data = Data::new(&m);
        for _ in 0..5 {
            let (q, qd, qdd) = random_model_state(&m, &mut rng);
            let nb = m.bodies().len() + 1;
            let f_ext: Vec<Force> = (0..nb)
                .map(|_| Force::new(rng.vector3(1.0), rng.vector3(1.0)))
                .collect();
            let tau = rnea(&m, &mut data, &q, &qd, &qdd, Some(&f_ext)).to_vec();
            let c = nonlinear_effects(&m, &mut data, &q, &qd, Some(&f_ext)).to_vec();
            let h = crba(&m, &mut data, &q).clone();
            assert_eq!(h.nrows(), m.nv());
            assert!(rel_err_mat(&h, &h.transpose()) == 0.0, "H is symmetric");
            assert!(h.clone().cholesky().is_some(), "H is positive definite");
            let hq = &h * DVector::from_column_slice(&qdd) + DVector::from_column_slice(&c);
            assert!(
                rel_err(hq.as_slice(), &tau) < 1e-12,
                "{:e}",
                rel_err(hq.as_slice(), &tau)
            );
            let qdd_aba = aba(&m, &mut data, &q, &qd, &tau, Some(&f_ext))
                .unwrap()
                .to_vec();
            assert!(
                rel_err(&qdd_aba, &qdd) < 1e-10,
                "{:e}",
                rel_err(&qdd_aba, &qdd)
            );
            let qdd_crba = forward_dynamics_crba(&m, &mut data, &q, &qd, &tau, Some(&f_ext))
                .unwrap()
                .to_vec();
            assert!(
                rel_err(&qdd_crba, &qdd) < 1e-10,
                "{:e}",
                rel_err(&qdd_crba, &qdd)
            );
            crba(&m, &mut data, &q);
            ltdl(&m, &mut data).unwrap();
            let (l, d) = ltdl_factors(&m, &data);
            let rebuilt = l.transpose() * DMatrix::from_diagonal(&d) * &l;
            assert!(
                rel_err_mat(&rebuilt, &h) < 1e-13,
                "{:e}",
                rel_err_mat(&rebuilt, &h)
            );
            let t = kinetic_energy(&m, &mut data, &q, &qd);
            let qdv = DVector::from_column_slice(&qd);
            let t_h = 0.5 * qdv.dot(&(&h * &qdv));
            assert!((t - t_h).abs() < 1e-12 * t_h.max(1.0), "{t} vs {t_h}");
        }
    }
}

#[test]
fn mass_matrix_sparsity_base_block_dense_joint_block_as_fixed() {
    // The joint block of H is the fixed-base H; the base block is the composite inertia of the
    // whole robot in the base frame: mass on its linear diagonal.
    let fixed = random_tree(21, 15, &TreeOptions::default());
    let m = fixed.with_floating_base().unwrap();
    let mut rng = Rng::new(2);
    let q = random_configuration(&m, &mut rng);
    let h = mass_matrix(&m, &q);
    let hf = mass_matrix(&fixed, &q[7..]);
    assert_eq!(h.view((6, 6), (15, 15)).clone_owned(), hf);
    for k in 3..6 {
        assert!((h[(k, k)] - m.total_mass()).abs() < 1e-12 * m.total_mass());
    }
}

#[test]
fn base_at_rest_matches_the_fixed_model() {
    // With the base at the identity, at rest and not accelerating, the joints' torques are the
    // fixed-base torques and the base wrench is the fixed model's support wrench.
    let mut rng = Rng::new(4);
    for seed in 0..5 {
        let fixed = random_tree(40 + seed, 10, &TreeOptions::default());
        let m = fixed.with_floating_base().unwrap();
        let (qj, qdj, qddj) = random_model_state(&fixed, &mut rng);
        let mut q = m.neutral();
        q[7..].copy_from_slice(&qj);
        let (mut qd, mut qdd) = (vec![0.0; m.nv()], vec![0.0; m.nv()]);
        qd[6..].copy_from_slice(&qdj);
        qdd[6..].copy_from_slice(&qddj);
        let mut data = Data::new(&m);
        let tau = rnea(&m, &mut data, &q, &qd, &qdd, None).to_vec();
        let mut fdata = Data::new(&fixed);
        let tau_fixed = rnea(&fixed, &mut fdata, &qj, &qdj, &qddj, None).to_vec();
        assert!(rel_err(&tau[6..], &tau_fixed) < 1e-14);
        let w = algorithms::zmp::support_wrench(&fixed, &mut fdata, &qj, &qdj, &qddj);
        assert!(rel_err(&tau[..6], w.to_vector().as_slice()) < 1e-13);
        let w_float = algorithms::zmp::support_wrench(&m, &mut data, &q, &qd, &qdd);
        assert!(rel_err(w_float.to_vector().as_slice(), w.to_vector().as_slice()) < 1e-13);
    }
}

#[test]
fn a_single_free_body_obeys_newton_euler() {
    // No joint at all: nq = 7, nv = 6; q̈ = I⁻¹ (τ − v ×* I v) + [0; Rᵀ g].
    let inertia = spatial::random::random_inertia(&mut Rng::new(1));
    let body = ModelBuilder::new("quadrotor")
        .root_inertia(inertia)
        .build()
        .unwrap()
        .with_floating_base()
        .unwrap();
    assert_eq!((body.nq(), body.nv()), (7, 6));
    let mut rng = Rng::new(8);
    let mut data = Data::new(&body);
    for _ in 0..10 {
        let (q, v, _) = random_model_state(&body, &mut rng);
        let tau = rng.vec(6, 3.0);
        let qdd = aba(&body, &mut data, &q, &v, &tau, None).unwrap().to_vec();
        let vm = Motion::new(
            Vector3::new(v[0], v[1], v[2]),
            Vector3::new(v[3], v[4], v[5]),
        );
        let bias = vm.cross_force(&inertia.mul_motion(&vm)).to_vector();
        let a = inertia
            .to_matrix()
            .cholesky()
            .unwrap()
            .solve(&(DVector::from_column_slice(&tau).fixed_rows::<6>(0) - bias));
        let r = body.base_pose(&q).rotation;
        let g = r.transpose() * body.gravity();
        let expected: Vec<f64> = (0..6)
            .map(|k| a[k] + if k >= 3 { g[k - 3] } else { 0.0 })
            .collect();
        assert!(
            rel_err(&qdd, &expected) < 1e-12,
            "{:e}",
            rel_err(&qdd, &expected)
        );
        let h = crba(&body, &mut data, &q).clone();
        assert!(
            rel_err_mat(
                &h,
                &DMatrix::from_column_slice(6, 6, inertia.to_matrix().as_slice())
            ) < 1e-15
        );
        let fd = forward_dynamics_crba(&body, &mut data, &q, &v, &tau, None)
            .unwrap()
            .to_vec();
        assert!(rel_err(&fd, &qdd) < 1e-12);
        let back = rnea(&body, &mut data, &q, &v, &qdd, None).to_vec();
        assert!(rel_err(&back, &tau) < 1e-12);
    }
    // Free fall: no force, no velocity: the base accelerates with gravity (in its own frame).
    let q = random_configuration(&body, &mut rng);
    let qdd = aba(&body, &mut data, &q, &[0.0; 6], &[0.0; 6], None)
        .unwrap()
        .to_vec();
    let g = body.base_pose(&q).rotation.transpose() * body.gravity();
    assert!(rel_err(&qdd, &[0.0, 0.0, 0.0, g.x, g.y, g.z]) < 1e-14);
}

/// Total spatial momentum in world coordinates (moment about the world origin) and the total
/// energy T + V.
fn momentum_and_energy(
    m: &Model,
    data: &mut Data,
    q: &[f64],
    v: &[f64],
) -> (Vector3<f64>, Vector3<f64>, f64) {
    let t = kinetic_energy(m, data, q, v);
    let vel: Vec<Motion> = data.velocities().to_vec();
    let v0 = data.base_velocity();
    forward_kinematics(m, data, q);
    let mut ang = Vector3::zeros();
    let mut lin = Vector3::zeros();
    let mut add = |pose: &Pose, inertia: &Inertia, v: &Motion| {
        let h = inertia.mul_motion(v); // body coordinates, about the body origin
        let l = pose.rotation * h.linear;
        ang += pose.rotation * h.angular + pose.translation.cross(&l);
        lin += l;
    };
    add(&data.base_pose(), m.root_inertia(), &v0);
    for (i, b) in m.bodies().iter().enumerate() {
        add(&data.body_poses()[i], &b.inertia, &vel[i]);
    }
    let e = t + potential_energy(m, data, q);
    (ang, lin, e)
}

#[test]
fn power_balance_and_momentum_conservation() {
    // dE/dt = q̇·τ (with gravity), and without gravity or torques the spatial momentum in the
    // world is constant: central differences along q(t) = q ⊕ (t v + t²/2 a), v(t) = v + t a.
    let mut rng = Rng::new(31);
    for m in floating_models() {
        let mut data = Data::new(&m);
        let h = 1e-5;
        let path = |q: &[f64], v: &[f64], a: &[f64], t: f64| {
            let step: Vec<f64> = v
                .iter()
                .zip(a)
                .map(|(v, a)| t * v + 0.5 * t * t * a)
                .collect();
            let vt: Vec<f64> = v.iter().zip(a).map(|(v, a)| v + t * a).collect();
            (m.integrate(q, &step, 1.0), vt)
        };
        let (q, v, a) = random_model_state(&m, &mut rng);
        let tau = rnea(&m, &mut data, &q, &v, &a, None).to_vec();
        let power: f64 = v.iter().zip(&tau).map(|(v, t)| v * t).sum();
        let (qp, vp) = path(&q, &v, &a, h);
        let (qm, vm) = path(&q, &v, &a, -h);
        let ep = momentum_and_energy(&m, &mut data, &qp, &vp).2;
        let em = momentum_and_energy(&m, &mut data, &qm, &vm).2;
        let de = (ep - em) / (2.0 * h);
        assert!(
            (de - power).abs() < 1e-7 * power.abs().max(1.0),
            "{de} vs {power}"
        );

        let free = m.with_gravity(Vector3::zeros());
        let mut data = Data::new(&free);
        let zero = vec![0.0; free.nv()];
        let a = aba(&free, &mut data, &q, &v, &zero, None).unwrap().to_vec();
        let (qp, vp) = path(&q, &v, &a, h);
        let (qm, vm) = path(&q, &v, &a, -h);
        let (ap, lp, _) = momentum_and_energy(&free, &mut data, &qp, &vp);
        let (am, lm, _) = momentum_and_energy(&free, &mut data, &qm, &vm);
        let (a0, l0, _) = momentum_and_energy(&free, &mut data, &q, &v);
        let scale = a0.norm().max(l0.norm()).max(1.0);
        assert!(
            ((ap - am) / (2.0 * h)).norm() < 1e-6 * scale,
            "{:e}",
            ((ap - am) / (2.0 * h)).norm()
        );
        assert!(
            ((lp - lm) / (2.0 * h)).norm() < 1e-6 * scale,
            "{:e}",
            ((lp - lm) / (2.0 * h)).norm()
        );
    }
}

#[test]
fn kinematics_places_the_tree_at_the_base_pose() {
    let fixed = humanoid_tree(3);
    let m = fixed.with_floating_base().unwrap();
    let mut rng = Rng::new(6);
    let q = random_configuration(&m, &mut rng);
    let mut data = Data::new(&m);
    forward_kinematics(&m, &mut data, &q);
    let mut fdata = Data::new(&fixed);
    forward_kinematics(&fixed, &mut fdata, &q[7..]);
    let base = m.base_pose(&q);
    assert_eq!(data.base_pose(), base);
    for (p, pf) in data.body_poses().iter().zip(fdata.body_poses()) {
        let expected = base.compose(pf);
        assert!((p.rotation - expected.rotation).abs().max() < 1e-15);
        assert!((p.translation - expected.translation).abs().max() < 1e-15);
    }
    let com = center_of_mass(&m, &mut data, &q);
    let com_fixed = center_of_mass(&fixed, &mut fdata, &q[7..]);
    assert!((com - base.transform_point(&com_fixed)).norm() < 1e-14);
}

#[test]
fn batches_accept_floating_models() {
    let m = humanoid_tree(3).with_floating_base().unwrap();
    let mut rng = Rng::new(12);
    let samples = 100;
    let (mut q, mut qd, mut qdd) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..samples {
        let (a, b, c) = random_model_state(&m, &mut rng);
        q.extend(a);
        qd.extend(b);
        qdd.extend(c);
    }
    let mut tau = vec![0.0; samples * m.nv()];
    batch::inverse_dynamics_batch(&m, batch::Backend::Auto, &q, &qd, &qdd, &mut tau);
    let mut back = vec![0.0; samples * m.nv()];
    batch::forward_dynamics_batch(
        &m,
        batch::Backend::Auto,
        batch::ForwardMethod::Aba,
        &q,
        &qd,
        &tau,
        &mut back,
    )
    .unwrap();
    let mut data = Data::new(&m);
    for s in 0..samples {
        let (qs, qds, qdds) = (
            &q[s * m.nq()..(s + 1) * m.nq()],
            &qd[s * m.nv()..(s + 1) * m.nv()],
            &qdd[s * m.nv()..(s + 1) * m.nv()],
        );
        let one = rnea(&m, &mut data, qs, qds, qdds, None).to_vec();
        assert_eq!(one, tau[s * m.nv()..(s + 1) * m.nv()]);
    }
    assert!(rel_err(&back, &qdd) < 1e-10);
    let mut h = vec![0.0; samples * m.nv() * m.nv()];
    batch::mass_matrix_batch(&m, batch::Backend::Auto, &q, &mut h);
    assert_eq!(
        h[..m.nv() * m.nv()],
        *crba(&m, &mut data, &q[..m.nq()]).as_slice()
    );
}

#[test]
fn lock_keeps_and_reroot_refuses_the_floating_base() {
    let fixed = humanoid_tree(3);
    let m = fixed.with_floating_base().unwrap();
    let joint = fixed.joint_names().nth(2).unwrap().to_string();
    let locked = spatial::model::lock::lock(&m, &[(joint.clone(), 0.3)]).unwrap();
    assert!(locked.is_floating());
    assert_eq!(locked.nv(), m.nv() - 1);
    let e = spatial::model::reroot::reroot(&m, m.bodies()[3].name.as_str()).unwrap_err();
    assert!(e.to_string().contains("floating base"), "{e}");
}

#[test]
fn urdf_floating_root_joint_and_export_round_trip() {
    let text = r#"<robot name="r">
  <link name="world"/>
  <joint name="base_free" type="floating"><parent link="world"/><child link="base"/></joint>
  <link name="base"><inertial><mass value="2"/><inertia ixx="0.1" iyy="0.2" izz="0.3" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/><origin xyz="0.1 0 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <link name="arm"><inertial><origin xyz="0.2 0 0"/><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
</robot>"#;
    let m = spatial::model::urdf::from_str(text).unwrap();
    assert!(m.is_floating());
    assert_eq!(m.floating_joint_name(), Some("base_free"));
    assert_eq!((m.nq(), m.nv(), m.root_name()), (8, 7, "base"));
    let back = spatial::model::urdf::from_str(&spatial::model::export::to_urdf(&m, "r")).unwrap();
    assert_eq!(back.floating_joint_name(), Some("base_free"));
    let mut rng = Rng::new(1);
    let (q, qd, qdd) = random_model_state(&m, &mut rng);
    assert_eq!(
        inverse_dynamics(&m, &q, &qd, &qdd),
        inverse_dynamics(&back, &q, &qd, &qdd)
    );
    // A floating joint anywhere else is refused, naming it.
    let nested = text.replace(r#"type="revolute""#, r#"type="floating""#);
    let e = spatial::model::urdf::from_str(&nested)
        .unwrap_err()
        .to_string();
    assert!(e.contains("joint \"j1\"") && e.contains("floating"), "{e}");
    // As is a floating joint from a link with mass.
    let heavy = text.replace(r#"<link name="world"/>"#, r#"<link name="world"><inertial><mass value="1"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>"#);
    let e = spatial::model::urdf::from_str(&heavy)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("base_free") && e.contains("without <inertial>"),
        "{e}"
    );
}
