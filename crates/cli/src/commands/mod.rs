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

use crate::error::CliError;
use clap::Args;
use std::io::IsTerminal;
use std::path::{Path, PathBuf};

/// Options every command sees.
#[derive(Clone, Debug)]
pub struct Global {
    /// No progress bar, no summary, no warnings.
    pub quiet: bool,
}

/// The heading of the input options in `--help`.
pub const INPUT: &str = "Input";
/// The heading of the model options in `--help`.
pub const MODEL: &str = "Model";

/// Input options of the streaming commands.
#[derive(Args, Clone, Debug)]
pub struct StreamArgs {
    /// Input trajectory CSV (`-`: standard input; without -i, standard input unless it is a
    /// terminal).
    #[arg(long, short = 'i', value_name = "FILE", help_heading = INPUT)]
    pub input: Option<PathBuf>,
    /// Unknown input columns are an error (otherwise ignored).
    #[arg(long, help_heading = INPUT)]
    pub strict: bool,
    /// Rows per chunk (tuning; 0: chosen from the row width).
    #[arg(long, hide = true, default_value_t = 0)]
    pub chunk_rows: usize,
}

impl StreamArgs {
    /// The input path: `-i FILE`, or `-` for standard input. Without `-i` and with a terminal
    /// on standard input, an error at once (rather than waiting for a CSV typed by hand).
    pub fn input(&self) -> Result<&Path, CliError> {
        match &self.input {
            Some(path) => Ok(path),
            None if std::io::stdin().is_terminal() => {
                Err(CliError::new("no input: pass -i FILE, or pipe a CSV"))
            }
            None => Ok(Path::new("-")),
        }
    }
}

/// `--threads`, on the commands that run on several threads.
#[derive(Args, Clone, Debug)]
pub struct ThreadArgs {
    /// Worker threads (default: one per core).
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
}

impl ThreadArgs {
    /// Sizes the global thread pool (before any parallel work).
    pub fn apply(&self) -> Result<(), CliError> {
        if let Some(threads) = self.threads {
            if threads == 0 {
                return Err(CliError::new("--threads must be at least 1"));
            }
            let _ = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build_global();
        }
        Ok(())
    }
}
