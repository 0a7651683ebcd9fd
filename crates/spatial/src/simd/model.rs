//! What the lane kernels read from a [`Model`]: a flat copy per body of its joint, placement,
//! inertia and topology ([`BodyK`]), the same in the canonical frames of the CRBA ([`CanonK`]),
//! and the layout of the compact joint-space inertia (the lane counterpart of the model's
//! precomputed arrays, `crate::model`).
use super::algebra::{Form, Shape};
use crate::algebra::Inertia;
use crate::algebra::Transform;
use crate::model::AxisCase;
use crate::model::Joint;
use crate::model::JointKind;
use crate::model::Model;
use alloc::vec;
use alloc::vec::Vec;

/// No parent (a body attached to the root).
pub(super) const NONE: usize = usize::MAX;
/// `BodyK::axis` of a joint axis that is not ±x, ±y or ±z.
pub(super) const GENERAL: usize = 3;

/// The per-body constants of the lane algorithms.
#[derive(Clone, Debug)]
pub(crate) struct BodyK {
    pub(super) parent: usize,
    pub(super) revolute: bool,
    /// 0, 1, 2 for an axis ±x, ±y, ±z (the model's fast paths), [`GENERAL`] otherwise.
    pub(super) axis: usize,
    /// ±1 for an aligned axis, 1 otherwise.
    pub(super) sign: f64,
    /// The unit axis.
    pub(super) u: [f64; 3],
    pub(super) shape: Shape,
    /// The shape with "zero translation" (revolute joints placed at the parent's origin).
    pub(super) form: Form,
    /// The placement `X_tree`: rotation rows and translation.
    pub(super) tree_e: [[f64; 3]; 3],
    pub(super) tree_r: [f64; 3],
    pub(super) mass: f64,
    pub(super) h: [f64; 3],
    pub(super) rot: [[f64; 3]; 3],
    pub(super) tol: f64,
    /// Offset of row i in the compact H / LᵀDL storage, and its length `depth(i)`.
    pub(super) row: usize,
    pub(super) depth: usize,
}

/// The kinds of placement translation `r` of the fast path (the O of `5 K + O`, see
/// [`AxisCase`]): 0, 1, 2 for `r = r_m e_m` along that axis, and these two.
pub(super) const OFFSET_ZERO: usize = AxisCase::OFFSET_ZERO;
pub(super) const OFFSET_GENERAL: usize = AxisCase::OFFSET_GENERAL;

/// The per-body constants of the lane CRBA: the body in its canonical frame
/// ([`crate::model::CanonicalBody`]).
#[derive(Clone, Debug)]
pub(crate) struct CanonK {
    /// The canonical joint, placement and inertia (and the body's topology, as in `bodies`).
    pub(super) b: BodyK,
    /// The code of `CanonicalBody::case` ([`AxisCase`]): `5 K + O` for a revolute joint about
    /// `σ e_K` with no placement rotation and a placement translation of kind O (`OFFSET_*`, or
    /// the axis m of `r = r_m e_m`), the fast path; [`AxisCase::GENERAL`]'s otherwise.
    pub(super) case: usize,
    /// σ = −1 (fast path).
    pub(super) neg: bool,
    /// No children: the composite inertia is the body's own.
    pub(super) leaf: bool,
    /// For the last child of a parent, the first that the CRBA's leaves-to-root pass reaches,
    /// the parent's own inertia (mass, first moment, rotational rows), which it adds its share
    /// to; `None` for the other bodies.
    pub(super) first: Option<InertiaK>,
}

/// A constant rigid-body inertia (mass, first moment, rotational inertia rows).
#[derive(Clone, Debug)]
pub(super) struct InertiaK {
    pub(super) mass: f64,
    pub(super) h: [f64; 3],
    pub(super) rot: [[f64; 3]; 3],
}

/// What the lane algorithms read from a [`Model`].
#[derive(Clone, Debug)]
pub(crate) struct ModelK {
    pub(super) bodies: Vec<BodyK>,
    /// The same bodies in their canonical frames (the CRBA).
    pub(super) canon: Vec<CanonK>,
    pub(super) gravity: [f64; 3],
    /// For every entry of the compact H, its column (the ancestor index).
    pub(super) col: Vec<usize>,
    /// For every body, one past the end of its row in the compact H (`row + depth`), in a
    /// dense array for the LᵀDL's inner loop.
    pub(super) row_end: Vec<usize>,
}

/// Where the dense n × n H (the mass-matrix output) takes its entries from.
#[derive(Clone, Debug, Default)]
pub(crate) struct DenseMap {
    pub(super) n: usize,
    /// The largest index in `src`: the compact H's extra lane, which stays zero.
    pub(super) zero: usize,
    /// For every entry of the dense H (row-major), its index in the compact H, or the index of
    /// the compact H's last lane, which stays zero, outside the pattern.
    pub(super) src: Vec<u32>,
    /// For every block of 4 consecutive dense entries, whether all are outside the pattern.
    pub(super) zero4: Vec<bool>,
}

