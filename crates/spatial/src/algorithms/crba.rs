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
    assert!(data.composite.len() == n && data.x_up.len() == n && data.mass_matrix.len() == n * n);
    for (c, b) in data.composite.iter_mut().zip(&model.bodies) {
        *c = b.inertia;
    }
    let h = data.mass_matrix.as_mut_slice(); // column-major n × n
    for i in (0..n).rev() {
        // SAFETY (unchecked accesses): i, j < n; every buffer has n (or n²) entries (asserted);
        // parents satisfy p < i.
        unsafe {
            let joint = &model.bodies.get_unchecked(i).joint;
            let mut f = data
                .composite
                .get_unchecked(i)
                .mul_motion(&joint.motion(1.0));
            *h.get_unchecked_mut(i * n + i) = joint.project(&f);
            let mut j = i;
            loop {
                let p = *model.parents.get_unchecked(j);
                if p == crate::model::NO_PARENT {
                    break;
                }
                f = data.x_up.get_unchecked(j).transpose_apply_force(&f);
                j = p;
                let hij = model.bodies.get_unchecked(j).joint.project(&f);
                *h.get_unchecked_mut(j * n + i) = hij;
                *h.get_unchecked_mut(i * n + j) = hij;
            }
            let p = *model.parents.get_unchecked(i);
            if p != crate::model::NO_PARENT {
                let c = data
                    .composite
                    .get_unchecked(i)
                    .transform_to_parent(data.x_up.get_unchecked(i));
                *data.composite.get_unchecked_mut(p) += c;
            }
        }
    }
}
