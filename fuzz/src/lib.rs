//! Helpers shared by the fuzz targets of rigidtree (see `docs/FUZZING.md`).
use spatial::{
    aba, center_of_mass, crba, forward_dynamics_crba, forward_kinematics, kinetic_energy, ltdl,
    potential_energy, rnea, Data, Model,
};

/// Models larger than this are only imported, not run (keeps one execution fast: H is n × n).
pub const MAX_RUN_DOF: usize = 400;

/// Runs RNEA, CRBA, LᵀDL, ABA, CRBA forward dynamics, kinematics and energies of `model` at the
/// zero state. Nothing may panic; the forward dynamics may return an error (singular H).
/// Returns whether both forward dynamics succeeded.
pub fn run_at_zero_state(model: &Model) -> bool {
    let n = model.dof();
    if n > MAX_RUN_DOF {
        return false;
    }
    let z = vec![0.0; n];
    let mut data = Data::new(model);
    let tau = rnea(model, &mut data, &z, &z, &z, None).to_vec();
    let _ = crba(model, &mut data, &z);
    let factored = ltdl(model, &mut data).is_ok();
    let by_aba = aba(model, &mut data, &z, &z, &tau, None).is_ok();
    let by_crba = forward_dynamics_crba(model, &mut data, &z, &z, &tau, None).is_ok();
    forward_kinematics(model, &mut data, &z);
    let _ = center_of_mass(model, &mut data, &z);
    let _ = kinetic_energy(model, &mut data, &z, &z);
    let _ = potential_energy(model, &mut data, &z);
    factored && by_aba && by_crba
}

/// A tiny deterministic generator (SplitMix64) for the custom mutator.
#[derive(Clone, Debug)]
pub struct SplitMix(pub u64);

impl SplitMix {
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `0..n` (`n` > 0).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n.max(1) as u64) as usize
    }

    /// One element of a non-empty slice.
    pub fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }
}

pub mod urdf_mutator;
