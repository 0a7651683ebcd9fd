//! Runs one algorithm N times on the 23-DoF humanoid tree, for instruction counting under
//! `valgrind --tool=callgrind` (machine-load independent): `count <algo> <N>`
//! (`COUNT_URDF=file.urdf` for another model).
use spatial::random::{humanoid_tree, random_state, Rng};
use spatial::*;
use std::hint::black_box;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let algo = args.get(1).map(String::as_str).unwrap_or("rnea");
    let calls: usize = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(1000);
    // COUNT_URDF=path: that model instead of the 23-DoF humanoid tree.
    let model = match std::env::var("COUNT_URDF") {
        Ok(path) => spatial::model::urdf::from_file(&path).expect("URDF"),
        Err(_) => humanoid_tree(1),
    };
    let mut data = Data::new(&model);
    let (q, qd, qdd) = random_state(&mut Rng::new(2), model.dof());
    let tau = rnea(&model, &mut data, &q, &qd, &qdd, None).to_vec();
    crba(&model, &mut data, &q);
    ltdl(&model, &mut data).unwrap();
    // The lane kernels at width 1 (docs/ARCHITECTURE.md's decision): `rnea-lane1`, `aba-lane1`.
    #[cfg(target_arch = "x86_64")]
    let mut kernels = GenericKernels::new(&model);
    for _ in 0..calls {
        match algo {
            "rnea" => {
                black_box(rnea(&model, &mut data, black_box(&q), &qd, &qdd, None));
            }
            "crba" => {
                black_box(crba(&model, &mut data, black_box(&q)));
            }
            "fd" => {
                black_box(
                    forward_dynamics_crba(&model, &mut data, black_box(&q), &qd, &tau, None)
                        .unwrap(),
                );
            }
            "aba" => {
                black_box(aba(&model, &mut data, black_box(&q), &qd, &tau, None).unwrap());
            }
            "rnea-derivatives" => {
                black_box(rnea_derivatives(
                    &model,
                    &mut data,
                    black_box(&q),
                    &qd,
                    &qdd,
                    None,
                ));
            }
            "aba-derivatives" => {
                black_box(
                    aba_derivatives(&model, &mut data, black_box(&q), &qd, &tau, None).unwrap(),
                );
            }
            "ltdl" => {
                ltdl(&model, &mut data).unwrap();
                black_box(&data);
            }
            "solve" => {
                let mut x = black_box(tau.clone());
                ltdl_solve(&model, &data, &mut x);
                black_box(&x);
            }
            #[cfg(target_arch = "x86_64")]
            "rnea-lane1" => {
                black_box(kernels.rnea(black_box(&q), &qd, &qdd));
            }
            #[cfg(target_arch = "x86_64")]
            "aba-lane1" => {
                black_box(kernels.aba(black_box(&q), &qd, &tau).unwrap());
            }
            "none" => {}
            _ => panic!("unknown algorithm {algo}"),
        }
    }
}
