//! Turning Python arguments into validated, contiguous `f64` buffers, and results back into
//! numpy arrays.
//!
//! Every check that the engine would otherwise enforce with an assertion (lengths) or that would
//! make its results meaningless (NaN, infinity) is done here, before any engine call, so that no
//! Rust panic can reach Python.
use numpy::ndarray::{Array2, Array3, ArrayView2, ArrayViewD, IxDyn};
use numpy::{
    BorrowError, IntoPyArray, PyArray1, PyArrayDescrMethods, PyArrayDyn, PyArrayMethods,
    PyReadonlyArrayDyn, PyReadwriteArrayDyn, PyUntypedArray, PyUntypedArrayMethods, ToPyArray,
};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyModule};

/// Formats a shape the way Python prints a tuple: `()`, `(23,)`, `(5, 23)`.
pub fn shape_str(shape: &[usize]) -> String {
    match shape {
        [] => "()".to_string(),
        [n] => format!("({n},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

fn numpy_module(py: Python<'_>) -> PyResult<&Bound<'_, PyModule>> {
    static NUMPY: PyOnceLock<Py<PyModule>> = PyOnceLock::new();
    NUMPY
        .get_or_try_init(py, || py.import("numpy").map(Bound::unbind))
        .map(|m| m.bind(py))
}

/// Whether numpy converts this dtype to float64 without loss of meaning: booleans, integers and
/// floats of at most 64 bits (numpy's `can_cast(dtype, float64, "safe")`, which also calls
/// int64 → float64 safe). Complex, object, string, date and long-double dtypes are refused.
fn dtype_ok(kind: u8, itemsize: usize) -> bool {
    matches!(kind, b'b' | b'i' | b'u') || (kind == b'f' && itemsize <= 8)
}

/// A validated, C-contiguous float64 view of an argument (a borrow of the caller's array when
/// it already was one, else of a converted copy).
pub struct F64<'py> {
    array: PyReadonlyArrayDyn<'py, f64>,
}

impl<'py> F64<'py> {
    pub fn shape(&self) -> &[usize] {
        self.array.shape()
    }

    pub fn slice(&self) -> &[f64] {
        // Contiguity was established when the view was made.
        self.array.as_slice().expect("contiguous by construction")
    }
}

/// Converts any array-like to a C-contiguous float64 array, refusing lossy or non-numeric
/// dtypes with a `ValueError` naming the argument.
pub fn to_f64<'py>(obj: &Bound<'py, PyAny>, name: &str) -> PyResult<F64<'py>> {
    // Fast path: already an aligned, C-contiguous, native float64 array.
    if let Ok(a) = obj.cast::<PyArrayDyn<f64>>() {
        if a.is_c_contiguous() && a.is_aligned() {
            if let Ok(array) = a.try_readonly() {
                if array.as_slice().is_ok() {
                    return Ok(F64 { array });
                }
            }
        }
    }
    let py = obj.py();
    let np = numpy_module(py)?;
    let arr: Bound<'py, PyAny> = if obj.is_instance_of::<PyUntypedArray>() {
        obj.clone()
    } else {
        np.call_method1("asarray", (obj,)).map_err(|e| {
            PyValueError::new_err(format!(
                "{name}: cannot be converted to a numeric array ({})",
                e.value(py)
            ))
        })?
    };
    let untyped = arr.cast::<PyUntypedArray>().map_err(|_| {
        PyValueError::new_err(format!("{name}: cannot be converted to a numeric array"))
    })?;
    let dtype = untyped.dtype();
    if !dtype_ok(dtype.kind(), dtype.itemsize()) || dtype.has_fields() || dtype.has_subarray() {
        let dtype_name = dtype.str().map(|s| s.to_string()).unwrap_or_default();
        return Err(PyValueError::new_err(format!(
            "{name}: expected an array of real numbers (float64, or a dtype that converts to it \
             without loss), got dtype {dtype_name}"
        )));
    }
    let kwargs = PyDict::new(py);
    kwargs.set_item("dtype", np.getattr("float64")?)?;
    kwargs.set_item("order", "C")?;
    let converted = np.call_method("asarray", (arr,), Some(&kwargs))?;
    let a = converted
        .cast_into::<PyArrayDyn<f64>>()
        .map_err(|_| PyValueError::new_err(format!("{name}: conversion to float64 failed")))?;
    // A fresh or contiguous array; if numpy handed back a non-contiguous one (it should not),
    // force a copy.
    let a = if a.is_c_contiguous() && a.is_aligned() {
        a
    } else {
        np.call_method1("ascontiguousarray", (a,))?
            .cast_into::<PyArrayDyn<f64>>()
            .map_err(|_| PyValueError::new_err(format!("{name}: conversion to float64 failed")))?
    };
    let array = a.try_readonly().map_err(|e| {
        PyValueError::new_err(format!("{name}: array is being written elsewhere ({e})"))
    })?;
    if array.as_slice().is_err() {
        return Err(PyValueError::new_err(format!(
            "{name}: could not make a contiguous float64 copy"
        )));
    }
    Ok(F64 { array })
}

