//! URDF import: fixed-joint merging, inertial origins, warnings and every refused case.
mod common;
use common::dynamics_difference;
use spatial::model::urdf::{self, UrdfOptions};
use spatial::random::{random_state, Rng};
use spatial::{JointKind, Location};

const INERTIA: &str =
    r#"<inertia ixx="0.02" ixy="0.001" ixz="0.002" iyy="0.03" iyz="-0.001" izz="0.025"/>"#;

fn link(name: &str, mass: f64, xyz: &str, rpy: &str) -> String {
    format!(
        r#"<link name="{name}"><inertial><origin xyz="{xyz}" rpy="{rpy}"/><mass value="{mass}"/>{INERTIA}</inertial><visual><geometry><mesh filename="package://nowhere/x.dae"/></geometry></visual></link>"#
    )
}

fn joint(
    name: &str,
    kind: &str,
    parent: &str,
    child: &str,
    xyz: &str,
    rpy: &str,
    axis: &str,
) -> String {
    format!(
        r#"<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/><origin xyz="{xyz}" rpy="{rpy}"/><axis xyz="{axis}"/><limit lower="-2" upper="2" effort="7" velocity="3"/></joint>"#
    )
}

fn robot(parts: &[String]) -> String {
    format!(
        r#"<?xml version="1.0"?><robot name="t">{}<transmission name="tr"><type>x</type></transmission><gazebo reference="a"/></robot>"#,
        parts.concat()
    )
}

#[test]
fn fixed_joints_merge_into_exactly_the_hand_merged_robot() {
    // base —rev— a —fixed— a_tool —rev— b ; b —fixed— tip (a frame).
    let with_fixed = robot(&[
        link("base", 2.0, "0 0 0.1", "0 0 0"),
        link("a", 1.0, "0.1 0 0", "0.3 0.2 0.1"),
        link("a_tool", 0.5, "0 0.05 0", "0 0 0"),
        link("b", 0.7, "0 0 0.2", "0 0 0"),
        r#"<link name="tip"/>"#.into(),
        joint("j1", "revolute", "base", "a", "0 0 0.3", "0 0 0", "0 0 1"),
        joint(
            "weld",
            "fixed",
            "a",
            "a_tool",
            "0.2 0 0",
            "0 1.5707963267948966 0",
            "1 0 0",
        ),
        joint(
            "j2",
            "continuous",
            "a_tool",
            "b",
            "0 0 0.1",
            "0.1 0 0",
            "0 1 0",
        ),
        joint("tipweld", "fixed", "b", "tip", "0 0 0.3", "0 0 0", "1 0 0"),
    ]);
    let model = urdf::from_str(&with_fixed).unwrap();
    assert_eq!(model.dof(), 2);
    assert_eq!(model.joint_names().collect::<Vec<_>>(), ["j1", "j2"]);
    assert!(matches!(model.locate("a_tool"), Some(Location::Frame(_))));
    assert!(matches!(model.locate("tip"), Some(Location::Frame(_))));
    assert_eq!(
        model.bodies()[1].limits.position,
        None,
        "continuous has no position limits"
    );
    assert_eq!(model.bodies()[0].limits.position, Some([-2.0, 2.0]));
    assert_eq!(model.bodies()[0].limits.effort, Some(7.0));
    assert!((model.total_mass() - 4.2).abs() < 1e-15);
    // The same robot with a_tool's inertia moved by hand into a: a_tool's frame is at
    // (0.2, 0, 0) in a, rotated +90° about y, so its CoM (0, 0.05, 0) lands at (0.2, 0.05, 0)
    // and its inertia tensor R I Rᵀ; b's joint origin composes the two origins.
    // Written as a second link element would need a combined tensor; instead check equivalence
    // by building the merged inertia independently with the algebra.
    use nalgebra::{Matrix3, Vector3};
    use spatial::model::rotation_from_rpy;
    use spatial::Inertia;
    let tensor = Matrix3::new(
        0.02, 0.001, 0.002, 0.001, 0.03, -0.001, 0.002, -0.001, 0.025,
    );
    let ra = rotation_from_rpy(0.3, 0.2, 0.1);
    let a_own = Inertia::from_com(
        1.0,
        Vector3::new(0.1, 0.0, 0.0),
        ra * tensor * ra.transpose(),
    );
    let ry = rotation_from_rpy(0.0, std::f64::consts::FRAC_PI_2, 0.0);
    let tool = Inertia::from_com(
        0.5,
        Vector3::new(0.2, 0.0, 0.0) + ry * Vector3::new(0.0, 0.05, 0.0),
        ry * tensor * ry.transpose(),
    );
    let merged = a_own + tool;
    let got = model.bodies()[0].inertia;
    assert!((got.to_matrix() - merged.to_matrix()).abs().max() < 1e-15);
    // Write the hand-merged robot as URDF (one link for a with the combined CoM and tensor about
    // it) and compare the dynamics.
    let c = merged.com();
    let ic = merged.inertia_about_com();
    let merged_link = format!(
        r#"<link name="a"><inertial><origin xyz="{} {} {}"/><mass value="{}"/><inertia ixx="{}" ixy="{}" ixz="{}" iyy="{}" iyz="{}" izz="{}"/></inertial></link>"#,
        c.x,
        c.y,
        c.z,
        merged.mass,
        ic[(0, 0)],
        ic[(0, 1)],
        ic[(0, 2)],
        ic[(1, 1)],
        ic[(1, 2)],
        ic[(2, 2)]
    );
    // j2's origin after the weld: a_tool at (0.2,0,0) rotated about y, then (0,0,0.1) rpy(0.1,0,0).
    let x = ry * Vector3::new(0.0, 0.0, 0.1) + Vector3::new(0.2, 0.0, 0.0);
    let r = ry * rotation_from_rpy(0.1, 0.0, 0.0);
    let rpy = spatial::model::rpy_from_rotation(&r);
    let by_hand = robot(&[
        link("base", 2.0, "0 0 0.1", "0 0 0"),
        merged_link,
        link("b", 0.7, "0 0 0.2", "0 0 0"),
        joint("j1", "revolute", "base", "a", "0 0 0.3", "0 0 0", "0 0 1"),
        joint(
            "j2",
            "continuous",
            "a",
            "b",
            &format!("{} {} {}", x.x, x.y, x.z),
            &format!("{} {} {}", rpy[0], rpy[1], rpy[2]),
            "0 1 0",
        ),
    ]);
    let hand = urdf::from_str(&by_hand).unwrap();
    let mut rng = Rng::new(11);
    for _ in 0..5 {
        let (q, qd, qdd) = random_state(&mut rng, 2);
        let e = dynamics_difference(&model, &hand, &q, &qd, &qdd);
        assert!(
            e < 1e-13,
            "fixed-joint merge differs from the hand-merged robot by {e:e}"
        );
    }
}

