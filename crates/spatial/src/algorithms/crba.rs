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
//! This implementation evaluates the same sums in world (root-frame) coordinates, where the
//! transform chain `X_up,jᵀ … F` disappears: with `⁰T_i` the world pose of body i,
//! `S_i` and `I_i` expressed in world coordinates, `I^c_i = Σ_{k ∈ subtree(i)} I_k` is a plain
//! sum, and `H_kj = S_jᵀ (I^c_k S_k)` for every k in the subtree of j. Bodies are numbered depth
//! first, so that subtree is the contiguous range `j..subtree_end(j)`: column j of H is one
//! sweep of 6-term dot products over `F_k = I^c_k S_k` stored by component, which the compiler
//! vectorises, instead of a chain of dependent transforms per entry.
//!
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
    assert!(
        data.composite.len() == n
            && data.x_up.len() == n
            && data.body_pose.len() == n
            && data.world_subspace.len() == n
            && data.crba_force.iter().all(|f| f.len() == n)
            && data.mass_matrix.len() == n * n
            && model.parents.len() == n
            && model.subtree_end.len() == n
    );
    const NONE: usize = crate::model::NO_PARENT;
    // SAFETY (unchecked accesses, all three passes): i, j, k < n and every buffer has n (or n²)
    // entries (asserted above); parents satisfy p < i and subtree ends satisfy j < end ≤ n.
    unsafe {
        // Root to leaves: world pose ⁰T_i = ⁰T_λ(i) · (X_up,i)⁻¹, world subspace S_i and the
        // body inertia in world coordinates.
        for i in 0..n {
            let body = model.bodies.get_unchecked(i);
            let local = data.x_up.get_unchecked(i).to_pose();
            let pose = match *model.parents.get_unchecked(i) {
                NONE => local,
                p => data.body_pose.get_unchecked(p).compose(&local),
            };
            *data.body_pose.get_unchecked_mut(i) = pose;
            *data.world_subspace.get_unchecked_mut(i) = body.joint.subspace_at(&pose);
            *data.composite.get_unchecked_mut(i) = body.inertia.to_reference(&pose);
        }
        // Leaves to root: I^c_i is complete once its children are added; F_i = I^c_i S_i.
        for i in (0..n).rev() {
            let c = *data.composite.get_unchecked(i);
            let f = c.mul_motion(data.world_subspace.get_unchecked(i));
            let parts = [
                f.angular.x,
                f.angular.y,
                f.angular.z,
                f.linear.x,
                f.linear.y,
                f.linear.z,
            ];
            for (column, value) in data.crba_force.iter_mut().zip(parts) {
                *column.get_unchecked_mut(i) = value;
            }
            let p = *model.parents.get_unchecked(i);
            if p != NONE {
                *data.composite.get_unchecked_mut(p) += c;
            }
        }
        // H_kj = S_jᵀ F_k for k in the subtree of j (k = j..end, contiguous in depth-first
        // order): column j of H below the diagonal, then mirrored into row j.
        let h = data.mass_matrix.as_mut_slice(); // column-major n × n: (r, c) at c·n + r
        let [f0, f1, f2, f3, f4, f5] = &data.crba_force;
        for j in 0..n {
            let s = data.world_subspace.get_unchecked(j);
            let end = *model.subtree_end.get_unchecked(j);
            let column = h.get_unchecked_mut(j * n + j..j * n + end);
            subspace_dot_forces(
                column,
                s,
                [
                    f0.get_unchecked(j..end),
                    f1.get_unchecked(j..end),
                    f2.get_unchecked(j..end),
                    f3.get_unchecked(j..end),
                    f4.get_unchecked(j..end),
                    f5.get_unchecked(j..end),
                ],
            );
            for k in j + 1..end {
                *h.get_unchecked_mut(k * n + j) = *h.get_unchecked(j * n + k);
            }
        }
    }
}

/// `out[k] = sᵀ F_k` for the forces stored by component (`forces[c][k]`), every slice of the
/// same length: six multiply-adds per entry, four or eight entries per vector instruction.
#[inline(always)]
fn subspace_dot_forces(out: &mut [f64], s: &crate::algebra::Motion, forces: [&[f64]; 6]) {
    let len = out.len();
    let [f0, f1, f2, f3, f4, f5] = forces.map(|f| &f[..len]);
    let (s0, s1, s2) = (s.angular.x, s.angular.y, s.angular.z);
    let (s3, s4, s5) = (s.linear.x, s.linear.y, s.linear.z);
    for k in 0..len {
        out[k] = s0 * f0[k] + s1 * f1[k] + s2 * f2[k] + s3 * f3[k] + s4 * f4[k] + s5 * f5[k];
    }
}
