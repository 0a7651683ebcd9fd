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
use super::{check_q, multiversion, update_sin_cos};
use crate::algebra::{Force, Inertia, Motion, Pose};
use crate::data::Data;
use crate::model::{AxisCase, CanonicalBody, Model};
use nalgebra::{DMatrix, Vector3};

/// CRBA: the joint-space inertia matrix `H(q)` into `data.mass_matrix` (full symmetric).
///
/// With a floating base H is nv × nv with the blocks `[[I^c_0, Fᵀ], [F, H_joints]]`: `I^c_0` the
/// composite inertia of the whole robot in the base frame (the 6 × 6 base block), column i of
/// the coupling `Fᵀ` the force `I^c_i S_i` of joint i in base coordinates, and `H_joints` the
/// fixed-base matrix (it does not depend on the base).
pub fn crba<'d>(model: &Model, data: &'d mut Data, q: &[f64]) -> &'d DMatrix<f64> {
    data.check(model, "crba");
    check_q(model, q);
    // A fixed base leaves `data.base_pose` at the identity it has from `Data::new`.
    let qj = if model.is_floating() {
        data.base_pose = model.base_pose(q);
        &q[model.base_nq()..]
    } else {
        q
    };
    update_sin_cos(data, qj);
    crba_with_sin_cos(model, data, qj);
    &data.mass_matrix
}

/// Allocating convenience form of [`crba`].
pub fn mass_matrix(model: &Model, q: &[f64]) -> DMatrix<f64> {
    let mut data = Data::new(model);
    crba(model, &mut data, q).clone()
}

/// The turned plane `(a, b)` of a rotation about coordinate axis k, cyclic: `(k, a, b)` =
/// (0, 1, 2), (1, 2, 0) or (2, 0, 1), with `(E_Jᵀ v)_a = c v_a − s v_b`, `(E_Jᵀ v)_b = s v_a +
/// c v_b` for the joint rotation `E_J` of `Joint::transform_sin_cos` (`s = σ sin q`).
/// Every function below is instantiated per axis so that all indices are constants.
///
/// `O`: the kind of placement translation r ([`AxisCase`]): along axis O (0, 1, 2; one nonzero
/// component), zero ([`AxisCase::OFFSET_ZERO`]) or general; the terms with r's zero components
/// are left out.
///
/// World pose of a child: `R_i = R_λ E_Jᵀ` (two columns turned), `p_i = p_λ + R_λ r`.
#[inline(always)]
fn child_pose<const K: usize, const A: usize, const B: usize, const O: usize>(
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
    let p = match O {
        0..=2 => parent.translation + pr.column(O) * r[O],
        AxisCase::OFFSET_ZERO => parent.translation,
        _ => parent.translation + pr * r,
    };
    Pose::new(rot, p)
}

/// `X_upᵀ I X_up` for `X_up = E_J(q) xlt(r)`: `E_Jᵀ Ī E_J` and `E_Jᵀ h` turn only the (a, b)
/// plane; then the shift by r.
#[inline(always)]
fn to_parent<const K: usize, const A: usize, const B: usize, const O: usize>(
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
    match O {
        0..=2 => shifted_along::<O>(inertia.mass, hp, ib, r[O]),
        AxisCase::OFFSET_ZERO => Inertia::new(inertia.mass, hp, ib),
        _ => Inertia::shifted(inertia.mass, hp, &ib, r),
    }
}

/// [`Inertia::shifted`] for `r = ρ e_M`: with `w = h' + (m/2) r` and `d = 2 r·w = 2ρ w_M`,
/// `Ī = Ī' − (w rᵀ + r wᵀ) + d 1` changes the diagonal entries other than (M, M) by `+d` (that
/// one by `−2ρ w_M + d = 0`) and the entries (i, M), i ≠ M, by `−ρ w_i = −ρ h'_i`; `h = h' + m r`.
#[inline(always)]
fn shifted_along<const M: usize>(
    m: f64,
    hp: Vector3<f64>,
    mut ib: nalgebra::Matrix3<f64>,
    rho: f64,
) -> Inertia {
    let d = 2.0 * rho * (hp[M] + 0.5 * m * rho);
    for i in 0..3 {
        if i == M {
            continue;
        }
        ib[(i, i)] += d;
        let e = ib[(i, M)] - rho * hp[i];
        ib[(i, M)] = e;
        ib[(M, i)] = e;
    }
    let mut h = hp;
    h[M] += m * rho;
    Inertia::new(m, h, ib)
}

/// `F = I S` for `S = σ [e_k; 0]` in world coordinates, for a body with world pose `pose`:
/// in body coordinates `I S = σ [Ī e_k; e_k × h]`, whose linear part has no k component.
#[inline(always)]
fn world_force<const K: usize, const A: usize, const B: usize>(
    pose: &Pose,
    inertia: &Inertia,
    sigma: f64,
) -> Force {
    let h = &inertia.first_moment;
    let r = &pose.rotation;
    let lin = r.column(B) * (sigma * h[A]) - r.column(A) * (sigma * h[B]);
    let ang = r * (inertia.rotational.column(K) * sigma) + pose.translation.cross(&lin);
    Force::new(ang, lin)
}

