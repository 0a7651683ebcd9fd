//! Kinetic and potential energy.
//!
//! `T = Σ ½ vᵢᵀ Iᵢ vᵢ = ½ q̇ᵀ H q̇` and `V = −Σ mᵢ g·cᵢ` (J), with `cᵢ` the world position of body
//! i's centre of mass and g the model's gravity; the fixed root link contributes a constant that
//! is included. With these, `G(q) = ∂V/∂q` and `dE/dt = q̇·τ` without external forces.
use super::{center_of_mass::center_of_mass, check_len};
use crate::data::Data;
use crate::model::Model;

/// Kinetic energy `T(q, q̇)` (J). Writes `data.x_up` and `data.v`.
pub fn kinetic_energy(model: &Model, data: &mut Data, q: &[f64], qd: &[f64]) -> f64 {
    data.check(model, "kinetic_energy");
    check_len(model, "q", q.len());
    check_len(model, "qd", qd.len());
    let mut t = 0.0;
    for (i, body) in model.bodies.iter().enumerate() {
        let x = body.joint.transform(q[i], &body.placement);
        data.x_up[i] = x;
        let vj = body.joint.motion(qd[i]);
        let v = match model.parent(i) {
            Some(p) => x.apply_motion(&data.v[p]) + vj,
            None => vj,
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
