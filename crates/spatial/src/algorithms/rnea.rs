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
use super::{check_len, multiversion};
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

multiversion! {
    /// The RNEA with `None` meaning a zero vector, and gravity switchable (off gives `H q̈ + c`).
    /// The caller has checked that `data` is for `model`.
    pub(crate) fn rnea_general(
        model: &Model,
        data: &mut Data,
        q: &[f64],
        qd: Option<&[f64]>,
        qdd: Option<&[f64]>,
        f_ext: Option<&[Force]>,
        gravity: bool,
    ) {
        check_len(model, "q", q.len());
        if let Some(f) = f_ext {
            check_len(model, "f_ext", f.len());
        }
        let a0 = if gravity {
            Motion::new(Vector3::zeros(), -model.gravity)
        } else {
            Motion::ZERO
        };
        let n = model.dof();
        assert!(
            data.v.len() == n
                && data.a.len() == n
                && data.f.len() == n
                && data.x_up.len() == n
                && data.tau.len() == n
        );
        assert!(qd.is_none_or(|v| v.len() == n) && qdd.is_none_or(|v| v.len() == n));
        super::update_sin_cos(data, q);
        for (i, body) in model.bodies.iter().enumerate() {
            let joint = &body.joint;
            let (s, c) = unsafe { *data.sin_cos.get_unchecked(i) };
            let x = joint.transform_sin_cos(q[i], s, c, &body.placement);
            // SAFETY (all unchecked accesses below): every per-body buffer has length n (asserted
            // above) and parents satisfy p < i < n (a model invariant).
            unsafe { *data.x_up.get_unchecked_mut(i) = x };
            let qd_i = qd.map_or(0.0, |v| unsafe { *v.get_unchecked(i) });
            let qdd_i = qdd.map_or(0.0, |v| unsafe { *v.get_unchecked(i) });
            let p = unsafe { *model.parents.get_unchecked(i) };
            let (v, a) = if p != crate::model::NO_PARENT {
                let (vp, ap) = unsafe { (data.v.get_unchecked(p), data.a.get_unchecked(p)) };
                let v = x.apply_motion(vp) + joint.motion(qd_i);
                let a = x.apply_motion(ap) + joint.motion(qdd_i) + joint.cross_motion(&v, qd_i);
                (v, a)
            } else {
                // v_λ = 0, so v × S q̇ = 0.
                (
                    joint.motion(qd_i),
                    x.apply_motion(&a0) + joint.motion(qdd_i),
                )
            };
            let inertia = &body.inertia;
            let mut f = inertia.mul_motion(&a) + v.cross_force(&inertia.mul_motion(&v));
            if let Some(fe) = f_ext {
                f -= fe[i];
            }
            unsafe {
                *data.v.get_unchecked_mut(i) = v;
                *data.a.get_unchecked_mut(i) = a;
                *data.f.get_unchecked_mut(i) = f;
            }
        }
        for (i, body) in model.bodies.iter().enumerate().rev() {
            // SAFETY: as above.
            unsafe {
                let f = *data.f.get_unchecked(i);
                *data.tau.get_unchecked_mut(i) = body.joint.project(&f);
                let p = *model.parents.get_unchecked(i);
                if p != crate::model::NO_PARENT {
                    let fp = data.x_up.get_unchecked(i).transpose_apply_force(&f);
                    *data.f.get_unchecked_mut(p) += fp;
                }
            }
        }
    }
}
