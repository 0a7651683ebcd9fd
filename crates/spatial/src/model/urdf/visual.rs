//! The `<visual>` elements of a URDF: what each link looks like, for drawing (the dynamics
//! [`Model`](crate::Model) keeps none of it).
//!
//! [`read`] returns, per `<link>` in document order, each `<visual>` with its `<origin>` (the
//! shape's pose in the URDF link frame), its geometry and its colour:
//! - `<box size="x y z">` (full sides, centred at the origin), `<cylinder radius length>` (axis
//!   along the origin's z, centred), `<sphere radius>`; `<mesh filename [scale]>` is kept as a
//!   [`Geometry::Mesh`] (the file itself is not read); any other geometry (`<capsule>`, an
//!   extension) as [`Geometry::Other`];
//! - the colour: the `<color rgba>` inside the visual's `<material>`, else the colour of the
//!   material of that name defined earlier in the file (at the robot level, or with a colour in
//!   an earlier visual; as urdfdom resolves it), else none.
//!
//! The dynamics reader accepts a file whatever its visuals say, so this reader does too: a
//! visual it cannot read (a missing or non-numeric size, a negative radius, no `<geometry>`) is
//! left out with a warning naming the line, the column and the link; only XML that does not
//! parse is an error. The XML layer is the dynamics reader's ([`super::xml`]).
use super::xml::Document;
use super::{malformed, UrdfError};
use crate::model::rotation_from_rpy;
use crate::Pose;
use nalgebra::Vector3;
use std::collections::HashMap;
use std::path::Path;

/// The shape of a visual, in its own frame (m).
#[derive(Clone, Debug, PartialEq)]
pub enum Geometry {
    /// A box of these full sides along x, y, z, centred at the origin.
    Box {
        /// The sides (m).
        size: Vector3<f64>,
    },
    /// A cylinder along z, centred at the origin.
    Cylinder {
        /// The radius (m).
        radius: f64,
        /// The length along z (m).
        length: f64,
    },
    /// A sphere centred at the origin.
    Sphere {
        /// The radius (m).
        radius: f64,
    },
    /// A mesh file (not read) and its scale (1 1 1 when not given).
    Mesh {
        /// The `filename` attribute as written (`package://…`, a path).
        filename: String,
        /// The `scale` attribute.
        scale: Vector3<f64>,
    },
    /// A geometry element this reader does not know (its element name).
    Other(String),
}

impl Geometry {
    /// Whether the shape is known from the URDF alone (a box, a cylinder or a sphere).
    pub fn is_primitive(&self) -> bool {
        matches!(
            self,
            Geometry::Box { .. } | Geometry::Cylinder { .. } | Geometry::Sphere { .. }
        )
    }
}

/// One `<visual>` of a link.
#[derive(Clone, Debug, PartialEq)]
pub struct Visual {
    /// The URDF link it belongs to.
    pub link: String,
    /// The `name` attribute of the visual, if any.
    pub name: Option<String>,
    /// The shape's pose in the URDF link frame (`<origin xyz rpy>`).
    pub origin: Pose,
    /// The shape.
    pub geometry: Geometry,
    /// Red, green, blue, alpha in [0, 1], when the material gives a colour.
    pub rgba: Option<[f64; 4]>,
}

/// The visuals of a URDF and the warnings about the ones left out.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Visuals {
    /// Per link in document order, each visual in document order.
    pub visuals: Vec<Visual>,
    /// One line per visual left out: `line L, column C: <link name="…">: what`.
    pub warnings: Vec<String>,
}

