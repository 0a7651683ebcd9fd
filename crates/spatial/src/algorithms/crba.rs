//! The joint-space inertia matrix by the Composite Rigid Body Algorithm (Featherstone 2008,
//! Table 6.2).
//!
//! `H(q)` is n × n, symmetric positive definite, kinetic energy `T = ½ q̇ᵀ H q̇`.
//! ```text
//! I^c_i = I_i
//! for i = n..1:   F = I^c_i Sᵢ,  H_ii = Sᵢᵀ F
//!                 j = i; while λ(j) ≠ 0: F = X_up,jᵀ F, j = λ(j), H_ij = H_ji = S_jᵀ F
//!                 I^c_λ(i) += X_up,iᵀ I^c_i X_up,i
//! ```
//! Entries `H_ij` with neither of i, j an ancestor of the other are zero (branch-induced
//! sparsity) and are never written.
use super::{check_len, multiversion, update_transforms};
use crate::data::Data;
use crate::model::Model;
use nalgebra::DMatrix;

/// CRBA: the joint-space inertia matrix `H(q)` into `data.mass_matrix` (full symmetric).
pub fn crba<'d>(model: &Model, data: &'d mut Data, q: &[f64]) -> &'d DMatrix<f64> {
    check_len(model, "q", q.len());
    update_transforms(model, data, q);
    crba_from_transforms(model, data);
    &data.mass_matrix
}

/// Allocating convenience form of [`crba`].
pub fn mass_matrix(model: &Model, q: &[f64]) -> DMatrix<f64> {
    let mut data = Data::new(model);
    crba(model, &mut data, q).clone()
}

multiversion!(
    /// CRBA on the transforms already in `data.x_up`.
    pub(crate) fn crba_from_transforms => crba_from_transforms_impl(model: &Model, data: &mut Data)
);

#[inline(always)]
fn crba_from_transforms_impl(model: &Model, data: &mut Data) {
    let n = model.dof();
    for i in 0..n {
        data.composite[i] = model.bodies[i].inertia;
    }
    for i in (0..n).rev() {
        let joint = &model.bodies[i].joint;
        let mut f = data.composite[i].mul_motion(&joint.motion(1.0));
        data.mass_matrix[(i, i)] = joint.project(&f);
        let mut j = i;
        while let Some(p) = model.parent(j) {
            f = data.x_up[j].transpose_apply_force(&f);
            j = p;
            let h = model.bodies[j].joint.project(&f);
            data.mass_matrix[(i, j)] = h;
            data.mass_matrix[(j, i)] = h;
        }
        if let Some(p) = model.parent(i) {
            let c = data.composite[i].transform_to_parent(&data.x_up[i]);
            data.composite[p] += c;
        }
    }
}
