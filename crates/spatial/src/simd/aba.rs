//! The lane ABA: [`crate::algorithms::aba`] over one group of samples.
use super::algebra::{AbL, M3, S6, V3};
use super::data::Lanes;
use super::joint::{
    add_joint_cross, add_motion, articulated_s, body_mul, joint_transform, motion, project,
};
use super::model::NONE;
use crate::real::lane::Lane;

/// ABA (Table 7.1) on q, q̇, τ = `ws.q3`; q̈ into `ws.tau`. False at a singular pivot in some
/// lane.
#[inline(always)]
pub(super) fn aba<L: Lane>(ws: &mut Lanes<L>) -> bool {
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
