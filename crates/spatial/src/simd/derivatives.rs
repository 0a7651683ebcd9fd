//! The lane derivatives of the dynamics: [`crate::rnea_derivatives`] and
//! [`crate::aba_derivatives`] over one group of samples of a fixed-base model (the equations,
//! frames and notation are those of `algorithms/rnea_derivatives.rs` and
//! `algorithms/aba_derivatives.rs`).
//!
//! Everything is in world coordinates, as in the per-call files. The world poses and motion
//! subspaces are those of the lane CRBA's first pass (`ws.pose`, `ws.sw`, canonical body frames:
//! a subspace in world coordinates does not depend on the body frame it came from); each body's
//! world inertia is its canonical inertia carried by that pose. Then, per body, the forward
//! pass of the per-call file (`vᵢ`, `aᵢ`, `fᵢ`, `Ψ̇ᵢ`, `Ψ̈ᵢ`, `Σᵢ`, `pᵢ`, `Iᵢ`) and its backward
//! pass over the pairs (i, ancestor j) into `∂τ/∂q`, `∂τ/∂q̇`. H is the lane CRBA's.
//!
//! For the ABA derivatives, q̈ comes from the lane CRBA forward dynamics (fused RNEA bias, CRBA,
//! LᵀDL in the compact storage), then the Takahashi recursion on those factors gives H⁻¹ and
//! the products `−H⁻¹ ∂τ/∂q`, `−H⁻¹ ∂τ/∂q̇` run over the structural non-zeros of ∂τ (the rows
//! k of column c with k = c, an ancestor or a descendant of c).
//!
//! The arithmetic is fused (FMAs, other summation orders): the results agree with the per-call
//! functions to rounding (`tests/simd.rs` states the tolerances), not bit for bit.
use super::algebra::{Form, InL, Shape, M3, S3, S6, V3, XL};
use super::data::Lanes;
use super::model::{BodyK, ModelK, NONE};
use crate::real::lane::Lane;
use alloc::vec;
use alloc::vec::Vec;

/// The buffers of the lane derivatives, made when a group of a derivative kernel first runs on a
/// workspace (the other kernels do not need them).
pub(crate) struct DerivLanes<L> {
    psi_d: Vec<S6<L>>,
    psi_dd: Vec<S6<L>>,
    /// The world inertias, then (backward pass) the composite ones.
    ic: Vec<InL<L>>,
    sigma: Vec<S3<L>>,
    p: Vec<S6<L>>,
    /// `∂τ/∂q`, `∂τ/∂q̇` (ABA derivatives): two n × n row-major blocks.
    dtau: Vec<L>,
    /// The group's output: three n × n row-major blocks (`3 n²` lanes), entries outside the
    /// pattern zero from the start and never written.
    pub(super) out: Vec<L>,
    /// For every column c, the rows k where `∂τ_kc` can be non-zero: `nz[nz_off[c]..nz_off[c + 1]]`.
    nz: Vec<usize>,
    nz_off: Vec<usize>,
}

impl<L: Lane> DerivLanes<L> {
    pub(super) fn new(k: &ModelK) -> Self {
        let n = k.dof();
        // Column c: c, its ancestors and its descendants (row k of the compact H lists k and
        // its ancestors).
        let mut cols: Vec<Vec<usize>> = vec![Vec::new(); n];
        for (i, b) in k.bodies.iter().enumerate() {
            for &j in &k.col[b.row..b.row + b.depth] {
                cols[j].push(i);
                if j != i {
                    cols[i].push(j);
                }
            }
        }
        let mut nz = Vec::new();
        let mut nz_off = vec![0];
        for mut c in cols {
            c.sort_unstable();
            nz.extend_from_slice(&c);
            nz_off.push(nz.len());
        }
        use super::data::zeroed;
        DerivLanes {
            psi_d: vec![zeroed(); n],
            psi_dd: vec![zeroed(); n],
            ic: vec![zeroed(); n],
            sigma: vec![zeroed(); n],
            p: vec![zeroed(); n],
            dtau: vec![zeroed(); 2 * n * n],
            out: vec![zeroed(); 3 * n * n],
            nz,
            nz_off,
        }
    }
}

