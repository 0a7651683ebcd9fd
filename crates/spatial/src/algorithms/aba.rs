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
use super::{check_len, multiversion, singular, DynamicsError};
use crate::algebra::{ArticulatedInertia, Force, Motion};
use crate::data::Data;
use crate::model::Model;
use alloc::vec::Vec;
use nalgebra::Vector3;

/// ABA: joint accelerations for `(q, q̇, τ)` and optional external forces (one per body, body
/// coordinates). Writes `data.qdd` (and the ABA buffers of `data`) and returns `&data.qdd`.
/// Fails, naming the joint, when an articulated pivot `Dᵢ` is zero (singular H).
pub fn aba<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    f_ext: Option<&[Force]>,
) -> Result<&'d [f64], DynamicsError> {
    data.check(model, "aba");
    check_len(model, "q", q.len());
    check_len(model, "qd", qd.len());
    check_len(model, "tau", tau.len());
    if let Some(f) = f_ext {
        check_len(model, "f_ext", f.len());
    }
    aba_dispatch(model, data, q, qd, tau, f_ext)?;
    Ok(&data.qdd)
}

multiversion! {
    fn aba_dispatch(
        model: &Model,
        data: &mut Data,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
        f_ext: Option<&[Force]>,
    ) -> Result<(), DynamicsError> {
        let n = model.dof();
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
            if let Some(p) = model.parent(i) {
                let inv_d = 1.0 / d;
                let mut ia = *ia;
                ia.sub_outer(&u_force, inv_d);
                let pa = data.bias_force[i]
                    + ia.mul_motion(&data.bias_acceleration[i])
                    + u_force * (u * inv_d);
                let x = &data.x_up[i];
                let ia_parent = ia.transform_to_parent(x);
                data.articulated[p].add_assign(&ia_parent);
                let pa_parent = x.transpose_apply_force(&pa);
                data.bias_force[p] += pa_parent;
            }
        }
        let a0 = Motion::new(Vector3::zeros(), -model.gravity);
        for i in 0..n {
            let joint = &model.bodies[i].joint;
            let ap = match model.parent(i) {
                Some(p) => data.a[p],
                None => a0,
            };
            let a = data.x_up[i].apply_motion(&ap) + data.bias_acceleration[i];
            let qdd = (data.u[i] - data.u_force[i].dot(&a)) / data.d[i];
            data.qdd[i] = qdd;
            data.a[i] = a + joint.motion(qdd);
        }
        Ok(())
    }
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
