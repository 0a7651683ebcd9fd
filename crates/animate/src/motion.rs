//! The trajectory in one world frame: per row, the world pose of every drawn link, the centre
//! of mass, the ZMP and the support polygon, and the joint torques.
//!
//! A `root` value fixes the tree at that link or frame for its row, as in `rigidtree inverse`:
//! one re-rooted model per distinct name, its joints mapped to the base model's by name. The
//! world placement `W` of the current root is carried across a switch: when row r changes the
//! root from A to B, B stays where it is in the world at row r,
//! `W_B = W_A · ᴬT_B(q_r)` with `ᴬT_B` the pose of B in the A-rooted model at row r's q. The first
//! row's root is placed where the base model puts it (the base root is the world frame).
use crate::scene::location;
use nalgebra::{UnitQuaternion, Vector3};
use spatial::algorithms::center_of_mass::center_of_mass_from_poses;
use spatial::algorithms::zmp::{support_wrench, zmp_of_wrench};
use spatial::model::reroot::reroot;
use spatial::model::Location;
use spatial::{forward_kinematics, pose_of, Data, Model, Pose};
use std::collections::HashMap;

/// A model the rows may use: the base model or a re-rooted copy, with its workspace.
struct Variant {
    model: Model,
    data: Data,
    /// `to_base[k]`: the base model's joint index of this model's joint `k`.
    to_base: Vec<usize>,
    /// Where each drawn link of the base model is in this model.
    links: Vec<Location>,
    /// The base model itself: rows are copied as they are (a floating base's q has nq values).
    identity: bool,
    /// Joint-order buffers of this model.
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
}

impl Variant {
    fn new(base: &Model, model: Model, root: &str, identity: bool) -> Result<Variant, String> {
        let mut to_base = Vec::with_capacity(model.dof());
        for joint in model.joint_names() {
            to_base.push(base.joint_index(joint).ok_or_else(|| {
                format!("re-rooting at \"{root}\" changed the joints (\"{joint}\")")
            })?);
        }
        if to_base.len() != base.bodies().len() {
            return Err(format!(
                "re-rooting at \"{root}\" changed the number of joints"
            ));
        }
        let drawn = base.bodies().len() + 1;
        let mut links = Vec::with_capacity(drawn);
        for k in 0..drawn {
            let name = match location(k) {
                Location::Body(i) => base.bodies()[i].name.as_str(),
                _ => base.root_name(),
            };
            links.push(
                model
                    .locate(name)
                    .ok_or_else(|| format!("re-rooting at \"{root}\" lost the link \"{name}\""))?,
            );
        }
        let (nq, n) = (model.nq(), model.nv());
        Ok(Variant {
            data: Data::new(&model),
            model,
            to_base,
            links,
            identity,
            q: vec![0.0; nq],
            qd: vec![0.0; n],
            qdd: vec![0.0; n],
        })
    }

    /// Gathers a base-order row into this model's joint order (a copy for the base model).
    fn gather(identity: bool, to_base: &[usize], row: &[f64], out: &mut [f64]) {
        if identity {
            out.copy_from_slice(row);
            return;
        }
        for (k, &i) in to_base.iter().enumerate() {
            out[k] = row[i];
        }
    }
}

/// What is known of one row.
pub struct Row {
    /// World poses of the drawn links.
    pub links: Vec<Pose>,
    /// The centre of mass (world, m).
    pub com: Vector3<f64>,
    /// The ZMP on the ground (world, m), when q̇ and q̈ are given and the support pushes.
    pub zmp: Option<Vector3<f64>>,
    /// The joint torques in base joint order (given or from the RNEA), if known.
    pub tau: Option<Vec<f64>>,
    /// The root link or frame of the row.
    pub root: String,
}

/// Runs through the rows in order; see the module documentation.
pub struct Walker<'m> {
    base: &'m Model,
    variants: Vec<Variant>,
    by_name: HashMap<String, usize>,
    current: usize,
    /// `W`: the world pose of the current variant's root.
    world: Pose,
    started: bool,
    /// The ground plane's height (world z, m) for the ZMP.
    pub ground: f64,
}

