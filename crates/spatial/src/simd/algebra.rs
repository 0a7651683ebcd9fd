//! The spatial algebra of [`crate::algebra`] with every scalar replaced by a lane: 3-vectors,
//! 3×3 matrices (general and symmetric), spatial vectors, Plücker transforms and the two
//! inertia types.
//!
//! Two kinds of operations:
//! - **exact** (`*_x`, and everything the RNEA and the ABA use): the scalar types' operations
//!   in the scalar order, without FMA, as rustc compiles the scalar code (it never contracts)
//!   and as nalgebra evaluates them: a dot product of 3-vectors is `(a₀b₀ + a₁b₁) + a₂b₂`, a
//!   matrix–vector product is that dot with each row (`E v`) or column (`Eᵀ v`), a cross
//!   product `(a_y b_z − a_z b_y, …)`, a matrix product column by column. A lane then holds
//!   exactly the scalar result (up to the sign of a zero, and except where the scalar code
//!   multiplies an infinite or NaN value by one of the exact zeros that the plane rotations
//!   below leave out);
//! - **fused** (the rest, used by the CRBA and by the bias forces of the CRBA forward
//!   dynamics): the same formulas with FMAs where a product is added to something, within a
//!   few ulps of the scalar result.
//!
//! Transforms carry a [`Shape`] (uniform over the lanes, known per body from the model): the
//! rotation of a revolute joint about ±x, ±y or ±z whose placement does not rotate is applied as
//! a plane rotation (4 products instead of 9), which is where most of the speed comes from on
//! robots described by URDFs with axis-aligned joints.
use crate::real::lane::Lane;
use core::ops::{Add, AddAssign, Sub};

/// A 3-vector of lanes.
#[derive(Clone, Copy)]
#[repr(C)]
pub(crate) struct V3<L> {
    pub x: L,
    pub y: L,
    pub z: L,
}

impl<L: Lane> V3<L> {
    #[inline(always)]
    pub fn zero() -> Self {
        V3 {
            x: L::zero(),
            y: L::zero(),
            z: L::zero(),
        }
    }

    /// Every lane the constant vector `v`.
    #[inline(always)]
    pub fn splat(v: &[f64; 3]) -> Self {
        V3 {
            x: L::splat(v[0]),
            y: L::splat(v[1]),
            z: L::splat(v[2]),
        }
    }

    #[inline(always)]
    pub fn scale(&self, s: L) -> Self {
        V3 {
            x: self.x * s,
            y: self.y * s,
            z: self.z * s,
        }
    }

    /// `self + a s`, fused.
    #[inline(always)]
    pub fn add_scaled(&self, a: &Self, s: L) -> Self {
        V3 {
            x: a.x.mul_add(s, self.x),
            y: a.y.mul_add(s, self.y),
            z: a.z.mul_add(s, self.z),
        }
    }

    /// `self − a s`, fused.
    #[inline(always)]
    pub fn sub_scaled(&self, a: &Self, s: L) -> Self {
        V3 {
            x: a.x.neg_mul_add(s, self.x),
            y: a.y.neg_mul_add(s, self.y),
            z: a.z.neg_mul_add(s, self.z),
        }
    }

    /// `self × o`, fused.
    #[inline(always)]
    pub fn cross(&self, o: &Self) -> Self {
        V3 {
            x: self.y.mul_sub(o.z, self.z * o.y),
            y: self.z.mul_sub(o.x, self.x * o.z),
            z: self.x.mul_sub(o.y, self.y * o.x),
        }
    }

    /// `self + a × b`.
    #[inline(always)]
    pub fn add_cross(&self, a: &Self, b: &Self) -> Self {
        V3 {
            x: a.y.mul_add(b.z, a.z.neg_mul_add(b.y, self.x)),
            y: a.z.mul_add(b.x, a.x.neg_mul_add(b.z, self.y)),
            z: a.x.mul_add(b.y, a.y.neg_mul_add(b.x, self.z)),
        }
    }

    /// `self − a × b`.
    #[inline(always)]
    pub fn sub_cross(&self, a: &Self, b: &Self) -> Self {
        V3 {
            x: a.z.mul_add(b.y, a.y.neg_mul_add(b.z, self.x)),
            y: a.x.mul_add(b.z, a.z.neg_mul_add(b.x, self.y)),
            z: a.y.mul_add(b.x, a.x.neg_mul_add(b.y, self.z)),
        }
    }

