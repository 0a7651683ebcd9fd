//! The command line's error: one line for the user and an exit code.
use rigidtree_trajectory as trajectory_csv;
use std::fmt;

/// Exit code of a usage or input error (bad file, bad model, bad number, ...).
pub const EXIT_ERROR: i32 = 2;
/// Exit code of a validation above tolerance.
pub const EXIT_FAILED: i32 = 1;
/// Exit code after SIGINT / SIGTERM.
pub const EXIT_INTERRUPTED: i32 = 130;
/// Exit code when the reader of standard output (or of an output pipe) went away: 128 + SIGPIPE,
/// what a shell reports for a Unix tool that a closed pipe ended. Nothing is printed.
pub const EXIT_CLOSED_PIPE: i32 = 141;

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

    /// The reader of an output pipe went away: the command ends quietly (exit code 141).
    pub fn closed_pipe() -> CliError {
        CliError {
            message: String::new(),
            code: EXIT_CLOSED_PIPE,
        }
    }

    /// Whether this error ends the command without a message (a closed pipe).
    pub fn is_quiet(&self) -> bool {
        self.code == EXIT_CLOSED_PIPE
    }
}

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.message)
    }
}

/// Whether `e` or one of its sources is an I/O error of kind `BrokenPipe`.
fn is_broken_pipe(e: &(dyn std::error::Error + 'static)) -> bool {
    let mut next = Some(e);
    while let Some(e) = next {
        if let Some(io) = e.downcast_ref::<std::io::Error>() {
            if io.kind() == std::io::ErrorKind::BrokenPipe {
                return true;
            }
        }
        next = e.source();
    }
    false
}

impl From<trajectory_csv::Error> for CliError {
    fn from(e: trajectory_csv::Error) -> Self {
        if is_broken_pipe(&e) {
            return CliError::closed_pipe();
        }
        CliError::new(e.to_string())
    }
}

/// `Result` of a command: the exit code on success (0, or 1 for a failed validation).
pub type CliResult<T = i32> = Result<T, CliError>;

/// Formats an I/O failure on a named file (a closed pipe is [`CliError::closed_pipe`]).
pub fn io_error(file: &str, action: &str, e: std::io::Error) -> CliError {
    if is_broken_pipe(&e) {
        return CliError::closed_pipe();
    }
    CliError::new(format!("{file}: {action}: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::{Error, ErrorKind};

    #[test]
    fn a_broken_pipe_is_quiet_and_other_errors_are_not() {
        let e = io_error(
            "<stdout>",
            "write error",
            Error::from(ErrorKind::BrokenPipe),
        );
        assert!(e.is_quiet());
        assert_eq!(e.code, EXIT_CLOSED_PIPE);
        let e = io_error(
            "out.csv",
            "write error",
            Error::from(ErrorKind::StorageFull),
        );
        assert!(!e.is_quiet());
        assert_eq!(e.code, EXIT_ERROR);
        let wrapped = trajectory_csv::Error::Io {
            file: "<stdout>".into(),
            action: "write error",
            source: Error::from(ErrorKind::BrokenPipe),
        };
        assert!(CliError::from(wrapped).is_quiet());
    }
}
