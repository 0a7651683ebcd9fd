//! The robot's shapes, built from the dynamics model and, when the model comes from a URDF, its
//! `<visual>` elements (read by [`spatial::model::urdf::visual`]; the model keeps no visuals).
//!
//! The drawn links are the model's root link (index 0) and its bodies (index `1 + i` for body
//! `i`). Each link gets, in its own link frame:
//! - a capsule from its joint to the joint of every child body and to every named frame welded
//!   to it (a sole, a hand), or to its centre of mass when it has neither;
//! - the box of equivalent inertia at its centre of mass: the solid box of the link's mass whose
//!   principal moments are the link's, `a_x² = 6 (I₂ + I₃ − I₁) / m` and so on (sides a, principal
//!   moments I₁, I₂, I₃ about the centre of mass, the box axes the principal axes);
//! - its joint axis (drawn on demand), through the joint origin;
//! - the URDF's boxes, cylinders and spheres of the link and of every URDF link welded to it (a
//!   fixed joint's child is a frame of the model), placed in the link frame with their colours.
//!   When these primitives are the link's whole visual (no mesh or other geometry), they replace
//!   its capsules and its inertia box in the drawing ([`Link::shapes_only`]); a mesh is not read,
//!   so a link with one keeps its capsules (and draws its primitives too).
//!
//! Everything is measured once at q = 0 in the root frame and expressed in the link frame, where
//! it does not move: a revolute joint's origin and axis are fixed in both bodies it connects.
use nalgebra::{Matrix3, SymmetricEigen, Vector3};
use spatial::model::urdf::visual::{Geometry, Visual};
use spatial::model::Location;
use spatial::{forward_kinematics, pose_of, Data, Inertia, Model, Pose};

/// A capsule between two points of a link frame (m).
#[derive(Clone, Debug, PartialEq)]
pub struct Capsule {
    /// One end (the link's joint).
    pub from: Vector3<f64>,
    /// The other end (a child's joint, a frame origin or the centre of mass).
    pub to: Vector3<f64>,
}

/// The box of equivalent inertia of a link, in its link frame.
#[derive(Clone, Debug, PartialEq)]
pub struct InertiaBox {
    /// The centre of mass (m).
    pub center: Vector3<f64>,
    /// The box axes (the principal axes of inertia) as columns.
    pub axes: Matrix3<f64>,
    /// Half the sides along those axes (m).
    pub half_extents: Vector3<f64>,
}

/// What a [`Shape`] is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShapeKind {
    /// A box: `half` holds half its sides.
    Box,
    /// A cylinder along the shape's z axis: `half` is (radius, radius, half the length).
    Cylinder,
    /// A sphere: `half` is (radius, radius, radius).
    Sphere,
}

/// A URDF visual primitive in its drawn link's frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Shape {
    /// Box, cylinder or sphere.
    pub kind: ShapeKind,
    /// The shape's centre in the link frame (m).
    pub center: Vector3<f64>,
    /// The shape's axes in the link frame, as columns.
    pub axes: Matrix3<f64>,
    /// The half-extents along those axes (m), see [`ShapeKind`].
    pub half: Vector3<f64>,
    /// The material colour (red, green, blue, alpha in [0, 1]), if the URDF gives one.
    pub rgba: Option<[f64; 4]>,
}

/// One drawn link.
#[derive(Clone, Debug, PartialEq)]
pub struct Link {
    /// The link name.
    pub name: String,
    /// The parent link's index (`None` for the root link).
    pub parent: Option<usize>,
    /// The moving joint of the link (its body index = joint index), `None` for the root.
    pub joint: Option<usize>,
    /// The capsules.
    pub capsules: Vec<Capsule>,
    /// The box of equivalent inertia (`None` for a massless link).
    pub inertia_box: Option<InertiaBox>,
    /// The joint origin and unit axis in the link frame (`None` for the root).
    pub joint_axis: Option<(Vector3<f64>, Vector3<f64>)>,
    /// The URDF visual primitives of the link and of the URDF links welded to it.
    pub shapes: Vec<Shape>,
    /// Whether `shapes` are the link's whole URDF visual (at least one primitive, no mesh): the
    /// player then draws them instead of the capsules and the inertia box.
    pub shapes_only: bool,
}

/// The drawn robot.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    /// Root link first, then the bodies in model order.
    pub links: Vec<Link>,
    /// The capsule radius (m): 1.5 % of the size of the robot at q = 0, at least 2 mm.
    pub radius: f64,
    /// The largest extent of the robot at q = 0 (m), for the camera and the grid.
    pub size: f64,
}

