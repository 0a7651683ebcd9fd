//! The analytical derivatives of contact dynamics (`contact_dynamics_derivatives`) against
//! central finite differences with Richardson extrapolation of `contact_dynamics` (q through
//! `Model::integrate` on a floating base), and the exact identities they satisfy: `J ∂q̈/∂τ =
//! −μ ∂λ/∂τ`, `∂q̈/∂τ` symmetric, `H ∂q̈/∂x − Jᵀ ∂λ/∂x + ∂τ_id/∂x = 0`. Models: seeded random
//! trees (fixed and floating) with mixed 6D and 3D contacts, HOAP-3 (models/hoap3.urdf) fixed at
//! the waist with 3D hands and floating on both soles (6D and 3D), damped and Baumgarte sets.
mod common;
use common::rel_err_mat;
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};
use spatial::model::urdf;
use spatial::random::{random_base_pose, random_tree, Rng, TreeOptions};
use spatial::*;

fn hoap3() -> Model {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/hoap3.urdf");
    urdf::from_file(path).unwrap()
}

fn tree() -> Model {
    random_tree(
        21,
        14,
        &TreeOptions {
            chain_probability: 0.8,
            ..TreeOptions::default()
        },
    )
}

fn mixed(m: &Model) -> Vec<Contact> {
    vec![
        Contact::new(m, "link13", ContactKind::SixD).unwrap(),
        Contact::new(m, "link4", ContactKind::ThreeD).unwrap(),
    ]
}

/// A rotation about a unit axis.
fn rotation(axis: Vector3<f64>, angle: f64) -> Matrix3<f64> {
    *nalgebra::Rotation3::from_scaled_axis(axis.normalize() * angle).matrix()
}

/// (name, model, contact set) cases.
fn cases() -> Vec<(&'static str, Model, ContactSet)> {
    let h = hoap3();
    let fh = h.with_floating_base().unwrap();
    let t = tree();
    let ft = t.with_floating_base().unwrap();
    let reference = Pose::new(
        rotation(Vector3::new(0.3, -1.0, 0.5), 0.7),
        Vector3::new(0.1, -0.2, 0.05),
    );
    let stabilised = |m: &Model| {
        mixed(m)
            .into_iter()
            .map(|c| c.with_baumgarte(30.0, 8.0, reference))
            .collect::<Vec<_>>()
    };
    let soles_stab = ["R_FOOT", "L_FOOT"]
        .iter()
        .map(|n| {
            Contact::new(&fh, n, ContactKind::SixD)
                .unwrap()
                .with_baumgarte(20.0, 5.0, reference)
        })
        .collect();
    vec![
        (
            "tree mixed",
            t.clone(),
            ContactSet::from_contacts(&t, mixed(&t)),
        ),
        (
            "tree mixed damped",
            t.clone(),
            ContactSet::from_contacts(&t, mixed(&t)).with_damping(1e-3),
        ),
        (
            "tree Baumgarte",
            t.clone(),
            ContactSet::from_contacts(&t, stabilised(&t)),
        ),
        (
            "floating tree mixed",
            ft.clone(),
            ContactSet::from_contacts(&ft, mixed(&ft)),
        ),
        (
            "floating tree Baumgarte damped",
            ft.clone(),
            ContactSet::from_contacts(&ft, stabilised(&ft)).with_damping(1e-2),
        ),
        (
            "hoap3 hands 3D",
            h.clone(),
            ContactSet::new(&h, &["R_HAND", "L_HAND"], ContactKind::ThreeD).unwrap(),
        ),
        (
            "hoap3 floating soles 6D",
            fh.clone(),
            ContactSet::new(&fh, &["R_FOOT", "L_FOOT"], ContactKind::SixD).unwrap(),
        ),
        (
            "hoap3 floating soles 3D",
            fh.clone(),
            ContactSet::new(&fh, &["R_FOOT", "L_FOOT"], ContactKind::ThreeD).unwrap(),
        ),
        (
            "hoap3 floating soles Baumgarte",
            fh.clone(),
            ContactSet::from_contacts(&fh, soles_stab),
        ),
        (
            // The floating base itself held (a contact on the root link: no joint moves it),
            // with Baumgarte gains, beside a 3D contact.
            "floating tree root Baumgarte",
            ft.clone(),
            ContactSet::from_contacts(
                &ft,
                vec![
                    Contact::new(&ft, "base", ContactKind::SixD)
                        .unwrap()
                        .with_baumgarte(10.0, 3.0, reference),
                    Contact::new(&ft, "link4", ContactKind::ThreeD).unwrap(),
                ],
            ),
        ),
        (
            // Redundant (two 6D contacts on one body): only the damped system has a solution.
            "floating tree redundant damped",
            ft.clone(),
            ContactSet::new(&ft, &["link13", "link13"], ContactKind::SixD)
                .unwrap()
                .with_damping(1e-2),
        ),
    ]
}

