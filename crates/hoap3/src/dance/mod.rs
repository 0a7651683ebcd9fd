//! The upper-body dance: hand-target choreography and arm inverse kinematics.
//!
//! The paper (§4.1) adapts a dancer's 12 motion primitives to the 8-DoF upper body
//! ([`hoap3_upper`]): hand trajectories smoothed by third-order splines, then a
//! position-only IK per 4-DoF arm whose redundant DoF keeps the joints away from the HOAP-3
//! limits (its Fig. 3, eqs. 10–13). We have no motion capture, so the hand trajectories are a
//! choreography of 12 primitives designed for the robot's workspace ([`primitives`]); the IK is
//! the paper's.
//!
//! # Hand targets
//!
//! Keyframes `x_j` for `R_HAND` and `L_HAND` (chest frame: x forward, y left, z up) every
//! [`KNOT_INTERVAL`] = 0.25 s (half beats at 120 bpm); key 0 is the hands at the rest posture.
//! Each coordinate is the *clamped* cubic spline through its keys ([`ClampedSpline`]): C², through
//! every key, zero velocity at t = 0 and at the end, so the dance starts and ends at rest. Moves
//! between poses are keyed along [`shoulder_sweep`] (slerp of the direction about the shoulder,
//! linear distance, smoothstep easing) so that they stay in the reach shell. Every target sample
//! is checked by [`check_target`]: shoulder distance within
//! [[`reach_min`] + 1 cm, [`reach_max`] − 1 cm] = [0.125, 0.204] m (elbow at its −115° limit /
//! straight), |y| ≥ 3.5 cm (the hands cannot cross: [`inward_reach_limit`]), outside an assumed
//! torso box and head sphere.
//!
//! # Arm IK
//!
//! For each arm, q ∈ ℝ⁴ (SFE, SAA, SHR, EB), hand position k(q), J = ∂k/∂q the 3 × 4 linear rows
//! of the engine's [`point_jacobian`](spatial::point_jacobian) at the hand (world = chest
//! frame):
//!
//! ```text
//! q̇  = J⁺ [ẋ_d + K (x_d − k(q))] + (I − J⁺J) q̇₀                          (paper eqs. 10–12)
//! q̇₀,i = −k_l (q_i − q̄_i) / (q_max,i − q_min,i)²,  q̄ = (q_max + q_min)/2     (eq. 13)
//! J⁺ = Jᵀ (J Jᵀ + λ² I)⁻¹                    (λ = 0: Moore–Penrose, J has full row rank)
//! ```
//!
//! q̇₀ is the negative gradient of `H(q) = k_l/2 Σ ((q_i − q̄_i)/(q_max,i − q_min,i))²`; projected
//! into the null space of J it moves the elbow around the shoulder–hand axis without moving the
//! hand. (The paper's eq. 13 has the human arm's angle in the numerator; we have no human arm and
//! use the robot's own q.) The default λ is 0: the smallest singular value of J over the dance is reported
//! ([`DanceResult::min_singular_value`], 0.0385 m) and stays far from zero, so no damping is needed;
//! with λ > 0 the same formulas give damped least squares.
//!
//! **Acceleration, analytically.** The IK law is a velocity field q̇ = f(t, q); along its solution
//! q̈ = ḟ is
//!
//! ```text
//! q̈ = J̇⁺ v + J⁺ v̇ − (J̇⁺J + J⁺J̇) z + (I − J⁺J) ż,     z = q̇₀,
//! v = ẋ_d + K (x_d − k(q)),  v̇ = ẍ_d + K (ẋ_d − J q̇),  ż_i = −k_l q̇_i / (q_max,i − q_min,i)²,
//! J̇⁺ = J̇ᵀ A⁻¹ − J⁺ (J̇ Jᵀ + J J̇ᵀ) A⁻¹,  A = J Jᵀ + λ² I,
//! J̇_j = (Ω_j × ω_j) × (p − o_j) + ω_j × (ṗ − ȯ_j)
//! ```
//!
//! with ω_j, o_j the world axis and origin of joint j, Ω_j = Σ_{i≤j} ω_i q̇_i the angular velocity
//! of its body, ȯ_j = Σ_{i<j} ω_i × (o_j − o_i) q̇_i, ṗ = J q̇.
//!
//! **Integration** at the sample rate h = 1/rate with the second-order Taylor step
//! `q_{k+1} = q_k + h q̇_k + h²/2 q̈_k`, where q̇_k, q̈_k are the law and its derivative at
//! `(t_k, q_k)` — exactly the values written to the CSV. So q, q̇, q̈ agree to O(h²): central
//! differences of q reproduce q̇ and those of q̇ reproduce q̈ (tested), except that at the
//! keyframe knots, where the cubic targets' jerk jumps, a central difference of q̇ straddles the
//! jump and differs from q̈ by O(h). With hK = 0.2 the feedback is well inside the step's
//! stability bound hK < 2.
//!
//! **Start posture.** The first target is the hands at the rest posture of `zeros.yaml`
//! ([`REST_POSTURE`]: SFE 50°, SAA ∓30°, SHR ∓30°, EB −60°). Before t = 0 the same law runs with
//! the targets held there (`ẋ_d = ẍ_d = 0`, gain [`DanceParams::start_limit_gain_kl`]) until
//! |q̇| < 1e-10 rad/s: the arm settles along its self-motion manifold (hands fixed on the first
//! target) to the posture of least cost H; it moves by at most 0.011 rad. The dance starts from that
//! posture, at rest (q̇(0) ≈ 0). Runs that differ only in [`DanceParams::limit_gain_kl`] start
//! from the same posture.
//!
//! # Output
//!
//! [`dance`] returns the [`JointTrajectory`] (joint order of [`hoap3_upper`]: right arm then left
//! arm) with the diagnostics; [`generate_committed_csv`] writes `data/dance.csv` at the
//! [`DanceParams::default`] values: 43.25 s at 100 Hz, 4326 rows, 2.08 MB.
//!
//! Measured at the defaults (`tests/dance.rs`): hand tracking error ≤ 0.029 mm (FK of the CSV's
//! q against the targets); all joints inside their limits, smallest normalised margin
//! `min(q − q_min, q_max − q)/(q_max − q_min)` = 0.053 (a shoulder roll, SAA, during the claps),
//! mean cost `Σ((q − q̄)/range)²` = 0.2445. With k_l = 0 (same start): margin −0.008 (the left
//! SAA leaves its limit in the scissors), mean cost 0.2604. Peaks |q̇| 3.40 rad/s (URDF limit 5),
//! |q̈| 39.2 rad/s²; σ_min(J) = 0.0385 m.
mod choreography;
mod ik;

