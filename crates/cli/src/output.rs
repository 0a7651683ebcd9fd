//! Outputs that appear only when complete: [`AtomicOutput`] plus the signal clean-up.
use crate::error::CliError;
use crate::signal;
use rigidtree_trajectory::AtomicOutput;
use std::io::{self, Write};
use std::path::Path;

/// A file (or `-`, standard output) written through a temporary file beside it and renamed
/// into place by [`Output::commit`]; dropped without commit, it leaves nothing behind.
pub struct Output {
    out: AtomicOutput,
    _guard: signal::TempGuard,
}

impl Output {
    /// Starts writing `path`.
    pub fn create(path: impl AsRef<Path>) -> Result<Output, CliError> {
        let out = AtomicOutput::create(path)?;
        let guard = signal::register_temp(out.temp_path());
        Ok(Output { out, _guard: guard })
    }

    /// The display name (`<stdout>` for `-`).
    pub fn name(&self) -> String {
        self.out.name().to_owned()
    }

    /// Renames the temporary file over the target, unless a signal arrived.
    pub fn commit(self) -> Result<(), CliError> {
        signal::check()?;
        self.out.commit()?;
        Ok(())
    }
}

impl Write for Output {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.out.write(buf)
    }
    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        self.out.write_all(buf)
    }
    fn flush(&mut self) -> io::Result<()> {
        self.out.flush()
    }
}

/// Writes `bytes` to `path` atomically.
pub fn write_file(path: impl AsRef<Path>, bytes: &[u8]) -> Result<(), CliError> {
    let mut out = Output::create(path)?;
    let name = out.name();
    out.write_all(bytes)
        .map_err(|e| crate::error::io_error(&name, "write error", e))?;
    out.commit()
}