/// Root to leaves, one body of a fast case: its world pose and its joint subspace in world
/// coordinates, `S = σ [a; p × a]` with `a = R e_k`.
#[inline(always)]
fn outward<const K: usize, const A: usize, const B: usize, const O: usize>(
    parent: &Pose,
    b: &CanonicalBody,
    s: f64,
    c: f64,
) -> (Pose, Motion) {
    let pose = child_pose::<K, A, B, O>(parent, &b.placement.translation, b.sigma * s, c);
    let a = pose.rotation.column(K) * b.sigma;
    let subspace = Motion::new(a, pose.translation.cross(&a));
    (pose, subspace)
}

/// [`outward`] for [`AxisCase::GENERAL`].
#[inline(always)]
fn outward_general(parent: &Pose, b: &CanonicalBody, q: f64, s: f64, c: f64) -> (Pose, Motion) {
    let x = b.joint.transform_sin_cos(q, s, c, &b.placement);
    let pose = parent.compose(&x.to_pose());
    (pose, b.joint.subspace_at(&pose))
}

/// Leaves to root, one body of a fast case: `F = I^c S` in world coordinates, and
/// `X_upᵀ I^c X_up` added to the parent's composite inertia if there is a parent.
///
/// # Safety
/// `parent` is null or points to an inertia other than `composite`.
#[inline(always)]
unsafe fn inward<const K: usize, const A: usize, const B: usize, const O: usize>(
    pose: &Pose,
    composite: &Inertia,
    b: &CanonicalBody,
    s: f64,
    c: f64,
    parent: *mut Inertia,
) -> Force {
    if !parent.is_null() {
        *parent += to_parent::<K, A, B, O>(composite, &b.placement.translation, b.sigma * s, c);
    }
    world_force::<K, A, B>(pose, composite, b.sigma)
}

/// [`inward`] for [`AxisCase::GENERAL`].
///
/// # Safety
/// As for [`inward`].
#[inline(always)]
unsafe fn inward_general(
    pose: &Pose,
    composite: &Inertia,
    b: &CanonicalBody,
    (q, s, c): (f64, f64, f64),
    parent: *mut Inertia,
) -> Force {
    if !parent.is_null() {
        *parent += composite.transform_to_parent(&b.joint.transform_sin_cos(q, s, c, &b.placement));
    }
    let local = composite.mul_motion(&b.joint.motion(1.0));
    let lin = pose.rotation * local.linear;
    let ang = pose.rotation * local.angular + pose.translation.cross(&lin);
    Force::new(ang, lin)
}

/// Calls the instance of `$f` for the case of a fast body (`5 K + O`, see [`AxisCase`]),
/// `$general` for the others.
macro_rules! by_case {
    ($case:expr, $f:ident ( $($arg:expr),* ), $general:expr) => {
        match $case.0 {
            0 => $f::<0, 1, 2, 0>($($arg),*),
            1 => $f::<0, 1, 2, 1>($($arg),*),
            2 => $f::<0, 1, 2, 2>($($arg),*),
            3 => $f::<0, 1, 2, 3>($($arg),*),
            4 => $f::<0, 1, 2, 4>($($arg),*),
            5 => $f::<1, 2, 0, 0>($($arg),*),
            6 => $f::<1, 2, 0, 1>($($arg),*),
            7 => $f::<1, 2, 0, 2>($($arg),*),
            8 => $f::<1, 2, 0, 3>($($arg),*),
            9 => $f::<1, 2, 0, 4>($($arg),*),
            10 => $f::<2, 0, 1, 0>($($arg),*),
            11 => $f::<2, 0, 1, 1>($($arg),*),
            12 => $f::<2, 0, 1, 2>($($arg),*),
            13 => $f::<2, 0, 1, 3>($($arg),*),
            14 => $f::<2, 0, 1, 4>($($arg),*),
            _ => $general,
        }
    };
}

/// CRBA at the joint coordinates `q` (length n) with `data.sin_cos` already computed for them.
#[inline(always)]
pub(crate) fn crba_with_sin_cos(model: &Model, data: &mut Data, q: &[f64]) {
    if model.is_floating() {
        crba_floating(model, data, q)
    } else {
        crba_fixed(model, data, q)
    }
}

multiversion! {
    /// [`crba_with_sin_cos`] for a fixed base, compiled apart from the floating instance
    /// (10,285 → 10,276 instructions per call on hoap3-right, callgrind).
    fn crba_fixed(model: &Model, data: &mut Data, q: &[f64]) {
        crba_impl::<false>(model, data, q)
    }
}

