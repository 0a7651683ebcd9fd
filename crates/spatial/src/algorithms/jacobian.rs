//! Geometric Jacobians of frames and points, in world (root) coordinates.
//!
//! Column j of the 6 × n Jacobian of a point p on body b is, for each joint j supporting b,
//! `[ω_j; ω_j × (p − o_j)]` (revolute, `ω_j` = the world joint axis, `o_j` its origin) or
//! `[0; u_j]` (prismatic), and zero for joints that do not move b. Rows are `[angular; linear]`.
use crate::algebra::Pose;
use crate::data::Data;
use crate::model::{JointKind, Location, Model};
use nalgebra::{DMatrix, Vector3};

/// The 6 × n Jacobian of the point `point` (world coordinates) rigidly attached to `location`,
/// after [`forward_kinematics`](super::kinematics::forward_kinematics). Writes `out` (6 × n).
pub fn point_jacobian(
    model: &Model,
    data: &Data,
    location: Location,
    point: &Vector3<f64>,
    out: &mut DMatrix<f64>,
) {
    data.check(model, "point_jacobian");
    assert!(
        out.nrows() == 6 && out.ncols() == model.dof(),
        "out must be 6 × dof"
    );
    out.fill(0.0);
    let mut body = match location {
        Location::Root => None,
        Location::Body(i) => Some(i),
        Location::Frame(k) => model.frames[k].body,
    };
    while let Some(j) = body {
        let pose: &Pose = &data.body_pose[j];
        let axis = pose.rotation * model.bodies[j].joint.axis();
        let (w, v) = match model.bodies[j].joint.kind() {
            JointKind::Revolute => (axis, axis.cross(&(point - pose.translation))),
            JointKind::Prismatic => (Vector3::zeros(), axis),
        };
        for r in 0..3 {
            out[(r, j)] = w[r];
            out[(r + 3, j)] = v[r];
        }
        body = model.parent(j);
    }
}

/// The 6 × n Jacobian of a frame's origin (see [`point_jacobian`]).
pub fn frame_jacobian(model: &Model, data: &Data, location: Location, out: &mut DMatrix<f64>) {
    let origin = super::kinematics::pose_of(model, data, location).translation;
    point_jacobian(model, data, location, &origin, out);
}
