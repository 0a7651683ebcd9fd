//! # spatial — rigid-body tree dynamics in Featherstone's spatial algebra
//!
//! The engine of rigidtree: 6D spatial vectors and transforms ([`algebra`]), an immutable
//! kinematic tree ([`Model`], built by [`ModelBuilder`] or imported from URDF), a reusable
//! workspace ([`Data`]) and the algorithms as free functions over `(&Model, &mut Data, …)`:
//!
//! | function | computes | reference |
//! |---|---|---|
//! | [`rnea`] | τ = ID(q, q̇, q̈) | Featherstone 2008, Table 5.1 |
//! | [`crba`] | H(q) | Table 6.2 |
//! | [`ltdl`], [`ltdl_solve`], [`forward_dynamics_crba`] | H = LᵀDL, q̈ = H⁻¹(τ − C) | §6.5 |
//! | [`aba`] | q̈ = FD(q, q̇, τ) | Table 7.1 |
//! | [`rnea_derivatives`], [`aba_derivatives`] | ∂τ/∂(q, q̇, q̈), ∂q̈/∂(q, q̇, τ) | Carpentier & Mansard 2018 |
//! | [`contact_dynamics`], [`contact_dynamics_derivatives`] | q̈, λ under contacts; ∂(q̈, λ)/∂(q, q̇, τ) | §8.1–8.3 |
//!
//! Many states at once go through [`batch`] (rayon blocks, SIMD lanes where the CPU has AVX2 and
//! FMA). The module map and how to add an algorithm: docs/ARCHITECTURE.md.
//!
//! Conventions: spatial vectors `[angular; linear]`, SI units, joint order = model order,
//! right-handed frames, gravity −9.81 m/s² along the root's z unless set. No algorithm allocates.
#![cfg_attr(not(feature = "std"), no_std)]
#![warn(missing_docs)]
extern crate alloc;

// The modules form layers, each using only those of the layers before it (checked by
// tests/module_graph.rs): algebra, real (the number types and sin/cos), error; model; data;
// algorithms; simd (the lane kernels); batch; random (uses model only).
pub mod algebra;
pub mod algorithms;
#[cfg(feature = "std")]
pub mod batch;
mod data;
mod error;
pub mod model;
pub mod random;
#[cfg(feature = "std")]
mod real;
#[cfg(feature = "std")]
mod simd;
/// The lane kernels run per call at width 1, for the benchmark and test behind
/// docs/ARCHITECTURE.md's decision on writing an algorithm once for both paths. Not an API.
#[cfg(all(feature = "std", target_arch = "x86_64"))]
#[doc(hidden)]
pub use simd::prototype::GenericKernels;
mod workspaces;

pub use algebra::{ArticulatedInertia, Force, Inertia, Motion, Pose, Transform};
pub use algorithms::aba::{aba, forward_dynamics_aba};
pub use algorithms::aba_derivatives::{aba_derivatives, forward_dynamics_derivatives};
pub use algorithms::center_of_mass::center_of_mass;
pub use algorithms::centroidal::{
    ccrba, centroidal_momentum, centroidal_momentum_matrix, centroidal_momentum_rate,
};
pub use algorithms::crba::{crba, mass_matrix};
pub use algorithms::energy::{kinetic_energy, potential_energy};
pub use algorithms::jacobian::{frame_jacobian, point_jacobian};
// Frames and contacts.
pub use algorithms::contact_dynamics::{
    constrained_forward_dynamics, contact_dynamics, Contact, ContactKind, ContactSet,
};
pub use algorithms::contact_dynamics_derivatives::{
    constrained_forward_dynamics_derivatives, contact_dynamics_derivatives, ContactDerivatives,
    OwnedContactDerivatives,
};
pub use algorithms::contact_inverse_dynamics::{contact_inverse, contact_inverse_dynamics};
pub use algorithms::frames::{
    frame_acceleration, frame_classical_acceleration, frame_kinematics, frame_velocity, jacobian,
    jacobian_matrix, ReferenceFrame,
};
pub use algorithms::impulse_dynamics::{impulse, impulse_dynamics};
pub use algorithms::kinematics::{forward_kinematics, pose_of};
pub use algorithms::ltdl::{
    forward_dynamics, forward_dynamics_crba, ltdl, ltdl_factors, ltdl_solve,
};
pub use algorithms::rnea::{gravity_torques, inverse_dynamics, nonlinear_effects, rnea};
pub use algorithms::rnea_derivatives::{inverse_dynamics_derivatives, rnea_derivatives};
pub use data::Data;
pub use error::DynamicsError;
pub use model::{
    Body, Frame, Joint, JointKind, JointLimits, Location, Model, ModelBuilder, ModelError,
};
