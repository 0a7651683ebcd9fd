//! URDF import (feature `urdf`).
//!
//! - `revolute`, `continuous` (revolute without position limits, one coordinate) and `prismatic`
//!   joints become bodies; `fixed` joints weld their child link into the parent body: inertias
//!   are combined exactly and the child is kept as a named [`Frame`](super::Frame).
//! - The root link (the one link that is no joint's child) is fixed to the world.
//! - Only what the dynamics reads can make a file invalid: the links' `<inertial>` (`<origin>`,
//!   `<mass>`, `<inertia>`) and the joints' `type`, `<origin>`, `<axis>`, `<limit>`,
//!   `<parent>`, `<child>` and `<mimic>`. Everything else — `<visual>`, `<collision>`,
//!   `<material>`, `<texture>`, `<gazebo>`, `<transmission>`, `<sensor>`, `<dynamics>`,
//!   `<safety_controller>`, `<calibration>`, unknown elements and attributes, comments,
//!   processing instructions, a DOCTYPE — is skipped unread.
//! - Defaults as urdfdom's: origins 0, axis `1 0 0`, limits absent; an `<inertia>` without its
//!   products (`ixy`, `ixz`, `iyz`) has them 0, an `<inertial>` without `<inertia>` is a point
//!   mass, a link without `<inertial>` is massless.
//! - Refused, naming the line, the column and the element: XML that does not parse; a missing
//!   `name`, `type`, `<parent>`, `<child>` or `<mass>`; a number that does not parse (a xacro
//!   expression `${…}` says to run xacro first); floating, planar and spherical joints (models are
//!   fixed-base trees: the message points to `--root`); a zero axis; negative mass; NaN or
//!   infinite numbers; reversed limits; duplicate names, unknown links, a link with two parents.
//!   Refused as a whole: no link, several roots, a cycle, a missing file.
//! - Warned about (an error with [`UrdfOptions::strict`]): a rotational inertia that breaks the
//!   triangle inequality or is not positive semi-definite (kept as written, so results agree with
//!   Pinocchio and RBDL, which load such files; a joint-space inertia that is then not positive
//!   definite is reported by the factorisations' pivot errors). Warned about always: a `<mimic>`
//!   joint (loaded as an independent joint).
//! - A `<rigidtree>` element (written by [`export`](super::export), ignored by other URDF readers)
//!   restores what URDF cannot say: the gravity vector, the link frames of re-rooted bodies and
//!   which root link the export added for other tools.
//!
//! The XML is read with quick-xml's pull parser ([`xml`]), not with the urdf-rs crate that this
//! reader replaces: urdf-rs deserialises every element strictly (a `<texture/>` or a `<mesh/>`
//! without `filename` refused the whole robot, with a message naming neither the line nor the
//! element) and recursed per nesting level. quick-xml rather than roxmltree: roxmltree is a
//! strict XML parser and refuses what urdfdom (TinyXML) and therefore Pinocchio load — comments
//! containing `--` (`<!-- ---- -->` rules are common), undeclared namespace prefixes (old
//! `<gazebo>` blocks), an XML declaration after a blank line; quick-xml checks the syntax of each
//! tag and leaves the rest to the reader, which is what a URDF loader needs.
pub mod visual;
mod xml;

use super::builder::{check_inertia, indefinite_inertia, triangle_inequality_violation};
use super::{
    rotation_from_rpy, BodySpec, FrameSpec, Joint, JointKind, JointLimits, Model, ModelBuilder,
};
use crate::algebra::{Inertia, Transform};
use nalgebra::{Matrix3, Vector3};
use std::collections::{HashMap, HashSet};
use std::fmt;
use std::path::Path;
use xml::Document;

/// Import options.
#[derive(Clone, Debug, Default)]
pub struct UrdfOptions {
    /// Treat an implausible rotational inertia (not positive semi-definite, or breaking the
    /// triangle inequality) as an error, not a warning.
    pub strict: bool,
}

