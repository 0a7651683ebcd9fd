//! Contact dynamics, impulse dynamics and contact inverse dynamics on fixed-base closed loops:
//! against a dense KKT solve (nalgebra LU), the constraint identities, energy and power.
//! Models: HOAP-3 welded at R_FOOT with a 6D contact at L_FOOT (double support), HOAP-3 fixed
//! at its waist with 3D contacts at the hands, a humanoid-shaped tree, random trees with mixed
//! 6D and 3D contacts; and floating bases: HOAP-3 with a free-flyer standing on both soles (6D)
//! or held at the hands (3D), and a floating random tree with mixed contacts.
mod common;
use common::rel_err;
use nalgebra::{DMatrix, DVector, Matrix3};
use spatial::algorithms::contact_dynamics::log3;
use spatial::model::reroot::reroot;
use spatial::model::urdf;
use spatial::random::{humanoid_tree, random_base_pose, random_tree, Rng, TreeOptions};
use spatial::*;

fn hoap3() -> Model {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/hoap3.urdf");
    urdf::from_file(path).unwrap()
}

/// (model, contact set) cases.
fn cases() -> Vec<(Model, ContactSet)> {
    let h = hoap3();
    let right = reroot(&h, "R_FOOT").unwrap();
    let double = ContactSet::new(&right, &["L_FOOT"], ContactKind::SixD).unwrap();
    let hands = ContactSet::new(&h, &["R_HAND", "L_HAND"], ContactKind::ThreeD).unwrap();
    let hum = humanoid_tree(5);
    let hum_set = ContactSet::new(&hum, &["f_ankle_roll"], ContactKind::SixD).unwrap();
    let tree = random_tree(
        21,
        14,
        &TreeOptions {
            chain_probability: 0.8,
            ..TreeOptions::default()
        },
    );
    let mixed = ContactSet::from_contacts(
        &tree,
        vec![
            Contact::new(&tree, "link13", ContactKind::SixD).unwrap(),
            Contact::new(&tree, "link4", ContactKind::ThreeD).unwrap(),
        ],
    );
    // This seed's link13 (6D) is 8 joints from the root, link4 (3D) 3 joints on another branch.
    let mut d = Data::new(&tree);
    let n = tree.nv();
    contact_dynamics(
        &tree,
        &mut d,
        &vec![0.3; n],
        &vec![0.0; n],
        &vec![0.0; n],
        &mixed,
    )
    .unwrap();
    let floating = h.with_floating_base().unwrap();
    let soles = ContactSet::new(&floating, &["R_FOOT", "L_FOOT"], ContactKind::SixD).unwrap();
    let held = ContactSet::new(&floating, &["R_HAND", "L_HAND"], ContactKind::ThreeD).unwrap();
    let floating_tree = tree.with_floating_base().unwrap();
    let floating_mixed = ContactSet::from_contacts(
        &floating_tree,
        vec![
            Contact::new(&floating_tree, "link13", ContactKind::SixD).unwrap(),
            Contact::new(&floating_tree, "link4", ContactKind::ThreeD).unwrap(),
        ],
    );
    vec![
        (right, double),
        (h, hands),
        (hum, hum_set),
        (tree, mixed),
        (floating.clone(), soles),
        (floating, held),
        (floating_tree, floating_mixed),
    ]
}

/// A configuration: `nv` values in ±1 on a fixed base (the joints), a random unit-quaternion
/// base pose then the joints on a floating one.
fn configuration(m: &Model, rng: &mut Rng) -> Vec<f64> {
    if m.is_floating() {
        let mut q = random_base_pose(rng).to_vec();
        q.extend(rng.vec(m.nv() - 6, 1.0));
        q
    } else {
        rng.vec(m.nv(), 1.0)
    }
}

