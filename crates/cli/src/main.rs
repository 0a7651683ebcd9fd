//! `rigidtree`: rigid-body tree dynamics on trajectory files (RNEA, CRBA, ABA), the HOAP-3
//! generators, figures, and the reproduction of González-Fierro et al.
mod clock;
mod commands;
mod error;
mod figure;
mod model_args;
mod output;
mod pipeline;
mod progress;
mod signal;
mod stdio;
mod timing;

use clap::{Parser, Subcommand};
use commands::*;
use std::io::IsTerminal;

/// Rigid-body tree dynamics in spatial algebra: inverse dynamics (RNEA), forward dynamics (CRBA +
/// sparse LᵀDL, ABA) on trajectory CSV files, the HOAP-3 walk and dance generators, figures,
/// and the reproduction of "Dynamic modelling of humanoid robots using spatial algebra".
///
/// Exit codes: 0 success, 1 validation above tolerance, 2 error (one line on stderr),
/// 130 interrupted (no output left behind), 141 standard output closed (quietly, as Unix tools).
#[derive(Parser, Debug)]
#[command(
    name = "rigidtree",
    version,
    propagate_version = true,
    max_term_width = 100,
    disable_help_flag = true,
    disable_version_flag = true
)]
struct Cli {
    /// No progress bar, summary or warnings on stderr.
    #[arg(long, short = 'q', global = true, help_heading = GLOBAL)]
    quiet: bool,
    /// Print help (-h: a summary, --help: all of it).
    #[arg(long, short = 'h', global = true, action = clap::ArgAction::Help, help_heading = GLOBAL)]
    help: Option<bool>,
    /// Print the version.
    #[arg(long, short = 'V', global = true, action = clap::ArgAction::Version, help_heading = GLOBAL)]
    version: Option<bool>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Inverse dynamics (RNEA): τ per row from q, q̇, q̈.
    Inverse(inverse::InverseArgs),
    /// Forward dynamics (ABA or CRBA + LᵀDL): q̈ per row from q, q̇, τ.
    Forward(forward::ForwardArgs),
    /// RNEA, then CRBA and ABA on its torques: per-joint difference to the input q̈.
    Validate(validate::ValidateArgs),
    /// Describe a model: tree, joints, limits, masses, centre of mass, frames.
    Info(info::InfoArgs),
    /// Write a model (after --root/--lock/--gravity) as URDF.
    ExportUrdf(export_urdf::ExportArgs),
    /// Generate a HOAP-3 trajectory: the ZMP preview walk or the arm dance.
    Generate(generate::GenerateArgs),
    /// Plot columns of trajectory CSV files as time series (SVG or PNG).
    Plot(plot::PlotArgs),
    /// Reproduce the paper on the bundled defaults: trajectories, torques, validation, figures,
    /// timings.
    Reproduce(reproduce::ReproduceArgs),
    /// Micro-benchmark of the algorithms on random valid states.
    Bench(bench::BenchArgs),
    /// Write an HTML page that plays a trajectory in 3D (no network needed to open it).
    Animate(animate::AnimateArgs),
}

/// The heading of the options every command takes.
const GLOBAL: &str = "Global options";

/// A usage error as one line: clap's message up to its first blank line, with clap's
/// suggestions ("a similar subcommand exists: 'inverse'"); the usage and the other tips are left
/// out, `--help` has them.
fn one_line(e: &clap::Error) -> String {
    let text = e.render().to_string();
    let mut blocks = text.split("\n\n");
    let head = blocks.next().unwrap_or("");
    let mut line = head.split_whitespace().collect::<Vec<_>>().join(" ");
    for tip in blocks.flat_map(str::lines).map(str::trim) {
        if let Some(tip) = tip.strip_prefix("tip: ") {
            if tip.starts_with("a similar") || tip.starts_with("some similar") {
                line.push_str(&format!(" ({tip})"));
            }
        }
    }
    let line = line.strip_prefix("error: ").unwrap_or(&line).to_string();
    format!("{line} (see --help)")
}

fn main() {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            match e.kind() {
                ErrorKind::DisplayHelp | ErrorKind::DisplayVersion
                    if !std::io::stdout().is_terminal() =>
                {
                    // Printed here, not by clap, so that a closed pipe ends quietly (141).
                    match stdio::print(&e.render().to_string()) {
                        Ok(()) => std::process::exit(0),
                        Err(e) => std::process::exit(e.code),
                    }
                }
                ErrorKind::DisplayHelp
                | ErrorKind::DisplayVersion
                | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => e.exit(),
                _ => {
                    stdio::eprint_line(&format!("error: {}", one_line(&e)));
                    std::process::exit(error::EXIT_ERROR);
                }
            }
        }
    };
    signal::install();
    let global = Global { quiet: cli.quiet };
    let result = match &cli.command {
        Command::Inverse(a) => inverse::run(a, &global),
        Command::Forward(a) => forward::run(a, &global),
        Command::Validate(a) => validate::run(a, &global),
        Command::Info(a) => info::run(a, &global),
        Command::ExportUrdf(a) => export_urdf::run(a, &global),
        Command::Generate(a) => generate::run(a, &global),
        Command::Plot(a) => plot::run(a, &global),
        Command::Reproduce(a) => reproduce::run(a, &global),
        Command::Bench(a) => bench::run(a, &global),
        Command::Animate(a) => animate::run(a, &global),
    };
    match result {
        Ok(code) => std::process::exit(code),
        Err(e) if e.code == error::EXIT_INTERRUPTED => signal::exit_interrupted(),
        Err(e) if e.is_quiet() => std::process::exit(e.code),
        Err(e) => {
            stdio::eprint_line(&format!("error: {e}"));
            std::process::exit(e.code);
        }
    }
}