    #[inline(always)]
    pub fn dot(&self, o: &Self) -> L {
        self.z.mul_add(o.z, self.y.mul_add(o.y, self.x * o.x))
    }

    /// `self · o` as nalgebra's `dot`: `(x x' + y y') + z z'`, no FMA.
    #[inline(always)]
    pub fn dot_x(&self, o: &Self) -> L {
        self.x * o.x + self.y * o.y + self.z * o.z
    }

    /// `self × o` as nalgebra's `cross`, no FMA.
    #[inline(always)]
    pub fn cross_x(&self, o: &Self) -> Self {
        V3 {
            x: self.y * o.z - self.z * o.y,
            y: self.z * o.x - self.x * o.z,
            z: self.x * o.y - self.y * o.x,
        }
    }

    #[inline(always)]
    pub fn get(&self, k: usize) -> L {
        match k {
            0 => self.x,
            1 => self.y,
            _ => self.z,
        }
    }

    #[inline(always)]
    pub fn get_mut(&mut self, k: usize) -> &mut L {
        match k {
            0 => &mut self.x,
            1 => &mut self.y,
            _ => &mut self.z,
        }
    }
}

impl<L: Lane> Add for V3<L> {
    type Output = V3<L>;
    #[inline(always)]
    fn add(self, o: V3<L>) -> V3<L> {
        V3 {
            x: self.x + o.x,
            y: self.y + o.y,
            z: self.z + o.z,
        }
    }
}

impl<L: Lane> Sub for V3<L> {
    type Output = V3<L>;
    #[inline(always)]
    fn sub(self, o: V3<L>) -> V3<L> {
        V3 {
            x: self.x - o.x,
            y: self.y - o.y,
            z: self.z - o.z,
        }
    }
}

impl<L: Lane> AddAssign for V3<L> {
    #[inline(always)]
    fn add_assign(&mut self, o: V3<L>) {
        self.x += o.x;
        self.y += o.y;
        self.z += o.z;
    }
}

/// `m v` for a constant matrix `m` (rows), fused.
#[inline(always)]
pub(crate) fn cmul<L: Lane>(m: &[[f64; 3]; 3], v: &V3<L>) -> V3<L> {
    V3 {
        x: V3::splat(&m[0]).dot(v),
        y: V3::splat(&m[1]).dot(v),
        z: V3::splat(&m[2]).dot(v),
    }
}

/// `m v` for a constant matrix `m` (rows), exact (see the module documentation).
#[inline(always)]
pub(crate) fn cmul_x<L: Lane>(m: &[[f64; 3]; 3], v: &V3<L>) -> V3<L> {
    V3 {
        x: V3::splat(&m[0]).dot_x(v),
        y: V3::splat(&m[1]).dot_x(v),
        z: V3::splat(&m[2]).dot_x(v),
    }
}

/// A general 3×3 matrix of lanes, `m[row][column]`.
#[derive(Clone, Copy)]
pub(crate) struct M3<L> {
    pub m: [[L; 3]; 3],
}

impl<L: Lane> M3<L> {
    #[inline(always)]
    pub fn row(&self, i: usize) -> V3<L> {
        V3 {
            x: self.m[i][0],
            y: self.m[i][1],
            z: self.m[i][2],
        }
    }

    #[inline(always)]
    pub fn col(&self, j: usize) -> V3<L> {
        V3 {
            x: self.m[0][j],
            y: self.m[1][j],
            z: self.m[2][j],
        }
    }

    #[inline(always)]
    pub fn from_rows(r: [V3<L>; 3]) -> Self {
        M3 {
            m: [
                [r[0].x, r[0].y, r[0].z],
                [r[1].x, r[1].y, r[1].z],
                [r[2].x, r[2].y, r[2].z],
            ],
        }
    }

    #[inline(always)]
    pub fn from_cols(c: [V3<L>; 3]) -> Self {
        M3 {
            m: [
                [c[0].x, c[1].x, c[2].x],
                [c[0].y, c[1].y, c[2].y],
                [c[0].z, c[1].z, c[2].z],
            ],
        }
    }

