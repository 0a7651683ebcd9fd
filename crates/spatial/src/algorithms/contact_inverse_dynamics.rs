//! Inverse dynamics with contacts: the joint torques and contact forces that produce a given
//! motion when only the joints are actuated.
//!
//! Given `(q, q̇, q̈)`, find τ (nv) and λ (m, per contact `[n; f]` (6D) or `f` (3D), contact
//! frame, acting on the robot) with
//! ```text
//! H q̈ + c = τ + Jᵀ λ,     τ_u = 0 for the unactuated coordinates u
//! ```
//! The unactuated coordinates are the six of a floating base (`model.is_floating()`): with
//! `b = RNEA(q, q̇, q̈)` and `J_u` the base columns of the LOCAL contact Jacobian (m × 6), the
//! forces must satisfy `J_uᵀ λ = b_u`. Among those, the call takes the one of minimum Euclidean
//! norm `‖λ‖₂` (components as given, N and N·m; unique when the contacts determine the
//! wrenches, e.g. one 6D contact): `λ = J_u (J_uᵀ J_u)⁺ b_u`; then `τ = b − Jᵀ λ` (its base
//! entries zero to rounding). If no λ gives the base its wrench (e.g. one 3D contact under a
//! floating humanoid) it fails with [`DynamicsError::UnbalancedBase`] stating the residual.
//!
//! On a fixed base every coordinate is actuated: the motion does not determine the contact
//! forces at all, and the minimum-norm choice is `λ = 0`, `τ = RNEA(q, q̇, q̈)` (the fixed root
//! carries the load). The call still checks the motion.
//!
//! In both cases the motion must be one the contacts allow: `J q̈ + γ = a*` (the contact
//! frames' LOCAL accelerations, as in [`contact_dynamics`](super::contact_dynamics)), else it
//! fails with [`DynamicsError::InconsistentMotion`] naming the contact and the largest residual
//! component, when it exceeds the set's tolerance ([`ContactSet::with_tolerance`], 1e-8 m/s² or
//! rad/s² by default).
use super::contact_dynamics::{
    baumgarte, contact_rows, dense_ldlt, dense_ldlt_solve, ContactKind, ContactSet,
};
use super::frames::{frame_kinematics, local_drift};
use super::DynamicsError;
use crate::data::Data;
use crate::model::Model;
use alloc::vec::Vec;

/// Contact inverse dynamics: `(τ, λ)` for `(q, q̇, q̈)` under `contacts` (see the module
/// documentation). Writes the contact buffers of `data` and overwrites its RNEA and kinematics
/// results.
pub fn contact_inverse_dynamics<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    contacts: &ContactSet,
) -> Result<(&'d [f64], &'d [f64]), DynamicsError> {
    data.check(model, "contact_inverse_dynamics");
    contacts.check(model, "contact_inverse_dynamics");
    let nv = model.nv();
    frame_kinematics(model, data, q, qd, Some(qdd));
    for c in contacts.contacts() {
        let (spatial, classical) = local_drift(data, c.body, &c.placement);
        let desired = baumgarte(data, c);
        let residual = match c.kind {
            ContactKind::SixD => (spatial - desired).to_vector().amax(),
            ContactKind::ThreeD => (classical - desired.linear).amax(),
        };
        if residual.is_nan() || residual > contacts.tolerance() {
            return Err(DynamicsError::InconsistentMotion {
                contact: c.name.clone(),
                residual,
                tolerance: contacts.tolerance(),
            });
        }
    }
    crate::rnea(model, data, q, qd, qdd, None);
    let m = contacts.dim();
    data.contact.reserve(m, nv);
    data.contact.last_m = m;
    data.contact.out.copy_from_slice(&data.tau);
    data.contact.lambda[..m].fill(0.0);
    if model.is_floating() {
        contact_rows(model, data, contacts, false);
        let ws = &mut data.contact;
        let jac = &ws.jac;
        // G = J_uᵀ J_u (6 × 6), y = G⁺ b_u, λ = J_u y.
        let mut g = [0.0; 36];
        for a in 0..6 {
            for b in 0..6 {
                g[a * 6 + b] = (0..m).map(|r| jac[r * nv + a] * jac[r * nv + b]).sum();
            }
        }
        let mut y = [0.0; 6];
        y.copy_from_slice(&ws.out[..6]);
        let _ = dense_ldlt(&mut g, 6, true, 1e-12);
        dense_ldlt_solve(&g, 6, &mut y);
        for r in 0..m {
            ws.lambda[r] = (0..6).map(|a| jac[r * nv + a] * y[a]).sum();
        }
        // τ = b − Jᵀ λ; its base part is the wrench left over.
        for r in 0..m {
            let l = ws.lambda[r];
            for (t, j) in ws.out.iter_mut().zip(&jac[r * nv..(r + 1) * nv]) {
                *t -= j * l;
            }
        }
        let scale = 1.0 + data.tau[..6].iter().fold(0.0f64, |s, x| s.max(x.abs()));
        let residual = ws.out[..6].iter().fold(0.0f64, |s, x| s.max(x.abs()));
        if residual.is_nan() || residual > 1e-9 * scale {
            return Err(DynamicsError::UnbalancedBase { residual });
        }
    }
    Ok((&data.contact.out, &data.contact.lambda[..m]))
}

/// Allocating convenience form of [`contact_inverse_dynamics`]: `(τ, λ)`.
pub fn contact_inverse(
    model: &Model,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    contacts: &ContactSet,
) -> Result<(Vec<f64>, Vec<f64>), DynamicsError> {
    let mut data = Data::new(model);
    contact_inverse_dynamics(model, &mut data, q, qd, qdd, contacts)
        .map(|(t, l)| (t.to_vec(), l.to_vec()))
}