/// The LOCAL contact Jacobian (m × nv) and drift γ from the frame functions.
fn jacobian_and_drift(
    m: &Model,
    set: &ContactSet,
    q: &[f64],
    qd: &[f64],
) -> (DMatrix<f64>, DVector<f64>) {
    let mut d = Data::new(m);
    frame_kinematics(m, &mut d, q, qd, None);
    let rows = set.dim();
    let mut jac = DMatrix::zeros(rows, m.nv());
    let mut gamma = DVector::zeros(rows);
    for (i, c) in set.contacts().iter().enumerate() {
        let r0 = set.rows_of(i).start;
        let j = jacobian_matrix(m, &d, c.location, ReferenceFrame::Local);
        match c.kind {
            ContactKind::SixD => {
                jac.rows_mut(r0, 6).copy_from(&j);
                let a = frame_acceleration(m, &d, c.location, ReferenceFrame::Local).to_vector();
                gamma.rows_mut(r0, 6).copy_from(&a);
            }
            ContactKind::ThreeD => {
                jac.rows_mut(r0, 3).copy_from(&j.rows(3, 3));
                let a = frame_classical_acceleration(m, &d, c.location, ReferenceFrame::Local);
                gamma.rows_mut(r0, 3).copy_from(&a.linear);
            }
        }
    }
    (jac, gamma)
}

/// Dense KKT: [[H, −Jᵀ], [J, 0]] [q̈; λ] = [τ − c; rhs].
fn kkt(
    h: &DMatrix<f64>,
    jac: &DMatrix<f64>,
    top: &DVector<f64>,
    bottom: &DVector<f64>,
) -> (Vec<f64>, Vec<f64>) {
    let (n, m) = (h.nrows(), jac.nrows());
    let mut a = DMatrix::zeros(n + m, n + m);
    a.view_mut((0, 0), (n, n)).copy_from(h);
    a.view_mut((0, n), (n, m)).copy_from(&(-jac.transpose()));
    a.view_mut((n, 0), (m, n)).copy_from(jac);
    let mut b = DVector::zeros(n + m);
    b.rows_mut(0, n).copy_from(top);
    b.rows_mut(n, m).copy_from(bottom);
    let x = a.lu().solve(&b).expect("KKT is regular");
    (
        x.rows(0, n).iter().copied().collect(),
        x.rows(n, m).iter().copied().collect(),
    )
}

#[test]
fn contact_dynamics_matches_a_dense_kkt_solve() {
    let mut rng = Rng::new(31);
    for (m, set) in cases() {
        let n = m.nv();
        let mut d = Data::new(&m);
        for _ in 0..5 {
            let (q, qd, tau) = (
                configuration(&m, &mut rng),
                rng.vec(n, 1.0),
                rng.vec(n, 1.0),
            );
            let (qdd, lambda) = contact_dynamics(&m, &mut d, &q, &qd, &tau, &set).unwrap();
            let (qdd, lambda) = (qdd.to_vec(), lambda.to_vec());
            assert_eq!(d.contact_forces(), &lambda[..]);
            let h = mass_matrix(&m, &q);
            let c = DVector::from_column_slice(nonlinear_effects(
                &m,
                &mut Data::new(&m),
                &q,
                &qd,
                None,
            ));
            let (jac, gamma) = jacobian_and_drift(&m, &set, &q, &qd);
            let (qdd_ref, lambda_ref) =
                kkt(&h, &jac, &(DVector::from_column_slice(&tau) - c), &(-gamma));
            let (e1, e2) = (rel_err(&qdd, &qdd_ref), rel_err(&lambda, &lambda_ref));
            assert!(
                e1 < 1e-10 && e2 < 1e-10,
                "{}: q̈ {e1:e}, λ {e2:e}",
                m.root_name()
            );
        }
    }
}

#[test]
fn contact_frames_do_not_accelerate_with_zero_gains() {
    let mut rng = Rng::new(32);
    for (m, set) in cases() {
        let n = m.nv();
        let mut d = Data::new(&m);
        let (q, qd, tau) = (
            configuration(&m, &mut rng),
            rng.vec(n, 1.0),
            rng.vec(n, 1.0),
        );
        let qdd = contact_dynamics(&m, &mut d, &q, &qd, &tau, &set)
            .unwrap()
            .0
            .to_vec();
        frame_kinematics(&m, &mut d, &q, &qd, Some(&qdd));
        let mut worst: f64 = 0.0;
        let scale = 1.0 + qdd.iter().fold(0.0f64, |s, x| s.max(x.abs()));
        for c in set.contacts() {
            let a = match c.kind {
                ContactKind::SixD => frame_acceleration(&m, &d, c.location, ReferenceFrame::Local)
                    .to_vector()
                    .amax(),
                ContactKind::ThreeD => {
                    frame_classical_acceleration(&m, &d, c.location, ReferenceFrame::Local)
                        .linear
                        .amax()
                }
            };
            worst = worst.max(a);
        }
        assert!(
            worst < 1e-10 * scale,
            "{}: J q̈ + J̇ q̇ = {worst:e}",
            m.root_name()
        );
    }
}

