//! The analytical derivatives of inverse and forward dynamics (`rnea_derivatives`,
//! `aba_derivatives`) against central finite differences with Richardson extrapolation, and
//! the exact identities they satisfy, on seeded random trees of 1–40 bodies (revolute —
//! URDF's continuous is the same joint without limits — and prismatic, aligned and general
//! axes) and on HOAP-3 (models/hoap3.urdf, fixed at the waist and re-rooted at the right foot).
mod common;
use common::rel_err_mat;
use nalgebra::{DMatrix, DVector, Vector3};
use spatial::model::reroot::reroot;
use spatial::model::urdf;
use spatial::random::{humanoid_tree, random_state, random_tree, Rng, TreeOptions};
use spatial::*;

/// Richardson-extrapolated central difference of `f` at `x` along every coordinate:
/// `D(h) = (f(x + h e_c) − f(x − h e_c)) / 2h`, `(4 D(h/2) − D(h)) / 3` (error O(h⁴)).
fn jacobian_fd(x: &[f64], m: usize, mut f: impl FnMut(&[f64]) -> Vec<f64>) -> DMatrix<f64> {
    let h = 1e-3;
    let n = x.len();
    let mut out = DMatrix::zeros(m, n);
    let mut xp = x.to_vec();
    let mut central = |c: usize, h: f64| -> DVector<f64> {
        xp[c] = x[c] + h;
        let fp = DVector::from_vec(f(&xp));
        xp[c] = x[c] - h;
        let fm = DVector::from_vec(f(&xp));
        xp[c] = x[c];
        (fp - fm) / (2.0 * h)
    };
    for c in 0..n {
        let d1 = central(c, h);
        let d2 = central(c, h / 2.0);
        out.set_column(c, &((d2 * 4.0 - d1) / 3.0));
    }
    out
}

fn random_forces(rng: &mut Rng, n: usize) -> Vec<Force> {
    (0..n)
        .map(|_| Force::new(rng.vector3(2.0), rng.vector3(5.0)))
        .collect()
}

fn models() -> Vec<(String, Model)> {
    let mut out = Vec::new();
    let sizes = [1, 2, 3, 5, 8, 13, 21, 40];
    for (k, &n) in sizes.iter().enumerate() {
        let options = TreeOptions {
            prismatic_probability: 0.25,
            ..TreeOptions::default()
        };
        out.push((
            format!("random_tree({k}, {n})"),
            random_tree(100 + k as u64, n, &options),
        ));
    }
    out.push(("humanoid_tree(3)".into(), humanoid_tree(3)));
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/hoap3.urdf");
    let hoap3 = urdf::from_file(path).unwrap();
    let upright = hoap3.with_gravity(Vector3::new(0.0, -9.81, 0.0));
    out.push(("hoap3 (waist)".into(), hoap3));
    out.push((
        "hoap3 rerooted at R_FOOT".into(),
        reroot(&upright, "R_FOOT").unwrap(),
    ));
    out
}

/// A named model, a state `[q, q̇, q̈]` and optional external forces.
type Case = (String, Model, [Vec<f64>; 3], Option<Vec<Force>>);

/// One state per model, with and without external forces.
fn cases() -> Vec<Case> {
    let mut out = Vec::new();
    for (k, (name, model)) in models().into_iter().enumerate() {
        let mut rng = Rng::new(7 + k as u64);
        let (q, qd, qdd) = random_state(&mut rng, model.dof());
        let fe = random_forces(&mut rng, model.bodies().len());
        out.push((
            name.clone(),
            model.clone(),
            [q.clone(), qd.clone(), qdd.clone()],
            None,
        ));
        out.push((format!("{name} + f_ext"), model, [q, qd, qdd], Some(fe)));
    }
    out
}