#[test]
fn prismatic_and_massless_links_load() {
    let text = robot(&[
        link("base", 1.0, "0 0 0", "0 0 0"),
        r#"<link name="slider"/>"#.into(),
        link("arm", 1.0, "0 0 0.1", "0 0 0"),
        joint(
            "p",
            "prismatic",
            "base",
            "slider",
            "0 0 0",
            "0 0 0",
            "0 0 2",
        ),
        joint("r", "revolute", "slider", "arm", "0 0 0", "0 0 0", "1 0 0"),
    ]);
    let model = urdf::from_str(&text).unwrap();
    assert_eq!(model.bodies()[0].joint.kind(), JointKind::Prismatic);
    assert_eq!(
        model.bodies()[0].joint.axis(),
        nalgebra::Vector3::z(),
        "axis normalised"
    );
    assert_eq!(model.bodies()[0].inertia.mass, 0.0);
}

#[test]
fn mimic_joints_load_with_a_warning() {
    let text = robot(&[
        link("base", 1.0, "0 0 0", "0 0 0"),
        link("f1", 0.1, "0 0 0", "0 0 0"),
        link("f2", 0.1, "0 0 0", "0 0 0"),
        joint("g1", "revolute", "base", "f1", "0 0 0", "0 0 0", "1 0 0"),
        r#"<joint name="g2" type="revolute"><parent link="base"/><child link="f2"/><axis xyz="1 0 0"/><limit lower="-1" upper="1" effort="1" velocity="1"/><mimic joint="g1" multiplier="-1"/></joint>"#.into(),
    ]);
    let imported = urdf::from_str_with(&text, &UrdfOptions::default()).unwrap();
    assert_eq!(imported.model.dof(), 2);
    assert_eq!(imported.warnings.len(), 1);
    assert!(imported.warnings[0].contains("\"g2\"") && imported.warnings[0].contains("mimic"));
}

