//! Lane types: `W` doubles, one per sample, with the arithmetic the lane algorithms need.
//!
//! [`F64x4`] is one AVX register (`__m256d`), [`F64x8`] two of them (8 samples at once: two
//! independent dependency chains per operation, which hides the FMA latency better). Both are
//! written with `std::arch::x86_64` intrinsics from AVX, AVX2 and FMA only, so they need Rust
//! 1.80 (the workspace's `rust-version`), not the AVX-512 intrinsics of Rust 1.89.
//!
//! # Safety
//! Every method is `#[inline(always)]` and calls AVX/FMA intrinsics. The types are only ever
//! created inside the `#[target_feature(enable = "avx2,fma")]` entry points of
//! `crate::simd` (its `block.rs`), which are called only after `is_x86_feature_detected!` confirmed both
//! features; there the methods are inlined into code compiled for those features.
use core::arch::x86_64::*;
use core::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

/// A vector of `WIDTH` doubles, lane `l` belonging to sample `l` of a group.
pub(crate) trait Lane:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
{
    /// Number of lanes (samples).
    const WIDTH: usize;
    /// Every lane `x`.
    fn splat(x: f64) -> Self;
    /// Every lane zero.
    fn zero() -> Self;
    /// Lane `l` is `f(l)`.
    fn from_fn(f: impl FnMut(usize) -> f64) -> Self;
    /// Lane `l` is `src[l · stride]`.
    fn strided(src: &[f64], stride: usize) -> Self;
    /// Lane `l`.
    fn lane(self, l: usize) -> f64;
    /// Writes `v[c]`'s lane `l` to `dst[l · stride + c]` for `c < 4`, `l < WIDTH` (a transpose
    /// of four consecutive values of every sample into the samples' rows).
    fn store_transposed4(v: &[Self; 4], dst: &mut [f64], stride: usize);
    /// [`Lane::store_transposed4`] to `dst + l · stride + c` without bounds checks.
    ///
    /// # Safety
    /// `dst + l · stride + c` must be valid for writes for `l < WIDTH`, `c < 4`.
    unsafe fn store_transposed4_raw(v: &[Self; 4], dst: *mut f64, stride: usize);
    /// Writes `0.0` to `dst + l · stride + c` for `l < WIDTH`, `c < 4`.
    ///
    /// # Safety
    /// As [`Lane::store_transposed4_raw`].
    unsafe fn store_zero4_raw(dst: *mut f64, stride: usize);
    /// The inverse of [`Lane::store_transposed4`]: lane `l` of value `c` is
    /// `src[l · stride + c]`.
    fn load_transposed4(src: &[f64], stride: usize) -> [Self; 4];
    /// `self · b + c` with one rounding.
    fn mul_add(self, b: Self, c: Self) -> Self;
    /// `c − self · b` with one rounding.
    fn neg_mul_add(self, b: Self, c: Self) -> Self;
    /// `self · b − c` with one rounding.
    fn mul_sub(self, b: Self, c: Self) -> Self;
    /// Round to the nearest integer, ties to even.
    fn round(self) -> Self;
    /// Round towards −∞.
    fn floor(self) -> Self;
    /// True when every lane satisfies `lane > t` (false for NaN lanes).
    fn all_gt(self, t: f64) -> bool;
    /// True when some lane has `|lane| > t` (NaN lanes do not count).
    fn any_abs_gt(self, t: f64) -> bool;
}

/// Four samples in one `__m256d`.
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub(crate) struct F64x4(__m256d);

/// Eight samples in two `__m256d`.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(32))]
pub(crate) struct F64x8(__m256d, __m256d);

/// One sample in a plain `f64`: the 1-wide lane type of the prototype that runs the lane
/// kernels per call (docs/ARCHITECTURE.md, "Writing an algorithm once for both paths"). Needs
/// no CPU feature; every operation is the scalar one.
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub(crate) struct F64x1(pub(crate) f64);

