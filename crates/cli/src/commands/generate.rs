//! `rigidtree generate walk|dance`: the HOAP-3 trajectory generators.
use super::Global;
use crate::error::{io_error, CliError, CliResult};
use crate::output::Output;
use clap::{Args, Subcommand, ValueEnum};
use hoap3::dance::{DanceParams, DanceResult};
use hoap3::trajectory::JointTrajectory;
use hoap3::walk::{GaitParams, Side, WalkResult};
use rigidtree_trajectory::{write_trajectory_to, Trajectory};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Generates a trajectory (q, q̇, q̈ per joint, trajectory CSV format).
#[derive(Args, Debug)]
pub struct GenerateArgs {
    #[command(subcommand)]
    pub which: Which,
}

/// The generators.
#[derive(Subcommand, Debug)]
pub enum Which {
    /// The 23-DoF walk: footsteps, cart-table ZMP preview control, whole-body IK (joint order
    /// of hoap3-right, with a `root` column naming the support sole per row).
    Walk(WalkArgs),
    /// The 8-DoF upper-body dance: 12 hand-motion primitives through the redundant arm IK
    /// (joint order of hoap3-upper).
    Dance(DanceArgs),
}

/// The foot that swings first.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Foot {
    /// The left foot (the right leg supports first, as in the paper's Fig. 10).
    Left,
    /// The right foot.
    Right,
}

fn gait() -> GaitParams {
    GaitParams::default()
}

/// The default `--preview-r` as `--help` shows it (`GaitParams::default().preview_r`).
const PREVIEW_R: &str = "1e-6";

/// Gait parameters (SI units; defaults are the paper's gait on HOAP-3).
#[derive(Args, Debug)]
pub struct WalkArgs {
    /// Output trajectory CSV (`-`: standard output).
    #[arg(long, short = 'o', value_name = "FILE")]
    pub output: PathBuf,
    /// Forward steps (a closing step is added).
    #[arg(long, default_value_t = gait().steps)]
    pub steps: usize,
    /// Step length (m).
    #[arg(long, default_value_t = gait().step_length, allow_negative_numbers = true)]
    pub step_length: f64,
    /// Lateral distance between the sole centres (m).
    #[arg(long, default_value_t = gait().step_width, allow_negative_numbers = true)]
    pub step_width: f64,
    /// CoM height above the ground (m); the paper's 0.32 m is out of reach for HOAP-3.
    #[arg(long, default_value_t = gait().com_height, allow_negative_numbers = true)]
    pub com_height: f64,
    /// Preview horizon of the ZMP preview controller (s).
    #[arg(long, default_value_t = gait().preview_time, allow_negative_numbers = true)]
    pub preview: f64,
    /// Weight R of the preview controller.
    #[arg(long, default_value = PREVIEW_R, allow_negative_numbers = true)]
    pub preview_r: f64,
    /// Swing-foot apex height (m).
    #[arg(long, default_value_t = gait().swing_height, allow_negative_numbers = true)]
    pub swing_height: f64,
    /// Single-support duration (s).
    #[arg(long, default_value_t = gait().single_support, allow_negative_numbers = true)]
    pub single_support: f64,
    /// Double-support duration between swings (s).
    #[arg(long, default_value_t = gait().double_support, allow_negative_numbers = true)]
    pub double_support: f64,
    /// Standing time before the first lift-off (s).
    #[arg(long, default_value_t = gait().initial_stand, allow_negative_numbers = true)]
    pub initial_stand: f64,
    /// Standing time after the last touch-down (s).
    #[arg(long, default_value_t = gait().final_stand, allow_negative_numbers = true)]
    pub final_stand: f64,
    /// Sample period of the generator (s).
    #[arg(long, default_value_t = gait().dt, allow_negative_numbers = true)]
    pub period: f64,
    /// The first swing foot.
    #[arg(long, value_enum, default_value_t = Foot::Left)]
    pub first_swing: Foot,
    /// Smallest knee angle allowed (degrees).
    #[arg(long, default_value_t = 15.0, allow_negative_numbers = true)]
    pub min_knee: f64,
    /// Right-arm posture held while walking, SFE,SAA,SHR,EB (rad; the left arm mirrors it).
    #[arg(long, value_name = "SFE,SAA,SHR,EB", allow_hyphen_values = true)]
    pub arm_posture: Option<String>,
    /// Write every N-th sample (5: 200 Hz at the default period, as data/walk.csv).
    #[arg(long, default_value_t = gait().csv_stride)]
    pub stride: usize,
    /// Also write the ZMP diagnostics (reference, cart-table, multibody ZMP; CoM) to this CSV.
    #[arg(long, value_name = "FILE")]
    pub zmp: Option<PathBuf>,
    /// Write the walk for `hoap3-floating`: the WAIST pose, velocity and acceleration (exact, from
    /// the generator's kinematics), the joints, and a `contacts` column (R_FOOT, L_FOOT,
    /// R_FOOT+L_FOOT), as data/walk_floating.csv.
    #[arg(long)]
    pub floating_base: bool,
}

