//! URDF import driven by a structure-aware mutator (numbers, joint types, link references,
//! names, whole elements; see `rigidtree_fuzz::urdf_mutator`), seeded with real URDFs
//! (`corpus/urdf_mutated/`: HOAP-3 and small hand-written robots).
//!
//! Checks: import never panics; an imported model runs every algorithm at the zero state without
//! a panic; and its URDF export (`spatial::model::export::to_urdf`) imports again, with the same
//! number of joints, and runs too.
#![no_main]
use libfuzzer_sys::{fuzz_mutator, fuzz_target, fuzzer_mutate};
use rigidtree_fuzz::{run_at_zero_state, urdf_mutator, Rng};
use spatial::model::{export, urdf};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(model) = urdf::from_str(text) else {
        return;
    };
    run_at_zero_state(&model);
    let exported = export::to_urdf(&model, "fuzz");
    match urdf::from_str(&exported) {
        Ok(again) => {
            assert_eq!(
                again.dof(),
                model.dof(),
                "export changed the number of joints"
            );
            run_at_zero_state(&again);
        }
        Err(e) => panic!("the export of an imported model does not import: {e}\n{exported}"),
    }
});

fuzz_mutator!(|data: &mut [u8], size: usize, max_size: usize, seed: u32| {
    let mut rng = Rng::new(u64::from(seed));
    // A quarter of the time, and for text that is not UTF-8, libFuzzer's own byte mutations.
    if rng.below(4) == 0 {
        return fuzzer_mutate(data, size, max_size);
    }
    let Ok(text) = std::str::from_utf8(&data[..size]) else {
        return fuzzer_mutate(data, size, max_size);
    };
    let mut mutated = None;
    for _ in 0..1 + rng.below(3) {
        let base = mutated.as_deref().unwrap_or(text);
        if let Some(m) = urdf_mutator::mutate(base, &mut rng) {
            mutated = Some(m);
        }
    }
    match mutated {
        Some(m) if m.len() <= max_size => {
            data[..m.len()].copy_from_slice(m.as_bytes());
            m.len()
        }
        _ => fuzzer_mutate(data, size, max_size),
    }
});
