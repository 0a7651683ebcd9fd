//! The buffers of the centroidal algorithms (`algorithms::centroidal`).
use crate::algebra::{Force, Inertia, Motion};
use crate::model::Model;
use alloc::vec;
use alloc::vec::Vec;
use nalgebra::{DMatrix, Vector3};

/// The buffers of the centroidal algorithms (one per `Data`).
#[derive(Clone, Debug)]
pub(crate) struct CentroidalWorkspace {
    /// Body inertias `Iᵢ⁰` in world coordinates, then (in the matrix pass) the composite
    /// inertias `I^c_i`.
    pub(crate) inertia: Vec<Inertia>,
    /// Joint subspaces `Sᵢ⁰` in world coordinates.
    pub(crate) subspace: Vec<Motion>,
    /// Body spatial velocities `vᵢ⁰` (world coordinates).
    pub(crate) velocity: Vec<Motion>,
    /// Body spatial accelerations `aᵢ⁰` (world coordinates, no gravity).
    pub(crate) acceleration: Vec<Motion>,
    /// `A_G` (6 × nv).
    pub(crate) matrix: DMatrix<f64>,
    /// `h_G`.
    pub(crate) momentum: Force,
    /// `ḣ_G`.
    pub(crate) rate: Force,
    /// Centre of mass c (world).
    pub(crate) com: Vector3<f64>,
    /// Centre of mass velocity ċ (world).
    pub(crate) com_velocity: Vector3<f64>,
}

impl CentroidalWorkspace {
    pub(crate) fn new(model: &Model) -> CentroidalWorkspace {
        let n = model.bodies().len();
        CentroidalWorkspace {
            inertia: vec![Inertia::ZERO; n],
            subspace: vec![Motion::ZERO; n],
            velocity: vec![Motion::ZERO; n],
            acceleration: vec![Motion::ZERO; n],
            matrix: DMatrix::zeros(6, model.nv()),
            momentum: Force::ZERO,
            rate: Force::ZERO,
            com: Vector3::zeros(),
            com_velocity: Vector3::zeros(),
        }
    }
}
