//! Helpers shared by the fuzz targets of rigidtree (see `docs/FUZZING.md`).
use spatial::{
    aba, center_of_mass, crba, forward_dynamics_crba, forward_kinematics, kinetic_energy, ltdl,
    potential_energy, rnea, Data, Model,
};

/// Models larger than this are only imported, not run (keeps one execution fast: H is n × n).
pub const MAX_RUN_DOF: usize = 400;

/// Runs RNEA, CRBA, LᵀDL, ABA, CRBA forward dynamics, kinematics and energies of `model` at the
/// zero state (the neutral configuration, `nq` values: a URDF whose root joint is `floating`
/// loads with a free-flyer, whose neutral quaternion is the identity; zero velocities and
/// accelerations, `nv`). Nothing may panic; the forward dynamics may return an error (singular
/// H). Returns whether both forward dynamics succeeded.
pub fn run_at_zero_state(model: &Model) -> bool {
    let n = model.nv();
    if n > MAX_RUN_DOF {
        return false;
    }
    let q = model.neutral();
    let z = vec![0.0; n];
    let mut data = Data::new(model);
    let tau = rnea(model, &mut data, &q, &z, &z, None).to_vec();
    let _ = crba(model, &mut data, &q);
    let factored = ltdl(model, &mut data).is_ok();
    let by_aba = aba(model, &mut data, &q, &z, &tau, None).is_ok();
    let by_crba = forward_dynamics_crba(model, &mut data, &q, &z, &tau, None).is_ok();
    forward_kinematics(model, &mut data, &q);
    let _ = center_of_mass(model, &mut data, &q);
    let _ = kinetic_energy(model, &mut data, &q, &z);
    let _ = potential_energy(model, &mut data, &q);
    factored && by_aba && by_crba
}

/// The custom mutator's generator: the project's one SplitMix64 (`spatial::random::Rng`).
pub use spatial::random::Rng;

/// One element of a non-empty slice.
pub fn pick<'a, T>(rng: &mut Rng, items: &'a [T]) -> &'a T {
    &items[rng.below(items.len())]
}

pub mod urdf_mutator;
