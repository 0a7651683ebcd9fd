//! The exceptions of the `rigidtree` Python package.
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

pyo3::create_exception!(
    rigidtree,
    ModelError,
    PyValueError,
    "A model description or transformation is invalid (bad URDF, unknown link or joint name). \
     The message is the engine's, naming the element at fault."
);

pyo3::create_exception!(
    rigidtree,
    DynamicsError,
    PyValueError,
    "A dynamics computation has no solution: the joint-space inertia is singular at a joint \
     (forward dynamics), the support does not push on the ground (ZMP), or a result is not \
     finite because the inputs are too large (e.g. velocities of 1e200 overflow). Attributes: \
     `joint` (the joint's name, None for the ZMP and the support wrench) and `sample` (index of \
     the first failing state of a batch, or None for a single state)."
);

pyo3::create_exception!(
    rigidtree,
    TrajectoryError,
    PyValueError,
    "A trajectory CSV file breaks the format (missing header, a field that is not a finite \
     number, wrong field count, ...). The message names the file, line and column."
);

/// A `ModelError` with the engine's message.
pub fn model_error(message: impl Into<String>) -> PyErr {
    ModelError::new_err(message.into())
}

/// A `DynamicsError` carrying `joint` and `sample` attributes.
pub fn dynamics_error(py: Python<'_>, e: &spatial::DynamicsError, sample: Option<usize>) -> PyErr {
    let message = match sample {
        Some(s) => format!("sample {s}: {e}"),
        None => e.to_string(),
    };
    let err = DynamicsError::new_err(message);
    let joint = match e {
        spatial::DynamicsError::SingularInertia { joint } => Some(joint.clone()),
        #[allow(unreachable_patterns)]
        _ => None,
    };
    let value = err.value(py);
    // Setting attributes on a fresh exception instance cannot fail in practice; ignore if so.
    let _ = value.setattr("joint", joint);
    let _ = value.setattr("sample", sample);
    err
}

/// A `DynamicsError` for a ZMP without normal support force.
pub fn no_zmp_error(py: Python<'_>, message: String, sample: Option<usize>) -> PyErr {
    let err = DynamicsError::new_err(message);
    let value = err.value(py);
    let _ = value.setattr("joint", py.None());
    let _ = value.setattr("sample", sample);
    err
}

/// The index of the first value that is NaN or infinite, if any (one vectorised pass in the
/// common case where all are finite).
pub fn first_non_finite(values: &[f64]) -> Option<usize> {
    if values.iter().fold(true, |all, v| all & v.is_finite()) {
        None
    } else {
        values.iter().position(|v| !v.is_finite())
    }
}

/// A `DynamicsError` for a result that is not finite: `value`, at `index` of a result with
/// `width` values per sample (`batch` is None for a single state); `joints` names the values
/// per joint, or None when they are not per joint.
pub fn overflow_error(
    py: Python<'_>,
    what: &str,
    joints: Option<&spatial::Model>,
    value: f64,
    index: usize,
    width: usize,
    batch: Option<usize>,
) -> PyErr {
    let sample = batch.map(|_| index / width.max(1));
    let joint = joints.and_then(|m| {
        m.joint_names()
            .nth(index % width.max(1))
            .map(str::to_string)
    });
    let subject = match &joint {
        Some(j) => format!("joint \"{j}\": {what}"),
        None => what.to_string(),
    };
    let message = format!(
        "{}{subject} is not finite ({value}): the inputs are too large",
        sample.map(|s| format!("sample {s}: ")).unwrap_or_default()
    );
    let err = DynamicsError::new_err(message);
    let v = err.value(py);
    let _ = v.setattr("joint", joint);
    let _ = v.setattr("sample", sample);
    err
}
