//! End-to-end tests of the `rigidtree` binary: every command, on built-in models, on a small
//! URDF written here and on `models/hoap3.urdf`; round trips; the per-row `root` column; URDF
//! export; the bad-input matrix (exit code 2, one-line messages, no panic, nothing left
//! behind); interruption by a signal.
use rigidtree_trajectory::{read_trajectory, write_trajectory, Trajectory};
use spatial::model::urdf;
use spatial::random::Rng;
use spatial::{aba, crba, rnea, Data, Model};
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_rigidtree")
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn run(args: &[&str]) -> Output {
    Command::new(bin())
        .args(args)
        .stdin(Stdio::null())
        .output()
        .expect("run rigidtree")
}

fn run_in(args: &[&str], stdin: &[u8]) -> Output {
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

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn stdout(out: &Output) -> String {
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[track_caller]
fn assert_ok(out: &Output) {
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
fn assert_error(out: &Output, needles: &[&str]) {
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

fn temp_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rigidtree-cli-{tag}-{}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn builtin(name: &str) -> Model {
    hoap3::models::builtin(name).unwrap()
}

/// Random states within the joint limits: `(q, qd, qdd)`, each `rows × n` row-major.
fn states(model: &Model, rows: usize, seed: u64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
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
fn trajectory(model: &Model, quantities: &[(&str, &[f64])], rows: usize) -> Trajectory {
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
        columns,
        data,
    }
}

fn column(t: &Trajectory, name: &str) -> Vec<f64> {
    t.column(name).unwrap_or_else(|| panic!("no column {name}"))
}

/// `rows × n` values of `quantity` in model joint order.
fn values(t: &Trajectory, model: &Model, quantity: &str) -> Vec<f64> {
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

const ARM_URDF: &str = r#"<?xml version="1.0"?>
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

fn write_urdf(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    fs::write(&p, text).unwrap();
    p
}

// -------------------------------------------------------------------------------------------
// Help, info
// -------------------------------------------------------------------------------------------

#[test]
fn help_for_every_command() {
    assert_ok(&run(&["--help"]));
    for c in [
        "inverse",
        "forward",
        "validate",
        "info",
        "export-urdf",
        "generate",
        "plot",
        "reproduce",
        "bench",
    ] {
        let out = run(&[c, "--help"]);
        assert_ok(&out);
        assert!(stdout(&out).contains("Usage: rigidtree"), "{c}");
    }
    for c in ["walk", "dance"] {
        let out = run(&["generate", c, "--help"]);
        assert_ok(&out);
        assert!(stdout(&out).contains("--output"));
    }
    let out = run(&["generate", "walk", "--help"]);
    for flag in [
        "--steps",
        "--step-length",
        "--com-height",
        "--preview",
        "--swing-height",
        "--single-support",
        "--double-support",
        "--period",
    ] {
        assert!(stdout(&out).contains(flag), "{flag}");
    }
}

#[test]
fn info_describes_builtins_and_files() {
    let out = run(&["info", "--model", "hoap3-right"]);
    assert_ok(&out);
    let text = stdout(&out);
    assert!(text.contains("degrees of freedom: 23"));
    assert!(text.contains("root (fixed to the world): R_FOOT"));
    assert!(text.contains("gravity: (0, 0, -9.81)"));
    assert!(text.contains("R_LFE_R_KN_joint"));
    assert!(text.contains("centre of mass at q = 0"));
    assert!(text.contains("L_FOOT on"));

    let out = run(&["info", "-m", "hoap3-upper", "--format", "json"]);
    assert_ok(&out);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["dof"], 8);
    assert_eq!(v["root"], "CHEST");
    let m = builtin("hoap3-upper");
    assert!((v["total_mass"].as_f64().unwrap() - m.total_mass()).abs() < 1e-12);
    assert_eq!(v["bodies"][0]["joint"], "CHEST_R_SFE_joint");

    let dir = temp_dir("info");
    let urdf = write_urdf(&dir, "arm.urdf", ARM_URDF);
    let out = run(&["info", "-m", s(&urdf)]);
    assert_ok(&out);
    let text = stdout(&out);
    assert!(text.contains("degrees of freedom: 4"), "{text}");
    assert!(text.contains("prismatic"));
    assert!(text.contains("tip on slider"));

    let out = run(&["info", "-m", s(&repo().join("models/hoap3.urdf"))]);
    assert_ok(&out);
    assert!(stdout(&out).contains("degrees of freedom: 26"));

    // Options: lock, root, gravity.
    let out = run(&[
        "info",
        "-m",
        s(&urdf),
        "--lock",
        "elbow=0.3,slide=0.05",
        "--root",
        "tip",
        "--gravity",
        "-9.81,0,0",
        "--format",
        "json",
    ]);
    assert_ok(&out);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["dof"], 2);
    assert_eq!(v["root"], "tip");
    assert_eq!(v["gravity"][0], -9.81);
    let _ = fs::remove_dir_all(&dir);
}

// -------------------------------------------------------------------------------------------
// inverse / forward / validate
// -------------------------------------------------------------------------------------------

#[test]
fn inverse_matches_the_engine_row_by_row() {
    let dir = temp_dir("inverse");
    let urdf = write_urdf(&dir, "arm.urdf", ARM_URDF);
    let cases: Vec<(String, Model)> = vec![
        ("hoap3-upper".into(), builtin("hoap3-upper")),
        ("hoap3-right".into(), builtin("hoap3-right")),
        (s(&urdf).into(), urdf::from_file(&urdf).unwrap()),
        (
            s(&repo().join("models/hoap3.urdf")).into(),
            urdf::from_file(repo().join("models/hoap3.urdf")).unwrap(),
        ),
    ];
    for (name, model) in cases {
        let n = model.dof();
        let rows = 300;
        let (q, qd, qdd) = states(&model, rows, 7);
        let input = dir.join("in.csv");
        write_trajectory(
            &input,
            &trajectory(&model, &[("qdd", &qdd), ("q", &q), ("qd", &qd)], rows),
        )
        .unwrap();
        let output = dir.join("tau.csv");
        let mut data = Data::new(&model);
        let expected: Vec<f64> = (0..rows)
            .flat_map(|r| {
                let rows = r * n..(r + 1) * n;
                rnea(
                    &model,
                    &mut data,
                    &q[rows.clone()],
                    &qd[rows.clone()],
                    &qdd[rows],
                    None,
                )
                .to_vec()
            })
            .collect();
        let expected_columns: Vec<String> =
            model.joint_names().map(|j| format!("tau:{j}")).collect();
        let mut outputs = Vec::new();
        // Small chunks (many chunks, scalar tails), the default, and one thread.
        for extra in [&["--chunk-rows", "7"][..], &[], &["--threads", "1"]] {
            let mut args: Vec<&str> = Vec::new();
            if extra.first() == Some(&"--threads") {
                args.extend(extra);
            }
            args.extend(["inverse", "-m", &name, "-i", s(&input), "-o", s(&output)]);
            if extra.first() == Some(&"--chunk-rows") {
                args.extend(extra);
            }
            assert_ok(&run(&args));
            let t = read_trajectory(&output).unwrap();
            assert_eq!(t.columns, expected_columns, "{name}");
            assert_eq!(t.time.as_ref().unwrap().len(), rows);
            assert_eq!(t.time.as_ref().unwrap()[3], 0.03);
            let tau = values(&t, &model, "tau");
            // The batch path may evaluate samples in SIMD lanes: equal to the single calls
            // to round-off.
            for r in 0..rows {
                let e = rel_err(&tau[r * n..(r + 1) * n], &expected[r * n..(r + 1) * n]);
                assert!(e < 1e-13, "{name} row {r}: {e:e}");
            }
            outputs.push(fs::read(&output).unwrap());
        }
        // The result does not depend on the number of threads.
        assert_eq!(outputs[1], outputs[2], "{name}");
    }
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn inverse_then_forward_gives_back_the_accelerations() {
    let dir = temp_dir("roundtrip");
    let urdf = write_urdf(&dir, "arm.urdf", ARM_URDF);
    for name in ["hoap3-right", "hoap3-upper", s(&urdf)] {
        let model = if name.ends_with(".urdf") {
            urdf::from_file(name).unwrap()
        } else {
            builtin(name)
        };
        let rows = 200;
        let (q, qd, qdd) = states(&model, rows, 11);
        let input = dir.join("in.csv");
        write_trajectory(
            &input,
            &trajectory(&model, &[("q", &q), ("qd", &qd), ("qdd", &qdd)], rows),
        )
        .unwrap();
        let tau = dir.join("tau.csv");
        assert_ok(&run(&[
            "inverse",
            "-m",
            name,
            "-i",
            s(&input),
            "-o",
            s(&tau),
            "--with-state",
        ]));
        for algo in ["aba", "crba"] {
            let back = dir.join(format!("back_{algo}.csv"));
            assert_ok(&run(&[
                "forward",
                "-m",
                name,
                "--algo",
                algo,
                "-i",
                s(&tau),
                "-o",
                s(&back),
            ]));
            let t = read_trajectory(&back).unwrap();
            let got = values(&t, &model, "qdd");
            for (k, (a, b)) in got.iter().zip(&qdd).enumerate() {
                assert!((a - b).abs() < 1e-10, "{name} {algo} value {k}: {a} vs {b}");
            }
        }
    }
    // Through pipes: inverse | forward.
    let model = builtin("hoap3-upper");
    let (q, qd, qdd) = states(&model, 50, 3);
    let input = dir.join("pipe.csv");
    write_trajectory(
        &input,
        &trajectory(&model, &[("q", &q), ("qd", &qd), ("qdd", &qdd)], 50),
    )
    .unwrap();
    let text = fs::read(&input).unwrap();
    let tau = run_in(&["inverse", "-m", "hoap3-upper", "--with-state"], &text);
    assert_ok(&tau);
    let back = run_in(
        &["forward", "-m", "hoap3-upper", "-i", "-", "-o", "-"],
        &tau.stdout,
    );
    assert_ok(&back);
    let t = rigidtree_trajectory::read_trajectory_from(&back.stdout[..], "stdout").unwrap();
    let got = values(&t, &model, "qdd");
    assert!(got.iter().zip(&qdd).all(|(a, b)| (a - b).abs() < 1e-10));
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn root_column_switches_the_support_model() {
    let dir = temp_dir("root");
    let right = builtin("hoap3-right");
    let left = builtin("hoap3-left");
    let n = right.dof();
    let rows = 120;
    let (q, qd, qdd) = states(&right, rows, 5);
    let mut t = trajectory(&right, &[("q", &q), ("qd", &qd), ("qdd", &qdd)], rows);
    let roots: Vec<String> = (0..rows)
        .map(|r| if (r / 7) % 2 == 0 { "R_FOOT" } else { "L_FOOT" }.to_string())
        .collect();
    t.root = Some(roots.clone());
    let input = dir.join("walk.csv");
    write_trajectory(&input, &t).unwrap();
    let tau_path = dir.join("tau.csv");
    assert_ok(&run(&[
        "inverse",
        "-m",
        "hoap3-right",
        "-i",
        s(&input),
        "-o",
        s(&tau_path),
        "--chunk-rows",
        "5",
    ]));
    let tau = values(&read_trajectory(&tau_path).unwrap(), &right, "tau");

    // The same rows without the root column, on each support model.
    t.root = None;
    let plain = dir.join("plain.csv");
    write_trajectory(&plain, &t).unwrap();
    let r_path = dir.join("r.csv");
    let l_path = dir.join("l.csv");
    assert_ok(&run(&[
        "inverse",
        "-m",
        "hoap3-right",
        "-i",
        s(&plain),
        "-o",
        s(&r_path),
    ]));
    assert_ok(&run(&[
        "inverse",
        "-m",
        "hoap3-left",
        "-i",
        s(&plain),
        "-o",
        s(&l_path),
    ]));
    let r_tau = values(&read_trajectory(&r_path).unwrap(), &right, "tau");
    // Left-model torques, mapped by joint name into the right model's order.
    let l_tau = values(&read_trajectory(&l_path).unwrap(), &right, "tau");
    let _ = left;
    let mut l_rows = 0;
    for r in 0..rows {
        for k in 0..n {
            let got = tau[r * n + k];
            if roots[r] == "R_FOOT" {
                let want = r_tau[r * n + k];
                assert!((got - want).abs() <= 1e-12 * (1.0 + want.abs()), "row {r}");
            } else {
                let want = l_tau[r * n + k];
                assert!(
                    (got - want).abs() <= 1e-9 * (1.0 + want.abs()),
                    "row {r} joint {k}: {got} vs {want}"
                );
            }
        }
        l_rows += (roots[r] == "L_FOOT") as usize;
    }
    assert!(l_rows > 40);

    // Validation on the mixed file passes and reports both roots.
    let out = run(&["validate", "-m", "hoap3-right", "-i", s(&input)]);
    assert_ok(&out);
    assert!(stdout(&out).contains("L_FOOT ("), "{}", stdout(&out));

    // The committed walk (root column) validates.
    let out = run(&[
        "validate",
        "-m",
        "hoap3-right",
        "-i",
        s(&repo().join("data/walk.csv")),
        "--format",
        "json",
    ]);
    assert_ok(&out);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["pass"], true);
    assert_eq!(v["roots"].as_array().unwrap().len(), 2);
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn validate_passes_on_consistent_data_and_fails_above_tolerance() {
    let dir = temp_dir("validate");
    let out = run(&[
        "validate",
        "-m",
        "hoap3-upper",
        "-i",
        s(&repo().join("data/dance.csv")),
    ]);
    assert_ok(&out);
    let text = stdout(&out);
    assert!(text.contains("CHEST_R_SFE_joint"));
    assert!(text.contains("CRBA max") && text.contains("ABA RMS"));
    assert!(text.contains("PASS"));

    // RNEA followed by forward dynamics reproduces any q̈ up to round-off: a tolerance of 1e-9
    // passes, a tolerance of 0 fails on the round-off (exit code 1, the table still printed).
    let model = builtin("hoap3-upper");
    let (q, qd, qdd) = states(&model, 20, 9);
    let t = trajectory(&model, &[("q", &q), ("qd", &qd), ("qdd", &qdd)], 20);
    let input = dir.join("in.csv");
    write_trajectory(&input, &t).unwrap();
    let out = run(&[
        "validate",
        "-m",
        "hoap3-upper",
        "-i",
        s(&input),
        "--tolerance",
        "1e-9",
        "--format",
        "json",
    ]);
    assert_ok(&out);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["pass"], true);
    assert_eq!(v["rows"], 20);
    assert!(v["crba_max"].as_f64().unwrap() > 0.0);
    let out = run(&[
        "validate",
        "-m",
        "hoap3-upper",
        "-i",
        s(&input),
        "--tolerance",
        "0",
    ]);
    assert_eq!(out.status.code(), Some(1), "{}", stdout(&out));
    assert!(stdout(&out).contains("FAIL"));
    assert!(!stderr(&out).contains("panicked"));
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn validate_on_a_urdf_and_its_lock_and_root() {
    let dir = temp_dir("validate-urdf");
    let urdf = write_urdf(&dir, "arm.urdf", ARM_URDF);
    let model = urdf::from_file(&urdf).unwrap();
    let (q, qd, qdd) = states(&model, 40, 1);
    let input = dir.join("in.csv");
    write_trajectory(
        &input,
        &trajectory(&model, &[("q", &q), ("qd", &qd), ("qdd", &qdd)], 40),
    )
    .unwrap();
    assert_ok(&run(&["validate", "-m", s(&urdf), "-i", s(&input)]));
    assert_ok(&run(&[
        "validate",
        "-m",
        s(&urdf),
        "-i",
        s(&input),
        "--root",
        "tip",
    ]));
    assert_ok(&run(&[
        "validate",
        "-m",
        s(&urdf),
        "-i",
        s(&input),
        "--gravity",
        "0,-9.81,0",
    ]));
    // A locked joint's columns are simply not read.
    assert_ok(&run(&[
        "validate",
        "-m",
        s(&urdf),
        "-i",
        s(&input),
        "--lock",
        "slide=0.02",
    ]));
    let _ = fs::remove_dir_all(&dir);
}

// -------------------------------------------------------------------------------------------
// export-urdf
// -------------------------------------------------------------------------------------------

/// Largest difference relative to the vector's max-norm (at least 1).
fn rel_err(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
        / scale
}

/// RNEA, CRBA and ABA of two models with the same joints (in any order) agree to 1e-12
/// (relative to the max-norm of each result).
fn same_dynamics(a: &Model, b: &Model, seed: u64) {
    assert_eq!(a.dof(), b.dof());
    let n = a.dof();
    // b's joint index of each of a's joints.
    let map: Vec<usize> = a.joint_names().map(|j| b.joint_index(j).unwrap()).collect();
    let to_b = |x: &[f64]| {
        let mut y = vec![0.0; n];
        for k in 0..n {
            y[map[k]] = x[k];
        }
        y
    };
    let (q, qd, qdd) = states(a, 20, seed);
    let (mut da, mut db) = (Data::new(a), Data::new(b));
    for r in 0..20 {
        let rows = r * n..(r + 1) * n;
        let (qa, qda, qdda) = (&q[rows.clone()], &qd[rows.clone()], &qdd[rows]);
        let (qb, qdb, qddb) = (to_b(qa), to_b(qda), to_b(qdda));
        let ta = rnea(a, &mut da, qa, qda, qdda, None).to_vec();
        let tb = rnea(b, &mut db, &qb, &qdb, &qddb, None).to_vec();
        let e = rel_err(&to_b(&ta), &tb);
        assert!(e < 1e-12, "rnea differs by {e:e}");
        let ha = crba(a, &mut da, qa).clone();
        let hb = crba(b, &mut db, &qb).clone();
        let mut ha_b = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                ha_b[map[i] * n + map[j]] = ha[(i, j)];
            }
        }
        let hb: Vec<f64> = (0..n * n).map(|k| hb[(k / n, k % n)]).collect();
        let e = rel_err(&ha_b, &hb);
        assert!(e < 1e-12, "crba differs by {e:e}");
        let aa = aba(a, &mut da, qa, qda, &ta, None).unwrap().to_vec();
        let ab = aba(b, &mut db, &qb, &qdb, &to_b(&ta), None)
            .unwrap()
            .to_vec();
        let e = rel_err(&to_b(&aa), &ab);
        assert!(e < 1e-12, "aba differs by {e:e} (model {seed})");
    }
}

#[test]
fn export_urdf_reimports_with_the_same_dynamics() {
    let dir = temp_dir("export");
    let urdf_in = write_urdf(&dir, "arm.urdf", ARM_URDF);
    let arm = urdf::from_file(&urdf_in).unwrap();
    let cases: Vec<(Vec<String>, Model)> = vec![
        (
            vec!["-m".into(), "hoap3-right".into()],
            builtin("hoap3-right"),
        ),
        (
            vec!["-m".into(), "hoap3-upper".into()],
            builtin("hoap3-upper"),
        ),
        (vec!["-m".into(), "hoap3".into()], builtin("hoap3")),
        (
            vec![
                "-m".into(),
                s(&urdf_in).into(),
                "--root".into(),
                "tip".into(),
                "--lock".into(),
                "pan=0.2".into(),
            ],
            spatial::model::reroot::reroot(
                &spatial::model::lock::lock(&arm, &[("pan".into(), 0.2)]).unwrap(),
                "tip",
            )
            .unwrap(),
        ),
    ];
    for (k, (args, model)) in cases.into_iter().enumerate() {
        let path = dir.join(format!("export{k}.urdf"));
        let mut a: Vec<&str> = vec!["export-urdf"];
        a.extend(args.iter().map(String::as_str));
        a.extend(["-o", s(&path)]);
        assert_ok(&run(&a));
        let back = urdf::from_file(&path).unwrap();
        same_dynamics(&model, &back, k as u64);
        // And the command line accepts the exported file.
        assert_ok(&run(&["info", "-m", s(&path)]));
    }
    // To standard output.
    let out = run(&["export-urdf", "-m", "hoap3-upper", "-o", "-"]);
    assert_ok(&out);
    assert!(stdout(&out).starts_with("<?xml"));
    let _ = fs::remove_dir_all(&dir);
}

// -------------------------------------------------------------------------------------------
// generate, plot, bench, reproduce
// -------------------------------------------------------------------------------------------

#[test]
fn generate_walk_and_dance_match_the_generators() {
    let dir = temp_dir("generate");
    let walk = dir.join("walk.csv");
    let zmp = dir.join("zmp.csv");
    let out = run(&[
        "generate",
        "walk",
        "--steps",
        "2",
        "--step-length",
        "0.06",
        "--swing-height",
        "0.015",
        "--com-height",
        "0.28",
        "--preview",
        "0.75",
        "--single-support",
        "0.8",
        "--double-support",
        "0.2",
        "--period",
        "0.002",
        "--stride",
        "2",
        "-o",
        s(&walk),
        "--zmp",
        s(&zmp),
    ]);
    assert_ok(&out);
    let params = hoap3::walk::GaitParams {
        steps: 2,
        step_length: 0.06,
        swing_height: 0.015,
        com_height: 0.28,
        dt: 0.002,
        csv_stride: 2,
        ..Default::default()
    };
    let result = hoap3::walk::walk(&params).unwrap();
    assert_eq!(
        fs::read(&walk).unwrap(),
        result.trajectory.decimate(2).to_csv_bytes()
    );
    let z = read_trajectory(&zmp).unwrap();
    assert!(z.columns.contains(&"multibody_zmp_x".to_string()));
    // The generated walk validates on hoap3-right with its root column.
    assert_ok(&run(&["validate", "-m", "hoap3-right", "-i", s(&walk)]));

    let dance = dir.join("dance.csv");
    assert_ok(&run(&["generate", "dance", "-o", s(&dance)]));
    assert_eq!(
        fs::read(&dance).unwrap(),
        hoap3::dance::generate_committed_csv().unwrap(),
        "generate dance = the committed data/dance.csv generator"
    );
    let dance2 = dir.join("dance2.csv");
    assert_ok(&run(&[
        "generate",
        "dance",
        "--limit-gain",
        "0",
        "--rate",
        "50",
        "-o",
        s(&dance2),
    ]));
    let params = hoap3::dance::DanceParams {
        limit_gain_kl: 0.0,
        rate_hz: 50.0,
        ..Default::default()
    };
    assert_eq!(
        fs::read(&dance2).unwrap(),
        hoap3::dance::dance(&params)
            .unwrap()
            .trajectory
            .to_csv_bytes()
    );
    // Bad parameters: one line, exit 2, nothing written.
    let bad = dir.join("bad.csv");
    assert_error(
        &run(&["generate", "walk", "--com-height", "0.4", "-o", s(&bad)]),
        &["walk:", "CoM height"],
    );
    assert_error(
        &run(&["generate", "walk", "--steps", "0", "-o", s(&bad)]),
        &["steps"],
    );
    assert_error(
        &run(&["generate", "dance", "--rate=-1", "-o", s(&bad)]),
        &["dance:"],
    );
    assert!(!bad.exists());
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn plot_writes_svg_and_png_figures() {
    let dir = temp_dir("plot");
    let walk = repo().join("data/walk.csv");
    let svg = dir.join("q.svg");
    assert_ok(&run(&[
        "plot",
        "-i",
        s(&walk),
        "-o",
        s(&svg),
        "--columns",
        "q:R_*",
        "--title",
        "Right leg",
    ]));
    let text = fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<svg"));
    assert!(text.contains("Right leg"));
    assert!(text.contains("q:R_LFE_R_KN_joint"), "legend");
    assert!(
        text.contains("time (s)") && text.contains("position (rad)"),
        "axis labels"
    );
    assert!(!text.contains("q:L_LFE_L_KN_joint"));

    let png = dir.join("q.png");
    assert_ok(&run(&[
        "plot",
        "-i",
        s(&walk),
        "-o",
        s(&png),
        "--columns",
        "qdd:R_LFE_R_KN_joint,qdd:L_LFE_L_KN_joint",
        "--split",
        "--from",
        "1",
        "--to",
        "3",
    ]));
    let bytes = fs::read(&png).unwrap();
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");

    // Several files overlaid, one panel per column.
    let dance = repo().join("data/dance.csv");
    let tau = dir.join("tau.csv");
    assert_ok(&run(&[
        "inverse",
        "-m",
        "hoap3-upper",
        "-i",
        s(&dance),
        "-o",
        s(&tau),
        "--with-state",
    ]));
    let fig = dir.join("fig9.svg");
    assert_ok(&run(&[
        "plot",
        "-i",
        s(&dance),
        "-i",
        s(&tau),
        "-o",
        s(&fig),
        "-c",
        "qdd:CHEST_R_*",
        "--split",
    ]));
    let text = fs::read_to_string(&fig).unwrap();
    assert!(text.contains("acceleration (rad/s²)"));

    // Errors.
    assert_error(
        &run(&["plot", "-i", s(&walk), "-o", s(&dir.join("x.pdf"))]),
        &["x.pdf", ".svg or .png"],
    );
    assert_error(
        &run(&["plot", "-i", s(&walk), "-o", s(&svg), "-c", "nothing*"]),
        &["no column matches"],
    );
    assert_error(
        &run(&["plot", "-i", s(&dir.join("missing.csv")), "-o", s(&svg)]),
        &["missing.csv", "cannot open"],
    );
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn bench_reports_json() {
    let out = run(&[
        "bench",
        "--model",
        "hoap3-upper",
        "--algo",
        "rnea,aba,crba,fd-crba",
        "--batch",
        "128",
        "--rounds",
        "2",
        "--round-ms",
        "2",
        "--format",
        "json",
    ]);
    assert_ok(&out);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["model"], "hoap3-upper");
    assert_eq!(v["dof"], 8);
    for a in ["rnea", "crba", "fd-crba", "aba"] {
        assert!(
            v["algorithms"][a]["ns_per_call"].as_f64().unwrap() > 0.0,
            "{a}"
        );
        assert!(
            v["algorithms"][a]["ns_per_sample_batch"].as_f64().unwrap() > 0.0,
            "{a}"
        );
    }
    let out = run(&[
        "bench",
        "--algo",
        "rnea",
        "--batch",
        "0",
        "--rounds",
        "1",
        "--round-ms",
        "1",
    ]);
    assert_ok(&out);
    assert!(stdout(&out).contains("hoap3-right (23 DoF)"));
    assert_error(
        &run(&["bench", "--algo", "nope"]),
        &["unknown algorithm \"nope\""],
    );
    // On a URDF file, re-rooted.
    let dir = temp_dir("bench");
    let urdf = write_urdf(&dir, "arm.urdf", ARM_URDF);
    let out = run(&[
        "bench",
        "-m",
        s(&urdf),
        "--root",
        "tip",
        "--batch",
        "100",
        "--rounds",
        "1",
        "--round-ms",
        "1",
        "--format",
        "json",
    ]);
    assert_ok(&out);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["dof"], 4);
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn reproduce_writes_the_paper_outputs() {
    let dir = temp_dir("reproduce");
    let out_dir = dir.join("out");
    let started = Instant::now();
    let out = run(&[
        "reproduce",
        "--out",
        s(&out_dir),
        "--quick",
        "--svg-only",
        "--quiet",
    ]);
    assert_ok(&out);
    eprintln!(
        "reproduce --quick: {:.1} s",
        started.elapsed().as_secs_f64()
    );
    let text = stdout(&out);
    assert!(text.contains("PASS"), "{text}");
    assert!(text.contains("3.31 ms") && text.contains("5.13 ms"));
    for f in [
        "dance.csv",
        "dance_tau.csv",
        "dance_qdd_crba.csv",
        "dance_qdd_aba.csv",
        "walk.csv",
        "walk_tau.csv",
        "walk_qdd_aba.csv",
        "walk_zmp.csv",
        "fig8_dance_right_arm_torques.svg",
        "fig9_dance_right_arm_accelerations.svg",
        "fig10_walk_step_leg_torques.svg",
        "walk_zmp.svg",
        "summary.json",
        "report.md",
    ] {
        assert!(out_dir.join(f).exists(), "{f}");
    }
    let v: serde_json::Value =
        serde_json::from_slice(&fs::read(out_dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(v["pass"], true);
    assert_eq!(v["dance"]["matches_data_dance_csv"], true);
    assert_eq!(v["walk"]["matches_data_walk_csv"], true);
    assert_eq!(v["timing"].as_array().unwrap().len(), 8);
    // No temporary files left.
    assert!(entries(&out_dir).iter().all(|e| !e.starts_with('.')));
    let _ = fs::remove_dir_all(&dir);
}

// -------------------------------------------------------------------------------------------
// Bad inputs
// -------------------------------------------------------------------------------------------

/// A valid 8-DoF input (hoap3-upper), as text.
fn upper_csv(rows: usize) -> String {
    let model = builtin("hoap3-upper");
    let (q, qd, qdd) = states(&model, rows, 2);
    let t = trajectory(&model, &[("q", &q), ("qd", &qd), ("qdd", &qdd)], rows);
    let mut buf = Vec::new();
    rigidtree_trajectory::write_trajectory_to(&mut buf, "x", &t).unwrap();
    String::from_utf8(buf).unwrap()
}

struct Case {
    name: &'static str,
    input: String,
    args: Vec<String>,
    needles: Vec<String>,
}

#[test]
fn bad_inputs_fail_with_one_line_and_leave_outputs_untouched() {
    let dir = temp_dir("bad");
    let good = upper_csv(5);
    let lines: Vec<String> = good.lines().map(String::from).collect();
    let header: Vec<String> = lines[0].split(',').map(String::from).collect();
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let with_field = |lines: &[String], row: usize, name: &str, value: &str| -> String {
        let mut l = lines.to_vec();
        let mut f: Vec<String> = l[row].split(',').map(String::from).collect();
        f[col(name)] = value.to_string();
        l[row] = f.join(",");
        l.join("\n") + "\n"
    };
    let urdf_ok = write_urdf(&dir, "arm.urdf", ARM_URDF);
    let malformed = write_urdf(
        &dir,
        "malformed.urdf",
        "<robot name=\"x\"><link name=\"a\">",
    );
    let floating = write_urdf(
        &dir,
        "floating.urdf",
        r#"<robot name="f"><link name="a"/><link name="b"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
        <joint name="free" type="floating"><parent link="a"/><child link="b"/></joint></robot>"#,
    );
    let singular = write_urdf(
        &dir,
        "singular.urdf",
        r#"<robot name="s"><link name="a"/>
        <link name="b"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
        <link name="c"/>
        <joint name="j1" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
        <joint name="j2" type="revolute"><parent link="b"/><child link="c"/><origin xyz="0.1 0 0"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
        </robot>"#,
    );
    let upper = |extra: &[&str]| -> Vec<String> {
        let mut v: Vec<String> = vec!["inverse".into(), "-m".into(), "hoap3-upper".into()];
        v.extend(extra.iter().map(|s| s.to_string()));
        v
    };
    let qcol = "q:R_SFE_R_SAA_joint";
    let mut cases = vec![
        Case {
            name: "empty file",
            input: String::new(),
            args: upper(&[]),
            needles: vec!["empty file".into()],
        },
        Case {
            name: "wrong field count",
            input: {
                let mut l = lines.clone();
                l[3].push_str(",1");
                l.join("\n") + "\n"
            },
            args: upper(&[]),
            needles: vec![":4: expected 26 fields, found 27".into()],
        },
        Case {
            name: "not a number",
            input: with_field(&lines, 2, qcol, "abc"),
            args: upper(&[]),
            needles: vec![format!(":3: column \"{qcol}\": not a number: \"abc\"")],
        },
        Case {
            name: "nan",
            input: with_field(&lines, 1, qcol, "NaN"),
            args: upper(&[]),
            needles: vec![":2:".into(), "not finite".into()],
        },
        Case {
            name: "inf",
            input: with_field(&lines, 4, qcol, "inf"),
            args: upper(&[]),
            needles: vec![":5:".into(), "not finite: \"inf\"".into()],
        },
        Case {
            name: "-inf",
            input: with_field(&lines, 5, "qd:CHEST_L_SFE_joint", "-inf"),
            args: upper(&[]),
            needles: vec![
                ":6:".into(),
                "qd:CHEST_L_SFE_joint".into(),
                "not finite".into(),
            ],
        },
        Case {
            name: "duplicate column",
            input: {
                let mut l = lines.clone();
                l[0] = l[0].replace("comment_number", qcol);
                l.join("\n") + "\n"
            },
            args: upper(&[]),
            needles: vec![format!("duplicate column \"{qcol}\"")],
        },
        Case {
            name: "missing column",
            input: {
                let mut l = lines.clone();
                l[0] = l[0].replace("qdd:R_SHR_R_EB_joint", "qdd:R_SHR_R_EB_jointX");
                l.join("\n") + "\n"
            },
            args: upper(&[]),
            needles: vec![":1: missing columns \"qdd:R_SHR_R_EB_joint\"".into()],
        },
        Case {
            name: "unknown column, strict",
            input: good.clone(),
            args: upper(&["--strict"]),
            needles: vec!["unknown columns \"comment_number\"".into()],
        },
        Case {
            name: "unknown joint via --lock",
            input: good.clone(),
            args: upper(&["--lock", "NOPE_joint=0.1"]),
            needles: vec!["--lock".into(), "no joint \"NOPE_joint\"".into()],
        },
        Case {
            name: "bad --lock syntax",
            input: good.clone(),
            args: upper(&["--lock", "CHEST_R_SFE_joint"]),
            needles: vec!["expected JOINT=VALUE".into()],
        },
        Case {
            name: "bad --gravity",
            input: good.clone(),
            args: upper(&["--gravity", "0,0"]),
            needles: vec!["--gravity".into(), "three numbers".into()],
        },
        Case {
            name: "unknown model",
            input: good.clone(),
            args: vec!["inverse".into(), "-m".into(), "hoap4".into()],
            needles: vec![
                "unknown model \"hoap4\"".into(),
                "hoap3-upper".into(),
                "hoap3-right".into(),
                "hoap3-left".into(),
            ],
        },
        Case {
            name: "missing URDF",
            input: good.clone(),
            args: vec![
                "inverse".into(),
                "-m".into(),
                s(&dir.join("nothere.urdf")).into(),
            ],
            needles: vec!["nothere.urdf".into(), "cannot read".into()],
        },
        Case {
            name: "unknown --root",
            input: good.clone(),
            args: upper(&["--root", "NOWHERE"]),
            needles: vec!["--root".into(), "no link or frame \"NOWHERE\"".into()],
        },
        Case {
            name: "unknown root in the root column",
            input: {
                let mut l = lines.clone();
                l[0].push_str(",root");
                for (k, row) in l.iter_mut().enumerate().skip(1) {
                    row.push_str(if k == 4 { ",ELSEWHERE" } else { ",CHEST" });
                }
                l.join("\n") + "\n"
            },
            args: upper(&[]),
            needles: vec![
                ":5: column \"root\"".into(),
                "no link or frame \"ELSEWHERE\"".into(),
            ],
        },
        Case {
            name: "malformed URDF",
            input: good.clone(),
            args: vec!["inverse".into(), "-m".into(), s(&malformed).into()],
            needles: vec!["malformed.urdf".into()],
        },
        Case {
            name: "refused URDF feature",
            input: good.clone(),
            args: vec!["inverse".into(), "-m".into(), s(&floating).into()],
            needles: vec!["floating.urdf".into(), "free".into()],
        },
    ];
    // Singular forward dynamics: the massless link at the end of the chain.
    let sing_input =
        "time,q:j1,q:j2,qd:j1,qd:j2,tau:j1,tau:j2\n0,0,0,0,0,0,0\n0.1,0.1,0.2,0,0,1,0\n"
            .to_string();
    cases.push(Case {
        name: "singular inertia in forward",
        input: sing_input.clone(),
        args: vec![
            "forward".into(),
            "-m".into(),
            s(&singular).into(),
            "--algo".into(),
            "aba".into(),
        ],
        needles: vec![":2: joint \"j2\"".into(), "singular".into()],
    });
    cases.push(Case {
        name: "singular inertia in forward (crba)",
        input: sing_input,
        args: vec![
            "forward".into(),
            "-m".into(),
            s(&singular).into(),
            "--algo".into(),
            "crba".into(),
        ],
        needles: vec![":2:".into(), "j2".into(), "singular".into()],
    });
    let _ = urdf_ok;

    for case in &cases {
        let input = dir.join("input.csv");
        fs::write(&input, &case.input).unwrap();
        let target = dir.join("existing.csv");
        fs::write(&target, "keep me\n").unwrap();
        let mut args: Vec<&str> = case.args.iter().map(String::as_str).collect();
        args.extend(["-i", s(&input), "-o", s(&target)]);
        let out = run(&args);
        let needles: Vec<&str> = case.needles.iter().map(String::as_str).collect();
        eprintln!("{}: {}", case.name, stderr(&out).trim());
        assert_error(&out, &needles);
        assert_eq!(
            fs::read_to_string(&target).unwrap(),
            "keep me\n",
            "{}",
            case.name
        );
        // And with no existing output: none is created.
        let fresh = dir.join("fresh.csv");
        let mut args: Vec<&str> = case.args.iter().map(String::as_str).collect();
        args.extend(["-i", s(&input), "-o", s(&fresh)]);
        assert_error(&run(&args), &needles);
        assert!(!fresh.exists(), "{}", case.name);
        let left: Vec<String> = entries(&dir)
            .into_iter()
            .filter(|e| e.starts_with('.'))
            .collect();
        assert!(
            left.is_empty(),
            "{}: temporary files left: {left:?}",
            case.name
        );
    }

    // Usage errors are one line too.
    assert_error(&run(&["inverse"]), &["--model", "see --help"]);
    assert_error(
        &run(&["forward", "-m", "hoap3-upper", "--algo", "rk4"]),
        &["'rk4'", "aba, crba"],
    );
    assert_error(&run(&["frobnicate"]), &["frobnicate"]);

    // A missing input file.
    let target = dir.join("existing.csv");
    let out = run(&[
        "inverse",
        "-m",
        "hoap3-upper",
        "-i",
        s(&dir.join("absent.csv")),
        "-o",
        s(&target),
    ]);
    assert_error(&out, &["absent.csv", "cannot open"]);
    assert_eq!(fs::read_to_string(&target).unwrap(), "keep me\n");
    // Validate: same errors, exit 2.
    let input = dir.join("input.csv");
    fs::write(&input, with_field(&lines, 2, qcol, "x1")).unwrap();
    assert_error(
        &run(&["validate", "-m", "hoap3-upper", "-i", s(&input)]),
        &[":3:", "not a number"],
    );

    // Header only: zero rows is fine, the output is the header.
    fs::write(&input, format!("{}\n", lines[0])).unwrap();
    let out_path = dir.join("zero.csv");
    assert_ok(&run(&[
        "inverse",
        "-m",
        "hoap3-upper",
        "-i",
        s(&input),
        "-o",
        s(&out_path),
    ]));
    let text = fs::read_to_string(&out_path).unwrap();
    assert_eq!(text.lines().count(), 1);
    assert!(text.starts_with("time,tau:CHEST_R_SFE_joint,"));
    let out = run(&["validate", "-m", "hoap3-upper", "-i", s(&input)]);
    assert_ok(&out);
    assert!(stdout(&out).contains("0 rows"));

    // A late bad row (many chunks before it): the right line, output untouched.
    let many = upper_csv(2000);
    let mut l: Vec<String> = many.lines().map(String::from).collect();
    let mut f: Vec<String> = l[1042].split(',').map(String::from).collect();
    f[col(qcol)] = "abc".into();
    l[1042] = f.join(",");
    fs::write(&input, l.join("\n") + "\n").unwrap();
    fs::write(&target, "keep me\n").unwrap();
    let out = run(&[
        "inverse",
        "-m",
        "hoap3-upper",
        "-i",
        s(&input),
        "-o",
        s(&target),
        "--chunk-rows",
        "16",
    ]);
    assert_error(
        &out,
        &[&format!(
            "input.csv:1043: column \"{qcol}\": not a number: \"abc\""
        )],
    );
    assert_eq!(fs::read_to_string(&target).unwrap(), "keep me\n");
    let _ = fs::remove_dir_all(&dir);
}

// -------------------------------------------------------------------------------------------
// Signals
// -------------------------------------------------------------------------------------------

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