/// Reads the visuals of URDF text (see the module documentation).
pub fn read(text: &str) -> Result<Visuals, UrdfError> {
    let doc = Document::parse(text).map_err(malformed)?;
    let root = 0;
    if doc.elements[root].name != "robot" {
        return Err(malformed(
            doc.error(root, "the root element is not <robot>"),
        ));
    }
    let mut out = Visuals::default();
    // The robot-level materials' colours, by name (the first of a name, as urdfdom).
    let mut materials: HashMap<String, [f64; 4]> = HashMap::new();
    for m in doc.children(root, "material") {
        if let (Ok(Some(name)), Ok(Some(rgba))) = (doc.string(m, "name"), color(&doc, m)) {
            materials.entry(name.into_owned()).or_insert(rgba);
        }
    }
    for l in doc.children(root, "link") {
        let Ok(Some(link)) = doc.string(l, "name") else {
            continue; // the dynamics reader refuses such a file
        };
        for v in doc.children(l, "visual") {
            match visual(&doc, v, &link, &mut materials) {
                Ok(visual) => out.visuals.push(visual),
                Err(what) => out.warnings.push(format!(
                    "{}: <link name=\"{link}\">: visual left out: {what}",
                    doc.position(doc.elements[v].at)
                )),
            }
        }
    }
    Ok(out)
}

/// Reads the visuals of a URDF file; errors name the file.
pub fn read_file(path: impl AsRef<Path>) -> Result<Visuals, UrdfError> {
    let path = path.as_ref();
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| UrdfError {
        file: Some(file.clone()),
        message: format!("cannot read: {e}"),
    })?;
    read(&text).map_err(|mut e| {
        e.file = Some(file);
        e
    })
}

/// The `<color rgba>` child of a material element, checked to be four numbers in [0, 1].
fn color(doc: &Document, material: usize) -> Result<Option<[f64; 4]>, String> {
    let Some(c) = doc.child(material, "color") else {
        return Ok(None);
    };
    let Some(value) = doc.string(c, "rgba")? else {
        return Ok(None);
    };
    let numbers: Vec<f64> = value
        .split_whitespace()
        .map(str::parse::<f64>)
        .collect::<Result<_, _>>()
        .map_err(|_| format!("<color rgba=\"{value}\">: not four numbers"))?;
    match numbers[..] {
        [r, g, b, a] if numbers.iter().all(|x| (0.0..=1.0).contains(x)) => Ok(Some([r, g, b, a])),
        _ => Err(format!(
            "<color rgba=\"{value}\">: not four numbers in [0, 1]"
        )),
    }
}

