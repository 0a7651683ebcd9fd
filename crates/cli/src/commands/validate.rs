//! `rigidtree validate`: the paper's Fig. 9 check. τ = RNEA(q, q̇, q̈), then q̈ again by CRBA +
//! LᵀDL and by ABA from that τ; per joint, the largest and RMS difference to the input q̈.
use super::{Global, StreamArgs, ThreadArgs};
use crate::error::{CliError, CliResult, EXIT_FAILED};
use crate::model_args::{require_dof, ModelArgs};
use crate::pipeline::{self, Job, Op, Report};
use clap::{Args, ValueEnum};
use serde::Serialize;

/// Output format.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// A table.
    Text,
    /// One JSON object.
    Json,
}

/// Checks that forward and inverse dynamics agree on a trajectory.
///
/// Runs RNEA on every row, then CRBA + LᵀDL and ABA on the torques, and prints per joint the
/// maximum and RMS of |q̈_algorithm − q̈_input| (rad/s² or m/s²). Exits with code 1 if any
/// difference is above the tolerance.
#[derive(Args, Debug)]
pub struct ValidateArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub stream: StreamArgs,
    #[command(flatten)]
    pub threads: ThreadArgs,
    /// Largest accepted absolute difference (rad/s² or m/s²).
    #[arg(long, default_value = "1e-8", allow_negative_numbers = true)]
    pub tolerance: f64,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
}

/// Runs the command.
pub fn run(args: &ValidateArgs, global: &Global) -> CliResult {
    if args.tolerance.is_nan() || args.tolerance < 0.0 {
        return Err(CliError::new("--tolerance must be a number >= 0"));
    }
    args.threads.apply()?;
    let input = args.stream.input()?;
    let loaded = args.model.load(global.quiet)?;
    require_dof(&loaded)?;
    let report = pipeline::run(&Job {
        model: &loaded.model,
        model_name: &loaded.name,
        input,
        output: None,
        op: Op::Validate,
        strict: args.stream.strict,
        with_state: false,
        quiet: global.quiet,
        chunk_rows: args.stream.chunk_rows,
    })?;
    let input = rigidtree_trajectory::input_display_name(input);
    let pass = passes(&report, args.tolerance);
    let text = match args.format {
        Format::Text => format!(
            "{}{}\n",
            table(&input, &loaded.name, loaded.model.dof(), &report),
            verdict(&report, args.tolerance)
        ),
        Format::Json => json_text(&ValidateJson {
            input,
            model: loaded.name.clone(),
            dof: loaded.model.dof(),
            tolerance: args.tolerance,
            pass,
            stats: Stats::of(&report),
        }),
    };
    crate::stdio::print(&text)?;
    Ok(if pass { 0 } else { EXIT_FAILED })
}

/// Whether both algorithms are within `tolerance` everywhere (NaN fails).
pub fn passes(report: &Report, tolerance: f64) -> bool {
    let worst = report.crba.overall_max().max(report.aba.overall_max());
    let any_nan = report.crba.overall_max().is_nan() || report.aba.overall_max().is_nan();
    !any_nan && worst <= tolerance
}

/// The verdict line.
pub fn verdict(report: &Report, tolerance: f64) -> String {
    let crba = report.crba.overall_max();
    let aba = report.aba.overall_max();
    if passes(report, tolerance) {
        format!(
            "PASS: largest difference {:.3e} (CRBA) and {:.3e} (ABA) <= tolerance {tolerance:e}",
            crba, aba
        )
    } else {
        format!(
            "FAIL: largest difference {:.3e} (CRBA) and {:.3e} (ABA), tolerance {tolerance:e}",
            crba, aba
        )
    }
}