/// Fails with `name: contains NaN or infinity at [i, j]` at the first non-finite value.
pub fn check_finite(name: &str, x: &F64<'_>) -> PyResult<()> {
    let s = x.slice();
    if let Some(k) = s.iter().position(|v| !v.is_finite()) {
        let shape = x.shape();
        let mut idx = vec![0usize; shape.len()];
        let mut rem = k;
        for d in (0..shape.len()).rev() {
            idx[d] = rem % shape[d].max(1);
            rem /= shape[d].max(1);
        }
        let idx = idx
            .iter()
            .map(|i| i.to_string())
            .collect::<Vec<_>>()
            .join(", ");
        return Err(PyValueError::new_err(format!(
            "{name}: contains NaN or infinity at [{idx}]"
        )));
    }
    Ok(())
}

/// Several state arguments that must share one shape: `(dof,)` for one state or `(N, dof)` for
/// a batch. `inner` is the per-sample shape suffix (`[dof]`, or `[dof, 6]` for forces).
pub struct States<'py> {
    pub arrays: Vec<F64<'py>>,
    /// `None` for a single state, `Some(N)` for a batch.
    pub batch: Option<usize>,
}

impl<'py> States<'py> {
    pub fn slice(&self, i: usize) -> &[f64] {
        self.arrays[i].slice()
    }

    /// Number of samples (1 for a single state).
    pub fn samples(&self) -> usize {
        self.batch.unwrap_or(1)
    }
}

fn expected(inner: &[usize]) -> String {
    let single = shape_str(inner);
    let mut batch = vec!["N".to_string()];
    batch.extend(inner.iter().map(|d| d.to_string()));
    format!("{single} or ({})", batch.join(", "))
}

/// Determines the batch size of one argument against its per-sample shape.
pub fn batch_of(name: &str, x: &F64<'_>, inner: &[usize]) -> PyResult<Option<usize>> {
    let shape = x.shape();
    if shape == inner {
        Ok(None)
    } else if shape.len() == inner.len() + 1 && &shape[1..] == inner {
        Ok(Some(shape[0]))
    } else {
        Err(PyValueError::new_err(format!(
            "{name}: expected shape {}, got {}",
            expected(inner),
            shape_str(shape)
        )))
    }
}

/// Converts and validates state arguments (dtype, shape, agreement, finiteness) in order: `q`
/// has `model.nq()` values per sample, every other argument `model.nv()`; all share the batch
/// size; with a floating base every `q`'s quaternion must be of unit norm (the message names the
/// sample of a batch).
pub fn states<'py>(
    args: &[(&str, &Bound<'py, PyAny>)],
    model: &spatial::Model,
) -> PyResult<States<'py>> {
    let mut arrays = Vec::with_capacity(args.len());
    let mut batch = None;
    let mut first: Option<(&str, Vec<usize>)> = None;
    for (name, obj) in args {
        let width = if *name == "q" { model.nq() } else { model.nv() };
        let x = to_f64(obj, name)?;
        let b = batch_of(name, &x, &[width])?;
        match &first {
            None => {
                batch = b;
                first = Some((name, x.shape().to_vec()));
            }
            Some((first_name, first_shape)) => {
                if b != batch {
                    let want = match batch {
                        None => shape_str(&[width]),
                        Some(n) => shape_str(&[n, width]),
                    };
                    // Same width as the first argument: "the shape of q" (as always on a
                    // fixed base); a floating base's q is wider (nq), so its shape is quoted.
                    let reference = if first_shape.last() == Some(&width) {
                        format!("the shape of {first_name}")
                    } else {
                        format!("to match {first_name} of shape {}", shape_str(first_shape))
                    };
                    return Err(PyValueError::new_err(format!(
                        "{name}: expected shape {want} ({reference}), got {}",
                        shape_str(x.shape())
                    )));
                }
            }
        }
        check_finite(name, &x)?;
        if *name == "q" && model.is_floating() {
            for (k, row) in x.slice().chunks_exact(width).enumerate() {
                if let Err(e) = model.check_configuration(row) {
                    return Err(PyValueError::new_err(match b {
                        Some(_) => format!("q[{k}]: {e}"),
                        None => format!("q: {e}"),
                    }));
                }
            }
        }
        arrays.push(x);
    }
    Ok(States { arrays, batch })
}

