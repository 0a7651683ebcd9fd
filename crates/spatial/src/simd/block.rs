//! Groups and blocks: gathering a group's inputs from the row-major batch, running a kernel on
//! it, scattering its outputs, and the `#[target_feature]` entry points that run whole blocks
//! (the lane side of [`crate::batch`]).
use super::aba::aba;
use super::crba::crba;
use super::data::Lanes;
use super::derivatives::{aba_derivatives, rnea_derivatives, DerivLanes};
use super::joint::sin_cos_all;
use super::ltdl::ltdl_solve;
use super::model::DenseMap;
use super::rnea::rnea;
use super::Kernel;
use super::Scalar;
use crate::error::BatchError;
use crate::real::lane::Lane;

/// `dst[i] = lane l of sample l's row`: gathers `n` lanes from `W` consecutive rows.
#[inline(always)]
pub(super) fn gather<L: Lane>(dst: &mut [L], src: &[f64], s0: usize, n: usize) {
    let rows = &src[s0 * n..(s0 + L::WIDTH) * n];
    let blocks = dst.len() / 4;
    for c in 0..blocks {
        let v = L::load_transposed4(&rows[4 * c..], n);
        dst[4 * c..4 * c + 4].copy_from_slice(&v);
    }
    for (i, d) in dst.iter_mut().enumerate().skip(4 * blocks) {
        *d = L::strided(&rows[i..], n);
    }
}

/// The inverse of [`gather`]: `src[i]`'s lane `l` to `dst[l · n + i]`, for `W` rows of `n`.
#[inline(always)]
pub(super) fn scatter<L: Lane>(src: &[L], dst: &mut [f64], n: usize) {
    let dst = &mut dst[..L::WIDTH * n];
    let blocks = src.len() / 4;
    for c in 0..blocks {
        let v = [src[4 * c], src[4 * c + 1], src[4 * c + 2], src[4 * c + 3]];
        L::store_transposed4(&v, &mut dst[4 * c..], n);
    }
    for (i, v) in src.iter().enumerate().skip(4 * blocks) {
        for l in 0..L::WIDTH {
            dst[l * n + i] = v.lane(l);
        }
    }
}

/// The dense n × n H of every lane from the compact `h` (whose last lane is zero) into the `W`
/// sample rows of `dst` (`n²` values each), 4 consecutive entries at a time: one 4 × 4
/// transpose per 4 samples, or plain zeros for the blocks outside the pattern (no dense
/// intermediate: the output is written once, in order).
#[inline(always)]
pub(super) fn scatter_h<L: Lane>(map: &DenseMap, h: &[L], dst: &mut [f64]) {
    let nn = map.n * map.n;
    let dst = &mut dst[..L::WIDTH * nn];
    let full = nn / 4;
    let (src, zero4) = (&map.src[..], &map.zero4[..]);
    // Every index of `src` is at most the compact H's length, whose extra last lane is zero
    // (by construction in `DenseMap::new` and `Lanes::new`).
    assert!(h.len() > map.zero && src.len() == nn && zero4.len() == full);
    let p = dst.as_mut_ptr();
    for c in 0..full {
        // SAFETY: c < nn/4, so the writes `l · nn + 4c + j` (l < W, j < 4) are inside `dst`
        // (W · nn values); the indices of `src` are below h.len() (asserted above).
        unsafe {
            let q = p.add(4 * c);
            if *zero4.get_unchecked(c) {
                L::store_zero4_raw(q, nn);
            } else {
                let s = src.get_unchecked(4 * c..4 * c + 4);
                let v = [
                    *h.get_unchecked(s[0] as usize),
                    *h.get_unchecked(s[1] as usize),
                    *h.get_unchecked(s[2] as usize),
                    *h.get_unchecked(s[3] as usize),
                ];
                L::store_transposed4_raw(&v, q, nn);
            }
        }
    }
    for e in 4 * full..nn {
        let v = h[src[e] as usize];
        for l in 0..L::WIDTH {
            dst[l * nn + e] = v.lane(l);
        }
    }
}

