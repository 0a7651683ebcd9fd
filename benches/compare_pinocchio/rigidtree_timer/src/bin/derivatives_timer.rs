//! The derivatives of the dynamics for benches/compare_pinocchio/derivatives.py, timed as
//! pinocchio_derivatives.cpp times Pinocchio: `rnea_derivatives` and `aba_derivatives` per call
//! (median ns over rounds, wall and thread CPU), the batch functions on all states with one
//! thread and with all threads, and `∂τ/∂q`, `∂τ/∂q̇` by central finite differences through
//! rigidtree's own RNEA (4·n RNEA calls, step 1e-6) for comparison.
//!
//! Output file: header line `rtderiv 1 K DOF rigidtree\n`, then six K × DOF × DOF row-major
//! blocks in file joint order: ∂τ/∂q, ∂τ/∂q̇, M (at q, q̇, q̈) and ∂q̈/∂q, ∂q̈/∂q̇, M⁻¹ (at q, q̇, τ).
#[path = "../../../timer_common.rs"]
mod common;

use common::Timing;
use spatial::batch::{self, Backend};
use spatial::{Data, Model};
use std::io::Write;

/// Central differences of the RNEA in q and q̇: `out` = `[∂τ/∂q ∂τ/∂q̇]` (n × 2n, column-major).
fn finite_differences(model: &Model, data: &mut Data, q: &[f64], qd: &[f64], qdd: &[f64], x: &mut [f64], y: &mut [f64], out: &mut [f64]) {
    let n = model.dof();
    let h = 1e-6;
    x.copy_from_slice(q);
    y.copy_from_slice(qd);
    for c in 0..n {
        for (k, (xv, yv)) in [(q[c] + h, qd[c]), (q[c] - h, qd[c]), (q[c], qd[c] + h), (q[c], qd[c] - h)]
            .into_iter()
            .enumerate()
        {
            x[c] = xv;
            y[c] = yv;
            let tau = spatial::rnea(model, data, x, y, qdd, None);
            let col = if k < 2 { c } else { n + c };
            let o = &mut out[col * n..(col + 1) * n];
            if k % 2 == 0 {
                o.copy_from_slice(tau);
            } else {
                for (a, b) in o.iter_mut().zip(tau) {
                    *a = (*a - b) / (2.0 * h);
                }
            }
        }
        x[c] = q[c];
        y[c] = qd[c];
    }
}

/// ns per sample of `body()` (wall, process CPU) over batch rounds, after one warm-up round.
fn time_batch_cpu(o: &common::Options, samples: usize, mut body: impl FnMut()) -> (Vec<f64>, Vec<f64>) {
    body();
    let (mut wall, mut cpu) = (Vec::new(), Vec::new());
    for _ in 0..o.batch_rounds {
        let (c0, t0) = (common::process_cpu_ns(), std::time::Instant::now());
        body();
        wall.push(t0.elapsed().as_nanos() as f64 / samples as f64);
        cpu.push((common::process_cpu_ns() - c0) / samples as f64);
    }
    (wall, cpu)
}

