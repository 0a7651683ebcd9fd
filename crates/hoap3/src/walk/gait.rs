//! The walking pattern generator: footsteps → ZMP reference → preview-control CoM → whole-body
//! IK → spline derivatives → [`JointTrajectory`] with a support-foot `root` column.
//!
//! See the [module overview](super) for the equations and the parameter choices.
use super::footsteps::{FootstepPlan, Phase, Side, Timeline};
use super::leg_ik::{IkFailure, WholeBodyIk};
use super::preview::{CartTrajectoryXY, PreviewController, PreviewError, PreviewParams};
use crate::models::{hoap3_left, hoap3_right, joint_order, BuiltinError, LEFT_ARM, RIGHT_ARM};
use crate::spline::{SplineError, UniformCubicSpline};
use crate::trajectory::JointTrajectory;
use nalgebra::Vector3;
use spatial::algorithms::zmp::zmp;
use spatial::{Data, Model};
use std::fmt;

/// Distance between the two sole-frame centres at q = 0 (m): the hip joints are ±0.039 m from
/// the pelvis mid-plane and each sole centre a further 5 mm outward, so with this step width the
/// legs are vertical in the frontal plane when the pelvis is centred. The test
/// `default_step_width_is_the_sole_spacing_at_zero` checks it against the model.
pub const DEFAULT_STEP_WIDTH: f64 = 0.088;

/// Default CoM height above the ground (m). The paper's 0.32 m is out of reach (the CoM is
/// 0.3174 m above the soles with the legs fully straight and the arms forward, 0.3098 m with the
/// arms at the rest posture); see the module overview for how this value was chosen.
pub const DEFAULT_COM_HEIGHT: f64 = 0.29;

/// The arm rest posture of `zeros.yaml` (chili-epfl/hoap3_description, the mc-hoap3 "zeros"),
/// right arm, in the order of [`RIGHT_ARM`] (SFE, SAA, SHR, EB): 50°, −30°, −30°, −60° (the file
/// gives these angles in radians to 12 digits: 0.872664625997, −0.523598775598, −1.0471975512).
/// The left arm is the mirror image (SAA and SHR change sign).
pub const REST_ARM_POSTURE: [f64; 4] = [
    5.0 * std::f64::consts::PI / 18.0,
    -std::f64::consts::FRAC_PI_6,
    -std::f64::consts::FRAC_PI_6,
    -std::f64::consts::FRAC_PI_3,
];

/// Gait parameters (SI units). [`Default`] gives the paper's gait on HOAP-3 (see the module
/// overview for the reasons behind each value).
#[derive(Clone, Debug, PartialEq)]
pub struct GaitParams {
    /// Number of forward steps (the paper: 12); a closing step is added at the end.
    pub steps: usize,
    /// Step length (m): each foothold lands this far ahead of the other foot (the paper: 0.08).
    pub step_length: f64,
    /// Lateral distance between the sole centres (m), [`DEFAULT_STEP_WIDTH`].
    pub step_width: f64,
    /// CoM height above the ground `z_c` (m), the cart-table height and the whole-body CoM height
    /// the IK holds; [`DEFAULT_COM_HEIGHT`].
    pub com_height: f64,
    /// Preview horizon (s) (the paper: 0.75).
    pub preview_time: f64,
    /// Weight `R` of the preview controller (with `Q_e = 1`, `Q_x = 0`): Kajita's 1e-6.
    pub preview_r: f64,
    /// Sample period of the generator (s): 1 ms. Durations are rounded to whole samples.
    pub dt: f64,
    /// Single-support duration (s): 0.6.
    pub single_support: f64,
    /// Double-support duration between two swings (s): 0.15 (20 % of a 0.75 s step).
    pub double_support: f64,
    /// Standing time before the first lift-off (s): 1.0. The first ZMP transition (one double
    /// support before lift-off) must start at least `preview_time` after t = 0, so that the walk
    /// starts exactly at rest.
    pub initial_stand: f64,
    /// Standing time after the last touch-down (s): 2.0 (the CoM settles over the feet).
    pub final_stand: f64,
    /// Swing-foot apex height (m): 0.02.
    pub swing_height: f64,
    /// The first swing foot: left (the right leg supports first, as in the paper's Fig. 10).
    pub first_swing: Side,
    /// Right-arm posture held throughout (rad, order of [`RIGHT_ARM`]); the left arm mirrors it.
    /// [`REST_ARM_POSTURE`].
    pub arm_posture: [f64; 4],
    /// Smallest knee angle allowed (rad), to stay away from the straight-knee singularity and the
    /// 5° URDF limit: 15°.
    pub min_knee: f64,
    /// Every `csv_stride`-th sample goes into the CSV of [`generate_committed_csv`]: 5 (200 Hz).
    pub csv_stride: usize,
}

