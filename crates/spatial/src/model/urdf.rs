//! URDF import (feature `urdf`, through urdf-rs).
//!
//! - `revolute`, `continuous` (revolute without position limits, one coordinate) and `prismatic`
//!   joints become bodies; `fixed` joints weld their child link into the parent body: inertias
//!   are combined exactly and the child is kept as a named [`Frame`](super::Frame).
//! - The root link (the one link that is no joint's child) is fixed to the world.
//! - `<inertial>` origins (xyz and rpy) are honoured; links without `<inertial>` are massless.
//! - Visual, collision, `<transmission>` and `<gazebo>` elements are ignored.
//! - Refused with an error naming the element: floating and planar (and spherical) joints,
//!   several roots or a cycle, a zero axis, negative mass, a rotational inertia that is not
//!   positive semi-definite, NaN or infinite numbers, a missing file. XML that urdf-rs refuses
//!   (an unclosed or mismatched element, a missing attribute, a number that does not parse) is
//!   an error naming the line, the column and the element.
//! - Warned about: a `<mimic>` joint (loaded as an independent joint) and an inertia that breaks
//!   the triangle inequality (an error with [`UrdfOptions::strict`]).
use super::builder::{check_inertia, triangle_inequality_violation};
use super::{
    rotation_from_rpy, BodySpec, FrameSpec, Joint, JointKind, JointLimits, Model, ModelBuilder,
};
use crate::algebra::{Inertia, Transform};
use nalgebra::{Matrix3, Vector3};
use std::collections::{HashMap, HashSet};
use std::fmt;
use std::path::Path;

/// Import options.
#[derive(Clone, Debug, Default)]
pub struct UrdfOptions {
    /// Treat an inertia that breaks the triangle inequality as an error, not a warning.
    pub strict: bool,
}

/// A URDF import error: one line naming the file (when known) and the element at fault.
#[derive(Clone, Debug, PartialEq)]
pub struct UrdfError {
    /// The file, if the URDF came from one.
    pub file: Option<String>,
    /// What is wrong, naming the link or joint.
    pub message: String,
}

impl fmt::Display for UrdfError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.file {
            Some(file) => write!(f, "{file}: {}", self.message),
            None => f.write_str(&self.message),
        }
    }
}

impl std::error::Error for UrdfError {}

/// A model and the warnings its import produced.
#[derive(Clone, Debug)]
pub struct Imported {
    /// The model.
    pub model: Model,
    /// Warnings, one line each (mimic joints, triangle inequality).
    pub warnings: Vec<String>,
}

/// Imports a URDF file (warnings dropped; see [`from_file_with`]).
pub fn from_file(path: impl AsRef<Path>) -> Result<Model, UrdfError> {
    from_file_with(path, &UrdfOptions::default()).map(|i| i.model)
}

/// Imports a URDF file with options, returning the warnings too.
pub fn from_file_with(
    path: impl AsRef<Path>,
    options: &UrdfOptions,
) -> Result<Imported, UrdfError> {
    let path = path.as_ref();
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| UrdfError {
        file: Some(file.clone()),
        message: format!("cannot read: {e}"),
    })?;
    from_str_with(&text, options).map_err(|mut e| {
        e.file = Some(file);
        e
    })
}

/// Imports URDF text (warnings dropped).
pub fn from_str(text: &str) -> Result<Model, UrdfError> {
    from_str_with(text, &UrdfOptions::default()).map(|i| i.model)
}

fn err(message: impl Into<String>) -> UrdfError {
    UrdfError {
        file: None,
        message: message.into(),
    }
}

fn finite3(v: &[f64; 3], element: &str, what: &str) -> Result<Vector3<f64>, UrdfError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(Vector3::new(v[0], v[1], v[2]))
    } else {
        Err(err(format!("{element}: {what} is not a finite number")))
    }
}

fn pose_transform(pose: &urdf_rs::Pose, element: &str) -> Result<Transform, UrdfError> {
    let xyz = finite3(&pose.xyz.0, element, "origin xyz")?;
    let rpy = finite3(&pose.rpy.0, element, "origin rpy")?;
    Ok(Transform::from_pose(
        &rotation_from_rpy(rpy.x, rpy.y, rpy.z),
        &xyz,
    ))
}