macro_rules! scalar_binop {
    ($tr:ident, $f:ident, $tra:ident, $fa:ident, $op:tt) => {
        impl $tr for F64x1 {
            type Output = F64x1;
            #[inline(always)]
            fn $f(self, o: F64x1) -> F64x1 {
                F64x1(self.0 $op o.0)
            }
        }
        impl $tra for F64x1 {
            #[inline(always)]
            fn $fa(&mut self, o: F64x1) {
                self.0 = self.0 $op o.0;
            }
        }
    };
}
scalar_binop!(Add, add, AddAssign, add_assign, +);
scalar_binop!(Sub, sub, SubAssign, sub_assign, -);
scalar_binop!(Mul, mul, MulAssign, mul_assign, *);
impl Div for F64x1 {
    type Output = F64x1;
    #[inline(always)]
    fn div(self, o: F64x1) -> F64x1 {
        F64x1(self.0 / o.0)
    }
}
impl Neg for F64x1 {
    type Output = F64x1;
    #[inline(always)]
    fn neg(self) -> F64x1 {
        F64x1(-self.0)
    }
}

impl Lane for F64x1 {
    const WIDTH: usize = 1;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        F64x1(x)
    }
    #[inline(always)]
    fn zero() -> Self {
        F64x1(0.0)
    }
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        F64x1(f(0))
    }
    #[inline(always)]
    fn strided(src: &[f64], _stride: usize) -> Self {
        F64x1(src[0])
    }
    #[inline(always)]
    fn lane(self, _l: usize) -> f64 {
        self.0
    }
    #[inline(always)]
    fn store_transposed4(v: &[Self; 4], dst: &mut [f64], _stride: usize) {
        for (d, x) in dst[..4].iter_mut().zip(v) {
            *d = x.0;
        }
    }
    #[inline(always)]
    unsafe fn store_transposed4_raw(v: &[Self; 4], dst: *mut f64, _stride: usize) {
        for (c, x) in v.iter().enumerate() {
            // SAFETY: the caller guarantees `dst + c` is valid for c < 4 (one lane).
            unsafe { *dst.add(c) = x.0 };
        }
    }
    #[inline(always)]
    unsafe fn store_zero4_raw(dst: *mut f64, _stride: usize) {
        for c in 0..4 {
            // SAFETY: as store_transposed4_raw.
            unsafe { *dst.add(c) = 0.0 };
        }
    }
    #[inline(always)]
    fn load_transposed4(src: &[f64], _stride: usize) -> [Self; 4] {
        [F64x1(src[0]), F64x1(src[1]), F64x1(src[2]), F64x1(src[3])]
    }
    #[inline(always)]
    fn mul_add(self, b: Self, c: Self) -> Self {
        F64x1(f64::mul_add(self.0, b.0, c.0))
    }
    #[inline(always)]
    fn neg_mul_add(self, b: Self, c: Self) -> Self {
        F64x1(f64::mul_add(-self.0, b.0, c.0))
    }
    #[inline(always)]
    fn mul_sub(self, b: Self, c: Self) -> Self {
        F64x1(f64::mul_add(self.0, b.0, -c.0))
    }
    #[inline(always)]
    fn round(self) -> Self {
        F64x1(f64::round_ties_even(self.0))
    }
    #[inline(always)]
    fn floor(self) -> Self {
        F64x1(f64::floor(self.0))
    }
    #[inline(always)]
    fn all_gt(self, t: f64) -> bool {
        self.0 > t
    }
    #[inline(always)]
    fn any_abs_gt(self, t: f64) -> bool {
        self.0.abs() > t
    }
}

macro_rules! binop {
    ($t:ident, $tr:ident, $f:ident, $tra:ident, $fa:ident, |$a:ident, $b:ident| $x:expr) => {
        impl $tr for $t {
            type Output = $t;
            #[inline(always)]
            fn $f(self, o: $t) -> $t {
                let ($a, $b) = (self, o);
                // SAFETY: see the module documentation.
                unsafe { $x }
            }
        }
        impl $tra for $t {
            #[inline(always)]
            fn $fa(&mut self, o: $t) {
                *self = $tr::$f(*self, o);
            }
        }
    };
}