pub use choreography::{
    check_target, dance_duration, inward_reach_limit, keyframes, mirror, primitives, reach_max,
    reach_min, shoulder, shoulder_sweep, ClampedSpline, HandPair, HandTargets, Primitive,
    TargetCurves, Vec3, ELBOW_FLEXION_LIMIT, FOREARM, HEAD_SPHERE, KNOT_INTERVAL, LEFT_SHOULDER,
    MIDLINE_CLEARANCE, REACH_MARGIN, RIGHT_SHOULDER, TORSO_BOX, UPPER_ARM,
};

use crate::models::{hoap3_upper, BuiltinError, LEFT_ARM, RIGHT_ARM};
use crate::trajectory::JointTrajectory;
use ik::{body_rates, taylor_step, Arm, Gains, RateError};
use nalgebra::DMatrix;
use spatial::{forward_kinematics, pose_of, Data, Model};
use std::f64::consts::{FRAC_PI_3, FRAC_PI_6, PI};
use std::fmt;

/// The arm rest posture of `zeros.yaml` (chili-epfl/hoap3_description, the mc-hoap3 "zeros") in
/// the joint order of [`hoap3_upper`] (rad): right arm SFE 50°, SAA −30°, SHR −30°, EB −60°; the
/// left arm its mirror image (SAA, SHR +30°).
pub const REST_POSTURE: [f64; 8] = [
    5.0 * PI / 18.0,
    -FRAC_PI_6,
    -FRAC_PI_6,
    -FRAC_PI_3,
    5.0 * PI / 18.0,
    FRAC_PI_6,
    FRAC_PI_6,
    -FRAC_PI_3,
];

/// Parameters of [`dance`]. [`Default`] gives the committed `data/dance.csv`.
#[derive(Clone, Debug, PartialEq)]
pub struct DanceParams {
    /// Sample and integration rate (Hz). Default 100.
    pub rate_hz: f64,
    /// Position feedback gain K (1/s). Default 20 (hK = 0.2 at 100 Hz).
    pub gain_k: f64,
    /// Joint-limit gain k_l of q̇₀ (rad²/s: q̇₀,i = −k_l (q_i − q̄_i)/range_i²). Default 10.
    /// 0 switches the null-space term off.
    pub limit_gain_kl: f64,
    /// Damping λ of the pseudo-inverse (m). Default 0 (Moore–Penrose).
    pub damping: f64,
    /// Posture whose hand positions are the first target, and from which the start posture is
    /// settled. Default [`REST_POSTURE`].
    pub rest_posture: [f64; 8],
    /// k_l used while settling the start posture (independent of `limit_gain_kl`, so that runs
    /// with and without the null-space term start alike). Default 10.
    pub start_limit_gain_kl: f64,
}

