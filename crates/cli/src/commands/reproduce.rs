//! `rigidtree reproduce`: the paper on the bundled defaults, through the same code paths as the
//! other commands (generators → CSV → streaming RNEA / CRBA / ABA → CSV → figures).
use super::{Global, ThreadArgs};
use crate::commands::generate::{
    generate_dance, generate_walk, write_joint_trajectory, write_trajectory, zmp_trajectory,
};
use crate::commands::validate;
use crate::error::{CliError, CliResult};
use crate::figure::{self, Figure, Panel, Series, Stroke};
use crate::output;
use crate::pipeline::{self, Job, Op, Report};
use crate::timing::{self, Algo, Plan, States};
use clap::Args;
use hoap3::dance::DanceParams;
use hoap3::models::{LEFT_LEG, RIGHT_ARM, RIGHT_LEG};
use hoap3::walk::{GaitParams, Phase, Side};
use rigidtree_trajectory::{read_trajectory, Trajectory};
use serde::Serialize;
use spatial::batch::ForwardMethod;
use spatial::Model;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// The paper's computation times for the 23-DoF model (ms): RNEA, CRBA, ABA.
pub const PAPER_MS: [(&str, f64); 3] = [("RNEA", 3.31), ("CRBA", 3.76), ("ABA", 5.13)];

/// Reproduces the paper: generates the dance (8 DoF, hoap3-upper) and the walk (23 DoF,
/// hoap3-right with the per-row support-sole root), computes the torques (RNEA) and the
/// accelerations back (CRBA + LᵀDL and ABA), writes the CSVs and the figures (Figs. 4, 8, 9,
/// 10 and the walk's ZMP), prints the validation and timing tables, and writes summary.json
/// and report.md.
#[derive(Args, Debug)]
pub struct ReproduceArgs {
    /// Output directory (created if needed).
    #[arg(
        long,
        short = 'o',
        visible_alias = "out",
        value_name = "DIR",
        default_value = "out"
    )]
    pub output: PathBuf,
    /// Tolerance of the validation (rad/s²).
    #[arg(long, default_value = "1e-8", allow_negative_numbers = true)]
    pub tolerance: f64,
    #[command(flatten)]
    pub threads: ThreadArgs,
    /// Figures as SVG only (no PNG copies).
    #[arg(long)]
    pub svg_only: bool,
    /// Shorter timing rounds (for tests; the timings are less stable).
    #[arg(long, hide = true)]
    pub quick: bool,
}

struct Trajectories {
    name: &'static str,
    model: Model,
    model_name: &'static str,
    input: PathBuf,
    tau: PathBuf,
    crba: PathBuf,
    aba: PathBuf,
    report: Report,
}

fn load(name: &'static str) -> Result<Model, CliError> {
    hoap3::models::builtin(name).map_err(|e| CliError::new(e.to_string()))
}

/// RNEA with the state, CRBA and ABA on its output, and the validation.
fn dynamics(
    name: &'static str,
    model_name: &'static str,
    input: PathBuf,
    dir: &Path,
    quiet: bool,
) -> Result<Trajectories, CliError> {
    let model = load(model_name)?;
    let tau = dir.join(format!("{name}_tau.csv"));
    let crba = dir.join(format!("{name}_qdd_crba.csv"));
    let aba = dir.join(format!("{name}_qdd_aba.csv"));
    fn job<'a>(
        model: &'a Model,
        model_name: &'a str,
        input: &'a Path,
        output: Option<&'a Path>,
        op: Op,
        with_state: bool,
        quiet: bool,
    ) -> Job<'a> {
        Job {
            model,
            model_name,
            input,
            output,
            op,
            strict: false,
            with_state,
            quiet,
            chunk_rows: 0,
        }
    }
    let m = &model;
    let q = quiet;
    pipeline::run(&job(
        m,
        model_name,
        &input,
        Some(&tau),
        Op::Inverse,
        true,
        q,
    ))?;
    let crba_op = Op::Forward(ForwardMethod::Crba);
    pipeline::run(&job(m, model_name, &tau, Some(&crba), crba_op, false, q))?;
    let aba_op = Op::Forward(ForwardMethod::Aba);
    pipeline::run(&job(m, model_name, &tau, Some(&aba), aba_op, false, q))?;
    let report = pipeline::run(&job(m, model_name, &input, None, Op::Validate, false, q))?;
    Ok(Trajectories {
        name,
        model,
        model_name,
        input,
        tau,
        crba,
        aba,
        report,
    })
}

fn col(t: &Trajectory, name: &str) -> Result<Vec<f64>, CliError> {
    t.column(name)
        .ok_or_else(|| CliError::new(format!("internal: column \"{name}\" missing")))
}

fn time(t: &Trajectory) -> Vec<f64> {
    t.time
        .clone()
        .unwrap_or_else(|| (0..t.rows()).map(|k| k as f64).collect())
}

/// A short joint label: `CHEST_R_SFE_joint` → `R_SFE` (the moving link's name part).
fn short_joint(j: &str) -> String {
    let j = j.trim_end_matches("_joint");
    let parts: Vec<&str> = j.split('_').collect();
    if parts.len() >= 2 {
        parts[parts.len() - 2..].join("_")
    } else {
        j.to_string()
    }
}

const ARM_JOINT_NAMES: [&str; 4] = [
    "shoulder pitch (SFE)",
    "shoulder roll (SAA)",
    "upper-arm yaw (SHR)",
    "elbow (EB)",
];
const LEG_JOINT_NAMES: [&str; 6] = [
    "hip yaw (LR)",
    "hip roll (LAA)",
    "hip pitch (LFE)",
    "knee (KN)",
    "ankle pitch (AFE)",
    "ankle roll (AAA)",
];

