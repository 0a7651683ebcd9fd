//! One self-contained HTML page that plays a trajectory of a rigidtree model in 3D.
//!
//! [`build`] runs the trajectory through the engine once, when the page is written: forward
//! kinematics of every row (in one world frame across `root` switches, see [`motion`]), the
//! centre of mass, the ZMP and the support polygon when q̇ and q̈ are given, and the joint
//! torques (given as `tau:` columns or from the RNEA). It then samples the rows at `fps` frames
//! per second (the row nearest each frame time; every row when the rows are sparser), quantises
//! the poses and embeds them with the project's own WebGL player (`web/player.js`,
//! `web/player.css`, `web/page.html`, compiled in with `include_str!`). The page loads nothing
//! from the network.
//!
//! # What the page holds, and how it is packed
//! Per frame and drawn link: the position as three `i16` in units of `pos_scale` (the largest
//! coordinate over the motion / 32767: 0.1 mm for a robot that walks ±3 m) and the orientation
//! as a unit quaternion of four `i16` in units of 1/32767 (an angle error below 1e-4 rad). The
//! centre of mass and the ZMP are three `i16` each in the same units as positions (the ZMP's x
//! is −32768 where it is undefined), the support polygon up to [`MAX_SUPPORT`] points of two
//! `i16`, the torques `f32`. Each array is little-endian bytes in base64 in a JSON object.
//! The 3,161-row walk (23 DoF, 24 links, 15.8 s) at 30 frames/s is 475 frames, a 0.37 MB page.
//!
//! Links carry their URDF visual primitives when [`Options::visuals`] are given ([`scene`]).
//! Contact forces, when [`Options::arrows`] are given, are per frame up to [`MAX_ARROWS`] arrows
//! of six `f32` (origin x, y, z in m, force x, y, z in N, world frame) after one `f32` count;
//! the player draws each as a shaft and a head of length `|f| · forceScale` (m/N: the robot's
//! weight is half its size).
pub mod motion;
pub mod scene;

use motion::{convex_hull, quaternion, Walker};
use nalgebra::Vector3;
use scene::{Scene, ShapeKind};
use spatial::model::urdf::visual::Visual;
use spatial::Model;
use std::fmt::{self, Write as _};

/// The player's source files, embedded in every page.
const PAGE_HTML: &str = include_str!("web/page.html");
const PLAYER_JS: &str = include_str!("web/player.js");
const PLAYER_CSS: &str = include_str!("web/player.css");

/// The most support-polygon points kept per frame.
pub const MAX_SUPPORT: usize = 16;

/// The most force arrows kept per frame.
pub const MAX_ARROWS: usize = 8;

/// A force arrow (a contact force), world frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Arrow {
    /// Where the force acts (m).
    pub origin: Vector3<f64>,
    /// The force (N).
    pub force: Vector3<f64>,
}

/// The sole frames whose contact rectangle is known (HOAP-3's, see
/// [`hoap3::walk::SOLE_HALF_EXTENTS`]), with that rectangle's half-extents in the sole frame.
fn sole_rectangle(name: &str) -> Option<[f64; 2]> {
    matches!(name, "R_FOOT" | "L_FOOT").then_some(hoap3::walk::SOLE_HALF_EXTENTS)
}

/// A sole counts as on the ground within this height (m) and tilt (cosine of its normal with
/// the vertical).
const CONTACT_HEIGHT: f64 = 2e-3;
const CONTACT_COS: f64 = 0.995;

/// A trajectory table: every numeric column by name, as read from a CSV file or given from
/// Python.
#[derive(Clone, Copy, Debug)]
pub struct Table<'a> {
    /// The name shown in messages (the file as given).
    pub name: &'a str,
    /// Row `r` is line `r + 2` of a CSV file (header on line 1): messages say `name:line:`;
    /// otherwise they say `name: row r:` (0-based, for arrays).
    pub csv_lines: bool,
    /// The `time` column, if any.
    pub time: Option<&'a [f64]>,
    /// The `root` column, if any.
    pub root: Option<&'a [String]>,
    /// The numeric column names.
    pub columns: &'a [String],
    /// `rows × columns.len()` values, row-major.
    pub data: &'a [f64],
}

