//! The lane CRBA: [`crate::algorithms::crba`] over one group of samples, into the compact H.
use super::algebra::{InL, PoseL, Shape, S3, S6, V3, XL};
use super::data::Lanes;
use super::joint::{add_motion, joint_transform_with};
use super::model::{BodyK, CanonK, NONE, OFFSET_GENERAL, OFFSET_ZERO};
use crate::real::lane::Lane;

/// Calls the instance `$f::<L, K, A, B, O>` of a fast-path [`CanonK::case`] `5 K + O`, or
/// evaluates `$general` for `AxisCase::GENERAL`. The turned plane `(A, B)` is cyclic after K, as
/// in the scalar CRBA's `by_case!` (`crate::algorithms::crba`).
macro_rules! by_case {
    ($case:expr, $f:ident :: <$l:ty> ( $($arg:expr),* ), $general:expr) => {
        match $case {
            0 => $f::<$l, 0, 1, 2, 0>($($arg),*),
            1 => $f::<$l, 0, 1, 2, 1>($($arg),*),
            2 => $f::<$l, 0, 1, 2, 2>($($arg),*),
            3 => $f::<$l, 0, 1, 2, 3>($($arg),*),
            4 => $f::<$l, 0, 1, 2, 4>($($arg),*),
            5 => $f::<$l, 1, 2, 0, 0>($($arg),*),
            6 => $f::<$l, 1, 2, 0, 1>($($arg),*),
            7 => $f::<$l, 1, 2, 0, 2>($($arg),*),
            8 => $f::<$l, 1, 2, 0, 3>($($arg),*),
            9 => $f::<$l, 1, 2, 0, 4>($($arg),*),
            10 => $f::<$l, 2, 0, 1, 0>($($arg),*),
            11 => $f::<$l, 2, 0, 1, 1>($($arg),*),
            12 => $f::<$l, 2, 0, 1, 2>($($arg),*),
            13 => $f::<$l, 2, 0, 1, 3>($($arg),*),
            14 => $f::<$l, 2, 0, 1, 4>($($arg),*),
            _ => $general,
        }
    };
}

/// `-v`.
#[inline(always)]
pub(super) fn neg3<L: Lane>(v: &V3<L>) -> V3<L> {
    V3 {
        x: -v.x,
        y: -v.y,
        z: -v.z,
    }
}

/// Pass 1 of the CRBA for a fast-path body (revolute about `σ e_K`, placement translation
/// of kind O): the world pose `R = R_λ E_Jᵀ` (the columns A and B of the parent's turned by
/// `(cos q, σ sin q)`, as the scalar `child_pose`), `p = p_λ + R_λ r`, and the world subspace
/// `S = σ [a; p × a]` with `a = R e_K` (the parent's column K).
#[inline(always)]
pub(super) fn pose_axis<L: Lane, const K: usize, const A: usize, const B: usize, const O: usize>(
    cb: &CanonK,
    (sn, c): (L, L),
    pp: &PoseL<L>,
    pi: &mut PoseL<L>,
    si: &mut S6<L>,
) {
    let s = if cb.neg { -sn } else { sn };
    let (ca, cb_) = (&pp.c[A], &pp.c[B]);
    pi.c[A] = ca.scale(c).add_scaled(cb_, s);
    pi.c[B] = cb_.scale(c).sub_scaled(ca, s);
    pi.c[K] = pp.c[K];
    let r = &cb.b.tree_r;
    pi.p = match O {
        OFFSET_ZERO => pp.p,
        OFFSET_GENERAL => pp.p + pp.rotate(&V3::splat(r)),
        m => pp.p.add_scaled(&pp.c[m % 3], L::splat(r[m % 3])),
    };
    let a = pp.c[K];
    let l = pi.p.cross(&a);
    *si = if cb.neg {
        S6 {
            ang: neg3(&a),
            lin: neg3(&l),
        }
    } else {
        S6 { ang: a, lin: l }
    };
}

