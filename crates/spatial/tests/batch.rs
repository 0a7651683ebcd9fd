//! The batch path equals a loop of single calls (bit for bit on the scalar backend, to rounding
//! on the SIMD lane backend); singular models fail by name.
mod common;

use common::rel_err;
use spatial::batch::Backend;
use spatial::batch::{self, ForwardMethod};
use spatial::model::urdf;
use spatial::random::{humanoid_tree, Rng};
use spatial::{
    aba, crba, forward_dynamics_crba, nonlinear_effects, rnea, Data, DynamicsError, Model,
};

/// The batch outputs `(τ, H, q̈ by ABA, q̈ by CRBA)` for the inputs, with τ as the input of FD.
fn batch_outputs(
    model: &Model,
    backend: Backend,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = model.dof();
    let samples = q.len() / n;
    let mut tau = vec![0.0; samples * n];
    batch::inverse_dynamics_batch(model, backend, q, qd, qdd, &mut tau);
    let mut h = vec![0.0; samples * n * n];
    batch::mass_matrix_batch(model, backend, q, &mut h);
    let mut fd_aba = vec![0.0; samples * n];
    batch::forward_dynamics_batch(model, backend, ForwardMethod::Aba, q, qd, &tau, &mut fd_aba)
        .unwrap();
    let mut fd_crba = vec![0.0; samples * n];
    batch::forward_dynamics_batch(
        model,
        backend,
        ForwardMethod::Crba,
        q,
        qd,
        &tau,
        &mut fd_crba,
    )
    .unwrap();
    (tau, h, fd_aba, fd_crba)
}

#[test]
fn batch_equals_loop_of_single_calls() {
    let model = humanoid_tree(3);
    let n = model.dof();
    let samples = 1000; // several parallel blocks, and a tail of 1000 mod 8 = 0, mod 64 = 40
    let mut rng = Rng::new(5);
    let q = rng.vec(samples * n, 1.0);
    let qd = rng.vec(samples * n, 1.0);
    let qdd = rng.vec(samples * n, 1.0);

    // The scalar backend: bit for bit.
    let (tau, h, fd_aba, fd_crba) = batch_outputs(&model, Backend::Scalar, &q, &qd, &qdd);
    // The default backend: SIMD lanes on CPUs with AVX2 + FMA, else the scalar loop again.
    let lanes = Backend::Auto.resolve() != Backend::Scalar;
    eprintln!("Backend::Auto runs as {}", Backend::Auto.resolve().name());
    let (l_tau, l_h, l_aba, l_crba) = batch_outputs(&model, Backend::Auto, &q, &qd, &qdd);

    let mut data = Data::new(&model);
    for k in 0..samples {
        let r = k * n..(k + 1) * n;
        let rh = k * n * n..(k + 1) * n * n;
        let (qk, qdk) = (&q[r.clone()], &qd[r.clone()]);
        let t = rnea(&model, &mut data, qk, qdk, &qdd[r.clone()], None).to_vec();
        assert_eq!(t, &tau[r.clone()], "sample {k}");
        let hk = crba(&model, &mut data, qk).as_slice().to_vec();
        assert_eq!(hk, &h[rh.clone()]);
        let a = aba(&model, &mut data, qk, qdk, &t, None).unwrap().to_vec();
        assert_eq!(a, &fd_aba[r.clone()]);
        let c = forward_dynamics_crba(&model, &mut data, qk, qdk, &t, None)
            .unwrap()
            .to_vec();
        assert_eq!(c, &fd_crba[r.clone()]);
        if !lanes {
            continue;
        }
        // The lanes fuse multiply-adds and evaluate sin/cos with their own polynomial, so they
        // agree with the loop to rounding, not bit for bit (see `tests/simd.rs` for the
        // measures): τ and H within 1e-14 relative (absolute below 1); q̈, whose forward error is
        // the rounding amplified by the conditioning of H (the two *scalar* methods differ by
        // up to ~1e-13 here), within 1e-14 as the residual ‖H Δq̈‖ / (‖H‖‖q̈‖ + ‖τ‖ + ‖C‖).
        assert!(rel_err(&l_tau[r.clone()], &t) <= 1e-14, "sample {k}");
        assert!(rel_err(&l_h[rh], &hk) <= 1e-14, "sample {k}");
        let nle = nonlinear_effects(&model, &mut data, qk, qdk, None).to_vec();
        let max = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for (lane, scalar) in [(&l_aba[r.clone()], &a), (&l_crba[r.clone()], &c)] {
            let mut res = 0.0f64;
            let mut norm_h = 0.0f64;
            for i in 0..n {
                let row = &hk[i * n..(i + 1) * n];
                let d: f64 = (0..n).map(|j| row[j] * (lane[j] - scalar[j])).sum();
                res = res.max(d.abs());
                norm_h = norm_h.max(row.iter().map(|x| x.abs()).sum());
            }
            let scale = norm_h * max(scalar) + max(&t) + max(&nle);
            assert!(
                res <= 1e-14 * scale,
                "sample {k}: residual {:e}",
                res / scale
            );
        }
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
    let err = batch::forward_dynamics_batch(
        &model,
        Backend::Auto,
        ForwardMethod::Aba,
        &q,
        &q,
        &q,
        &mut out,
    )
    .unwrap_err();
    assert_eq!(err.sample, 0);
    assert!(err.to_string().contains("\"empty_wrist\""), "{err}");
}

/// A thread keeps its batch workspace between calls, keyed on the model's construction: calls
/// that alternate between a model, the same model under another gravity or with another link
/// inertia (same shape, other constants), and another model each get that model's results
/// (the same as its single calls), on the sequential path (N = 40) and the parallel one.
#[test]
fn kept_workspaces_follow_the_model() {
    let a = humanoid_tree(3);
    let b = a.with_gravity(nalgebra::Vector3::new(1.0, -2.0, -3.0));
    let link = a.bodies()[5].name.clone();
    let c = a
        .with_inertia(
            &link,
            spatial::Inertia::from_com(
                2.0,
                nalgebra::Vector3::new(0.1, 0.0, 0.0),
                nalgebra::Matrix3::identity() * 0.01,
            ),
        )
        .unwrap();
    let d = humanoid_tree(4);
    let mut rng = Rng::new(9);
    for samples in [40, 1000] {
        for model in [&a, &b, &c, &d, &a, &c, &b] {
            let n = model.dof();
            let (q, qd, qdd) = (
                rng.vec(samples * n, 1.0),
                rng.vec(samples * n, 1.0),
                rng.vec(samples * n, 1.0),
            );
            let (tau, h, fd_aba, _) = batch_outputs(model, Backend::Auto, &q, &qd, &qdd);
            let mut data = Data::new(model);
            for k in 0..samples {
                let r = k * n..(k + 1) * n;
                let t = rnea(
                    model,
                    &mut data,
                    &q[r.clone()],
                    &qd[r.clone()],
                    &qdd[r.clone()],
                    None,
                )
                .to_vec();
                // Inverse dynamics and the ABA are bit for bit those of single calls on either
                // backend; the lanes' H within rounding.
                assert_eq!(&tau[r.clone()], &t[..], "sample {k}");
                let hk = crba(model, &mut data, &q[r.clone()]).as_slice().to_vec();
                assert!(rel_err(&h[k * n * n..(k + 1) * n * n], &hk) <= 1e-14);
                let x = aba(model, &mut data, &q[r.clone()], &qd[r.clone()], &t, None).unwrap();
                assert_eq!(&fd_aba[r], x, "sample {k}");
            }
        }
    }
}
