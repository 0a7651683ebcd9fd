//! The command line's error: one line for the user and an exit code.
use rigidtree_trajectory as trajectory_csv;
use std::fmt;

/// Exit code of a usage or input error (bad file, bad model, bad number, ...).
pub const EXIT_ERROR: i32 = 2;
/// Exit code of a validation above tolerance.
pub const EXIT_FAILED: i32 = 1;
/// Exit code after SIGINT / SIGTERM.
pub const EXIT_INTERRUPTED: i32 = 130;

/// An error shown as `error: <message>` (one line) before exiting with `code`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct CliError {
    /// The message, without the `error: ` prefix; never contains a line break.
    pub message: String,
    /// The process exit code.
    pub code: i32,
}

impl CliError {
    /// An input or usage error (exit code 2).
    pub fn new(message: impl Into<String>) -> CliError {
        let message: String = message.into();
        // One line, whatever the source said.
        let message = message.replace(['\n', '\r'], " ");
        CliError {
            message,
            code: EXIT_ERROR,
        }
    }

    /// The run was interrupted by a signal (exit code 130).
    pub fn interrupted() -> CliError {
        CliError {
            message: "interrupted: no output written".into(),
            code: EXIT_INTERRUPTED,
        }
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

impl From<trajectory_csv::Error> for CliError {
    fn from(e: trajectory_csv::Error) -> Self {
        CliError::new(e.to_string())
    }
}

/// `Result` of a command: the exit code on success (0, or 1 for a failed validation).
pub type CliResult<T = i32> = Result<T, CliError>;

/// Formats an I/O failure on a named file.
pub fn io_error(file: &str, action: &str, e: std::io::Error) -> CliError {
    CliError::new(format!("{file}: {action}: {e}"))
}
