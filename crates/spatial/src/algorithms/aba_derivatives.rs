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
//! factors are the ones needed next); `∂τ/∂q`, `∂τ/∂q̇` at that q̈ by
//! [`rnea_derivatives`](crate::rnea_derivatives) (one pass, reusing the transforms and H of
//! the forward dynamics); then H⁻¹ from the factors by the Takahashi recursion (O(Σ_c
//! |anc(c)|·c), see `solve_all`) and the two products `−H⁻¹ ∂τ/∂q`, `−H⁻¹ ∂τ/∂q̇` (2·nv³
//! multiply-adds at most, fewer where ∂τ has the zeros of joints on different branches),
//! vectorised with a result column in registers. That is exact (nothing is differenced),
//! reuses the engine's factorisation instead of a second, ABA-shaped recursion for H⁻¹, and
//! measured 35,000 instructions for H⁻¹ and the products on hoap3-right against 81,000 for the
//! 3·nv-right-hand-side sparse solve it replaced (docs/PERFORMANCE.md).
//!
//! External forces (`f_ext`, body coordinates, one per body) enter both q̈ and the RNEA
//! derivatives, so the results are those of the forced dynamics. `∂q̈/∂f_ext,k = H⁻¹ J_kᵀ`
//! (`J_k` the body-k Jacobian in body-k coordinates): `Data::dqdd_dtau` times a Jacobian
//! transpose.
use super::{
    check_len, check_q, multiversion,
    rnea_derivatives::{
        rnea_derivatives_passes, DerivativeMatrices, Output, OwnedDerivativeMatrices,
    },
    DynamicsError,
};
use crate::algebra::Force;
use crate::data::Data;
use crate::forward_dynamics_crba;
use crate::model::Model;
#[allow(unused_imports)] // mul_add, sqrt without std
use nalgebra::ComplexField;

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
    // The transforms and H of this q are in `data` already.
    rnea_derivatives_passes(model, data, q, qd, &qdd, f_ext, Output::DataAfterCrba);
    data.derivatives.qdd = qdd;
    solve_all(model, data);
    let ws = &data.derivatives;
    Ok((&ws.dqdd_dq, &ws.dqdd_dqd, &ws.minv))
}

/// `y −= a z` (distinct rows of H⁻¹).
#[inline(always)]
fn sub_scaled(y: &mut [f64], z: &[f64], a: f64) {
    for (y, z) in y.iter_mut().zip(z) {
        *y -= a * z;
    }
}

multiversion! {
    /// `H⁻¹` from the factors of the last [`ltdl`](crate::ltdl), then `∂q̈/∂q = −H⁻¹ ∂τ/∂q` and
    /// `∂q̈/∂q̇ = −H⁻¹ ∂τ/∂q̇` as dense products.
    ///
    /// H⁻¹ by the Takahashi recursion: `H = LᵀDL` gives `H⁻¹ Lᵀ = L⁻¹ D⁻¹`, lower triangular
    /// with diagonal `1/D`, so with L's off-diagonal entries `L_ck` at the ancestors k of c,
    ///
    /// ```text
    /// (H⁻¹)_rc = −Σ_{k ∈ anc(c)} L_ck (H⁻¹)_rk        (r < c)
    /// (H⁻¹)_cc = 1/D_c − Σ_{k ∈ anc(c)} L_ck (H⁻¹)_ck
    /// ```
    ///
    /// taken column by column from the root: O(Σ_c |anc(c)|·c) multiply-adds, each ancestor one
    /// contiguous row operation (row k = column k: H⁻¹ is symmetric, stored at `k·ld`). The
    /// products then hold a whole result column in registers ([`minus_product`]), one fused
    /// multiply-add of a row of H⁻¹ per non-zero entry of ∂τ/∂q (the entries of joints on
    /// other branches are zeros and skipped). Also used by `contact_dynamics_derivatives`
    /// (with `∂τ/∂q`, `∂τ/∂q̇` at fixed forces).
    pub(crate) fn solve_all(model: &Model, data: &mut Data) {
        let nv = model.nv();
        let ld = nv.next_multiple_of(4);
        let (anc, off) = (&model.dof_ancestors[..], &model.dof_ancestor_offset[..]);
        let (l, d) = (&data.ltdl_l[..], &data.ltdl_d[..]);
        let ws = &mut data.derivatives;
        let x = &mut ws.minv_rows[..];
        assert!(x.len() == ld * nv && off.len() == nv + 1 && d.len() == nv);
        assert!(l.len() == anc.len() && off[nv] == anc.len());
        for c in 0..nv {
            let (done, rest) = x.split_at_mut(c * ld);
            let row = &mut rest[..ld];
            row[..c].fill(0.0);
            for u in off[c]..off[c + 1] {
                let k = anc[u];
                assert!(k < c);
                sub_scaled(&mut row[..c], &done[k * ld..k * ld + c], l[u]);
            }
            let mut diag = 1.0 / d[c];
            for u in off[c]..off[c + 1] {
                diag -= l[u] * row[anc[u]];
            }
            row[c] = diag;
            // Row c's entries left of the diagonal are column c's above it.
            for (k, &v) in row[..c].iter().enumerate() {
                done[k * ld + c] = v;
            }
        }
        let x = &ws.minv_rows[..];
        let minv = ws.minv.as_mut_slice();
        for k in 0..nv {
            minv[k * nv..(k + 1) * nv].copy_from_slice(&x[k * ld..k * ld + nv]);
        }
        minus_product(x, ld, nv, ws.dtau_dq.as_slice(), ws.dqdd_dq.as_mut_slice());
        minus_product(x, ld, nv, ws.dtau_dqd.as_slice(), ws.dqdd_dqd.as_mut_slice());
    }
}