fn save_figure(
    fig: &Figure,
    dir: &Path,
    stem: &str,
    png: bool,
    files: &mut Vec<String>,
) -> Result<(), CliError> {
    let svg = dir.join(format!("{stem}.svg"));
    figure::save(fig, &svg)?;
    files.push(format!("{stem}.svg"));
    if png {
        figure::save(fig, &dir.join(format!("{stem}.png")))?;
        files.push(format!("{stem}.png"));
    }
    Ok(())
}

/// The file name of a path, for tables.
fn file_name(p: &Path) -> String {
    p.file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_else(|| p.display().to_string())
}

/// The figures.
fn figures(
    dance: &Trajectories,
    walk: &Trajectories,
    walk_zmp: &Trajectory,
    step: (f64, f64),
    dir: &Path,
    png: bool,
    files: &mut Vec<String>,
) -> Result<(), CliError> {
    let d = read_trajectory(&dance.input)?;
    let d_tau = read_trajectory(&dance.tau)?;
    let d_crba = read_trajectory(&dance.crba)?;
    let d_aba = read_trajectory(&dance.aba)?;
    let t = time(&d);

    // Fig. 4: the dance's joint trajectories (right arm).
    let mut panels = Vec::new();
    for (k, j) in RIGHT_ARM.iter().enumerate() {
        let q = col(&d, &format!("q:{j}"))?;
        let qd = col(&d, &format!("qd:{j}"))?;
        panels.push(Panel {
            title: format!("{} — {j}", ARM_JOINT_NAMES[k]),
            x_label: "time (s)".into(),
            y_label: "rad, rad/s".into(),
            series: vec![
                Series::new("q (rad)", t.clone(), q).color(0),
                Series::new("qd (rad/s)", t.clone(), qd)
                    .color(1)
                    .stroke(Stroke::Dashed),
            ],
        });
    }
    let mut fig = Figure::new(
        "Fig. 4 — dance: right-arm joint positions and velocities",
        panels,
    );
    fig.columns = 2;
    save_figure(&fig, dir, "fig4_dance_right_arm_q", png, files)?;

    // Fig. 8: the dance's right-arm torques (RNEA).
    let tt = time(&d_tau);
    let mut panels = Vec::new();
    for (k, j) in RIGHT_ARM.iter().enumerate() {
        panels.push(Panel {
            title: format!("{} — {j}", ARM_JOINT_NAMES[k]),
            x_label: "time (s)".into(),
            y_label: "torque (N·m)".into(),
            series: vec![
                Series::new("τ (RNEA)", tt.clone(), col(&d_tau, &format!("tau:{j}"))?).color(k),
            ],
        });
    }
    let mut fig = Figure::new(
        "Fig. 8 — dance: right-arm joint torques (RNEA, hoap3-upper)",
        panels,
    );
    fig.columns = 2;
    save_figure(&fig, dir, "fig8_dance_right_arm_torques", png, files)?;

    // Fig. 9: desired vs CRBA vs ABA accelerations (right arm).
    let tc = time(&d_crba);
    let ta = time(&d_aba);
    let mut panels = Vec::new();
    for (k, j) in RIGHT_ARM.iter().enumerate() {
        let name = format!("qdd:{j}");
        panels.push(Panel {
            title: format!("{} — {j}", ARM_JOINT_NAMES[k]),
            x_label: "time (s)".into(),
            y_label: "acceleration (rad/s²)".into(),
            series: vec![
                Series::new("desired qdd", t.clone(), col(&d, &name)?)
                    .color(7)
                    .stroke(Stroke::Wide),
                Series::new("CRBA", tc.clone(), col(&d_crba, &name)?).color(0),
                Series::new("ABA", ta.clone(), col(&d_aba, &name)?)
                    .color(3)
                    .stroke(Stroke::Dashed),
            ],
        });
    }
    let mut fig = Figure::new(
        "Fig. 9 — dance: desired vs CRBA vs ABA accelerations from the RNEA torques (right arm)",
        panels,
    );
    fig.columns = 2;
    save_figure(&fig, dir, "fig9_dance_right_arm_accelerations", png, files)?;

    // Fig. 10: support vs floating leg torques during one step.
    let w_tau = read_trajectory(&walk.tau)?;
    let wt = time(&w_tau);
    let keep: Vec<bool> = wt.iter().map(|&x| x >= step.0 && x <= step.1).collect();
    let window = |v: Vec<f64>| -> Vec<f64> {
        v.into_iter()
            .zip(&keep)
            .filter(|(_, &k)| k)
            .map(|(x, _)| x)
            .collect()
    };
    let tw = window(wt.clone());
    let mut panels = Vec::new();
    for k in 0..6 {
        let (r, l) = (RIGHT_LEG[k], LEFT_LEG[k]);
        panels.push(Panel {
            title: LEG_JOINT_NAMES[k].to_string(),
            x_label: "time (s)".into(),
            y_label: "torque (N·m)".into(),
            series: vec![
                Series::new(
                    format!("supporting (right) {}", short_joint(r)),
                    tw.clone(),
                    window(col(&w_tau, &format!("tau:{r}"))?),
                )
                .color(0),
                Series::new(
                    format!("floating (left) {}", short_joint(l)),
                    tw.clone(),
                    window(col(&w_tau, &format!("tau:{l}"))?),
                )
                .color(1)
                .stroke(Stroke::Dashed),
            ],
        });
    }
    let mut fig = Figure::new(
        format!(
            "Fig. 10 — walk: supporting vs floating leg torques during one step ({:.2}–{:.2} s, hoap3-right)",
            step.0, step.1
        ),
        panels,
    );
    fig.columns = 2;
    fig.row_height = 340;
    save_figure(&fig, dir, "fig10_walk_step_leg_torques", png, files)?;

    // The walk's ZMP: reference, cart-table and multibody.
    let tz = time(walk_zmp);
    let mut panels = Vec::new();
    for axis in ["x", "y"] {
        panels.push(Panel {
            title: format!("ZMP {axis} (world, ground plane)"),
            x_label: "time (s)".into(),
            y_label: format!("{axis} (m)"),
            series: vec![
                Series::new(
                    "reference",
                    tz.clone(),
                    col(walk_zmp, &format!("zmp_ref_{axis}"))?,
                )
                .color(7)
                .stroke(Stroke::Wide),
                Series::new(
                    "cart-table (preview control)",
                    tz.clone(),
                    col(walk_zmp, &format!("cart_zmp_{axis}"))?,
                )
                .color(0),
                Series::new(
                    "multibody (RNEA support wrench)",
                    tz.clone(),
                    col(walk_zmp, &format!("multibody_zmp_{axis}"))?,
                )
                .color(3)
                .stroke(Stroke::Dashed),
            ],
        });
    }
    let fig = Figure::new(
        "Walk — zero-moment point: cart-table reference vs multibody",
        panels,
    );
    save_figure(&fig, dir, "walk_zmp", png, files)?;
    Ok(())
}

