//! Derivatives of the dynamics: `rnea_derivatives` and `aba_derivatives` per call and in a
//! 1,000-sample batch (3·n² outputs per sample, so a smaller batch than the other benches), and
//! for comparison `∂τ/∂q`, `∂τ/∂q̇` by central finite differences through the RNEA (4n calls).
mod common;
use common::{models, States, SINGLE_STATES};
use criterion::{
    criterion_group, criterion_main, BenchmarkId, Criterion, SamplingMode, Throughput,
};
use spatial::batch::{aba_derivatives_batch, rnea_derivatives_batch, Backend};
use spatial::{aba_derivatives, rnea, rnea_derivatives, Data, Model};
use std::hint::black_box;

const BATCH: usize = 1_000;

/// Central differences of the RNEA in q and q̇ (step 1e-6): `out` = the n × 2n matrix
/// `[∂τ/∂q ∂τ/∂q̇]`, column-major.
fn finite_differences(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    out: &mut [f64],
) {
    let n = model.dof();
    let (mut x, mut y) = (q.to_vec(), qd.to_vec());
    let h = 1e-6;
    let mut column = |c: usize, x: &[f64], y: &[f64], sign: f64, out: &mut [f64]| {
        let tau = rnea(model, data, x, y, qdd, None);
        for (o, t) in out[c * n..(c + 1) * n].iter_mut().zip(tau) {
            *o = if sign > 0.0 { *t } else { (*o - t) / (2.0 * h) };
        }
    };
    for c in 0..n {
        x[c] = q[c] + h;
        column(c, &x, qd, 1.0, out);
        x[c] = q[c] - h;
        column(c, &x, qd, -1.0, out);
        x[c] = q[c];
        y[c] = qd[c] + h;
        column(n + c, q, &y, 1.0, out);
        y[c] = qd[c] - h;
        column(n + c, q, &y, -1.0, out);
        y[c] = qd[c];
    }
}

fn bench(c: &mut Criterion) {
    let models = models();
    let mut g = c.benchmark_group("derivatives/single");
    for (name, model) in &models {
        let states = States::new(model.dof(), SINGLE_STATES, 1);
        let mut data = Data::new(model);
        let mut fd_out = vec![0.0; 2 * model.dof() * model.dof()];
        g.throughput(Throughput::Elements(1));
        g.bench_function(BenchmarkId::new("rnea_derivatives", name), |b| {
            let mut k = 0;
            b.iter(|| {
                let (q, qd, x) = states.get(k);
                k = (k + 1) % SINGLE_STATES;
                black_box(rnea_derivatives(model, &mut data, black_box(q), qd, x, None).0[(0, 0)])
            })
        });
        g.bench_function(BenchmarkId::new("aba_derivatives", name), |b| {
            let mut k = 0;
            b.iter(|| {
                let (q, qd, x) = states.get(k);
                k = (k + 1) % SINGLE_STATES;
                let r = aba_derivatives(model, &mut data, black_box(q), qd, x, None);
                black_box(r.expect("regular").0[(0, 0)])
            })
        });
        g.bench_function(BenchmarkId::new("rnea_finite_differences", name), |b| {
            let mut k = 0;
            b.iter(|| {
                let (q, qd, x) = states.get(k);
                k = (k + 1) % SINGLE_STATES;
                finite_differences(model, &mut data, black_box(q), qd, x, &mut fd_out);
                black_box(fd_out[0])
            })
        });
    }
    g.finish();
    let mut g = c.benchmark_group("derivatives/batch");
    g.sample_size(10).sampling_mode(SamplingMode::Flat);
    for (name, model) in &models {
        let n = model.dof();
        let states = States::new(n, BATCH, 2);
        let mut out = vec![0.0; BATCH * 3 * n * n];
        g.throughput(Throughput::Elements(BATCH as u64));
        g.bench_function(BenchmarkId::new("rnea_derivatives", name), |b| {
            b.iter(|| {
                rnea_derivatives_batch(
                    model,
                    Backend::Auto,
                    &states.q,
                    &states.qd,
                    &states.x,
                    &mut out,
                );
                black_box(out[0])
            })
        });
        g.bench_function(BenchmarkId::new("aba_derivatives", name), |b| {
            b.iter(|| {
                aba_derivatives_batch(
                    model,
                    Backend::Auto,
                    &states.q,
                    &states.qd,
                    &states.x,
                    &mut out,
                )
                .expect("regular");
                black_box(out[0])
            })
        });
    }
    g.finish();
}

criterion_group! { name = benches; config = common::config(); targets = bench }
criterion_main!(benches);