    /// `M v`.
    #[inline(always)]
    pub fn mul_vec(&self, v: &V3<L>) -> V3<L> {
        V3 {
            x: self.row(0).dot(v),
            y: self.row(1).dot(v),
            z: self.row(2).dot(v),
        }
    }

    /// `Mᵀ v`.
    #[inline(always)]
    pub fn tr_mul_vec(&self, v: &V3<L>) -> V3<L> {
        V3 {
            x: self.col(0).dot(v),
            y: self.col(1).dot(v),
            z: self.col(2).dot(v),
        }
    }

    /// `M v`, exact.
    #[inline(always)]
    pub fn mul_vec_x(&self, v: &V3<L>) -> V3<L> {
        V3 {
            x: self.row(0).dot_x(v),
            y: self.row(1).dot_x(v),
            z: self.row(2).dot_x(v),
        }
    }

    /// `Mᵀ v`, exact.
    #[inline(always)]
    pub fn tr_mul_vec_x(&self, v: &V3<L>) -> V3<L> {
        V3 {
            x: self.col(0).dot_x(v),
            y: self.col(1).dot_x(v),
            z: self.col(2).dot_x(v),
        }
    }

    /// From a constant matrix (rows).
    #[inline(always)]
    pub fn splat(m: &[[f64; 3]; 3]) -> Self {
        let [a, b, c] = m;
        M3 {
            m: [
                [L::splat(a[0]), L::splat(a[1]), L::splat(a[2])],
                [L::splat(b[0]), L::splat(b[1]), L::splat(b[2])],
                [L::splat(c[0]), L::splat(c[1]), L::splat(c[2])],
            ],
        }
    }

    /// Entry by entry `self + o`.
    #[inline(always)]
    pub fn add(&self, o: &M3<L>) -> M3<L> {
        let mut r = *self;
        for i in 0..3 {
            for j in 0..3 {
                r.m[i][j] = self.m[i][j] + o.m[i][j];
            }
        }
        r
    }
}

/// A symmetric 3×3 matrix of lanes (upper triangle).
#[derive(Clone, Copy)]
pub(crate) struct S3<L> {
    pub xx: L,
    pub xy: L,
    pub xz: L,
    pub yy: L,
    pub yz: L,
    pub zz: L,
}

impl<L: Lane> S3<L> {
    /// From a constant matrix (its upper triangle).
    #[inline(always)]
    pub fn splat(m: &[[f64; 3]; 3]) -> Self {
        S3 {
            xx: L::splat(m[0][0]),
            xy: L::splat(m[0][1]),
            xz: L::splat(m[0][2]),
            yy: L::splat(m[1][1]),
            yz: L::splat(m[1][2]),
            zz: L::splat(m[2][2]),
        }
    }

    #[inline(always)]
    pub fn row(&self, i: usize) -> V3<L> {
        match i {
            0 => V3 {
                x: self.xx,
                y: self.xy,
                z: self.xz,
            },
            1 => V3 {
                x: self.xy,
                y: self.yy,
                z: self.yz,
            },
            _ => V3 {
                x: self.xz,
                y: self.yz,
                z: self.zz,
            },
        }
    }

    /// Entry `(i, j)` (either triangle).
    #[inline(always)]
    pub fn at(&self, i: usize, j: usize) -> L {
        match (i.min(j), i.max(j)) {
            (0, 0) => self.xx,
            (0, 1) => self.xy,
            (0, _) => self.xz,
            (1, 1) => self.yy,
            (1, _) => self.yz,
            _ => self.zz,
        }
    }

    /// Entry `(i, j)` (either triangle), for writing.
    #[inline(always)]
    pub fn at_mut(&mut self, i: usize, j: usize) -> &mut L {
        match (i.min(j), i.max(j)) {
            (0, 0) => &mut self.xx,
            (0, 1) => &mut self.xy,
            (0, _) => &mut self.xz,
            (1, 1) => &mut self.yy,
            (1, _) => &mut self.yz,
            _ => &mut self.zz,
        }
    }

    #[inline(always)]
    pub fn mul_vec(&self, v: &V3<L>) -> V3<L> {
        V3 {
            x: self.row(0).dot(v),
            y: self.row(1).dot(v),
            z: self.row(2).dot(v),
        }
    }

