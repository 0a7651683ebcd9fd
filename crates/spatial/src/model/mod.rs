//! The immutable model: a kinematic tree of rigid bodies stored in an arena.
//!
//! Bodies are stored in depth-first (pre-)order from the root, so `parent[i] < i` and the subtree
//! of body `i` is the contiguous range `i..subtree_end(i)`. Every body carries exactly one degree
//! of freedom (links welded by fixed joints are merged into the body they hang from and kept as
//! named [`Frame`]s), so body index = DoF index = the joint order of `q`, `q̇`, `q̈` and `τ`.
//! The root link is fixed to the world (its frame is the world frame), or, with a floating base
//! ([`Model::with_floating_base`]), a free body: a 6-DoF free-flyer joint between the world and
//! the root link comes first in the generalized coordinates (see [`configuration`]).
mod builder;
pub mod configuration;
#[cfg(feature = "std")]
pub mod export;
mod joint;
pub mod lock;
pub mod reroot;
#[cfg(feature = "urdf")]
pub mod urdf;

pub use builder::{BodySpec, FrameSpec, ModelBuilder};
pub use joint::{rotation_about, rotation_from_rpy, rpy_from_rotation, Joint, JointKind};

use crate::algebra::{Inertia, Pose, Transform};
use alloc::string::String;
use alloc::vec::Vec;
use core::fmt;
#[cfg(target_has_atomic = "ptr")]
use core::sync::atomic::{AtomicUsize, Ordering};
use nalgebra::{Matrix3, Vector3};

/// Sentinel parent index of a body attached to the root.
#[allow(missing_docs)]
pub(crate) const NO_PARENT: usize = usize::MAX;

/// Joint limits as given by the model description; `None` where not given.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct JointLimits {
    /// Position range `[lower, upper]` (rad or m).
    pub position: Option<[f64; 2]>,
    /// Largest speed |q̇| (rad/s or m/s).
    pub velocity: Option<f64>,
    /// Largest effort |τ| (N·m or N).
    pub effort: Option<f64>,
}

/// One moving body and the joint that connects it to its parent.
#[derive(Clone, Debug, PartialEq)]
pub struct Body {
    /// The link name (the body frame is this link's frame).
    pub name: String,
    /// The name of the joint connecting it to its parent.
    pub joint_name: String,
    /// The joint; its axis is in this body's frame.
    pub joint: Joint,
    /// Parent body index, `None` for a body attached to the root link.
    pub parent: Option<usize>,
    /// Joint placement `X_tree`: parent body frame → this body's frame at q = 0. A rotation
    /// within 1e-15 per entry of a signed axis permutation (e.g. a URDF quarter turn) is stored
    /// as that exact permutation.
    pub placement: Transform,
    /// Spatial inertia in this body's frame (including links welded to it).
    pub inertia: Inertia,
    /// Joint limits.
    pub limits: JointLimits,
    /// `L_X_B`: from the body (joint) frame to the link's own frame. The identity for models
    /// imported from URDF; a re-rooted model's reversed joints rotate about an axis through the
    /// old child's origin, so their bodies' joint frames differ from the link frames.
    pub link_offset: Transform,
}

/// A named frame welded to a body (or to the root), e.g. a sole, hand or sensor frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// The frame (link) name.
    pub name: String,
    /// The body it is welded to; `None` for the root link.
    pub body: Option<usize>,
    /// `F_X_B`: from the body's frame to this frame.
    pub placement: Transform,
}

/// Where a link or frame name is in a model.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Location {
    /// The root link (fixed to the world).
    Root,
    /// A moving body.
    Body(usize),
    /// A named frame.
    Frame(usize),
}

