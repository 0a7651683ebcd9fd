//! `Model.rnea_derivatives`, `Model.aba_derivatives` and `Model.linearize`: the analytical
//! derivatives of the dynamics (`spatial::rnea_derivatives`, `spatial::aba_derivatives`).
use crate::convert::{self, fill_out};
use crate::errors::{dynamics_error, first_non_finite};
use crate::model::PyModel;
use numpy::ndarray::Array2;
use numpy::IntoPyArray;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PySlice, PyTuple};
use spatial::batch;
use spatial::{Data, Model as SpModel};

/// The three `(n, n)` results of one state (`out[0..3]`) or `(N, n, n)` of a batch
/// (`out[:, 0..3]`), as views of the `(3, n, n)` / `(N, 3, n, n)` result array.
fn three_views<'py>(
    py: Python<'py>,
    all: &Bound<'py, PyAny>,
    batch: bool,
) -> PyResult<Bound<'py, PyTuple>> {
    let mut views = Vec::with_capacity(3);
    for k in 0..3usize {
        let v = if batch {
            all.get_item((PySlice::full(py), k))?
        } else {
            all.get_item(k)?
        };
        views.push(v);
    }
    PyTuple::new(py, views)
}

fn not_finite(what: &str, k: usize, per_sample: usize, batch: bool) -> PyErr {
    let at = if batch {
        format!(" (sample {})", k / per_sample)
    } else {
        String::new()
    };
    PyValueError::new_err(format!("{what}: the result overflowed (not finite){at}"))
}