/// A configuration: nv values in ±1 on a fixed base, a random base pose then the joints on a
/// floating one.
fn configuration(m: &Model, rng: &mut Rng) -> Vec<f64> {
    if m.is_floating() {
        let mut q = random_base_pose(rng).to_vec();
        q.extend(rng.vec(m.nv() - 6, 1.0));
        q
    } else {
        rng.vec(m.nv(), 1.0)
    }
}

/// Richardson-extrapolated central differences of `f` along every tangent direction:
/// `D(h) = (f(x ⊕ h e_c) − f(x ⊕ −h e_c)) / 2h`, `(4 D(h/2) − D(h)) / 3`.
fn jacobian_fd(
    n: usize,
    rows: usize,
    h: f64,
    mut f: impl FnMut(&[f64]) -> Vec<f64>,
) -> DMatrix<f64> {
    let mut out = DMatrix::zeros(rows, n);
    let mut d = vec![0.0; n];
    let mut central = |c: usize, h: f64| -> DVector<f64> {
        d[c] = h;
        let fp = DVector::from_vec(f(&d));
        d[c] = -h;
        let fm = DVector::from_vec(f(&d));
        d[c] = 0.0;
        (fp - fm) / (2.0 * h)
    };
    for c in 0..n {
        let d1 = central(c, h);
        let d2 = central(c, h / 2.0);
        out.set_column(c, &((d2 * 4.0 - d1) / 3.0));
    }
    out
}

/// `[q̈; λ]` of the contact dynamics.
fn solve(m: &Model, set: &ContactSet, q: &[f64], qd: &[f64], tau: &[f64]) -> Vec<f64> {
    let (a, f) = constrained_forward_dynamics(m, q, qd, tau, set).unwrap();
    a.into_iter().chain(f).collect()
}

/// A state whose torques keep the robot near its contacts' equilibrium: τ = gravity torques
/// plus noise on the joints, zero on a floating base (the forces then stay moderate).
fn state(m: &Model, rng: &mut Rng) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let q = configuration(m, rng);
    let qd = rng.vec(m.nv(), 1.0);
    let mut tau = gravity_torques(m, &mut Data::new(m), &q).to_vec();
    for t in &mut tau {
        *t += rng.range(-2.0, 2.0);
    }
    // A floating base is not actuated.
    tau[..m.base_nv()].fill(0.0);
    (q, qd, tau)
}

/// Stacks `[∂q̈/∂x; ∂λ/∂x]`.
fn stack(a: &DMatrix<f64>, b: &DMatrix<f64>) -> DMatrix<f64> {
    let mut out = DMatrix::zeros(a.nrows() + b.nrows(), a.ncols());
    out.rows_mut(0, a.nrows()).copy_from(a);
    out.rows_mut(a.nrows(), b.nrows()).copy_from(b);
    out
}