impl Default for GaitParams {
    fn default() -> Self {
        GaitParams {
            steps: 12,
            step_length: 0.08,
            step_width: DEFAULT_STEP_WIDTH,
            com_height: DEFAULT_COM_HEIGHT,
            preview_time: 0.75,
            preview_r: 1e-6,
            dt: 0.001,
            single_support: 0.8,
            double_support: 0.2,
            initial_stand: 1.0,
            final_stand: 2.0,
            swing_height: 0.02,
            first_swing: Side::Left,
            arm_posture: REST_ARM_POSTURE,
            min_knee: 15f64.to_radians(),
            csv_stride: 5,
        }
    }
}

/// Why a walk could not be generated.
#[derive(Clone, Debug, PartialEq)]
pub enum WalkError {
    /// A parameter is out of range (name and explanation).
    InvalidParameter {
        /// The [`GaitParams`] field.
        name: &'static str,
        /// What is wrong.
        reason: String,
    },
    /// The requested CoM height cannot be held with bent knees for this gait.
    ComHeightInfeasible {
        /// The requested `com_height` (m).
        requested: f64,
        /// The CoM height with straight legs (an upper bound that is never reachable) (m).
        straight_leg: f64,
        /// What fails, and when.
        reason: String,
    },
    /// A joint would leave its URDF range.
    JointLimit {
        /// Time (s).
        time: f64,
        /// The joint.
        joint: String,
        /// Its angle (rad).
        value: f64,
        /// Its range (rad).
        range: [f64; 2],
    },
    /// The IK did not converge (not a reach problem).
    Ik {
        /// Time (s).
        time: f64,
        /// The failure.
        failure: IkFailure,
    },
    /// The multibody ZMP is undefined (the support would have to pull).
    NoNormalForce {
        /// Time (s).
        time: f64,
    },
    /// The preview controller could not be designed.
    Preview(PreviewError),
    /// A built-in model could not be built.
    Model(BuiltinError),
    /// The derivative spline failed.
    Spline(SplineError),
}

impl fmt::Display for WalkError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            WalkError::InvalidParameter { name, reason } => {
                write!(f, "invalid gait parameter `{name}`: {reason}")
            }
            WalkError::ComHeightInfeasible {
                requested,
                straight_leg,
                reason,
            } => write!(
                f,
                "CoM height {requested} m is not feasible for this gait (the CoM is {straight_leg:.4} m \
                 above the soles with straight legs): {reason}"
            ),
            WalkError::JointLimit {
                time,
                joint,
                value,
                range,
            } => write!(
                f,
                "t = {time:.3} s: {joint} at {value:.4} rad leaves its range [{:.4}, {:.4}]",
                range[0], range[1]
            ),
            WalkError::Ik { time, failure } => write!(f, "t = {time:.3} s: {failure}"),
            WalkError::NoNormalForce { time } => {
                write!(f, "t = {time:.3} s: no normal support force (ZMP undefined)")
            }
            WalkError::Preview(e) => write!(f, "preview controller: {e}"),
            WalkError::Model(e) => write!(f, "{e}"),
            WalkError::Spline(e) => write!(f, "derivative spline: {e}"),
        }
    }
}

impl std::error::Error for WalkError {}