    #[inline(always)]
    pub fn add_assign(&mut self, o: &S3<L>) {
        self.xx += o.xx;
        self.xy += o.xy;
        self.xz += o.xz;
        self.yy += o.yy;
        self.yz += o.yz;
        self.zz += o.zz;
    }
}

/// A spatial vector `[angular; linear]` of lanes (a motion `[ω; v]` or a force `[n; f]`).
#[derive(Clone, Copy)]
#[repr(C)]
pub(crate) struct S6<L> {
    pub ang: V3<L>,
    pub lin: V3<L>,
}

impl<L: Lane> S6<L> {
    #[inline(always)]
    pub fn zero() -> Self {
        S6 {
            ang: V3::zero(),
            lin: V3::zero(),
        }
    }

    /// `acc + self ×* f` (force cross product, eq. 2.32, accumulated), fused.
    #[inline(always)]
    pub fn add_cross_force(&self, f: &S6<L>, acc: &S6<L>) -> S6<L> {
        S6 {
            ang: acc
                .ang
                .add_cross(&self.ang, &f.ang)
                .add_cross(&self.lin, &f.lin),
            lin: acc.lin.add_cross(&self.ang, &f.lin),
        }
    }

    /// `self ×* f = [ω × n + v × f; ω × f]` (force cross product, eq. 2.32), exact.
    #[inline(always)]
    pub fn cross_force_x(&self, f: &S6<L>) -> S6<L> {
        S6 {
            ang: self.ang.cross_x(&f.ang) + self.lin.cross_x(&f.lin),
            lin: self.ang.cross_x(&f.lin),
        }
    }

    /// `self · o = ω·n + v·f`, fused (one chain of FMAs).
    #[inline(always)]
    pub fn dot(&self, o: &S6<L>) -> L {
        let (a, b) = (&self.ang, &self.lin);
        let (c, d) = (&o.ang, &o.lin);
        let t = a.y.mul_add(c.y, a.x * c.x);
        let t = a.z.mul_add(c.z, t);
        let t = b.x.mul_add(d.x, t);
        let t = b.y.mul_add(d.y, t);
        b.z.mul_add(d.z, t)
    }

    /// `self · o = ω·n + v·f`, exact.
    #[inline(always)]
    pub fn dot_x(&self, o: &S6<L>) -> L {
        self.ang.dot_x(&o.ang) + self.lin.dot_x(&o.lin)
    }

    #[inline(always)]
    pub fn scale(&self, s: L) -> S6<L> {
        S6 {
            ang: self.ang.scale(s),
            lin: self.lin.scale(s),
        }
    }

    /// `self + o s`, exact.
    #[inline(always)]
    pub fn add_scaled_x(&self, o: &S6<L>, s: L) -> S6<L> {
        S6 {
            ang: self.ang + o.ang.scale(s),
            lin: self.lin + o.lin.scale(s),
        }
    }
}

impl<L: Lane> Add for S6<L> {
    type Output = S6<L>;
    #[inline(always)]
    fn add(self, o: S6<L>) -> S6<L> {
        S6 {
            ang: self.ang + o.ang,
            lin: self.lin + o.lin,
        }
    }
}

impl<L: Lane> AddAssign for S6<L> {
    #[inline(always)]
    fn add_assign(&mut self, o: S6<L>) {
        self.ang += o.ang;
        self.lin += o.lin;
    }
}

/// The structure of a transform's rotation `E`, the same in every lane.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Shape {
    /// `E = 1` (a prismatic joint whose placement does not rotate).
    Identity,
    /// `E = Rot_x(θ)ᵀ` (revolute about ±x, placement without rotation); `(cos, sin)` of `±q`.
    X,
    /// `E = Rot_y(θ)ᵀ`.
    Y,
    /// `E = Rot_z(θ)ᵀ`.
    Z,
    /// A general rotation, all nine entries.
    Full,
}

/// The structure of a transform, the same in every lane: the rotation's [`Shape`] and whether
/// the translation is zero (a revolute joint whose placement does not move the origin, common
/// in URDFs for 2- and 3-DoF hips, shoulders and wrists), which skips the cross products.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Form {
    pub rot: Shape,
    pub r0: bool,
}

