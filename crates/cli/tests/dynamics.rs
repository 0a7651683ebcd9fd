//! `inverse`, `forward` and `validate` against the engine: row by row, round trips, the per-row
//! `root` column, URDF models with `--lock` and `--root`.
mod common;
use common::*;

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
            let mut args: Vec<&str> =
                vec!["inverse", "-m", &name, "-i", s(&input), "-o", s(&output)];
            args.extend(extra);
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