/// Validates external forces against the states' batch: `(dof, 6)` or `(N, dof, 6)`.
pub fn forces<'py>(
    obj: &Bound<'py, PyAny>,
    dof: usize,
    batch: Option<usize>,
    state_name: &str,
) -> PyResult<F64<'py>> {
    let name = "f_ext";
    let x = to_f64(obj, name)?;
    let b = batch_of(name, &x, &[dof, 6])?;
    if b != batch {
        let want = match batch {
            None => shape_str(&[dof, 6]),
            Some(n) => shape_str(&[n, dof, 6]),
        };
        return Err(PyValueError::new_err(format!(
            "{name}: expected shape {want} (to match {state_name}), got {}",
            shape_str(x.shape())
        )));
    }
    check_finite(name, &x)?;
    Ok(x)
}

/// The caller's `out` array for a result of `shape`, borrowed for writing: a writeable,
/// C-contiguous float64 numpy array of exactly that shape that shares no memory with the
/// inputs (they are borrowed for reading at this point, and rust-numpy refuses a write borrow
/// that overlaps one).
fn out_array<'py>(
    obj: &Bound<'py, PyAny>,
    shape: &[usize],
) -> PyResult<PyReadwriteArrayDyn<'py, f64>> {
    let untyped = obj.cast::<PyUntypedArray>().map_err(|_| {
        PyTypeError::new_err(format!(
            "out: expected a numpy array, got {}",
            type_name(obj)
        ))
    })?;
    let array = obj.cast::<PyArrayDyn<f64>>().map_err(|_| {
        let dtype = untyped.dtype();
        let name = dtype.str().map(|s| s.to_string()).unwrap_or_default();
        PyValueError::new_err(format!("out: expected dtype float64, got {name}"))
    })?;
    if array.shape() != shape {
        return Err(PyValueError::new_err(format!(
            "out: expected shape {}, got {}",
            shape_str(shape),
            shape_str(array.shape())
        )));
    }
    if !array.is_c_contiguous() || !array.is_aligned() {
        return Err(PyValueError::new_err(
            "out: expected a C-contiguous, aligned array (e.g. from numpy.empty)",
        ));
    }
    array.try_readwrite().map_err(|e| {
        PyValueError::new_err(match e {
            BorrowError::NotWriteable => "out: the array is read-only".to_string(),
            _ => "out: the array shares memory with an input, or another call is writing it"
                .to_string(),
        })
    })
}