impl Default for DanceParams {
    fn default() -> Self {
        DanceParams {
            rate_hz: 100.0,
            gain_k: 20.0,
            limit_gain_kl: 10.0,
            damping: 0.0,
            rest_posture: REST_POSTURE,
            start_limit_gain_kl: 10.0,
        }
    }
}

/// Distance of a trajectory from the joint limits.
#[derive(Clone, Debug, PartialEq)]
pub struct LimitMetrics {
    /// Per joint (trajectory column order), the smallest normalised margin
    /// `min(q − q_min, q_max − q) / (q_max − q_min)` over the samples: 0.5 at mid-range, 0 at a
    /// limit, negative beyond it.
    pub joint_min_margin: Vec<f64>,
    /// The smallest of `joint_min_margin`.
    pub min_margin: f64,
    /// The joint and time of `min_margin`.
    pub min_margin_joint: String,
    /// Time of `min_margin` (s).
    pub min_margin_time: f64,
    /// Mean over the samples of the cost `Σ_i ((q_i − q̄_i)/(q_max,i − q_min,i))²` (all 8 joints;
    /// 0 at mid-range, 0.25 per joint at a limit).
    pub mean_cost: f64,
    /// True if every sample of every joint is within its limits.
    pub within_limits: bool,
}

/// [`LimitMetrics`] of `trajectory` against the limits of `model` (joints matched by name).
pub fn limit_metrics(model: &Model, trajectory: &JointTrajectory) -> LimitMetrics {
    let limits: Vec<[f64; 2]> = trajectory
        .joint_names
        .iter()
        .map(|n| {
            let i = model
                .joint_index(n)
                .unwrap_or_else(|| panic!("model has no joint {n}"));
            model.bodies()[i]
                .limits
                .position
                .unwrap_or([f64::NEG_INFINITY, f64::INFINITY])
        })
        .collect();
    let mut joint_min_margin = vec![f64::INFINITY; limits.len()];
    let mut arg = (0, 0.0);
    let mut best = f64::INFINITY;
    let mut cost_sum = 0.0;
    let mut within = true;
    for (k, q) in trajectory.q.iter().enumerate() {
        let mut cost = 0.0;
        for (i, &[lo, hi]) in limits.iter().enumerate() {
            let range = hi - lo;
            let margin = (q[i] - lo).min(hi - q[i]) / range;
            let c = (q[i] - 0.5 * (lo + hi)) / range;
            cost += c * c;
            within &= q[i] >= lo && q[i] <= hi;
            if margin < joint_min_margin[i] {
                joint_min_margin[i] = margin;
            }
            if margin < best {
                best = margin;
                arg = (i, trajectory.time[k]);
            }
        }
        cost_sum += cost;
    }
    LimitMetrics {
        joint_min_margin,
        min_margin: best,
        min_margin_joint: trajectory.joint_names[arg.0].clone(),
        min_margin_time: arg.1,
        mean_cost: cost_sum / trajectory.q.len().max(1) as f64,
        within_limits: within,
    }
}

/// The dance and its diagnostics.
#[derive(Clone, Debug, PartialEq)]
pub struct DanceResult {
    /// The joint trajectory (q from the integration, q̇ the IK law, q̈ its analytic derivative).
    pub trajectory: JointTrajectory,
    /// The start posture (model order), settled from `rest_posture`.
    pub start_posture: Vec<f64>,
    /// Steps of 1/rate the settling took.
    pub settle_steps: usize,
    /// The keyframes (key j at `j · KNOT_INTERVAL`).
    pub keyframes: Vec<HandPair>,
    /// Hand targets at every sample.
    pub targets: Vec<HandTargets>,
    /// Per sample, `[right, left]` tracking error |x_d − k(q)| (m), by forward kinematics of the
    /// trajectory's q.
    pub tracking_error: Vec<[f64; 2]>,
    /// The largest tracking error (m).
    pub max_tracking_error: f64,
    /// Distance from the joint limits.
    pub limits: LimitMetrics,
    /// Smallest singular value of either arm's 3 × 4 position Jacobian over the dance (m).
    pub min_singular_value: f64,
}