/// `m × n` (motion cross product).
#[inline(always)]
fn cross_motion<L: Lane>(m: &S6<L>, n: &S6<L>) -> S6<L> {
    S6 {
        ang: m.ang.cross(&n.ang),
        lin: m.ang.cross(&n.lin).add_cross(&m.lin, &n.ang),
    }
}

/// `acc + a·b`, fused.
#[inline(always)]
fn dot3_add<L: Lane>(a: &V3<L>, b: &V3<L>, acc: L) -> L {
    a.z.mul_add(b.z, a.y.mul_add(b.y, a.x.mul_add(b.x, acc)))
}

/// `m + n s`, fused.
#[inline(always)]
fn add_scaled<L: Lane>(m: &S6<L>, n: &S6<L>, s: L) -> S6<L> {
    S6 {
        ang: m.ang.add_scaled(&n.ang, s),
        lin: m.lin.add_scaled(&n.lin, s),
    }
}

/// A body's canonical inertia in world coordinates (moments about the world origin), for its
/// canonical frame's world pose (axes `c`, origin `p`): `Xᵀ I X` with `X = rot(Rᵀ) xlt(p)`.
#[inline(always)]
fn world_inertia<L: Lane>(b: &BodyK, pose: &super::algebra::PoseL<L>) -> InL<L> {
    let x = XL {
        e: M3::from_rows(pose.c),
        r: pose.p,
    };
    let full = Form {
        rot: Shape::Full,
        r0: false,
    };
    InL::splat(b.mass, &b.h, &b.rot).transform_to_parent(full, &x)
}

/// `Σ = [w]× Ī + ([w]× Ī)ᵀ − (u hᵀ + h uᵀ) + 2 (u·h) 1` of a world inertia and velocity
/// `[w; u]` (the symmetric block of B, see the per-call file).
#[inline(always)]
fn b_sigma<L: Lane>(ine: &InL<L>, v: &S6<L>) -> S3<L> {
    let (w, u, h) = (&v.ang, &v.lin, &ine.h);
    // Column j of [w]× Ī is w × (row j of the symmetric Ī).
    let c = [
        w.cross(&ine.i.row(0)),
        w.cross(&ine.i.row(1)),
        w.cross(&ine.i.row(2)),
    ];
    let d = u.dot(h);
    let d = d + d;
    // s_ij = c_j[i] + c_i[j] − (u_i h_j + h_i u_j).
    #[inline(always)]
    fn e<L: Lane>(c: &[V3<L>; 3], u: &V3<L>, h: &V3<L>, i: usize, j: usize) -> L {
        let t = u.get(i).mul_add(h.get(j), h.get(i) * u.get(j));
        c[j].get(i) + c[i].get(j) - t
    }
    S3 {
        xx: e(&c, u, h, 0, 0) + d,
        xy: e(&c, u, h, 0, 1),
        xz: e(&c, u, h, 0, 2),
        yy: e(&c, u, h, 1, 1) + d,
        yz: e(&c, u, h, 1, 2),
        zz: e(&c, u, h, 2, 2) + d,
    }
}

/// `B^C m = [Σ m_ω − p_n × m_ω; −2 p_f × m_ω]`.
#[inline(always)]
fn b_mul<L: Lane>(sigma: &S3<L>, p: &S6<L>, m: &S6<L>) -> S6<L> {
    let w = &m.ang;
    S6 {
        ang: sigma.mul_vec(w).sub_cross(&p.ang, w),
        lin: p.lin.cross(w).scale(L::splat(-2.0)),
    }
}

/// The angular part of `B^Cᵀ m`: `Σ m_ω + p_n × m_ω + 2 p_f × m_v`.
#[inline(always)]
fn bt_mul<L: Lane>(sigma: &S3<L>, p: &S6<L>, m: &S6<L>) -> V3<L> {
    let t = sigma.mul_vec(&m.ang).add_cross(&p.ang, &m.ang);
    t.add_scaled(&p.lin.cross(&m.lin), L::splat(2.0))
}

