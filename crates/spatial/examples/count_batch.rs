//! Runs one batch function R times on random states of the 23-DoF humanoid tree (1024 samples
//! per call, `COUNT_N` for another number) with the 8-lane backend, for instruction counting
//! under `valgrind --tool=callgrind` (machine-load independent):
//! `RAYON_NUM_THREADS=1 count_batch <algo> <R>` with `algo` one of `crba`
//! (`batch::mass_matrix_batch`), `fd-crba` (`batch::forward_dynamics_batch` by CRBA + LᵀDL), `fd-aba`,
//! `rnea` (`batch::inverse_dynamics_batch`), `rnea-derivatives`, `aba-derivatives` or `none` (the
//! set-up alone); `COUNT_URDF=path` for another model. `COUNT_BACKEND=4` for 4
//! lanes, `scalar` for the scalar loop.
//!
//! Per sample: the counts of R = 2 and R = 1 (or of R and `none`) subtracted, divided by the
//! samples of the extra calls, e.g.
//! `valgrind --tool=callgrind --callgrind-out-file=/dev/null target/release/examples/count_batch
//! crba 2` (callgrind counts every byte of glibc's `rep stosb` memset as an instruction, which
//! inflates the per-call workspace set-up at small N).
use spatial::batch::Backend;
use spatial::batch::{self, ForwardMethod};
use spatial::random::{humanoid_tree, Rng};
use std::hint::black_box;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let algo = args.get(1).map(String::as_str).unwrap_or("crba");
    let calls: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(10);
    let backend = match std::env::var("COUNT_BACKEND").as_deref() {
        Ok("4") => Backend::Lanes4,
        Ok("scalar") => Backend::Scalar,
        _ => Backend::Lanes8,
    };
    let samples: usize = std::env::var("COUNT_N")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1024);
    let model = match std::env::var("COUNT_URDF") {
        Ok(path) => spatial::model::urdf::from_file(&path).expect("URDF"),
        Err(_) => humanoid_tree(1),
    };
    let n = model.dof();
    let mut rng = Rng::new(2);
    let q = rng.vec(samples * n, 1.0);
    let qd = rng.vec(samples * n, 1.0);
    let tau = rng.vec(samples * n, 1.0);
    let mut out_v = vec![0.0; samples * n];
    let mut out_h = vec![0.0; samples * n * n];
    let derivatives = algo.ends_with("-derivatives");
    let mut out_d = vec![0.0; if derivatives { 3 * samples * n * n } else { 0 }];
    for _ in 0..calls {
        match algo {
            "crba" => batch::mass_matrix_batch(&model, backend, black_box(&q), &mut out_h),
            "fd-crba" => batch::forward_dynamics_batch(
                &model,
                backend,
                ForwardMethod::Crba,
                black_box(&q),
                &qd,
                &tau,
                &mut out_v,
            )
            .unwrap(),
            "fd-aba" => batch::forward_dynamics_batch(
                &model,
                backend,
                ForwardMethod::Aba,
                black_box(&q),
                &qd,
                &tau,
                &mut out_v,
            )
            .unwrap(),
            "rnea" => {
                batch::inverse_dynamics_batch(&model, backend, black_box(&q), &qd, &tau, &mut out_v)
            }
            "rnea-derivatives" => {
                batch::rnea_derivatives_batch(&model, backend, black_box(&q), &qd, &tau, &mut out_d)
            }
            "aba-derivatives" => {
                batch::aba_derivatives_batch(&model, backend, black_box(&q), &qd, &tau, &mut out_d)
                    .unwrap()
            }
            "none" => {}
            _ => panic!("unknown algorithm {algo}"),
        }
        black_box((&out_v, &out_h, &out_d));
    }
}
