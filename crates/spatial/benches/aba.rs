//! ABA forward dynamics `q̈ = FD(q, q̇, τ)`: single call and 10,000-sample batch on each model.
mod common;
use criterion::{criterion_group, criterion_main, Criterion};
use spatial::batch::ForwardMethod;

fn bench(c: &mut Criterion) {
    common::bench_algorithm(
        c,
        "aba",
        |m, d, q, qd, tau| spatial::aba(m, d, q, qd, tau, None).expect("regular")[0],
        |m, s, out| {
            spatial::batch::forward_dynamics_batch(
                m,
                spatial::batch::Backend::Auto,
                ForwardMethod::Aba,
                &s.q,
                &s.qd,
                &s.x,
                out,
            )
            .expect("regular")
        },
        |n| n,
    );
}

criterion_group! { name = benches; config = common::config(); targets = bench }
criterion_main!(benches);
