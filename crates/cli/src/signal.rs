//! SIGINT / SIGTERM (and SIGHUP): one signal ends any run.
//!
//! The handler (a thread of the `ctrlc` crate, not an async-signal context) deletes the
//! registered temporary files (see [`register_temp`]), says `error: interrupted: no output
//! written` and exits with code 130 itself, so that a command blocked in `read()` on a terminal
//! or a pipe, or busy in a generator, ends at once. It also sets a flag that long-running work
//! checks between chunks ([`check`]); a command that sees it first ends through the same
//! [`exit_interrupted`], so the message is printed once.
use crate::error::CliError;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

static INTERRUPTED: AtomicBool = AtomicBool::new(false);
static TEMP_FILES: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
/// Held by the one thread that ends the process after a signal.
static EXITING: Mutex<()> = Mutex::new(());

/// Installs the handler (once, at start-up). Failure to install is not fatal.
pub fn install() {
    let _ = ctrlc::set_handler(|| {
        INTERRUPTED.store(true, Ordering::SeqCst);
        exit_interrupted();
    });
}

/// Removes the registered temporary files, prints the message and exits with code 130. A
/// second caller (the handler and the main thread at once) waits here until the process ends.
pub fn exit_interrupted() -> ! {
    let _guard = EXITING.lock();
    remove_temp_files();
    crate::stdio::eprint_line(&format!("error: {}", CliError::interrupted()));
    std::process::exit(crate::error::EXIT_INTERRUPTED);
}

/// Whether a signal arrived.
pub fn interrupted() -> bool {
    INTERRUPTED.load(Ordering::Relaxed)
}

/// `Err(interrupted)` once a signal arrived.
pub fn check() -> Result<(), CliError> {
    if interrupted() {
        Err(CliError::interrupted())
    } else {
        Ok(())
    }
}

fn remove_temp_files() {
    let files = match TEMP_FILES.lock() {
        Ok(files) => files,
        Err(poisoned) => poisoned.into_inner(),
    };
    for f in files.iter() {
        let _ = std::fs::remove_file(f);
    }
}

/// Remembers a temporary file for the clean-up on a signal, until the guard is dropped.
pub struct TempGuard(Option<PathBuf>);

/// Registers `path` (if any) for clean-up on a signal.
pub fn register_temp(path: Option<&std::path::Path>) -> TempGuard {
    let path = path.map(|p| p.to_path_buf());
    if let (Some(p), Ok(mut files)) = (&path, TEMP_FILES.lock()) {
        files.push(p.clone());
    }
    TempGuard(path)
}

impl Drop for TempGuard {
    fn drop(&mut self) {
        if let (Some(p), Ok(mut files)) = (&self.0, TEMP_FILES.lock()) {
            files.retain(|f| f != p);
        }
    }
}
