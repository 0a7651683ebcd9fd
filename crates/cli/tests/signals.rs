//! SIGINT and SIGTERM in the middle of a run: exit code 130, the temporary output removed, an
//! existing output untouched (Ctrl-C on a terminal is in terminal.rs).
mod common;
use common::*;

/// Streams rows into `rigidtree inverse` on standard input without end, then sends `signal`
/// once the output has grown: the process exits with 130, removes its temporary file and
/// leaves the existing output alone.
fn interrupted_by(signal: &str) {
    let dir = temp_dir(&format!("signal-{signal}"));
    let target = dir.join("out.csv");
    fs::write(&target, "keep me\n").unwrap();
    let text = upper_csv(500);
    let (header, body) = text.split_once('\n').unwrap();
    let (header, body) = (format!("{header}\n"), body.to_string());
    let mut child = Command::new(bin())
        .args([
            "inverse",
            "-m",
            "hoap3-upper",
            "-i",
            "-",
            "-o",
            s(&target),
            "--chunk-rows",
            "64",
        ])
        .stdin(Stdio::piped())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stdin = child.stdin.take().unwrap();
    let feeder = std::thread::spawn(move || {
        if stdin.write_all(header.as_bytes()).is_err() {
            return;
        }
        let start = Instant::now();
        while start.elapsed() < Duration::from_secs(60) {
            if stdin.write_all(body.as_bytes()).is_err() {
                return;
            }
        }
    });
    // Wait for the temporary output to hold rows.
    let start = Instant::now();
    let temp = loop {
        let found = entries(&dir)
            .into_iter()
            .find(|e| e.starts_with(".out.csv.tmp"))
            .map(|e| dir.join(e));
        if let Some(t) = found {
            if fs::metadata(&t).map(|m| m.len() > 100_000).unwrap_or(false) {
                break t;
            }
        }
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "no output growing"
        );
        std::thread::sleep(Duration::from_millis(20));
    };
    let status = Command::new("kill")
        .args([&format!("-{signal}"), &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let out = child.wait_with_output().unwrap();
    feeder.join().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{err}");
    assert!(err.contains("interrupted"), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(!temp.exists(), "temporary file left");
    assert_eq!(fs::read_to_string(&target).unwrap(), "keep me\n");
    assert_eq!(entries(&dir), vec!["out.csv".to_string()]);
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn sigint_mid_run_removes_the_temporary_output() {
    interrupted_by("INT");
}

#[test]
fn sigterm_mid_run_removes_the_temporary_output() {
    interrupted_by("TERM");
}
