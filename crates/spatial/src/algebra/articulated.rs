//! Articulated-body inertia: a general symmetric 6×6 stored as three 3×3 blocks.
use super::inertia::congruence_sym;
use super::{skew, Force, Inertia, Motion, Transform};
use nalgebra::{Matrix3, Matrix6};

/// A symmetric 6×6 spatial inertia `[A H; Hᵀ M]` acting on motion vectors `[ω; v]` to give
/// force vectors `[n; f]`. Rigid-body inertias are the special case `A = Ī`, `H = [h]×`,
/// `M = m·1`; articulated-body inertias (Featherstone ch. 7) are general.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArticulatedInertia {
    /// Angular–angular block A (kg·m², symmetric).
    pub angular: Matrix3<f64>,
    /// Angular–linear coupling block H (kg·m).
    pub coupling: Matrix3<f64>,
    /// Linear–linear block M (kg, symmetric).
    pub linear: Matrix3<f64>,
}

impl Default for ArticulatedInertia {
    fn default() -> Self {
        Self {
            angular: Matrix3::zeros(),
            coupling: Matrix3::zeros(),
            linear: Matrix3::zeros(),
        }
    }
}

impl From<&Inertia> for ArticulatedInertia {
    #[inline(always)]
    fn from(i: &Inertia) -> Self {
        Self {
            angular: i.rotational,
            coupling: skew(&i.first_moment),
            linear: Matrix3::from_diagonal_element(i.mass),
        }
    }
}

impl ArticulatedInertia {
    /// `I m = [A ω + H v; Hᵀ ω + M v]`.
    #[inline(always)]
    pub fn mul_motion(&self, m: &Motion) -> Force {
        Force::new(
            self.angular * m.angular + self.coupling * m.linear,
            self.coupling.tr_mul(&m.angular) + self.linear * m.linear,
        )
    }

    /// `self − U Uᵀ / d` for a 6-vector U (given as a force vector), the articulated-body
    /// inertia seen through a joint (Featherstone eq. 7.40).
    #[inline(always)]
    pub fn sub_outer(&mut self, u: &Force, inv_d: f64) {
        let (n, f) = (&u.angular, &u.linear);
        let nd = n * inv_d;
        let fd = f * inv_d;
        self.angular -= nd * n.transpose();
        self.coupling -= nd * f.transpose();
        self.linear -= fd * f.transpose();
    }

    /// The inertia in the parent frame A when `self` is in frame B and `x = B_X_A`:
    /// `I_A = Xᵀ I_B X`. With the blocks first rotated into A's orientation
    /// (`A' = EᵀAE`, …) and `R = [r]×`: `M_A = M'`, `H_A = H' + R M'`,
    /// `A_A = A' − H'R − (H'R)ᵀ − R M' R`.
    #[inline(always)]
    pub fn transform_to_parent(&self, x: &Transform) -> ArticulatedInertia {
        let e = &x.rotation;
        let a = congruence_sym(e, &self.angular);
        let h = e.tr_mul(&(self.coupling * e));
        let m = congruence_sym(e, &self.linear);
        let r = &x.translation;
        // H'R has rows (H'ᵢ × r); R M' has columns r × M'ⱼ; (R M') R has rows (R M')ᵢ × r.
        let hr = Matrix3::from_rows(&[
            h.row(0).transpose().cross(r).transpose(),
            h.row(1).transpose().cross(r).transpose(),
            h.row(2).transpose().cross(r).transpose(),
        ]);
        let rm = Matrix3::from_columns(&[
            r.cross(&m.column(0)),
            r.cross(&m.column(1)),
            r.cross(&m.column(2)),
        ]);
        let rmr = |i: usize| rm.row(i).transpose().cross(r);
        let (r0, r1, r2) = (rmr(0), rmr(1), rmr(2));
        // A_A = A' − H'R − (H'R)ᵀ − R M' R, symmetric: fill from the upper triangle.
        let s = |i: usize, j: usize, rr: f64| a[(i, j)] - hr[(i, j)] - hr[(j, i)] - rr;
        let (s00, s01, s02, s11, s12, s22) = (
            s(0, 0, r0[0]),
            s(0, 1, r0[1]),
            s(0, 2, r0[2]),
            s(1, 1, r1[1]),
            s(1, 2, r1[2]),
            s(2, 2, r2[2]),
        );
        ArticulatedInertia {
            angular: Matrix3::new(s00, s01, s02, s01, s11, s12, s02, s12, s22),
            coupling: h + rm,
            linear: m,
        }
    }

    /// Adds another inertia expressed in the same frame.
    #[inline(always)]
    pub fn add_assign(&mut self, o: &ArticulatedInertia) {
        self.angular += o.angular;
        self.coupling += o.coupling;
        self.linear += o.linear;
    }

    /// The 6×6 matrix (tests and diagnostics only).
    pub fn to_matrix(&self) -> Matrix6<f64> {
        let mut m = Matrix6::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.angular);
        m.fixed_view_mut::<3, 3>(0, 3).copy_from(&self.coupling);
        m.fixed_view_mut::<3, 3>(3, 0)
            .copy_from(&self.coupling.transpose());
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.linear);
        m
    }
}
