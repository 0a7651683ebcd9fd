//! Cubic splines on uniform knots: interpolating (natural, not-a-knot) and smoothing (Reinsch),
//! with analytic derivatives; used for the recorded data and the generators.
use std::error::Error;
use std::fmt;

/// Spline construction errors.
#[derive(Clone, Debug, PartialEq)]
pub enum SplineError {
    /// Too few samples: 3 for the natural splines, 4 for not-a-knot.
    TooFewSamples(usize),
    /// A sample, rate or parameter is NaN or infinite.
    NotFinite,
    /// The smoothing parameter is negative, the rate or noise level not positive.
    BadParameter(&'static str),
    /// The banded factorisation met a non-positive pivot (cannot happen for valid input).
    Singular,
}

impl fmt::Display for SplineError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SplineError::TooFewSamples(n) => write!(f, "too few samples ({})", n),
            SplineError::NotFinite => write!(f, "non-finite sample or parameter"),
            SplineError::BadParameter(what) => write!(f, "bad parameter: {}", what),
            SplineError::Singular => write!(f, "singular system"),
        }
    }
}

impl Error for SplineError {}

// ---------------------------------------------------------------------------------------------------------------
// Cubic splines on uniform knots
// ---------------------------------------------------------------------------------------------------------------

/// A cubic spline on uniformly spaced knots `t0 + i / rate`, stored as its values `g_i` and second derivatives
/// `m_i` at the knots, both in *sample units* (the abscissa is the sample index; second derivatives are per
/// sample²). Natural (smoothing and interpolating constructors: m = 0 at both ends) or not-a-knot.
#[derive(Clone, Debug, PartialEq)]
pub struct UniformCubicSpline {
    t0: f64,
    rate: f64,
    values: Vec<f64>,
    second: Vec<f64>,
}

/// The smoothing parameter a joint's walk spline was fitted with, and the resulting residual.
#[derive(Clone, Debug, PartialEq)]
pub struct SmoothingFit {
    /// Dimensionless smoothing parameter λ of `Σ (y_i - g_i)² + λ ∫ g''(u)² du`, u in samples, y in the fitted
    /// units. The physical parameter is `λ / rate³` \[s³\]. 0 for data with no curvature (constant channels).
    pub lambda: f64,
    /// RMS of `y_i - g(t_i)` in the fitted units.
    pub residual_rms: f64,
    /// True if the samples are exactly on a straight line (all second differences zero): the fit is exact.
    pub straight: bool,
}

/// Bounds of the smoothing-parameter search (dimensionless, per sample). At λ = 1e12 the spline already
/// averages over ~1000 samples (cut-off ≈ rate/6300); larger values only worsen the conditioning.
const LAMBDA_MIN: f64 = 1e-8;
const LAMBDA_MAX: f64 = 1e12;