/// A URDF import error: one line naming the file (when known) and the element at fault.
#[derive(Clone, Debug, PartialEq)]
pub struct UrdfError {
    /// The file, if the URDF came from one.
    pub file: Option<String>,
    /// What is wrong, naming the line, the column and the link or joint.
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
    /// Warnings, one line each (mimic joints, implausible inertias).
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

/// Imports URDF text with options.
pub fn from_str_with(text: &str, options: &UrdfOptions) -> Result<Imported, UrdfError> {
    if text.trim().is_empty() {
        return Err(malformed("empty file: a URDF is a <robot> element"));
    }
    let doc = Document::parse(text).map_err(malformed)?;
    let robot = read_robot(&doc)?;
    let tree = Tree::new(&doc, &robot)?;
    let mut warnings = Vec::new();
    let model = assemble(&doc, &robot, &tree, options, &mut warnings)?;
    Ok(Imported { model, warnings })
}

fn err(message: impl Into<String>) -> UrdfError {
    UrdfError {
        file: None,
        message: message.into(),
    }
}

/// An error in the XML or in the shape of an element (a missing attribute, a number that does
/// not parse): `malformed URDF: line L, column C: <element>: what`.
fn malformed(message: impl fmt::Display) -> UrdfError {
    err(format!("malformed URDF: {message}"))
}

// ---------------------------------------------------------------------------------------------
// The elements the dynamics reads, with where they are.

/// `<origin xyz rpy>` (both default 0) and the element it came from.
#[derive(Clone, Copy, Default)]
struct Pose {
    xyz: [f64; 3],
    rpy: [f64; 3],
    element: Option<usize>,
}

/// A `<link>`: its name and its `<inertial>`.
struct LinkElement {
    name: String,
    element: usize,
    inertial: Option<Inertial>,
}

/// An `<inertial>`: origin, mass, the six tensor entries `ixx ixy ixz iyy iyz izz`.
struct Inertial {
    element: usize,
    origin: Pose,
    mass: f64,
    mass_element: usize,
    tensor: [f64; 6],
    tensor_element: Option<usize>,
}

#[derive(Clone, Copy, PartialEq, Eq, Debug)]
enum JointType {
    Revolute,
    Continuous,
    Prismatic,
    Fixed,
    Floating,
    Planar,
    Spherical,
}

const JOINT_TYPES: [(&str, JointType); 7] = [
    ("revolute", JointType::Revolute),
    ("continuous", JointType::Continuous),
    ("prismatic", JointType::Prismatic),
    ("fixed", JointType::Fixed),
    ("floating", JointType::Floating),
    ("planar", JointType::Planar),
    ("spherical", JointType::Spherical),
];

/// A `<joint>`.
struct JointElement {
    name: String,
    element: usize,
    kind: JointType,
    parent: String,
    parent_element: usize,
    child: String,
    child_element: usize,
    origin: Pose,
    axis: [f64; 3],
    axis_element: Option<usize>,
    /// lower, upper, effort, velocity (absent: 0, as urdfdom).
    limit: [f64; 4],
    limit_element: Option<usize>,
    mimic: bool,
}

/// The `<rigidtree>` element of an export.
#[derive(Default)]
struct Extras {
    gravity: Option<Vector3<f64>>,
    /// A root link that the export added for other tools (gravity along their −z).
    world_link: Option<String>,
    /// `L_X_B` of re-rooted bodies, by link name.
    link_offsets: HashMap<String, Transform>,
}

struct Robot {
    links: Vec<LinkElement>,
    joints: Vec<JointElement>,
    extras: Extras,
}

fn read_robot(doc: &Document) -> Result<Robot, UrdfError> {
    let root = 0;
    if doc.elements[root].name != "robot" {
        return Err(malformed(
            doc.error(root, "the root element is not <robot>"),
        ));
    }
    let links = doc
        .children(root, "link")
        .map(|l| read_link(doc, l))
        .collect::<Result<Vec<_>, _>>()?;
    let joints = doc
        .children(root, "joint")
        .map(|j| read_joint(doc, j))
        .collect::<Result<Vec<_>, _>>()?;
    let extras = match doc.child(root, "rigidtree") {
        Some(e) => read_extras(doc, e)?,
        None => Extras::default(),
    };
    Ok(Robot {
        links,
        joints,
        extras,
    })
}

fn read_pose(doc: &Document, parent: usize) -> Result<Pose, UrdfError> {
    let Some(o) = doc.child(parent, "origin") else {
        return Ok(Pose::default());
    };
    Ok(Pose {
        xyz: doc
            .vector3(o, "xyz")
            .map_err(malformed)?
            .unwrap_or_default(),
        rpy: doc
            .vector3(o, "rpy")
            .map_err(malformed)?
            .unwrap_or_default(),
        element: Some(o),
    })
}

/// A child element that must be there.
fn required_child(doc: &Document, e: usize, name: &str) -> Result<usize, UrdfError> {
    doc.child(e, name)
        .ok_or_else(|| malformed(doc.error(e, format_args!("no <{name}> element"))))
}

fn read_link(doc: &Document, l: usize) -> Result<LinkElement, UrdfError> {
    let name = doc.required(l, "name").map_err(malformed)?.into_owned();
    let inertial = match doc.child(l, "inertial") {
        None => None,
        Some(i) => {
            let m = required_child(doc, i, "mass")?;
            let mass = doc.number(m, "value").map_err(malformed)?;
            let mass = mass.ok_or_else(|| malformed(doc.error(m, "no value attribute")))?;
            let mut tensor = [0.0; 6];
            let tensor_element = doc.child(i, "inertia");
            if let Some(t) = tensor_element {
                for (k, (entry, required)) in [
                    ("ixx", true),
                    ("ixy", false),
                    ("ixz", false),
                    ("iyy", true),
                    ("iyz", false),
                    ("izz", true),
                ]
                .into_iter()
                .enumerate()
                {
                    match doc.number(t, entry).map_err(malformed)? {
                        Some(v) => tensor[k] = v,
                        None if required => {
                            return Err(malformed(
                                doc.error(t, format_args!("no {entry} attribute")),
                            ))
                        }
                        None => {}
                    }
                }
            }
            Some(Inertial {
                element: i,
                origin: read_pose(doc, i)?,
                mass,
                mass_element: m,
                tensor,
                tensor_element,
            })
        }
    };
    Ok(LinkElement {
        name,
        element: l,
        inertial,
    })
}

fn read_joint(doc: &Document, j: usize) -> Result<JointElement, UrdfError> {
    let name = doc.required(j, "name").map_err(malformed)?.into_owned();
    let type_name = doc.required(j, "type").map_err(malformed)?;
    let kind = JOINT_TYPES
        .iter()
        .find(|(t, _)| *t == type_name.trim())
        .map(|(_, k)| *k)
        .ok_or_else(|| {
            let expected = JOINT_TYPES
                .iter()
                .map(|(t, _)| format!("`{t}`"))
                .collect::<Vec<_>>()
                .join(", ");
            malformed(doc.error_at(
                j,
                doc.at(j, "type"),
                format_args!("type=\"{type_name}\" is unknown (expected one of {expected})"),
            ))
        })?;
    let link_of = |element: &str| -> Result<(String, usize), UrdfError> {
        let e = required_child(doc, j, element)?;
        let link = doc.required(e, "link").map_err(malformed)?.into_owned();
        Ok((link, e))
    };
    let (parent, parent_element) = link_of("parent")?;
    let (child, child_element) = link_of("child")?;
    let axis_element = doc.child(j, "axis");
    let axis = match axis_element {
        Some(a) => doc.vector3(a, "xyz").map_err(malformed)?,
        None => None,
    };
    let limit_element = doc.child(j, "limit");
    let mut limit = [0.0; 4];
    if let Some(l) = limit_element {
        for (k, entry) in ["lower", "upper", "effort", "velocity"].iter().enumerate() {
            if let Some(v) = doc.number(l, entry).map_err(malformed)? {
                limit[k] = v;
            }
        }
    }
    Ok(JointElement {
        name,
        element: j,
        kind,
        parent,
        parent_element,
        child,
        child_element,
        origin: read_pose(doc, j)?,
        axis: axis.unwrap_or([1.0, 0.0, 0.0]),
        axis_element,
        limit,
        limit_element,
        mimic: doc.child(j, "mimic").is_some(),
    })
}

fn read_extras(doc: &Document, e: usize) -> Result<Extras, UrdfError> {
    let gravity = doc.vector3(e, "gravity").map_err(malformed)?;
    if let Some(g) = gravity {
        if !g.iter().all(|x| x.is_finite()) {
            return Err(err(located(
                doc,
                e,
                "<rigidtree>: gravity is not a finite number",
            )));
        }
    }
    let world_link = doc.string(e, "world_link").map_err(malformed)?;
    let mut link_offsets = HashMap::new();
    for f in doc.children(e, "link_frame") {
        let link = doc.required(f, "link").map_err(malformed)?.into_owned();
        let pose = Pose {
            xyz: doc
                .vector3(f, "xyz")
                .map_err(malformed)?
                .unwrap_or_default(),
            rpy: doc
                .vector3(f, "rpy")
                .map_err(malformed)?
                .unwrap_or_default(),
            element: Some(f),
        };
        let x = pose_transform(doc, &pose, &format!("<link_frame link=\"{link}\">"))?;
        link_offsets.insert(link, x);
    }
    Ok(Extras {
        gravity: gravity.map(Vector3::from),
        world_link: world_link.map(|w| w.into_owned()),
        link_offsets,
    })
}

// ---------------------------------------------------------------------------------------------
// Checks of the values, each error at the element it is about.

/// `line L, column C: what`, at element `e`.
fn located(doc: &Document, e: usize, what: impl fmt::Display) -> String {
    format!("{}: {what}", doc.position(doc.elements[e].at))
}

fn finite3(
    doc: &Document,
    v: &[f64; 3],
    at: usize,
    element: &str,
    what: &str,
) -> Result<Vector3<f64>, UrdfError> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(Vector3::from(*v))
    } else {
        Err(err(located(
            doc,
            at,
            format_args!("{element}: {what} is not a finite number"),
        )))
    }
}

