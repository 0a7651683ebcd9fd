//! [`AtomicOutput`]: an output file that appears only when complete, and that never replaces
//! what is not a regular file.
//!
//! What a path names decides how it is written:
//!
//! * **A regular file, or a name that does not exist yet**: written to a temporary file
//!   `.<name>.tmp-<pid>` beside it, then synced and renamed over it by
//!   [`AtomicOutput::commit`]. Dropped without commit, the temporary file is deleted: a failed
//!   run leaves no output and an existing file untouched. A symbolic link is followed first, so
//!   the link stays a link and the file it points to is the one replaced; a replaced file keeps
//!   its permissions.
//! * **A character device, FIFO, socket or open descriptor** (`/dev/null`, `mkfifo` pipes,
//!   `/dev/stdout`, `/dev/fd/N` as in `-o >(gzip > out.gz)`) is opened and written directly.
//!   Nothing is atomic there: after an error the reader has what was written so far, and
//!   what to do with a partial stream is the reader's business.
//! * `-` is standard output, written directly too.
//! * **A directory, a read-only file, a missing directory** are one-line errors, and nothing
//!   is created or changed.
use crate::error::{Error, Result};
use crate::output_display_name;
use std::fs::{self, File, OpenOptions};
use std::io::{self, Write};
use std::path::{Component, Path, PathBuf};

/// Most symbolic links followed before giving up (as the kernel's `ELOOP` limit).
const MAX_LINKS: usize = 40;

/// An output that appears under its name only when complete, when it is a regular file.
///
/// For a regular file (or a new name), writes go to `.<name>.tmp-<pid>` in the target's
/// directory; [`commit`] syncs and renames it over the target; dropping without commit deletes
/// it. A symbolic link is followed first (the link is kept, the file it points to replaced,
/// with its permissions). For `-` (standard output) and for targets that are not regular files
/// (character devices, FIFOs, sockets, `/dev/fd/N`, `/dev/stdout`), writes go straight to the
/// target and `commit` only flushes: nothing is atomic there, and after an error the reader
/// has what was written so far. A directory, a read-only file or a missing directory is an
/// error from [`AtomicOutput::create`], which then changes nothing.
///
/// [`commit`]: AtomicOutput::commit
#[derive(Debug)]
pub struct AtomicOutput {
    name: String,
    sink: Sink,
}

#[derive(Debug)]
enum Sink {
    Stdout(io::Stdout),
    /// A device, FIFO, socket or descriptor, written in place.
    Direct(File),
    /// A regular file, replaced on commit.
    Replace {
        file: Option<File>,
        temp: PathBuf,
        target: PathBuf,
        committed: bool,
    },
}

/// What the path names, once symbolic links are followed.
enum Target {
    /// Written in place (device, FIFO, socket, descriptor).
    Direct(PathBuf),
    /// A regular file (existing, with its permissions, or to be created).
    Regular(PathBuf, Option<fs::Permissions>),
}

/// A path of an open descriptor (`/dev/fd/N`, `/dev/stdout`, `/proc/self/fd/N`, ...):
/// renaming over such a name would never reach the descriptor.
fn is_descriptor_path(path: &Path) -> bool {
    path.starts_with("/dev/fd")
        || path.starts_with("/proc")
        || ["/dev/stdin", "/dev/stdout", "/dev/stderr"]
            .iter()
            .any(|p| path == Path::new(p))
}