/// The per-joint table.
pub fn table(input: &str, model: &str, dof: usize, report: &Report) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let roots = if report.roots.len() > 1 {
        let parts: Vec<String> = report
            .roots
            .iter()
            .map(|(r, n)| format!("{r} ({n} rows)"))
            .collect();
        format!(", roots: {}", parts.join(", "))
    } else {
        String::new()
    };
    let _ = writeln!(
        s,
        "{input} on {model} ({dof} DoF), {} rows{roots}",
        report.rows
    );
    let _ = writeln!(s, "|q̈_algorithm − q̈_input| after RNEA (rad/s² or m/s²):");
    let width = report
        .joints
        .iter()
        .map(|j| j.chars().count())
        .max()
        .unwrap_or(5)
        .max(5);
    let _ = writeln!(
        s,
        "{:<width$}  {:>11}  {:>11}  {:>11}  {:>11}",
        "joint", "CRBA max", "CRBA RMS", "ABA max", "ABA RMS"
    );
    let crba_rms = report.crba.rms(report.rows);
    let aba_rms = report.aba.rms(report.rows);
    for (j, name) in report.joints.iter().enumerate() {
        let _ = writeln!(
            s,
            "{name:<width$}  {:>11.3e}  {:>11.3e}  {:>11.3e}  {:>11.3e}",
            report.crba.max[j], crba_rms[j], report.aba.max[j], aba_rms[j]
        );
    }
    let all_rms = |v: &[f64]| {
        if v.is_empty() {
            0.0
        } else {
            (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt()
        }
    };
    let _ = writeln!(
        s,
        "{:<width$}  {:>11.3e}  {:>11.3e}  {:>11.3e}  {:>11.3e}",
        "all",
        report.crba.overall_max(),
        all_rms(&crba_rms),
        report.aba.overall_max(),
        all_rms(&aba_rms)
    );
    s
}

/// `validate --format json`: the run and its statistics.
#[derive(Serialize, Debug)]
pub struct ValidateJson {
    /// The input file (`<stdin>` for standard input).
    pub input: String,
    /// The `--model` argument.
    pub model: String,
    /// Degrees of freedom.
    pub dof: usize,
    /// The `--tolerance`.
    pub tolerance: f64,
    /// Whether both algorithms are within the tolerance.
    pub pass: bool,
    /// Rows, roots and per-joint statistics.
    #[serde(flatten)]
    pub stats: Stats,
}

/// The statistics of a validation (in `validate --format json` and reproduce's
/// `summary.json`). Non-finite numbers are written as `null`.
#[derive(Serialize, Debug)]
pub struct Stats {
    /// Rows validated.
    pub rows: u64,
    /// The roots used, with their row counts.
    pub roots: Vec<RootRows>,
    /// Largest |q̈_CRBA − q̈_input| over all joints.
    pub crba_max: f64,
    /// Largest |q̈_ABA − q̈_input| over all joints.
    pub aba_max: f64,
    /// Per joint, in model order.
    pub joints: Vec<JointStats>,
}

/// A root and the number of rows fixed at it.
#[derive(Serialize, Debug)]
pub struct RootRows {
    /// The link or frame.
    pub root: String,
    /// Rows.
    pub rows: u64,
}

/// Per-joint largest and RMS differences.
#[derive(Serialize, Debug)]
pub struct JointStats {
    /// The joint.
    pub joint: String,
    /// Largest CRBA difference.
    pub crba_max: f64,
    /// RMS CRBA difference.
    pub crba_rms: f64,
    /// Largest ABA difference.
    pub aba_max: f64,
    /// RMS ABA difference.
    pub aba_rms: f64,
}

impl RootRows {
    /// The roots of a report.
    pub fn of(roots: &[(String, u64)]) -> Vec<RootRows> {
        roots
            .iter()
            .map(|(root, rows)| RootRows {
                root: root.clone(),
                rows: *rows,
            })
            .collect()
    }
}

impl Stats {
    /// The statistics of a report.
    pub fn of(report: &Report) -> Stats {
        let crba_rms = report.crba.rms(report.rows);
        let aba_rms = report.aba.rms(report.rows);
        Stats {
            rows: report.rows,
            roots: RootRows::of(&report.roots),
            crba_max: report.crba.overall_max(),
            aba_max: report.aba.overall_max(),
            joints: report
                .joints
                .iter()
                .enumerate()
                .map(|(j, name)| JointStats {
                    joint: name.clone(),
                    crba_max: report.crba.max[j],
                    crba_rms: crba_rms[j],
                    aba_max: report.aba.max[j],
                    aba_rms: aba_rms[j],
                })
                .collect(),
        }
    }
}

/// Pretty JSON and a line break (NaN and infinities as `null`).
pub fn json_text(value: &impl Serialize) -> String {
    let mut text = serde_json::to_string_pretty(value).unwrap_or_default();
    text.push('\n');
    text
}
