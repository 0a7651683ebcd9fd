//! `inverse`, `forward` and `validate` on floating-base models (nq ≠ nv), with and without
//! contacts, against the engine row by row.
mod common;
use common::*;
use spatial::random::random_model_state;
use spatial::{contact_dynamics, contact_inverse_dynamics, ContactKind, ContactSet};

/// A trajectory of `model` with `time`, then per quantity its columns in model order (`q` with
/// the configuration names, `tau` with the effort names, the others with the velocity names),
/// and optionally a `contacts` column.
fn floating_trajectory(
    model: &Model,
    quantities: &[(&str, &[f64])],
    rows: usize,
    contacts: Option<Vec<String>>,
) -> Trajectory {
    let mut columns = Vec::new();
    let mut names = Vec::new();
    for (quantity, _) in quantities {
        let coordinates = match *quantity {
            "q" => model.configuration_names(),
            "tau" => model.effort_names(),
            _ => model.velocity_names(),
        };
        columns.extend(coordinates.iter().map(|c| format!("{quantity}:{c}")));
        names.push(coordinates.len());
    }
    let mut data = Vec::new();
    for r in 0..rows {
        for ((_, values), &w) in quantities.iter().zip(&names) {
            data.extend_from_slice(&values[r * w..(r + 1) * w]);
        }
    }
    Trajectory {
        time: Some((0..rows).map(|r| r as f64 * 0.005).collect()),
        root: None,
        contacts,
        columns,
        data,
    }
}

/// The values of `<quantity>:<name>` for every name, row-major.
fn block(t: &Trajectory, quantity: &str, names: &[String]) -> Vec<f64> {
    let cols: Vec<Vec<f64>> = names
        .iter()
        .map(|n| column(t, &format!("{quantity}:{n}")))
        .collect();
    (0..t.rows())
        .flat_map(|r| cols.iter().map(move |c| c[r]))
        .collect()
}

