//! `bench --format json` and `reproduce` (its files and `summary.json`).
mod common;
use common::*;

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
fn bench_times_contact_dynamics_on_a_floating_base() {
    let out = run(&[
        "bench",
        "--model",
        "hoap3-floating",
        "--contacts",
        "R_FOOT,L_FOOT",
        "--batch",
        "128",
        "--rounds",
        "1",
        "--round-ms",
        "2",
        "--format",
        "json",
    ]);
    assert_ok(&out);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["dof"], 29);
    assert_eq!(v["contacts"], serde_json::json!(["R_FOOT", "L_FOOT"]));
    // The default rows, plus the three contact algorithms.
    for a in [
        "rnea",
        "crba",
        "fd-crba",
        "aba",
        "contact-dynamics",
        "impulse-dynamics",
        "contact-dynamics-derivatives",
    ] {
        for key in ["ns_per_call", "ns_per_sample_batch"] {
            assert!(v["algorithms"][a][key].as_f64().unwrap() > 0.0, "{a} {key}");
        }
    }
    // --algo picks among them; without --contacts the key is absent.
    let out = run(&[
        "bench",
        "-m",
        "hoap3-floating",
        "--contacts",
        "L_FOOT",
        "--algo",
        "impulse-dynamics",
        "--batch",
        "0",
        "--rounds",
        "1",
        "--round-ms",
        "1",
        "--format",
        "json",
    ]);
    assert_ok(&out);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let algos = v["algorithms"].as_object().unwrap();
    assert_eq!(algos.keys().collect::<Vec<_>>(), ["impulse-dynamics"]);
    assert!(algos["impulse-dynamics"]["ns_per_sample_batch"].is_null());
    let out = run(&[
        "bench",
        "-m",
        "hoap3-floating",
        "--algo",
        "rnea",
        "--batch",
        "0",
        "--rounds",
        "1",
        "--round-ms",
        "1",
        "--format",
        "json",
    ]);
    assert_ok(&out);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v.get("contacts").is_none());
}

#[test]
fn reproduce_writes_the_paper_outputs() {
    let dir = temp_dir("reproduce");
    let out_dir = dir.join("out");
    let started = Instant::now();
    let out = run(&[
        "reproduce",
        "-o",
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
        "walk_ground_reaction_forces.svg",
        "walk_centres_of_pressure.svg",
        "walk_double_support_leg_torques.svg",
        "summary.json",
        "report.md",
    ] {
        assert!(out_dir.join(f).exists(), "{f}");
    }
    // Beyond the paper: the largest torque gap between the paper's method and the contact model
    // (4.07 N·m, left knee at t = 1.900 s: docs/CONTACTS.md), and a peak-torque row per joint.
    let report = fs::read_to_string(out_dir.join("report.md")).unwrap();
    let gap: f64 = report
        .split("Largest gap between the two methods: **")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|g| g.parse().ok())
        .expect("the gap in report.md");
    assert!((gap - 4.07).abs() < 0.01, "{gap}");
    assert!(
        report.contains("(L_LFE_L_KN_joint, t = 1.900 s)"),
        "{report}"
    );
    assert!(
        report.contains("| `R_LFE_R_KN_joint` | 2.836 | 2.940 | 4.454 |"),
        "{report}"
    );
    let v: serde_json::Value =
        serde_json::from_slice(&fs::read(out_dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(v["pass"], true);
    assert_eq!(v["dance"]["matches_data_dance_csv"], true);
    assert_eq!(v["walk"]["matches_data_walk_csv"], true);
    assert_eq!(v["timing"].as_array().unwrap().len(), 8);
    // The schema of summary.json, as the json! literal wrote it before the typed structs.
    let keys = |v: &serde_json::Value| {
        let mut k: Vec<String> = v.as_object().unwrap().keys().cloned().collect();
        k.sort();
        k
    };
    assert_eq!(
        keys(&v),
        [
            "dance",
            "files",
            "paper_ms_23dof",
            "pass",
            "seconds",
            "timing",
            "tolerance",
            "validation",
            "walk"
        ]
    );
    assert_eq!(
        keys(&v["dance"]),
        [
            "duration_s",
            "generation_s",
            "matches_data_dance_csv",
            "max_tracking_error_m",
            "min_singular_value_m",
            "rate_hz",
            "rows"
        ]
    );
    assert_eq!(
        keys(&v["walk"]),
        [
            "csv_stride",
            "duration_s",
            "fig10_step_s",
            "generation_s",
            "matches_data_walk_csv",
            "roots",
            "rows",
            "samples_generated",
            "zmp_gap_overall_m",
            "zmp_gap_single_support_m"
        ]
    );
    assert_eq!(
        keys(&v["validation"][1]),
        [
            "aba_max",
            "crba_max",
            "dof",
            "joints",
            "model",
            "pass",
            "roots",
            "rows",
            "trajectory"
        ]
    );
    assert_eq!(
        keys(&v["timing"][0]),
        [
            "algorithm",
            "dof",
            "model",
            "ns_per_sample_batch",
            "us_per_call"
        ]
    );
    assert_eq!(keys(&v["paper_ms_23dof"]), ["aba", "crba", "rnea"]);
    // No temporary files left.
    assert!(entries(&out_dir).iter().all(|e| !e.starts_with('.')));
    let _ = fs::remove_dir_all(&dir);
}
