//! The lane RNEA: [`crate::algorithms::rnea`] over one group of samples.
use super::algebra::{Form, S6, V3, XL};
use super::data::Lanes;
use super::joint::{
    add_joint_cross, add_motion, body_mul, joint_transform, joint_transform_with, motion, project,
};
use super::model::NONE;
use crate::real::lane::Lane;

/// RNEA (Table 5.1) on the gathered `q`, `q̇` (if `with_qd`), `q̈` (if `with_qdd`), with
/// gravity; τ into `ws.tau`, transforms into `ws.x`. Exact (`X`: bit for bit the scalar
/// [`crate::rnea`]) or fused.
#[inline(always)]
pub(super) fn rnea<L: Lane, const X: bool>(ws: &mut Lanes<L>, with_qd: bool, with_qdd: bool) {
    // x m, exact or fused.
    #[inline(always)]
    pub(super) fn apply<L: Lane, const X: bool>(x: &XL<L>, sh: Form, m: &S6<L>) -> S6<L> {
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