fn pose_transform(doc: &Document, pose: &Pose, element: &str) -> Result<Transform, UrdfError> {
    let at = pose.element.unwrap_or(0);
    let xyz = finite3(doc, &pose.xyz, at, element, "origin xyz")?;
    let rpy = finite3(doc, &pose.rpy, at, element, "origin rpy")?;
    Ok(Transform::from_pose(
        &rotation_from_rpy(rpy.x, rpy.y, rpy.z),
        &xyz,
    ))
}

/// The inertia of a URDF link in its own frame; an implausible rotational inertia is a warning
/// (an error when strict).
fn link_inertia(
    doc: &Document,
    link: &LinkElement,
    options: &UrdfOptions,
    warnings: &mut Vec<String>,
) -> Result<Inertia, UrdfError> {
    let Some(inertial) = &link.inertial else {
        return Ok(Inertia::ZERO);
    };
    let name = format!("link \"{}\"", link.name);
    let m = inertial.mass;
    let at_mass = |what: String| err(located(doc, inertial.mass_element, what));
    if !m.is_finite() {
        return Err(at_mass(format!("{name}: mass is not a finite number")));
    }
    if m < 0.0 {
        return Err(at_mass(format!("{name}: negative mass {m}")));
    }
    let tensor_at = inertial.tensor_element.unwrap_or(inertial.element);
    let [ixx, ixy, ixz, iyy, iyz, izz] = inertial.tensor;
    if !inertial.tensor.iter().all(|x| x.is_finite()) {
        return Err(err(located(
            doc,
            tensor_at,
            format_args!("{name}: inertia is not a finite number"),
        )));
    }
    let tensor = Matrix3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz);
    let origin = &inertial.origin;
    let at = origin.element.unwrap_or(inertial.element);
    let com = finite3(doc, &origin.xyz, at, &name, "inertial origin xyz")?;
    let rpy = finite3(doc, &origin.rpy, at, &name, "inertial origin rpy")?;
    let r = rotation_from_rpy(rpy.x, rpy.y, rpy.z);
    let inertia = Inertia::from_com(m, com, r * tensor * r.transpose());
    check_inertia(&link.name, &inertia).map_err(|e| err(located(doc, tensor_at, e)))?;
    let implausible = if let Some(p) = indefinite_inertia(&inertia) {
        Some(format!(
            "{name}: rotational inertia not positive semi-definite (principal moments {:.3e}, {:.3e}, {:.3e})",
            p[0], p[1], p[2]
        ))
    } else {
        triangle_inequality_violation(&inertia).map(|p| {
            format!(
                "{name}: principal moments {:.6e}, {:.6e}, {:.6e} break the triangle inequality",
                p[0], p[1], p[2]
            )
        })
    };
    if let Some(message) = implausible {
        let message = located(doc, tensor_at, message);
        if options.strict {
            return Err(err(message));
        }
        warnings.push(message);
    }
    Ok(inertia)
}