impl DenseMap {
    pub(super) fn new(k: &ModelK) -> DenseMap {
        let n = k.dof();
        let zero = u32::try_from(k.col.len()).expect("compact H fits u32 indices");
        let mut src = vec![zero; n * n];
        for (i, b) in k.bodies.iter().enumerate() {
            for t in 0..b.depth {
                let j = k.col[b.row + t];
                src[i * n + j] = (b.row + t) as u32;
                src[j * n + i] = (b.row + t) as u32;
            }
        }
        let zero4 = src
            .chunks_exact(4)
            .map(|c| c.iter().all(|&e| e == zero))
            .collect();
        DenseMap {
            n,
            zero: zero as usize,
            src,
            zero4,
        }
    }
}

pub(super) fn rows(m: &nalgebra::Matrix3<f64>) -> [[f64; 3]; 3] {
    [
        [m.m11, m.m12, m.m13],
        [m.m21, m.m22, m.m23],
        [m.m31, m.m32, m.m33],
    ]
}

impl BodyK {
    /// Body `i` of `model` with this joint, placement and inertia (its own or the canonical
    /// ones) and its row `row..row + depth` of the compact H.
    pub(super) fn new(
        model: &Model,
        i: usize,
        (joint, placement, inertia): (&Joint, &Transform, &Inertia),
        row: usize,
        depth: usize,
    ) -> BodyK {
        let u = joint.axis();
        // The same test as the joint's own fast-path detection.
        let (axis, sign) = match (u.x, u.y, u.z) {
            (x, y, z) if y == 0.0 && z == 0.0 && x.abs() == 1.0 => (0, x),
            (x, y, z) if x == 0.0 && z == 0.0 && y.abs() == 1.0 => (1, y),
            (x, y, z) if x == 0.0 && y == 0.0 && z.abs() == 1.0 => (2, z),
            _ => (GENERAL, 1.0),
        };
        let revolute = joint.kind() == JointKind::Revolute;
        let plain = placement.rotation == nalgebra::Matrix3::identity();
        let shape = match (revolute, plain, axis) {
            (true, true, 0) => Shape::X,
            (true, true, 1) => Shape::Y,
            (true, true, 2) => Shape::Z,
            (false, true, _) => Shape::Identity,
            _ => Shape::Full,
        };
        let t = &placement.translation;
        let h = &inertia.first_moment;
        BodyK {
            parent: model.parents[i],
            revolute,
            axis,
            sign,
            u: [u.x, u.y, u.z],
            shape,
            form: Form {
                rot: shape,
                r0: revolute && *t == nalgebra::Vector3::zeros(),
            },
            tree_e: rows(&placement.rotation),
            tree_r: [t.x, t.y, t.z],
            mass: inertia.mass,
            h: [h.x, h.y, h.z],
            rot: rows(&inertia.rotational),
            tol: model.pivot_tolerance(i),
            row,
            depth,
        }
    }
}

impl ModelK {
    pub(crate) fn new(model: &Model) -> ModelK {
        let n = model.dof();
        let mut bodies = Vec::with_capacity(n);
        let mut canon = Vec::with_capacity(n);
        let mut col = Vec::new();
        for (i, (b, c)) in model.bodies.iter().zip(&model.canonical).enumerate() {
            // Row i: i, then its ancestors nearest first (`Model::ancestors`).
            let row = col.len();
            col.push(i);
            let anc = &model.ancestors[model.ancestor_offset[i]..model.ancestor_offset[i + 1]];
            col.extend_from_slice(anc);
            let depth = col.len() - row;
            debug_assert_eq!(depth, model.depth(i));
            bodies.push(BodyK::new(
                model,
                i,
                (&b.joint, &b.placement, &b.inertia),
                row,
                depth,
            ));
            let cb = BodyK::new(model, i, (&c.joint, &c.placement, &c.inertia), row, depth);
            // The lane fast path is the scalar one (`CanonicalBody::case`).
            debug_assert_eq!(
                c.case.axis().is_some(),
                matches!(cb.shape, Shape::X | Shape::Y | Shape::Z)
            );
            let (case, neg) = (c.case.0, c.case.axis().is_some() && c.sigma < 0.0);
            canon.push(CanonK {
                b: cb,
                case,
                neg,
                leaf: true,
                first: None,
            });
        }
        // Children come after their parent: the last one to claim a parent is its last child.
        for i in (0..n).rev() {
            if let Some(p) = model.parent(i) {
                if canon[p].leaf {
                    canon[p].leaf = false;
                    let bp = &canon[p].b;
                    canon[i].first = Some(InertiaK {
                        mass: bp.mass,
                        h: bp.h,
                        rot: bp.rot,
                    });
                }
            }
        }
        let g = model.gravity;
        let row_end = bodies.iter().map(|b| b.row + b.depth).collect();
        ModelK {
            bodies,
            canon,
            gravity: [g.x, g.y, g.z],
            col,
            row_end,
        }
    }

    pub(super) fn dof(&self) -> usize {
        self.bodies.len()
    }
}
