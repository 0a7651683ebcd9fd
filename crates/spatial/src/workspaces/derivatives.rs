//! The buffers of the derivatives of the dynamics (`algorithms::rnea_derivatives`,
//! `algorithms::aba_derivatives`).
use crate::algebra::{Force, Motion, Pose};
use crate::model::Model;
use alloc::vec;
use alloc::vec::Vec;
use nalgebra::{DMatrix, Matrix6, Vector6};

/// The buffers of `rnea_derivatives` and `aba_derivatives`, one
/// per model, inside `Data`.
#[derive(Clone, Debug)]
pub(crate) struct DerivativeWorkspace {
    /// `∂τ/∂q` (nv × nv).
    pub(crate) dtau_dq: DMatrix<f64>,
    /// `∂τ/∂q̇` (nv × nv).
    pub(crate) dtau_dqd: DMatrix<f64>,
    /// `∂q̈/∂q` (nv × nv).
    pub(crate) dqdd_dq: DMatrix<f64>,
    /// `∂q̈/∂q̇` (nv × nv).
    pub(crate) dqdd_dqd: DMatrix<f64>,
    /// `∂q̈/∂τ = H⁻¹` (nv × nv).
    pub(crate) minv: DMatrix<f64>,
    /// The acceleration the last `aba_derivatives` linearised at.
    pub(crate) qdd: Vec<f64>,
    /// Per body, world coordinates: `Sᵢ`, `Ψ̇ᵢ`, `Ψ̈ᵢ`, `vᵢ`, `aᵢ` as 6-vectors.
    pub(crate) s: Vec<Vector6<f64>>,
    pub(crate) psi_d: Vec<Vector6<f64>>,
    pub(crate) psi_dd: Vec<Vector6<f64>>,
    pub(crate) v: Vec<Motion>,
    pub(crate) a: Vec<Motion>,
    /// `Fᵢ` (subtree sums after the backward pass).
    pub(crate) f: Vec<Force>,
    /// `I^C_i`, `B^C_i` (world, 6 × 6).
    pub(crate) ic: Vec<Matrix6<f64>>,
    pub(crate) bc: Vec<Matrix6<f64>>,
    /// World poses of the bodies.
    pub(crate) pose: Vec<Pose>,
}

impl DerivativeWorkspace {
    pub(crate) fn new(model: &Model) -> DerivativeWorkspace {
        let (n, nv) = (model.bodies().len(), model.nv());
        DerivativeWorkspace {
            dtau_dq: DMatrix::zeros(nv, nv),
            dtau_dqd: DMatrix::zeros(nv, nv),
            dqdd_dq: DMatrix::zeros(nv, nv),
            dqdd_dqd: DMatrix::zeros(nv, nv),
            minv: DMatrix::zeros(nv, nv),
            qdd: vec![0.0; nv],
            s: vec![Vector6::zeros(); n],
            psi_d: vec![Vector6::zeros(); n],
            psi_dd: vec![Vector6::zeros(); n],
            v: vec![Motion::ZERO; n],
            a: vec![Motion::ZERO; n],
            f: vec![Force::ZERO; n],
            ic: vec![Matrix6::zeros(); n],
            bc: vec![Matrix6::zeros(); n],
            pose: vec![Pose::IDENTITY; n],
        }
    }
}
