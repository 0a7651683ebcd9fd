//! The `rigidtree` Python package's native module, `rigidtree._rigidtree` (built by maturin;
//! see `crates/py/pyproject.toml`). The public Python API is re-exported by
//! `python/rigidtree/__init__.py`; this module's types are in `python/rigidtree/_rigidtree.pyi`
//! (checked against the built module by `python -m mypy.stubtest rigidtree` in
//! `scripts/test-all`).
//!
//! Every argument is validated here before any engine call (the engine asserts on lengths), so
//! no Rust panic reaches Python; batches go through `spatial::batch` with the GIL released.
use pyo3::prelude::*;

mod animate;
mod centroidal;
mod configuration;
mod contact_derivatives;
mod contacts;
mod convert;
mod derivatives;
mod errors;
mod generators;
mod model;
mod par;
mod trajectory;
mod transform;

/// Rigid-body tree dynamics (RNEA, CRBA, ABA) of the rigidtree engine.
#[pymodule]
#[pyo3(name = "_rigidtree")]
fn rigidtree_module(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<model::PyModel>()?;
    m.add("ModelError", py.get_type::<errors::ModelError>())?;
    m.add("DynamicsError", py.get_type::<errors::DynamicsError>())?;
    m.add("TrajectoryError", py.get_type::<errors::TrajectoryError>())?;
    m.add_function(wrap_pyfunction!(model::model_from_recipe, m)?)?;
    m.add_function(wrap_pyfunction!(trajectory::read_trajectory, m)?)?;
    m.add_function(wrap_pyfunction!(trajectory::write_trajectory, m)?)?;
    m.add_function(wrap_pyfunction!(generators::walk_py, m)?)?;
    m.add_function(wrap_pyfunction!(generators::walk_defaults, m)?)?;
    m.add_function(wrap_pyfunction!(generators::dance_py, m)?)?;
    m.add_function(wrap_pyfunction!(generators::dance_defaults, m)?)?;
    m.add_function(wrap_pyfunction!(batch_backend, m)?)?;
    m.add_function(wrap_pyfunction!(animate::animate_html, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}

/// The backend of every batch call of the module (`_batch_backend`), as `Backend` codes:
/// 0 auto, 1 scalar, 2 lanes4, 3 lanes8.
static BACKEND: std::sync::atomic::AtomicU8 = std::sync::atomic::AtomicU8::new(0);

const BACKENDS: [spatial::batch::Backend; 4] = [
    spatial::batch::Backend::Auto,
    spatial::batch::Backend::Scalar,
    spatial::batch::Backend::Lanes4,
    spatial::batch::Backend::Lanes8,
];

/// The backend the module's batch calls pass to `spatial::batch`.
pub(crate) fn backend() -> spatial::batch::Backend {
    BACKENDS[usize::from(BACKEND.load(std::sync::atomic::Ordering::Relaxed)) % 4]
}

/// Test and benchmark hook: with `name` (`"auto"`, `"scalar"`, `"lanes4"`, `"lanes8"`), makes
/// every later batch call of the module use that evaluation backend of `spatial::batch`;
/// returns the backend in use (resolved for this CPU). `"scalar"` makes every batch a loop of single calls; with the lane
/// backends (x86-64 with AVX2 and FMA) inverse dynamics, C, G and ABA are still bit for bit that
/// loop, while the mass matrix, CRBA forward dynamics and the RNEA and ABA derivatives agree
/// with it to rounding (1e-13, times cond(M) for the ABA derivatives).
#[pyfunction]
#[pyo3(name = "_batch_backend", signature = (name=None))]
fn batch_backend(name: Option<&str>) -> PyResult<&'static str> {
    if let Some(name) = name {
        let Some(code) = BACKENDS.iter().position(|b| b.name() == name) else {
            return Err(pyo3::exceptions::PyValueError::new_err(format!(
                "backend: expected \"auto\", \"scalar\", \"lanes4\" or \"lanes8\", got {name:?}"
            )));
        };
        BACKEND.store(code as u8, std::sync::atomic::Ordering::Relaxed);
    }
    Ok(backend().resolve().name())
}
