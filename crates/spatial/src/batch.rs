//! Many states at once: the batch path shared by the CLI and the Python module.
//!
//! A batch of N samples is stored row-major: sample k of an n-DoF quantity occupies
//! `[k·n, (k+1)·n)` of a flat slice (the layout of a C-contiguous `(N, n)` numpy array and of the
//! CLI's CSV chunks). With the `parallel` feature (default) samples are split into blocks that run
//! on the rayon thread pool (batches of less than `PARALLEL_MIN_WORK` = 16,384 samples × bodies
//! run on the calling thread); results do not depend on the number of threads. Each thread
//! keeps its workspaces (a [`Data`] and the lane buffers) of its last four models between
//! calls, so a repeated small batch allocates nothing.
//!
//! Every function takes the [`Backend`] that evaluates the samples; with [`Backend::Auto`], on
//! x86-64 CPUs with AVX2 and FMA, each block evaluates its samples 8 at a time in SIMD lanes (the
//! crate's `simd` module): inverse dynamics, C, G and ABA forward dynamics are then bit for bit
//! those of a loop of single calls; the mass matrix agrees within `1e−13 ‖H‖max` and the CRBA
//! forward dynamics within 1e−13 as a normwise backward error (per sample), the RNEA and ABA
//! derivatives within 1e−13 of each sample's largest entry (times κ∞(H) for the ABA's). Elsewhere, or with
//! [`Backend::Scalar`], a block is a loop of single calls and every result is identical to it.
//!
//! The functions are named after what they compute, with `_batch`: [`inverse_dynamics_batch`]
//! (the RNEA of every sample), [`nonlinear_effects_batch`], [`gravity_torques_batch`],
//! [`mass_matrix_batch`] (the CRBA) and [`forward_dynamics_batch`] (ABA or CRBA + LᵀDL); with
//! contacts, [`contact_dynamics_batch`] and [`impulse_dynamics_batch`] (single calls, one
//! [`Data`] per task, on every backend).
use crate::aba_derivatives;
use crate::data::Data;
pub use crate::error::BatchError;
use crate::error::DynamicsError;
use crate::model::Model;
pub use crate::simd::Backend;
use crate::simd::{Kernel, Workspace};
use crate::{aba, crba, forward_dynamics_crba, gravity_torques, nonlinear_effects, rnea};

/// Samples per parallel task: large enough to amortise a `Data`, small enough to balance; a
/// multiple of both lane widths (4 and 8).
const BLOCK: usize = 64;

/// Below this much work (samples × bodies) a batch runs on the calling thread: handing it to
/// the thread pool and waking the pool's threads costs tens of µs on the 2-core EPYC VM, and
/// 23-DoF RNEA and CRBA batches of 512 samples (≈ 12,000 body evaluations, 150–200 µs) only
/// broke even there.
const PARALLEL_MIN_WORK: usize = 16_384;

/// The workspaces of one task: scalar (single calls, tails) and lanes.
type Work = (Data, Workspace);

/// A workspace kept by a thread between batch calls, with the model identity and backend it
/// was built for.
struct Kept {
    model: usize,
    backend: Backend,
    work: Work,
}

/// How many workspaces (of different models or backends) a thread keeps: the CLI evaluates the
/// rows of a walk on two models (each support foot) in alternating calls.
const KEPT_PER_THREAD: usize = 4;

std::thread_local! {
    /// The workspaces this thread last used for batch tasks, most recent last. Building one
    /// (the lane model and ≈ 100 KB of lane buffers, cleared) costs about as much as evaluating
    /// a block of 64 samples, so the tasks of repeated calls on a model reuse their thread's:
    /// rayon's workers and the callers' threads each keep up to `KEPT_PER_THREAD` until they
    /// exit.
    static KEPT: core::cell::RefCell<Vec<Kept>> = const { core::cell::RefCell::new(Vec::new()) };
}

/// A task's workspace: one its thread kept for this model and backend, else a new one; kept by
/// the thread again when the task ends (a task that runs while another on the same thread holds
/// that one builds its own).
struct Lease {
    model: usize,
    backend: Backend,
    work: Option<Work>,
}

