//! [`Data`]: every per-body and per-DoF buffer the algorithms use, sized once from a model.
use crate::algebra::{ArticulatedInertia, Force, Inertia, Motion, Pose, Transform};
use crate::model::Model;
use alloc::vec;
use alloc::vec::Vec;
use nalgebra::DMatrix;

/// The reusable workspace of the algorithms (Pinocchio's `Data`): create it once with
/// [`Data::new`] and pass it to every call; no algorithm allocates.
///
/// Results are left in public fields, named after what they hold. All per-body quantities are in
/// body coordinates unless said otherwise.
#[derive(Clone, Debug)]
pub struct Data {
    /// `X_up[i] = ⁱX_λ(i)`: parent body frame → body frame, at the configuration of the last
    /// call that computes it (RNEA and its variants, ABA, forward kinematics; the CRBA works on
    /// its own canonical frames and leaves it alone).
    pub x_up: Vec<Transform>,
    /// Body spatial velocities `v_i` (body coordinates).
    pub v: Vec<Motion>,
    /// Body spatial accelerations `a_i` (body coordinates; in RNEA they include −a_g).
    pub a: Vec<Motion>,
    /// Joint transmitted forces `f_i` (RNEA), body coordinates.
    pub f: Vec<Force>,
    /// Joint torques/forces τ (RNEA output), model order.
    pub tau: Vec<f64>,
    /// Joint accelerations q̈ (forward dynamics output), model order.
    pub qdd: Vec<f64>,
    /// Joint-space inertia matrix H (n × n, full symmetric; CRBA output).
    pub mass_matrix: DMatrix<f64>,
    /// The LᵀDL factor L of H (`H = Lᵀ D L`, L unit lower triangular), row i packed over the
    /// ancestors of body i, nearest first (`Model::ancestors` order); read it with
    /// [`ltdl_factors`](crate::ltdl_factors).
    pub(crate) ltdl_l: Vec<f64>,
    /// The LᵀDL pivots D (n).
    pub(crate) ltdl_d: Vec<f64>,
    /// Composite rigid-body inertias `I^c_i` (CRBA), in the canonical body frames (the body
    /// frames up to a signed axis permutation, see the CRBA).
    pub composite: Vec<Inertia>,
    /// World poses of the canonical body frames (CRBA, see `CanonicalBody`).
    pub(crate) crba_pose: Vec<Pose>,
    /// Joint motion subspaces `S_i` in world coordinates (CRBA).
    pub(crate) world_subspace: Vec<Motion>,
    /// Articulated-body inertias `I^A_i` (ABA).
    pub articulated: Vec<ArticulatedInertia>,
    /// Articulated bias forces `p^A_i` (ABA).
    pub bias_force: Vec<Force>,
    /// Velocity-product accelerations `c_i = v_i × S_i q̇_i` (ABA).
    pub bias_acceleration: Vec<Motion>,
    /// `U_i = I^A_i S_i` (ABA).
    pub u_force: Vec<Force>,
    /// `D_i = S_iᵀ U_i` (ABA).
    pub d: Vec<f64>,
    /// `u_i = τ_i − S_iᵀ p^A_i` (ABA).
    pub u: Vec<f64>,
    /// `(sin qᵢ, cos qᵢ)` of the last configuration (revolute joints).
    pub(crate) sin_cos: Vec<(f64, f64)>,
    /// World (root-frame) pose of every body (forward kinematics).
    pub body_pose: Vec<Pose>,
    /// World (root-frame) pose of every named frame (forward kinematics).
    pub frame_pose: Vec<Pose>,
}

impl Data {
    /// Allocates every buffer for `model`.
    pub fn new(model: &Model) -> Data {
        let n = model.dof();
        Data {
            x_up: vec![Transform::IDENTITY; n],
            v: vec![Motion::ZERO; n],
            a: vec![Motion::ZERO; n],
            f: vec![Force::ZERO; n],
            tau: vec![0.0; n],
            qdd: vec![0.0; n],
            mass_matrix: DMatrix::zeros(n, n),
            ltdl_l: vec![0.0; model.ancestors.len()],
            ltdl_d: vec![0.0; n],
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
        }
    }

    /// Number of degrees of freedom this workspace was made for.
    pub fn dof(&self) -> usize {
        self.tau.len()
    }
}
