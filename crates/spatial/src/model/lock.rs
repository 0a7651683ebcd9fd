//! Locking joints: a reduced model in which chosen joints are held at fixed positions and their
//! bodies are merged exactly (inertias combined) into the bodies they hang from.
use super::{BodySpec, FrameSpec, Model, ModelBuilder, ModelError};
use crate::algebra::Transform;
use alloc::string::{String, ToString};
use alloc::vec;
use alloc::vec::Vec;

/// The model with each named joint locked at the given position (rad or m). The locked joints'
/// links remain as named frames. Fails on an unknown or repeated joint name or a non-finite value.
pub fn lock(model: &Model, joints: &[(String, f64)]) -> Result<Model, ModelError> {
    let n = model.bodies.len();
    let mut locked: Vec<Option<f64>> = vec![None; n];
    for (name, value) in joints {
        let i = model
            .joint_index(name)
            .ok_or_else(|| ModelError::UnknownName(name.clone()))?;
        if !value.is_finite() {
            return Err(ModelError::NotFinite {
                element: name.clone(),
                what: "lock position".into(),
            });
        }
        if locked[i].replace(*value).is_some() {
            return Err(ModelError::DuplicateName(name.clone()));
        }
    }
    // owner[i]: the body (None = root) that body i is merged into (itself when free), and
    // `owner_from_body[i] = B_i X B_owner`.
    let mut owner: Vec<Option<usize>> = vec![None; n];
    let mut body_from_owner = vec![Transform::IDENTITY; n];
    let mut inertia: Vec<_> = model.bodies.iter().map(|b| b.inertia).collect();
    let mut root_inertia = model.root_inertia;
    for i in 0..n {
        let body = &model.bodies[i];
        let p = model.parent(i);
        match locked[i] {
            None => owner[i] = Some(i),
            Some(q) => {
                let x = body.joint.transform(q, &body.placement); // B_i X B_p
                let (o, parent_from_owner) = match p {
                    Some(p) => (owner[p], body_from_owner[p]),
                    None => (None, Transform::IDENTITY),
                };
                owner[i] = o;
                body_from_owner[i] = x.compose(&parent_from_owner);
                let merged = body.inertia.transform_to_parent(&body_from_owner[i]);
                match o {
                    Some(o) => inertia[o] += merged,
                    None => root_inertia += merged,
                }
            }
        }
    }
    let name_of = |o: Option<usize>| match o {
        Some(o) => model.bodies[o].name.clone(),
        None => model.root_name.clone(),
    };
    let mut builder = ModelBuilder::new(model.root_name.clone())
        .root_inertia(root_inertia)
        .gravity(model.gravity);
    for i in 0..n {
        let body = &model.bodies[i];
        if locked[i].is_some() {
            continue;
        }
        let (parent, placement) = match model.parent(i) {
            Some(p) => (
                name_of(owner[p]),
                body.placement.compose(&body_from_owner[p]),
            ),
            None => (model.root_name.clone(), body.placement),
        };
        builder.push_body_with_link_offset(
            BodySpec {
                name: body.name.clone(),
                joint_name: body.joint_name.clone(),
                joint: body.joint,
                parent,
                placement,
                inertia: inertia[i],
                limits: body.limits,
            },
            body.link_offset,
        );
    }
    for i in 0..n {
        if locked[i].is_some() {
            builder.push_frame(FrameSpec {
                name: model.bodies[i].name.to_string(),
                parent: name_of(owner[i]),
                placement: model.bodies[i].link_offset.compose(&body_from_owner[i]),
            });
        }
    }
    for frame in &model.frames {
        let (parent, placement) = match frame.body {
            Some(b) => (
                name_of(owner[b]),
                frame.placement.compose(&body_from_owner[b]),
            ),
            None => (model.root_name.clone(), frame.placement),
        };
        builder.push_frame(FrameSpec {
            name: frame.name.clone(),
            parent,
            placement,
        });
    }
    let locked = builder.build()?;
    // The floating base (the root's free-flyer) is not a lockable joint and stays.
    match &model.floating {
        Some(joint) => locked.with_floating_base_named(joint),
        None => Ok(locked),
    }
}
