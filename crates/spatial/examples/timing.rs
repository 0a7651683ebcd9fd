//! Quick single-call timing of the four algorithms on the 23-DoF humanoid tree (median of rounds).
use spatial::random::{humanoid_tree, random_state, Rng};
use spatial::*;
use std::hint::black_box;
use std::time::Instant;

// The one median of the project's timing code (crates/cli/src/clock.rs, std only).
#[path = "../../cli/src/clock.rs"]
mod clock;

fn median_ns(mut f: impl FnMut()) -> f64 {
    for _ in 0..20_000 {
        f();
    }
    let rounds: Vec<f64> = (0..15)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..20_000 {
                f();
            }
            t.elapsed().as_nanos() as f64 / 20_000.0
        })
        .collect();
    clock::median(rounds)
}

fn main() {
    let model = humanoid_tree(1);
    let n = model.dof();
    let mut data = Data::new(&model);
    let mut rng = Rng::new(2);
    let (q, qd, qdd) = random_state(&mut rng, n);
    let tau = rnea(&model, &mut data, &q, &qd, &qdd, None).to_vec();
    let t_rnea = median_ns(|| {
        black_box(rnea(&model, &mut data, black_box(&q), &qd, &qdd, None));
    });
    let t_crba = median_ns(|| {
        black_box(crba(&model, &mut data, black_box(&q)));
    });
    let t_fd = median_ns(|| {
        black_box(
            forward_dynamics_crba(&model, &mut data, black_box(&q), &qd, &tau, None).unwrap(),
        );
    });
    let t_aba = median_ns(|| {
        black_box(aba(&model, &mut data, black_box(&q), &qd, &tau, None).unwrap());
    });
    println!("23-DoF humanoid: rnea {t_rnea:.0} ns, crba {t_crba:.0} ns, fd-crba {t_fd:.0} ns, aba {t_aba:.0} ns");
}
