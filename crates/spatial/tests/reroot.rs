//! Re-rooting: round trips, a hand-written reversed chain, kinematic invariance.
mod common;
use common::{dynamics_difference, joint_map, rel_err, to_order};
use nalgebra::Vector3;
use spatial::model::reroot::reroot;
use spatial::model::urdf;
use spatial::random::{random_state, random_tree, Rng, TreeOptions};
use spatial::{aba, forward_kinematics, pose_of, rnea, Data, Model};

fn models() -> impl Iterator<Item = (u64, Model)> {
    (1..=25).map(|n| {
        let seed = 77 + n as u64;
        (seed, random_tree(seed, n, &TreeOptions::default()))
    })
}

#[test]
fn reroot_and_back_gives_the_original_dynamics() {
    for (seed, model) in models() {
        let mut rng = Rng::new(seed);
        let target = format!("link{}", rng.below(model.dof()));
        let there = reroot(&model, &target).unwrap();
        assert_eq!(there.root_name(), target);
        let back = reroot(&there, "base").unwrap();
        for _ in 0..3 {
            let (q, qd, qdd) = random_state(&mut rng, model.dof());
            let e = dynamics_difference(&model, &back, &q, &qd, &qdd);
            assert!(
                e < 1e-12,
                "seed {seed}: round trip through {target} differs by {e:e}"
            );
        }
        assert!((back.gravity() - model.gravity()).norm() < 1e-12);
        assert!((there.total_mass() - model.total_mass()).abs() < 1e-12);
    }
}

#[test]
fn rerooted_trees_satisfy_the_identities() {
    for (seed, model) in models() {
        let mut rng = Rng::new(seed + 5);
        let target = format!("link{}", rng.below(model.dof()));
        let m = reroot(&model, &target).unwrap();
        let mut data = Data::new(&m);
        let (q, qd, qdd) = random_state(&mut rng, m.dof());
        let tau = rnea(&m, &mut data, &q, &qd, &qdd, None).to_vec();
        let back = aba(&m, &mut data, &q, &qd, &tau, None).unwrap().to_vec();
        assert!(rel_err(&back, &qdd) < 1e-10, "seed {seed}");
    }
}

#[test]
fn relative_poses_between_links_are_unchanged() {
    for (seed, model) in models() {
        let mut rng = Rng::new(seed + 9);
        let target = format!("link{}", rng.below(model.dof()));
        let m = reroot(&model, &target).unwrap();
        let map = joint_map(&model, &m);
        let (q, _, _) = random_state(&mut rng, model.dof());
        let qm = to_order(&q, &map);
        let mut d0 = Data::new(&model);
        let mut d1 = Data::new(&m);
        forward_kinematics(&model, &mut d0, &q);
        forward_kinematics(&m, &mut d1, &qm);
        let names: Vec<String> = std::iter::once("base".to_string())
            .chain(model.bodies().iter().map(|b| b.name.clone()))
            .collect();
        for a in &names {
            for b in &names {
                let rel = |model: &Model, data: &Data| {
                    let pa = pose_of(model, data, model.locate(a).unwrap());
                    let pb = pose_of(model, data, model.locate(b).unwrap());
                    pa.inverse().compose(&pb)
                };
                let (r0, r1) = (rel(&model, &d0), rel(&m, &d1));
                assert!(
                    (r0.rotation - r1.rotation).abs().max() < 1e-12,
                    "seed {seed}: {a}→{b}"
                );
                assert!(
                    (r0.translation - r1.translation).abs().max() < 1e-12,
                    "seed {seed}: {a}→{b}"
                );
            }
        }
    }
}

fn inertial(m: f64, c: Vector3<f64>) -> String {
    format!(
        r#"<inertial><origin xyz="{} {} {}"/><mass value="{m}"/><inertia ixx="0.011" ixy="0.001" ixz="-0.002" iyy="0.013" iyz="0.0015" izz="0.017"/></inertial>"#,
        c.x, c.y, c.z
    )
}

fn joint(name: &str, parent: &str, child: &str, xyz: Vector3<f64>, axis: Vector3<f64>) -> String {
    format!(
        r#"<joint name="{name}" type="revolute"><parent link="{parent}"/><child link="{child}"/><origin xyz="{} {} {}"/><axis xyz="{} {} {}"/><limit lower="-3" upper="3" effort="10" velocity="5"/></joint>"#,
        xyz.x, xyz.y, xyz.z, axis.x, axis.y, axis.z
    )
}

