//! `sin` and `cos` of every lane at once.
//!
//! The scalar `f64::sin_cos` costs two libm calls (~10–20 ns each); 23 joints × 2 calls per
//! sample would take most of the lane RNEA's time. This is a vectorisable replacement:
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
//! Lanes with `|x| > 1e5`, ±∞ (or a group containing one) go through the scalar
//! `f64::sin_cos`; NaN propagates through the polynomial to NaN, as in libm.
use super::lane::Lane;

/// Largest |x| handled by the vector path.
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

/// `(sin x, cos x)` of every lane.
#[inline(always)]
pub(crate) fn sin_cos<L: Lane>(x: L) -> (L, L) {
    if x.any_abs_gt(LIMIT) {
        return sin_cos_scalar(x);
    }
    let k = (x * L::splat(FRAC_2_PI)).round();
    let r = k.neg_mul_add(L::splat(P1), x);
    let r = k.neg_mul_add(L::splat(P2), r);
    let r = k.neg_mul_add(L::splat(P3), r);
    let z = r * r;
    let c = L::splat;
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

#[cold]
#[inline(never)]
fn sin_cos_scalar<L: Lane>(x: L) -> (L, L) {
    (
        L::from_fn(|l| x.lane(l).sin()),
        L::from_fn(|l| x.lane(l).cos()),
    )
}

#[cfg(test)]
mod tests {
    use super::sin_cos;
    use crate::simd::lane::{F64x4, Lane};

    #[target_feature(enable = "avx2,fma")]
    unsafe fn four(x: [f64; 4]) -> [(f64, f64); 4] {
        let (s, c) = sin_cos(F64x4::from_fn(|l| x[l]));
        [0, 1, 2, 3].map(|l| (s.lane(l), c.lane(l)))
    }

    /// One unit in the last place of `y`.
    fn ulp(y: f64) -> f64 {
        let y = y.abs().max(f64::MIN_POSITIVE);
        f64::from_bits(y.to_bits() + 1) - y
    }

    /// Arguments: dense on [−4π, 4π], sparse up to the vector range's limit, and next to
    /// multiples of π/2, where the reduced argument is smallest.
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
        while xs.len() % 4 != 0 {
            xs.push(0.5);
        }
        xs
    }

    #[test]
    fn sin_cos_agree_with_libm_to_an_ulp() {
        if !crate::simd::lanes_supported() {
            return;
        }
        let (mut worst, mut worst_abs) = (0.0f64, 0.0f64);
        for x in arguments().chunks_exact(4) {
            let x = [x[0], x[1], x[2], x[3]];
            // SAFETY: AVX2 and FMA were detected.
            let got = unsafe { four(x) };
            for (xi, (s, c)) in x.iter().zip(got) {
                for (a, b) in [(s, xi.sin()), (c, xi.cos())] {
                    let err = (a - b).abs();
                    if b.abs() >= 1e-3 {
                        // Relative to the result: at most one ulp.
                        worst = worst.max(err / ulp(b));
                    } else {
                        // Near a zero of sin or cos the result is the reduced argument, exact
                        // to about an ulp of the argument's reduction.
                        worst_abs = worst_abs.max(err / ulp(1.0));
                    }
                }
            }
        }
        eprintln!("worst error {worst} ulp, near zeros {worst_abs} ulp(1)");
        assert!(worst <= 1.0, "worst error {worst} ulp");
        assert!(
            worst_abs <= 0.01,
            "worst error near zeros {worst_abs} ulp(1)"
        );
    }

    #[test]
    fn large_and_special_arguments_use_libm() {
        if !crate::simd::lanes_supported() {
            return;
        }
        // SAFETY: AVX2 and FMA were detected.
        let got = unsafe { four([2e5, f64::INFINITY, f64::NAN, 1.0]) };
        assert_eq!(got[0], (2e5f64.sin(), 2e5f64.cos()));
        assert!(got[1].0.is_nan() && got[1].1.is_nan());
        assert!(got[2].0.is_nan() && got[2].1.is_nan());
        assert_eq!(got[3], (1.0f64.sin(), 1.0f64.cos()));
        // NaN alone stays on the vector path and still gives NaN.
        let got = unsafe { four([f64::NAN, 0.5, -0.5, 3.0]) };
        assert!(got[0].0.is_nan() && got[0].1.is_nan());
    }
}
