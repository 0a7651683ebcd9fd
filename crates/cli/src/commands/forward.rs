//! `rigidtree forward`: q̈ = FD(q, q̇, τ) per row, by ABA or CRBA + LᵀDL.
use super::{Global, StreamArgs, ThreadArgs};
use crate::error::CliResult;
use crate::model_args::{require_dof, ContactArgs, ModelArgs};
use crate::pipeline::{self, Job, Op};
use clap::{Args, ValueEnum};
use spatial::batch::ForwardMethod;
use std::path::PathBuf;

/// The forward-dynamics algorithm.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Algo {
    /// Articulated Body Algorithm, O(n).
    Aba,
    /// Composite Rigid Body Algorithm (mass matrix) + sparse LᵀDL solve.
    Crba,
}

impl Algo {
    /// The batch method.
    pub fn method(self) -> ForwardMethod {
        match self {
            Algo::Aba => ForwardMethod::Aba,
            Algo::Crba => ForwardMethod::Crba,
        }
    }
}

/// Forward dynamics of every row.
///
/// Reads `q:<joint>`, `qd:<joint>`, `tau:<joint>` for every joint of the model (any column
/// order; `time` is passed through; a `root` column fixes the tree per row at that link or
/// frame) and writes `time` then `qdd:<joint>` in model joint order. A singular joint-space
/// inertia is an error naming the joint and the row. A floating base adds its coordinates in
/// front (`q:<fj>:x … qw`, `qd:`/`qdd:<fj>:wx … vz`, `tau:<fj>:nx … fz`). With `--contacts` (a
/// floating base) q̈ is that of constrained forward dynamics (`--algo` does not apply), followed
/// by the contact forces `force:<frame>:…`; a singular contact set is an error naming the row.
#[derive(Args, Debug)]
pub struct ForwardArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Algorithm.
    #[arg(long, value_enum, default_value_t = Algo::Aba)]
    pub algo: Algo,
    #[command(flatten)]
    pub contacts: ContactArgs,
    #[command(flatten)]
    pub stream: StreamArgs,
    #[command(flatten)]
    pub threads: ThreadArgs,
    /// Output CSV (`-`: standard output).
    #[arg(long, short = 'o', value_name = "FILE", default_value = "-")]
    pub output: PathBuf,
    /// Also write the input state after the accelerations (`root`, `q:`, `qd:`, `tau:`).
    #[arg(long)]
    pub with_state: bool,
}

/// Runs the command.
pub fn run(args: &ForwardArgs, global: &Global) -> CliResult {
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
            op: Op::Forward(args.algo.method()),
            strict: args.stream.strict,
            with_state: args.with_state,
            quiet: global.quiet,
            chunk_rows: args.stream.chunk_rows,
        },
        contacts.as_ref(),
    )?;
    Ok(0)
}
