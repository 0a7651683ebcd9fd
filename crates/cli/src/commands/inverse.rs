//! `rigidtree inverse`: τ = RNEA(q, q̇, q̈) per row.
use super::{Global, StreamArgs, ThreadArgs};
use crate::error::CliResult;
use crate::model_args::{require_dof, require_fixed_base, ModelArgs};
use crate::pipeline::{self, Job, Op};
use clap::Args;
use std::path::PathBuf;

/// Inverse dynamics of every row.
///
/// Reads `q:<joint>`, `qd:<joint>`, `qdd:<joint>` for every joint of the model (any column
/// order; `time` is passed through; a `root` column fixes the tree per row at that link or
/// frame) and writes `time` then `tau:<joint>` in model joint order.
#[derive(Args, Debug)]
pub struct InverseArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub stream: StreamArgs,
    #[command(flatten)]
    pub threads: ThreadArgs,
    /// Output CSV (`-`: standard output).
    #[arg(long, short = 'o', value_name = "FILE", default_value = "-")]
    pub output: PathBuf,
    /// Also write the input state after the torques (`root`, `q:`, `qd:`, `qdd:`), so that
    /// the output feeds `rigidtree forward` directly.
    #[arg(long)]
    pub with_state: bool,
}

/// Runs the command.
pub fn run(args: &InverseArgs, global: &Global) -> CliResult {
    args.threads.apply()?;
    let input = args.stream.input()?;
    let loaded = args.model.load(global.quiet)?;
    require_dof(&loaded)?;
    require_fixed_base(&loaded, "inverse")?;
    pipeline::run(&Job {
        model: &loaded.model,
        model_name: &loaded.name,
        input,
        output: Some(&args.output),
        op: Op::Inverse,
        strict: args.stream.strict,
        with_state: args.with_state,
        quiet: global.quiet,
        chunk_rows: args.stream.chunk_rows,
    })?;
    Ok(0)
}