/// An immutable kinematic tree; see the module documentation for its invariants.
#[derive(Clone, Debug, PartialEq)]
pub struct Model {
    pub(crate) root_name: String,
    pub(crate) root_inertia: Inertia,
    pub(crate) bodies: Vec<Body>,
    pub(crate) frames: Vec<Frame>,
    pub(crate) gravity: Vector3<f64>,
    /// The name of the free-flyer joint between the world and the root link, when the base
    /// floats.
    pub(crate) floating: Option<String>,
    // Precomputed topology and scales (derived from the above in `finish`).
    pub(crate) parents: Vec<usize>,
    pub(crate) subtree_end: Vec<usize>,
    pub(crate) depth: Vec<usize>,
    /// The ancestors of every body, nearest first, concatenated: those of i are
    /// `ancestors[ancestor_offset[i]..ancestor_offset[i + 1]]` (`depth(i) − 1` of them). The
    /// sparse LᵀDL stores row i of L packed in the same order.
    pub(crate) ancestors: Vec<usize>,
    pub(crate) ancestor_offset: Vec<usize>,
    /// The tree in "canonical" body frames (see [`CanonicalBody`]), used by the CRBA.
    pub(crate) canonical: Vec<CanonicalBody>,
    pub(crate) pivot_scale: Vec<f64>,
    /// The LᵀDL's tree over the nv velocity coordinates (Featherstone's expanded parent array,
    /// §6.5): for a fixed base the bodies' ancestors; with a floating base its six coordinates
    /// are a chain 0 ← 1 ← … ← 5 that every joint descends from, so coordinate `6 + i` has the
    /// ancestors `6 + a` of body i, then 5, 4, …, 0. Packed like `ancestors`.
    pub(crate) dof_ancestors: Vec<usize>,
    pub(crate) dof_ancestor_offset: Vec<usize>,
    /// The zero-pivot thresholds of the LᵀDL over the nv coordinates.
    pub(crate) dof_pivot_scale: Vec<f64>,
    pub(crate) identity: Identity,
}

/// Which construction a model comes from: a new value for every model built or transformed,
/// kept by its clones. A model does not change once built, so two models of one identity are
/// equal; a [`Data`](crate::Data) records the identity of the model it was made for, and caches
/// of derived data (the batch workspaces) are keyed on it. Ignored by `==`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Identity(pub(crate) usize);

impl Identity {
    pub(crate) fn next() -> Identity {
        // Targets without atomic read-modify-write (thumbv6m) give every model the identity 0:
        // a `Data` is then checked by its dimensions only.
        #[cfg(target_has_atomic = "ptr")]
        {
            static NEXT: AtomicUsize = AtomicUsize::new(0);
            Identity(NEXT.fetch_add(1, Ordering::Relaxed))
        }
        #[cfg(not(target_has_atomic = "ptr"))]
        Identity(0)
    }
}

impl PartialEq for Identity {
    fn eq(&self, _: &Identity) -> bool {
        true
    }
}

/// A body re-expressed in its canonical frame B′: the body frame B turned by a rotation C
/// (`v_B = C v_B′`, same origin) chosen so that the joint placement has no rotation whenever
/// that keeps the axes signed permutations of the parent's: with `M = E_tree C_λ`, C = M if M
/// is a signed permutation (then `X_up′ = X_J′(q) xlt(C_λᵀ r)` and the joint axis `Cᵀ u` is
/// still ±x, ±y or ±z when u is), else C = 1 and the placement keeps the rotation M. The
/// joint-space quantities (H, τ, q̈) do not depend on the body frames, so the CRBA runs on
/// this tree: for HOAP-3's quarter-turn placements every joint becomes a rotation about a
/// coordinate axis with no placement rotation (two matrix rows turned per body).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct CanonicalBody {
    /// C: B′ coordinates → B coordinates.
    pub(crate) frame: Matrix3<f64>,
    /// The joint with its axis in B′.
    pub(crate) joint: Joint,
    /// `X_tree′`: parent B′ → this B′ at q = 0.
    pub(crate) placement: Transform,
    /// The inertia in B′.
    pub(crate) inertia: Inertia,
    /// Its case for the axis-specialised CRBA.
    pub(crate) case: AxisCase,
    /// σ = ±1 of the axis `σ e_k` of a fast case (unused for [`AxisCase::GENERAL`]).
    pub(crate) sigma: f64,
}

/// The case of a body for the CRBA's axis-specialised fast paths (scalar and lanes): a revolute
/// joint about `σ e_k` (k = 0, 1, 2 for x, y, z) with no placement rotation and a placement
/// translation r of kind O — `0`, `1`, `2`: `r = r_m e_m` along that axis, [`Self::OFFSET_ZERO`],
/// [`Self::OFFSET_GENERAL`] — is the code `5 k + O`; anything else is [`Self::GENERAL`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct AxisCase(pub(crate) usize);

