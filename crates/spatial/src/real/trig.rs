//! `sin` and `cos`, evaluated the same way everywhere: per call for the joints of one
//! configuration ([`crate::algorithms`]' `update_sin_cos`, 4 joints per AVX register) and in the
//! lanes of the batch kernels (one sample per lane), so that both paths see bit-identical
//! `(sin q, cos q)`.
//!
//! The scalar `f64::sin_cos` costs two libm calls (~10–20 ns each); 23 joints × 2 calls would
//! take a large share of a ~1 µs RNEA. This is a vectorisable replacement:
//!
//! 1. **Range reduction** (Cody–Waite): `k = round(x · 2/π)`, `r = x − k·π/2` with π/2 split
//!    into three doubles `P1 + P2 + P3` (each the rounded remainder of the previous), the
//!    products subtracted with FMA (`k·Pᵢ` exact inside the FMA), so `r ∈ [−π/4, π/4]` is
//!    correct to about one ulp of `r` for `|x| ≤ 1e5` (`|k| < 2¹⁷`).
//! 2. **Polynomials** on `[−π/4, π/4]`: the Taylor series, whose coefficients `±1/n!` need no
//!    fitting, taken far enough that the truncation error is far below an ulp:
//!    `sin r = r + r·z·(−1/3! + z/5! − … + z⁷/17!)` with `z = r²` (first omitted term
//!    `r¹⁹/19! < 1e−19`) and `cos r = 1 + z·(−1/2! + z/4! − … + z⁷/16!)` (first omitted term
//!    `r¹⁸/18! < 3e−18`), both by Horner's rule in FMAs. The leading term is added last, so
//!    the rounding error is below one ulp (measured against libm in the tests: ≤ 1 ulp).
//! 3. **Quadrant**: with `j = k mod 4`, `a = j mod 2`, `b = ⌊j/2⌋` (all exact small integers in
//!    f64), `sin x = ±((1−a)·sin r + a·cos r)`, `cos x = ±((1−a)·cos r − a·sin r)`, sign
//!    `1 − 2b`; one of each pair of products is exactly zero, so the selection is exact.
//!
//! **One rounding sequence on every machine.** The evaluation ([`kernel`]) is written once,
//! generic over [`Real`](super::Real): AVX2 + FMA lanes, or a plain `f64` whose `mul_add` is
//! `f64::mul_add`. Every step is an IEEE-754 operation with a single correct rounding (add,
//! sub, mul, fused multiply–add, round-to-nearest-even, floor, negation), so the scalar form
//! gives the same bits as the vector one: on CPUs without FMA it is slow (`f64::mul_add` is then
//! a software `fma`) but identical.
//!
//! Arguments with `|x| > 1e5` and ±∞ go through libm's `sin` and `cos`, lane by lane (the other
//! lanes of a group keep the polynomial, so the result of an argument never depends on its
//! neighbours); NaN propagates through the polynomial to NaN, as in libm. `sin(±0) = +0`.
use super::Real;

/// Largest |x| handled by the polynomial.
const LIMIT: f64 = 1e5;

const FRAC_2_PI: f64 = core::f64::consts::FRAC_2_PI;
/// π/2 = P1 + P2 + P3 (+ less than 1e−48).
const P1: f64 = core::f64::consts::FRAC_PI_2;
const P2: f64 = 6.123_233_995_736_766e-17;
const P3: f64 = -1.497_384_904_859_169_8e-33;

// Taylor coefficients ±1/n!.
const S3: f64 = -1.0 / 6.0;
const S5: f64 = 1.0 / 120.0;
const S7: f64 = -1.0 / 5040.0;
const S9: f64 = 1.0 / 362_880.0;
const S11: f64 = -1.0 / 39_916_800.0;
const S13: f64 = 1.0 / 6_227_020_800.0;
const S15: f64 = -1.0 / 1_307_674_368_000.0;
const S17: f64 = 1.0 / 355_687_428_096_000.0;
const C2: f64 = -0.5;
const C4: f64 = 1.0 / 24.0;
const C6: f64 = -1.0 / 720.0;
const C8: f64 = 1.0 / 40_320.0;
const C10: f64 = -1.0 / 3_628_800.0;
const C12: f64 = 1.0 / 479_001_600.0;
const C14: f64 = -1.0 / 87_178_291_200.0;
const C16: f64 = 1.0 / 20_922_789_888_000.0;