fn bad_inertia_robot(tensor: &str, mass: &str) -> String {
    robot(&[
        link("base", 1.0, "0 0 0", "0 0 0"),
        format!(r#"<link name="bad"><inertial><mass value="{mass}"/>{tensor}</inertial></link>"#),
        joint("j", "revolute", "base", "bad", "0 0 0", "0 0 0", "1 0 0"),
    ])
}

#[test]
fn triangle_inequality_is_a_warning_unless_strict() {
    let text = bad_inertia_robot(
        r#"<inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.05"/>"#,
        "1",
    );
    let imported = urdf::from_str_with(&text, &UrdfOptions::default()).unwrap();
    assert_eq!(imported.warnings.len(), 1);
    assert!(imported.warnings[0].contains("\"bad\"") && imported.warnings[0].contains("triangle"));
    let err = urdf::from_str_with(&text, &UrdfOptions { strict: true }).unwrap_err();
    assert!(err.to_string().contains("\"bad\""), "{err}");
}

fn refused(text: &str, needle: &str) {
    let err = urdf::from_str(text)
        .expect_err("must be refused")
        .to_string();
    assert!(err.contains(needle), "error {err:?} should name {needle:?}");
    assert!(!err.contains('\n'), "one line: {err:?}");
}

#[test]
fn floating_joint_is_refused() {
    refused(
        &robot(&[
            link("base", 1.0, "0 0 0", "0 0 0"),
            link("c", 1.0, "0 0 0", "0 0 0"),
            joint("free", "floating", "base", "c", "0 0 0", "0 0 0", "1 0 0"),
        ]),
        "\"free\"",
    );
}

#[test]
fn planar_joint_is_refused() {
    refused(
        &robot(&[
            link("base", 1.0, "0 0 0", "0 0 0"),
            link("c", 1.0, "0 0 0", "0 0 0"),
            joint("plane", "planar", "base", "c", "0 0 0", "0 0 0", "1 0 0"),
        ]),
        "\"plane\"",
    );
}

#[test]
fn several_roots_are_refused() {
    refused(
        &robot(&[
            link("base", 1.0, "0 0 0", "0 0 0"),
            link("other", 1.0, "0 0 0", "0 0 0"),
            link("c", 1.0, "0 0 0", "0 0 0"),
            joint("j", "revolute", "base", "c", "0 0 0", "0 0 0", "1 0 0"),
        ]),
        "several root links",
    );
}

#[test]
fn a_cycle_is_refused() {
    refused(
        &robot(&[
            link("base", 1.0, "0 0 0", "0 0 0"),
            link("a", 1.0, "0 0 0", "0 0 0"),
            link("b", 1.0, "0 0 0", "0 0 0"),
            joint("j1", "revolute", "base", "a", "0 0 0", "0 0 0", "1 0 0"),
            joint("j2", "revolute", "a", "b", "0 0 0", "0 0 0", "1 0 0"),
            joint("j3", "revolute", "b", "a", "0 0 0", "0 0 0", "1 0 0"),
        ]),
        "\"a\"",
    );
}

#[test]
fn a_zero_axis_is_refused() {
    refused(
        &robot(&[
            link("base", 1.0, "0 0 0", "0 0 0"),
            link("c", 1.0, "0 0 0", "0 0 0"),
            joint("j0", "revolute", "base", "c", "0 0 0", "0 0 0", "0 0 0"),
        ]),
        "\"j0\"",
    );
}

#[test]
fn negative_mass_is_refused() {
    refused(&bad_inertia_robot(INERTIA, "-1"), "\"bad\"");
}

#[test]
fn an_indefinite_inertia_is_a_warning_unless_strict() {
    // Principal moments 0.6, −0.4, 0.1: loaded as written (as Pinocchio and RBDL do), with a
    // warning naming the link and the moments; refused in strict mode.
    let text = bad_inertia_robot(
        r#"<inertia ixx="0.01" ixy="0.5" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>"#,
        "1",
    );
    let imported = urdf::from_str_with(&text, &UrdfOptions::default()).unwrap();
    assert_eq!(imported.warnings.len(), 1, "{:?}", imported.warnings);
    let w = &imported.warnings[0];
    assert!(
        w.contains(
            "link \"bad\": rotational inertia not positive semi-definite (principal moments"
        ) && w.contains("-4.900e-1"),
        "{w}"
    );
    let written = imported.model.bodies()[0].inertia.inertia_about_com();
    assert_eq!(written[(0, 1)], 0.5, "kept as written");
    let err = urdf::from_str_with(&text, &UrdfOptions { strict: true }).unwrap_err();
    assert_eq!(&err.to_string(), w);
}

#[test]
fn nan_and_infinity_are_refused() {
    refused(&bad_inertia_robot(INERTIA, "nan"), "\"bad\"");
    refused(
        &bad_inertia_robot(
            r#"<inertia ixx="inf" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/>"#,
            "1",
        ),
        "\"bad\"",
    );
    refused(
        &robot(&[
            link("base", 1.0, "0 0 0", "0 0 0"),
            link("c", 1.0, "0 0 0", "0 0 0"),
            joint("jn", "revolute", "base", "c", "0 NaN 0", "0 0 0", "1 0 0"),
        ]),
        "\"jn\"",
    );
}

#[test]
fn a_missing_file_is_refused_with_its_name() {
    let err = urdf::from_file("/nonexistent/robot.urdf")
        .unwrap_err()
        .to_string();
    assert!(
        err.starts_with("/nonexistent/robot.urdf: cannot read"),
        "{err}"
    );
}

#[test]
fn malformed_xml_is_refused_on_one_line() {
    refused(
        "<robot name=\"x\"><link name=\"a\"></robot>",
        "malformed URDF",
    );
}

#[test]
fn the_bundled_hoap3_urdf_loads() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/hoap3.urdf");
    let imported = urdf::from_file_with(path, &UrdfOptions { strict: true }).unwrap();
    assert!(imported.warnings.is_empty(), "{:?}", imported.warnings);
    let m = imported.model;
    assert_eq!(m.dof(), 26);
    assert_eq!(m.root_name(), "WAIST");
    assert!((m.total_mass() - 8.8026).abs() < 1e-4, "{}", m.total_mass());
    for f in ["R_FOOT", "L_FOOT", "R_HAND", "L_HAND", "HEAD"] {
        assert!(matches!(m.locate(f), Some(Location::Frame(_))), "{f}");
    }
}

