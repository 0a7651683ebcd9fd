//! Kajita's cart-table ZMP preview controller, in Katayama's integral-action
//! (servo) form.
//!
//! # Model
//!
//! Each horizontal axis (x forward, y lateral) is treated independently as a
//! *cart on a table*: a point mass at constant height `z_c` whose horizontal
//! position `x` is driven by its jerk `u = d³x/dt³`. With the sampling period
//! `T` (s) and the state `x(k) = [x, ẋ, ẍ]ᵀ` (m, m/s, m/s²) the exact
//! zero-order-hold discretisation is
//!
//! ```text
//! x(k+1) = A x(k) + B u(k),         p(k) = C x(k)
//!
//!     ⎡1  T  T²/2⎤        ⎡T³/6⎤
//! A = ⎢0  1  T   ⎥,   B = ⎢T²/2⎥,   C = [1  0  −z_c/g]
//!     ⎣0  0  1   ⎦        ⎣T   ⎦
//! ```
//!
//! where `p` (m) is the cart-table ZMP, `p = x − (z_c/g) ẍ`, and `g` (m/s²)
//! the gravitational acceleration.
//!
//! # Integral-action preview control (Katayama et al. 1985)
//!
//! With the ZMP error `e(k) = p(k) − p_ref(k)` and the increments
//! `Δx(k) = x(k) − x(k−1)`, `Δu(k) = u(k) − u(k−1)`, the augmented state
//! `X(k) = [e(k); Δx(k)]` (dimension 4) evolves as
//!
//! ```text
//! X(k+1) = Ã X(k) + B̃ Δu(k) − Ĩ Δp_ref(k+1)
//!
//!     ⎡1  CA⎤        ⎡CB⎤        ⎡1⎤        ⎡CA⎤
//! Ã = ⎣0  A ⎦,   B̃ = ⎣B ⎦,   Ĩ = ⎣0⎦,   F̃ = ⎣A ⎦   (so Ã = [Ĩ  F̃])
//! ```
//!
//! and the cost `J = Σ_k Q_e e(k)² + Δx(k)ᵀ Q_x Δx(k) + R Δu(k)²`, i.e.
//! `Q̃ = diag(Q_e, Q_x)`, is minimised with the stabilising solution `P` of
//! the discrete algebraic Riccati equation (DARE)
//!
//! ```text
//! P = ÃᵀPÃ − ÃᵀPB̃ (R + B̃ᵀPB̃)⁻¹ B̃ᵀPÃ + Q̃.
//! ```
//!
//! With the scalar `s = R + B̃ᵀPB̃` the gains are
//!
//! ```text
//! G_i    = s⁻¹ B̃ᵀ P Ĩ                          (scalar)
//! G_x    = s⁻¹ B̃ᵀ P F̃                          (1×3)
//! K      = s⁻¹ B̃ᵀ P Ã = [G_i  G_x],   Ã_c = Ã − B̃ K
//! G_d(j) = −s⁻¹ B̃ᵀ (Ã_cᵀ)^(j−1) P Ĩ,   j = 1 … N   (so G_d(1) = −G_i)
//! ```
//!
//! and, summing the incremental law, the jerk applied at sample `k` is
//!
//! ```text
//! u(k) = −G_i Σ_{i=0..k} e(i) − G_x x(k) − Σ_{j=1..N} G_d(j) p_ref(k+j).
//! ```
//!
//! The sum may start from a non-zero value `Σ_{i<0} e(i)` (see
//! [`PreviewController::equilibrium_error_sum`], used by
//! [`PreviewController::run`] to start exactly at rest).
//! The preview gains `G_d(j)` are negative; `N = round(t_preview / T)`.
//! Units: `u` in m/s³, so `G_i` and `G_d(j)` are in 1/s³ (jerk per metre of
//! ZMP), and `G_x = [G_x,pos (1/s³), G_x,vel (1/s²), G_x,acc (1/s)]`.
//!
//! Reference: S. Kajita et al., "Biped walking pattern generation by using
//! preview control of zero-moment point", ICRA 2003; T. Katayama et al.,
//! "Design of an optimal controller for a discrete-time system subject to
//! previewable demand", Int. J. Control 41(3), 1985.

use std::fmt;

