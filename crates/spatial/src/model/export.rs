//! Export of a model (after re-rooting or locking) as a plain URDF that other tools load with the
//! same dynamics, and that rigidtree re-imports as the same model.
//!
//! Every body becomes a link whose frame is the body's joint frame, with its `<inertial>` (CoM and
//! inertia about the CoM, in that frame) and its joint (`revolute`, or `continuous` when it has no
//! position limits; `prismatic`), origin = the joint placement, axis, limits. Named frames become
//! massless links on `fixed` joints; locked joints are already fixed (their angle is in the
//! placements).
//!
//! What URDF cannot say goes into a `<rigidtree>` element that other URDF readers skip and
//! [`urdf`](super::urdf) reads back:
//! - `gravity="gx gy gz"`, the model's gravity vector (m/s², root coordinates). URDF has no
//!   gravity: other tools assume 9.81 m/s² down their −z. When the model's gravity is not along
//!   −z of its root, a massless root link (`world`, or `world_1`… if that name is taken) whose z
//!   is up is welded to the model's root, so other tools get the direction right;
//!   `world_link="…"` names it, and rigidtree drops it again on import.
//! - `<link_frame link="…" xyz rpy/>`: a re-rooted body whose link frame differs from its joint
//!   frame is written at the joint frame (the dynamics do not depend on it); the link frame is
//!   kept here.
//!
//! A floating base is written as a massless `world` link and a `floating` joint to the root
//! (named as the model's free-flyer), which rigidtree reads back as the same free-flyer.
//!
//! [`export`] returns, beside the text, one warning per thing other tools will see differently.
//! Left out: `<mimic>` tags (mimic joints are imported as independent joints), visuals,
//! collisions, transmissions and `<gazebo>` blocks (the model keeps no geometry).
use super::{rotation_about, rpy_from_rotation, JointKind, Model, STANDARD_GRAVITY};
use crate::algebra::{Inertia, Transform};
use nalgebra::Vector3;
use std::fmt::Write;

/// What the file leaves out, as the comment at its top and the CLI's help say.
pub const LEFT_OUT: &str = "mimic tags (mimic joints were imported as independent joints), \
visuals, collisions, transmissions and gazebo blocks (the model keeps no geometry)";

/// An exported URDF and what other tools will see differently from rigidtree.
#[derive(Clone, Debug)]
pub struct Export {
    /// The URDF text.
    pub urdf: String,
    /// One line per difference for other URDF readers (empty when there is none).
    pub warnings: Vec<String>,
}

fn num(x: f64) -> String {
    format!("{}", x + 0.0)
}

/// `xyz="…" rpy="…"` of a transform, as URDF origins write it.
fn pose_attributes(x: &Transform) -> String {
    let pose = x.to_pose();
    let rpy = rpy_from_rotation(&pose.rotation);
    let t = pose.translation;
    format!(
        r#"xyz="{} {} {}" rpy="{} {} {}""#,
        num(t.x),
        num(t.y),
        num(t.z),
        num(rpy[0]),
        num(rpy[1]),
        num(rpy[2])
    )
}

fn origin(x: &Transform) -> String {
    format!("<origin {}/>", pose_attributes(x))
}

fn vector(v: &Vector3<f64>) -> String {
    format!("{} {} {}", num(v.x), num(v.y), num(v.z))
}

