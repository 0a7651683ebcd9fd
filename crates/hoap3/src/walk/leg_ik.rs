//! Whole-body inverse kinematics for walking: both soles' 6-DoF poses relative to the pelvis by
//! damped Newton iterations on the engine's kinematics, and the pelvis position that puts the
//! whole-body centre of mass where the gait wants it.
//!
//! # Model
//!
//! The IK runs on the 23-DoF WAIST-rooted model: `hoap3()` (26 DoF) with the wrists and the
//! head roll locked at 0 ([`LOCKED_IN_WHOLE_BODY`]), i.e. exactly the joints of `hoap3_right()`
//! and `hoap3_left()` and the same mass distribution. Its root is the pelvis. The pelvis is kept
//! level: its world orientation is the constant `R₀`, the orientation that puts the sole frames
//! level and unrotated at q = 0 (`R₀ = R_sᵀ` with `R_s` the sole frames' orientation in WAIST at
//! q = 0; WAIST up = world z, WAIST x = world x).
//!
//! # Leg IK (damped least squares Newton)
//!
//! For a pelvis position `p` (world) and sole targets `f` (world positions, level and unrotated
//! soles), the targets in WAIST coordinates are `x* = R₀ᵀ (f − p)`, `R* = R₀ᵀ`. Each iteration
//! runs forward kinematics, forms the sole error
//!
//! ```text
//! e = [ ½ vee(R* Rᵀ − R R*ᵀ) ;  x* − x ]      (rotation error ≈ axis·sin(angle), then position)
//! ```
//!
//! (rows `[angular; linear]` like the engine's `frame_jacobian`), takes the 6 × 5 block `J` of the
//! sole frame Jacobian for the leg joints below the hip yaw (hip roll, hip pitch, knee, ankle
//! pitch, ankle roll) and updates them by the damped least-squares step
//! `Δq = (JᵀJ + λ² I)⁻¹ Jᵀ e` with a small damping `λ² = 1e-12`, which only matters near the
//! straight-knee singularity. The walk never turns the soles about the vertical relative to the
//! pelvis, so the hip yaw is held at exactly 0: with it, the sole orientation is
//! `Rx(roll_hip) R_pitch(hip + knee + ankle) Rx(roll_ankle)`, and the level target is reached
//! exactly (pitch sum 0, roll sum 0); the full 6-DoF pose error, yaw included, still goes to
//! zero. The two legs are independent (disjoint columns) and are updated in the same iteration. It stops when `‖e‖ < 1e-13` (m and rad), which Newton's quadratic
//! convergence reaches in 2–3 iterations from the previous sample's posture.
//!
//! # Pelvis position from the centre of mass
//!
//! With the legs solved for every pelvis position, the whole-body CoM is a function
//! `c(p) = p + R₀ c_W(q(p))` (engine `center_of_mass`, in WAIST coordinates `c_W`). The pelvis
//! position for a desired CoM `c*` solves `c(p) = c*` by the quasi-Newton iteration
//! `p ← p + M (c* − c(p))`, `M = (∂c/∂p)⁻¹` estimated once by central differences at the
//! initial stance. It stops when `‖c* − c(p)‖ < 1e-12 m`.
use crate::models::{hoap3, BuiltinError, LEFT_LEG, LOCKED_IN_WHOLE_BODY, RIGHT_LEG};
use nalgebra::{DMatrix, Matrix3, Matrix5, Matrix6x5, Vector3, Vector6};
use spatial::algorithms::center_of_mass::center_of_mass_from_poses;
use spatial::model::lock::lock;
use spatial::{forward_kinematics, frame_jacobian, Data, Location, Model};

/// Stopping tolerance of the leg Newton iterations (norm of the 12-vector of sole errors, m/rad).
pub const LEG_TOLERANCE: f64 = 1e-13;
/// Stopping tolerance of the CoM iteration (m).
pub const COM_TOLERANCE: f64 = 1e-12;
/// Iteration cap of the leg Newton iterations (per call).
pub const LEG_MAX_ITER: usize = 60;
/// Iteration cap of the CoM iteration (per sample).
pub const COM_MAX_ITER: usize = 60;
/// Damping λ² of the least-squares leg step.
pub const DAMPING: f64 = 1e-12;

/// Why an IK solve failed.
#[derive(Clone, Debug, PartialEq)]
pub enum IkFailure {
    /// The leg iteration did not reach [`LEG_TOLERANCE`]: a sole target out of reach (typically a
    /// pelvis too high for the legs).
    LegsDidNotConverge {
        /// The remaining sole error norm (m/rad).
        residual: f64,
    },
    /// The CoM iteration did not reach [`COM_TOLERANCE`].
    ComDidNotConverge {
        /// The remaining CoM error norm (m).
        residual: f64,
    },
}

