//! Building a [`Model`] from bodies and frames named by their parent link.
use super::{Body, Frame, Joint, JointLimits, Model, ModelError};
use crate::algebra::{Inertia, Transform};
use alloc::string::{String, ToString};
use alloc::vec;
use alloc::vec::Vec;
use nalgebra::Vector3;

/// A body to add: its joint connects it to the link named `parent` (a body or the root).
#[derive(Clone, Debug)]
pub struct BodySpec {
    /// Link name.
    pub name: String,
    /// Joint name.
    pub joint_name: String,
    /// The joint (axis in the body frame).
    pub joint: Joint,
    /// Parent link name.
    pub parent: String,
    /// Parent link frame → body frame at q = 0.
    pub placement: Transform,
    /// Spatial inertia in the body frame.
    pub inertia: Inertia,
    /// Joint limits.
    pub limits: JointLimits,
}

/// A named frame welded to the link named `parent`.
#[derive(Clone, Debug)]
pub struct FrameSpec {
    /// Frame name.
    pub name: String,
    /// Parent link name (a body or the root).
    pub parent: String,
    /// Parent link frame → this frame.
    pub placement: Transform,
}

/// Collects bodies and frames in any order, then builds the depth-first arena.
///
/// Children are visited in the order they were added, so a URDF's joint order gives the model's
/// joint order within each branch.
#[derive(Clone, Debug)]
pub struct ModelBuilder {
    root_name: String,
    root_inertia: Inertia,
    bodies: Vec<(BodySpec, Transform)>,
    frames: Vec<FrameSpec>,
    gravity: Vector3<f64>,
}

impl ModelBuilder {
    /// A model whose root link (fixed to the world) is named `root_name`.
    pub fn new(root_name: impl Into<String>) -> Self {
        Self {
            root_name: root_name.into(),
            root_inertia: Inertia::ZERO,
            bodies: Vec::new(),
            frames: Vec::new(),
            gravity: Vector3::new(0.0, 0.0, -super::STANDARD_GRAVITY),
        }
    }

    /// Sets the root link's inertia (in the root frame).
    pub fn root_inertia(mut self, inertia: Inertia) -> Self {
        self.root_inertia = inertia;
        self
    }

    /// Sets gravity (m/s², root coordinates).
    pub fn gravity(mut self, gravity: Vector3<f64>) -> Self {
        self.gravity = gravity;
        self
    }

    /// Adds a body.
    pub fn body(mut self, body: BodySpec) -> Self {
        self.push_body(body);
        self
    }

    /// Adds a body in place.
    pub fn push_body(&mut self, body: BodySpec) {
        self.bodies.push((body, Transform::IDENTITY));
    }

    /// Adds a body whose link frame differs from its joint frame by `link_offset` (`L_X_B`).
    pub fn push_body_with_link_offset(&mut self, body: BodySpec, link_offset: Transform) {
        self.bodies.push((body, link_offset));
    }

    /// Adds a frame.
    pub fn frame(mut self, frame: FrameSpec) -> Self {
        self.frames.push(frame);
        self
    }

    /// Adds a frame in place.
    pub fn push_frame(&mut self, frame: FrameSpec) {
        self.frames.push(frame);
    }

    /// Convenience: adds a revolute body.
    #[allow(clippy::too_many_arguments)]
    pub fn revolute(
        self,
        name: &str,
        joint_name: &str,
        parent: &str,
        placement: Transform,
        axis: Vector3<f64>,
        inertia: Inertia,
    ) -> Result<Self, ModelError> {
        let joint = Joint::revolute(axis).ok_or_else(|| ModelError::ZeroAxis {
            joint: joint_name.to_string(),
        })?;
        Ok(self.body(BodySpec {
            name: name.into(),
            joint_name: joint_name.into(),
            joint,
            parent: parent.into(),
            placement,
            inertia,
            limits: JointLimits::default(),
        }))
    }

