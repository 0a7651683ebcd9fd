//! `rigidtree --help` and every command's help; `info` on built-ins and files.
mod common;
use common::*;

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

/// The sorted keys of a JSON object.
fn keys(v: &serde_json::Value) -> Vec<String> {
    let mut k: Vec<String> = v.as_object().expect("an object").keys().cloned().collect();
    k.sort();
    k
}

#[test]
fn json_outputs_keep_their_keys() {
    // The schemas of `info`, `validate` and `bench --format json`, as the json! literals
    // wrote them before the typed structs.
    let out = run(&["info", "-m", "hoap3-upper", "--format", "json"]);
    assert_ok(&out);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(
        keys(&v),
        [
            "bodies",
            "com_at_zero",
            "dof",
            "frames",
            "gravity",
            "model",
            "root",
            "root_mass",
            "total_mass"
        ]
    );
    assert_eq!(
        keys(&v["bodies"][0]),
        [
            "axis",
            "effort_limit",
            "index",
            "joint",
            "link",
            "mass",
            "parent",
            "position_limits",
            "type",
            "velocity_limit"
        ]
    );
    assert_eq!(keys(&v["frames"][0]), ["name", "on"]);

    let dance = repo().join("data/dance.csv");
    let out = run(&[
        "validate",
        "-m",
        "hoap3-upper",
        "-i",
        s(&dance),
        "--format",
        "json",
    ]);
    assert_ok(&out);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(
        keys(&v),
        [
            "aba_max",
            "crba_max",
            "dof",
            "input",
            "joints",
            "model",
            "pass",
            "roots",
            "rows",
            "tolerance"
        ]
    );
    assert_eq!(
        keys(&v["joints"][0]),
        ["aba_max", "aba_rms", "crba_max", "crba_rms", "joint"]
    );
    assert_eq!(keys(&v["roots"][0]), ["root", "rows"]);

    let out = run(&[
        "bench",
        "-m",
        "hoap3-upper",
        "--batch",
        "8",
        "--rounds",
        "1",
        "--round-ms",
        "1",
        "--algo",
        "aba",
        "--format",
        "json",
    ]);
    assert_ok(&out);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(
        keys(&v),
        [
            "algorithms",
            "batch",
            "dof",
            "model",
            "rounds",
            "seed",
            "threads"
        ]
    );
    assert_eq!(
        keys(&v["algorithms"]["aba"]),
        ["ns_per_call", "ns_per_sample_batch"]
    );
}