impl From<PreviewError> for WalkError {
    fn from(e: PreviewError) -> Self {
        WalkError::Preview(e)
    }
}
impl From<BuiltinError> for WalkError {
    fn from(e: BuiltinError) -> Self {
        WalkError::Model(e)
    }
}
impl From<SplineError> for WalkError {
    fn from(e: SplineError) -> Self {
        WalkError::Spline(e)
    }
}

/// Per-sample diagnostics of a walk (world coordinates: x forward, y left, z up, ground z = 0;
/// sample `k` at `t = k·dt`).
#[derive(Clone, Debug, PartialEq)]
pub struct WalkDiagnostics {
    /// Reference ZMP `p_ref` (m; z = 0).
    pub zmp_reference: Vec<Vector3<f64>>,
    /// Cart-table ZMP `x − (z_c/g) ẍ` of the preview controller (m; z = 0).
    pub cart_zmp: Vec<Vector3<f64>>,
    /// Multibody ZMP of the 23-DoF model rooted at the sample's support sole, from
    /// (q, q̇, q̈) of the trajectory, on the ground plane (m; z = 0).
    pub multibody_zmp: Vec<Vector3<f64>>,
    /// Cart (preview) CoM with the constant height `z_c` (m): the IK's target.
    pub com_reference: Vec<Vector3<f64>>,
    /// Whole-body CoM of the solved posture (m).
    pub com: Vec<Vector3<f64>>,
    /// Cart CoM velocity (m/s; z = 0).
    pub com_velocity: Vec<Vector3<f64>>,
    /// Cart CoM acceleration (m/s²; z = 0).
    pub com_acceleration: Vec<Vector3<f64>>,
    /// Pelvis (WAIST origin) position (m).
    pub pelvis: Vec<Vector3<f64>>,
    /// Planned sole positions `[right, left]` (m).
    pub feet: Vec<[Vector3<f64>; 2]>,
    /// Gait phase.
    pub phase: Vec<Phase>,
    /// Support sole (the `root` column).
    pub support: Vec<Side>,
}

/// A generated walk.
#[derive(Clone, Debug, PartialEq)]
pub struct WalkResult {
    /// The parameters used.
    pub params: GaitParams,
    /// The footstep plan (footholds, swings, timeline, ZMP switches).
    pub plan: FootstepPlan,
    /// q, q̇, q̈ of the 23 joints of `hoap3_right()` in its joint order, at every `dt`, with the
    /// support sole (`R_FOOT` / `L_FOOT`) as `root`.
    pub trajectory: JointTrajectory,
    /// Per-sample diagnostics.
    pub diagnostics: WalkDiagnostics,
    /// Total leg Newton iterations and CoM iterations (performance diagnostics).
    pub iterations: (usize, usize),
}

fn samples(name: &'static str, seconds: f64, dt: f64) -> Result<usize, WalkError> {
    if !(seconds.is_finite() && seconds >= 0.0) {
        return Err(WalkError::InvalidParameter {
            name,
            reason: "must be finite and >= 0".into(),
        });
    }
    Ok((seconds / dt).round() as usize)
}

