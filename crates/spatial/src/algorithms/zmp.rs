//! The multibody zero-moment point (centre of pressure) from inverse dynamics.
//!
//! For a model fixed at its root (e.g. a humanoid re-rooted at its support sole), the wrench that
//! the support must exert on the root for the motion `(q, q̇, q̈)` is, in root coordinates about the
//! root origin, `W = I₀ a₀ + Σ_{λ(i)=0} X_up,iᵀ fᵢ` with `a₀ = −a_g` and `fᵢ` the RNEA joint forces.
//! On a ground plane through `o` with unit normal `n` the moment about a point p is
//! `N_p = N_o − (p − o) × F`; the ZMP is the point of the plane where `N_p` has no component in
//! the plane: `p = o + (n × N_o) / (n · F)`.
use super::rnea::rnea_general;
use crate::algebra::{Force, Motion};
use crate::data::Data;
use crate::model::Model;
use core::fmt;
use nalgebra::Vector3;

/// The ZMP is undefined when the support does not push on the plane (`n · F ≤ 0`: the model
/// would be lifting off or hanging from the ground).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NoNormalForce {
    /// The normal component of the support force (N).
    pub normal_force: f64,
}

impl fmt::Display for NoNormalForce {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "no ZMP: the normal support force is {} N (≤ 0)",
            self.normal_force
        )
    }
}

#[cfg(feature = "std")]
impl std::error::Error for NoNormalForce {}

/// The support wrench `W = [N; F]` on the root (root coordinates, moment about the root
/// origin) for the motion `(q, q̇, q̈)`; runs the RNEA. With a floating base: the wrench the
/// motion needs on the base (τ's first six entries) in world coordinates about the world origin
/// — what the contacts must supply in total.
pub fn support_wrench(model: &Model, data: &mut Data, q: &[f64], qd: &[f64], qdd: &[f64]) -> Force {
    data.check(model, "support_wrench");
    super::check_len(model, "qd", qd.len());
    super::check_len(model, "qdd", qdd.len());
    rnea_general(model, data, q, Some(qd), Some(qdd), None, true);
    if model.is_floating() {
        let (r, p) = (&data.base_pose.rotation, &data.base_pose.translation);
        let f = r * data.base_f.linear;
        return Force::new(r * data.base_f.angular + p.cross(&f), f);
    }
    let a0 = Motion::new(Vector3::zeros(), -model.gravity);
    let mut w = model.root_inertia.mul_motion(&a0);
    for i in 0..model.bodies.len() {
        if model.parent(i).is_none() {
            w += data.x_up[i].transpose_apply_force(&data.f[i]);
        }
    }
    w
}

/// The ZMP on the plane through `origin` with normal `normal` (root coordinates, m).
pub fn zmp(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    origin: &Vector3<f64>,
    normal: &Vector3<f64>,
) -> Result<Vector3<f64>, NoNormalForce> {
    let w = support_wrench(model, data, q, qd, qdd);
    zmp_of_wrench(&w, origin, normal)
}

/// The ZMP of a support wrench `w` (moment about the root origin) on a plane.
pub fn zmp_of_wrench(
    w: &Force,
    origin: &Vector3<f64>,
    normal: &Vector3<f64>,
) -> Result<Vector3<f64>, NoNormalForce> {
    let n = normal.normalize();
    let force = w.linear;
    let moment_o = w.angular - origin.cross(&force);
    let fn_ = n.dot(&force);
    if fn_.is_nan() || fn_ <= 0.0 {
        return Err(NoNormalForce { normal_force: fn_ });
    }
    Ok(origin + n.cross(&moment_o) / fn_)
}
