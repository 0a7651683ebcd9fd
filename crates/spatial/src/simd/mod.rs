//! Several samples at once in SIMD lanes: the engine of [`crate::batch`] on x86-64 CPUs with
//! AVX2 and FMA.
//!
//! # Design
//! - **Structure of arrays across samples.** A lane value holds one `f64` of each of `W`
//!   samples (`W` = 4: one AVX register; `W` = 8: two, for more independent work per
//!   instruction). The spatial algebra is rebuilt on lanes (`spatial.rs`: 3-vectors and 3×3
//!   matrices of lanes, spatial vectors, transforms, rigid-body and articulated inertias) and
//!   the algorithms on top of it (`kernels.rs`: RNEA, CRBA, the sparse LᵀDL factorisation and
//!   solve, FD through CRBA + LᵀDL, and ABA — Featherstone's Tables 5.1, 6.2, 6.3/6.4 and 7.1).
//!   Every lane shares the model, so the topology, joint kinds and axes are read once per body
//!   for all `W` samples and every branch is uniform across lanes.
//! - **Structure-aware inner loops.** Per body, the transform's rotation is stored and applied
//!   as a plane rotation (cos, sin) when the joint is revolute about ±x/±y/±z and its placement
//!   does not rotate, and the cross products with the placement's offset are skipped when it
//!   is zero; H is kept in a compact ancestor-row layout that the LᵀDL factorises in place
//!   (fused with the first triangular solve). The CRBA is the scalar one's formulation on the
//!   canonical body frames: world poses root to leaves (a joint about a coordinate axis turns
//!   two columns of its parent's rotation), composite inertias leaves to root in body
//!   coordinates (a one-plane congruence), and every entry of H an independent dot product
//!   `S_jᵀ F_k` of world-frame vectors written straight into the compact row, with one case
//!   dispatch per body and pass (axis × kind of placement offset, or general) inside which
//!   every index is a constant (see `kernels.rs`).
//! - **Same roundings where it is cheap.** The RNEA (τ, C, G) and the ABA (q̈) perform the scalar
//!   algorithms' operations in the scalar order, without FMA (rustc never contracts, and
//!   nalgebra's small products have a fixed order; see `spatial.rs`), and `sin`/`cos` come from
//!   the polynomial of `trig.rs`, which the per-call path uses too: their lanes are the scalar
//!   results **bit for bit**. The CRBA follows the scalar CRBA's formulation but with FMAs and
//!   in the compact H, so it rounds differently: H within `1e−13 ‖H‖max` (≈ 13 ε measured),
//!   and the CRBA forward dynamics (its C by the fused RNEA, which shares the CRBA's sin/cos
//!   pass) within 1e−13 as a normwise backward error of `H q̈ = τ − C` (and the forward error
//!   that allows, scaled by κ∞(H)); see `tests/simd.rs`.
//! - **Runtime dispatch.** [`active_backend`] checks AVX2 and FMA once per batch call; the
//!   block functions are compiled with `#[target_feature(enable = "avx2,fma")]`. On other CPUs
//!   (or other architectures) the batch runs the scalar loop, unchanged.
//! - **Blocks and tails.** `batch` keeps its rayon blocks of 64 samples (a multiple of both
//!   widths); each rayon task takes a scalar [`Data`](crate::Data) and a lane workspace from
//!   its thread (kept from the thread's previous batch task when that was on the same model
//!   and backend, else built) and runs its blocks with them; a block's
//!   samples are gathered from the row-major inputs `W` at a time, and the last `< W` samples of
//!   the batch go through the scalar path.
//! - **Singular pivots.** When a pivot `D_i` of the ABA or the LᵀDL is not above the joint's
//!   tolerance in some lane, the whole group is redone sample by sample by the scalar path,
//!   which returns the first failing sample and names the joint exactly as the loop would. (The
//!   ABA's pivots are the scalar ones bit for bit; an LᵀDL pivot within rounding of its
//!   tolerance may be judged differently by the two paths.)
//! - **The mass-matrix output** (n² values per sample) is written once, in order, straight
//!   from the compact H: 4 consecutive entries of every lane at a time, transposed in registers
//!   into the samples' rows, zeros for the blocks outside the pattern. (Streaming stores,
//!   staging, and spreading the stores over the next group's computation were all measured
//!   slower on the 2-core EPYC VM, whose plain and streaming write bandwidths are the same:
//!   a plain sequential write of the 42 MB output of 10,000 samples takes 175–200 ns per
//!   4.2 KB sample on one thread and 120–150 ns on two, so the 8-lane CRBA, ≈ 230 ns of
//!   computation per sample, spends about half its time writing.)
//!
//! [`force_backend`] overrides the choice (tests and benchmarks: scalar vs lanes, 4 vs 8).
//! `Auto` picks 8 lanes: on the 23-DoF humanoid it runs fewer instructions per sample than 4,
//! or for the RNEA about as many (callgrind, N = 10,000, 1 thread, `examples/count_batch.rs`:
//! RNEA ≈ 3.9k, CRBA ≈ 3.2k with the n² output, FD-CRBA ≈ 7.1k, ABA ≈ 8.2k; 4 lanes 3.8k,
//! 4.1k, 9.2k, 8.5k).
//!
//! AVX-512 (one register per 8 lanes, 32 registers) removes most of the register spills of the
//! 8-lane code, but its intrinsics and `target_feature` need Rust 1.89, above the workspace's
//! `rust-version` (1.80), and a prototype (session 4: the 8-lane type as one `__m512d`, the same
//! kernels, RNEA and ABA still bit for bit) ran no faster on the 2-core EPYC VM, whose 512-bit
//! operations are two 256-bit halves: 1-thread CPU time per sample over 4 alternating runs
//! RNEA 325–384 ns against 326–376 with AVX2, ABA 732–1,003 against 741–1,039, the CRBA slower.
use crate::batch::BatchError;
use crate::model::Model;
use core::sync::atomic::{AtomicU8, Ordering};