impl<'m> Walker<'m> {
    /// A walker over rows of `base`.
    pub fn new(base: &'m Model) -> Walker<'m> {
        let variant = Variant::new(base, base.clone(), base.root_name(), true)
            .expect("the base model maps onto itself");
        Walker {
            base,
            variants: vec![variant],
            by_name: HashMap::new(),
            current: 0,
            world: Pose::IDENTITY,
            started: false,
            ground: 0.0,
        }
    }

    /// The variant of a `root` value (`""` and the base root are the base model).
    fn resolve(&mut self, name: &str) -> Result<usize, String> {
        let name = name.trim();
        if name.is_empty() || name == self.base.root_name() {
            return Ok(0);
        }
        if let Some(&v) = self.by_name.get(name) {
            return Ok(v);
        }
        if self.base.locate(name).is_none() {
            return Err(format!("model has no link or frame \"{name}\""));
        }
        let model =
            reroot(self.base, name).map_err(|e| format!("re-rooting at \"{name}\": {e}"))?;
        self.variants
            .push(Variant::new(self.base, model, name, false)?);
        let v = self.variants.len() - 1;
        self.by_name.insert(name.to_string(), v);
        Ok(v)
    }

    /// The world pose of variant `v`'s root given the current root's placement, at the base-order
    /// configuration `q` (runs forward kinematics on the current variant).
    fn carry(&mut self, v: usize, q: &[f64]) -> Pose {
        let new_root = self.variants[v].model.root_name().to_string();
        let cur = &mut self.variants[self.current];
        Variant::gather(cur.identity, &cur.to_base, q, &mut cur.q);
        forward_kinematics(&cur.model, &mut cur.data, &cur.q);
        let at = cur
            .model
            .locate(&new_root)
            .expect("a re-rooted model keeps every link and frame");
        self.world.compose(&pose_of(&cur.model, &cur.data, at))
    }

    /// Row `q` (base joint order) with the `root` value `root`, and q̇, q̈ when known.
    pub fn row(
        &mut self,
        root: &str,
        q: &[f64],
        qd_qdd: Option<(&[f64], &[f64])>,
    ) -> Result<Row, String> {
        let v = self.resolve(root)?;
        if v != self.current || !self.started {
            if v != self.current {
                self.world = self.carry(v, q);
            }
            self.current = v;
            self.started = true;
        }
        let world = self.world;
        let ground = self.ground;
        let var = &mut self.variants[v];
        Variant::gather(var.identity, &var.to_base, q, &mut var.q);
        forward_kinematics(&var.model, &mut var.data, &var.q);
        let links = var
            .links
            .iter()
            .map(|&at| world.compose(&pose_of(&var.model, &var.data, at)))
            .collect();
        let com = world.transform_point(&center_of_mass_from_poses(&var.model, &var.data));
        let (mut zmp, mut tau) = (None, None);
        if let Some((qd, qdd)) = qd_qdd {
            Variant::gather(var.identity, &var.to_base, qd, &mut var.qd);
            Variant::gather(var.identity, &var.to_base, qdd, &mut var.qdd);
            let w = support_wrench(&var.model, &mut var.data, &var.q, &var.qd, &var.qdd);
            // The ground plane z = ground in the root's coordinates.
            let up = world.rotation.transpose() * Vector3::z();
            let origin = world
                .inverse()
                .transform_point(&Vector3::new(0.0, 0.0, ground));
            zmp = zmp_of_wrench(&w, &origin, &up)
                .ok()
                .map(|p| world.transform_point(&p));
            let mut t = vec![0.0; qd.len()];
            if var.identity {
                t.copy_from_slice(var.data.tau());
            } else {
                for (k, &i) in var.to_base.iter().enumerate() {
                    t[i] = var.data.tau()[k];
                }
            }
            tau = Some(t);
        }
        Ok(Row {
            links,
            com,
            zmp,
            tau,
            root: var.model.root_name().to_string(),
        })
    }
}

/// The unit quaternion `[x, y, z, w]` of a rotation matrix (w ≥ 0).
pub fn quaternion(pose: &Pose) -> [f64; 4] {
    let q = UnitQuaternion::from_matrix(&pose.rotation);
    let c = q.coords;
    let s = if c[3] < 0.0 { -1.0 } else { 1.0 };
    [s * c[0], s * c[1], s * c[2], s * c[3]]
}

/// The convex hull of points in the plane, counter-clockwise (Andrew's monotone chain); fewer
/// than three distinct points are returned as they are.
pub fn convex_hull(mut points: Vec<[f64; 2]>) -> Vec<[f64; 2]> {
    points.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    points.dedup_by(|a, b| (a[0] - b[0]).abs() < 1e-9 && (a[1] - b[1]).abs() < 1e-9);
    if points.len() < 3 {
        return points;
    }
    let cross = |o: &[f64; 2], a: &[f64; 2], b: &[f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut hull: Vec<[f64; 2]> = Vec::with_capacity(2 * points.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &[f64; 2]>> = if pass == 0 {
            Box::new(points.iter())
        } else {
            Box::new(points.iter().rev())
        };
        for p in iter {
            while hull.len() >= start + 2
                && cross(&hull[hull.len() - 2], &hull[hull.len() - 1], p) <= 0.0
            {
                hull.pop();
            }
            hull.push(*p);
        }
        hull.pop();
    }
    hull
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hull_of_a_square_and_its_centre() {
        let hull = convex_hull(vec![
            [0.0, 0.0],
            [1.0, 0.0],
            [1.0, 1.0],
            [0.0, 1.0],
            [0.5, 0.5],
        ]);
        assert_eq!(hull, vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]);
    }

    #[test]
    fn the_new_root_stays_where_it_was_at_the_switch() {
        let base = hoap3::models::builtin("hoap3-right").unwrap();
        let n = base.dof();
        let mut walker = Walker::new(&base);
        let q: Vec<f64> = (0..n).map(|i| 0.05 * ((i % 5) as f64 - 2.0)).collect();
        let first = walker.row("R_FOOT", &q, None).unwrap();
        // The left sole's world pose under the right-sole root ...
        let left = base.locate("L_FOOT").unwrap();
        let mut data = Data::new(&base);
        forward_kinematics(&base, &mut data, &q);
        let before = pose_of(&base, &data, left);
        // ... is where the left-rooted model puts it at the switching row.
        let switched = walker.row("L_FOOT", &q, None).unwrap();
        for (a, b) in first.links.iter().zip(&switched.links) {
            assert!((a.translation - b.translation).norm() < 1e-12);
            assert!((a.rotation - b.rotation).norm() < 1e-12);
        }
        assert!((first.com - switched.com).norm() < 1e-12);
        // After the switch the left sole does not move when the joints do.
        let q2: Vec<f64> = q.iter().map(|x| x * 0.5).collect();
        let later = walker.row("L_FOOT", &q2, None).unwrap();
        let left_link = base.bodies().iter().position(|b| b.name == "L_FOOT");
        assert!(left_link.is_none(), "L_FOOT is a frame of hoap3-right");
        let mut data2 = Data::new(&walker.variants[1].model);
        forward_kinematics(&walker.variants[1].model, &mut data2, &walker.variants[1].q);
        assert_eq!(walker.variants[1].model.root_name(), "L_FOOT");
        // The right sole moved (the root did not): compare the base root link's pose.
        assert!((later.links[0].translation - first.links[0].translation).norm() > 1e-4);
        // The world placement of the left root equals its pose before the switch.
        assert!((walker.world.translation - before.translation).norm() < 1e-12);
        assert!((walker.world.rotation - before.rotation).norm() < 1e-12);
    }
}
