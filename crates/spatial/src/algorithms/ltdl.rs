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
    data.ltdl.copy_from(&data.mass_matrix);
    let l = data.ltdl.as_mut_slice(); // column-major: (r, c) at c·n + r
    assert!(l.len() == n * n && model.parents.len() == n);
    let parent = |i: usize| unsafe { *model.parents.get_unchecked(i) };
    const NONE: usize = crate::model::NO_PARENT;
    for k in (0..n).rev() {
        // SAFETY (unchecked accesses): k and its ancestors are < n; l has n² entries.
        unsafe {
            let d = *l.get_unchecked(k * n + k);
            if !(d > model.pivot_tolerance(k)) {
                return Err(singular(model, k));
            }
            let inv_d = 1.0 / d;
            let mut i = parent(k);
            while i != NONE {
                let a = *l.get_unchecked(i * n + k) * inv_d;
                let mut j = i;
                while j != NONE {
                    *l.get_unchecked_mut(j * n + i) -= a * *l.get_unchecked(j * n + k);
                    j = parent(j);
                }
                *l.get_unchecked_mut(i * n + k) = a;
                i = parent(i);
            }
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
    let n = model.dof();
    let l = data.ltdl.as_slice(); // column-major: (r, c) at c·n + r
    assert!(l.len() == n * n && x.len() == n && model.parents.len() == n);
    let parent = |i: usize| unsafe { *model.parents.get_unchecked(i) };
    const NONE: usize = crate::model::NO_PARENT;
    // SAFETY (unchecked accesses): indices are k < n and ancestors of k.
    unsafe {
        for k in (0..n).rev() {
            let xk = *x.get_unchecked(k);
            let mut i = parent(k);
            while i != NONE {
                *x.get_unchecked_mut(i) -= *l.get_unchecked(i * n + k) * xk;
                i = parent(i);
            }
        }
        for k in 0..n {
            *x.get_unchecked_mut(k) /= *l.get_unchecked(k * n + k);
        }
        for k in 0..n {
            let mut acc = *x.get_unchecked(k);
            let mut i = parent(k);
            while i != NONE {
                acc -= *l.get_unchecked(i * n + k) * *x.get_unchecked(i);
                i = parent(i);
            }
            *x.get_unchecked_mut(k) = acc;
        }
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
