//! Inverse dynamics by the Recursive Newton–Euler Algorithm (Featherstone 2008, Table 5.1).
//!
//! `τ = ID(q, q̇, q̈, f_ext) = H(q) q̈ + C(q, q̇) − Σ Jᵢᵀ f_ext,i` (n-vectors, model order; N·m or N).
//!
//! ```text
//! v₀ = 0,  a₀ = −a_g
//! for i = 1..n:   X_up,i = X_J(qᵢ) X_tree,i
//!                 vᵢ = X_up,i v_λ(i) + Sᵢ q̇ᵢ
//!                 aᵢ = X_up,i a_λ(i) + Sᵢ q̈ᵢ + vᵢ × Sᵢ q̇ᵢ
//!                 fᵢ = Iᵢ aᵢ + vᵢ ×* Iᵢ vᵢ − f_ext,i
//! for i = n..1:   τᵢ = Sᵢᵀ fᵢ,   f_λ(i) += X_up,iᵀ fᵢ
//! ```
//! Gravity enters as the fictitious base acceleration `a₀ = [0; −g]` (g in root coordinates).
//! A floating base is body 0 of this table (see [`rnea_general`]): τ then has nv = 6 + n entries,
//! the first six the wrench `[n; f]` the base needs (base frame; zero for a motion that the
//! free robot makes by itself).
use super::{check_f_ext, check_len, check_q, multiversion, split_f_ext};
use crate::algebra::{Force, Motion};
use crate::data::Data;
use crate::model::Model;
use alloc::vec::Vec;
use nalgebra::Vector3;

/// RNEA: joint torques `τ` for `(q, q̇, q̈)` and optional external forces (one per body, body
/// coordinates). Writes `data.tau`, `data.x_up`, `data.v`, `data.a`, `data.f`; returns `&data.tau`.
pub fn rnea<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    f_ext: Option<&[Force]>,
) -> &'d [f64] {
    data.check(model, "rnea");
    check_len(model, "qd", qd.len());
    check_len(model, "qdd", qdd.len());
    rnea_general(model, data, q, Some(qd), Some(qdd), f_ext, true);
    &data.tau
}

/// `C(q, q̇) = ID(q, q̇, 0)`: Coriolis, centrifugal and gravity torques (plus external forces).
pub fn nonlinear_effects<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    f_ext: Option<&[Force]>,
) -> &'d [f64] {
    data.check(model, "nonlinear_effects");
    check_len(model, "qd", qd.len());
    rnea_general(model, data, q, Some(qd), None, f_ext, true);
    &data.tau
}

/// `G(q) = ID(q, 0, 0)`: the torques that hold the model still against gravity (= ∂V/∂q).
pub fn gravity_torques<'d>(model: &Model, data: &'d mut Data, q: &[f64]) -> &'d [f64] {
    data.check(model, "gravity_torques");
    rnea_general(model, data, q, None, None, None, true);
    &data.tau
}

/// Allocating convenience form of [`rnea`] without external forces.
pub fn inverse_dynamics(model: &Model, q: &[f64], qd: &[f64], qdd: &[f64]) -> Vec<f64> {
    let mut data = Data::new(model);
    rnea(model, &mut data, q, qd, qdd, None).to_vec()
}

/// The RNEA with `None` meaning a zero vector, and gravity switchable (off gives `H q̈ + c`).
/// The caller has checked that `data` is for `model`. `q` has length nq, `qd`, `qdd` nv.
///
/// With a floating base the base is body 0 of the table with `v₀ = [ω; v]` (q̇'s first six
/// entries) and `a₀ = q̈_base − a_g` in base coordinates (`a_g = Rᵀ g`); its row of the
/// backward pass, `f₀ = I₀ a₀ + v₀ ×* I₀ v₀ − f_ext,0 + Σ_{λ(i)=0} X_up,iᵀ fᵢ`, is τ's first six
/// entries: the wrench the base needs.
#[inline(always)]
pub(crate) fn rnea_general(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: Option<&[f64]>,
    qdd: Option<&[f64]>,
    f_ext: Option<&[Force]>,
    gravity: bool,
) {
    check_q(model, q);
    check_f_ext(model, f_ext);
    if model.is_floating() {
        rnea_floating(model, data, q, qd, qdd, f_ext, gravity);
        return;
    }
    // A fixed root neither moves nor turns: only the linear part −g of a₀ = −a_g is passed.
    let g = if gravity {
        model.gravity
    } else {
        Vector3::zeros()
    };
    rnea_fixed(model, data, q, qd, qdd, f_ext, -g);
}