fn main() {
    let o = common::parse_args();
    let model: Model = spatial::model::urdf::from_file(&o.urdf).unwrap_or_else(|e| panic!("{e}"));
    let s = common::read_states(&o.states);
    let n = model.dof();
    assert_eq!(n, s.dof, "{}: rigidtree has {n} DoF, the state file {}", o.urdf, s.dof);
    let perm: Vec<usize> = s
        .names
        .iter()
        .map(|name| model.joint_index(name).unwrap_or_else(|| panic!("rigidtree has no joint named {name}")))
        .collect();
    let q = common::to_engine(&s.q, n, &perm);
    let qd = common::to_engine(&s.qd, n, &perm);
    let qdd = common::to_engine(&s.qdd, n, &perm);
    let tau = common::to_engine(&s.tau, n, &perm);
    let row = |k: usize| k * n..(k + 1) * n;
    let mut data = Data::new(&model);

    // Outputs of the first states, file order.
    let k_check = o.check.min(s.n);
    let mut blocks: [Vec<f64>; 6] = Default::default();
    let push = |dst: &mut Vec<f64>, m: &dyn Fn(usize, usize) -> f64| {
        for a in 0..n {
            for b in 0..n {
                dst.push(m(perm[a], perm[b]));
            }
        }
    };
    for k in 0..k_check {
        let r = row(k);
        let (a, b, c) = spatial::rnea_derivatives(&model, &mut data, &q[r.clone()], &qd[r.clone()], &qdd[r.clone()], None);
        push(&mut blocks[0], &|i, j| a[(i, j)]);
        push(&mut blocks[1], &|i, j| b[(i, j)]);
        push(&mut blocks[2], &|i, j| c[(i, j)]);
        let (a, b, c) = spatial::aba_derivatives(&model, &mut data, &q[r.clone()], &qd[r.clone()], &tau[r], None).expect("regular");
        push(&mut blocks[3], &|i, j| a[(i, j)]);
        push(&mut blocks[4], &|i, j| b[(i, j)]);
        push(&mut blocks[5], &|i, j| c[(i, j)]);
    }
    {
        let mut f = std::fs::File::create(&o.out).unwrap_or_else(|e| panic!("{}: {e}", o.out));
        writeln!(f, "rtderiv 1 {k_check} {n} rigidtree").unwrap();
        for b in &blocks {
            let bytes: Vec<u8> = b.iter().flat_map(|x| x.to_le_bytes()).collect();
            f.write_all(&bytes).unwrap();
        }
    }

    let single = o.single_states.min(s.n);
    let threads = rayon::current_num_threads();
    let one_thread = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let mut out = vec![0.0; s.n * 3 * n * n];
    let mut timings = Vec::new();

    let (ns, cpu) = common::time_single(&o, single, |k| {
        let r = row(k);
        spatial::rnea_derivatives(&model, &mut data, &q[r.clone()], &qd[r.clone()], &qdd[r], None).0[(0, 0)]
    });
    let run_rnea = |out: &mut [f64]| batch::rnea_derivatives_batch(&model, Backend::Auto, &q, &qd, &qdd, out);
    let (b1, b1_cpu) = time_batch_cpu(&o, s.n, || one_thread.install(|| run_rnea(&mut out)));
    let ball = common::time_batch(&o, s.n, || run_rnea(&mut out));
    // batch_twin carries the one-thread batch's process CPU time (see derivatives.py).
    timings.push(Timing { name: "rnea-derivatives", single: Some(ns), single_cpu: Some(cpu), batch_all: Some(ball), batch_1: Some(b1), batch_twin: Some(b1_cpu) });

    let (ns, cpu) = common::time_single(&o, single, |k| {
        let r = row(k);
        spatial::aba_derivatives(&model, &mut data, &q[r.clone()], &qd[r.clone()], &tau[r], None).expect("regular").0[(0, 0)]
    });
    let run_aba = |out: &mut [f64]| batch::aba_derivatives_batch(&model, Backend::Auto, &q, &qd, &tau, out).expect("regular");
    let (b1, b1_cpu) = time_batch_cpu(&o, s.n, || one_thread.install(|| run_aba(&mut out)));
    let ball = common::time_batch(&o, s.n, || run_aba(&mut out));
    timings.push(Timing { name: "aba-derivatives", single: Some(ns), single_cpu: Some(cpu), batch_all: Some(ball), batch_1: Some(b1), batch_twin: Some(b1_cpu) });

    // The parts of aba_derivatives (thread CPU ns per call): ABA, the RNEA derivatives, LᵀDL.
    let (_, cpu) = common::time_single(&o, single, |k| {
        let r = row(k);
        spatial::aba(&model, &mut data, &q[r.clone()], &qd[r.clone()], &tau[r], None).expect("regular")[0]
    });
    timings.push(Timing { name: "part-aba", single: None, single_cpu: Some(cpu), batch_all: None, batch_1: None, batch_twin: None });
    let (_, cpu) = common::time_single(&o, single, |k| {
        let r = row(k);
        spatial::crba(&model, &mut data, &q[r]);
        spatial::ltdl(&model, &mut data).expect("regular");
        data.mass_matrix()[(0, 0)]
    });
    timings.push(Timing { name: "part-crba-ltdl", single: None, single_cpu: Some(cpu), batch_all: None, batch_1: None, batch_twin: None });

    // Central differences: fewer calls per round (4n RNEAs each).
    let mut fd_o = o.clone();
    fd_o.calls = (o.calls / (4 * n).max(1)).max(50);
    let (mut x, mut y, mut fd) = (vec![0.0; n], vec![0.0; n], vec![0.0; 2 * n * n]);
    let (ns, cpu) = common::time_single(&fd_o, single, |k| {
        let r = row(k);
        finite_differences(&model, &mut data, &q[r.clone()], &qd[r.clone()], &qdd[r], &mut x, &mut y, &mut fd);
        fd[0]
    });
    timings.push(Timing { name: "rnea-finite-differences", single: Some(ns), single_cpu: Some(cpu), batch_all: None, batch_1: None, batch_twin: None });

    let order: Vec<String> = model.joint_names().map(|s| s.to_string()).collect();
    common::write_json(&o.json, "rigidtree", env!("CARGO_PKG_VERSION"), &o, n, threads, s.n, &order, &timings);
}
