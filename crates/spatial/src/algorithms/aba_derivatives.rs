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
    check_len, check_q,
    crba::crba_with_sin_cos,
    multiversion,
    rnea_derivatives::{
        add_accelerations, bias_torques, forward_pass, rnea_derivatives_passes, DerivativeMatrices,
        Output, OwnedDerivativeMatrices,
    },
    update_transforms, DynamicsError,
};
use crate::algebra::Force;
use crate::data::Data;
use crate::model::Model;
use crate::{ltdl, ltdl_solve};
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
    aba_derivatives_passes(model, data, q, qd, tau, f_ext)?;
    solve_all(model, data);
    let ws = &data.derivatives;
    Ok((&ws.dqdd_dq, &ws.dqdd_dqd, &ws.minv))
}

multiversion! {
    /// q̈ and the RNEA derivatives at it: the joint transforms, H by the CRBA and its LᵀDL, the
    /// RNEA derivatives' forward pass at q̈ = 0, whose forces give C (`bias_torques`: no separate
    /// RNEA), q̈ = H⁻¹ (τ − C) by the factors, then the accelerations of that q̈ added to the
    /// forward pass (`add_accelerations`, O(n)) and the backward pass (H kept from the CRBA).
    fn aba_derivatives_passes(
        model: &Model,
        data: &mut Data,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        f_ext: Option<&[Force]>,
    ) -> Result<(), DynamicsError> {
        update_transforms(model, data, q);
        crba_with_sin_cos(model, data, &q[model.base_nq()..]);
        ltdl(model, data)?;
        forward_pass(model, data, qd, None, f_ext);
        let mut qdd = core::mem::take(&mut data.qdd);
        bias_torques(model, data, &mut qdd);
        for (x, t) in qdd.iter_mut().zip(tau) {
            *x = t - *x;
        }
        ltdl_solve(model, data, &mut qdd);
        add_accelerations(model, data, &qdd);
        data.qdd = qdd;
        rnea_derivatives_passes(model, data, q, qd, &[], f_ext, Output::DataAfterForward);
        Ok(())
    }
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
    /// contiguous row operation (row k = column k: H⁻¹ is symmetric), straight into `Data`'s
    /// H⁻¹. The products then hold a whole result column in registers ([`minus_product`]), one
    /// fused multiply-add of a row of H⁻¹ per non-zero entry of ∂τ/∂q (the entries of joints on
    /// other branches are zeros and skipped). Also used by `contact_dynamics_derivatives`
    /// (with `∂τ/∂q`, `∂τ/∂q̇` at fixed forces).
    pub(crate) fn solve_all(model: &Model, data: &mut Data) {
        let nv = model.nv();
        let (anc, off) = (&model.dof_ancestors[..], &model.dof_ancestor_offset[..]);
        let (l, d) = (&data.ltdl_l[..], &data.ltdl_d[..]);
        let ws = &mut data.derivatives;
        let x = ws.minv.as_mut_slice();
        assert!(x.len() == nv * nv && off.len() == nv + 1 && d.len() == nv);
        assert!(l.len() == anc.len() && off[nv] == anc.len());
        for c in 0..nv {
            let (done, rest) = x.split_at_mut(c * nv);
            let row = &mut rest[..nv];
            row[..c].fill(0.0);
            for u in off[c]..off[c + 1] {
                let k = anc[u];
                assert!(k < c);
                sub_scaled(&mut row[..c], &done[k * nv..k * nv + c], l[u]);
            }
            let mut diag = 1.0 / d[c];
            for u in off[c]..off[c + 1] {
                diag -= l[u] * row[anc[u]];
            }
            row[c] = diag;
            // Row c's entries left of the diagonal are column c's above it.
            for (k, &v) in row[..c].iter().enumerate() {
                done[k * nv + c] = v;
            }
        }
        if nv == 0 {
            return;
        }
        let x = ws.minv.as_slice();
        ws.minv_last_row[..nv].copy_from_slice(&x[(nv - 1) * nv..]);
        let last = &ws.minv_last_row[..];
        minus_product(x, last, nv, ws.dtau_dq.as_slice(), ws.dqdd_dq.as_mut_slice());
        minus_product(x, last, nv, ws.dtau_dqd.as_slice(), ws.dqdd_dqd.as_mut_slice());
    }
}