use nalgebra::{Matrix3, Matrix4, Matrix4x3, RowVector3, RowVector4, Vector3, Vector4};

/// Standard gravity (m/s²) used by [`PreviewParams::new`].
pub const STANDARD_GRAVITY: f64 = 9.81;

/// Physical and design parameters of the preview controller (SI units).
///
/// There is deliberately no `Default`: the sampling period, CoM height and
/// preview horizon are robot/gait specific. Use [`PreviewParams::new`], which
/// fills in `g = 9.81 m/s²` and Kajita's weights `Q_e = 1`, `Q_x = 0`,
/// `R = 1e-6`.
#[derive(Clone, Debug, PartialEq)]
pub struct PreviewParams {
    /// Sampling period `T` (s), > 0.
    pub dt: f64,
    /// Constant CoM height `z_c` above the ground (m), > 0.
    pub com_height: f64,
    /// Gravitational acceleration `g` (m/s²), > 0.
    pub gravity: f64,
    /// Weight `Q_e` on the squared ZMP tracking error, ≥ 0. Only the ratios
    /// `Q_e : Q_x : R` matter (`R` weighs `Δu²` in (m/s³)², `Q_e` weighs
    /// `e²` in m²).
    pub q_e: f64,
    /// Weight `Q_x` (3×3, symmetric positive semi-definite) on the state
    /// increment `Δx`; Kajita uses `0`.
    pub q_x: Matrix3<f64>,
    /// Weight `R` on the jerk increment `Δu`, > 0.
    pub r: f64,
    /// Preview horizon (s), ≥ 0; the number of preview samples is
    /// `N = round(preview_time / dt)`.
    pub preview_time: f64,
}

impl PreviewParams {
    /// Parameters with sampling period `dt` (s), CoM height `com_height` (m)
    /// and preview horizon `preview_time` (s); `g = 9.81 m/s²`, `Q_e = 1`,
    /// `Q_x = 0`, `R = 1e-6`.
    pub fn new(dt: f64, com_height: f64, preview_time: f64) -> Self {
        Self {
            dt,
            com_height,
            gravity: STANDARD_GRAVITY,
            q_e: 1.0,
            q_x: Matrix3::zeros(),
            r: 1e-6,
            preview_time,
        }
    }

    /// Kajita's HRP-2 setting (ICRA 2003): `T = 5 ms`, `z_c = 0.814 m`,
    /// preview 1.6 s, `Q_e = 1`, `Q_x = 0`, `R = 1e-6`, `g = 9.81 m/s²`.
    pub fn kajita_hrp2() -> Self {
        Self::new(0.005, 0.814, 1.6)
    }

    /// Replaces the weights `Q_e`, `Q_x = q_x_scalar · I₃` and `R`.
    pub fn with_weights(mut self, q_e: f64, q_x_scalar: f64, r: f64) -> Self {
        self.q_e = q_e;
        self.q_x = Matrix3::identity() * q_x_scalar;
        self.r = r;
        self
    }

    /// Replaces the gravitational acceleration (m/s²).
    pub fn with_gravity(mut self, gravity: f64) -> Self {
        self.gravity = gravity;
        self
    }

    /// Number of preview samples `N = round(preview_time / dt)`.
    pub fn preview_steps(&self) -> usize {
        (self.preview_time / self.dt).round() as usize
    }
}

/// Stopping rule of the Riccati fixed-point iteration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RiccatiOptions {
    /// Stop when `‖P_{k+1} − P_k‖_F ≤ tol · ‖P_{k+1}‖_F`.
    pub tol: f64,
    /// Give up (with [`PreviewError::RiccatiNotConverged`]) after this many
    /// iterations.
    pub max_iter: usize,
    /// Iterations performed after the tolerance is met (default 0); only
    /// useful to check that the gains have converged.
    pub extra_iter: usize,
}

impl Default for RiccatiOptions {
    /// `tol = 1e-14`, `max_iter = 200 000`, `extra_iter = 0`.
    fn default() -> Self {
        Self {
            tol: 1e-14,
            max_iter: 200_000,
            extra_iter: 0,
        }
    }
}