/// [`rnea_general`] for a floating base (q of length nq = 7 + n).
fn rnea_floating(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: Option<&[f64]>,
    qdd: Option<&[f64]>,
    f_ext: Option<&[Force]>,
    gravity: bool,
) {
    let (nq0, nv0) = (model.base_nq(), model.base_nv());
    assert!(qd.is_none_or(|v| v.len() == model.nv()) && qdd.is_none_or(|v| v.len() == model.nv()));
    let g = if gravity {
        model.gravity
    } else {
        Vector3::zeros()
    };
    let pose = model.base_pose(q);
    let (fe0, fe) = split_f_ext(model, f_ext);
    let motion = |x: Option<&[f64]>| x.map_or(Motion::ZERO, |x| motion_of(&x[..6]));
    let v0 = motion(qd);
    let a0 = motion(qdd) + Motion::new(Vector3::zeros(), -pose.rotation.tr_mul(&g));
    data.base_pose = pose;
    rnea_moving(
        model,
        data,
        &q[nq0..],
        qd.map(|x| &x[nv0..]),
        qdd.map(|x| &x[nv0..]),
        fe,
        v0,
        a0,
    );
    let inertia = &model.root_inertia;
    let mut f0 = inertia.mul_motion(&a0) + v0.cross_force(&inertia.mul_motion(&v0)) - fe0;
    for i in 0..model.bodies.len() {
        if model.parents[i] == crate::model::NO_PARENT {
            f0 += data.x_up[i].transpose_apply_force(&data.f[i]);
        }
    }
    data.base_v = v0;
    data.base_a = a0;
    data.base_f = f0;
    data.tau[..3].copy_from_slice(f0.angular.as_slice());
    data.tau[3..6].copy_from_slice(f0.linear.as_slice());
}

/// The spatial vector `[x₀ x₁ x₂; x₃ x₄ x₅]`.
#[inline(always)]
pub(crate) fn motion_of(x: &[f64]) -> Motion {
    Motion::new(
        Vector3::new(x[0], x[1], x[2]),
        Vector3::new(x[3], x[4], x[5]),
    )
}

multiversion! {
    /// The RNEA's passes for a fixed base (`q`, `qd`, `qdd`, `f_ext` of length n): the root
    /// stands still and its acceleration is `[0; a0_linear]` (−a_g). With the zero velocity and
    /// angular acceleration known here, the compiled loop leaves their terms out (the RNEA ran
    /// 15,383 instructions per call on hoap3-right when the root's motion was a run-time value;
    /// callgrind, `examples/count.rs rnea`).
    fn rnea_fixed(
        model: &Model,
        data: &mut Data,
        q: &[f64],
        qd: Option<&[f64]>,
        qdd: Option<&[f64]>,
        f_ext: Option<&[Force]>,
        a0_linear: Vector3<f64>,
    ) {
        let a0 = Motion::new(Vector3::zeros(), a0_linear);
        rnea_passes::<false>(model, data, q, qd, qdd, f_ext, Motion::ZERO, a0)
    }
}

multiversion! {
    /// The RNEA's passes over the joints below a floating base of velocity `v0` and
    /// acceleration `a0` (base coordinates, −a_g included); τ's joint entries from index 6.
    #[allow(clippy::too_many_arguments)]
    fn rnea_moving(
        model: &Model,
        data: &mut Data,
        q: &[f64],
        qd: Option<&[f64]>,
        qdd: Option<&[f64]>,
        f_ext: Option<&[Force]>,
        v0: Motion,
        a0: Motion,
    ) {
        rnea_passes::<true>(model, data, q, qd, qdd, f_ext, v0, a0)
    }
}