/// `(sin x, cos x)` by the polynomial (meaningful for `|x| ≤ 1e5`; NaN gives NaN).
#[inline(always)]
pub(crate) fn kernel<T: Real>(x: T) -> (T, T) {
    let c = T::splat;
    let k = (x * c(FRAC_2_PI)).round_even();
    let r = k.neg_mul_add(c(P1), x);
    let r = k.neg_mul_add(c(P2), r);
    let r = k.neg_mul_add(c(P3), r);
    let z = r * r;
    let ps = c(S17).mul_add(z, c(S15));
    let ps = ps.mul_add(z, c(S13));
    let ps = ps.mul_add(z, c(S11));
    let ps = ps.mul_add(z, c(S9));
    let ps = ps.mul_add(z, c(S7));
    let ps = ps.mul_add(z, c(S5));
    let ps = ps.mul_add(z, c(S3));
    let sin_r = (r * z).mul_add(ps, r);
    let pc = c(C16).mul_add(z, c(C14));
    let pc = pc.mul_add(z, c(C12));
    let pc = pc.mul_add(z, c(C10));
    let pc = pc.mul_add(z, c(C8));
    let pc = pc.mul_add(z, c(C6));
    let pc = pc.mul_add(z, c(C4));
    let pc = pc.mul_add(z, c(C2));
    let cos_r = pc.mul_add(z, c(1.0));
    // Quadrant j = k mod 4 as a = j mod 2, b = ⌊j/2⌋.
    let j = (k * c(0.25)).floor().neg_mul_add(c(4.0), k);
    let b = (j * c(0.5)).floor();
    let a = b.neg_mul_add(c(2.0), j);
    let not_a = c(1.0) - a;
    let sign = b.neg_mul_add(c(2.0), c(1.0));
    let s = a.mul_add(cos_r, not_a * sin_r);
    let co = not_a.mul_add(cos_r, -(a * sin_r));
    (sign * s, sign * co)
}

/// `(sin x, cos x)` of one `f64`, bit-identical to a lane of [`sin_cos`].
#[inline(always)]
pub(crate) fn sin_cos_f64(x: f64) -> (f64, f64) {
    if x.abs() > LIMIT {
        return (x.sin(), x.cos());
    }
    kernel(x)
}

/// `(sin x, cos x)` of every lane.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub(crate) fn sin_cos<L: super::lane::Lane>(x: L) -> (L, L) {
    let (s, c) = kernel(x);
    if x.any_abs_gt(LIMIT) {
        return fix_large(x, s, c);
    }
    (s, c)
}

/// The lanes of `x` beyond the polynomial's range by libm, the others kept.
#[cfg(target_arch = "x86_64")]
#[cold]
#[inline(never)]
fn fix_large<L: super::lane::Lane>(x: L, s: L, c: L) -> (L, L) {
    let pick = |l: usize, poly: L, f: fn(f64) -> f64| {
        let xl = x.lane(l);
        if xl.abs() > LIMIT {
            f(xl)
        } else {
            poly.lane(l)
        }
    };
    (
        L::from_fn(|l| pick(l, s, f64::sin)),
        L::from_fn(|l| pick(l, c, f64::cos)),
    )
}

/// `out[i] = (sin q[i], cos q[i])` for `i < min(len)`: the per-call sin/cos pass of the
/// algorithms, with the polynomial of the lanes, so that a configuration gets the same bits as
/// in a batch lane. Four joints at a time in AVX registers on CPUs with AVX2 and FMA (checked at
/// run time, cached), otherwise the same operations on scalars with `f64::mul_add`
/// (bit-identical). Allocates nothing.
#[inline]
pub(crate) fn sin_cos_slice(q: &[f64], out: &mut [(f64, f64)]) {
    #[cfg(target_arch = "x86_64")]
    if super::lanes_supported() {
        // SAFETY: AVX2 and FMA were detected.
        return unsafe { sin_cos_slice_avx2(q, out) };
    }
    for (o, &x) in out.iter_mut().zip(q) {
        *o = sin_cos_f64(x);
    }
}

