//! Forward kinematics: the world pose of every body and named frame (for a fixed base the world
//! frame is the root frame; a floating base is placed by q's first seven coordinates).
//!
//! `⁰T_i = ⁰T_λ(i) · (X_up,i)⁻¹` as poses: with `X_up,i = (E, r)`, body i sits in its parent at
//! orientation `Eᵀ` and position `r`, so `R_i = R_λ Eᵀ`, `p_i = p_λ + R_λ r`.
use super::{check_q, update_transforms};
use crate::algebra::Pose;
use crate::data::Data;
use crate::model::{Location, Model};

/// Computes `data.x_up`, `data.body_pose` and `data.frame_pose` for configuration `q`.
pub fn forward_kinematics(model: &Model, data: &mut Data, q: &[f64]) {
    data.check(model, "forward_kinematics");
    check_q(model, q);
    update_transforms(model, data, q);
    update_poses(model, data);
}

/// Body and frame poses from the transforms already in `data.x_up`.
pub(crate) fn update_poses(model: &Model, data: &mut Data) {
    let floating = model.is_floating();
    for i in 0..model.bodies.len() {
        let local = data.x_up[i].to_pose();
        data.body_pose[i] = match model.parent(i) {
            Some(p) => data.body_pose[p].compose(&local),
            None if floating => data.base_pose.compose(&local),
            None => local,
        };
    }
    for (k, frame) in model.frames.iter().enumerate() {
        let local = frame.placement.to_pose();
        data.frame_pose[k] = match frame.body {
            Some(b) => data.body_pose[b].compose(&local),
            None if floating => data.base_pose.compose(&local),
            None => local,
        };
    }
}

/// The world pose of a link or frame after [`forward_kinematics`] (the root's is the identity for
/// a fixed base, the base pose for a floating one).
/// For a body this is its link frame (see [`Body::link_offset`](crate::Body::link_offset)).
pub fn pose_of(model: &Model, data: &Data, location: Location) -> Pose {
    data.check(model, "pose_of");
    match location {
        Location::Root => data.base_pose,
        Location::Body(i) => {
            let offset = &model.bodies[i].link_offset;
            if *offset == crate::Transform::IDENTITY {
                data.body_pose[i]
            } else {
                data.body_pose[i].compose(&offset.to_pose())
            }
        }
        Location::Frame(k) => data.frame_pose[k],
    }
}
