//! The configuration space: q (nq coordinates) and its tangent vectors q̇, q̈, δq (nv).
//!
//! For a fixed base, q holds the joint coordinates and nq = nv = n. A floating base puts a
//! free-flyer in front of them:
//!
//! ```text
//! q = [x, y, z, qx, qy, qz, qw, q_1 … q_n]      nq = 7 + n
//! v = [ωx, ωy, ωz, vx, vy, vz, q̇_1 … q̇_n]       nv = 6 + n
//! ```
//!
//! `(x, y, z)` is the base (root link) origin in world coordinates and `(qx, qy, qz, qw)` the unit
//! quaternion of the base orientation R (base → world: `p_world = R p_base + (x, y, z)`), in the
//! order of URDF, ROS and Pinocchio. `[ω; v]` is the base's spatial velocity in the base frame
//! (ω its angular velocity, v the velocity of its origin, both in base coordinates), the
//! project's `[angular; linear]` order; **Pinocchio orders the same vector `[v; ω]`**. The
//! acceleration q̈ uses the same coordinates (the base's spatial acceleration in the base frame,
//! the time derivative of `[ω; v]`), and the first six entries of τ are the wrench `[n; f]` on
//! the base in the base frame (moment about its origin).
//!
//! A quaternion must have unit norm within [`QUATERNION_TOLERANCE`]; within it, the normalised
//! quaternion is used (no algorithm renormalises a quaternion beyond it: see
//! [`Model::check_configuration`]).
//!
//! `integrate(q, v, dt)` moves the base along the exact SE(3) exponential of the body twist
//! `dt·[ω; v]` (`M' = M · exp(dt [ω; v])`, as Pinocchio's `integrate`), the joints by `q + dt q̇`;
//! `difference(q0, q1)` is its inverse: `log(M0⁻¹ M1)` for the base, `q1 − q0` for the joints, so
//! `difference(q, integrate(q, v, 1)) = v` (for rotations below π).
use super::{Model, ModelError};
use crate::algebra::Pose;
use alloc::format;
use alloc::vec::Vec;
#[allow(unused_imports)] // sqrt/sin/cos/atan2 without std
use nalgebra::{ComplexField, Matrix3, RealField, Vector3};

/// The largest accepted deviation `|‖(qx, qy, qz, qw)‖ − 1|` of a base quaternion.
pub const QUATERNION_TOLERANCE: f64 = 1e-6;

/// The rotation matrix of the unit quaternion `(x, y, z, w)` (normalised first).
pub fn quaternion_to_rotation(x: f64, y: f64, z: f64, w: f64) -> Matrix3<f64> {
    let s = 1.0 / (x * x + y * y + z * z + w * w).sqrt();
    let (x, y, z, w) = (x * s, y * s, z * s, w * s);
    let (xx, yy, zz) = (x * x, y * y, z * z);
    let (xy, xz, yz) = (x * y, x * z, y * z);
    let (wx, wy, wz) = (w * x, w * y, w * z);
    Matrix3::new(
        1.0 - 2.0 * (yy + zz),
        2.0 * (xy - wz),
        2.0 * (xz + wy),
        2.0 * (xy + wz),
        1.0 - 2.0 * (xx + zz),
        2.0 * (yz - wx),
        2.0 * (xz - wy),
        2.0 * (yz + wx),
        1.0 - 2.0 * (xx + yy),
    )
}

/// The unit quaternion `[x, y, z, w]` (w ≥ 0) of a rotation matrix (Shepperd's method).
pub fn rotation_to_quaternion(r: &Matrix3<f64>) -> [f64; 4] {
    let t = r.m11 + r.m22 + r.m33;
    let q = if t > 0.0 {
        let s = 0.5 / (t + 1.0).sqrt();
        [
            (r.m32 - r.m23) * s,
            (r.m13 - r.m31) * s,
            (r.m21 - r.m12) * s,
            0.25 / s,
        ]
    } else if r.m11 > r.m22 && r.m11 > r.m33 {
        let s = 2.0 * (1.0 + r.m11 - r.m22 - r.m33).sqrt();
        [
            0.25 * s,
            (r.m12 + r.m21) / s,
            (r.m13 + r.m31) / s,
            (r.m32 - r.m23) / s,
        ]
    } else if r.m22 > r.m33 {
        let s = 2.0 * (1.0 + r.m22 - r.m11 - r.m33).sqrt();
        [
            (r.m12 + r.m21) / s,
            0.25 * s,
            (r.m23 + r.m32) / s,
            (r.m13 - r.m31) / s,
        ]
    } else {
        let s = 2.0 * (1.0 + r.m33 - r.m11 - r.m22).sqrt();
        [
            (r.m13 + r.m31) / s,
            (r.m23 + r.m32) / s,
            0.25 * s,
            (r.m21 - r.m12) / s,
        ]
    };
    let n = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
    let sign = if q[3] < 0.0 { -1.0 / n } else { 1.0 / n };
    [q[0] * sign, q[1] * sign, q[2] * sign, q[3] * sign]
}

