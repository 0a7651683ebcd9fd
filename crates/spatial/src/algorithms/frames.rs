//! Frame quantities: the placement, spatial velocity, spatial and classical acceleration and the
//! 6 × nv Jacobian of any link or frame ([`Location`]), in one of three [`ReferenceFrame`]s.
//!
//! [`frame_kinematics`] runs one forward pass (Featherstone 2008, Table 5.1 without gravity
//! and forces) and keeps, per body, the body-frame spatial velocity and acceleration:
//! ```text
//! v_i = X_up,i v_λ(i) + S_i q̇_i,      a_i = X_up,i a_λ(i) + S_i q̈_i + v_i × S_i q̇_i
//! ```
//! with `v_λ = a_λ = 0` at a fixed root; with a floating base, the root link's `v` and `a` are
//! the first six entries of q̇ and q̈ (`[ω; v]` in the base frame). A location L welded to body
//! b by `ᴸX_b` then has `v_L = ᴸX_b v_b` and `a_L = ᴸX_b a_b` in its own frame (LOCAL).
//!
//! Reference frames, for a location at world pose `(R, p)` (rows `[angular; linear]`;
//! Pinocchio orders `[linear; angular]`):
//! - [`ReferenceFrame::Local`]: coordinates of the location's own frame, linear part = the
//!   velocity of the point at its origin.
//! - [`ReferenceFrame::World`]: world coordinates, linear part = the velocity of the body point
//!   that is at the world origin (Featherstone's world spatial vector), `⁰X_L v_L`.
//! - [`ReferenceFrame::LocalWorldAligned`]: world-aligned axes at the location's origin,
//!   `[R ω_L; R v_L]`.
//!
//! The spatial acceleration is the time derivative of the spatial velocity in World; the
//! classical acceleration adds `ω × v` to the linear part in the same frame (so in Local and
//! LocalWorldAligned its linear part is `p̈`, the acceleration of the point at the origin).
//!
//! Jacobian columns: for the joint of each body j supporting L, `S_j` in world coordinates
//! (`[a; p_j × a]` revolute, `[0; a]` prismatic) is the World column; Local is `ᴸX_0 S_j`,
//! LocalWorldAligned `[a; a × (p − p_j)]` for a revolute joint. With a floating base the six
//! base columns are the base's unit motions `e_k` (base frame) carried to L.
use crate::algebra::{Motion, Pose, Transform};
use crate::data::Data;
use crate::model::{Location, Model};
use nalgebra::{DMatrix, Vector3};

/// The frame in which a frame quantity (velocity, acceleration, Jacobian) is expressed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ReferenceFrame {
    /// The location's own frame (Pinocchio's `LOCAL`).
    Local,
    /// The world frame, linear part at the world origin (Pinocchio's `WORLD`).
    World,
    /// World-aligned axes at the location's origin (Pinocchio's `LOCAL_WORLD_ALIGNED`).
    LocalWorldAligned,
}

#[track_caller]
fn check_nv(model: &Model, what: &str, len: usize) {
    assert!(
        len == model.nv(),
        "{what} has length {len}, the model has nv = {}",
        model.nv()
    );
}

fn motion_at(x: &[f64]) -> Motion {
    Motion::new(
        Vector3::new(x[0], x[1], x[2]),
        Vector3::new(x[3], x[4], x[5]),
    )
}

/// Forward kinematics to second order: body and frame poses (as
/// [`forward_kinematics`](crate::forward_kinematics)), and the body spatial velocities and
/// accelerations (body frames, no gravity) for `(q, q̇, q̈)`; `qdd = None` means q̈ = 0 (then
/// the accelerations are the velocity-product terms `J̇ q̇`). q has length nq, q̇ and q̈ nv.
pub fn frame_kinematics(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: Option<&[f64]>,
) {
    data.check(model, "frame_kinematics");
    crate::forward_kinematics(model, data, q);
    check_nv(model, "qd", qd.len());
    if let Some(a) = qdd {
        check_nv(model, "qdd", a.len());
    }
    velocities_from_transforms(model, data, qd, qdd);
}