/// Beyond the paper: the vertical ground reaction force of each sole over the walk, from
/// `hoap3::contacts` (single support: the stance sole carries the total support wrench; double
/// support: the QP split, default parameters), at the rows of `walk.csv`. Returns the largest
/// |f_z,right + f_z,left − m g| (N) for the report.
fn ground_reaction_figure(
    walk: &WalkRun,
    dir: &Path,
    png: bool,
    files: &mut Vec<String>,
) -> Result<f64, CliError> {
    use hoap3::contacts::{distribute_trajectory, ContactParams, Contacts};
    let stride = walk.params.csv_stride;
    let rows = walk.result.trajectory.decimate(stride);
    let contacts: Vec<Contacts> = (0..rows.len())
        .map(|r| Contacts::from(walk.result.diagnostics.phase[r * stride]))
        .collect();
    let (right, left) = (load("hoap3-right")?, load("hoap3-left")?);
    let dist = distribute_trajectory([&right, &left], &rows, &contacts, &ContactParams::default())
        .map_err(|e| CliError::new(format!("walk contact wrenches: {e}")))?;
    let fz = |s: usize| -> Vec<f64> {
        dist.iter()
            .map(|d| d.distribution.normal_force(s))
            .collect()
    };
    let (fr, fl) = (fz(0), fz(1));
    let mg = right.total_mass() * 9.81;
    let total: Vec<f64> = fr.iter().zip(&fl).map(|(a, b)| a + b).collect();
    let gap = total.iter().fold(0.0f64, |m, v| m.max((v - mg).abs()));
    let t = rows.time.clone();
    let panel = Panel {
        title: "vertical ground reaction force (sole frames)".into(),
        x_label: "time (s)".into(),
        y_label: "f_z (N)".into(),
        series: vec![
            Series::new("right sole", t.clone(), fr).color(0),
            Series::new("left sole", t.clone(), fl).color(1),
            Series::new("sum", t.clone(), total)
                .color(7)
                .stroke(Stroke::Dashed),
        ],
    };
    let fig = Figure::new(
        "Beyond the paper — walk: vertical ground reaction force of each foot (QP split in double support)",
        vec![panel],
    );
    save_figure(&fig, dir, "walk_ground_reaction_forces", png, files)?;
    Ok(gap)
}

/// The numbers of the "beyond the paper" comparison for `report.md`.
struct Beyond {
    /// Per joint (floating model order): name, peak |τ| in single support, in double support
    /// (contact model), and in double support by the paper's method (N·m).
    peaks: Vec<(String, f64, f64, f64)>,
    /// Largest |τ_contact − τ_paper| over the walk: (N·m, joint, time).
    gap: (f64, String, f64),
    /// The double support of the torque figure (s).
    window: (f64, f64),
    /// Largest |global CoP − multibody ZMP| (m).
    zmp: f64,
}

