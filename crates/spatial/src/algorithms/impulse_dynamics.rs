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
//! restitution. Solved like the constrained dynamics: the LᵀDL of H, `K = J H⁻¹ Jᵀ` (+ μ I),
//! `K Λ = −(1 + e) J v⁻`, `v⁺ = v⁻ + H⁻¹ Jᵀ Λ`. The kinetic energy never grows (K positive
//! definite, damping μ = 0): `T⁺ − T⁻ = −½ (1 − e²) (J v⁻)ᵀ K⁻¹ (J v⁻) ≤ 0`.
use super::contact_dynamics::{contact_rows, dense_ldlt_solve, schur_complement, ContactSet};
use super::DynamicsError;
use crate::data::Data;
use crate::model::Model;
use alloc::vec::Vec;

/// Impulse dynamics: `(v⁺, Λ)` for the configuration q, the velocity before the impact `v⁻`
/// (nv) and the restitution e ∈ [0, 1] (see the module documentation). Writes the contact
/// buffers of `data` (Λ also in [`Data::contact_forces`]) and overwrites its CRBA, LᵀDL and
/// kinematics results.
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
    crate::crba(model, data, q);
    crate::ltdl(model, data)?;
    crate::forward_kinematics(model, data, q);
    contact_rows(model, data, contacts, false);
    schur_complement(model, data, contacts)?;
    let m = contacts.dim();
    let ws = &mut data.contact;
    for r in 0..m {
        let jr = &ws.jac[r * nv..(r + 1) * nv];
        let mut jv = 0.0;
        for (a, b) in jr.iter().zip(v_minus) {
            jv += a * b;
        }
        ws.lambda[r] = -(1.0 + restitution) * jv;
    }
    dense_ldlt_solve(&ws.k[..m * m], m, &mut ws.lambda[..m]);
    ws.out.copy_from_slice(v_minus);
    for r in 0..m {
        let l = ws.lambda[r];
        for (o, y) in ws.out.iter_mut().zip(&ws.y[r * nv..(r + 1) * nv]) {
            *o += l * y;
        }
    }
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
