//! One-degree-of-freedom joints: revolute about, or prismatic along, a unit axis.
use crate::algebra::{Force, Motion, Pose, Transform};
#[allow(unused_imports)] // the traits give sin/cos/atan2 without std
use nalgebra::{ComplexField, Matrix3, RealField, Vector3};

/// The type of a joint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis by q (rad); torque in N·m.
    Revolute,
    /// Translation along the axis by q (m); force in N.
    Prismatic,
}

/// Which coordinate axis the joint axis is, when it is one (a fast path), with its sign.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum AxisKind {
    X,
    Y,
    Z,
    General,
}

/// A 1-DoF joint. Its axis `u` is a unit vector in the joint (child body) frame, and its motion
/// subspace is `S = [u; 0]` (revolute) or `S = [0; u]` (prismatic), constant in that frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Joint {
    kind: JointKind,
    axis: Vector3<f64>,
    axis_kind: AxisKind,
    /// ±1: the sign of the axis when it is ±x, ±y or ±z.
    sign: f64,
}

impl Joint {
    /// A revolute joint about `axis` (normalised; `None` if it is zero or not finite).
    pub fn revolute(axis: Vector3<f64>) -> Option<Joint> {
        Self::with_kind(JointKind::Revolute, axis)
    }

    /// A prismatic joint along `axis` (normalised; `None` if it is zero or not finite).
    pub fn prismatic(axis: Vector3<f64>) -> Option<Joint> {
        Self::with_kind(JointKind::Prismatic, axis)
    }

    /// A joint of the given kind about/along `axis` (normalised; `None` if zero or not finite).
    pub fn with_kind(kind: JointKind, axis: Vector3<f64>) -> Option<Joint> {
        let norm = axis.norm();
        if !(norm.is_finite() && norm > 1e-12) {
            return None;
        }
        let axis = axis / norm;
        let (axis_kind, sign) = match (axis.x, axis.y, axis.z) {
            (x, y, z) if y == 0.0 && z == 0.0 && x.abs() == 1.0 => (AxisKind::X, x),
            (x, y, z) if x == 0.0 && z == 0.0 && y.abs() == 1.0 => (AxisKind::Y, y),
            (x, y, z) if x == 0.0 && y == 0.0 && z.abs() == 1.0 => (AxisKind::Z, z),
            _ => (AxisKind::General, 1.0),
        };
        Some(Joint {
            kind,
            axis,
            axis_kind,
            sign,
        })
    }

    /// The joint type.
    #[inline(always)]
    pub fn kind(&self) -> JointKind {
        self.kind
    }

    /// The unit axis in the joint frame.
    #[inline(always)]
    pub fn axis(&self) -> Vector3<f64> {
        self.axis
    }

    /// The same joint with the axis reversed (the coordinate changes sign).
    pub fn reversed(&self) -> Joint {
        Joint::with_kind(self.kind, -self.axis).expect("a unit axis stays valid")
    }

    /// The joint transform `X_J(q)` from the joint's predecessor frame to its successor frame.
    pub fn joint_transform(&self, q: f64) -> Transform {
        self.transform(q, &Transform::IDENTITY)
    }

    /// `X_J(q) · X_tree`: the transform from the parent body frame to this body's frame, given
    /// the joint placement `X_tree` (parent body frame → joint frame at q = 0).
    #[inline(always)]
    pub fn transform(&self, q: f64, tree: &Transform) -> Transform {
        let (s, c) = match self.kind {
            JointKind::Revolute => q.sin_cos(),
            JointKind::Prismatic => (0.0, 1.0),
        };
        self.transform_sin_cos(q, s, c, tree)
    }

    /// [`Joint::transform`] with `(s, c) = (sin q, cos q)` already computed (the algorithms
    /// evaluate all of them in one pass first, which pipelines much better than one call per
    /// body in the dependent chain). Prismatic joints use only `q`.
    #[inline(always)]
    pub fn transform_sin_cos(&self, q: f64, s: f64, c: f64, tree: &Transform) -> Transform {
        match self.kind {
            JointKind::Revolute => {
                let s = self.sign * s;
                let t = &tree.rotation;
                // E = E_J E_tree with E_J = Rot(axis, q)ᵀ; only two rows of E_tree mix.
                let rotation = match self.axis_kind {
                    AxisKind::X => Matrix3::new(
                        t.m11,
                        t.m12,
                        t.m13,
                        c * t.m21 + s * t.m31,
                        c * t.m22 + s * t.m32,
                        c * t.m23 + s * t.m33,
                        c * t.m31 - s * t.m21,
                        c * t.m32 - s * t.m22,
                        c * t.m33 - s * t.m23,
                    ),
                    AxisKind::Y => Matrix3::new(
                        c * t.m11 - s * t.m31,
                        c * t.m12 - s * t.m32,
                        c * t.m13 - s * t.m33,
                        t.m21,
                        t.m22,
                        t.m23,
                        s * t.m11 + c * t.m31,
                        s * t.m12 + c * t.m32,
                        s * t.m13 + c * t.m33,
                    ),
                    AxisKind::Z => Matrix3::new(
                        c * t.m11 + s * t.m21,
                        c * t.m12 + s * t.m22,
                        c * t.m13 + s * t.m23,
                        c * t.m21 - s * t.m11,
                        c * t.m22 - s * t.m12,
                        c * t.m23 - s * t.m13,
                        t.m31,
                        t.m32,
                        t.m33,
                    ),
                    AxisKind::General => rotation_about_sin_cos(&self.axis, s, c).tr_mul(t),
                };
                Transform::new(rotation, tree.translation)
            }
            JointKind::Prismatic => Transform::new(
                tree.rotation,
                tree.translation + tree.rotation.tr_mul(&(self.axis * q)),
            ),
        }
    }

