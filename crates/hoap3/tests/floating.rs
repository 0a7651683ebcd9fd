//! `hoap3-floating`: the 23 joints of `hoap3-right` and a free-flyer at WAIST.
use hoap3::models::{self, builtin, STANDING_BASE_QUATERNION};
use spatial::model::lock::lock;
use spatial::random::{random_state, Rng};
use spatial::{algorithms::zmp::support_wrench, rnea, Data};

#[test]
fn sizes_names_and_joints() {
    let m = builtin("hoap3-floating").unwrap();
    assert_eq!((m.nq(), m.nv(), m.root_name()), (30, 29, "WAIST"));
    assert_eq!(m.floating_joint_name(), Some("root_joint"));
    let right = builtin("hoap3-right").unwrap();
    let mut a: Vec<&str> = m.joint_names().collect();
    let mut b: Vec<&str> = right.joint_names().collect();
    a.sort();
    b.sort();
    assert_eq!(a, b, "the same 23 joints as hoap3-right");
    assert!((m.total_mass() - 8.8026).abs() < 1e-4, "{}", m.total_mass());
}

#[test]
fn standing_at_rest_matches_the_pelvis_fixed_model() {
    // Base upright and not accelerating: the joint torques are those of the WAIST-fixed model
    // (same joints locked) and the base wrench is its support wrench, for any joint motion.
    let m = builtin("hoap3-floating").unwrap();
    let locked: Vec<(String, f64)> = models::LOCKED_IN_WHOLE_BODY
        .iter()
        .map(|j| (j.to_string(), 0.0))
        .collect();
    let fixed = lock(&models::hoap3().unwrap(), &locked).unwrap();
    assert_eq!(
        fixed.joint_names().collect::<Vec<_>>(),
        m.joint_names().collect::<Vec<_>>()
    );
    let mut rng = Rng::new(3);
    let (mut data, mut fdata) = (Data::new(&m), Data::new(&fixed));
    for _ in 0..10 {
        let (qj, qdj, qddj) = random_state(&mut rng, fixed.dof());
        let mut q = m.neutral();
        q[3..7].copy_from_slice(&STANDING_BASE_QUATERNION);
        q[7..].copy_from_slice(&qj);
        let mut qd = vec![0.0; 29];
        let mut qdd = vec![0.0; 29];
        qd[6..].copy_from_slice(&qdj);
        qdd[6..].copy_from_slice(&qddj);
        let tau = rnea(&m, &mut data, &q, &qd, &qdd, None).to_vec();
        let tau_fixed = rnea(&fixed, &mut fdata, &qj, &qdj, &qddj, None).to_vec();
        let scale = tau_fixed.iter().fold(1.0f64, |a, x| a.max(x.abs()));
        for (a, b) in tau[6..].iter().zip(&tau_fixed) {
            assert!((a - b).abs() < 1e-12 * scale, "{a} vs {b}");
        }
        let w = support_wrench(&fixed, &mut fdata, &qj, &qdj, &qddj).to_vector();
        for k in 0..6 {
            assert!(
                (tau[k] - w[k]).abs() < 1e-12 * w.norm(),
                "{k}: {} vs {}",
                tau[k],
                w[k]
            );
        }
    }
}