impl std::fmt::Display for IkFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            IkFailure::LegsDidNotConverge { residual } => {
                write!(f, "leg IK did not converge (sole error {residual:.2e})")
            }
            IkFailure::ComDidNotConverge { residual } => {
                write!(
                    f,
                    "CoM iteration did not converge (CoM error {residual:.2e} m)"
                )
            }
        }
    }
}

/// The whole-body IK solver and its workspace.
#[derive(Clone, Debug)]
pub struct WholeBodyIk {
    model: Model,
    data: Data,
    jac: DMatrix<f64>,
    /// Leg joint indices in model order, `[right, left]`, hip yaw first.
    legs: [[usize; 6]; 2],
    /// Sole frame locations `[right, left]`.
    soles: [Location; 2],
    /// World orientation of the pelvis (WAIST axes as columns).
    r0: Matrix3<f64>,
    /// `(∂c/∂p)⁻¹`, set by [`WholeBodyIk::calibrate`].
    m: Matrix3<f64>,
    /// Total leg iterations performed (diagnostics).
    pub leg_iterations: usize,
    /// Total CoM iterations performed (diagnostics).
    pub com_iterations: usize,
}

impl WholeBodyIk {
    /// Builds the 23-DoF WAIST-rooted model (wrists and head roll locked at 0).
    pub fn new() -> Result<WholeBodyIk, BuiltinError> {
        let locked: Vec<(String, f64)> = LOCKED_IN_WHOLE_BODY
            .iter()
            .map(|j| (j.to_string(), 0.0))
            .collect();
        let model = lock(&hoap3()?, &locked)?;
        let idx = |names: &[&str; 6]| -> Result<[usize; 6], BuiltinError> {
            let mut out = [0; 6];
            for (o, n) in out.iter_mut().zip(names) {
                *o = model
                    .joint_index(n)
                    .ok_or_else(|| BuiltinError::Model(format!("no joint {n}")))?;
            }
            Ok(out)
        };
        let legs = [idx(&RIGHT_LEG)?, idx(&LEFT_LEG)?];
        let sole = |n: &str| {
            model
                .locate(n)
                .ok_or_else(|| BuiltinError::Model(format!("no frame {n}")))
        };
        let soles = [sole("R_FOOT")?, sole("L_FOOT")?];
        let mut data = Data::new(&model);
        forward_kinematics(&model, &mut data, &vec![0.0; model.dof()]);
        let r_sole = spatial::pose_of(&model, &data, soles[0]).rotation;
        let jac = DMatrix::zeros(6, model.dof());
        Ok(WholeBodyIk {
            r0: r_sole.transpose(),
            data,
            jac,
            legs,
            soles,
            m: Matrix3::identity(),
            model,
            leg_iterations: 0,
            com_iterations: 0,
        })
    }

    /// The IK model (23 DoF, root WAIST).
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The pelvis' world orientation `R₀` (WAIST axes as columns, world x forward, z up).
    pub fn pelvis_rotation(&self) -> Matrix3<f64> {
        self.r0
    }

    /// Leg joint indices in model order `[right, left]` (hip yaw … ankle roll).
    pub fn leg_joints(&self) -> [[usize; 6]; 2] {
        self.legs
    }

    /// World positions of both sole frames `[right, left]` and the CoM for pelvis position
    /// `pelvis` and posture `q` (runs forward kinematics).
    pub fn world_feet_and_com(
        &mut self,
        pelvis: &Vector3<f64>,
        q: &[f64],
    ) -> ([Vector3<f64>; 2], Vector3<f64>) {
        forward_kinematics(&self.model, &mut self.data, q);
        let feet = [0, 1].map(|s| {
            pelvis + self.r0 * spatial::pose_of(&self.model, &self.data, self.soles[s]).translation
        });
        let com = pelvis + self.r0 * center_of_mass_from_poses(&self.model, &self.data);
        (feet, com)
    }

