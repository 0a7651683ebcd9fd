//! `rigidtree`: rigid-body tree dynamics on trajectory files (RNEA, CRBA, ABA), the HOAP-3
//! generators, figures, and the reproduction of González-Fierro et al.
mod commands;
mod error;
mod figure;
mod model_args;
mod output;
mod pipeline;
mod signal;
mod timing;

use clap::{Parser, Subcommand};
use commands::*;

/// Rigid-body tree dynamics in spatial algebra: inverse dynamics (RNEA), forward dynamics (CRBA +
/// sparse LᵀDL, ABA) on trajectory CSV files, the HOAP-3 walk and dance generators, figures,
/// and the reproduction of "Dynamic modelling of humanoid robots using spatial algebra".
///
/// Exit codes: 0 success, 1 validation above tolerance, 2 error (one line on stderr),
/// 130 interrupted (no output left behind).
#[derive(Parser, Debug)]
#[command(
    name = "rigidtree",
    version,
    propagate_version = true,
    max_term_width = 100
)]
struct Cli {
    /// No progress bar and no warnings on stderr.
    #[arg(long, short = 'q', global = true)]
    quiet: bool,
    /// Worker threads (default: one per core).
    #[arg(long, global = true, value_name = "N")]
    threads: Option<usize>,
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

/// A usage error as one line: clap's message up to its first blank line (the usage and the tip
/// that follow are left out, `--help` has them).
fn one_line(e: &clap::Error) -> String {
    let text = e.render().to_string();
    let head = text.split("\n\n").next().unwrap_or("");
    let line = head.split_whitespace().collect::<Vec<_>>().join(" ");
    let line = line.strip_prefix("error: ").unwrap_or(&line).to_string();
    format!("{line} (see --help)")
}

fn main() {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            use clap::error::ErrorKind;
            match e.kind() {
                ErrorKind::DisplayHelp
                | ErrorKind::DisplayVersion
                | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => e.exit(),
                _ => {
                    eprintln!("error: {}", one_line(&e));
                    std::process::exit(error::EXIT_ERROR);
                }
            }
        }
    };
    signal::install();
    if let Some(threads) = cli.threads {
        if threads == 0 {
            eprintln!("error: --threads must be at least 1");
            std::process::exit(error::EXIT_ERROR);
        }
        let _ = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build_global();
    }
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
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(e.code);
        }
    }
}
