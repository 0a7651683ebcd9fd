//! The measurement behind docs/ARCHITECTURE.md's decision "Writing an algorithm once for both
//! paths": the lane kernels of this module run per call with the 1-wide lane type
//! [`F64x1`] (a plain `f64`), so that the per-call RNEA and ABA could be the `W = 1` instance
//! of the batch kernels instead of hand-kept copies. Compiled without a target feature (no AVX
//! needed: `F64x1` uses none). Not an API: `crates/spatial/benches/generic_kernels.rs` times it
//! against [`crate::rnea`] and [`crate::aba`], and `tests/simd.rs` checks it gives their bits.
use super::aba::aba;
use super::data::Lanes;
use super::rnea::rnea;
use crate::model::Model;
use crate::real::lane::F64x1;
use alloc::vec;
use alloc::vec::Vec;

/// The lane workspace of one model at width 1, with a plain output buffer.
pub struct GenericKernels {
    ws: Lanes<F64x1>,
    out: Vec<f64>,
}

impl GenericKernels {
    /// The workspace of `model` (fixed base).
    pub fn new(model: &Model) -> Self {
        let ws = Lanes::new(model);
        let n = model.dof();
        GenericKernels {
            ws,
            out: vec![0.0; n],
        }
    }

    fn load(&mut self, q: &[f64], qd: &[f64], third: &[f64]) {
        let n = self.out.len();
        assert!(
            q.len() == n && qd.len() == n && third.len() == n,
            "length of q, q̇ or the third input"
        );
        for i in 0..n {
            self.ws.q[i] = F64x1(q[i]);
            self.ws.qd[i] = F64x1(qd[i]);
            self.ws.q3[i] = F64x1(third[i]);
        }
    }

    fn store(&mut self) -> &[f64] {
        for (o, t) in self.out.iter_mut().zip(&self.ws.tau) {
            *o = t.0;
        }
        &self.out
    }

    /// τ = RNEA(q, q̇, q̈) by the lane kernel (exact form: the scalar operations in their order).
    pub fn rnea(&mut self, q: &[f64], qd: &[f64], qdd: &[f64]) -> &[f64] {
        self.load(q, qd, qdd);
        rnea::<F64x1, true>(&mut self.ws, true, true);
        self.store()
    }

    /// q̈ = ABA(q, q̇, τ) by the lane kernel; `None` at a singular pivot.
    pub fn aba(&mut self, q: &[f64], qd: &[f64], tau: &[f64]) -> Option<&[f64]> {
        self.load(q, qd, tau);
        if !aba(&mut self.ws) {
            return None;
        }
        Some(self.store())
    }
}
