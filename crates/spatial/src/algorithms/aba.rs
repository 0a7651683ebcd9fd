//! Forward dynamics by the Articulated Body Algorithm (Featherstone 2008, Table 7.1).
//!
//! `q̈ = FD(q, q̇, τ, f_ext)` in O(n):
//! ```text
//! for i = 1..n:   X_up,i = X_J(qᵢ) X_tree,i,  vᵢ = X_up,i v_λ(i) + Sᵢ q̇ᵢ,  cᵢ = vᵢ × Sᵢ q̇ᵢ
//!                 I^A_i = Iᵢ,  p^A_i = vᵢ ×* Iᵢ vᵢ − f_ext,i
//! for i = n..1:   Uᵢ = I^A_i Sᵢ,  Dᵢ = Sᵢᵀ Uᵢ,  uᵢ = τᵢ − Sᵢᵀ p^A_i
//!                 I^a = I^A_i − Uᵢ Uᵢᵀ / Dᵢ,  p^a = p^A_i + I^a cᵢ + Uᵢ uᵢ / Dᵢ
//!                 I^A_λ(i) += X_up,iᵀ I^a X_up,i,  p^A_λ(i) += X_up,iᵀ p^a
//! a₀ = −a_g
//! for i = 1..n:   a' = X_up,i a_λ(i) + cᵢ,  q̈ᵢ = (uᵢ − Uᵢᵀ a') / Dᵢ,  aᵢ = a' + Sᵢ q̈ᵢ
//! ```
use super::rnea::motion_of;
use super::{check_f_ext, check_len, check_q, multiversion, singular, split_f_ext, DynamicsError};
use crate::algebra::{ArticulatedInertia, Force, Motion};
use crate::data::Data;
use crate::model::Model;
use alloc::vec::Vec;
use nalgebra::Vector3;

/// ABA: accelerations q̈ (length nv) for `(q, q̇, τ)` and optional external forces (one per
/// moving body, body coordinates). Writes `data.qdd` (and the ABA buffers of `data`) and returns
/// `&data.qdd`. Fails, naming the joint, when an articulated pivot `Dᵢ` is zero (singular H),
/// or the floating base's articulated inertia is singular.
///
/// A floating base is body 0 of the table with `v₀ = [ω; v]` and no joint: its articulated
/// inertia `I^A_0` and bias `p^A_0` collect the whole tree, then
/// `a₀ = (I^A_0)⁻¹ (τ_base − p^A_0)` (a 6 × 6 Cholesky solve; a₀ includes −a_g, so the base
/// entries of q̈ are `a₀ + [0; Rᵀ g]`), and the forward pass starts from it (Featherstone
/// 2008, §9.2, Table 9.6).
pub fn aba<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    f_ext: Option<&[Force]>,
) -> Result<&'d [f64], DynamicsError> {
    data.check(model, "aba");
    check_q(model, q);
    check_len(model, "qd", qd.len());
    check_len(model, "tau", tau.len());
    check_f_ext(model, f_ext);
    if !model.is_floating() {
        aba_fixed(model, data, q, qd, tau, f_ext, -model.gravity)?;
        return Ok(&data.qdd);
    }
    let pose = model.base_pose(q);
    let (fe0, fe) = split_f_ext(model, f_ext);
    let v0 = motion_of(&qd[..6]);
    let inertia = &model.root_inertia;
    let base = BaseInput {
        v: v0,
        tau: Force::new(
            Vector3::new(tau[0], tau[1], tau[2]),
            Vector3::new(tau[3], tau[4], tau[5]),
        ),
        bias: v0.cross_force(&inertia.mul_motion(&v0)) - fe0,
        gravity: pose.rotation.tr_mul(&model.gravity),
    };
    data.base_pose = pose;
    aba_floating(model, data, &q[7..], &qd[6..], &tau[6..], fe, &base)?;
    Ok(&data.qdd)
}

/// What the ABA's passes need of a floating base: its velocity, its generalized force
/// `τ_base` (as a wrench), its own bias force and gravity in base coordinates.
pub(crate) struct BaseInput {
    v: Motion,
    tau: Force,
    bias: Force,
    gravity: Vector3<f64>,
}

multiversion! {
    /// The ABA's passes for a fixed base (`q`, `qd`, `tau`, `f_ext` of length n): the root's
    /// acceleration is `[0; a0_linear]` (−a_g). One instance per kind of root, as in the RNEA:
    /// this one knows that there is no base and that the root does not turn.
    fn aba_fixed(
        model: &Model,
        data: &mut Data,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        f_ext: Option<&[Force]>,
        a0_linear: Vector3<f64>,
    ) -> Result<(), DynamicsError> {
        let a0 = Motion::new(Vector3::zeros(), a0_linear);
        aba_passes::<false>(model, data, q, qd, tau, f_ext, None, a0)
    }
}

multiversion! {
    /// The ABA's passes over the joints below a floating base (q̈ written from index 6): the
    /// base's acceleration is solved for from its articulated inertia.
    fn aba_floating(
        model: &Model,
        data: &mut Data,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        f_ext: Option<&[Force]>,
        base: &BaseInput,
    ) -> Result<(), DynamicsError> {
        aba_passes::<true>(model, data, q, qd, tau, f_ext, Some(base), Motion::ZERO)
    }
}