/// Pass 1 for a general body: `X_J X_tree` (canonical) into `x`, `R = R_λ Eᵀ` (column j is
/// `R_λ` times row j of E), `p = p_λ + R_λ r`, `S = [a; p × a]` (revolute) or `[0; a]` with
/// `a = R u`.
#[inline(always)]
pub(super) fn pose_general<L: Lane>(
    b: &BodyK,
    q: L,
    sc: (L, L),
    pp: &PoseL<L>,
    pi: &mut PoseL<L>,
    si: &mut S6<L>,
    xi: &mut XL<L>,
) {
    joint_transform_with(b, q, Some(sc), xi);
    pi.c = if b.shape == Shape::Identity {
        pp.c
    } else {
        [
            pp.rotate(&xi.e.row(0)),
            pp.rotate(&xi.e.row(1)),
            pp.rotate(&xi.e.row(2)),
        ]
    };
    pi.p = pp.p + pp.rotate(&xi.r);
    let a = pi.rotate(&V3::splat(&b.u));
    *si = if b.revolute {
        S6 {
            ang: a,
            lin: pi.p.cross(&a),
        }
    } else {
        S6 {
            ang: V3::zero(),
            lin: a,
        }
    };
}

/// `F = I^c S` in world coordinates for `S = σ [e_K; 0]` (body coordinates): `I^c S =
/// σ [Ī e_K; e_K × h]`, whose linear part has only the components A and B, taken to world
/// coordinates as `[R n + p × R f; R f]`.
#[inline(always)]
pub(super) fn force_axis<L: Lane, const K: usize, const A: usize, const B: usize>(
    ic: &InL<L>,
    pose: &PoseL<L>,
    neg: bool,
) -> S6<L> {
    let c = &pose.c;
    // R (e_K × h) = h_A c_B − h_B c_A; R Ī e_K = Σ_m Ī_Km c_m.
    let lin = c[B].scale(ic.h.get(A)).sub_scaled(&c[A], ic.h.get(B));
    let ang = c[0]
        .scale(ic.i.at(K, 0))
        .add_scaled(&c[1], ic.i.at(K, 1))
        .add_scaled(&c[2], ic.i.at(K, 2))
        .add_cross(&pose.p, &lin);
    if neg {
        S6 {
            ang: neg3(&ang),
            lin: neg3(&lin),
        }
    } else {
        S6 { ang, lin }
    }
}

/// `F = I^c S` in world coordinates for a general body.
#[inline(always)]
pub(super) fn force_general<L: Lane>(b: &BodyK, ic: &InL<L>, pose: &PoseL<L>) -> S6<L> {
    let mut s = S6::zero();
    add_motion::<L, false>(b, &mut s, L::splat(1.0));
    let fl = ic.mul_motion(&s);
    let lin = pose.rotate(&fl.lin);
    S6 {
        ang: pose.rotate(&fl.ang).add_cross(&pose.p, &lin),
        lin,
    }
}