    /// Validates and builds the model.
    pub fn build(self) -> Result<Model, ModelError> {
        // Unique names among links (root, bodies), frames and joints.
        let mut links: Vec<&str> = vec![self.root_name.as_str()];
        links.extend(self.bodies.iter().map(|(b, _)| b.name.as_str()));
        links.extend(self.frames.iter().map(|f| f.name.as_str()));
        let mut sorted = links.clone();
        sorted.sort_unstable();
        if let Some(w) = sorted.windows(2).find(|w| w[0] == w[1]) {
            return Err(ModelError::DuplicateName(w[0].to_string()));
        }
        let mut joints: Vec<&str> = self
            .bodies
            .iter()
            .map(|(b, _)| b.joint_name.as_str())
            .collect();
        joints.sort_unstable();
        if let Some(w) = joints.windows(2).find(|w| w[0] == w[1]) {
            return Err(ModelError::DuplicateName(w[0].to_string()));
        }
        check_inertia(&self.root_name, &self.root_inertia)?;
        for (b, _) in &self.bodies {
            check_inertia(&b.name, &b.inertia)?;
            if !b.placement.is_finite() {
                return Err(ModelError::NotFinite {
                    element: b.joint_name.clone(),
                    what: "joint origin".into(),
                });
            }
        }
        if !self.gravity.iter().all(|g| g.is_finite()) {
            return Err(ModelError::NotFinite {
                element: "model".into(),
                what: "gravity".into(),
            });
        }

        // Children lists, in insertion order; index n = the root.
        let n = self.bodies.len();
        let index_of = |name: &str| -> Option<usize> {
            if name == self.root_name {
                Some(n)
            } else {
                self.bodies.iter().position(|(b, _)| b.name == name)
            }
        };
        let mut children: Vec<Vec<usize>> = vec![Vec::new(); n + 1];
        for (i, (b, _)) in self.bodies.iter().enumerate() {
            let p = index_of(&b.parent).ok_or_else(|| ModelError::UnknownParent {
                element: b.name.clone(),
                parent: b.parent.clone(),
            })?;
            children[p].push(i);
        }
        // Depth-first pre-order from the root.
        let mut order = Vec::with_capacity(n);
        let mut new_index = vec![usize::MAX; n + 1];
        let mut stack: Vec<usize> = children[n].iter().rev().copied().collect();
        while let Some(i) = stack.pop() {
            new_index[i] = order.len();
            order.push(i);
            stack.extend(children[i].iter().rev());
        }
        if order.len() != n {
            let mut lost: Vec<String> = (0..n)
                .filter(|&i| new_index[i] == usize::MAX)
                .map(|i| self.bodies[i].0.name.clone())
                .collect();
            lost.sort();
            return Err(ModelError::Disconnected(lost));
        }
        let bodies: Vec<Body> = order
            .iter()
            .map(|&i| {
                let (b, link_offset) = &self.bodies[i];
                let p = index_of(&b.parent).unwrap();
                Body {
                    name: b.name.clone(),
                    joint_name: b.joint_name.clone(),
                    joint: b.joint,
                    parent: (p != n).then(|| new_index[p]),
                    placement: b.placement,
                    inertia: b.inertia,
                    limits: b.limits,
                    link_offset: *link_offset,
                }
            })
            .collect();
        let mut frames = Vec::with_capacity(self.frames.len());
        for f in &self.frames {
            let p = index_of(&f.parent).ok_or_else(|| ModelError::UnknownParent {
                element: f.name.clone(),
                parent: f.parent.clone(),
            })?;
            if !f.placement.is_finite() {
                return Err(ModelError::NotFinite {
                    element: f.name.clone(),
                    what: "frame placement".into(),
                });
            }
            frames.push(Frame {
                name: f.name.clone(),
                body: (p != n).then(|| new_index[p]),
                placement: f.placement,
            });
        }
        Ok(Model {
            root_name: self.root_name,
            root_inertia: self.root_inertia,
            bodies,
            frames,
            gravity: self.gravity,
            floating: None,
            parents: Vec::new(),
            subtree_end: Vec::new(),
            depth: Vec::new(),
            ancestors: Vec::new(),
            ancestor_offset: Vec::new(),
            canonical: Vec::new(),
            pivot_scale: Vec::new(),
            dof_ancestors: Vec::new(),
            dof_ancestor_offset: Vec::new(),
            dof_pivot_scale: Vec::new(),
            identity: super::Identity(usize::MAX), // set by `finish`
        }
        .finish())
    }
}

/// Mass ≥ 0, finite entries, symmetric rotational inertia about the CoM. Whether that inertia is
/// physically plausible (positive semi-definite, the triangle inequality) is the importer's
/// policy, not the builder's: see [`indefinite_inertia`] and [`triangle_inequality_violation`]
/// (the URDF import warns, as Pinocchio and RBDL load such files; a joint-space inertia that is
/// then not positive definite is reported by the factorisations' pivot errors).
pub(crate) fn check_inertia(link: &str, inertia: &Inertia) -> Result<(), ModelError> {
    if !inertia.is_finite() {
        return Err(ModelError::NotFinite {
            element: link.into(),
            what: "inertia".into(),
        });
    }
    if inertia.mass < 0.0 {
        return Err(ModelError::InvalidMass {
            link: link.into(),
            mass: inertia.mass,
        });
    }
    let ic = inertia.inertia_about_com();
    if (ic - ic.transpose()).abs().max() > 1e-9 * inertia_scale(inertia) {
        return Err(ModelError::InvalidInertia {
            link: link.into(),
            reason: "not symmetric".into(),
        });
    }
    Ok(())
}

/// Ī's size too: Ī − m[c]×[c]×ᵀ loses digits for point masses far from the origin.
fn inertia_scale(inertia: &Inertia) -> f64 {
    inertia
        .inertia_about_com()
        .diagonal()
        .abs()
        .max()
        .max(inertia.rotational.diagonal().abs().max())
        .max(f64::MIN_POSITIVE)
}

/// The principal moments of the rotational inertia about the CoM when it is not positive
/// semi-definite (one below −1e-9 of the inertia's size), if so.
#[cfg_attr(not(feature = "std"), allow(dead_code))] // used by the URDF reader (std)
pub fn indefinite_inertia(inertia: &Inertia) -> Option<[f64; 3]> {
    let eig = inertia.inertia_about_com().symmetric_eigenvalues();
    (eig.min() < -1e-9 * inertia_scale(inertia)).then_some([eig[0], eig[1], eig[2]])
}

/// Principal moments of inertia that break the triangle inequality (I₁ + I₂ ≥ I₃), if any.
#[cfg_attr(not(feature = "std"), allow(dead_code))] // used by the URDF reader (std)
pub fn triangle_inequality_violation(inertia: &Inertia) -> Option<[f64; 3]> {
    let ic = inertia.inertia_about_com();
    let e = ic.symmetric_eigenvalues();
    let (a, b, c) = (e[0], e[1], e[2]);
    let tol = 1e-9 * (a.abs() + b.abs() + c.abs());
    (a + b < c - tol || a + c < b - tol || b + c < a - tol).then_some([a, b, c])
}