/// Errors raised while designing the controller.
#[derive(Clone, Debug, PartialEq)]
pub enum PreviewError {
    /// A parameter is out of range (name and explanation).
    InvalidParameter(&'static str, &'static str),
    /// The Riccati iteration did not reach the tolerance.
    RiccatiNotConverged {
        /// Iterations performed.
        iterations: usize,
        /// Last relative change `‖ΔP‖_F / ‖P‖_F`.
        relative_change: f64,
    },
    /// `R + B̃ᵀPB̃` became non-positive or non-finite during the iteration.
    SingularGain,
}

impl fmt::Display for PreviewError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::InvalidParameter(name, why) => {
                write!(f, "invalid preview parameter `{name}`: {why}")
            }
            Self::RiccatiNotConverged {
                iterations,
                relative_change,
            } => write!(
                f,
                "Riccati iteration did not converge after {iterations} iterations \
                 (relative change {relative_change:e})"
            ),
            Self::SingularGain => write!(f, "R + B̃ᵀPB̃ is not positive"),
        }
    }
}

impl std::error::Error for PreviewError {}

/// The cart-table matrices `(A, B, C)` of one axis for sampling period `dt`
/// (s), CoM height `com_height` (m) and gravity `gravity` (m/s²).
pub fn cart_table_model(
    dt: f64,
    com_height: f64,
    gravity: f64,
) -> (Matrix3<f64>, Vector3<f64>, RowVector3<f64>) {
    let t = dt;
    #[rustfmt::skip]
    let a = Matrix3::new(
        1.0, t,   t * t / 2.0,
        0.0, 1.0, t,
        0.0, 0.0, 1.0,
    );
    let b = Vector3::new(t * t * t / 6.0, t * t / 2.0, t);
    let c = RowVector3::new(1.0, 0.0, -com_height / gravity);
    (a, b, c)
}

/// Katayama's augmented system `(Ã, B̃, F̃)` built from `(A, B, C)`;
/// `Ĩ = [1 0 0 0]ᵀ` is the first column of `Ã`.
pub fn augmented_system(
    a: &Matrix3<f64>,
    b: &Vector3<f64>,
    c: &RowVector3<f64>,
) -> (Matrix4<f64>, Vector4<f64>, Matrix4x3<f64>) {
    let ca = c * a;
    let mut f = Matrix4x3::zeros();
    f.fixed_view_mut::<1, 3>(0, 0).copy_from(&ca);
    f.fixed_view_mut::<3, 3>(1, 0).copy_from(a);
    let mut at = Matrix4::zeros();
    at[(0, 0)] = 1.0;
    at.fixed_view_mut::<4, 3>(0, 1).copy_from(&f);
    let cb = (c * b)[0];
    let bt = Vector4::new(cb, b[0], b[1], b[2]);
    (at, bt, f)
}

/// One Riccati map `Q + ÃᵀPÃ − ÃᵀPB̃ (R + B̃ᵀPB̃)⁻¹ B̃ᵀPÃ`, symmetrised.
fn riccati_map(
    p: &Matrix4<f64>,
    a: &Matrix4<f64>,
    b: &Vector4<f64>,
    q: &Matrix4<f64>,
    r: f64,
) -> Result<Matrix4<f64>, PreviewError> {
    let pb = p * b;
    let s = r + b.dot(&pb);
    if !(s.is_finite() && s > 0.0) {
        return Err(PreviewError::SingularGain);
    }
    let atpb = a.transpose() * pb; // ÃᵀPB̃ (4×1)
    let next = q + a.transpose() * p * a - atpb * atpb.transpose() / s;
    Ok((next + next.transpose()) * 0.5)
}

/// Solves the DARE `P = ÃᵀPÃ − ÃᵀPB̃(R + B̃ᵀPB̃)⁻¹B̃ᵀPÃ + Q̃` for a single
/// input by fixed-point iteration starting from `P₀ = Q̃`.
///
/// Returns `P` and the number of iterations performed.
pub fn solve_dare(
    a: &Matrix4<f64>,
    b: &Vector4<f64>,
    q: &Matrix4<f64>,
    r: f64,
    opts: &RiccatiOptions,
) -> Result<(Matrix4<f64>, usize), PreviewError> {
    let mut p = *q;
    let mut rel = f64::INFINITY;
    for it in 1..=opts.max_iter {
        let next = riccati_map(&p, a, b, q, r)?;
        let norm = next.norm();
        rel = if norm > 0.0 {
            (next - p).norm() / norm
        } else {
            0.0
        };
        p = next;
        if !rel.is_finite() {
            break;
        }
        if rel <= opts.tol {
            for _ in 0..opts.extra_iter {
                p = riccati_map(&p, a, b, q, r)?;
            }
            return Ok((p, it + opts.extra_iter));
        }
    }
    Err(PreviewError::RiccatiNotConverged {
        iterations: opts.max_iter,
        relative_change: rel,
    })
}

