//! The lane workspace of one batch task: the lane counterpart of [`crate::Data`].
use super::algebra::{AbL, InL, PoseL, S6, XL};
use super::derivatives::DerivLanes;
use super::model::{DenseMap, ModelK};
use crate::model::Model;
use crate::real::lane::Lane;
use alloc::vec;
use alloc::vec::Vec;

/// The lane workspace (the lane [`crate::Data`]) of one rayon task.
pub(crate) struct Lanes<L> {
    pub(super) k: ModelK,
    /// Gathered inputs: q, q̇, and q̈ or τ.
    pub(super) q: Vec<L>,
    pub(super) qd: Vec<L>,
    pub(super) q3: Vec<L>,
    /// `(sin q, cos q)` of every joint (see `sin_cos_all`).
    pub(super) sc: Vec<(L, L)>,
    pub(super) x: Vec<XL<L>>,
    pub(super) v: Vec<S6<L>>,
    pub(super) a: Vec<S6<L>>,
    pub(super) f: Vec<S6<L>>,
    pub(super) tau: Vec<L>,
    pub(super) h: Vec<L>,
    /// Where the dense mass-matrix output takes its entries from.
    pub(super) dense: DenseMap,
    pub(super) comp: Vec<InL<L>>,
    /// The CRBA's world poses of the canonical body frames and world motion subspaces.
    pub(super) pose: Vec<PoseL<L>>,
    pub(super) sw: Vec<S6<L>>,
    pub(super) art: Vec<AbL<L>>,
    pub(super) pa: Vec<S6<L>>,
    pub(super) c: Vec<S6<L>>,
    pub(super) uf: Vec<S6<L>>,
    pub(super) d: Vec<L>,
    pub(super) u: Vec<L>,
    /// The derivative kernels' buffers, made by their first group.
    pub(super) deriv: Option<DerivLanes<L>>,
}

/// An all-zero value of a plain aggregate of lanes.
pub(super) fn zeroed<T: Copy>() -> T {
    // SAFETY: only used for the lane types and aggregates of them (structs and arrays of
    // `__m256d`), for which all-zero bits are the value 0.0 in every lane.
    unsafe { core::mem::zeroed() }
}

impl<L: Lane> Lanes<L> {
    pub(crate) fn new(model: &Model) -> Self {
        let k = ModelK::new(model);
        let dense = DenseMap::new(&k);
        let n = k.dof();
        let nh = k.col.len();
        Lanes {
            k,
            q: vec![zeroed(); n],
            qd: vec![zeroed(); n],
            q3: vec![zeroed(); n],
            sc: vec![zeroed(); n],
            x: vec![zeroed(); n],
            v: vec![zeroed(); n],
            a: vec![zeroed(); n],
            f: vec![zeroed(); n],
            tau: vec![zeroed(); n],
            // One more lane, always zero: the dense H's entries outside the pattern.
            h: vec![zeroed(); nh + 1],
            dense,
            comp: vec![zeroed(); n],
            pose: vec![zeroed(); n],
            sw: vec![zeroed(); n],
            art: vec![zeroed(); n],
            pa: vec![zeroed(); n],
            c: vec![zeroed(); n],
            uf: vec![zeroed(); n],
            d: vec![zeroed(); n],
            u: vec![zeroed(); n],
            deriv: None,
        }
    }
}