#[cfg(target_arch = "x86_64")]
mod kernels;
#[cfg(target_arch = "x86_64")]
mod lane;
#[cfg(target_arch = "x86_64")]
mod spatial;
pub(crate) mod trig;

/// `out[i] = (sin q[i], cos q[i])` for `i < min(len)`: the per-call sin/cos pass of the
/// algorithms, with the polynomial of the lanes (`trig.rs`), so that a configuration gets the
/// same bits as in a batch lane. Four joints at a time in AVX registers on CPUs with AVX2 and
/// FMA (checked at run time, cached), otherwise the same operations on scalars with
/// `f64::mul_add` (bit-identical). Allocates nothing.
#[inline]
pub(crate) fn sin_cos_slice(q: &[f64], out: &mut [(f64, f64)]) {
    #[cfg(target_arch = "x86_64")]
    if lanes_supported() {
        // SAFETY: AVX2 and FMA were detected.
        return unsafe { trig::sin_cos_slice_avx2(q, out) };
    }
    for (o, &x) in out.iter_mut().zip(q) {
        *o = trig::sin_cos_f64(x);
    }
}

/// How the batch functions evaluate their samples.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Backend {
    /// The fastest the CPU supports (the default).
    Auto,
    /// A loop of single scalar calls (bit-identical to calling the algorithms one by one).
    Scalar,
    /// 4 samples per group (AVX2 + FMA).
    Lanes4,
    /// 8 samples per group (AVX2 + FMA, two registers per lane value).
    Lanes8,
}

/// 0 = no override.
static FORCED: AtomicU8 = AtomicU8::new(0);

fn code(b: Backend) -> u8 {
    match b {
        Backend::Auto => 0,
        Backend::Scalar => 1,
        Backend::Lanes4 => 2,
        Backend::Lanes8 => 3,
    }
}

