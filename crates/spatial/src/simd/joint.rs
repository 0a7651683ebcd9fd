//! Joint helpers of the lane kernels (the lane counterpart of `crate::model::Joint`): `X_J X_tree`,
//! `S s`, `Sᵀ f`, `v × S s` and the body inertia products, each specialised on the joint's axis
//! (uniform over the lanes).
use super::algebra::{cmul, cmul_x, AbL, Shape, M3, S6, V3, XL};
use super::data::Lanes;
use super::model::{BodyK, GENERAL};
use crate::real::lane::Lane;
use crate::real::trig::sin_cos;

/// `X_J(q) X_tree` into `x`: [`crate::Joint::transform_sin_cos`] operation by operation (with
/// the sin/cos of [`super::trig`], which the scalar path shares), so every entry is the scalar
/// one. The plane-rotation shapes keep only `(cos, ±sin)`: the other entries of the scalar `E`
/// are exact zeros and ones.
#[inline(always)]
pub(super) fn joint_transform<L: Lane>(b: &BodyK, q: L, x: &mut XL<L>) {
    joint_transform_with(b, q, None, x);
}

/// [`joint_transform`] with `(sin q, cos q)` given, or computed (`None`) if the joint is
/// revolute.
#[inline(always)]
pub(super) fn joint_transform_with<L: Lane>(b: &BodyK, q: L, sc: Option<(L, L)>, x: &mut XL<L>) {
    let c = L::splat;
    if !b.revolute {
        // r = r_tree + E_treeᵀ (u q).
        let uq = V3::splat(&b.u).scale(q);
        let r = V3::splat(&b.tree_r);
        if b.shape == Shape::Identity {
            // E_tree = 1: (1·a + 0·b) + 0·c = a.
            x.r = r + uq;
        } else {
            let e = M3::splat(&b.tree_e);
            x.r = r + e.tr_mul_vec_x(&uq);
            x.e = e;
        }
        return;
    }
    x.r = V3::splat(&b.tree_r);
    let (s, co) = match sc {
        Some(sc) => sc,
        None => sin_cos(q),
    };
    // The scalar joint multiplies sin by the axis sign (1 for a general axis).
    let s = c(b.sign) * s;
    if b.axis == GENERAL {
        // Rodrigues' formula as `rotation_about_sin_cos`, then E = Rᵀ E_tree (`tr_mul`).
        let k = c(1.0) - co;
        let (ux, uy, uz) = (c(b.u[0]), c(b.u[1]), c(b.u[2]));
        let (kx, ky, kz) = (k * ux, k * uy, k * uz);
        let r = M3 {
            m: [
                [co + kx * ux, kx * uy - s * uz, kx * uz + s * uy],
                [kx * uy + s * uz, co + ky * uy, ky * uz - s * ux],
                [kx * uz - s * uy, ky * uz + s * ux, co + kz * uz],
            ],
        };
        let t = M3::splat(&b.tree_e);
        for (i, row) in x.e.m.iter_mut().enumerate() {
            for (j, e) in row.iter_mut().enumerate() {
                *e = r.col(i).dot_x(&t.col(j));
            }
        }
        return;
    }
    if b.shape != Shape::Full {
        x.e.m[0][0] = co;
        x.e.m[0][1] = s;
        return;
    }
    // E = E_J E_tree: only two rows of E_tree mix.
    let t = &b.tree_e;
    let (cs, sn) = (co, s);
    x.e.m = match b.axis {
        0 => [
            keep(&t[0]),
            mix(cs, sn, &t[1], &t[2], true),
            mix(cs, sn, &t[2], &t[1], false),
        ],
        1 => [
            mix(cs, sn, &t[0], &t[2], false),
            keep(&t[1]),
            mix_sc(cs, sn, &t[0], &t[2]),
        ],
        _ => [
            mix(cs, sn, &t[0], &t[1], true),
            mix(cs, sn, &t[1], &t[0], false),
            keep(&t[2]),
        ],
    };
}