/// Relative DARE residual
/// `‖Q̃ + ÃᵀPÃ − ÃᵀPB̃(R + B̃ᵀPB̃)⁻¹B̃ᵀPÃ − P‖_F / ‖P‖_F`.
pub fn dare_residual(
    p: &Matrix4<f64>,
    a: &Matrix4<f64>,
    b: &Vector4<f64>,
    q: &Matrix4<f64>,
    r: f64,
) -> f64 {
    let pb = p * b;
    let s = r + b.dot(&pb);
    let atpb = a.transpose() * pb;
    let res = q + a.transpose() * p * a - atpb * atpb.transpose() / s - p;
    res.norm() / p.norm()
}

/// One sample of a cart-table trajectory (SI units).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CartSample {
    /// CoM position `x` (m).
    pub pos: f64,
    /// CoM velocity `ẋ` (m/s).
    pub vel: f64,
    /// CoM acceleration `ẍ` (m/s²).
    pub acc: f64,
    /// Jerk `u` applied from this sample to the next (m/s³).
    pub jerk: f64,
    /// Cart-table ZMP `p = C x = x − (z_c/g) ẍ` (m).
    pub zmp: f64,
}

/// A sampled one-axis cart-table trajectory; entry `k` is at time `k·dt`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CartTrajectory {
    /// Sampling period (s).
    pub dt: f64,
    /// CoM position (m).
    pub pos: Vec<f64>,
    /// CoM velocity (m/s).
    pub vel: Vec<f64>,
    /// CoM acceleration (m/s²).
    pub acc: Vec<f64>,
    /// Jerk applied over `[k·dt, (k+1)·dt)` (m/s³).
    pub jerk: Vec<f64>,
    /// Cart-table ZMP (m).
    pub zmp: Vec<f64>,
}

impl CartTrajectory {
    /// An empty trajectory with room for `n` samples.
    pub fn with_capacity(dt: f64, n: usize) -> Self {
        Self {
            dt,
            pos: Vec::with_capacity(n),
            vel: Vec::with_capacity(n),
            acc: Vec::with_capacity(n),
            jerk: Vec::with_capacity(n),
            zmp: Vec::with_capacity(n),
        }
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.pos.len()
    }

    /// `true` when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.pos.is_empty()
    }

    /// Time of sample `k` (s).
    pub fn time(&self, k: usize) -> f64 {
        k as f64 * self.dt
    }

    /// Sample `k` (panics if out of range).
    pub fn sample(&self, k: usize) -> CartSample {
        CartSample {
            pos: self.pos[k],
            vel: self.vel[k],
            acc: self.acc[k],
            jerk: self.jerk[k],
            zmp: self.zmp[k],
        }
    }

    /// Appends a sample.
    pub fn push(&mut self, s: CartSample) {
        self.pos.push(s.pos);
        self.vel.push(s.vel);
        self.acc.push(s.acc);
        self.jerk.push(s.jerk);
        self.zmp.push(s.zmp);
    }
}

/// Forward (`x`) and lateral (`y`) trajectories computed with the same gains.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct CartTrajectoryXY {
    /// Forward axis.
    pub x: CartTrajectory,
    /// Lateral axis.
    pub y: CartTrajectory,
}

/// Preview controller gains for one axis (the same gains serve both axes).
#[derive(Clone, Debug)]
pub struct PreviewController {
    params: PreviewParams,
    a: Matrix3<f64>,
    b: Vector3<f64>,
    c: RowVector3<f64>,
    a_aug: Matrix4<f64>,
    b_aug: Vector4<f64>,
    q_aug: Matrix4<f64>,
    p: Matrix4<f64>,
    iterations: usize,
    g_i: f64,
    g_x: RowVector3<f64>,
    g_d: Vec<f64>,
}