fn dance_defaults() -> DanceParams {
    DanceParams::default()
}

/// Dance parameters (defaults give data/dance.csv).
#[derive(Args, Debug)]
pub struct DanceArgs {
    /// Output trajectory CSV (`-`: standard output).
    #[arg(long, short = 'o', value_name = "FILE")]
    pub output: PathBuf,
    /// Sample and integration rate (Hz).
    #[arg(long, default_value_t = dance_defaults().rate_hz, allow_negative_numbers = true)]
    pub rate: f64,
    /// Position feedback gain K of the IK (1/s).
    #[arg(long, default_value_t = dance_defaults().gain_k, allow_negative_numbers = true)]
    pub gain_k: f64,
    /// Joint-limit gain k_l of the null-space term (0: off).
    #[arg(long, default_value_t = dance_defaults().limit_gain_kl, allow_negative_numbers = true)]
    pub limit_gain: f64,
    /// Damping λ of the pseudo-inverse (m; 0: Moore–Penrose).
    #[arg(long, default_value_t = dance_defaults().damping, allow_negative_numbers = true)]
    pub damping: f64,
    /// k_l while settling the start posture.
    #[arg(long, default_value_t = dance_defaults().start_limit_gain_kl, allow_negative_numbers = true)]
    pub start_limit_gain: f64,
    /// Rest posture, 8 joint values in hoap3-upper order (rad).
    #[arg(long, value_name = "Q1,...,Q8", allow_hyphen_values = true)]
    pub rest_posture: Option<String>,
}

fn parse_values<const N: usize>(flag: &str, text: &str) -> Result<[f64; N], CliError> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != N {
        return Err(CliError::new(format!(
            "{flag}: expected {N} comma-separated numbers, found {}",
            parts.len()
        )));
    }
    let mut v = [0.0; N];
    for (k, p) in parts.iter().enumerate() {
        v[k] = p
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| CliError::new(format!("{flag}: \"{p}\" is not a finite number")))?;
    }
    Ok(v)
}

impl WalkArgs {
    /// The gait parameters.
    pub fn params(&self) -> Result<GaitParams, CliError> {
        let mut p = GaitParams {
            steps: self.steps,
            step_length: self.step_length,
            step_width: self.step_width,
            com_height: self.com_height,
            preview_time: self.preview,
            preview_r: self.preview_r,
            dt: self.period,
            single_support: self.single_support,
            double_support: self.double_support,
            initial_stand: self.initial_stand,
            final_stand: self.final_stand,
            swing_height: self.swing_height,
            first_swing: match self.first_swing {
                Foot::Left => Side::Left,
                Foot::Right => Side::Right,
            },
            min_knee: self.min_knee.to_radians(),
            csv_stride: self.stride,
            ..GaitParams::default()
        };
        if let Some(a) = &self.arm_posture {
            p.arm_posture = parse_values::<4>("--arm-posture", a)?;
        }
        if self.stride == 0 {
            return Err(CliError::new("--stride must be at least 1"));
        }
        if !(self.preview_r.is_finite() && self.preview_r > 0.0) {
            return Err(CliError::new("--preview-r must be a finite number > 0"));
        }
        // Guard against runs that would not fit in memory (e.g. a period of 1e-9 s).
        let duration = p.initial_stand
            + p.final_stand
            + (p.steps as f64 + 1.0) * (p.single_support + p.double_support);
        if p.dt > 0.0 && duration.is_finite() && duration / p.dt > 2e7 {
            return Err(CliError::new(format!(
                "the walk would have {:.0} samples (more than 2e7): use a longer --period or fewer --steps",
                duration / p.dt
            )));
        }
        Ok(p)
    }
}