/// The location of drawn link `k` (0 the root link, `1 + i` body `i`).
pub fn location(k: usize) -> Location {
    if k == 0 {
        Location::Root
    } else {
        Location::Body(k - 1)
    }
}

/// The shortest segment drawn as a capsule (m); shorter ones are left out.
const MIN_SEGMENT: f64 = 1e-3;

/// The smallest side of a box of equivalent inertia (m): thin links (a rod has one principal
/// moment near zero) are drawn as flat boxes, not as nothing.
const MIN_SIDE: f64 = 4e-3;

impl Scene {
    /// Builds the shapes of `model` without URDF visuals (see the module documentation).
    pub fn new(model: &Model) -> Scene {
        Scene::with_visuals(model, &[])
    }

    /// Builds the shapes of `model` with the URDF `visuals` it was imported from (visuals of
    /// links the model does not name are skipped).
    pub fn with_visuals(model: &Model, visuals: &[Visual]) -> Scene {
        let n = model.dof();
        let mut data = Data::new(model);
        forward_kinematics(model, &mut data, &vec![0.0; n]);
        // World poses at q = 0 of each drawn link's frame and of its joint (body) frame.
        let link_pose: Vec<Pose> = (0..=n)
            .map(|k| pose_of(model, &data, location(k)))
            .collect();
        let joint_pose: Vec<Pose> = (0..=n)
            .map(|k| {
                if k == 0 {
                    Pose::IDENTITY
                } else {
                    data.body_poses()[k - 1]
                }
            })
            .collect();
        let local = |k: usize, p: &Vector3<f64>| link_pose[k].inverse().transform_point(p);

        let mut links: Vec<Link> = (0..=n)
            .map(|k| {
                let (name, parent, joint) = if k == 0 {
                    (model.root_name().to_string(), None, None)
                } else {
                    let b = &model.bodies()[k - 1];
                    (
                        b.name.clone(),
                        Some(b.parent.map_or(0, |p| p + 1)),
                        Some(k - 1),
                    )
                };
                Link {
                    name,
                    parent,
                    joint,
                    capsules: Vec::new(),
                    inertia_box: None,
                    joint_axis: None,
                    shapes: Vec::new(),
                    shapes_only: false,
                }
            })
            .collect();

        // Capsules from each link's joint to its children's joints and to its frames.
        let mut ends: Vec<Vec<Vector3<f64>>> = vec![Vec::new(); n + 1];
        for i in 0..n {
            let parent = model.parent(i).map_or(0, |p| p + 1);
            ends[parent].push(joint_pose[i + 1].translation);
        }
        for (f, frame) in model.frames().iter().enumerate() {
            let k = frame.body.map_or(0, |b| b + 1);
            ends[k].push(data.frame_poses()[f].translation);
        }
        for k in 0..=n {
            let inertia = if k == 0 {
                *model.root_inertia()
            } else {
                model.bodies()[k - 1].inertia
            };
            let frame = &joint_pose[k];
            let from = local(k, &frame.translation);
            let inertia_box = equivalent_box(&inertia).map(|b| {
                // The inertia is in the body (joint) frame: move it to the link frame.
                let center_world = frame.transform_point(&b.center);
                let axes_world = frame.rotation * b.axes;
                InertiaBox {
                    center: local(k, &center_world),
                    axes: link_pose[k].rotation.transpose() * axes_world,
                    half_extents: b.half_extents,
                }
            });
            let link = &mut links[k];
            for end in &ends[k] {
                let to = local(k, end);
                if (to - from).norm() >= MIN_SEGMENT {
                    link.capsules.push(Capsule { from, to });
                }
            }
            if ends[k].is_empty() {
                if let Some(b) = &inertia_box {
                    if (b.center - from).norm() >= MIN_SEGMENT {
                        link.capsules.push(Capsule { from, to: b.center });
                    }
                }
            }
            if k > 0 {
                let axis_world = frame.rotation * model.bodies()[k - 1].joint.axis();
                let axis = link_pose[k].rotation.transpose() * axis_world;
                link.joint_axis = Some((from, axis.normalize()));
            }
            link.inertia_box = inertia_box;
        }

        // URDF visuals: pose in the drawn link frame = link⁻¹ · (URDF link) · origin, at q = 0.
        let mut others = vec![0usize; n + 1];
        for visual in visuals {
            let Some(at) = model.locate(&visual.link) else {
                continue;
            };
            let k = match at {
                Location::Root => 0,
                Location::Body(i) => i + 1,
                Location::Frame(f) => model.frames()[f].body.map_or(0, |b| b + 1),
            };
            let pose = link_pose[k]
                .inverse()
                .compose(&pose_of(model, &data, at))
                .compose(&visual.origin);
            let (kind, half) = match &visual.geometry {
                Geometry::Box { size } => (ShapeKind::Box, size / 2.0),
                Geometry::Cylinder { radius, length } => (
                    ShapeKind::Cylinder,
                    Vector3::new(*radius, *radius, length / 2.0),
                ),
                Geometry::Sphere { radius } => (ShapeKind::Sphere, Vector3::repeat(*radius)),
                Geometry::Mesh { .. } | Geometry::Other(_) => {
                    others[k] += 1;
                    continue;
                }
            };
            links[k].shapes.push(Shape {
                kind,
                center: pose.translation,
                axes: pose.rotation,
                half,
                rgba: visual.rgba,
            });
        }
        for (link, others) in links.iter_mut().zip(others) {
            link.shapes_only = !link.shapes.is_empty() && others == 0;
        }

        let mut lo = Vector3::repeat(f64::INFINITY);
        let mut hi = Vector3::repeat(f64::NEG_INFINITY);
        for p in joint_pose
            .iter()
            .map(|p| p.translation)
            .chain((0..model.frames().len()).map(|f| data.frame_poses()[f].translation))
        {
            lo = lo.inf(&p);
            hi = hi.sup(&p);
        }
        let size = (hi - lo).max().max(0.05);
        Scene {
            links,
            radius: (0.015 * size).max(2e-3),
            size,
        }
    }
}

