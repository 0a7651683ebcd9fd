//! The batch path equals a loop of single calls, bit for bit; singular models fail by name.
use spatial::batch::{self, ForwardMethod};
use spatial::model::urdf;
use spatial::random::{humanoid_tree, Rng};
use spatial::{aba, crba, forward_dynamics_crba, rnea, Data, DynamicsError};

#[test]
fn batch_equals_loop_of_single_calls() {
    let model = humanoid_tree(3);
    let n = model.dof();
    let samples = 1000; // several parallel blocks
    let mut rng = Rng::new(5);
    let q = rng.vec(samples * n, 1.0);
    let qd = rng.vec(samples * n, 1.0);
    let qdd = rng.vec(samples * n, 1.0);
    let mut tau = vec![0.0; samples * n];
    batch::inverse_dynamics(&model, &q, &qd, &qdd, &mut tau);
    let mut h = vec![0.0; samples * n * n];
    batch::mass_matrix(&model, &q, &mut h);
    let mut fd_aba = vec![0.0; samples * n];
    batch::forward_dynamics(&model, ForwardMethod::Aba, &q, &qd, &tau, &mut fd_aba).unwrap();
    let mut fd_crba = vec![0.0; samples * n];
    batch::forward_dynamics(&model, ForwardMethod::Crba, &q, &qd, &tau, &mut fd_crba).unwrap();
    let mut data = Data::new(&model);
    for k in 0..samples {
        let r = k * n..(k + 1) * n;
        let t = rnea(
            &model,
            &mut data,
            &q[r.clone()],
            &qd[r.clone()],
            &qdd[r.clone()],
            None,
        )
        .to_vec();
        assert_eq!(t, &tau[r.clone()], "sample {k}");
        assert_eq!(
            crba(&model, &mut data, &q[r.clone()]).as_slice(),
            &h[k * n * n..(k + 1) * n * n]
        );
        let a = aba(&model, &mut data, &q[r.clone()], &qd[r.clone()], &t, None)
            .unwrap()
            .to_vec();
        assert_eq!(a, &fd_aba[r.clone()]);
        let c = forward_dynamics_crba(&model, &mut data, &q[r.clone()], &qd[r.clone()], &t, None)
            .unwrap()
            .to_vec();
        assert_eq!(c, &fd_crba[r]);
    }
}

#[test]
fn a_massless_chain_is_reported_by_name() {
    let text = r#"<robot name="r">
      <link name="base"/><link name="a"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
      <link name="ghost"/>
      <joint name="shoulder" type="revolute"><parent link="base"/><child link="a"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
      <joint name="empty_wrist" type="revolute"><parent link="a"/><child link="ghost"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
    </robot>"#;
    let model = urdf::from_str(text).unwrap();
    let mut data = Data::new(&model);
    let expected = DynamicsError::SingularInertia {
        joint: "empty_wrist".into(),
    };
    let z = [0.0, 0.0];
    assert_eq!(
        aba(&model, &mut data, &z, &z, &z, None).unwrap_err(),
        expected
    );
    assert_eq!(
        forward_dynamics_crba(&model, &mut data, &z, &z, &z, None).unwrap_err(),
        expected
    );
    let mut out = vec![0.0; 200];
    let q = vec![0.0; 200];
    let err =
        batch::forward_dynamics(&model, ForwardMethod::Aba, &q, &q, &q, &mut out).unwrap_err();
    assert_eq!(err.sample, 0);
    assert!(err.to_string().contains("\"empty_wrist\""), "{err}");
}
