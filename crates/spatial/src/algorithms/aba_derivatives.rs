//! Analytical derivatives of forward dynamics: `∂q̈/∂q`, `∂q̈/∂q̇` and `∂q̈/∂τ = H⁻¹`.
//!
//! Forward dynamics inverts inverse dynamics: `ID(q, q̇, FD(q, q̇, τ)) = τ` for all
//! `(q, q̇, τ)`. Differentiating that identity at `q̈ = FD(q, q̇, τ)`:
//!
//! ```text
//! ∂τ/∂q + H ∂q̈/∂q = 0,   ∂τ/∂q̇ + H ∂q̈/∂q̇ = 0,   H ∂q̈/∂τ = 1
//! ⇒  ∂q̈/∂q = −H⁻¹ ∂τ/∂q,   ∂q̈/∂q̇ = −H⁻¹ ∂τ/∂q̇,   ∂q̈/∂τ = H⁻¹         (nv × nv each)
//! ```
//!
//! so the algorithm is: q̈ through the tree-sparse factorisation `H = LᵀDL`
//! ([`forward_dynamics_crba`](crate::forward_dynamics_crba): C by the RNEA, H by the CRBA,
//! [`ltdl`](crate::ltdl) in O(Σ depth²), one solve; measured cheaper than the ABA, and its
//! factors are the ones needed next); `∂τ/∂q`, `∂τ/∂q̇` (and H again) at that q̈ by
//! [`rnea_derivatives`](crate::rnea_derivatives) (one pass); then one sparse solve with
//! all 3·nv right-hand sides `[−∂τ/∂q  −∂τ/∂q̇  1]` at once, stored row by row so that each of its
//! O(Σ depth) steps is a contiguous 3·nv-long row operation (vectorised). That is exact (the
//! solves are backward stable; nothing is differenced) and costs O(n·Σ depth), the same order as
//! writing the dense results; it reuses the engine's factorisation instead of a second,
//! ABA-shaped recursion for `H⁻¹`.
//!
//! External forces (`f_ext`, body coordinates, one per body) enter both q̈ and the RNEA
//! derivatives, so the results are those of the forced dynamics. `∂q̈/∂f_ext,k = H⁻¹ J_kᵀ`
//! (`J_k` the body-k Jacobian in body-k coordinates): `Data::dqdd_dtau` times a Jacobian
//! transpose.
use super::{
    check_len, check_q, multiversion,
    rnea_derivatives::{rnea_derivatives_dispatch, DerivativeMatrices, OwnedDerivativeMatrices},
    DynamicsError,
};
use crate::algebra::Force;
use crate::data::Data;
use crate::forward_dynamics_crba;
use crate::model::Model;

/// The derivatives of forward dynamics at `(q, q̇, τ)` with optional external forces (one per
/// body, body coordinates): returns `(∂q̈/∂q, ∂q̈/∂q̇, ∂q̈/∂τ = H⁻¹)`, each nv × nv, kept in
/// `data` ([`Data::dqdd_dq`], [`Data::dqdd_dqd`], [`Data::dqdd_dtau`]); also leaves q̈ in
/// [`Data::qdd`], H in [`Data::mass_matrix`] and `∂τ/∂q`, `∂τ/∂q̇` at that q̈. Allocates
/// nothing. Fails, naming the joint, when H is singular.
///
/// Floating-base models too: `q` has nq entries and `∂q̈/∂q` is taken in the tangent space
/// (nv columns, q ⊕ δ by [`Model::integrate`](crate::Model::integrate)), as in
/// [`rnea_derivatives`](crate::rnea_derivatives).
pub fn aba_derivatives<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    f_ext: Option<&[Force]>,
) -> Result<DerivativeMatrices<'d>, DynamicsError> {
    data.check(model, "aba_derivatives");
    check_q(model, q);
    check_len(model, "qd", qd.len());
    check_len(model, "tau", tau.len());
    // q̈ through the factorisation (RNEA for C, CRBA, LᵀDL, one solve): cheaper than the ABA,
    // and the LᵀDL factors are those the solves below need.
    forward_dynamics_crba(model, data, q, qd, tau, f_ext)?;
    let mut qdd = core::mem::take(&mut data.derivatives.qdd);
    qdd.copy_from_slice(&data.qdd);
    rnea_derivatives_dispatch(model, data, q, qd, &qdd, f_ext);
    data.derivatives.qdd = qdd;
    solve_all(model, data);
    let ws = &data.derivatives;
    Ok((&ws.dqdd_dq, &ws.dqdd_dqd, &ws.minv))
}

/// `y −= a z` (distinct rows of the right-hand sides).
#[inline(always)]
fn sub_scaled(y: &mut [f64], z: &[f64], a: f64) {
    for (y, z) in y.iter_mut().zip(z) {
        *y -= a * z;
    }
}

