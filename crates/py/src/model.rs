//! The Python `Model` class: an immutable kinematic tree and the dynamics algorithms as methods.
use crate::convert::{self, detached_fill, fill_out, matrices_out, put_out, rows_out};
use crate::errors::{dynamics_error, first_non_finite, model_error, overflow_error};
use crate::par::for_each_sample;
use nalgebra::Vector3;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1};
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyPermissionError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyTuple};
use spatial::batch::{self, ForwardMethod};
use spatial::{Data, Force, Location, Model as SpModel, Pose, Transform};
use std::path::PathBuf;
use std::sync::{Arc, Mutex};

/// Where a model came from and what was done to it: enough to rebuild it (pickling).
#[derive(Clone, Debug)]
pub enum Source {
    /// URDF text.
    Urdf(String),
    /// A built-in model name.
    Builtin(String),
}

/// One transformation applied after loading.
#[derive(Clone, Debug)]
pub enum Step {
    Reroot(String),
    Lock(Vec<(String, f64)>),
    Gravity([f64; 3]),
    /// A free-flyer joint at the root (`Model::with_floating_base`).
    FloatingBase,
}

/// A rigid-body tree (immutable).
///
/// Build one with ``Model.from_urdf(path)`` or ``Model.builtin(name)``; ``reroot``, ``lock``
/// and ``with_gravity`` return new models. The root link is fixed to the world and its frame is
/// the world frame. Joint order (the columns of ``q``, ``qd``, ``qdd``, ``tau``) is
/// ``joint_names``; every moving body has exactly one joint, so ``nbodies == dof``.
///
/// Every dynamics method takes one state (arrays of shape ``(dof,)``) or a batch of ``N``
/// states (shape ``(N, dof)``, any strides or memory order) and returns results of the matching
/// shape. Inputs may be float64 or any dtype numpy converts to it without loss (bool, integers,
/// float16/32); complex, object and string arrays are refused. A batch runs in parallel on all
/// cores with the GIL released (the same Rust batch path as the ``rigidtree`` command line) and
/// does not depend on the number of threads. On CPUs with AVX2 and FMA the engine evaluates a
/// batch several states at a time in SIMD lanes: inverse dynamics, ``nonlinear_effects``,
/// ``gravity_torques`` and ABA forward dynamics are still bit for bit those of a loop of single
/// calls; the mass matrix agrees within ``1e-13 * max|H|`` and CRBA forward dynamics within
/// 1e-13 as a normwise backward error (the forward error that allows grows with cond(H)),
/// ``rnea_derivatives`` within ``1e-13`` of each state's largest entry and ``aba_derivatives``
/// within ``1e-13 * cond(M)`` of it; every other method is bit for bit a loop of single calls. Do not modify an input array
/// from another thread while a call that uses it is running.
///
/// Errors: a wrong shape, a refused dtype, NaN or infinity raise ``ValueError`` naming the
/// argument; a singular joint-space inertia in forward dynamics raises ``DynamicsError``.
#[pyclass(frozen, module = "rigidtree", name = "Model")]
pub struct PyModel {
    pub(crate) model: Arc<SpModel>,
    pool: Mutex<Vec<Data>>,
    pub(crate) source: Option<Source>,
    steps: Vec<Step>,
}

impl PyModel {
    pub fn new(model: SpModel, source: Option<Source>, steps: Vec<Step>) -> PyModel {
        PyModel {
            model: Arc::new(model),
            pool: Mutex::new(Vec::new()),
            source,
            steps,
        }
    }

    pub(crate) fn derived(&self, model: SpModel, step: Step) -> PyModel {
        let mut steps = self.steps.clone();
        steps.push(step);
        PyModel::new(model, self.source.clone(), steps)
    }

    /// Runs `f` with a workspace from the pool (one state at a time per caller).
    pub(crate) fn with_data<R>(&self, f: impl FnOnce(&SpModel, &mut Data) -> R) -> R {
        let taken = self.pool.lock().unwrap_or_else(|e| e.into_inner()).pop();
        let mut data = taken.unwrap_or_else(|| Data::new(&self.model));
        let r = f(&self.model, &mut data);
        self.pool
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .push(data);
        r
    }

    /// nv: the length of q̇, q̈ and τ (and of q for a fixed base).
    fn n(&self) -> usize {
        self.model.dof()
    }

    /// The rows of `f_ext`: the moving bodies, the floating base first.
    pub(crate) fn n_forces(&self) -> usize {
        self.model.bodies().len() + usize::from(self.model.is_floating())
    }

    /// All link and frame names, in the order of `forward_kinematics`: root, moving links, frames.
    fn all_frame_names(&self) -> Vec<String> {
        let m = &self.model;
        let mut names = Vec::with_capacity(1 + m.bodies().len() + m.frames().len());
        names.push(m.root_name().to_string());
        names.extend(m.bodies().iter().map(|b| b.name.clone()));
        names.extend(m.frames().iter().map(|f| f.name.clone()));
        names
    }

    fn all_locations(&self) -> Vec<Location> {
        let m = &self.model;
        let mut locs = Vec::with_capacity(1 + m.bodies().len() + m.frames().len());
        locs.push(Location::Root);
        locs.extend((0..m.bodies().len()).map(Location::Body));
        locs.extend((0..m.frames().len()).map(Location::Frame));
        locs
    }

