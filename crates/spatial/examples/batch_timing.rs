//! Per-sample time of the batch path on the 23-DoF humanoid, N = 10,000 states: scalar loop vs
//! SIMD lanes (4 and 8 wide), on 1 and 2 threads, for RNEA, CRBA (mass matrix), FD through
//! CRBA + LᵀDL and ABA. One algorithm at a time (its data stay warm in the caches, as for a
//! caller that evaluates one function repeatedly); within it, rounds are interleaved across
//! thread counts and backends (the machine may be loaded by other work). The tables show the
//! median round, as wall-clock time per sample and, on Linux, as CPU time per sample (the
//! on-CPU time of all the process's threads from `/proc/self/task/*/schedstat`, which leaves
//! out the time the threads waited for a core on a loaded machine; for 2 threads it is the sum
//! over both), then the 2-thread wall-clock speed-up.
//!
//! Every output buffer is allocated once and reused by every round (warm: the caller of the
//! batch API that owns its output). `crba-fresh` is the mass matrix into a newly allocated
//! output every time (the pages of its 42 MB are first touched inside the call: page faults,
//! as for a caller that allocates a new array per call).
//!
//! `cargo run --release -p spatial --example batch_timing [-- rounds [algo,algo,…]]`
use spatial::batch::Backend;
use spatial::batch::{self, ForwardMethod};
use spatial::random::{humanoid_tree, Rng};
use spatial::{rnea, Data};
use std::hint::black_box;
use std::time::Instant;

const N: usize = 10_000;

/// Total on-CPU time of the process's threads (ns), if the kernel reports it.
fn cpu_ns() -> Option<u64> {
    let mut total = 0;
    for e in std::fs::read_dir("/proc/self/task").ok()? {
        let s = std::fs::read_to_string(e.ok()?.path().join("schedstat")).ok()?;
        total += s.split_whitespace().next()?.parse::<u64>().ok()?;
    }
    Some(total)
}

// The one median of the project's timing code (crates/cli/src/clock.rs, std only).
#[path = "../../cli/src/clock.rs"]
mod clock;
use clock::median;