impl Table<'_> {
    fn rows(&self) -> usize {
        if self.columns.is_empty() {
            self.time.map_or(0, <[f64]>::len)
        } else {
            self.data.len() / self.columns.len()
        }
    }

    fn at(&self, row: usize) -> String {
        if self.csv_lines {
            format!("{}:{}", self.name, row + 2)
        } else {
            format!("{}: row {row}", self.name)
        }
    }

    fn header(&self) -> String {
        if self.csv_lines {
            format!("{}:1", self.name)
        } else {
            self.name.to_string()
        }
    }

    /// The column index of `quantity:<coordinate>` for every coordinate of the quantity (the
    /// joints; with a floating base also the free-flyer's, `q:<fj>:x … qw`, `qd:<fj>:wx … vz`,
    /// `tau:<fj>:nx … fz`), or the missing-columns error.
    fn quantity(&self, model: &Model, quantity: &str) -> Result<Vec<usize>, Vec<String>> {
        let names = match quantity {
            "q" => model.configuration_names(),
            "tau" => model.effort_names(),
            _ => model.velocity_names(),
        };
        let mut found = Vec::with_capacity(names.len());
        let mut missing = Vec::new();
        for joint in &names {
            let name = format!("{quantity}:{joint}");
            match self.columns.iter().position(|c| *c == name) {
                Some(k) => found.push(k),
                None => missing.push(name),
            }
        }
        if missing.is_empty() {
            Ok(found)
        } else {
            Err(missing)
        }
    }

    fn missing(&self, missing: &[String]) -> Error {
        let list: Vec<String> = missing.iter().map(|m| format!("\"{m}\"")).collect();
        Error(format!(
            "{}: missing columns {}",
            self.header(),
            list.join(", ")
        ))
    }

    /// Row `r` of the columns `index`, checked finite.
    fn gather(&self, r: usize, index: &[usize], out: &mut [f64]) -> Result<(), Error> {
        let width = self.columns.len();
        for (o, &k) in out.iter_mut().zip(index) {
            let v = self.data[r * width + k];
            if !v.is_finite() {
                return Err(Error(format!(
                    "{}: column \"{}\": not finite: {v}",
                    self.at(r),
                    self.columns[k]
                )));
            }
            *o = v;
        }
        Ok(())
    }
}

/// How the page is written.
#[derive(Clone, Debug)]
pub struct Options {
    /// Frames per second of the sampled poses (the player interpolates between them).
    pub fps: f64,
    /// The page title (default: the trajectory name and the model name).
    pub title: Option<String>,
    /// The model's name in messages and in the default title.
    pub model_name: String,
    /// The URDF visuals of the model's links (empty: capsules and inertia boxes only).
    pub visuals: Vec<Visual>,
    /// Force arrows per trajectory row (`arrows[r]` for row `r`, at most [`MAX_ARROWS`] each),
    /// e.g. the contact forces; `None`: no arrows.
    pub arrows: Option<Vec<Vec<Arrow>>>,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            fps: 30.0,
            title: None,
            model_name: "model".into(),
            visuals: Vec::new(),
            arrows: None,
        }
    }
}

/// Where the torque colours come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Torques {
    /// No torques: neither `tau:` columns nor q̇ and q̈ for the RNEA.
    None,
    /// The `tau:` columns of the trajectory or of the separate torque table.
    Given,
    /// The RNEA of (q, q̇, q̈).
    Rnea,
}

/// A written page and what is in it.
#[derive(Clone, Debug)]
pub struct Page {
    /// The HTML document.
    pub html: String,
    /// Rows of the trajectory.
    pub rows: usize,
    /// Frames in the page.
    pub frames: usize,
    /// The torque colours' source.
    pub torques: Torques,
    /// Whether the page shows the ZMP and the support polygon (a walk: the rows give a `root`
    /// or the model is fixed at a sole, and q̇, q̈ are given).
    pub zmp: bool,
    /// The URDF visual primitives drawn (over all links).
    pub shapes: usize,
}

/// A bad input: one line naming the table, the line or row and the column.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Error(pub String);

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Error {}

