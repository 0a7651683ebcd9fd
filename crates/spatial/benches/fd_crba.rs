//! Forward dynamics through the mass matrix, `q̈ = H⁻¹(τ − C)` (RNEA for C, CRBA for H, sparse
//! LᵀDL solve): single call and 10,000-sample batch on each model.
mod common;
use criterion::{criterion_group, criterion_main, Criterion};
use spatial::batch::ForwardMethod;

fn bench(c: &mut Criterion) {
    common::bench_algorithm(
        c,
        "fd_crba",
        |m, d, q, qd, tau| {
            spatial::forward_dynamics_crba(m, d, q, qd, tau, None).expect("regular")[0]
        },
        |m, s, out| {
            spatial::batch::forward_dynamics_batch(
                m,
                spatial::batch::Backend::Auto,
                ForwardMethod::Crba,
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