impl Lease {
    fn new(model: &Model, backend: Backend) -> Lease {
        let id = model.identity.0;
        let kept = KEPT
            .try_with(|k| {
                let mut k = k.try_borrow_mut().ok()?;
                let at = k
                    .iter()
                    .position(|w| w.model == id && w.backend == backend)?;
                Some(k.remove(at).work)
            })
            .ok()
            .flatten();
        let work = kept.unwrap_or_else(|| (Data::new(model), Workspace::new(model, backend)));
        Lease {
            model: id,
            backend,
            work: Some(work),
        }
    }

    fn work(&mut self) -> &mut Work {
        self.work
            .as_mut()
            .expect("a lease holds its workspace until dropped")
    }
}

impl Drop for Lease {
    fn drop(&mut self) {
        if let Some(work) = self.work.take() {
            let kept = Kept {
                model: self.model,
                backend: self.backend,
                work,
            };
            // During thread teardown the list may be gone: the workspace is then just dropped.
            let _ = KEPT.try_with(|k| {
                if let Ok(mut k) = k.try_borrow_mut() {
                    if k.len() == KEPT_PER_THREAD {
                        k.remove(0);
                    }
                    k.push(kept);
                }
            });
        }
    }
}

/// Runs `f(data, inputs_k, out_k)` for every sample k; inputs are `n`-wide rows, outputs
/// `n_out`-wide rows. With a lane backend (`backend` resolved) the whole groups of every block go
/// through `kernel` in SIMD lanes and only the rest through `f`. Returns the first error by
/// sample index.
fn run<F>(
    model: &Model,
    backend: Backend,
    kernel: Kernel,
    inputs: &[&[f64]],
    out: &mut [f64],
    n_out: usize,
    f: F,
) -> Result<(), BatchError>
where
    F: Fn(&mut Data, &[&[f64]], &mut [f64]) -> Result<(), DynamicsError> + Sync,
{
    // Input 0 is q (nq per sample), the others velocity-space rows (nv).
    let (nq, n) = (model.nq(), model.nv());
    let width = |i: usize| if i == 0 { nq } else { n };
    let samples = out.len().checked_div(n_out).unwrap_or(0);
    assert_eq!(
        out.len(),
        samples * n_out,
        "output length is not a multiple of {n_out}"
    );
    for (i, x) in inputs.iter().enumerate() {
        assert_eq!(
            x.len(),
            samples * width(i),
            "input {i} has {} values, expected {samples} × {}",
            x.len(),
            width(i)
        );
    }
    // The lane kernels are for fixed bases; a floating base goes through the per-call path.
    let backend = if model.is_floating() {
        Backend::Scalar
    } else {
        backend.resolve()
    };
    let one = |data: &mut Data, s: usize, out_row: &mut [f64]| -> Result<(), BatchError> {
        let mut rows: [&[f64]; 4] = [&[]; 4];
        for (i, x) in inputs.iter().enumerate() {
            rows[i] = &x[s * width(i)..(s + 1) * width(i)];
        }
        f(data, &rows[..inputs.len()], out_row).map_err(|error| BatchError { sample: s, error })
    };
    let block = |work: &mut Work, b: usize, out_block: &mut [f64]| -> Result<(), BatchError> {
        let first = b * BLOCK;
        let (data, lanes) = work;
        let done = lanes.run(kernel, inputs, first, out_block, n_out, &mut |s, row| {
            one(data, s, row)
        })?;
        for (k, out_row) in out_block.chunks_exact_mut(n_out).enumerate().skip(done) {
            one(data, first + k, out_row)?;
        }
        Ok(())
    };
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        if samples > BLOCK && samples * n >= PARALLEL_MIN_WORK {
            let results: Vec<Result<(), BatchError>> = out
                .par_chunks_mut(BLOCK * n_out)
                .enumerate()
                .map_init(
                    || Lease::new(model, backend),
                    |w, (b, chunk)| block(w.work(), b, chunk),
                )
                .collect();
            return results.into_iter().collect();
        }
    }
    if samples == 0 {
        return Ok(());
    }
    let mut lease = Lease::new(model, backend);
    for (b, chunk) in out.chunks_mut(BLOCK * n_out).enumerate() {
        block(lease.work(), b, chunk)?;
    }
    Ok(())
}

