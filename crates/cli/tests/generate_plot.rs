//! `generate walk|dance` against the generators, and `plot` (SVG and PNG).
mod common;
use common::*;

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
fn generate_walk_floating_base_matches_the_committed_file() {
    let dir = temp_dir("generate-floating");
    let out_path = dir.join("walk_floating.csv");
    let out = run(&["generate", "walk", "--floating-base", "-o", s(&out_path)]);
    assert_ok(&out);
    assert_eq!(
        fs::read(&out_path).unwrap(),
        fs::read(repo().join("data/walk_floating.csv")).unwrap(),
        "generate walk --floating-base = data/walk_floating.csv"
    );
    // Another gait and stride: the library's floating walk.
    let short = dir.join("short.csv");
    assert_ok(&run(&[
        "generate",
        "walk",
        "--floating-base",
        "--steps",
        "1",
        "--stride",
        "3",
        "-o",
        s(&short),
    ]));
    let params = hoap3::walk::GaitParams {
        steps: 1,
        csv_stride: 3,
        ..Default::default()
    };
    let result = hoap3::walk::walk(&params).unwrap();
    let model = hoap3::models::hoap3_floating().unwrap();
    let expected = hoap3::walk::floating_walk(&result, 3)
        .unwrap()
        .to_csv_bytes(&model);
    assert_eq!(fs::read(&short).unwrap(), expected);
    let text = String::from_utf8(expected).unwrap();
    assert!(text.starts_with("time,contacts,q:root_joint:x,"));
    assert!(text.contains(",R_FOOT,") && text.contains(",L_FOOT,"));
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
