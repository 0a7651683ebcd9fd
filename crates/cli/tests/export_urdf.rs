//! `export-urdf`: the export re-imports with the same dynamics.
mod common;
use common::*;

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