#[test]
fn rnea_derivatives_match_finite_differences() {
    let mut worst = (0.0f64, String::new());
    for (name, model, [q, qd, qdd], fe) in cases() {
        let n = model.dof();
        let fe = fe.as_deref();
        let mut data = Data::new(&model);
        let (dq, dqd, h) = rnea_derivatives(&model, &mut data, &q, &qd, &qdd, fe);
        let (dq, dqd, h) = (dq.clone(), dqd.clone(), h.clone());
        let tau = data.tau().to_vec();
        let mut fd = Data::new(&model);
        let reference = rnea(&model, &mut fd, &q, &qd, &qdd, fe).to_vec();
        assert!(common::rel_err(&tau, &reference) < 1e-12, "{name}: τ");
        let num_q = jacobian_fd(&q, n, |x| rnea(&model, &mut fd, x, &qd, &qdd, fe).to_vec());
        let num_qd = jacobian_fd(&qd, n, |x| rnea(&model, &mut fd, &q, x, &qdd, fe).to_vec());
        let num_qdd = jacobian_fd(&qdd, n, |x| rnea(&model, &mut fd, &q, &qd, x, fe).to_vec());
        for (what, a, b) in [
            ("∂τ/∂q", &dq, &num_q),
            ("∂τ/∂q̇", &dqd, &num_qd),
            ("∂τ/∂q̈", &h, &num_qdd),
        ] {
            let e = rel_err_mat(a, b);
            assert!(e <= 1e-7, "{name}: {what} relative error {e:e}");
            if e > worst.0 {
                worst = (e, format!("{name} {what}"));
            }
        }
    }
    eprintln!(
        "worst relative error against finite differences: {:e} ({})",
        worst.0, worst.1
    );
}

#[test]
fn rnea_derivative_identities_hold() {
    for (name, model, [q, qd, qdd], fe) in cases() {
        let fe = fe.as_deref();
        let mut data = Data::new(&model);
        let (_, dqd, h) = rnea_derivatives(&model, &mut data, &q, &qd, &qdd, fe);
        let (dqd, h) = (dqd.clone(), h.clone());
        let mut other = Data::new(&model);
        let crba_h = crba(&model, &mut other, &q).clone();
        let e = rel_err_mat(&h, &crba_h);
        assert!(e <= 1e-11, "{name}: ∂τ/∂q̈ = H off by {e:e}");
        // τ is quadratic in q̇: (∂τ/∂q̇) q̇ = 2 (ID(q, q̇, q̈) − ID(q, 0, q̈)).
        let with = rnea(&model, &mut other, &q, &qd, &qdd, fe).to_vec();
        let zero = vec![0.0; model.dof()];
        let without = rnea(&model, &mut other, &q, &zero, &qdd, fe).to_vec();
        let lhs = &dqd * DVector::from_column_slice(&qd);
        let rhs: Vec<f64> = with
            .iter()
            .zip(&without)
            .map(|(a, b)| 2.0 * (a - b))
            .collect();
        let e = common::rel_err(lhs.as_slice(), &rhs);
        assert!(e <= 1e-11, "{name}: (∂τ/∂q̇) q̇ off by {e:e}");
    }
}

