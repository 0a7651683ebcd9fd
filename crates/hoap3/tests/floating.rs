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