/// Fills the result array of `shape` with `fill` while detached from the interpreter (GIL
/// released) and returns it with `fill`'s result: the caller's `out` (checked by `out_array`;
/// a result that is an error leaves its content unspecified), or else a new array
/// ([`detached_fill`]).
pub fn fill_out<'py, R, F>(
    py: Python<'py>,
    out: Option<&Bound<'py, PyAny>>,
    shape: &[usize],
    fill: F,
) -> PyResult<(Bound<'py, PyAny>, R)>
where
    F: FnOnce(&mut [f64]) -> R + Send,
    R: Send,
{
    match out.filter(|o| !o.is_none()) {
        Some(obj) => {
            let mut array = out_array(obj, shape)?;
            let buf = array.as_slice_mut().expect("checked C-contiguous");
            let result = py.detach(|| fill(buf));
            Ok((obj.clone(), result))
        }
        None => Ok(detached_fill(py, shape, fill)),
    }
}

/// Allocates a float64 numpy array of `shape` (numpy's allocator: large arrays get transparent
/// huge pages, which keeps page faults off the batch path), fills it with `fill` while detached
/// from the interpreter (GIL released) and returns it with `fill`'s result.
pub fn detached_fill<'py, R, F>(py: Python<'py>, shape: &[usize], fill: F) -> (Bound<'py, PyAny>, R)
where
    F: FnOnce(&mut [f64]) -> R + Send,
    R: Send,
{
    let array = PyArrayDyn::<f64>::zeros(py, IxDyn(shape), false);
    let result = {
        // SAFETY: the array was just created and is not yet visible to Python or to any other
        // Rust code, so this is the only reference to its (C-contiguous) data.
        let buf = unsafe { array.as_slice_mut() }.expect("a new array is contiguous");
        py.detach(|| fill(buf))
    };
    (array.into_any(), result)
}

/// A result of one state (`values`, of `shape`): copied into the caller's `out` (checked as in
/// [`fill_out`]), or into a new array.
pub fn put_out<'py>(
    py: Python<'py>,
    out: Option<&Bound<'py, PyAny>>,
    shape: &[usize],
    values: &[f64],
) -> PyResult<Bound<'py, PyAny>> {
    if let Some(obj) = out.filter(|o| !o.is_none()) {
        out_array(obj, shape)?
            .as_slice_mut()
            .expect("checked C-contiguous")
            .copy_from_slice(values);
        return Ok(obj.clone());
    }
    let shape_error = |e: numpy::ndarray::ShapeError| PyValueError::new_err(e.to_string());
    Ok(match *shape {
        [_] => PyArray1::from_slice(py, values).into_any(),
        [a, b] => ArrayView2::from_shape((a, b), values)
            .map_err(shape_error)?
            .to_pyarray(py)
            .into_any(),
        _ => ArrayViewD::from_shape(IxDyn(shape), values)
            .map_err(shape_error)?
            .to_pyarray(py)
            .into_any(),
    })
}

/// A `(dof,)` result for one state, or `(N, dof)` for a batch (no copy of `values`).
pub fn rows_out<'py>(
    py: Python<'py>,
    batch: Option<usize>,
    width: usize,
    values: Vec<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    match batch {
        // One small state: a copy into a fresh array is cheaper than handing over the Vec.
        None => Ok(PyArray1::from_slice(py, &values).into_any()),
        Some(n) => {
            let a = Array2::from_shape_vec((n, width), values)
                .map_err(|e| PyValueError::new_err(e.to_string()))?;
            Ok(a.into_pyarray(py).into_any())
        }
    }
}

/// A `(a, b)` result for one state, or `(N, a, b)` for a batch.
pub fn matrices_out<'py>(
    py: Python<'py>,
    batch: Option<usize>,
    a: usize,
    b: usize,
    values: Vec<f64>,
) -> PyResult<Bound<'py, PyAny>> {
    let n = batch.unwrap_or(1);
    let arr = Array3::from_shape_vec((n, a, b), values)
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    match batch {
        None => Ok(arr
            .into_shape_with_order((a, b))
            .map_err(|e| PyValueError::new_err(e.to_string()))?
            .into_pyarray(py)
            .into_any()),
        Some(_) => Ok(arr.into_pyarray(py).into_any()),
    }
}

/// Validates a 3-vector argument: shape (3,), finite.
pub fn vector3(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<[f64; 3]> {
    let x = to_f64(obj, name)?;
    if x.shape() != [3] {
        return Err(PyValueError::new_err(format!(
            "{name}: expected shape (3,), got {}",
            shape_str(x.shape())
        )));
    }
    check_finite(name, &x)?;
    let s = x.slice();
    Ok([s[0], s[1], s[2]])
}

/// Validates a gravity vector: three finite numbers.
pub fn gravity(obj: &Bound<'_, PyAny>) -> PyResult<[f64; 3]> {
    vector3(obj, "gravity")
}

/// A `str` argument, or a `TypeError` naming the argument (pyo3's own message names only the
/// types).
pub fn str_arg(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<String> {
    obj.extract::<String>().map_err(|_| {
        PyTypeError::new_err(format!("{name}: expected a str, got {}", type_name(obj)))
    })
}

/// The name of an object's Python type, for error messages.
fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_default()
}
