//! Centroidal dynamics (Orin & Goswami 2008; Orin, Goswami & Lee 2013): the momentum of the
//! whole robot about its centre of mass, the centroidal momentum matrix and its rate.
//!
//! Frames: every quantity here is in **world-aligned coordinates about the centre of mass G**
//! (the world frame is the root frame for a fixed base). A spatial momentum or its rate is a
//! force-like 6-vector `[angular; linear]` (kg·m²/s, kg·m/s; the rate in N·m, N).
//!
//! With `⁰Xᵢ` the motion transform of body i's frame to the world, `Iᵢ⁰ = ⁰Xᵢ* Iᵢ ⁱX₀` its
//! inertia in world coordinates (about the world origin O), `vᵢ⁰` its spatial velocity and `aᵢ⁰`
//! its spatial acceleration (both world coordinates, `a = dv/dt` of the world-coordinate
//! velocity, no gravity), and `Sⱼ⁰` joint j's subspace in world coordinates:
//!
//! ```text
//! v₀ = 0 (fixed base)   or   ⁰X_b q̇[0..6]          a₀ = 0   or   ⁰X_b q̈[0..6]
//! for i = 1..n:   vᵢ = v_λ(i) + Sᵢ⁰ q̇ᵢ
//!                 aᵢ = a_λ(i) + Sᵢ⁰ q̈ᵢ + vᵢ × Sᵢ⁰ q̇ᵢ          (dSᵢ⁰/dt = vᵢ × Sᵢ⁰)
//! h_O  = Σ Iᵢ⁰ vᵢ                                           (momentum about O)
//! ḣ_O  = Σ Iᵢ⁰ aᵢ + vᵢ ×* Iᵢ⁰ vᵢ                            (the RNEA's body forces, g = 0)
//! c    = Σ hᵢ / Σ mᵢ (root link included: `center_of_mass`)
//! h_G  = [h_O,ang − c × h_O,lin;  h_O,lin]
//! ḣ_G  = [ḣ_O,ang − c × ḣ_O,lin;  ḣ_O,lin]                  (ċ × m ċ = 0)
//! ```
//! The sums run over the moving bodies, and with a floating base also over the base link (whose
//! "joint" is `S = ⁰X_b`, q̇[0..6] = `[ω; v]` in the base frame). The fixed root link of a
//! fixed-base model does not move: it adds no momentum, but its mass counts in c and m.
//!
//! The centroidal momentum matrix `A_G` (6 × nv, `h_G = A_G q̇`) from the composite inertias in
//! world coordinates, `I^c_i = Iᵢ⁰ + Σ_{children k} I^c_k` (no transforms: all in one frame):
//!
//! ```text
//! column j of A_G = shift_G(I^c_j Sⱼ⁰),   shift_G([n; f]) = [n − c × f; f]
//! (floating base: columns 0..6 = shift_G(I^c_total ⁰X_b e_k), k = 0..6)
//! ```
//! and its rate `ḣ_G = A_G q̈ + Ȧ_G q̇` is computed by the recursion above, not from Ȧ_G.
//! The centre of mass velocity is `ċ = h_G,lin / m`.
//!
//! Pinocchio (`ccrba`, `computeCentroidalMomentum`, `computeCentroidalMomentumTimeVariation`)
//! orders the 6-vectors `[linear; angular]`, and with a fixed base leaves the root link's mass
//! out of c; with a floating base the two agree after swapping the halves.
use super::kinematics::forward_kinematics;
use super::multiversion;
use crate::algebra::{Force, Motion, Pose};
use crate::data::Data;
use crate::model::Model;
use nalgebra::{DMatrix, Vector3};

impl Data {
    /// The centroidal momentum matrix `A_G` (6 × nv, rows `[angular; linear]`, world-aligned
    /// about the centre of mass) of the last [`ccrba`].
    pub fn centroidal_momentum_matrix(&self) -> &DMatrix<f64> {
        &self.centroidal.matrix
    }

    /// The centroidal momentum `h_G = [k_G; p]` (world-aligned, about the centre of mass;
    /// kg·m²/s, kg·m/s) of the last [`centroidal_momentum`] or [`centroidal_momentum_rate`].
    pub fn centroidal_momentum(&self) -> Force {
        self.centroidal.momentum
    }

