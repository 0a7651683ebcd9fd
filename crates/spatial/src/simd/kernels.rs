//! The lane algorithms — RNEA, CRBA, sparse LᵀDL with its solve, FD through CRBA + LᵀDL, and
//! ABA — over one group of `L::WIDTH` samples, and the `#[target_feature]` entry points that
//! run whole blocks of groups.
//!
//! They are the scalar algorithms of [`crate::algorithms`] (Featherstone's Tables 5.1, 6.2,
//! 6.3/6.4 and 7.1) with `f64` replaced by a lane type — the RNEA and the ABA operation by
//! operation (bit-identical lanes, see `spatial.rs`), the CRBA and LᵀDL with FMAs; the model's topology and
//! constants are read from [`ModelK`], a flat copy of what they need from the [`Model`], and are
//! the same for every lane, so every branch (joint kind, axis, parent) is uniform.
//!
//! The joint-space inertia is stored compactly: row `i` holds `H_ij` for `j = i, λ(i), λ(λ(i)),
//! …` (`depth(i)` entries), which is exactly the branch-induced sparsity pattern; the LᵀDL
//! factorisation works in place on it (row `k` from the position of ancestor `ii` on lines up
//! with row `ii` from its start, so Table 6.3's inner loop is a contiguous update).
use super::lane::Lane;
use super::spatial::{cmul, cmul_x, AbL, Form, InL, PoseL, Shape, M3, S3, S6, V3, XL};
use super::trig::sin_cos;
use super::Scalar;
use crate::algebra::{Inertia, Transform};
use crate::batch::BatchError;
use crate::model::{AxisCase, Joint, JointKind, Model};
use alloc::vec;
use alloc::vec::Vec;

/// No parent (a body attached to the root).
const NONE: usize = usize::MAX;
/// `BodyK::axis` of a joint axis that is not ±x, ±y or ±z.
const GENERAL: usize = 3;

/// The per-body constants of the lane algorithms.
#[derive(Clone, Debug)]
pub(crate) struct BodyK {
    parent: usize,
    revolute: bool,
    /// 0, 1, 2 for an axis ±x, ±y, ±z (the model's fast paths), [`GENERAL`] otherwise.
    axis: usize,
    /// ±1 for an aligned axis, 1 otherwise.
    sign: f64,
    /// The unit axis.
    u: [f64; 3],
    shape: Shape,
    /// The shape with "zero translation" (revolute joints placed at the parent's origin).
    form: Form,
    /// The placement `X_tree`: rotation rows and translation.
    tree_e: [[f64; 3]; 3],
    tree_r: [f64; 3],
    mass: f64,
    h: [f64; 3],
    rot: [[f64; 3]; 3],
    tol: f64,
    /// Offset of row i in the compact H / LᵀDL storage, and its length `depth(i)`.
    row: usize,
    depth: usize,
}

/// The kinds of placement translation `r` of the fast path (the O of `5 K + O`, see
/// [`AxisCase`]): 0, 1, 2 for `r = r_m e_m` along that axis, and these two.
const OFFSET_ZERO: usize = AxisCase::OFFSET_ZERO;
const OFFSET_GENERAL: usize = AxisCase::OFFSET_GENERAL;

/// The per-body constants of the lane CRBA: the body in its canonical frame
/// ([`crate::model::CanonicalBody`]).
#[derive(Clone, Debug)]
pub(crate) struct CanonK {
    /// The canonical joint, placement and inertia (and the body's topology, as in `bodies`).
    b: BodyK,
    /// The code of `CanonicalBody::case` ([`AxisCase`]): `5 K + O` for a revolute joint about
    /// `σ e_K` with no placement rotation and a placement translation of kind O (`OFFSET_*`, or
    /// the axis m of `r = r_m e_m`), the fast path; [`AxisCase::GENERAL`]'s otherwise.
    case: usize,
    /// σ = −1 (fast path).
    neg: bool,
    /// No children: the composite inertia is the body's own.
    leaf: bool,
    /// For the last child of a parent, the first that the CRBA's leaves-to-root pass reaches,
    /// the parent's own inertia (mass, first moment, rotational rows), which it adds its share
    /// to; `None` for the other bodies.
    first: Option<InertiaK>,
}

/// A constant rigid-body inertia (mass, first moment, rotational inertia rows).
#[derive(Clone, Debug)]
struct InertiaK {
    mass: f64,
    h: [f64; 3],
    rot: [[f64; 3]; 3],
}