#[test]
fn chain_rerooted_at_its_tip_equals_the_chain_written_from_the_tip() {
    let a = [
        Vector3::new(0.1, 0.0, 0.3),
        Vector3::new(0.0, 0.25, 0.05),
        Vector3::new(-0.2, 0.1, 0.0),
    ];
    let u = [
        Vector3::new(0.0, 0.0, 1.0),
        Vector3::new(0.6, 0.8, 0.0),
        Vector3::new(1.0, 0.0, 0.0),
    ];
    let c = [
        Vector3::new(0.01, 0.02, 0.1),
        Vector3::new(0.05, -0.03, 0.02),
        Vector3::new(0.0, 0.12, -0.04),
        Vector3::new(-0.1, 0.02, 0.03),
    ];
    let m = [1.5, 0.9, 0.7, 0.4];
    let links = ["base", "l1", "l2", "tip"];
    let mut forward = String::from(r#"<robot name="chain">"#);
    for k in 0..4 {
        forward += &format!(
            r#"<link name="{}">{}</link>"#,
            links[k],
            inertial(m[k], c[k])
        );
    }
    for k in 0..3 {
        forward += &joint(&format!("j{}", k + 1), links[k], links[k + 1], a[k], u[k]);
    }
    forward += "</robot>";
    // Written by hand from the tip: each reversed joint's child frame sits at the old child's
    // origin (where the joint axis passes), the axis is negated, the coordinate is unchanged.
    let mut backward = String::from(r#"<robot name="chain_from_tip">"#);
    backward += &format!(r#"<link name="tip">{}</link>"#, inertial(m[3], c[3]));
    backward += &format!(r#"<link name="l2">{}</link>"#, inertial(m[2], c[2] - a[2]));
    backward += &format!(r#"<link name="l1">{}</link>"#, inertial(m[1], c[1] - a[1]));
    backward += &format!(
        r#"<link name="base">{}</link>"#,
        inertial(m[0], c[0] - a[0])
    );
    backward += &joint("j3", "tip", "l2", Vector3::zeros(), -u[2]);
    backward += &joint("j2", "l2", "l1", -a[2], -u[1]);
    backward += &joint("j1", "l1", "base", -a[1], -u[0]);
    backward += "</robot>";
    let original = urdf::from_str(&forward).unwrap();
    let by_hand = urdf::from_str(&backward).unwrap();
    let rerooted = reroot(&original, "tip").unwrap();
    let mut rng = Rng::new(3);
    for _ in 0..10 {
        let (q, qd, qdd) = random_state(&mut rng, 3);
        let e = dynamics_difference(&rerooted, &by_hand, &q, &qd, &qdd);
        assert!(e < 1e-12, "re-rooted chain vs hand-written: {e:e}");
        // And the round trip back to the base.
        let e = dynamics_difference(
            &original,
            &reroot(&rerooted, "base").unwrap(),
            &q,
            &qd,
            &qdd,
        );
        assert!(e < 1e-12);
    }
}

#[test]
fn rerooting_at_a_frame_places_gravity_in_that_frame() {
    // A root frame rotated 90° about x: gravity −z in the world is −(rotated) in the frame.
    let text = r#"<robot name="r">
      <link name="base"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
      <link name="arm"><inertial><origin xyz="0.2 0 0"/><mass value="2"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/></inertial></link>
      <link name="sole"/>
      <joint name="hinge" type="continuous"><parent link="base"/><child link="arm"/><origin xyz="0 0 0.5"/><axis xyz="0 1 0"/></joint>
      <joint name="weld" type="fixed"><parent link="arm"/><child link="sole"/><origin xyz="0.4 0 0" rpy="1.5707963267948966 0 0"/></joint>
    </robot>"#;
    let model = urdf::from_str(text).unwrap();
    let m = reroot(&model, "sole").unwrap();
    assert_eq!(m.root_name(), "sole");
    // Sole's z axis is the world −y (rotation +90° about x): gravity (0,0,−g) in sole coords is
    // (0, −g, 0).
    assert!(
        (m.gravity() - Vector3::new(0.0, -9.81, 0.0)).norm() < 1e-12,
        "{:?}",
        m.gravity()
    );
    assert!(m.locate("arm").is_some() && m.locate("base").is_some());
    // Base-rooted at q = 0, the hinge holds up the arm (2 kg, CoM 0.2 m along x): gravity's
    // moment about +y is (0.2, 0, 0) × (0, 0, −2g) = +0.4g, so τ = −0.4g. Sole-rooted, the hinge
    // holds up the base (1 kg, CoM 0.5 m straight below the hinge axis): no lever, τ = 0.
    let mut data = Data::new(&m);
    let tau = rnea(&m, &mut data, &[0.0], &[0.0], &[0.0], None)[0];
    let mut d0 = Data::new(&model);
    let tau0 = rnea(&model, &mut d0, &[0.0], &[0.0], &[0.0], None)[0];
    assert!((tau0 + 2.0 * 9.81 * 0.2).abs() < 1e-12, "tau0 = {tau0}");
    assert!(tau.abs() < 1e-12, "tau = {tau}");
}
