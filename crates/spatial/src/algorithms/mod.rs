//! The dynamics algorithms, one file each, as free functions `algo(&Model, &mut Data, …)`.
//!
//! Every in-place function writes into [`Data`] and allocates nothing; slices
//! `q`, `qd`, `qdd`, `tau` have length `model.dof()` in model joint order (checked: a wrong length
//! panics, as an indexing error would). External forces `f_ext`, when given, are one spatial
//! force per body, **expressed in that body's frame** (moment about the body frame origin), and
//! act on the body.
pub mod aba;
pub mod center_of_mass;
pub mod crba;
pub mod energy;
pub mod jacobian;
pub mod kinematics;
pub mod ltdl;
pub mod rnea;
pub mod zmp;

use crate::algebra::{Inertia, Transform};

/// Defines `$name` as a dispatcher to `$imp` compiled twice: for the baseline target and, on
/// x86-64 with `std`, with AVX2 and FMA enabled (chosen at run time, once per call by a cached
/// CPU-feature check). Rust never contracts `a * b + c` into an FMA by itself, so both versions
/// give bit-identical results; the wide version only schedules and packs better.
macro_rules! multiversion {
    ($(#[$m:meta])* $vis:vis fn $name:ident => $imp:ident ( $($a:ident : $t:ty),* $(,)? ) $(-> $r:ty)?) => {
        $(#[$m])*
        $vis fn $name($($a: $t),*) $(-> $r)? {
            #[cfg(all(feature = "std", target_arch = "x86_64"))]
            {
                #[target_feature(enable = "avx2,fma")]
                unsafe fn wide($($a: $t),*) $(-> $r)? {
                    $imp($($a),*)
                }
                if std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") {
                    // SAFETY: the CPU supports the features `wide` was compiled for.
                    return unsafe { wide($($a),*) };
                }
            }
            $imp($($a),*)
        }
    };
}
use crate::data::Data;
use crate::model::{JointKind, Model};
use alloc::string::String;
use alloc::vec;
use alloc::vec::Vec;
use core::fmt;
pub(crate) use multiversion;
#[allow(unused_imports)] // sin/cos without std
use nalgebra::ComplexField;

/// A forward-dynamics failure: the joint-space inertia is singular at a joint.
#[derive(Clone, Debug, PartialEq)]
pub enum DynamicsError {
    /// The articulated inertia seen by this joint is zero (e.g. a chain with no mass beyond it),
    /// so its acceleration is undetermined.
    SingularInertia {
        /// The joint's name.
        joint: String,
    },
}

impl fmt::Display for DynamicsError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DynamicsError::SingularInertia { joint } => write!(
                f,
                "joint \"{joint}\": singular joint-space inertia (no mass or inertia moves with this joint)"
            ),
        }
    }
}

#[cfg(feature = "std")]
impl std::error::Error for DynamicsError {}

pub(crate) fn singular(model: &Model, i: usize) -> DynamicsError {
    DynamicsError::SingularInertia {
        joint: model.bodies[i].joint_name.clone(),
    }
}

#[inline(always)]
pub(crate) fn check_len(model: &Model, what: &str, len: usize) {
    assert!(
        len == model.dof(),
        "{what} has length {len}, the model has {} DoF",
        model.dof()
    );
}

multiversion!(
    /// Fills `data.x_up` for configuration `q`.
    pub(crate) fn update_transforms => update_transforms_impl(model: &Model, data: &mut Data, q: &[f64])
);

#[inline(always)]
fn update_transforms_impl(model: &Model, data: &mut Data, q: &[f64]) {
    update_sin_cos(data, q);
    for (i, b) in model.bodies.iter().enumerate() {
        let (s, c) = data.sin_cos[i];
        data.x_up[i] = b.joint.transform_sin_cos(q[i], s, c, &b.placement);
    }
}

/// `data.sin_cos[i] = (sin qᵢ, cos qᵢ)` for every joint, in one independent pass: with `std`,
/// the vector polynomial of the batch lanes, 4 joints at a time (AVX2 + FMA, else the same
/// operations on scalars, bit-identical; `|qᵢ| > 1e5` and ±∞ by libm), so that per-call and
/// batch results share their sin/cos bit for bit; without `std`, libm.
#[inline(always)]
pub(crate) fn update_sin_cos(data: &mut Data, q: &[f64]) {
    #[cfg(feature = "std")]
    crate::simd::sin_cos_slice(q, &mut data.sin_cos);
    #[cfg(not(feature = "std"))]
    for (sc, &qi) in data.sin_cos.iter_mut().zip(q) {
        *sc = qi.sin_cos();
    }
}

/// Per-DoF threshold for a zero pivot `D_i` (articulated inertia along the joint): `1e-12` times
/// the trace of the composite rotational inertia about the joint (revolute) or the subtree mass
/// (prismatic) at q = 0, so that only a structurally or numerically zero pivot is refused.
pub(crate) fn pivot_scales(model: &Model) -> Vec<f64> {
    let n = model.dof();
    let mut composite: Vec<Inertia> = model.bodies.iter().map(|b| b.inertia).collect();
    let x: Vec<Transform> = model.bodies.iter().map(|b| b.placement).collect();
    for i in (0..n).rev() {
        if let Some(p) = model.parent(i) {
            let c = composite[i].transform_to_parent(&x[i]);
            composite[p] += c;
        }
    }
    let mut out = vec![0.0; n];
    for i in 0..n {
        let c = &composite[i];
        let scale = match model.bodies[i].joint.kind() {
            JointKind::Revolute => c.rotational.trace(),
            JointKind::Prismatic => c.mass,
        };
        out[i] = 1e-12 * scale;
    }
    out
}