/// The inertia of a URDF link in its own frame.
fn link_inertia(
    link: &urdf_rs::Link,
    options: &UrdfOptions,
    warnings: &mut Vec<String>,
) -> Result<Inertia, UrdfError> {
    let name = format!("link \"{}\"", link.name);
    let inertial = &link.inertial;
    let m = inertial.mass.value;
    if !m.is_finite() {
        return Err(err(format!("{name}: mass is not a finite number")));
    }
    if m < 0.0 {
        return Err(err(format!("{name}: negative mass {m}")));
    }
    let i = &inertial.inertia;
    let t = [i.ixx, i.ixy, i.ixz, i.iyy, i.iyz, i.izz];
    if !t.iter().all(|x| x.is_finite()) {
        return Err(err(format!("{name}: inertia is not a finite number")));
    }
    let tensor = Matrix3::new(
        i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz,
    );
    let com = finite3(&inertial.origin.xyz.0, &name, "inertial origin xyz")?;
    let rpy = finite3(&inertial.origin.rpy.0, &name, "inertial origin rpy")?;
    let r = rotation_from_rpy(rpy.x, rpy.y, rpy.z);
    let inertia = Inertia::from_com(m, com, r * tensor * r.transpose());
    check_inertia(&link.name, &inertia).map_err(|e| err(e.to_string()))?;
    if let Some(p) = triangle_inequality_violation(&inertia) {
        let msg = format!(
            "{name}: principal moments {:.6e}, {:.6e}, {:.6e} break the triangle inequality",
            p[0], p[1], p[2]
        );
        if options.strict {
            return Err(err(msg));
        }
        warnings.push(msg);
    }
    Ok(inertia)
}

