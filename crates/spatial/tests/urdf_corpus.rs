//! URDF shapes that real generators write (urdfdom, xacro, onshape-to-robot, the SolidWorks
//! exporter, files prepared for MuJoCo's importer), as small hand-written fixtures in
//! `tests/urdf_corpus/`: each loads with the right joints, masses and numbers, and the refusals
//! that remain name the line and the element.
use spatial::model::urdf::{self, UrdfOptions};
use spatial::{JointKind, Location};

fn fixture(name: &str) -> String {
    format!("{}/tests/urdf_corpus/{name}", env!("CARGO_MANIFEST_DIR"))
}

fn load(name: &str) -> urdf::Imported {
    urdf::from_file_with(fixture(name), &UrdfOptions::default())
        .unwrap_or_else(|e| panic!("{name}: {e}"))
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-12 * b.abs().max(1.0)
}

#[test]
fn urdfdom_materials_with_empty_textures_load() {
    let imported = load("urdfdom_materials.urdf");
    assert!(imported.warnings.is_empty(), "{:?}", imported.warnings);
    let m = imported.model;
    assert_eq!(m.dof(), 2);
    assert_eq!(
        m.joint_names().collect::<Vec<_>>(),
        ["pan_joint", "tilt_joint"]
    );
    assert!(close(m.total_mass(), 3.7));
    assert_eq!(m.bodies()[1].limits.position, Some([-1.2, 0.6]));
    assert_eq!(m.bodies()[0].limits.effort, Some(5.0));
    assert!(close(m.root_inertia().mass, 2.5));
}

#[test]
fn xacro_output_with_transmissions_and_gazebo_loads() {
    let imported = load("xacro_output.urdf");
    assert!(imported.warnings.is_empty(), "{:?}", imported.warnings);
    let m = imported.model;
    assert_eq!(m.dof(), 2);
    assert_eq!(m.root_name(), "chassis");
    assert!(close(m.total_mass(), 5.0));
    // Continuous joints: no position limits; `<limit effort="3"/>` alone, and an empty `<limit/>`.
    assert_eq!(m.bodies()[0].limits.position, None);
    assert_eq!(m.bodies()[0].limits.effort, Some(3.0));
    assert_eq!(m.bodies()[0].limits.velocity, None);
    assert_eq!(m.bodies()[1].limits, Default::default());
    assert!(matches!(m.locate("laser_frame"), Some(Location::Frame(_))));
    // `<origin>` after `<mass>` inside `<inertial>`: the order of children does not matter.
    assert!(close(m.root_inertia().com().x, -0.05));
}

#[test]
fn onshape_to_robot_output_loads() {
    let imported = load("onshape_to_robot.urdf");
    assert!(imported.warnings.is_empty(), "{:?}", imported.warnings);
    let m = imported.model;
    assert_eq!(m.dof(), 1);
    assert!(close(m.total_mass(), 1.5 + 1e-9));
    assert_eq!(m.bodies()[0].limits.position, Some([-2.5, 3.0]));
    // The fixed "tip" frame (with its zero axis, which a fixed joint does not read) is a frame.
    assert!(matches!(m.locate("tip"), Some(Location::Frame(_))));
    let products = m.root_inertia().inertia_about_com();
    assert!(close(products[(0, 1)], 1.0e-5) && close(products[(0, 2)], -2.0e-6));
}

#[test]
fn solidworks_exporter_output_loads() {
    let imported = load("solidworks_exporter.urdf");
    assert!(imported.warnings.is_empty(), "{:?}", imported.warnings);
    let m = imported.model;
    assert_eq!(m.dof(), 2);
    assert!(close(m.total_mass(), 4.9));
    // `lower="0" upper="0"` (the exporter's placeholder) means no position limits, and zero
    // effort and velocity mean none given.
    assert_eq!(m.bodies()[0].limits, Default::default());
    assert_eq!(m.bodies()[1].joint.kind(), JointKind::Prismatic);
    assert_eq!(m.bodies()[1].limits.position, Some([-0.05, 0.2]));
    assert!(close(
        m.bodies()[0].inertia.inertia_about_com()[(1, 2)],
        1.5e-4
    ));
}