/// The box of equivalent inertia of `inertia` in its own frame (`None` without mass).
pub fn equivalent_box(inertia: &Inertia) -> Option<InertiaBox> {
    let m = inertia.mass;
    if !(m.is_finite() && m > 0.0) {
        return None;
    }
    let c = inertia.first_moment / m;
    // I_c = Ī − m [c]×[c]×ᵀ = Ī − m (|c|² 1 − c cᵀ).
    let about_com =
        inertia.rotational - (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * m;
    let eigen = SymmetricEigen::new(about_com);
    let moments = eigen.eigenvalues;
    let mut axes = eigen.eigenvectors;
    if axes.determinant() < 0.0 {
        axes.set_column(2, &(-axes.column(2)));
    }
    let side = |a: usize, b: usize, own: usize| {
        let s2 = 6.0 * (moments[a] + moments[b] - moments[own]) / m;
        s2.max(0.0).sqrt().max(MIN_SIDE)
    };
    let sides = Vector3::new(side(1, 2, 0), side(0, 2, 1), side(0, 1, 2));
    Some(InertiaBox {
        center: c,
        axes,
        half_extents: sides / 2.0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_solid_box_has_its_own_sides_back() {
        // A 2 kg box of sides 0.1 × 0.2 × 0.4 m centred at (0.1, 0, 0): I = m/12 (b² + c²) ...
        let (m, a, b, c) = (2.0, 0.1, 0.2, 0.4);
        let ic = Matrix3::from_diagonal(&Vector3::new(
            m / 12.0 * (b * b + c * c),
            m / 12.0 * (a * a + c * c),
            m / 12.0 * (a * a + b * b),
        ));
        let com = Vector3::new(0.1, 0.0, 0.0);
        let rotational =
            ic + (Matrix3::identity() * com.norm_squared() - com * com.transpose()) * m;
        let got = equivalent_box(&Inertia::new(m, com * m, rotational)).unwrap();
        assert!((got.center - com).norm() < 1e-12);
        let mut sides: Vec<f64> = (got.half_extents * 2.0).iter().copied().collect();
        sides.sort_by(f64::total_cmp);
        for (s, want) in sides.iter().zip([a, b, c]) {
            assert!((s - want).abs() < 1e-9, "{s} vs {want}");
        }
        assert!((got.axes.determinant() - 1.0).abs() < 1e-9);
    }

    #[test]
    fn no_mass_no_box() {
        assert!(equivalent_box(&Inertia::ZERO).is_none());
    }

    #[test]
    fn hoap3_links_have_capsules_to_their_children() {
        let model = hoap3::models::builtin("hoap3-upper").unwrap();
        let scene = Scene::new(&model);
        assert_eq!(scene.links.len(), model.dof() + 1);
        // The root (chest) has capsules to both shoulders.
        assert!(scene.links[0].capsules.len() >= 2);
        // Every moving link has a unit joint axis and something drawn.
        for link in &scene.links[1..] {
            let (_, axis) = link.joint_axis.unwrap();
            assert!((axis.norm() - 1.0).abs() < 1e-12);
            assert!(
                !link.capsules.is_empty() || link.inertia_box.is_some(),
                "{}",
                link.name
            );
        }
        assert!(scene.size > 0.1 && scene.size < 2.0, "{}", scene.size);
    }
}
