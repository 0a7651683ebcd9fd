//! Contact dynamics (6D contacts at both soles), its derivatives and impulse dynamics, single
//! calls on models/hoap3.urdf with a free-flyer at WAIST (nv = 32, 12 constraint rows: the case
//! of issue 17's speed targets), on models/hoap3.urdf fixed at WAIST (26 DoF, 12 rows) and on
//! the 23-DoF humanoid tree fixed at one sole with a 6D contact at the other (6 rows).
mod common;
use criterion::{criterion_group, criterion_main, Criterion};
use spatial::random::{humanoid_tree, random_configuration, Rng};
use spatial::{
    contact_dynamics, contact_dynamics_derivatives, impulse_dynamics, ContactKind, ContactSet,
    Data, Model,
};

fn cases() -> Vec<(&'static str, Model, ContactSet)> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/hoap3.urdf");
    let hoap3 = spatial::model::urdf::from_file(path).expect("models/hoap3.urdf");
    let soles = ContactSet::new(&hoap3, &["R_FOOT", "L_FOOT"], ContactKind::SixD).unwrap();
    let floating = hoap3.with_floating_base().expect("a fixed-base model");
    let floating_soles =
        ContactSet::new(&floating, &["R_FOOT", "L_FOOT"], ContactKind::SixD).unwrap();
    let tree = humanoid_tree(1);
    let foot = ContactSet::new(&tree, &["f_ankle_roll"], ContactKind::SixD).unwrap();
    vec![
        ("hoap3-floating-two-soles", floating, floating_soles),
        ("hoap3-two-soles", hoap3, soles),
        ("humanoid23-one-sole", tree, foot),
    ]
}

fn bench(c: &mut Criterion) {
    for (name, model, set) in cases() {
        let n = model.nv();
        let mut rng = Rng::new(7);
        let states: Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> = (0..common::SINGLE_STATES)
            .map(|_| {
                // Joints in ±1 rad, a floating base anywhere in ±1 m with a unit quaternion.
                let q = if model.is_floating() {
                    random_configuration(&model, &mut rng)
                } else {
                    rng.vec(n, 1.0)
                };
                (q, rng.vec(n, 1.0), rng.vec(n, 1.0))
            })
            .collect();
        let mut data = Data::new(&model);
        data.reserve_contacts(&set);
        let mut k = 0;
        c.bench_function(&format!("contact_dynamics/{name}"), |b| {
            b.iter(|| {
                let (q, qd, tau) = &states[k % states.len()];
                k += 1;
                contact_dynamics(&model, &mut data, q, qd, tau, &set)
                    .expect("regular")
                    .0[0]
            })
        });
        c.bench_function(&format!("contact_dynamics_derivatives/{name}"), |b| {
            b.iter(|| {
                let (q, qd, tau) = &states[k % states.len()];
                k += 1;
                contact_dynamics_derivatives(&model, &mut data, q, qd, tau, &set)
                    .expect("regular")
                    .dqdd_dq[(0, 0)]
            })
        });
        c.bench_function(&format!("impulse_dynamics/{name}"), |b| {
            b.iter(|| {
                let (q, qd, _) = &states[k % states.len()];
                k += 1;
                impulse_dynamics(&model, &mut data, q, qd, &set, 0.0)
                    .expect("regular")
                    .0[0]
            })
        });
    }
}

criterion_group! { name = benches; config = common::config(); targets = bench }
criterion_main!(benches);
