//! Rigid-body spatial inertia stored as (mass, first moment, rotational inertia).
use super::{skew, Force, Motion, Transform};
use core::ops::{Add, AddAssign};
use nalgebra::{Matrix3, Matrix6, Vector3};

/// The spatial inertia of a rigid body in some frame O (Featherstone eq. 2.63):
/// `I = [Ī  [h]×; [h]×ᵀ  m·1]` with
/// - `mass` m (kg),
/// - `first_moment` h = m·c (kg·m), c the centre of mass in O coordinates,
/// - `rotational` Ī (kg·m²), the rotational inertia about O's origin: `Ī = I_c + m [c]×[c]×ᵀ`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia {
    /// Mass m (kg).
    pub mass: f64,
    /// First moment of mass h = m c (kg·m).
    pub first_moment: Vector3<f64>,
    /// Rotational inertia Ī about the frame origin (kg·m², symmetric).
    pub rotational: Matrix3<f64>,
}

impl Default for Inertia {
    fn default() -> Self {
        Self::ZERO
    }
}

impl Inertia {
    /// A massless body.
    pub const ZERO: Inertia = Inertia {
        mass: 0.0,
        first_moment: Vector3::new(0.0, 0.0, 0.0),
        rotational: Matrix3::new(0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    };

    /// From the raw (m, h, Ī) triple.
    pub fn new(mass: f64, first_moment: Vector3<f64>, rotational: Matrix3<f64>) -> Self {
        Self {
            mass,
            first_moment,
            rotational,
        }
    }

    /// From mass m, centre of mass c (in this frame) and the rotational inertia `inertia_com`
    /// about the centre of mass, with axes parallel to this frame's.
    pub fn from_com(mass: f64, com: Vector3<f64>, inertia_com: Matrix3<f64>) -> Self {
        let cx = skew(&com);
        Self::new(mass, com * mass, inertia_com + cx * cx.transpose() * mass)
    }

    /// The centre of mass c = h / m (the origin for a massless body).
    pub fn com(&self) -> Vector3<f64> {
        if self.mass > 0.0 {
            self.first_moment / self.mass
        } else {
            Vector3::zeros()
        }
    }

    /// The rotational inertia about the centre of mass, `I_c = Ī − m [c]×[c]×ᵀ`.
    pub fn inertia_about_com(&self) -> Matrix3<f64> {
        let c = self.com();
        let cx = skew(&c);
        self.rotational - cx * cx.transpose() * self.mass
    }

    /// `I m` for a motion vector: `[Ī ω + h × v; m v − h × ω]` (a force, e.g. momentum).
    #[inline(always)]
    pub fn mul_motion(&self, m: &Motion) -> Force {
        let h = &self.first_moment;
        Force::new(
            self.rotational * m.angular + h.cross(&m.linear),
            m.linear * self.mass - h.cross(&m.angular),
        )
    }

    /// The inertia expressed in the parent frame A when `self` is expressed in frame B and
    /// `x = B_X_A`: `I_A = Xᵀ I_B X` (Featherstone eq. 2.66 read backwards).
    /// With `h' = Eᵀh`, `Ī' = EᵀĪE`: `h_A = h' + m r`, `Ī_A = Ī' − [r]×[h']× − [h_A]×[r]×`.
    #[inline(always)]
    pub fn transform_to_parent(&self, x: &Transform) -> Inertia {
        let e = &x.rotation;
        let hp = e.tr_mul(&self.first_moment);
        let ib = congruence_sym(e, &self.rotational);
        Self::shifted(self.mass, hp, &ib, &x.translation)
    }

    /// `(m, h', Ī')` of a body whose origin is at `r` (rotated moments already), about the
    /// reference origin: `h = h' + m r`, `Ī = Ī' − [r]×[h']× − [h]×[r]×`.
    #[inline(always)]
    pub(crate) fn shifted(
        m: f64,
        hp: Vector3<f64>,
        ib: &Matrix3<f64>,
        r: &Vector3<f64>,
    ) -> Inertia {
        // −[r]×[h']× − [h' + m r]×[r]× = −(w rᵀ + r wᵀ) + 2 (r·w) 1 with w = h' + (m/2) r,
        // using [a]×[b]× = b aᵀ − (a·b) 1.
        let w = hp + r * (0.5 * m);
        let d = 2.0 * r.dot(&w);
        let sym = |i: usize, j: usize| ib[(i, j)] - (w[i] * r[j] + r[i] * w[j]);
        let (a, b, c, dd, ee, f) = (
            sym(0, 0) + d,
            sym(0, 1),
            sym(0, 2),
            sym(1, 1) + d,
            sym(1, 2),
            sym(2, 2) + d,
        );
        Inertia::new(m, hp + r * m, Matrix3::new(a, b, c, b, dd, ee, c, ee, f))
    }

    /// The inertia expressed in frame B when `self` is expressed in frame A and `x = B_X_A`:
    /// `I_B = X* I_A X⁻¹`.
    pub fn transform(&self, x: &Transform) -> Inertia {
        self.transform_to_parent(&x.inverse())
    }

    /// The 6×6 matrix (tests and diagnostics only).
    pub fn to_matrix(&self) -> Matrix6<f64> {
        let hx = skew(&self.first_moment);
        let mut m = Matrix6::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rotational);
        m.fixed_view_mut::<3, 3>(0, 3).copy_from(&hx);
        m.fixed_view_mut::<3, 3>(3, 0).copy_from(&hx.transpose());
        m.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(Matrix3::identity() * self.mass));
        m
    }

    /// Kinetic energy `½ vᵀ I v` of a body moving with spatial velocity `v` (J).
    #[inline]
    pub fn kinetic_energy(&self, v: &Motion) -> f64 {
        0.5 * v.dot(&self.mul_motion(v))
    }

    /// True when every entry is finite.
    pub fn is_finite(&self) -> bool {
        self.mass.is_finite()
            && self.first_moment.iter().all(|x| x.is_finite())
            && self.rotational.iter().all(|x| x.is_finite())
    }
}

impl Add for Inertia {
    type Output = Inertia;
    #[inline(always)]
    fn add(self, o: Inertia) -> Inertia {
        Inertia::new(
            self.mass + o.mass,
            self.first_moment + o.first_moment,
            self.rotational + o.rotational,
        )
    }
}

impl AddAssign for Inertia {
    #[inline(always)]
    fn add_assign(&mut self, o: Inertia) {
        self.mass += o.mass;
        self.first_moment += o.first_moment;
        self.rotational += o.rotational;
    }
}

/// `Eᵀ S E` for a symmetric S, computed on the six unique entries (the result is exactly
/// symmetric).
#[inline(always)]
pub(crate) fn congruence_sym(e: &Matrix3<f64>, s: &Matrix3<f64>) -> Matrix3<f64> {
    let se = s * e;
    let entry = |i: usize, j: usize| e.column(i).dot(&se.column(j));
    let (a, b, c, d, f, g) = (
        entry(0, 0),
        entry(0, 1),
        entry(0, 2),
        entry(1, 1),
        entry(1, 2),
        entry(2, 2),
    );
    Matrix3::new(a, b, c, b, d, f, c, f, g)
}
