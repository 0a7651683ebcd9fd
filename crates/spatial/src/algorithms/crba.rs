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
//! This implementation removes the transform chain `X_up,jᵀ … F`: the composite inertias are
//! accumulated in body coordinates as in the table, but `F_k = I^c_k S_k` and every `S_j` are
//! taken once to world (root-frame) coordinates, where `H_kj = S_jᵀ F_k` for k and each of its
//! ancestors j is an independent 6-term dot product (`Model::ancestors`), not a dependent chain
//! of transforms per entry. The body frames are the canonical ones of `CanonicalBody` (H does
//! not depend on them): for HOAP-3 every joint is then a rotation about a coordinate axis with
//! no placement rotation, so a child's world rotation turns two columns of its parent's and the
//! inertia congruence `X_upᵀ I X_up` turns one plane (axis-specialised code below).
//!
//! Entries `H_ij` with neither of i, j an ancestor of the other are zero (branch-induced
//! sparsity) and are never written.
use super::{check_len, multiversion, update_sin_cos};
use crate::algebra::{Force, Inertia, Pose};
use crate::data::Data;
use crate::model::Model;
use nalgebra::{DMatrix, Vector3};

/// CRBA: the joint-space inertia matrix `H(q)` into `data.mass_matrix` (full symmetric).
pub fn crba<'d>(model: &Model, data: &'d mut Data, q: &[f64]) -> &'d DMatrix<f64> {
    check_len(model, "q", q.len());
    update_sin_cos(data, q);
    crba_with_sin_cos(model, data, q);
    &data.mass_matrix
}

/// Allocating convenience form of [`crba`].
pub fn mass_matrix(model: &Model, q: &[f64]) -> DMatrix<f64> {
    let mut data = Data::new(model);
    crba(model, &mut data, q).clone()
}

multiversion!(
    /// CRBA at `q` with `data.sin_cos` already computed for it.
    pub(crate) fn crba_with_sin_cos => crba_with_sin_cos_impl(model: &Model, data: &mut Data, q: &[f64])
);

/// The turned plane `(a, b)` of a rotation about coordinate axis k, cyclic: `(k, a, b)` =
/// (0, 1, 2), (1, 2, 0) or (2, 0, 1), with `(E_Jᵀ v)_a = c v_a − s v_b`, `(E_Jᵀ v)_b = s v_a +
/// c v_b` for the joint rotation `E_J` of `Joint::transform_sin_cos` (`s = σ sin q`).
/// Every function below is instantiated per axis so that all indices are constants.
///
/// World pose of a child: `R_i = R_λ E_Jᵀ` (two columns turned), `p_i = p_λ + R_λ r`.
#[inline(always)]
fn child_pose<const K: usize, const A: usize, const B: usize>(
    parent: &Pose,
    r: &Vector3<f64>,
    s: f64,
    c: f64,
) -> Pose {
    let pr = &parent.rotation;
    let (ca, cb) = (pr.column(A), pr.column(B));
    let mut rot = *pr;
    rot.set_column(A, &(ca * c + cb * s));
    rot.set_column(B, &(cb * c - ca * s));
    Pose::new(rot, parent.translation + pr * r)
}

/// `X_upᵀ I X_up` for `X_up = E_J(q) xlt(r)`: `E_Jᵀ Ī E_J` and `E_Jᵀ h` turn only the (a, b)
/// plane; then the shift by r.
#[inline(always)]
fn to_parent<const K: usize, const A: usize, const B: usize>(
    inertia: &Inertia,
    r: &Vector3<f64>,
    s: f64,
    c: f64,
) -> Inertia {
    let h = &inertia.first_moment;
    let m = &inertia.rotational;
    let mut hp = *h;
    hp[A] = c * h[A] - s * h[B];
    hp[B] = s * h[A] + c * h[B];
    let (cc, ss, cs) = (c * c, s * s, c * s);
    let (iaa, ibb, iab) = (m[(A, A)], m[(B, B)], m[(A, B)]);
    let (ika, ikb) = (m[(K, A)], m[(K, B)]);
    let ka = c * ika - s * ikb;
    let kb = s * ika + c * ikb;
    let aa = cc * iaa - 2.0 * cs * iab + ss * ibb;
    let bb = ss * iaa + 2.0 * cs * iab + cc * ibb;
    let ab = cs * (iaa - ibb) + (cc - ss) * iab;
    let mut ib = *m;
    ib[(K, A)] = ka;
    ib[(A, K)] = ka;
    ib[(K, B)] = kb;
    ib[(B, K)] = kb;
    ib[(A, A)] = aa;
    ib[(B, B)] = bb;
    ib[(A, B)] = ab;
    ib[(B, A)] = ab;
    Inertia::shifted(inertia.mass, hp, &ib, r)
}