/// A Plücker transform `B_X_A = rot(E) xlt(r)` of lanes (see [`crate::Transform`]). For the
/// plane-rotation shapes only `e.m[0][0] = cos θ` and `e.m[0][1] = sin θ` are set; for
/// [`Shape::Identity`] `e` is not used.
#[derive(Clone, Copy)]
pub(crate) struct XL<L> {
    pub e: M3<L>,
    pub r: V3<L>,
}

impl<L: Lane> XL<L> {
    /// `Eᵀ v`.
    #[inline(always)]
    pub fn rot_t(&self, sh: Shape, v: &V3<L>) -> V3<L> {
        let (c, s) = (self.e.m[0][0], self.e.m[0][1]);
        match sh {
            Shape::Identity => *v,
            Shape::X => V3 {
                x: v.x,
                y: c.mul_sub(v.y, s * v.z),
                z: s.mul_add(v.y, c * v.z),
            },
            Shape::Y => V3 {
                x: c.mul_add(v.x, s * v.z),
                y: v.y,
                z: c.mul_sub(v.z, s * v.x),
            },
            Shape::Z => V3 {
                x: c.mul_sub(v.x, s * v.y),
                y: s.mul_add(v.x, c * v.y),
                z: v.z,
            },
            Shape::Full => self.e.tr_mul_vec(v),
        }
    }

    /// `E v`, fused.
    #[inline(always)]
    pub fn rot(&self, sh: Shape, v: &V3<L>) -> V3<L> {
        let (c, s) = (self.e.m[0][0], self.e.m[0][1]);
        match sh {
            Shape::Identity => *v,
            Shape::X => V3 {
                x: v.x,
                y: c.mul_add(v.y, s * v.z),
                z: c.mul_sub(v.z, s * v.y),
            },
            Shape::Y => V3 {
                x: c.mul_sub(v.x, s * v.z),
                y: v.y,
                z: s.mul_add(v.x, c * v.z),
            },
            Shape::Z => V3 {
                x: c.mul_add(v.x, s * v.y),
                y: c.mul_sub(v.y, s * v.x),
                z: v.z,
            },
            Shape::Full => self.e.mul_vec(v),
        }
    }

    /// `X m = [E ω; E (v − r × ω)]`, fused.
    #[inline(always)]
    pub fn apply_motion(&self, fo: Form, m: &S6<L>) -> S6<L> {
        let sh = fo.rot;
        let lin = if fo.r0 {
            m.lin
        } else {
            m.lin.sub_cross(&self.r, &m.ang)
        };
        S6 {
            ang: self.rot(sh, &m.ang),
            lin: self.rot(sh, &lin),
        }
    }

    /// `E v`, exact. The plane rotations are the scalar products with the full `E`, whose
    /// other entries are exact zeros and ones (`(0·a + c·b) + s·d = c·b + s·d`).
    #[inline(always)]
    pub fn rot_x(&self, sh: Shape, v: &V3<L>) -> V3<L> {
        let (c, s) = (self.e.m[0][0], self.e.m[0][1]);
        match sh {
            Shape::Identity => *v,
            Shape::X => V3 {
                x: v.x,
                y: c * v.y + s * v.z,
                z: c * v.z - s * v.y,
            },
            Shape::Y => V3 {
                x: c * v.x - s * v.z,
                y: v.y,
                z: s * v.x + c * v.z,
            },
            Shape::Z => V3 {
                x: c * v.x + s * v.y,
                y: c * v.y - s * v.x,
                z: v.z,
            },
            Shape::Full => self.e.mul_vec_x(v),
        }
    }

    /// `Eᵀ v`, exact.
    #[inline(always)]
    pub fn rot_t_x(&self, sh: Shape, v: &V3<L>) -> V3<L> {
        let (c, s) = (self.e.m[0][0], self.e.m[0][1]);
        match sh {
            Shape::Identity => *v,
            Shape::X => V3 {
                x: v.x,
                y: c * v.y - s * v.z,
                z: s * v.y + c * v.z,
            },
            Shape::Y => V3 {
                x: c * v.x + s * v.z,
                y: v.y,
                z: c * v.z - s * v.x,
            },
            Shape::Z => V3 {
                x: c * v.x - s * v.y,
                y: s * v.x + c * v.y,
                z: v.z,
            },
            Shape::Full => self.e.tr_mul_vec_x(v),
        }
    }

