//! Centroidal dynamics methods of the Python `Model` (`spatial::algorithms::centroidal`).
use crate::convert::{self, matrices_out, rows_out};
use crate::errors::{first_non_finite, overflow_error};
use crate::model::PyModel;
use crate::par::for_each_sample;
use pyo3::prelude::*;
use spatial::{Data, Force, Model as SpModel};

/// Which centroidal quantity a call computes.
#[derive(Clone, Copy)]
enum Quantity {
    Momentum,
    Rate,
}

impl PyModel {
    /// `h_G` or `ḣ_G` for every state, 6 values per state.
    fn centroidal_impl<'py>(
        &self,
        py: Python<'py>,
        args: &[(&str, &Bound<'py, PyAny>)],
        quantity: Quantity,
        what: &str,
    ) -> PyResult<Bound<'py, PyAny>> {
        let n = self.model.nv();
        let nq = self.model.nq();
        let s = convert::states(args, &self.model)?;
        let samples = s.samples();
        let slices: Vec<&[f64]> = (0..args.len()).map(|k| s.slice(k)).collect();
        let mut out = vec![0.0; samples * 6];
        let model: &SpModel = &self.model;
        let one = |d: &mut Data, k: usize, row: &mut [f64]| {
            let r = k * n..(k + 1) * n;
            let (q, qd) = (&slices[0][k * nq..(k + 1) * nq], &slices[1][r.clone()]);
            let h: Force = match quantity {
                Quantity::Momentum => spatial::centroidal_momentum(model, d, q, qd),
                Quantity::Rate => spatial::centroidal_momentum_rate(model, d, q, qd, &slices[2][r]),
            };
            row.copy_from_slice(h.to_vector().as_slice());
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
            return Err(overflow_error(py, what, None, out[k], k, 6, s.batch));
        }
        rows_out(py, s.batch, 6, out)
    }
}

#[pymethods]
impl PyModel {
    /// Centroidal momentum ``h_G = [k_G; p]``: the angular momentum about the centre of mass and
    /// the linear momentum, world-aligned axes (``[angular; linear]``, kg·m²/s and kg·m/s). The
    /// centre of mass is ``center_of_mass(q)`` (root link included). Pinocchio's
    /// ``computeCentroidalMomentum`` orders it ``[linear; angular]``.
    ///
    /// Args:
    ///     q, qd: shape ``(dof,)`` or ``(N, dof)``.
    ///
    /// Returns:
    ///     shape ``(6,)`` or ``(N, 6)``.
    fn centroidal_momentum<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.centroidal_impl(
            py,
            &[("q", q), ("qd", qd)],
            Quantity::Momentum,
            "the centroidal momentum",
        )
    }

    /// Rate of the centroidal momentum ``dh_G/dt = A_G qdd + dA_G/dt qd`` (N·m, N; world-aligned,
    /// about the centre of mass, ``[angular; linear]``). It equals the sum of the external
    /// wrenches about the centre of mass plus gravity ``[0; m g]``; for a fixed base the external
    /// wrench is ``support_wrench`` moved to the centre of mass.
    ///
    /// Args:
    ///     q, qd, qdd: shape ``(dof,)`` or ``(N, dof)``.
    ///
    /// Returns:
    ///     shape ``(6,)`` or ``(N, 6)``.
    fn centroidal_momentum_rate<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        self.centroidal_impl(
            py,
            &[("q", q), ("qd", qd), ("qdd", qdd)],
            Quantity::Rate,
            "the centroidal momentum rate",
        )
    }

    /// Centroidal momentum matrix ``A_G(q)`` with ``h_G = A_G qd`` (rows ``[angular; linear]``,
    /// world-aligned about the centre of mass), from the composite inertias (Pinocchio's
    /// ``ccrba``, whose rows are ``[linear; angular]``).
    ///
    /// Args:
    ///     q: shape ``(dof,)`` or ``(N, dof)``.
    ///
    /// Returns:
    ///     shape ``(6, dof)`` or ``(N, 6, dof)``.
    fn centroidal_momentum_matrix<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let n = self.model.nv();
        let s = convert::states(&[("q", q)], &self.model)?;
        let q = s.slice(0);
        let samples = s.samples();
        let nq = self.model.nq();
        let mut out = vec![0.0; samples * 6 * n];
        let model: &SpModel = &self.model;
        let one = |d: &mut Data, k: usize, block: &mut [f64]| {
            let a = spatial::ccrba(model, d, &q[k * nq..(k + 1) * nq]);
            for (r, row) in block.chunks_exact_mut(n).enumerate() {
                for (c, x) in row.iter_mut().enumerate() {
                    *x = a[(r, c)];
                }
            }
        };
        match s.batch {
            None => self.with_data(|_, d| one(d, 0, &mut out)),
            Some(_) => py
                .detach(|| {
                    for_each_sample(model, samples, 6 * n, &mut out, |d, k, block| {
                        one(d, k, block);
                        Ok(())
                    })
                })
                .expect("cannot fail"),
        }
        if let Some(k) = first_non_finite(&out) {
            return Err(overflow_error(
                py,
                "the centroidal momentum matrix",
                None,
                out[k],
                k,
                6 * n,
                s.batch,
            ));
        }
        matrices_out(py, s.batch, 6, n, out)
    }
}