/// The velocity/acceleration pass over the transforms already in `data.x_up`.
pub(crate) fn velocities_from_transforms(
    model: &Model,
    data: &mut Data,
    qd: &[f64],
    qdd: Option<&[f64]>,
) {
    let fk = &mut data.contact.frames;
    if model.is_floating() {
        fk.base_v = motion_at(&qd[0..6]);
        fk.base_a = qdd.map_or(Motion::ZERO, |a| motion_at(&a[0..6]));
    } else {
        fk.base_v = Motion::ZERO;
        fk.base_a = Motion::ZERO;
    }
    for (i, body) in model.bodies().iter().enumerate() {
        let k = model.v_index(i);
        let (qd_i, qdd_i) = (qd[k], qdd.map_or(0.0, |a| a[k]));
        let x = &data.x_up[i];
        let (vp, ap) = match model.parent(i) {
            Some(p) => (fk.v[p], fk.a[p]),
            None => (fk.base_v, fk.base_a),
        };
        let v = x.apply_motion(&vp) + body.joint.motion(qd_i);
        let a = x.apply_motion(&ap) + body.joint.motion(qdd_i) + body.joint.cross_motion(&v, qd_i);
        fk.v[i] = v;
        fk.a[i] = a;
    }
}

/// The body a location moves with (`None`: the root link) and `ᴸX_b`, from that body's frame
/// to the location's frame.
pub(crate) fn attachment(model: &Model, location: Location) -> (Option<usize>, Transform) {
    match location {
        Location::Root => (None, Transform::IDENTITY),
        Location::Body(i) => (Some(i), model.bodies()[i].link_offset),
        Location::Frame(k) => {
            let f = &model.frames()[k];
            (f.body, f.placement)
        }
    }
}

/// World pose of a body's frame (`None`: the root link, i.e. the base pose).
#[inline]
pub(crate) fn body_world_pose(data: &Data, body: Option<usize>) -> Pose {
    match body {
        Some(b) => data.body_pose[b],
        None => data.base_pose(),
    }
}

/// Expresses a LOCAL motion of a location at world pose `pose` in `reference`.
#[inline]
fn express(m: &Motion, pose: &Pose, reference: ReferenceFrame) -> Motion {
    match reference {
        ReferenceFrame::Local => *m,
        ReferenceFrame::LocalWorldAligned => {
            Motion::new(pose.rotation * m.angular, pose.rotation * m.linear)
        }
        ReferenceFrame::World => pose.to_transform().inverse_apply_motion(m),
    }
}

fn local_motion(model: &Model, data: &Data, location: Location, acceleration: bool) -> Motion {
    let (body, x) = attachment(model, location);
    let fk = &data.contact.frames;
    let m = match (body, acceleration) {
        (Some(b), false) => fk.v[b],
        (Some(b), true) => fk.a[b],
        (None, false) => fk.base_v,
        (None, true) => fk.base_a,
    };
    x.apply_motion(&m)
}

/// The spatial velocity of a location after [`frame_kinematics`], in `reference`.
pub fn frame_velocity(
    model: &Model,
    data: &Data,
    location: Location,
    reference: ReferenceFrame,
) -> Motion {
    data.check(model, "frame_velocity");
    let v = local_motion(model, data, location, false);
    express(&v, &crate::pose_of(model, data, location), reference)
}

/// The spatial acceleration of a location after [`frame_kinematics`], in `reference` (the
/// derivative of the World spatial velocity, expressed there).
pub fn frame_acceleration(
    model: &Model,
    data: &Data,
    location: Location,
    reference: ReferenceFrame,
) -> Motion {
    data.check(model, "frame_acceleration");
    let a = local_motion(model, data, location, true);
    express(&a, &crate::pose_of(model, data, location), reference)
}

/// The classical acceleration of a location after [`frame_kinematics`]: the spatial
/// acceleration with `ω × v` added to its linear part, both in `reference`. In Local and
/// LocalWorldAligned the linear part is the acceleration `p̈` of the location's origin; in World
/// that of the body point at the world origin.
pub fn frame_classical_acceleration(
    model: &Model,
    data: &Data,
    location: Location,
    reference: ReferenceFrame,
) -> Motion {
    data.check(model, "frame_classical_acceleration");
    let pose = crate::pose_of(model, data, location);
    let v = express(
        &local_motion(model, data, location, false),
        &pose,
        reference,
    );
    let mut a = express(&local_motion(model, data, location, true), &pose, reference);
    a.linear += v.angular.cross(&v.linear);
    a
}