#[test]
fn exported_models_reimport_with_the_same_dynamics() {
    use spatial::model::{export::to_urdf, lock::lock, reroot::reroot};
    use spatial::random::{random_tree, TreeOptions};
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/hoap3.urdf");
    let hoap3 = urdf::from_file(path).unwrap();
    let upright = hoap3.with_gravity(nalgebra::Vector3::new(0.0, -9.81, 0.0));
    let mut cases = vec![
        hoap3.clone(),
        reroot(&upright, "R_FOOT").unwrap(),
        lock(
            &reroot(&upright, "CHEST").unwrap(),
            &[("WAIST_CHEST_joint".into(), 0.2)],
        )
        .unwrap(),
        upright.clone(),
        upright.with_gravity(nalgebra::Vector3::new(0.0, 0.0, 0.0)),
        upright.with_gravity(nalgebra::Vector3::new(0.0, 0.0, -1.62)),
        upright.with_gravity(nalgebra::Vector3::new(0.0, 0.0, 9.81)),
    ];
    for seed in 0..5 {
        let m = random_tree(
            seed,
            15,
            &TreeOptions {
                prismatic_probability: 0.3,
                ..Default::default()
            },
        );
        cases.push(reroot(&m, "link7").unwrap());
    }
    for (k, model) in cases.iter().enumerate() {
        let text = to_urdf(model, "exported");
        let back = urdf::from_str(&text).unwrap_or_else(|e| panic!("case {k}: {e}\n{text}"));
        assert_eq!(back.dof(), model.dof());
        assert_eq!(back.gravity(), model.gravity(), "case {k}: gravity");
        assert_eq!(back.root_name(), model.root_name(), "case {k}: root");
        assert!((back.total_mass() - model.total_mass()).abs() < 1e-12);
        let mut rng = Rng::new(k as u64);
        for _ in 0..3 {
            let (q, qd, qdd) = random_state(&mut rng, model.dof());
            let e = dynamics_difference(model, &back, &q, &qd, &qdd);
            assert!(e < 1e-12, "case {k}: exported model differs by {e:e}");
        }
    }
}