/// The passes of [`aba_fixed`] and [`aba_floating`] for a floating (`FLOATING`, with `base`)
/// or a fixed root of acceleration `a0`.
///
/// Checked indexing, and the steps in the order of the build before issue 15 (the parent's
/// articulated inertia updated before its bias force is computed): a version with the buffers
/// taken once and unchecked accesses ran 32,742 instead of 31,694 instructions per call on
/// hoap3-right (callgrind, `examples/count.rs aba`; fewer of the 3 × 3 block products were
/// vectorised), and the loop as it was before this form (session 8) 32,603.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn aba_passes<const FLOATING: bool>(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    f_ext: Option<&[Force]>,
    base: Option<&BaseInput>,
    a0: Motion,
) -> Result<(), DynamicsError> {
    let n = model.bodies.len();
    let nv0 = if FLOATING { model.base_nv() } else { 0 };
    assert!(q.len() == n && qd.len() == n && tau.len() == n && data.qdd.len() == n + nv0);
    super::update_sin_cos(data, q);
    for (i, body) in model.bodies.iter().enumerate() {
        let joint = &body.joint;
        let (s, c) = data.sin_cos[i];
        let x = joint.transform_sin_cos(q[i], s, c, &body.placement);
        data.x_up[i] = x;
        let vj = joint.motion(qd[i]);
        let (v, c) = match model.parent(i) {
            Some(p) => {
                let v = x.apply_motion(&data.v[p]) + vj;
                (v, joint.cross_motion(&v, qd[i]))
            }
            None if FLOATING => {
                let v = x.apply_motion(&base.expect("floating base").v) + vj;
                (v, joint.cross_motion(&v, qd[i]))
            }
            None => (vj, Motion::ZERO),
        };
        let inertia = &body.inertia;
        let mut pa = v.cross_force(&inertia.mul_motion(&v));
        if let Some(fe) = f_ext {
            pa -= fe[i];
        }
        data.v[i] = v;
        data.bias_acceleration[i] = c;
        data.articulated[i] = ArticulatedInertia::from(inertia);
        data.bias_force[i] = pa;
    }
    if FLOATING {
        data.base_articulated = ArticulatedInertia::from(&model.root_inertia);
        data.base_bias = base.expect("floating base").bias;
    }
    for i in (0..n).rev() {
        let joint = &model.bodies[i].joint;
        let ia = &data.articulated[i];
        let u_force = ia.mul_motion(&joint.motion(1.0));
        let d = joint.project(&u_force);
        // A NaN pivot fails too.
        if d.is_nan() || d <= model.pivot_tolerance(i) {
            return Err(singular(model, i));
        }
        let u = tau[i] - joint.project(&data.bias_force[i]);
        data.u_force[i] = u_force;
        data.d[i] = d;
        data.u[i] = u;
        let parent = model.parent(i);
        if parent.is_some() || FLOATING {
            let inv_d = 1.0 / d;
            let mut ia = *ia;
            ia.sub_outer(&u_force, inv_d);
            let pa = data.bias_force[i]
                + ia.mul_motion(&data.bias_acceleration[i])
                + u_force * (u * inv_d);
            let x = &data.x_up[i];
            let ia_parent = ia.transform_to_parent(x);
            match parent {
                Some(p) => data.articulated[p].add_assign(&ia_parent),
                None => data.base_articulated.add_assign(&ia_parent),
            }
            let pa_parent = x.transpose_apply_force(&pa);
            match parent {
                Some(p) => data.bias_force[p] += pa_parent,
                None => data.base_bias += pa_parent,
            }
        }
    }
    let a0 = match base {
        Some(b) if FLOATING => {
            let rhs = (b.tau - data.base_bias).to_vector();
            let a = data
                .base_articulated
                .to_matrix()
                .cholesky()
                .map(|ch| ch.solve(&rhs))
                .filter(|a| a.iter().all(|x| x.is_finite()))
                .ok_or_else(|| DynamicsError::SingularInertia {
                    joint: model.floating.clone().unwrap_or_default(),
                })?;
            let a = Motion::from_vector(&a);
            let qdd0 = a + Motion::new(Vector3::zeros(), b.gravity);
            data.qdd[..3].copy_from_slice(qdd0.angular.as_slice());
            data.qdd[3..6].copy_from_slice(qdd0.linear.as_slice());
            data.base_v = b.v;
            data.base_a = a;
            a
        }
        _ => a0,
    };
    for i in 0..n {
        let joint = &model.bodies[i].joint;
        let ap = match model.parent(i) {
            Some(p) => data.a[p],
            None => a0,
        };
        let a = data.x_up[i].apply_motion(&ap) + data.bias_acceleration[i];
        let qdd = (data.u[i] - data.u_force[i].dot(&a)) / data.d[i];
        data.qdd[nv0 + i] = qdd;
        data.a[i] = a + joint.motion(qdd);
    }
    Ok(())
}

/// Allocating convenience form of [`aba`] without external forces.
pub fn forward_dynamics_aba(
    model: &Model,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
) -> Result<Vec<f64>, DynamicsError> {
    let mut data = Data::new(model);
    aba(model, &mut data, q, qd, tau, None).map(|x| x.to_vec())
}