/// Batched [`rnea`]: `tau[k] = ID(q[k], qd[k], qdd[k])` for every sample k (rows of
/// `model.dof()` values). Panics if a length is not `samples × dof`.
pub fn inverse_dynamics_batch(
    model: &Model,
    backend: Backend,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    tau: &mut [f64],
) {
    run(
        model,
        backend,
        Kernel::Rnea,
        &[q, qd, qdd],
        tau,
        model.dof(),
        |data, x, out| {
            out.copy_from_slice(rnea(model, data, x[0], x[1], x[2], None));
            Ok(())
        },
    )
    .expect("inverse dynamics cannot fail");
}

/// Batched [`nonlinear_effects`]: `c[k] = C(q[k], qd[k])`.
pub fn nonlinear_effects_batch(
    model: &Model,
    backend: Backend,
    q: &[f64],
    qd: &[f64],
    c: &mut [f64],
) {
    run(
        model,
        backend,
        Kernel::NonlinearEffects,
        &[q, qd],
        c,
        model.dof(),
        |data, x, out| {
            out.copy_from_slice(nonlinear_effects(model, data, x[0], x[1], None));
            Ok(())
        },
    )
    .expect("C cannot fail");
}

/// Batched [`gravity_torques`]: `g[k] = G(q[k])`.
pub fn gravity_torques_batch(model: &Model, backend: Backend, q: &[f64], g: &mut [f64]) {
    run(
        model,
        backend,
        Kernel::Gravity,
        &[q],
        g,
        model.dof(),
        |data, x, out| {
            out.copy_from_slice(gravity_torques(model, data, x[0]));
            Ok(())
        },
    )
    .expect("G cannot fail");
}

/// Batched [`crba`]: `h[k] = H(q[k])` as an n × n row-major block of `h` (H is symmetric).
pub fn mass_matrix_batch(model: &Model, backend: Backend, q: &[f64], h: &mut [f64]) {
    let n = model.dof();
    run(
        model,
        backend,
        Kernel::MassMatrix,
        &[q],
        h,
        n * n,
        |data, x, out| {
            out.copy_from_slice(crba(model, data, x[0]).as_slice());
            Ok(())
        },
    )
    .expect("the CRBA cannot fail");
}

/// Forward-dynamics method.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ForwardMethod {
    /// The Articulated Body Algorithm.
    Aba,
    /// CRBA + sparse LᵀDL.
    Crba,
}

/// Batched forward dynamics: `qdd[k] = FD(q[k], qd[k], tau[k])` by [`aba`] or
/// [`forward_dynamics_crba`]. Fails at the first sample (by index) whose joint-space inertia is
/// singular.
pub fn forward_dynamics_batch(
    model: &Model,
    backend: Backend,
    method: ForwardMethod,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    qdd: &mut [f64],
) -> Result<(), BatchError> {
    let kernel = match method {
        ForwardMethod::Aba => Kernel::ForwardAba,
        ForwardMethod::Crba => Kernel::ForwardCrba,
    };
    run(
        model,
        backend,
        kernel,
        &[q, qd, tau],
        qdd,
        model.dof(),
        |data, x, out| {
            let r = match method {
                ForwardMethod::Aba => aba(model, data, x[0], x[1], x[2], None)?,
                ForwardMethod::Crba => forward_dynamics_crba(model, data, x[0], x[1], x[2], None)?,
            };
            out.copy_from_slice(r);
            Ok(())
        },
    )
}

/// Copies three n × n (column-major) matrices into `out` one after the other, each row-major.
fn write_row_major(ms: [&nalgebra::DMatrix<f64>; 3], out: &mut [f64]) {
    let n = ms[0].nrows();
    for (m, block) in ms.iter().zip(out.chunks_exact_mut(n * n)) {
        // Row r of the result is every n-th entry of the column-major storage from r.
        let src = m.as_slice();
        for (r, row) in block.chunks_exact_mut(n).enumerate() {
            for (x, y) in row.iter_mut().zip(src[r..].iter().step_by(n)) {
                *x = *y;
            }
        }
    }
}