fn quaternion_mul(a: &[f64; 4], b: &[f64; 4]) -> [f64; 4] {
    let [ax, ay, az, aw] = *a;
    let [bx, by, bz, bw] = *b;
    [
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
        aw * bw - ax * bx - ay * by - az * bz,
    ]
}

fn normalized(q: [f64; 4]) -> [f64; 4] {
    let n = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
    [q[0] / n, q[1] / n, q[2] / n, q[3] / n]
}

fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    crate::algebra::skew(v)
}

/// `exp` of the body twist `[ω; v]` on SE(3): the relative pose `(R, t)` with
/// `R = exp([ω]×)` as a quaternion and `t = V v`, `V = 1 + (1 − cos θ)/θ² [ω]× + (θ − sin θ)/θ³ [ω]×²`.
fn exp6(w: &Vector3<f64>, v: &Vector3<f64>) -> ([f64; 4], Vector3<f64>) {
    let theta2 = w.norm_squared();
    let theta = theta2.sqrt();
    let (a, b, half_sin, half_cos) = if theta < 1e-4 {
        // Taylor series to well below rounding at θ < 1e-4.
        (
            0.5 - theta2 / 24.0 + theta2 * theta2 / 720.0,
            1.0 / 6.0 - theta2 / 120.0 + theta2 * theta2 / 5040.0,
            0.5 - theta2 / 48.0,
            1.0 - theta2 / 8.0 + theta2 * theta2 / 384.0,
        )
    } else {
        let (s, c) = theta.sin_cos();
        let (hs, hc) = (0.5 * theta).sin_cos();
        (
            (1.0 - c) / theta2,
            (theta - s) / (theta2 * theta),
            hs / theta,
            hc,
        )
    };
    let k = skew(w);
    let t = v + k * v * a + k * (k * v) * b;
    (
        [w.x * half_sin, w.y * half_sin, w.z * half_sin, half_cos],
        t,
    )
}

/// `log` on SE(3) of the relative pose with rotation quaternion `rel` and translation `t`:
/// the body twist `[ω; v]` with `exp6(ω, v) = (rel, t)`.
fn log6(rel: &[f64; 4], t: &Vector3<f64>) -> (Vector3<f64>, Vector3<f64>) {
    let mut q = *rel;
    if q[3] < 0.0 {
        q = [-q[0], -q[1], -q[2], -q[3]];
    }
    let xyz = Vector3::new(q[0], q[1], q[2]);
    let s = xyz.norm();
    let theta = 2.0 * s.atan2(q[3]);
    let w = if s < 1e-12 {
        xyz * (2.0 / q[3])
    } else {
        xyz * (theta / s)
    };
    let theta2 = theta * theta;
    // V⁻¹ = 1 − ½[ω]× + c [ω]×², c = (1 − θ sin θ / (2 (1 − cos θ))) / θ².
    let c = if theta < 1e-4 {
        1.0 / 12.0 + theta2 / 720.0
    } else {
        let (sn, cs) = theta.sin_cos();
        (1.0 - theta * sn / (2.0 * (1.0 - cs))) / theta2
    };
    let k = skew(&w);
    let v = t - k * t * 0.5 + k * (k * t) * c;
    (w, v)
}

impl Model {
    /// The neutral configuration: every joint at 0, the base (if it floats) at the world origin
    /// with the identity orientation (`qw = 1`). Length nq.
    pub fn neutral(&self) -> Vec<f64> {
        let mut q = alloc::vec![0.0; self.nq()];
        if self.is_floating() {
            q[6] = 1.0;
        }
        q
    }

    /// Checks a configuration: length nq, finite, and a base quaternion of unit norm within
    /// [`QUATERNION_TOLERANCE`]. The message names the coordinate.
    pub fn check_configuration(&self, q: &[f64]) -> Result<(), ModelError> {
        if q.len() != self.nq() {
            return Err(ModelError::Other(format!(
                "q has length {}, the model has nq = {}",
                q.len(),
                self.nq()
            )));
        }
        let names = self.configuration_names();
        if let Some(k) = q.iter().position(|x| !x.is_finite()) {
            return Err(ModelError::NotFinite {
                element: names[k].clone(),
                what: "the coordinate".into(),
            });
        }
        if let Some(fj) = &self.floating {
            let norm = q[3..7].iter().map(|x| x * x).sum::<f64>().sqrt();
            if (norm - 1.0).abs() > QUATERNION_TOLERANCE {
                return Err(ModelError::Other(format!(
                    "joint \"{fj}\": the quaternion (qx, qy, qz, qw) = ({}, {}, {}, {}) has norm \
                     {norm}, not 1 (within {QUATERNION_TOLERANCE:e}); normalise it",
                    q[3], q[4], q[5], q[6]
                )));
            }
        }
        Ok(())
    }

