//! Bad inputs of every command: exit code 2, one line on stderr, no panic, nothing left behind
//! (the rows of docs/ERRORS.md are run by errors_matrix.rs).
mod common;
use common::*;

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
        r#"<robot name="f"><link name="a"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link><link name="b"><inertial><mass value="1"/><inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link>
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
