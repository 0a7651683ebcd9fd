//! The dynamics algorithms, one file each, as free functions `algo(&Model, &mut Data, …)`.
//!
//! Every in-place function writes into [`Data`] and allocates nothing; slices
//! `q`, `qd`, `qdd`, `tau` have length `model.dof()` in model joint order (checked: a wrong length
//! panics, as an indexing error would). External forces `f_ext`, when given, are one spatial
//! force per body, **expressed in that body's frame** (moment about the body frame origin), and
//! act on the body. A [`Data`] must be one made for the model (checked: another model's
//! panics, naming the algorithm).
pub mod aba;
pub mod center_of_mass;
pub mod centroidal;
pub mod crba;
pub mod energy;
pub mod jacobian;
pub mod kinematics;
pub mod ltdl;
pub mod rnea;
pub mod zmp;

/// Defines a function compiled twice: for the baseline target and, on x86-64 with `std`, with
/// AVX2 and FMA enabled, the version chosen at run time once per call (a cached CPU-feature
/// check). The signature and body are written once, as a plain `fn` item inside the macro.
/// Rust never contracts `a * b + c` into an FMA by itself, so both versions give bit-identical
/// results; the wide version only schedules and packs better.
macro_rules! multiversion {
    (
        $(#[$m:meta])*
        $vis:vis fn $name:ident ( $($a:ident : $t:ty),* $(,)? ) $(-> $r:ty)? $body:block
    ) => {
        $(#[$m])*
        $vis fn $name($($a: $t),*) $(-> $r)? {
            #[inline(always)]
            fn imp($($a: $t),*) $(-> $r)? $body
            #[cfg(all(feature = "std", target_arch = "x86_64"))]
            {
                #[target_feature(enable = "avx2,fma")]
                unsafe fn wide($($a: $t),*) $(-> $r)? {
                    imp($($a),*)
                }
                if std::arch::is_x86_feature_detected!("avx2")
                    && std::arch::is_x86_feature_detected!("fma")
                {
                    // SAFETY: the CPU supports the features `wide` was compiled for.
                    return unsafe { wide($($a),*) };
                }
            }
            imp($($a),*)
        }
    };
}
use crate::data::Data;
pub use crate::error::DynamicsError;
use crate::model::Model;
pub(crate) use multiversion;
#[allow(unused_imports)] // sin/cos without std
use nalgebra::ComplexField;

pub(crate) fn singular(model: &Model, i: usize) -> DynamicsError {
    DynamicsError::SingularInertia {
        joint: model.bodies[i].joint_name.clone(),
    }
}

#[inline(always)]
#[track_caller]
pub(crate) fn check_len(model: &Model, what: &str, len: usize) {
    assert!(
        len == model.dof(),
        "{what} has length {len}, the model has {} DoF",
        model.dof()
    );
}

multiversion! {
    /// Fills `data.x_up` for configuration `q`.
    pub(crate) fn update_transforms(model: &Model, data: &mut Data, q: &[f64]) {
        update_sin_cos(data, q);
        for (i, b) in model.bodies.iter().enumerate() {
            let (s, c) = data.sin_cos[i];
            data.x_up[i] = b.joint.transform_sin_cos(q[i], s, c, &b.placement);
        }
    }
}

/// `data.sin_cos[i] = (sin qᵢ, cos qᵢ)` for every joint, in one independent pass: with `std`,
/// the vector polynomial of the batch lanes, 4 joints at a time (AVX2 + FMA, else the same
/// operations on scalars, bit-identical; `|qᵢ| > 1e5` and ±∞ by libm), so that per-call and
/// batch results share their sin/cos bit for bit; without `std`, libm.
#[inline(always)]
pub(crate) fn update_sin_cos(data: &mut Data, q: &[f64]) {
    #[cfg(feature = "std")]
    crate::real::trig::sin_cos_slice(q, &mut data.sin_cos);
    #[cfg(not(feature = "std"))]
    for (sc, &qi) in data.sin_cos.iter_mut().zip(q) {
        *sc = qi.sin_cos();
    }
}