/// The 4×4 transpose of `(a, b, c, d)` (rows) into `dst[l · stride ..][..4]` for `l < 4`.
///
/// # Safety
/// AVX (see the module documentation); `dst` must hold `3 · stride + 4` values.
#[inline(always)]
unsafe fn transpose4(
    a: __m256d,
    b: __m256d,
    c: __m256d,
    d: __m256d,
    dst: &mut [f64],
    stride: usize,
) {
    let dst = &mut dst[..3 * stride + 4];
    let ab_lo = _mm256_unpacklo_pd(a, b); // a0 b0 a2 b2
    let ab_hi = _mm256_unpackhi_pd(a, b); // a1 b1 a3 b3
    let cd_lo = _mm256_unpacklo_pd(c, d); // c0 d0 c2 d2
    let cd_hi = _mm256_unpackhi_pd(c, d); // c1 d1 c3 d3
    let r0 = _mm256_permute2f128_pd::<0x20>(ab_lo, cd_lo); // a0 b0 c0 d0
    let r1 = _mm256_permute2f128_pd::<0x20>(ab_hi, cd_hi); // a1 b1 c1 d1
    let r2 = _mm256_permute2f128_pd::<0x31>(ab_lo, cd_lo); // a2 b2 c2 d2
    let r3 = _mm256_permute2f128_pd::<0x31>(ab_hi, cd_hi); // a3 b3 c3 d3
    let p = dst.as_mut_ptr();
    _mm256_storeu_pd(p, r0);
    _mm256_storeu_pd(p.add(stride), r1);
    _mm256_storeu_pd(p.add(2 * stride), r2);
    _mm256_storeu_pd(p.add(3 * stride), r3);
}

/// [`transpose4`] to raw `dst` rows (no bounds checks).
///
/// # Safety
/// AVX; `dst + l · stride + c` valid for writes for `l, c < 4`.
#[inline(always)]
unsafe fn transpose4_raw(
    a: __m256d,
    b: __m256d,
    c: __m256d,
    d: __m256d,
    p: *mut f64,
    stride: usize,
) {
    let ab_lo = _mm256_unpacklo_pd(a, b);
    let ab_hi = _mm256_unpackhi_pd(a, b);
    let cd_lo = _mm256_unpacklo_pd(c, d);
    let cd_hi = _mm256_unpackhi_pd(c, d);
    _mm256_storeu_pd(p, _mm256_permute2f128_pd::<0x20>(ab_lo, cd_lo));
    _mm256_storeu_pd(p.add(stride), _mm256_permute2f128_pd::<0x20>(ab_hi, cd_hi));
    _mm256_storeu_pd(
        p.add(2 * stride),
        _mm256_permute2f128_pd::<0x31>(ab_lo, cd_lo),
    );
    _mm256_storeu_pd(
        p.add(3 * stride),
        _mm256_permute2f128_pd::<0x31>(ab_hi, cd_hi),
    );
}

/// Zeros to raw `dst` rows `l < rows`, 4 values each.
///
/// # Safety
/// AVX; `dst + l · stride + c` valid for writes for `l < rows`, `c < 4`.
#[inline(always)]
unsafe fn zero_rows_raw(p: *mut f64, stride: usize, rows: usize) {
    let z = _mm256_setzero_pd();
    for l in 0..rows {
        _mm256_storeu_pd(p.add(l * stride), z);
    }
}

/// Four rows `src[l · stride ..][..4]`, `l < 4`, transposed: value `c` holds column `c`.
///
/// # Safety
/// AVX (see the module documentation).
#[inline(always)]
unsafe fn load4(src: &[f64], stride: usize) -> [__m256d; 4] {
    let src = &src[..3 * stride + 4];
    let p = src.as_ptr();
    let a = _mm256_loadu_pd(p);
    let b = _mm256_loadu_pd(p.add(stride));
    let c = _mm256_loadu_pd(p.add(2 * stride));
    let d = _mm256_loadu_pd(p.add(3 * stride));
    let ab_lo = _mm256_unpacklo_pd(a, b);
    let ab_hi = _mm256_unpackhi_pd(a, b);
    let cd_lo = _mm256_unpacklo_pd(c, d);
    let cd_hi = _mm256_unpackhi_pd(c, d);
    [
        _mm256_permute2f128_pd::<0x20>(ab_lo, cd_lo),
        _mm256_permute2f128_pd::<0x20>(ab_hi, cd_hi),
        _mm256_permute2f128_pd::<0x31>(ab_lo, cd_lo),
        _mm256_permute2f128_pd::<0x31>(ab_hi, cd_hi),
    ]
}