impl DanceArgs {
    /// The dance parameters.
    pub fn params(&self) -> Result<DanceParams, CliError> {
        let mut p = DanceParams {
            rate_hz: self.rate,
            gain_k: self.gain_k,
            limit_gain_kl: self.limit_gain,
            damping: self.damping,
            start_limit_gain_kl: self.start_limit_gain,
            ..DanceParams::default()
        };
        if let Some(r) = &self.rest_posture {
            p.rest_posture = parse_values::<8>("--rest-posture", r)?;
        }
        for (flag, value) in [
            ("--rate", self.rate),
            ("--gain-k", self.gain_k),
            ("--limit-gain", self.limit_gain),
            ("--damping", self.damping),
            ("--start-limit-gain", self.start_limit_gain),
        ] {
            if !value.is_finite() {
                return Err(CliError::new(format!(
                    "dance: {flag}: {value} is not a finite number"
                )));
            }
        }
        if p.rate_hz <= 0.0 {
            return Err(CliError::new("dance: --rate: must be > 0 Hz"));
        }
        if p.rate_hz > 100_000.0 {
            return Err(CliError::new("--rate must be at most 100000 Hz"));
        }
        Ok(p)
    }
}

/// Runs the walk generator.
pub fn generate_walk(params: &GaitParams) -> Result<WalkResult, CliError> {
    hoap3::walk::walk(params).map_err(|e| match e {
        // Name the command-line flag, not the field of `GaitParams`.
        hoap3::walk::WalkError::InvalidParameter { name, reason } => {
            let flag = match name {
                "dt" => "period".to_string(),
                "preview_time" => "preview".to_string(),
                "csv_stride" => "stride".to_string(),
                other => other.replace('_', "-"),
            };
            CliError::new(format!("walk: --{flag}: {reason}"))
        }
        other => CliError::new(format!("walk: {other}")),
    })
}

/// Runs the dance generator.
pub fn generate_dance(params: &DanceParams) -> Result<DanceResult, CliError> {
    hoap3::dance::dance(params).map_err(|e| CliError::new(format!("dance: {e}")))
}

/// Writes the walk in `hoap3-floating` coordinates (every `stride`-th sample), atomically.
pub fn write_floating_walk(
    path: &Path,
    result: &WalkResult,
    stride: usize,
) -> Result<usize, CliError> {
    let walk = hoap3::walk::floating_walk(result, stride)
        .map_err(|e| CliError::new(format!("walk: --floating-base: {e}")))?;
    let model = hoap3::models::hoap3_floating()
        .map_err(|e| CliError::new(format!("walk: --floating-base: {e}")))?;
    crate::signal::check()?;
    let mut out = Output::create(path)?;
    let name = out.name();
    walk.to_csv(&model, &mut out)
        .and_then(|()| out.flush())
        .map_err(|e| io_error(&name, "write error", e))?;
    out.commit()?;
    Ok(walk.len())
}

/// Writes a trajectory in the project's CSV format, atomically.
pub fn write_joint_trajectory(path: &Path, trajectory: &JointTrajectory) -> Result<(), CliError> {
    crate::signal::check()?;
    let mut out = Output::create(path)?;
    let name = out.name();
    trajectory
        .to_csv(&mut out)
        .and_then(|()| out.flush())
        .map_err(|e| io_error(&name, "write error", e))?;
    out.commit()
}

