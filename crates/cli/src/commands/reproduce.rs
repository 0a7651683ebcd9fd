//! `rigidtree reproduce`: the paper on the bundled defaults, through the same code paths as the
//! other commands (generators → CSV → streaming RNEA / CRBA / ABA → CSV → figures).
use super::Global;
use crate::commands::generate::{
    generate_dance, generate_walk, write_joint_trajectory, write_trajectory, zmp_trajectory,
};
use crate::commands::validate::{self, num};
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
use serde_json::json;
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
    #[arg(long, default_value = "out")]
    pub out: PathBuf,
    /// Tolerance of the validation (rad/s²).
    #[arg(long, default_value_t = 1e-8, allow_negative_numbers = true)]
    pub tolerance: f64,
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
                Algo::Crba => "",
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

/// Runs the command.
pub fn run(args: &ReproduceArgs, global: &Global) -> CliResult {
    let started = Instant::now();
    if args.tolerance.is_nan() || args.tolerance < 0.0 {
        return Err(CliError::new("--tolerance must be a number >= 0"));
    }
    let dir = &args.out;
    std::fs::create_dir_all(dir)
        .map_err(|e| CliError::new(format!("{}: cannot create directory: {e}", dir.display())))?;
    let say = |s: &str| {
        if !global.quiet {
            eprintln!("reproduce: {s}");
        }
    };
    let mut files: Vec<String> = Vec::new();

    // The dance (8 DoF).
    say("dance (hoap3-upper, 8 DoF): generating");
    let t0 = Instant::now();
    let dance_result = generate_dance(&DanceParams::default())?;
    let dance_gen = t0.elapsed().as_secs_f64();
    let dance_csv = dir.join("dance.csv");
    write_joint_trajectory(&dance_csv, &dance_result.trajectory)?;
    say("dance: RNEA, CRBA, ABA");
    let dance = dynamics("dance", "hoap3-upper", dance_csv, dir, global.quiet)?;

    // The walk (23 DoF, support-sole root per row).
    say("walk (hoap3-right, 23 DoF, root column): generating");
    let t0 = Instant::now();
    let params = GaitParams::default();
    let walk_result = generate_walk(&params)?;
    let walk_gen = t0.elapsed().as_secs_f64();
    let walk_csv = dir.join("walk.csv");
    write_joint_trajectory(
        &walk_csv,
        &walk_result.trajectory.decimate(params.csv_stride),
    )?;
    let zmp = zmp_trajectory(&walk_result, params.csv_stride);
    let zmp_csv = dir.join("walk_zmp.csv");
    write_trajectory(&zmp_csv, &zmp)?;
    say("walk: RNEA, CRBA, ABA");
    let walk = dynamics("walk", "hoap3-right", walk_csv, dir, global.quiet)?;
    for t in [&dance, &walk] {
        for p in [&t.input, &t.tau, &t.crba, &t.aba] {
            if let Some(name) = p.file_name() {
                files.push(name.to_string_lossy().into_owned());
            }
        }
    }
    files.push("walk_zmp.csv".into());

    say("figures");
    let step = step_window(&walk_result);
    figures(&dance, &walk, &zmp, step, dir, !args.svg_only, &mut files)?;

    say("timing");
    let times = timings(args.quick)?;
    crate::signal::check()?;

    // Tables.
    let mut text = String::new();
    for t in [&dance, &walk] {
        text.push_str(&validate::table(
            &file_name(&t.input),
            t.model_name,
            t.model.dof(),
            &t.report,
        ));
        text.push_str(&validate::verdict(&t.report, args.tolerance));
        text.push_str("\n\n");
    }
    text.push_str("Computation time (median of repeated timing; one thread per call):\n");
    text.push_str(&timing_table(&times));
    let (gap_single, gap_all) = zmp_gap(&walk_result);
    let _ = writeln!(
        text,
        "\nWalk ZMP: largest |cart-table − multibody| = {:.1} mm in single support, {:.1} mm overall",
        gap_single * 1e3,
        gap_all * 1e3
    );
    print!("{text}");

    let pass = validate::passes(&dance.report, args.tolerance)
        && validate::passes(&walk.report, args.tolerance);
    let dance_same = matches_committed("dance.csv", &dance.input);
    let walk_same = matches_committed("walk.csv", &walk.input);
    let seconds = started.elapsed().as_secs_f64();

    // summary.json
    let validation = |t: &Trajectories| {
        let mut v = validate::to_json(&t.report);
        v["trajectory"] = json!(t.name);
        v["model"] = json!(t.model_name);
        v["dof"] = json!(t.model.dof());
        v["pass"] = json!(validate::passes(&t.report, args.tolerance));
        v
    };
    let timing_json: Vec<serde_json::Value> = times
        .iter()
        .map(|(m, dof, a, us, ns)| {
            json!({"model": m, "dof": dof, "algorithm": a.name(), "us_per_call": num(*us), "ns_per_sample_batch": num(*ns)})
        })
        .collect();
    let summary = json!({
        "tolerance": args.tolerance,
        "pass": pass,
        "seconds": seconds,
        "dance": {
            "rows": dance.report.rows,
            "duration_s": dance_result.trajectory.time.last().copied().unwrap_or(0.0),
            "rate_hz": DanceParams::default().rate_hz,
            "generation_s": dance_gen,
            "max_tracking_error_m": num(dance_result.max_tracking_error),
            "min_singular_value_m": num(dance_result.min_singular_value),
            "matches_data_dance_csv": dance_same,
        },
        "walk": {
            "rows": walk.report.rows,
            "samples_generated": walk_result.trajectory.len(),
            "duration_s": walk_result.trajectory.time.last().copied().unwrap_or(0.0),
            "csv_stride": params.csv_stride,
            "generation_s": walk_gen,
            "roots": walk.report.roots.iter().map(|(r, n)| json!({"root": r, "rows": n})).collect::<Vec<_>>(),
            "fig10_step_s": [step.0, step.1],
            "zmp_gap_single_support_m": num(gap_single),
            "zmp_gap_overall_m": num(gap_all),
            "matches_data_walk_csv": walk_same,
        },
        "validation": [validation(&dance), validation(&walk)],
        "timing": timing_json,
        "paper_ms_23dof": {"rnea": 3.31, "crba": 3.76, "aba": 5.13},
        "files": files,
    });
    let json_text = serde_json::to_string_pretty(&summary).unwrap_or_default() + "\n";
    output::write_file(dir.join("summary.json"), json_text.as_bytes())?;

    // report.md
    let mut md = String::new();
    let _ = writeln!(md, "# rigidtree reproduce\n");
    let _ = writeln!(
        md,
        "González-Fierro et al., *Dynamic modelling of humanoid robots using spatial algebra*, on the \
         bundled HOAP-3 defaults. {} in {:.1} s.\n",
        if pass { "All checks passed" } else { "**Validation failed**" },
        seconds
    );
    let _ = writeln!(md, "## Trajectories\n");
    let _ = writeln!(
        md,
        "- dance: {} rows at {} Hz ({:.2} s) on `hoap3-upper` (8 DoF); largest hand tracking error {:.2e} m{}",
        dance.report.rows,
        DanceParams::default().rate_hz,
        dance_result.trajectory.time.last().copied().unwrap_or(0.0),
        dance_result.max_tracking_error,
        match dance_same { Some(true) => "; identical to `data/dance.csv`", Some(false) => "; differs from `data/dance.csv`", None => "" }
    );
    let roots: Vec<String> = walk
        .report
        .roots
        .iter()
        .map(|(r, n)| format!("{r} {n} rows"))
        .collect();
    let _ = writeln!(
        md,
        "- walk: {} rows (every {}th of {} samples at 1 kHz, {:.2} s) on `hoap3-right` (23 DoF) with the per-row support root ({}){}\n",
        walk.report.rows,
        params.csv_stride,
        walk_result.trajectory.len(),
        walk_result.trajectory.time.last().copied().unwrap_or(0.0),
        roots.join(", "),
        match walk_same { Some(true) => "; identical to `data/walk.csv`", Some(false) => "; differs from `data/walk.csv`", None => "" }
    );
    let _ = writeln!(md, "## Validation (Fig. 9 check)\n\n```text\n{}```\n", {
        let mut s = String::new();
        for t in [&dance, &walk] {
            s.push_str(&validate::table(
                &file_name(&t.input),
                t.model_name,
                t.model.dof(),
                &t.report,
            ));
            s.push_str(&validate::verdict(&t.report, args.tolerance));
            s.push_str("\n\n");
        }
        s
    });
    let _ = writeln!(
        md,
        "## Computation time\n\nMedian of repeated timing, one thread per call; batch = `spatial::batch` on all threads. \
         The paper's times (23 DoF, its implementation and machine): RNEA {} ms, CRBA {} ms, ABA {} ms \
         (its CRBA time is for forward dynamics, compared here with `fd-crba`; `crba` is the mass matrix alone).\n\n```text\n{}```\n",
        PAPER_MS[0].1, PAPER_MS[1].1, PAPER_MS[2].1,
        timing_table(&times)
    );
    let _ = writeln!(
        md,
        "## Walk ZMP\n\nLargest distance between the cart-table ZMP and the multibody ZMP: {:.1} mm in single support, {:.1} mm overall.\n",
        gap_single * 1e3,
        gap_all * 1e3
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
    ] {
        let _ = writeln!(md, "- {what}: [{f}]({f})");
    }
    let _ = writeln!(md, "\n## Files\n");
    for f in &files {
        let _ = writeln!(md, "- `{f}`");
    }
    output::write_file(dir.join("report.md"), md.as_bytes())?;
    if !global.quiet {
        eprintln!(
            "reproduce: wrote {} files, summary.json and report.md to {} in {:.1} s",
            files.len(),
            dir.display(),
            seconds
        );
    }
    Ok(if pass { 0 } else { crate::error::EXIT_FAILED })
}