/// What the lane algorithms read from a [`Model`].
#[derive(Clone, Debug)]
pub(crate) struct ModelK {
    bodies: Vec<BodyK>,
    /// The same bodies in their canonical frames (the CRBA).
    canon: Vec<CanonK>,
    gravity: [f64; 3],
    /// For every entry of the compact H, its column (the ancestor index).
    col: Vec<usize>,
    /// For every body, one past the end of its row in the compact H (`row + depth`), in a
    /// dense array for the LᵀDL's inner loop.
    row_end: Vec<usize>,
}

/// Where the dense n × n H (the mass-matrix output) takes its entries from.
#[derive(Clone, Debug, Default)]
pub(crate) struct DenseMap {
    n: usize,
    /// The largest index in `src`: the compact H's extra lane, which stays zero.
    zero: usize,
    /// For every entry of the dense H (row-major), its index in the compact H, or the index of
    /// the compact H's last lane, which stays zero, outside the pattern.
    src: Vec<u32>,
    /// For every block of 4 consecutive dense entries, whether all are outside the pattern.
    zero4: Vec<bool>,
}

impl DenseMap {
    fn new(k: &ModelK) -> DenseMap {
        let n = k.dof();
        let zero = u32::try_from(k.col.len()).expect("compact H fits u32 indices");
        let mut src = vec![zero; n * n];
        for (i, b) in k.bodies.iter().enumerate() {
            for t in 0..b.depth {
                let j = k.col[b.row + t];
                src[i * n + j] = (b.row + t) as u32;
                src[j * n + i] = (b.row + t) as u32;
            }
        }
        let zero4 = src
            .chunks_exact(4)
            .map(|c| c.iter().all(|&e| e == zero))
            .collect();
        DenseMap {
            n,
            zero: zero as usize,
            src,
            zero4,
        }
    }
}

fn rows(m: &nalgebra::Matrix3<f64>) -> [[f64; 3]; 3] {
    [
        [m.m11, m.m12, m.m13],
        [m.m21, m.m22, m.m23],
        [m.m31, m.m32, m.m33],
    ]
}

impl BodyK {
    /// Body `i` of `model` with this joint, placement and inertia (its own or the canonical
    /// ones) and its row `row..row + depth` of the compact H.
    fn new(
        model: &Model,
        i: usize,
        (joint, placement, inertia): (&Joint, &Transform, &Inertia),
        row: usize,
        depth: usize,
    ) -> BodyK {
        let u = joint.axis();
        // The same test as the joint's own fast-path detection.
        let (axis, sign) = match (u.x, u.y, u.z) {
            (x, y, z) if y == 0.0 && z == 0.0 && x.abs() == 1.0 => (0, x),
            (x, y, z) if x == 0.0 && z == 0.0 && y.abs() == 1.0 => (1, y),
            (x, y, z) if x == 0.0 && y == 0.0 && z.abs() == 1.0 => (2, z),
            _ => (GENERAL, 1.0),
        };
        let revolute = joint.kind() == JointKind::Revolute;
        let plain = placement.rotation == nalgebra::Matrix3::identity();
        let shape = match (revolute, plain, axis) {
            (true, true, 0) => Shape::X,
            (true, true, 1) => Shape::Y,
            (true, true, 2) => Shape::Z,
            (false, true, _) => Shape::Identity,
            _ => Shape::Full,
        };
        let t = &placement.translation;
        let h = &inertia.first_moment;
        BodyK {
            parent: model.parents[i],
            revolute,
            axis,
            sign,
            u: [u.x, u.y, u.z],
            shape,
            form: Form {
                rot: shape,
                r0: revolute && *t == nalgebra::Vector3::zeros(),
            },
            tree_e: rows(&placement.rotation),
            tree_r: [t.x, t.y, t.z],
            mass: inertia.mass,
            h: [h.x, h.y, h.z],
            rot: rows(&inertia.rotational),
            tol: model.pivot_tolerance(i),
            row,
            depth,
        }
    }
}