impl AxisCase {
    /// Offset kind: the joint sits at the parent's origin (r = 0).
    pub(crate) const OFFSET_ZERO: usize = 3;
    /// Offset kind: r has two or three nonzero components.
    pub(crate) const OFFSET_GENERAL: usize = 4;
    /// A body off the fast paths (general or prismatic axis, rotated placement).
    pub(crate) const GENERAL: AxisCase = AxisCase(15);

    /// The coordinate axis k of a fast case (`None` for [`Self::GENERAL`]).
    #[cfg_attr(not(feature = "std"), allow(dead_code))] // used by the lane kernels (std)
    pub(crate) fn axis(self) -> Option<usize> {
        (self != Self::GENERAL).then_some(self.0 / 5)
    }

    /// The case of `joint` placed by `placement`.
    pub(crate) fn of(joint: &Joint, placement: &Transform) -> AxisCase {
        let axis = (placement.rotation == Matrix3::identity())
            .then(|| joint.coordinate_axis())
            .flatten();
        let r = &placement.translation;
        let offset = match (r.x != 0.0, r.y != 0.0, r.z != 0.0) {
            (false, false, false) => Self::OFFSET_ZERO,
            (true, false, false) => 0,
            (false, true, false) => 1,
            (false, false, true) => 2,
            _ => Self::OFFSET_GENERAL,
        };
        match axis {
            Some((k, _)) => AxisCase(5 * k + offset),
            None => Self::GENERAL,
        }
    }
}

impl CanonicalBody {
    fn new(body: &Body, frame_of_parent: &Matrix3<f64>) -> CanonicalBody {
        let m = body.placement.rotation * frame_of_parent;
        let (frame, rotation) = match SignedPermutation::of(&m) {
            Some(p) => (p.matrix(), Matrix3::identity()),
            None => (Matrix3::identity(), m),
        };
        let axis = frame.tr_mul(&body.joint.axis());
        let joint = Joint::with_kind(body.joint.kind(), axis).expect("a rotated unit axis");
        let inertia = Inertia::new(
            body.inertia.mass,
            frame.tr_mul(&body.inertia.first_moment),
            crate::algebra::congruence_sym(&frame, &body.inertia.rotational),
        );
        let placement = Transform::new(
            rotation,
            frame_of_parent.tr_mul(&body.placement.translation),
        );
        CanonicalBody {
            frame,
            joint,
            placement,
            inertia,
            case: AxisCase::of(&joint, &placement),
            sigma: joint.coordinate_axis().map_or(1.0, |(_, sigma)| sigma),
        }
    }
}

/// A rotation matrix that permutes axes with signs: row r is `sign[r] · e_{col[r]}`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct SignedPermutation {
    pub(crate) col: [usize; 3],
    pub(crate) sign: [f64; 3],
}

impl SignedPermutation {
    /// Entries within this distance of 0 or ±1 count as exact (cos(π/2) = 6.1e−17 in f64).
    const SNAP: f64 = 1e-15;

    /// The signed permutation that `e` equals to within [`Self::SNAP`] per entry, if any.
    pub(crate) fn of(e: &nalgebra::Matrix3<f64>) -> Option<SignedPermutation> {
        let mut col = [0; 3];
        let mut sign = [0.0; 3];
        for r in 0..3 {
            let mut found = None;
            for c in 0..3 {
                let x = e[(r, c)];
                if (x.abs() - 1.0).abs() <= Self::SNAP {
                    if found.is_some() {
                        return None;
                    }
                    found = Some((c, x.signum()));
                } else if x.abs() > Self::SNAP {
                    return None;
                }
            }
            (col[r], sign[r]) = found?;
        }
        (col[0] != col[1] && col[1] != col[2] && col[0] != col[2])
            .then_some(SignedPermutation { col, sign })
    }

    /// The exact matrix.
    pub(crate) fn matrix(&self) -> nalgebra::Matrix3<f64> {
        let mut e = nalgebra::Matrix3::zeros();
        for r in 0..3 {
            e[(r, self.col[r])] = self.sign[r];
        }
        e
    }
}

/// Standard gravity, m/s².
pub const STANDARD_GRAVITY: f64 = 9.81;

impl Model {
    /// Number of degrees of freedom, [`Model::nv`]: the number of moving bodies, plus 6 with a
    /// floating base.
    #[inline(always)]
    pub fn dof(&self) -> usize {
        self.nv()
    }

