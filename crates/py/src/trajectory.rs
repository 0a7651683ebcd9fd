//! The trajectory CSV format, through `rigidtree_trajectory` (the one reader and writer of
//! the format, shared with the command line). The Python `Trajectory` class wraps these two functions.
use crate::convert::{self, shape_str};
use crate::errors::TrajectoryError;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1};
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyPermissionError, PyValueError};
use pyo3::prelude::*;
use rigidtree_trajectory::{self as csv, Error, Trajectory};
use std::path::PathBuf;

fn to_py_err(e: Error) -> PyErr {
    let message = e.to_string();
    match e.io_kind() {
        Some(std::io::ErrorKind::NotFound) => PyFileNotFoundError::new_err(message),
        Some(std::io::ErrorKind::PermissionDenied) => PyPermissionError::new_err(message),
        Some(_) => PyOSError::new_err(message),
        None => TrajectoryError::new_err(message),
    }
}

/// Reads a whole trajectory CSV file: returns `(time, root, columns, data)` with `time` a
/// `(N,)` array or None, `root` a list of N str or None, `columns` the numeric column names and
/// `data` an `(N, len(columns))` array.
#[pyfunction]
#[pyo3(name = "_read_trajectory")]
#[allow(clippy::type_complexity)]
pub fn read_trajectory<'py>(
    py: Python<'py>,
    path: PathBuf,
) -> PyResult<(
    Option<Bound<'py, PyArray1<f64>>>,
    Option<Vec<String>>,
    Vec<String>,
    Bound<'py, PyAny>,
)> {
    let t = py
        .detach(|| csv::read_trajectory(&path))
        .map_err(to_py_err)?;
    let rows = t.rows();
    let cols = t.columns.len();
    let data = Array2::from_shape_vec((rows, cols), t.data)
        .map_err(|e| PyValueError::new_err(e.to_string()))?
        .into_pyarray(py)
        .into_any();
    let time = t.time.map(|v| PyArray1::from_vec(py, v));
    Ok((time, t.root, t.columns, data))
}

/// Writes a whole trajectory CSV file atomically: `time` (N,) or None, `root` N str or None,
/// `columns` the numeric column names, `data` (N, len(columns)).
#[pyfunction]
#[pyo3(name = "_write_trajectory", signature = (path, time, root, columns, data))]
pub fn write_trajectory(
    py: Python<'_>,
    path: PathBuf,
    time: Option<&Bound<'_, PyAny>>,
    root: Option<Vec<String>>,
    columns: Vec<String>,
    data: &Bound<'_, PyAny>,
) -> PyResult<()> {
    let x = convert::to_f64(data, "data")?;
    let shape = x.shape().to_vec();
    if shape.len() != 2 || shape[1] != columns.len() {
        return Err(PyValueError::new_err(format!(
            "data: expected shape (N, {}) (one column per name in columns), got {}",
            columns.len(),
            shape_str(&shape)
        )));
    }
    let rows = shape[0];
    let time = match time.filter(|t| !t.is_none()) {
        Some(t) => {
            let t = convert::to_f64(t, "time")?;
            if t.shape() != [rows] {
                return Err(PyValueError::new_err(format!(
                    "time: expected shape ({rows},) (one per row of data), got {}",
                    shape_str(t.shape())
                )));
            }
            Some(t.slice().to_vec())
        }
        None => None,
    };
    if let Some(r) = &root {
        if r.len() != rows {
            return Err(PyValueError::new_err(format!(
                "root: expected {rows} names (one per row of data), got {}",
                r.len()
            )));
        }
    }
    let trajectory = Trajectory {
        time,
        root,
        contacts: None,
        columns,
        data: x.slice().to_vec(),
    };
    py.detach(|| csv::write_trajectory(&path, &trajectory))
        .map_err(to_py_err)
}