/// `out = −X B` for X symmetric nv × nv (rows at `k·ld`, zero padding), B and `out`
/// column-major nv × nv: one result column at a time, its `ld` rows held in `ld / 4` registers
/// of four (a kernel per register count up to 8, i.e. nv ≤ 32; groups of four rows at a time
/// beyond), one fused multiply-add per register and non-zero entry of B.
#[inline(always)]
fn minus_product(x: &[f64], ld: usize, nv: usize, b: &[f64], out: &mut [f64]) {
    match ld / 4 {
        1 => minus_product_in_registers::<1>(x, nv, b, out),
        2 => minus_product_in_registers::<2>(x, nv, b, out),
        3 => minus_product_in_registers::<3>(x, nv, b, out),
        4 => minus_product_in_registers::<4>(x, nv, b, out),
        5 => minus_product_in_registers::<5>(x, nv, b, out),
        6 => minus_product_in_registers::<6>(x, nv, b, out),
        7 => minus_product_in_registers::<7>(x, nv, b, out),
        8 => minus_product_in_registers::<8>(x, nv, b, out),
        _ => minus_product_by_groups(x, ld, nv, b, out),
    }
}

/// [`minus_product`] with `ld = 4 G`.
#[inline(always)]
fn minus_product_in_registers<const G: usize>(x: &[f64], nv: usize, b: &[f64], out: &mut [f64]) {
    let ld = 4 * G;
    for (bj, oj) in b.chunks_exact(nv).zip(out.chunks_exact_mut(nv)) {
        let mut acc = [[0.0; 4]; G];
        for (k, &s) in bj.iter().enumerate() {
            if s == 0.0 {
                continue;
            }
            let row = &x[k * ld..(k + 1) * ld];
            for (g, acc) in acc.iter_mut().enumerate() {
                for (t, a) in acc.iter_mut().enumerate() {
                    *a = (-s).mul_add(row[4 * g + t], *a);
                }
            }
        }
        // Through a flat copy with constant indices (indexing `acc` by row kept it out of
        // registers).
        let mut flat = [0.0; 32];
        for (g, acc) in acc.iter().enumerate() {
            flat[4 * g..4 * g + 4].copy_from_slice(acc);
        }
        oj.copy_from_slice(&flat[..nv]);
    }
}

/// [`minus_product`] for any `ld`: four rows of a column at a time.
#[inline(always)]
fn minus_product_by_groups(x: &[f64], ld: usize, nv: usize, b: &[f64], out: &mut [f64]) {
    for (bj, oj) in b.chunks_exact(nv).zip(out.chunks_exact_mut(nv)) {
        for r0 in (0..ld).step_by(4) {
            let mut acc = [0.0; 4];
            for (k, &s) in bj.iter().enumerate() {
                if s == 0.0 {
                    continue;
                }
                let row = &x[k * ld + r0..k * ld + r0 + 4];
                for (a, &m) in acc.iter_mut().zip(row) {
                    *a = (-s).mul_add(m, *a);
                }
            }
            for (o, &a) in oj[r0..nv.min(r0 + 4)].iter_mut().zip(&acc) {
                *o = a;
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
