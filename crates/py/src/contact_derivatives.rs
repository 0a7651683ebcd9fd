//! `Model.contact_dynamics_derivatives`: the analytical derivatives of contact dynamics
//! (`spatial::contact_dynamics_derivatives`), one state or a batch with the GIL released.
use crate::contacts::{contact_set, run, state_args};
use crate::convert;
use crate::model::PyModel;
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use spatial::Model as SpModel;

#[pymethods]
impl PyModel {
    /// Analytical derivatives of :meth:`contact_dynamics`: of ``qdd`` and of the contact forces
    /// with respect to ``q``, ``qd`` and ``tau``, from differentiating
    /// ``ID(q, qd, qdd) - Jᵀ forces = tau`` and ``J qdd + drift + damping · forces = 0`` (as
    /// Pinocchio's ``computeConstraintDynamicsDerivatives``; exact, not differenced).
    ///
    /// A floating-base model's ``q`` derivatives are in the tangent space (``dof = nv``
    /// columns along ``integrate(q, eps * e_c)``, the base's ``[wx wy wz vx vy vz]`` first;
    /// Pinocchio orders them ``[v; w]``). The force rows are the ``m`` components of the
    /// forces in contact order (per contact ``[moment; force]`` for 6D, the force for 3D, in
    /// the contact frame).
    ///
    /// Args:
    ///     q: shape ``(nq,)`` or ``(N, nq)``; qd, tau: ``(dof,)`` or ``(N, dof)``.
    ///     contacts, kind, damping: as :meth:`contact_dynamics`.
    ///
    /// Returns:
    ///     ``(dqdd_dq, dqdd_dqd, dqdd_dtau, dforces_dq, dforces_dqd, dforces_dtau)``: the
    ///     first three ``(dof, dof)``, the last three ``(m, dof)`` (``(N, ·, dof)`` for a
    ///     batch).
    ///
    /// Raises:
    ///     DynamicsError: a singular mass matrix or contact set (the message names the contact).
    ///     ValueError: unknown contact names, bad shapes or values.
    #[pyo3(signature = (q, qd, tau, contacts, kind=None, damping=0.0), text_signature = "(self, q, qd, tau, contacts, kind=\"6d\", damping=0.0)")]
    #[allow(clippy::too_many_arguments)]
    fn contact_dynamics_derivatives<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
        contacts: &Bound<'py, PyAny>,
        kind: Option<&Bound<'py, PyAny>>,
        damping: f64,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let model: &SpModel = &self.model;
        let set = contact_set(model, contacts, kind, damping)?;
        let (sq, sv) = state_args(model, q, &[("qd", qd), ("tau", tau)])?;
        let (nq, nv, m) = (model.nq(), model.nv(), set.dim());
        let (q, qd, tau) = (sq.slice(0), sv.slice(0), sv.slice(1));
        let (big, small) = (nv * nv, m * nv);
        let width = 3 * (big + small);
        let out = run(py, model, sq.batch, width, |d, i, row| {
            d.reserve_contacts(&set);
            let r = i * nv..(i + 1) * nv;
            let c = spatial::contact_dynamics_derivatives(
                model,
                d,
                &q[i * nq..(i + 1) * nq],
                &qd[r.clone()],
                &tau[r],
                &set,
            )?;
            // Row-major blocks: three (nv, nv), then three (m, nv).
            let mats = [
                c.dqdd_dq,
                c.dqdd_dqd,
                c.dqdd_dtau,
                c.dforces_dq,
                c.dforces_dqd,
                c.dforces_dtau,
            ];
            let mut at = 0;
            for x in mats {
                for r in 0..x.nrows() {
                    for col in 0..nv {
                        row[at] = x[(r, col)];
                        at += 1;
                    }
                }
            }
            Ok(())
        })?;
        let n = sq.batch.unwrap_or(1);
        let mut parts: [Vec<f64>; 6] = Default::default();
        for (k, p) in parts.iter_mut().enumerate() {
            p.reserve(n * if k < 3 { big } else { small });
        }
        for sample in out.chunks_exact(width) {
            let mut at = 0;
            for (k, p) in parts.iter_mut().enumerate() {
                let len = if k < 3 { big } else { small };
                p.extend_from_slice(&sample[at..at + len]);
                at += len;
            }
        }
        let arrays = parts
            .into_iter()
            .enumerate()
            .map(|(k, p)| {
                let rows = if k < 3 { nv } else { m };
                convert::matrices_out(py, sq.batch, rows, nv, p)
            })
            .collect::<PyResult<Vec<_>>>()?;
        PyTuple::new(py, arrays)
    }
}