#[test]
fn mujoco_extension_point_masses_and_missing_products_load() {
    let imported = load("mujoco_extension.urdf");
    assert!(imported.warnings.is_empty(), "{:?}", imported.warnings);
    let m = imported.model;
    assert_eq!(m.dof(), 2);
    assert_eq!(m.root_name(), "world");
    assert!(close(m.total_mass(), 1.5));
    // A point mass: no rotational inertia about its CoM, 1 kg at 0.5 m.
    let upper = &m.bodies()[0].inertia;
    assert_eq!(upper.inertia_about_com(), nalgebra::Matrix3::zeros());
    assert!(close(upper.com().z, -0.5));
    let lower = m.bodies()[1].inertia.inertia_about_com();
    assert!(close(lower[(0, 0)], 0.004) && lower[(0, 1)] == 0.0 && close(lower[(2, 2)], 1e-4));
    // The double pendulum hanging at rest: no torque; horizontal: the gravity torques by hand.
    let mut data = spatial::Data::new(&m);
    let tau = spatial::gravity_torques(&m, &mut data, &[std::f64::consts::FRAC_PI_2, 0.0]);
    let by_hand = 9.81 * (1.0 * 0.5 + 0.5 * 1.25);
    assert!(close(tau[0].abs(), by_hand), "{tau:?} vs {by_hand}");
}

#[test]
fn elements_the_dynamics_does_not_read_are_ignored() {
    let imported = load("ignored_elements.urdf");
    // The mimic element is the only thing reported (its attributes are not read).
    assert_eq!(imported.warnings.len(), 1, "{:?}", imported.warnings);
    assert!(
        imported.warnings[0].contains("joint \"neck_yaw\": <mimic>"),
        "{:?}",
        imported.warnings
    );
    let m = imported.model;
    assert_eq!(m.dof(), 1);
    assert!(close(m.total_mass(), 3.3));
    assert!(matches!(m.locate("camera"), Some(Location::Frame(_))));
}

#[test]
fn a_tiny_indefinite_inertia_is_a_warning_with_the_values_kept() {
    let imported = load("tiny_indefinite_inertia.urdf");
    assert_eq!(imported.warnings.len(), 1, "{:?}", imported.warnings);
    let w = &imported.warnings[0];
    assert!(
        w.starts_with("line 15, column 7: link \"sensor_link\": rotational inertia not positive semi-definite (principal moments "),
        "{w}"
    );
    let mut moments: Vec<f64> = w
        .split("principal moments ")
        .nth(1)
        .unwrap()
        .trim_end_matches(')')
        .split(", ")
        .map(|x| x.parse().unwrap())
        .collect();
    moments.sort_by(f64::total_cmp);
    assert_eq!(moments, [-3.5e-8, 3.5e-8, 9.1e-8]);
    // Kept as written: the sensor's inertia is in the mast body exactly as the file says.
    let m = imported.model;
    assert_eq!(m.dof(), 1);
    assert!(close(m.total_mass(), 22.015));
    let strict = urdf::from_file_with(
        fixture("tiny_indefinite_inertia.urdf"),
        &UrdfOptions { strict: true },
    )
    .unwrap_err()
    .to_string();
    assert!(
        strict.ends_with(&format!("tiny_indefinite_inertia.urdf: {w}")),
        "{strict}"
    );
}

/// The message of a refused text.
fn refusal(text: &str) -> String {
    let e = urdf::from_str(text).expect_err("refused").to_string();
    assert!(!e.contains('\n'), "one line: {e:?}");
    e
}

const TWO_LINKS: &str = r#"<robot name="r">
  <link name="a"/>
  <link name="b">
    <inertial><mass value="MASS"/><inertia ixx="0.1" iyy="0.1" izz="0.1"/></inertial>
  </link>
  <joint name="j" type="TYPE">
    <parent link="a"/><child link="b"/><axis xyz="0 0 1"/>
  </joint>
</robot>"#;