/// The walk's ZMP and CoM diagnostics as a trajectory (every `stride`-th sample).
pub fn zmp_trajectory(result: &WalkResult, stride: usize) -> Trajectory {
    let d = &result.diagnostics;
    let t = &result.trajectory.time;
    let columns = [
        "zmp_ref_x",
        "zmp_ref_y",
        "cart_zmp_x",
        "cart_zmp_y",
        "multibody_zmp_x",
        "multibody_zmp_y",
        "com_x",
        "com_y",
        "com_z",
    ];
    let mut traj = Trajectory {
        time: Some(Vec::new()),
        root: Some(Vec::new()),
        contacts: None,
        columns: columns.iter().map(|c| c.to_string()).collect(),
        data: Vec::new(),
    };
    let n = t
        .len()
        .min(d.zmp_reference.len())
        .min(d.cart_zmp.len())
        .min(d.multibody_zmp.len())
        .min(d.com.len())
        .min(d.support.len());
    for k in (0..n).step_by(stride.max(1)) {
        if let Some(time) = &mut traj.time {
            time.push(t[k]);
        }
        if let Some(root) = &mut traj.root {
            root.push(d.support[k].sole_frame().to_string());
        }
        let (r, c, m, g) = (
            d.zmp_reference[k],
            d.cart_zmp[k],
            d.multibody_zmp[k],
            d.com[k],
        );
        traj.data
            .extend_from_slice(&[r.x, r.y, c.x, c.y, m.x, m.y, g.x, g.y, g.z]);
    }
    traj
}

/// Writes a [`Trajectory`] atomically.
pub fn write_trajectory(path: &Path, trajectory: &Trajectory) -> Result<(), CliError> {
    crate::signal::check()?;
    let out = Output::create(path)?;
    let name = out.name();
    let out = write_trajectory_to(out, &name, trajectory)?;
    out.commit()
}

/// Runs the command.
pub fn run(args: &GenerateArgs, global: &Global) -> CliResult {
    match &args.which {
        Which::Walk(w) => {
            let params = w.params()?;
            let result = generate_walk(&params)?;
            crate::signal::check()?;
            if w.floating_base {
                let rows = write_floating_walk(&w.output, &result, w.stride)?;
                if let Some(zmp) = &w.zmp {
                    write_trajectory(zmp, &zmp_trajectory(&result, w.stride))?;
                }
                if !global.quiet {
                    crate::stdio::eprint_line(&format!(
                        "walk: {} samples over {:.3} s; wrote {} rows (every {}) for \
                         hoap3-floating (base pose, velocity, acceleration; 23 joints; contacts)",
                        result.trajectory.len(),
                        result.trajectory.time.last().copied().unwrap_or(0.0),
                        rows,
                        w.stride,
                    ));
                }
                return Ok(0);
            }
            let traj = result.trajectory.decimate(w.stride);
            write_joint_trajectory(&w.output, &traj)?;
            if let Some(zmp) = &w.zmp {
                write_trajectory(zmp, &zmp_trajectory(&result, w.stride))?;
            }
            if !global.quiet {
                crate::stdio::eprint_line(&format!(
                    "walk: {} samples over {:.3} s; wrote {} rows (every {}) of {} joints",
                    result.trajectory.len(),
                    result.trajectory.time.last().copied().unwrap_or(0.0),
                    traj.len(),
                    w.stride,
                    traj.joint_names.len()
                ));
            }
        }
        Which::Dance(d) => {
            let params = d.params()?;
            let result = generate_dance(&params)?;
            write_joint_trajectory(&d.output, &result.trajectory)?;
            if !global.quiet {
                crate::stdio::eprint_line(&format!(
                    "dance: {} rows over {:.3} s of {} joints; largest hand tracking error {:.3e} m",
                    result.trajectory.len(),
                    result.trajectory.time.last().copied().unwrap_or(0.0),
                    result.trajectory.joint_names.len(),
                    result.max_tracking_error
                ));
            }
        }
    }
    Ok(0)
}

#[cfg(test)]
mod tests {
    #[test]
    fn the_shown_preview_weight_is_the_default() {
        assert_eq!(super::PREVIEW_R.parse::<f64>(), Ok(super::gait().preview_r));
    }
}
