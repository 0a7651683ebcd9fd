//! `rigidtree plot`: time-series figures of trajectory CSV columns.
use super::Global;
use crate::error::{CliError, CliResult};
use crate::figure::{self, Figure, Panel, Series};
use clap::Args;
use rigidtree_trajectory::{input_display_name, read_trajectory, Trajectory};
use std::path::{Path, PathBuf};

/// Plots columns of one or more trajectory CSV files against time (or the row number), like
/// the paper's Figs. 4, 8, 9 and 10. With several files, their columns are overlaid (e.g. the
/// desired, CRBA and ABA accelerations); `--split` gives each column its own panel.
#[derive(Args, Debug)]
pub struct PlotArgs {
    /// Input trajectory CSV (repeatable).
    #[arg(long, short = 'i', value_name = "FILE", required = true)]
    pub input: Vec<PathBuf>,
    /// Output figure: FILE.svg or FILE.png.
    #[arg(long, short = 'o', value_name = "FIGURE")]
    pub output: PathBuf,
    /// Columns: comma-separated names or globs, e.g. 'tau:R_*' or 'q:CHEST_R_SFE_joint,q:R_SFE_R_SAA_joint'
    /// (default: every column but time).
    #[arg(long, short = 'c', value_name = "PATTERN")]
    pub columns: Option<String>,
    /// Figure title (default: the input file names).
    #[arg(long)]
    pub title: Option<String>,
    /// One panel per column (the files overlaid in each).
    #[arg(long)]
    pub split: bool,
    /// Panels per row with --split (default: 1 up to 3 panels, else 2).
    #[arg(long, value_name = "N")]
    pub panel_columns: Option<usize>,
    /// Only rows with time >= FROM (s); a range with no row is an error.
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub from: Option<f64>,
    /// Only rows with time <= TO (s).
    #[arg(long, value_name = "SECONDS", allow_hyphen_values = true)]
    pub to: Option<f64>,
    /// Ordinate label (default: from the column names, e.g. "torque (N·m)").
    #[arg(long)]
    pub y_label: Option<String>,
    /// Width in pixels.
    #[arg(long, default_value_t = 1200)]
    pub width: u32,
    /// Height of a row of panels in pixels.
    #[arg(long, default_value_t = 420)]
    pub height: u32,
}

/// `*` matches any run of characters, `?` one character.
pub fn glob_match(pattern: &str, text: &str) -> bool {
    let p: Vec<char> = pattern.chars().collect();
    let t: Vec<char> = text.chars().collect();
    let (mut pi, mut ti) = (0, 0);
    let (mut star, mut mark) = (None, 0);
    while ti < t.len() {
        if pi < p.len() && (p[pi] == '?' || p[pi] == t[ti]) {
            pi += 1;
            ti += 1;
        } else if pi < p.len() && p[pi] == '*' {
            star = Some(pi);
            mark = ti;
            pi += 1;
        } else if let Some(s) = star {
            pi = s + 1;
            mark += 1;
            ti = mark;
        } else {
            return false;
        }
    }
    while pi < p.len() && p[pi] == '*' {
        pi += 1;
    }
    pi == p.len()
}

/// The columns of `traj` selected by the comma-separated `patterns`, in pattern order.
pub fn select(traj: &Trajectory, patterns: Option<&str>) -> Vec<String> {
    match patterns {
        None => traj.columns.clone(),
        Some(p) => {
            let mut out: Vec<String> = Vec::new();
            for pat in p.split(',').map(str::trim).filter(|s| !s.is_empty()) {
                for c in &traj.columns {
                    if glob_match(pat, c) && !out.contains(c) {
                        out.push(c.clone());
                    }
                }
            }
            out
        }
    }
}

/// An axis label for columns named `<quantity>:<joint>`.
pub fn unit_label(columns: &[&str]) -> String {
    let prefix = |c: &str| c.split_once(':').map(|(q, _)| q.to_string());
    let first = columns.first().and_then(|c| prefix(c));
    let same = columns.iter().all(|c| prefix(c) == first);
    match (same, first.as_deref()) {
        (true, Some("q")) => "position (rad)".into(),
        (true, Some("qd")) => "velocity (rad/s)".into(),
        (true, Some("qdd")) => "acceleration (rad/s²)".into(),
        (true, Some("tau")) => "torque (N·m)".into(),
        _ => "value".into(),
    }
}

fn stem(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| input_display_name(path))
}