multiversion! {
    /// `X = H⁻¹ [−∂τ/∂q  −∂τ/∂q̇  1]` with the factors of the last [`ltdl`], all 3·nv
    /// right-hand sides at once: the rows of B are stored contiguously, so that every step of
    /// the sparse solve (`x_i −= L_ki x_k`, `x_k /= D_k`) is one 3·nv-long row operation.
    /// Also used by `contact_dynamics_derivatives` (with `∂τ/∂q`, `∂τ/∂q̇` at fixed forces).
    pub(crate) fn solve_all(model: &Model, data: &mut Data) {
        let nv = model.nv();
        let m = 3 * nv;
        let (anc, off) = (&model.dof_ancestors[..], &model.dof_ancestor_offset[..]);
        let (nv0, subtree_end) = (model.base_nv(), &model.subtree_end[..]);
        assert!(subtree_end.len() + nv0 == nv && subtree_end.iter().all(|&e| e + nv0 <= nv));
        let (l, d) = (&data.ltdl_l[..], &data.ltdl_d[..]);
        let ws = &mut data.derivatives;
        let x = &mut ws.rhs[..];
        assert!(x.len() == m * nv && off.len() == nv + 1 && d.len() == nv);
        assert!(l.len() == anc.len() && off[nv] == anc.len());
        let (tq, tqd) = (ws.dtau_dq.as_slice(), ws.dtau_dqd.as_slice());
        for k in 0..nv {
            let row = &mut x[k * m..(k + 1) * m];
            for c in 0..nv {
                row[c] = -tq[c * nv + k];
                row[nv + c] = -tqd[c * nv + k];
                row[2 * nv + c] = 0.0;
            }
            row[2 * nv + k] = 1.0;
        }
        // SAFETY: anc entries are < nv, offsets ≤ anc.len() = l.len() (asserted), and every
        // row is m long inside x (m·nv entries); rows i ≠ k never overlap.
        unsafe {
            let xp = x.as_mut_ptr();
            let axpy = |dst: usize, src: usize, a: f64, range: core::ops::Range<usize>| {
                let len = range.end - range.start;
                let y = core::slice::from_raw_parts_mut(xp.add(dst * m + range.start), len);
                let z = core::slice::from_raw_parts(xp.add(src * m + range.start), len);
                sub_scaled(y, z, a);
            };
            // Lᵀ W = B: row i −= L_ki row k for the ancestors i of k, k from the leaves. Row k
            // has only received its descendants' rows, so in the identity block it is non-zero
            // only over k's subtree (columns k..end_k in model order, starting from e_k), and in
            // the ∂τ/∂q, ∂τ/∂q̇ blocks only over columns 0..end_k (∂τ_k/∂q_c vanishes unless c is
            // an ancestor or a descendant of k, and so do its descendants' rows).
            for k in (0..nv).rev() {
                let end = if k < nv0 { nv } else { nv0 + *subtree_end.get_unchecked(k - nv0) };
                for u in *off.get_unchecked(k)..*off.get_unchecked(k + 1) {
                    let (i, a) = (*anc.get_unchecked(u), *l.get_unchecked(u));
                    axpy(i, k, a, 0..end);
                    axpy(i, k, a, nv..nv + end);
                    axpy(i, k, a, 2 * nv + k..2 * nv + end);
                }
            }
            for k in 0..nv {
                let inv = 1.0 / *d.get_unchecked(k);
                let y = xp.add(k * m);
                for t in 0..m {
                    *y.add(t) *= inv;
                }
            }
            // L X = Z: row k −= L_ki row i over the ancestors i of k, k from the root. H⁻¹ is
            // symmetric: its block is computed over columns k..nv only (the ancestors i < k
            // have theirs there already) and mirrored below.
            for k in 0..nv {
                for u in *off.get_unchecked(k)..*off.get_unchecked(k + 1) {
                    let (i, a) = (*anc.get_unchecked(u), *l.get_unchecked(u));
                    axpy(k, i, a, 0..2 * nv);
                    axpy(k, i, a, 2 * nv + k..m);
                }
            }
        }
        let (dq, dqd, minv) = (
            ws.dqdd_dq.as_mut_slice(),
            ws.dqdd_dqd.as_mut_slice(),
            ws.minv.as_mut_slice(),
        );
        for k in 0..nv {
            let row = &x[k * m..(k + 1) * m];
            for c in 0..nv {
                dq[c * nv + k] = row[c];
                dqd[c * nv + k] = row[nv + c];
            }
            // Row k of H⁻¹ over c ≥ k: column k of the column-major result (contiguous), and
            // its mirror.
            for c in k..nv {
                let v = row[2 * nv + c];
                minv[k * nv + c] = v;
                minv[c * nv + k] = v;
            }
        }
    }
}

/// Allocating convenience form of [`aba_derivatives`] without external forces:
/// `(∂q̈/∂q, ∂q̈/∂q̇, H⁻¹)`.
pub fn forward_dynamics_derivatives(
    model: &Model,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
) -> Result<OwnedDerivativeMatrices, DynamicsError> {
    let mut data = Data::new(model);
    let (a, b, c) = aba_derivatives(model, &mut data, q, qd, tau, None)?;
    Ok((a.clone(), b.clone(), c.clone()))
}
