//! `rigidtree export-urdf`: the model (after --root/--lock/--gravity) as a plain URDF.
use super::Global;
use crate::error::CliResult;
use crate::model_args::ModelArgs;
use crate::output;
use clap::Args;
use spatial::model::export::export;
use std::path::PathBuf;

/// Writes the model as URDF, e.g. a built-in model or a re-rooted or reduced one, for other
/// tools. The after-help says what re-imports and what is left out.
#[derive(Args, Debug)]
#[command(
    after_help = "Re-importing the file into rigidtree gives the same model: the same \
dynamics, the same gravity vector and link frames (kept in a <rigidtree> element that other URDF \
readers skip). Other tools get the same dynamics, except where a warning on standard error says \
otherwise: gravity of another size than 9.81 m/s² (they assume 9.81), gravity not along -z of \
the root (the file adds a `world` root link, z up, for them), links of re-rooted bodies (written \
at their joint frames).\n\nLeft out: mimic tags (mimic joints were imported as independent \
joints), visuals, collisions, transmissions and gazebo blocks."
)]
pub struct ExportArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Output URDF (`-`: standard output).
    #[arg(long, short = 'o', value_name = "FILE")]
    pub output: PathBuf,
    /// The robot name in the file (default: the built-in name or the file stem).
    #[arg(long)]
    pub name: Option<String>,
}

/// Runs the command.
pub fn run(args: &ExportArgs, global: &Global) -> CliResult {
    let loaded = args.model.load(global.quiet)?;
    let robot = args.name.clone().unwrap_or(loaded.robot_name.clone());
    let exported = export(&loaded.model, &robot);
    output::write_file(&args.output, exported.urdf.as_bytes())?;
    if !global.quiet {
        for w in &exported.warnings {
            eprintln!("warning: {w}");
        }
    }
    Ok(0)
}