/// Beyond the paper: the walk in floating-base coordinates (`hoap3::walk::floating_walk`, exact
/// rates) with the contact model (`hoap3::contacts::distribute_floating_trajectory`: the QP split
/// in double support), against the paper's method (the RNEA of the model welded at the `root`
/// sole, `hoap3-right` / `hoap3-left`, on the rows of `walk.csv`). Figures: the centres of
/// pressure (top view of the footprints with the CoP paths and the ZMP; and within each sole),
/// and the leg torques through one double support by both methods.
fn beyond_the_paper(
    walk: &WalkRun,
    dir: &Path,
    png: bool,
    files: &mut Vec<String>,
) -> Result<Beyond, CliError> {
    use hoap3::contacts::distribute_floating_trajectory;
    use hoap3::walk::{floating_walk, SOLE_HALF_EXTENTS};
    let stride = walk.params.csv_stride;
    let result = &walk.result;
    let fail = |e: String| CliError::new(format!("walk contact model: {e}"));
    let fw = floating_walk(result, stride).map_err(|e| fail(e.to_string()))?;
    let fl = load("hoap3-floating")?;
    let dist = distribute_floating_trajectory(
        &fl,
        &fw.time,
        &fw.q,
        &fw.v,
        &fw.qdd,
        &fw.contacts,
        &hoap3::contacts::ContactParams::default(),
    )
    .map_err(|e| fail(e.to_string()))?;
    // The paper's method on the same rows.
    let rows = result.trajectory.decimate(stride);
    let fixed = [load("hoap3-right")?, load("hoap3-left")?];
    let mut data = [spatial::Data::new(&fixed[0]), spatial::Data::new(&fixed[1])];
    let names: Vec<String> = fl.joint_names().map(String::from).collect();
    let cols: [Vec<usize>; 2] = [0, 1].map(|s| {
        fixed[s]
            .joint_names()
            .map(|n| rows.joint_index(n).unwrap_or(0))
            .collect()
    });
    // paper[r][i]: torque of floating joint i by the paper's method.
    let mut paper = Vec::with_capacity(rows.len());
    for r in 0..rows.len() {
        let s = match rows.root.as_ref().map(|x| x[r].as_str()) {
            Some("L_FOOT") => 1,
            _ => 0,
        };
        let pick = |v: &Vec<f64>| cols[s].iter().map(|&c| v[c]).collect::<Vec<f64>>();
        let tau = spatial::rnea(
            &fixed[s],
            &mut data[s],
            &pick(&rows.q[r]),
            &pick(&rows.qd[r]),
            &pick(&rows.qdd[r]),
            None,
        );
        let by_name: Vec<f64> = names
            .iter()
            .map(|n| fixed[s].joint_index(n).map_or(0.0, |j| tau[j]))
            .collect();
        paper.push(by_name);
    }
    // Peaks and the largest gap.
    let both = |r: usize| fw.contacts[r] == hoap3::contacts::Contacts::Both;
    let mut peaks: Vec<(String, f64, f64, f64)> =
        names.iter().map(|n| (n.clone(), 0.0, 0.0, 0.0)).collect();
    let mut gap = (0.0f64, String::new(), 0.0);
    for (r, d) in dist.iter().enumerate() {
        for (i, &t) in d.joint_torques().iter().enumerate() {
            let p = &mut peaks[i];
            if both(r) {
                p.2 = p.2.max(t.abs());
                p.3 = p.3.max(paper[r][i].abs());
            } else {
                p.1 = p.1.max(t.abs());
            }
            let g = (t - paper[r][i]).abs();
            if g > gap.0 {
                gap = (g, names[i].clone(), fw.time[r]);
            }
        }
    }
    let mut zmp = 0.0f64;
    for (r, d) in dist.iter().enumerate() {
        if let Some(c) = d.centre_of_pressure_world(0.0) {
            zmp = zmp.max((c - result.diagnostics.multibody_zmp[r * stride]).norm());
        }
    }

    // Figure: centres of pressure.
    let [a, b] = SOLE_HALF_EXTENTS;
    let outline = |centres: &[nalgebra::Vector3<f64>]| -> (Vec<f64>, Vec<f64>) {
        let (mut x, mut y) = (Vec::new(), Vec::new());
        for c in centres {
            for (dx, dy) in [(-a, b), (a, b), (a, -b), (-a, -b), (-a, b)] {
                x.push(c.x + dx);
                y.push(c.y + dy);
            }
        }
        (x, y)
    };
    let plan = &result.plan;
    let mut holds: [Vec<nalgebra::Vector3<f64>>; 2] =
        [vec![plan.initial[0]], vec![plan.initial[1]]];
    for sw in &plan.swings {
        holds[sw.foot.index()].push(sw.to);
    }
    let threshold = 0.05 * fl.total_mass() * 9.81; // CoPs of soles carrying > 5 % of the weight
    let mut world = [(Vec::new(), Vec::new()), (Vec::new(), Vec::new())];
    let mut local = [(Vec::new(), Vec::new()), (Vec::new(), Vec::new())];
    for d in &dist {
        for s in 0..2 {
            if d.normal_force(s) > threshold {
                if let Some([cx, cy]) = d.centre_of_pressure(s) {
                    let p = d.sole_poses[s].transform_point(&nalgebra::Vector3::new(cx, cy, 0.0));
                    world[s].0.push(p.x);
                    world[s].1.push(p.y);
                    local[s].0.push(cx * 1e3);
                    local[s].1.push(cy * 1e3);
                }
            }
        }
    }
    let zx: Vec<f64> = (0..fw.len())
        .map(|r| result.diagnostics.multibody_zmp[r * stride].x)
        .collect();
    let zy: Vec<f64> = (0..fw.len())
        .map(|r| result.diagnostics.multibody_zmp[r * stride].y)
        .collect();
    let (rx, ry) = outline(&holds[0]);
    let (lx, ly) = outline(&holds[1]);
    let [(wrx, wry), (wlx, wly)] = world;
    let [(crx, cry), (clx, cly)] = local;
    let sole = outline(&[nalgebra::Vector3::zeros()]);
    let top = Panel {
        title: "top view: footprints (91 × 71 mm), CoP of each sole (> 5 % of the weight), multibody ZMP".into(),
        x_label: "x forward (m)".into(),
        y_label: "y left (m)".into(),
        series: vec![
            Series::new("right footprints", rx, ry).color(0).stroke(Stroke::Wide),
            Series::new("left footprints", lx, ly).color(1).stroke(Stroke::Wide),
            Series::new("right sole CoP", wrx, wry).color(0),
            Series::new("left sole CoP", wlx, wly).color(1),
            Series::new("ZMP (global CoP)", zx, zy).color(3).stroke(Stroke::Dashed),
        ],
    };
    let within = Panel {
        title: "within the soles (sole frames)".into(),
        x_label: "x forward (mm)".into(),
        y_label: "y left (mm)".into(),
        series: vec![
            Series::new(
                "sole edge",
                sole.0.iter().map(|v| v * 1e3).collect(),
                sole.1.iter().map(|v| v * 1e3).collect(),
            )
            .color(7)
            .stroke(Stroke::Wide),
            Series::new("right sole CoP", crx, cry).color(0),
            Series::new("left sole CoP", clx, cly)
                .color(1)
                .stroke(Stroke::Dashed),
        ],
    };
    let mut fig = Figure::new(
        "Beyond the paper — walk: centres of pressure of the soles (contact model, QP split in double support)",
        vec![top, within],
    );
    fig.columns = 1;
    fig.row_height = 380;
    save_figure(&fig, dir, "walk_centres_of_pressure", png, files)?;

    // Figure: leg torques through the first double support between two swings.
    let dt = plan.dt;
    let window = match (plan.swings.first(), plan.swings.get(1)) {
        (Some(s0), Some(s1)) => (s0.touch_down as f64 * dt, s1.lift_off as f64 * dt),
        _ => (0.0, fw.time.last().copied().unwrap_or(1.0)),
    };
    let (t0, t1) = (window.0 - 0.1, window.1 + 0.1);
    let keep: Vec<usize> = (0..fw.len())
        .filter(|&r| fw.time[r] >= t0 && fw.time[r] <= t1)
        .collect();
    let tw: Vec<f64> = keep.iter().map(|&r| fw.time[r]).collect();
    let mut panels = Vec::new();
    for k in 0..6 {
        for leg in [RIGHT_LEG, LEFT_LEG] {
            let i = fl
                .joint_index(leg[k])
                .ok_or_else(|| fail(format!("no joint {}", leg[k])))?;
            let contact: Vec<f64> = keep.iter().map(|&r| dist[r].joint_torques()[i]).collect();
            let by_paper: Vec<f64> = keep.iter().map(|&r| paper[r][i]).collect();
            let g = contact
                .iter()
                .zip(&by_paper)
                .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
            panels.push(Panel {
                title: format!(
                    "{} {} (largest gap {g:.2} N·m)",
                    if leg == RIGHT_LEG { "right" } else { "left" },
                    LEG_JOINT_NAMES[k]
                ),
                x_label: "time (s)".into(),
                y_label: "torque (N·m)".into(),
                series: vec![
                    Series::new(
                        "paper's method (welded at the root sole)",
                        tw.clone(),
                        by_paper,
                    )
                    .color(7)
                    .stroke(Stroke::Wide),
                    Series::new("contact model (both soles, QP)", tw.clone(), contact).color(0),
                ],
            });
        }
    }
    let mut fig = Figure::new(
        format!(
            "Beyond the paper — walk: leg torques through a double support ({:.2}–{:.2} s), paper's method vs contact model",
            window.0, window.1
        ),
        panels,
    );
    fig.columns = 2;
    fig.row_height = 300;
    save_figure(&fig, dir, "walk_double_support_leg_torques", png, files)?;
    Ok(Beyond {
        peaks,
        gap,
        window,
        zmp,
    })
}