/// The cross-check only a re-rooting engine can make: `hoap3-floating` with a rigid 6D contact
/// at the right sole has exactly the dynamics of `hoap3-right` (welded at that sole) — the same
/// joint accelerations for the same torques, the same torques for the same motion, and a
/// contact wrench equal to the wrench the welded model's root transmits.
#[test]
fn a_sole_contact_is_the_re_rooted_model() {
    use spatial::model::configuration::rotation_to_quaternion;
    use spatial::{
        contact_dynamics, contact_inverse_dynamics, forward_kinematics, frame_acceleration,
        frame_kinematics, jacobian, pose_of, ContactKind, ContactSet, ReferenceFrame,
    };
    let fl = builtin("hoap3-floating").unwrap();
    let rr = builtin("hoap3-right").unwrap();
    let map: Vec<usize> = rr
        .joint_names()
        .map(|n| fl.joint_index(n).unwrap())
        .collect();
    let sole = fl.locate("R_FOOT").unwrap();
    let set = ContactSet::new(&fl, &["R_FOOT"], ContactKind::SixD).unwrap();
    let (mut df, mut dr) = (Data::new(&fl), Data::new(&rr));
    df.reserve_contacts(&set);
    let mut rng = Rng::new(17);
    let mut worst = [0.0f64; 4];
    for _ in 0..20 {
        let (qr, qdr, qddr) = random_state(&mut rng, rr.dof());
        let mut q = fl.neutral();
        let (mut v, mut a) = (vec![0.0; fl.nv()], vec![0.0; fl.nv()]);
        for (k, &i) in map.iter().enumerate() {
            q[7 + i] = qr[k];
            v[6 + i] = qdr[k];
            a[6 + i] = qddr[k];
        }
        // The base pose that puts the sole at the world origin, axes aligned.
        forward_kinematics(&fl, &mut df, &q);
        let foot = pose_of(&fl, &df, sole);
        let base = foot.inverse();
        q[..3].copy_from_slice(base.translation.as_slice());
        q[3..7].copy_from_slice(&rotation_to_quaternion(&base.rotation));
        // The base velocity and acceleration that keep the sole still: J v = 0, J a + J̇ v = 0.
        forward_kinematics(&fl, &mut df, &q);
        let mut j = nalgebra::DMatrix::zeros(6, fl.nv());
        jacobian(&fl, &df, sole, ReferenceFrame::Local, &mut j);
        let jb = j.columns(0, 6).clone_owned().lu();
        let jj = j.columns(6, fl.nv() - 6).clone_owned();
        let vb = jb
            .solve(&(-(&jj * nalgebra::DVector::from_column_slice(&v[6..]))))
            .unwrap();
        v[..6].copy_from_slice(vb.as_slice());
        frame_kinematics(&fl, &mut df, &q, &v, Some(&a));
        let drift = frame_acceleration(&fl, &df, sole, ReferenceFrame::Local).to_vector();
        let ab = jb.solve(&(-drift)).unwrap();
        a[..6].copy_from_slice(ab.as_slice());
        frame_kinematics(&fl, &mut df, &q, &v, Some(&a));
        let still = frame_acceleration(&fl, &df, sole, ReferenceFrame::Local)
            .to_vector()
            .norm();
        assert!(still < 1e-12, "the sole accelerates: {still:e}");

        let tau_r = rnea(&rr, &mut dr, &qr, &qdr, &qddr, None).to_vec();
        let wrench = support_wrench(&rr, &mut dr, &qr, &qdr, &qddr).to_vector();
        let mut tau = vec![0.0; fl.nv()];
        for (k, &i) in map.iter().enumerate() {
            tau[6 + i] = tau_r[k];
        }
        let scale_t = tau_r.iter().fold(1.0f64, |m, x| m.max(x.abs()));
        let scale_w = wrench.amax().max(1.0);
        // Forward: the same torques give the same joint accelerations and the root's wrench.
        let (qdd, force) = contact_dynamics(&fl, &mut df, &q, &v, &tau, &set).unwrap();
        let (qdd, force) = (qdd.to_vec(), force.to_vec());
        for (k, &i) in map.iter().enumerate() {
            worst[0] = worst[0].max((qdd[6 + i] - qddr[k]).abs());
        }
        for k in 0..6 {
            worst[0] = worst[0].max((qdd[k] - a[k]).abs());
            worst[1] = worst[1].max((force[k] - wrench[k]).abs() / scale_w);
        }
        // Inverse: the same motion needs the same joint torques, no base wrench, and the
        // same contact wrench.
        let (tau_c, force_c) = contact_inverse_dynamics(&fl, &mut df, &q, &v, &a, &set).unwrap();
        let (tau_c, force_c) = (tau_c.to_vec(), force_c.to_vec());
        for k in 0..6 {
            worst[2] = worst[2].max(tau_c[k].abs() / scale_t);
            worst[3] = worst[3].max((force_c[k] - wrench[k]).abs() / scale_w);
        }
        for (k, &i) in map.iter().enumerate() {
            worst[2] = worst[2].max((tau_c[6 + i] - tau_r[k]).abs() / scale_t);
        }
    }
    eprintln!(
        "qdd {:e}, forward wrench {:e}, torques {:e}, inverse wrench {:e}",
        worst[0], worst[1], worst[2], worst[3]
    );
    assert!(worst.iter().all(|w| *w < 1e-9), "{worst:?}");
}