    /// `X m = [E ω; E (v − r × ω)]`, exact.
    #[inline(always)]
    pub fn apply_motion_x(&self, fo: Form, m: &S6<L>) -> S6<L> {
        let sh = fo.rot;
        let lin = if fo.r0 {
            m.lin
        } else {
            m.lin - self.r.cross_x(&m.ang)
        };
        S6 {
            ang: self.rot_x(sh, &m.ang),
            lin: self.rot_x(sh, &lin),
        }
    }

    /// `Xᵀ f = [Eᵀ n + r × Eᵀ f; Eᵀ f]`, exact.
    #[inline(always)]
    pub fn transpose_apply_force_x(&self, fo: Form, f: &S6<L>) -> S6<L> {
        let sh = fo.rot;
        let lin = self.rot_t_x(sh, &f.lin);
        let ang = self.rot_t_x(sh, &f.ang);
        S6 {
            ang: if fo.r0 {
                ang
            } else {
                ang + self.r.cross_x(&lin)
            },
            lin,
        }
    }

    /// `Xᵀ f = [Eᵀ n + r × Eᵀ f; Eᵀ f]` (a force from the child frame to the parent's).
    #[inline(always)]
    pub fn transpose_apply_force(&self, fo: Form, f: &S6<L>) -> S6<L> {
        let sh = fo.rot;
        let lin = self.rot_t(sh, &f.lin);
        let ang = self.rot_t(sh, &f.ang);
        S6 {
            ang: if fo.r0 {
                ang
            } else {
                ang.add_cross(&self.r, &lin)
            },
            lin,
        }
    }

    /// `Eᵀ M E` for a general `M`, exact as the scalar `e.tr_mul(&(m * e))`: `B = M E` row by
    /// row (`row_i(B) = (Eᵀ row_i(M)ᵀ)ᵀ`, each entry `(M_i0 E_0j + M_i1 E_1j) + M_i2 E_2j`),
    /// then `Eᵀ B` column by column.
    #[inline(always)]
    pub fn congruence_x(&self, sh: Shape, m: &M3<L>) -> M3<L> {
        if sh == Shape::Identity {
            return *m;
        }
        let b = M3::from_rows([
            self.rot_t_x(sh, &m.row(0)),
            self.rot_t_x(sh, &m.row(1)),
            self.rot_t_x(sh, &m.row(2)),
        ]);
        M3::from_cols([
            self.rot_t_x(sh, &b.col(0)),
            self.rot_t_x(sh, &b.col(1)),
            self.rot_t_x(sh, &b.col(2)),
        ])
    }

    /// `Eᵀ M E` of a (nearly) symmetric `M`, exact as the scalar `congruence_sym`: the full
    /// `M E`, then the six entries `i ≤ j` of `Eᵀ (M E)`, mirrored (exactly symmetric).
    #[inline(always)]
    pub fn congruence_sym_x(&self, sh: Shape, m: &M3<L>) -> M3<L> {
        if sh == Shape::Identity {
            return *m;
        }
        let b = M3::from_rows([
            self.rot_t_x(sh, &m.row(0)),
            self.rot_t_x(sh, &m.row(1)),
            self.rot_t_x(sh, &m.row(2)),
        ]);
        let c0 = self.rot_t_x(sh, &b.col(0));
        let c1 = self.rot_t_x(sh, &b.col(1));
        let c2 = self.rot_t_x(sh, &b.col(2));
        M3 {
            m: [[c0.x, c1.x, c2.x], [c1.x, c1.y, c2.y], [c2.x, c2.y, c2.z]],
        }
    }

    /// `Eᵀ S E` for a symmetric `S`.
    #[inline(always)]
    pub fn congruence_sym(&self, sh: Shape, s: &S3<L>) -> S3<L> {
        if sh == Shape::Identity {
            return *s;
        }
        let b = M3::from_rows([
            self.rot_t(sh, &s.row(0)),
            self.rot_t(sh, &s.row(1)),
            self.rot_t(sh, &s.row(2)),
        ]);
        let c0 = self.rot_t(sh, &b.col(0));
        let c1 = self.rot_t(sh, &b.col(1));
        let c2 = self.rot_t(sh, &b.col(2));
        S3 {
            xx: c0.x,
            xy: c1.x,
            xz: c2.x,
            yy: c1.y,
            yz: c2.y,
            zz: c2.z,
        }
    }
}