fn validate(p: &GaitParams) -> Result<Timeline, WalkError> {
    let bad = |name: &'static str, reason: &str| {
        Err(WalkError::InvalidParameter {
            name,
            reason: reason.into(),
        })
    };
    let pos = |v: f64| v.is_finite() && v > 0.0;
    if !pos(p.dt) {
        return bad("dt", "must be finite and > 0");
    }
    if p.steps == 0 {
        return bad("steps", "must be at least 1");
    }
    if !p.step_length.is_finite() {
        return bad("step_length", "must be finite");
    }
    if !pos(p.step_width) {
        return bad("step_width", "must be finite and > 0");
    }
    if !pos(p.com_height) {
        return bad("com_height", "must be finite and > 0");
    }
    if !(p.swing_height.is_finite() && p.swing_height >= 0.0) {
        return bad("swing_height", "must be finite and >= 0");
    }
    if !(p.min_knee.is_finite()) {
        return bad("min_knee", "must be finite");
    }
    if p.arm_posture.iter().any(|v| !v.is_finite()) {
        return bad("arm_posture", "must be finite");
    }
    if p.csv_stride == 0 {
        return bad("csv_stride", "must be at least 1");
    }
    let t = Timeline {
        initial: samples("initial_stand", p.initial_stand, p.dt)?,
        single: samples("single_support", p.single_support, p.dt)?,
        double: samples("double_support", p.double_support, p.dt)?,
        last: samples("final_stand", p.final_stand, p.dt)?,
    };
    if t.single < 2 {
        return bad("single_support", "must last at least two samples");
    }
    if !(p.preview_time.is_finite() && p.preview_time >= 0.0) {
        return bad("preview_time", "must be finite and >= 0");
    }
    let n_preview = (p.preview_time / p.dt).round() as usize;
    if t.initial < t.double + n_preview {
        return bad(
            "initial_stand",
            "the first ZMP transition (one double support before lift-off) must start at least \
             `preview_time` after t = 0, so that the walk starts at rest",
        );
    }
    Ok(t)
}

/// The rate `1/dt`, snapped to an integer when it is one to 1e-9 (so that `k / rate` prints as
/// the decimal time, e.g. 0.007 rather than 0.007000000000000001).
fn rate_of(dt: f64) -> f64 {
    let rate = 1.0 / dt;
    if (rate - rate.round()).abs() < 1e-9 * rate {
        rate.round()
    } else {
        rate
    }
}

/// Generates the walk (see the module overview): footsteps, then each stage below in turn.
pub fn walk(params: &GaitParams) -> Result<WalkResult, WalkError> {
    let timeline = validate(params)?;
    let rate = rate_of(params.dt);
    let plan = FootstepPlan::new(
        params.steps,
        params.step_length,
        params.step_width,
        params.swing_height,
        params.first_swing,
        params.dt,
        timeline,
    );
    let n = plan.len;
    let (zmp_reference, cart) = preview_com(params, &plan)?;
    let mut ik = WholeBodyIk::new()?;
    let postures = solve_postures(params, &plan, &cart, rate, &mut ik)?;
    let right = hoap3_right()?;
    let left = hoap3_left()?;
    let names = joint_order(&right);
    let (q, qd, qdd) = spline_derivatives(&names, ik.model(), &postures.q, rate)?;
    let (multibody_zmp, support) = support_zmp(
        &right,
        &left,
        &names,
        &plan,
        &postures.feet,
        [&q, &qd, &qdd],
        rate,
    )?;
    let roots = support.iter().map(|s| s.sole_frame().to_string()).collect();

    let diagnostics = WalkDiagnostics {
        zmp_reference,
        cart_zmp: (0..n)
            .map(|k| Vector3::new(cart.x.zmp[k], cart.y.zmp[k], 0.0))
            .collect(),
        multibody_zmp,
        com_reference: postures.com_reference,
        com: postures.com,
        com_velocity: (0..n)
            .map(|k| Vector3::new(cart.x.vel[k], cart.y.vel[k], 0.0))
            .collect(),
        com_acceleration: (0..n)
            .map(|k| Vector3::new(cart.x.acc[k], cart.y.acc[k], 0.0))
            .collect(),
        pelvis: postures.pelvis,
        feet: postures.feet,
        phase: (0..n).map(|k| plan.phase(k)).collect(),
        support,
    };
    let trajectory = JointTrajectory {
        time: (0..n).map(|k| k as f64 / rate).collect(),
        joint_names: names,
        q,
        qd,
        qdd,
        root: Some(roots),
    };
    Ok(WalkResult {
        params: params.clone(),
        plan,
        trajectory,
        diagnostics,
        iterations: (ik.leg_iterations, ik.com_iterations),
    })
}