    /// Its rate `ḣ_G` (N·m, N) of the last [`centroidal_momentum_rate`].
    pub fn centroidal_momentum_rate(&self) -> Force {
        self.centroidal.rate
    }

    /// The centre of mass c (world, m) of the last centroidal call.
    pub fn centroidal_com(&self) -> Vector3<f64> {
        self.centroidal.com
    }

    /// The centre of mass velocity `ċ = p / m` (world, m/s) of the last
    /// [`centroidal_momentum`] or [`centroidal_momentum_rate`].
    pub fn com_velocity(&self) -> Vector3<f64> {
        self.centroidal.com_velocity
    }
}

#[inline(always)]
#[track_caller]
fn check_sizes(model: &Model, q: &[f64], v: &[Option<(&str, &[f64])>]) {
    assert!(
        q.len() == model.nq(),
        "q has length {}, the model has nq = {}",
        q.len(),
        model.nq()
    );
    for (what, x) in v.iter().flatten() {
        assert!(
            x.len() == model.nv(),
            "{what} has length {}, the model has nv = {}",
            x.len(),
            model.nv()
        );
    }
}

/// `shift_G([n; f]) = [n − c × f; f]`: a force-like vector about the world origin moved to c.
#[inline(always)]
fn shift(f: &Force, c: &Vector3<f64>) -> Force {
    Force::new(f.angular - c.cross(&f.linear), f.linear)
}

/// The motion `x` of a frame at `pose` (frame coordinates) in world coordinates:
/// `[R ω; R v + p × R ω]`.
#[inline(always)]
fn to_world(pose: &Pose, x: &Motion) -> Motion {
    let w = pose.rotation * x.angular;
    Motion::new(w, pose.rotation * x.linear + pose.translation.cross(&w))
}

/// The base's 6-vector `q̇[0..6]` (or q̈) as a motion in base coordinates.
#[inline(always)]
fn base_motion(x: &[f64]) -> Motion {
    Motion::new(
        Vector3::new(x[0], x[1], x[2]),
        Vector3::new(x[3], x[4], x[5]),
    )
}

multiversion! {
    /// Forward kinematics, then the world inertias and subspaces, the centre of mass and, with
    /// `qd` (and `qdd`), the velocities, momentum (and accelerations, rate).
    fn centroidal_pass(
        model: &Model,
        data: &mut Data,
        q: &[f64],
        qd: Option<&[f64]>,
        qdd: Option<&[f64]>,
    ) {
        forward_kinematics(model, data, q);
        let floating = model.is_floating();
        let base = data.base_pose();
        let root = model.root_inertia().transform_to_parent(&base.to_transform());
        let (v0, a0) = if floating {
            (
                qd.map_or(Motion::ZERO, |v| to_world(&base, &base_motion(v))),
                qdd.map_or(Motion::ZERO, |a| to_world(&base, &base_motion(a))),
            )
        } else {
            (Motion::ZERO, Motion::ZERO)
        };
        let mut mass = root.mass;
        let mut first_moment = root.first_moment;
        let mut h = root.mul_motion(&v0);
        let mut hdot = root.mul_motion(&a0) + v0.cross_force(&h);
        let w = &mut data.centroidal;
        for (i, body) in model.bodies().iter().enumerate() {
            let pose = &data.body_pose[i];
            let inertia = body.inertia.transform_to_parent(&pose.to_transform());
            let s = body.joint.subspace_at(pose);
            w.inertia[i] = inertia;
            w.subspace[i] = s;
            mass += inertia.mass;
            first_moment += inertia.first_moment;
            if let Some(qd) = qd {
                let k = model.v_index(i);
                let (vp, ap) = match model.parent(i) {
                    Some(p) => (w.velocity[p], w.acceleration[p]),
                    None => (v0, a0),
                };
                let v = vp + s * qd[k];
                let momentum = inertia.mul_motion(&v);
                h += momentum;
                w.velocity[i] = v;
                if let Some(qdd) = qdd {
                    let a = ap + s * qdd[k] + v.cross_motion(&(s * qd[k]));
                    hdot += inertia.mul_motion(&a) + v.cross_force(&momentum);
                    w.acceleration[i] = a;
                }
            }
        }
        let c = if mass > 0.0 {
            first_moment / mass
        } else {
            Vector3::zeros()
        };
        w.com = c;
        if qd.is_some() {
            w.momentum = shift(&h, &c);
            w.com_velocity = if mass > 0.0 {
                h.linear / mass
            } else {
                Vector3::zeros()
            };
        }
        if qdd.is_some() {
            w.rate = shift(&hdot, &c);
        }
    }
}