    fn rnea_impl<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
        f_ext: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (n, nforces) = (self.n(), self.n_forces());
        let s = convert::states(&[("q", q), ("qd", qd), ("qdd", qdd)], &self.model)?;
        let f = match f_ext {
            Some(f) if !f.is_none() => Some(convert::forces(f, self.n_forces(), s.batch, "q")?),
            _ => None,
        };
        let (q, qd, qdd) = (s.slice(0), s.slice(1), s.slice(2));
        let model: &SpModel = &self.model;
        let single = |tau: &[f64]| match first_non_finite(tau) {
            Some(k) => Err(overflow_error(
                py,
                "the torque",
                Some(model),
                tau[k],
                k,
                n,
                None,
            )),
            None => put_out(py, out, &[n], tau),
        };
        match (s.batch, f) {
            (None, None) => self.with_data(|m, d| single(spatial::rnea(m, d, q, qd, qdd, None))),
            (None, Some(f)) => {
                let forces = to_forces(&self.model, f.slice());
                self.with_data(|m, d| single(spatial::rnea(m, d, q, qd, qdd, Some(&forces))))
            }
            (Some(samples), None) => {
                let (tau, bad) = fill_out(py, out, &[samples, n], |tau| {
                    batch::inverse_dynamics_batch(model, crate::backend(), q, qd, qdd, tau);
                    first_non_finite(tau).map(|k| (k, tau[k]))
                })?;
                match bad {
                    Some((k, v)) => Err(overflow_at(py, "the torque", model, k, v, n)),
                    None => Ok(tau),
                }
            }
            (Some(samples), Some(f)) => {
                let fs = f.slice();
                let (tau, (r, bad)) = fill_out(py, out, &[samples, n], |tau| {
                    let r = for_each_sample(model, samples, n, tau, |d, k, out| {
                        let r = k * n..(k + 1) * n;
                        let (nq, nf) = (model.nq(), 6 * nforces);
                        let forces = to_forces(model, &fs[k * nf..(k + 1) * nf]);
                        let t = spatial::rnea(
                            model,
                            d,
                            &q[k * nq..(k + 1) * nq],
                            &qd[r.clone()],
                            &qdd[r],
                            Some(&forces),
                        );
                        out.copy_from_slice(t);
                        Ok(())
                    });
                    (r, first_non_finite(tau).map(|k| (k, tau[k])))
                })?;
                r.expect("inverse dynamics cannot fail");
                match bad {
                    Some((k, v)) => Err(overflow_at(py, "the torque", model, k, v, n)),
                    None => Ok(tau),
                }
            }
        }
    }

    fn crba_impl<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let n = self.n();
        let s = convert::states(&[("q", q)], &self.model)?;
        let q = s.slice(0);
        match s.batch {
            // H is symmetric: its column-major storage is the row-major one.
            None => {
                self.with_data(|m, d| put_out(py, out, &[n, n], spatial::crba(m, d, q).as_slice()))
            }
            Some(samples) => {
                let model: &SpModel = &self.model;
                let (h, ()) = fill_out(py, out, &[samples, n, n], |h| {
                    batch::mass_matrix_batch(model, crate::backend(), q, h)
                })?;
                Ok(h)
            }
        }
    }

    #[allow(clippy::too_many_arguments)] // the Python signature's arguments
    fn fd_impl<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
        method: &str,
        f_ext: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let method = match method {
            "aba" => ForwardMethod::Aba,
            "crba" => ForwardMethod::Crba,
            other => {
                return Err(PyValueError::new_err(format!(
                    "method: expected \"aba\" or \"crba\", got {other:?}"
                )))
            }
        };
        let (n, nforces) = (self.n(), self.n_forces());
        let s = convert::states(&[("q", q), ("qd", qd), ("tau", tau)], &self.model)?;
        let f = match f_ext {
            Some(f) if !f.is_none() => Some(convert::forces(f, self.n_forces(), s.batch, "q")?),
            _ => None,
        };
        let (q, qd, tau) = (s.slice(0), s.slice(1), s.slice(2));
        let one =
            |m: &SpModel, d: &mut Data, q: &[f64], qd: &[f64], tau: &[f64], f: Option<&[Force]>| {
                match method {
                    ForwardMethod::Aba => spatial::aba(m, d, q, qd, tau, f).map(|x| x.to_vec()),
                    ForwardMethod::Crba => {
                        spatial::forward_dynamics_crba(m, d, q, qd, tau, f).map(|x| x.to_vec())
                    }
                }
            };
        match (s.batch, f) {
            (None, f) => {
                let forces = f.map(|f| to_forces(&self.model, f.slice()));
                let qdd = self
                    .with_data(|m, d| one(m, d, q, qd, tau, forces.as_deref()))
                    .map_err(|e| dynamics_error(py, &e, None))?;
                if let Some(k) = first_non_finite(&qdd) {
                    let what = "the acceleration";
                    return Err(overflow_error(
                        py,
                        what,
                        Some(&self.model),
                        qdd[k],
                        k,
                        n,
                        None,
                    ));
                }
                put_out(py, out, &[n], &qdd)
            }
            (Some(samples), None) => {
                let model: &SpModel = &self.model;
                let (qdd, (r, bad)) = fill_out(py, out, &[samples, n], |qdd| {
                    let r = batch::forward_dynamics_batch(
                        model,
                        crate::backend(),
                        method,
                        q,
                        qd,
                        tau,
                        qdd,
                    );
                    // Rows after a failing sample are not computed: look before it only.
                    let done = r.as_ref().map_or_else(|e| e.sample * n, |()| qdd.len());
                    (r, first_non_finite(&qdd[..done]).map(|k| (k, qdd[k])))
                })?;
                if let Some((k, v)) = bad {
                    return Err(overflow_at(py, "the acceleration", model, k, v, n));
                }
                r.map_err(|e| dynamics_error(py, &e.error, Some(e.sample)))?;
                Ok(qdd)
            }
            (Some(samples), Some(f)) => {
                let model: &SpModel = &self.model;
                let fs = f.slice();
                let (qdd, (r, bad)) = fill_out(py, out, &[samples, n], |qdd| {
                    let r = for_each_sample(model, samples, n, qdd, |d, k, out| {
                        let r = k * n..(k + 1) * n;
                        let (nq, nf) = (model.nq(), 6 * nforces);
                        let forces = to_forces(model, &fs[k * nf..(k + 1) * nf]);
                        let x = one(
                            model,
                            d,
                            &q[k * nq..(k + 1) * nq],
                            &qd[r.clone()],
                            &tau[r],
                            Some(&forces),
                        )?;
                        out.copy_from_slice(&x);
                        Ok(())
                    });
                    let done = r.as_ref().map_or_else(|(k, _)| k * n, |()| qdd.len());
                    (r, first_non_finite(&qdd[..done]).map(|k| (k, qdd[k])))
                })?;
                if let Some((k, v)) = bad {
                    return Err(overflow_at(py, "the acceleration", model, k, v, n));
                }
                r.map_err(|(k, e)| dynamics_error(py, &e, Some(k)))?;
                Ok(qdd)
            }
        }
    }
}

/// Per-body spatial forces from a flat `[angular; linear]` row of `nbodies × 6` values given in
/// each link's own frame, re-expressed in the engine's body (joint) frames. The two differ only
/// on the reversed joints of a re-rooted model (`Body::link_offset = L_X_B`, so
/// `f_B = (L_X_B)ᵀ f_L`).
fn to_forces(model: &SpModel, x: &[f64]) -> Vec<Force> {
    // The floating base's row first (its link frame is the base frame), then the bodies'.
    let base = model.is_floating().then(|| {
        Force::new(
            Vector3::new(x[0], x[1], x[2]),
            Vector3::new(x[3], x[4], x[5]),
        )
    });
    let rows = &x[6 * usize::from(base.is_some())..];
    base.into_iter()
        .chain(to_body_forces(model, rows))
        .collect()
}

