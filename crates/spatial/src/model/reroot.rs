//! Re-rooting: the same mechanism fixed to the world at another link or frame.
//!
//! The joints on the path from the old root to the new one are reversed so that every joint keeps
//! the meaning of its coordinate (the same q gives the same posture) and of its torque (τ is the
//! same physical actuator torque): a joint that rotated its child by +q about u now rotates its
//! new child (the old parent) by +q about −u, and transmits the opposite force, so
//! `τ' = (−u)·(−n) = u·n`. Gravity stays the same physical vector: the new root frame is placed
//! in the world as it sits at the zero posture of the old model, and gravity is rotated into it.
//!
//! A reversed joint rotates about an axis through the old child's origin, so its new child body
//! gets a joint frame F' that coincides with the old child's frame at q = 0; the link frame is
//! kept as [`Body::link_offset`](super::Body::link_offset), and inertias and attached frames are
//! re-expressed in F'.
use super::{BodySpec, FrameSpec, Location, Model, ModelBuilder, ModelError};
use crate::algebra::Transform;
use alloc::string::{String, ToString};
use alloc::vec;
use alloc::vec::Vec;

/// The model fixed to the world at the link or frame `target`. Fails if there is no such name.
pub fn reroot(model: &Model, target: &str) -> Result<Model, ModelError> {
    let location = model
        .locate(target)
        .ok_or_else(|| ModelError::UnknownName(target.to_string()))?;
    if let Some(joint) = &model.floating {
        return Err(ModelError::Other(alloc::format!(
            "cannot re-root a model with a floating base (joint \"{joint}\"): re-root the \
             fixed-base model, then add the floating base"
        )));
    }
    let n = model.bodies.len();
    const ROOT: usize = usize::MAX;
    let key = |b: Option<usize>| b.unwrap_or(ROOT);
    // The owner of the new root frame N and `N_X_owner` (owner body frame → N).
    let (owner, n_from_owner) = match location {
        Location::Root => (ROOT, Transform::IDENTITY),
        Location::Body(i) => (i, model.bodies[i].link_offset),
        Location::Frame(k) => (key(model.frames[k].body), model.frames[k].placement),
    };
    if location == Location::Root {
        return Ok(model.clone());
    }
    // Gravity in N: rotate by N's world orientation at the zero posture.
    let n_pose = model.pose_at_zero(location);
    let mut gravity = n_pose.rotation.transpose() * model.gravity;
    // Quarter turns given as rpy leave ~1e-16 round-off: keep an axis-aligned gravity exact.
    let g = gravity.norm();
    gravity
        .iter_mut()
        .filter(|c| c.abs() < 1e-14 * g)
        .for_each(|c| *c = 0.0);

    // Bodies on the path from the owner up to the root (owner first).
    let mut path = Vec::new();
    let mut b = owner;
    while b != ROOT {
        path.push(b);
        b = key(model.parent(b));
    }
    let on_path = |b: usize| b == ROOT || path.contains(&b);
    // `old_from_new[b] = B_old X B_new`: from a body's new (joint) frame to its old body frame;
    // index n is the old root.
    let idx = |b: usize| if b == ROOT { n } else { b };
    let mut old_from_new = vec![Transform::IDENTITY; n + 1];
    old_from_new[idx(owner)] = n_from_owner.inverse();
    for &bi in &path {
        // b_i's parent b_{i−1} becomes b_i's child; its new frame coincides with b_i's frame at 0.
        let parent = key(model.parent(bi));
        old_from_new[idx(parent)] = model.bodies[bi].placement.inverse();
    }
    let root_name: String = target.to_string();
    let old_root = model.root_name.clone();
    let link_name = |b: usize| -> String {
        if b == owner {
            root_name.clone()
        } else if b == ROOT {
            old_root.clone()
        } else {
            model.bodies[b].name.clone()
        }
    };
    let owner_inertia = if owner == ROOT {
        model.root_inertia
    } else {
        model.bodies[owner].inertia
    };
    let mut builder = ModelBuilder::new(root_name.clone())
        .root_inertia(owner_inertia.transform_to_parent(&old_from_new[idx(owner)]))
        .gravity(gravity);

    // Reversed joints first (so each path body lists its old parent first among its children).
    for &bi in &path {
        let child = key(model.parent(bi)); // the old parent, now a child
        let body = &model.bodies[bi];
        let x = old_from_new[idx(child)];
        let (name, inertia, link_offset) = if child == ROOT {
            (old_root.clone(), model.root_inertia, x)
        } else {
            let c = &model.bodies[child];
            (c.name.clone(), c.inertia, c.link_offset.compose(&x))
        };
        builder.push_body_with_link_offset(
            BodySpec {
                name,
                joint_name: body.joint_name.clone(),
                joint: body.joint.reversed(),
                parent: link_name(bi),
                placement: old_from_new[idx(bi)],
                inertia: inertia.transform_to_parent(&x),
                limits: body.limits,
            },
            link_offset,
        );
    }
    for (i, body) in model.bodies.iter().enumerate() {
        if on_path(i) {
            continue;
        }
        let parent = key(model.parent(i));
        builder.push_body_with_link_offset(
            BodySpec {
                name: body.name.clone(),
                joint_name: body.joint_name.clone(),
                joint: body.joint,
                parent: link_name(parent),
                placement: body.placement.compose(&old_from_new[idx(parent)]),
                inertia: body.inertia,
                limits: body.limits,
            },
            body.link_offset,
        );
    }
    // The owner's link, if the root is one of its frames, becomes a frame of the new root.
    if let Location::Frame(_) = location {
        let (name, offset) = if owner == ROOT {
            (old_root.clone(), Transform::IDENTITY)
        } else {
            (
                model.bodies[owner].name.clone(),
                model.bodies[owner].link_offset,
            )
        };
        builder.push_frame(FrameSpec {
            name,
            parent: root_name.clone(),
            placement: offset.compose(&old_from_new[idx(owner)]),
        });
    }
    for (k, frame) in model.frames.iter().enumerate() {
        if location == Location::Frame(k) {
            continue;
        }
        let b = key(frame.body);
        builder.push_frame(FrameSpec {
            name: frame.name.clone(),
            parent: link_name(b),
            placement: frame.placement.compose(&old_from_new[idx(b)]),
        });
    }
    builder.build()
}