/// What went wrong in [`dance`].
#[derive(Clone, Debug, PartialEq)]
pub enum DanceError {
    /// The built-in model could not be built.
    Model(BuiltinError),
    /// A parameter is out of range (named).
    BadParameter(&'static str),
    /// An arm's Jacobian is singular (σ_min in m) at time `time` (s; negative while settling).
    Singular {
        /// `"right"` or `"left"`.
        arm: &'static str,
        /// Time (s).
        time: f64,
        /// Smallest singular value (m).
        sigma_min: f64,
    },
    /// The start posture did not settle within the step budget.
    NotSettled {
        /// Steps taken.
        steps: usize,
    },
    /// The integration produced a non-finite value at `time` (s).
    NotFinite {
        /// Time (s).
        time: f64,
    },
}

impl fmt::Display for DanceError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            DanceError::Model(e) => write!(f, "{e}"),
            DanceError::BadParameter(what) => write!(f, "bad dance parameter: {what}"),
            DanceError::Singular {
                arm,
                time,
                sigma_min,
            } => write!(
                f,
                "{arm} arm Jacobian singular at t = {time} s (σ_min = {sigma_min:e} m); set a damping"
            ),
            DanceError::NotSettled { steps } => {
                write!(f, "start posture did not settle in {steps} steps")
            }
            DanceError::NotFinite { time } => write!(f, "non-finite joint value at t = {time} s"),
        }
    }
}

impl std::error::Error for DanceError {}

impl From<BuiltinError> for DanceError {
    fn from(e: BuiltinError) -> Self {
        DanceError::Model(e)
    }
}

const ARM_NAMES: [&str; 2] = ["right", "left"];
/// Step budget of the settling (1e5 steps = 1000 s at 100 Hz).
const SETTLE_MAX_STEPS: usize = 100_000;
/// Settling stops when every |q̇| is below this (rad/s).
const SETTLE_TOLERANCE: f64 = 1e-10;

impl DanceParams {
    fn validate(&self) -> Result<(), DanceError> {
        let finite = [
            self.rate_hz,
            self.gain_k,
            self.limit_gain_kl,
            self.damping,
            self.start_limit_gain_kl,
        ]
        .iter()
        .chain(&self.rest_posture)
        .all(|v| v.is_finite());
        if !finite {
            return Err(DanceError::BadParameter("non-finite value"));
        }
        if self.rate_hz <= 0.0 {
            return Err(DanceError::BadParameter("rate_hz must be > 0"));
        }
        if self.gain_k <= 0.0 || self.gain_k / self.rate_hz >= 2.0 {
            return Err(DanceError::BadParameter(
                "gain_k must be > 0 and below 2 · rate_hz (stability of the step)",
            ));
        }
        if self.limit_gain_kl < 0.0 || self.start_limit_gain_kl < 0.0 {
            return Err(DanceError::BadParameter("limit gains must be >= 0"));
        }
        if self.damping < 0.0 {
            return Err(DanceError::BadParameter("damping must be >= 0"));
        }
        Ok(())
    }
}

fn arms(model: &Model) -> Result<[Arm; 2], DanceError> {
    let make = |names: &[&str; 4], hand: &str| {
        Arm::new(model, names, hand).map_err(|e| DanceError::Model(BuiltinError::Model(e)))
    };
    Ok([make(&RIGHT_ARM, "R_HAND")?, make(&LEFT_ARM, "L_HAND")?])
}

/// Hand positions of `model` at `q`.
fn hands(model: &Model, data: &mut Data, arms: &[Arm; 2], q: &[f64]) -> HandPair {
    forward_kinematics(model, data, q);
    let p = |a: &Arm| {
        let t = pose_of(model, data, a.hand).translation;
        [t[0], t[1], t[2]]
    };
    HandPair {
        right: p(&arms[0]),
        left: p(&arms[1]),
    }
}

fn target_triples(t: &HandTargets) -> [[[f64; 3]; 3]; 2] {
    [0, 1].map(|s| [t.position[s], t.velocity[s], t.acceleration[s]])
}

fn singular(side: usize, time: f64, e: RateError) -> DanceError {
    let RateError::Singular(sigma_min) = e;
    DanceError::Singular {
        arm: ARM_NAMES[side],
        time,
        sigma_min,
    }
}