/// One group of `W` samples from `s0`; `out` holds their `W` output rows. False when a pivot
/// was singular in some lane (nothing useful written).
#[inline(always)]
pub(super) fn group<L: Lane>(
    ws: &mut Lanes<L>,
    kernel: Kernel,
    inputs: &[&[f64]],
    s0: usize,
    out: &mut [f64],
) -> bool {
    let n = ws.k.dof();
    gather(&mut ws.q, inputs[0], s0, n);
    if inputs.len() > 1 {
        gather(&mut ws.qd, inputs[1], s0, n);
    }
    if inputs.len() > 2 {
        gather(&mut ws.q3, inputs[2], s0, n);
    }
    match kernel {
        Kernel::Rnea => rnea::<L, true>(ws, true, true),
        Kernel::NonlinearEffects => rnea::<L, true>(ws, true, false),
        Kernel::Gravity => rnea::<L, true>(ws, false, false),
        Kernel::MassMatrix => {
            sin_cos_all(ws);
            crba(ws);
            scatter_h(&ws.dense, &ws.h, out);
            return true;
        }
        Kernel::ForwardAba => {
            if !aba(ws) {
                return false;
            }
        }
        Kernel::ForwardCrba => {
            // C fused: the CRBA's H is not the scalar one bit for bit anyway. One sin/cos pass
            // for both.
            sin_cos_all(ws);
            rnea::<L, false>(ws, true, false);
            for (c, t) in ws.tau.iter_mut().zip(&ws.q3) {
                *c = *t - *c;
            }
            crba(ws);
            if !ltdl_solve(ws) {
                return false;
            }
        }
        Kernel::RneaDerivatives | Kernel::AbaDerivatives => {
            if ws.deriv.is_none() {
                ws.deriv = Some(DerivLanes::new(&ws.k));
            }
            if kernel == Kernel::RneaDerivatives {
                rnea_derivatives(ws);
            } else if !aba_derivatives(ws) {
                return false;
            }
            let out3 = &ws.deriv.as_ref().expect("made above").out;
            scatter(out3, out, 3 * n * n);
            return true;
        }
    }
    scatter(&ws.tau, out, n);
    true
}

/// Every whole group of a block (`out` = the block's rows, `first` = the index of its first
/// sample in `inputs`); a group with a singular pivot in some lane is redone sample by sample
/// by `scalar`, which reports the first failing sample exactly as a loop of single calls would.
/// Returns the number of samples done (the rest, fewer than a group, is the caller's).
#[inline(always)]
pub(super) fn run_block<L: Lane>(
    ws: &mut Lanes<L>,
    kernel: Kernel,
    inputs: &[&[f64]],
    first: usize,
    out: &mut [f64],
    n_out: usize,
    scalar: &mut Scalar<'_>,
) -> Result<usize, BatchError> {
    if n_out == 0 {
        return Ok(0);
    }
    let w = L::WIDTH;
    let groups = out.len() / n_out / w;
    for (g, rows) in out.chunks_exact_mut(w * n_out).take(groups).enumerate() {
        let s0 = first + g * w;
        if !group(ws, kernel, inputs, s0, rows) {
            for (l, row) in rows.chunks_exact_mut(n_out).enumerate() {
                scalar(s0 + l, row)?;
            }
        }
    }
    Ok(groups * w)
}

macro_rules! entry {
    ($name:ident, $lane:ty) => {
        /// [`run_block`] for this lane type, compiled for AVX2 + FMA.
        ///
        /// # Safety
        /// The CPU must support AVX2 and FMA.
        #[target_feature(enable = "avx2,fma")]
        pub(crate) unsafe fn $name(
            ws: &mut Lanes<$lane>,
            kernel: Kernel,
            inputs: &[&[f64]],
            first: usize,
            out: &mut [f64],
            n_out: usize,
            scalar: &mut Scalar<'_>,
        ) -> Result<usize, BatchError> {
            run_block(ws, kernel, inputs, first, out, n_out, scalar)
        }
    };
}

entry!(run_block_x4, crate::real::lane::F64x4);
entry!(run_block_x8, crate::real::lane::F64x8);
