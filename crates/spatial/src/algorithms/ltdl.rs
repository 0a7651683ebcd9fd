//! Sparse LᵀDL factorisation of the joint-space inertia matrix (Featherstone 2008, §6.5,
//! Tables 6.3 and 6.4), and forward dynamics through it.
//!
//! `H = Lᵀ D L` with L unit lower triangular and D diagonal. Because bodies are numbered so that
//! `λ(i) < i`, L has exactly the sparsity of H below the diagonal: row k is non-zero only at the
//! ancestors of k. The factorisation works only on those entries, in O(Σ depth²) time, and
//! the solves in O(Σ depth).
use super::{
    check_len, crba::crba_from_transforms, multiversion, rnea::rnea_general, singular,
    DynamicsError,
};
use crate::algebra::Force;
use crate::data::Data;
use crate::model::Model;
use alloc::vec::Vec;

/// Factorises `data.mass_matrix` into `data.ltdl` (H itself is kept). Fails, naming the joint,
/// when a pivot is zero (singular H).
pub fn ltdl(model: &Model, data: &mut Data) -> Result<(), DynamicsError> {
    ltdl_dispatch(model, data)
}

multiversion!(fn ltdl_dispatch => ltdl_impl(model: &Model, data: &mut Data) -> Result<(), DynamicsError>);

#[inline(always)]
fn ltdl_impl(model: &Model, data: &mut Data) -> Result<(), DynamicsError> {
    let n = model.dof();
    let l = &mut data.ltdl;
    l.copy_from(&data.mass_matrix);
    for k in (0..n).rev() {
        let d = l[(k, k)];
        if !(d > model.pivot_tolerance(k)) {
            return Err(singular(model, k));
        }
        let inv_d = 1.0 / d;
        let mut i = model.parent(k);
        while let Some(ii) = i {
            let a = l[(k, ii)] * inv_d;
            let mut j = Some(ii);
            while let Some(jj) = j {
                l[(ii, jj)] -= a * l[(k, jj)];
                j = model.parent(jj);
            }
            l[(k, ii)] = a;
            i = model.parent(ii);
        }
    }
    Ok(())
}

/// Solves `H x = b` in place (`x` holds b on entry) with the factors in `data.ltdl`:
/// `Lᵀ w = b`, `z = D⁻¹ w`, `L x = z`.
pub fn ltdl_solve(model: &Model, data: &Data, x: &mut [f64]) {
    check_len(model, "x", x.len());
    ltdl_solve_dispatch(model, data, x)
}

multiversion!(fn ltdl_solve_dispatch => ltdl_solve_impl(model: &Model, data: &Data, x: &mut [f64]));

#[inline(always)]
fn ltdl_solve_impl(model: &Model, data: &Data, x: &mut [f64]) {
    let l = &data.ltdl;
    let n = model.dof();
    for k in (0..n).rev() {
        let xk = x[k];
        let mut i = model.parent(k);
        while let Some(ii) = i {
            x[ii] -= l[(k, ii)] * xk;
            i = model.parent(ii);
        }
    }
    for k in 0..n {
        x[k] /= l[(k, k)];
    }
    for k in 0..n {
        let mut acc = x[k];
        let mut i = model.parent(k);
        while let Some(ii) = i {
            acc -= l[(k, ii)] * x[ii];
            i = model.parent(ii);
        }
        x[k] = acc;
    }
}

/// Forward dynamics through the mass matrix: `q̈ = H⁻¹ (τ − C(q, q̇))`, with `C` by the RNEA,
/// `H` by the CRBA and the sparse LᵀDL solve. Writes `data.qdd` and returns it.
pub fn forward_dynamics_crba<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    f_ext: Option<&[Force]>,
) -> Result<&'d [f64], DynamicsError> {
    check_len(model, "qd", qd.len());
    check_len(model, "tau", tau.len());
    rnea_general(model, data, q, Some(qd), None, f_ext, true);
    for i in 0..model.dof() {
        data.qdd[i] = tau[i] - data.tau[i];
    }
    crba_from_transforms(model, data);
    ltdl(model, data)?;
    let mut qdd = core::mem::take(&mut data.qdd);
    ltdl_solve(model, data, &mut qdd);
    data.qdd = qdd;
    Ok(&data.qdd)
}

/// Allocating convenience form of [`forward_dynamics_crba`] without external forces.
pub fn forward_dynamics(
    model: &Model,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
) -> Result<Vec<f64>, DynamicsError> {
    let mut data = Data::new(model);
    forward_dynamics_crba(model, &mut data, q, qd, tau, None).map(|x| x.to_vec())
}