// ---------------------------------------------------------------- F64x4

binop!(F64x4, Add, add, AddAssign, add_assign, |a, b| F64x4(
    _mm256_add_pd(a.0, b.0)
));
binop!(F64x4, Sub, sub, SubAssign, sub_assign, |a, b| F64x4(
    _mm256_sub_pd(a.0, b.0)
));
binop!(F64x4, Mul, mul, MulAssign, mul_assign, |a, b| F64x4(
    _mm256_mul_pd(a.0, b.0)
));

impl Div for F64x4 {
    type Output = F64x4;
    #[inline(always)]
    fn div(self, o: F64x4) -> F64x4 {
        // SAFETY: see the module documentation.
        unsafe { F64x4(_mm256_div_pd(self.0, o.0)) }
    }
}

impl Neg for F64x4 {
    type Output = F64x4;
    #[inline(always)]
    fn neg(self) -> F64x4 {
        // SAFETY: see the module documentation.
        unsafe { F64x4(_mm256_xor_pd(self.0, _mm256_set1_pd(-0.0))) }
    }
}

impl Lane for F64x4 {
    const WIDTH: usize = 4;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        // SAFETY: see the module documentation.
        unsafe { F64x4(_mm256_set1_pd(x)) }
    }
    #[inline(always)]
    fn zero() -> Self {
        // SAFETY: see the module documentation.
        unsafe { F64x4(_mm256_setzero_pd()) }
    }
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        let (a, b, c, d) = (f(0), f(1), f(2), f(3));
        // SAFETY: see the module documentation.
        unsafe { F64x4(_mm256_setr_pd(a, b, c, d)) }
    }
    #[inline(always)]
    fn strided(src: &[f64], stride: usize) -> Self {
        let s = &src[..3 * stride + 1];
        // SAFETY: see the module documentation.
        unsafe {
            F64x4(_mm256_setr_pd(
                s[0],
                s[stride],
                s[2 * stride],
                s[3 * stride],
            ))
        }
    }
    #[inline(always)]
    fn lane(self, l: usize) -> f64 {
        // SAFETY: `__m256d` and `[f64; 4]` have the same size and every bit pattern is valid.
        let a: [f64; 4] = unsafe { core::mem::transmute(self.0) };
        a[l]
    }
    #[inline(always)]
    fn store_transposed4(v: &[Self; 4], dst: &mut [f64], stride: usize) {
        // SAFETY: see the module documentation; `transpose4` checks the length of `dst`.
        unsafe { transpose4(v[0].0, v[1].0, v[2].0, v[3].0, dst, stride) }
    }
    #[inline(always)]
    unsafe fn store_transposed4_raw(v: &[Self; 4], dst: *mut f64, stride: usize) {
        transpose4_raw(v[0].0, v[1].0, v[2].0, v[3].0, dst, stride)
    }
    #[inline(always)]
    unsafe fn store_zero4_raw(dst: *mut f64, stride: usize) {
        zero_rows_raw(dst, stride, 4)
    }
    #[inline(always)]
    fn load_transposed4(src: &[f64], stride: usize) -> [Self; 4] {
        // SAFETY: see the module documentation; `load4` checks the length of `src`.
        let [a, b, c, d] = unsafe { load4(src, stride) };
        [F64x4(a), F64x4(b), F64x4(c), F64x4(d)]
    }
    #[inline(always)]
    fn mul_add(self, b: Self, c: Self) -> Self {
        // SAFETY: see the module documentation.
        unsafe { F64x4(_mm256_fmadd_pd(self.0, b.0, c.0)) }
    }
    #[inline(always)]
    fn neg_mul_add(self, b: Self, c: Self) -> Self {
        // SAFETY: see the module documentation.
        unsafe { F64x4(_mm256_fnmadd_pd(self.0, b.0, c.0)) }
    }
    #[inline(always)]
    fn mul_sub(self, b: Self, c: Self) -> Self {
        // SAFETY: see the module documentation.
        unsafe { F64x4(_mm256_fmsub_pd(self.0, b.0, c.0)) }
    }
    #[inline(always)]
    fn round(self) -> Self {
        // SAFETY: see the module documentation.
        unsafe {
            F64x4(_mm256_round_pd::<
                { _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC },
            >(self.0))
        }
    }
    #[inline(always)]
    fn floor(self) -> Self {
        // SAFETY: see the module documentation.
        unsafe { F64x4(_mm256_floor_pd(self.0)) }
    }
    #[inline(always)]
    fn all_gt(self, t: f64) -> bool {
        // SAFETY: see the module documentation.
        unsafe {
            let m = _mm256_cmp_pd::<_CMP_GT_OQ>(self.0, _mm256_set1_pd(t));
            _mm256_movemask_pd(m) == 0xF
        }
    }
    #[inline(always)]
    fn any_abs_gt(self, t: f64) -> bool {
        // SAFETY: see the module documentation.
        unsafe {
            let abs = _mm256_andnot_pd(_mm256_set1_pd(-0.0), self.0);
            let m = _mm256_cmp_pd::<_CMP_GT_OQ>(abs, _mm256_set1_pd(t));
            _mm256_movemask_pd(m) != 0
        }
    }
}