/// Imports URDF text with options.
pub fn from_str_with(text: &str, options: &UrdfOptions) -> Result<Imported, UrdfError> {
    check_nesting(text)?;
    let robot = urdf_rs::read_from_string(text).map_err(|e| malformed(text, &e.to_string()))?;
    let mut warnings = Vec::new();
    if robot.links.is_empty() {
        return Err(err("the URDF has no link"));
    }
    let mut link_names = HashSet::new();
    for l in &robot.links {
        if !link_names.insert(l.name.as_str()) {
            return Err(err(format!("duplicate link \"{}\"", l.name)));
        }
    }
    let mut joint_names = HashSet::new();
    let mut parent_joint: HashMap<&str, &urdf_rs::Joint> = HashMap::new();
    for j in &robot.joints {
        if !joint_names.insert(j.name.as_str()) {
            return Err(err(format!("duplicate joint \"{}\"", j.name)));
        }
        for l in [&j.parent.link, &j.child.link] {
            if !link_names.contains(l.as_str()) {
                return Err(err(format!("joint \"{}\": unknown link \"{l}\"", j.name)));
            }
        }
        if let Some(other) = parent_joint.insert(j.child.link.as_str(), j) {
            return Err(err(format!(
                "link \"{}\" is the child of two joints, \"{}\" and \"{}\" (a closed loop)",
                j.child.link, other.name, j.name
            )));
        }
    }
    let roots: Vec<&str> = robot
        .links
        .iter()
        .map(|l| l.name.as_str())
        .filter(|l| !parent_joint.contains_key(l))
        .collect();
    match roots.len() {
        1 => {}
        0 => return Err(err(cycle_message(&robot.links, &parent_joint))),
        _ => {
            return Err(err(format!(
                "several root links: {}",
                roots
                    .iter()
                    .map(|r| format!("\"{r}\""))
                    .collect::<Vec<_>>()
                    .join(", ")
            )))
        }
    }
    let root = roots[0];
    // Every link must reach the root by following parents (else there is a cycle).
    for l in &robot.links {
        let mut cur = l.name.as_str();
        let mut steps = 0;
        while let Some(j) = parent_joint.get(cur) {
            cur = j.parent.link.as_str();
            steps += 1;
            if steps > robot.links.len() {
                return Err(err(format!("link \"{}\" is on a cycle of joints", l.name)));
            }
        }
    }
    let links: HashMap<&str, &urdf_rs::Link> =
        robot.links.iter().map(|l| (l.name.as_str(), l)).collect();

    // For every link: the moving body (or root) it belongs to, and its placement in that body.
    // Resolved in depth-first order from the root following document order of the joints.
    let mut children: HashMap<&str, Vec<&urdf_rs::Joint>> = HashMap::new();
    for j in &robot.joints {
        children.entry(j.parent.link.as_str()).or_default().push(j);
    }
    struct Owner<'a> {
        body: &'a str,
        placement: Transform, // owner body frame → this link frame
    }
    let mut owner: HashMap<&str, Owner> = HashMap::new();
    owner.insert(
        root,
        Owner {
            body: root,
            placement: Transform::IDENTITY,
        },
    );
    let mut inertia: HashMap<&str, Inertia> = HashMap::new();
    inertia.insert(root, link_inertia(links[root], options, &mut warnings)?);
    let mut bodies: Vec<BodySpec> = Vec::new();
    let mut frames: Vec<FrameSpec> = Vec::new();
    let mut stack: Vec<&str> = vec![root];
    let mut order: Vec<&str> = Vec::new();
    while let Some(link) = stack.pop() {
        order.push(link);
        if let Some(js) = children.get(link) {
            for j in js.iter().rev() {
                stack.push(j.child.link.as_str());
            }
        }
        if link == root {
            continue;
        }
        let j = parent_joint[link];
        let jname = format!("joint \"{}\"", j.name);
        let origin = pose_transform(&j.origin, &jname)?;
        let parent_owner = &owner[j.parent.link.as_str()];
        let placement = origin.compose(&parent_owner.placement);
        let parent_body = parent_owner.body;
        let own = link_inertia(links[link], options, &mut warnings)?;
        if j.mimic.is_some() {
            warnings.push(format!(
                "{jname}: <mimic> is not supported yet; loaded as an independent joint"
            ));
        }
        let kind = match j.joint_type {
            urdf_rs::JointType::Fixed => None,
            urdf_rs::JointType::Revolute | urdf_rs::JointType::Continuous => {
                Some(JointKind::Revolute)
            }
            urdf_rs::JointType::Prismatic => Some(JointKind::Prismatic),
            ref other => {
                return Err(err(format!(
                    "{jname}: {} joints are not supported",
                    format!("{other:?}").to_lowercase()
                )))
            }
        };
        match kind {
            None => {
                // Weld: the link's inertia moves into its owner body, the link becomes a frame.
                let into_owner = own.transform_to_parent(&placement);
                *inertia.get_mut(parent_body).expect("owner inertia") += into_owner;
                owner.insert(
                    link,
                    Owner {
                        body: parent_body,
                        placement,
                    },
                );
                frames.push(FrameSpec {
                    name: link.to_string(),
                    parent: parent_body.to_string(),
                    placement,
                });
            }
            Some(kind) => {
                let axis = finite3(&j.axis.xyz.0, &jname, "axis")?;
                let joint = Joint::with_kind(kind, axis)
                    .ok_or_else(|| err(format!("{jname}: axis is zero")))?;
                let lim = &j.limit;
                for (what, v) in [
                    ("lower limit", lim.lower),
                    ("upper limit", lim.upper),
                    ("effort limit", lim.effort),
                    ("velocity limit", lim.velocity),
                ] {
                    if v.is_nan() {
                        return Err(err(format!("{jname}: {what} is not a number")));
                    }
                }
                let position = match j.joint_type {
                    urdf_rs::JointType::Continuous => None,
                    _ if lim.lower.is_finite()
                        && lim.upper.is_finite()
                        && !(lim.lower == 0.0 && lim.upper == 0.0) =>
                    {
                        if lim.lower > lim.upper {
                            return Err(err(format!(
                                "{jname}: lower limit {} is above upper limit {}",
                                lim.lower, lim.upper
                            )));
                        }
                        Some([lim.lower, lim.upper])
                    }
                    _ => None,
                };
                let positive = |v: f64| (v.is_finite() && v > 0.0).then_some(v);
                let limits = JointLimits {
                    position,
                    velocity: positive(lim.velocity),
                    effort: positive(lim.effort),
                };
                owner.insert(
                    link,
                    Owner {
                        body: link,
                        placement: Transform::IDENTITY,
                    },
                );
                inertia.insert(link, own);
                bodies.push(BodySpec {
                    name: link.to_string(),
                    joint_name: j.name.clone(),
                    joint,
                    parent: parent_body.to_string(),
                    placement,
                    inertia: Inertia::ZERO,
                    limits,
                });
            }
        }
    }
    let _ = order;
    let mut builder = ModelBuilder::new(root).root_inertia(inertia[root]);
    for mut b in bodies {
        b.inertia = inertia[b.name.as_str()];
        builder.push_body(b);
    }
    for f in frames {
        builder.push_frame(f);
    }
    let model = builder.build().map_err(|e| err(e.to_string()))?;
    Ok(Imported { model, warnings })
}

/// Real URDFs nest fewer than ten elements deep; the XML parser below recurses per level, so a
/// pathological depth would overflow the stack (an abort, not an error). Refuse it first.
const MAX_NESTING: usize = 256;

