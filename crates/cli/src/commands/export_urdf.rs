//! `rigidtree export-urdf`: the model (after --root/--lock/--gravity) as a plain URDF.
use super::Global;
use crate::error::CliResult;
use crate::model_args::ModelArgs;
use crate::output;
use clap::Args;
use spatial::model::export::to_urdf;
use std::path::PathBuf;

/// Writes the model as URDF, e.g. a built-in model or a re-rooted or reduced one, for other
/// tools. Re-importing it gives the same dynamics; gravity not along −z of the root becomes a
/// `world` link.
#[derive(Args, Debug)]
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
    let text = to_urdf(&loaded.model, &robot);
    output::write_file(&args.output, text.as_bytes())?;
    Ok(0)
}