/// The moving joint's kind, axis and limits; `None` for a fixed joint.
fn moving_joint(
    doc: &Document,
    j: &JointElement,
) -> Result<Option<(Joint, JointLimits)>, UrdfError> {
    let jname = format!("joint \"{}\"", j.name);
    let kind = match j.kind {
        JointType::Fixed => return Ok(None),
        JointType::Revolute | JointType::Continuous => JointKind::Revolute,
        JointType::Prismatic => JointKind::Prismatic,
        JointType::Floating => {
            return Err(err(located(
                doc,
                j.element,
                format_args!(
                    "{jname}: a floating joint is supported only as the one joint of an empty \
                     root link (the world) to the robot's base; elsewhere remove it so that link \
                     \"{}\" is the root, and choose the link bolted to the world with --root, or \
                     give the model a floating base with --floating-base",
                    j.child
                ),
            )))
        }
        other => {
            return Err(err(located(
                doc,
                j.element,
                format_args!(
                    "{jname}: {} joints are not supported",
                    format!("{other:?}").to_lowercase()
                ),
            )))
        }
    };
    let axis_at = j.axis_element.unwrap_or(j.element);
    let axis = finite3(doc, &j.axis, axis_at, &jname, "axis")?;
    let joint = Joint::with_kind(kind, axis)
        .ok_or_else(|| err(located(doc, axis_at, format_args!("{jname}: axis is zero"))))?;
    let limit_at = j.limit_element.unwrap_or(j.element);
    let [lower, upper, effort, velocity] = j.limit;
    for (what, v) in [
        ("lower limit", lower),
        ("upper limit", upper),
        ("effort limit", effort),
        ("velocity limit", velocity),
    ] {
        if v.is_nan() {
            return Err(err(located(
                doc,
                limit_at,
                format_args!("{jname}: {what} is not a number"),
            )));
        }
    }
    let position = match j.kind {
        JointType::Continuous => None,
        _ if lower.is_finite() && upper.is_finite() && !(lower == 0.0 && upper == 0.0) => {
            if lower > upper {
                return Err(err(located(
                    doc,
                    limit_at,
                    format_args!("{jname}: lower limit {lower} is above upper limit {upper}"),
                )));
            }
            Some([lower, upper])
        }
        _ => None,
    };
    let positive = |v: f64| (v.is_finite() && v > 0.0).then_some(v);
    Ok(Some((
        joint,
        JointLimits {
            position,
            velocity: positive(velocity),
            effort: positive(effort),
        },
    )))
}