fn check_nesting(text: &str) -> Result<(), UrdfError> {
    let bytes = text.as_bytes();
    let mut depth: usize = 0;
    let mut i = 0;
    while let Some(k) = bytes[i..].iter().position(|&b| b == b'<') {
        let start = i + k;
        let end = bytes[start..]
            .iter()
            .position(|&b| b == b'>')
            .map_or(bytes.len(), |e| start + e);
        let tag = &bytes[start..end];
        match tag.get(1) {
            Some(b'/') => depth = depth.saturating_sub(1),
            Some(b'!') | Some(b'?') => {}
            _ if tag.last() == Some(&b'/') => {}
            _ => {
                depth += 1;
                if depth > MAX_NESTING {
                    return Err(err(format!(
                        "malformed URDF: elements nested deeper than {MAX_NESTING} levels"
                    )));
                }
            }
        }
        i = end.min(bytes.len().saturating_sub(1)) + 1;
        if i >= bytes.len() {
            break;
        }
    }
    Ok(())
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// "no root link" with the cycle named: every link is some joint's child, so following parents
/// from any link comes back to a link already seen.
fn cycle_message(links: &[urdf_rs::Link], parent_joint: &HashMap<&str, &urdf_rs::Joint>) -> String {
    let mut seen: HashMap<&str, usize> = HashMap::new();
    let mut path: Vec<&str> = Vec::new();
    let mut cur = links.first().map(|l| l.name.as_str());
    while let Some(link) = cur {
        if let Some(&start) = seen.get(link) {
            let cycle = &path[start..];
            let quoted = |names: &mut dyn Iterator<Item = &str>| {
                names
                    .map(|n| format!("\"{n}\""))
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            let joints = quoted(
                &mut cycle
                    .iter()
                    .filter_map(|l| parent_joint.get(l))
                    .map(|j| j.name.as_str()),
            );
            let links = quoted(&mut cycle.iter().copied());
            return format!("no root link: joints {joints} form a cycle through links {links}");
        }
        seen.insert(link, path.len());
        path.push(link);
        cur = parent_joint.get(link).map(|j| j.parent.link.as_str());
    }
    "no root link: the joints form a cycle".into()
}

/// The error for a URDF that urdf-rs refuses. Its XML builder and its deserializer do not say
/// where the problem is; for those messages the text is scanned here (only after the failure,
/// so a file urdf-rs accepts is never refused by this scan) to name the line, the column and
/// the element.
fn malformed(text: &str, message: &str) -> UrdfError {
    let message = one_line(message);
    let located = if text.trim().is_empty() {
        Some("empty file: a URDF is a <robot> element".to_string())
    } else if message.contains("Line:") {
        None // the XML parser's own message names the line and column
    } else {
        locate(text, &message)
    };
    match located {
        Some(m) => err(format!("malformed URDF: {}", one_line(&m))),
        None => err(format!("malformed URDF: {message}")),
    }
}

/// One element of the text: name, start offset, attributes (name, value, value offset) and its
/// parent element.
struct Element<'a> {
    name: &'a str,
    at: usize,
    attributes: Vec<(&'a str, &'a str, usize)>,
    parent: Option<usize>,
}

impl Element<'_> {
    fn attribute(&self, name: &str) -> Option<&str> {
        self.attributes
            .iter()
            .find(|(n, _, _)| *n == name)
            .map(|(_, v, _)| *v)
    }

    /// `<joint name="j">`, or `<mass>` for an element without a name.
    fn label(&self) -> String {
        match self.attribute("name") {
            Some(n) => format!("<{} name=\"{n}\">", self.name),
            None => format!("<{}>", self.name),
        }
    }
}

