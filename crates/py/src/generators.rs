//! The HOAP-3 trajectory generators of the `hoap3` crate (walk, dance), for `rigidtree.hoap3`.
//!
//! Each takes a dict of parameter overrides (unknown names are an error), runs the generator
//! with the GIL released and returns a dict of arrays that `rigidtree/hoap3.py` wraps.
use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray1};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use hoap3::dance::{self, DanceParams};
use hoap3::trajectory::JointTrajectory;
use hoap3::walk::{self, GaitParams, Side};

fn unknown(what: &str, name: &str, known: &[&str]) -> PyErr {
    PyValueError::new_err(format!(
        "{what}: unknown parameter {name:?} (parameters: {})",
        known.join(", ")
    ))
}

fn param<'py, T: pyo3::conversion::FromPyObjectOwned<'py>>(
    what: &str,
    name: &str,
    value: &Bound<'py, PyAny>,
) -> PyResult<T> {
    value.extract::<T>().map_err(|_| {
        PyValueError::new_err(format!(
            "{what}: parameter {name:?} has the wrong type ({})",
            value
                .get_type()
                .name()
                .map(|n| n.to_string())
                .unwrap_or_default()
        ))
    })
}

fn rows2(rows: &[Vec<f64>], width: usize) -> PyResult<Array2<f64>> {
    let mut flat = Vec::with_capacity(rows.len() * width);
    for r in rows {
        if r.len() != width {
            return Err(PyValueError::new_err("generator returned ragged rows"));
        }
        flat.extend_from_slice(r);
    }
    Array2::from_shape_vec((rows.len(), width), flat)
        .map_err(|e| PyValueError::new_err(e.to_string()))
}

fn points(v: impl ExactSizeIterator<Item = [f64; 3]>) -> PyResult<Array2<f64>> {
    let n = v.len();
    let flat: Vec<f64> = v.flat_map(|p| p.into_iter()).collect();
    Array2::from_shape_vec((n, 3), flat).map_err(|e| PyValueError::new_err(e.to_string()))
}

/// Puts a joint trajectory into `out`: time (N,), joint_names, q/qd/qdd (N, dof), root.
fn put_trajectory(py: Python<'_>, out: &Bound<'_, PyDict>, t: JointTrajectory) -> PyResult<()> {
    let width = t.joint_names.len();
    out.set_item("time", PyArray1::from_vec(py, t.time))?;
    out.set_item("q", rows2(&t.q, width)?.into_pyarray(py))?;
    out.set_item("qd", rows2(&t.qd, width)?.into_pyarray(py))?;
    out.set_item("qdd", rows2(&t.qdd, width)?.into_pyarray(py))?;
    out.set_item("joint_names", t.joint_names)?;
    out.set_item("root", t.root)?;
    Ok(())
}

const WALK_PARAMS: [&str; 16] = [
    "steps",
    "step_length",
    "step_width",
    "com_height",
    "preview_time",
    "preview_r",
    "dt",
    "single_support",
    "double_support",
    "initial_stand",
    "final_stand",
    "swing_height",
    "first_swing",
    "arm_posture",
    "min_knee",
    "floating_base",
];

/// The default walk parameters as a dict.
#[pyfunction]
#[pyo3(name = "_walk_defaults")]
pub fn walk_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let p = GaitParams::default();
    let d = PyDict::new(py);
    d.set_item("steps", p.steps)?;
    d.set_item("step_length", p.step_length)?;
    d.set_item("step_width", p.step_width)?;
    d.set_item("com_height", p.com_height)?;
    d.set_item("preview_time", p.preview_time)?;
    d.set_item("preview_r", p.preview_r)?;
    d.set_item("dt", p.dt)?;
    d.set_item("single_support", p.single_support)?;
    d.set_item("double_support", p.double_support)?;
    d.set_item("initial_stand", p.initial_stand)?;
    d.set_item("final_stand", p.final_stand)?;
    d.set_item("swing_height", p.swing_height)?;
    d.set_item(
        "first_swing",
        match p.first_swing {
            Side::Left => "left",
            Side::Right => "right",
        },
    )?;
    d.set_item("arm_posture", p.arm_posture.to_vec())?;
    d.set_item("min_knee", p.min_knee)?;
    Ok(d)
}