/// The forward and backward passes of the RNEA derivatives on the gathered `q̇` and the given
/// `q̈` (`qdd_in_tau`: `ws.tau`, else `ws.q3`), after the lane CRBA (poses and subspaces): `∂τ/∂q`
/// and `∂τ/∂q̇`, two n × n row-major blocks, into the first two blocks of `ws.deriv.out`
/// (`into_out`) or into `ws.deriv.dtau` (entries of joints on different branches are not
/// written).
#[inline(always)]
fn passes<L: Lane>(ws: &mut Lanes<L>, qdd_in_tau: bool, into_out: bool) {
    let Lanes {
        k,
        qd,
        q3,
        tau,
        v,
        a,
        f,
        pose,
        sw,
        deriv,
        ..
    } = ws;
    let d = deriv.as_mut().expect("made by `group`");
    let n = k.dof();
    let qdd = if qdd_in_tau { &tau[..n] } else { &q3[..n] };
    let (qd, v, a, f, pose, sw) = (
        &qd[..n],
        &mut v[..n],
        &mut a[..n],
        &mut f[..n],
        &pose[..n],
        &sw[..n],
    );
    let (psi_d, psi_dd, ic, sigma, p) = (
        &mut d.psi_d[..n],
        &mut d.psi_dd[..n],
        &mut d.ic[..n],
        &mut d.sigma[..n],
        &mut d.p[..n],
    );
    let g = &k.gravity;
    let a0 = S6 {
        ang: V3::zero(),
        lin: V3::splat(&[-g[0], -g[1], -g[2]]),
    };
    for (i, cb) in k.canon[..n].iter().enumerate() {
        let b = &cb.b;
        let s = sw[i];
        let (vi, ai, pd, pdd) = if b.parent == NONE {
            // v_λ = 0, a_λ = −a_g: Ψ̇ = 0, Ψ̈ = a₀ × S.
            let pdd = cross_motion(&a0, &s);
            (s.scale(qd[i]), add_scaled(&a0, &s, qdd[i]), S6::zero(), pdd)
        } else {
            let (vp, ap) = (v[b.parent], a[b.parent]);
            let pd = cross_motion(&vp, &s);
            let pdd = cross_motion(&ap, &s) + cross_motion(&vp, &pd);
            let ai = add_scaled(&add_scaled(&ap, &s, qdd[i]), &pd, qd[i]);
            (add_scaled(&vp, &s, qd[i]), ai, pd, pdd)
        };
        let ine = world_inertia(b, &pose[i]);
        let h = ine.mul_motion(&vi);
        f[i] = vi.add_cross_force(&h, &ine.mul_motion(&ai));
        v[i] = vi;
        a[i] = ai;
        psi_d[i] = pd;
        psi_dd[i] = pdd;
        sigma[i] = b_sigma(&ine, &vi);
        p[i] = h;
        ic[i] = ine;
    }
    let dst = if into_out {
        &mut d.out[..2 * n * n]
    } else {
        &mut d.dtau[..]
    };
    let (dq, dqd) = dst.split_at_mut(n * n);
    let two = L::splat(2.0);
    for (i, b) in k.bodies[..n].iter().enumerate().rev() {
        let (s, ici, sg, pi, fi) = (sw[i], ic[i], sigma[i], p[i], f[i]);
        let pf = ici.mul_motion(&s);
        let q_w = bt_mul(&sg, &pi, &s);
        let gc = s.add_cross_force(
            &fi,
            &(ici.mul_motion(&psi_dd[i]) + b_mul(&sg, &pi, &psi_d[i])),
        );
        let kc = ici.mul_motion(&psi_d[i]).scale(two) + b_mul(&sg, &pi, &s);
        let r = i * n;
        dq[r + i] = dot3_add(&q_w, &psi_d[i].ang, psi_dd[i].dot(&pf));
        dqd[r + i] = dot3_add(&q_w, &s.ang, two * psi_d[i].dot(&pf));
        for &j in &k.col[b.row + 1..b.row + b.depth] {
            let (sj, pdj) = (&sw[j], &psi_d[j]);
            dq[r + j] = dot3_add(&q_w, &pdj.ang, psi_dd[j].dot(&pf));
            dqd[r + j] = dot3_add(&q_w, &sj.ang, two * pdj.dot(&pf));
            dq[j * n + i] = sj.dot(&gc);
            dqd[j * n + i] = sj.dot(&kc);
        }
        if b.parent != NONE {
            let pp = b.parent;
            ic[pp].add_assign(&ici);
            sigma[pp].add_assign(&sg);
            p[pp] += pi;
            f[pp] += fi;
        }
    }
}