/// Timing results: (model, dof, algorithm, µs per call, ns per sample in batch).
type Timings = Vec<(&'static str, usize, Algo, f64, f64)>;

fn timings(quick: bool) -> Result<Timings, CliError> {
    let plan = if quick {
        Plan {
            rounds: 3,
            round_time: Duration::from_millis(5),
            batch_rounds: 1,
        }
    } else {
        Plan {
            rounds: 7,
            round_time: Duration::from_millis(20),
            batch_rounds: 5,
        }
    };
    let mut out = Vec::new();
    for name in ["hoap3-upper", "hoap3-right"] {
        let model = load(name)?;
        let single = States::random(&model, 256, 1);
        let batch = States::random(&model, if quick { 512 } else { 4096 }, 2);
        for a in Algo::ALL {
            let us = timing::single_call_ns(&model, &single, a, &plan)? / 1e3;
            let ns = timing::batch_ns(&model, &batch, a, &plan)?;
            out.push((name, model.dof(), a, us, ns));
        }
    }
    Ok(out)
}

fn timing_table(t: &Timings) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:<12} {:>4}  {:<9} {:>12}  {:>16}  {:>14}",
        "model", "DoF", "algorithm", "µs per call", "ns/sample batch", "paper (23 DoF)"
    );
    for (m, dof, a, us, ns) in t {
        let paper = if *dof == 23 {
            match a {
                Algo::Rnea => "3.31 ms",
                Algo::FdCrba => "3.76 ms",
                Algo::Aba => "5.13 ms",
                _ => "",
            }
        } else {
            ""
        };
        let _ = writeln!(
            s,
            "{:<12} {:>4}  {:<9} {:>12.2}  {:>16.1}  {:>14}",
            m,
            dof,
            a.name(),
            us,
            ns,
            paper
        );
    }
    s
}

/// The first single-support phase with the right foot supporting: its time window (s).
fn step_window(result: &hoap3::walk::WalkResult) -> (f64, f64) {
    let plan = &result.plan;
    let dt = plan.dt;
    for s in &plan.swings {
        if s.support == Side::Right {
            return (s.lift_off as f64 * dt, s.touch_down as f64 * dt);
        }
    }
    let t = &result.trajectory.time;
    (0.0, t.last().copied().unwrap_or(1.0))
}

/// Largest |cart-table − multibody| ZMP distance (m) in single support and overall.
fn zmp_gap(result: &hoap3::walk::WalkResult) -> (f64, f64) {
    let d = &result.diagnostics;
    let (mut single, mut all) = (0.0f64, 0.0f64);
    for k in 0..d
        .cart_zmp
        .len()
        .min(d.multibody_zmp.len())
        .min(d.phase.len())
    {
        let g = (d.cart_zmp[k] - d.multibody_zmp[k]).xy().norm();
        all = all.max(g);
        if matches!(d.phase[k], Phase::SingleSupport(_)) {
            single = single.max(g);
        }
    }
    (single, all)
}