    /// `S s`: the motion of the joint at rate `s` (e.g. `S q̇`), in the joint frame.
    #[inline(always)]
    pub fn motion(&self, s: f64) -> Motion {
        match self.kind {
            JointKind::Revolute => Motion::new(self.axis * s, Vector3::zeros()),
            JointKind::Prismatic => Motion::new(Vector3::zeros(), self.axis * s),
        }
    }

    /// The motion subspace `S` in reference (e.g. world) coordinates for a body at `pose`:
    /// with the axis `a = R u`, `[a; p × a]` (revolute, about the line through the body origin
    /// `p`) or `[0; a]` (prismatic).
    #[inline(always)]
    pub fn subspace_at(&self, pose: &Pose) -> Motion {
        let r = &pose.rotation;
        let a = match self.axis_kind {
            AxisKind::X => r.column(0) * self.sign,
            AxisKind::Y => r.column(1) * self.sign,
            AxisKind::Z => r.column(2) * self.sign,
            AxisKind::General => r * self.axis,
        };
        match self.kind {
            JointKind::Revolute => Motion::new(a, pose.translation.cross(&a)),
            JointKind::Prismatic => Motion::new(Vector3::zeros(), a),
        }
    }

    /// For a revolute joint about ±x, ±y or ±z: `(k, σ)` with the axis `σ e_k` (the CRBA's
    /// axis-specialised fast path).
    #[inline(always)]
    pub(crate) fn coordinate_axis(&self) -> Option<(usize, f64)> {
        if self.kind != JointKind::Revolute {
            return None;
        }
        match self.axis_kind {
            AxisKind::X => Some((0, self.sign)),
            AxisKind::Y => Some((1, self.sign)),
            AxisKind::Z => Some((2, self.sign)),
            AxisKind::General => None,
        }
    }

    /// `Sᵀ f`: the component of a spatial force along the joint (torque or force).
    #[inline(always)]
    pub fn project(&self, f: &Force) -> f64 {
        let v = match self.kind {
            JointKind::Revolute => &f.angular,
            JointKind::Prismatic => &f.linear,
        };
        match self.axis_kind {
            AxisKind::X => self.sign * v.x,
            AxisKind::Y => self.sign * v.y,
            AxisKind::Z => self.sign * v.z,
            AxisKind::General => self.axis.dot(v),
        }
    }

    /// `v × (S s)`: the velocity-product acceleration term of the joint (Featherstone's `c_J`
    /// for a constant subspace), in the joint frame.
    #[inline(always)]
    pub fn cross_motion(&self, v: &Motion, s: f64) -> Motion {
        let us = self.axis * s;
        match self.kind {
            JointKind::Revolute => Motion::new(v.angular.cross(&us), v.linear.cross(&us)),
            JointKind::Prismatic => Motion::new(Vector3::zeros(), v.angular.cross(&us)),
        }
    }
}

/// The rotation matrix of a rotation by `angle` about the unit `axis` (Rodrigues' formula).
pub fn rotation_about(axis: &Vector3<f64>, angle: f64) -> Matrix3<f64> {
    let (s, c) = angle.sin_cos();
    rotation_about_sin_cos(axis, s, c)
}

#[inline(always)]
fn rotation_about_sin_cos(axis: &Vector3<f64>, s: f64, c: f64) -> Matrix3<f64> {
    let k = 1.0 - c;
    let (x, y, z) = (axis.x, axis.y, axis.z);
    Matrix3::new(
        c + k * x * x,
        k * x * y - s * z,
        k * x * z + s * y,
        k * x * y + s * z,
        c + k * y * y,
        k * y * z - s * x,
        k * x * z - s * y,
        k * y * z + s * x,
        c + k * z * z,
    )
}

/// The rotation matrix of URDF roll-pitch-yaw angles: `R = Rz(yaw) Ry(pitch) Rx(roll)`.
pub fn rotation_from_rpy(roll: f64, pitch: f64, yaw: f64) -> Matrix3<f64> {
    rotation_about(&Vector3::z(), yaw)
        * rotation_about(&Vector3::y(), pitch)
        * rotation_about(&Vector3::x(), roll)
}

/// URDF roll-pitch-yaw angles of a rotation matrix, the inverse of [`rotation_from_rpy`]
/// (pitch in [−π/2, π/2]).
pub fn rpy_from_rotation(r: &Matrix3<f64>) -> [f64; 3] {
    let pitch = (-r.m31).clamp(-1.0, 1.0).asin();
    if r.m31.abs() < 1.0 - 1e-12 {
        [r.m32.atan2(r.m33), pitch, r.m21.atan2(r.m11)]
    } else {
        // Gimbal lock: put everything in yaw.
        [0.0, pitch, (-r.m12).atan2(r.m22)]
    }
}