/// ZMP reference and preview-control CoM: the plan's reference ZMP per sample and the cart-table
/// trajectory the preview controller tracks it with.
fn preview_com(
    params: &GaitParams,
    plan: &FootstepPlan,
) -> Result<(Vec<Vector3<f64>>, CartTrajectoryXY), WalkError> {
    let zmp_reference: Vec<Vector3<f64>> = (0..plan.len).map(|k| plan.zmp_reference(k)).collect();
    let ref_x: Vec<f64> = zmp_reference.iter().map(|p| p.x).collect();
    let ref_y: Vec<f64> = zmp_reference.iter().map(|p| p.y).collect();
    let preview = PreviewParams::new(params.dt, params.com_height, params.preview_time)
        .with_weights(1.0, 0.0, params.preview_r);
    let ctrl = PreviewController::new(&preview)?;
    Ok((zmp_reference, ctrl.run_xy(&ref_x, &ref_y)))
}

/// The whole-body IK's output per sample (IK model joint order).
struct Postures {
    q: Vec<Vec<f64>>,
    pelvis: Vec<Vector3<f64>>,
    com_reference: Vec<Vector3<f64>>,
    com: Vec<Vector3<f64>>,
    feet: Vec<[Vector3<f64>; 2]>,
}

/// The CoM-height error: the requested height and the straight-leg one, with `reason`.
fn infeasible(params: &GaitParams, straight_leg: f64, reason: String) -> WalkError {
    WalkError::ComHeightInfeasible {
        requested: params.com_height,
        straight_leg,
        reason,
    }
}

/// An IK failure at sample `k`: soles out of reach is an infeasible CoM height, anything else
/// an IK error at that time.
fn ik_error(params: &GaitParams, straight_leg: f64, time: f64, f: IkFailure) -> WalkError {
    match f {
        IkFailure::LegsDidNotConverge { residual } => infeasible(
            params,
            straight_leg,
            format!(
                "the soles are out of reach of the legs at t = {time:.3} s (IK residual \
                 {residual:.2e})"
            ),
        ),
        other => WalkError::Ik {
            time,
            failure: other,
        },
    }
}

/// The start posture (arms as given, knees bent, pelvis lowered to the CoM height, then
/// solved and calibrated for the first sample): `(q, pelvis, straight-leg CoM height)`.
fn start_posture(
    params: &GaitParams,
    plan: &FootstepPlan,
    cart: &CartTrajectoryXY,
    ik: &mut WholeBodyIk,
) -> Result<(Vec<f64>, Vector3<f64>, f64), WalkError> {
    let ik_model = ik.model().clone();
    let mut q = vec![0.0; ik_model.dof()];
    for (s, arm) in [(1.0, RIGHT_ARM), (-1.0, LEFT_ARM)] {
        for (j, name) in arm.iter().enumerate() {
            let i = ik_model.joint_index(name).expect("arm joint");
            // The left arm mirrors the right: SAA and SHR change sign.
            let sign = if j == 1 || j == 2 { s } else { 1.0 };
            q[i] = sign * params.arm_posture[j];
        }
    }
    // CoM height with straight legs (pelvis placed so that the soles are on the ground).
    let straight_leg = {
        let (feet, com) = ik.world_feet_and_com(&Vector3::zeros(), &q);
        com.z - feet[0].z
    };
    if params.com_height >= straight_leg {
        return Err(infeasible(
            params,
            straight_leg,
            "the CoM cannot be higher than with straight legs".into(),
        ));
    }
    let legs = ik.leg_joints();
    // Initial guess: knees bent forward (LFE = AFE = −KN/2 keeps the sole level), pelvis lowered
    // by the CoM's distance below the straight-leg height.
    for leg in legs {
        q[leg[2]] = -0.4;
        q[leg[3]] = 0.8;
        q[leg[4]] = -0.4;
    }
    let feet0 = plan.feet(0);
    let com0 = Vector3::new(cart.x.pos[0], cart.y.pos[0], params.com_height);
    let (straight_feet, straight_com) = {
        let mut qs = q.clone();
        for leg in legs {
            for &j in &leg {
                qs[j] = 0.0;
            }
        }
        ik.world_feet_and_com(&Vector3::zeros(), &qs)
    };
    // Pelvis relative to the straight-leg posture: CoM and feet aligned, lowered by the height gap.
    let pelvis = Vector3::new(
        com0.x - straight_com.x,
        com0.y - straight_com.y,
        -straight_feet[0].z - (straight_leg - params.com_height),
    );
    let reach = |f: IkFailure| ik_error(params, straight_leg, 0.0, f);
    ik.com_for_pelvis(&pelvis, &feet0, &mut q).map_err(reach)?;
    ik.calibrate(&pelvis, &feet0, &q).map_err(reach)?;
    Ok((q, pelvis, straight_leg))
}