impl PreviewController {
    /// Designs the controller with the default [`RiccatiOptions`].
    pub fn new(params: &PreviewParams) -> Result<Self, PreviewError> {
        Self::with_options(params, &RiccatiOptions::default())
    }

    /// Designs the controller: validates `params`, solves the DARE and
    /// computes `G_i`, `G_x` and `G_d(1..=N)`.
    pub fn with_options(
        params: &PreviewParams,
        opts: &RiccatiOptions,
    ) -> Result<Self, PreviewError> {
        validate(params)?;
        let (a, b, c) = cart_table_model(params.dt, params.com_height, params.gravity);
        let (a_aug, b_aug, f_aug) = augmented_system(&a, &b, &c);
        let mut q_aug = Matrix4::zeros();
        q_aug[(0, 0)] = params.q_e;
        q_aug.fixed_view_mut::<3, 3>(1, 1).copy_from(&params.q_x);
        let (p, iterations) = solve_dare(&a_aug, &b_aug, &q_aug, params.r, opts)?;

        let btp: RowVector4<f64> = b_aug.transpose() * p;
        let s = params.r + (btp * b_aug)[0];
        if !(s.is_finite() && s > 0.0) {
            return Err(PreviewError::SingularGain);
        }
        let g_i = btp[0] / s; // B̃ᵀPĨ / s
        let g_x: RowVector3<f64> = btp * f_aug / s;
        let k = RowVector4::new(g_i, g_x[0], g_x[1], g_x[2]);
        let ac_t = (a_aug - b_aug * k).transpose();

        let n = params.preview_steps();
        let mut g_d = Vec::with_capacity(n);
        // X_j = −(Ã_cᵀ)^(j−1) P Ĩ, G_d(j) = B̃ᵀ X_j / s.
        let mut xj: Vector4<f64> = -p.column(0).into_owned();
        for _ in 0..n {
            g_d.push(b_aug.dot(&xj) / s);
            xj = ac_t * xj;
        }
        Ok(Self {
            params: params.clone(),
            a,
            b,
            c,
            a_aug,
            b_aug,
            q_aug,
            p,
            iterations,
            g_i,
            g_x,
            g_d,
        })
    }

    /// The parameters used for the design.
    pub fn params(&self) -> &PreviewParams {
        &self.params
    }

    /// Integral gain `G_i` (1/s³).
    pub fn gi(&self) -> f64 {
        self.g_i
    }

    /// State feedback gain `G_x` (1/s³, 1/s², 1/s).
    pub fn gx(&self) -> RowVector3<f64> {
        self.g_x
    }

    /// Preview gains `G_d(1), …, G_d(N)` (1/s³); element `j − 1` multiplies
    /// `p_ref(k + j)`.
    pub fn gd(&self) -> &[f64] {
        &self.g_d
    }

    /// Number of preview samples `N`.
    pub fn preview_steps(&self) -> usize {
        self.g_d.len()
    }

    /// Cart-table matrices `(A, B, C)`.
    pub fn model(&self) -> (Matrix3<f64>, Vector3<f64>, RowVector3<f64>) {
        (self.a, self.b, self.c)
    }

    /// Augmented `(Ã, B̃, Q̃)`.
    pub fn augmented(&self) -> (Matrix4<f64>, Vector4<f64>, Matrix4<f64>) {
        (self.a_aug, self.b_aug, self.q_aug)
    }

    /// Riccati solution `P` (4×4, symmetric).
    pub fn riccati_solution(&self) -> &Matrix4<f64> {
        &self.p
    }

    /// Riccati iterations performed.
    pub fn riccati_iterations(&self) -> usize {
        self.iterations
    }

    /// Relative DARE residual of the stored `P` (see [`dare_residual`]).
    pub fn dare_residual(&self) -> f64 {
        dare_residual(
            &self.p,
            &self.a_aug,
            &self.b_aug,
            &self.q_aug,
            self.params.r,
        )
    }

