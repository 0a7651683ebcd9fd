//! Helpers shared by the test files of the `rigidtree` binary (one file per command): running it,
//! checking its errors, random states and trajectories, a small URDF; standard output into a closed
//! pipe, and standard input on a pseudo-terminal (with the child as the session leader, so that
//! a Ctrl-C typed on the terminal reaches it as SIGINT).
#![allow(dead_code, unused_imports)] // each test file uses a part
                                     // What the test files use, imported once here (`use common::*`).
pub use rigidtree_trajectory::{read_trajectory, write_trajectory, Trajectory};
pub use spatial::model::urdf;
pub use spatial::random::Rng;
pub use spatial::{aba, crba, rnea, Data, Model};
pub use std::fs;
use std::fs::File;
pub use std::io::Write;
use std::os::fd::{FromRawFd, OwnedFd};
use std::os::unix::process::CommandExt;
pub use std::path::{Path, PathBuf};
pub use std::process::{Child, Command, Output, Stdio};
pub use std::time::{Duration, Instant};

/// The write end of a pipe whose read end is already closed: the first write fails with
/// `EPIPE` (the test harness ignores SIGPIPE, and so does the child, as every Rust program).
pub fn closed_pipe() -> Stdio {
    let (reader, writer) = std::io::pipe().expect("pipe");
    drop(reader);
    Stdio::from(writer)
}

/// A pseudo-terminal: the master side (the "keyboard and screen") and the slave side (the
/// terminal the child sees).
pub struct Pty {
    pub master: File,
    pub slave: OwnedFd,
}

/// Opens a pseudo-terminal.
pub fn pty() -> Pty {
    let (mut master, mut slave) = (-1, -1);
    // SAFETY: openpty fills the two descriptors; the null pointers ask for no name, default
    // terminal settings and no window size.
    let r = unsafe {
        libc::openpty(
            &mut master,
            &mut slave,
            std::ptr::null_mut(),
            std::ptr::null(),
            std::ptr::null(),
        )
    };
    assert_eq!(r, 0, "openpty: {}", std::io::Error::last_os_error());
    // SAFETY: both descriptors were just opened and are owned by nobody else.
    unsafe {
        Pty {
            master: File::from_raw_fd(master),
            slave: OwnedFd::from_raw_fd(slave),
        }
    }
}