    /// The world pose of the base for configuration `q` (the identity for a fixed base).
    /// Panics on a wrong length or a quaternion that fails [`Model::check_configuration`].
    #[track_caller]
    pub fn base_pose(&self, q: &[f64]) -> Pose {
        if !self.is_floating() {
            return Pose::IDENTITY;
        }
        assert!(
            q.len() >= 7,
            "q has length {}, the model has nq = {}",
            q.len(),
            self.nq()
        );
        let norm2 = q[3] * q[3] + q[4] * q[4] + q[5] * q[5] + q[6] * q[6];
        let within = (norm2.sqrt() - 1.0).abs() <= QUATERNION_TOLERANCE; // false for NaN
        if !within {
            bad_quaternion(self, q);
        }
        Pose::new(
            quaternion_to_rotation(q[3], q[4], q[5], q[6]),
            Vector3::new(q[0], q[1], q[2]),
        )
    }

    /// `q ⊕ dt·v` into `out` (length nq): the base by the SE(3) exponential of `dt [ω; v]`
    /// (its quaternion renormalised), the joints by `q + dt q̇`.
    #[track_caller]
    pub fn integrate_into(&self, q: &[f64], v: &[f64], dt: f64, out: &mut [f64]) {
        assert!(
            q.len() == self.nq() && out.len() == self.nq() && v.len() == self.nv(),
            "integrate: q and out need length nq = {}, v length nv = {}",
            self.nq(),
            self.nv()
        );
        let (bq, bv) = (self.base_nq(), self.base_nv());
        if self.is_floating() {
            let pose = self.base_pose(q);
            let w = Vector3::new(v[0], v[1], v[2]) * dt;
            let lin = Vector3::new(v[3], v[4], v[5]) * dt;
            let (dq, t) = exp6(&w, &lin);
            let p = pose.translation + pose.rotation * t;
            let quat = normalized(quaternion_mul(&normalized([q[3], q[4], q[5], q[6]]), &dq));
            out[..3].copy_from_slice(p.as_slice());
            out[3..7].copy_from_slice(&quat);
        }
        for ((o, qi), vi) in out[bq..].iter_mut().zip(&q[bq..]).zip(&v[bv..]) {
            *o = qi + dt * vi;
        }
    }

    /// Allocating form of [`Model::integrate_into`].
    pub fn integrate(&self, q: &[f64], v: &[f64], dt: f64) -> Vec<f64> {
        let mut out = alloc::vec![0.0; self.nq()];
        self.integrate_into(q, v, dt, &mut out);
        out
    }

    /// The tangent vector (length nv) that takes `q0` to `q1` in unit time:
    /// `integrate(q0, difference(q0, q1), 1) = q1`. The base part is `log(M0⁻¹ M1)` (body twist
    /// in the frame of q0's base), the joints `q1 − q0`.
    #[track_caller]
    pub fn difference_into(&self, q0: &[f64], q1: &[f64], out: &mut [f64]) {
        assert!(
            q0.len() == self.nq() && q1.len() == self.nq() && out.len() == self.nv(),
            "difference: q0 and q1 need length nq = {}, out length nv = {}",
            self.nq(),
            self.nv()
        );
        let (bq, bv) = (self.base_nq(), self.base_nv());
        if self.is_floating() {
            let (m0, m1) = (self.base_pose(q0), self.base_pose(q1));
            let a = normalized([q0[3], q0[4], q0[5], q0[6]]);
            let b = normalized([q1[3], q1[4], q1[5], q1[6]]);
            let rel = quaternion_mul(&[-a[0], -a[1], -a[2], a[3]], &b);
            let t = m0.rotation.tr_mul(&(m1.translation - m0.translation));
            let (w, v) = log6(&rel, &t);
            out[..3].copy_from_slice(w.as_slice());
            out[3..6].copy_from_slice(v.as_slice());
        }
        for ((o, a), b) in out[bv..].iter_mut().zip(&q0[bq..]).zip(&q1[bq..]) {
            *o = b - a;
        }
    }

    /// Allocating form of [`Model::difference_into`].
    pub fn difference(&self, q0: &[f64], q1: &[f64]) -> Vec<f64> {
        let mut out = alloc::vec![0.0; self.nv()];
        self.difference_into(q0, q1, &mut out);
        out
    }

    /// Scales the base quaternion of `q` to unit norm (the only change; a fixed base: none).
    /// For configurations that drift, e.g. after integrating by other means.
    pub fn normalize(&self, q: &mut [f64]) {
        if self.is_floating() && q.len() >= 7 {
            let n = normalized([q[3], q[4], q[5], q[6]]);
            q[3..7].copy_from_slice(&n);
        }
    }
}

#[cold]
#[inline(never)]
#[track_caller]
fn bad_quaternion(model: &Model, q: &[f64]) -> ! {
    match model.check_configuration(q) {
        Err(e) => panic!("{e}"),
        Ok(()) => unreachable!(),
    }
}