/// Whether `bytes` equal the committed file `data/<name>` of the source tree (if present).
fn matches_committed(name: &str, path: &Path) -> Option<bool> {
    let committed = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../data")
        .join(name);
    let a = std::fs::read(committed).ok()?;
    let b = std::fs::read(path).ok()?;
    Some(a == b)
}

/// `summary.json`.
#[derive(Serialize, Debug)]
struct Summary<'a> {
    tolerance: f64,
    pass: bool,
    seconds: f64,
    dance: DanceSummary,
    walk: WalkSummary,
    validation: [ValidationSummary; 2],
    timing: Vec<TimingSummary>,
    paper_ms_23dof: PaperMs,
    files: &'a [String],
}

/// The dance in `summary.json`.
#[derive(Serialize, Debug)]
struct DanceSummary {
    rows: u64,
    duration_s: f64,
    rate_hz: f64,
    generation_s: f64,
    max_tracking_error_m: f64,
    min_singular_value_m: f64,
    matches_data_dance_csv: Option<bool>,
}

/// The walk in `summary.json`.
#[derive(Serialize, Debug)]
struct WalkSummary {
    rows: u64,
    samples_generated: usize,
    duration_s: f64,
    csv_stride: usize,
    generation_s: f64,
    roots: Vec<validate::RootRows>,
    fig10_step_s: [f64; 2],
    zmp_gap_single_support_m: f64,
    zmp_gap_overall_m: f64,
    matches_data_walk_csv: Option<bool>,
}

/// One trajectory's validation in `summary.json`.
#[derive(Serialize, Debug)]
struct ValidationSummary {
    trajectory: &'static str,
    model: &'static str,
    dof: usize,
    pass: bool,
    #[serde(flatten)]
    stats: validate::Stats,
}

/// One timing in `summary.json`.
#[derive(Serialize, Debug)]
struct TimingSummary {
    model: &'static str,
    dof: usize,
    algorithm: &'static str,
    us_per_call: f64,
    ns_per_sample_batch: f64,
}

/// The paper's times in `summary.json` (ms).
#[derive(Serialize, Debug)]
struct PaperMs {
    rnea: f64,
    crba: f64,
    aba: f64,
}

/// The dance: generated, written, and through the dynamics.
struct DanceRun {
    result: hoap3::dance::DanceResult,
    params: DanceParams,
    generation_s: f64,
    dynamics: Trajectories,
}

/// The walk: generated, written (with its ZMP), and through the dynamics.
struct WalkRun {
    result: hoap3::walk::WalkResult,
    params: GaitParams,
    generation_s: f64,
    zmp: Trajectory,
    dynamics: Trajectories,
}

/// Everything the tables, `summary.json` and `report.md` are made of.
struct Outcome {
    dance: DanceRun,
    walk: WalkRun,
    times: Timings,
    step: (f64, f64),
    zmp_gap: (f64, f64),
    /// Largest |f_z,right + f_z,left − m g| over the walk (N).
    grf_gap: f64,
    /// The contact model against the paper's method.
    beyond: Beyond,
    files: Vec<String>,
    tolerance: f64,
    pass: bool,
    seconds: f64,
}

/// Messages on stderr (unless `--quiet`).
fn say(global: &Global, s: &str) {
    if !global.quiet {
        crate::stdio::eprint_line(&format!("reproduce: {s}"));
    }
}

/// The dance (8 DoF): generated, `dance.csv`, then RNEA, CRBA, ABA and the validation.
fn run_dance(dir: &Path, global: &Global) -> Result<DanceRun, CliError> {
    say(global, "dance (hoap3-upper, 8 DoF): generating");
    let t0 = Instant::now();
    let params = DanceParams::default();
    let result = generate_dance(&params)?;
    let generation_s = t0.elapsed().as_secs_f64();
    let csv = dir.join("dance.csv");
    write_joint_trajectory(&csv, &result.trajectory)?;
    say(global, "dance: RNEA, CRBA, ABA");
    let dynamics = dynamics("dance", "hoap3-upper", csv, dir, global.quiet)?;
    Ok(DanceRun {
        result,
        params,
        generation_s,
        dynamics,
    })
}

/// The walk (23 DoF, support-sole root per row): generated, `walk.csv` and `walk_zmp.csv`,
/// then RNEA, CRBA, ABA and the validation.
fn run_walk(dir: &Path, global: &Global) -> Result<WalkRun, CliError> {
    say(
        global,
        "walk (hoap3-right, 23 DoF, root column): generating",
    );
    let t0 = Instant::now();
    let params = GaitParams::default();
    let result = generate_walk(&params)?;
    let generation_s = t0.elapsed().as_secs_f64();
    let csv = dir.join("walk.csv");
    write_joint_trajectory(&csv, &result.trajectory.decimate(params.csv_stride))?;
    let zmp = zmp_trajectory(&result, params.csv_stride);
    write_trajectory(&dir.join("walk_zmp.csv"), &zmp)?;
    say(global, "walk: RNEA, CRBA, ABA");
    let dynamics = dynamics("walk", "hoap3-right", csv, dir, global.quiet)?;
    Ok(WalkRun {
        result,
        params,
        generation_s,
        zmp,
        dynamics,
    })
}

/// The validation tables and verdicts of both trajectories.
fn validation_tables(o: &Outcome) -> String {
    let mut s = String::new();
    for t in [&o.dance.dynamics, &o.walk.dynamics] {
        s.push_str(&validate::table(
            &file_name(&t.input),
            t.model_name,
            t.model.dof(),
            &t.report,
        ));
        s.push_str(&validate::verdict(&t.report, o.tolerance));
        s.push_str("\n\n");
    }
    s
}

