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