/// Whole-body IK from the start posture: every sample solved for the cart CoM and the planned
/// feet, warm-started by linear extrapolation; the knees and the joint limits are checked at
/// every sample.
fn solve_postures(
    params: &GaitParams,
    plan: &FootstepPlan,
    cart: &CartTrajectoryXY,
    rate: f64,
    ik: &mut WholeBodyIk,
) -> Result<Postures, WalkError> {
    let time = |k: usize| k as f64 / rate;
    let n = plan.len;
    let (mut q, mut pelvis, straight_leg) = start_posture(params, plan, cart, ik)?;
    let ik_model = ik.model().clone();
    let knees = {
        let legs = ik.leg_joints();
        [legs[0][3], legs[1][3]]
    };
    let reach = |k: usize, f: IkFailure| ik_error(params, straight_leg, time(k), f);
    let limits: Vec<[f64; 2]> = ik_model
        .bodies()
        .iter()
        .map(|b| {
            b.limits
                .position
                .unwrap_or([f64::NEG_INFINITY, f64::INFINITY])
        })
        .collect();
    let mut out = Postures {
        q: Vec::with_capacity(n),
        pelvis: Vec::with_capacity(n),
        com_reference: Vec::with_capacity(n),
        com: Vec::with_capacity(n),
        feet: Vec::with_capacity(n),
    };
    for k in 0..n {
        let target = Vector3::new(cart.x.pos[k], cart.y.pos[k], params.com_height);
        let feet = plan.feet(k);
        // Warm start: linear extrapolation of the last two samples.
        if k >= 2 {
            pelvis = 2.0 * out.pelvis[k - 1] - out.pelvis[k - 2];
            let (last, before) = (&out.q[k - 1], &out.q[k - 2]);
            for (qi, (a, b)) in q.iter_mut().zip(last.iter().zip(before)) {
                *qi = 2.0 * a - b;
            }
        }
        ik.solve_pelvis(&target, &feet, &mut pelvis, &mut q)
            .map_err(|f| reach(k, f))?;
        for (s, &kn) in knees.iter().enumerate() {
            if q[kn] < params.min_knee {
                return Err(infeasible(
                    params,
                    straight_leg,
                    format!(
                        "the {} knee would straighten to {:.1}° (< min_knee {:.1}°) at t = {:.3} s",
                        ["right", "left"][s],
                        q[kn].to_degrees(),
                        params.min_knee.to_degrees(),
                        time(k)
                    ),
                ));
            }
        }
        for (i, r) in limits.iter().enumerate() {
            if !(q[i] >= r[0] && q[i] <= r[1]) {
                return Err(WalkError::JointLimit {
                    time: time(k),
                    joint: ik_model.bodies()[i].joint_name.clone(),
                    value: q[i],
                    range: *r,
                });
            }
        }
        let (_, com) = ik.world_feet_and_com(&pelvis, &q);
        out.com_reference.push(target);
        out.com.push(com);
        out.feet.push(feet);
        out.pelvis.push(pelvis);
        out.q.push(q.clone());
    }
    Ok(out)
}

/// For each model of `m`'s joints in the order of `names`: its index in `m`.
fn joint_map(m: &Model, names: &[String]) -> Result<Vec<usize>, WalkError> {
    names
        .iter()
        .map(|nm| {
            m.joint_index(nm)
                .ok_or_else(|| WalkError::Model(BuiltinError::Model(format!("no joint {nm}"))))
        })
        .collect()
}

