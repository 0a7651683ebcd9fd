//! SIGINT / SIGTERM (and SIGHUP): a flag that long-running work checks between chunks.
//!
//! The first signal only sets the flag: the running command stops at its next check, drops its
//! [`AtomicOutput`](rigidtree_trajectory::AtomicOutput)s (which deletes their temporary
//! files) and exits with code 130. A second signal, for work that does not get to a check
//! soon enough, deletes the registered temporary files itself and exits with 130 at once.
use crate::error::CliError;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

static INTERRUPTED: AtomicBool = AtomicBool::new(false);
static TEMP_FILES: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

/// Installs the handler (once, at start-up). Failure to install is not fatal.
pub fn install() {
    let _ = ctrlc::set_handler(|| {
        if INTERRUPTED.swap(true, Ordering::SeqCst) {
            remove_temp_files();
            eprintln!("error: interrupted");
            std::process::exit(crate::error::EXIT_INTERRUPTED);
        }
    });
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
    if let Ok(files) = TEMP_FILES.lock() {
        for f in files.iter() {
            let _ = std::fs::remove_file(f);
        }
    }
}

/// Remembers a temporary file for the second-signal clean-up, until the guard is dropped.
pub struct TempGuard(Option<PathBuf>);

/// Registers `path` (if any) for clean-up on a second signal.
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