    /// Jerk `u(k)` for state `x`, accumulated error `err_sum = Σ_{i≤k} e(i)`
    /// and preview window `window[j] = p_ref(k + j)` (`window[0]` is the
    /// current reference, which the law does not use directly). Beyond the
    /// end of `window` the last value is held. Panics if `window` is empty.
    pub fn control(&self, x: &Vector3<f64>, err_sum: f64, window: &[f64]) -> f64 {
        let last = *window.last().expect("empty ZMP reference window");
        let future = &window[1..];
        let m = future.len().min(self.g_d.len());
        let mut preview: f64 = self.g_d[..m].iter().zip(future).map(|(g, p)| g * p).sum();
        if m < self.g_d.len() {
            preview += last * self.g_d[m..].iter().sum::<f64>();
        }
        -self.g_i * err_sum - (self.g_x * x)[0] - preview
    }

    /// A stepper starting from the cart state `x0 = [x, ẋ, ẍ]` (m, m/s,
    /// m/s²) with accumulated error `err_sum0 = Σ_{i<0} e(i)` (m·samples);
    /// `err_sum0 = 0` is the literal summed law.
    pub fn stepper(&self, x0: Vector3<f64>, err_sum0: f64) -> PreviewStepper<'_> {
        PreviewStepper {
            ctrl: self,
            x: x0,
            err_sum: err_sum0,
        }
    }

    /// A stepper at rest above `p0` (m): `x0 = [p0, 0, 0]` and
    /// `err_sum0 = ` [`equilibrium_error_sum(p0)`](Self::equilibrium_error_sum),
    /// so a constant reference `p0` gives `u ≡ 0` and the cart stays put.
    pub fn stepper_at_rest(&self, p0: f64) -> PreviewStepper<'_> {
        self.stepper(Vector3::new(p0, 0.0, 0.0), self.equilibrium_error_sum(p0))
    }

    /// Accumulated error that makes the rest state above `p0` an equilibrium
    /// of the summed law for the constant reference `p0`:
    /// `−(G_x,pos + Σ_j G_d(j)) p0 / G_i`.
    ///
    /// With a finite horizon `G_x,pos + Σ_j G_d(j) ≠ 0` (≈1.7 % of `G_x,pos`
    /// for z_c = 0.32 m, 0.75 s), so starting the literal law with a zero
    /// sum away from the origin kicks the cart (≈1 cm ZMP transient for
    /// p0 = 5 cm). This offset is what Katayama's incremental law
    /// `Δu(k) = −G_i e(k) − G_x Δx(k) − Σ_j G_d(j) Δp_ref(k+j)` yields when
    /// summed from a rest history at `p0`.
    pub fn equilibrium_error_sum(&self, p0: f64) -> f64 {
        let sum_gd: f64 = self.g_d.iter().sum();
        -(self.g_x[0] + sum_gd) * p0 / self.g_i
    }

    /// Runs the closed loop on one axis' ZMP reference (m, sampled at `dt`,
    /// held at its last value beyond the end), starting from
    /// [`stepper_at_rest(p_ref(0))`](Self::stepper_at_rest). Sample `k` of
    /// the result is at `t = k·dt`.
    pub fn run(&self, zmp_ref: &[f64]) -> CartTrajectory {
        let p0 = zmp_ref.first().copied().unwrap_or(0.0);
        self.run_with(self.stepper_at_rest(p0), zmp_ref)
    }

    /// As [`run`](Self::run) but from the cart state `x0` and accumulated
    /// error `err_sum0` (see [`stepper`](Self::stepper)).
    pub fn run_from(&self, x0: Vector3<f64>, err_sum0: f64, zmp_ref: &[f64]) -> CartTrajectory {
        self.run_with(self.stepper(x0, err_sum0), zmp_ref)
    }

    fn run_with(&self, mut st: PreviewStepper<'_>, zmp_ref: &[f64]) -> CartTrajectory {
        let mut traj = CartTrajectory::with_capacity(self.params.dt, zmp_ref.len());
        for k in 0..zmp_ref.len() {
            traj.push(st.step(&zmp_ref[k..]));
        }
        traj
    }

    /// Runs both horizontal axes (each from rest above its first reference).
    /// Panics if the two references differ in length.
    pub fn run_xy(&self, zmp_ref_x: &[f64], zmp_ref_y: &[f64]) -> CartTrajectoryXY {
        assert_eq!(
            zmp_ref_x.len(),
            zmp_ref_y.len(),
            "x and y ZMP references differ in length"
        );
        CartTrajectoryXY {
            x: self.run(zmp_ref_x),
            y: self.run(zmp_ref_y),
        }
    }
}