/// `out[i] = (sin q[i], cos q[i])`, four at a time in AVX registers (the tail padded).
///
/// # Safety
/// The CPU must support AVX2 and FMA.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
pub(crate) unsafe fn sin_cos_slice_avx2(q: &[f64], out: &mut [(f64, f64)]) {
    use super::lane::{F64x4, Lane};
    let n = q.len().min(out.len());
    let (q, out) = (&q[..n], &mut out[..n]);
    let mut qs = q.chunks_exact(4);
    let mut os = out.chunks_exact_mut(4);
    for (x, o) in (&mut qs).zip(&mut os) {
        let (s, c) = sin_cos(F64x4::from_fn(|l| x[l]));
        for (l, o) in o.iter_mut().enumerate() {
            *o = (s.lane(l), c.lane(l));
        }
    }
    let (x, o) = (qs.remainder(), os.into_remainder());
    if !x.is_empty() {
        let v = F64x4::from_fn(|l| x.get(l).copied().unwrap_or(0.0));
        let (s, c) = sin_cos(v);
        for (l, o) in o.iter_mut().enumerate() {
            *o = (s.lane(l), c.lane(l));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::{sin_cos_f64, LIMIT};

    /// One unit in the last place of `y`.
    fn ulp(y: f64) -> f64 {
        let y = y.abs().max(f64::MIN_POSITIVE);
        f64::from_bits(y.to_bits() + 1) - y
    }

    /// Arguments: dense on [−4π, 4π], sparse up to the polynomial's limit, next to multiples
    /// of π/2 (where the reduced argument is smallest), and special values.
    fn arguments() -> Vec<f64> {
        let mut xs = Vec::new();
        let mut rng = crate::random::Rng::new(11);
        for _ in 0..200_000 {
            xs.push(rng.range(-12.6, 12.6));
        }
        for _ in 0..50_000 {
            xs.push(rng.range(-1e5, 1e5));
        }
        for k in 1..2000 {
            let x = k as f64 * core::f64::consts::FRAC_PI_2;
            let (up, down) = (
                f64::from_bits(x.to_bits() + 1),
                f64::from_bits(x.to_bits() - 1),
            );
            xs.extend([x, up, down, -x, -up, -down]);
        }
        xs.extend([0.0, -0.0, 1e-300, -1e-300, 5e-324, 1e5, -1e5]);
        xs.resize(xs.len().div_ceil(8) * 8, 0.5);
        xs
    }

    /// Worst error against libm: (in ulps of the result where |result| ≥ 1e−3, in ulps of 1
    /// near the zeros of sin and cos, where the result is the reduced argument).
    fn worst_error(xs: &[f64], mut f: impl FnMut(f64) -> (f64, f64)) -> (f64, f64) {
        let (mut worst, mut worst_abs) = (0.0f64, 0.0f64);
        for &x in xs {
            let (s, c) = f(x);
            for (a, b) in [(s, x.sin()), (c, x.cos())] {
                let err = (a - b).abs();
                if b.abs() >= 1e-3 {
                    worst = worst.max(err / ulp(b));
                } else {
                    worst_abs = worst_abs.max(err / ulp(1.0));
                }
            }
        }
        (worst, worst_abs)
    }

    #[test]
    fn scalar_polynomial_agrees_with_libm_to_an_ulp() {
        let (worst, worst_abs) = worst_error(&arguments(), sin_cos_f64);
        eprintln!("scalar: worst error {worst} ulp, near zeros {worst_abs} ulp(1)");
        assert!(worst <= 1.0, "worst error {worst} ulp");
        assert!(worst_abs <= 0.01, "near zeros {worst_abs} ulp(1)");
    }

    #[test]
    fn scalar_large_and_special_arguments() {
        for x in [2e5, -3e7, 1e300, LIMIT * (1.0 + f64::EPSILON)] {
            assert_eq!(sin_cos_f64(x), (x.sin(), x.cos()));
        }
        for x in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN] {
            let (s, c) = sin_cos_f64(x);
            assert!(s.is_nan() && c.is_nan(), "{x}");
        }
        assert_eq!(sin_cos_f64(0.0), (0.0, 1.0));
    }

    /// The update of a whole configuration through the dispatcher, whatever the CPU.
    #[test]
    fn slice_matches_the_scalar_polynomial_bit_for_bit() {
        let xs = arguments();
        for len in [0, 1, 3, 4, 5, 8, 23, 26, 34, 1000] {
            let q = &xs[xs.len() - len..];
            let mut out = vec![(f64::NAN, f64::NAN); len + 1];
            super::sin_cos_slice(q, &mut out);
            for (x, got) in q.iter().zip(&out) {
                let want = sin_cos_f64(*x);
                assert_eq!(got.0.to_bits(), want.0.to_bits(), "sin {x}");
                assert_eq!(got.1.to_bits(), want.1.to_bits(), "cos {x}");
            }
            // Nothing past the configuration is written.
            assert!(out[len].0.is_nan());
        }
    }

    #[cfg(target_arch = "x86_64")]
    mod lanes {
        use super::super::{sin_cos, sin_cos_f64};
        use super::{arguments, worst_error};
        use crate::real::lane::{F64x4, F64x8, Lane};

        #[target_feature(enable = "avx2,fma")]
        unsafe fn four(x: [f64; 4]) -> [(f64, f64); 4] {
            let (s, c) = sin_cos(F64x4::from_fn(|l| x[l]));
            [0, 1, 2, 3].map(|l| (s.lane(l), c.lane(l)))
        }

        #[target_feature(enable = "avx2,fma")]
        unsafe fn eight(x: &[f64]) -> Vec<(f64, f64)> {
            let (s, c) = sin_cos(F64x8::from_fn(|l| x[l]));
            (0..8).map(|l| (s.lane(l), c.lane(l))).collect()
        }

        /// Bits of a result, with every NaN the same.
        fn bits(v: f64) -> u64 {
            if v.is_nan() {
                f64::NAN.to_bits()
            } else {
                v.to_bits()
            }
        }

        fn special() -> Vec<f64> {
            let mut xs = arguments();
            xs.extend([
                2e5,
                -2e5,
                f64::INFINITY,
                f64::NEG_INFINITY,
                f64::NAN,
                1.0,
                -3.0,
                1e300,
            ]);
            xs
        }

        #[test]
        fn lanes_agree_with_libm_to_an_ulp() {
            if !crate::real::lanes_supported() {
                eprintln!("SKIPPED: the lane sin/cos needs x86-64 with AVX2 and FMA");
                return;
            }
            let xs = arguments();
            let mut got = Vec::with_capacity(xs.len());
            for x in xs.chunks_exact(4) {
                // SAFETY: AVX2 and FMA were detected.
                got.extend(unsafe { four([x[0], x[1], x[2], x[3]]) });
            }
            let (worst, worst_abs) = {
                let mut it = got.iter();
                worst_error(&xs, |_| *it.next().unwrap())
            };
            eprintln!("lanes: worst error {worst} ulp, near zeros {worst_abs} ulp(1)");
            assert!(worst <= 1.0, "worst error {worst} ulp");
            assert!(worst_abs <= 0.01, "near zeros {worst_abs} ulp(1)");
        }

        /// Both lane widths and the scalar form give the same bits, lane by lane, including
        /// groups that mix large, infinite and NaN arguments with ordinary ones.
        #[test]
        fn lanes_and_scalar_are_bit_identical() {
            if !crate::real::lanes_supported() {
                eprintln!("SKIPPED: the lane sin/cos needs x86-64 with AVX2 and FMA");
                return;
            }
            let mut xs = special();
            // Mix the special values into otherwise ordinary groups.
            let mut rng = crate::random::Rng::new(5);
            for i in 0..xs.len() {
                let j = (rng.range(0.0, xs.len() as f64) as usize).min(xs.len() - 1);
                xs.swap(i, j);
            }
            xs.resize(xs.len().div_ceil(8) * 8, 0.25);
            for x in xs.chunks_exact(8) {
                // SAFETY: AVX2 and FMA were detected.
                let (lo, hi, w8) = unsafe {
                    (
                        four([x[0], x[1], x[2], x[3]]),
                        four([x[4], x[5], x[6], x[7]]),
                        eight(x),
                    )
                };
                for (l, &xl) in x.iter().enumerate() {
                    let want = sin_cos_f64(xl);
                    let w4 = if l < 4 { lo[l] } else { hi[l - 4] };
                    for got in [w4, w8[l]] {
                        assert_eq!(bits(got.0), bits(want.0), "sin {xl}");
                        assert_eq!(bits(got.1), bits(want.1), "cos {xl}");
                    }
                }
            }
        }

        #[test]
        fn large_and_special_arguments_use_libm() {
            if !crate::real::lanes_supported() {
                eprintln!("SKIPPED: the lane sin/cos needs x86-64 with AVX2 and FMA");
                return;
            }
            // SAFETY: AVX2 and FMA were detected.
            let got = unsafe { four([2e5, f64::INFINITY, f64::NAN, 1.0]) };
            assert_eq!(got[0], (2e5f64.sin(), 2e5f64.cos()));
            assert!(got[1].0.is_nan() && got[1].1.is_nan());
            assert!(got[2].0.is_nan() && got[2].1.is_nan());
            // The ordinary lane of a group with large ones keeps the polynomial.
            assert_eq!(got[3], sin_cos_f64(1.0));
            // NaN alone stays on the vector path and still gives NaN.
            let got = unsafe { four([f64::NAN, 0.5, -0.5, 3.0]) };
            assert!(got[0].0.is_nan() && got[0].1.is_nan());
        }
    }
}