/// `line L, column C` (both from 1; columns count characters) of a byte offset.
fn position(text: &str, at: usize) -> String {
    let mut at = at.min(text.len());
    while !text.is_char_boundary(at) {
        at -= 1;
    }
    let before = &text[..at];
    let line = before.bytes().filter(|&b| b == b'\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |k| k + 1);
    let column = before[line_start..].chars().count() + 1;
    format!("line {line}, column {column}")
}

/// The elements of `text` in document order, or the first structural problem (an unclosed tag,
/// comment or quote, a closing tag that does not match) as a message naming its position.
/// Linear in the text, no recursion, no panic on any input.
fn scan_elements(text: &str) -> Result<Vec<Element<'_>>, String> {
    let bytes = text.as_bytes();
    let mut elements: Vec<Element> = Vec::new();
    let mut open: Vec<usize> = Vec::new();
    let mut i = 0;
    let name_end = |from: usize| {
        let mut k = from;
        while k < bytes.len()
            && !bytes[k].is_ascii_whitespace()
            && !matches!(bytes[k], b'>' | b'/' | b'=' | b'<')
        {
            k += 1;
        }
        k
    };
    while let Some(k) = bytes[i..].iter().position(|&b| b == b'<') {
        let start = i + k;
        let rest = &text[start..];
        let skip_to = |end: &str, what: &str| -> Result<usize, String> {
            rest.find(end)
                .map(|e| start + e + end.len())
                .ok_or_else(|| format!("{}: {what} is not closed", position(text, start)))
        };
        if rest.starts_with("<!--") {
            i = skip_to("-->", "the comment")?;
        } else if rest.starts_with("<![CDATA[") {
            i = skip_to("]]>", "the CDATA section")?;
        } else if rest.starts_with("<?") {
            i = skip_to("?>", "the processing instruction")?;
        } else if rest.starts_with("<!") {
            i = skip_to(">", "the declaration")?;
        } else if rest.starts_with("</") {
            let end = name_end(start + 2);
            let name = &text[start + 2..end];
            let close = bytes[end..]
                .iter()
                .position(|&b| b == b'>')
                .map(|e| end + e);
            let Some(close) = close else {
                return Err(format!("{}: </{name} is not closed", position(text, start)));
            };
            match open.pop() {
                None => {
                    return Err(format!(
                        "{}: </{name}> closes no open element",
                        position(text, start)
                    ))
                }
                Some(e) if elements[e].name != name => {
                    return Err(format!(
                        "{}: </{name}> does not close {} ({})",
                        position(text, start),
                        elements[e].label(),
                        position(text, elements[e].at)
                    ))
                }
                Some(_) => {}
            }
            i = close + 1;
        } else {
            let end = name_end(start + 1);
            let name = &text[start + 1..end];
            if name.is_empty() {
                return Err(format!(
                    "{}: \"<\" does not start a tag",
                    position(text, start)
                ));
            }
            let mut element = Element {
                name,
                at: start,
                attributes: Vec::new(),
                parent: open.last().copied(),
            };
            let mut k = end;
            let self_closing;
            loop {
                while k < bytes.len() && bytes[k].is_ascii_whitespace() {
                    k += 1;
                }
                match bytes.get(k) {
                    None | Some(b'<') => {
                        return Err(format!(
                            "{}: the tag <{name} is not closed by \">\"",
                            position(text, start)
                        ))
                    }
                    Some(b'>') => {
                        self_closing = false;
                        k += 1;
                        break;
                    }
                    Some(b'/') if bytes.get(k + 1) == Some(&b'>') => {
                        self_closing = true;
                        k += 2;
                        break;
                    }
                    Some(_) => {
                        let a_end = name_end(k).max(k + 1);
                        let a_name = &text[k..a_end.min(text.len())];
                        let mut v = a_end;
                        while v < bytes.len() && bytes[v].is_ascii_whitespace() {
                            v += 1;
                        }
                        if bytes.get(v) != Some(&b'=') {
                            return Err(format!(
                                "{}: <{name}: {a_name:?} is not an attribute (name=\"value\")",
                                position(text, k)
                            ));
                        }
                        v += 1;
                        while v < bytes.len() && bytes[v].is_ascii_whitespace() {
                            v += 1;
                        }
                        match bytes.get(v) {
                            Some(&q) if q == b'"' || q == b'\'' => {
                                let Some(close) = bytes[v + 1..].iter().position(|&b| b == q)
                                else {
                                    return Err(format!(
                                        "{}: the quoted value of attribute \"{a_name}\" is not closed",
                                        position(text, v)
                                    ));
                                };
                                let value = &text[v + 1..v + 1 + close];
                                element.attributes.push((a_name, value, v + 1));
                                k = v + 1 + close + 1;
                            }
                            _ => {
                                return Err(format!(
                                    "{}: the value of attribute \"{a_name}\" is not quoted",
                                    position(text, v)
                                ))
                            }
                        }
                    }
                }
            }
            elements.push(element);
            if !self_closing {
                open.push(elements.len() - 1);
            }
            i = k;
        }
        if i >= bytes.len() {
            break;
        }
    }
    if let Some(&e) = open.last() {
        return Err(format!(
            "{}: {} is not closed",
            position(text, elements[e].at),
            elements[e].label()
        ));
    }
    if elements.is_empty() {
        return Err("no XML element: a URDF is a <robot> element".into());
    }
    Ok(elements)
}

