//! RNEA inverse dynamics `τ = ID(q, q̇, q̈)`: single call and 10,000-sample batch on each model.
mod common;
use criterion::{criterion_group, criterion_main, Criterion};

fn bench(c: &mut Criterion) {
    common::bench_algorithm(
        c,
        "rnea",
        |m, d, q, qd, qdd| spatial::rnea(m, d, q, qd, qdd, None)[0],
        |m, s, out| {
            spatial::batch::inverse_dynamics_batch(
                m,
                spatial::batch::Backend::Auto,
                &s.q,
                &s.qd,
                &s.x,
                out,
            )
        },
        |n| n,
    );
}

criterion_group! { name = benches; config = common::config(); targets = bench }
criterion_main!(benches);