// ---------------------------------------------------------------------------------------------
// The tree: unique names, one parent per link, one root, no cycle.

struct Tree<'r> {
    root: &'r str,
    /// The joint whose child each link is.
    parent_joint: HashMap<&'r str, &'r JointElement>,
    /// The joints hanging from each link, in document order.
    children: HashMap<&'r str, Vec<&'r JointElement>>,
    links: HashMap<&'r str, &'r LinkElement>,
}

impl<'r> Tree<'r> {
    fn new(doc: &Document, robot: &'r Robot) -> Result<Self, UrdfError> {
        if robot.links.is_empty() {
            return Err(err("the URDF has no link"));
        }
        let mut links = HashMap::new();
        for l in &robot.links {
            if links.insert(l.name.as_str(), l).is_some() {
                return Err(err(located(
                    doc,
                    l.element,
                    format_args!("duplicate link \"{}\"", l.name),
                )));
            }
        }
        let mut joint_names = HashSet::new();
        let mut parent_joint: HashMap<&str, &JointElement> = HashMap::new();
        let mut children: HashMap<&str, Vec<&JointElement>> = HashMap::new();
        for j in &robot.joints {
            if !joint_names.insert(j.name.as_str()) {
                return Err(err(located(
                    doc,
                    j.element,
                    format_args!("duplicate joint \"{}\"", j.name),
                )));
            }
            for (l, at) in [(&j.parent, j.parent_element), (&j.child, j.child_element)] {
                if !links.contains_key(l.as_str()) {
                    return Err(err(located(
                        doc,
                        at,
                        format_args!("joint \"{}\": unknown link \"{l}\"", j.name),
                    )));
                }
            }
            if let Some(other) = parent_joint.insert(j.child.as_str(), j) {
                return Err(err(located(
                    doc,
                    j.child_element,
                    format_args!(
                        "link \"{}\" is the child of two joints, \"{}\" and \"{}\" (a closed loop)",
                        j.child, other.name, j.name
                    ),
                )));
            }
            children.entry(j.parent.as_str()).or_default().push(j);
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
        // Every link must reach the root by following parents (else there is a cycle).
        for l in &robot.links {
            let mut cur = l.name.as_str();
            let mut steps = 0;
            while let Some(j) = parent_joint.get(cur) {
                cur = j.parent.as_str();
                steps += 1;
                if steps > robot.links.len() {
                    return Err(err(format!("link \"{}\" is on a cycle of joints", l.name)));
                }
            }
        }
        Ok(Tree {
            root: roots[0],
            parent_joint,
            children,
            links,
        })
    }

    /// The links in depth-first order from `from`, following the document order of the joints.
    fn depth_first(&self, from: &'r str) -> Vec<&'r str> {
        let mut order = Vec::with_capacity(self.links.len());
        let mut stack = vec![from];
        while let Some(link) = stack.pop() {
            order.push(link);
            if let Some(js) = self.children.get(link) {
                stack.extend(js.iter().rev().map(|j| j.child.as_str()));
            }
        }
        order
    }
}

/// "no root link" with the cycle named: every link is some joint's child, so following parents
/// from any link comes back to a link already seen.
fn cycle_message(links: &[LinkElement], parent_joint: &HashMap<&str, &JointElement>) -> String {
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
        cur = parent_joint.get(link).map(|j| j.parent.as_str());
    }
    "no root link: the joints form a cycle".into()
}

// ---------------------------------------------------------------------------------------------
// Links and joints into bodies and frames.

/// The root the model is built from: the URDF's root, or below a link the export added.
fn model_root<'r>(robot: &Robot, tree: &Tree<'r>) -> &'r str {
    let Some(world) = robot.extras.world_link.as_deref() else {
        return tree.root;
    };
    match tree.children.get(tree.root).map(Vec::as_slice) {
        Some([only])
            if tree.root == world
                && only.kind == JointType::Fixed
                && tree.links[world].inertial.is_none() =>
        {
            only.child.as_str()
        }
        _ => tree.root,
    }
}

