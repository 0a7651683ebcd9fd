//! The URDF visuals reader over the committed URDFs: which have primitives (boxes, cylinders,
//! spheres), which only meshes, and the warnings for visuals it cannot read.
use spatial::model::urdf::visual::{read_file, Geometry};
use std::path::Path;

fn repo(path: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../..")
        .join(path)
}

/// (primitives, meshes, others, warnings) of a file.
fn census(path: &str) -> (usize, usize, usize, Vec<String>) {
    let v = read_file(repo(path)).unwrap_or_else(|e| panic!("{e}"));
    let primitives = v
        .visuals
        .iter()
        .filter(|v| v.geometry.is_primitive())
        .count();
    let meshes = v
        .visuals
        .iter()
        .filter(|v| matches!(v.geometry, Geometry::Mesh { .. }))
        .count();
    (
        primitives,
        meshes,
        v.visuals.len() - primitives - meshes,
        v.warnings,
    )
}

#[test]
fn the_corpus_and_the_hoap3_models() {
    // The project's HOAP-3 has no visuals; the jrl-umi3218 description has meshes only.
    assert_eq!(census("models/hoap3.urdf"), (0, 0, 0, vec![]));
    let (p, m, o, w) = census("models/sources/jrl-umi3218_hoap3_description_1d45fb2/hoap3.urdf");
    assert_eq!((p, o, w.len()), (0, 0, 0));
    assert!(m >= 20, "{m} meshes");
    // urdfdom_materials: a grey cylinder (inline colour) and a box whose material is named only.
    let v = read_file(repo(
        "crates/spatial/tests/urdf_corpus/urdfdom_materials.urdf",
    ))
    .unwrap();
    assert_eq!(v.visuals.len(), 2);
    assert_eq!(
        v.visuals[0].geometry,
        Geometry::Cylinder {
            radius: 0.1,
            length: 0.1
        }
    );
    assert_eq!(v.visuals[0].origin.translation.z, 0.05);
    assert_eq!(v.visuals[0].rgba, Some([0.5, 0.5, 0.5, 1.0]));
    assert_eq!(
        (v.visuals[1].link.as_str(), v.visuals[1].rgba),
        ("pan", Some([0.0, 0.0, 0.8, 1.0]))
    );
    // Meshes only.
    assert_eq!(
        census("crates/spatial/tests/urdf_corpus/onshape_to_robot.urdf").0,
        0
    );
    assert_eq!(
        census("crates/spatial/tests/urdf_corpus/xacro_output.urdf").0,
        0
    );
    // ignored_elements: visuals the dynamics skips, unreadable here: each a warning, not an error.
    let (p, _, _, w) = census("crates/spatial/tests/urdf_corpus/ignored_elements.urdf");
    assert_eq!(p, 0);
    assert_eq!(w.len(), 1, "{w:?}"); // the <box> without a size
    for line in &w {
        assert!(line.starts_with("line "), "{line}");
        assert!(line.contains("visual left out"), "{line}");
    }
}