/// Runs `hoap3::walk::walk` with the defaults overridden by `params`.
#[pyfunction]
#[pyo3(name = "_walk")]
pub fn walk_py<'py>(py: Python<'py>, params: &Bound<'py, PyDict>) -> PyResult<Bound<'py, PyDict>> {
    const W: &str = "walk";
    let mut p = GaitParams::default();
    let mut floating_base = false;
    for (k, v) in params.iter() {
        let name: String = k.extract()?;
        match name.as_str() {
            "floating_base" => floating_base = param(W, &name, &v)?,
            "steps" => p.steps = param(W, &name, &v)?,
            "step_length" => p.step_length = param(W, &name, &v)?,
            "step_width" => p.step_width = param(W, &name, &v)?,
            "com_height" => p.com_height = param(W, &name, &v)?,
            "preview_time" => p.preview_time = param(W, &name, &v)?,
            "preview_r" => p.preview_r = param(W, &name, &v)?,
            "dt" => p.dt = param(W, &name, &v)?,
            "single_support" => p.single_support = param(W, &name, &v)?,
            "double_support" => p.double_support = param(W, &name, &v)?,
            "initial_stand" => p.initial_stand = param(W, &name, &v)?,
            "final_stand" => p.final_stand = param(W, &name, &v)?,
            "swing_height" => p.swing_height = param(W, &name, &v)?,
            "first_swing" => {
                let s: String = param(W, &name, &v)?;
                p.first_swing = match s.as_str() {
                    "left" => Side::Left,
                    "right" => Side::Right,
                    _ => {
                        return Err(PyValueError::new_err(format!(
                            "walk: first_swing must be \"left\" or \"right\", got {s:?}"
                        )))
                    }
                }
            }
            "arm_posture" => p.arm_posture = param(W, &name, &v)?,
            "min_knee" => p.min_knee = param(W, &name, &v)?,
            other => return Err(unknown(W, other, &WALK_PARAMS)),
        }
    }
    let result = py
        .detach(|| walk::walk(&p))
        .map_err(|e| PyValueError::new_err(format!("walk: {e}")))?;
    let out = PyDict::new(py);
    let d = &result.diagnostics;
    let v3 = |v: &[nalgebra::Vector3<f64>]| points(v.iter().map(|p| [p.x, p.y, p.z]));
    out.set_item("zmp", v3(&d.multibody_zmp)?.into_pyarray(py))?;
    out.set_item("zmp_reference", v3(&d.zmp_reference)?.into_pyarray(py))?;
    out.set_item("cart_zmp", v3(&d.cart_zmp)?.into_pyarray(py))?;
    out.set_item("com", v3(&d.com)?.into_pyarray(py))?;
    out.set_item("com_reference", v3(&d.com_reference)?.into_pyarray(py))?;
    out.set_item("pelvis", v3(&d.pelvis)?.into_pyarray(py))?;
    let feet: Vec<f64> = d
        .feet
        .iter()
        .flat_map(|f| f.iter().flat_map(|p| [p.x, p.y, p.z]))
        .collect();
    let feet = Array3::from_shape_vec((d.feet.len(), 2, 3), feet)
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    out.set_item("feet", feet.into_pyarray(py))?;
    if floating_base {
        // Every sample in hoap3-floating coordinates, with the exact rates.
        let model = hoap3::models::hoap3_floating()
            .map_err(|e| PyValueError::new_err(format!("walk: {e}")))?;
        let fw = py
            .detach(|| walk::floating_walk(&result, 1))
            .map_err(|e| PyValueError::new_err(format!("walk: floating_base: {e}")))?;
        out.set_item("time", PyArray1::from_vec(py, fw.time.clone()))?;
        out.set_item("q", rows2(&fw.q, model.nq())?.into_pyarray(py))?;
        out.set_item("qd", rows2(&fw.v, model.nv())?.into_pyarray(py))?;
        out.set_item("qdd", rows2(&fw.qdd, model.nv())?.into_pyarray(py))?;
        out.set_item("joint_names", hoap3::models::joint_order(&model))?;
        out.set_item("configuration_names", model.configuration_names())?;
        out.set_item("velocity_names", model.velocity_names())?;
        let contacts: Vec<&str> = fw.contacts.iter().map(|c| c.field()).collect();
        out.set_item("contacts", contacts)?;
        out.set_item("root", py.None())?;
        return Ok(out);
    }
    put_trajectory(py, &out, result.trajectory)?;
    Ok(out)
}