#[test]
fn aba_derivatives_match_finite_differences_and_identities() {
    let mut worst = 0.0f64;
    for (name, model, [q, qd, qdd], fe) in cases() {
        let n = model.dof();
        let fe = fe.as_deref();
        let mut other = Data::new(&model);
        let tau = rnea(&model, &mut other, &q, &qd, &qdd, fe).to_vec();
        let mut data = Data::new(&model);
        let (dq, dqd, minv) = aba_derivatives(&model, &mut data, &q, &qd, &tau, fe).unwrap();
        let (dq, dqd, minv) = (dq.clone(), dqd.clone(), minv.clone());
        let acc = data.qdd().to_vec();
        let mut fd = Data::new(&model);
        let num_q = jacobian_fd(&q, n, |x| {
            aba(&model, &mut fd, x, &qd, &tau, fe).unwrap().to_vec()
        });
        let num_qd = jacobian_fd(&qd, n, |x| {
            aba(&model, &mut fd, &q, x, &tau, fe).unwrap().to_vec()
        });
        let num_tau = jacobian_fd(&tau, n, |x| {
            aba(&model, &mut fd, &q, &qd, x, fe).unwrap().to_vec()
        });
        for (what, a, b) in [
            ("∂q̈/∂q", &dq, &num_q),
            ("∂q̈/∂q̇", &dqd, &num_qd),
            ("∂q̈/∂τ", &minv, &num_tau),
        ] {
            let e = rel_err_mat(a, b);
            assert!(e <= 1e-7, "{name}: {what} relative error {e:e}");
            worst = worst.max(e);
        }
        // Identities at the ABA acceleration, against dense nalgebra solves.
        let h = crba(&model, &mut other, &q).clone();
        let lu = h.clone().lu();
        let e = rel_err_mat(&minv, &lu.try_inverse().unwrap());
        assert!(e <= 1e-11, "{name}: ∂q̈/∂τ = H⁻¹ off by {e:e}");
        let (tq, tqd, _) = rnea_derivatives(&model, &mut other, &q, &qd, &acc, fe);
        let (tq, tqd) = (tq.clone(), tqd.clone());
        let e = rel_err_mat(&dq, &-h.clone().lu().solve(&tq).unwrap());
        assert!(e <= 1e-11, "{name}: ∂q̈/∂q = −H⁻¹ ∂τ/∂q off by {e:e}");
        let e = rel_err_mat(&dqd, &-h.lu().solve(&tqd).unwrap());
        assert!(e <= 1e-11, "{name}: ∂q̈/∂q̇ = −H⁻¹ ∂τ/∂q̇ off by {e:e}");
        // `aba_derivatives` leaves ∂τ at its q̈ (its accelerations added to the bias pass, so
        // equal to rounding).
        let e = rel_err_mat(data.dtau_dq(), &tq).max(rel_err_mat(data.dtau_dqd(), &tqd));
        assert!(
            e <= 1e-12,
            "{name}: ∂τ left by aba_derivatives off by {e:e}"
        );
    }
    eprintln!("worst relative error against finite differences: {worst:e}");
}

#[test]
fn allocating_forms_equal_the_in_place_ones() {
    let model = humanoid_tree(5);
    let mut rng = Rng::new(9);
    let (q, qd, qdd) = random_state(&mut rng, model.dof());
    let mut data = Data::new(&model);
    let (a, b, c) = inverse_dynamics_derivatives(&model, &q, &qd, &qdd);
    let r = rnea_derivatives(&model, &mut data, &q, &qd, &qdd, None);
    assert!(&a == r.0 && &b == r.1 && &c == r.2);
    let (a, b, c) = forward_dynamics_derivatives(&model, &q, &qd, &qdd).unwrap();
    let r = aba_derivatives(&model, &mut data, &q, &qd, &qdd, None).unwrap();
    assert!(&a == r.0 && &b == r.1 && &c == r.2);
}

#[test]
fn branches_do_not_couple() {
    // Two one-joint branches on the root: every cross entry is exactly zero.
    let mut rng = Rng::new(2);
    let model = ModelBuilder::new("base")
        .revolute(
            "a",
            "ja",
            "base",
            Transform::IDENTITY,
            Vector3::x(),
            spatial::random::random_inertia(&mut rng),
        )
        .unwrap()
        .revolute(
            "b",
            "jb",
            "base",
            Transform::IDENTITY,
            Vector3::y(),
            spatial::random::random_inertia(&mut rng),
        )
        .unwrap()
        .build()
        .unwrap();
    let (q, qd, qdd) = random_state(&mut rng, 2);
    let mut data = Data::new(&model);
    let (dq, dqd, h) = rnea_derivatives(&model, &mut data, &q, &qd, &qdd, None);
    assert!(h[(0, 0)] > 0.0 && h[(1, 1)] > 0.0);
    for m in [dq, dqd, h] {
        assert_eq!((m[(0, 1)], m[(1, 0)]), (0.0, 0.0));
    }
}

