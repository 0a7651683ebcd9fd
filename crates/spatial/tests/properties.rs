//! Identities of the algorithms on seeded random trees (1–40 bodies, branching, random axes,
//! revolute and prismatic joints, random valid inertias, random states).
mod common;
use common::{rel_err, rel_err_mat};
use nalgebra::{DMatrix, DVector};
use spatial::random::{random_state, random_tree, Rng, TreeOptions};
use spatial::{
    aba, crba, forward_dynamics_crba, forward_kinematics, frame_jacobian, gravity_torques,
    kinetic_energy, ltdl, ltdl_factors, ltdl_solve, nonlinear_effects, potential_energy, rnea,
    Data, Force, Location, Model,
};

/// (seed, bodies) pairs: every size from 1 to 40, three seeds each.
fn cases() -> impl Iterator<Item = (u64, usize)> {
    (1..=40).flat_map(|n| (0..3).map(move |s| (1000 * n as u64 + s, n)))
}

fn trees() -> impl Iterator<Item = (u64, Model)> {
    cases().map(|(seed, n)| (seed, random_tree(seed, n, &TreeOptions::default())))
}

/// Relative tolerance of the paper's check, scaled by nothing: 1e-10.
const TOL: f64 = 1e-10;

#[test]
fn aba_inverts_rnea() {
    let mut worst = 0.0f64;
    for (seed, model) in trees() {
        let mut data = Data::new(&model);
        let mut rng = Rng::new(seed);
        let (q, qd, qdd) = random_state(&mut rng, model.dof());
        let tau = rnea(&model, &mut data, &q, &qd, &qdd, None).to_vec();
        let back = aba(&model, &mut data, &q, &qd, &tau, None)
            .unwrap()
            .to_vec();
        let e = rel_err(&back, &qdd);
        worst = worst.max(e);
        assert!(
            e < TOL,
            "seed {seed}, n = {}: ABA(RNEA(q̈)) differs from q̈ by {e:e}",
            model.dof()
        );
    }
    println!("worst relative error ABA(RNEA(q̈)) vs q̈: {worst:e}");
}

#[test]
fn crba_ltdl_forward_dynamics_inverts_rnea() {
    let mut worst = 0.0f64;
    for (seed, model) in trees() {
        let mut data = Data::new(&model);
        let mut rng = Rng::new(seed);
        let (q, qd, qdd) = random_state(&mut rng, model.dof());
        let tau = rnea(&model, &mut data, &q, &qd, &qdd, None).to_vec();
        let back = forward_dynamics_crba(&model, &mut data, &q, &qd, &tau, None)
            .unwrap()
            .to_vec();
        let e = rel_err(&back, &qdd);
        worst = worst.max(e);
        assert!(
            e < TOL,
            "seed {seed}: CRBA forward dynamics differs from q̈ by {e:e}"
        );
    }
    println!("worst relative error FD_CRBA(RNEA(q̈)) vs q̈: {worst:e}");
}

#[test]
fn mass_matrix_times_qdd_plus_bias_is_rnea() {
    for (seed, model) in trees() {
        let mut data = Data::new(&model);
        let mut rng = Rng::new(seed);
        let (q, qd, qdd) = random_state(&mut rng, model.dof());
        let tau = rnea(&model, &mut data, &q, &qd, &qdd, None).to_vec();
        let c = nonlinear_effects(&model, &mut data, &q, &qd, None).to_vec();
        let h = crba(&model, &mut data, &q).clone();
        let hq = &h * DVector::from_column_slice(&qdd) + DVector::from_column_slice(&c);
        let e = rel_err(hq.as_slice(), &tau);
        assert!(e < 1e-12, "seed {seed}: H q̈ + C differs from RNEA by {e:e}");
    }
}

#[test]
fn mass_matrix_is_symmetric_positive_definite_and_sparse() {
    for (seed, model) in trees() {
        let mut data = Data::new(&model);
        let mut rng = Rng::new(seed);
        let (q, _, _) = random_state(&mut rng, model.dof());
        let h = crba(&model, &mut data, &q).clone();
        assert_eq!(h, h.transpose(), "seed {seed}: H is not exactly symmetric");
        assert!(
            h.clone().cholesky().is_some(),
            "seed {seed}: H is not positive definite"
        );
        let n = model.dof();
        for i in 0..n {
            for j in 0..n {
                let related =
                    (j >= i && j < model.subtree_end(i)) || (i >= j && i < model.subtree_end(j));
                if !related {
                    assert_eq!(
                        h[(i, j)],
                        0.0,
                        "seed {seed}: H[{i},{j}] outside the branch pattern"
                    );
                }
            }
        }
    }
}

