//! [`Data`]: every per-body and per-DoF buffer the algorithms use, sized once from a model.
use crate::algebra::{ArticulatedInertia, Force, Inertia, Motion, Pose, Transform};
use crate::model::Model;
use alloc::vec;
use alloc::vec::Vec;
use nalgebra::DMatrix;

/// The reusable workspace of the algorithms (Pinocchio's `Data`): create it once with
/// [`Data::new`] for a model and pass it, with that model, to every call; no algorithm
/// allocates.
///
/// A `Data` knows the model it was made for (that model or a clone of it): every algorithm
/// checks it on entry and panics, naming the algorithm, when given the `Data` of another model
/// (a model transformed by `with_gravity`, `with_inertia`, `reroot` or `lock` is another model).
/// Its buffers are private and keep the sizes of that model, which is what lets the algorithms
/// index them without bounds checks. Results are read through the accessors below, named after
/// what they hold; per-body quantities are in body coordinates unless said otherwise.
#[derive(Clone, Debug)]
pub struct Data {
    /// The identity of the model this workspace was made for (`Model::identity`).
    pub(crate) model: usize,
    /// `X_up[i] = ⁱX_λ(i)`: parent body frame → body frame.
    pub(crate) x_up: Vec<Transform>,
    /// Body spatial velocities `v_i`.
    pub(crate) v: Vec<Motion>,
    /// Body spatial accelerations `a_i` (in the RNEA they include −a_g).
    pub(crate) a: Vec<Motion>,
    /// Joint transmitted forces `f_i` (RNEA).
    pub(crate) f: Vec<Force>,
    /// Joint torques/forces τ (RNEA output), model order.
    pub(crate) tau: Vec<f64>,
    /// Joint accelerations q̈ (forward dynamics output), model order.
    pub(crate) qdd: Vec<f64>,
    /// Joint-space inertia matrix H (n × n, full symmetric; CRBA output).
    pub(crate) mass_matrix: DMatrix<f64>,
    /// The LᵀDL factor L of H (`H = Lᵀ D L`, L unit lower triangular), row i packed over the
    /// ancestors of body i, nearest first (`Model::ancestors` order); read it with
    /// [`ltdl_factors`](crate::ltdl_factors).
    pub(crate) ltdl_l: Vec<f64>,
    /// The LᵀDL pivots D (n).
    pub(crate) ltdl_d: Vec<f64>,
    /// Composite rigid-body inertias `I^c_i` (CRBA), in the canonical body frames.
    pub(crate) composite: Vec<Inertia>,
    /// World poses of the canonical body frames (CRBA, see `CanonicalBody`).
    pub(crate) crba_pose: Vec<Pose>,
    /// Joint motion subspaces `S_i` in world coordinates (CRBA).
    pub(crate) world_subspace: Vec<Motion>,
    /// Articulated-body inertias `I^A_i` (ABA).
    pub(crate) articulated: Vec<ArticulatedInertia>,
    /// Articulated bias forces `p^A_i` (ABA).
    pub(crate) bias_force: Vec<Force>,
    /// Velocity-product accelerations `c_i = v_i × S_i q̇_i` (ABA).
    pub(crate) bias_acceleration: Vec<Motion>,
    /// `U_i = I^A_i S_i` (ABA).
    pub(crate) u_force: Vec<Force>,
    /// `D_i = S_iᵀ U_i` (ABA).
    pub(crate) d: Vec<f64>,
    /// `u_i = τ_i − S_iᵀ p^A_i` (ABA).
    pub(crate) u: Vec<f64>,
    /// `(sin qᵢ, cos qᵢ)` of the last configuration (revolute joints).
    pub(crate) sin_cos: Vec<(f64, f64)>,
    /// World (root-frame) pose of every body (forward kinematics).
    pub(crate) body_pose: Vec<Pose>,
    /// World (root-frame) pose of every named frame (forward kinematics).
    pub(crate) frame_pose: Vec<Pose>,
    /// The floating base (root link): world pose, spatial velocity, spatial acceleration (in
    /// the RNEA and ABA including −a_g) and the net force on it (RNEA), base coordinates; the
    /// identity and zeros for a fixed base.
    pub(crate) base_pose: Pose,
    pub(crate) base_v: Motion,
    pub(crate) base_a: Motion,
    pub(crate) base_f: Force,
    /// The base's articulated inertia and bias force (ABA) and composite inertia (CRBA).
    pub(crate) base_articulated: ArticulatedInertia,
    pub(crate) base_bias: Force,
    pub(crate) base_composite: Inertia,
    pub(crate) derivatives: crate::workspaces::derivatives::DerivativeWorkspace,
    pub(crate) contact: crate::workspaces::contacts::ContactWorkspace,
    pub(crate) contact_derivatives:
        crate::workspaces::contact_derivatives::ContactDerivativeWorkspace,
    pub(crate) centroidal: crate::workspaces::centroidal::CentroidalWorkspace,
}

