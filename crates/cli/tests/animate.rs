//! `rigidtree animate`: the page of the committed walk and dance (size, self-contained, what the
//! engine put in it), the walk drawn in one world frame across its root switches, and bad input
//! (one `error:` line, no file). The page in a real browser: scripts/browser-test.
mod common;
use common::{page_data, unbase64};
use serde_json::Value;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_rigidtree")
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("rigidtree-animate-{}-{name}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

fn run(args: &[&str], dir: &Path) -> Output {
    Command::new(bin())
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run rigidtree")
}

fn i16s(d: &Value, key: &str) -> Vec<i16> {
    unbase64(d[key].as_str().unwrap())
        .chunks(2)
        .map(|b| i16::from_le_bytes([b[0], b[1]]))
        .collect()
}

fn animate(model: &str, input: &Path, dir: &Path, extra: &[&str]) -> (String, Value) {
    let out = dir.join("motion.html");
    let mut args = vec!["animate", "-m", model, "-i", input.to_str().unwrap(), "-o"];
    args.push(out.to_str().unwrap());
    args.extend_from_slice(extra);
    let done = run(&args, dir);
    assert!(
        done.status.success(),
        "{}",
        String::from_utf8_lossy(&done.stderr)
    );
    let html = fs::read_to_string(&out).unwrap();
    let d = page_data(&html);
    (html, d)
}

/// Nothing is loaded from elsewhere: no external script, style, image or font.
fn assert_self_contained(html: &str) {
    for needle in [
        "<script src",
        "<link",
        "<img",
        "@import",
        "url(",
        "http://",
        "https://",
    ] {
        assert!(!html.contains(needle), "the page contains {needle:?}");
    }
}

#[test]
fn the_walk_page_is_small_self_contained_and_walks_in_one_world_frame() {
    let dir = scratch("walk");
    let (html, d) = animate("hoap3-right", &repo().join("data/walk.csv"), &dir, &[]);
    assert!(html.len() < 5_000_000, "{} bytes", html.len());
    assert_self_contained(&html);
    assert_eq!(d["rows"], 3161);
    let frames = d["frames"].as_u64().unwrap() as usize;
    // 30 frames/s over the walk's duration (a row every 0.01 s), plus the last row.
    let end = fs::read_to_string(repo().join("data/walk.csv")).unwrap();
    let last_time: f64 = end
        .lines()
        .last()
        .unwrap()
        .split(',')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    let at_30 = (last_time * 30.0).floor() as usize + 1;
    assert!(
        frames == at_30 || frames == at_30 + 1,
        "{frames} frames for {last_time} s"
    );
    assert_eq!(d["walk"], true);
    assert_eq!(d["torques"], "rnea");
    let roots: Vec<&str> = d["roots"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r.as_str().unwrap())
        .collect();
    assert!(
        roots.contains(&"R_FOOT") && roots.contains(&"L_FOOT"),
        "{roots:?}"
    );

    // The centre of mass moves forward by the walk's length, without a jump at any of the
    // root switches: a switch that did not carry the world placement would move the robot by
    // a step (about 6 cm); the CoM's fastest is about 0.33 m/s (1.1 cm per frame) in the
    // double supports, where the root switches.
    let scale = d["posScale"].as_f64().unwrap();
    let com: Vec<f64> = i16s(&d, "com")
        .iter()
        .map(|&v| f64::from(v) * scale)
        .collect();
    assert_eq!(com.len(), 3 * frames);
    let forward = com[3 * (frames - 1)] - com[0];
    assert!(forward > 0.3, "the CoM went {forward} m forward");
    for f in 1..frames {
        let step = ((com[3 * f] - com[3 * f - 3]).powi(2)
            + (com[3 * f + 1] - com[3 * f - 2]).powi(2))
        .sqrt();
        assert!(step < 0.02, "the CoM jumps {step} m at frame {f}");
    }
    // A sole is on the ground in every frame (the support polygon has a foot's 4 corners at
    // least), and the ZMP is defined in every frame.
    let stride = 1 + 2 * d["maxSupport"].as_u64().unwrap() as usize;
    let support = i16s(&d, "support");
    for f in 0..frames {
        assert!(
            support[f * stride] >= 4,
            "frame {f}: {} support points",
            support[f * stride]
        );
    }
    let zmp = i16s(&d, "zmp");
    assert!(
        zmp.chunks(3).all(|p| p[0] != i16::MIN),
        "a frame without ZMP"
    );
    // The ZMP is inside the support polygon (the generator keeps it there) in most frames.
    let mut inside = 0;
    for f in 0..frames {
        let n = support[f * stride] as usize;
        let pts: Vec<(f64, f64)> = (0..n)
            .map(|k| {
                let x = f64::from(support[f * stride + 1 + 2 * k]) * scale;
                let y = f64::from(support[f * stride + 2 + 2 * k]) * scale;
                (x, y)
            })
            .collect();
        let (zx, zy) = (
            f64::from(zmp[3 * f]) * scale,
            f64::from(zmp[3 * f + 1]) * scale,
        );
        let ccw = (0..n).all(|k| {
            let (a, b) = (pts[k], pts[(k + 1) % n]);
            (b.0 - a.0) * (zy - a.1) - (b.1 - a.1) * (zx - a.0) >= -1e-3 * 0.1
        });
        inside += usize::from(ccw);
    }
    assert!(
        inside * 10 >= frames * 9,
        "the ZMP is in the support polygon in {inside} of {frames} frames"
    );
    // One link per body and the root, each with something to draw.
    assert_eq!(d["links"].as_array().unwrap().len(), 24);
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn the_dance_page_has_rnea_torques_and_no_zmp() {
    let dir = scratch("dance");
    let (html, d) = animate(
        "hoap3-upper",
        &repo().join("data/dance.csv"),
        &dir,
        &["--fps", "10", "--title", "a <dance> & more"],
    );
    assert_self_contained(&html);
    assert!(html.contains("<title>a &lt;dance&gt; &amp; more</title>"));
    assert_eq!(d["walk"], false);
    assert_eq!(d["torques"], "rnea");
    assert_eq!(d["joints"].as_array().unwrap().len(), 8);
    let tau = unbase64(d["tau"].as_str().unwrap());
    assert_eq!(tau.len(), 4 * 8 * d["frames"].as_u64().unwrap() as usize);
    assert!(d["zmp"].as_str().unwrap().is_empty());
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn given_torques_are_used() {
    let dir = scratch("tau");
    let dance = repo().join("data/dance.csv");
    let tau = dir.join("tau.csv");
    let done = run(
        &[
            "inverse",
            "-m",
            "hoap3-upper",
            "-i",
            dance.to_str().unwrap(),
            "-o",
            tau.to_str().unwrap(),
        ],
        &dir,
    );
    assert!(done.status.success());
    let (_, d) = animate("hoap3-upper", &dance, &dir, &["--tau", "tau.csv"]);
    assert_eq!(d["torques"], "given");
    let _ = fs::remove_dir_all(&dir);
}

/// One `error:` line, exit code 2, and the directory as it was.
fn assert_error(args: &[&str], dir: &Path, message: &str) {
    let before: Vec<_> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    let done = run(args, dir);
    let stderr = String::from_utf8_lossy(&done.stderr);
    assert_eq!(done.status.code(), Some(2), "{stderr}");
    assert_eq!(stderr, format!("error: {message}\n"));
    let mut after: Vec<_> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    let mut before = before;
    before.sort();
    after.sort();
    assert_eq!(before, after, "files changed");
}

#[test]
fn bad_input_is_one_line_and_no_file() {
    let dir = scratch("errors");
    // The dance's first rows, with one q: column renamed.
    let text = fs::read_to_string(repo().join("data/dance.csv")).unwrap();
    let short: Vec<&str> = text.lines().take(4).collect();
    fs::write(
        dir.join("in.csv"),
        short.join("\n").replace("q:CHEST_R_SFE_joint,", "q:X,") + "\n",
    )
    .unwrap();
    assert_error(
        &[
            "animate",
            "-m",
            "hoap3-upper",
            "-i",
            "in.csv",
            "-o",
            "out.html",
        ],
        &dir,
        "in.csv:1: missing columns \"q:CHEST_R_SFE_joint\"",
    );
    fs::write(dir.join("ok.csv"), short.join("\n") + "\n").unwrap();
    assert_error(
        &[
            "animate",
            "-m",
            "hoap3-upper",
            "-i",
            "ok.csv",
            "-o",
            "nodir/out.html",
        ],
        &dir,
        "nodir/out.html: directory nodir does not exist",
    );
    assert_error(
        &[
            "animate",
            "-m",
            "hoap3-upper",
            "-i",
            "ok.csv",
            "-o",
            "out.html",
            "--fps",
            "0",
        ],
        &dir,
        "--fps: 0 is not a number of frames per second in (0, 1000]",
    );
    assert_error(
        &["animate", "-m", "hoap3-upper", "-i", "ok.csv", "-o", "out.html", "--tau", "ok.csv"],
        &dir,
        "ok.csv:1: missing columns \"tau:CHEST_R_SFE_joint\", \"tau:R_SFE_R_SAA_joint\", \"tau:R_SAA_R_SHR_joint\", \"tau:R_SHR_R_EB_joint\", \"tau:CHEST_L_SFE_joint\", \"tau:L_SFE_L_SAA_joint\", \"tau:L_SAA_L_SHR_joint\", \"tau:L_SHR_L_EB_joint\"",
    );
    // A root the model does not have, on line 3.
    let header = short[0].to_string() + ",root";
    let rows: Vec<String> = short[1..]
        .iter()
        .enumerate()
        .map(|(k, r)| format!("{r},{}", if k == 1 { "NOPE" } else { "" }))
        .collect();
    fs::write(
        dir.join("root.csv"),
        format!("{header}\n{}\n", rows.join("\n")),
    )
    .unwrap();
    assert_error(
        &[
            "animate",
            "-m",
            "hoap3-upper",
            "-i",
            "root.csv",
            "-o",
            "out.html",
        ],
        &dir,
        "root.csv:3: column \"root\": model has no link or frame \"NOPE\"",
    );
    // An existing page is left as it was.
    fs::write(dir.join("out.html"), "old").unwrap();
    assert_error(
        &[
            "animate",
            "-m",
            "hoap3-upper",
            "-i",
            "in.csv",
            "-o",
            "out.html",
        ],
        &dir,
        "in.csv:1: missing columns \"q:CHEST_R_SFE_joint\"",
    );
    assert_eq!(fs::read_to_string(dir.join("out.html")).unwrap(), "old");
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn reproduce_writes_the_walk_and_dance_pages() {
    let dir = scratch("reproduce");
    let done = run(
        &[
            "reproduce",
            "--out",
            "out",
            "--quick",
            "--svg-only",
            "--quiet",
        ],
        &dir,
    );
    assert!(
        done.status.success(),
        "{}",
        String::from_utf8_lossy(&done.stderr)
    );
    for (page, rows, walk) in [("walk.html", 3161, true), ("dance.html", 4326, false)] {
        let html = fs::read_to_string(dir.join("out").join(page)).unwrap();
        assert_self_contained(&html);
        let d = page_data(&html);
        assert_eq!(d["rows"], rows, "{page}");
        assert_eq!(d["walk"], walk, "{page}");
        assert_eq!(d["torques"], "rnea", "{page}");
    }
    let _ = fs::remove_dir_all(&dir);
}

fn f64s(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn a_urdf_is_drawn_with_its_visual_shapes() {
    // crates/animate/tests/shapes.urdf: base cylinder, arm box + rotated cylinder + welded
    // sphere, tool mesh only.
    let dir = scratch("shapes");
    let tests = repo().join("crates/animate/tests");
    let model = tests.join("shapes.urdf");
    let (_, d) = animate(
        model.to_str().unwrap(),
        &tests.join("shapes.csv"),
        &dir,
        &[],
    );
    let links = d["links"].as_array().unwrap();
    let names: Vec<&str> = links.iter().map(|l| l["name"].as_str().unwrap()).collect();
    assert_eq!(names, ["base", "arm", "tool"]);
    let base = &links[0]["shapes"].as_array().unwrap();
    assert_eq!(base.len(), 1);
    assert_eq!(base[0]["kind"], "cylinder");
    assert_eq!(f64s(&base[0]["center"]), [0.0, 0.0, 0.05]);
    assert_eq!(f64s(&base[0]["half"]), [0.1, 0.1, 0.05]);
    assert_eq!(f64s(&base[0]["rgba"]), [0.5, 0.5, 0.5, 1.0]);
    assert_eq!(links[0]["shapesOnly"], true);
    let arm = &links[1]["shapes"].as_array().unwrap();
    let kinds: Vec<&str> = arm.iter().map(|s| s["kind"].as_str().unwrap()).collect();
    assert_eq!(kinds, ["box", "cylinder", "sphere"]);
    assert_eq!(f64s(&arm[0]["center"]), [0.2, 0.0, 0.0]);
    assert_eq!(f64s(&arm[0]["half"]), [0.2, 0.03, 0.03]);
    assert_eq!(f64s(&arm[0]["rgba"]), [0.9, 0.1, 0.1, 1.0]);
    // rpy = (π/2, 0, 0): the cylinder's axis (its z) is the link's −y; its colour is the
    // material named in the base's visual.
    assert_eq!(f64s(&arm[1]["axes"][2]), [0.0, -1.0, 0.0]);
    assert_eq!(f64s(&arm[1]["rgba"]), [0.5, 0.5, 0.5, 1.0]);
    // The sphere of the welded link `hand`, at the fixed joint's origin in the arm frame, in
    // the robot-level material's colour.
    assert_eq!(f64s(&arm[2]["center"]), [0.4, 0.0, 0.0]);
    assert_eq!(f64s(&arm[2]["half"]), [0.05, 0.05, 0.05]);
    assert_eq!(f64s(&arm[2]["rgba"]), [0.1, 0.2, 0.9, 1.0]);
    assert_eq!(links[1]["shapesOnly"], true);
    // The tool has a mesh only: no shapes, its capsules stay.
    assert!(links[2].get("shapes").is_none());
    assert!(!links[2]["capsules"].as_array().unwrap().is_empty());

    // Re-rooted at the tool, the shapes stay on their links, in the same link frames.
    let (_, r) = animate(
        model.to_str().unwrap(),
        &tests.join("shapes.csv"),
        &dir,
        &["--root", "tool"],
    );
    let by_name = |d: &Value, name: &str| -> Value {
        d["links"]
            .as_array()
            .unwrap()
            .iter()
            .find(|l| l["name"] == name)
            .unwrap()["shapes"]
            .clone()
    };
    for name in ["base", "arm"] {
        let (a, b) = (by_name(&d, name), by_name(&r, name));
        for (x, y) in a.as_array().unwrap().iter().zip(b.as_array().unwrap()) {
            for key in ["center", "half"] {
                for (p, q) in f64s(&x[key]).iter().zip(f64s(&y[key])) {
                    assert!((p - q).abs() < 1e-6, "{name} {key}: {x} vs {y}");
                }
            }
        }
    }
    // A built-in model has no shapes.
    let (_, h) = animate(
        "hoap3-upper",
        &repo().join("data/dance.csv"),
        &dir,
        &["--fps", "5"],
    );
    assert!(h["links"]
        .as_array()
        .unwrap()
        .iter()
        .all(|l| l.get("shapes").is_none()));
    let _ = fs::remove_dir_all(&dir);
}
