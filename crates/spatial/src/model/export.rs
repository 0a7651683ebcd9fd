//! Export of a model (after re-rooting or locking) as a plain URDF that other tools load with the
//! same dynamics.
//!
//! Every body becomes a link whose frame is the body's joint frame, with its `<inertial>` (CoM and
//! inertia about the CoM, in that frame) and its joint (`revolute`, or `continuous` when it has no
//! position limits; `prismatic`), origin = the joint placement, axis, limits. Named frames become
//! massless links on `fixed` joints. URDF has no gravity: when the model's gravity is not along
//! −z of its root, a massless root link `world` is added whose z is up, welded to the model's root.
//! Re-rooted bodies whose link frame differs from their joint frame are written at the joint frame
//! (the dynamics do not depend on it).
use super::{rotation_about, rpy_from_rotation, JointKind, Model};
use crate::algebra::{Inertia, Transform};
use nalgebra::Vector3;
use std::fmt::Write;

fn num(x: f64) -> String {
    format!("{}", x + 0.0)
}

fn origin(x: &Transform) -> String {
    let pose = x.to_pose();
    let rpy = rpy_from_rotation(&pose.rotation);
    let t = pose.translation;
    format!(
        r#"<origin xyz="{} {} {}" rpy="{} {} {}"/>"#,
        num(t.x),
        num(t.y),
        num(t.z),
        num(rpy[0]),
        num(rpy[1]),
        num(rpy[2])
    )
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

/// The model as URDF text (`robot name` given).
pub fn to_urdf(model: &Model, robot_name: &str) -> String {
    let mut out = String::new();
    writeln!(out, r#"<?xml version="1.0"?>"#).unwrap();
    writeln!(
        out,
        "<!-- Written by rigidtree from a model rooted at {}. -->",
        xml(model.root_name())
    )
    .unwrap();
    writeln!(out, r#"<robot name="{}">"#, xml(robot_name)).unwrap();
    let g = model.gravity();
    let down = -Vector3::z() * g.norm();
    if g.norm() > 0.0 && (g - down).norm() > 1e-12 * g.norm() {
        // R maps root coordinates to world coordinates with R g = −|g| z.
        let from = g.normalize();
        let to = -Vector3::z();
        let axis = from.cross(&to);
        let r = if axis.norm() < 1e-12 {
            rotation_about(&Vector3::x(), core::f64::consts::PI)
        } else {
            rotation_about(&axis.normalize(), from.dot(&to).clamp(-1.0, 1.0).acos())
        };
        link(&mut out, "world", None);
        let weld = Transform::from_pose(&r, &Vector3::zeros());
        writeln!(
            out,
            r#"  <joint name="world_to_{0}" type="fixed"><parent link="world"/><child link="{0}"/>{1}</joint>"#,
            xml(model.root_name()),
            origin(&weld)
        )
        .unwrap();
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
    out
}
