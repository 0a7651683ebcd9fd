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
//! so the algorithm is: q̈ by the ABA (O(n)); `∂τ/∂q`, `∂τ/∂q̇` and `H` at that q̈ by
//! [`rnea_derivatives`](crate::rnea_derivatives) (one pass, H included); the tree-sparse
//! factorisation `H = LᵀDL` ([`ltdl`](crate::ltdl), O(Σ depth²)); then 3·nv sparse solves
//! (O(Σ depth) each) for the columns of `−∂τ/∂q`, `−∂τ/∂q̇` and the identity. That is exact (the
//! solves are backward stable; nothing is differenced) and costs O(n·Σ depth), the same order as
//! writing the dense results; it reuses the engine's factorisation instead of a second,
//! ABA-shaped recursion for `H⁻¹`.
//!
//! External forces (`f_ext`, body coordinates, one per body) enter both the ABA and the RNEA
//! derivatives, so the results are those of the forced dynamics. `∂q̈/∂f_ext,k = H⁻¹ J_kᵀ`
//! (`J_k` the body-k Jacobian in body-k coordinates): `Data::dqdd_dtau` times a Jacobian
//! transpose.
use super::{
    check_len,
    ltdl::ltdl,
    ltdl::ltdl_solve,
    rnea_derivatives::{rnea_derivatives_dispatch, DerivativeMatrices, OwnedDerivativeMatrices},
    DynamicsError,
};
use crate::aba;
use crate::algebra::Force;
use crate::data::Data;
use crate::model::Model;

/// The derivatives of forward dynamics at `(q, q̇, τ)` with optional external forces (one per
/// body, body coordinates): returns `(∂q̈/∂q, ∂q̈/∂q̇, ∂q̈/∂τ = H⁻¹)`, each nv × nv, kept in
/// `data` ([`Data::dqdd_dq`], [`Data::dqdd_dqd`], [`Data::dqdd_dtau`]); also leaves q̈ in
/// [`Data::qdd`], H in [`Data::mass_matrix`] and `∂τ/∂q`, `∂τ/∂q̇` at that q̈. Allocates
/// nothing. Fails, naming the joint, when H is singular.
///
/// Fixed-base models only for now (panics on a floating base).
pub fn aba_derivatives<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    f_ext: Option<&[Force]>,
) -> Result<DerivativeMatrices<'d>, DynamicsError> {
    data.check(model, "aba_derivatives");
    check_len(model, "q", q.len());
    check_len(model, "qd", qd.len());
    check_len(model, "tau", tau.len());
    assert!(
        !model.is_floating(),
        "aba_derivatives: floating-base models are not supported yet"
    );
    aba(model, data, q, qd, tau, f_ext)?;
    let mut qdd = core::mem::take(&mut data.derivatives.qdd);
    qdd.copy_from_slice(&data.qdd);
    rnea_derivatives_dispatch(model, data, q, qd, &qdd, f_ext);
    data.derivatives.qdd = qdd;
    ltdl(model, data)?;
    let nv = model.nv();
    let ws = &mut data.derivatives;
    let (mut dq, mut dqd, mut minv) = (
        core::mem::take(&mut ws.dqdd_dq),
        core::mem::take(&mut ws.dqdd_dqd),
        core::mem::take(&mut ws.minv),
    );
    dq.copy_from(&ws.dtau_dq);
    dqd.copy_from(&ws.dtau_dqd);
    minv.fill_with_identity();
    for c in 0..nv {
        let (a, b, e) = (
            &mut dq.as_mut_slice()[c * nv..(c + 1) * nv],
            &mut dqd.as_mut_slice()[c * nv..(c + 1) * nv],
            &mut minv.as_mut_slice()[c * nv..(c + 1) * nv],
        );
        a.iter_mut().for_each(|x| *x = -*x);
        b.iter_mut().for_each(|x| *x = -*x);
        ltdl_solve(model, data, a);
        ltdl_solve(model, data, b);
        ltdl_solve(model, data, e);
    }
    let ws = &mut data.derivatives;
    (ws.dqdd_dq, ws.dqdd_dqd, ws.minv) = (dq, dqd, minv);
    Ok((&ws.dqdd_dq, &ws.dqdd_dqd, &ws.minv))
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