#[test]
fn contact_derivatives_match_finite_differences() {
    let mut rng = Rng::new(7);
    for (name, m, set) in cases() {
        let (nv, rows) = (m.nv(), m.nv() + set.dim());
        for trial in 0..2 {
            let (q, qd, tau) = state(&m, &mut rng);
            let mut data = Data::new(&m);
            let d = contact_dynamics_derivatives(&m, &mut data, &q, &qd, &tau, &set)
                .unwrap()
                .to_owned();
            // HOAP-3's 1e-9 kg·m² placeholder inertias make H ill-conditioned (cond ~1e8): the
            // rounding of each solve, amplified by 1/h, dominates the differences below
            // h = 1e-2 (measured: 3e-8 at h = 1e-2, 2e-6 at 1e-4 for q; 1e-6 at 0.1 for q̇). So
            // on HOAP-3 q takes h = 5e-3, and q̇, τ (q̈ and λ are exactly quadratic in q̇ and
            // affine in τ, so central differences are exact at any step) h = 10. The random
            // trees are resolved to ~1e-11 at h = 1e-3.
            let hoap3 = name.starts_with("hoap3");
            let (h_q, h_v) = if hoap3 { (5e-3, 10.0) } else { (1e-3, 1e-3) };
            let fd_q = jacobian_fd(nv, rows, h_q, |dq| {
                solve(&m, &set, &m.integrate(&q, dq, 1.0), &qd, &tau)
            });
            let fd_qd = jacobian_fd(nv, rows, h_v, |dv| {
                let v: Vec<f64> = qd.iter().zip(dv).map(|(a, b)| a + b).collect();
                solve(&m, &set, &q, &v, &tau)
            });
            let fd_tau = jacobian_fd(nv, rows, h_v, |dt| {
                let t: Vec<f64> = tau.iter().zip(dt).map(|(a, b)| a + b).collect();
                solve(&m, &set, &q, &qd, &t)
            });
            for (what, an, fd) in [
                ("q", stack(&d.dqdd_dq, &d.dforces_dq), fd_q),
                ("qd", stack(&d.dqdd_dqd, &d.dforces_dqd), fd_qd),
                ("tau", stack(&d.dqdd_dtau, &d.dforces_dtau), fd_tau),
            ] {
                let e = rel_err_mat(&an, &fd);
                println!("{name} (trial {trial}) d/d{what}: {e:.1e}");
                assert!(e < 1e-7, "{name} (trial {trial}): d/d{what} off by {e:e}");
            }
        }
    }
}

/// The contact forces as external forces on the bodies (body coordinates, the floating base
/// first), from the public placements of the contact locations.
fn body_forces(m: &Model, set: &ContactSet, lambda: &[f64]) -> Vec<Force> {
    let floating = usize::from(m.is_floating());
    let mut f = vec![Force::ZERO; m.bodies().len() + floating];
    for (i, c) in set.contacts().iter().enumerate() {
        let l = &lambda[set.rows_of(i)];
        let fc = match c.kind {
            ContactKind::SixD => Force::new(
                Vector3::new(l[0], l[1], l[2]),
                Vector3::new(l[3], l[4], l[5]),
            ),
            ContactKind::ThreeD => Force::new(Vector3::zeros(), Vector3::new(l[0], l[1], l[2])),
        };
        let (body, placement) = match c.location {
            Location::Root => (None, Transform::IDENTITY),
            Location::Body(b) => (Some(b), m.bodies()[b].link_offset),
            Location::Frame(k) => (m.frames()[k].body, m.frames()[k].placement),
        };
        let fb = placement.transpose_apply_force(&fc);
        match body {
            Some(b) => f[b + floating] += fb,
            None if floating == 1 => f[0] += fb,
            None => {}
        }
    }
    f
}

/// The LOCAL contact Jacobian (m × nv) from the frame functions.
fn contact_jacobian(m: &Model, set: &ContactSet, q: &[f64]) -> DMatrix<f64> {
    let mut d = Data::new(m);
    frame_kinematics(m, &mut d, q, &vec![0.0; m.nv()], None);
    let mut jac = DMatrix::zeros(set.dim(), m.nv());
    for (i, c) in set.contacts().iter().enumerate() {
        let r0 = set.rows_of(i).start;
        let j = jacobian_matrix(m, &d, c.location, ReferenceFrame::Local);
        match c.kind {
            ContactKind::SixD => jac.rows_mut(r0, 6).copy_from(&j),
            ContactKind::ThreeD => jac.rows_mut(r0, 3).copy_from(&j.rows(3, 3)),
        }
    }
    jac
}

