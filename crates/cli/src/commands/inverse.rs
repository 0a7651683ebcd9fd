//! `rigidtree inverse`: τ = RNEA(q, q̇, q̈) per row.
use super::{Global, StreamArgs, ThreadArgs};
use crate::error::CliResult;
use crate::model_args::{require_dof, ContactArgs, ModelArgs};
use crate::pipeline::{self, Job, Op};
use clap::Args;
use std::path::PathBuf;

/// Inverse dynamics of every row.
///
/// Reads `q:<joint>`, `qd:<joint>`, `qdd:<joint>` for every joint of the model (any column
/// order; `time` is passed through; a `root` column fixes the tree per row at that link or
/// frame) and writes `time` then `tau:<joint>` in model joint order. A floating base adds its
/// coordinates in front: `q:<fj>:x … q:<fj>:qw`, `qd:`/`qdd:<fj>:wx … vz`, `tau:<fj>:nx … fz`.
/// With `--contacts` (a floating base) the torques are those of contact inverse dynamics (no
/// base wrench; the minimum-norm contact forces where the motion does not determine them),
/// followed by the contact forces `force:<frame>:…`; a motion the contacts cannot explain is
/// an error naming the row and the residual.
#[derive(Args, Debug)]
pub struct InverseArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub contacts: ContactArgs,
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
    let contacts = args.contacts.resolve(&loaded)?;
    pipeline::run_with(
        &Job {
            model: &loaded.model,
            model_name: &loaded.name,
            input,
            output: Some(&args.output),
            op: Op::Inverse,
            strict: args.stream.strict,
            with_state: args.with_state,
            quiet: global.quiet,
            chunk_rows: args.stream.chunk_rows,
        },
        contacts.as_ref(),
    )?;
    Ok(0)
}