/// Batched [`rnea_derivatives`](crate::rnea_derivatives): for every sample k, `out[k]` holds `∂τ/∂q`, `∂τ/∂q̇` and
/// `∂τ/∂q̈ = H` at `(q[k], qd[k], qdd[k])`, three n × n row-major blocks one after the other
/// (`3·n²` values per sample: a C-contiguous `(N, 3, n, n)` array). With a lane backend (fixed
/// base) the samples run through the lane kernel (`simd/derivatives.rs`, fused arithmetic):
/// every entry within `1e−13` of the sample's largest entry of the per-call results
/// (`tests/simd.rs`); with [`Backend::Scalar`] and for floating bases, a loop of
/// [`rnea_derivatives`](crate::rnea_derivatives) bit for bit (written in place, without a copy).
/// Panics if a length is wrong.
pub fn rnea_derivatives_batch(
    model: &Model,
    backend: Backend,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    out: &mut [f64],
) {
    let n = model.nv();
    run(
        model,
        backend,
        Kernel::RneaDerivatives,
        &[q, qd, qdd],
        out,
        3 * n * n,
        |data, x, out| {
            // Written in place, row-major (the same values as `rnea_derivatives`'s matrices).
            use crate::algorithms::rnea_derivatives::{rnea_derivatives_passes, Output};
            rnea_derivatives_passes(model, data, x[0], x[1], x[2], None, Output::RowMajor(out));
            Ok(())
        },
    )
    .expect("the RNEA derivatives cannot fail");
}

/// Batched [`aba_derivatives`]: for every sample k, `out[k]` holds `∂q̈/∂q`, `∂q̈/∂q̇` and
/// `∂q̈/∂τ = H⁻¹` at `(q[k], qd[k], tau[k])`, three n × n row-major blocks (`3·n²` values per
/// sample). With a lane backend (fixed base) the lane kernel (CRBA forward dynamics, the RNEA
/// derivatives, H⁻¹ by the Takahashi recursion, the products): every entry within
/// `1e−13 κ∞(H)` of the sample's largest entry of the per-call results (`tests/simd.rs`); with
/// [`Backend::Scalar`] and for floating bases, a loop of [`aba_derivatives`] bit for bit.
/// Fails at the first sample (by index) whose joint-space inertia is singular.
pub fn aba_derivatives_batch(
    model: &Model,
    backend: Backend,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    out: &mut [f64],
) -> Result<(), BatchError> {
    let n = model.nv();
    run(
        model,
        backend,
        Kernel::AbaDerivatives,
        &[q, qd, tau],
        out,
        3 * n * n,
        |data, x, out| {
            let (a, b, c) = aba_derivatives(model, data, x[0], x[1], x[2], None)?;
            write_row_major([a, b, c], out);
            Ok(())
        },
    )
}

// ---------------------------------------------------------------------------------------------
// Contact and impulse dynamics.

/// Runs `f(data, k, out_a_k, out_b_k)` for every sample k, with `a` and `b` rows of the two
/// outputs (`wa`, `wb` values per sample); in parallel over blocks of [`BLOCK`] samples (one
/// [`Data`] per task, kept by its thread between calls) when the batch is large enough, like
/// [`run`]. Returns the first error by sample index.
fn run_two<F>(
    model: &Model,
    samples: usize,
    (out_a, wa): (&mut [f64], usize),
    (out_b, wb): (&mut [f64], usize),
    f: F,
) -> Result<(), BatchError>
where
    F: Fn(&mut Data, usize, &mut [f64], &mut [f64]) -> Result<(), DynamicsError> + Sync,
{
    assert_eq!(
        out_a.len(),
        samples * wa,
        "output length is not {samples} × {wa}"
    );
    assert_eq!(
        out_b.len(),
        samples * wb,
        "output length is not {samples} × {wb}"
    );
    let block = |data: &mut Data, b: usize, a: &mut [f64], c: &mut [f64]| {
        let first = b * BLOCK;
        for k in 0..a.len() / wa.max(1) {
            let (ra, rb) = (&mut a[k * wa..(k + 1) * wa], &mut c[k * wb..(k + 1) * wb]);
            f(data, first + k, ra, rb).map_err(|error| BatchError {
                sample: first + k,
                error,
            })?;
        }
        Ok(())
    };
    if samples == 0 || wa == 0 {
        return Ok(());
    }
    // The blocks of the second output (empty ones when it has no values per sample).
    let blocks = samples.div_ceil(BLOCK);
    let b_blocks: Vec<&mut [f64]> = if wb == 0 {
        (0..blocks).map(|_| <&mut [f64]>::default()).collect()
    } else {
        out_b.chunks_mut(BLOCK * wb).collect()
    };
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        if samples > BLOCK && samples * model.nv() >= PARALLEL_MIN_WORK {
            let results: Vec<Result<(), BatchError>> = out_a
                .par_chunks_mut(BLOCK * wa)
                .zip(b_blocks.into_par_iter())
                .enumerate()
                .map_init(
                    || Lease::new(model, Backend::Scalar),
                    |w, (b, (a, c))| block(&mut w.work().0, b, a, c),
                )
                .collect();
            return results.into_iter().collect();
        }
    }
    let mut lease = Lease::new(model, Backend::Scalar);
    for (b, (a, c)) in out_a.chunks_mut(BLOCK * wa).zip(b_blocks).enumerate() {
        block(&mut lease.work().0, b, a, c)?;
    }
    Ok(())
}