#[test]
fn ltdl_rebuilds_mass_matrix_and_solves() {
    for (seed, model) in trees() {
        let n = model.dof();
        let mut data = Data::new(&model);
        let mut rng = Rng::new(seed);
        let (q, b, _) = random_state(&mut rng, n);
        let h = crba(&model, &mut data, &q).clone();
        ltdl(&model, &mut data).unwrap();
        let (l, d) = ltdl_factors(&model, &data);
        assert!(
            d.iter().all(|&d| d > 0.0),
            "seed {seed}: a pivot is not positive"
        );
        let rebuilt = l.transpose() * DMatrix::from_diagonal(&d) * &l;
        let e = rel_err_mat(&rebuilt, &h);
        assert!(e < 1e-13, "seed {seed}: LᵀDL differs from H by {e:e}");
        let mut x = b.clone();
        ltdl_solve(&model, &data, &mut x);
        let hx = &h * DVector::from_column_slice(&x);
        let e = rel_err(hx.as_slice(), &b);
        assert!(e < TOL, "seed {seed}: H x differs from b by {e:e}");
    }
}

/// Richardson-extrapolated central difference of f at 0: O(h⁴).
fn derivative(f: &mut dyn FnMut(f64) -> f64, h: f64) -> f64 {
    let d = |f: &mut dyn FnMut(f64) -> f64, h: f64| (f(h) - f(-h)) / (2.0 * h);
    let d1 = d(f, h);
    let d2 = d(f, h / 2.0);
    (4.0 * d2 - d1) / 3.0
}

#[test]
fn power_balance_de_dt_equals_qd_dot_tau() {
    for (seed, model) in trees() {
        let n = model.dof();
        let mut data = Data::new(&model);
        let mut rng = Rng::new(seed);
        let (q, qd, qdd) = random_state(&mut rng, n);
        let tau = rnea(&model, &mut data, &q, &qd, &qdd, None).to_vec();
        let power: f64 = qd.iter().zip(&tau).map(|(a, b)| a * b).sum();
        // E along the path q(t) = q + q̇ t + ½ q̈ t².
        let mut energy = |t: f64| {
            let qt: Vec<f64> = (0..n)
                .map(|i| q[i] + qd[i] * t + 0.5 * qdd[i] * t * t)
                .collect();
            let qdt: Vec<f64> = (0..n).map(|i| qd[i] + qdd[i] * t).collect();
            kinetic_energy(&model, &mut data, &qt, &qdt) + potential_energy(&model, &mut data, &qt)
        };
        let de_dt = derivative(&mut energy, 1e-3);
        let scale = tau.iter().map(|t| t.abs()).sum::<f64>().max(1.0);
        let e = (de_dt - power).abs() / scale;
        assert!(
            e < 1e-9,
            "seed {seed}: dE/dt = {de_dt}, q̇·τ = {power}, rel {e:e}"
        );
    }
}

#[test]
fn gravity_torques_are_the_gradient_of_potential_energy() {
    for (seed, model) in trees() {
        let n = model.dof();
        let mut data = Data::new(&model);
        let mut rng = Rng::new(seed);
        let (q, _, _) = random_state(&mut rng, n);
        let g = gravity_torques(&model, &mut data, &q).to_vec();
        let grad: Vec<f64> = (0..n)
            .map(|i| {
                let mut v = |t: f64| {
                    let mut qt = q.clone();
                    qt[i] += t;
                    potential_energy(&model, &mut data, &qt)
                };
                derivative(&mut v, 1e-3)
            })
            .collect();
        let e = rel_err(&grad, &g);
        assert!(e < 1e-9, "seed {seed}: ∂V/∂q differs from G by {e:e}");
    }
}

fn random_forces(rng: &mut Rng, n: usize) -> Vec<Force> {
    (0..n)
        .map(|_| Force::new(rng.vector3(2.0), rng.vector3(2.0)))
        .collect()
}