fn two_links(mass: &str, kind: &str) -> String {
    TWO_LINKS.replace("MASS", mass).replace("TYPE", kind)
}

#[test]
fn the_refusals_that_remain_name_the_line_and_the_element() {
    assert!(urdf::from_str(&two_links("1", "revolute")).is_ok());
    assert_eq!(
        refusal(&two_links("${link_mass}", "revolute")),
        "malformed URDF: line 4, column 28: <mass>: value=\"${link_mass}\" is a xacro \
         expression: expand the file with xacro first (xacro robot.urdf.xacro > robot.urdf)"
    );
    assert_eq!(
        refusal(&two_links("1", "$(arg joint_type)")),
        "malformed URDF: line 6, column 25: <joint name=\"j\">: type=\"$(arg joint_type)\" is a \
         xacro expression: expand the file with xacro first (xacro robot.urdf.xacro > robot.urdf)"
    );
    assert_eq!(
        refusal(&two_links("-2", "revolute")),
        "line 4, column 15: link \"b\": negative mass -2"
    );
    // A floating joint from an empty root link is the free-flyer of a floating base.
    let free = urdf::from_str(&two_links("1", "floating")).unwrap();
    assert_eq!((free.nq(), free.nv(), free.root_name()), (7, 6, "b"));
    assert_eq!(
        refusal(&two_links("1", "floating").replace(r#"<link name="a"/>"#, r#"<link name="a"><inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1"/></inertial></link>"#)),
        "line 6, column 3: joint \"j\": a floating joint must hang from a link without <inertial> \
         (the world), but link \"a\" has one"
    );
    assert_eq!(
        refusal(&two_links("1", "revolute").replace("<mass value=\"1\"/>", "")),
        "malformed URDF: line 4, column 5: <inertial>: no <mass> element"
    );
    assert_eq!(
        refusal(&two_links("1", "revolute").replace(" ixx=\"0.1\"", "")),
        "malformed URDF: line 4, column 32: <inertia>: no ixx attribute"
    );
    assert_eq!(
        refusal(&two_links("1", "revolute").replace("<link name=\"a\"/>", "<link/>")),
        "malformed URDF: line 2, column 3: <link>: no name attribute"
    );
    assert_eq!(
        refusal(&two_links("1", "revolute").replace("robot name", "robt name")),
        "malformed URDF: line 9, column 1: </robot> does not close <robt name=\"r\"> (line 1, column 1)"
    );
    assert_eq!(
        refusal("<!-- a file of comments only -- and text -->\n"),
        "malformed URDF: no XML element: a URDF is a <robot> element"
    );
    assert_eq!(
        refusal("<sdf version=\"1.6\"><model name=\"m\"/></sdf>"),
        "malformed URDF: line 1, column 1: <sdf>: the root element is not <robot>"
    );
}

#[test]
fn what_urdfdom_tolerates_in_the_xml_loads_too() {
    // A blank line before the XML declaration, an undeclared namespace prefix in a <gazebo>
    // block, a comment containing "--", a processing instruction: TinyXML (urdfdom, hence
    // Pinocchio) loads all four, and so must this reader.
    let text = "\n<?xml version=\"1.0\"?>\n<?rigidtree-test ignore me?>\n<robot name=\"r\">\n\
        <!-- -------- arm -------- -->\n\
        <link name=\"a\"/>\n\
        <link name=\"b\"><inertial><mass value=\"2\"/><inertia ixx=\"0.1\" iyy=\"0.1\" izz=\"0.1\"/></inertial></link>\n\
        <joint name=\"j\" type=\"continuous\"><parent link=\"a\"/><child link=\"b\"/></joint>\n\
        <gazebo reference=\"b\"><sensor:camera name=\"c\"><controller:plugin/></sensor:camera></gazebo>\n\
        </robot>\n";
    let m = urdf::from_str(text).unwrap();
    assert_eq!(m.dof(), 1);
    assert!(close(m.total_mass(), 2.0));
    // No <axis>: urdfdom's default, x.
    assert_eq!(m.bodies()[0].joint.axis(), nalgebra::Vector3::x());
}