/// One `<visual>`, or why it is left out.
fn visual(
    doc: &Document,
    v: usize,
    link: &str,
    materials: &mut HashMap<String, [f64; 4]>,
) -> Result<Visual, String> {
    let origin = match doc.child(v, "origin") {
        None => Pose::IDENTITY,
        Some(o) => {
            let xyz = doc.vector3(o, "xyz")?.unwrap_or_default();
            let rpy = doc.vector3(o, "rpy")?.unwrap_or_default();
            if !xyz.iter().chain(&rpy).all(|x| x.is_finite()) {
                return Err("<origin>: not a finite number".into());
            }
            Pose {
                rotation: rotation_from_rpy(rpy[0], rpy[1], rpy[2]),
                translation: Vector3::from(xyz),
            }
        }
    };
    let g = doc.child(v, "geometry").ok_or("no <geometry> element")?;
    let shape = doc.elements[g]
        .children
        .first()
        .copied()
        .ok_or("<geometry> holds no shape")?;
    let length = |name: &str| -> Result<f64, String> {
        match doc.number(shape, name)? {
            Some(x) if x.is_finite() && x >= 0.0 => Ok(x),
            Some(x) => Err(doc.error(shape, format_args!("{name}=\"{x}\" is not a length"))),
            None => Err(doc.error(shape, format_args!("no {name} attribute"))),
        }
    };
    let geometry = match doc.elements[shape].name {
        "box" => {
            let size = doc
                .vector3(shape, "size")?
                .ok_or_else(|| doc.error(shape, "no size attribute"))?;
            if !size.iter().all(|x| x.is_finite() && *x >= 0.0) {
                return Err(doc.error(shape, "size is not three lengths"));
            }
            Geometry::Box {
                size: Vector3::from(size),
            }
        }
        "cylinder" => Geometry::Cylinder {
            radius: length("radius")?,
            length: length("length")?,
        },
        "sphere" => Geometry::Sphere {
            radius: length("radius")?,
        },
        "mesh" => Geometry::Mesh {
            filename: doc
                .string(shape, "filename")?
                .map(|f| f.into_owned())
                .unwrap_or_default(),
            scale: doc
                .vector3(shape, "scale")?
                .map_or(Vector3::repeat(1.0), Vector3::from),
        },
        other => Geometry::Other(other.to_string()),
    };
    let rgba = match doc.child(v, "material") {
        None => None,
        Some(m) => {
            let name = doc.string(m, "name")?;
            match (color(doc, m)?, name) {
                (Some(rgba), Some(name)) => {
                    materials.entry(name.into_owned()).or_insert(rgba);
                    Some(rgba)
                }
                (Some(rgba), None) => Some(rgba),
                (None, Some(name)) => materials.get(name.as_ref()).copied(),
                (None, None) => None,
            }
        }
    };
    let name = doc.string(v, "name")?.map(|n| n.into_owned());
    Ok(Visual {
        link: link.to_string(),
        name,
        origin,
        geometry,
        rgba,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const ROBOT: &str = r#"<robot name="r">
  <material name="blue"><color rgba="0 0 0.8 1"/></material>
  <link name="base">
    <visual name="drum">
      <origin xyz="0 0 0.05" rpy="0 0 1.5707963267948966"/>
      <geometry><cylinder radius="0.1" length="0.2"/></geometry>
      <material name="grey"><color rgba="0.5 0.5 0.5 1"/></material>
    </visual>
    <visual><geometry><box size="0.1 0.2 0.3"/></geometry><material name="blue"/></visual>
  </link>
  <link name="arm">
    <visual><geometry><sphere radius="-1"/></geometry></visual>
    <visual><geometry><mesh filename="package://m/arm.stl" scale="0.001 0.001 0.001"/></geometry></visual>
    <visual><geometry><sphere radius="0.02"/></geometry><material name="unknown"/></visual>
    <visual><geometry><sphere radius="0.03"/></geometry><material name="grey"/></visual>
  </link>
</robot>"#;

    #[test]
    fn shapes_origins_and_colours() {
        let got = read(ROBOT).unwrap();
        assert_eq!(got.visuals.len(), 5, "{:?}", got.visuals);
        let drum = &got.visuals[0];
        assert_eq!(drum.link, "base");
        assert_eq!(drum.name.as_deref(), Some("drum"));
        assert_eq!(
            drum.geometry,
            Geometry::Cylinder {
                radius: 0.1,
                length: 0.2
            }
        );
        assert!((drum.origin.translation - Vector3::new(0.0, 0.0, 0.05)).norm() < 1e-15);
        // A quarter turn about z: the shape's x axis is the link's y.
        let x = drum.origin.rotation.column(0);
        assert!((x - Vector3::y()).norm() < 1e-12, "{x}");
        assert_eq!(drum.rgba, Some([0.5, 0.5, 0.5, 1.0]));
        // A material by name only takes the robot-level colour.
        assert_eq!(got.visuals[1].rgba, Some([0.0, 0.0, 0.8, 1.0]));
        assert_eq!(
            got.visuals[1].geometry,
            Geometry::Box {
                size: Vector3::new(0.1, 0.2, 0.3)
            }
        );
        match &got.visuals[2].geometry {
            Geometry::Mesh { filename, scale } => {
                assert_eq!(filename, "package://m/arm.stl");
                assert_eq!(*scale, Vector3::repeat(0.001));
            }
            g => panic!("{g:?}"),
        }
        assert!(!got.visuals[2].geometry.is_primitive());
        assert_eq!(got.visuals[3].rgba, None);
        // A material named in an earlier visual, with its colour there.
        assert_eq!(got.visuals[4].rgba, Some([0.5, 0.5, 0.5, 1.0]));
        // The negative radius is left out with a warning naming where.
        assert_eq!(
            got.warnings,
            vec![
                "line 12, column 5: <link name=\"arm\">: visual left out: line 12, column 23: \
                 <sphere>: radius=\"-1\" is not a length"
                    .to_string()
            ]
        );
    }

    #[test]
    fn xml_that_does_not_parse_is_an_error() {
        let e = read("<robot><link name=\"a\"></robot>").unwrap_err();
        assert!(e.message.starts_with("malformed URDF: line 1"), "{e}");
    }
}