#[test]
fn a_singular_model_fails_with_the_joint_named() {
    let model = ModelBuilder::new("base")
        .revolute(
            "link",
            "the_joint",
            "base",
            Transform::IDENTITY,
            Vector3::z(),
            Inertia::ZERO,
        )
        .unwrap()
        .build()
        .unwrap();
    let mut data = Data::new(&model);
    let e = aba_derivatives(&model, &mut data, &[0.0], &[0.0], &[0.0], None).unwrap_err();
    assert!(e.to_string().contains("the_joint"), "{e}");
}

/// The scalar backend is a loop of single calls, bit for bit (the lane backends agree to
/// rounding: `tests/simd.rs::derivative_lanes_match_scalar`).
#[test]
fn scalar_batches_equal_single_calls_bit_for_bit() {
    let model = humanoid_tree(4);
    let n = model.dof();
    let mut rng = Rng::new(11);
    // 300 samples: several blocks, and (300 × 23 bodies) enough work for the thread pool.
    let samples = 300;
    let (q, qd, qdd) = (
        rng.vec(samples * n, 1.0),
        rng.vec(samples * n, 1.0),
        rng.vec(samples * n, 1.0),
    );
    {
        let backend = batch::Backend::Scalar;
        let mut out = vec![f64::NAN; samples * 3 * n * n];
        batch::rnea_derivatives_batch(&model, backend, &q, &qd, &qdd, &mut out);
        let mut fd = vec![f64::NAN; samples * 3 * n * n];
        batch::aba_derivatives_batch(&model, backend, &q, &qd, &qdd, &mut fd).unwrap();
        let mut data = Data::new(&model);
        for k in [0, 1, 63, 64, 150, samples - 1] {
            let row = |x: &[f64]| x[k * n..(k + 1) * n].to_vec();
            let (a, b, c) =
                rnea_derivatives(&model, &mut data, &row(&q), &row(&qd), &row(&qdd), None);
            let at = |m: &DMatrix<f64>, block: usize, r: usize, c: usize| {
                (m[(r, c)], out[k * 3 * n * n + block * n * n + r * n + c])
            };
            for (block, m) in [a, b, c].into_iter().enumerate() {
                for r in 0..n {
                    for c in 0..n {
                        let (x, y) = at(m, block, r, c);
                        assert_eq!(
                            x.to_bits(),
                            y.to_bits(),
                            "sample {k} block {block} ({r}, {c})"
                        );
                    }
                }
            }
            let (a, b, c) =
                aba_derivatives(&model, &mut data, &row(&q), &row(&qd), &row(&qdd), None).unwrap();
            for (block, m) in [a, b, c].into_iter().enumerate() {
                for r in 0..n {
                    for c in 0..n {
                        let y = fd[k * 3 * n * n + block * n * n + r * n + c];
                        assert_eq!(
                            m[(r, c)].to_bits(),
                            y.to_bits(),
                            "ABA sample {k} block {block}"
                        );
                    }
                }
            }
        }
    }
}

/// Floating random trees, the floating humanoid tree and HOAP-3 with a free-flyer at the waist.
fn floating_models() -> Vec<(String, Model)> {
    let mut out: Vec<(String, Model)> = [0usize, 1, 3, 8, 21]
        .iter()
        .enumerate()
        .map(|(k, &n)| {
            let options = TreeOptions {
                prismatic_probability: 0.25,
                ..TreeOptions::default()
            };
            let m = random_tree(300 + k as u64, n, &options);
            (
                format!("floating random_tree({n})"),
                m.with_floating_base().unwrap(),
            )
        })
        .collect();
    out.push((
        "floating humanoid_tree(3)".into(),
        humanoid_tree(3).with_floating_base().unwrap(),
    ));
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/hoap3.urdf");
    let hoap3 = urdf::from_file(path).unwrap();
    out.push(("floating hoap3".into(), hoap3.with_floating_base().unwrap()));
    out
}

/// `jacobian_fd` in the tangent space: column c differences `f(q ⊕ ±h e_c)` (⊕ = integrate).
fn tangent_fd(
    model: &Model,
    q: &[f64],
    m: usize,
    mut f: impl FnMut(&[f64]) -> Vec<f64>,
) -> DMatrix<f64> {
    let nv = model.nv();
    let zero = vec![0.0; nv];
    jacobian_fd(&zero, m, |d| f(&model.integrate(q, d, 1.0)))
}