/// Required attributes and child elements of the URDF elements urdf-rs insists on.
const REQUIRED: &[(&str, &[&str], &[&str])] = &[
    ("link", &["name"], &[]),
    ("joint", &["name", "type"], &["parent", "child"]),
    ("inertial", &[], &["mass", "inertia"]),
    ("limit", &["effort", "velocity"], &[]),
    ("axis", &["xyz"], &[]),
    ("parent", &["link"], &[]),
    ("child", &["link"], &[]),
    ("mass", &["value"], &[]),
    ("inertia", &["ixx", "ixy", "ixz", "iyy", "iyz", "izz"], &[]),
    ("mesh", &["filename"], &[]),
    ("box", &["size"], &[]),
    ("cylinder", &["radius", "length"], &[]),
    ("sphere", &["radius"], &[]),
    ("material", &["name"], &[]),
];

/// Attributes holding one number.
const SCALAR: &[&str] = &[
    "value",
    "ixx",
    "ixy",
    "ixz",
    "iyy",
    "iyz",
    "izz",
    "lower",
    "upper",
    "effort",
    "velocity",
    "damping",
    "friction",
    "radius",
    "length",
    "multiplier",
    "offset",
    "soft_lower_limit",
    "soft_upper_limit",
    "k_position",
    "k_velocity",
    "rising",
    "falling",
];

/// Attributes holding several numbers separated by white space.
const VECTOR: &[&str] = &["xyz", "rpy", "size", "scale", "rgba", "quat_xyzw"];

/// Where urdf-rs's location-less message comes from, as `line L, column C: <element>: what`.
fn locate(text: &str, message: &str) -> Option<String> {
    let elements = match scan_elements(text) {
        Ok(elements) => elements,
        Err(problem) => return Some(problem),
    };
    let what = message.strip_prefix("custom: ").unwrap_or(message);
    let at = |e: &Element, offset: usize, what: String| {
        Some(format!("{}: {}: {what}", position(text, offset), e.label()))
    };
    if let Some(field) = between(what, "missing field `", "`") {
        let has_child: HashSet<(usize, &str)> = elements
            .iter()
            .filter_map(|c| c.parent.map(|p| (p, c.name)))
            .collect();
        for (index, e) in elements.iter().enumerate() {
            let Some((_, attributes, children)) = REQUIRED.iter().find(|r| r.0 == e.name) else {
                continue;
            };
            let lacks_attribute = attributes.contains(&field) && e.attribute(field).is_none();
            let lacks_child = children.contains(&field) && !has_child.contains(&(index, field));
            if lacks_attribute {
                return at(e, e.at, format!("no {field} attribute"));
            }
            if lacks_child {
                return at(e, e.at, format!("no <{field}> element"));
            }
        }
    } else if what.starts_with("invalid float literal")
        || what.contains("is not a valid float")
        || what.contains("cannot parse float")
    {
        for e in &elements {
            for (name, value, offset) in &e.attributes {
                let bad = if SCALAR.contains(name) {
                    value.trim().parse::<f64>().is_err()
                } else {
                    VECTOR.contains(name)
                        && value.split_whitespace().any(|v| v.parse::<f64>().is_err())
                };
                if bad {
                    return at(e, *offset, format!("{name}=\"{value}\" is not a number"));
                }
            }
        }
    } else if let Some(value) = between(what, " for [", "]") {
        // "Wrong vector element count, expected 3 found 2 for [0 0 x]"
        let problem = what.split(" for [").next().unwrap_or(what).to_lowercase();
        for e in &elements {
            for (name, v, offset) in &e.attributes {
                if v.trim() == value.trim() {
                    return at(e, *offset, format!("{name}=\"{v}\": {problem}"));
                }
            }
        }
    } else if let Some(variant) = between(what, "unknown variant `", "`") {
        for e in &elements {
            for (name, value, offset) in &e.attributes {
                if value.trim() == variant {
                    let expected = what.split_once(", expected").map_or("", |(_, x)| x);
                    return at(
                        e,
                        *offset,
                        format!("{name}=\"{value}\" is unknown (expected{expected})"),
                    );
                }
            }
        }
    }
    None
}

/// The text between the first `open` and the next `close`.
fn between<'a>(s: &'a str, open: &str, close: &str) -> Option<&'a str> {
    let (_, rest) = s.split_once(open)?;
    rest.split_once(close).map(|(inner, _)| inner)
}
