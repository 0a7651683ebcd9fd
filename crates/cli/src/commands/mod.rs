//! One module per subcommand, each with its clap arguments and `run`.
pub mod animate;
pub mod bench;
pub mod export_urdf;
pub mod forward;
pub mod generate;
pub mod info;
pub mod inverse;
pub mod plot;
pub mod reproduce;
pub mod validate;

use clap::Args;
use std::path::PathBuf;

/// Options every command sees.
#[derive(Clone, Debug)]
pub struct Global {
    /// No progress bar, no warnings.
    pub quiet: bool,
}

/// Input/output options of the streaming commands.
#[derive(Args, Clone, Debug)]
pub struct StreamArgs {
    /// Input trajectory CSV (`-`: standard input).
    #[arg(long, short = 'i', value_name = "FILE", default_value = "-")]
    pub input: PathBuf,
    /// Unknown input columns are an error (otherwise ignored).
    #[arg(long)]
    pub strict: bool,
    /// Rows per chunk (tuning; 0: chosen from the row width).
    #[arg(long, hide = true, default_value_t = 0)]
    pub chunk_rows: usize,
}