impl ModelK {
    pub(crate) fn new(model: &Model) -> ModelK {
        let n = model.dof();
        let mut bodies = Vec::with_capacity(n);
        let mut canon = Vec::with_capacity(n);
        let mut col = Vec::new();
        for (i, (b, c)) in model.bodies.iter().zip(&model.canonical).enumerate() {
            // Row i: i, then its ancestors nearest first (`Model::ancestors`).
            let row = col.len();
            col.push(i);
            let anc = &model.ancestors[model.ancestor_offset[i]..model.ancestor_offset[i + 1]];
            col.extend_from_slice(anc);
            let depth = col.len() - row;
            debug_assert_eq!(depth, model.depth(i));
            bodies.push(BodyK::new(
                model,
                i,
                (&b.joint, &b.placement, &b.inertia),
                row,
                depth,
            ));
            let cb = BodyK::new(model, i, (&c.joint, &c.placement, &c.inertia), row, depth);
            // The lane fast path is the scalar one (`CanonicalBody::case`).
            debug_assert_eq!(
                c.case.axis().is_some(),
                matches!(cb.shape, Shape::X | Shape::Y | Shape::Z)
            );
            let (case, neg) = (c.case.0, c.case.axis().is_some() && c.sigma < 0.0);
            canon.push(CanonK {
                b: cb,
                case,
                neg,
                leaf: true,
                first: None,
            });
        }
        // Children come after their parent: the last one to claim a parent is its last child.
        for i in (0..n).rev() {
            if let Some(p) = model.parent(i) {
                if canon[p].leaf {
                    canon[p].leaf = false;
                    let bp = &canon[p].b;
                    canon[i].first = Some(InertiaK {
                        mass: bp.mass,
                        h: bp.h,
                        rot: bp.rot,
                    });
                }
            }
        }
        let g = model.gravity;
        let row_end = bodies.iter().map(|b| b.row + b.depth).collect();
        ModelK {
            bodies,
            canon,
            gravity: [g.x, g.y, g.z],
            col,
            row_end,
        }
    }

    fn dof(&self) -> usize {
        self.bodies.len()
    }
}

/// Which batch function a block computes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Kernel {
    /// τ = ID(q, q̇, q̈); inputs q, q̇, q̈.
    Rnea,
    /// C(q, q̇); inputs q, q̇.
    NonlinearEffects,
    /// G(q); input q.
    Gravity,
    /// H(q), n × n row-major; input q.
    MassMatrix,
    /// q̈ by the ABA; inputs q, q̇, τ.
    ForwardAba,
    /// q̈ by CRBA + LᵀDL; inputs q, q̇, τ.
    ForwardCrba,
}

/// The lane workspace (the lane [`crate::Data`]) of one rayon task.
pub(crate) struct Lanes<L> {
    k: ModelK,
    /// Gathered inputs: q, q̇, and q̈ or τ.
    q: Vec<L>,
    qd: Vec<L>,
    q3: Vec<L>,
    /// `(sin q, cos q)` of every joint (see `sin_cos_all`).
    sc: Vec<(L, L)>,
    x: Vec<XL<L>>,
    v: Vec<S6<L>>,
    a: Vec<S6<L>>,
    f: Vec<S6<L>>,
    tau: Vec<L>,
    h: Vec<L>,
    /// Where the dense mass-matrix output takes its entries from.
    dense: DenseMap,
    comp: Vec<InL<L>>,
    /// The CRBA's world poses of the canonical body frames and world motion subspaces.
    pose: Vec<PoseL<L>>,
    sw: Vec<S6<L>>,
    art: Vec<AbL<L>>,
    pa: Vec<S6<L>>,
    c: Vec<S6<L>>,
    uf: Vec<S6<L>>,
    d: Vec<L>,
    u: Vec<L>,
}

/// An all-zero value of a plain aggregate of lanes.
fn zeroed<T: Copy>() -> T {
    // SAFETY: only used for the lane types and aggregates of them (structs and arrays of
    // `__m256d`), for which all-zero bits are the value 0.0 in every lane.
    unsafe { core::mem::zeroed() }
}

impl<L: Lane> Lanes<L> {
    pub(crate) fn new(model: &Model) -> Self {
        let k = ModelK::new(model);
        let dense = DenseMap::new(&k);
        let n = k.dof();
        let nh = k.col.len();
        Lanes {
            k,
            q: vec![zeroed(); n],
            qd: vec![zeroed(); n],
            q3: vec![zeroed(); n],
            sc: vec![zeroed(); n],
            x: vec![zeroed(); n],
            v: vec![zeroed(); n],
            a: vec![zeroed(); n],
            f: vec![zeroed(); n],
            tau: vec![zeroed(); n],
            // One more lane, always zero: the dense H's entries outside the pattern.
            h: vec![zeroed(); nh + 1],
            dense,
            comp: vec![zeroed(); n],
            pose: vec![zeroed(); n],
            sw: vec![zeroed(); n],
            art: vec![zeroed(); n],
            pa: vec![zeroed(); n],
            c: vec![zeroed(); n],
            uf: vec![zeroed(); n],
            d: vec![zeroed(); n],
            u: vec![zeroed(); n],
        }
    }
}