// ---------------------------------------------------------------- F64x8

binop!(F64x8, Add, add, AddAssign, add_assign, |a, b| F64x8(
    _mm256_add_pd(a.0, b.0),
    _mm256_add_pd(a.1, b.1)
));
binop!(F64x8, Sub, sub, SubAssign, sub_assign, |a, b| F64x8(
    _mm256_sub_pd(a.0, b.0),
    _mm256_sub_pd(a.1, b.1)
));
binop!(F64x8, Mul, mul, MulAssign, mul_assign, |a, b| F64x8(
    _mm256_mul_pd(a.0, b.0),
    _mm256_mul_pd(a.1, b.1)
));

impl Div for F64x8 {
    type Output = F64x8;
    #[inline(always)]
    fn div(self, o: F64x8) -> F64x8 {
        // SAFETY: see the module documentation.
        unsafe { F64x8(_mm256_div_pd(self.0, o.0), _mm256_div_pd(self.1, o.1)) }
    }
}

impl Neg for F64x8 {
    type Output = F64x8;
    #[inline(always)]
    fn neg(self) -> F64x8 {
        // SAFETY: see the module documentation.
        unsafe {
            let s = _mm256_set1_pd(-0.0);
            F64x8(_mm256_xor_pd(self.0, s), _mm256_xor_pd(self.1, s))
        }
    }
}

