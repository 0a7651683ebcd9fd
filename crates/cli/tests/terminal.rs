//! `rigidtree` with a terminal on standard input: without `-i` the streaming commands fail at
//! once instead of waiting for a CSV typed by hand, and one Ctrl-C ends any run (also one
//! blocked in `read()` on the terminal, or busy in a generator) with exit code 130 and nothing
//! left behind. The terminal is a real pseudo-terminal and Ctrl-C is typed on it.
mod common;
use common::{spawn_on_terminal, type_ctrl_c};
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Output;
use std::time::{Duration, Instant};

fn temp_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rigidtree-tty-{tag}-{}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

fn entries(dir: &std::path::Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Waits for the child at most `limit`; kills it (and fails) after that.
fn wait(mut child: std::process::Child, limit: Duration) -> (Output, Duration) {
    let start = Instant::now();
    loop {
        if child.try_wait().unwrap().is_some() {
            return (child.wait_with_output().unwrap(), start.elapsed());
        }
        if start.elapsed() > limit {
            let _ = child.kill();
            let out = child.wait_with_output().unwrap();
            panic!(
                "still running after {limit:?}; stderr: {}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

#[test]
fn no_input_on_a_terminal_is_an_error_at_once() {
    let dir = temp_dir("no-input");
    for args in [
        &["inverse", "-m", "hoap3-upper", "-o", "out.csv"][..],
        &["forward", "-m", "hoap3-upper", "-o", "out.csv"],
        &["validate", "-m", "hoap3-upper"],
    ] {
        let (child, _pty) = spawn_on_terminal(args, &dir);
        let (out, took) = wait(child, Duration::from_secs(20));
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert_eq!(
            err, "error: no input: pass -i FILE, or pipe a CSV\n",
            "{args:?}"
        );
        assert!(out.stdout.is_empty(), "{args:?}");
        assert!(took < Duration::from_secs(10), "{args:?} took {took:?}");
        assert!(entries(&dir).is_empty(), "{args:?}: {:?}", entries(&dir));
    }
    let _ = fs::remove_dir_all(&dir);
}

/// Starts `args` on a terminal, waits `after`, types Ctrl-C once: the run ends within a few
/// seconds with exit code 130 and the one-line message, `out.csv` keeps its content and no
/// temporary file is left.
fn one_ctrl_c_ends(tag: &str, args: &[&str], after: Duration) {
    let dir = temp_dir(tag);
    fs::write(dir.join("out.csv"), "keep me\n").unwrap();
    let (child, mut pty) = spawn_on_terminal(args, &dir);
    std::thread::sleep(after);
    type_ctrl_c(&mut pty);
    let (out, took) = wait(child, Duration::from_secs(30));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{args:?}: {err}");
    assert_eq!(err, "error: interrupted: no output written\n", "{args:?}");
    assert!(
        took < Duration::from_secs(5),
        "{args:?}: ended {took:?} after Ctrl-C"
    );
    assert_eq!(
        fs::read_to_string(dir.join("out.csv")).unwrap(),
        "keep me\n"
    );
    assert_eq!(entries(&dir), vec!["out.csv".to_string()], "{args:?}");
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn one_ctrl_c_ends_a_run_blocked_reading_the_terminal() {
    // `-i -` asks for the terminal explicitly: the reader blocks in read() on it.
    one_ctrl_c_ends(
        "read",
        &["inverse", "-m", "hoap3-upper", "-i", "-", "-o", "out.csv"],
        Duration::from_millis(500),
    );
}

#[test]
fn one_ctrl_c_ends_a_generator() {
    // A long walk (40 steps): the generator computes for many seconds without a check.
    one_ctrl_c_ends(
        "walk",
        &["generate", "walk", "--steps", "40", "-o", "out.csv"],
        Duration::from_millis(500),
    );
}

/// Everything written to the terminal's screen until the child ends.
fn screen(pty: common::Pty, child: std::process::Child) -> (Output, String) {
    use std::io::Read;
    let common::Pty { mut master, slave } = pty;
    let reader = std::thread::spawn(move || {
        let mut text = Vec::new();
        let mut buf = [0u8; 4096];
        // EIO once the child has closed its side of the terminal.
        while let Ok(n) = master.read(&mut buf) {
            if n == 0 {
                break;
            }
            text.extend_from_slice(&buf[..n]);
        }
        String::from_utf8_lossy(&text).into_owned()
    });
    let (out, _) = wait(child, Duration::from_secs(60));
    drop(slave);
    (out, reader.join().unwrap())
}

#[test]
fn a_summary_line_follows_a_run_on_a_terminal_unless_quiet() {
    let dir = temp_dir("summary");
    let dance = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/dance.csv");
    let rows = fs::read_to_string(&dance).unwrap().lines().count() - 1;
    for quiet in [false, true] {
        let pty = common::pty();
        let mut command = std::process::Command::new(common::bin());
        command
            .args(["inverse", "-m", "hoap3-upper", "-o", "out.csv", "-i"])
            .arg(&dance)
            .current_dir(&dir)
            .stdin(std::process::Stdio::null())
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::from(pty.slave.try_clone().unwrap()));
        if quiet {
            command.arg("--quiet");
        }
        let child = command.spawn().unwrap();
        // The command holds a copy of the terminal: without dropping it, the screen never ends.
        drop(command);
        let (out, screen) = screen(pty, child);
        assert_eq!(out.status.code(), Some(0), "{screen}");
        let line = screen
            .lines()
            .find(|l| l.starts_with("rigidtree: "))
            .map(str::to_string);
        if quiet {
            assert_eq!(line, None, "{screen:?}");
        } else {
            let line = line.unwrap_or_else(|| panic!("no summary in {screen:?}"));
            assert!(
                line.starts_with(&format!("rigidtree: {rows} rows in "))
                    && line.ends_with(" rows/s)"),
                "{line:?}"
            );
        }
    }
    let _ = fs::remove_dir_all(&dir);
}
