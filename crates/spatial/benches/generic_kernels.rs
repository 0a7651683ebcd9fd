//! The measurement of docs/ARCHITECTURE.md's decision "Writing an algorithm once for both
//! paths": one call of the hand-written per-call RNEA and ABA (`scalar/<model>`) against the
//! batch's lane kernels run at width 1 (`lane1/<model>`, [`spatial::GenericKernels`]), on the
//! same states; the two give the same bits (`tests/simd.rs`).
mod common;
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    for (algo, lane_first) in [("rnea", false), ("aba", true)] {
        let mut g = c.benchmark_group(format!("generic/{algo}"));
        for (name, model) in common::models() {
            let states = common::States::new(model.dof(), common::SINGLE_STATES, 1);
            // ABA's third input is τ: the RNEA's torques of the states, so q̈ stays moderate.
            let mut data = spatial::Data::new(&model);
            let mut kernels = spatial::GenericKernels::new(&model);
            g.throughput(Throughput::Elements(1));
            let mut scalar = |b: &mut criterion::Bencher| {
                let mut k = 0;
                b.iter(|| {
                    let (q, qd, x) = states.get(k);
                    k = (k + 1) % common::SINGLE_STATES;
                    let r = if algo == "rnea" {
                        spatial::rnea(&model, &mut data, black_box(q), qd, x, None)[0]
                    } else {
                        spatial::aba(&model, &mut data, black_box(q), qd, x, None).unwrap()[0]
                    };
                    black_box(r)
                })
            };
            let mut lane1 = |b: &mut criterion::Bencher| {
                let mut k = 0;
                b.iter(|| {
                    let (q, qd, x) = states.get(k);
                    k = (k + 1) % common::SINGLE_STATES;
                    let r = if algo == "rnea" {
                        kernels.rnea(black_box(q), qd, x)[0]
                    } else {
                        kernels.aba(black_box(q), qd, x).unwrap()[0]
                    };
                    black_box(r)
                })
            };
            // Alternate which goes first, so a drift of the machine's load favours neither.
            if lane_first {
                g.bench_function(BenchmarkId::new("lane1", &name), &mut lane1);
                g.bench_function(BenchmarkId::new("scalar", &name), &mut scalar);
            } else {
                g.bench_function(BenchmarkId::new("scalar", &name), &mut scalar);
                g.bench_function(BenchmarkId::new("lane1", &name), &mut lane1);
            }
        }
        g.finish();
    }
}

criterion_group! { name = benches; config = common::config(); targets = bench }
criterion_main!(benches);