/// Calls `put(column, J_column)` for every non-zero column of a location's Jacobian in
/// `reference`: the joints supporting `body` (welded to it by `ᴸX_b = x_lb`) and, with a
/// floating base, the six base columns. Poses must be current (forward kinematics).
#[inline]
pub(crate) fn jacobian_columns(
    model: &Model,
    data: &Data,
    body: Option<usize>,
    x_lb: &Transform,
    reference: ReferenceFrame,
    mut put: impl FnMut(usize, &Motion),
) {
    let pose = body_world_pose(data, body).compose(&x_lb.to_pose());
    let to_local = pose.to_transform(); // world → location frame
    let map = |s_world: &Motion| -> Motion {
        match reference {
            ReferenceFrame::World => *s_world,
            ReferenceFrame::Local => to_local.apply_motion(s_world),
            ReferenceFrame::LocalWorldAligned => Motion::new(
                s_world.angular,
                s_world.linear + s_world.angular.cross(&pose.translation),
            ),
        }
    };
    let mut j = body;
    while let Some(b) = j {
        let s = model.bodies()[b].joint.subspace_at(&data.body_pose[b]);
        put(model.v_index(b), &map(&s));
        j = model.parent(b);
    }
    if model.is_floating() {
        // Base column k: the unit base motion e_k (base frame) in world coordinates.
        let base = data.base_pose().to_transform();
        for k in 0..6 {
            let mut e = [0.0; 6];
            e[k] = 1.0;
            put(k, &map(&base.inverse_apply_motion(&motion_at(&e))));
        }
    }
}

/// The 6 × nv Jacobian of a location after [`forward_kinematics`](crate::forward_kinematics)
/// (or [`frame_kinematics`]): `v_L = J q̇` in `reference`, rows `[angular; linear]`. Writes all
/// of `out` (6 × nv).
pub fn jacobian(
    model: &Model,
    data: &Data,
    location: Location,
    reference: ReferenceFrame,
    out: &mut DMatrix<f64>,
) {
    data.check(model, "jacobian");
    let nv = model.nv();
    assert!(
        out.nrows() == 6 && out.ncols() == nv,
        "out must be 6 × nv (6 × {nv})"
    );
    let (body, x) = attachment(model, location);
    out.fill(0.0);
    let storage = out.as_mut_slice(); // column-major: column c at c * 6
    jacobian_columns(model, data, body, &x, reference, |c, m| {
        let col = &mut storage[c * 6..c * 6 + 6];
        col[..3].copy_from_slice(m.angular.as_slice());
        col[3..].copy_from_slice(m.linear.as_slice());
    });
}

/// The LOCAL drift of a location, `J̇ q̇` in its own frame, from the accelerations of a
/// [`frame_kinematics`] pass with q̈ = 0: the spatial acceleration (6D), or the classical
/// linear acceleration `a + ω × v` (3D).
pub(crate) fn local_drift(
    data: &Data,
    body: Option<usize>,
    x_lb: &Transform,
) -> (Motion, Vector3<f64>) {
    let fk = &data.contact.frames;
    let (v, a) = match body {
        Some(b) => (fk.v[b], fk.a[b]),
        None => (fk.base_v, fk.base_a),
    };
    let (v, a) = (x_lb.apply_motion(&v), x_lb.apply_motion(&a));
    (a, a.linear + v.angular.cross(&v.linear))
}

/// Allocating convenience form of [`jacobian`] (after forward kinematics).
pub fn jacobian_matrix(
    model: &Model,
    data: &Data,
    location: Location,
    reference: ReferenceFrame,
) -> DMatrix<f64> {
    let mut j = DMatrix::zeros(6, model.nv());
    jacobian(model, data, location, reference, &mut j);
    j
}