    /// Solves both legs so that the sole frames sit level at the world positions `feet`
    /// (`[right, left]`) below the pelvis at `pelvis`, starting from (and writing into) `q`.
    /// Only the five leg joints below each hip yaw change (the hip yaws keep their value).
    /// Returns the final error norm.
    pub fn solve_legs(
        &mut self,
        pelvis: &Vector3<f64>,
        feet: &[Vector3<f64>; 2],
        q: &mut [f64],
    ) -> Result<f64, IkFailure> {
        let r_target = self.r0.transpose();
        let x_target = feet.map(|f| self.r0.transpose() * (f - pelvis));
        let mut residual = f64::INFINITY;
        for _ in 0..LEG_MAX_ITER {
            forward_kinematics(&self.model, &mut self.data, q);
            let mut errors = [Vector6::zeros(); 2];
            let mut norm2 = 0.0;
            for s in 0..2 {
                let pose = spatial::pose_of(&self.model, &self.data, self.soles[s]);
                let d = r_target * pose.rotation.transpose();
                let w = 0.5 * Vector3::new(d.m32 - d.m23, d.m13 - d.m31, d.m21 - d.m12);
                let v = x_target[s] - pose.translation;
                errors[s] = Vector6::new(w.x, w.y, w.z, v.x, v.y, v.z);
                norm2 += errors[s].norm_squared();
            }
            residual = norm2.sqrt();
            if !residual.is_finite() {
                break;
            }
            if residual < LEG_TOLERANCE {
                return Ok(residual);
            }
            self.leg_iterations += 1;
            for (s, error) in errors.iter().enumerate() {
                frame_jacobian(&self.model, &self.data, self.soles[s], &mut self.jac);
                let mut j = Matrix6x5::zeros();
                for (c, &joint) in self.legs[s][1..].iter().enumerate() {
                    for r in 0..6 {
                        j[(r, c)] = self.jac[(r, joint)];
                    }
                }
                let jt = j.transpose();
                let a = jt * j + Matrix5::identity() * DAMPING;
                let rhs = jt * error;
                let dq = match a.cholesky() {
                    Some(ch) => ch.solve(&rhs),
                    None => return Err(IkFailure::LegsDidNotConverge { residual }),
                };
                for (c, &joint) in self.legs[s][1..].iter().enumerate() {
                    q[joint] += dq[c];
                }
            }
        }
        Err(IkFailure::LegsDidNotConverge { residual })
    }

    /// The whole-body CoM (world) after solving the legs for `pelvis` (updates `q`).
    pub fn com_for_pelvis(
        &mut self,
        pelvis: &Vector3<f64>,
        feet: &[Vector3<f64>; 2],
        q: &mut [f64],
    ) -> Result<Vector3<f64>, IkFailure> {
        self.solve_legs(pelvis, feet, q)?;
        forward_kinematics(&self.model, &mut self.data, q);
        Ok(pelvis + self.r0 * center_of_mass_from_poses(&self.model, &self.data))
    }

    /// Estimates `M = (∂c/∂p)⁻¹` by central differences (step 1e-5 m) around the posture
    /// `(pelvis, q)` with the soles at `feet`.
    pub fn calibrate(
        &mut self,
        pelvis: &Vector3<f64>,
        feet: &[Vector3<f64>; 2],
        q: &[f64],
    ) -> Result<(), IkFailure> {
        let h = 1e-5;
        let mut jac = Matrix3::zeros();
        for axis in 0..3 {
            let mut dp = Vector3::zeros();
            dp[axis] = h;
            let mut qp = q.to_vec();
            let cp = self.com_for_pelvis(&(pelvis + dp), feet, &mut qp)?;
            let mut qm = q.to_vec();
            let cm = self.com_for_pelvis(&(pelvis - dp), feet, &mut qm)?;
            jac.set_column(axis, &((cp - cm) / (2.0 * h)));
        }
        self.m = jac
            .try_inverse()
            .ok_or(IkFailure::ComDidNotConverge { residual: f64::NAN })?;
        Ok(())
    }

    /// Finds the pelvis position (starting from `pelvis`, written back) and the leg angles
    /// (starting from `q`, written back) that put the sole frames level at `feet` and the
    /// whole-body CoM at `com`. Returns the final CoM error norm.
    pub fn solve_pelvis(
        &mut self,
        com: &Vector3<f64>,
        feet: &[Vector3<f64>; 2],
        pelvis: &mut Vector3<f64>,
        q: &mut [f64],
    ) -> Result<f64, IkFailure> {
        let mut residual = f64::INFINITY;
        for _ in 0..COM_MAX_ITER {
            let c = self.com_for_pelvis(pelvis, feet, q)?;
            let e = com - c;
            residual = e.norm();
            if !residual.is_finite() {
                break;
            }
            if residual < COM_TOLERANCE {
                return Ok(residual);
            }
            self.com_iterations += 1;
            *pelvis += self.m * e;
        }
        Err(IkFailure::ComDidNotConverge { residual })
    }
}
