//! Plücker coordinate transforms stored as (E, r), and world poses.
use super::{skew, Force, Motion};
use nalgebra::{Matrix3, Matrix6, Vector3};

/// A Plücker transform `B_X_A = rot(E) · xlt(r)` from frame A to frame B.
///
/// `rotation` is `E` (3×3): it maps A coordinates of a free vector to B coordinates.
/// `translation` is `r` (m): the position of B's origin, in A coordinates.
/// As a 6×6 matrix acting on motion vectors, `X = [E 0; −E[r]× E]`; on force vectors,
/// `X* = [E −E[r]×; 0 E]`. Neither matrix is built by the algorithms.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    /// E: A coordinates → B coordinates.
    pub rotation: Matrix3<f64>,
    /// r: B's origin expressed in A coordinates (m).
    pub translation: Vector3<f64>,
}

impl Default for Transform {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Transform {
    /// The identity transform.
    pub const IDENTITY: Transform = Transform {
        rotation: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        translation: Vector3::new(0.0, 0.0, 0.0),
    };

    /// Builds `rot(E) · xlt(r)`.
    #[inline(always)]
    pub fn new(rotation: Matrix3<f64>, translation: Vector3<f64>) -> Self {
        Self {
            rotation,
            translation,
        }
    }

    /// The transform from a parent frame A to a child frame B whose origin is at `position` (A
    /// coordinates) and whose axes are the columns of `orientation` (A coordinates), i.e. the
    /// usual "pose of B in A" as given by a URDF `<origin>`.
    #[inline]
    pub fn from_pose(orientation: &Matrix3<f64>, position: &Vector3<f64>) -> Self {
        Self::new(orientation.transpose(), *position)
    }

    /// The pose of B in A (orientation matrix with B's axes as columns, position of B's origin),
    /// the inverse reading of [`Transform::from_pose`].
    #[inline]
    pub fn to_pose(&self) -> Pose {
        Pose::new(self.rotation.transpose(), self.translation)
    }

    /// `X m` for a motion vector: `[E ω; E (v − r × ω)]`.
    #[inline(always)]
    pub fn apply_motion(&self, m: &Motion) -> Motion {
        let e = &self.rotation;
        Motion::new(
            e * m.angular,
            e * (m.linear - self.translation.cross(&m.angular)),
        )
    }

    /// `X⁻¹ m` for a motion vector in B coordinates: `[Eᵀ ω; Eᵀ v + r × Eᵀ ω]`.
    #[inline(always)]
    pub fn inverse_apply_motion(&self, m: &Motion) -> Motion {
        let w = self.rotation.tr_mul(&m.angular);
        Motion::new(
            w,
            self.rotation.tr_mul(&m.linear) + self.translation.cross(&w),
        )
    }

    /// `X* f` for a force vector in A coordinates: `[E (n − r × f); E f]`.
    #[inline(always)]
    pub fn apply_force(&self, f: &Force) -> Force {
        let e = &self.rotation;
        Force::new(
            e * (f.angular - self.translation.cross(&f.linear)),
            e * f.linear,
        )
    }

    /// `Xᵀ f` for a force vector in B coordinates, giving A coordinates (the transform of a
    /// force from a child body to its parent): `[Eᵀ n + r × Eᵀ f; Eᵀ f]`.
    #[inline(always)]
    pub fn transpose_apply_force(&self, f: &Force) -> Force {
        let lin = self.rotation.tr_mul(&f.linear);
        Force::new(
            self.rotation.tr_mul(&f.angular) + self.translation.cross(&lin),
            lin,
        )
    }

    /// Composition `self · other`: if `other = B_X_A` and `self = C_X_B`, the result is `C_X_A`.
    #[inline(always)]
    pub fn compose(&self, other: &Transform) -> Transform {
        Transform::new(
            self.rotation * other.rotation,
            other.translation + other.rotation.tr_mul(&self.translation),
        )
    }

    /// The inverse `A_X_B`.
    #[inline]
    pub fn inverse(&self) -> Transform {
        Transform::new(
            self.rotation.transpose(),
            -(self.rotation * self.translation),
        )
    }

    /// The 6×6 matrix acting on motion vectors (tests and diagnostics only).
    pub fn to_motion_matrix(&self) -> Matrix6<f64> {
        let e = self.rotation;
        let mut x = Matrix6::zeros();
        x.fixed_view_mut::<3, 3>(0, 0).copy_from(&e);
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&e);
        x.fixed_view_mut::<3, 3>(3, 0)
            .copy_from(&(-e * skew(&self.translation)));
        x
    }

    /// The 6×6 matrix acting on force vectors, `X* = X⁻ᵀ` (tests and diagnostics only).
    pub fn to_force_matrix(&self) -> Matrix6<f64> {
        let e = self.rotation;
        let mut x = Matrix6::zeros();
        x.fixed_view_mut::<3, 3>(0, 0).copy_from(&e);
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&e);
        x.fixed_view_mut::<3, 3>(0, 3)
            .copy_from(&(-e * skew(&self.translation)));
        x
    }

    /// True when every entry is finite.
    pub fn is_finite(&self) -> bool {
        self.rotation
            .iter()
            .chain(self.translation.iter())
            .all(|x| x.is_finite())
    }
}

/// A rigid placement of a frame in the world (or in any reference frame): a point with
/// coordinates `p` in the frame has reference coordinates `rotation · p + translation`.
/// The columns of `rotation` are the frame's axes in reference coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pose {
    /// Orientation: the frame's axes as columns, in reference coordinates.
    pub rotation: Matrix3<f64>,
    /// Position of the frame's origin in reference coordinates (m).
    pub translation: Vector3<f64>,
}

impl Default for Pose {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Pose {
    /// The identity pose.
    pub const IDENTITY: Pose = Pose {
        rotation: Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0),
        translation: Vector3::new(0.0, 0.0, 0.0),
    };

    /// Builds a pose.
    #[inline(always)]
    pub fn new(rotation: Matrix3<f64>, translation: Vector3<f64>) -> Self {
        Self {
            rotation,
            translation,
        }
    }

    /// `self ∘ child`: the pose of a frame given its pose `child` relative to this frame.
    #[inline(always)]
    pub fn compose(&self, child: &Pose) -> Pose {
        Pose::new(
            self.rotation * child.rotation,
            self.translation + self.rotation * child.translation,
        )
    }

    /// The inverse pose.
    #[inline]
    pub fn inverse(&self) -> Pose {
        let rt = self.rotation.transpose();
        Pose::new(rt, -(rt * self.translation))
    }

    /// A point given in this frame, in reference coordinates.
    #[inline(always)]
    pub fn transform_point(&self, p: &Vector3<f64>) -> Vector3<f64> {
        self.rotation * p + self.translation
    }

    /// The Plücker transform from the reference frame to this frame.
    #[inline]
    pub fn to_transform(&self) -> Transform {
        Transform::from_pose(&self.rotation, &self.translation)
    }
}