#[pymethods]
impl PyModel {
    /// Analytical derivatives of inverse dynamics ``tau = ID(q, qd, qdd)``.
    ///
    /// Args:
    ///     q, qd, qdd: shape ``(dof,)`` or ``(N, dof)``.
    ///     out: optional C-contiguous float64 array of shape ``(3, dof, dof)`` (or
    ///         ``(N, 3, dof, dof)``) to write the three results into.
    ///
    /// Returns:
    ///     ``(dtau_dq, dtau_dqd, M)``, each ``(dof, dof)`` (or ``(N, dof, dof)``), views of one
    ///     ``(3, dof, dof)`` (``(N, 3, dof, dof)``) array; row = torque, column = coordinate;
    ///     ``M = dtau/dqdd`` is the mass matrix.
    #[pyo3(signature = (q, qd, qdd, *, out=None))]
    fn rnea_derivatives<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let n = self.model.dof();
        self.fixed_base_only()?;
        let s = convert::states(&[("q", q), ("qd", qd), ("qdd", qdd)], &self.model)?;
        let (q, qd, qdd) = (s.slice(0), s.slice(1), s.slice(2));
        let model: &SpModel = &self.model;
        let shape = match s.batch {
            None => vec![3, n, n],
            Some(samples) => vec![samples, 3, n, n],
        };
        let (all, bad) = fill_out(py, out, &shape, |o| {
            batch::rnea_derivatives_batch(model, crate::backend(), q, qd, qdd, o);
            first_non_finite(o)
        })?;
        if let Some(k) = bad {
            return Err(not_finite(
                "rnea_derivatives",
                k,
                3 * n * n,
                s.batch.is_some(),
            ));
        }
        three_views(py, &all, s.batch.is_some())
    }

    /// Analytical derivatives of forward dynamics ``qdd = FD(q, qd, tau)`` (ABA), from the
    /// identity ``ID(q, qd, FD(q, qd, tau)) = tau``: ``dqdd_dq = -M⁻¹ dtau_dq`` and
    /// ``dqdd_dqd = -M⁻¹ dtau_dqd`` at the ABA acceleration, ``dqdd_dtau = M⁻¹``.
    ///
    /// Args:
    ///     q, qd, tau: shape ``(dof,)`` or ``(N, dof)``.
    ///     out: optional array of shape ``(3, dof, dof)`` (or ``(N, 3, dof, dof)``).
    ///
    /// Returns:
    ///     ``(dqdd_dq, dqdd_dqd, Minv)``, each ``(dof, dof)`` (or ``(N, dof, dof)``).
    ///
    /// Raises:
    ///     DynamicsError: the mass matrix is singular (``joint`` and ``sample`` attributes).
    #[pyo3(signature = (q, qd, tau, *, out=None))]
    fn aba_derivatives<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
        out: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let n = self.model.dof();
        self.fixed_base_only()?;
        let s = convert::states(&[("q", q), ("qd", qd), ("tau", tau)], &self.model)?;
        let (q, qd, tau) = (s.slice(0), s.slice(1), s.slice(2));
        let model: &SpModel = &self.model;
        let shape = match s.batch {
            None => vec![3, n, n],
            Some(samples) => vec![samples, 3, n, n],
        };
        let (all, (r, bad)) = fill_out(py, out, &shape, |o| {
            let r = batch::aba_derivatives_batch(model, crate::backend(), q, qd, tau, o);
            let done = r
                .as_ref()
                .map_or_else(|e| e.sample * 3 * n * n, |()| o.len());
            (r, first_non_finite(&o[..done]))
        })?;
        if let Some(k) = bad {
            return Err(not_finite(
                "aba_derivatives",
                k,
                3 * n * n,
                s.batch.is_some(),
            ));
        }
        r.map_err(|e| dynamics_error(py, &e.error, s.batch.map(|_| e.sample)))?;
        three_views(py, &all, s.batch.is_some())
    }

    /// The discrete-time linearisation ``x⁺ ≈ A x + B u`` of the dynamics about one state
    /// ``x = (q, qd)`` and torque ``u = tau``, under the semi-implicit (symplectic) Euler step
    /// of length ``dt``: ``qd⁺ = qd + dt · FD(q, qd, tau)``, ``q⁺ = q + dt · qd⁺``; so that, with
    /// ``Fq, Fv, Minv = aba_derivatives(q, qd, tau)``,
    /// ``A = [[1 + dt² Fq, dt·1 + dt² Fv], [dt Fq, 1 + dt Fv]]`` and
    /// ``B = [[dt² Minv], [dt Minv]]``
    /// (A is ``(2 dof, 2 dof)``, B ``(2 dof, dof)``; the linearisation is about the point
    /// itself: it is an equilibrium when ``FD(q, qd, tau) = 0`` and ``qd = 0``).
    ///
    /// Args:
    ///     q, qd, tau: shape ``(dof,)``.
    ///     dt: the time step (s), finite and > 0.
    ///
    /// Returns:
    ///     ``(A, B)``.
    #[pyo3(signature = (q, qd, tau, dt))]
    fn linearize<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
        dt: f64,
    ) -> PyResult<Bound<'py, PyTuple>> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(PyValueError::new_err(format!(
                "dt: expected a finite time step > 0, got {dt}"
            )));
        }
        let n = self.model.dof();
        self.fixed_base_only()?;
        let s = convert::states(&[("q", q), ("qd", qd), ("tau", tau)], &self.model)?;
        if s.batch.is_some() {
            return Err(PyValueError::new_err(
                "linearize: expected one state, q of shape (dof,)",
            ));
        }
        let (q, qd, tau) = (s.slice(0), s.slice(1), s.slice(2));
        let model: &SpModel = &self.model;
        let (a, b) = py
            .detach(|| {
                let mut data = Data::new(model);
                let (fq, fv, minv) = spatial::aba_derivatives(model, &mut data, q, qd, tau, None)?;
                let mut a = Array2::<f64>::zeros((2 * n, 2 * n));
                let mut b = Array2::<f64>::zeros((2 * n, n));
                for r in 0..n {
                    for c in 0..n {
                        let eye = if r == c { 1.0 } else { 0.0 };
                        a[(r, c)] = eye + dt * dt * fq[(r, c)];
                        a[(r, n + c)] = dt * eye + dt * dt * fv[(r, c)];
                        a[(n + r, c)] = dt * fq[(r, c)];
                        a[(n + r, n + c)] = eye + dt * fv[(r, c)];
                        b[(r, c)] = dt * dt * minv[(r, c)];
                        b[(n + r, c)] = dt * minv[(r, c)];
                    }
                }
                Ok::<_, spatial::DynamicsError>((a, b))
            })
            .map_err(|e| dynamics_error(py, &e, None))?;
        if a.iter().chain(b.iter()).any(|x| !x.is_finite()) {
            return Err(not_finite("linearize", 0, 1, false));
        }
        PyTuple::new(
            py,
            [a.into_pyarray(py).into_any(), b.into_pyarray(py).into_any()],
        )
    }
}

impl PyModel {
    /// The derivatives are for fixed-base models so far: a floating base is a `ValueError`, not
    /// the engine's panic.
    fn fixed_base_only(&self) -> PyResult<()> {
        if self.model.is_floating() {
            return Err(pyo3::exceptions::PyValueError::new_err(
                "the derivatives of the dynamics are not available for floating-base models yet",
            ));
        }
        Ok(())
    }
}