/// `out = −X B` for X symmetric nv × nv (row k at `k·nv`; `last` = row nv − 1 padded with
/// zeros to `ld` = nv rounded up to a multiple of 4), B and `out` column-major nv × nv: one
/// result column at a time, its `ld` rows held in `ld / 4` registers of four (a kernel per
/// register count up to 8, i.e. nv ≤ 32; groups of four rows at a time beyond), one fused
/// multiply-add per register and non-zero entry of B (the entries of joints on other branches
/// are zeros: skipped; a list of the non-zero rows per column measured 2 % more instructions on
/// hoap3-right, whose support leg is an ancestor of every joint). A row of X but the last is
/// read `ld` entries at a time, running on into the next row: those lanes of the result are not
/// stored.
#[inline(always)]
fn minus_product(x: &[f64], last: &[f64], nv: usize, b: &[f64], out: &mut [f64]) {
    match last.len() / 4 {
        1 => minus_product_in_registers::<1>(x, last, nv, b, out),
        2 => minus_product_in_registers::<2>(x, last, nv, b, out),
        3 => minus_product_in_registers::<3>(x, last, nv, b, out),
        4 => minus_product_in_registers::<4>(x, last, nv, b, out),
        5 => minus_product_in_registers::<5>(x, last, nv, b, out),
        6 => minus_product_in_registers::<6>(x, last, nv, b, out),
        7 => minus_product_in_registers::<7>(x, last, nv, b, out),
        8 => minus_product_in_registers::<8>(x, last, nv, b, out),
        _ => minus_product_by_groups(x, last, nv, b, out),
    }
}

/// `acc −= s · row` for one row of `4 G` entries.
#[inline(always)]
fn sub_row<const G: usize>(acc: &mut [[f64; 4]; G], s: f64, row: &[f64]) {
    for (g, acc) in acc.iter_mut().enumerate() {
        for (t, a) in acc.iter_mut().enumerate() {
            *a = (-s).mul_add(row[4 * g + t], *a);
        }
    }
}

/// [`minus_product`] with `ld = 4 G`.
#[inline(always)]
fn minus_product_in_registers<const G: usize>(
    x: &[f64],
    last: &[f64],
    nv: usize,
    b: &[f64],
    out: &mut [f64],
) {
    let ld = 4 * G;
    // Rows k < nv − 1 read [k nv, k nv + ld) ⊂ [0, nv²) (ld < nv + 4 ≤ 2 nv for nv ≥ 4, and
    // checked by the slicing for smaller nv); the same for the columns written below.
    for (j, bj) in b.chunks_exact(nv).enumerate() {
        let mut acc = [[0.0; 4]; G];
        for (k, &s) in bj[..nv - 1].iter().enumerate() {
            if s != 0.0 {
                sub_row(&mut acc, s, &x[k * nv..k * nv + ld]);
            }
        }
        let s = bj[nv - 1];
        if s != 0.0 {
            sub_row(&mut acc, s, &last[..ld]);
        }
        // Through a flat copy with constant indices (indexing `acc` by row kept it out of
        // registers), then `ld` values at once: a column but the last runs on into the next
        // one, which is written after it (a copy of nv values was a `memcpy` call per column,
        // 3 % of the time).
        let mut flat = [0.0; 32];
        for (g, acc) in acc.iter().enumerate() {
            flat[4 * g..4 * g + 4].copy_from_slice(acc);
        }
        if j + 1 < nv {
            out[j * nv..j * nv + ld].copy_from_slice(&flat[..ld]);
        } else {
            for (o, f) in out[j * nv..].iter_mut().zip(&flat) {
                *o = *f;
            }
        }
    }
}

/// [`minus_product`] for any `ld`: four rows of a column at a time.
#[inline(always)]
fn minus_product_by_groups(x: &[f64], last: &[f64], nv: usize, b: &[f64], out: &mut [f64]) {
    let ld = last.len();
    for (bj, oj) in b.chunks_exact(nv).zip(out.chunks_exact_mut(nv)) {
        for r0 in (0..ld).step_by(4) {
            let mut acc = [0.0; 4];
            for (k, &s) in bj.iter().enumerate() {
                if s == 0.0 {
                    continue;
                }
                let row = if k + 1 < nv {
                    &x[k * nv + r0..k * nv + r0 + 4]
                } else {
                    &last[r0..r0 + 4]
                };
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