/// The error of a `--from`/`--to` range that holds no row of any file.
fn empty_range(args: &PlotArgs, files: &[(String, Trajectory)]) -> CliError {
    let times = files.iter().filter_map(|(_, t)| t.time.as_ref());
    let first = times
        .clone()
        .filter_map(|t| t.first())
        .fold(f64::INFINITY, |a, &b| a.min(b));
    let last = times
        .filter_map(|t| t.last())
        .fold(f64::NEG_INFINITY, |a, &b| a.max(b));
    let what = if files.len() == 1 {
        "the data"
    } else {
        "the files"
    };
    match (args.from, args.to) {
        (Some(from), _) if last.is_finite() && from > last => CliError::new(format!(
            "--from {from} is after the end of {what} ({last} s): no time is in the range"
        )),
        (_, Some(to)) if first.is_finite() && to < first => CliError::new(format!(
            "--to {to} is before the start of {what} ({first} s): no time is in the range"
        )),
        _ => CliError::new(format!(
            "--from/--to: no time of {what} is in the range ({first} s to {last} s)"
        )),
    }
}

/// Runs the command.
pub fn run(args: &PlotArgs, _global: &Global) -> CliResult {
    figure::format_of(&args.output)?;
    for (flag, value) in [("--from", args.from), ("--to", args.to)] {
        if value.is_some_and(|v| v.is_nan()) {
            return Err(CliError::new(format!("{flag}: not a number (NaN)")));
        }
    }
    if let (Some(from), Some(to)) = (args.from, args.to) {
        if from > to {
            return Err(CliError::new(format!(
                "--from {from} is after --to {to}: no time is in the range"
            )));
        }
    }
    let mut files: Vec<(String, Trajectory)> = Vec::new();
    for path in &args.input {
        let traj = read_trajectory(path)?;
        files.push((stem(path), traj));
    }
    let mut panels: Vec<Panel> = Vec::new();
    let mut all_columns: Vec<String> = Vec::new();
    let multi = files.len() > 1;
    let mut any = false;
    for (k, (name, traj)) in files.iter().enumerate() {
        let cols = select(traj, args.columns.as_deref());
        if cols.is_empty() {
            continue;
        }
        any = true;
        let (x_all, x_label) = match &traj.time {
            Some(t) => (t.clone(), "time (s)"),
            None => ((0..traj.rows()).map(|r| r as f64).collect(), "row"),
        };
        let keep: Vec<bool> = x_all
            .iter()
            .map(|&t| {
                traj.time.is_none()
                    || (!args.from.is_some_and(|f| t < f) && !args.to.is_some_and(|e| t > e))
            })
            .collect();
        let x: Vec<f64> = x_all
            .iter()
            .zip(&keep)
            .filter(|(_, &k)| k)
            .map(|(&v, _)| v)
            .collect();
        for (c_idx, c) in cols.iter().enumerate() {
            let y: Vec<f64> = traj
                .column(c)
                .unwrap_or_default()
                .into_iter()
                .zip(&keep)
                .filter(|(_, &k)| k)
                .map(|(v, _)| v)
                .collect();
            let label = if multi {
                format!("{name}: {c}")
            } else {
                c.clone()
            };
            if !all_columns.contains(c) {
                all_columns.push(c.clone());
            }
            if args.split {
                let idx = all_columns.iter().position(|a| a == c).unwrap_or(0);
                while panels.len() <= idx {
                    panels.push(Panel {
                        title: all_columns[panels.len()].clone(),
                        x_label: x_label.into(),
                        ..Panel::default()
                    });
                }
                let label = if multi { name.clone() } else { c.clone() };
                panels[idx]
                    .series
                    .push(Series::new(label, x.clone(), y).color(k));
            } else {
                if panels.is_empty() {
                    panels.push(Panel {
                        x_label: x_label.into(),
                        ..Panel::default()
                    });
                }
                let color = if multi { k * cols.len() + c_idx } else { c_idx };
                panels[0]
                    .series
                    .push(Series::new(label, x.clone(), y).color(color));
            }
        }
    }
    if !any {
        return Err(CliError::new(format!(
            "no column matches {:?} (columns of {}: {})",
            args.columns.as_deref().unwrap_or("*"),
            args.input
                .first()
                .map(|p| input_display_name(p))
                .unwrap_or_default(),
            files
                .first()
                .map(|f| f.1.columns.join(", "))
                .unwrap_or_default()
        )));
    }
    let ranged = args.from.is_some() || args.to.is_some();
    if ranged
        && panels
            .iter()
            .all(|p| p.series.iter().all(|s| s.x.is_empty()))
    {
        return Err(empty_range(args, &files));
    }
    let refs: Vec<&str> = all_columns.iter().map(String::as_str).collect();
    let y_label = args.y_label.clone().unwrap_or_else(|| unit_label(&refs));
    for p in &mut panels {
        p.y_label = y_label.clone();
    }
    let title = args.title.clone().unwrap_or_else(|| {
        files
            .iter()
            .map(|f| f.0.clone())
            .collect::<Vec<_>>()
            .join(", ")
    });
    let mut fig = Figure::new(title, panels);
    fig.columns = args.panel_columns.unwrap_or(0);
    fig.width = args.width;
    fig.row_height = args.height;
    figure::save(&fig, &args.output)?;
    Ok(0)
}
