//! Featherstone's 6D spatial algebra (*Rigid Body Dynamics Algorithms*, 2008, ch. 2).
//!
//! Conventions, kept everywhere in rigidtree:
//! - spatial vectors are ordered `[angular; linear]`: a motion vector is `[ω; v]` (v = velocity of the
//!   point at the frame's origin), a force vector is `[n; f]` (n = moment about the frame's origin);
//! - a Plücker transform `B_X_A` maps motion coordinates from frame A to frame B; it is stored as the
//!   rotation `E` (A coordinates → B coordinates, i.e. `E = ᴮR_Aᵀ`) and the translation `r` (B's origin
//!   in A coordinates), so that `B_X_A = rot(E) · xlt(r)` and nothing 6×6 is ever built;
//! - SI units throughout.
mod articulated;
mod inertia;
mod motion;
mod transform;

pub use articulated::ArticulatedInertia;
pub(crate) use inertia::congruence_sym;
pub use inertia::Inertia;
pub use motion::{Force, Motion};
pub use transform::{Pose, Transform};

use nalgebra::{Matrix3, Vector3};

/// The skew-symmetric matrix `[v]×` such that `[v]× w = v × w`.
#[inline(always)]
pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}
