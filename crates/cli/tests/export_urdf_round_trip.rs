//! `rigidtree export-urdf` round trips: every built-in model, plain and under every transform the
//! command applies (`--gravity`, `--root`, `--lock`, all three), re-imports into rigidtree with
//! the same dynamics (RNEA and CRBA at seeded states, 1e-12 relative), the same gravity vector
//! (bit for bit), root, joints and link frames; and the export warns about what other tools will
//! see differently.
use nalgebra::{DMatrix, Vector3};
use spatial::model::{lock::lock, reroot::reroot, urdf};
use spatial::random::{random_state, Rng};
use spatial::{crba, forward_kinematics, pose_of, rnea, Data, Model};
use std::path::PathBuf;
use std::process::Command;

fn rigidtree() -> Command {
    Command::new(env!("CARGO_BIN_EXE_rigidtree"))
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rigidtree-export-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The model the CLI builds: --lock, then --root, then --gravity.
fn expected(
    builtin: &str,
    lock_arg: Option<(&str, f64)>,
    root: Option<&str>,
    g: Option<[f64; 3]>,
) -> Model {
    let mut m = hoap3::models::builtin(builtin).unwrap();
    if let Some((j, v)) = lock_arg {
        m = lock(&m, &[(j.to_string(), v)]).unwrap();
    }
    if let Some(r) = root {
        m = reroot(&m, r).unwrap();
    }
    if let Some(g) = g {
        m = m.with_gravity(Vector3::from(g));
    }
    m
}

fn rel_err(a: &[f64], b: &[f64]) -> f64 {
    let scale = b.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
        / scale
}

/// RNEA and CRBA of two models with the same joint order, at seeded states.
fn dynamics_difference(a: &Model, b: &Model, seed: u64) -> f64 {
    assert_eq!(
        a.joint_names().collect::<Vec<_>>(),
        b.joint_names().collect::<Vec<_>>()
    );
    let (mut da, mut db) = (Data::new(a), Data::new(b));
    let mut rng = Rng::new(seed);
    let mut worst = 0.0f64;
    for _ in 0..4 {
        let (q, qd, qdd) = random_state(&mut rng, a.dof());
        let ta = rnea(a, &mut da, &q, &qd, &qdd, None).to_vec();
        let tb = rnea(b, &mut db, &q, &qd, &qdd, None).to_vec();
        worst = worst.max(rel_err(&ta, &tb));
        let ha: DMatrix<f64> = crba(a, &mut da, &q).clone();
        let hb: DMatrix<f64> = crba(b, &mut db, &q).clone();
        worst = worst.max(rel_err(ha.as_slice(), hb.as_slice()));
    }
    worst
}

#[test]
fn every_builtin_and_transform_round_trips() {
    let dir = scratch("round-trip");
    type Case = (
        &'static str,
        Option<(&'static str, f64)>,
        Option<&'static str>,
        Option<[f64; 3]>,
    );
    let mut cases: Vec<Case> = Vec::new();
    for (builtin, lock_joint, root) in [
        ("hoap3-upper", "R_SHR_R_EB_joint", "L_HAND"),
        ("hoap3-right", "WAIST_L_LR_joint", "CHEST"),
        ("hoap3-left", "WAIST_R_LR_joint", "HEAD"),
        ("hoap3", "WAIST_R_LR_joint", "R_FOOT"),
    ] {
        cases.push((builtin, None, None, None));
        for g in [
            [0.0, 0.0, 0.0],
            [0.0, 0.0, -1.62],
            [0.0, 0.0, -9.81],
            [1.5, -2.0, 3.0],
        ] {
            cases.push((builtin, None, None, Some(g)));
        }
        cases.push((builtin, None, Some(root), None));
        cases.push((builtin, Some((lock_joint, 0.3)), None, None));
        cases.push((
            builtin,
            Some((lock_joint, -0.2)),
            Some(root),
            Some([0.0, 0.0, -1.62]),
        ));
    }
    for (k, (builtin, lock_arg, root, g)) in cases.into_iter().enumerate() {
        let path = dir.join(format!("case{k}.urdf"));
        let mut cmd = rigidtree();
        cmd.args(["export-urdf", "-m", builtin, "-o"]).arg(&path);
        let lock_text = lock_arg.map(|(j, v)| format!("{j}={v}"));
        if let Some(l) = &lock_text {
            cmd.args(["--lock", l]);
        }
        if let Some(r) = root {
            cmd.args(["--root", r]);
        }
        let g_text = g.map(|g| format!("{},{},{}", g[0], g[1], g[2]));
        if let Some(g) = &g_text {
            cmd.arg(format!("--gravity={g}"));
        }
        let out = cmd.output().unwrap();
        let what =
            format!("case {k}: {builtin} lock {lock_text:?} root {root:?} gravity {g_text:?}");
        assert!(
            out.status.success(),
            "{what}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let want = expected(builtin, lock_arg, root, g);
        let back = urdf::from_file(&path).unwrap_or_else(|e| panic!("{what}: {e}"));
        assert_eq!(back.gravity(), want.gravity(), "{what}: gravity");
        assert_eq!(back.root_name(), want.root_name(), "{what}: root");
        assert_eq!(back.dof(), want.dof(), "{what}");
        assert!(
            (back.total_mass() - want.total_mass()).abs() < 1e-12 * want.total_mass(),
            "{what}: mass"
        );
        let e = dynamics_difference(&want, &back, k as u64);
        assert!(e < 1e-12, "{what}: the re-imported model differs by {e:e}");
        // Link frames (re-rooted bodies) and named frames land where they were.
        let mut rng = Rng::new(100 + k as u64);
        let (q, _, _) = random_state(&mut rng, want.dof());
        let (mut dw, mut db) = (Data::new(&want), Data::new(&back));
        forward_kinematics(&want, &mut dw, &q);
        forward_kinematics(&back, &mut db, &q);
        for name in [
            "R_FOOT", "L_HAND", "HEAD", "CHEST", "WAIST", "R_KN", "L_EB", "R_SAA",
        ] {
            let (Some(lw), Some(lb)) = (want.locate(name), back.locate(name)) else {
                assert!(want.locate(name).is_none(), "{what}: {name} lost");
                continue;
            };
            let (pw, pb) = (pose_of(&want, &dw, lw), pose_of(&back, &db, lb));
            let d = (pw.translation - pb.translation).abs().max()
                + (pw.rotation - pb.rotation).abs().max();
            assert!(d < 1e-12, "{what}: frame {name} moved by {d:e}");
        }
        // What other tools will see differently is said on standard error.
        let stderr = String::from_utf8_lossy(&out.stderr);
        let size = want.gravity().norm();
        assert_eq!(
            stderr.contains("other tools will assume 9.81 m/s^2"),
            (size - 9.81).abs() > 1e-9,
            "{what}: {stderr}"
        );
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.contains("Left out: mimic tags"), "{what}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_gravity_element_is_what_other_readers_skip() {
    let dir = scratch("element");
    let path = dir.join("moon.urdf");
    let out = rigidtree()
        .args([
            "export-urdf",
            "-m",
            "hoap3-right",
            "--gravity=0,0,-1.62",
            "-o",
        ])
        .arg(&path)
        .output()
        .unwrap();
    assert!(out.status.success());
    assert_eq!(
        String::from_utf8_lossy(&out.stderr),
        "warning: gravity is 1.62 m/s^2 (0 0 -1.62 in root coordinates): other tools will \
         assume 9.81 m/s^2 (only rigidtree reads the <rigidtree gravity> element)\n\
         warning: 6 re-rooted link(s) (\"R_AFE\", \"R_KN\", \"R_LFE\", …) are \
         written at their joint frames: other tools place those links there (the dynamics are \
         the same; rigidtree restores the link frames)\n"
    );
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(
        text.contains(r#"<rigidtree gravity="0 0 -1.62">"#),
        "{text}"
    );
    // --quiet: no warnings.
    let out = rigidtree()
        .args([
            "--quiet",
            "export-urdf",
            "-m",
            "hoap3-right",
            "--gravity=0,0,-1.62",
            "-o",
        ])
        .arg(&path)
        .output()
        .unwrap();
    assert!(out.status.success());
    assert_eq!(String::from_utf8_lossy(&out.stderr), "");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn help_says_what_the_export_leaves_out() {
    let out = rigidtree()
        .args(["export-urdf", "--help"])
        .output()
        .unwrap();
    let help = String::from_utf8_lossy(&out.stdout);
    assert!(help.contains("Left out: mimic tags"), "{help}");
    assert!(help.contains("same gravity vector"), "{help}");
}