fn to_body_forces<'a>(model: &'a SpModel, x: &'a [f64]) -> impl Iterator<Item = Force> + 'a {
    x.chunks_exact(6).zip(model.bodies()).map(|(c, b)| {
        let f = Force::new(
            Vector3::new(c[0], c[1], c[2]),
            Vector3::new(c[3], c[4], c[5]),
        );
        if b.link_offset == Transform::IDENTITY {
            f
        } else {
            b.link_offset.transpose_apply_force(&f)
        }
    })
}

/// A pose as a row-major 4 × 4 homogeneous matrix.
fn pose16(p: &Pose, out: &mut [f64]) {
    for r in 0..3 {
        for c in 0..3 {
            out[r * 4 + c] = p.rotation[(r, c)];
        }
        out[r * 4 + 3] = p.translation[r];
    }
    out[12..16].copy_from_slice(&[0.0, 0.0, 0.0, 1.0]);
}

fn limit_or(v: Option<f64>, default: f64) -> f64 {
    v.unwrap_or(default)
}

/// Reads a URDF file: a missing file is a `FileNotFoundError`, an unreadable one a
/// `PermissionError` or `OSError` (the message names the file), text that is not UTF-8 a
/// `ModelError`. A `path` that is URDF text itself is refused without echoing it.
fn read_urdf_file(path: &PathBuf) -> PyResult<String> {
    if looks_like_xml(&path.to_string_lossy()) {
        return Err(model_error(
            "path: looks like URDF text, not a file name: use Model.from_urdf_string(xml)",
        ));
    }
    std::fs::read_to_string(path).map_err(|e| {
        let message = format!("{}: cannot read: {e}", path.display());
        match e.kind() {
            std::io::ErrorKind::NotFound => PyFileNotFoundError::new_err(message),
            std::io::ErrorKind::PermissionDenied => PyPermissionError::new_err(message),
            std::io::ErrorKind::InvalidData => model_error(message),
            _ => PyOSError::new_err(message),
        }
    })
}

/// Whether `text` starts like XML (`<`, after white space and a byte-order mark).
fn looks_like_xml(text: &str) -> bool {
    text.trim_start_matches(|c: char| c.is_whitespace() || c == '\u{feff}')
        .starts_with('<')
}

/// Imports URDF `text` (from `file`, if any: errors and warnings are prefixed with it); each
/// import warning becomes a `UserWarning` pointing at the caller's line.
fn import_urdf(py: Python<'_>, text: &str, file: Option<&str>) -> PyResult<SpModel> {
    let imported =
        spatial::model::urdf::from_str_with(text, &Default::default()).map_err(|mut e| {
            e.file = file.map(str::to_string);
            model_error(e.to_string())
        })?;
    for w in &imported.warnings {
        let category = py.get_type::<pyo3::exceptions::PyUserWarning>();
        let line = match file {
            Some(f) => format!("{f}: {w}"),
            None => w.clone(),
        };
        let msg =
            std::ffi::CString::new(line).unwrap_or_else(|_| c"URDF import warning".to_owned());
        // Stack level 1: the Python line that called `from_urdf` (a native function has no frame).
        PyErr::warn(py, &category, &msg, 1)?;
    }
    Ok(imported.model)
}

/// The transformations of `from_urdf` and `from_urdf_string`, in their order: lock, root,
/// gravity.
fn load_steps(
    root: Option<&Bound<'_, PyAny>>,
    lock: Option<&Bound<'_, PyAny>>,
    gravity: Option<&Bound<'_, PyAny>>,
    floating_base: bool,
) -> PyResult<Vec<Step>> {
    let root = match root.filter(|r| !r.is_none()) {
        Some(r) => Some(convert::str_arg(r, "root")?),
        None => None,
    };
    let mut steps = Vec::new();
    if let Some(lock) = lock.filter(|l| !l.is_none()) {
        steps.push(Step::Lock(lock_values(lock)?));
    }
    if let Some(root) = root {
        steps.push(Step::Reroot(root));
    }
    if let Some(g) = gravity.filter(|g| !g.is_none()) {
        steps.push(Step::Gravity(convert::gravity(g)?));
    }
    if floating_base {
        steps.push(Step::FloatingBase);
    }
    Ok(steps)
}

/// A model from URDF `text` with `steps` applied (pickled as that text and those steps).
fn from_text(mut model: SpModel, text: String, steps: Vec<Step>) -> PyResult<PyModel> {
    for step in &steps {
        model = apply_step(&model, step)?;
    }
    Ok(PyModel::new(model, Some(Source::Urdf(text)), steps))
}

/// Extracts `{joint name: value}` (any mapping, or an iterable of pairs) with finite values.
fn lock_values(obj: &Bound<'_, PyAny>) -> PyResult<Vec<(String, f64)>> {
    let items: Vec<(String, f64)> = if let Ok(d) = obj.cast::<PyDict>() {
        d.iter()
            .map(|(k, v)| -> PyResult<(String, f64)> {
                let k: String = k
                    .extract()
                    .map_err(|_| PyValueError::new_err("lock: keys must be joint names (str)"))?;
                let v: f64 = v.extract().map_err(|_| {
                    PyValueError::new_err(format!("lock: value of {k:?} must be a number"))
                })?;
                Ok((k, v))
            })
            .collect::<PyResult<_>>()?
    } else if obj.hasattr("items")? {
        let items = obj.call_method0("items")?;
        let mut out = Vec::new();
        for item in items.try_iter()? {
            out.push(item?.extract::<(String, f64)>().map_err(|_| {
                PyValueError::new_err("lock: expected a mapping of joint name to number")
            })?);
        }
        out
    } else {
        return Err(PyValueError::new_err(
            "lock: expected a dict of joint name to position",
        ));
    };
    for (k, v) in &items {
        if !v.is_finite() {
            return Err(PyValueError::new_err(format!(
                "lock: value of {k:?} is NaN or infinite"
            )));
        }
    }
    Ok(items)
}

fn apply_step(model: &SpModel, step: &Step) -> PyResult<SpModel> {
    match step {
        Step::Reroot(link) => crate::transform::reroot(model, link),
        Step::Lock(values) => crate::transform::lock(model, values),
        Step::Gravity(g) => Ok(model.with_gravity(Vector3::new(g[0], g[1], g[2]))),
        Step::FloatingBase => model
            .with_floating_base()
            .map_err(|e| model_error(e.to_string())),
    }
}