/// `X_upᵀ I^c X_up` for a fast-path body (`X_up = E_J(q) xlt(r)`, `s = σ sin q`): `E_Jᵀ h`
/// and `E_Jᵀ Ī E_J` turn the (A, B) plane only (the scalar `to_parent`); then the shift by r
/// (see [`crate::Inertia`]; with `w = h' + (m/2) r`, `Ī = Ī' − (w rᵀ + r wᵀ) + 2 (r·w) 1`),
/// which for `r = ρ e_M` (O = M) changes only `h_M`, the two diagonal entries other than M
/// (by `d = ρ (2 h'_M + m ρ)`) and the entries (N, M), N ≠ M (by `−ρ h'_N`).
#[inline(always)]
pub(super) fn up_axis<L: Lane, const K: usize, const A: usize, const B: usize, const O: usize>(
    cb: &CanonK,
    ic: &InL<L>,
    (sn, c): (L, L),
    dst: &mut InL<L>,
) {
    let s = if cb.neg { -sn } else { sn };
    let (h, m) = (&ic.h, &ic.i);
    let mut up = *ic;
    let (ha, hb) = (h.get(A), h.get(B));
    *up.h.get_mut(A) = c.mul_sub(ha, s * hb);
    *up.h.get_mut(B) = s.mul_add(ha, c * hb);
    let (iaa, ibb, iab) = (m.at(A, A), m.at(B, B), m.at(A, B));
    let (ika, ikb) = (m.at(K, A), m.at(K, B));
    *up.i.at_mut(K, A) = c.mul_sub(ika, s * ikb);
    *up.i.at_mut(K, B) = s.mul_add(ika, c * ikb);
    let (cc, ss, cs) = (c * c, s * s, c * s);
    let cs2 = cs + cs;
    *up.i.at_mut(A, A) = ss.mul_add(ibb, cs2.neg_mul_add(iab, cc * iaa));
    *up.i.at_mut(B, B) = cc.mul_add(ibb, cs2.mul_add(iab, ss * iaa));
    *up.i.at_mut(A, B) = (cc - ss).mul_add(iab, cs * (iaa - ibb));
    let r = &cb.b.tree_r;
    match O {
        OFFSET_ZERO => {}
        OFFSET_GENERAL => shift_general(&mut up, r),
        o => {
            let (mm, n1, n2) = (o % 3, (o + 1) % 3, (o + 2) % 3);
            let rho = r[mm];
            let hm = up.h.get(mm);
            let d = hm.mul_add(L::splat(2.0 * rho), up.m * L::splat(rho * rho));
            let rl = L::splat(rho);
            *up.i.at_mut(n1, n1) += d;
            *up.i.at_mut(n2, n2) += d;
            let (h1, h2) = (up.h.get(n1), up.h.get(n2));
            let (e1, e2) = (up.i.at(n1, mm), up.i.at(n2, mm));
            *up.i.at_mut(n1, mm) = h1.neg_mul_add(rl, e1);
            *up.i.at_mut(n2, mm) = h2.neg_mul_add(rl, e2);
            *up.h.get_mut(mm) = up.m.mul_add(rl, hm);
        }
    }
    add_up(cb, &up, dst);
}

/// `I^c_λ += up`, where the first child to arrive ([`CanonK::first`]) starts from the
/// parent's own inertia.
#[inline(always)]
pub(super) fn add_up<L: Lane>(cb: &CanonK, up: &InL<L>, dst: &mut InL<L>) {
    match &cb.first {
        Some(p) => {
            let mut c = InL::splat(p.mass, &p.h, &p.rot);
            c.add_assign(up);
            *dst = c;
        }
        None => dst.add_assign(up),
    }
}

/// The shift of [`up_axis`] for a general `r`.
#[inline(always)]
pub(super) fn shift_general<L: Lane>(i: &mut InL<L>, r: &[f64; 3]) {
    let r = V3::splat(r);
    let w = i.h.add_scaled(&r, i.m * L::splat(0.5));
    let d = r.dot(&w);
    let d = d + d;
    #[inline(always)]
    pub(super) fn sym<L: Lane>(a: L, wi: L, rj: L, ri: L, wj: L) -> L {
        a - wi.mul_add(rj, ri * wj)
    }
    let t = &i.i;
    let out = S3 {
        xx: sym(t.xx, w.x, r.x, r.x, w.x) + d,
        xy: sym(t.xy, w.x, r.y, r.x, w.y),
        xz: sym(t.xz, w.x, r.z, r.x, w.z),
        yy: sym(t.yy, w.y, r.y, r.y, w.y) + d,
        yz: sym(t.yz, w.y, r.z, r.y, w.z),
        zz: sym(t.zz, w.z, r.z, r.z, w.z) + d,
    };
    i.i = out;
    i.h = i.h.add_scaled(&r, i.m);
}

