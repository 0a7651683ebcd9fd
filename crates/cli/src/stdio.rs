//! Standard output and standard error without panics.
//!
//! `print!` panics when standard output is a closed pipe (`rigidtree info | head -c 10`);
//! [`print`] returns [`CliError::closed_pipe`] instead, so that the command ends quietly with
//! exit code 141. Messages on standard error are written by [`eprint_line`], which ignores a
//! closed standard error (there is nowhere left to say anything).
use crate::error::{io_error, CliError};
use std::io::Write;

/// Writes `text` to standard output and flushes it.
pub fn print(text: &str) -> Result<(), CliError> {
    let mut out = std::io::stdout().lock();
    out.write_all(text.as_bytes())
        .and_then(|()| out.flush())
        .map_err(|e| io_error("<stdout>", "write error", e))
}

/// Writes `line` and a line break to standard error; a failure is ignored.
pub fn eprint_line(line: &str) {
    let mut err = std::io::stderr().lock();
    let _ = err.write_all(line.as_bytes());
    let _ = err.write_all(b"\n");
    let _ = err.flush();
}