/// A pose of lanes (see [`crate::Pose`]): the frame's axes (the columns of its rotation R) and
/// origin p in world coordinates.
#[derive(Clone, Copy)]
pub(crate) struct PoseL<L> {
    pub c: [V3<L>; 3],
    pub p: V3<L>,
}

impl<L: Lane> PoseL<L> {
    /// The world frame itself.
    #[inline(always)]
    pub fn identity() -> Self {
        PoseL {
            c: [
                V3::splat(&[1.0, 0.0, 0.0]),
                V3::splat(&[0.0, 1.0, 0.0]),
                V3::splat(&[0.0, 0.0, 1.0]),
            ],
            p: V3::zero(),
        }
    }

    /// `R v = Σ v_m c_m`, fused.
    #[inline(always)]
    pub fn rotate(&self, v: &V3<L>) -> V3<L> {
        self.c[0]
            .scale(v.x)
            .add_scaled(&self.c[1], v.y)
            .add_scaled(&self.c[2], v.z)
    }
}

/// A rigid-body inertia of lanes (the composite inertias of the CRBA): mass, first moment,
/// rotational inertia about the frame origin (see [`crate::Inertia`]).
#[derive(Clone, Copy)]
pub(crate) struct InL<L> {
    pub m: L,
    pub h: V3<L>,
    pub i: S3<L>,
}

impl<L: Lane> InL<L> {
    /// Every lane the constant inertia `(m, h, Ī)` (`Ī` by rows; its upper triangle is read).
    #[inline(always)]
    pub fn splat(m: f64, h: &[f64; 3], i: &[[f64; 3]; 3]) -> Self {
        InL {
            m: L::splat(m),
            h: V3::splat(h),
            i: S3::splat(i),
        }
    }

    /// In the parent frame, `Xᵀ I X` for `x = B_X_A` (see [`crate::Inertia::transform_to_parent`]):
    /// `h_A = h' + m r`, `Ī_A = Ī' − [r]×[h']× − [h_A]×[r]×`, which with
    /// `[a]×[b]× = b aᵀ − (a·b) 1` is the symmetric `Ī' − h' rᵀ − r h_Aᵀ + (r·h' + r·h_A) 1`.
    #[inline(always)]
    pub fn transform_to_parent(&self, fo: Form, x: &XL<L>) -> InL<L> {
        let sh = fo.rot;
        let hp = x.rot_t(sh, &self.h);
        let ib = x.congruence_sym(sh, &self.i);
        if fo.r0 {
            return InL {
                m: self.m,
                h: hp,
                i: ib,
            };
        }
        let r = &x.r;
        let ha = r.scale(self.m) + hp;
        let d = r.dot(&hp) + r.dot(&ha);
        // t_ij = h'_i r_j + r_i h_A,j (symmetric).
        let (p, a) = (&hp, &ha);
        InL {
            m: self.m,
            h: ha,
            i: S3 {
                xx: ib.xx - p.x.mul_add(r.x, r.x * a.x) + d,
                xy: ib.xy - p.x.mul_add(r.y, r.x * a.y),
                xz: ib.xz - p.x.mul_add(r.z, r.x * a.z),
                yy: ib.yy - p.y.mul_add(r.y, r.y * a.y) + d,
                yz: ib.yz - p.y.mul_add(r.z, r.y * a.z),
                zz: ib.zz - p.z.mul_add(r.z, r.z * a.z) + d,
            },
        }
    }

    #[inline(always)]
    pub fn add_assign(&mut self, o: &InL<L>) {
        self.m += o.m;
        self.h += o.h;
        self.i.add_assign(&o.i);
    }

    /// `I m = [Ī ω + h × v; m v − h × ω]`.
    #[inline(always)]
    pub fn mul_motion(&self, mo: &S6<L>) -> S6<L> {
        S6 {
            ang: self.i.mul_vec(&mo.ang).add_cross(&self.h, &mo.lin),
            lin: mo.lin.scale(self.m).sub_cross(&self.h, &mo.ang),
        }
    }
}