fn assemble(
    doc: &Document,
    robot: &Robot,
    tree: &Tree,
    options: &UrdfOptions,
    warnings: &mut Vec<String>,
) -> Result<Model, UrdfError> {
    // A `floating` joint from an empty root link (e.g. "world") to the robot's base: a free-flyer.
    let floating = match tree.children.get(tree.root).map(Vec::as_slice) {
        Some([only]) if only.kind == JointType::Floating => {
            if tree.links[tree.root].inertial.is_some() {
                return Err(err(located(
                    doc,
                    only.element,
                    format_args!(
                        "joint \"{}\": a floating joint must hang from a link without <inertial> \
                         (the world), but link \"{}\" has one",
                        only.name, tree.root
                    ),
                )));
            }
            if pose_transform(doc, &only.origin, &only.name)? != Transform::IDENTITY {
                return Err(err(located(
                    doc,
                    only.element,
                    format_args!(
                        "joint \"{}\": a floating joint with a non-zero <origin> is not \
                         supported (its configuration is the base pose in the world)",
                        only.name
                    ),
                )));
            }
            Some(only)
        }
        _ => None,
    };
    let root = match floating {
        Some(j) => j.child.as_str(),
        None => model_root(robot, tree),
    };
    // For every link: the moving body (or root) it belongs to, and its placement in that body
    // (owner body frame → this link frame).
    let mut owner: HashMap<&str, (&str, Transform)> = HashMap::new();
    owner.insert(root, (root, Transform::IDENTITY));
    let mut inertia: HashMap<&str, Inertia> = HashMap::new();
    inertia.insert(
        root,
        link_inertia(doc, tree.links[root], options, warnings)?,
    );
    let mut bodies: Vec<BodySpec> = Vec::new();
    let mut frames: Vec<FrameSpec> = Vec::new();
    for link in tree.depth_first(root).into_iter().skip(1) {
        let j = tree.parent_joint[link];
        let jname = format!("joint \"{}\"", j.name);
        let origin = pose_transform(doc, &j.origin, &jname)?;
        let (parent_body, parent_placement) = owner[j.parent.as_str()];
        let placement = origin.compose(&parent_placement);
        let own = link_inertia(doc, tree.links[link], options, warnings)?;
        if j.mimic {
            warnings.push(located(
                doc,
                j.element,
                format_args!(
                    "{jname}: <mimic> is not supported yet; loaded as an independent joint"
                ),
            ));
        }
        match moving_joint(doc, j)? {
            None => {
                // Weld: the link's inertia moves into its owner body, the link becomes a frame.
                let into_owner = own.transform_to_parent(&placement);
                *inertia.get_mut(parent_body).expect("owner inertia") += into_owner;
                owner.insert(link, (parent_body, placement));
                frames.push(FrameSpec {
                    name: link.to_string(),
                    parent: parent_body.to_string(),
                    placement,
                });
            }
            Some((joint, limits)) => {
                owner.insert(link, (link, Transform::IDENTITY));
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
    let mut builder = ModelBuilder::new(root).root_inertia(inertia[root]);
    if let Some(g) = robot.extras.gravity {
        builder = builder.gravity(g);
    }
    for mut b in bodies {
        b.inertia = inertia[b.name.as_str()];
        match robot.extras.link_offsets.get(&b.name) {
            Some(x) => builder.push_body_with_link_offset(b, *x),
            None => builder.push_body(b),
        }
    }
    for f in frames {
        builder.push_frame(f);
    }
    let model = builder.build().map_err(|e| err(e.to_string()))?;
    match floating {
        Some(j) => model
            .with_floating_base_named(&j.name)
            .map_err(|e| err(e.to_string())),
        None => Ok(model),
    }
}