#[test]
fn baumgarte_gains_prescribe_the_acceleration() {
    let h = hoap3();
    let m = reroot(&h, "R_FOOT").unwrap();
    let n = m.nv();
    let mut rng = Rng::new(33);
    let (q, qd, tau) = (rng.vec(n, 0.3), rng.vec(n, 1.0), rng.vec(n, 1.0));
    let mut d = Data::new(&m);
    forward_kinematics(&m, &mut d, &q);
    let foot = m.locate("L_FOOT").unwrap();
    // A reference pose near the current one.
    let now = pose_of(&m, &d, foot);
    let reference = Pose::new(
        now.rotation * spatial::model::rotation_from_rpy(0.01, -0.02, 0.03),
        now.translation + nalgebra::Vector3::new(0.002, -0.001, 0.003),
    );
    let (kp, kd) = (100.0, 20.0);
    for kind in [ContactKind::SixD, ContactKind::ThreeD] {
        let c = Contact::new(&m, "L_FOOT", kind)
            .unwrap()
            .with_baumgarte(kp, kd, reference);
        let set = ContactSet::from_contacts(&m, vec![c]);
        let qdd = contact_dynamics(&m, &mut d, &q, &qd, &tau, &set)
            .unwrap()
            .0
            .to_vec();
        frame_kinematics(&m, &mut d, &q, &qd, Some(&qdd));
        let p = pose_of(&m, &d, foot);
        let v = frame_velocity(&m, &d, foot, ReferenceFrame::Local);
        let e_lin = p.rotation.tr_mul(&(p.translation - reference.translation));
        match kind {
            ContactKind::SixD => {
                let e_rot = log3(&reference.rotation.tr_mul(&p.rotation));
                let a = frame_acceleration(&m, &d, foot, ReferenceFrame::Local);
                let want_w = -(e_rot * kp + v.angular * kd);
                let want_v = -(e_lin * kp + v.linear * kd);
                assert!(
                    (a.angular - want_w).amax() < 1e-10 * (1.0 + want_w.amax()),
                    "{a:?} {want_w}"
                );
                assert!((a.linear - want_v).amax() < 1e-10 * (1.0 + want_v.amax()));
            }
            ContactKind::ThreeD => {
                let a = frame_classical_acceleration(&m, &d, foot, ReferenceFrame::Local);
                let want = -(e_lin * kp + v.linear * kd);
                assert!((a.linear - want).amax() < 1e-10 * (1.0 + want.amax()));
            }
        }
    }
    // The small-angle-accurate log: a rotation of 1e-7 rad about z.
    let r = spatial::model::rotation_about(&nalgebra::Vector3::z(), 1e-7);
    assert!((log3(&r) - nalgebra::Vector3::new(0.0, 0.0, 1e-7)).amax() < 1e-20);
    let _ = Matrix3::<f64>::identity();
}