/// The two passes of [`rnea_fixed`] and [`rnea_moving`] for a moving (`MOVING`) or a fixed root of velocity
/// `root_v` and acceleration `root_a` (root coordinates, −a_g included).
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn rnea_passes<const MOVING: bool>(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: Option<&[f64]>,
    qdd: Option<&[f64]>,
    f_ext: Option<&[Force]>,
    root_v: Motion,
    root_a: Motion,
) {
    let n = model.bodies.len();
    // Only a floating base moves the root; τ's joint entries start after its six.
    let nv0 = if MOVING { model.base_nv() } else { 0 };
    assert!(
        q.len() == n
            && data.v.len() == n
            && data.a.len() == n
            && data.f.len() == n
            && data.x_up.len() == n
            && data.tau.len() == n + nv0
    );
    assert!(qd.is_none_or(|v| v.len() == n) && qdd.is_none_or(|v| v.len() == n));
    assert!(f_ext.is_none_or(|f| f.len() == n));
    assert!(model.parents.len() == n && data.sin_cos.len() == n);
    super::update_sin_cos(data, q);
    // The buffers taken once: read through `data` inside the loops, their pointers were loaded
    // again at every step (a write through one might, for all the compiler knows, have moved
    // the others).
    let (sin_cos, x_up, vel, acc, force) = (
        &data.sin_cos[..],
        &mut data.x_up[..],
        &mut data.v[..],
        &mut data.a[..],
        &mut data.f[..],
    );
    let tau = &mut data.tau[nv0..];
    let parents = &model.parents[..];
    // SAFETY (every unchecked access below): i < n, and q, qd, qdd, f_ext, parents and every
    // per-body buffer have n entries, τ's joint part too (asserted above); parents satisfy
    // p < i (a model invariant).
    for (i, body) in model.bodies.iter().enumerate() {
        let joint = &body.joint;
        let (s, c) = unsafe { *sin_cos.get_unchecked(i) };
        let x = joint.transform_sin_cos(unsafe { *q.get_unchecked(i) }, s, c, &body.placement);
        unsafe { *x_up.get_unchecked_mut(i) = x };
        let qd_i = qd.map_or(0.0, |v| unsafe { *v.get_unchecked(i) });
        let qdd_i = qdd.map_or(0.0, |v| unsafe { *v.get_unchecked(i) });
        let p = unsafe { *parents.get_unchecked(i) };
        let (v, a) = if p != crate::model::NO_PARENT {
            let (vp, ap) = unsafe { (vel.get_unchecked(p), acc.get_unchecked(p)) };
            let v = x.apply_motion(vp) + joint.motion(qd_i);
            let a = x.apply_motion(ap) + joint.motion(qdd_i) + joint.cross_motion(&v, qd_i);
            (v, a)
        } else if MOVING {
            let v = x.apply_motion(&root_v) + joint.motion(qd_i);
            let a = x.apply_motion(&root_a) + joint.motion(qdd_i) + joint.cross_motion(&v, qd_i);
            (v, a)
        } else {
            // v_λ = 0, so v × S q̇ = 0.
            (
                joint.motion(qd_i),
                x.apply_motion(&root_a) + joint.motion(qdd_i),
            )
        };
        let inertia = &body.inertia;
        let mut f = inertia.mul_motion(&a) + v.cross_force(&inertia.mul_motion(&v));
        if let Some(fe) = f_ext {
            f -= unsafe { *fe.get_unchecked(i) };
        }
        unsafe {
            *vel.get_unchecked_mut(i) = v;
            *acc.get_unchecked_mut(i) = a;
            *force.get_unchecked_mut(i) = f;
        }
    }
    for (i, body) in model.bodies.iter().enumerate().rev() {
        // SAFETY: as above.
        unsafe {
            let f = *force.get_unchecked(i);
            *tau.get_unchecked_mut(i) = body.joint.project(&f);
            let p = *parents.get_unchecked(i);
            if p != crate::model::NO_PARENT {
                let fp = x_up.get_unchecked(i).transpose_apply_force(&f);
                *force.get_unchecked_mut(p) += fp;
            }
        }
    }
}