/// The centroidal momentum `h_G` (see the module doc) for `(q, q̇)`; also sets
/// [`Data::com_velocity`] and [`Data::centroidal_com`]. Writes the body poses.
pub fn centroidal_momentum(model: &Model, data: &mut Data, q: &[f64], qd: &[f64]) -> Force {
    data.check(model, "centroidal_momentum");
    check_sizes(model, q, &[Some(("qd", qd))]);
    centroidal_pass(model, data, q, Some(qd), None);
    data.centroidal.momentum
}

/// The centroidal momentum rate `ḣ_G = A_G q̈ + Ȧ_G q̇` (N·m, N; world-aligned about the centre
/// of mass, gravity not included) for `(q, q̇, q̈)`; also sets [`Data::centroidal_momentum`],
/// [`Data::com_velocity`] and [`Data::centroidal_com`].
///
/// Newton–Euler for the whole robot: `ḣ_G = Σ external wrenches about G + [0; m g]`; for a
/// fixed base the external wrench is the one the support exerts on the root
/// ([`support_wrench`](super::zmp::support_wrench), moved to G).
pub fn centroidal_momentum_rate(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> Force {
    data.check(model, "centroidal_momentum_rate");
    check_sizes(model, q, &[Some(("qd", qd)), Some(("qdd", qdd))]);
    centroidal_pass(model, data, q, Some(qd), Some(qdd));
    data.centroidal.rate
}

multiversion! {
    /// `A_G` from the world inertias and subspaces of [`centroidal_pass`].
    fn centroidal_matrix(model: &Model, data: &mut Data) {
        let base = data.base_pose();
        let mut total = model.root_inertia().transform_to_parent(&base.to_transform());
        let w = &mut data.centroidal;
        let c = w.com;
        for i in (0..model.bodies().len()).rev() {
            let composite = w.inertia[i];
            let column = shift(&composite.mul_motion(&w.subspace[i]), &c);
            let k = model.v_index(i);
            for (r, x) in column.angular.iter().chain(column.linear.iter()).enumerate() {
                w.matrix[(r, k)] = *x;
            }
            match model.parent(i) {
                Some(p) => w.inertia[p] += composite,
                None => total += composite,
            }
        }
        if model.is_floating() {
            for k in 0..6 {
                let mut e = [0.0; 6];
                e[k] = 1.0;
                let column = shift(&total.mul_motion(&to_world(&base, &base_motion(&e))), &c);
                for (r, x) in column.angular.iter().chain(column.linear.iter()).enumerate() {
                    w.matrix[(r, k)] = *x;
                }
            }
        }
    }
}

/// The centroidal momentum matrix `A_G(q)` (6 × nv, `h_G = A_G q̇`, rows `[angular; linear]`,
/// world-aligned about the centre of mass), Pinocchio's `ccrba`, into
/// [`Data::centroidal_momentum_matrix`]; also sets [`Data::centroidal_com`]. Writes the body
/// poses.
pub fn ccrba<'d>(model: &Model, data: &'d mut Data, q: &[f64]) -> &'d DMatrix<f64> {
    data.check(model, "ccrba");
    check_sizes(model, q, &[]);
    centroidal_pass(model, data, q, None, None);
    centroidal_matrix(model, data);
    &data.centroidal.matrix
}

/// Allocating convenience form of [`ccrba`].
pub fn centroidal_momentum_matrix(model: &Model, q: &[f64]) -> DMatrix<f64> {
    let mut data = Data::new(model);
    ccrba(model, &mut data, q).clone()
}