#[test]
fn contact_derivative_identities_hold() {
    let mut rng = Rng::new(11);
    for (name, m, set) in cases() {
        let nv = m.nv();
        for _ in 0..3 {
            let (q, qd, tau) = state(&m, &mut rng);
            let mut data = Data::new(&m);
            let d = contact_dynamics_derivatives(&m, &mut data, &q, &qd, &tau, &set)
                .unwrap()
                .to_owned();
            let (qdd, lambda) = constrained_forward_dynamics(&m, &q, &qd, &tau, &set).unwrap();
            // q̈ and λ are those of the plain contact dynamics.
            assert_eq!(data.contact_forces(), &lambda[..], "{name}");
            let jac = contact_jacobian(&m, &set, &q);
            let h = mass_matrix(&m, &q);
            let mu = set.damping();
            let scale = 1.0 + d.dforces_dtau.amax();
            // J ∂q̈/∂τ + μ ∂λ/∂τ = 0; ∂q̈/∂τ symmetric.
            let c = &jac * &d.dqdd_dtau + &d.dforces_dtau * mu;
            assert!(
                c.amax() < 1e-10 * scale,
                "{name}: J dqdd/dtau = {:e}",
                c.amax()
            );
            let s = (&d.dqdd_dtau - d.dqdd_dtau.transpose()).amax();
            assert!(
                s < 1e-10 * (1.0 + d.dqdd_dtau.amax()),
                "{name}: asymmetry {s:e}"
            );
            // H ∂q̈/∂x − Jᵀ ∂λ/∂x + ∂τ_id/∂x = 0 (x = q, q̇), H ∂q̈/∂τ − Jᵀ ∂λ/∂τ = 1.
            let f_ext = body_forces(&m, &set, &lambda);
            let mut rd = Data::new(&m);
            let (tq, tqd, _) = rnea_derivatives(&m, &mut rd, &q, &qd, &qdd, Some(&f_ext));
            let (tq, tqd) = (tq.clone(), tqd.clone());
            // The forces reproduce τ.
            let e = rd
                .tau()
                .iter()
                .zip(&tau)
                .fold(0.0f64, |a, (x, y)| a.max((x - y).abs()));
            assert!(e < 1e-9 * (1.0 + tq.amax()), "{name}: τ_id − τ = {e:e}");
            let jt = jac.transpose();
            for (what, a, l, t) in [
                ("q", &d.dqdd_dq, &d.dforces_dq, tq),
                ("qd", &d.dqdd_dqd, &d.dforces_dqd, tqd),
                (
                    "tau",
                    &d.dqdd_dtau,
                    &d.dforces_dtau,
                    -DMatrix::identity(nv, nv),
                ),
            ] {
                let r = &h * a - &jt * l + &t;
                let sc = 1.0 + t.amax() + (&h * a).amax();
                assert!(
                    r.amax() < 1e-10 * sc,
                    "{name}: d/d{what} residual {:e}",
                    r.amax()
                );
            }
        }
    }
}

#[test]
fn the_allocating_form_equals_the_in_place_one_and_reuse_is_exact() {
    let mut rng = Rng::new(3);
    let (_, m, set) = cases().swap_remove(6);
    let (q, qd, tau) = state(&m, &mut rng);
    let owned = constrained_forward_dynamics_derivatives(&m, &q, &qd, &tau, &set).unwrap();
    let mut data = Data::new(&m);
    data.reserve_contacts(&set);
    // A call at another state first: nothing of it may leak into the next one.
    let (q2, qd2, tau2) = state(&m, &mut rng);
    contact_dynamics_derivatives(&m, &mut data, &q2, &qd2, &tau2, &set).unwrap();
    let d = contact_dynamics_derivatives(&m, &mut data, &q, &qd, &tau, &set).unwrap();
    assert_eq!(d.to_owned(), owned);
    assert_eq!(data.contact_derivatives().to_owned(), owned);
}

#[test]
fn a_singular_undamped_set_fails_with_the_contact_named() {
    let m = tree();
    let set = ContactSet::new(&m, &["link13", "link13"], ContactKind::SixD).unwrap();
    let mut data = Data::new(&m);
    let n = m.nv();
    let err = contact_dynamics_derivatives(
        &m,
        &mut data,
        &vec![0.2; n],
        &vec![0.0; n],
        &vec![0.0; n],
        &set,
    )
    .unwrap_err();
    match err {
        DynamicsError::SingularContacts { contact, .. } => assert_eq!(contact, "link13"),
        e => panic!("unexpected error {e}"),
    }
}