/// Starts `rigidtree args` with standard input on a new pseudo-terminal that is its controlling
/// terminal (a new session), standard output and error piped.
pub fn spawn_on_terminal(args: &[&str], dir: &std::path::Path) -> (Child, Pty) {
    let pty = pty();
    let stdin = pty.slave.try_clone().expect("dup");
    let mut command = Command::new(bin());
    command
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::from(stdin))
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    // SAFETY: only async-signal-safe calls between fork and exec.
    unsafe {
        command.pre_exec(|| {
            if libc::setsid() < 0 || libc::ioctl(0, libc::TIOCSCTTY as _, 0) < 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    let child = command.spawn().expect("spawn rigidtree");
    (child, pty)
}

/// Types Ctrl-C on the terminal (the line discipline sends SIGINT to the foreground group).
pub fn type_ctrl_c(pty: &mut Pty) {
    pty.master.write_all(&[3]).expect("write to the terminal");
    pty.master.flush().expect("flush");
}

pub fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_rigidtree")
}

pub fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

pub fn run(args: &[&str]) -> Output {
    Command::new(bin())
        .args(args)
        .stdin(Stdio::null())
        .output()
        .expect("run rigidtree")
}

pub fn run_in(args: &[&str], stdin: &[u8]) -> Output {
    let mut child = Command::new(bin())
        .args(args)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("spawn rigidtree");
    let mut input = child.stdin.take().unwrap();
    let data = stdin.to_vec();
    let feeder = std::thread::spawn(move || {
        let _ = input.write_all(&data);
    });
    let out = child.wait_with_output().unwrap();
    feeder.join().unwrap();
    out
}

pub fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

pub fn stdout(out: &Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[track_caller]
pub fn assert_ok(out: &Output) {
    assert!(
        out.status.success(),
        "exit {:?}\nstderr: {}\nstdout: {}",
        out.status.code(),
        stderr(out),
        stdout(out)
    );
    assert!(!stderr(out).contains("panicked"), "{}", stderr(out));
}

/// Exit code 2, a single `error: ` line containing every needle, no panic.
#[track_caller]
pub fn assert_error(out: &Output, needles: &[&str]) {
    let err = stderr(out);
    assert_eq!(out.status.code(), Some(2), "stderr: {err}");
    assert!(!err.contains("panicked"), "{err}");
    let lines: Vec<&str> = err.lines().filter(|l| !l.starts_with("warning:")).collect();
    assert_eq!(lines.len(), 1, "expected one line, got: {err}");
    assert!(lines[0].starts_with("error: "), "{err}");
    for n in needles {
        assert!(lines[0].contains(n), "{n:?} not in {err:?}");
    }
}

pub fn temp_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rigidtree-cli-{tag}-{}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

pub fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

pub fn builtin(name: &str) -> Model {
    hoap3::models::builtin(name).unwrap()
}

/// Random states within the joint limits: `(q, qd, qdd)`, each `rows × n` row-major.
pub fn states(model: &Model, rows: usize, seed: u64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut rng = Rng::new(seed);
    let (mut q, mut qd, mut qdd) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..rows {
        for b in model.bodies() {
            let [lo, hi] = b.limits.position.unwrap_or([-1.5, 1.5]);
            q.push(rng.range(lo, hi));
            qd.push(rng.range(-1.0, 1.0));
            qdd.push(rng.range(-2.0, 2.0));
        }
    }
    (q, qd, qdd)
}

/// A trajectory with `time`, then the given quantities' columns (joint order reversed, to
/// check that inputs are found by name), and an extra column nobody asks for.
pub fn trajectory(model: &Model, quantities: &[(&str, &[f64])], rows: usize) -> Trajectory {
    let n = model.dof();
    let joints: Vec<&str> = model.joint_names().collect();
    let mut columns = vec!["comment_number".to_string()];
    for (name, _) in quantities {
        for j in joints.iter().rev() {
            columns.push(format!("{name}:{j}"));
        }
    }
    let mut data = Vec::new();
    for r in 0..rows {
        data.push(r as f64 * 0.5);
        for (_, values) in quantities {
            for k in (0..n).rev() {
                data.push(values[r * n + k]);
            }
        }
    }
    Trajectory {
        time: Some((0..rows).map(|r| r as f64 * 0.01).collect()),
        root: None,
        contacts: None,
        columns,
        data,
    }
}

pub fn column(t: &Trajectory, name: &str) -> Vec<f64> {
    t.column(name).unwrap_or_else(|| panic!("no column {name}"))
}

/// `rows × n` values of `quantity` in model joint order.
pub fn values(t: &Trajectory, model: &Model, quantity: &str) -> Vec<f64> {
    let cols: Vec<Vec<f64>> = model
        .joint_names()
        .map(|j| column(t, &format!("{quantity}:{j}")))
        .collect();
    let rows = t.rows();
    let mut out = Vec::with_capacity(rows * model.dof());
    for r in 0..rows {
        for c in &cols {
            out.push(c[r]);
        }
    }
    out
}

pub const ARM_URDF: &str = r#"<?xml version="1.0"?>
<robot name="arm4">
  <link name="base">
    <inertial><origin xyz="0 0 0.05"/><mass value="2"/>
      <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial>
  </link>
  <link name="upper">
    <inertial><origin xyz="0 0 0.1" rpy="0.1 0 0"/><mass value="1"/>
      <inertia ixx="0.01" ixy="0.001" ixz="0" iyy="0.012" iyz="0" izz="0.008"/></inertial>
  </link>
  <link name="fore">
    <inertial><origin xyz="0.05 0 0"/><mass value="0.7"/>
      <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.005" iyz="0" izz="0.005"/></inertial>
  </link>
  <link name="slider">
    <inertial><origin xyz="0 0 0.02"/><mass value="0.3"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial>
  </link>
  <link name="tip"/>
  <link name="head">
    <inertial><origin xyz="0 0 0.03"/><mass value="0.5"/>
      <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/></inertial>
  </link>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="upper"/>
    <origin xyz="0 0 0.1" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="10" velocity="3"/>
  </joint>
  <joint name="elbow" type="continuous">
    <parent link="upper"/><child link="fore"/>
    <origin xyz="0 0 0.2" rpy="0 0.3 0"/><axis xyz="1 0 0"/>
  </joint>
  <joint name="slide" type="prismatic">
    <parent link="fore"/><child link="slider"/>
    <origin xyz="0.1 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-0.1" upper="0.1" effort="50" velocity="1"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="slider"/><child link="tip"/><origin xyz="0 0 0.05"/>
  </joint>
  <joint name="pan" type="revolute">
    <parent link="base"/><child link="head"/>
    <origin xyz="0.05 0 0.12"/><axis xyz="0 0.6 0.8"/>
    <limit lower="-1" upper="1" effort="5" velocity="2"/>
  </joint>
</robot>
"#;

pub fn write_urdf(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    fs::write(&p, text).unwrap();
    p
}

/// A valid 8-DoF input (hoap3-upper), as text.
pub fn upper_csv(rows: usize) -> String {
    let model = builtin("hoap3-upper");
    let (q, qd, qdd) = states(&model, rows, 2);
    let t = trajectory(&model, &[("q", &q), ("qd", &qd), ("qdd", &qdd)], rows);
    let mut buf = Vec::new();
    rigidtree_trajectory::write_trajectory_to(&mut buf, "x", &t).unwrap();
    String::from_utf8(buf).unwrap()
}

/// Largest difference relative to the vector's max-norm (at least 1).
pub fn rel_err(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
        / scale
}

/// The JSON data element of an `animate` page.
pub fn page_data(html: &str) -> serde_json::Value {
    let start = html
        .find(r#"<script id="rt-data" type="application/json">"#)
        .expect("the data element");
    let rest = &html[start..];
    let open = rest.find('>').unwrap() + 1;
    let close = rest.find("</script>").unwrap();
    serde_json::from_str(&rest[open..close]).expect("the data is JSON")
}

/// Decodes standard base64 (with `=` padding), as the page stores its pose arrays.
pub fn unbase64(s: &str) -> Vec<u8> {
    let value = |c: u8| match c {
        b'A'..=b'Z' => c - b'A',
        b'a'..=b'z' => c - b'a' + 26,
        b'0'..=b'9' => c - b'0' + 52,
        b'+' => 62,
        b'/' => 63,
        _ => panic!("not base64: {c}"),
    };
    let mut out = Vec::new();
    for chunk in s.as_bytes().chunks(4) {
        let pad = chunk.iter().filter(|&&c| c == b'=').count();
        let n = chunk
            .iter()
            .map(|&c| if c == b'=' { 0 } else { u32::from(value(c)) })
            .fold(0u32, |n, v| (n << 6) | v);
        let bytes = [(n >> 16) as u8, (n >> 8) as u8, n as u8];
        out.extend_from_slice(&bytes[..3 - pad]);
    }
    out
}