/// Online closed-loop simulation of one axis.
#[derive(Clone, Debug)]
pub struct PreviewStepper<'a> {
    ctrl: &'a PreviewController,
    x: Vector3<f64>,
    err_sum: f64,
}

impl PreviewStepper<'_> {
    /// Current cart state `[x, ẋ, ẍ]` (m, m/s, m/s²).
    pub fn state(&self) -> Vector3<f64> {
        self.x
    }

    /// Current cart-table ZMP `C x` (m).
    pub fn zmp(&self) -> f64 {
        (self.ctrl.c * self.x)[0]
    }

    /// Accumulated ZMP error `Σ e(i)` over the samples already stepped (m).
    pub fn error_sum(&self) -> f64 {
        self.err_sum
    }

    /// Advances one sample. `window[j] = p_ref(k + j)` for the current
    /// sample `k` (held at its last value beyond its end; it should cover
    /// at least `N + 1` samples unless the reference really ends). Returns
    /// the state, jerk and ZMP at sample `k` and moves to `k + 1`.
    /// Panics if `window` is empty.
    pub fn step(&mut self, window: &[f64]) -> CartSample {
        let zmp = self.zmp();
        self.err_sum += zmp - window[0];
        let u = self.ctrl.control(&self.x, self.err_sum, window);
        let out = CartSample {
            pos: self.x[0],
            vel: self.x[1],
            acc: self.x[2],
            jerk: u,
            zmp,
        };
        self.x = self.ctrl.a * self.x + self.ctrl.b * u;
        out
    }
}

