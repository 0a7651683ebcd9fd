//! The buffers of the derivatives of the dynamics (`algorithms::rnea_derivatives`,
//! `algorithms::aba_derivatives`).
use crate::algebra::{Force, Inertia, Motion, Pose};
use crate::model::Model;
use alloc::vec;
use alloc::vec::Vec;
use nalgebra::{DMatrix, Matrix3};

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
    /// Per body, world coordinates: `Sᵢ`, `Ψ̇ᵢ`, `Ψ̈ᵢ`, `vᵢ`, `aᵢ`.
    pub(crate) s: Vec<Motion>,
    pub(crate) psi_d: Vec<Motion>,
    pub(crate) psi_dd: Vec<Motion>,
    pub(crate) v: Vec<Motion>,
    pub(crate) a: Vec<Motion>,
    /// `Fᵢ` (subtree sums after the backward pass).
    pub(crate) f: Vec<Force>,
    /// `I^C_i` (world, structured), and `B^C_i` as its symmetric 3 × 3 part `Σ^C_i` and the
    /// subtree momentum `p^C_i = Σ I_k v_k` (world).
    pub(crate) ic: Vec<Inertia>,
    pub(crate) sigma: Vec<Matrix3<f64>>,
    pub(crate) p: Vec<Force>,
    /// World poses of the bodies.
    pub(crate) pose: Vec<Pose>,
    /// A floating base (unused for a fixed one): its six world subspace columns `Ad(pose) e_l`,
    /// their `Ψ̈ = −a_g × S`, and its subtree sums (the whole model).
    pub(crate) base_s: [Motion; 6],
    pub(crate) base_psi_dd: [Motion; 6],
    /// `v_base × S_l` (world): the base's own columns of `∂a/∂q̇` are `v_base × S_l − v_k × S_l`.
    pub(crate) base_psi_v: [Motion; 6],
    pub(crate) base_ic: Inertia,
    pub(crate) base_sigma: Matrix3<f64>,
    pub(crate) base_p: Force,
    pub(crate) base_f: Force,
    /// The last row of H⁻¹ padded with zeros to a multiple of 4 (the products read every row
    /// of H⁻¹ 4 entries at a time; the other rows run on into the next one).
    pub(crate) minv_last_row: Vec<f64>,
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
            s: vec![Motion::ZERO; n],
            psi_d: vec![Motion::ZERO; n],
            psi_dd: vec![Motion::ZERO; n],
            v: vec![Motion::ZERO; n],
            a: vec![Motion::ZERO; n],
            f: vec![Force::ZERO; n],
            ic: vec![Inertia::ZERO; n],
            sigma: vec![Matrix3::zeros(); n],
            p: vec![Force::ZERO; n],
            pose: vec![Pose::IDENTITY; n],
            base_s: [Motion::ZERO; 6],
            base_psi_dd: [Motion::ZERO; 6],
            base_psi_v: [Motion::ZERO; 6],
            base_ic: Inertia::ZERO,
            base_sigma: Matrix3::zeros(),
            base_p: Force::ZERO,
            base_f: Force::ZERO,
            minv_last_row: vec![0.0; nv.next_multiple_of(4)],
        }
    }
}