// ------------------------------------------------------------------ joint helpers

/// `X_J(q) X_tree` into `x`: [`crate::Joint::transform_sin_cos`] operation by operation (with
/// the sin/cos of [`super::trig`], which the scalar path shares), so every entry is the scalar
/// one. The plane-rotation shapes keep only `(cos, ±sin)`: the other entries of the scalar `E`
/// are exact zeros and ones.
#[inline(always)]
fn joint_transform<L: Lane>(b: &BodyK, q: L, x: &mut XL<L>) {
    joint_transform_with(b, q, None, x);
}

/// [`joint_transform`] with `(sin q, cos q)` given, or computed (`None`) if the joint is
/// revolute.
#[inline(always)]
fn joint_transform_with<L: Lane>(b: &BodyK, q: L, sc: Option<(L, L)>, x: &mut XL<L>) {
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
fn mix<L: Lane>(c: L, s: L, p: &[f64; 3], q: &[f64; 3], plus: bool) -> [L; 3] {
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
fn mix_sc<L: Lane>(c: L, s: L, p: &[f64; 3], q: &[f64; 3]) -> [L; 3] {
    [
        s * L::splat(p[0]) + c * L::splat(q[0]),
        s * L::splat(p[1]) + c * L::splat(q[1]),
        s * L::splat(p[2]) + c * L::splat(q[2]),
    ]
}

/// A constant row.
#[inline(always)]
fn keep<L: Lane>(p: &[f64; 3]) -> [L; 3] {
    [L::splat(p[0]), L::splat(p[1]), L::splat(p[2])]
}

/// The part of a spatial vector a joint acts on: angular (revolute) or linear (prismatic).
#[inline(always)]
fn part<'a, L>(b: &BodyK, m: &'a S6<L>) -> &'a V3<L> {
    if b.revolute {
        &m.ang
    } else {
        &m.lin
    }
}

#[inline(always)]
fn part_mut<'a, L>(b: &BodyK, m: &'a mut S6<L>) -> &'a mut V3<L> {
    if b.revolute {
        &mut m.ang
    } else {
        &mut m.lin
    }
}

// The joint helpers take `X`: exact (`true`: the scalar operations in the scalar order, no FMA;
// see `spatial.rs`) or fused (`false`: FMAs, a few ulps off). The bit-exact kernels use `true`;
// the bias forces of the CRBA forward dynamics, whose result is not bit-exact anyway, `false`.