/// The directory a file path is in (`.` for a bare name).
fn parent_dir(path: &Path) -> PathBuf {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Follow the symbolic links of the last component of `path` and classify what it names.
fn resolve(path: &Path, name: &str) -> Result<Target> {
    let mut current = path.to_path_buf();
    for _ in 0..=MAX_LINKS {
        if is_descriptor_path(&current) {
            return Ok(Target::Direct(current));
        }
        let meta = match fs::symlink_metadata(&current) {
            Ok(meta) => meta,
            // Not found, or a parent that is not a directory (`ENOTDIR`).
            Err(e) if e.kind() == io::ErrorKind::NotFound || e.raw_os_error() == Some(20) => {
                let dir = parent_dir(&current);
                return match fs::metadata(&dir) {
                    Ok(m) if m.is_dir() => Ok(Target::Regular(current, None)),
                    Ok(_) => Err(Error::Target {
                        file: name.to_owned(),
                        message: format!("{} is not a directory", dir.display()),
                        kind: io::ErrorKind::Other,
                    }),
                    Err(e) if e.kind() == io::ErrorKind::NotFound => Err(Error::Target {
                        file: name.to_owned(),
                        message: format!("directory {} does not exist", dir.display()),
                        kind: io::ErrorKind::NotFound,
                    }),
                    Err(e) => Err(Error::io(name, "cannot open", e)),
                };
            }
            Err(e) => return Err(Error::io(name, "cannot open", e)),
        };
        let kind = meta.file_type();
        if kind.is_symlink() {
            let link = fs::read_link(&current).map_err(|e| Error::io(name, "cannot open", e))?;
            current = if link.is_absolute() {
                link
            } else {
                parent_dir(&current).join(link)
            };
            continue;
        }
        if kind.is_dir() {
            return Err(Error::invalid(name, "is a directory"));
        }
        if !kind.is_file() {
            return Ok(Target::Direct(current));
        }
        let permissions = meta.permissions();
        if permissions.readonly() {
            return Err(Error::Target {
                file: name.to_owned(),
                message: "is read-only: not replaced".to_owned(),
                kind: io::ErrorKind::PermissionDenied,
            });
        }
        return Ok(Target::Regular(current, Some(permissions)));
    }
    Err(Error::invalid(
        name,
        format!("more than {MAX_LINKS} symbolic links to follow"),
    ))
}

impl AtomicOutput {
    /// Start writing `path` (`-` is standard output).
    pub fn create(path: impl AsRef<Path>) -> Result<AtomicOutput> {
        let path = path.as_ref();
        let name = output_display_name(path);
        if path == Path::new("-") {
            return Ok(AtomicOutput {
                name,
                sink: Sink::Stdout(io::stdout()),
            });
        }
        if path.file_name().is_none()
            || matches!(path.components().next_back(), Some(Component::ParentDir))
        {
            if path.is_dir() {
                return Err(Error::invalid(&name, "is a directory"));
            }
            return Err(Error::invalid(&name, "not a file name"));
        }
        let (target, permissions) = match resolve(path, &name)? {
            Target::Direct(target) => {
                // Truncate as `>` would (no effect on devices and pipes).
                let file = OpenOptions::new()
                    .write(true)
                    .truncate(true)
                    .open(&target)
                    .map_err(|e| Error::io(&name, "cannot open", e))?;
                return Ok(AtomicOutput {
                    name,
                    sink: Sink::Direct(file),
                });
            }
            Target::Regular(target, permissions) => (target, permissions),
        };
        let dir = parent_dir(&target);
        let file_name = target.file_name().unwrap_or(path.as_os_str());
        let base = format!(
            ".{}.tmp-{}",
            file_name.to_string_lossy(),
            std::process::id()
        );
        let mut attempt = 0u32;
        loop {
            let temp = if attempt == 0 {
                dir.join(&base)
            } else {
                dir.join(format!("{base}.{attempt}"))
            };
            match OpenOptions::new().write(true).create_new(true).open(&temp) {
                Ok(file) => {
                    let out = AtomicOutput {
                        name,
                        sink: Sink::Replace {
                            file: Some(file),
                            temp,
                            target,
                            committed: false,
                        },
                    };
                    if let (Some(p), Sink::Replace { file: Some(f), .. }) = (permissions, &out.sink)
                    {
                        // The replacement keeps the replaced file's permissions (dropping
                        // `out` on failure deletes the temporary file).
                        f.set_permissions(p)
                            .map_err(|e| Error::io(&out.name, "cannot set permissions", e))?;
                    }
                    return Ok(out);
                }
                Err(e) if e.kind() == io::ErrorKind::AlreadyExists && attempt < 100 => {
                    attempt += 1;
                }
                Err(e) => return Err(Error::io(&name, "cannot create temporary file", e)),
            }
        }
    }

    /// The name shown in messages (`<stdout>` for `-`).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Whether the output replaces a regular file on commit (`false` for standard output,
    /// devices, FIFOs, sockets and descriptors, which are written in place).
    pub fn is_atomic(&self) -> bool {
        matches!(self.sink, Sink::Replace { .. })
    }

    /// The temporary file being written (`None` when written in place, or after commit).
    pub fn temp_path(&self) -> Option<&Path> {
        match &self.sink {
            Sink::Replace {
                temp,
                committed: false,
                ..
            } => Some(temp),
            _ => None,
        }
    }

    /// Flush; for a regular file also sync and rename the temporary file over the target.
    pub fn commit(mut self) -> Result<()> {
        let name = self.name.clone();
        match &mut self.sink {
            Sink::Stdout(out) => out.flush().map_err(|e| Error::io(&name, "write error", e)),
            Sink::Direct(file) => file.flush().map_err(|e| Error::io(&name, "write error", e)),
            Sink::Replace {
                file,
                temp,
                target,
                committed,
            } => {
                let mut f = file.take().expect("file is open until commit");
                f.flush()
                    .and_then(|()| f.sync_all())
                    .map_err(|e| Error::io(&name, "write error", e))?;
                drop(f);
                fs::rename(&*temp, &*target)
                    .map_err(|e| Error::io(&name, "cannot rename temporary file", e))?;
                *committed = true;
                Ok(())
            }
        }
    }

    fn writer(&mut self) -> &mut dyn Write {
        match &mut self.sink {
            Sink::Stdout(out) => out,
            Sink::Direct(file) => file,
            Sink::Replace { file, .. } => file.as_mut().expect("file is open"),
        }
    }
}

impl Write for AtomicOutput {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.writer().write(buf)
    }

    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        self.writer().write_all(buf)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.writer().flush()
    }
}

impl Drop for AtomicOutput {
    fn drop(&mut self) {
        if let Sink::Replace {
            file,
            temp,
            committed: false,
            ..
        } = &mut self.sink
        {
            drop(file.take());
            let _ = fs::remove_file(&*temp);
        }
    }
}
