//! A closed standard output ends every command quietly, as Unix tools do: no message, no panic,
//! exit code 141 (128 + SIGPIPE) when a write failed, 0 when the output fitted in the pipe before
//! the reader went away. Each command runs 20 times into a pipe whose reader takes 10 bytes and
//! closes it (`| head -c 10`), and once into a pipe already closed.
mod common;
use common::{bin, closed_pipe};
use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn dance() -> String {
    repo().join("data/dance.csv").to_string_lossy().into_owned()
}

/// The commands that write to standard output.
fn commands() -> Vec<Vec<String>> {
    let d = dance();
    let v = |a: &[&str]| a.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    vec![
        v(&["info", "-m", "hoap3-right"]),
        v(&["info", "-m", "hoap3-right", "--format", "json"]),
        v(&["validate", "-m", "hoap3-upper", "-i", &d]),
        v(&[
            "validate",
            "-m",
            "hoap3-upper",
            "-i",
            &d,
            "--format",
            "json",
        ]),
        v(&["inverse", "-m", "hoap3-upper", "-i", &d, "-o", "-"]),
        v(&["inverse", "-m", "hoap3-upper", "-i", &d, "--with-state"]),
        v(&[
            "bench",
            "-m",
            "hoap3-upper",
            "--batch",
            "8",
            "--rounds",
            "1",
            "--round-ms",
            "1",
        ]),
        v(&[
            "bench",
            "-m",
            "hoap3-upper",
            "--batch",
            "8",
            "--rounds",
            "1",
            "--round-ms",
            "1",
            "--format",
            "json",
        ]),
        v(&["generate", "dance", "-o", "-"]),
        v(&["export-urdf", "-m", "hoap3-right", "-o", "-", "--quiet"]),
        v(&["--help"]),
        v(&["inverse", "--help"]),
    ]
}

/// `forward` reads torques: the output of `inverse --with-state`.
fn forward_input(dir: &Path) -> String {
    let path = dir.join("tau.csv");
    let out = Command::new(bin())
        .args([
            "inverse",
            "-m",
            "hoap3-upper",
            "-i",
            &dance(),
            "--with-state",
            "-o",
        ])
        .arg(&path)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    path.to_string_lossy().into_owned()
}

fn check(args: &[String], code: Option<i32>, stderr: &[u8], allowed: &[i32], what: &str) {
    let err = String::from_utf8_lossy(stderr);
    assert!(
        err.is_empty(),
        "{args:?} ({what}): stderr must be empty, got {err:?}"
    );
    assert!(
        code.is_some_and(|c| allowed.contains(&c)),
        "{args:?} ({what}): exit code {code:?}, expected one of {allowed:?}"
    );
}

#[test]
fn every_command_into_a_pipe_closed_after_10_bytes_ends_quietly_20_times() {
    let dir = std::env::temp_dir().join(format!("rigidtree-pipe-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut all = commands();
    let tau = forward_input(&dir);
    all.push(
        ["forward", "-m", "hoap3-upper", "-i", &tau, "-o", "-"]
            .iter()
            .map(|s| s.to_string())
            .collect(),
    );
    for args in &all {
        for _ in 0..20 {
            let mut child = Command::new(bin())
                .args(args)
                .stdin(Stdio::null())
                .stdout(Stdio::piped())
                .stderr(Stdio::piped())
                .spawn()
                .unwrap();
            let mut stdout = child.stdout.take().unwrap();
            let mut head = [0u8; 10];
            stdout.read_exact(&mut head).unwrap();
            drop(stdout);
            let out = child.wait_with_output().unwrap();
            check(
                args,
                out.status.code(),
                &out.stderr,
                &[0, 141],
                "closed after 10 bytes",
            );
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn every_command_into_a_closed_pipe_exits_141_without_a_word() {
    let dir = std::env::temp_dir().join(format!("rigidtree-closed-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut all = commands();
    let tau = forward_input(&dir);
    all.push(
        ["forward", "-m", "hoap3-upper", "-i", &tau, "-o", "-"]
            .iter()
            .map(|s| s.to_string())
            .collect(),
    );
    for args in &all {
        let out = Command::new(bin())
            .args(args)
            .stdin(Stdio::null())
            .stdout(closed_pipe())
            .stderr(Stdio::piped())
            .output()
            .unwrap();
        check(
            args,
            out.status.code(),
            &out.stderr,
            &[141],
            "closed before the start",
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
