//! Kinetic and potential energy.
//!
//! `T = Σ ½ vᵢᵀ Iᵢ vᵢ = ½ q̇ᵀ H q̇` and `V = −Σ mᵢ g·cᵢ` (J), with `cᵢ` the world position of body
//! i's centre of mass and g the model's gravity; the root link contributes (a constant when it is
//! fixed, which is included; with a floating base its motion counts in T and V). With these, `G(q) = ∂V/∂q` and `dE/dt = q̇·τ` without external forces.
use super::{center_of_mass::center_of_mass, check_len, check_q, rnea::motion_of};
use crate::data::Data;
use crate::model::Model;

/// Kinetic energy `T(q, q̇)` (J). Writes `data.x_up` and `data.v`.
pub fn kinetic_energy(model: &Model, data: &mut Data, q: &[f64], qd: &[f64]) -> f64 {
    data.check(model, "kinetic_energy");
    check_q(model, q);
    check_len(model, "qd", qd.len());
    let (nq0, nv0) = (model.base_nq(), model.base_nv());
    let mut t = 0.0;
    let v0 = if model.is_floating() {
        data.base_pose = model.base_pose(q);
        let v0 = motion_of(&qd[..6]);
        t += model.root_inertia.kinetic_energy(&v0);
        Some(v0)
    } else {
        None
    };
    data.base_v = v0.unwrap_or(crate::Motion::ZERO);
    for (i, body) in model.bodies.iter().enumerate() {
        let x = body.joint.transform(q[nq0 + i], &body.placement);
        data.x_up[i] = x;
        let vj = body.joint.motion(qd[nv0 + i]);
        let v = match (model.parent(i), v0) {
            (Some(p), _) => x.apply_motion(&data.v[p]) + vj,
            (None, Some(v0)) => x.apply_motion(&v0) + vj,
            (None, None) => vj,
        };
        data.v[i] = v;
        t += body.inertia.kinetic_energy(&v);
    }
    t
}

/// Potential energy `V(q) = −M g·c(q)` (J), with M the total mass and c the centre of mass.
pub fn potential_energy(model: &Model, data: &mut Data, q: &[f64]) -> f64 {
    let com = center_of_mass(model, data, q);
    -model.total_mass() * model.gravity.dot(&com)
}
