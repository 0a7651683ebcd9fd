//! CRBA joint-space inertia matrix `H(q)`: single call and 10,000-sample batch on each model.
mod common;
use criterion::{criterion_group, criterion_main, Criterion};

fn bench(c: &mut Criterion) {
    common::bench_algorithm(
        c,
        "crba",
        |m, d, q, _, _| spatial::crba(m, d, q)[(0, 0)],
        |m, s, out| spatial::batch::mass_matrix_batch(m, spatial::batch::Backend::Auto, &s.q, out),
        |n| n * n,
    );
}

criterion_group! { name = benches; config = common::config(); targets = bench }
criterion_main!(benches);