/// Runs the choreography through the arm IK (see the module documentation).
pub fn dance(params: &DanceParams) -> Result<DanceResult, DanceError> {
    params.validate()?;
    let model = hoap3_upper()?;
    let arms = arms(&model)?;
    let n = model.dof();
    let mut data = Data::new(&model);
    let mut j6 = DMatrix::zeros(6, n);
    let h = 1.0 / params.rate_hz;

    // Targets.
    let rest = hands(&model, &mut data, &arms, &params.rest_posture);
    let keys = keyframes(rest);
    let curves = TargetCurves::new(&keys);

    // Settle the start posture with the targets held at the first keyframe.
    let mut q = params.rest_posture.to_vec();
    let mut qd = vec![0.0; n];
    let mut qdd = vec![0.0; n];
    let hold = curves.eval(0.0);
    let hold = HandTargets {
        velocity: [[0.0; 3]; 2],
        acceleration: [[0.0; 3]; 2],
        ..hold
    };
    let settle_gains = Gains {
        k: params.gain_k,
        kl: params.start_limit_gain_kl,
        damping: params.damping,
    };
    let mut settle_steps = 0;
    loop {
        body_rates(
            &model,
            &mut data,
            &mut j6,
            &arms,
            &q,
            &target_triples(&hold),
            settle_gains,
            &mut qd,
            &mut qdd,
        )
        .map_err(|(s, e)| singular(s, -1.0, e))?;
        // Without damping q̇ = 0 implies K e = J q̇ = 0: the hands are on the first target.
        if qd.iter().all(|v| v.abs() < SETTLE_TOLERANCE) {
            break;
        }
        if settle_steps >= SETTLE_MAX_STEPS {
            return Err(DanceError::NotSettled {
                steps: settle_steps,
            });
        }
        taylor_step(&mut q, &qd, &qdd, h);
        settle_steps += 1;
        if q.iter().any(|v| !v.is_finite()) {
            return Err(DanceError::NotFinite { time: -1.0 });
        }
    }
    let start_posture = q.clone();

    // The dance.
    let gains = Gains {
        k: params.gain_k,
        kl: params.limit_gain_kl,
        damping: params.damping,
    };
    let samples = (curves.end() * params.rate_hz * (1.0 + 1e-12)).floor() as usize + 1;
    let mut traj = JointTrajectory {
        time: Vec::with_capacity(samples),
        joint_names: model.joint_names().map(String::from).collect(),
        q: Vec::with_capacity(samples),
        qd: Vec::with_capacity(samples),
        qdd: Vec::with_capacity(samples),
        root: None,
    };
    let mut targets = Vec::with_capacity(samples);
    let mut tracking_error = Vec::with_capacity(samples);
    let mut min_singular_value = f64::INFINITY;
    for k in 0..samples {
        let t = k as f64 / params.rate_hz;
        let target = curves.eval(t);
        let r = body_rates(
            &model,
            &mut data,
            &mut j6,
            &arms,
            &q,
            &target_triples(&target),
            gains,
            &mut qd,
            &mut qdd,
        )
        .map_err(|(s, e)| singular(s, t, e))?;
        let err =
            [0, 1].map(|s| (r[s].position - nalgebra::Vector3::from(target.position[s])).norm());
        min_singular_value = min_singular_value.min(r[0].sigma_min).min(r[1].sigma_min);
        traj.time.push(t);
        traj.q.push(q.clone());
        traj.qd.push(qd.clone());
        traj.qdd.push(qdd.clone());
        targets.push(target);
        tracking_error.push(err);
        taylor_step(&mut q, &qd, &qdd, h);
        if q.iter().any(|v| !v.is_finite()) {
            return Err(DanceError::NotFinite { time: t });
        }
    }
    let max_tracking_error = tracking_error
        .iter()
        .flat_map(|e| e.iter().copied())
        .fold(0.0, f64::max);
    let limits = limit_metrics(&model, &traj);
    Ok(DanceResult {
        trajectory: traj,
        start_posture,
        settle_steps,
        keyframes: keys,
        targets,
        tracking_error,
        max_tracking_error,
        limits,
        min_singular_value,
    })
}

/// The bytes of `data/dance.csv`: [`dance`] at [`DanceParams::default`], in the trajectory CSV
/// format ([`JointTrajectory::to_csv`]).
pub fn generate_committed_csv() -> Result<Vec<u8>, DanceError> {
    Ok(dance(&DanceParams::default())?.trajectory.to_csv_bytes())
}