/// Random states of `model`: (q, q̇, q̈), nq and nv per row.
fn floating_states(model: &Model, rows: usize, seed: u64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut rng = Rng::new(seed);
    let (mut q, mut qd, mut qdd) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..rows {
        let (a, b, c) = random_model_state(model, &mut rng);
        q.extend(a);
        qd.extend(b);
        qdd.extend(c);
    }
    (q, qd, qdd)
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn inverse_on_a_floating_base_equals_the_engine_per_row() {
    let dir = temp_dir("floating-inverse");
    let urdf = repo().join("models/hoap3.urdf");
    let cases: Vec<(Vec<&str>, Model)> = vec![
        (vec!["-m", "hoap3-floating"], builtin("hoap3-floating")),
        (
            vec!["-m", s(&urdf), "--floating-base"],
            urdf::from_file(&urdf)
                .unwrap()
                .with_floating_base()
                .unwrap(),
        ),
    ];
    for (model_args, model) in cases {
        let (nq, nv) = (model.nq(), model.nv());
        assert_eq!(nq, nv + 1);
        let rows = 200;
        let (q, qd, qdd) = floating_states(&model, rows, 11);
        let input = dir.join("in.csv");
        write_trajectory(
            &input,
            &floating_trajectory(&model, &[("qdd", &qdd), ("q", &q), ("qd", &qd)], rows, None),
        )
        .unwrap();
        let mut data = Data::new(&model);
        let expected: Vec<f64> = (0..rows)
            .flat_map(|r| {
                rnea(
                    &model,
                    &mut data,
                    &q[r * nq..(r + 1) * nq],
                    &qd[r * nv..(r + 1) * nv],
                    &qdd[r * nv..(r + 1) * nv],
                    None,
                )
                .to_vec()
            })
            .collect();
        let output = dir.join("tau.csv");
        let mut outputs = Vec::new();
        for extra in [&["--chunk-rows", "7"][..], &[], &["--threads", "1"]] {
            let mut args = vec!["inverse"];
            args.extend(&model_args);
            args.extend(["-i", s(&input), "-o", s(&output)]);
            args.extend(extra);
            assert_ok(&run(&args));
            let t = read_trajectory(&output).unwrap();
            let columns: Vec<String> = model
                .effort_names()
                .iter()
                .map(|n| format!("tau:{n}"))
                .collect();
            assert_eq!(t.columns, columns);
            assert_eq!(
                &t.columns[..6],
                &[
                    "tau:root_joint:nx",
                    "tau:root_joint:ny",
                    "tau:root_joint:nz",
                    "tau:root_joint:fx",
                    "tau:root_joint:fy",
                    "tau:root_joint:fz"
                ]
            );
            let tau = block(&t, "tau", &model.effort_names());
            for r in 0..rows {
                let (a, b) = (&tau[r * nv..(r + 1) * nv], &expected[r * nv..(r + 1) * nv]);
                let scale = 1.0 + b.iter().fold(0.0f64, |m, x| m.max(x.abs()));
                let e = max_abs_diff(a, b) / scale;
                assert!(e <= 1e-12, "row {r}: {e:e}");
            }
            outputs.push(fs::read(&output).unwrap());
        }
        assert_eq!(outputs[0], outputs[1]);
        assert_eq!(outputs[1], outputs[2]);

        // The round trip: inverse --with-state feeds forward, which gives back q̈ (ABA and
        // CRBA), and validate passes.
        let state = dir.join("state.csv");
        let mut args = vec!["inverse"];
        args.extend(&model_args);
        args.extend(["-i", s(&input), "-o", s(&state), "--with-state"]);
        assert_ok(&run(&args));
        for algo in ["aba", "crba"] {
            let back = dir.join("back.csv");
            let mut args = vec!["forward"];
            args.extend(&model_args);
            args.extend(["--algo", algo, "-i", s(&state), "-o", s(&back)]);
            assert_ok(&run(&args));
            let t = read_trajectory(&back).unwrap();
            let got = block(&t, "qdd", &model.velocity_names());
            let e = max_abs_diff(&got, &qdd);
            assert!(e < 1e-9, "{algo}: {e:e}");
        }
        let mut args = vec!["validate"];
        args.extend(&model_args);
        args.extend(["-i", s(&input), "--tolerance", "1e-9"]);
        let out = run(&args);
        assert_ok(&out);
        assert!(stdout(&out).contains("PASS"), "{}", stdout(&out));
        assert!(stdout(&out).contains("root_joint:wx"), "{}", stdout(&out));
    }
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn a_quaternion_off_unit_norm_is_one_error_naming_row_and_columns() {
    let dir = temp_dir("floating-quaternion");
    let model = builtin("hoap3-floating");
    let (nq, rows) = (model.nq(), 5);
    let (mut q, qd, qdd) = floating_states(&model, rows, 3);
    // Row 3 (line 5): the quaternion scaled by 2; row 1 off by 1e-7 only (accepted).
    for k in 3..7 {
        q[3 * nq + k] *= 2.0;
        q[nq + k] *= 1.0 + 1e-7;
    }
    let input = dir.join("in.csv");
    write_trajectory(
        &input,
        &floating_trajectory(&model, &[("q", &q), ("qd", &qd), ("qdd", &qdd)], rows, None),
    )
    .unwrap();
    let output = dir.join("out.csv");
    for command in ["inverse", "validate"] {
        let mut args = vec![command, "-m", "hoap3-floating", "-i", s(&input)];
        if command == "inverse" {
            args.extend(["-o", s(&output)]);
        }
        let out = run(&args);
        assert_eq!(out.status.code(), Some(2), "{command}");
        let err = stderr(&out);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(
            err.starts_with(&format!(
                "error: {}:5: columns \"q:root_joint:qx\" … \"q:root_joint:qw\": the base \
                 quaternion (",
                s(&input)
            )),
            "{err}"
        );
        assert!(err.contains("has norm 2"), "{err}");
        assert!(!output.exists(), "{command} wrote an output");
    }
    let _ = fs::remove_dir_all(&dir);
}

/// Two 6D sole contacts on hoap3-floating: `forward --contacts` equals `contact_dynamics` per
/// row; its q̈ fed to `inverse --contacts` gives torques with no base wrench whose forward
/// dynamics is that q̈ again.
#[test]
fn contacts_forward_and_inverse_agree_with_the_engine() {
    let dir = temp_dir("floating-contacts");
    let model = builtin("hoap3-floating");
    let (nq, nv, rows) = (model.nq(), model.nv(), 40);
    let (q, qd, tau) = floating_states(&model, rows, 5);
    // The base unactuated: no wrench on it.
    let mut tau = tau;
    for r in 0..rows {
        tau[r * nv..r * nv + 6].fill(0.0);
    }
    let input = dir.join("in.csv");
    write_trajectory(
        &input,
        &floating_trajectory(&model, &[("q", &q), ("qd", &qd), ("tau", &tau)], rows, None),
    )
    .unwrap();
    let set = ContactSet::new(&model, &["R_FOOT", "L_FOOT"], ContactKind::SixD).unwrap();
    let mut data = Data::new(&model);
    let (mut qdd, mut forces) = (Vec::new(), Vec::new());
    for r in 0..rows {
        let (a, f) = contact_dynamics(
            &model,
            &mut data,
            &q[r * nq..(r + 1) * nq],
            &qd[r * nv..(r + 1) * nv],
            &tau[r * nv..(r + 1) * nv],
            &set,
        )
        .unwrap();
        qdd.extend_from_slice(a);
        forces.extend_from_slice(f);
    }
    let fd = dir.join("fd.csv");
    assert_ok(&run(&[
        "forward",
        "-m",
        "hoap3-floating",
        "--contacts",
        "R_FOOT,L_FOOT",
        "-i",
        s(&input),
        "-o",
        s(&fd),
        "--with-state",
    ]));
    let t = read_trajectory(&fd).unwrap();
    let force_names: Vec<String> = ["R_FOOT", "L_FOOT"]
        .iter()
        .flat_map(|f| ["nx", "ny", "nz", "fx", "fy", "fz"].map(|c| format!("{f}:{c}")))
        .collect();
    assert_eq!(t.columns[nv], "force:R_FOOT:nx");
    assert_eq!(t.columns[nv + 11], "force:L_FOOT:fz");
    assert_eq!(t.columns[nv + 12], "q:root_joint:x");
    let got = block(&t, "qdd", &model.velocity_names());
    assert_eq!(
        got, qdd,
        "forward --contacts is contact_dynamics, bit for bit"
    );
    assert_eq!(block(&t, "force", &force_names), forces);
    // The soles carry the robot: the vertical forces are of the order of its weight, not zero.
    let fz: f64 = (0..rows)
        .map(|r| forces[r * 12 + 5] + forces[r * 12 + 11])
        .sum();
    assert!(fz.abs() > 1.0, "{fz}");

    // Inverse with contacts on the constrained motion (the forward output with q̈ as input).
    let motion = dir.join("motion.csv");
    write_trajectory(
        &motion,
        &floating_trajectory(&model, &[("q", &q), ("qd", &qd), ("qdd", &qdd)], rows, None),
    )
    .unwrap();
    let id = dir.join("id.csv");
    assert_ok(&run(&[
        "inverse",
        "-m",
        "hoap3-floating",
        "--contacts",
        "R_FOOT,L_FOOT",
        "-i",
        s(&motion),
        "-o",
        s(&id),
    ]));
    let t = read_trajectory(&id).unwrap();
    let tau_id = block(&t, "tau", &model.effort_names());
    let f_id = block(&t, "force", &force_names);
    for r in 0..rows {
        let (expected_tau, expected_f) = contact_inverse_dynamics(
            &model,
            &mut data,
            &q[r * nq..(r + 1) * nq],
            &qd[r * nv..(r + 1) * nv],
            &qdd[r * nv..(r + 1) * nv],
            &set,
        )
        .unwrap();
        assert_eq!(&tau_id[r * nv..(r + 1) * nv], expected_tau, "row {r}");
        assert_eq!(&f_id[r * 12..(r + 1) * 12], expected_f, "row {r}");
        let base = tau_id[r * nv..r * nv + 6]
            .iter()
            .fold(0.0f64, |m, x| m.max(x.abs()));
        assert!(base < 1e-9, "row {r}: base wrench {base:e}");
        // The same motion again from those torques.
        let (a, _) = contact_dynamics(
            &model,
            &mut data,
            &q[r * nq..(r + 1) * nq],
            &qd[r * nv..(r + 1) * nv],
            &tau_id[r * nv..(r + 1) * nv],
            &set,
        )
        .unwrap();
        let e = max_abs_diff(a, &qdd[r * nv..(r + 1) * nv]);
        let scale = 1.0
            + qdd[r * nv..(r + 1) * nv]
                .iter()
                .fold(0.0f64, |m, x| m.max(x.abs()));
        assert!(e / scale < 1e-8, "row {r}: {e:e}");
    }
    let _ = fs::remove_dir_all(&dir);
}

/// `--contacts auto`: each row's set from the `contacts` column; columns for every frame that
/// appears, zero where a frame is not in contact; standard input works too. 3D contacts name
/// their components fx, fy, fz.
#[test]
fn contacts_auto_follow_the_contacts_column() {
    let dir = temp_dir("floating-auto");
    let model = builtin("hoap3-floating");
    let (nq, nv, rows) = (model.nq(), model.nv(), 9);
    let (q, qd, mut tau) = floating_states(&model, rows, 8);
    for r in 0..rows {
        tau[r * nv..r * nv + 6].fill(0.0);
    }
    let fields = ["R_FOOT", "R_FOOT+L_FOOT", "L_FOOT"];
    let contacts: Vec<String> = (0..rows).map(|r| fields[r % 3].to_string()).collect();
    let input = dir.join("in.csv");
    write_trajectory(
        &input,
        &floating_trajectory(
            &model,
            &[("q", &q), ("qd", &qd), ("tau", &tau)],
            rows,
            Some(contacts.clone()),
        ),
    )
    .unwrap();
    for (kind, arg, components) in [
        (
            ContactKind::SixD,
            "6d",
            &["nx", "ny", "nz", "fx", "fy", "fz"][..],
        ),
        (ContactKind::ThreeD, "3d", &["fx", "fy", "fz"][..]),
    ] {
        let out = dir.join("fd.csv");
        assert_ok(&run(&[
            "forward",
            "-m",
            "hoap3-floating",
            "--contacts",
            "auto",
            "--contact-kind",
            arg,
            "-i",
            s(&input),
            "-o",
            s(&out),
        ]));
        let from_stdin = run_in(
            &[
                "forward",
                "-m",
                "hoap3-floating",
                "--contacts",
                "auto",
                "--contact-kind",
                arg,
                "-o",
                "-",
            ],
            &fs::read(&input).unwrap(),
        );
        assert_ok(&from_stdin);
        assert_eq!(from_stdin.stdout, fs::read(&out).unwrap());
        let t = read_trajectory(&out).unwrap();
        let dim = components.len();
        let force_names: Vec<String> = ["R_FOOT", "L_FOOT"]
            .iter()
            .flat_map(|f| components.iter().map(move |c| format!("{f}:{c}")))
            .collect();
        assert_eq!(t.columns.len(), nv + 2 * dim);
        let got = block(&t, "qdd", &model.velocity_names());
        let f = block(&t, "force", &force_names);
        let mut data = Data::new(&model);
        for r in 0..rows {
            let frames: Vec<&str> = contacts[r].split('+').collect();
            let set = ContactSet::new(&model, &frames, kind).unwrap();
            let (a, l) = contact_dynamics(
                &model,
                &mut data,
                &q[r * nq..(r + 1) * nq],
                &qd[r * nv..(r + 1) * nv],
                &tau[r * nv..(r + 1) * nv],
                &set,
            )
            .unwrap();
            assert_eq!(&got[r * nv..(r + 1) * nv], a, "{arg} row {r}");
            let row = &f[r * 2 * dim..(r + 1) * 2 * dim];
            for (c, frame) in frames.iter().enumerate() {
                let slot = if *frame == "R_FOOT" { 0 } else { dim };
                assert_eq!(&row[slot..slot + dim], &l[c * dim..(c + 1) * dim]);
            }
            if frames.len() == 1 {
                let other = if frames[0] == "R_FOOT" { dim } else { 0 };
                assert!(row[other..other + dim].iter().all(|x| *x == 0.0));
            }
        }
    }
    let _ = fs::remove_dir_all(&dir);
}

#[test]
fn contact_errors_are_one_line_and_write_nothing() {
    let dir = temp_dir("floating-contact-errors");
    let model = builtin("hoap3-floating");
    let rows = 4;
    let (q, qd, qdd) = floating_states(&model, rows, 9);
    let fields: Vec<String> = ["R_FOOT", "R_FOOT", "R_FOOTX", "L_FOOT"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let input = dir.join("in.csv");
    write_trajectory(
        &input,
        &floating_trajectory(
            &model,
            &[("q", &q), ("qd", &qd), ("qdd", &qdd), ("tau", &qdd)],
            rows,
            Some(fields),
        ),
    )
    .unwrap();
    let out = dir.join("out.csv");
    let i = s(&input);
    let o = s(&out);
    let cases: Vec<(Vec<&str>, String)> = vec![
        (
            vec![
                "inverse",
                "-m",
                "hoap3-floating",
                "--contacts",
                "R_FOTO",
                "-i",
                i,
                "-o",
                o,
            ],
            "error: --contacts: model \"hoap3-floating\" has no link or frame \"R_FOTO\"; did you \
             mean \"R_FOOT\"?"
                .into(),
        ),
        (
            vec![
                "inverse",
                "-m",
                "hoap3-right",
                "--contacts",
                "L_FOOT",
                "-i",
                i,
                "-o",
                o,
            ],
            "error: --contacts: model \"hoap3-right\" has a fixed base: contacts need a floating \
             base (hoap3-floating, or --floating-base)"
                .into(),
        ),
        (
            vec![
                "forward",
                "-m",
                "hoap3-floating",
                "--contacts",
                "auto",
                "-i",
                i,
                "-o",
                o,
            ],
            format!(
                "error: {i}:4: column \"contacts\": model \"hoap3-floating\" has no link or frame \
                 \"R_FOOTX\"; did you mean \"R_FOOT\" or \"L_FOOT\"?"
            ),
        ),
        (
            // A random q̈ violates the sole's constraint.
            vec![
                "inverse",
                "-m",
                "hoap3-floating",
                "--contacts",
                "R_FOOT",
                "-i",
                i,
                "-o",
                o,
            ],
            format!("error: {i}:2: contact \"R_FOOT\": the motion violates the contact"),
        ),
        (
            // The sole frame and the link it is fixed to: the same constraint twice.
            vec![
                "forward",
                "-m",
                "hoap3-floating",
                "--contacts",
                "R_FOOT,R_AAA",
                "-i",
                i,
                "-o",
                o,
            ],
            format!(
                "error: {i}:2: contact \"R_AAA\": singular contact set [\"R_FOOT\", \"R_AAA\"]"
            ),
        ),
    ];
    for (args, expected) in cases {
        let r = run(&args);
        assert_eq!(r.status.code(), Some(2), "{args:?}");
        let err = stderr(&r);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(
            err.starts_with(&expected),
            "{args:?}:\n{err}\nexpected {expected}"
        );
        assert!(!out.exists(), "{args:?} wrote an output");
    }
    let _ = fs::remove_dir_all(&dir);
}

/// The walk of `hoap3::walk` in `hoap3-floating` coordinates (each row with its support sole at
/// rest at its foothold, as in hoap3's tests), with its `contacts` column, written to `path`;
/// returns the rows' states and soles.
#[allow(clippy::type_complexity)]
fn floating_walk(path: &Path) -> (Vec<[Vec<f64>; 3]>, Vec<hoap3::contacts::Contacts>, Vec<f64>) {
    use hoap3::contacts::{floating_state_on_sole, Contacts};
    use hoap3::walk::{walk, GaitParams};
    let params = GaitParams::default();
    let full = walk(&params).expect("default walk");
    let stride = params.csv_stride;
    let tr = full.trajectory.decimate(stride);
    let fl = builtin("hoap3-floating");
    let cols: Vec<usize> = fl
        .joint_names()
        .map(|n| tr.joint_names.iter().position(|c| c == n).unwrap())
        .collect();
    let mut data = Data::new(&fl);
    let (mut states, mut soles) = (Vec::new(), Vec::new());
    for r in 0..tr.len() {
        let k = r * stride;
        let root = usize::from(tr.root.as_ref().unwrap()[r] != "R_FOOT");
        let pick = |v: &Vec<f64>| cols.iter().map(|&j| v[j]).collect::<Vec<f64>>();
        let (q, qd, qdd) = (pick(&tr.q[r]), pick(&tr.qd[r]), pick(&tr.qdd[r]));
        let pose = spatial::Pose::new(
            nalgebra::Matrix3::identity(),
            full.diagnostics.feet[k][root],
        );
        let (q, v, a) =
            floating_state_on_sole(&fl, &mut data, [&q, &qd, &qdd], root, &pose).unwrap();
        states.push([q, v, a]);
        soles.push(Contacts::from(full.diagnostics.phase[k]));
    }
    let rows = states.len();
    let flat = |i: usize| {
        states
            .iter()
            .flat_map(|s| s[i].clone())
            .collect::<Vec<f64>>()
    };
    let (q, v, a) = (flat(0), flat(1), flat(2));
    let mut t = floating_trajectory(
        &fl,
        &[("q", &q), ("qd", &v), ("qdd", &a)],
        rows,
        Some(soles.iter().map(|c| c.field().to_string()).collect()),
    );
    t.time = Some(tr.time.clone());
    write_trajectory(path, &t).unwrap();
    (states, soles, tr.time.clone())
}

/// `inverse --contacts auto --distribution qp` on the floating walk (built here from the
/// re-rooted walk, whose non-support sole in double support is at rest only to about 1e-5 m/s²:
/// hence `--contact-tolerance 1e-3`): per row the torques, sole
/// wrenches, normal forces and centres of pressure of `hoap3::contacts::distribute_floating`
/// with the load-transfer weights of the whole contact sequence; the base needs no wrench; an
/// impossible friction coefficient is an error naming the row and time, or with `--relax` a
/// flagged row.
#[test]
fn qp_distribution_on_the_floating_walk() {
    use hoap3::contacts::{distribute_floating, load_transfer_weights, ContactParams};
    let dir = temp_dir("floating-qp");
    let input = dir.join("walk_floating.csv");
    let (states, soles, time) = floating_walk(&input);
    let model = builtin("hoap3-floating");
    let nv = model.nv();
    let out = dir.join("out.csv");
    let started = Instant::now();
    assert_ok(&run(&[
        "inverse",
        "-m",
        "hoap3-floating",
        "--contacts",
        "auto",
        "--distribution",
        "qp",
        "--contact-tolerance",
        "1e-3",
        "-i",
        s(&input),
        "-o",
        s(&out),
        "--quiet",
    ]));
    println!(
        "{} rows in {:.3?} (debug build)",
        states.len(),
        started.elapsed()
    );
    let t = read_trajectory(&out).unwrap();
    assert_eq!(t.rows(), states.len());
    let sole_names: Vec<String> = ["R_FOOT", "L_FOOT"]
        .iter()
        .flat_map(|f| ["nx", "ny", "nz", "fx", "fy", "fz"].map(|c| format!("{f}:{c}")))
        .collect();
    let tau = block(&t, "tau", &model.effort_names());
    let force = block(&t, "force", &sole_names);
    let normal = block(&t, "normal", &["R_FOOT".into(), "L_FOOT".into()]);
    let cop = block(
        &t,
        "cop",
        &[
            "R_FOOT:x".into(),
            "R_FOOT:y".into(),
            "L_FOOT:x".into(),
            "L_FOOT:y".into(),
        ],
    );
    assert!(
        t.column("relaxed:cop").is_none(),
        "no relaxed columns without --relax"
    );
    let weights = load_transfer_weights(&soles);
    let mut data = Data::new(&model);
    let params = ContactParams::default();
    let mut double = 0;
    for (r, [q, v, a]) in states.iter().enumerate() {
        let d =
            distribute_floating(&model, &mut data, q, v, a, soles[r], weights[r], &params).unwrap();
        assert_eq!(&tau[r * nv..(r + 1) * nv], &d.tau[..], "row {r}");
        for s in 0..2 {
            assert_eq!(
                &force[r * 12 + 6 * s..r * 12 + 6 * s + 6],
                d.wrenches[s].to_vector().as_slice()
            );
            assert_eq!(normal[r * 2 + s], d.normal_force(s));
            assert!(normal[r * 2 + s] >= 0.0);
            let c = d.centre_of_pressure(s).unwrap_or([0.0, 0.0]);
            assert_eq!(&cop[r * 4 + 2 * s..r * 4 + 2 * s + 2], &c);
            assert!(c[0].abs() <= 0.0455 + 1e-9 && c[1].abs() <= 0.0355 + 1e-9);
        }
        let base = tau[r * nv..r * nv + 6]
            .iter()
            .fold(0.0f64, |m, x| m.max(x.abs()));
        assert!(base < 1e-9, "row {r}: base wrench {base:e}");
        // The weight is carried: total normal force ≈ m g (8.8026 kg) within the CoM's vertical
        // acceleration of the walk.
        let total = normal[r * 2] + normal[r * 2 + 1];
        assert!(
            (total - 8.8026 * 9.81).abs() < 0.2 * 8.8026 * 9.81,
            "row {r}: {total}"
        );
        if normal[r * 2] > 1.0 && normal[r * 2 + 1] > 1.0 {
            double += 1;
        }
    }
    assert!(double > 100, "both soles loaded in {double} rows only");

    // `--contacts R_FOOT,L_FOOT`: both soles in every row, unit weights; on the initial double
    // stance (the leading rows of the walk).
    let lead = soles
        .iter()
        .take_while(|c| **c == hoap3::contacts::Contacts::Both)
        .count()
        .min(60);
    assert!(lead >= 20, "{lead} leading double-support rows");
    let t_all = read_trajectory(&input).unwrap();
    let width = t_all.columns.len();
    let stance = Trajectory {
        time: t_all.time.as_ref().map(|t| t[..lead].to_vec()),
        root: None,
        contacts: None,
        columns: t_all.columns.clone(),
        data: t_all.data[..lead * width].to_vec(),
    };
    let stance_in = dir.join("stance.csv");
    write_trajectory(&stance_in, &stance).unwrap();
    let stance_out = dir.join("stance_out.csv");
    assert_ok(&run(&[
        "inverse",
        "-m",
        "hoap3-floating",
        "--contacts",
        "R_FOOT,L_FOOT",
        "--distribution",
        "qp",
        "--contact-tolerance",
        "1e-3",
        "-i",
        s(&stance_in),
        "-o",
        s(&stance_out),
    ]));
    let t = read_trajectory(&stance_out).unwrap();
    let tau_fixed = block(&t, "tau", &model.effort_names());
    let force_fixed = block(&t, "force", &sole_names);
    for (r, [q, v, a]) in states[..lead].iter().enumerate() {
        let d = distribute_floating(
            &model,
            &mut data,
            q,
            v,
            a,
            hoap3::contacts::Contacts::Both,
            [1.0, 1.0],
            &params,
        )
        .unwrap();
        assert_eq!(&tau_fixed[r * nv..(r + 1) * nv], &d.tau[..], "row {r}");
        assert_eq!(
            &force_fixed[r * 12..r * 12 + 6],
            d.wrenches[0].to_vector().as_slice()
        );
        assert_eq!(
            &force_fixed[r * 12 + 6..r * 12 + 12],
            d.wrenches[1].to_vector().as_slice()
        );
    }

    // μ = 0.05: some tangential forces of the walk are not admissible.
    let r = run(&[
        "inverse",
        "-m",
        "hoap3-floating",
        "--contacts",
        "auto",
        "--distribution",
        "qp",
        "--contact-tolerance",
        "1e-3",
        "--friction",
        "0.05",
        "-i",
        s(&input),
        "-o",
        s(&out),
    ]);
    assert_eq!(r.status.code(), Some(2));
    let err = stderr(&r);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.starts_with(&format!("error: {}:", s(&input))), "{err}");
    assert!(err.contains(" s): no admissible contact wrenches: the friction constraint cannot be met (with --relax"), "{err}");
    let line: usize = err[format!("error: {}:", s(&input)).len()..]
        .split(' ')
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!(
        err.contains(&format!("(t = {} s)", time[line - 2])),
        "{err}"
    );
    let kept = fs::read(&out).unwrap();
    assert_ok(&run(&[
        "inverse",
        "-m",
        "hoap3-floating",
        "--contacts",
        "auto",
        "--distribution",
        "qp",
        "--contact-tolerance",
        "1e-3",
        "--friction",
        "0.05",
        "--relax",
        "-i",
        s(&input),
        "-o",
        s(&out),
    ]));
    assert_ne!(kept, fs::read(&out).unwrap());
    let t = read_trajectory(&out).unwrap();
    let flagged = column(&t, "relaxed:friction");
    assert!(flagged.iter().all(|x| *x == 0.0 || *x == 1.0));
    assert!(flagged.iter().filter(|x| **x == 1.0).count() > 0);
    assert_eq!(flagged[line - 2], 1.0);
    let _ = fs::remove_dir_all(&dir);
}

/// `animate` on the floating walk: the robot is placed by the base pose of each row (the pelvis
/// walks forward, the supporting sole stays on the ground), and with `--contacts auto
/// --distribution qp` the soles' forces are drawn as arrows that carry the robot's weight.
#[test]
fn animate_draws_a_floating_base_and_its_contact_forces() {
    let dir = temp_dir("floating-animate");
    let input = dir.join("walk_floating.csv");
    let (states, soles, _) = floating_walk(&input);
    let page = dir.join("walk.html");
    assert_ok(&run(&[
        "animate",
        "-m",
        "hoap3-floating",
        "-i",
        s(&input),
        "-o",
        s(&page),
        "--contacts",
        "auto",
        "--distribution",
        "qp",
        "--quiet",
    ]));
    let html = fs::read_to_string(&page).unwrap();
    assert!(html.len() < 5_000_000);
    let d = page_data(&html);
    assert_eq!(d["rows"], states.len());
    let frames = d["frames"].as_u64().unwrap() as usize;
    let links = d["links"].as_array().unwrap().len();
    assert_eq!(links, 24, "the pelvis and the 23 moving links");
    // The ZMP and the support polygon of a walk on the soles.
    assert_eq!(d["walk"], true);
    let zmp: Vec<i16> = unbase64(d["zmp"].as_str().unwrap())
        .chunks(2)
        .map(|b| i16::from_le_bytes([b[0], b[1]]))
        .collect();
    assert_eq!(zmp.len(), 3 * frames);
    assert!(
        (0..frames).all(|f| zmp[3 * f] != i16::MIN),
        "the ZMP is defined in every frame"
    );
    let scale = d["posScale"].as_f64().unwrap();
    let position: Vec<f64> = unbase64(d["position"].as_str().unwrap())
        .chunks(2)
        .map(|b| f64::from(i16::from_le_bytes([b[0], b[1]])) * scale)
        .collect();
    assert_eq!(position.len(), frames * links * 3);
    // The pelvis (link 0) is where q puts it in every frame: first and last rows.
    let base = |f: usize| &position[f * links * 3..f * links * 3 + 3];
    let q0 = &states[0][0];
    let q1 = &states[states.len() - 1][0];
    for (got, want) in [(base(0), q0), (base(frames - 1), q1)] {
        for k in 0..3 {
            assert!(
                (got[k] - want[k]).abs() < 2.0 * scale,
                "{got:?} vs {want:?}"
            );
        }
    }
    assert!(
        base(frames - 1)[0] - base(0)[0] > 0.8,
        "the pelvis walks ~1 m forward"
    );
    // The arrows: one per sole on the ground, together the weight (8.8026 kg) within the
    // vertical accelerations of the walk.
    let arrows: Vec<f32> = unbase64(d["arrows"].as_str().unwrap())
        .chunks(4)
        .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
        .collect();
    let stride = 1 + 6 * 8;
    assert_eq!(arrows.len(), frames * stride);
    let weight = 8.8026 * 9.81;
    for f in 0..frames {
        let count = arrows[f * stride] as usize;
        assert!(count == 1 || count == 2, "frame {f}: {count} arrows");
        let fz: f64 = (0..count)
            .map(|a| f64::from(arrows[f * stride + 1 + 6 * a + 5]))
            .sum();
        assert!((fz - weight).abs() < 0.2 * weight, "frame {f}: {fz} N");
        // Each arrow starts on the ground (its sole's centre of pressure).
        for a in 0..count {
            let z = f64::from(arrows[f * stride + 1 + 6 * a + 2]);
            assert!(z.abs() < 1e-3, "frame {f}: arrow at z = {z}");
        }
    }
    assert!(soles.contains(&hoap3::contacts::Contacts::Both));
    let _ = fs::remove_dir_all(&dir);
}

/// The committed floating-base walk (`data/walk_floating.csv`, exact rates from the generator:
/// the soles in contact are at rest to 1e-14) with the default contact tolerance: every row
/// admissible, the base needs no wrench, and the soles carry the weight exactly (the CoM height
/// of the walk is constant, so Σ f_z = m g).
#[test]
fn qp_distribution_on_the_committed_floating_walk() {
    let dir = temp_dir("floating-qp-committed");
    let input = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/walk_floating.csv");
    let out = dir.join("out.csv");
    assert_ok(&run(&[
        "inverse",
        "-m",
        "hoap3-floating",
        "--contacts",
        "auto",
        "--distribution",
        "qp",
        "-i",
        input,
        "-o",
        s(&out),
        "--quiet",
    ]));
    let model = builtin("hoap3-floating");
    let t = read_trajectory(&out).unwrap();
    assert_eq!(t.rows(), 3161);
    let tau = block(&t, "tau", &model.effort_names());
    let normal = block(&t, "normal", &["R_FOOT".into(), "L_FOOT".into()]);
    let weight = model.total_mass() * 9.81;
    assert!((model.total_mass() - 8.8026).abs() < 1e-12);
    let nv = model.nv();
    for r in 0..t.rows() {
        let base = tau[r * nv..r * nv + 6]
            .iter()
            .fold(0.0f64, |m, x| m.max(x.abs()));
        assert!(base < 1e-9, "row {r}: base wrench {base:e}");
        let total = normal[2 * r] + normal[2 * r + 1];
        assert!(
            (total - weight).abs() < 1e-9 * weight,
            "row {r}: Σ f_z = {total} N, m g = {weight} N"
        );
        assert!(normal[2 * r] >= 0.0 && normal[2 * r + 1] >= 0.0);
    }
    let _ = fs::remove_dir_all(&dir);
}