/// Rebuilds a pickled model (see `Model.__reduce__`).
#[pyfunction]
#[pyo3(name = "_model_from_recipe")]
pub fn model_from_recipe(
    kind: &str,
    payload: &str,
    steps: &Bound<'_, PyList>,
) -> PyResult<PyModel> {
    let (mut model, source) = match kind {
        "urdf" => (
            spatial::model::urdf::from_str(payload).map_err(|e| model_error(e.to_string()))?,
            Source::Urdf(payload.to_string()),
        ),
        "builtin" => (
            crate::transform::builtin(payload)?,
            Source::Builtin(payload.to_string()),
        ),
        other => {
            return Err(PyValueError::new_err(format!(
                "unknown model source {other:?}"
            )))
        }
    };
    let mut done = Vec::new();
    for item in steps.iter() {
        let (op, arg): (String, Bound<'_, PyAny>) = item.extract()?;
        let step = match op.as_str() {
            "reroot" => Step::Reroot(arg.extract()?),
            "lock" => Step::Lock(arg.extract()?),
            "gravity" => Step::Gravity(arg.extract()?),
            "floating_base" => Step::FloatingBase,
            other => {
                return Err(PyValueError::new_err(format!(
                    "unknown model step {other:?}"
                )))
            }
        };
        model = apply_step(&model, &step)?;
        done.push(step);
    }
    Ok(PyModel::new(model, Some(source), done))
}

#[pymethods]
impl PyModel {
    /// Loads a URDF file.
    ///
    /// Args:
    ///     path: the URDF file (``str`` or ``os.PathLike``); for URDF text (e.g. ROS's
    ///         ``robot_description`` parameter) use ``from_urdf_string``.
    ///     root: if given, the link or frame to fix to the world instead of the URDF's root
    ///         (see ``reroot``).
    ///     lock: if given, ``{joint name: position}`` of joints to weld at that position (see
    ///         ``lock``), applied before ``root``; positions in the URDF's joint convention.
    ///     gravity: if given, gravity in m/s² in the final root frame; default ``(0, 0, -9.81)``.
    ///     floating_base: give the root link a free-flyer joint ``root_joint`` (after ``lock``,
    ///         ``root`` and ``gravity``): ``nq = 7 + n``, ``nv = 6 + n``, as Pinocchio's
    ///         ``buildModelFromUrdf(path, JointModelFreeFlyer())`` (see ``nq``). A URDF whose root
    ///         joint is ``floating`` has one already.
    ///
    /// Raises:
    ///     FileNotFoundError: there is no such file (``PermissionError``, ``OSError``: it cannot
    ///         be read).
    ///     ModelError: the URDF is malformed or not supported (floating or planar joints,
    ///         several roots, non-positive inertia, ...), ``path`` is URDF text rather than a file
    ///         name, or a ``root``/``lock`` name is unknown. The message is the engine's, naming
    ///         the file and the element at fault.
    ///
    /// Warnings about the file (``<mimic>`` joints, inertias breaking the triangle
    /// inequality) are issued as ``UserWarning``.
    #[staticmethod]
    #[pyo3(signature = (path, root=None, lock=None, gravity=None, floating_base=false))]
    fn from_urdf(
        py: Python<'_>,
        path: PathBuf,
        root: Option<&Bound<'_, PyAny>>,
        lock: Option<&Bound<'_, PyAny>>,
        gravity: Option<&Bound<'_, PyAny>>,
        floating_base: bool,
    ) -> PyResult<PyModel> {
        let steps = load_steps(root, lock, gravity, floating_base)?;
        let text = read_urdf_file(&path)?;
        let model = import_urdf(py, &text, Some(&path.display().to_string()))?;
        from_text(model, text, steps)
    }

    /// Loads a model from URDF text (a ``str``), as ROS hands a ``robot_description`` over;
    /// ``root``, ``lock`` and ``gravity`` as in ``from_urdf``.
    ///
    /// Raises:
    ///     ModelError: the URDF is malformed or not supported, or a ``root``/``lock`` name is
    ///         unknown (the message names the line and element, as ``from_urdf``'s without a
    ///         file name), or ``xml`` is the name of a file rather than URDF text.
    ///     TypeError: ``xml`` is not a ``str``.
    #[staticmethod]
    #[pyo3(signature = (xml, root=None, lock=None, gravity=None, floating_base=false))]
    fn from_urdf_string(
        py: Python<'_>,
        xml: &Bound<'_, PyAny>,
        root: Option<&Bound<'_, PyAny>>,
        lock: Option<&Bound<'_, PyAny>>,
        gravity: Option<&Bound<'_, PyAny>>,
        floating_base: bool,
    ) -> PyResult<PyModel> {
        let text = convert::str_arg(xml, "xml")?;
        let steps = load_steps(root, lock, gravity, floating_base)?;
        if !looks_like_xml(&text) && text.len() < 4096 && std::path::Path::new(&text).is_file() {
            return Err(model_error(
                "xml: looks like a file name, not URDF text: use Model.from_urdf(path)",
            ));
        }
        let model = import_urdf(py, &text, None)?;
        from_text(model, text, steps)
    }

    /// A built-in HOAP-3 model: ``"hoap3"`` (whole body, fixed at the waist),
    /// ``"hoap3-upper"``, ``"hoap3-right"``, ``"hoap3-left"`` or ``"hoap3-floating"`` (the
    /// joints of ``hoap3-right`` and a free-flyer at the waist, in a z-up world).
    ///
    /// Raises:
    ///     ModelError: unknown name.
    #[staticmethod]
    fn builtin(name: &Bound<'_, PyAny>) -> PyResult<PyModel> {
        let name = convert::str_arg(name, "name")?;
        let model = crate::transform::builtin(&name)?;
        Ok(PyModel::new(
            model,
            Some(Source::Builtin(name.to_string())),
            Vec::new(),
        ))
    }

    /// The names accepted by ``Model.builtin``.
    #[staticmethod]
    fn builtin_names() -> Vec<String> {
        crate::transform::builtin_names()
    }

    /// A new model fixed to the world at ``link`` (a link or frame name) instead of the
    /// current root. Joints between the old and new root are reversed.
    ///
    /// Raises:
    ///     ModelError: no such link or frame (the message says when the name is a joint's, or
    ///         lists the close names).
    fn reroot(&self, link: &Bound<'_, PyAny>) -> PyResult<PyModel> {
        let step = Step::Reroot(convert::str_arg(link, "link")?);
        Ok(self.derived(apply_step(&self.model, &step)?, step))
    }

    /// A new model with the given joints welded: ``{joint name: position}``. The locked
    /// joints disappear from ``joint_names`` (``dof`` drops by ``len(positions)``); their
    /// child links become frames of the parent body.
    ///
    /// Raises:
    ///     ModelError: unknown joint name (the message says when the name is a link's, or lists
    ///         the close joint names).
    ///     ValueError: a position is not a finite number.
    fn lock(&self, positions: &Bound<'_, PyAny>) -> PyResult<PyModel> {
        let step = Step::Lock(lock_values(positions)?);
        Ok(self.derived(apply_step(&self.model, &step)?, step))
    }

    /// A new model with another gravity vector (m/s², root coordinates).
    fn with_gravity(&self, gravity: &Bound<'_, PyAny>) -> PyResult<PyModel> {
        let g = convert::gravity(gravity)?;
        let step = Step::Gravity(g);
        Ok(self.derived(apply_step(&self.model, &step)?, step))
    }

    /// The model as URDF text that other tools (e.g. Pinocchio's ``buildModelFromXML``) load
    /// with the same dynamics: one link per body at its joint frame, fixed frames as massless
    /// links, and, when gravity is not along -z of the root, a massless root link ``world``
    /// (z up) welded to the root.
    #[pyo3(signature = (robot_name=None), text_signature = "(self, robot_name=\"rigidtree\")")]
    fn to_urdf(&self, robot_name: Option<&Bound<'_, PyAny>>) -> PyResult<String> {
        let robot_name = match robot_name {
            Some(r) => convert::str_arg(r, "robot_name")?,
            None => "rigidtree".to_string(),
        };
        Ok(spatial::model::export::to_urdf(&self.model, &robot_name))
    }

    /// Number of degrees of freedom, ``nv`` (the number of joints, plus 6 with a floating base).
    #[getter]
    fn dof(&self) -> usize {
        self.model.dof()
    }

    /// Number of moving bodies, the floating base included: the first axis of ``f_ext`` (its
    /// row 0 is the base when the base floats).
    #[getter]
    fn nbodies(&self) -> usize {
        self.n_forces()
    }

    /// Joint names in model order: the column order of ``q``, ``qd``, ``qdd`` and ``tau``.
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.model.joint_names().map(str::to_string).collect()
    }

    /// Moving link (body) names in model order: body ``i`` is moved by joint ``i``; the row
    /// order of ``f_ext``.
    #[getter]
    fn link_names(&self) -> Vec<String> {
        self.model.bodies().iter().map(|b| b.name.clone()).collect()
    }

    /// Every name ``forward_kinematics`` reports, in its order: the root link, the moving
    /// links, then the fixed frames (welded links such as soles and hands).
    #[getter]
    fn frame_names(&self) -> Vec<String> {
        self.all_frame_names()
    }

    /// The root link's name (the link fixed to the world; its frame is the world frame).
    #[getter]
    fn root(&self) -> String {
        self.model.root_name().to_string()
    }

    /// Total mass in kg of all links, the root link included.
    #[getter]
    fn total_mass(&self) -> f64 {
        self.model.total_mass()
    }

    /// Gravity in m/s², root coordinates, shape ``(3,)``.
    #[getter]
    fn gravity<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let g = self.model.gravity();
        PyArray1::from_slice(py, &[g.x, g.y, g.z])
    }

    /// Position limits as ``{joint name: (lower, upper)}`` in model order (rad or m);
    /// ``(-inf, inf)`` for a joint without limits (e.g. a URDF ``continuous`` joint).
    #[getter]
    fn joint_limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for b in self.model.bodies() {
            let [lo, hi] = b
                .limits
                .position
                .unwrap_or([f64::NEG_INFINITY, f64::INFINITY]);
            d.set_item(&b.joint_name, (lo, hi))?;
        }
        Ok(d)
    }

    /// Position limits as an array of shape ``(dof, 2)``: ``[:, 0]`` lower, ``[:, 1]`` upper;
    /// ``-inf``/``inf`` where not given.
    #[getter]
    fn position_limits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let mut v = Vec::with_capacity(2 * self.n());
        for b in self.model.bodies() {
            let [lo, hi] = b
                .limits
                .position
                .unwrap_or([f64::NEG_INFINITY, f64::INFINITY]);
            v.push(lo);
            v.push(hi);
        }
        let a = Array2::from_shape_vec((self.n(), 2), v)
            .map_err(|e| PyValueError::new_err(e.to_string()))?;
        Ok(a.into_pyarray(py).into_any())
    }

    /// Largest joint speeds |qd| (rad/s or m/s), shape ``(dof,)``; ``inf`` where not given.
    #[getter]
    fn velocity_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let v: Vec<f64> = self
            .model
            .bodies()
            .iter()
            .map(|b| limit_or(b.limits.velocity, f64::INFINITY))
            .collect();
        PyArray1::from_vec(py, v)
    }

    /// Largest joint efforts |tau| (N·m or N), shape ``(dof,)``; ``inf`` where not given.
    #[getter]
    fn effort_limits<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let v: Vec<f64> = self
            .model
            .bodies()
            .iter()
            .map(|b| limit_or(b.limits.effort, f64::INFINITY))
            .collect();
        PyArray1::from_vec(py, v)
    }

    /// Index of a joint in model order.
    ///
    /// Raises:
    ///     ValueError: no joint of that name.
    fn joint_index(&self, name: &Bound<'_, PyAny>) -> PyResult<usize> {
        let name = convert::str_arg(name, "name")?;
        self.model
            .joint_index(&name)
            .ok_or_else(|| PyValueError::new_err(format!("no joint named {name:?}")))
    }

    /// Inverse dynamics (RNEA): ``tau = H(q) qdd + C(q, qd) - sum_i J_i(q)^T f_ext_i``.
    ///
    /// Args:
    ///     q, qd, qdd: joint positions, velocities, accelerations; shape ``(dof,)`` or
    ///         ``(N, dof)`` (all three the same).
    ///     f_ext: optional external spatial forces acting on the moving bodies, one per body in
    ///         ``link_names`` order, each ``[moment; force]`` (``[angular; linear]``, N·m and N)
    ///         expressed in that link's own frame (the frame ``forward_kinematics`` reports for
    ///         it) with the moment about that frame's origin; shape ``(nbodies, 6)``, or
    ///         ``(N, nbodies, 6)`` with a batch. A force on the root link has no effect (the
    ///         root is fixed) and is not part of ``f_ext``.
    ///     out: optional array to write the result into and return (as numpy's ``out=``:
    ///         repeated batch calls then reuse one buffer instead of a new array each time): a
    ///         writeable, C-contiguous float64 array of exactly the result's shape, sharing no
    ///         memory with the inputs. If the call raises, its content is unspecified.
    ///
    /// Returns:
    ///     Joint torques/forces ``tau``, shape ``(dof,)`` or ``(N, dof)`` (``out`` if given).
    #[pyo3(signature = (q, qd, qdd, f_ext=None, *, out=None))]
    fn inverse_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
        f_ext: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.rnea_impl(py, q, qd, qdd, f_ext, out)
    }

    /// Alias of ``inverse_dynamics`` (Recursive Newton-Euler Algorithm).
    #[pyo3(signature = (q, qd, qdd, f_ext=None, *, out=None))]
    fn rnea<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
        f_ext: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.rnea_impl(py, q, qd, qdd, f_ext, out)
    }

    /// Joint-space inertia matrix ``H(q)`` (CRBA), symmetric positive definite.
    ///
    /// Args:
    ///     q: joint positions, shape ``(dof,)`` or ``(N, dof)``.
    ///     out: optional array to write ``H`` into (see ``inverse_dynamics``).
    ///
    /// Returns:
    ///     ``H``, shape ``(dof, dof)`` or ``(N, dof, dof)``.
    #[pyo3(signature = (q, *, out=None))]
    fn mass_matrix<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.crba_impl(py, q, out)
    }

    /// Alias of ``mass_matrix`` (Composite Rigid Body Algorithm).
    #[pyo3(signature = (q, *, out=None))]
    fn crba<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.crba_impl(py, q, out)
    }

    /// Coriolis, centrifugal and gravity torques ``C(q, qd) = ID(q, qd, 0)``.
    ///
    /// Args:
    ///     q, qd: shape ``(dof,)`` or ``(N, dof)``.
    ///     out: optional array to write the result into (see ``inverse_dynamics``).
    ///
    /// Returns:
    ///     shape ``(dof,)`` or ``(N, dof)``.
    #[pyo3(signature = (q, qd, *, out=None))]
    fn nonlinear_effects<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let n = self.n();
        let s = convert::states(&[("q", q), ("qd", qd)], &self.model)?;
        let (q, qd) = (s.slice(0), s.slice(1));
        let model: &SpModel = &self.model;
        const WHAT: &str = "the nonlinear-effects torque";
        match s.batch {
            None => self.with_data(|m, d| {
                let c = spatial::nonlinear_effects(m, d, q, qd, None);
                match first_non_finite(c) {
                    Some(k) => Err(overflow_error(py, WHAT, Some(model), c[k], k, n, None)),
                    None => put_out(py, out, &[n], c),
                }
            }),
            Some(samples) => {
                let (c, bad) = fill_out(py, out, &[samples, n], |c| {
                    batch::nonlinear_effects_batch(model, crate::backend(), q, qd, c);
                    first_non_finite(c).map(|k| (k, c[k]))
                })?;
                match bad {
                    Some((k, v)) => Err(overflow_at(py, WHAT, model, k, v, n)),
                    None => Ok(c),
                }
            }
        }
    }

    /// Gravity torques ``G(q) = ID(q, 0, 0)``: the torques that hold the model still.
    ///
    /// Args:
    ///     q: shape ``(dof,)`` or ``(N, dof)``.
    ///     out: optional array to write the result into (see ``inverse_dynamics``).
    ///
    /// Returns:
    ///     shape ``(dof,)`` or ``(N, dof)``.
    #[pyo3(signature = (q, *, out=None))]
    fn gravity_torques<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let n = self.n();
        let s = convert::states(&[("q", q)], &self.model)?;
        let q = s.slice(0);
        match s.batch {
            None => {
                self.with_data(|m, d| put_out(py, out, &[n], spatial::gravity_torques(m, d, q)))
            }
            Some(samples) => {
                let model: &SpModel = &self.model;
                let (g, ()) = fill_out(py, out, &[samples, n], |g| {
                    batch::gravity_torques_batch(model, crate::backend(), q, g)
                })?;
                Ok(g)
            }
        }
    }

    /// Forward dynamics: ``qdd = H(q)^-1 (tau - C(q, qd) + sum_i J_i^T f_ext_i)``.
    ///
    /// Args:
    ///     q, qd, tau: shape ``(dof,)`` or ``(N, dof)`` (all three the same).
    ///     method: ``"aba"`` (Articulated Body Algorithm, default) or ``"crba"`` (mass matrix
    ///         and sparse LTDL solve); they agree to rounding.
    ///     f_ext: optional external forces, as in ``inverse_dynamics``.
    ///     out: optional array to write the result into (see ``inverse_dynamics``).
    ///
    /// Returns:
    ///     Joint accelerations ``qdd``, shape ``(dof,)`` or ``(N, dof)``.
    ///
    /// Raises:
    ///     DynamicsError: the joint-space inertia is singular; the message names the joint
    ///         (attribute ``joint``) and, in a batch, the first failing sample (``sample``).
    #[pyo3(signature = (q, qd, tau, method=None, f_ext=None, *, out=None), text_signature = "(self, q, qd, tau, method=\"aba\", f_ext=None, *, out=None)")]
    #[allow(clippy::too_many_arguments)] // the Python signature's arguments
    fn forward_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
        method: Option<&Bound<'py, PyAny>>,
        f_ext: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let method = match method {
            Some(m) => convert::str_arg(m, "method")?,
            None => "aba".to_string(),
        };
        self.fd_impl(py, q, qd, tau, &method, f_ext, out)
    }

    /// Alias of ``forward_dynamics(q, qd, tau, method="aba", f_ext=f_ext)``.
    #[pyo3(signature = (q, qd, tau, f_ext=None, *, out=None))]
    fn aba<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
        f_ext: Option<&Bound<'py, PyAny>>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.fd_impl(py, q, qd, tau, "aba", f_ext, out)
    }

    /// World (root-frame) poses as 4 × 4 homogeneous matrices ``[[R, p], [0, 0, 0, 1]]``:
    /// a point with coordinates ``x`` in the frame is at ``R @ x + p`` in the world.
    ///
    /// Args:
    ///     q: shape ``(dof,)`` or ``(N, dof)``.
    ///     frame: if given, only this link or frame.
    ///
    /// Returns:
    ///     With ``frame=None``, a dict ``{name: pose}`` over ``frame_names`` (root, moving
    ///     links, fixed frames); each pose has shape ``(4, 4)``, or ``(N, 4, 4)`` for a batch.
    ///     With ``frame``, that one pose.
    ///
    /// Raises:
    ///     ValueError: unknown ``frame``.
    #[pyo3(signature = (q, frame=None))]
    fn forward_kinematics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let frame = match frame.filter(|f| !f.is_none()) {
            Some(f) => Some(convert::str_arg(f, "frame")?),
            None => None,
        };
        let (names, locs) = match frame.as_deref() {
            Some(f) => {
                let loc = self.model.locate(f).ok_or_else(|| {
                    PyValueError::new_err(format!("frame: no link or frame named {f:?}"))
                })?;
                (vec![f.to_string()], vec![loc])
            }
            None => (self.all_frame_names(), self.all_locations()),
        };
        let s = convert::states(&[("q", q)], &self.model)?;
        let q = s.slice(0);
        let k = locs.len();
        let samples = s.samples();
        let fill = |m: &SpModel, d: &mut Data, q: &[f64], out: &mut [f64]| {
            spatial::forward_kinematics(m, d, q);
            for (j, loc) in locs.iter().enumerate() {
                pose16(
                    &spatial::pose_of(m, d, *loc),
                    &mut out[j * 16..(j + 1) * 16],
                );
            }
        };
        let d = PyDict::new(py);
        match s.batch {
            None => {
                let mut poses = vec![0.0; k * 16];
                self.with_data(|m, data| fill(m, data, q, &mut poses));
                if frame.is_some() {
                    return matrices_out(py, None, 4, 4, poses);
                }
                for (j, name) in names.iter().enumerate() {
                    let pose = poses[j * 16..(j + 1) * 16].to_vec();
                    d.set_item(name, matrices_out(py, None, 4, 4, pose)?)?;
                }
            }
            Some(_) => {
                let model: &SpModel = &self.model;
                // Pose j of sample i at (i * k + j) * 16; with one frame, directly (N, 4, 4).
                let shape: &[usize] = if frame.is_some() {
                    &[samples, 4, 4]
                } else {
                    &[samples, k, 4, 4]
                };
                let (all, r) = detached_fill(py, shape, |poses| {
                    for_each_sample(model, samples, k * 16, poses, |data, i, out| {
                        fill(model, data, &q[i * model.nq()..(i + 1) * model.nq()], out);
                        Ok(())
                    })
                });
                r.expect("kinematics cannot fail");
                if frame.is_some() {
                    return Ok(all);
                }
                let all = convert::to_f64(&all, "poses")?;
                let src = all.slice();
                for (j, name) in names.iter().enumerate() {
                    let (pose, ()) = detached_fill(py, &[samples, 4, 4], |dst| {
                        for (i, row) in dst.chunks_exact_mut(16).enumerate() {
                            row.copy_from_slice(&src[(i * k + j) * 16..(i * k + j + 1) * 16]);
                        }
                    });
                    d.set_item(name, pose)?;
                }
            }
        }
        Ok(d.into_any())
    }

    /// Centre of mass of the whole model (root link included), world coordinates, m.
    ///
    /// Args:
    ///     q: shape ``(dof,)`` or ``(N, dof)``.
    ///
    /// Returns:
    ///     shape ``(3,)`` or ``(N, 3)``.
    fn center_of_mass<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let s = convert::states(&[("q", q)], &self.model)?;
        let q = s.slice(0);
        let samples = s.samples();
        let mut c = vec![0.0; samples * 3];
        match s.batch {
            None => self.with_data(|m, d| {
                let com = spatial::center_of_mass(m, d, q);
                c.copy_from_slice(com.as_slice());
            }),
            Some(_) => {
                let model: &SpModel = &self.model;
                py.detach(|| {
                    for_each_sample(model, samples, 3, &mut c, |d, i, out| {
                        let com = spatial::center_of_mass(
                            model,
                            d,
                            &q[i * model.nq()..(i + 1) * model.nq()],
                        );
                        out.copy_from_slice(com.as_slice());
                        Ok(())
                    })
                })
                .expect("centre of mass cannot fail");
            }
        }
        rows_out(py, s.batch, 3, c)
    }

    /// Zero-moment point (centre of pressure) of the support for the motion ``(q, qd, qdd)``:
    /// the point of the ground plane where the moment of the support wrench on the root has no
    /// component in the plane (multibody ZMP from inverse dynamics). Meant for a model fixed at
    /// its support sole (e.g. ``Model.builtin("hoap3-right")``).
    ///
    /// Args:
    ///     q, qd, qdd: shape ``(dof,)`` or ``(N, dof)`` (all three the same).
    ///     origin: a point of the ground plane, root coordinates, shape ``(3,)``; default the
    ///         root origin ``(0, 0, 0)`` (the sole centre for the built-in support models).
    ///     normal: the plane's upward normal, shape ``(3,)`` (need not be unit); default
    ///         ``-gravity / |gravity|``.
    ///
    /// Returns:
    ///     The ZMP in root coordinates (m), shape ``(3,)`` or ``(N, 3)``.
    ///
    /// Raises:
    ///     DynamicsError: the support does not push on the plane (normal force ≤ 0), so there
    ///         is no ZMP; ``sample`` names the first such state of a batch, ``joint`` is None.
    ///     ValueError: bad shapes or values; ``normal`` omitted with zero gravity.
    #[pyo3(signature = (q, qd, qdd, origin=None, normal=None))]
    fn zmp<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
        origin: Option<&Bound<'py, PyAny>>,
        normal: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let n = self.n();
        let s = convert::states(&[("q", q), ("qd", qd), ("qdd", qdd)], &self.model)?;
        let origin = match origin.filter(|o| !o.is_none()) {
            Some(o) => Vector3::from(convert::vector3(o, "origin")?),
            None => Vector3::zeros(),
        };
        let normal = match normal.filter(|o| !o.is_none()) {
            Some(v) => {
                let v = Vector3::from(convert::vector3(v, "normal")?);
                if v.norm() == 0.0 {
                    return Err(PyValueError::new_err("normal: must not be the zero vector"));
                }
                v
            }
            None => {
                let g = self.model.gravity();
                if g.norm() == 0.0 {
                    return Err(PyValueError::new_err(
                        "normal: required when the model's gravity is zero",
                    ));
                }
                -g / g.norm()
            }
        };
        let (q, qd, qdd) = (s.slice(0), s.slice(1), s.slice(2));
        let samples = s.samples();
        let mut out = vec![0.0; samples * 3];
        let model: &SpModel = &self.model;
        let one = |d: &mut Data, k: usize, row: &mut [f64]| -> Result<(), f64> {
            let r = k * n..(k + 1) * n;
            let nq = model.nq();
            let p = spatial::algorithms::zmp::zmp(
                model,
                d,
                &q[k * nq..(k + 1) * nq],
                &qd[r.clone()],
                &qdd[r],
                &origin,
                &normal,
            )
            .map_err(|e| e.normal_force)?;
            row.copy_from_slice(p.as_slice());
            Ok(())
        };
        let result = match s.batch {
            None => self
                .with_data(|_, d| one(d, 0, &mut out))
                .map_err(|f| (None, f)),
            Some(_) => {
                // The first failing sample, if any, is found after the parallel loop.
                let failed = std::sync::Mutex::new(None::<(usize, f64)>);
                py.detach(|| {
                    for_each_sample(model, samples, 3, &mut out, |d, k, row| {
                        if let Err(f) = one(d, k, row) {
                            let mut g = failed.lock().unwrap_or_else(|e| e.into_inner());
                            if g.is_none_or(|(j, _)| k < j) {
                                *g = Some((k, f));
                            }
                        }
                        Ok(())
                    })
                })
                .expect("errors are collected separately");
                match failed.into_inner().unwrap_or_else(|e| e.into_inner()) {
                    Some((k, f)) => Err((Some(k), f)),
                    None => Ok(()),
                }
            }
        };
        if let Err((sample, force)) = result {
            let message = if force.is_finite() {
                format!("no ZMP: the normal support force is {force} N (<= 0)")
            } else {
                format!(
                    "no ZMP: the normal support force is not finite ({force}): the inputs are \
                     too large"
                )
            };
            let prefix = sample.map(|k| format!("sample {k}: ")).unwrap_or_default();
            return Err(crate::errors::no_zmp_error(py, prefix + &message, sample));
        }
        if let Some(k) = first_non_finite(&out) {
            return Err(overflow_error(py, "the ZMP", None, out[k], k, 3, s.batch));
        }
        rows_out(py, s.batch, 3, out)
    }

    /// The wrench the support exerts on the root link for the motion ``(q, qd, qdd)``:
    /// ``[moment; force]`` (``[angular; linear]``) in root coordinates, moment about the root
    /// origin (N·m, N). ``zmp`` is computed from it.
    ///
    /// Args:
    ///     q, qd, qdd: shape ``(dof,)`` or ``(N, dof)``.
    ///
    /// Returns:
    ///     shape ``(6,)`` or ``(N, 6)``.
    fn support_wrench<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let n = self.n();
        let s = convert::states(&[("q", q), ("qd", qd), ("qdd", qdd)], &self.model)?;
        let (q, qd, qdd) = (s.slice(0), s.slice(1), s.slice(2));
        let samples = s.samples();
        let mut out = vec![0.0; samples * 6];
        let model: &SpModel = &self.model;
        let one = |d: &mut Data, k: usize, row: &mut [f64]| {
            let r = k * n..(k + 1) * n;
            let nq = model.nq();
            let w = spatial::algorithms::zmp::support_wrench(
                model,
                d,
                &q[k * nq..(k + 1) * nq],
                &qd[r.clone()],
                &qdd[r],
            );
            row.copy_from_slice(w.to_vector().as_slice());
        };
        match s.batch {
            None => self.with_data(|_, d| one(d, 0, &mut out)),
            Some(_) => py
                .detach(|| {
                    for_each_sample(model, samples, 6, &mut out, |d, k, row| {
                        one(d, k, row);
                        Ok(())
                    })
                })
                .expect("cannot fail"),
        }
        if let Some(k) = first_non_finite(&out) {
            return Err(overflow_error(
                py,
                "the support wrench",
                None,
                out[k],
                k,
                6,
                s.batch,
            ));
        }
        rows_out(py, s.batch, 6, out)
    }

    fn __repr__(&self) -> String {
        format!(
            "Model(root={:?}, dof={}, total_mass={:.6} kg)",
            self.model.root_name(),
            self.model.dof(),
            self.model.total_mass()
        )
    }

    /// Two models are equal when their content is: the same tree, joints, inertias, limits,
    /// frames and gravity, whatever their history (a model equals its unpickled copy, and a
    /// URDF loaded twice gives equal models).
    /// (Another type compares unequal: pyo3 returns ``NotImplemented`` for it.)
    fn __eq__(&self, other: &Bound<'_, PyModel>) -> bool {
        *self.model == *other.get().model
    }

    /// Consistent with ``==``: a hash of the root, the joint names and the masses.
    fn __hash__(&self) -> u64 {
        use std::hash::{Hash, Hasher};
        let mut h = std::collections::hash_map::DefaultHasher::new();
        self.model.root_name().hash(&mut h);
        for b in self.model.bodies() {
            b.joint_name.hash(&mut h);
            (b.inertia.mass + 0.0).to_bits().hash(&mut h); // -0 hashes as 0
        }
        h.finish()
    }

    /// Models are immutable: a copy is the model itself.
    fn __copy__(slf: Py<Self>) -> Py<Self> {
        slf
    }

    /// Models are immutable: a deep copy is the model itself.
    fn __deepcopy__(slf: Py<Self>, _memo: &Bound<'_, PyAny>) -> Py<Self> {
        slf
    }

    /// Pickling: a model is rebuilt from its source (URDF text or built-in name) and the
    /// transformations applied to it.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyTuple>> {
        let (kind, payload) = match &self.source {
            Some(Source::Urdf(t)) => ("urdf", t.clone()),
            Some(Source::Builtin(n)) => ("builtin", n.clone()),
            None => {
                return Err(pyo3::exceptions::PyTypeError::new_err(
                    "this model cannot be pickled (unknown source)",
                ))
            }
        };
        let steps = PyList::empty(py);
        for s in &self.steps {
            let item = match s {
                Step::Reroot(l) => ("reroot", l.into_pyobject(py)?.into_any()),
                Step::Lock(v) => ("lock", v.clone().into_pyobject(py)?.into_any()),
                Step::Gravity(g) => ("gravity", g.into_pyobject(py)?.into_any()),
                Step::FloatingBase => ("floating_base", py.None().into_bound(py)),
            };
            steps.append(item)?;
        }
        let f = py
            .import("rigidtree._rigidtree")?
            .getattr("_model_from_recipe")?;
        PyTuple::new(
            py,
            [
                f,
                PyTuple::new(
                    py,
                    [
                        kind.into_pyobject(py)?.into_any(),
                        payload.into_pyobject(py)?.into_any(),
                        steps.into_any(),
                    ],
                )?
                .into_any(),
            ],
        )
    }
}

/// The overflow error of value `k` (of `n` per sample) of a batch result.
fn overflow_at(py: Python<'_>, what: &str, model: &SpModel, k: usize, v: f64, n: usize) -> PyErr {
    overflow_error(py, what, Some(model), v, k, n, Some(k / n.max(1)))
}
