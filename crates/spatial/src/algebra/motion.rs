//! Spatial motion vectors `[ω; v]` and force vectors `[n; f]`, with the two cross products.
use core::ops::{Add, AddAssign, Mul, Neg, Sub, SubAssign};
use nalgebra::{Vector3, Vector6};

/// A spatial motion vector `[ω; v]` (velocity, acceleration, motion subspace column), in the
/// coordinates of some frame: `ω` angular (rad/s), `v` the linear velocity of the point at that
/// frame's origin (m/s).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Motion {
    /// Angular part ω.
    pub angular: Vector3<f64>,
    /// Linear part v (of the point at the frame origin).
    pub linear: Vector3<f64>,
}

/// A spatial force vector `[n; f]` (force, momentum, impulse), in the coordinates of some frame:
/// `n` the moment about that frame's origin (N·m), `f` the resultant force (N).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Force {
    /// Moment n about the frame origin.
    pub angular: Vector3<f64>,
    /// Resultant force f.
    pub linear: Vector3<f64>,
}

macro_rules! spatial_vector_ops {
    ($t:ident) => {
        impl $t {
            /// The zero vector.
            pub const ZERO: $t = $t {
                angular: Vector3::new(0.0, 0.0, 0.0),
                linear: Vector3::new(0.0, 0.0, 0.0),
            };
            /// Builds the vector from its angular and linear parts.
            #[inline(always)]
            pub fn new(angular: Vector3<f64>, linear: Vector3<f64>) -> Self {
                Self { angular, linear }
            }
            /// From a 6-vector in `[angular; linear]` order.
            #[inline]
            pub fn from_vector(v: &Vector6<f64>) -> Self {
                Self {
                    angular: Vector3::new(v[0], v[1], v[2]),
                    linear: Vector3::new(v[3], v[4], v[5]),
                }
            }
            /// As a 6-vector in `[angular; linear]` order.
            #[inline]
            pub fn to_vector(&self) -> Vector6<f64> {
                let (a, l) = (&self.angular, &self.linear);
                Vector6::new(a.x, a.y, a.z, l.x, l.y, l.z)
            }
            /// True when all six components are finite.
            #[inline]
            pub fn is_finite(&self) -> bool {
                self.angular
                    .iter()
                    .chain(self.linear.iter())
                    .all(|x| x.is_finite())
            }
        }
        impl Add for $t {
            type Output = $t;
            #[inline(always)]
            fn add(self, o: $t) -> $t {
                $t::new(self.angular + o.angular, self.linear + o.linear)
            }
        }
        impl Sub for $t {
            type Output = $t;
            #[inline(always)]
            fn sub(self, o: $t) -> $t {
                $t::new(self.angular - o.angular, self.linear - o.linear)
            }
        }
        impl AddAssign for $t {
            #[inline(always)]
            fn add_assign(&mut self, o: $t) {
                self.angular += o.angular;
                self.linear += o.linear;
            }
        }
        impl SubAssign for $t {
            #[inline(always)]
            fn sub_assign(&mut self, o: $t) {
                self.angular -= o.angular;
                self.linear -= o.linear;
            }
        }
        impl Neg for $t {
            type Output = $t;
            #[inline(always)]
            fn neg(self) -> $t {
                $t::new(-self.angular, -self.linear)
            }
        }
        impl Mul<f64> for $t {
            type Output = $t;
            #[inline(always)]
            fn mul(self, s: f64) -> $t {
                $t::new(self.angular * s, self.linear * s)
            }
        }
    };
}
spatial_vector_ops!(Motion);
spatial_vector_ops!(Force);

impl Motion {
    /// Motion cross product `self × m` (Featherstone eq. 2.31):
    /// `[ω; v] × [ω'; v'] = [ω × ω'; ω × v' + v × ω']`.
    #[inline(always)]
    pub fn cross_motion(&self, m: &Motion) -> Motion {
        Motion::new(
            self.angular.cross(&m.angular),
            self.angular.cross(&m.linear) + self.linear.cross(&m.angular),
        )
    }

    /// Force cross product `self ×* f` (Featherstone eq. 2.32):
    /// `[ω; v] ×* [n; f] = [ω × n + v × f; ω × f]`.
    #[inline(always)]
    pub fn cross_force(&self, f: &Force) -> Force {
        Force::new(
            self.angular.cross(&f.angular) + self.linear.cross(&f.linear),
            self.angular.cross(&f.linear),
        )
    }

    /// The scalar product `m · f` (power, W, when `self` is a velocity and `f` a force).
    #[inline(always)]
    pub fn dot(&self, f: &Force) -> f64 {
        self.angular.dot(&f.angular) + self.linear.dot(&f.linear)
    }
}

impl Force {
    /// The scalar product `f · m`.
    #[inline(always)]
    pub fn dot(&self, m: &Motion) -> f64 {
        m.dot(self)
    }
}