multiversion! {
    /// [`crba_with_sin_cos`] for a floating base: the base block and the coupling columns.
    fn crba_floating(model: &Model, data: &mut Data, q: &[f64]) {
        crba_impl::<true>(model, data, q)
    }
}

/// The CRBA's passes; `FLOATING` adds the base block and the coupling columns (offset 6).
#[inline(always)]
fn crba_impl<const FLOATING: bool>(model: &Model, data: &mut Data, q: &[f64]) {
    let n = model.bodies.len();
    let o = if FLOATING { 6 } else { 0 };
    let nv = n + o;
    assert!(
        data.composite.len() == n
            && data.sin_cos.len() == n
            && data.crba_pose.len() == n
            && data.world_subspace.len() == n
            && data.mass_matrix.len() == nv * nv
            && model.parents.len() == n
            && model.ancestor_offset.len() == n + 1
            && model.canonical.len() == n
    );
    const NONE: usize = crate::model::NO_PARENT;
    assert!(q.len() == n);
    // The buffers taken once, before both passes: read through `data` inside the loops, their
    // pointers were loaded again at every step (a write through one of them might, for all the
    // compiler knows, have changed the others).
    let sin_cos = &data.sin_cos[..];
    let poses = data.crba_pose.as_mut_ptr();
    let subspaces = data.world_subspace.as_mut_ptr();
    let composite = data.composite.as_mut_ptr();
    let h = data.mass_matrix.as_mut_slice(); // column-major nv × nv: (r, c) at c·nv + r
    let base: *mut Inertia = if FLOATING {
        data.base_composite = model.root_inertia;
        &mut data.base_composite
    } else {
        core::ptr::null_mut()
    };
    let (anc, off) = (&model.ancestors, &model.ancestor_offset);
    // SAFETY (unchecked accesses, both passes): i, j < n and every buffer has n (or n²) entries
    // (asserted above; the raw pointers point into those buffers, which nothing else touches
    // until the end); parents satisfy p < i, and the ancestor lists hold indices < i.
    unsafe {
        // Root to leaves: world poses of the canonical body frames (`CanonicalBody`) and the
        // joint subspaces in world coordinates.
        for i in 0..n {
            let b = model.canonical.get_unchecked(i);
            let (s, c) = *sin_cos.get_unchecked(i);
            let parent = match *model.parents.get_unchecked(i) {
                NONE => &Pose::IDENTITY,
                p => &*poses.add(p),
            };
            let (pose, subspace) = by_case!(
                b.case,
                outward(parent, b, s, c),
                outward_general(parent, b, *q.get_unchecked(i), s, c)
            );
            *subspaces.add(i) = subspace;
            *poses.add(i) = pose;
            *composite.add(i) = b.inertia;
        }
        // Leaves to root: I^c_i (canonical body coordinates) is complete once its children are
        // added; F_i = I^c_i S_i goes to world coordinates, where row i of H is `S_jᵀ F_i` for
        // j = i and the ancestors of i (`Model::ancestors`); then I^c_i moves to the parent.
        for i in (0..n).rev() {
            let b = model.canonical.get_unchecked(i);
            let (s, c) = *sin_cos.get_unchecked(i);
            let parent = match *model.parents.get_unchecked(i) {
                NONE => base,
                p => composite.add(p),
            };
            // A reference, not a copy: the only write goes to the parent's entry (p < i).
            let ic = &*composite.add(i);
            let pose = &*poses.add(i);
            let f = by_case!(
                b.case,
                inward(pose, ic, b, s, c, parent),
                inward_general(pose, ic, b, (*q.get_unchecked(i), s, c), parent)
            );
            let (r, ci) = (o + i, (o + i) * nv);
            *h.get_unchecked_mut(ci + r) = (*subspaces.add(i)).dot(&f);
            for u in *off.get_unchecked(i)..*off.get_unchecked(i + 1) {
                let j = o + *anc.get_unchecked(u);
                let v = (*subspaces.add(j - o)).dot(&f);
                *h.get_unchecked_mut(j * nv + r) = v;
                *h.get_unchecked_mut(ci + j) = v;
            }
            if FLOATING {
                // The base's unit motions are the root frame's axes: H_{base, i} = F.
                let column = [
                    f.angular.x,
                    f.angular.y,
                    f.angular.z,
                    f.linear.x,
                    f.linear.y,
                    f.linear.z,
                ];
                for (k, &v) in column.iter().enumerate() {
                    *h.get_unchecked_mut(k * nv + r) = v;
                    *h.get_unchecked_mut(ci + k) = v;
                }
            }
        }
        if FLOATING {
            let block = (*base).to_matrix();
            // The upper triangle, mirrored: H stays exactly symmetric.
            for c in 0..6 {
                for r in 0..=c {
                    *h.get_unchecked_mut(c * nv + r) = block[(r, c)];
                    *h.get_unchecked_mut(r * nv + c) = block[(r, c)];
                }
            }
        }
    }
}