    /// Length of the configuration vector q. Equal to [`Model::nv`] for a fixed base; a floating
    /// base adds 7 coordinates `[x, y, z, qx, qy, qz, qw]` in front of the joints.
    #[inline(always)]
    pub fn nq(&self) -> usize {
        self.bodies.len() + self.base_nq()
    }

    /// Length of the velocity, acceleration and generalized-force vectors (q̇, q̈, τ). A floating
    /// base adds 6 entries `[ω; v]` (base frame) in front of the joints.
    #[inline(always)]
    pub fn nv(&self) -> usize {
        self.bodies.len() + self.base_nv()
    }

    /// Whether the root link is a free body (a floating base) rather than fixed to the world.
    #[inline(always)]
    pub fn is_floating(&self) -> bool {
        self.floating.is_some()
    }

    /// The name of the free-flyer joint (`None` for a fixed base).
    pub fn floating_joint_name(&self) -> Option<&str> {
        self.floating.as_deref()
    }

    /// Number of base coordinates in front of the joints in q: 7 with a floating base, else 0.
    #[inline(always)]
    pub fn base_nq(&self) -> usize {
        if self.floating.is_some() {
            7
        } else {
            0
        }
    }

    /// Number of base coordinates in front of the joints in q̇, q̈ and τ: 6 with a floating
    /// base, else 0.
    #[inline(always)]
    pub fn base_nv(&self) -> usize {
        if self.floating.is_some() {
            6
        } else {
            0
        }
    }

    /// Index in q of body `i`'s joint coordinate (`i`, plus 7 with a floating base).
    #[inline(always)]
    pub fn q_index(&self, i: usize) -> usize {
        i + self.base_nq()
    }

    /// Index in q̇, q̈ and τ of body `i`'s joint (`i`, plus 6 with a floating base).
    #[inline(always)]
    pub fn v_index(&self, i: usize) -> usize {
        i + self.base_nv()
    }