/// Per-sample rows of one quantity (q, q̇ or q̈) in output joint order.
type Rows = Vec<Vec<f64>>;

/// Output order, spline derivatives: the IK postures reordered to `names`, and q, q̇, q̈ of the
/// not-a-knot cubic spline through each joint's samples at `rate`.
fn spline_derivatives(
    names: &[String],
    ik_model: &Model,
    postures: &[Vec<f64>],
    rate: f64,
) -> Result<(Rows, Rows, Rows), WalkError> {
    let n = postures.len();
    let from_ik = joint_map(ik_model, names)?; // output column c = IK joint from_ik[c]
    let nj = names.len();
    let mut out_q = vec![vec![0.0; nj]; n];
    let mut out_qd = vec![vec![0.0; nj]; n];
    let mut out_qdd = vec![vec![0.0; nj]; n];
    let mut column = vec![0.0; n];
    for (c, &i) in from_ik.iter().enumerate() {
        for k in 0..n {
            column[k] = postures[k][i];
        }
        let spline = UniformCubicSpline::not_a_knot(0.0, rate, &column)?;
        for k in 0..n {
            let [v, d1, d2] = spline.at_knot(k);
            out_q[k][c] = v;
            out_qd[k][c] = d1;
            out_qdd[k][c] = d2;
        }
    }
    Ok((out_q, out_qd, out_qdd))
}

/// Multibody ZMP on the support-rooted model: per sample, the ZMP of `right` or `left` (the
/// plan's support side; `[q, q̇, q̈]` in the order of `names`, which is `right`'s) on the ground,
/// in world coordinates, and the support side.
fn support_zmp(
    right: &Model,
    left: &Model,
    names: &[String],
    plan: &FootstepPlan,
    feet: &[[Vector3<f64>; 2]],
    [q, qd, qdd]: [&Rows; 3],
    rate: f64,
) -> Result<(Vec<Vector3<f64>>, Vec<Side>), WalkError> {
    let n = q.len();
    let into_left = {
        // left-model joint i = output column left_from_out[i]
        let m = joint_map(left, names)?;
        let mut inv = vec![0; m.len()];
        for (c, &i) in m.iter().enumerate() {
            inv[i] = c;
        }
        inv
    };
    let nj = names.len();
    let mut data_r = Data::new(right);
    let mut data_l = Data::new(left);
    let (mut ql, mut qdl, mut qddl) = (vec![0.0; nj], vec![0.0; nj], vec![0.0; nj]);
    let origin = Vector3::zeros();
    let normal = Vector3::z();
    let mut multibody_zmp = Vec::with_capacity(n);
    let mut support = Vec::with_capacity(n);
    for k in 0..n {
        let side = plan.root(k);
        let local = match side {
            Side::Right => zmp(right, &mut data_r, &q[k], &qd[k], &qdd[k], &origin, &normal),
            Side::Left => {
                for (i, &c) in into_left.iter().enumerate() {
                    ql[i] = q[k][c];
                    qdl[i] = qd[k][c];
                    qddl[i] = qdd[k][c];
                }
                zmp(left, &mut data_l, &ql, &qdl, &qddl, &origin, &normal)
            }
        }
        .map_err(|_| WalkError::NoNormalForce {
            time: k as f64 / rate,
        })?;
        // The support sole is level and unrotated at its foothold.
        multibody_zmp.push(feet[k][side.index()] + local);
        support.push(side);
    }
    Ok((multibody_zmp, support))
}

/// The bytes of the committed `data/walk.csv`: the default walk ([`GaitParams::default`]),
/// every [`GaitParams::csv_stride`]-th sample (200 Hz), in the project's trajectory CSV format
/// with the `root` column.
pub fn generate_committed_csv() -> Result<Vec<u8>, WalkError> {
    let params = GaitParams::default();
    let result = walk(&params)?;
    Ok(result.trajectory.decimate(params.csv_stride).to_csv_bytes())
}
