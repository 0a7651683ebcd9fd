//! No heap allocation inside the algorithms: a counting global allocator over 1,000 calls each
//! (and none in a repeated small batch call, which reuses its thread's kept workspace).
//!
//! Only the allocations of the measuring thread count: the calls measured here all run on it
//! (the batches are small enough for the calling thread), and the test harness's own threads
//! allocate at times of their own (e.g. when it reports), which made a global count flaky.
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

std::thread_local! {
    /// This thread's allocations (a const-initialised `Cell`: reading it never allocates).
    static ALLOCATIONS: Cell<usize> = const { Cell::new(0) };
}

fn allocations() -> usize {
    ALLOCATIONS.with(Cell::get)
}

fn counted() {
    // `try_with`: during thread teardown the counter may be gone.
    let _ = ALLOCATIONS.try_with(|c| c.set(c.get() + 1));
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        counted();
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        counted();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

use spatial::random::{humanoid_tree, random_state, Rng};
use spatial::*;

fn count(mut f: impl FnMut()) -> usize {
    let before = allocations();
    for _ in 0..1000 {
        f();
    }
    allocations() - before
}

#[test]
fn fixed_base_algorithms_do_not_allocate() {
    let model = humanoid_tree(7);
    let n = model.dof();
    let mut data = Data::new(&model);
    let mut rng = Rng::new(1);
    let (q, qd, qdd) = random_state(&mut rng, n);
    let tau = rnea(&model, &mut data, &q, &qd, &qdd, None).to_vec();
    let f_ext = vec![Force::new(rng.vector3(1.0), rng.vector3(1.0)); n];
    let mut x = qdd.clone();
    // A small batch (40 samples: the calling thread, no pool) reuses the workspace its thread
    // kept from the previous call on this model: one warm-up call builds it.
    let batch_samples = 40;
    let (bq, bqd, bqdd) = (
        q.repeat(batch_samples),
        qd.repeat(batch_samples),
        qdd.repeat(batch_samples),
    );
    let btau = tau.repeat(batch_samples);
    let (mut bout, mut bh) = (
        vec![0.0; batch_samples * n],
        vec![0.0; batch_samples * n * n],
    );
    batch::inverse_dynamics_batch(&model, batch::Backend::Auto, &bq, &bqd, &bqdd, &mut bout);
    // A second model (as the CLI's walk alternates the two support feet): both are kept.
    let other = model.with_gravity(nalgebra::Vector3::new(0.0, 0.0, 9.81));
    batch::inverse_dynamics_batch(&other, batch::Backend::Auto, &bq, &bqd, &bqdd, &mut bout);
    // Contacts: a 6D sole and a 3D hand; the workspace sized once beforehand.
    let contacts = ContactSet::from_contacts(
        &model,
        vec![
            Contact::new(&model, "f_ankle_roll", ContactKind::SixD).unwrap(),
            Contact::new(&model, "r_elbow", ContactKind::ThreeD).unwrap(),
        ],
    );
    data.reserve_contacts(&contacts);
    let mut jac = nalgebra::DMatrix::zeros(6, n);
    let qdd_contact = contact_dynamics(&model, &mut data, &q, &qd, &tau, &contacts)
        .unwrap()
        .0
        .to_vec();
    // Sanity: the counter counts.
    assert!(count(|| drop(std::hint::black_box(vec![1.0; 3]))) >= 1000);
    let checks: Vec<(&str, usize)> = vec![
        (
            "rnea",
            count(|| {
                std::hint::black_box(rnea(&model, &mut data, &q, &qd, &qdd, None));
            }),
        ),
        (
            "rnea f_ext",
            count(|| {
                std::hint::black_box(rnea(&model, &mut data, &q, &qd, &qdd, Some(&f_ext)));
            }),
        ),
        (
            "nonlinear_effects",
            count(|| {
                nonlinear_effects(&model, &mut data, &q, &qd, None);
            }),
        ),
        (
            "gravity_torques",
            count(|| {
                gravity_torques(&model, &mut data, &q);
            }),
        ),
        (
            "crba",
            count(|| {
                crba(&model, &mut data, &q);
            }),
        ),
        (
            "ltdl",
            count(|| {
                crba(&model, &mut data, &q);
                ltdl(&model, &mut data).unwrap();
            }),
        ),
        (
            "ltdl_solve",
            count(|| {
                ltdl_solve(&model, &data, &mut x);
            }),
        ),
        (
            "forward_dynamics_crba",
            count(|| {
                forward_dynamics_crba(&model, &mut data, &q, &qd, &tau, None).unwrap();
            }),
        ),
        (
            "aba",
            count(|| {
                aba(&model, &mut data, &q, &qd, &tau, None).unwrap();
            }),
        ),
        (
            "aba f_ext",
            count(|| {
                aba(&model, &mut data, &q, &qd, &tau, Some(&f_ext)).unwrap();
            }),
        ),
        (
            "rnea_derivatives",
            count(|| {
                std::hint::black_box(rnea_derivatives(&model, &mut data, &q, &qd, &qdd, None));
            }),
        ),
        (
            "rnea_derivatives f_ext",
            count(|| {
                rnea_derivatives(&model, &mut data, &q, &qd, &qdd, Some(&f_ext));
            }),
        ),
        (
            "aba_derivatives f_ext",
            count(|| {
                aba_derivatives(&model, &mut data, &q, &qd, &tau, Some(&f_ext)).unwrap();
            }),
        ),
        (
            "forward_kinematics",
            count(|| forward_kinematics(&model, &mut data, &q)),
        ),
        (
            "center_of_mass",
            count(|| {
                std::hint::black_box(center_of_mass(&model, &mut data, &q));
            }),
        ),
        (
            "ccrba",
            count(|| {
                std::hint::black_box(ccrba(&model, &mut data, &q));
            }),
        ),
        (
            "centroidal_momentum",
            count(|| {
                std::hint::black_box(centroidal_momentum(&model, &mut data, &q, &qd));
            }),
        ),
        (
            "centroidal_momentum_rate",
            count(|| {
                std::hint::black_box(centroidal_momentum_rate(&model, &mut data, &q, &qd, &qdd));
            }),
        ),
        (
            "kinetic_energy",
            count(|| {
                kinetic_energy(&model, &mut data, &q, &qd);
            }),
        ),
        (
            "potential_energy",
            count(|| {
                potential_energy(&model, &mut data, &q);
            }),
        ),
        (
            "frame_kinematics + frame quantities",
            count(|| {
                frame_kinematics(&model, &mut data, &q, &qd, Some(&qdd));
                let loc = Location::Body(11);
                std::hint::black_box(frame_velocity(&model, &data, loc, ReferenceFrame::World));
                std::hint::black_box(frame_classical_acceleration(
                    &model,
                    &data,
                    loc,
                    ReferenceFrame::LocalWorldAligned,
                ));
                jacobian(&model, &data, loc, ReferenceFrame::Local, &mut jac);
            }),
        ),
        (
            "contact_dynamics",
            count(|| {
                contact_dynamics(&model, &mut data, &q, &qd, &tau, &contacts).unwrap();
            }),
        ),
        (
            "impulse_dynamics",
            count(|| {
                impulse_dynamics(&model, &mut data, &q, &qd, &contacts, 0.5).unwrap();
            }),
        ),
        (
            "contact_dynamics_derivatives",
            count(|| {
                contact_dynamics_derivatives(&model, &mut data, &q, &qd, &tau, &contacts).unwrap();
            }),
        ),
        (
            "contact_inverse_dynamics",
            count(|| {
                contact_inverse_dynamics(&model, &mut data, &q, &qd, &qdd_contact, &contacts)
                    .unwrap();
            }),
        ),
        (
            "batch::inverse_dynamics, 40 samples",
            count(|| {
                batch::inverse_dynamics_batch(
                    &model,
                    batch::Backend::Auto,
                    &bq,
                    &bqd,
                    &bqdd,
                    &mut bout,
                )
            }),
        ),
        (
            "batch::inverse_dynamics, 40 samples, two models in turn",
            count(|| {
                batch::inverse_dynamics_batch(
                    &model,
                    batch::Backend::Auto,
                    &bq,
                    &bqd,
                    &bqdd,
                    &mut bout,
                );
                batch::inverse_dynamics_batch(
                    &other,
                    batch::Backend::Auto,
                    &bq,
                    &bqd,
                    &bqdd,
                    &mut bout,
                );
            }),
        ),
        (
            "batch::mass_matrix, 40 samples",
            count(|| batch::mass_matrix_batch(&model, batch::Backend::Auto, &bq, &mut bh)),
        ),
        (
            "batch::forward_dynamics (ABA), 40 samples",
            count(|| {
                batch::forward_dynamics_batch(
                    &model,
                    batch::Backend::Auto,
                    batch::ForwardMethod::Aba,
                    &bq,
                    &bqd,
                    &btau,
                    &mut bout,
                )
                .unwrap()
            }),
        ),
    ];
    for (name, allocations) in &checks {
        assert_eq!(
            *allocations, 0,
            "{name} allocated {allocations} times in 1,000 calls"
        );
    }
}

#[test]
fn floating_base_algorithms_do_not_allocate() {
    let model = humanoid_tree(7).with_floating_base().unwrap();
    let mut data = Data::new(&model);
    let mut rng = Rng::new(2);
    let (q, qd, qdd) = spatial::random::random_model_state(&model, &mut rng);
    let tau = rnea(&model, &mut data, &q, &qd, &qdd, None).to_vec();
    let f_ext = vec![Force::new(rng.vector3(1.0), rng.vector3(1.0)); model.bodies().len() + 1];
    let mut x = qdd.clone();
    let mut q_next = q.clone();
    let mut dq = qd.clone();
    // Standing on two 6D contacts; the workspace sized once beforehand.
    let contacts = ContactSet::from_contacts(
        &model,
        vec![
            Contact::new(&model, "f_ankle_roll", ContactKind::SixD).unwrap(),
            Contact::new(&model, "r_elbow", ContactKind::SixD).unwrap(),
        ],
    );
    data.reserve_contacts(&contacts);
    let qdd_contact = contact_dynamics(&model, &mut data, &q, &qd, &tau, &contacts)
        .unwrap()
        .0
        .to_vec();
    let checks: Vec<(&str, usize)> = vec![
        (
            "contact_dynamics",
            count(|| {
                contact_dynamics(&model, &mut data, &q, &qd, &tau, &contacts).unwrap();
            }),
        ),
        (
            "impulse_dynamics",
            count(|| {
                impulse_dynamics(&model, &mut data, &q, &qd, &contacts, 0.5).unwrap();
            }),
        ),
        (
            "contact_dynamics_derivatives",
            count(|| {
                contact_dynamics_derivatives(&model, &mut data, &q, &qd, &tau, &contacts).unwrap();
            }),
        ),
        (
            "contact_inverse_dynamics",
            count(|| {
                contact_inverse_dynamics(&model, &mut data, &q, &qd, &qdd_contact, &contacts)
                    .unwrap();
            }),
        ),
        (
            "rnea",
            count(|| {
                std::hint::black_box(rnea(&model, &mut data, &q, &qd, &qdd, Some(&f_ext)));
            }),
        ),
        (
            "crba",
            count(|| {
                std::hint::black_box(crba(&model, &mut data, &q));
            }),
        ),
        (
            "ltdl",
            count(|| {
                crba(&model, &mut data, &q);
                ltdl(&model, &mut data).unwrap();
                ltdl_solve(&model, &data, &mut x);
            }),
        ),
        (
            "rnea_derivatives",
            count(|| {
                std::hint::black_box(rnea_derivatives(
                    &model,
                    &mut data,
                    &q,
                    &qd,
                    &qdd,
                    Some(&f_ext),
                ));
            }),
        ),
        (
            "aba_derivatives",
            count(|| {
                aba_derivatives(&model, &mut data, &q, &qd, &tau, Some(&f_ext)).unwrap();
            }),
        ),
        (
            "aba",
            count(|| {
                aba(&model, &mut data, &q, &qd, &tau, Some(&f_ext)).unwrap();
            }),
        ),
        (
            "forward_dynamics_crba",
            count(|| {
                forward_dynamics_crba(&model, &mut data, &q, &qd, &tau, None).unwrap();
            }),
        ),
        (
            "forward_kinematics",
            count(|| forward_kinematics(&model, &mut data, &q)),
        ),
        (
            "kinetic_energy",
            count(|| {
                std::hint::black_box(kinetic_energy(&model, &mut data, &q, &qd));
            }),
        ),
        (
            "center_of_mass",
            count(|| {
                std::hint::black_box(center_of_mass(&model, &mut data, &q));
            }),
        ),
        (
            "integrate_into",
            count(|| model.integrate_into(&q, &qd, 0.01, &mut q_next)),
        ),
        (
            "difference_into",
            count(|| model.difference_into(&q, &q_next, &mut dq)),
        ),
    ];
    for (name, allocations) in &checks {
        assert_eq!(
            *allocations, 0,
            "{name} allocated {allocations} times in 1,000 calls (floating base)"
        );
    }
}