/// `I S` for `S = σ [e_k; 0]`: `[σ Ī e_k; σ e_k × h]`.
#[inline(always)]
fn times_subspace<const K: usize, const A: usize, const B: usize>(
    inertia: &Inertia,
    sigma: f64,
) -> Force {
    let h = &inertia.first_moment;
    let mut f = Vector3::zeros();
    f[A] = -sigma * h[B];
    f[B] = sigma * h[A];
    Force::new(inertia.rotational.column(K) * sigma, f)
}

/// Calls the axis instance of `$f` for coordinate axis `$k` (0, 1, 2).
macro_rules! by_axis {
    ($k:expr, $f:ident ( $($arg:expr),* )) => {
        match $k {
            0 => $f::<0, 1, 2>($($arg),*),
            1 => $f::<1, 2, 0>($($arg),*),
            _ => $f::<2, 0, 1>($($arg),*),
        }
    };
}

#[inline(always)]
fn crba_with_sin_cos_impl(model: &Model, data: &mut Data, q: &[f64]) {
    let n = model.dof();
    assert!(
        data.composite.len() == n
            && data.sin_cos.len() == n
            && data.crba_pose.len() == n
            && data.world_subspace.len() == n
            && data.crba_force.len() == n
            && data.mass_matrix.len() == n * n
            && model.parents.len() == n
            && model.subtree_end.len() == n
            && model.canonical.len() == n
    );
    const NONE: usize = crate::model::NO_PARENT;
    assert!(q.len() == n);
    // SAFETY (unchecked accesses, all three passes): i, j, k < n and every buffer has n (or n²)
    // entries (asserted above); parents satisfy p < i and subtree ends j < end ≤ n.
    unsafe {
        // Root to leaves: world poses of the canonical body frames (`CanonicalBody`).
        for i in 0..n {
            let b = model.canonical.get_unchecked(i);
            let (s, c) = *data.sin_cos.get_unchecked(i);
            let parent = *model.parents.get_unchecked(i);
            let pose = match (b.coordinate_revolute, parent) {
                (Some((k, sigma)), p) if p != NONE => {
                    let pp = data.crba_pose.get_unchecked(p);
                    by_axis!(k, child_pose(pp, &b.placement.translation, sigma * s, c))
                }
                _ => {
                    let x = b
                        .joint
                        .transform_sin_cos(*q.get_unchecked(i), s, c, &b.placement);
                    match parent {
                        NONE => x.to_pose(),
                        p => data.crba_pose.get_unchecked(p).compose(&x.to_pose()),
                    }
                }
            };
            *data.crba_pose.get_unchecked_mut(i) = pose;
            *data.composite.get_unchecked_mut(i) = b.inertia;
        }
        // Leaves to root: I^c_i (canonical body coordinates) is complete once its children are
        // added; F_i = I^c_i S_i goes to world coordinates; then I^c_i moves to the parent.
        let composite = data.composite.as_mut_ptr();
        for i in (0..n).rev() {
            let b = model.canonical.get_unchecked(i);
            // A reference, not a copy: the only write below goes to the parent's entry (p < i).
            let ic = &*composite.add(i);
            let local = match b.coordinate_revolute {
                Some((k, sigma)) => by_axis!(k, times_subspace(ic, sigma)),
                None => ic.mul_motion(&b.joint.motion(1.0)),
            };
            let pose = data.crba_pose.get_unchecked(i);
            let lin = pose.rotation * local.linear;
            let ang = pose.rotation * local.angular + pose.translation.cross(&lin);
            *data.crba_force.get_unchecked_mut(i) = Force::new(ang, lin);
            *data.world_subspace.get_unchecked_mut(i) = b.joint.subspace_at(pose);
            let p = *model.parents.get_unchecked(i);
            if p != NONE {
                let (s, c) = *data.sin_cos.get_unchecked(i);
                let r = &b.placement.translation;
                let up = match b.coordinate_revolute {
                    Some((k, sigma)) => by_axis!(k, to_parent(ic, r, sigma * s, c)),
                    None => ic.transform_to_parent(&b.joint.transform_sin_cos(
                        *q.get_unchecked(i),
                        s,
                        c,
                        &b.placement,
                    )),
                };
                *composite.add(p) += up;
            }
        }
        // H_kj = H_jk = S_jᵀ F_k for j = k and the ancestors of k (Model::ancestors).
        let h = data.mass_matrix.as_mut_slice(); // column-major n × n: (r, c) at c·n + r
        let (anc, off) = (&model.ancestors, &model.ancestor_offset);
        for k in 0..n {
            let f = data.crba_force.get_unchecked(k);
            let dot = |s: &crate::algebra::Motion| s.dot(f);
            *h.get_unchecked_mut(k * n + k) = dot(data.world_subspace.get_unchecked(k));
            for u in *off.get_unchecked(k)..*off.get_unchecked(k + 1) {
                let j = *anc.get_unchecked(u);
                let v = dot(data.world_subspace.get_unchecked(j));
                *h.get_unchecked_mut(j * n + k) = v;
                *h.get_unchecked_mut(k * n + j) = v;
            }
        }
    }
}