/// CRBA (Table 6.2) on the gathered q and `ws.sc`, into the compact `ws.h`, as the scalar
/// [`crate::crba`]: on the canonical body frames ([`CanonK`]), (1) root to leaves, the world
/// poses (a child about a coordinate axis turns two columns of its parent's rotation) and the
/// world subspaces `S_i`; (2) leaves to root, the composite inertias in body coordinates (the
/// one-plane congruence to the parent), `F_i = I^c_i S_i` in world coordinates and, straight
/// away, row i of the compact H: `H_ij = S_jᵀ F_i` for `j = i, λ(i), …`, independent 6-term
/// dot products (no transform chains; `H_ii` of the fast path in body coordinates). One case
/// dispatch per body and pass (joint axis × kind of placement offset, or general), everything
/// inside it constant; the general path keeps its joint transform in `ws.x` between the
/// passes.
#[inline(always)]
pub(super) fn crba<L: Lane>(ws: &mut Lanes<L>) {
    let Lanes {
        k,
        q,
        sc,
        x,
        h,
        comp,
        pose,
        sw,
        ..
    } = ws;
    let n = k.dof();
    let (canon, col) = (&k.canon[..n], &k.col[..]);
    let (q, sc, x, comp, pose, sw) = (
        &q[..n],
        &sc[..n],
        &mut x[..n],
        &mut comp[..n],
        &mut pose[..n],
        &mut sw[..n],
    );
    let root = PoseL::identity();
    for (i, cb) in canon.iter().enumerate() {
        let b = &cb.b;
        // Parents come first: the parent's pose is in `done`.
        let (done, rest) = pose.split_at_mut(i);
        let pp = if b.parent == NONE {
            &root
        } else {
            &done[b.parent]
        };
        let (pi, si, xi) = (&mut rest[0], &mut sw[i], &mut x[i]);
        by_case!(
            cb.case,
            pose_axis::<L>(cb, sc[i], pp, pi, si),
            pose_general(b, q[i], sc[i], pp, pi, si, xi)
        );
    }
    for (i, cb) in canon.iter().enumerate().rev() {
        let b = &cb.b;
        // Children come after: the parent's composite inertia is in `done`.
        let (done, rest) = comp.split_at_mut(i);
        let dst = if b.parent == NONE {
            None
        } else {
            Some(&mut done[b.parent])
        };
        let row = b.row..b.row + b.depth;
        // A leaf's composite inertia is its own; the others' were set by their first child.
        let leaf;
        let ic = if cb.leaf {
            leaf = InL::splat(b.mass, &b.h, &b.rot);
            &leaf
        } else {
            &rest[0]
        };
        let (pi, xi, hrow, crow) = (&pose[i], &x[i], &mut h[row.clone()], &col[row]);
        by_case!(
            cb.case,
            inward_axis::<L>(cb, ic, pi, sc[i], dst, hrow, crow, sw),
            inward_general(cb, ic, pi, xi, dst, hrow, crow, sw)
        );
    }
}

/// Row i of the compact H: `H_ij = S_jᵀ F` for the bodies j of `crow` (i and its ancestors).
#[inline(always)]
pub(super) fn h_row<L: Lane>(f: &S6<L>, hrow: &mut [L], crow: &[usize], sw: &[S6<L>]) {
    for (hij, &j) in hrow.iter_mut().zip(crow) {
        *hij = sw[j].dot(f);
    }
}

/// Pass 2 of the CRBA for a fast-path body: its composite inertia `ic` (complete) to the
/// parent's (`dst`), then `F = I^c S` and row i of H. (In this order, so that the row loop
/// ends the case's code and `F` lives only for it.)
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn inward_axis<
    L: Lane,
    const K: usize,
    const A: usize,
    const B: usize,
    const O: usize,
>(
    cb: &CanonK,
    ic: &InL<L>,
    pi: &PoseL<L>,
    sc: (L, L),
    dst: Option<&mut InL<L>>,
    hrow: &mut [L],
    crow: &[usize],
    sw: &[S6<L>],
) {
    if let Some(dst) = dst {
        up_axis::<L, K, A, B, O>(cb, ic, sc, dst);
    }
    // H_ii = S_iᵀ I^c_i S_i = Ī^c_KK in body coordinates (σ² = 1); the rest in world ones.
    hrow[0] = ic.i.at(K, K);
    let f = force_axis::<L, K, A, B>(ic, pi, cb.neg);
    h_row(&f, &mut hrow[1..], &crow[1..], sw);
}

/// Pass 2 for a general body.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
pub(super) fn inward_general<L: Lane>(
    cb: &CanonK,
    ic: &InL<L>,
    pi: &PoseL<L>,
    xi: &XL<L>,
    dst: Option<&mut InL<L>>,
    hrow: &mut [L],
    crow: &[usize],
    sw: &[S6<L>],
) {
    if let Some(dst) = dst {
        add_up(cb, &ic.transform_to_parent(cb.b.form, xi), dst);
    }
    let f = force_general(&cb.b, ic, pi);
    h_row(&f, hrow, crow, sw);
}