impl Data {
    /// Allocates every buffer for `model`.
    pub fn new(model: &Model) -> Data {
        let n = model.bodies().len();
        let nv = model.nv();
        Data {
            model: model.identity.0,
            x_up: vec![Transform::IDENTITY; n],
            v: vec![Motion::ZERO; n],
            a: vec![Motion::ZERO; n],
            f: vec![Force::ZERO; n],
            tau: vec![0.0; nv],
            qdd: vec![0.0; nv],
            mass_matrix: DMatrix::zeros(nv, nv),
            ltdl_l: vec![0.0; model.dof_ancestors.len()],
            ltdl_d: vec![0.0; nv],
            composite: vec![Inertia::ZERO; n],
            crba_pose: vec![Pose::IDENTITY; n],
            world_subspace: vec![Motion::ZERO; n],
            articulated: vec![ArticulatedInertia::default(); n],
            bias_force: vec![Force::ZERO; n],
            bias_acceleration: vec![Motion::ZERO; n],
            u_force: vec![Force::ZERO; n],
            d: vec![0.0; n],
            u: vec![0.0; n],
            sin_cos: vec![(0.0, 1.0); n],
            body_pose: vec![Pose::IDENTITY; n],
            frame_pose: vec![Pose::IDENTITY; model.frames().len()],
            base_pose: Pose::IDENTITY,
            base_v: Motion::ZERO,
            base_a: Motion::ZERO,
            base_f: Force::ZERO,
            base_articulated: ArticulatedInertia::default(),
            base_bias: Force::ZERO,
            base_composite: Inertia::ZERO,
            derivatives: crate::workspaces::derivatives::DerivativeWorkspace::new(model),
            contact: crate::workspaces::contacts::ContactWorkspace::new(model),
            contact_derivatives:
                crate::workspaces::contact_derivatives::ContactDerivativeWorkspace::new(model),
            centroidal: crate::workspaces::centroidal::CentroidalWorkspace::new(model),
        }
    }

    /// True when this workspace was made for `model` (or a clone of it).
    #[inline(always)]
    pub fn is_for(&self, model: &Model) -> bool {
        self.model == model.identity.0
            && self.tau.len() == model.nv()
            && self.v.len() == model.bodies().len()
            && self.ltdl_l.len() == model.dof_ancestors.len()
            && self.frame_pose.len() == model.frames().len()
    }

    /// Panics unless this workspace was made for `model`; `algorithm` names the caller.
    #[inline(always)]
    #[track_caller]
    pub(crate) fn check(&self, model: &Model, algorithm: &str) {
        if !self.is_for(model) {
            wrong_model(algorithm);
        }
    }

    /// Number of degrees of freedom (nv) this workspace was made for.
    pub fn dof(&self) -> usize {
        self.tau.len()
    }

    /// Joint torques/forces τ of the last [`rnea`](crate::rnea) (or C, G), model order.
    pub fn tau(&self) -> &[f64] {
        &self.tau
    }

    /// Joint accelerations q̈ of the last forward dynamics, model order.
    pub fn qdd(&self) -> &[f64] {
        &self.qdd
    }

    /// The joint-space inertia matrix H of the last [`crba`](crate::crba) (n × n, symmetric).
    pub fn mass_matrix(&self) -> &DMatrix<f64> {
        &self.mass_matrix
    }

    /// `X_up[i] = ⁱX_λ(i)` (parent body frame → body frame) at the configuration of the last call
    /// that computes them: the RNEA and its variants, the ABA, forward kinematics and the kinetic
    /// energy (the CRBA works on its own canonical frames and leaves them alone).
    pub fn transforms(&self) -> &[Transform] {
        &self.x_up
    }

    /// Body spatial velocities `v_i` (body coordinates) of the last RNEA, ABA or kinetic energy.
    pub fn velocities(&self) -> &[Motion] {
        &self.v
    }

    /// Body spatial accelerations `a_i` (body coordinates) of the last RNEA (including −a_g) or
    /// ABA.
    pub fn accelerations(&self) -> &[Motion] {
        &self.a
    }

    /// Joint transmitted forces `f_i` (body coordinates) of the last RNEA: the force body i's
    /// joint exerts on it, its subtree's included.
    pub fn joint_forces(&self) -> &[Force] {
        &self.f
    }

    /// World (root-frame) pose of every body's joint frame after
    /// [`forward_kinematics`](crate::forward_kinematics) (see [`pose_of`](crate::pose_of) for
    /// link frames).
    pub fn body_poses(&self) -> &[Pose] {
        &self.body_pose
    }

    /// World pose of the root link (the floating base) at the last configuration; the identity
    /// for a fixed base, whose root frame is the world frame.
    pub fn base_pose(&self) -> Pose {
        self.base_pose
    }

    /// The base's spatial velocity `[ω; v]` (base coordinates) of the last RNEA, ABA or kinetic
    /// energy; zero for a fixed base.
    pub fn base_velocity(&self) -> Motion {
        self.base_v
    }

    /// The base's spatial acceleration (base coordinates) of the last RNEA or ABA, including
    /// −a_g like the bodies' [`accelerations`](Data::accelerations) (q̈'s first six entries are
    /// the true acceleration); zero for a fixed base.
    pub fn base_acceleration(&self) -> Motion {
        self.base_a
    }

    /// World (root-frame) pose of every named frame after
    /// [`forward_kinematics`](crate::forward_kinematics).
    pub fn frame_poses(&self) -> &[Pose] {
        &self.frame_pose
    }
}

#[cold]
#[inline(never)]
#[track_caller]
fn wrong_model(algorithm: &str) -> ! {
    panic!(
        "{algorithm}: this Data was made for another model (make one with Data::new(&model) for \
         each model; with_gravity, with_inertia, reroot and lock make new models)"
    )
}