/// `m += S s` (the scalar `m + joint.motion(s)`: for an aligned axis the other components
/// add exact zeros, and `±s` is exact, so the fused form is the exact one).
#[inline(always)]
fn add_motion<L: Lane, const X: bool>(b: &BodyK, m: &mut S6<L>, s: L) {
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
fn motion<L: Lane>(b: &BodyK, s: L) -> S6<L> {
    let mut m = S6::zero();
    add_motion::<L, true>(b, &mut m, s);
    m
}

/// `Sᵀ f`.
#[inline(always)]
fn project<L: Lane, const X: bool>(b: &BodyK, f: &S6<L>) -> L {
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
fn mac<L: Lane, const X: bool>(a: L, b: L, c: L) -> L {
    if X {
        c + a * b
    } else {
        a.mul_add(b, c)
    }
}

/// `c − a b`: two roundings (exact, `X`) or one (fused).
#[inline(always)]
fn nmac<L: Lane, const X: bool>(a: L, b: L, c: L) -> L {
    if X {
        c - a * b
    } else {
        a.neg_mul_add(b, c)
    }
}

/// `acc += w × (e_k t)` (the scalar cross product with `u t`, whose other products are exact
/// zeros).
#[inline(always)]
fn add_cross_axis<L: Lane, const X: bool>(acc: &mut V3<L>, w: &V3<L>, k: usize, t: L) {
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
fn add_joint_cross<L: Lane, const X: bool>(b: &BodyK, acc: &mut S6<L>, v: &S6<L>, s: L) {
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
fn body_mul<L: Lane, const X: bool>(b: &BodyK, m: &S6<L>) -> S6<L> {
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
fn articulated_s<L: Lane>(b: &BodyK, ia: &AbL<L>) -> S6<L> {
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

// ------------------------------------------------------------------ algorithms

/// RNEA (Table 5.1) on the gathered `q`, `q̇` (if `with_qd`), `q̈` (if `with_qdd`), with
/// gravity; τ into `ws.tau`, transforms into `ws.x`. Exact (`X`: bit for bit the scalar
/// [`crate::rnea`]) or fused.
#[inline(always)]
fn rnea<L: Lane, const X: bool>(ws: &mut Lanes<L>, with_qd: bool, with_qdd: bool) {
    // x m, exact or fused.
    #[inline(always)]
    fn apply<L: Lane, const X: bool>(x: &XL<L>, sh: Form, m: &S6<L>) -> S6<L> {
        if X {
            x.apply_motion_x(sh, m)
        } else {
            x.apply_motion(sh, m)
        }
    }
    let k = &ws.k;
    let n = k.dof();
    let g = &k.gravity;
    let a0 = S6 {
        ang: V3::zero(),
        lin: V3::splat(&[-g[0], -g[1], -g[2]]),
    };
    for i in 0..n {
        let b = &k.bodies[i];
        if X {
            joint_transform(b, ws.q[i], &mut ws.x[i]);
        } else {
            // The fused RNEA is the CRBA forward dynamics' bias: `sin_cos_all` has run.
            joint_transform_with(b, ws.q[i], Some(ws.sc[i]), &mut ws.x[i]);
        }
        let x = ws.x[i];
        let sh = b.form;
        let (v, a) = if b.parent != NONE {
            let p = b.parent;
            let mut a = apply::<L, X>(&x, sh, &ws.a[p]);
            if with_qdd {
                add_motion::<L, X>(b, &mut a, ws.q3[i]);
            }
            if with_qd {
                let qd = ws.qd[i];
                let mut v = apply::<L, X>(&x, sh, &ws.v[p]);
                add_motion::<L, X>(b, &mut v, qd);
                add_joint_cross::<L, X>(b, &mut a, &v, qd);
                (v, a)
            } else {
                (S6::zero(), a)
            }
        } else {
            let mut a = apply::<L, X>(&x, sh, &a0);
            if with_qdd {
                add_motion::<L, X>(b, &mut a, ws.q3[i]);
            }
            let v = if with_qd {
                motion(b, ws.qd[i])
            } else {
                S6::zero()
            };
            (v, a)
        };
        let ia = body_mul::<L, X>(b, &a);
        let f = if !with_qd {
            ia
        } else if X {
            ia + v.cross_force_x(&body_mul::<L, X>(b, &v))
        } else {
            v.add_cross_force(&body_mul::<L, X>(b, &v), &ia)
        };
        ws.v[i] = v;
        ws.a[i] = a;
        ws.f[i] = f;
    }
    for i in (0..n).rev() {
        let b = &k.bodies[i];
        let f = ws.f[i];
        ws.tau[i] = project::<L, X>(b, &f);
        if b.parent != NONE {
            let fp = if X {
                ws.x[i].transpose_apply_force_x(b.form, &f)
            } else {
                ws.x[i].transpose_apply_force(b.form, &f)
            };
            ws.f[b.parent] += fp;
        }
    }
}

/// Calls the instance `$f::<L, K, A, B, O>` of a fast-path [`CanonK::case`] `5 K + O`, or
/// evaluates `$general` for [`AxisCase::GENERAL`]. The turned plane `(A, B)` is cyclic after K, as
/// in the scalar CRBA's `by_axis!`.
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
fn neg3<L: Lane>(v: &V3<L>) -> V3<L> {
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
fn pose_axis<L: Lane, const K: usize, const A: usize, const B: usize, const O: usize>(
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
fn pose_general<L: Lane>(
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
fn force_axis<L: Lane, const K: usize, const A: usize, const B: usize>(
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
fn force_general<L: Lane>(b: &BodyK, ic: &InL<L>, pose: &PoseL<L>) -> S6<L> {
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
fn up_axis<L: Lane, const K: usize, const A: usize, const B: usize, const O: usize>(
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
fn add_up<L: Lane>(cb: &CanonK, up: &InL<L>, dst: &mut InL<L>) {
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
fn shift_general<L: Lane>(i: &mut InL<L>, r: &[f64; 3]) {
    let r = V3::splat(r);
    let w = i.h.add_scaled(&r, i.m * L::splat(0.5));
    let d = r.dot(&w);
    let d = d + d;
    #[inline(always)]
    fn sym<L: Lane>(a: L, wi: L, rj: L, ri: L, wj: L) -> L {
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

/// `ws.sc[i] = (sin q_i, cos q_i)` for every joint (for the CRBA and the fused RNEA).
#[inline(always)]
fn sin_cos_all<L: Lane>(ws: &mut Lanes<L>) {
    for (sc, &q) in ws.sc.iter_mut().zip(&ws.q) {
        *sc = sin_cos(q);
    }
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
fn crba<L: Lane>(ws: &mut Lanes<L>) {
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
fn h_row<L: Lane>(f: &S6<L>, hrow: &mut [L], crow: &[usize], sw: &[S6<L>]) {
    for (hij, &j) in hrow.iter_mut().zip(crow) {
        *hij = sw[j].dot(f);
    }
}

/// Pass 2 of the CRBA for a fast-path body: its composite inertia `ic` (complete) to the
/// parent's (`dst`), then `F = I^c S` and row i of H. (In this order, so that the row loop
/// ends the case's code and `F` lives only for it.)
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn inward_axis<L: Lane, const K: usize, const A: usize, const B: usize, const O: usize>(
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
fn inward_general<L: Lane>(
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

/// LᵀDL (Table 6.3) of the compact `ws.h` in place, fused with the first half of the solve
/// (Table 6.4) of `H x = b` for `x = ws.tau` (b on entry): `Lᵀ y = b` runs over k in the same
/// descending order as the factorisation, so it is done row by row as soon as row k of L is
/// known (the same operations in the same order as a separate pass). Then `x = D⁻¹ y` and
/// `L x = …` finish the solve. False at a pivot not above the joint's tolerance in some lane.
///
/// Row k from the position of its ancestor ii on is the list of `L_kj` for `j = ii, λ(ii), …`,
/// which lines up with row ii from its start, so `L_ii,j −= a L_kj` is a zip of two slices.
#[inline(always)]
fn ltdl_solve<L: Lane>(ws: &mut Lanes<L>) -> bool {
    let k = &ws.k;
    let h = &mut ws.h[..];
    let x = &mut ws.tau[..k.dof()];
    for (kk, b) in k.bodies.iter().enumerate().rev() {
        // Ancestors have smaller indices, so their rows come before row k.
        let (lo, hi) = h.split_at_mut(b.row);
        let row_k = &mut hi[..b.depth];
        let d = row_k[0];
        if !d.all_gt(b.tol) {
            return false;
        }
        let inv_d = L::splat(1.0) / d;
        let xk = x[kk];
        let ancestors = &k.col[b.row + 1..b.row + b.depth];
        for (t, &ii) in (1..b.depth).zip(ancestors) {
            let a = row_k[t] * inv_d;
            // Row ii has depth(ii) = depth(k) − t entries and ends at row_end(ii).
            let end = k.row_end[ii];
            let row_i = &mut lo[end - (b.depth - t)..end];
            for (x, y) in row_i.iter_mut().zip(&row_k[t..]) {
                *x = a.neg_mul_add(*y, *x);
            }
            row_k[t] = a;
            // Lᵀ y = b: y_ii −= L_k,ii y_k.
            x[ii] = a.neg_mul_add(xk, x[ii]);
        }
    }
    let h = &ws.h[..];
    for (xk, b) in x.iter_mut().zip(&k.bodies) {
        *xk = *xk / h[b.row];
    }
    for (kk, b) in k.bodies.iter().enumerate() {
        let mut acc = x[kk];
        let row = &h[b.row + 1..b.row + b.depth];
        for (l, &ii) in row.iter().zip(&k.col[b.row + 1..b.row + b.depth]) {
            acc = l.neg_mul_add(x[ii], acc);
        }
        x[kk] = acc;
    }
    true
}

/// ABA (Table 7.1) on q, q̇, τ = `ws.q3`; q̈ into `ws.tau`. False at a singular pivot in some
/// lane.
#[inline(always)]
fn aba<L: Lane>(ws: &mut Lanes<L>) -> bool {
    let k = &ws.k;
    let n = k.dof();
    for i in 0..n {
        let b = &k.bodies[i];
        joint_transform(b, ws.q[i], &mut ws.x[i]);
        let qd = ws.qd[i];
        let (v, c) = if b.parent != NONE {
            let mut v = ws.x[i].apply_motion_x(b.form, &ws.v[b.parent]);
            add_motion::<L, true>(b, &mut v, qd);
            let mut c = S6::zero();
            add_joint_cross::<L, true>(b, &mut c, &v, qd);
            (v, c)
        } else {
            (motion(b, qd), S6::zero())
        };
        ws.v[i] = v;
        ws.c[i] = c;
        ws.pa[i] = v.cross_force_x(&body_mul::<L, true>(b, &v));
        let hz: V3<L> = V3::splat(&b.h);
        let z = L::zero();
        let m = L::splat(b.mass);
        ws.art[i] = AbL {
            a: M3::splat(&b.rot),
            h: M3 {
                m: [[z, -hz.z, hz.y], [hz.z, z, -hz.x], [-hz.y, hz.x, z]],
            },
            m: M3 {
                m: [[m, z, z], [z, m, z], [z, z, m]],
            },
        };
    }
    for i in (0..n).rev() {
        let b = &k.bodies[i];
        let ia = ws.art[i];
        let uf = articulated_s(b, &ia);
        let d = project::<L, true>(b, &uf);
        if !d.all_gt(b.tol) {
            return false;
        }
        let u = ws.q3[i] - project::<L, true>(b, &ws.pa[i]);
        ws.uf[i] = uf;
        ws.d[i] = d;
        ws.u[i] = u;
        if b.parent != NONE {
            let inv_d = L::splat(1.0) / d;
            let mut ia = ia;
            ia.sub_outer(&uf, inv_d);
            let pa = (ws.pa[i] + ia.mul_motion(&ws.c[i])).add_scaled_x(&uf, u * inv_d);
            let x = &ws.x[i];
            let ip = ia.transform_to_parent(b.form, x);
            ws.art[b.parent].add_assign(&ip);
            let pp = x.transpose_apply_force_x(b.form, &pa);
            ws.pa[b.parent] += pp;
        }
    }
    let g = &k.gravity;
    let a0 = S6 {
        ang: V3::zero(),
        lin: V3::splat(&[-g[0], -g[1], -g[2]]),
    };
    for i in 0..n {
        let b = &k.bodies[i];
        let ap = if b.parent != NONE { ws.a[b.parent] } else { a0 };
        let a = ws.x[i].apply_motion_x(b.form, &ap) + ws.c[i];
        let qdd = (ws.u[i] - a.dot_x(&ws.uf[i])) / ws.d[i];
        ws.tau[i] = qdd;
        let mut a = a;
        add_motion::<L, true>(b, &mut a, qdd);
        ws.a[i] = a;
    }
    true
}

// ------------------------------------------------------------------ groups and blocks

/// `dst[i] = lane l of sample l's row`: gathers `n` lanes from `W` consecutive rows.
#[inline(always)]
fn gather<L: Lane>(dst: &mut [L], src: &[f64], s0: usize, n: usize) {
    let rows = &src[s0 * n..(s0 + L::WIDTH) * n];
    let blocks = dst.len() / 4;
    for c in 0..blocks {
        let v = L::load_transposed4(&rows[4 * c..], n);
        dst[4 * c..4 * c + 4].copy_from_slice(&v);
    }
    for (i, d) in dst.iter_mut().enumerate().skip(4 * blocks) {
        *d = L::strided(&rows[i..], n);
    }
}

/// The inverse of [`gather`]: `src[i]`'s lane `l` to `dst[l · n + i]`, for `W` rows of `n`.
#[inline(always)]
fn scatter<L: Lane>(src: &[L], dst: &mut [f64], n: usize) {
    let dst = &mut dst[..L::WIDTH * n];
    let blocks = src.len() / 4;
    for c in 0..blocks {
        let v = [src[4 * c], src[4 * c + 1], src[4 * c + 2], src[4 * c + 3]];
        L::store_transposed4(&v, &mut dst[4 * c..], n);
    }
    for (i, v) in src.iter().enumerate().skip(4 * blocks) {
        for l in 0..L::WIDTH {
            dst[l * n + i] = v.lane(l);
        }
    }
}

/// The dense n × n H of every lane from the compact `h` (whose last lane is zero) into the `W`
/// sample rows of `dst` (`n²` values each), 4 consecutive entries at a time: one 4 × 4
/// transpose per 4 samples, or plain zeros for the blocks outside the pattern (no dense
/// intermediate: the output is written once, in order).
#[inline(always)]
fn scatter_h<L: Lane>(map: &DenseMap, h: &[L], dst: &mut [f64]) {
    let nn = map.n * map.n;
    let dst = &mut dst[..L::WIDTH * nn];
    let full = nn / 4;
    let (src, zero4) = (&map.src[..], &map.zero4[..]);
    // Every index of `src` is at most the compact H's length, whose extra last lane is zero
    // (by construction in `DenseMap::new` and `Lanes::new`).
    assert!(h.len() > map.zero && src.len() == nn && zero4.len() == full);
    let p = dst.as_mut_ptr();
    for c in 0..full {
        // SAFETY: c < nn/4, so the writes `l · nn + 4c + j` (l < W, j < 4) are inside `dst`
        // (W · nn values); the indices of `src` are below h.len() (asserted above).
        unsafe {
            let q = p.add(4 * c);
            if *zero4.get_unchecked(c) {
                L::store_zero4_raw(q, nn);
            } else {
                let s = src.get_unchecked(4 * c..4 * c + 4);
                let v = [
                    *h.get_unchecked(s[0] as usize),
                    *h.get_unchecked(s[1] as usize),
                    *h.get_unchecked(s[2] as usize),
                    *h.get_unchecked(s[3] as usize),
                ];
                L::store_transposed4_raw(&v, q, nn);
            }
        }
    }
    for e in 4 * full..nn {
        let v = h[src[e] as usize];
        for l in 0..L::WIDTH {
            dst[l * nn + e] = v.lane(l);
        }
    }
}

/// One group of `W` samples from `s0`; `out` holds their `W` output rows. False when a pivot
/// was singular in some lane (nothing useful written).
#[inline(always)]
fn group<L: Lane>(
    ws: &mut Lanes<L>,
    kernel: Kernel,
    inputs: &[&[f64]],
    s0: usize,
    out: &mut [f64],
) -> bool {
    let n = ws.k.dof();
    gather(&mut ws.q, inputs[0], s0, n);
    if inputs.len() > 1 {
        gather(&mut ws.qd, inputs[1], s0, n);
    }
    if inputs.len() > 2 {
        gather(&mut ws.q3, inputs[2], s0, n);
    }
    match kernel {
        Kernel::Rnea => rnea::<L, true>(ws, true, true),
        Kernel::NonlinearEffects => rnea::<L, true>(ws, true, false),
        Kernel::Gravity => rnea::<L, true>(ws, false, false),
        Kernel::MassMatrix => {
            sin_cos_all(ws);
            crba(ws);
            scatter_h(&ws.dense, &ws.h, out);
            return true;
        }
        Kernel::ForwardAba => {
            if !aba(ws) {
                return false;
            }
        }
        Kernel::ForwardCrba => {
            // C fused: the CRBA's H is not the scalar one bit for bit anyway. One sin/cos pass
            // for both.
            sin_cos_all(ws);
            rnea::<L, false>(ws, true, false);
            for (c, t) in ws.tau.iter_mut().zip(&ws.q3) {
                *c = *t - *c;
            }
            crba(ws);
            if !ltdl_solve(ws) {
                return false;
            }
        }
    }
    scatter(&ws.tau, out, n);
    true
}

/// Every whole group of a block (`out` = the block's rows, `first` = the index of its first
/// sample in `inputs`); a group with a singular pivot in some lane is redone sample by sample
/// by `scalar`, which reports the first failing sample exactly as a loop of single calls would.
/// Returns the number of samples done (the rest, fewer than a group, is the caller's).
#[inline(always)]
fn run_block<L: Lane>(
    ws: &mut Lanes<L>,
    kernel: Kernel,
    inputs: &[&[f64]],
    first: usize,
    out: &mut [f64],
    n_out: usize,
    scalar: &mut Scalar<'_>,
) -> Result<usize, BatchError> {
    if n_out == 0 {
        return Ok(0);
    }
    let w = L::WIDTH;
    let groups = out.len() / n_out / w;
    for (g, rows) in out.chunks_exact_mut(w * n_out).take(groups).enumerate() {
        let s0 = first + g * w;
        if !group(ws, kernel, inputs, s0, rows) {
            for (l, row) in rows.chunks_exact_mut(n_out).enumerate() {
                scalar(s0 + l, row)?;
            }
        }
    }
    Ok(groups * w)
}

macro_rules! entry {
    ($name:ident, $lane:ty) => {
        /// [`run_block`] for this lane type, compiled for AVX2 + FMA.
        ///
        /// # Safety
        /// The CPU must support AVX2 and FMA.
        #[target_feature(enable = "avx2,fma")]
        pub(crate) unsafe fn $name(
            ws: &mut Lanes<$lane>,
            kernel: Kernel,
            inputs: &[&[f64]],
            first: usize,
            out: &mut [f64],
            n_out: usize,
            scalar: &mut Scalar<'_>,
        ) -> Result<usize, BatchError> {
            run_block(ws, kernel, inputs, first, out, n_out, scalar)
        }
    };
}

entry!(run_block_x4, super::lane::F64x4);
entry!(run_block_x8, super::lane::F64x8);
