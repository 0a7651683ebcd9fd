//! Arbitrary bytes → `spatial::model::urdf::from_str`: Ok or Err, never a panic. A model that
//! imports runs RNEA, CRBA, LᵀDL and both forward dynamics at the zero state (which may fail
//! with an error for a singular H, never panic).
#![no_main]
use libfuzzer_sys::fuzz_target;
use spatial::model::urdf;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    if let Ok(model) = urdf::from_str(&text) {
        rigidtree_fuzz::run_at_zero_state(&model);
    }
});
