//! `Model.rnea_derivatives`, `Model.aba_derivatives` and `Model.linearize`: the analytical
//! derivatives of the dynamics (`spatial::rnea_derivatives`, `spatial::aba_derivatives`).
use crate::convert::{self, fill_out};
use crate::errors::{dynamics_error, first_non_finite};
use crate::model::PyModel;
use nalgebra::{Matrix3, Matrix6};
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
    /// A floating-base model takes q of length ``nq`` and gives ``dtau_dq`` in the tangent
    /// space: column c is the derivative along ``integrate(q, eps * e_c)`` (``dof = nv``
    /// columns, the base's ``[wx wy wz vx vy vz]`` first; Pinocchio orders them ``[v; w]``).
    ///
    /// Args:
    ///     q: shape ``(nq,)`` or ``(N, nq)``; qd, qdd: shape ``(dof,)`` or ``(N, dof)``.
    ///     out: optional C-contiguous float64 array of shape ``(3, dof, dof)`` (or
    ///         ``(N, 3, dof, dof)``) to write the three results into.
    ///
    /// Returns:
    ///     ``(dtau_dq, dtau_dqd, M)``, each ``(dof, dof)`` (or ``(N, dof, dof)``), views of one
    ///     ``(3, dof, dof)`` (``(N, 3, dof, dof)``) array; row = torque, column = coordinate;
    ///     ``M = dtau/dqdd`` is the mass matrix.
    ///
    /// The derivative with respect to the external forces needs no call: ``tau`` is affine in
    /// them, and ``dtau/df_ext[k] = -frame_jacobian(q, link_k, reference="local").T``
    /// (``dof × 6``; link k the k-th entry of ``f_ext``, its force in its own frame). Through
    /// forward dynamics, ``dqdd/df_ext[k] = Minv @ J_k.T`` with ``Minv`` of
    /// :meth:`aba_derivatives`.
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
    /// Floating-base models as for :meth:`rnea_derivatives` (``dqdd_dq`` in the tangent space).
    ///
    /// Args:
    ///     q: shape ``(nq,)`` or ``(N, nq)``; qd, tau: shape ``(dof,)`` or ``(N, dof)``.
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
    /// of length ``dt``: ``qd⁺ = qd + dt · FD(q, qd, tau)``, ``q⁺ = integrate(q, dt · qd⁺)``; so
    /// that, with ``Fq, Fv, Minv = aba_derivatives(q, qd, tau)``, for a fixed base
    /// ``A = [[1 + dt² Fq, dt·1 + dt² Fv], [dt Fq, 1 + dt Fv]]`` and
    /// ``B = [[dt² Minv], [dt Minv]]``
    /// (A is ``(2 dof, 2 dof)``, B ``(2 dof, dof)``; the linearisation is about the point
    /// itself: it is an equilibrium when ``FD(q, qd, tau) = 0`` and ``qd = 0``).
    ///
    /// A floating base's state lives on the tangent space: x's first ``dof = nv`` entries are
    /// ``dq`` with ``q = integrate(q0, dq)`` about the given ``q0`` (and ``dq⁺`` about
    /// ``q0⁺ = integrate(q0, dt · qd⁺)``, the nominal next configuration), so ``A`` is
    /// ``(2 nv, 2 nv)``. The base rows of the q-block carry the SE(3) Jacobians of that step,
    /// with ``u = dt · qd⁺[:6]``: ``dq⁺ = Ad(exp(-u)) dq + Jr(u) dt dqd⁺`` for the base
    /// (``Jr`` the right Jacobian of ``exp``), ``dq⁺ = dq + dt dqd⁺`` for the joints.
    ///
    /// Args:
    ///     q: shape ``(nq,)``; qd, tau: shape ``(dof,)``.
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
                if model.is_floating() {
                    base_step_jacobians(&mut a, &mut b, data.qdd(), qd, dt);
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

/// `ad_ξ = ξ × ·` for a twist `ξ = [ω; v]` (6 × 6).
fn ad(xi: &[f64]) -> Matrix6<f64> {
    let skew = |x: f64, y: f64, z: f64| Matrix3::new(0.0, -z, y, z, 0.0, -x, -y, x, 0.0);
    let w = skew(xi[0], xi[1], xi[2]);
    let v = skew(xi[3], xi[4], xi[5]);
    let mut m = Matrix6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&w);
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(&w);
    m.fixed_view_mut::<3, 3>(3, 0).copy_from(&v);
    m
}

/// `(Ad(exp(−u)), Jr(u))` for a twist `u`: `exp(−ad_u)` and `Σ_k (−ad_u)^k / (k+1)!`, summed
/// until the terms vanish (entire series; `u` is one time step's motion, so few terms).
fn exp_jacobians(u: &[f64]) -> (Matrix6<f64>, Matrix6<f64>) {
    let x = -ad(u);
    let (mut e, mut jr) = (Matrix6::identity(), Matrix6::identity());
    let mut term = Matrix6::identity(); // x^k / k!
    for k in 1..60 {
        term = term * x / k as f64;
        e += term;
        let t = term / (k + 1) as f64; // x^k / (k+1)!
        jr += t;
        if term.abs().max() < 1e-18 * e.abs().max() {
            break;
        }
    }
    (e, jr)
}

/// The floating base's rows of the q-block of `A` and `B` (the first six): `dq⁺_base =
/// Ad(exp(−u)) dq_base + Jr(u) dt dqd⁺_base`, `u = dt · qd⁺_base`, `qd⁺ = qd + dt q̈`. `a` and
/// `b` hold the fixed-base form (the identity for both Jacobians) on entry.
fn base_step_jacobians(a: &mut Array2<f64>, b: &mut Array2<f64>, qdd: &[f64], qd: &[f64], dt: f64) {
    let n = qd.len();
    let u: Vec<f64> = (0..6).map(|k| dt * (qd[k] + dt * qdd[k])).collect();
    let (e, jr) = exp_jacobians(&u);
    // Rows 0..6: A_q· = E·[1 0] + Jr·(dt · rows of dqd⁺), where the fixed form holds
    // 1 + dt·(dt Fq) etc.: split off the identity, multiply the rest by Jr.
    for c in 0..2 * n {
        let mut rest = [0.0; 6];
        for (r, x) in rest.iter_mut().enumerate() {
            let eye = if r == c { 1.0 } else { 0.0 };
            *x = a[(r, c)] - eye;
        }
        for r in 0..6 {
            let mut acc = 0.0;
            for k in 0..6 {
                acc += jr[(r, k)] * rest[k];
            }
            if c < 6 {
                acc += e[(r, c)];
            }
            a[(r, c)] = acc;
        }
    }
    for c in 0..n {
        let col: Vec<f64> = (0..6).map(|r| b[(r, c)]).collect();
        for r in 0..6 {
            b[(r, c)] = (0..6).map(|k| jr[(r, k)] * col[k]).sum();
        }
    }
}
