//! The number types the engine computes with: `f64`, and on x86-64 the SIMD lane types that
//! hold one `f64` of each of 4 or 8 samples ([`lane`], used by the batch kernels of
//! [`crate::simd`]); the [`Real`] operations common to both; and `sin`/`cos` written once over
//! them ([`trig`]), which every algorithm uses, per call and in the lanes.
//!
//! This module depends on nothing else in the crate.
#[cfg(target_arch = "x86_64")]
pub(crate) mod lane;
pub(crate) mod trig;

use core::ops::{Add, Mul, Neg, Sub};

/// The operations of code written once for `f64` and for the lanes, each a single correctly
/// rounded IEEE-754 operation, so that an `f64` and every lane of a lane type give the same
/// bits.
pub(crate) trait Real:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Neg<Output = Self>
{
    /// Every lane `x`.
    fn splat(x: f64) -> Self;
    /// `self · b + c` with one rounding.
    fn mul_add(self, b: Self, c: Self) -> Self;
    /// `c − self · b` with one rounding.
    fn neg_mul_add(self, b: Self, c: Self) -> Self;
    /// Round to the nearest integer, ties to even.
    fn round_even(self) -> Self;
    /// Round towards −∞.
    fn floor(self) -> Self;
}

impl Real for f64 {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn mul_add(self, b: Self, c: Self) -> Self {
        f64::mul_add(self, b, c)
    }
    #[inline(always)]
    fn neg_mul_add(self, b: Self, c: Self) -> Self {
        // −(a·b) + c = (−a)·b + c exactly, so one rounding of the same value.
        f64::mul_add(-self, b, c)
    }
    #[inline(always)]
    fn round_even(self) -> Self {
        f64::round_ties_even(self)
    }
    #[inline(always)]
    fn floor(self) -> Self {
        f64::floor(self)
    }
}

#[cfg(target_arch = "x86_64")]
impl<L: lane::Lane> Real for L {
    #[inline(always)]
    fn splat(x: f64) -> Self {
        <L as lane::Lane>::splat(x)
    }
    #[inline(always)]
    fn mul_add(self, b: Self, c: Self) -> Self {
        <L as lane::Lane>::mul_add(self, b, c)
    }
    #[inline(always)]
    fn neg_mul_add(self, b: Self, c: Self) -> Self {
        <L as lane::Lane>::neg_mul_add(self, b, c)
    }
    #[inline(always)]
    fn round_even(self) -> Self {
        <L as lane::Lane>::round(self)
    }
    #[inline(always)]
    fn floor(self) -> Self {
        <L as lane::Lane>::floor(self)
    }
}

/// True when this CPU can run the lane types (x86-64 with AVX2 and FMA; checked at run time,
/// cached by the standard library).
pub(crate) fn lanes_supported() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}