/// What the command prints: validation, timing and the ZMP gap.
fn tables(o: &Outcome) -> String {
    let mut text = validation_tables(o);
    text.push_str("Computation time (median of repeated timing; one thread per call):\n");
    text.push_str(&timing_table(&o.times));
    let _ = writeln!(
        text,
        "\nWalk ZMP: largest |cart-table − multibody| = {:.1} mm in single support, {:.1} mm overall",
        o.zmp_gap.0 * 1e3,
        o.zmp_gap.1 * 1e3
    );
    text
}

/// `summary.json`.
fn summary(o: &Outcome) -> Summary<'_> {
    let (dance, walk) = (&o.dance, &o.walk);
    let validation = |t: &Trajectories| ValidationSummary {
        trajectory: t.name,
        model: t.model_name,
        dof: t.model.dof(),
        pass: validate::passes(&t.report, o.tolerance),
        stats: validate::Stats::of(&t.report),
    };
    Summary {
        tolerance: o.tolerance,
        pass: o.pass,
        seconds: o.seconds,
        dance: DanceSummary {
            rows: dance.dynamics.report.rows,
            duration_s: dance.result.trajectory.time.last().copied().unwrap_or(0.0),
            rate_hz: dance.params.rate_hz,
            generation_s: dance.generation_s,
            max_tracking_error_m: dance.result.max_tracking_error,
            min_singular_value_m: dance.result.min_singular_value,
            matches_data_dance_csv: matches_committed("dance.csv", &dance.dynamics.input),
        },
        walk: WalkSummary {
            rows: walk.dynamics.report.rows,
            samples_generated: walk.result.trajectory.len(),
            duration_s: walk.result.trajectory.time.last().copied().unwrap_or(0.0),
            csv_stride: walk.params.csv_stride,
            generation_s: walk.generation_s,
            roots: validate::RootRows::of(&walk.dynamics.report.roots),
            fig10_step_s: [o.step.0, o.step.1],
            zmp_gap_single_support_m: o.zmp_gap.0,
            zmp_gap_overall_m: o.zmp_gap.1,
            matches_data_walk_csv: matches_committed("walk.csv", &walk.dynamics.input),
        },
        validation: [validation(&dance.dynamics), validation(&walk.dynamics)],
        timing: o
            .times
            .iter()
            .map(|&(model, dof, a, us, ns)| TimingSummary {
                model,
                dof,
                algorithm: a.name(),
                us_per_call: us,
                ns_per_sample_batch: ns,
            })
            .collect(),
        paper_ms_23dof: PaperMs {
            rnea: PAPER_MS[0].1,
            crba: PAPER_MS[1].1,
            aba: PAPER_MS[2].1,
        },
        files: &o.files,
    }
}

/// `report.md`.
fn report_md(o: &Outcome) -> String {
    let (dance, walk) = (&o.dance, &o.walk);
    let same = |name: &str, path: &Path| match matches_committed(name, path) {
        Some(true) => format!("; identical to `data/{name}`"),
        Some(false) => format!("; differs from `data/{name}`"),
        None => String::new(),
    };
    let mut md = String::new();
    let _ = writeln!(md, "# rigidtree reproduce\n");
    let _ = writeln!(
        md,
        "González-Fierro et al., *Dynamic modelling of humanoid robots using spatial algebra*, on the \
         bundled HOAP-3 defaults. {} in {:.1} s.\n",
        if o.pass { "All checks passed" } else { "**Validation failed**" },
        o.seconds
    );
    let _ = writeln!(md, "## Trajectories\n");
    let _ = writeln!(
        md,
        "- dance: {} rows at {} Hz ({:.2} s) on `hoap3-upper` (8 DoF); largest hand tracking error {:.2e} m{}",
        dance.dynamics.report.rows,
        dance.params.rate_hz,
        dance.result.trajectory.time.last().copied().unwrap_or(0.0),
        dance.result.max_tracking_error,
        same("dance.csv", &dance.dynamics.input)
    );
    let roots: Vec<String> = walk
        .dynamics
        .report
        .roots
        .iter()
        .map(|(r, n)| format!("{r} {n} rows"))
        .collect();
    let _ = writeln!(
        md,
        "- walk: {} rows (every {}th of {} samples at 1 kHz, {:.2} s) on `hoap3-right` (23 DoF) with the per-row support root ({}){}\n",
        walk.dynamics.report.rows,
        walk.params.csv_stride,
        walk.result.trajectory.len(),
        walk.result.trajectory.time.last().copied().unwrap_or(0.0),
        roots.join(", "),
        same("walk.csv", &walk.dynamics.input)
    );
    let _ = writeln!(
        md,
        "## Validation (Fig. 9 check)\n\n```text\n{}```\n",
        validation_tables(o)
    );
    let _ = writeln!(
        md,
        "## Computation time\n\nMedian of repeated timing, one thread per call; batch = `spatial::batch` on all threads. \
         The paper's times (23 DoF, its implementation and machine): RNEA {} ms, CRBA {} ms, ABA {} ms \
         (its CRBA time is for forward dynamics, compared here with `fd-crba`; `crba` is the mass matrix alone).\n\n```text\n{}```\n",
        PAPER_MS[0].1, PAPER_MS[1].1, PAPER_MS[2].1,
        timing_table(&o.times)
    );
    let _ = writeln!(
        md,
        "## Walk ZMP\n\nLargest distance between the cart-table ZMP and the multibody ZMP: {:.1} mm in single support, {:.1} mm overall.\n",
        o.zmp_gap.0 * 1e3,
        o.zmp_gap.1 * 1e3
    );
    let _ = writeln!(
        md,
        "## Beyond the paper: ground reaction forces\n\nThe soles' wrenches of every walk row \
         (`hoap3::contacts`: the stance sole carries the total support wrench in single support; in \
         double support a QP splits it, μ = 0.7, inner pyramid, CoP inside the 91 × 71 mm soles; \
         docs/CONTACTS.md). Largest |f_z,right + f_z,left − m g|: {:.2e} N (the CoM height is \
         constant).\n",
        o.grf_gap
    );
    let bp = &o.beyond;
    let _ = writeln!(
        md,
        "## Beyond the paper: the contact model against the paper's method\n\nThe walk in \
         `hoap3-floating` coordinates (`rigidtree generate walk --floating-base`, \
         `data/walk_floating.csv`: the WAIST pose and the exact rates of the generator's \
         kinematics) with the sole wrenches of the contact model (`hoap3::contacts::distribute_floating`: \
         the QP split with load-transfer weights in double support), against the paper's method \
         (the RNEA of the model welded at the `root` sole, which carries the whole robot). Global \
         CoP − the generator's multibody ZMP (from `walk.csv`'s spline rates): {:.1e} m. Largest gap between the two methods: **{:.2} N·m** \
         ({}, t = {:.3} s). Peak |τ| per joint (N·m):\n",
        bp.zmp, bp.gap.0, bp.gap.1, bp.gap.2
    );
    let _ = writeln!(
        md,
        "| joint | single support | double support (contact model) | double support (paper's method) |\n|---|---|---|---|"
    );
    for (n, ss, ds, dp) in &bp.peaks {
        let _ = writeln!(md, "| `{n}` | {ss:.3} | {ds:.3} | {dp:.3} |");
    }
    let _ = writeln!(
        md,
        "\nThe torque figure shows the double support {:.2}–{:.2} s (± 0.1 s).\n",
        bp.window.0, bp.window.1
    );
    let _ = writeln!(md, "## Figures\n");
    for (f, what) in [
        (
            "fig4_dance_right_arm_q.svg",
            "Fig. 4: dance, right-arm joint positions and velocities",
        ),
        (
            "fig8_dance_right_arm_torques.svg",
            "Fig. 8: dance, right-arm torques (RNEA)",
        ),
        (
            "fig9_dance_right_arm_accelerations.svg",
            "Fig. 9: desired vs CRBA vs ABA accelerations",
        ),
        (
            "fig10_walk_step_leg_torques.svg",
            "Fig. 10: supporting vs floating leg torques during one step",
        ),
        ("walk_zmp.svg", "Walk ZMP: reference, cart-table, multibody"),
        (
            "walk_ground_reaction_forces.svg",
            "Beyond the paper: vertical ground reaction force of each foot (hoap3::contacts)",
        ),
        (
            "walk_centres_of_pressure.svg",
            "Beyond the paper: centres of pressure of the soles (top view, and within each sole) and the ZMP",
        ),
        (
            "walk_double_support_leg_torques.svg",
            "Beyond the paper: leg torques through a double support, paper's method vs contact model",
        ),
    ] {
        let _ = writeln!(md, "- {what}: [{f}]({f})");
    }
    let _ = writeln!(md, "\n## Files\n");
    for f in &o.files {
        let _ = writeln!(md, "- `{f}`");
    }
    md
}