// No closures in the lane code: a closure is its own function, which neither inherits
// `#[inline(always)]` nor the kernels' `#[target_feature]`, so LLVM may leave it out of line
// with every lane operation in it a call (measured: 3× slower lane RNEA on HOAP-3).

/// The row `c p ± s q` of constant rows p, q.
#[inline(always)]
pub(super) fn mix<L: Lane>(c: L, s: L, p: &[f64; 3], q: &[f64; 3], plus: bool) -> [L; 3] {
    let (c0, c1, c2) = (L::splat(p[0]), L::splat(p[1]), L::splat(p[2]));
    let (s0, s1, s2) = (L::splat(q[0]), L::splat(q[1]), L::splat(q[2]));
    if plus {
        [c * c0 + s * s0, c * c1 + s * s1, c * c2 + s * s2]
    } else {
        [c * c0 - s * s0, c * c1 - s * s1, c * c2 - s * s2]
    }
}

/// The row `s p + c q` of constant rows p, q (the order of the scalar Y-axis row).
#[inline(always)]
pub(super) fn mix_sc<L: Lane>(c: L, s: L, p: &[f64; 3], q: &[f64; 3]) -> [L; 3] {
    [
        s * L::splat(p[0]) + c * L::splat(q[0]),
        s * L::splat(p[1]) + c * L::splat(q[1]),
        s * L::splat(p[2]) + c * L::splat(q[2]),
    ]
}

/// A constant row.
#[inline(always)]
pub(super) fn keep<L: Lane>(p: &[f64; 3]) -> [L; 3] {
    [L::splat(p[0]), L::splat(p[1]), L::splat(p[2])]
}

/// The part of a spatial vector a joint acts on: angular (revolute) or linear (prismatic).
#[inline(always)]
pub(super) fn part<'a, L>(b: &BodyK, m: &'a S6<L>) -> &'a V3<L> {
    if b.revolute {
        &m.ang
    } else {
        &m.lin
    }
}

#[inline(always)]
pub(super) fn part_mut<'a, L>(b: &BodyK, m: &'a mut S6<L>) -> &'a mut V3<L> {
    if b.revolute {
        &mut m.ang
    } else {
        &mut m.lin
    }
}

// The joint helpers take `X`: exact (`true`: the scalar operations in the scalar order, no FMA;
// see `algebra.rs`) or fused (`false`: FMAs, a few ulps off). The bit-exact kernels use `true`;
// the bias forces of the CRBA forward dynamics, whose result is not bit-exact anyway, `false`.

/// `m += S s` (the scalar `m + joint.motion(s)`: for an aligned axis the other components
/// add exact zeros, and `±s` is exact, so the fused form is the exact one).
#[inline(always)]
pub(super) fn add_motion<L: Lane, const X: bool>(b: &BodyK, m: &mut S6<L>, s: L) {
    let p = part_mut(b, m);
    if b.axis == GENERAL {
        *p = if X {
            *p + V3::splat(&b.u).scale(s)
        } else {
            p.add_scaled(&V3::splat(&b.u), s)
        };
    } else {
        let e = p.get_mut(b.axis);
        *e += L::splat(b.sign) * s;
    }
}

/// `S s`.
#[inline(always)]
pub(super) fn motion<L: Lane>(b: &BodyK, s: L) -> S6<L> {
    let mut m = S6::zero();
    add_motion::<L, true>(b, &mut m, s);
    m
}

/// `Sᵀ f`.
#[inline(always)]
pub(super) fn project<L: Lane, const X: bool>(b: &BodyK, f: &S6<L>) -> L {
    let p = part(b, f);
    if b.axis == GENERAL {
        if X {
            V3::splat(&b.u).dot_x(p)
        } else {
            p.dot(&V3::splat(&b.u))
        }
    } else if b.sign > 0.0 {
        p.get(b.axis)
    } else {
        -p.get(b.axis)
    }
}

/// `a b + c`: two roundings (exact, `X`) or one (fused).
#[inline(always)]
pub(super) fn mac<L: Lane, const X: bool>(a: L, b: L, c: L) -> L {
    if X {
        c + a * b
    } else {
        a.mul_add(b, c)
    }
}

