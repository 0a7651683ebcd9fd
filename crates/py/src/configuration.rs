//! The configuration space in Python: `nq`, `nv`, the coordinate names, `neutral`,
//! `integrate`, `difference`, `normalize` and `with_floating_base` (the engine's
//! `spatial::model::configuration`).
use crate::convert::{self, batch_of, check_finite, rows_out, to_f64, F64};
use crate::errors::model_error;
use crate::model::{PyModel, Step};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// A configuration argument: shape `(nq,)` or `(N, nq)`, finite, quaternions of unit norm.
fn configurations<'py>(
    model: &spatial::Model,
    name: &str,
    obj: &Bound<'py, PyAny>,
) -> PyResult<(F64<'py>, Option<usize>)> {
    let x = to_f64(obj, name)?;
    let batch = batch_of(name, &x, &[model.nq()])?;
    check_finite(name, &x)?;
    for (k, row) in x.slice().chunks_exact(model.nq()).enumerate() {
        if let Err(e) = model.check_configuration(row) {
            return Err(PyValueError::new_err(match batch {
                Some(_) => format!("{name}[{k}]: {e}"),
                None => format!("{name}: {e}"),
            }));
        }
    }
    Ok((x, batch))
}

#[pymethods]
impl PyModel {
    /// Length of a configuration ``q``: the joints, plus 7 (``x, y, z, qx, qy, qz, qw``) with a
    /// floating base.
    #[getter]
    fn nq(&self) -> usize {
        self.model.nq()
    }

    /// Length of ``qd``, ``qdd`` and ``tau`` (= ``dof``): the joints, plus 6 (``[ω; v]`` of the
    /// base in the base frame — Pinocchio orders them ``[v; ω]``) with a floating base.
    #[getter]
    fn nv(&self) -> usize {
        self.model.nv()
    }

    /// Whether the root link is a free body (a floating base).
    #[getter]
    fn is_floating(&self) -> bool {
        self.model.is_floating()
    }

    /// The names of the ``nq`` coordinates of ``q`` (``root_joint:x`` … ``root_joint:qw``
    /// first with a floating base, then the joint names).
    #[getter]
    fn configuration_names(&self) -> Vec<String> {
        self.model.configuration_names()
    }

    /// The names of the ``nv`` coordinates of ``qd`` and ``qdd`` (``root_joint:wx`` …
    /// ``root_joint:vz`` first with a floating base).
    #[getter]
    fn velocity_names(&self) -> Vec<String> {
        self.model.velocity_names()
    }

    /// The names of the ``nv`` entries of ``tau`` (``root_joint:nx`` … ``root_joint:fz``, the
    /// wrench on the base in the base frame, first with a floating base).
    #[getter]
    fn effort_names(&self) -> Vec<String> {
        self.model.effort_names()
    }

    /// This model with a free-flyer joint ``root_joint`` at its root link (see ``nq``).
    ///
    /// Raises:
    ///     ModelError: the base floats already.
    fn with_floating_base(&self) -> PyResult<PyModel> {
        let model = self
            .model
            .with_floating_base()
            .map_err(|e| model_error(e.to_string()))?;
        Ok(self.derived(model, Step::FloatingBase))
    }

    /// The neutral configuration, shape ``(nq,)``: joints at 0, the base (if it floats) at the
    /// world origin with the identity orientation (``qw = 1``).
    fn neutral<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        rows_out(py, None, self.model.nq(), self.model.neutral())
    }

    /// ``q ⊕ dt·v``: the base moved by the SE(3) exponential of ``dt·[ω; v]`` (body frame, as
    /// Pinocchio's ``integrate``), the joints by ``q + dt·qd``.
    ///
    /// Args:
    ///     q: shape ``(nq,)`` or ``(N, nq)``.
    ///     v: shape ``(nv,)`` or ``(N, nv)`` (the same batch).
    ///     dt: the time step (default 1).
    ///
    /// Returns:
    ///     shape ``(nq,)`` or ``(N, nq)``; quaternions of unit norm.
    ///
    /// Raises:
    ///     ValueError: a shape, NaN, or a quaternion whose norm is not 1 (within 1e-6).
    #[pyo3(signature = (q, v, dt=1.0))]
    fn integrate<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        v: &Bound<'py, PyAny>,
        dt: f64,
    ) -> PyResult<Bound<'py, PyAny>> {
        if !dt.is_finite() {
            return Err(PyValueError::new_err(format!(
                "dt: must be finite, got {dt}"
            )));
        }
        let s = convert::states(&[("q", q), ("v", v)], &self.model)?;
        let (nq, nv) = (self.model.nq(), self.model.nv());
        let samples = s.samples();
        let mut out = vec![0.0; samples * nq];
        let (q, v) = (s.slice(0), s.slice(1));
        for k in 0..samples {
            self.model.integrate_into(
                &q[k * nq..(k + 1) * nq],
                &v[k * nv..(k + 1) * nv],
                dt,
                &mut out[k * nq..(k + 1) * nq],
            );
        }
        rows_out(py, s.batch, nq, out)
    }

    /// The velocity ``v`` (shape ``(nv,)`` or ``(N, nv)``) that takes ``q0`` to ``q1`` in unit
    /// time: ``integrate(q0, difference(q0, q1)) == q1``; the base part is ``log(M0⁻¹ M1)``
    /// (as Pinocchio's ``difference``, in rigidtree's ``[ω; v]`` order).
    ///
    /// Raises:
    ///     ValueError: a shape, NaN, or a quaternion whose norm is not 1 (within 1e-6).
    fn difference<'py>(
        &self,
        py: Python<'py>,
        q0: &Bound<'py, PyAny>,
        q1: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let (a, batch) = configurations(&self.model, "q0", q0)?;
        let (b, batch1) = configurations(&self.model, "q1", q1)?;
        if batch != batch1 {
            return Err(PyValueError::new_err(format!(
                "q1: expected shape {} (the shape of q0), got {}",
                convert::shape_str(a.shape()),
                convert::shape_str(b.shape())
            )));
        }
        let (nq, nv) = (self.model.nq(), self.model.nv());
        let samples = batch.unwrap_or(1);
        let mut out = vec![0.0; samples * nv];
        for k in 0..samples {
            self.model.difference_into(
                &a.slice()[k * nq..(k + 1) * nq],
                &b.slice()[k * nq..(k + 1) * nq],
                &mut out[k * nv..(k + 1) * nv],
            );
        }
        rows_out(py, batch, nv, out)
    }

    /// ``q`` with its base quaternion scaled to unit norm (a copy; unchanged for a fixed base).
    ///
    /// Raises:
    ///     ValueError: a shape, NaN, or a zero quaternion.
    fn normalize<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let nq = self.model.nq();
        let x = to_f64(q, "q")?;
        let batch = batch_of("q", &x, &[nq])?;
        check_finite("q", &x)?;
        let mut out = x.slice().to_vec();
        for row in out.chunks_exact_mut(nq) {
            if self.model.is_floating() && row[3..7].iter().all(|c| *c == 0.0) {
                return Err(PyValueError::new_err("q: the quaternion is zero"));
            }
            self.model.normalize(row);
        }
        rows_out(py, batch, nq, out)
    }
}
