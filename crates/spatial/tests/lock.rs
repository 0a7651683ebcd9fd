//! Locking joints: the reduced model's RNEA equals the full model's on the free joints.
mod common;
use common::rel_err;
use spatial::model::lock::lock;
use spatial::random::{random_state, random_tree, Rng, TreeOptions};
use spatial::{center_of_mass, rnea, Data};

#[test]
fn locked_model_matches_full_model_held_still_at_the_locked_joints() {
    for n in 2..=30 {
        let seed = 500 + n as u64;
        let model = random_tree(seed, n, &TreeOptions::default());
        let mut rng = Rng::new(seed);
        let mut locked: Vec<(String, f64)> = Vec::new();
        for i in 0..n {
            if rng.uniform() < 0.4 {
                locked.push((format!("joint{i}"), rng.range(-1.0, 1.0)));
            }
        }
        let reduced = lock(&model, &locked).unwrap();
        assert_eq!(reduced.dof(), n - locked.len());
        assert!((reduced.total_mass() - model.total_mass()).abs() < 1e-12);
        let (qr, qdr, qddr) = random_state(&mut rng, reduced.dof());
        // Full state: free joints from the reduced state, locked ones at their values, still.
        let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        for (name, v) in &locked {
            q[model.joint_index(name).unwrap()] = *v;
        }
        for (k, name) in reduced.joint_names().enumerate() {
            let i = model.joint_index(name).unwrap();
            q[i] = qr[k];
            qd[i] = qdr[k];
            qdd[i] = qddr[k];
        }
        let mut df = Data::new(&model);
        let mut dr = Data::new(&reduced);
        let full = rnea(&model, &mut df, &q, &qd, &qdd, None).to_vec();
        let red = rnea(&reduced, &mut dr, &qr, &qdr, &qddr, None).to_vec();
        let full_free: Vec<f64> = reduced
            .joint_names()
            .map(|nm| full[model.joint_index(nm).unwrap()])
            .collect();
        let e = rel_err(&red, &full_free);
        assert!(e < 1e-12, "seed {seed}: locked RNEA differs by {e:e}");
        let c_full = center_of_mass(&model, &mut df, &q);
        let c_red = center_of_mass(&reduced, &mut dr, &qr);
        assert!((c_full - c_red).norm() < 1e-12);
        // Locked links remain as frames.
        for (name, _) in &locked {
            let link = &model.bodies()[model.joint_index(name).unwrap()].name;
            assert!(reduced.locate(link).is_some(), "{link} lost");
        }
    }
}

#[test]
fn lock_refuses_unknown_joints_and_nan() {
    let model = random_tree(1, 4, &TreeOptions::default());
    assert!(lock(&model, &[("nope".into(), 0.0)])
        .unwrap_err()
        .to_string()
        .contains("nope"));
    assert!(lock(&model, &[("joint1".into(), f64::NAN)])
        .unwrap_err()
        .to_string()
        .contains("joint1"));
}