/// The lane RNEA derivatives on the gathered q, q̇, q̈: `[∂τ/∂q, ∂τ/∂q̇, H]` into
/// `ws.deriv.out`.
#[inline(always)]
pub(super) fn rnea_derivatives<L: Lane>(ws: &mut Lanes<L>) {
    super::joint::sin_cos_all(ws);
    super::crba::crba(ws);
    passes(ws, false, true);
    let n = ws.k.dof();
    let nn = n * n;
    let d = ws.deriv.as_mut().expect("made by `group`");
    let (src, h) = (&ws.dense.src[..], &ws.h[..]);
    for (o, &s) in d.out[2 * nn..3 * nn].iter_mut().zip(src) {
        *o = h[s as usize];
    }
}

/// The lane ABA derivatives on the gathered q, q̇, τ: `[∂q̈/∂q, ∂q̈/∂q̇, H⁻¹]` into
/// `ws.deriv.out`. False at a pivot not above the joint's tolerance in some lane (nothing
/// useful written).
#[inline(always)]
pub(super) fn aba_derivatives<L: Lane>(ws: &mut Lanes<L>) -> bool {
    // q̈ by the lane CRBA forward dynamics (as `Kernel::ForwardCrba`), the factors kept in `ws.h`.
    super::joint::sin_cos_all(ws);
    super::rnea::rnea::<L, false>(ws, true, false);
    for (c, t) in ws.tau.iter_mut().zip(&ws.q3) {
        *c = *t - *c;
    }
    super::crba::crba(ws);
    if !super::ltdl::ltdl_solve(ws) {
        return false;
    }
    passes(ws, true, false);
    let k = &ws.k;
    let n = k.dof();
    let nn = n * n;
    let h = &ws.h[..];
    let d = ws.deriv.as_mut().expect("made by `group`");
    let (prod, x) = d.out.split_at_mut(2 * nn);
    // H⁻¹ by the Takahashi recursion (see `algorithms/aba_derivatives.rs`), row c = column c,
    // row-major and symmetric: with L_ck at the ancestors k of c (compact row c from its
    // second entry, D_c first),
    //   X_cr = −Σ_k L_ck X_kr (r < c),   X_cc = 1/D_c − Σ_k L_ck X_ck.
    for (c, b) in k.bodies.iter().enumerate() {
        let (done, rest) = x.split_at_mut(c * n);
        let row = &mut rest[..n];
        for e in &mut row[..c] {
            *e = L::zero();
        }
        let (lrow, anc) = (
            &h[b.row + 1..b.row + b.depth],
            &k.col[b.row + 1..b.row + b.depth],
        );
        for (&l, &kk) in lrow.iter().zip(anc) {
            for (y, z) in row[..c].iter_mut().zip(&done[kk * n..kk * n + c]) {
                *y = l.neg_mul_add(*z, *y);
            }
        }
        let mut diag = L::splat(1.0) / h[b.row];
        for (&l, &kk) in lrow.iter().zip(anc) {
            diag = l.neg_mul_add(row[kk], diag);
        }
        row[c] = diag;
        for (r, &y) in row[..c].iter().enumerate() {
            done[r * n + c] = y;
        }
    }
    // −H⁻¹ ∂τ over the structural non-zeros of each column of ∂τ.
    let (dq, dqd) = d.dtau.split_at(nn);
    let (pq, pqd) = prod.split_at_mut(nn);
    for c in 0..n {
        let rows = &d.nz[d.nz_off[c]..d.nz_off[c + 1]];
        for r in 0..n {
            let xr = &x[r * n..r * n + n];
            let (mut s, mut t) = (L::zero(), L::zero());
            for &kk in rows {
                s = xr[kk].mul_add(dq[kk * n + c], s);
                t = xr[kk].mul_add(dqd[kk * n + c], t);
            }
            pq[r * n + c] = -s;
            pqd[r * n + c] = -t;
        }
    }
    true
}
