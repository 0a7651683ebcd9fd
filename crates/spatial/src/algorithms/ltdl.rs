//! Sparse LᵀDL factorisation of the joint-space inertia matrix (Featherstone 2008, §6.5,
//! Tables 6.3 and 6.4), and forward dynamics through it.
//!
//! `H = Lᵀ D L` with L unit lower triangular and D diagonal. Because bodies are numbered so that
//! `λ(i) < i`, L has exactly the sparsity of H below the diagonal: row k is non-zero only at the
//! ancestors of k. The factorisation works only on those entries, in O(Σ depth²) time, and
//! the solves in O(Σ depth). A floating base's six coordinates come first, as a chain that every
//! joint descends from (`Model::dof_ancestors`): its 6 × 6 block is dense and factorised last,
//! the joints keep their sparsity, each row gaining the six base entries.
use super::{check_len, crba::crba_with_sin_cos, multiversion, rnea::rnea_general, DynamicsError};
use crate::algebra::Force;
use crate::data::Data;
use crate::model::Model;
use alloc::vec::Vec;
use nalgebra::{DMatrix, DVector};

/// Factorises `data.mass_matrix` into `H = Lᵀ D L` (H itself is kept). Fails, naming the
/// joint, when a pivot is zero (singular H).
///
/// Row k of L is non-zero only at the ancestors of k; it is stored packed over them, nearest
/// first, so that the ancestors of an ancestor i = `anc_k[t]` are exactly `anc_k[t+1..]` and the
/// update of row i by row k (Featherstone's Table 6.3: `L_ij −= L_ki/D_k · L_kj` for j = i and
/// i's ancestors) is one contiguous slice operation on both packed rows.
pub fn ltdl(model: &Model, data: &mut Data) -> Result<(), DynamicsError> {
    data.check(model, "ltdl");
    ltdl_dispatch(model, data)
}

multiversion! {
    fn ltdl_dispatch(model: &Model, data: &mut Data) -> Result<(), DynamicsError> {
        let n = model.nv();
        let h = data.mass_matrix.as_slice(); // column-major: (r, c) at c·n + r
        let (anc, off) = (&model.dof_ancestors[..], &model.dof_ancestor_offset[..]);
        let (l, d) = (&mut data.ltdl_l[..], &mut data.ltdl_d[..]);
        assert!(h.len() == n * n && off.len() == n + 1 && d.len() == n);
        assert!(l.len() == anc.len() && off[n] == anc.len());
        // SAFETY (unchecked accesses): offsets are non-decreasing up to anc.len() = l.len(), and
        // bodies and ancestors are < n, so every index is in range.
        unsafe {
            for k in 0..n {
                *d.get_unchecked_mut(k) = *h.get_unchecked(k * n + k);
                for u in *off.get_unchecked(k)..*off.get_unchecked(k + 1) {
                    *l.get_unchecked_mut(u) = *h.get_unchecked(*anc.get_unchecked(u) * n + k);
                }
            }
            let l = l.as_mut_ptr();
            for k in (0..n).rev() {
                let dk = *d.get_unchecked(k);
                // A NaN pivot fails too.
                if dk.is_nan() || dk <= model.dof_pivot_tolerance(k) {
                    return Err(DynamicsError::SingularInertia {
                        joint: model.velocity_name(k),
                    });
                }
                let inv_d = 1.0 / dk;
                let start = *off.get_unchecked(k);
                let m = *off.get_unchecked(k + 1) - start;
                let row_k = l.add(start);
                let anc_k = anc.as_ptr().add(start);
                for t in 0..m {
                    // i = anc_k[t]; its packed row has the m − t − 1 entries of anc_k[t + 1..]
                    // and lies before row k (offsets follow body order), so the rows never overlap.
                    let i = *anc_k.add(t);
                    let lki = *row_k.add(t);
                    let a = lki * inv_d;
                    *d.get_unchecked_mut(i) -= a * lki;
                    let row_i = l.add(*off.get_unchecked(i));
                    let rest = row_k.add(t + 1);
                    for u in 0..m - t - 1 {
                        *row_i.add(u) -= a * *rest.add(u);
                    }
                    *row_k.add(t) = a;
                }
            }
        }
        Ok(())
    }
}

/// Solves `H x = b` in place (`x` holds b on entry) with the factors from [`ltdl`]:
/// `Lᵀ w = b`, `z = D⁻¹ w`, `L x = z`.
pub fn ltdl_solve(model: &Model, data: &Data, x: &mut [f64]) {
    data.check(model, "ltdl_solve");
    check_len(model, "x", x.len());
    ltdl_solve_dispatch(model, data, x)
}