/// An articulated-body inertia `[A H; Hᵀ M]` of lanes (see [`crate::ArticulatedInertia`]),
/// all three blocks stored in full as in the scalar type: `A − U Uᵀ/d` is not exactly symmetric
/// in floating point (`(n_i/d) n_j ≠ (n_j/d) n_i`), and the scalar code carries the difference.
/// Every operation is exact (see the module documentation).
#[derive(Clone, Copy)]
pub(crate) struct AbL<L> {
    pub a: M3<L>,
    pub h: M3<L>,
    pub m: M3<L>,
}

impl<L: Lane> AbL<L> {
    /// `[A ω + H v; Hᵀ ω + M v]`.
    #[inline(always)]
    pub fn mul_motion(&self, mo: &S6<L>) -> S6<L> {
        S6 {
            ang: self.a.mul_vec_x(&mo.ang) + self.h.mul_vec_x(&mo.lin),
            lin: self.h.tr_mul_vec_x(&mo.ang) + self.m.mul_vec_x(&mo.lin),
        }
    }

    /// `self − U Uᵀ / d` (eq. 7.40) with `inv_d = 1/d`: `A_ij −= (n_i/d) n_j`,
    /// `H_ij −= (n_i/d) f_j`, `M_ij −= (f_i/d) f_j`.
    #[inline(always)]
    pub fn sub_outer(&mut self, u: &S6<L>, inv_d: L) {
        let nd = u.ang.scale(inv_d);
        let fd = u.lin.scale(inv_d);
        let (n, f) = (&u.ang, &u.lin);
        for i in 0..3 {
            let (ndi, fdi) = (nd.get(i), fd.get(i));
            for j in 0..3 {
                self.a.m[i][j] -= ndi * n.get(j);
                self.h.m[i][j] -= ndi * f.get(j);
                self.m.m[i][j] -= fdi * f.get(j);
            }
        }
    }

    /// `Xᵀ I X` for `x = B_X_A`: with the blocks rotated (`A' = EᵀAE`, …) and `R = [r]×`,
    /// `M_A = M'`, `H_A = H' + R M'`, `A_A = A' − H'R − (H'R)ᵀ − R M' R` (the scalar
    /// `transform_to_parent`, operation by operation).
    #[inline(always)]
    pub fn transform_to_parent(&self, fo: Form, x: &XL<L>) -> AbL<L> {
        let sh = fo.rot;
        let a = x.congruence_sym_x(sh, &self.a);
        let h = x.congruence_x(sh, &self.h);
        let m = x.congruence_sym_x(sh, &self.m);
        if fo.r0 {
            return AbL { a, h, m };
        }
        let r = &x.r;
        // Rows of H'R: row_i(H') × r. Columns of RM': r × col_j(M').
        let hr = M3::from_rows([
            h.row(0).cross_x(r),
            h.row(1).cross_x(r),
            h.row(2).cross_x(r),
        ]);
        let rm = M3::from_cols([
            r.cross_x(&m.col(0)),
            r.cross_x(&m.col(1)),
            r.cross_x(&m.col(2)),
        ]);
        // Rows of RM'R: row_i(RM') × r (only the diagonal and above are used).
        let rmr = [
            rm.row(0).cross_x(r),
            rm.row(1).cross_x(r),
            rm.row(2).cross_x(r),
        ];
        #[inline(always)]
        fn entry<L: Lane>(a: &M3<L>, hr: &M3<L>, rmr: &[V3<L>; 3], i: usize, j: usize) -> L {
            a.m[i][j] - hr.m[i][j] - hr.m[j][i] - rmr[i].get(j)
        }
        let (s00, s01, s02) = (
            entry(&a, &hr, &rmr, 0, 0),
            entry(&a, &hr, &rmr, 0, 1),
            entry(&a, &hr, &rmr, 0, 2),
        );
        let (s11, s12, s22) = (
            entry(&a, &hr, &rmr, 1, 1),
            entry(&a, &hr, &rmr, 1, 2),
            entry(&a, &hr, &rmr, 2, 2),
        );
        AbL {
            a: M3 {
                m: [[s00, s01, s02], [s01, s11, s12], [s02, s12, s22]],
            },
            h: h.add(&rm),
            m,
        }
    }

    #[inline(always)]
    pub fn add_assign(&mut self, o: &AbL<L>) {
        self.a = self.a.add(&o.a);
        self.h = self.h.add(&o.h);
        self.m = self.m.add(&o.m);
    }
}