impl UniformCubicSpline {
    /// Cubic smoothing spline (Reinsch 1967, in the Green–Silverman form): minimises
    /// `Σ (y_i - g(u_i))² + λ ∫ g''(u)² du` over natural cubic splines with knots at the samples, u in
    /// sample units. Solves the pentadiagonal system `(R + λ QᵀQ) γ = Qᵀ y` for the interior second
    /// derivatives `γ` by a banded LDLᵀ factorisation in O(n), then `g = y - λ Q γ`. With `lambda = 0` this is
    /// the natural interpolating spline.
    pub fn smoothing(t0: f64, rate: f64, y: &[f64], lambda: f64) -> Result<Self, SplineError> {
        check_input(t0, rate, y)?;
        if !lambda.is_finite() {
            return Err(SplineError::NotFinite);
        }
        if lambda < 0.0 {
            return Err(SplineError::BadParameter(
                "smoothing parameter must be >= 0",
            ));
        }
        let n = y.len();
        let m = n - 2;
        // Qᵀy: second differences at interior knots.
        let rhs: Vec<f64> = (1..n - 1)
            .map(|j| y[j - 1] - 2.0 * y[j] + y[j + 1])
            .collect();
        // R (h = 1): diag 2/3, off-diagonal 1/6. QᵀQ: the [1 -4 6 -4 1] band.
        let diag = 2.0 / 3.0 + 6.0 * lambda;
        let off1 = 1.0 / 6.0 - 4.0 * lambda;
        let off2 = lambda;
        let gamma = solve_pentadiagonal_toeplitz(m, diag, off1, off2, &rhs)?;
        let mut second = vec![0.0; n];
        second[1..n - 1].copy_from_slice(&gamma);
        // g = y - λ Q γ, (Qγ)_i = γ_{i-1} - 2γ_i + γ_{i+1} with γ = 0 at and beyond both ends.
        let values = if lambda == 0.0 {
            y.to_vec()
        } else {
            (0..n)
                .map(|i| {
                    let gm = if i >= 1 { second[i - 1] } else { 0.0 };
                    let gp = if i + 1 < n { second[i + 1] } else { 0.0 };
                    y[i] - lambda * (gm - 2.0 * second[i] + gp)
                })
                .collect()
        };
        Ok(UniformCubicSpline {
            t0,
            rate,
            values,
            second,
        })
    }

    /// The natural interpolating cubic spline through the samples.
    pub fn interpolating(t0: f64, rate: f64, y: &[f64]) -> Result<Self, SplineError> {
        Self::smoothing(t0, rate, y, 0.0)
    }

    /// The not-a-knot interpolating cubic spline through the samples (n ≥ 4): the third derivative is
    /// continuous at the second and the second-to-last knot, so no end condition is imposed on the derivatives
    /// and cubic polynomials are reproduced exactly. On uniform knots the not-a-knot rows reduce to
    /// `m_1 = y_0 - 2 y_1 + y_2` and `m_{n-2} = y_{n-3} - 2 y_{n-2} + y_{n-1}`; the interior second derivatives
    /// solve the tridiagonal system `(m_{i-1} + 4 m_i + m_{i+1}) / 6 = y_{i-1} - 2 y_i + y_{i+1}`, then
    /// `m_0 = 2 m_1 - m_2`, `m_{n-1} = 2 m_{n-2} - m_{n-3}`.
    pub fn not_a_knot(t0: f64, rate: f64, y: &[f64]) -> Result<Self, SplineError> {
        check_input(t0, rate, y)?;
        let n = y.len();
        if n < 4 {
            return Err(SplineError::TooFewSamples(n));
        }
        let d2 = |i: usize| y[i - 1] - 2.0 * y[i] + y[i + 1];
        let mut second = vec![0.0; n];
        second[1] = d2(1);
        second[n - 2] = d2(n - 2);
        if n > 4 {
            // Unknowns m_2 ..= m_{n-3}.
            let mut rhs: Vec<f64> = (2..n - 2).map(d2).collect();
            let k = rhs.len();
            rhs[0] -= second[1] / 6.0;
            rhs[k - 1] -= second[n - 2] / 6.0;
            let inner = solve_pentadiagonal_toeplitz(k, 4.0 / 6.0, 1.0 / 6.0, 0.0, &rhs)?;
            second[2..n - 2].copy_from_slice(&inner);
        }
        second[0] = 2.0 * second[1] - second[2];
        second[n - 1] = 2.0 * second[n - 2] - second[n - 3];
        Ok(UniformCubicSpline {
            t0,
            rate,
            values: y.to_vec(),
            second,
        })
    }