/// Runs the command.
pub fn run(args: &ReproduceArgs, global: &Global) -> CliResult {
    let started = Instant::now();
    args.threads.apply()?;
    if args.tolerance.is_nan() || args.tolerance < 0.0 {
        return Err(CliError::new("--tolerance must be a number >= 0"));
    }
    let dir = &args.output;
    std::fs::create_dir_all(dir)
        .map_err(|e| CliError::new(format!("{}: cannot create directory: {e}", dir.display())))?;

    // The trajectories and their dynamics.
    let dance = run_dance(dir, global)?;
    let walk = run_walk(dir, global)?;
    let mut files: Vec<String> = Vec::new();
    for t in [&dance.dynamics, &walk.dynamics] {
        for p in [&t.input, &t.tau, &t.crba, &t.aba] {
            files.push(file_name(p));
        }
    }
    files.push("walk_zmp.csv".into());

    // Figures and timing.
    say(global, "figures");
    let step = step_window(&walk.result);
    figures(
        &dance.dynamics,
        &walk.dynamics,
        &walk.zmp,
        step,
        dir,
        !args.svg_only,
        &mut files,
    )?;
    let grf_gap = ground_reaction_figure(&walk, dir, !args.svg_only, &mut files)?;
    let beyond = beyond_the_paper(&walk, dir, !args.svg_only, &mut files)?;
    // The 3D pages of the walk and the dance (`rigidtree animate`).
    super::animate::reproduce_pages(dir, &mut files, global.quiet)?;
    say(global, "timing");
    let times = timings(args.quick)?;
    crate::signal::check()?;

    // The tables on stdout, then summary.json and report.md.
    let pass = validate::passes(&dance.dynamics.report, args.tolerance)
        && validate::passes(&walk.dynamics.report, args.tolerance);
    let zmp_gap = zmp_gap(&walk.result);
    let outcome = Outcome {
        dance,
        walk,
        times,
        step,
        zmp_gap,
        grf_gap,
        beyond,
        files,
        tolerance: args.tolerance,
        pass,
        seconds: started.elapsed().as_secs_f64(),
    };
    crate::stdio::print(&tables(&outcome))?;
    let json = validate::json_text(&summary(&outcome));
    output::write_file(dir.join("summary.json"), json.as_bytes())?;
    output::write_file(dir.join("report.md"), report_md(&outcome).as_bytes())?;
    say(
        global,
        &format!(
            "wrote {} files, summary.json and report.md to {} in {:.1} s",
            outcome.files.len(),
            dir.display(),
            outcome.seconds
        ),
    );
    Ok(if pass { 0 } else { crate::error::EXIT_FAILED })
}