const DANCE_PARAMS: [&str; 6] = [
    "rate_hz",
    "gain_k",
    "limit_gain_kl",
    "damping",
    "rest_posture",
    "start_limit_gain_kl",
];

/// The default dance parameters as a dict.
#[pyfunction]
#[pyo3(name = "_dance_defaults")]
pub fn dance_defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let p = DanceParams::default();
    let d = PyDict::new(py);
    d.set_item("rate_hz", p.rate_hz)?;
    d.set_item("gain_k", p.gain_k)?;
    d.set_item("limit_gain_kl", p.limit_gain_kl)?;
    d.set_item("damping", p.damping)?;
    d.set_item("rest_posture", p.rest_posture.to_vec())?;
    d.set_item("start_limit_gain_kl", p.start_limit_gain_kl)?;
    Ok(d)
}

/// Runs `hoap3::dance::dance` with the defaults overridden by `params`.
#[pyfunction]
#[pyo3(name = "_dance")]
pub fn dance_py<'py>(py: Python<'py>, params: &Bound<'py, PyDict>) -> PyResult<Bound<'py, PyDict>> {
    const D: &str = "dance";
    let mut p = DanceParams::default();
    for (k, v) in params.iter() {
        let name: String = k.extract()?;
        match name.as_str() {
            "rate_hz" => p.rate_hz = param(D, &name, &v)?,
            "gain_k" => p.gain_k = param(D, &name, &v)?,
            "limit_gain_kl" => p.limit_gain_kl = param(D, &name, &v)?,
            "damping" => p.damping = param(D, &name, &v)?,
            "rest_posture" => p.rest_posture = param(D, &name, &v)?,
            "start_limit_gain_kl" => p.start_limit_gain_kl = param(D, &name, &v)?,
            other => return Err(unknown(D, other, &DANCE_PARAMS)),
        }
    }
    // Name the parameter (the generator's own check says only "non-finite value").
    for (name, value) in [
        ("rate_hz", p.rate_hz),
        ("gain_k", p.gain_k),
        ("limit_gain_kl", p.limit_gain_kl),
        ("damping", p.damping),
        ("start_limit_gain_kl", p.start_limit_gain_kl),
    ] {
        if !value.is_finite() {
            return Err(PyValueError::new_err(format!(
                "{D}: {name} must be a finite number, got {value}"
            )));
        }
    }
    if let Some(k) = p.rest_posture.iter().position(|v| !v.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "{D}: rest_posture[{k}] must be a finite number, got {}",
            p.rest_posture[k]
        )));
    }
    let result = py
        .detach(|| dance::dance(&p))
        .map_err(|e| PyValueError::new_err(format!("dance: {e}")))?;
    let out = PyDict::new(py);
    let n = result.targets.len();
    let targets: Vec<f64> = result
        .targets
        .iter()
        .flat_map(|t| t.position.iter().flat_map(|p| p.iter().copied()))
        .collect();
    let targets = Array3::from_shape_vec((n, 2, 3), targets)
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    out.set_item("hand_targets", targets.into_pyarray(py))?;
    let err: Vec<f64> = result.tracking_error.iter().flat_map(|e| *e).collect();
    let err = Array2::from_shape_vec((result.tracking_error.len(), 2), err)
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    out.set_item("tracking_error", err.into_pyarray(py))?;
    out.set_item("max_tracking_error", result.max_tracking_error)?;
    out.set_item("min_singular_value", result.min_singular_value)?;
    out.set_item(
        "start_posture",
        PyArray1::from_vec(py, result.start_posture),
    )?;
    out.set_item("min_limit_margin", result.limits.min_margin)?;
    out.set_item("within_limits", result.limits.within_limits)?;
    put_trajectory(py, &out, result.trajectory)?;
    Ok(out)
}