    /// Smoothing spline whose RMS residual equals `target_rms` (Reinsch's criterion with `S = n`, all standard
    /// deviations equal): the residual grows monotonically with λ, so λ is found by geometric bisection in
    /// \[1e-8, 1e12\] until the bracket is within a factor 1 + 1e-9 (about 50 steps; `sqrt` only, so the result
    /// is the same on every IEEE-754 machine). If even λ = 1e12 leaves a smaller residual (nearly straight
    /// data), λ = 1e12 is used; exactly straight data are reproduced exactly.
    pub fn smoothing_to_rms(
        t0: f64,
        rate: f64,
        y: &[f64],
        target_rms: f64,
    ) -> Result<(Self, SmoothingFit), SplineError> {
        check_input(t0, rate, y)?;
        if !target_rms.is_finite() {
            return Err(SplineError::NotFinite);
        }
        if target_rms <= 0.0 {
            return Err(SplineError::BadParameter("target RMS must be > 0"));
        }
        let straight = y.windows(3).all(|w| w[0] - 2.0 * w[1] + w[2] == 0.0);
        if straight {
            let s = Self::interpolating(t0, rate, y)?;
            return Ok((
                s,
                SmoothingFit {
                    lambda: 0.0,
                    residual_rms: 0.0,
                    straight: true,
                },
            ));
        }
        let fit = |lambda: f64| -> Result<(Self, f64), SplineError> {
            let s = Self::smoothing(t0, rate, y, lambda)?;
            let rms = s.residual_rms(y);
            Ok((s, rms))
        };
        let (s_hi, rms_hi) = fit(LAMBDA_MAX)?;
        if rms_hi <= target_rms {
            return Ok((
                s_hi,
                SmoothingFit {
                    lambda: LAMBDA_MAX,
                    residual_rms: rms_hi,
                    straight: false,
                },
            ));
        }
        let (mut lo, mut hi) = (LAMBDA_MIN, LAMBDA_MAX);
        let (s_lo, rms_lo) = fit(lo)?;
        if rms_lo >= target_rms {
            return Ok((
                s_lo,
                SmoothingFit {
                    lambda: lo,
                    residual_rms: rms_lo,
                    straight: false,
                },
            ));
        }
        for _ in 0..200 {
            if hi <= lo * (1.0 + 1e-9) {
                break;
            }
            let mid = (lo * hi).sqrt();
            let (_, rms) = fit(mid)?;
            if rms < target_rms {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let lambda = (lo * hi).sqrt();
        let (s, rms) = fit(lambda)?;
        Ok((
            s,
            SmoothingFit {
                lambda,
                residual_rms: rms,
                straight: false,
            },
        ))
    }

    /// Number of knots.
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// True if there are no knots (never, for a constructed spline).
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// Time of knot `i` \[s\]: `t0 + i / rate`.
    pub fn knot_time(&self, i: usize) -> f64 {
        self.t0 + i as f64 / self.rate
    }

    /// Spline values at the knots (equal to the samples for an interpolating spline).
    pub fn knot_values(&self) -> &[f64] {
        &self.values
    }

    /// RMS of `y_i - g(t_i)`.
    pub fn residual_rms(&self, y: &[f64]) -> f64 {
        let n = self.values.len().min(y.len());
        if n == 0 {
            return 0.0;
        }
        let ss: f64 = (0..n)
            .map(|i| (y[i] - self.values[i]) * (y[i] - self.values[i]))
            .sum();
        (ss / n as f64).sqrt()
    }

    /// Value, first and second time derivative at knot `i` (units per s, per s²). `i` is clamped to the last knot.
    pub fn at_knot(&self, i: usize) -> [f64; 3] {
        let n = self.values.len();
        let i = i.min(n - 1);
        let (g, m) = (&self.values, &self.second);
        let d1 = if i + 1 < n {
            (g[i + 1] - g[i]) - (2.0 * m[i] + m[i + 1]) / 6.0
        } else {
            (g[i] - g[i - 1]) + (m[i - 1] + 2.0 * m[i]) / 6.0
        };
        [g[i], d1 * self.rate, m[i] * self.rate * self.rate]
    }

    /// Value, first and second time derivative at time `t`. Beyond its ends the spline is extended linearly
    /// (tangent line, zero second derivative).
    pub fn eval(&self, t: f64) -> [f64; 3] {
        let n = self.values.len();
        let u = (t - self.t0) * self.rate;
        let (g, m) = (&self.values, &self.second);
        if u < 0.0 {
            let [v, d1, _] = self.at_knot(0);
            return [v + d1 * u / self.rate, d1, 0.0];
        }
        let last = (n - 1) as f64;
        if u > last {
            let [v, d1, _] = self.at_knot(n - 1);
            return [v + d1 * (u - last) / self.rate, d1, 0.0];
        }
        let i = (u.floor() as usize).min(n - 2);
        let s = u - i as f64;
        self.segment(g[i], g[i + 1], m[i], m[i + 1], s)
    }

    fn segment(&self, g0: f64, g1: f64, m0: f64, m1: f64, s: f64) -> [f64; 3] {
        let slope = (g1 - g0) - (2.0 * m0 + m1) / 6.0;
        let v = g0 + s * (slope + s * (m0 / 2.0 + s * (m1 - m0) / 6.0));
        let d1 = slope + s * (m0 + s * (m1 - m0) / 2.0);
        let d2 = m0 + s * (m1 - m0);
        [v, d1 * self.rate, d2 * self.rate * self.rate]
    }
}

fn check_input(t0: f64, rate: f64, y: &[f64]) -> Result<(), SplineError> {
    if y.len() < 3 {
        return Err(SplineError::TooFewSamples(y.len()));
    }
    if !t0.is_finite() || !rate.is_finite() || y.iter().any(|v| !v.is_finite()) {
        return Err(SplineError::NotFinite);
    }
    if rate <= 0.0 {
        return Err(SplineError::BadParameter("rate must be > 0"));
    }
    Ok(())
}

/// Solves `A x = b` for the symmetric positive definite pentadiagonal Toeplitz matrix with `diag` on the
/// diagonal, `off1` on the first and `off2` on the second off-diagonals, by LDLᵀ (L unit lower, bandwidth 2),
/// O(m). With `off2 = 0` it is the tridiagonal (Thomas) solve.
fn solve_pentadiagonal_toeplitz(
    m: usize,
    diag: f64,
    off1: f64,
    off2: f64,
    b: &[f64],
) -> Result<Vec<f64>, SplineError> {
    if m == 0 {
        return Ok(Vec::new());
    }
    let mut d = vec![0.0; m]; // D
    let mut l1 = vec![0.0; m]; // L[i][i-1]
    let mut l2 = vec![0.0; m]; // L[i][i-2]
    for i in 0..m {
        if i >= 2 {
            l2[i] = off2 / d[i - 2];
        }
        if i >= 1 {
            let mut a = off1;
            if i >= 2 {
                a -= l2[i] * l1[i - 1] * d[i - 2];
            }
            l1[i] = a / d[i - 1];
        }
        let mut di = diag;
        if i >= 1 {
            di -= l1[i] * l1[i] * d[i - 1];
        }
        if i >= 2 {
            di -= l2[i] * l2[i] * d[i - 2];
        }
        if di.is_nan() || di <= 0.0 || di.is_infinite() {
            return Err(SplineError::Singular);
        }
        d[i] = di;
    }
    // L z = b
    let mut x = b.to_vec();
    for i in 0..m {
        if i >= 1 {
            x[i] -= l1[i] * x[i - 1];
        }
        if i >= 2 {
            x[i] -= l2[i] * x[i - 2];
        }
    }
    // D w = z
    for i in 0..m {
        x[i] /= d[i];
    }
    // Lᵀ x = w
    for i in (0..m).rev() {
        if i + 1 < m {
            x[i] -= l1[i + 1] * x[i + 1];
        }
        if i + 2 < m {
            x[i] -= l2[i + 2] * x[i + 2];
        }
    }
    Ok(x)
}
