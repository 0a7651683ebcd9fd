//! Impulse dynamics: the velocity jump of a rigid impact (a foot touching down), Featherstone
//! 2008 §11.6, Pinocchio's `impulseDynamics`.
//!
//! Unknowns v⁺ (nv) and the contact impulses Λ (m, N·s and N·m·s, per contact `[n; f]` (6D)
//! or `f` (3D) in the contact frame, acting on the robot):
//! ```text
//! H (v⁺ − v⁻) = Jᵀ Λ,        J v⁺ = −e J v⁻
//! ```
//! i.e. the KKT system `[[H, Jᵀ], [J, 0]] [v⁺; −Λ] = [H v⁻; −e J v⁻]`, J the LOCAL contact
//! Jacobian (as in [`contact_dynamics`](super::contact_dynamics)) and e ∈ [0, 1] the
//! restitution. Solved like the constrained dynamics: the LᵀDL of H, `K = J H⁻¹ Jᵀ` (+ μ I)
//! with J only on the contacts' supporting chains and `G = L⁻ᵀ Jᵀ` by sparse solves over them,
//! `K Λ = −(1 + e) J v⁻`, `v⁺ = v⁻ + H⁻¹ Jᵀ Λ = v⁻ + L⁻¹ D⁻¹ G Λ`. The kinetic energy never grows (K positive
//! definite, damping μ = 0): `T⁺ − T⁻ = −½ (1 − e²) (J v⁻)ᵀ K⁻¹ (J v⁻) ≤ 0`.
use super::contact_dynamics::{
    add_impulse, compact_jacobian, dense_ldlt_solve, fill_inv_d, jacobian_times, schur_complement,
    ContactSet, ContactWorkspaceRef,
};
use super::ltdl::ltdl_solve_scaled_lower;
use super::DynamicsError;
use crate::data::Data;
use crate::model::Model;
use alloc::vec::Vec;

/// Impulse dynamics: `(v⁺, Λ)` for the configuration q, the velocity before the impact `v⁻`
/// (nv) and the restitution e ∈ [0, 1] (see the module documentation). Writes the contact
/// buffers of `data` (Λ also in [`Data::contact_forces`]) and overwrites its CRBA and LᵀDL
/// results (and the transforms `X_up` and world poses of the bodies that support a contact).
pub fn impulse_dynamics<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    v_minus: &[f64],
    contacts: &ContactSet,
    restitution: f64,
) -> Result<(&'d [f64], &'d [f64]), DynamicsError> {
    data.check(model, "impulse_dynamics");
    contacts.check(model, "impulse_dynamics");
    let nv = model.nv();
    assert!(
        v_minus.len() == nv,
        "v_minus has length {}, the model has nv = {nv}",
        v_minus.len()
    );
    if !(0.0..=1.0).contains(&restitution) {
        return Err(DynamicsError::InvalidRestitution { value: restitution });
    }
    let m = contacts.dim();
    data.contact.reserve(m, nv);
    data.contact.last_m = m;
    crate::crba(model, data, q);
    crate::ltdl(model, data)?;
    fill_inv_d(data);
    // J on the supporting chains (their X_up from the CRBA's sin/cos), J v⁻, G, K.
    compact_jacobian(model, data, contacts, Some(&q[model.base_nq()..]));
    let ws = &mut data.contact;
    jacobian_times(contacts, &ws.y, v_minus, &mut ws.lambda[..m]);
    for l in &mut ws.lambda[..m] {
        *l *= -(1.0 + restitution);
    }
    schur_complement(model, data, contacts)?;
    let ws = &mut data.contact;
    dense_ldlt_solve(&ws.k[..m * m], m, &mut ws.lambda[..m]);
    // v⁺ − v⁻ = L⁻¹ D⁻¹ G Λ.
    ws.out.fill(0.0);
    let mut view = ContactWorkspaceRef {
        g: &ws.y,
        lambda: &mut ws.lambda[..m],
    };
    add_impulse(contacts, &mut view, &mut ws.out);
    let mut out = core::mem::take(&mut data.contact.out);
    let inv_d = core::mem::take(&mut data.contact.inv_d);
    ltdl_solve_scaled_lower(model, data, &inv_d, &mut out);
    for (o, v) in out.iter_mut().zip(v_minus) {
        *o += v;
    }
    data.contact.out = out;
    data.contact.inv_d = inv_d;
    Ok((&data.contact.out, &data.contact.lambda[..m]))
}

/// Allocating convenience form of [`impulse_dynamics`]: `(v⁺, Λ)`.
pub fn impulse(
    model: &Model,
    q: &[f64],
    v_minus: &[f64],
    contacts: &ContactSet,
    restitution: f64,
) -> Result<(Vec<f64>, Vec<f64>), DynamicsError> {
    let mut data = Data::new(model);
    impulse_dynamics(model, &mut data, q, v_minus, contacts, restitution)
        .map(|(v, l)| (v.to_vec(), l.to_vec()))
}
