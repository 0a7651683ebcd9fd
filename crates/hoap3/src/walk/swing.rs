//! Swing-foot paths that start and end at rest.
//!
//! With the normalised swing time `τ = (t − t_lift) / T_ss ∈ [0, 1]`, the sole frame of the
//! swing foot moves horizontally from its old foothold `f₀` to the new one `f₁` and rises to the
//! swing height `h` at mid-swing:
//!
//! ```text
//! p_xy(τ) = f₀ + (f₁ − f₀) s(τ),        s(τ) = τ⁴ (35 − 84 τ + 70 τ² − 20 τ³)
//! p_z(τ)  = h b(τ),                      b(τ) = 256 τ⁴ (1 − τ)⁴
//! ```
//!
//! `s` is the degree-7 "smoothstep" (s(0) = 0, s(1) = 1) and `b` the degree-8 bump (b(½) = 1).
//! Both have zero first, second **and third** derivatives at τ = 0 and τ = 1, so the foot lifts
//! off and touches down at rest (zero velocity and acceleration), and the joint trajectory stays
//! C³ across lift-off and touch-down, which keeps the spline-differentiated q̈ free of ringing.
//! The sole stays level (zero roll, pitch and yaw) throughout. Polynomials only: no libm call.
use nalgebra::Vector3;

/// `s(τ)` and its first and second derivatives with respect to τ (τ clamped to [0, 1]).
pub fn smoothstep7(tau: f64) -> [f64; 3] {
    let t = tau.clamp(0.0, 1.0);
    let t2 = t * t;
    let t3 = t2 * t;
    let t4 = t2 * t2;
    let s = t4 * (35.0 - 84.0 * t + 70.0 * t2 - 20.0 * t3);
    // s' = 140 τ³ (1 − τ)³, s'' = 420 τ² (1 − τ)² (1 − 2τ)
    let u = 1.0 - t;
    let d1 = 140.0 * t3 * u * u * u;
    let d2 = 420.0 * t2 * u * u * (1.0 - 2.0 * t);
    [s, d1, d2]
}

/// `b(τ) = 256 τ⁴ (1 − τ)⁴` and its first and second derivatives with respect to τ.
pub fn bump8(tau: f64) -> [f64; 3] {
    let t = tau.clamp(0.0, 1.0);
    let u = 1.0 - t;
    let (t2, u2) = (t * t, u * u);
    let (t3, u3) = (t2 * t, u2 * u);
    let b = 256.0 * t2 * t2 * u2 * u2;
    // b' = 1024 τ³ (1 − τ)³ (1 − 2τ), b'' = 1024 τ² (1 − τ)² (3 − 14 τ + 14 τ²)
    let d1 = 1024.0 * t3 * u3 * (1.0 - 2.0 * t);
    let d2 = 1024.0 * t2 * u2 * (3.0 - 14.0 * t + 14.0 * t2);
    [b, d1, d2]
}

/// The swing sole position at normalised time `tau` between the footholds `from` and `to`
/// (world coordinates, ground at z = 0) with the swing height `height` (m).
pub fn swing_position(
    from: &Vector3<f64>,
    to: &Vector3<f64>,
    height: f64,
    tau: f64,
) -> Vector3<f64> {
    let s = smoothstep7(tau)[0];
    let b = bump8(tau)[0];
    let mut p = from + (to - from) * s;
    p.z = from.z + (to.z - from.z) * s + height * b;
    p
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ends_at_rest_and_derivatives_match() {
        for f in [smoothstep7, bump8] {
            for tau in [0.0, 1.0] {
                let [_, d1, d2] = f(tau);
                assert_eq!((d1, d2), (0.0, 0.0));
            }
            // Derivatives against central differences.
            for i in 1..20 {
                let t = i as f64 / 20.0;
                let h = 1e-5;
                let [_, d1, d2] = f(t);
                let (p, m) = (f(t + h), f(t - h));
                assert!((d1 - (p[0] - m[0]) / (2.0 * h)).abs() < 1e-7);
                assert!((d2 - (p[1] - m[1]) / (2.0 * h)).abs() < 1e-6);
            }
        }
        assert_eq!(smoothstep7(0.0)[0], 0.0);
        assert_eq!(smoothstep7(1.0)[0], 1.0);
        assert_eq!(smoothstep7(0.5)[0], 0.5);
        assert_eq!(bump8(0.5)[0], 1.0);
        assert_eq!(bump8(0.0)[0], 0.0);
        assert_eq!(bump8(1.0)[0], 0.0);
    }

    #[test]
    fn swing_path_endpoints_and_apex() {
        let a = Vector3::new(0.0, 0.044, 0.0);
        let b = Vector3::new(0.16, 0.044, 0.0);
        assert_eq!(swing_position(&a, &b, 0.02, 0.0), a);
        assert_eq!(swing_position(&a, &b, 0.02, 1.0), b);
        let mid = swing_position(&a, &b, 0.02, 0.5);
        assert!((mid - Vector3::new(0.08, 0.044, 0.02)).norm() < 1e-15);
    }
}