    /// The moving bodies in model (depth-first) order.
    #[inline]
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }

    /// The named frames.
    #[inline]
    pub fn frames(&self) -> &[Frame] {
        &self.frames
    }

    /// The root link's name.
    pub fn root_name(&self) -> &str {
        &self.root_name
    }

    /// The root link's inertia (it does not move, but counts for mass and centre of mass).
    pub fn root_inertia(&self) -> &Inertia {
        &self.root_inertia
    }

    /// Gravity (m/s²) in root coordinates; default `(0, 0, −9.81)`.
    #[inline]
    pub fn gravity(&self) -> Vector3<f64> {
        self.gravity
    }

    /// The same model under another gravity vector (root coordinates, m/s²).
    pub fn with_gravity(&self, gravity: Vector3<f64>) -> Model {
        let mut m = self.clone();
        m.gravity = gravity;
        m.identity = Identity::next();
        m
    }

    /// The same model with the inertia of one link (a body or the root) replaced, e.g. for a
    /// payload or design sweep. `inertia` is in that link's body frame.
    pub fn with_inertia(&self, link: &str, inertia: Inertia) -> Result<Model, ModelError> {
        builder::check_inertia(link, &inertia)?;
        let mut m = self.clone();
        match self.locate(link) {
            Some(Location::Root) => m.root_inertia = inertia,
            Some(Location::Body(i)) => m.bodies[i].inertia = inertia,
            _ => return Err(ModelError::UnknownName(link.into())),
        }
        Ok(m.finish())
    }

    /// Parent index of body `i` (`None` when attached to the root).
    #[inline(always)]
    pub fn parent(&self, i: usize) -> Option<usize> {
        match self.parents[i] {
            NO_PARENT => None,
            p => Some(p),
        }
    }

    /// One past the last body of the subtree rooted at `i`: the subtree is `i..subtree_end(i)`.
    #[inline]
    pub fn subtree_end(&self, i: usize) -> usize {
        self.subtree_end[i]
    }

    /// Number of joints between body `i` and the root (1 for a child of the root).
    #[inline]
    pub fn depth(&self, i: usize) -> usize {
        self.depth[i]
    }

    /// The joint names in model order (the column order of q, q̇, q̈, τ).
    pub fn joint_names(&self) -> impl ExactSizeIterator<Item = &str> + '_ {
        self.bodies.iter().map(|b| b.joint_name.as_str())
    }

    /// The names of the nq configuration coordinates, model order: the joint names, and with a
    /// floating base first `<base joint>:x, :y, :z, :qx, :qy, :qz, :qw`. The CSV columns of q are
    /// `q:<name>`.
    pub fn configuration_names(&self) -> Vec<String> {
        self.names_with_base(&["x", "y", "z", "qx", "qy", "qz", "qw"])
    }

    /// The names of the nv velocity coordinates (also those of q̈): the joint names, and with a
    /// floating base first `<base joint>:wx, :wy, :wz, :vx, :vy, :vz` (base frame).
    pub fn velocity_names(&self) -> Vec<String> {
        self.names_with_base(&["wx", "wy", "wz", "vx", "vy", "vz"])
    }

    /// The names of the nv generalized forces τ: the joint names, and with a floating base first
    /// `<base joint>:nx, :ny, :nz, :fx, :fy, :fz` (the wrench on the base, base frame).
    pub fn effort_names(&self) -> Vec<String> {
        self.names_with_base(&["nx", "ny", "nz", "fx", "fy", "fz"])
    }

    fn names_with_base(&self, base: &[&str]) -> Vec<String> {
        let mut names = Vec::with_capacity(self.bodies.len() + base.len());
        if let Some(fj) = &self.floating {
            names.extend(base.iter().map(|c| alloc::format!("{fj}:{c}")));
        }
        names.extend(self.joint_names().map(String::from));
        names
    }

    /// The name of velocity coordinate `k` (as [`Model::velocity_names`]), for messages.
    pub(crate) fn velocity_name(&self, k: usize) -> String {
        match (&self.floating, k.checked_sub(self.base_nv())) {
            (_, Some(i)) => self.bodies[i].joint_name.clone(),
            (Some(fj), None) => alloc::format!("{fj}:{}", ["wx", "wy", "wz", "vx", "vy", "vz"][k]),
            (None, None) => unreachable!(),
        }
    }

    /// The same model with a free-flyer joint named `root_joint` between the world and the root
    /// link (Pinocchio's `JointModelFreeFlyer` at the root): nq = 7 + n, nv = 6 + n. The root
    /// frame is the base frame; gravity stays the given vector of world coordinates. Fails if
    /// the base already floats or a joint is already named `root_joint`.
    pub fn with_floating_base(&self) -> Result<Model, ModelError> {
        self.with_floating_base_named("root_joint")
    }

    /// [`Model::with_floating_base`] with the free-flyer joint named `joint` (a URDF `floating`
    /// joint keeps its name).
    pub fn with_floating_base_named(&self, joint: &str) -> Result<Model, ModelError> {
        if let Some(fj) = &self.floating {
            return Err(ModelError::Other(alloc::format!(
                "the model already has a floating base (joint \"{fj}\")"
            )));
        }
        if self.joint_index(joint).is_some() || self.locate(joint).is_some() {
            return Err(ModelError::DuplicateName(joint.into()));
        }
        let mut m = self.clone();
        m.floating = Some(joint.into());
        Ok(m.finish())
    }

    /// The same model with its root fixed to the world again (the free-flyer removed); a
    /// fixed-base model is returned as it is.
    pub fn with_fixed_base(&self) -> Model {
        let mut m = self.clone();
        if m.floating.take().is_some() {
            m = m.finish();
        }
        m
    }

    /// Index of the joint with this name.
    pub fn joint_index(&self, joint: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.joint_name == joint)
    }

    /// Index of the body (link) with this name.
    pub fn body_index(&self, link: &str) -> Option<usize> {
        self.bodies.iter().position(|b| b.name == link)
    }

    /// Index of the named frame.
    pub fn frame_index(&self, frame: &str) -> Option<usize> {
        self.frames.iter().position(|f| f.name == frame)
    }

    /// Finds a link or frame by name.
    pub fn locate(&self, name: &str) -> Option<Location> {
        if name == self.root_name {
            Some(Location::Root)
        } else if let Some(i) = self.body_index(name) {
            Some(Location::Body(i))
        } else {
            self.frame_index(name).map(Location::Frame)
        }
    }

    /// Total mass of all links, root included (kg).
    pub fn total_mass(&self) -> f64 {
        self.root_inertia.mass + self.bodies.iter().map(|b| b.inertia.mass).sum::<f64>()
    }

    /// The threshold below which an articulated pivot `D_i` counts as zero (singular H).
    #[inline(always)]
    pub(crate) fn pivot_tolerance(&self, i: usize) -> f64 {
        self.pivot_scale[i]
    }

    /// The threshold below which the LᵀDL pivot of velocity coordinate `k` counts as zero.
    #[inline(always)]
    pub(crate) fn dof_pivot_tolerance(&self, k: usize) -> f64 {
        self.dof_pivot_scale[k]
    }

    /// Recomputes the derived topology arrays; called by the builder and transformations.
    pub(crate) fn finish(mut self) -> Model {
        self.identity = Identity::next();
        let n = self.bodies.len();
        self.parents = self
            .bodies
            .iter()
            .map(|b| b.parent.unwrap_or(NO_PARENT))
            .collect();
        self.depth = Vec::with_capacity(n);
        for i in 0..n {
            let d = match self.parents[i] {
                NO_PARENT => 1,
                p => self.depth[p] + 1,
            };
            self.depth.push(d);
        }
        // Placement rotations that are signed permutations up to rounding (URDF quarter turns)
        // are made exact, so that the algorithms may treat them as index shuffles.
        for b in &mut self.bodies {
            if let Some(p) = SignedPermutation::of(&b.placement.rotation) {
                b.placement.rotation = p.matrix();
            }
        }
        self.canonical = Vec::with_capacity(n);
        for i in 0..n {
            let frame_of_parent = match self.parents[i] {
                NO_PARENT => Matrix3::identity(),
                p => self.canonical[p].frame,
            };
            self.canonical
                .push(CanonicalBody::new(&self.bodies[i], &frame_of_parent));
        }
        self.ancestors = Vec::new();
        self.ancestor_offset = Vec::with_capacity(n + 1);
        for i in 0..n {
            self.ancestor_offset.push(self.ancestors.len());
            let mut j = self.parents[i];
            while j != NO_PARENT {
                self.ancestors.push(j);
                j = self.parents[j];
            }
        }
        self.ancestor_offset.push(self.ancestors.len());
        self.subtree_end = (0..n).map(|i| i + 1).collect();
        for i in (0..n).rev() {
            if let Some(p) = self.parent(i) {
                self.subtree_end[p] = self.subtree_end[p].max(self.subtree_end[i]);
            }
        }
        self.pivot_scale = pivot_scales(&self);
        self.dof_topology();
        self
    }

    /// `dof_ancestors`, `dof_ancestor_offset`, `dof_pivot_scale` (see their docs).
    fn dof_topology(&mut self) {
        let (n, nb) = (self.bodies.len(), self.base_nv());
        self.dof_ancestors = Vec::with_capacity(self.ancestors.len() + n * nb + 15);
        self.dof_ancestor_offset = Vec::with_capacity(n + nb + 1);
        for k in 0..nb {
            self.dof_ancestor_offset.push(self.dof_ancestors.len());
            self.dof_ancestors.extend((0..k).rev());
        }
        for i in 0..n {
            self.dof_ancestor_offset.push(self.dof_ancestors.len());
            let own = &self.ancestors[self.ancestor_offset[i]..self.ancestor_offset[i + 1]];
            self.dof_ancestors.extend(own.iter().map(|a| a + nb));
            self.dof_ancestors.extend((0..nb).rev());
        }
        self.dof_ancestor_offset.push(self.dof_ancestors.len());
        self.dof_pivot_scale = Vec::with_capacity(n + nb);
        if nb > 0 {
            // The whole model as one rigid body about the base origin at q = 0.
            let mut composite: Vec<Inertia> = self.bodies.iter().map(|b| b.inertia).collect();
            let mut total = self.root_inertia;
            for i in (0..n).rev() {
                let c = composite[i].transform_to_parent(
                    &self.bodies[i]
                        .joint
                        .transform(0.0, &self.bodies[i].placement),
                );
                match self.parent(i) {
                    Some(p) => composite[p] += c,
                    None => total += c,
                }
            }
            let angular = 1e-12 * total.rotational.trace();
            let linear = 1e-12 * total.mass;
            self.dof_pivot_scale
                .extend([angular, angular, angular, linear, linear, linear]);
        }
        self.dof_pivot_scale.extend_from_slice(&self.pivot_scale);
    }

    /// The world pose at q = 0 of a link or frame (the root's is the identity): the joint
    /// placements composed from the root, as forward kinematics computes them at q = 0.
    pub(crate) fn pose_at_zero(&self, location: Location) -> Pose {
        let mut body_pose: Vec<Pose> = Vec::with_capacity(self.bodies.len());
        for (i, b) in self.bodies.iter().enumerate() {
            let local = b.joint.transform(0.0, &b.placement).to_pose();
            let pose = match self.parent(i) {
                Some(p) => body_pose[p].compose(&local),
                None => local,
            };
            body_pose.push(pose);
        }
        match location {
            Location::Root => Pose::IDENTITY,
            Location::Body(i) => match &self.bodies[i].link_offset {
                offset if *offset == Transform::IDENTITY => body_pose[i],
                offset => body_pose[i].compose(&offset.to_pose()),
            },
            Location::Frame(k) => {
                let frame = &self.frames[k];
                let local = frame.placement.to_pose();
                match frame.body {
                    Some(b) => body_pose[b].compose(&local),
                    None => local,
                }
            }
        }
    }
}