/// Makes every later batch call of the process use `backend` (`Auto` restores the default).
/// A lane backend the CPU cannot run falls back to the scalar loop. For tests and benchmarks;
/// it is process-wide, so concurrent callers must agree.
#[doc(hidden)]
pub fn force_backend(backend: Backend) {
    FORCED.store(code(backend), Ordering::Relaxed);
}

/// True when this CPU can run the lane backends.
pub fn lanes_supported() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// The backend the batch functions use now: the override of [`force_backend`] if any, else the
/// fastest supported; never a lane backend the CPU cannot run.
pub fn active_backend() -> Backend {
    let wanted = match FORCED.load(Ordering::Relaxed) {
        1 => Backend::Scalar,
        2 => Backend::Lanes4,
        3 => Backend::Lanes8,
        _ => Backend::Auto,
    };
    if wanted == Backend::Scalar || !lanes_supported() {
        return Backend::Scalar;
    }
    match wanted {
        Backend::Auto => Backend::Lanes8,
        b => b,
    }
}

/// Which batch function a block computes (see `kernels::Kernel`).
#[cfg(target_arch = "x86_64")]
pub(crate) use kernels::Kernel;

/// Which batch function a block computes.
#[cfg(not(target_arch = "x86_64"))]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[allow(dead_code)]
pub(crate) enum Kernel {
    Rnea,
    NonlinearEffects,
    Gravity,
    MassMatrix,
    ForwardAba,
    ForwardCrba,
}

/// The scalar path for one sample: `(sample index, its output row)`.
pub(crate) type Scalar<'a> = dyn FnMut(usize, &mut [f64]) -> Result<(), BatchError> + 'a;

/// The lane workspace of one batch task (nothing for the scalar backend).
pub(crate) enum Workspace {
    Scalar,
    #[cfg(target_arch = "x86_64")]
    X4(alloc::boxed::Box<kernels::Lanes<lane::F64x4>>),
    #[cfg(target_arch = "x86_64")]
    X8(alloc::boxed::Box<kernels::Lanes<lane::F64x8>>),
}

impl Workspace {
    /// The workspace of `backend` (as returned by [`active_backend`]) for `model`.
    pub(crate) fn new(model: &Model, backend: Backend) -> Workspace {
        #[cfg(target_arch = "x86_64")]
        if lanes_supported() {
            match backend {
                Backend::Lanes4 => {
                    return Workspace::X4(alloc::boxed::Box::new(kernels::Lanes::new(model)))
                }
                Backend::Lanes8 | Backend::Auto => {
                    return Workspace::X8(alloc::boxed::Box::new(kernels::Lanes::new(model)))
                }
                Backend::Scalar => {}
            }
        }
        let _ = (model, backend);
        Workspace::Scalar
    }

    /// Runs the whole lane groups of a block (`out` = its output rows, `n_out` wide; `first` =
    /// the index in `inputs` of its first sample) and returns how many samples were done; the
    /// remaining `< W` are the caller's. Groups with a singular pivot are redone by `scalar`.
    pub(crate) fn run(
        &mut self,
        kernel: Kernel,
        inputs: &[&[f64]],
        first: usize,
        out: &mut [f64],
        n_out: usize,
        scalar: &mut Scalar<'_>,
    ) -> Result<usize, BatchError> {
        match self {
            Workspace::Scalar => {
                let _ = (kernel, inputs, first, out, n_out, scalar);
                Ok(0)
            }
            // SAFETY: a lane workspace is only made for a backend that `active_backend`
            // returned, i.e. after AVX2 and FMA were detected.
            #[cfg(target_arch = "x86_64")]
            Workspace::X4(ws) => unsafe {
                kernels::run_block_x4(ws, kernel, inputs, first, out, n_out, scalar)
            },
            #[cfg(target_arch = "x86_64")]
            Workspace::X8(ws) => unsafe {
                kernels::run_block_x8(ws, kernel, inputs, first, out, n_out, scalar)
            },
        }
    }
}