fn main() {
    let rounds: usize = std::env::args()
        .nth(1)
        .map(|s| s.parse().expect("rounds"))
        .unwrap_or(9);
    let model = humanoid_tree(1);
    let n = model.dof();
    let mut rng = Rng::new(2);
    let q = rng.vec(N * n, 1.0);
    let qd = rng.vec(N * n, 1.0);
    let qdd = rng.vec(N * n, 1.0);
    let mut tau = vec![0.0; N * n];
    let mut data = Data::new(&model);
    for k in 0..N {
        let r = k * n..(k + 1) * n;
        let t = rnea(
            &model,
            &mut data,
            &q[r.clone()],
            &qd[r.clone()],
            &qdd[r.clone()],
            None,
        );
        tau[r].copy_from_slice(t);
    }
    let mut out_v = vec![0.0; N * n];
    let mut out_h = vec![0.0; N * n * n];

    let mut backends = vec![Backend::Scalar];
    if Backend::Lanes8.resolve() == Backend::Lanes8 {
        backends.extend([Backend::Lanes4, Backend::Lanes8]);
    }
    println!(
        "23-DoF humanoid, N = {N}, {rounds} rounds; lanes supported: {}, default backend: {:?}",
        Backend::Lanes8.resolve() == Backend::Lanes8,
        Backend::Auto.resolve()
    );
    if let Ok(load) = std::fs::read_to_string("/proc/loadavg") {
        println!("load average before: {}", load.trim());
    }
    let all = ["rnea", "crba", "fd-crba", "aba", "crba-fresh"];
    let chosen = std::env::args().nth(2);
    let algos: Vec<&str> = all
        .into_iter()
        .filter(|a| match chosen.as_deref() {
            None => true,
            Some(c) => c.split(',').any(|x| x == *a),
        })
        .collect();
    let thread_counts = [1usize, 2];
    let pools: Vec<rayon::ThreadPool> = thread_counts
        .iter()
        .map(|&t| {
            rayon::ThreadPoolBuilder::new()
                .num_threads(t)
                .build()
                .unwrap()
        })
        .collect();
    // times[threads][algo][backend] = per-round ns per sample, wall-clock and CPU.
    let cells = || vec![vec![vec![Vec::new(); backends.len()]; algos.len()]; thread_counts.len()];
    let (mut times, mut cpu) = (cells(), cells());
    // One algorithm at a time (its inputs and outputs stay warm, as for a caller that evaluates
    // one function repeatedly); within it, rounds interleave thread counts and backends so that
    // a change of machine load affects them alike.
    for (ai, algo) in algos.iter().enumerate() {
        for round in 0..=rounds {
            for (ti, pool) in pools.iter().enumerate() {
                for (bi, &b) in backends.iter().enumerate() {
                    let c0 = cpu_ns();
                    let t = Instant::now();
                    pool.install(|| match *algo {
                        "rnea" => {
                            batch::inverse_dynamics_batch(&model, b, &q, &qd, &qdd, &mut out_v)
                        }
                        "crba" => batch::mass_matrix_batch(&model, b, &q, &mut out_h),
                        "crba-fresh" => {
                            let mut fresh = vec![0.0; N * n * n];
                            batch::mass_matrix_batch(&model, b, &q, &mut fresh);
                            black_box(&fresh);
                        }
                        "fd-crba" => batch::forward_dynamics_batch(
                            &model,
                            b,
                            ForwardMethod::Crba,
                            &q,
                            &qd,
                            &tau,
                            &mut out_v,
                        )
                        .unwrap(),
                        _ => batch::forward_dynamics_batch(
                            &model,
                            b,
                            ForwardMethod::Aba,
                            &q,
                            &qd,
                            &tau,
                            &mut out_v,
                        )
                        .unwrap(),
                    });
                    black_box((&out_v, &out_h));
                    let ns = t.elapsed().as_nanos() as f64 / N as f64;
                    if round > 0 {
                        // round 0 warms up
                        times[ti][ai][bi].push(ns);
                        if let (Some(a), Some(b)) = (c0, cpu_ns()) {
                            cpu[ti][ai][bi].push((b - a) as f64 / N as f64);
                        }
                    }
                }
            }
        }
    }
    for (ti, threads) in thread_counts.iter().enumerate() {
        for (what, t) in [("wall-clock", &times[ti]), ("CPU", &cpu[ti])] {
            if t[0][0].is_empty() {
                continue;
            }
            println!("\n{threads} thread(s), {what} ns per sample (median of {rounds}):");
            print!("{:>10}", "");
            for b in &backends {
                print!("{:>12}", format!("{b:?}"));
            }
            if backends.len() > 1 {
                print!("{:>16}", "best speed-up");
            }
            println!();
            for (ai, algo) in algos.iter().enumerate() {
                print!("{algo:>10}");
                let med: Vec<f64> = t[ai].iter().map(|t| median(t.clone())).collect();
                for m in &med {
                    print!("{m:>12.0}");
                }
                if med.len() > 1 {
                    let best = med[1..].iter().cloned().fold(f64::INFINITY, f64::min);
                    print!("{:>15.2}×", med[0] / best);
                }
                println!();
            }
        }
    }
    // Wall-clock speed-up of 2 threads over 1, per backend (medians of the rounds above).
    println!("\n2-thread scaling (wall-clock, 1-thread median / 2-thread median):");
    print!("{:>10}", "");
    for b in &backends {
        print!("{:>12}", format!("{b:?}"));
    }
    println!();
    for (ai, algo) in algos.iter().enumerate() {
        print!("{algo:>10}");
        for (one, two) in times[0][ai].iter().zip(&times[1][ai]) {
            print!("{:>11.2}×", median(one.clone()) / median(two.clone()));
        }
        println!();
    }
}
