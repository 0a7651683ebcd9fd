//! Geometric Jacobians of frames and points in world-aligned coordinates (the forms the IK of
//! the walk and dance generators use); the Jacobian of a frame in any reference frame is
//! [`frames::jacobian`](super::frames::jacobian).
//!
//! Column j of the 6 × nv Jacobian of a point p on body b is, for each joint j supporting b,
//! `[ω_j; ω_j × (p − o_j)]` (revolute, `ω_j` = the world joint axis, `o_j` its origin) or
//! `[0; u_j]` (prismatic), and zero for joints that do not move b; with a floating base the six
//! base columns are the base's unit motions `[ω; v]` (base frame) seen at p. Rows are
//! `[angular; linear]`.
use super::frames::{attachment, jacobian_columns, ReferenceFrame};
use crate::algebra::Pose;
use crate::data::Data;
use crate::model::{JointKind, Location, Model};
use nalgebra::{DMatrix, Vector3};

/// The 6 × nv Jacobian of the point `point` (world coordinates) rigidly attached to `location`,
/// after [`forward_kinematics`](super::kinematics::forward_kinematics). Writes `out` (6 × nv).
pub fn point_jacobian(
    model: &Model,
    data: &Data,
    location: Location,
    point: &Vector3<f64>,
    out: &mut DMatrix<f64>,
) {
    data.check(model, "point_jacobian");
    assert!(
        out.nrows() == 6 && out.ncols() == model.nv(),
        "out must be 6 × nv"
    );
    out.fill(0.0);
    let (mut body, x) = attachment(model, location);
    if model.is_floating() {
        // Only the base columns: world columns [a; v_O] move the point at v_O + a × p.
        let storage = out.as_mut_slice(); // column-major
        jacobian_columns(model, data, None, &x, ReferenceFrame::World, |c, s| {
            let v = s.linear + s.angular.cross(point);
            let col = &mut storage[c * 6..c * 6 + 6];
            col[..3].copy_from_slice(s.angular.as_slice());
            col[3..].copy_from_slice(v.as_slice());
        });
    }
    while let Some(j) = body {
        let pose: &Pose = &data.body_pose[j];
        let axis = pose.rotation * model.bodies[j].joint.axis();
        let (w, v) = match model.bodies[j].joint.kind() {
            JointKind::Revolute => (axis, axis.cross(&(point - pose.translation))),
            JointKind::Prismatic => (Vector3::zeros(), axis),
        };
        let c = model.v_index(j);
        for r in 0..3 {
            out[(r, c)] = w[r];
            out[(r + 3, c)] = v[r];
        }
        body = model.parent(j);
    }
}

/// The 6 × nv Jacobian of a frame's origin in world-aligned axes (see [`point_jacobian`]; equal
/// to [`frames::jacobian`](super::frames::jacobian) with [`ReferenceFrame::LocalWorldAligned`]).
pub fn frame_jacobian(model: &Model, data: &Data, location: Location, out: &mut DMatrix<f64>) {
    let origin = super::kinematics::pose_of(model, data, location).translation;
    point_jacobian(model, data, location, &origin, out);
}