#[test]
fn singular_contact_sets_are_named_or_damped() {
    let m = humanoid_tree(5);
    let n = m.nv();
    let mut d = Data::new(&m);
    let (q, qd, tau) = (vec![0.2; n], vec![0.1; n], vec![0.0; n]);
    // The same sole twice.
    let twice = ContactSet::new(&m, &["f_ankle_roll", "f_ankle_roll"], ContactKind::SixD).unwrap();
    let err = contact_dynamics(&m, &mut d, &q, &qd, &tau, &twice).unwrap_err();
    assert_eq!(
        err,
        DynamicsError::SingularContacts {
            contacts: vec!["f_ankle_roll".into(), "f_ankle_roll".into()],
            contact: "f_ankle_roll".into(),
        }
    );
    assert_eq!(
        err.to_string(),
        "contact \"f_ankle_roll\": singular contact set [\"f_ankle_roll\", \"f_ankle_roll\"] (its \
         constraints repeat those of the contacts before it, or nothing can move it); remove it \
         or set a damping"
    );
    // A contact on the fixed root: nothing moves it.
    let root = ContactSet::new(&m, &["support_sole"], ContactKind::ThreeD).unwrap();
    assert!(matches!(
        contact_dynamics(&m, &mut d, &q, &qd, &tau, &root),
        Err(DynamicsError::SingularContacts { contact, .. }) if contact == "support_sole"
    ));
    // Damped: solved, the two halves share the sole's force, and the sole barely accelerates.
    let single = ContactSet::new(&m, &["f_ankle_roll"], ContactKind::SixD).unwrap();
    let (_, f1) = contact_dynamics(&m, &mut d, &q, &qd, &tau, &single).unwrap();
    let f1 = f1.to_vec();
    let damped = twice.with_damping(1e-9);
    let (qdd, f2) = contact_dynamics(&m, &mut d, &q, &qd, &tau, &damped).unwrap();
    let (qdd, f2) = (qdd.to_vec(), f2.to_vec());
    for r in 0..6 {
        assert!(
            (f2[r] - f2[r + 6]).abs() < 1e-5 * (1.0 + f1[r].abs()),
            "{f2:?}"
        );
        assert!(
            (f2[r] + f2[r + 6] - f1[r]).abs() < 1e-5 * (1.0 + f1[r].abs()),
            "{f2:?} {f1:?}"
        );
    }
    frame_kinematics(&m, &mut d, &q, &qd, Some(&qdd));
    let a = frame_acceleration(
        &m,
        &d,
        m.locate("f_ankle_roll").unwrap(),
        ReferenceFrame::Local,
    );
    assert!(a.to_vector().amax() < 1e-5, "{a:?}");
    // Unknown names are refused when the set is made.
    assert_eq!(
        ContactSet::new(&m, &["nope"], ContactKind::SixD).unwrap_err(),
        ModelError::UnknownName("nope".into())
    );
}

/// `T + V` along the motion: its rate against the power of τ and of the contact forces.
#[test]
fn power_balance_holds_with_contacts() {
    let mut rng = Rng::new(34);
    for (m, set) in cases() {
        let n = m.nv();
        let mut d = Data::new(&m);
        let q = configuration(&m, &mut rng);
        // A velocity the contacts allow (a perfectly inelastic impulse on a random one): then the
        // contact forces do no work.
        let v0 = rng.vec(n, 1.0);
        let qd = impulse_dynamics(&m, &mut d, &q, &v0, &set, 0.0)
            .unwrap()
            .0
            .to_vec();
        let tau = rng.vec(n, 1.0);
        let (qdd, lambda) = contact_dynamics(&m, &mut d, &q, &qd, &tau, &set).unwrap();
        let (qdd, lambda) = (qdd.to_vec(), lambda.to_vec());
        let (jac, _) = jacobian_and_drift(&m, &set, &q, &qd);
        let jv = &jac * DVector::from_column_slice(&qd);
        let contact_power: f64 = jv.iter().zip(&lambda).map(|(a, b)| a * b).sum();
        let tau_power: f64 = tau.iter().zip(&qd).map(|(a, b)| a * b).sum();
        let mut energy = |t: f64| {
            // q(t) = q ⊕ (t q̇ + ½ t² q̈) (a plain sum on a fixed base): q'(0) = q̇.
            let step: Vec<f64> = (0..n).map(|i| t * qd[i] + 0.5 * t * t * qdd[i]).collect();
            let qt = m.integrate(&q, &step, 1.0);
            let vt: Vec<f64> = (0..n).map(|i| qd[i] + t * qdd[i]).collect();
            kinetic_energy(&m, &mut d, &qt, &vt) + potential_energy(&m, &mut d, &qt)
        };
        let h = 1e-5;
        let rate = (energy(h) - energy(-h)) / (2.0 * h);
        let scale = 1.0 + tau_power.abs() + rate.abs();
        assert!(
            contact_power.abs() < 1e-10 * scale,
            "{}: λ·Jq̇ = {contact_power:e}",
            m.root_name()
        );
        assert!(
            (rate - tau_power).abs() < 1e-6 * scale,
            "{}: dE/dt {rate} vs τ·q̇ {tau_power}",
            m.root_name()
        );
    }
}