#[test]
fn external_forces_agree_between_rnea_aba_and_jacobians() {
    for (seed, model) in trees() {
        let n = model.dof();
        let mut data = Data::new(&model);
        let mut rng = Rng::new(seed);
        let (q, qd, qdd) = random_state(&mut rng, n);
        let f_ext = random_forces(&mut rng, n);
        let tau = rnea(&model, &mut data, &q, &qd, &qdd, Some(&f_ext)).to_vec();
        let back = aba(&model, &mut data, &q, &qd, &tau, Some(&f_ext))
            .unwrap()
            .to_vec();
        assert!(rel_err(&back, &qdd) < TOL, "seed {seed}: ABA with f_ext");
        let back = forward_dynamics_crba(&model, &mut data, &q, &qd, &tau, Some(&f_ext))
            .unwrap()
            .to_vec();
        assert!(
            rel_err(&back, &qdd) < TOL,
            "seed {seed}: CRBA FD with f_ext"
        );
        // τ(f) = τ(0) − Σ Jᵢᵀ fᵢ, with fᵢ in body i coordinates about its origin.
        let tau0 = rnea(&model, &mut data, &q, &qd, &qdd, None).to_vec();
        forward_kinematics(&model, &mut data, &q);
        let mut expected = tau0.clone();
        let mut jac = DMatrix::zeros(6, n);
        for (i, f) in f_ext.iter().enumerate() {
            frame_jacobian(&model, &data, Location::Body(i), &mut jac);
            let r = data.body_poses()[i].rotation;
            let (nw, fw) = (r * f.angular, r * f.linear);
            for j in 0..n {
                expected[j] -= (0..3)
                    .map(|k| jac[(k, j)] * nw[k] + jac[(k + 3, j)] * fw[k])
                    .sum::<f64>();
            }
        }
        let e = rel_err(&tau, &expected);
        assert!(
            e < 1e-12,
            "seed {seed}: RNEA with f_ext vs Jacobian transpose: {e:e}"
        );
    }
}

#[test]
fn kinetic_energy_is_half_qd_h_qd() {
    for (seed, model) in trees() {
        let mut data = Data::new(&model);
        let mut rng = Rng::new(seed);
        let (q, qd, _) = random_state(&mut rng, model.dof());
        let h = crba(&model, &mut data, &q).clone();
        let v = DVector::from_column_slice(&qd);
        let expected = 0.5 * v.dot(&(&h * &v));
        let t = kinetic_energy(&model, &mut data, &q, &qd);
        assert!(
            (t - expected).abs() <= 1e-13 * expected.max(1.0),
            "seed {seed}: T = {t}, ½q̇ᵀHq̇ = {expected}"
        );
    }
}

#[test]
fn jacobian_matches_finite_differences_of_kinematics() {
    for (seed, model) in trees().step_by(7) {
        let n = model.dof();
        let mut data = Data::new(&model);
        let mut rng = Rng::new(seed);
        let (q, _, _) = random_state(&mut rng, n);
        let tip = Location::Body(n - 1);
        forward_kinematics(&model, &mut data, &q);
        let mut jac = DMatrix::zeros(6, n);
        frame_jacobian(&model, &data, tip, &mut jac);
        for j in 0..n {
            for k in 0..3 {
                let mut pos = |t: f64| {
                    let mut qt = q.clone();
                    qt[j] += t;
                    forward_kinematics(&model, &mut data, &qt);
                    data.body_poses()[n - 1].translation[k]
                };
                let fd = derivative(&mut pos, 1e-3);
                assert!(
                    (fd - jac[(k + 3, j)]).abs() < 1e-9,
                    "seed {seed}: ∂p/∂q[{j}]"
                );
            }
        }
    }
}

/// Trees whose placements mix the identity, signed axis permutations (exact and within
/// rounding, as URDF quarter turns give) and general rotations, with ±x/±y/±z, general,
/// revolute and prismatic joints, offsets zero, along one axis or general
/// (`common::quarter_turn_tree`): the CRBA's canonical body frames (which absorb the
/// permutations) against H's columns from the RNEA, `H e_j = RNEA(q, 0, e_j) − RNEA(q, 0, 0)`.
#[test]
fn crba_on_quarter_turn_placements_matches_rnea_columns() {
    let mut worst = 0.0f64;
    for seed in 0..60u64 {
        let model = common::quarter_turn_tree(1000 + seed);
        let n = model.dof();
        let mut rng = Rng::new(2000 + seed);
        let mut data = Data::new(&model);
        let (q, _, _) = random_state(&mut rng, n);
        let h = crba(&model, &mut data, &q).clone();
        let zero = vec![0.0; n];
        let bias = rnea(&model, &mut data, &q, &zero, &zero, None).to_vec();
        let mut columns = DMatrix::zeros(n, n);
        for j in 0..n {
            let mut e = zero.clone();
            e[j] = 1.0;
            let tau = rnea(&model, &mut data, &q, &zero, &e, None);
            for i in 0..n {
                columns[(i, j)] = tau[i] - bias[i];
            }
        }
        let e = rel_err_mat(&h, &columns);
        worst = worst.max(e);
        assert!(
            e < 1e-12,
            "seed {seed}: CRBA differs from the RNEA columns by {e:e}"
        );
    }
    eprintln!("worst CRBA vs RNEA columns on quarter-turn trees: {worst:e}");
}
