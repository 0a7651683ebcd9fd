//! The dynamics algorithms, one file each, as free functions `algo(&Model, &mut Data, …)`.
//!
//! Every in-place function writes into [`Data`] and allocates nothing; `q` has length
//! `model.nq()` and `qd`, `qdd`, `tau` length `model.nv()`, in model order (the floating base's
//! coordinates first, see [`crate::model::configuration`]; checked: a wrong length or a base
//! quaternion that is not of unit norm panics, as an indexing error would — check user input
//! with [`Model::check_configuration`] first). External forces `f_ext`, when given, are one
//! spatial force per moving body (the floating base first, then the bodies in model order),
//! **expressed in that body's frame** (moment about the body frame origin), and act on it. A [`Data`] must be one made for the model (checked: another model's
//! panics, naming the algorithm).
pub mod aba;
pub mod aba_derivatives;
pub mod center_of_mass;
pub mod centroidal;
pub mod contact_dynamics;
pub mod contact_dynamics_derivatives;
pub mod contact_inverse_dynamics;
pub mod crba;
pub mod energy;
pub mod frames;
pub mod impulse_dynamics;
pub mod jacobian;
pub mod kinematics;
pub mod ltdl;
pub mod rnea;
pub mod rnea_derivatives;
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

/// Panics unless a velocity-space vector (q̇, q̈, τ, …) has length nv.
#[inline(always)]
#[track_caller]
pub(crate) fn check_len(model: &Model, what: &str, len: usize) {
    assert!(
        len == model.nv(),
        "{what} has length {len}, the model has nv = {} velocity coordinates",
        model.nv()
    );
}

/// Panics unless a configuration has length nq.
#[inline(always)]
#[track_caller]
pub(crate) fn check_q(model: &Model, q: &[f64]) {
    assert!(
        q.len() == model.nq(),
        "q has length {}, the model has nq = {} configuration coordinates",
        q.len(),
        model.nq()
    );
}

/// Panics unless `f_ext` has one force per moving body: the bodies, and the base first when it
/// floats.
#[inline(always)]
#[track_caller]
pub(crate) fn check_f_ext(model: &Model, f_ext: Option<&[crate::algebra::Force]>) {
    if let Some(f) = f_ext {
        let want = model.bodies.len() + usize::from(model.is_floating());
        assert!(
            f.len() == want,
            "f_ext has length {}, the model has {want} moving bodies{}",
            f.len(),
            if model.is_floating() {
                " (the floating base first)"
            } else {
                ""
            }
        );
    }
}

/// Splits `f_ext` into the base's force (zero for a fixed base) and the bodies'.
#[inline(always)]
pub(crate) fn split_f_ext<'f>(
    model: &Model,
    f_ext: Option<&'f [crate::algebra::Force]>,
) -> (crate::algebra::Force, Option<&'f [crate::algebra::Force]>) {
    match f_ext {
        Some(f) if model.is_floating() => (f[0], Some(&f[1..])),
        f => (crate::algebra::Force::ZERO, f),
    }
}

/// Sets `data.base_pose` for `q` (checked) and fills `data.x_up` for the joint coordinates.
pub(crate) fn update_transforms(model: &Model, data: &mut Data, q: &[f64]) {
    data.base_pose = model.base_pose(q);
    update_joint_transforms(model, data, &q[model.base_nq()..]);
}

multiversion! {
    /// Fills `data.x_up` for the joint coordinates `qj` (length n).
    fn update_joint_transforms(model: &Model, data: &mut Data, qj: &[f64]) {
        update_sin_cos(data, qj);
        for (i, b) in model.bodies.iter().enumerate() {
            let (s, c) = data.sin_cos[i];
            data.x_up[i] = b.joint.transform_sin_cos(qj[i], s, c, &b.placement);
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