#[test]
fn impulse_dynamics_matches_kkt_and_never_adds_energy() {
    let mut rng = Rng::new(35);
    for (m, set) in cases() {
        let n = m.nv();
        let mut d = Data::new(&m);
        for e in [0.0, 0.4, 1.0] {
            let (q, v_minus) = (configuration(&m, &mut rng), rng.vec(n, 1.0));
            let (v_plus, imp) = impulse_dynamics(&m, &mut d, &q, &v_minus, &set, e).unwrap();
            let (v_plus, imp) = (v_plus.to_vec(), imp.to_vec());
            let h = mass_matrix(&m, &q);
            let (jac, _) = jacobian_and_drift(&m, &set, &q, &v_minus);
            let vm = DVector::from_column_slice(&v_minus);
            let (v_ref, imp_ref) = kkt(&h, &jac, &(&h * &vm), &(-e * (&jac * &vm)));
            // HOAP-3's H has cond ≈ 1.6e9 (light hands): compare the velocities in the energy
            // norm ‖x‖_H = √(xᵀ H x), which that conditioning does not amplify, and check the
            // residuals of both KKT equations.
            let dv = DVector::from_column_slice(&v_plus) - DVector::from_column_slice(&v_ref);
            let e1 = (dv.dot(&(&h * &dv)) / vm.dot(&(&h * &vm))).sqrt();
            let e2 = rel_err(&imp, &imp_ref);
            let momentum = &h * (DVector::from_column_slice(&v_plus) - &vm)
                - jac.transpose() * DVector::from_column_slice(&imp);
            assert!(
                e1 < 1e-10 && e2 < 1e-10,
                "{}: v⁺ {e1:e}, Λ {e2:e}",
                m.root_name()
            );
            assert!(
                momentum.amax() < 1e-12 * (1.0 + (&h * &vm).amax()),
                "{}",
                m.root_name()
            );
            // J v⁺ = −e J v⁻.
            let jp = &jac * DVector::from_column_slice(&v_plus);
            let jm = &jac * &vm;
            assert!(
                (jp + jm * e).amax()
                    < 1e-10 * (1.0 + v_minus.iter().fold(0.0f64, |s, x| s.max(x.abs())))
            );
            let t_minus = kinetic_energy(&m, &mut d, &q, &v_minus);
            let t_plus = kinetic_energy(&m, &mut d, &q, &v_plus);
            assert!(
                t_plus <= t_minus * (1.0 + 1e-12),
                "{}: T⁺ {t_plus} > T⁻ {t_minus}",
                m.root_name()
            );
            if e == 1.0 {
                assert!(
                    (t_plus - t_minus).abs() < 1e-10 * t_minus,
                    "elastic: {t_plus} vs {t_minus}"
                );
            }
        }
    }
    let (m, set) = cases().remove(0);
    let n = m.nv();
    let mut d = Data::new(&m);
    for bad in [-0.1, 1.5, f64::NAN] {
        let err = impulse_dynamics(&m, &mut d, &m.neutral(), &vec![0.0; n], &set, bad).unwrap_err();
        assert!(matches!(err, DynamicsError::InvalidRestitution { .. }));
    }
    assert_eq!(
        DynamicsError::InvalidRestitution { value: 1.5 }.to_string(),
        "restitution must be in [0, 1], got 1.5"
    );
}

