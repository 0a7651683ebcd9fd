//! Several samples at once in SIMD lanes: the engine of [`crate::batch`] on x86-64 CPUs with
//! AVX2 and FMA.
//!
//! # Design
//! - **Structure of arrays across samples.** A lane value holds one `f64` of each of `W`
//!   samples (`W` = 4: one AVX register; `W` = 8: two, for more independent work per
//!   instruction). The spatial algebra is rebuilt on lanes (`algebra.rs`: 3-vectors and 3×3
//!   matrices of lanes, spatial vectors, transforms, rigid-body and articulated inertias) and
//!   the algorithms on top of it (one file each: RNEA, CRBA, the sparse LᵀDL factorisation and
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
//!   every index is a constant (see `crba.rs`).
//! - **Same roundings where it is cheap.** The RNEA (τ, C, G) and the ABA (q̈) perform the scalar
//!   algorithms' operations in the scalar order, without FMA (rustc never contracts, and
//!   nalgebra's small products have a fixed order; see `algebra.rs`), and `sin`/`cos` come from
//!   the polynomial of `crate::real::trig`, which the per-call path uses too: their lanes are the scalar
//!   results **bit for bit**. The CRBA follows the scalar CRBA's formulation but with FMAs and
//!   in the compact H, so it rounds differently: H within `1e−13 ‖H‖max` (≈ 13 ε measured),
//!   and the CRBA forward dynamics (its C by the fused RNEA, which shares the CRBA's sin/cos
//!   pass) within 1e−13 as a normwise backward error of `H q̈ = τ − C` (and the forward error
//!   that allows, scaled by κ∞(H)); see `tests/simd.rs`.
//! - **Runtime dispatch.** [`Backend::resolve`] checks AVX2 and FMA once per batch call; the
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
//!   into the samples' rows, zeros for the blocks outside the pattern (the alternatives
//!   measured, and why this output is bound by memory writes: docs/PERFORMANCE.md).
//!
//! The backend is an argument of every batch call ([`Backend`]); `Auto` picks 8 lanes where the
//! CPU has AVX2 and FMA (on the 23-DoF humanoid it runs fewer instructions per sample than 4, or
//! for the RNEA about as many: docs/PERFORMANCE.md).
//!
//! # Files
//! One file per algorithm, as in [`crate::algorithms`]: `rnea.rs`, `crba.rs`, `ltdl.rs`,
//! `aba.rs`; beside them `algebra.rs` (the lane spatial algebra, as [`crate::algebra`]),
//! `model.rs` (what the kernels read from a [`Model`]), `data.rs` (the lane workspace, as
//! [`crate::Data`]), `joint.rs` (the joint helpers) and `block.rs` (groups, blocks and the
//! `#[target_feature]` entry points). The lane types and `sin`/`cos` are in [`crate::real`].
use crate::error::BatchError;
use crate::model::Model;
use crate::real::lanes_supported;

#[cfg(target_arch = "x86_64")]
mod aba;
pub(crate) mod algebra;
#[cfg(target_arch = "x86_64")]
mod block;
#[cfg(target_arch = "x86_64")]
mod crba;
#[cfg(target_arch = "x86_64")]
mod data;
#[cfg(target_arch = "x86_64")]
mod derivatives;
#[cfg(target_arch = "x86_64")]
mod joint;
#[cfg(target_arch = "x86_64")]
mod ltdl;
#[cfg(target_arch = "x86_64")]
mod model;
#[cfg(target_arch = "x86_64")]
pub(crate) mod prototype;
#[cfg(target_arch = "x86_64")]
mod rnea;

/// How a batch call evaluates its samples (an argument of every function of [`crate::batch`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Backend {
    /// The fastest the CPU supports: 8 lanes with AVX2 and FMA, else the scalar loop.
    #[default]
    Auto,
    /// A loop of single scalar calls (bit-identical to calling the algorithms one by one).
    Scalar,
    /// 4 samples per group (AVX2 + FMA).
    Lanes4,
    /// 8 samples per group (AVX2 + FMA, two registers per lane value).
    Lanes8,
}

impl Backend {
    /// The backend a batch call given `self` runs on this CPU: `Auto` resolved, and a lane
    /// backend the CPU cannot run (no AVX2 + FMA, or not x86-64) replaced by `Scalar`. Never
    /// `Auto`.
    pub fn resolve(self) -> Backend {
        if self == Backend::Scalar || !lanes_supported() {
            return Backend::Scalar;
        }
        match self {
            Backend::Auto => Backend::Lanes8,
            b => b,
        }
    }

    /// The backend's name: `"auto"`, `"scalar"`, `"lanes4"` or `"lanes8"`.
    pub fn name(self) -> &'static str {
        match self {
            Backend::Auto => "auto",
            Backend::Scalar => "scalar",
            Backend::Lanes4 => "lanes4",
            Backend::Lanes8 => "lanes8",
        }
    }
}

/// Which batch function a block computes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
pub(crate) enum Kernel {
    /// τ = ID(q, q̇, q̈); inputs q, q̇, q̈.
    Rnea,
    /// C(q, q̇); inputs q, q̇.
    NonlinearEffects,
    /// G(q); input q.
    Gravity,
    /// H(q), n × n row-major; input q.
    MassMatrix,
    /// q̈ by the ABA; inputs q, q̇, τ.
    ForwardAba,
    /// q̈ by CRBA + LᵀDL; inputs q, q̇, τ.
    ForwardCrba,
    /// `[∂τ/∂q, ∂τ/∂q̇, H]`, three n × n row-major blocks; inputs q, q̇, q̈.
    RneaDerivatives,
    /// `[∂q̈/∂q, ∂q̈/∂q̇, H⁻¹]`, three n × n row-major blocks; inputs q, q̇, τ.
    AbaDerivatives,
}

/// The scalar path for one sample: `(sample index, its output row)`.
pub(crate) type Scalar<'a> = dyn FnMut(usize, &mut [f64]) -> Result<(), BatchError> + 'a;

/// The lane workspace of one batch task (nothing for the scalar backend).
pub(crate) enum Workspace {
    Scalar,
    #[cfg(target_arch = "x86_64")]
    X4(alloc::boxed::Box<data::Lanes<crate::real::lane::F64x4>>),
    #[cfg(target_arch = "x86_64")]
    X8(alloc::boxed::Box<data::Lanes<crate::real::lane::F64x8>>),
}

impl Workspace {
    /// The workspace of `backend` (resolved, see [`Backend::resolve`]) for `model`.
    pub(crate) fn new(model: &Model, backend: Backend) -> Workspace {
        #[cfg(target_arch = "x86_64")]
        match backend.resolve() {
            Backend::Lanes4 => {
                return Workspace::X4(alloc::boxed::Box::new(data::Lanes::new(model)))
            }
            Backend::Lanes8 => {
                return Workspace::X8(alloc::boxed::Box::new(data::Lanes::new(model)))
            }
            Backend::Scalar | Backend::Auto => {}
        }
        let _ = model;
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
            // SAFETY: a lane workspace is only made by `Workspace::new` for a resolved lane
            // backend, i.e. after AVX2 and FMA were detected.
            #[cfg(target_arch = "x86_64")]
            Workspace::X4(ws) => unsafe {
                block::run_block_x4(ws, kernel, inputs, first, out, n_out, scalar)
            },
            #[cfg(target_arch = "x86_64")]
            Workspace::X8(ws) => unsafe {
                block::run_block_x8(ws, kernel, inputs, first, out, n_out, scalar)
            },
        }
    }
}
