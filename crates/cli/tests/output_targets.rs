//! Where `-o` points decides how it is written: every command that writes (`inverse`,
//! `forward`, `generate`, `plot`, `export-urdf`, `reproduce`) into every kind of target.
//!
//! * a regular file through a symbolic link: the link stays a link, the file it points to is
//!   replaced (and keeps its permissions), with the bytes a plain run writes;
//! * a FIFO with a reader: it stays a FIFO and the reader gets the whole output;
//! * a character device (a scratch `/dev/null`, `mknod c 1 3`, made in a temporary directory
//!   when the tests run as root; skipped with the reason otherwise): it stays a device;
//! * an open descriptor (`/dev/stdout` on a pipe): the output arrives on the pipe;
//! * a directory, a read-only file, a missing directory: a one-line error, exit 2, and the
//!   directory is as it was (no temporary file left, the read-only file unchanged).
use std::fs::{self, OpenOptions};
use std::io::Read;
use std::os::unix::fs::{FileTypeExt, OpenOptionsExt, PermissionsExt};
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_rigidtree")
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn temp_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "rigidtree-output-targets-{tag}-{}",
        std::process::id()
    ));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

fn run_in(dir: &Path, args: &[String]) -> Output {
    Command::new(bin())
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .output()
        .expect("run rigidtree")
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[track_caller]
fn assert_ok(out: &Output) {
    assert!(
        out.status.success(),
        "exit {:?}\nstderr: {}",
        out.status.code(),
        stderr(out)
    );
}

/// Exit 2 and exactly the one line `error: <message>`.
#[track_caller]
fn assert_error(out: &Output, message: &str) {
    assert_eq!(out.status.code(), Some(2), "stderr: {}", stderr(out));
    assert_eq!(stderr(out), format!("error: {message}\n"));
}

/// The names in a directory, sorted.
fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// A command that writes one file, given the `-o` argument.
struct Writer {
    name: &'static str,
    /// The extension its output needs (figures are chosen by extension).
    extension: &'static str,
    args: fn(&str) -> Vec<String>,
}

fn strings(args: &[&str]) -> Vec<String> {
    args.iter().map(|s| s.to_string()).collect()
}

/// The input files of the commands, in `dir`: `in.csv` (20 rows of the committed dance) and
/// `fwd.csv` (its torques and state, the input of `forward`).
fn inputs(dir: &Path) {
    let dance = fs::read_to_string(repo().join("data/dance.csv")).unwrap();
    let head: Vec<&str> = dance.lines().take(21).collect();
    fs::write(dir.join("in.csv"), head.join("\n") + "\n").unwrap();
    let out = run_in(
        dir,
        &strings(&[
            "inverse",
            "-m",
            "hoap3-upper",
            "-i",
            "in.csv",
            "-o",
            "fwd.csv",
            "--with-state",
            "--quiet",
        ]),
    );
    assert_ok(&out);
}

fn writers() -> Vec<Writer> {
    vec![
        Writer {
            name: "inverse",
            extension: "csv",
            args: |o| {
                strings(&[
                    "inverse",
                    "-m",
                    "hoap3-upper",
                    "-i",
                    "in.csv",
                    "-o",
                    o,
                    "--quiet",
                ])
            },
        },
        Writer {
            name: "forward",
            extension: "csv",
            args: |o| {
                strings(&[
                    "forward",
                    "-m",
                    "hoap3-upper",
                    "-i",
                    "fwd.csv",
                    "-o",
                    o,
                    "--quiet",
                ])
            },
        },
        Writer {
            name: "generate",
            extension: "csv",
            args: |o| strings(&["generate", "dance", "-o", o, "--quiet"]),
        },
        Writer {
            name: "plot",
            extension: "svg",
            args: |o| strings(&["plot", "-i", "in.csv", "-o", o, "--quiet"]),
        },
        Writer {
            name: "export-urdf",
            extension: "urdf",
            args: |o| strings(&["export-urdf", "-m", "hoap3-upper", "-o", o, "--quiet"]),
        },
    ]
}

/// Per command, what a run into a new regular file writes.
fn reference(dir: &Path, w: &Writer) -> Vec<u8> {
    let name = format!("reference-{}.{}", w.name, w.extension);
    assert_ok(&run_in(dir, &(w.args)(&name)));
    let bytes = fs::read(dir.join(&name)).unwrap();
    assert!(!bytes.is_empty());
    fs::remove_file(dir.join(&name)).unwrap();
    bytes
}

#[test]
fn a_symlink_is_kept_and_its_target_replaced_with_its_permissions() {
    let dir = temp_dir("symlink");
    inputs(&dir);
    for w in writers() {
        let expected = reference(&dir, &w);
        let target = format!("target-{}.{}", w.name, w.extension);
        let link = format!("link-{}.{}", w.name, w.extension);
        fs::write(dir.join(&target), b"old").unwrap();
        fs::set_permissions(dir.join(&target), fs::Permissions::from_mode(0o640)).unwrap();
        std::os::unix::fs::symlink(&target, dir.join(&link)).unwrap();
        let before = listing(&dir);
        assert_ok(&run_in(&dir, &(w.args)(&link)));
        let meta = fs::symlink_metadata(dir.join(&link)).unwrap();
        assert!(
            meta.file_type().is_symlink(),
            "{}: the link was replaced",
            w.name
        );
        assert_eq!(fs::read_link(dir.join(&link)).unwrap(), Path::new(&target));
        assert_eq!(fs::read(dir.join(&target)).unwrap(), expected, "{}", w.name);
        let mode = fs::metadata(dir.join(&target))
            .unwrap()
            .permissions()
            .mode();
        assert_eq!(mode & 0o777, 0o640, "{}: permissions not kept", w.name);
        assert_eq!(listing(&dir), before, "{}: files left behind", w.name);
    }
    let _ = fs::remove_dir_all(&dir);
}

/// `O_NONBLOCK` (Linux): opening a FIFO for writing without a reader fails instead of waiting.
const O_NONBLOCK: i32 = 0o4000;

/// Runs `args` writing into a new FIFO `name` in `dir` while a thread reads it; returns the run
/// and what the reader got.
fn run_into_fifo(dir: &Path, name: &str, args: &[String]) -> (Output, Vec<u8>) {
    let fifo = dir.join(name);
    let made = Command::new("mkfifo").arg(&fifo).status().expect("mkfifo");
    assert!(made.success(), "mkfifo {}", fifo.display());
    let path = fifo.clone();
    let reader = std::thread::spawn(move || {
        let mut bytes = Vec::new();
        fs::File::open(&path)
            .unwrap()
            .read_to_end(&mut bytes)
            .unwrap();
        bytes
    });
    let out = run_in(dir, args);
    if !reader.is_finished() {
        // The command never opened the FIFO: let the reader see an end of file.
        let _ = OpenOptions::new()
            .write(true)
            .custom_flags(O_NONBLOCK)
            .open(&fifo);
    }
    let got = reader.join().unwrap();
    let kind = fs::symlink_metadata(&fifo).unwrap().file_type();
    assert!(kind.is_fifo(), "{name}: no longer a FIFO");
    fs::remove_file(&fifo).unwrap();
    (out, got)
}

#[test]
fn a_fifo_is_written_in_place_and_its_reader_gets_everything() {
    let dir = temp_dir("fifo");
    inputs(&dir);
    for w in writers() {
        let expected = reference(&dir, &w);
        let before = listing(&dir);
        let name = format!("fifo-{}.{}", w.name, w.extension);
        let (out, got) = run_into_fifo(&dir, &name, &(w.args)(&name));
        assert_ok(&out);
        assert_eq!(
            got, expected,
            "{}: the FIFO's reader got other bytes",
            w.name
        );
        assert_eq!(listing(&dir), before, "{}: files left behind", w.name);
    }
    let _ = fs::remove_dir_all(&dir);
}

/// A scratch `/dev/null` in `dir`, or why there is none.
fn scratch_null_device(dir: &Path, name: &str) -> Result<PathBuf, String> {
    let path = dir.join(name);
    let made = Command::new("mknod")
        .arg(&path)
        .args(["c", "1", "3"])
        .output()
        .map_err(|e| format!("mknod not available: {e}"))?;
    if !made.status.success() {
        return Err(format!(
            "mknod c 1 3 failed (root is needed): {}",
            String::from_utf8_lossy(&made.stderr).trim()
        ));
    }
    Ok(path)
}

#[test]
fn a_character_device_stays_a_device() {
    let dir = temp_dir("device");
    inputs(&dir);
    for w in writers() {
        let name = format!("null-{}.{}", w.name, w.extension);
        let device = match scratch_null_device(&dir, &name) {
            Ok(device) => device,
            Err(reason) => {
                eprintln!("SKIPPED a_character_device_stays_a_device: {reason}");
                return;
            }
        };
        let before = listing(&dir);
        assert_ok(&run_in(&dir, &(w.args)(&name)));
        let kind = fs::symlink_metadata(&device).unwrap().file_type();
        assert!(kind.is_char_device(), "{}: the device was replaced", w.name);
        assert_eq!(listing(&dir), before, "{}: files left behind", w.name);
        fs::remove_file(&device).unwrap();
    }
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn an_open_descriptor_is_written_in_place() {
    let dir = temp_dir("descriptor");
    inputs(&dir);
    for w in writers() {
        if w.extension == "svg" {
            continue; // A figure's format comes from its name: `/dev/stdout` has none.
        }
        let expected = reference(&dir, &w);
        let before = listing(&dir);
        let out = run_in(&dir, &(w.args)("/dev/stdout"));
        assert_ok(&out);
        assert_eq!(out.stdout, expected, "{}: stdout", w.name);
        assert_eq!(listing(&dir), before, "{}: files left behind", w.name);
        assert!(fs::symlink_metadata("/dev/stdout")
            .unwrap()
            .file_type()
            .is_symlink());
    }
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn a_directory_a_read_only_file_and_a_missing_directory_are_errors() {
    let dir = temp_dir("refused");
    inputs(&dir);
    for w in writers() {
        let adir = format!("adir.{}", w.extension);
        fs::create_dir(dir.join(&adir)).unwrap();
        let read_only = format!("ro.{}", w.extension);
        fs::write(dir.join(&read_only), b"old").unwrap();
        fs::set_permissions(dir.join(&read_only), fs::Permissions::from_mode(0o444)).unwrap();
        let before = listing(&dir);

        assert_error(
            &run_in(&dir, &(w.args)(&adir)),
            &format!("{adir}: is a directory"),
        );
        assert!(listing(&dir.join(&adir)).is_empty(), "{}", w.name);
        assert_error(
            &run_in(&dir, &(w.args)(&read_only)),
            &format!("{read_only}: is read-only: not replaced"),
        );
        assert_eq!(fs::read(dir.join(&read_only)).unwrap(), b"old");
        let missing = format!("nodir/sub/out.{}", w.extension);
        assert_error(
            &run_in(&dir, &(w.args)(&missing)),
            &format!("{missing}: directory nodir/sub does not exist"),
        );
        assert_eq!(listing(&dir), before, "{}: files left behind", w.name);
        fs::remove_dir(dir.join(&adir)).unwrap();
        fs::remove_file(dir.join(&read_only)).unwrap();
    }
    let _ = fs::remove_dir_all(&dir);
}

/// `reproduce --quick` writes a directory of files: a symlinked one is replaced through its
/// link, a FIFO gets its bytes, a character device stays one (when the tests run as root).
#[test]
fn reproduce_writes_through_links_fifos_and_devices() {
    let dir = temp_dir("reproduce");
    let out_dir = dir.join("out");
    fs::create_dir(&out_dir).unwrap();
    fs::write(dir.join("report-target.md"), b"old").unwrap();
    std::os::unix::fs::symlink("../report-target.md", out_dir.join("report.md")).unwrap();
    let device = scratch_null_device(&out_dir, "walk_zmp.svg");
    if let Err(reason) = &device {
        eprintln!("SKIPPED the character-device part of reproduce_writes_through_links_fifos_and_devices: {reason}");
    }
    let args = strings(&[
        "reproduce",
        "--out",
        "out",
        "--quick",
        "--svg-only",
        "--quiet",
    ]);
    let (out, summary) = run_into_fifo(&dir, "out/summary.json", &args);
    assert_ok(&out);
    let link = fs::symlink_metadata(out_dir.join("report.md")).unwrap();
    assert!(
        link.file_type().is_symlink(),
        "report.md: the link was replaced"
    );
    let report = fs::read_to_string(dir.join("report-target.md")).unwrap();
    assert!(report.starts_with('#'), "report.md's target: {report:?}");
    let summary = String::from_utf8(summary).unwrap();
    assert!(
        summary.trim_start().starts_with('{') && summary.contains("\"dance\""),
        "{summary}"
    );
    if let Ok(device) = device {
        let kind = fs::symlink_metadata(device).unwrap().file_type();
        assert!(
            kind.is_char_device(),
            "walk_zmp.svg: the device was replaced"
        );
    }
    let _ = fs::remove_dir_all(&dir);
}