/// The rows shown: for each frame time `t₀ + f / fps` the row nearest it, without repeats.
fn sample(time: &[f64], fps: f64) -> Vec<usize> {
    let (t0, t1) = (time[0], time[time.len() - 1]);
    let frames = ((t1 - t0) * fps).floor() as usize + 1;
    let mut rows = Vec::with_capacity(frames.min(time.len()));
    let mut r = 0;
    for f in 0..frames {
        let t = t0 + f as f64 / fps;
        while r + 1 < time.len() && (time[r + 1] - t).abs() <= (time[r] - t).abs() {
            r += 1;
        }
        if rows.last() != Some(&r) {
            rows.push(r);
        }
    }
    if rows.last() != Some(&(time.len() - 1)) {
        rows.push(time.len() - 1);
    }
    rows
}

/// Writes the page for `trajectory` of `model` (joint columns `q:<joint>`, and optionally
/// `qd:`, `qdd:` and `tau:`; `time` and `root` as in `rigidtree inverse`). `tau`, when given,
/// is a table of the same rows holding `tau:<joint>` for every joint.
pub fn build(
    model: &Model,
    trajectory: &Table,
    tau: Option<&Table>,
    options: &Options,
) -> Result<Page, Error> {
    if !(options.fps.is_finite() && options.fps > 0.0) {
        return Err(Error(format!(
            "fps: {} is not a positive number of frames per second",
            options.fps
        )));
    }
    let (nq, n) = (model.nq(), model.nv());
    // A floating base is drawn from its pose in q: the scene, the soles and the page are those
    // of the same tree fixed at the base (the free-flyer's six entries left out of the torques).
    let fixed = model.with_fixed_base();
    let base_nv = model.base_nv();
    let rows = trajectory.rows();
    let q_cols = trajectory
        .quantity(model, "q")
        .map_err(|m| trajectory.missing(&m))?;
    if rows == 0 {
        return Err(Error(format!("{}: no rows", trajectory.name)));
    }
    if let Some(arrows) = &options.arrows {
        if arrows.len() != rows {
            return Err(Error(format!(
                "arrows: {} rows of arrows for the {rows} rows of {}",
                arrows.len(),
                trajectory.name
            )));
        }
        for (r, row) in arrows.iter().enumerate() {
            if row.len() > MAX_ARROWS {
                return Err(Error(format!(
                    "arrows: row {r}: {} arrows, at most {MAX_ARROWS}",
                    row.len()
                )));
            }
            if row
                .iter()
                .any(|a| !(a.origin.iter().chain(a.force.iter()).all(|x| x.is_finite())))
            {
                return Err(Error(format!("arrows: row {r}: not finite")));
            }
        }
    }
    if let Some(root) = trajectory.root {
        if root.len() != rows {
            return Err(Error(format!(
                "{}: {} root values for {rows} rows",
                trajectory.name,
                root.len()
            )));
        }
    }
    let time: Vec<f64> = match trajectory.time {
        Some(t) => {
            if t.len() != rows {
                return Err(Error(format!(
                    "{}: {} times for {rows} rows",
                    trajectory.name,
                    t.len()
                )));
            }
            for r in 0..rows {
                if !t[r].is_finite() {
                    return Err(Error(format!(
                        "{}: column \"time\": not finite: {}",
                        trajectory.at(r),
                        t[r]
                    )));
                }
                if r > 0 && t[r] < t[r - 1] {
                    return Err(Error(format!(
                        "{}: column \"time\": {} is before the previous row's {}",
                        trajectory.at(r),
                        t[r],
                        t[r - 1]
                    )));
                }
            }
            t.to_vec()
        }
        None => (0..rows).map(|r| r as f64 / options.fps).collect(),
    };
    let dynamics = match (
        trajectory.quantity(model, "qd"),
        trajectory.quantity(model, "qdd"),
    ) {
        (Ok(qd), Ok(qdd)) => Some((qd, qdd)),
        _ => None,
    };
    // Given torques: the separate table, else the trajectory's own tau: columns.
    let given = match tau {
        Some(t) => {
            let cols = t.quantity(model, "tau").map_err(|m| t.missing(&m))?;
            if t.rows() != rows {
                return Err(Error(format!(
                    "{}: {} rows, but {} has {rows}",
                    t.name,
                    t.rows(),
                    trajectory.name
                )));
            }
            Some((*t, cols))
        }
        None => trajectory
            .quantity(model, "tau")
            .ok()
            .map(|cols| (*trajectory, cols)),
    };
    let torques = match (&given, &dynamics) {
        (Some(_), _) => Torques::Given,
        (None, Some(_)) => Torques::Rnea,
        (None, None) => Torques::None,
    };

    let scene = Scene::with_visuals(&fixed, &options.visuals);
    let shown = sample(&time, options.fps);
    let mut walker = Walker::new(model);
    let (mut q, mut qd, mut qdd, mut tau_row) =
        (vec![0.0; nq], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    // Sole-like frames for the support polygon: the known soles and every root named.
    let mut soles: Vec<String> = model
        .frames()
        .iter()
        .map(|f| f.name.clone())
        .chain(model.bodies().iter().map(|b| b.name.clone()))
        .chain(std::iter::once(model.root_name().to_string()))
        .filter(|name| sole_rectangle(name).is_some())
        .collect();
    if let Some(root) = trajectory.root {
        for name in root {
            let name = name.trim();
            if !name.is_empty() && !soles.iter().any(|s| s == name) {
                soles.push(name.to_string());
            }
        }
    }
    // A walk: the ZMP and the support polygon are shown when q̇ and q̈ are given and the model
    // stands on a sole (its root, a `root` column, or a floating base with sole frames).
    let walk = dynamics.is_some()
        && (trajectory.root.is_some()
            || sole_rectangle(model.root_name()).is_some()
            || (model.is_floating() && !soles.is_empty()));
    let sole_poses = SolePoses::new(&fixed, &soles);

    let mut frames = Frames::default();
    let mut next = 0;
    for r in 0..rows {
        trajectory.gather(r, &q_cols, &mut q)?;
        if let Some((qd_cols, qdd_cols)) = &dynamics {
            trajectory.gather(r, qd_cols, &mut qd)?;
            trajectory.gather(r, qdd_cols, &mut qdd)?;
        }
        let root = trajectory.root.map_or("", |names| names[r].as_str());
        let row = walker
            .row(root, &q, dynamics.as_ref().map(|_| (&qd[..], &qdd[..])))
            .map_err(|e| Error(format!("{}: column \"root\": {e}", trajectory.at(r))))?;
        if next < shown.len() && shown[next] == r {
            next += 1;
            let tau = match &given {
                Some((table, cols)) => {
                    table.gather(r, cols, &mut tau_row)?;
                    Some(&tau_row[..])
                }
                None => row.tau.as_deref(),
            }
            .map(|t| &t[base_nv..]);
            let support = if walk {
                sole_poses.support(&row.links, walker.ground)
            } else {
                Vec::new()
            };
            let arrows = options.arrows.as_ref().map(|a| &a[r][..]);
            frames.push(time[r], &row, tau, walk, support, arrows);
        }
    }
    let title = options
        .title
        .clone()
        .unwrap_or_else(|| format!("{} — {} (rigidtree)", trajectory.name, options.model_name));
    let json = frames.to_json(&fixed, &scene, &title, torques, walk, rows);
    Ok(Page {
        html: assemble(&title, &json),
        rows,
        frames: frames.time.len(),
        torques,
        zmp: walk,
        shapes: scene.links.iter().map(|l| l.shapes.len()).sum(),
    })
}

/// The world poses of the sole frames, from the poses of the drawn links.
struct SolePoses {
    /// Per sole: the drawn link it is welded to, its pose in that link frame, its rectangle.
    soles: Vec<(usize, spatial::Pose, Option<[f64; 2]>)>,
}

impl SolePoses {
    fn new(model: &Model, names: &[String]) -> SolePoses {
        let mut data = spatial::Data::new(model);
        spatial::forward_kinematics(model, &mut data, &vec![0.0; model.dof()]);
        let mut soles = Vec::new();
        for name in names {
            let Some(at) = model.locate(name) else {
                continue;
            };
            let (link, world) = match at {
                spatial::model::Location::Root => (0, spatial::Pose::IDENTITY),
                spatial::model::Location::Body(i) => (i + 1, spatial::pose_of(model, &data, at)),
                spatial::model::Location::Frame(f) => (
                    model.frames()[f].body.map_or(0, |b| b + 1),
                    data.frame_poses()[f],
                ),
            };
            let link_world = spatial::pose_of(model, &data, scene::location(link));
            soles.push((
                link,
                link_world.inverse().compose(&world),
                sole_rectangle(name),
            ));
        }
        SolePoses { soles }
    }

    /// The support polygon: the convex hull of the rectangles (or origins) of the soles that
    /// lie flat on the ground.
    fn support(&self, links: &[spatial::Pose], ground: f64) -> Vec<[f64; 2]> {
        let mut points = Vec::new();
        for (link, local, rectangle) in &self.soles {
            let sole = links[*link].compose(local);
            let normal = sole.rotation.column(2);
            if (sole.translation.z - ground).abs() > CONTACT_HEIGHT || normal.z < CONTACT_COS {
                continue;
            }
            match rectangle {
                Some([hx, hy]) => {
                    for (sx, sy) in [(1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)] {
                        let p = sole.transform_point(&Vector3::new(sx * hx, sy * hy, 0.0));
                        points.push([p.x, p.y]);
                    }
                }
                None => points.push([sole.translation.x, sole.translation.y]),
            }
        }
        let mut hull = convex_hull(points);
        hull.truncate(MAX_SUPPORT);
        hull
    }
}

/// The sampled frames, before quantisation.
#[derive(Default)]
struct Frames {
    time: Vec<f64>,
    /// Per frame and link: x, y, z.
    position: Vec<f64>,
    /// Per frame and link: x, y, z, w.
    rotation: Vec<f64>,
    com: Vec<f64>,
    /// NaN where undefined.
    zmp: Vec<f64>,
    /// Per frame: the number of points, then the points.
    support: Vec<Vec<[f64; 2]>>,
    tau: Vec<f64>,
    /// The root per frame, as an index into `roots`.
    root: Vec<usize>,
    roots: Vec<String>,
    /// Per frame (when arrows are given): the count, then `MAX_ARROWS` × origin, force.
    arrows: Vec<f32>,
}

impl Frames {
    fn push(
        &mut self,
        t: f64,
        row: &motion::Row,
        tau: Option<&[f64]>,
        walk: bool,
        support: Vec<[f64; 2]>,
        arrows: Option<&[Arrow]>,
    ) {
        self.time.push(t);
        if let Some(arrows) = arrows {
            self.arrows.push(arrows.len() as f32);
            for k in 0..MAX_ARROWS {
                match arrows.get(k) {
                    Some(a) => self
                        .arrows
                        .extend(a.origin.iter().chain(a.force.iter()).map(|&x| x as f32)),
                    None => self.arrows.extend([0.0; 6]),
                }
            }
        }
        for pose in &row.links {
            self.position.extend(pose.translation.iter());
            self.rotation.extend(quaternion(pose));
        }
        self.com.extend(row.com.iter());
        if walk {
            match row.zmp {
                Some(p) => self.zmp.extend(p.iter()),
                None => self.zmp.extend([f64::NAN; 3]),
            }
        }
        self.support.push(support);
        if let Some(tau) = tau {
            self.tau.extend_from_slice(tau);
        }
        let k = match self.roots.iter().position(|r| *r == row.root) {
            Some(k) => k,
            None => {
                self.roots.push(row.root.clone());
                self.roots.len() - 1
            }
        };
        self.root.push(k);
    }

    fn to_json(
        &self,
        model: &Model,
        scene: &Scene,
        title: &str,
        torques: Torques,
        walk: bool,
        rows: usize,
    ) -> String {
        let largest = self
            .position
            .iter()
            .chain(&self.com)
            .chain(self.zmp.iter().filter(|z| z.is_finite()))
            .chain(self.support.iter().flatten().flatten())
            .fold(1e-3f64, |m, &x| m.max(x.abs()));
        let scale = largest / 32767.0;
        let q16 = |x: f64| -> i16 { (x / scale).round().clamp(-32767.0, 32767.0) as i16 };
        let mut position = Vec::with_capacity(2 * self.position.len());
        for &x in &self.position {
            position.extend(q16(x).to_le_bytes());
        }
        let mut rotation = Vec::with_capacity(2 * self.rotation.len());
        for &x in &self.rotation {
            rotation.extend(((x * 32767.0).round() as i16).to_le_bytes());
        }
        let mut com = Vec::new();
        for &x in &self.com {
            com.extend(q16(x).to_le_bytes());
        }
        let mut zmp = Vec::new();
        for &x in &self.zmp {
            let v = if x.is_finite() { q16(x) } else { i16::MIN };
            zmp.extend(v.to_le_bytes());
        }
        let mut support = Vec::new();
        for points in &self.support {
            support.extend((points.len() as i16).to_le_bytes());
            for k in 0..MAX_SUPPORT {
                let p = points.get(k).copied().unwrap_or([0.0, 0.0]);
                support.extend(q16(p[0]).to_le_bytes());
                support.extend(q16(p[1]).to_le_bytes());
            }
        }
        let mut tau = Vec::new();
        for &x in &self.tau {
            tau.extend((x as f32).to_le_bytes());
        }
        let mut time = Vec::new();
        for &t in &self.time {
            time.extend(t.to_le_bytes());
        }
        let mut root = Vec::new();
        for &k in &self.root {
            root.extend((k as u16).to_le_bytes());
        }
        let mut arrows = Vec::with_capacity(4 * self.arrows.len());
        for &x in &self.arrows {
            arrows.extend(x.to_le_bytes());
        }
        // Arrow lengths: the robot's weight is drawn as half its size.
        let mass: f64 =
            model.root_inertia().mass + model.bodies().iter().map(|b| b.inertia.mass).sum::<f64>();
        let weight = mass * model.gravity().norm();
        let force_scale = if weight > 0.0 {
            0.5 * scene.size / weight
        } else {
            1e-3
        };

        let mut j = String::new();
        j.push('{');
        let _ = write!(j, "\"title\":{}", string(title));
        let _ = write!(j, ",\"rows\":{rows},\"frames\":{}", self.time.len());
        let _ = write!(j, ",\"posScale\":{scale:e}");
        let _ = write!(j, ",\"radius\":{},\"size\":{}", scene.radius, scene.size);
        let torque_source = match torques {
            Torques::None => "none",
            Torques::Given => "given",
            Torques::Rnea => "rnea",
        };
        let _ = write!(j, ",\"torques\":{},\"walk\":{walk}", string(torque_source));
        let _ = write!(j, ",\"maxSupport\":{MAX_SUPPORT}");
        let _ = write!(
            j,
            ",\"maxArrows\":{MAX_ARROWS},\"forceScale\":{force_scale:e}"
        );
        j.push_str(",\"roots\":[");
        for (k, r) in self.roots.iter().enumerate() {
            if k > 0 {
                j.push(',');
            }
            j.push_str(&string(r));
        }
        j.push(']');
        j.push_str(",\"links\":[");
        for (k, link) in scene.links.iter().enumerate() {
            if k > 0 {
                j.push(',');
            }
            let _ = write!(
                j,
                "{{\"name\":{},\"parent\":{},\"joint\":{}",
                string(&link.name),
                link.parent.map_or(-1, |p| p as i64),
                link.joint.map_or(-1, |p| p as i64)
            );
            j.push_str(",\"capsules\":[");
            for (c, cap) in link.capsules.iter().enumerate() {
                if c > 0 {
                    j.push(',');
                }
                let _ = write!(j, "[{},{}]", vec3(&cap.from), vec3(&cap.to));
            }
            j.push(']');
            if let Some(b) = &link.inertia_box {
                let axes: Vec<String> = (0..3).map(|c| vec3(&b.axes.column(c).into())).collect();
                let _ = write!(
                    j,
                    ",\"box\":{{\"center\":{},\"axes\":[{}],\"half\":{}}}",
                    vec3(&b.center),
                    axes.join(","),
                    vec3(&b.half_extents)
                );
            }
            if let Some((origin, axis)) = &link.joint_axis {
                let _ = write!(j, ",\"axis\":[{},{}]", vec3(origin), vec3(axis));
            }
            if !link.shapes.is_empty() {
                let _ = write!(j, ",\"shapesOnly\":{},\"shapes\":[", link.shapes_only);
                for (c, shape) in link.shapes.iter().enumerate() {
                    if c > 0 {
                        j.push(',');
                    }
                    let kind = match shape.kind {
                        ShapeKind::Box => "box",
                        ShapeKind::Cylinder => "cylinder",
                        ShapeKind::Sphere => "sphere",
                    };
                    let axes: Vec<String> =
                        (0..3).map(|c| vec3(&shape.axes.column(c).into())).collect();
                    let _ = write!(
                        j,
                        "{{\"kind\":\"{kind}\",\"center\":{},\"axes\":[{}],\"half\":{}",
                        vec3(&shape.center),
                        axes.join(","),
                        vec3(&shape.half)
                    );
                    if let Some(c) = shape.rgba {
                        let _ = write!(j, ",\"rgba\":[{},{},{},{}]", c[0], c[1], c[2], c[3]);
                    }
                    j.push('}');
                }
                j.push(']');
            }
            j.push('}');
        }
        j.push(']');
        j.push_str(",\"joints\":[");
        for (i, body) in model.bodies().iter().enumerate() {
            if i > 0 {
                j.push(',');
            }
            let effort = body.limits.effort.filter(|e| e.is_finite() && *e > 0.0);
            let _ = write!(
                j,
                "{{\"name\":{},\"effort\":{}}}",
                string(&body.joint_name),
                effort.map_or("null".to_string(), |e| e.to_string())
            );
        }
        j.push(']');
        for (name, bytes) in [
            ("time", &time),
            ("position", &position),
            ("rotation", &rotation),
            ("com", &com),
            ("zmp", &zmp),
            ("support", &support),
            ("tau", &tau),
            ("root", &root),
            ("arrows", &arrows),
        ] {
            let _ = write!(j, ",\"{name}\":\"{}\"", base64(bytes));
        }
        j.push('}');
        j
    }
}

/// `[x,y,z]` with 6 significant digits (µm for a robot of a metre).
fn vec3(v: &Vector3<f64>) -> String {
    let f = |x: f64| {
        let s = format!("{:.6}", x);
        let s = s.trim_end_matches('0').trim_end_matches('.');
        if s == "-0" || s.is_empty() {
            "0".to_string()
        } else {
            s.to_string()
        }
    };
    format!("[{},{},{}]", f(v.x), f(v.y), f(v.z))
}

/// A JSON string literal that is also safe inside a `<script>` element (`<` escaped).
fn string(s: &str) -> String {
    let mut out = String::with_capacity(s.len() + 2);
    out.push('"');
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '<' => out.push_str("\\u003c"),
            '>' => out.push_str("\\u003e"),
            '&' => out.push_str("\\u0026"),
            '\u{2028}' => out.push_str("\\u2028"),
            '\u{2029}' => out.push_str("\\u2029"),
            c if (c as u32) < 0x20 => {
                let _ = write!(out, "\\u{:04x}", c as u32);
            }
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// Text for HTML element content and attribute values.
fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Standard base64 with padding (RFC 4648 §4).
pub fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            chunk.get(1).copied().unwrap_or(0),
            chunk.get(2).copied().unwrap_or(0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ALPHABET[((n >> (18 - 6 * k)) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// The page: the template with the title, the style, the data and the player filled in.
fn assemble(title: &str, json: &str) -> String {
    PAGE_HTML
        .replace("{{TITLE}}", &html_escape(title))
        .replace("{{STYLE}}", PLAYER_CSS)
        .replace("{{DATA}}", json)
        .replace("{{SCRIPT}}", PLAYER_JS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_of_the_rfc_examples() {
        for (input, want) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(input.as_bytes()), want);
        }
    }

    #[test]
    fn sampling_takes_the_nearest_rows_once() {
        let time: Vec<f64> = (0..101).map(|k| k as f64 * 0.01).collect();
        let rows = sample(&time, 30.0);
        assert_eq!(rows.len(), 31);
        assert_eq!(&rows[..4], &[0, 3, 7, 10]);
        assert_eq!(*rows.last().unwrap(), 100);
        // Frames denser than the rows: every row once.
        assert_eq!(sample(&time, 1000.0), (0..101).collect::<Vec<_>>());
    }

    /// The page's base64 array `key` as f32.
    fn f32s(html: &str, key: &str) -> Vec<f32> {
        let start = html.find(&format!("\"{key}\":\"")).unwrap() + key.len() + 4;
        let b64 = &html[start..start + html[start..].find('"').unwrap()];
        let value = |c: u8| match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' => 62,
            _ => 63,
        };
        let mut bytes = Vec::new();
        for chunk in b64.as_bytes().chunks(4) {
            let pad = chunk.iter().filter(|&&c| c == b'=').count();
            let n = chunk.iter().fold(0u32, |n, &c| {
                (n << 6) | if c == b'=' { 0 } else { u32::from(value(c)) }
            });
            bytes.extend_from_slice(&[(n >> 16) as u8, (n >> 8) as u8, n as u8][..3 - pad]);
        }
        bytes
            .chunks(4)
            .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            .collect()
    }

    #[test]
    fn force_arrows_are_packed_per_frame() {
        let model = spatial::model::urdf::from_str(include_str!("../tests/shapes.urdf")).unwrap();
        let columns = vec!["q:pan".to_string(), "q:wrist".to_string()];
        let data = [0.0, 0.0, 0.5, 0.1, 1.0, 0.2];
        let time = [0.0, 1.0, 2.0];
        let table = Table {
            name: "t",
            csv_lines: false,
            time: Some(&time),
            root: None,
            columns: &columns,
            data: &data,
        };
        // One synthetic arrow on row 1 (a contact force of 10 N, up and forward), none else.
        let arrow = Arrow {
            origin: Vector3::new(0.4, 0.0, 0.15),
            force: Vector3::new(3.0, 0.0, 10.0),
        };
        let options = Options {
            fps: 1.0,
            arrows: Some(vec![vec![], vec![arrow], vec![]]),
            ..Options::default()
        };
        let page = build(&model, &table, None, &options).unwrap();
        assert_eq!(page.frames, 3);
        let arrows = f32s(&page.html, "arrows");
        let stride = 1 + 6 * MAX_ARROWS;
        assert_eq!(arrows.len(), 3 * stride);
        assert_eq!(
            (arrows[0], arrows[stride], arrows[2 * stride]),
            (0.0, 1.0, 0.0)
        );
        assert_eq!(
            &arrows[stride + 1..stride + 7],
            &[0.4, 0.0, 0.15, 3.0, 0.0, 10.0]
        );
        // The arrow scale: the robot's weight (3.2 kg · 9.81 m/s²) is half the robot's size.
        let mass = 2.0 + 1.0 + 0.2;
        let size = Scene::new(&model).size;
        let want = 0.5 * size / (mass * 9.81);
        let at = page.html.find("\"forceScale\":").unwrap() + 13;
        let got: f64 = page.html[at..at + page.html[at..].find(',').unwrap()]
            .parse()
            .unwrap();
        assert!((got - want).abs() < 1e-12 * want, "{got} vs {want}");
        // No arrows: an empty array, and the wrong number of rows is an error.
        let plain = build(&model, &table, None, &Options::default()).unwrap();
        assert!(plain.html.contains("\"arrows\":\"\""));
        let wrong = Options {
            arrows: Some(vec![vec![]]),
            ..Options::default()
        };
        assert_eq!(
            build(&model, &table, None, &wrong).unwrap_err().0,
            "arrows: 1 rows of arrows for the 3 rows of t"
        );
    }

    #[test]
    fn strings_cannot_close_the_script() {
        assert_eq!(
            string("a</script>\"\n"),
            "\"a\\u003c/script\\u003e\\\"\\u000a\""
        );
    }
}
