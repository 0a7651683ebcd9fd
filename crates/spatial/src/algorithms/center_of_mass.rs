//! Centre of mass of the whole model, root link included, in world (root) coordinates.
use super::kinematics::forward_kinematics;
use crate::data::Data;
use crate::model::Model;
use nalgebra::Vector3;

/// Runs forward kinematics for `q` and returns the centre of mass `Σ mᵢ cᵢ / Σ mᵢ` (m, world
/// coordinates; the origin for a massless model).
pub fn center_of_mass(model: &Model, data: &mut Data, q: &[f64]) -> Vector3<f64> {
    data.check(model, "center_of_mass");
    forward_kinematics(model, data, q);
    center_of_mass_from_poses(model, data)
}

/// The centre of mass from the poses already in `data.body_pose`.
pub fn center_of_mass_from_poses(model: &Model, data: &Data) -> Vector3<f64> {
    data.check(model, "center_of_mass_from_poses");
    let base = &data.base_pose;
    let root = &model.root_inertia;
    let mut moment = if model.is_floating() {
        base.rotation * root.first_moment + base.translation * root.mass
    } else {
        root.first_moment
    };
    let mut mass = root.mass;
    for (b, pose) in model.bodies.iter().zip(&data.body_pose) {
        moment += pose.rotation * b.inertia.first_moment + pose.translation * b.inertia.mass;
        mass += b.inertia.mass;
    }
    if mass > 0.0 {
        moment / mass
    } else {
        Vector3::zeros()
    }
}