#[test]
fn contact_inverse_dynamics_on_a_fixed_base() {
    let mut rng = Rng::new(36);
    for (m, set) in cases().into_iter().filter(|(m, _)| !m.is_floating()) {
        let n = m.nv();
        let mut d = Data::new(&m);
        let (q, qd, tau) = (rng.vec(n, 1.0), rng.vec(n, 1.0), rng.vec(n, 1.0));
        let (qdd, lambda) = contact_dynamics(&m, &mut d, &q, &qd, &tau, &set).unwrap();
        let (qdd, lambda) = (qdd.to_vec(), lambda.to_vec());
        // Every coordinate is actuated: the minimum-norm forces are zero and τ is the RNEA's,
        // which is τ + Jᵀ λ of the forward problem.
        let (tau_id, f_id) = contact_inverse_dynamics(&m, &mut d, &q, &qd, &qdd, &set).unwrap();
        let (tau_id, f_id) = (tau_id.to_vec(), f_id.to_vec());
        assert!(f_id.iter().all(|&f| f == 0.0) && f_id.len() == set.dim());
        let (jac, _) = jacobian_and_drift(&m, &set, &q, &qd);
        let want = DVector::from_column_slice(&tau)
            + jac.transpose() * DVector::from_column_slice(&lambda);
        assert!(
            rel_err(&tau_id, want.as_slice()) < 1e-10,
            "{}",
            m.root_name()
        );
        // A motion the contacts forbid.
        let wrong: Vec<f64> = qdd.iter().map(|x| x + 0.01).collect();
        match contact_inverse_dynamics(&m, &mut d, &q, &qd, &wrong, &set) {
            Err(DynamicsError::InconsistentMotion {
                contact,
                residual,
                tolerance,
            }) => {
                assert_eq!(contact, set.contacts()[0].name);
                assert!(residual > 1e-4 && tolerance == 1e-8, "{residual}");
            }
            other => panic!("{other:?}"),
        }
    }
    let e = DynamicsError::InconsistentMotion {
        contact: "L_FOOT".into(),
        residual: 0.0125,
        tolerance: 1e-8,
    };
    assert_eq!(
        e.to_string(),
        "contact \"L_FOOT\": the motion violates the contact (residual acceleration 1.25e-2 > \
         tolerance 1e-8)"
    );
}

/// The batch forms are loops of single calls, bit for bit, on the serial and the parallel path
/// (floating HOAP-3, both soles), and name the first failing sample.
#[test]
fn contact_batches_equal_single_calls() {
    let m = hoap3().with_floating_base().unwrap();
    let set = ContactSet::new(&m, &["R_FOOT", "L_FOOT"], ContactKind::SixD).unwrap();
    let (nq, nv, k) = (m.nq(), m.nv(), set.dim());
    let mut rng = Rng::new(41);
    for samples in [3, 700] {
        let mut q = Vec::new();
        for _ in 0..samples {
            q.extend(spatial::random::random_configuration(&m, &mut rng));
        }
        let (qd, tau) = (rng.vec(samples * nv, 1.0), rng.vec(samples * nv, 1.0));
        let (mut a, mut f) = (vec![0.0; samples * nv], vec![0.0; samples * k]);
        batch::contact_dynamics_batch(&m, &set, &q, &qd, &tau, &mut a, &mut f).unwrap();
        let (mut v, mut p) = (vec![0.0; samples * nv], vec![0.0; samples * k]);
        batch::impulse_dynamics_batch(&m, &set, 0.3, &q, &qd, &mut v, &mut p).unwrap();
        let mut d = Data::new(&m);
        for s in [0, samples / 2, samples - 1] {
            let (rq, rv, rf) = (
                s * nq..(s + 1) * nq,
                s * nv..(s + 1) * nv,
                s * k..(s + 1) * k,
            );
            let (x, l) = contact_dynamics(
                &m,
                &mut d,
                &q[rq.clone()],
                &qd[rv.clone()],
                &tau[rv.clone()],
                &set,
            )
            .unwrap();
            assert_eq!(
                (x, l),
                (&a[rv.clone()], &f[rf.clone()]),
                "sample {s} of {samples}"
            );
            let (x, l) = impulse_dynamics(&m, &mut d, &q[rq], &qd[rv.clone()], &set, 0.3).unwrap();
            assert_eq!((x, l), (&v[rv], &p[rf]), "sample {s} of {samples}");
        }
    }
    // The same sole twice: singular at the first sample.
    let twice = ContactSet::new(&m, &["R_FOOT", "R_FOOT"], ContactKind::SixD).unwrap();
    let q = m.neutral();
    let (mut a, mut f) = (vec![0.0; nv], vec![0.0; 12]);
    let err = batch::contact_dynamics_batch(
        &m,
        &twice,
        &q,
        &vec![0.0; nv],
        &vec![0.0; nv],
        &mut a,
        &mut f,
    )
    .unwrap_err();
    assert_eq!(err.sample, 0);
    assert!(
        matches!(err.error, DynamicsError::SingularContacts { .. }),
        "{err}"
    );
}