/// Per-DoF threshold for a zero pivot `D_i` (articulated inertia along the joint): `1e-12` times
/// the trace of the composite rotational inertia about the joint (revolute) or the subtree mass
/// (prismatic) at q = 0, so that only a structurally or numerically zero pivot is refused.
fn pivot_scales(model: &Model) -> Vec<f64> {
    let n = model.bodies.len();
    let mut composite: Vec<Inertia> = model.bodies.iter().map(|b| b.inertia).collect();
    for i in (0..n).rev() {
        if let Some(p) = model.parent(i) {
            let c = composite[i].transform_to_parent(&model.bodies[i].placement);
            composite[p] += c;
        }
    }
    composite
        .iter()
        .zip(&model.bodies)
        .map(|(c, b)| {
            let scale = match b.joint.kind() {
                JointKind::Revolute => c.rotational.trace(),
                JointKind::Prismatic => c.mass,
            };
            1e-12 * scale
        })
        .collect()
}

/// An error in a model description or transformation, naming the element at fault.
#[allow(missing_docs)] // variant fields are named for what they hold
#[derive(Clone, Debug, PartialEq)]
pub enum ModelError {
    /// Two links, joints or frames share a name.
    DuplicateName(String),
    /// A body or frame names a parent that does not exist.
    UnknownParent { element: String, parent: String },
    /// Links not connected to the root (a cycle, or another root).
    Disconnected(Vec<String>),
    /// A joint axis that is zero or not finite.
    ZeroAxis { joint: String },
    /// Negative or non-finite mass.
    InvalidMass { link: String, mass: f64 },
    /// A rotational inertia that is not symmetric positive semi-definite.
    InvalidInertia { link: String, reason: String },
    /// A number that is NaN or infinite.
    NotFinite { element: String, what: String },
    /// A link, frame or joint name that the model does not have.
    UnknownName(String),
    /// Anything else, already phrased.
    Other(String),
}

impl fmt::Display for ModelError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ModelError::DuplicateName(n) => write!(f, "duplicate name \"{n}\""),
            ModelError::UnknownParent { element, parent } => {
                write!(f, "\"{element}\": unknown parent link \"{parent}\"")
            }
            ModelError::Disconnected(names) => write!(
                f,
                "links not connected to the root (several roots or a cycle): {}",
                names
                    .iter()
                    .map(|n| alloc::format!("\"{n}\""))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            ModelError::ZeroAxis { joint } => {
                write!(f, "joint \"{joint}\": axis is zero or not finite")
            }
            ModelError::InvalidMass { link, mass } => {
                write!(f, "link \"{link}\": invalid mass {mass}")
            }
            ModelError::InvalidInertia { link, reason } => {
                write!(f, "link \"{link}\": invalid inertia: {reason}")
            }
            ModelError::NotFinite { element, what } => {
                write!(f, "\"{element}\": {what} is not a finite number")
            }
            ModelError::UnknownName(n) => write!(f, "no link, frame or joint named \"{n}\""),
            ModelError::Other(s) => f.write_str(s),
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for ModelError {}