impl Lane for F64x8 {
    const WIDTH: usize = 8;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        // SAFETY: see the module documentation.
        unsafe {
            let v = _mm256_set1_pd(x);
            F64x8(v, v)
        }
    }
    #[inline(always)]
    fn zero() -> Self {
        // SAFETY: see the module documentation.
        unsafe { F64x8(_mm256_setzero_pd(), _mm256_setzero_pd()) }
    }
    #[inline(always)]
    fn from_fn(mut f: impl FnMut(usize) -> f64) -> Self {
        let (a, b, c, d) = (f(0), f(1), f(2), f(3));
        let (e, g, h, i) = (f(4), f(5), f(6), f(7));
        // SAFETY: see the module documentation.
        unsafe { F64x8(_mm256_setr_pd(a, b, c, d), _mm256_setr_pd(e, g, h, i)) }
    }
    #[inline(always)]
    fn strided(src: &[f64], stride: usize) -> Self {
        let s = &src[..7 * stride + 1];
        let t = stride;
        // SAFETY: see the module documentation.
        unsafe {
            F64x8(
                _mm256_setr_pd(s[0], s[t], s[2 * t], s[3 * t]),
                _mm256_setr_pd(s[4 * t], s[5 * t], s[6 * t], s[7 * t]),
            )
        }
    }
    #[inline(always)]
    fn lane(self, l: usize) -> f64 {
        // SAFETY: two `__m256d` (repr(C), no padding) have the layout of `[f64; 8]`.
        let a: [f64; 8] = unsafe { core::mem::transmute(self) };
        a[l]
    }
    #[inline(always)]
    fn store_transposed4(v: &[Self; 4], dst: &mut [f64], stride: usize) {
        // SAFETY: see the module documentation; `transpose4` checks the length of `dst`.
        unsafe {
            transpose4(v[0].0, v[1].0, v[2].0, v[3].0, dst, stride);
            transpose4(
                v[0].1,
                v[1].1,
                v[2].1,
                v[3].1,
                &mut dst[4 * stride..],
                stride,
            );
        }
    }
    #[inline(always)]
    unsafe fn store_transposed4_raw(v: &[Self; 4], dst: *mut f64, stride: usize) {
        transpose4_raw(v[0].0, v[1].0, v[2].0, v[3].0, dst, stride);
        transpose4_raw(v[0].1, v[1].1, v[2].1, v[3].1, dst.add(4 * stride), stride);
    }
    #[inline(always)]
    unsafe fn store_zero4_raw(dst: *mut f64, stride: usize) {
        zero_rows_raw(dst, stride, 8)
    }
    #[inline(always)]
    fn load_transposed4(src: &[f64], stride: usize) -> [Self; 4] {
        // SAFETY: see the module documentation; `load4` checks the length of `src`.
        let ([a, b, c, d], [e, f, g, h]) =
            unsafe { (load4(src, stride), load4(&src[4 * stride..], stride)) };
        [F64x8(a, e), F64x8(b, f), F64x8(c, g), F64x8(d, h)]
    }
    #[inline(always)]
    fn mul_add(self, b: Self, c: Self) -> Self {
        // SAFETY: see the module documentation.
        unsafe {
            F64x8(
                _mm256_fmadd_pd(self.0, b.0, c.0),
                _mm256_fmadd_pd(self.1, b.1, c.1),
            )
        }
    }
    #[inline(always)]
    fn neg_mul_add(self, b: Self, c: Self) -> Self {
        // SAFETY: see the module documentation.
        unsafe {
            F64x8(
                _mm256_fnmadd_pd(self.0, b.0, c.0),
                _mm256_fnmadd_pd(self.1, b.1, c.1),
            )
        }
    }
    #[inline(always)]
    fn mul_sub(self, b: Self, c: Self) -> Self {
        // SAFETY: see the module documentation.
        unsafe {
            F64x8(
                _mm256_fmsub_pd(self.0, b.0, c.0),
                _mm256_fmsub_pd(self.1, b.1, c.1),
            )
        }
    }
    #[inline(always)]
    fn round(self) -> Self {
        const R: i32 = _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC;
        // SAFETY: see the module documentation.
        unsafe { F64x8(_mm256_round_pd::<R>(self.0), _mm256_round_pd::<R>(self.1)) }
    }
    #[inline(always)]
    fn floor(self) -> Self {
        // SAFETY: see the module documentation.
        unsafe { F64x8(_mm256_floor_pd(self.0), _mm256_floor_pd(self.1)) }
    }
    #[inline(always)]
    fn all_gt(self, t: f64) -> bool {
        // SAFETY: see the module documentation.
        unsafe {
            let t = _mm256_set1_pd(t);
            let m = _mm256_and_pd(
                _mm256_cmp_pd::<_CMP_GT_OQ>(self.0, t),
                _mm256_cmp_pd::<_CMP_GT_OQ>(self.1, t),
            );
            _mm256_movemask_pd(m) == 0xF
        }
    }
    #[inline(always)]
    fn any_abs_gt(self, t: f64) -> bool {
        // SAFETY: see the module documentation.
        unsafe {
            let s = _mm256_set1_pd(-0.0);
            let t = _mm256_set1_pd(t);
            let m = _mm256_or_pd(
                _mm256_cmp_pd::<_CMP_GT_OQ>(_mm256_andnot_pd(s, self.0), t),
                _mm256_cmp_pd::<_CMP_GT_OQ>(_mm256_andnot_pd(s, self.1), t),
            );
            _mm256_movemask_pd(m) != 0
        }
    }
}