#[test]
fn floating_base_derivatives_match_finite_differences_through_integrate() {
    let mut worst = (0.0f64, String::new());
    for (k, (name, model)) in floating_models().into_iter().enumerate() {
        let nv = model.nv();
        let mut rng = Rng::new(41 + k as u64);
        let (q, qd, qdd) = spatial::random::random_model_state(&model, &mut rng);
        let forces = random_forces(&mut rng, model.bodies().len() + 1);
        for fe in [None, Some(&forces[..])] {
            let label = format!("{name}{}", if fe.is_some() { " + f_ext" } else { "" });
            let mut data = Data::new(&model);
            let (dq, dqd, h) = rnea_derivatives(&model, &mut data, &q, &qd, &qdd, fe);
            let (dq, dqd, h) = (dq.clone(), dqd.clone(), h.clone());
            let tau = data.tau().to_vec();
            let mut fd = Data::new(&model);
            let reference = rnea(&model, &mut fd, &q, &qd, &qdd, fe).to_vec();
            assert!(common::rel_err(&tau, &reference) < 1e-12, "{label}: τ");
            let e = rel_err_mat(&h, &crba(&model, &mut fd, &q).clone());
            assert!(e <= 1e-11, "{label}: H off by {e:e}");
            let num_q = tangent_fd(&model, &q, nv, |x| {
                rnea(&model, &mut fd, x, &qd, &qdd, fe).to_vec()
            });
            let num_qd = jacobian_fd(&qd, nv, |x| rnea(&model, &mut fd, &q, x, &qdd, fe).to_vec());
            // The ABA at τ gives back q̈; its derivatives against the same differences.
            let mut ad = Data::new(&model);
            let (aq, aqd, minv) = aba_derivatives(&model, &mut ad, &q, &qd, &tau, fe).unwrap();
            let (aq, aqd, minv) = (aq.clone(), aqd.clone(), minv.clone());
            let acc = ad.qdd().to_vec();
            // A round trip through τ (HOAP-3's light hands make H ill-conditioned: 7e-7 with
            // the random forces), not a check of the derivatives.
            let e = common::rel_err(&acc, &qdd);
            assert!(e < 1e-5, "{label}: ABA q̈ off by {e:e}");
            let fq = tangent_fd(&model, &q, nv, |x| {
                aba(&model, &mut fd, x, &qd, &tau, fe).unwrap().to_vec()
            });
            let fqd = jacobian_fd(&qd, nv, |x| {
                aba(&model, &mut fd, &q, x, &tau, fe).unwrap().to_vec()
            });
            let ftau = jacobian_fd(&tau, nv, |x| {
                aba(&model, &mut fd, &q, &qd, x, fe).unwrap().to_vec()
            });
            for (what, a, b) in [
                ("∂τ/∂q", &dq, &num_q),
                ("∂τ/∂q̇", &dqd, &num_qd),
                ("∂q̈/∂q", &aq, &fq),
                ("∂q̈/∂q̇", &aqd, &fqd),
                ("∂q̈/∂τ", &minv, &ftau),
            ] {
                let e = rel_err_mat(a, b);
                assert!(e <= 1e-7, "{label}: {what} relative error {e:e}");
                if e > worst.0 {
                    worst = (e, format!("{label} {what}"));
                }
            }
            let lu = h.clone().lu();
            let e = rel_err_mat(&aq, &-lu.solve(&ad.dtau_dq().clone()).unwrap());
            assert!(e <= 1e-11, "{label}: ∂q̈/∂q = −H⁻¹ ∂τ/∂q off by {e:e}");
            let e = rel_err_mat(&minv, &lu.try_inverse().unwrap());
            assert!(e <= 1e-11, "{label}: H⁻¹ off by {e:e}");
        }
    }
    eprintln!(
        "floating base, worst relative error against finite differences: {:e} ({})",
        worst.0, worst.1
    );
}