/// `c − a b`: two roundings (exact, `X`) or one (fused).
#[inline(always)]
pub(super) fn nmac<L: Lane, const X: bool>(a: L, b: L, c: L) -> L {
    if X {
        c - a * b
    } else {
        a.neg_mul_add(b, c)
    }
}

/// `acc += w × (e_k t)` (the scalar cross product with `u t`, whose other products are exact
/// zeros).
#[inline(always)]
pub(super) fn add_cross_axis<L: Lane, const X: bool>(acc: &mut V3<L>, w: &V3<L>, k: usize, t: L) {
    match k {
        0 => {
            acc.y = mac::<L, X>(w.z, t, acc.y);
            acc.z = nmac::<L, X>(w.y, t, acc.z);
        }
        1 => {
            acc.x = nmac::<L, X>(w.z, t, acc.x);
            acc.z = mac::<L, X>(w.x, t, acc.z);
        }
        _ => {
            acc.x = mac::<L, X>(w.y, t, acc.x);
            acc.y = nmac::<L, X>(w.x, t, acc.y);
        }
    }
}

/// `acc += v × S s` (see [`crate::Joint::cross_motion`]).
#[inline(always)]
pub(super) fn add_joint_cross<L: Lane, const X: bool>(b: &BodyK, acc: &mut S6<L>, v: &S6<L>, s: L) {
    if b.axis == GENERAL {
        let us = V3::splat(&b.u).scale(s);
        if X {
            if b.revolute {
                acc.ang += v.ang.cross_x(&us);
                acc.lin += v.lin.cross_x(&us);
            } else {
                acc.lin += v.ang.cross_x(&us);
            }
        } else if b.revolute {
            acc.ang = acc.ang.add_cross(&v.ang, &us);
            acc.lin = acc.lin.add_cross(&v.lin, &us);
        } else {
            acc.lin = acc.lin.add_cross(&v.ang, &us);
        }
    } else {
        let t = s * L::splat(b.sign);
        if b.revolute {
            add_cross_axis::<L, X>(&mut acc.ang, &v.ang, b.axis, t);
            add_cross_axis::<L, X>(&mut acc.lin, &v.lin, b.axis, t);
        } else {
            add_cross_axis::<L, X>(&mut acc.lin, &v.ang, b.axis, t);
        }
    }
}

/// `I m = [Ī ω + h × v; v m − h × ω]` for the body's own (constant) inertia.
#[inline(always)]
pub(super) fn body_mul<L: Lane, const X: bool>(b: &BodyK, m: &S6<L>) -> S6<L> {
    let h = V3::splat(&b.h);
    if X {
        S6 {
            ang: cmul_x(&b.rot, &m.ang) + h.cross_x(&m.lin),
            lin: m.lin.scale(L::splat(b.mass)) - h.cross_x(&m.ang),
        }
    } else {
        S6 {
            ang: cmul(&b.rot, &m.ang).add_cross(&h, &m.lin),
            lin: m.lin.scale(L::splat(b.mass)).sub_cross(&h, &m.ang),
        }
    }
}

/// `I^A S` for an articulated inertia.
#[inline(always)]
pub(super) fn articulated_s<L: Lane>(b: &BodyK, ia: &AbL<L>) -> S6<L> {
    if b.revolute && b.axis != GENERAL {
        // I^A [σ e_k; 0] = σ [A e_k; Hᵀ e_k] (column k of A: A is not exactly symmetric).
        let k = b.axis;
        let f = S6 {
            ang: ia.a.col(k),
            lin: ia.h.row(k),
        };
        if b.sign > 0.0 {
            f
        } else {
            f.scale(L::splat(-1.0))
        }
    } else {
        ia.mul_motion(&motion(b, L::splat(1.0)))
    }
}

/// `ws.sc[i] = (sin q_i, cos q_i)` for every joint (for the CRBA and the fused RNEA).
#[inline(always)]
pub(super) fn sin_cos_all<L: Lane>(ws: &mut Lanes<L>) {
    for (sc, &q) in ws.sc.iter_mut().zip(&ws.q) {
        *sc = sin_cos(q);
    }
}