multiversion! {
    fn ltdl_solve_dispatch(model: &Model, data: &Data, x: &mut [f64]) {
        let n = model.nv();
        let (anc, off) = (&model.dof_ancestors[..], &model.dof_ancestor_offset[..]);
        let (l, d) = (&data.ltdl_l[..], &data.ltdl_d[..]);
        assert!(x.len() == n && off.len() == n + 1 && d.len() == n);
        assert!(l.len() == anc.len() && off[n] == anc.len());
        // SAFETY (unchecked accesses): as in `ltdl_dispatch`. They pay here: with checked
        // indexing this solve ran 35 % more instructions on the 23-DoF humanoid (4,420 against
        // 3,266 per call, callgrind, `examples/count.rs solve`) and 14 % more on HOAP-3.
        unsafe {
            // Lᵀ w = b: x_i −= L_ki x_k for the ancestors i of k, k from the leaves.
            for k in (0..n).rev() {
                let xk = *x.get_unchecked(k);
                for u in *off.get_unchecked(k)..*off.get_unchecked(k + 1) {
                    *x.get_unchecked_mut(*anc.get_unchecked(u)) -= *l.get_unchecked(u) * xk;
                }
            }
            for k in 0..n {
                *x.get_unchecked_mut(k) /= *d.get_unchecked(k);
            }
            // L x = z: x_k −= Σ L_ki x_i over the ancestors i of k, k from the root.
            for k in 0..n {
                let mut acc = *x.get_unchecked(k);
                for u in *off.get_unchecked(k)..*off.get_unchecked(k + 1) {
                    acc -= *l.get_unchecked(u) * *x.get_unchecked(*anc.get_unchecked(u));
                }
                *x.get_unchecked_mut(k) = acc;
            }
        }
    }
}

multiversion! {
    /// The first half of [`ltdl_solve`]: `x ← L⁻ᵀ x` (solves `Lᵀ w = b`, leaves to root), with
    /// the factors of the last [`ltdl`]; `x` has length nv.
    pub(crate) fn ltdl_solve_transposed(model: &Model, data: &Data, x: &mut [f64]) {
        let n = model.nv();
        let (anc, off) = (&model.dof_ancestors[..], &model.dof_ancestor_offset[..]);
        let l = &data.ltdl_l[..];
        assert!(x.len() == n && off.len() == n + 1 && l.len() == anc.len() && off[n] == anc.len());
        // SAFETY (unchecked accesses): as in `ltdl_dispatch`. They pay here: with checked
        // indexing this solve ran 35 % more instructions on the 23-DoF humanoid (4,420 against
        // 3,266 per call, callgrind, `examples/count.rs solve`) and 14 % more on HOAP-3.
        unsafe {
            for k in (0..n).rev() {
                let xk = *x.get_unchecked(k);
                for u in *off.get_unchecked(k)..*off.get_unchecked(k + 1) {
                    *x.get_unchecked_mut(*anc.get_unchecked(u)) -= *l.get_unchecked(u) * xk;
                }
            }
        }
    }
}

multiversion! {
    /// The second half of [`ltdl_solve`] with D⁻¹ given: `x ← L⁻¹ (inv_d ∘ x)` (scales, then
    /// solves `L x = z` from the root); `x` and `inv_d` have length nv.
    pub(crate) fn ltdl_solve_scaled_lower(model: &Model, data: &Data, inv_d: &[f64], x: &mut [f64]) {
        let n = model.nv();
        let (anc, off) = (&model.dof_ancestors[..], &model.dof_ancestor_offset[..]);
        let l = &data.ltdl_l[..];
        assert!(x.len() == n && inv_d.len() == n && off.len() == n + 1);
        assert!(l.len() == anc.len() && off[n] == anc.len());
        // SAFETY (unchecked accesses): as in `ltdl_dispatch`. They pay here: with checked
        // indexing this solve ran 35 % more instructions on the 23-DoF humanoid (4,420 against
        // 3,266 per call, callgrind, `examples/count.rs solve`) and 14 % more on HOAP-3.
        unsafe {
            for k in 0..n {
                let mut acc = *x.get_unchecked(k) * *inv_d.get_unchecked(k);
                for u in *off.get_unchecked(k)..*off.get_unchecked(k + 1) {
                    acc -= *l.get_unchecked(u) * *x.get_unchecked(*anc.get_unchecked(u));
                }
                *x.get_unchecked_mut(k) = acc;
            }
        }
    }
}

/// The factors of the last [`ltdl`] as dense matrices, `(L, D)` with L n × n unit lower
/// triangular and D the n pivots, so that `H = Lᵀ diag(D) L` (allocates; for inspection and
/// tests).
pub fn ltdl_factors(model: &Model, data: &Data) -> (DMatrix<f64>, DVector<f64>) {
    data.check(model, "ltdl_factors");
    let n = model.nv();
    let mut l = DMatrix::identity(n, n);
    for k in 0..n {
        for u in model.dof_ancestor_offset[k]..model.dof_ancestor_offset[k + 1] {
            l[(k, model.dof_ancestors[u])] = data.ltdl_l[u];
        }
    }
    (l, DVector::from_column_slice(&data.ltdl_d))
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
    data.check(model, "forward_dynamics_crba");
    check_len(model, "qd", qd.len());
    check_len(model, "tau", tau.len());
    rnea_general(model, data, q, Some(qd), None, f_ext, true);
    for ((x, t), c) in data.qdd.iter_mut().zip(tau).zip(&data.tau) {
        *x = t - c;
    }
    crba_with_sin_cos(model, data, &q[model.base_nq()..]);
    // `data` and the lengths are checked above: the factorisation and the solve without their
    // public entry points' checks.
    ltdl_dispatch(model, data)?;
    let mut qdd = core::mem::take(&mut data.qdd);
    ltdl_solve_dispatch(model, data, &mut qdd);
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
