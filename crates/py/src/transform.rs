//! Model transformations and built-in models, from the engine crates.
use crate::errors::model_error;
use pyo3::prelude::*;
use spatial::Model;

/// The same model fixed to the world at `link` (a link or frame).
pub fn reroot(model: &Model, link: &str) -> PyResult<Model> {
    spatial::model::reroot::reroot(model, link)
        .map_err(|e| model_error(format!("reroot({link:?}): {e}")))
}

/// The model with `values` joints welded at the given positions.
pub fn lock(model: &Model, values: &[(String, f64)]) -> PyResult<Model> {
    spatial::model::lock::lock(model, values).map_err(|e| model_error(format!("lock: {e}")))
}

/// A built-in model by name.
pub fn builtin(name: &str) -> PyResult<Model> {
    hoap3::models::builtin(name).map_err(|e| match e {
        hoap3::models::BuiltinError::Unknown(_) => model_error(format!(
            "unknown built-in model {name:?} (built-ins: {})",
            hoap3::models::BUILTIN_NAMES.join(", ")
        )),
        other => model_error(other.to_string()),
    })
}

/// The built-in model names.
pub fn builtin_names() -> Vec<String> {
    hoap3::models::BUILTIN_NAMES
        .iter()
        .map(|s| s.to_string())
        .collect()
}