fn link(out: &mut String, name: &str, inertia: Option<&Inertia>) {
    match inertia.filter(|i| i.mass > 0.0) {
        None => writeln!(out, r#"  <link name="{}"/>"#, xml(name)).unwrap(),
        Some(i) => {
            let c = i.com();
            let ic = i.inertia_about_com();
            writeln!(
                out,
                r#"  <link name="{}">
    <inertial>
      <origin xyz="{} {} {}" rpy="0 0 0"/>
      <mass value="{}"/>
      <inertia ixx="{}" ixy="{}" ixz="{}" iyy="{}" iyz="{}" izz="{}"/>
    </inertial>
  </link>"#,
                xml(name),
                num(c.x),
                num(c.y),
                num(c.z),
                num(i.mass),
                num(ic[(0, 0)]),
                num(ic[(0, 1)]),
                num(ic[(0, 2)]),
                num(ic[(1, 1)]),
                num(ic[(1, 2)]),
                num(ic[(2, 2)])
            )
            .unwrap()
        }
    }
}

fn xml(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('"', "&quot;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// The model as URDF text (`robot name` given); see [`export`] for the warnings.
pub fn to_urdf(model: &Model, robot_name: &str) -> String {
    export(model, robot_name).urdf
}

/// A name for the added root link that no link or frame of the model has.
fn unused_name(model: &Model, base: &str) -> String {
    let taken = |n: &str| model.locate(n).is_some();
    if !taken(base) {
        return base.to_string();
    }
    (1..)
        .map(|k| format!("{base}_{k}"))
        .find(|n| !taken(n))
        .expect("an unused name")
}

/// The model as URDF text and what other tools will see differently.
pub fn export(model: &Model, robot_name: &str) -> Export {
    let mut out = String::new();
    let mut warnings = Vec::new();
    writeln!(out, r#"<?xml version="1.0"?>"#).unwrap();
    writeln!(
        out,
        "<!-- Written by rigidtree from a model rooted at {}. Left out: {}. -->",
        xml(model.root_name()),
        LEFT_OUT
    )
    .unwrap();
    writeln!(out, r#"<robot name="{}">"#, xml(robot_name)).unwrap();
    let g = model.gravity();
    let down = -Vector3::z() * g.norm();
    let mut world_link = None;
    if let Some(joint) = model.floating_joint_name() {
        // A floating base: a massless world link and the `floating` joint to the root, which
        // rigidtree (and Pinocchio, RBDL…) read as the free-flyer. Gravity stays in world
        // coordinates (the `<rigidtree gravity>` element when not the default).
        let world = unused_name(model, "world");
        link(&mut out, &world, None);
        writeln!(
            out,
            r#"  <joint name="{}" type="floating"><parent link="{}"/><child link="{}"/></joint>"#,
            xml(joint),
            xml(&world),
            xml(model.root_name())
        )
        .unwrap();
    } else if g.norm() > 0.0 && (g - down).norm() > 1e-12 * g.norm() {
        // R maps root coordinates to world coordinates with R g = −|g| z.
        let from = g.normalize();
        let to = -Vector3::z();
        let axis = from.cross(&to);
        let r = if axis.norm() < 1e-12 {
            rotation_about(&Vector3::x(), core::f64::consts::PI)
        } else {
            rotation_about(&axis.normalize(), from.dot(&to).clamp(-1.0, 1.0).acos())
        };
        let world = unused_name(model, "world");
        link(&mut out, &world, None);
        let weld = Transform::from_pose(&r, &Vector3::zeros());
        writeln!(
            out,
            r#"  <joint name="{0}_to_{1}" type="fixed"><parent link="{0}"/><child link="{1}"/>{2}</joint>"#,
            xml(&world),
            xml(model.root_name()),
            origin(&weld)
        )
        .unwrap();
        warnings.push(format!(
            "gravity is not along -z of the root link \"{}\": the file adds a root link \"{world}\" \
             (z up) for other tools; rigidtree drops it on import",
            model.root_name()
        ));
        world_link = Some(world);
    }
    if (g.norm() - STANDARD_GRAVITY).abs() > 1e-12 * STANDARD_GRAVITY {
        warnings.push(format!(
            "gravity is {} m/s^2 ({} in root coordinates): other tools will assume 9.81 m/s^2 \
             (only rigidtree reads the <rigidtree gravity> element)",
            num(g.norm()),
            vector(&g)
        ));
    }
    let offsets: Vec<_> = model
        .bodies()
        .iter()
        .filter(|b| b.link_offset != Transform::IDENTITY)
        .collect();
    if !offsets.is_empty() {
        warnings.push(format!(
            "{} re-rooted link(s) ({}{}) are written at their joint frames: other tools place \
             those links there (the dynamics are the same; rigidtree restores the link frames)",
            offsets.len(),
            offsets
                .iter()
                .take(3)
                .map(|b| format!("\"{}\"", b.name))
                .collect::<Vec<_>>()
                .join(", "),
            if offsets.len() > 3 { ", …" } else { "" }
        ));
    }
    let default_gravity = g == Vector3::new(0.0, 0.0, -STANDARD_GRAVITY);
    if !default_gravity || !offsets.is_empty() {
        writeln!(
            out,
            "  <!-- For rigidtree (other URDF readers skip this element): the gravity vector in root \
             coordinates, the root link added for other tools, the link frames of re-rooted bodies. -->"
        )
        .unwrap();
        write!(out, r#"  <rigidtree gravity="{}""#, vector(&g)).unwrap();
        if let Some(w) = &world_link {
            write!(out, r#" world_link="{}""#, xml(w)).unwrap();
        }
        if offsets.is_empty() {
            writeln!(out, "/>").unwrap();
        } else {
            writeln!(out, ">").unwrap();
            for b in &offsets {
                writeln!(
                    out,
                    r#"    <link_frame link="{}" {}/>"#,
                    xml(&b.name),
                    pose_attributes(&b.link_offset)
                )
                .unwrap();
            }
            writeln!(out, "  </rigidtree>").unwrap();
        }
    }
    link(&mut out, model.root_name(), Some(model.root_inertia()));
    for b in model.bodies() {
        link(&mut out, &b.name, Some(&b.inertia));
    }
    for f in model.frames() {
        link(&mut out, &f.name, None);
    }
    let parent_name =
        |p: Option<usize>| p.map_or(model.root_name(), |p| model.bodies()[p].name.as_str());
    for b in model.bodies() {
        let kind = match (b.joint.kind(), b.limits.position) {
            (JointKind::Prismatic, _) => "prismatic",
            (JointKind::Revolute, Some(_)) => "revolute",
            (JointKind::Revolute, None) => "continuous",
        };
        let a = b.joint.axis();
        let mut limit = String::new();
        if b.limits.position.is_some() || b.limits.effort.is_some() || b.limits.velocity.is_some() {
            limit.push_str("<limit");
            if let Some([lo, hi]) = b.limits.position {
                write!(limit, r#" lower="{}" upper="{}""#, num(lo), num(hi)).unwrap();
            }
            write!(
                limit,
                r#" effort="{}" velocity="{}"/>"#,
                num(b.limits.effort.unwrap_or(0.0)),
                num(b.limits.velocity.unwrap_or(0.0))
            )
            .unwrap();
        }
        writeln!(
            out,
            r#"  <joint name="{}" type="{kind}"><parent link="{}"/><child link="{}"/>{}<axis xyz="{} {} {}"/>{limit}</joint>"#,
            xml(&b.joint_name),
            xml(parent_name(b.parent)),
            xml(&b.name),
            origin(&b.placement),
            num(a.x), num(a.y), num(a.z)
        )
        .unwrap();
    }
    for f in model.frames() {
        writeln!(
            out,
            r#"  <joint name="{0}_fixed" type="fixed"><parent link="{1}"/><child link="{0}"/>{2}</joint>"#,
            xml(&f.name),
            xml(parent_name(f.body)),
            origin(&f.placement)
        )
        .unwrap();
    }
    writeln!(out, "</robot>").unwrap();
    Export {
        urdf: out,
        warnings,
    }
}