fn validate(p: &PreviewParams) -> Result<(), PreviewError> {
    let pos = |v: f64| v.is_finite() && v > 0.0;
    if !pos(p.dt) {
        return Err(PreviewError::InvalidParameter(
            "dt",
            "must be finite and > 0",
        ));
    }
    if !pos(p.com_height) {
        return Err(PreviewError::InvalidParameter(
            "com_height",
            "must be finite and > 0",
        ));
    }
    if !pos(p.gravity) {
        return Err(PreviewError::InvalidParameter(
            "gravity",
            "must be finite and > 0",
        ));
    }
    if !(p.q_e.is_finite() && p.q_e >= 0.0) {
        return Err(PreviewError::InvalidParameter(
            "q_e",
            "must be finite and >= 0",
        ));
    }
    if !pos(p.r) {
        return Err(PreviewError::InvalidParameter(
            "r",
            "must be finite and > 0",
        ));
    }
    if !(p.preview_time.is_finite() && p.preview_time >= 0.0) {
        return Err(PreviewError::InvalidParameter(
            "preview_time",
            "must be finite and >= 0",
        ));
    }
    let qx = &p.q_x;
    let scale = qx.norm();
    if !qx.iter().all(|v| v.is_finite()) || (qx - qx.transpose()).norm() > 1e-12 * scale {
        return Err(PreviewError::InvalidParameter(
            "q_x",
            "must be finite and symmetric",
        ));
    }
    if scale > 0.0 && qx.symmetric_eigenvalues().min() < -1e-12 * scale {
        return Err(PreviewError::InvalidParameter(
            "q_x",
            "must be positive semi-definite",
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cart_table_matrices() {
        let (a, b, c) = cart_table_model(0.01, 0.5, 10.0);
        assert_eq!(
            a,
            Matrix3::new(1.0, 0.01, 5e-5, 0.0, 1.0, 0.01, 0.0, 0.0, 1.0)
        );
        assert!((b - Vector3::new(1e-6 / 6.0, 5e-5, 0.01)).norm() <= 1e-18);
        assert_eq!(c, RowVector3::new(1.0, 0.0, -0.05));
    }

    #[test]
    fn augmented_structure() {
        let (a, b, c) = cart_table_model(0.005, 0.814, 9.81);
        let (at, bt, ft) = augmented_system(&a, &b, &c);
        assert_eq!(at.column(0), Vector4::new(1.0, 0.0, 0.0, 0.0));
        assert_eq!(at.fixed_view::<4, 3>(0, 1), ft);
        assert_eq!(ft.fixed_view::<1, 3>(0, 0), c * a);
        assert_eq!(ft.fixed_view::<3, 3>(1, 0), a);
        assert_eq!(bt[0], (c * b)[0]);
        assert_eq!(bt.fixed_rows::<3>(1), b);
    }

    #[test]
    fn first_preview_gain_is_minus_gi_and_k_is_consistent() {
        let ctrl = PreviewController::new(&PreviewParams::kajita_hrp2()).unwrap();
        assert_eq!(ctrl.preview_steps(), 320);
        assert_eq!(ctrl.gd()[0], -ctrl.gi());
        let (at, bt, _) = ctrl.augmented();
        let p = ctrl.riccati_solution();
        let s = ctrl.params().r + (bt.transpose() * p * bt)[0];
        let k = bt.transpose() * p * at / s;
        assert!((k[0] - ctrl.gi()).abs() <= 1e-12 * ctrl.gi());
        for j in 0..3 {
            assert!((k[j + 1] - ctrl.gx()[j]).abs() <= 1e-12 * ctrl.gx()[j].abs());
        }
        assert!((p - p.transpose()).norm() <= 1e-15 * p.norm());
    }

    #[test]
    fn window_is_held_at_last_value() {
        let ctrl = PreviewController::new(&PreviewParams::new(0.01, 0.3, 0.5)).unwrap();
        let n = ctrl.preview_steps();
        let x = Vector3::new(0.01, 0.02, -0.1);
        let short = [0.0, 0.01, 0.02, 0.03];
        let mut padded = short.to_vec();
        padded.resize(n + 1, 0.03);
        let (u1, u2) = (
            ctrl.control(&x, 0.004, &short),
            ctrl.control(&x, 0.004, &padded),
        );
        assert!((u1 - u2).abs() <= 1e-12 * u2.abs().max(1.0));
        // Samples beyond N + 1 are ignored.
        padded.extend_from_slice(&[5.0; 10]);
        assert_eq!(ctrl.control(&x, 0.004, &padded), u2);
    }

    #[test]
    fn invalid_parameters_are_rejected() {
        let ok = PreviewParams::new(0.005, 0.32, 0.75);
        let cases: [(&str, PreviewParams); 7] = [
            (
                "dt",
                PreviewParams {
                    dt: 0.0,
                    ..ok.clone()
                },
            ),
            (
                "com_height",
                PreviewParams {
                    com_height: -1.0,
                    ..ok.clone()
                },
            ),
            (
                "gravity",
                PreviewParams {
                    gravity: f64::NAN,
                    ..ok.clone()
                },
            ),
            (
                "q_e",
                PreviewParams {
                    q_e: -1.0,
                    ..ok.clone()
                },
            ),
            (
                "r",
                PreviewParams {
                    r: 0.0,
                    ..ok.clone()
                },
            ),
            (
                "preview_time",
                PreviewParams {
                    preview_time: -0.1,
                    ..ok.clone()
                },
            ),
            (
                "q_x",
                PreviewParams {
                    q_x: -Matrix3::identity(),
                    ..ok.clone()
                },
            ),
        ];
        for (name, p) in cases {
            match PreviewController::new(&p) {
                Err(PreviewError::InvalidParameter(n, _)) => assert_eq!(n, name),
                other => panic!("{name}: expected InvalidParameter, got {other:?}"),
            }
        }
        assert!(PreviewController::new(&ok).is_ok());
    }

    #[test]
    fn iteration_cap_reports_non_convergence() {
        let opts = RiccatiOptions {
            max_iter: 10,
            ..RiccatiOptions::default()
        };
        match PreviewController::with_options(&PreviewParams::kajita_hrp2(), &opts) {
            Err(PreviewError::RiccatiNotConverged {
                iterations,
                relative_change,
            }) => {
                assert_eq!(iterations, 10);
                assert!(relative_change > 1e-14);
            }
            other => panic!("expected RiccatiNotConverged, got {other:?}"),
        }
    }

    #[test]
    fn zero_preview_has_no_preview_gains() {
        let ctrl = PreviewController::new(&PreviewParams::new(0.005, 0.32, 0.0)).unwrap();
        assert!(ctrl.gd().is_empty());
        let tr = ctrl.run(&[0.0, 0.0, 0.01]);
        assert_eq!(tr.len(), 3);
    }
}