/// Batched [`contact_dynamics`](crate::contact_dynamics): for every sample k, `qdd[k]` (nv
/// values) and `forces[k]` (`contacts.dim()` values, per contact `[n; f]` or `f` in the
/// contact frame) for `(q[k], qd[k], tau[k])` under `contacts`; bit for bit a loop of single
/// calls (no lane kernel: every backend evaluates single calls, one [`Data`] per task). Fails
/// at the first sample (by index) whose H or `J H⁻¹ Jᵀ` is singular. Panics if a length is
/// not `samples × nq` / `samples × nv` / `samples × m`.
#[allow(clippy::too_many_arguments)]
pub fn contact_dynamics_batch(
    model: &Model,
    contacts: &crate::ContactSet,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    qdd: &mut [f64],
    forces: &mut [f64],
) -> Result<(), BatchError> {
    let (nq, nv, m) = (model.nq(), model.nv(), contacts.dim());
    let samples = qdd.len().checked_div(nv).unwrap_or(0);
    for (what, x, w) in [("q", q, nq), ("qd", qd, nv), ("tau", tau, nv)] {
        assert_eq!(
            x.len(),
            samples * w,
            "{what} has {} values, expected {samples} × {w}",
            x.len()
        );
    }
    run_two(model, samples, (qdd, nv), (forces, m), |data, k, a, f| {
        let (r, rq) = (k * nv..(k + 1) * nv, k * nq..(k + 1) * nq);
        let (x, l) =
            crate::contact_dynamics(model, data, &q[rq], &qd[r.clone()], &tau[r], contacts)?;
        a.copy_from_slice(x);
        f.copy_from_slice(l);
        Ok(())
    })
}

/// Batched [`impulse_dynamics`](crate::impulse_dynamics): for every sample k, `v_plus[k]` (nv)
/// and `impulses[k]` (`contacts.dim()`) for `(q[k], v_minus[k])` and the restitution e; bit for
/// bit a loop of single calls. Fails at the first singular sample (by index), or on a
/// restitution outside [0, 1] (sample 0).
pub fn impulse_dynamics_batch(
    model: &Model,
    contacts: &crate::ContactSet,
    restitution: f64,
    q: &[f64],
    v_minus: &[f64],
    v_plus: &mut [f64],
    impulses: &mut [f64],
) -> Result<(), BatchError> {
    let (nq, nv, m) = (model.nq(), model.nv(), contacts.dim());
    let samples = v_plus.len().checked_div(nv).unwrap_or(0);
    for (what, x, w) in [("q", q, nq), ("v_minus", v_minus, nv)] {
        assert_eq!(
            x.len(),
            samples * w,
            "{what} has {} values, expected {samples} × {w}",
            x.len()
        );
    }
    run_two(
        model,
        samples,
        (v_plus, nv),
        (impulses, m),
        |data, k, a, f| {
            let (r, rq) = (k * nv..(k + 1) * nv, k * nq..(k + 1) * nq);
            let (v, l) =
                crate::impulse_dynamics(model, data, &q[rq], &v_minus[r], contacts, restitution)?;
            a.copy_from_slice(v);
            f.copy_from_slice(l);
            Ok(())
        },
    )
}
