//! `rigidtree.animate`: the HTML page of `rigidtree animate`, built by the same Rust code
//! (`rigidtree-animate`). The Python wrapper (`python/rigidtree/_animate.py`) turns a
//! `Trajectory` or arrays into columns, writes the file or shows the page in Jupyter. A model
//! loaded from URDF is drawn with its `<visual>` boxes, cylinders and spheres.
use crate::convert::{self, shape_str};
use crate::errors::TrajectoryError;
use crate::model::{PyModel, Source};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use rigidtree_animate::{build, Options, Table, Torques};
use spatial::model::urdf::visual;

/// A table's values as a row-major `(N, len(columns))` buffer.
fn values(data: &Bound<'_, PyAny>, name: &str, columns: usize) -> PyResult<(Vec<f64>, usize)> {
    let x = convert::to_f64(data, name)?;
    let shape = x.shape().to_vec();
    if shape.len() != 2 || shape[1] != columns {
        return Err(PyValueError::new_err(format!(
            "{name}: expected shape (N, {columns}) (one column per name), got {}",
            shape_str(&shape)
        )));
    }
    Ok((x.slice().to_vec(), shape[0]))
}

/// `(html, frames, rows, torques, zmp, shapes, warnings)`.
type PageTuple = (String, usize, usize, &'static str, bool, usize, Vec<String>);

/// Builds the page: returns `(html, frames, rows, torques, zmp, shapes, warnings)` with
/// `torques` one of `"none"`, `"given"`, `"rnea"`, `shapes` the URDF visual primitives drawn and
/// `warnings` the URDF visuals left out (one line each).
#[pyfunction]
#[pyo3(
    name = "_animate_html",
    signature = (model, name, time, root, columns, data, tau_columns, tau_data, fps, title, model_name)
)]
#[allow(clippy::too_many_arguments)]
pub fn animate_html(
    py: Python<'_>,
    model: PyRef<'_, PyModel>,
    name: String,
    time: Option<&Bound<'_, PyAny>>,
    root: Option<Vec<String>>,
    columns: Vec<String>,
    data: &Bound<'_, PyAny>,
    tau_columns: Option<Vec<String>>,
    tau_data: Option<&Bound<'_, PyAny>>,
    fps: f64,
    title: Option<String>,
    model_name: String,
) -> PyResult<PageTuple> {
    let (data, rows) = values(data, "data", columns.len())?;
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
    let tau = match (tau_columns, tau_data) {
        (Some(c), Some(d)) => {
            let (v, _) = values(d, "tau", c.len())?;
            Some((c, v))
        }
        _ => None,
    };
    // The URDF's visuals (the model keeps none); its text parsed when the model was loaded.
    let (visuals, warnings) = match &model.source {
        Some(Source::Urdf(text)) => match visual::read(text) {
            Ok(v) => (v.visuals, v.warnings),
            Err(e) => (Vec::new(), vec![e.to_string()]),
        },
        _ => (Vec::new(), Vec::new()),
    };
    let model = std::sync::Arc::clone(&model.model);
    let result = py.detach(|| {
        let table = Table {
            name: &name,
            csv_lines: false,
            time: time.as_deref(),
            root: root.as_deref(),
            columns: &columns,
            data: &data,
        };
        let tau_table = tau.as_ref().map(|(c, v)| Table {
            name: "tau",
            csv_lines: false,
            time: None,
            root: None,
            columns: c,
            data: v,
        });
        let options = Options {
            fps,
            title,
            model_name,
            visuals,
            arrows: None,
        };
        build(&model, &table, tau_table.as_ref(), &options)
    });
    let page = result.map_err(|e| TrajectoryError::new_err(e.to_string()))?;
    let torques = match page.torques {
        Torques::None => "none",
        Torques::Given => "given",
        Torques::Rnea => "rnea",
    };
    Ok((
        page.html,
        page.frames,
        page.rows,
        torques,
        page.zmp,
        page.shapes,
        warnings,
    ))
}
