//! `Model` methods for frame quantities and contact dynamics: `frame_jacobian`,
//! `frame_velocity`, `frame_acceleration`, `contact_dynamics`, `impulse_dynamics`,
//! `contact_inverse_dynamics`. One state or a batch (leading axis N), the batch in parallel with
//! the GIL released.
use crate::convert::{self, shape_str, States};
use crate::errors::dynamics_error;
use crate::model::PyModel;
use crate::par::for_each_sample;
use hoap3::contacts::{
    distribute_floating, load_transfer_weights, ContactError, ContactParams, Contacts,
    FloatingDistribution, FloatingSoles, OnInfeasible,
};
use numpy::ndarray::Array2;
use numpy::IntoPyArray;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use spatial::{
    Contact, ContactKind, ContactSet, Data, DynamicsError, Location, Model as SpModel,
    ReferenceFrame,
};

fn reference_arg(reference: Option<&Bound<'_, PyAny>>) -> PyResult<ReferenceFrame> {
    let Some(r) = reference.filter(|r| !r.is_none()) else {
        return Ok(ReferenceFrame::Local);
    };
    match convert::str_arg(r, "reference")?.as_str() {
        "local" => Ok(ReferenceFrame::Local),
        "world" => Ok(ReferenceFrame::World),
        "local_world_aligned" => Ok(ReferenceFrame::LocalWorldAligned),
        other => Err(PyValueError::new_err(format!(
            "reference: expected \"local\", \"world\" or \"local_world_aligned\", got {other:?}"
        ))),
    }
}

fn locate(model: &SpModel, name: &str, what: &str) -> PyResult<Location> {
    model
        .locate(name)
        .ok_or_else(|| PyValueError::new_err(format!("{what}: no link or frame named {name:?}")))
}

fn kind_of(s: &str) -> PyResult<ContactKind> {
    match s {
        "6d" | "6D" => Ok(ContactKind::SixD),
        "3d" | "3D" => Ok(ContactKind::ThreeD),
        other => Err(PyValueError::new_err(format!(
            "kind: expected \"6d\" or \"3d\", got {other:?}"
        ))),
    }
}

/// The contact set of `contacts` (a str or a sequence of str) and `kind` (a str for all, or one
/// per contact), with the damping μ.
pub(crate) fn contact_set(
    model: &SpModel,
    contacts: &Bound<'_, PyAny>,
    kind: Option<&Bound<'_, PyAny>>,
    damping: f64,
) -> PyResult<ContactSet> {
    let names: Vec<String> = if let Ok(s) = contacts.extract::<String>() {
        vec![s]
    } else {
        contacts.extract::<Vec<String>>().map_err(|_| {
            pyo3::exceptions::PyTypeError::new_err(
                "contacts: expected a list of link or frame names",
            )
        })?
    };
    if names.is_empty() {
        return Err(PyValueError::new_err("contacts: the list is empty"));
    }
    let kinds: Vec<ContactKind> = match kind.filter(|k| !k.is_none()) {
        None => vec![ContactKind::SixD; names.len()],
        Some(k) => {
            if let Ok(s) = k.extract::<String>() {
                vec![kind_of(&s)?; names.len()]
            } else {
                let list = k.extract::<Vec<String>>().map_err(|_| {
                    pyo3::exceptions::PyTypeError::new_err(
                        "kind: expected \"6d\", \"3d\" or a list of them",
                    )
                })?;
                if list.len() != names.len() {
                    return Err(PyValueError::new_err(format!(
                        "kind: {} kinds for {} contacts",
                        list.len(),
                        names.len()
                    )));
                }
                list.iter().map(|s| kind_of(s)).collect::<PyResult<_>>()?
            }
        }
    };
    if !(damping.is_finite() && damping >= 0.0) {
        return Err(PyValueError::new_err(format!(
            "damping: must be finite and >= 0, got {damping}"
        )));
    }
    let list = names
        .iter()
        .zip(kinds)
        .map(|(n, k)| {
            locate(model, n, "contacts")?;
            Contact::new(model, n, k).map_err(|e| PyValueError::new_err(e.to_string()))
        })
        .collect::<PyResult<Vec<_>>>()?;
    Ok(ContactSet::from_contacts(model, list).with_damping(damping))
}

/// Validates `q` (nq) and the velocity-sized arguments (nv), all with one batch shape.
pub(crate) fn state_args<'py>(
    model: &SpModel,
    q: &Bound<'py, PyAny>,
    rest: &[(&str, &Bound<'py, PyAny>)],
) -> PyResult<(States<'py>, States<'py>)> {
    let sq = convert::states(&[("q", q)], model)?;
    let sv = convert::states(rest, model)?;
    if sq.batch != sv.batch {
        let (name, _) = rest[0];
        return Err(PyValueError::new_err(format!(
            "{name}: expected shape {} (to match q), got {}",
            match sq.batch {
                None => shape_str(&[model.nv()]),
                Some(n) => shape_str(&[n, model.nv()]),
            },
            shape_str(sv.arrays[0].shape())
        )));
    }
    Ok((sq, sv))
}

/// Runs `f(data, sample, row)` over the samples with the GIL released; maps the first error.
pub(crate) fn run<F>(
    py: Python<'_>,
    model: &SpModel,
    batch: Option<usize>,
    width: usize,
    f: F,
) -> PyResult<Vec<f64>>
where
    F: Fn(&mut Data, usize, &mut [f64]) -> Result<(), DynamicsError> + Sync + Send,
{
    let samples = batch.unwrap_or(1);
    let mut out = vec![0.0; samples * width];
    let r = py.detach(|| for_each_sample(model, samples, width, &mut out, f));
    r.map_err(|(s, e)| dynamics_error(py, &e, batch.map(|_| s)))?;
    if let Some(k) = out.iter().position(|x| !x.is_finite()) {
        return Err(PyValueError::new_err(format!(
            "the result is not finite at sample {} (the inputs are too large)",
            k / width.max(1)
        )));
    }
    Ok(out)
}

/// Splits per-sample rows `[nv values, m forces]` into `(N?, nv)` and `(N?, k, dim)` arrays.
fn split_out<'py>(
    py: Python<'py>,
    batch: Option<usize>,
    nv: usize,
    set: &ContactSet,
    out: Vec<f64>,
) -> PyResult<Bound<'py, PyTuple>> {
    let m = set.dim();
    let k = set.contacts().len();
    let n = batch.unwrap_or(1);
    let mut gen = Vec::with_capacity(n * nv);
    let mut forces = Vec::with_capacity(n * m);
    for row in out.chunks_exact(nv + m) {
        gen.extend_from_slice(&row[..nv]);
        forces.extend_from_slice(&row[nv..]);
    }
    let gen = convert::rows_out(py, batch, nv, gen)?;
    let uniform = set
        .contacts()
        .iter()
        .all(|c| c.kind == set.contacts()[0].kind);
    let forces: Bound<'py, PyAny> = if uniform {
        let dim = set.contacts()[0].kind.dim();
        convert::matrices_out(py, batch, k, dim, forces)?
    } else {
        // Mixed kinds: the m force components per sample, in contact order.
        match batch {
            None => numpy::PyArray1::from_vec(py, forces).into_any(),
            Some(_) => Array2::from_shape_vec((n, m), forces)
                .map_err(|e| PyValueError::new_err(e.to_string()))?
                .into_pyarray(py)
                .into_any(),
        }
    };
    PyTuple::new(py, [gen, forces])
}

#[pymethods]
impl PyModel {
    /// The 6 × nv Jacobian of a link or frame at ``q``: ``J qd`` is its spatial velocity
    /// ``[angular; linear]`` in ``reference``.
    ///
    /// Args:
    ///     q: shape ``(nq,)`` or ``(N, nq)``.
    ///     frame: a link or frame name.
    ///     reference: ``"local"`` (the frame's own axes and origin; default), ``"world"`` (world
    ///         axes, linear part at the world origin) or ``"local_world_aligned"`` (world axes
    ///         at the frame's origin). Pinocchio's rows are ``[linear; angular]``.
    ///
    /// Returns:
    ///     shape ``(6, nv)`` or ``(N, 6, nv)``.
    #[pyo3(signature = (q, frame, reference=None), text_signature = "(self, q, frame, reference=\"local\")")]
    fn frame_jacobian<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        frame: &Bound<'py, PyAny>,
        reference: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let model: &SpModel = &self.model;
        let loc = locate(model, &convert::str_arg(frame, "frame")?, "frame")?;
        let reference = reference_arg(reference)?;
        let s = convert::states(&[("q", q)], model)?;
        let (nq, nv) = (model.nq(), model.nv());
        let q = s.slice(0);
        let out = run(py, model, s.batch, 6 * nv, |d, i, row| {
            spatial::forward_kinematics(model, d, &q[i * nq..(i + 1) * nq]);
            let j = spatial::jacobian_matrix(model, d, loc, reference);
            // Row-major (6, nv).
            for r in 0..6 {
                for c in 0..nv {
                    row[r * nv + c] = j[(r, c)];
                }
            }
            Ok(())
        })?;
        convert::matrices_out(py, s.batch, 6, nv, out)
    }

    /// The spatial velocity ``[angular; linear]`` of a link or frame for ``(q, qd)``, in
    /// ``reference`` (see ``frame_jacobian``).
    ///
    /// Returns:
    ///     shape ``(6,)`` or ``(N, 6)``.
    #[pyo3(signature = (q, qd, frame, reference=None), text_signature = "(self, q, qd, frame, reference=\"local\")")]
    fn frame_velocity<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        frame: &Bound<'py, PyAny>,
        reference: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let model: &SpModel = &self.model;
        let loc = locate(model, &convert::str_arg(frame, "frame")?, "frame")?;
        let reference = reference_arg(reference)?;
        let (sq, sv) = state_args(model, q, &[("qd", qd)])?;
        let (nq, nv) = (model.nq(), model.nv());
        let (q, qd) = (sq.slice(0), sv.slice(0));
        let out = run(py, model, sq.batch, 6, |d, i, row| {
            let v = &qd[i * nv..(i + 1) * nv];
            spatial::frame_kinematics(model, d, &q[i * nq..(i + 1) * nq], v, None);
            let m = spatial::frame_velocity(model, d, loc, reference);
            row.copy_from_slice(m.to_vector().as_slice());
            Ok(())
        })?;
        convert::rows_out(py, sq.batch, 6, out)
    }

    /// The spatial acceleration ``[angular; linear]`` of a link or frame for
    /// ``(q, qd, qdd)``, in ``reference`` (the derivative of the ``"world"`` spatial velocity,
    /// expressed there); with ``classical=True``, ``ω × v`` is added to the linear part (then in
    /// ``"local"`` and ``"local_world_aligned"`` it is the acceleration of the frame's origin).
    ///
    /// Returns:
    ///     shape ``(6,)`` or ``(N, 6)``.
    #[pyo3(signature = (q, qd, qdd, frame, reference=None, classical=false), text_signature = "(self, q, qd, qdd, frame, reference=\"local\", classical=False)")]
    #[allow(clippy::too_many_arguments)]
    fn frame_acceleration<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
        frame: &Bound<'py, PyAny>,
        reference: Option<&Bound<'py, PyAny>>,
        classical: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let model: &SpModel = &self.model;
        let loc = locate(model, &convert::str_arg(frame, "frame")?, "frame")?;
        let reference = reference_arg(reference)?;
        let (sq, sv) = state_args(model, q, &[("qd", qd), ("qdd", qdd)])?;
        let (nq, nv) = (model.nq(), model.nv());
        let (q, qd, qdd) = (sq.slice(0), sv.slice(0), sv.slice(1));
        let out = run(py, model, sq.batch, 6, |d, i, row| {
            let r = i * nv..(i + 1) * nv;
            spatial::frame_kinematics(
                model,
                d,
                &q[i * nq..(i + 1) * nq],
                &qd[r.clone()],
                Some(&qdd[r]),
            );
            let m = if classical {
                spatial::frame_classical_acceleration(model, d, loc, reference)
            } else {
                spatial::frame_acceleration(model, d, loc, reference)
            };
            row.copy_from_slice(m.to_vector().as_slice());
            Ok(())
        })?;
        convert::rows_out(py, sq.batch, 6, out)
    }

    /// Forward dynamics with rigid contacts: ``qdd`` and the contact forces for ``(q, qd,
    /// tau)`` with the listed links or frames held (``kind="6d"``: the frame does not
    /// accelerate; ``"3d"``: its origin does not), solved through the mass matrix's sparse
    /// factorisation and the contacts' ``J H⁻¹ Jᵀ`` (as Pinocchio's ``constraintDynamics``).
    ///
    /// Args:
    ///     q: shape ``(nq,)`` or ``(N, nq)``; qd, tau: ``(nv,)`` or ``(N, nv)``.
    ///     contacts: link or frame names, e.g. ``["R_FOOT", "L_FOOT"]``.
    ///     kind: ``"6d"`` (default) or ``"3d"``, or one per contact.
    ///     damping: μ ≥ 0 added to the diagonal of ``J H⁻¹ Jᵀ``: with μ > 0 a redundant or
    ///         singular contact set is solved approximately instead of refused.
    ///
    /// Returns:
    ///     ``(qdd, forces)``: ``qdd`` of shape ``(nv,)`` / ``(N, nv)``; ``forces`` of shape
    ///     ``(k, 6)`` (6D: ``[moment; force]`` on the robot, in the contact frame, moment about
    ///     its origin) or ``(k, 3)`` (3D: the force), ``(N, k, ·)`` for a batch; with mixed kinds
    ///     the ``m`` components in contact order, ``(m,)`` / ``(N, m)``.
    ///
    /// Raises:
    ///     DynamicsError: a singular mass matrix or contact set (the message names the contact).
    ///     ValueError: unknown contact names, bad shapes or values.
    #[pyo3(signature = (q, qd, tau, contacts, kind=None, damping=0.0), text_signature = "(self, q, qd, tau, contacts, kind=\"6d\", damping=0.0)")]
    #[allow(clippy::too_many_arguments)]
    fn contact_dynamics<'py>(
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
        let out = run(py, model, sq.batch, nv + m, |d, i, row| {
            let r = i * nv..(i + 1) * nv;
            let (a, f) = spatial::contact_dynamics(
                model,
                d,
                &q[i * nq..(i + 1) * nq],
                &qd[r.clone()],
                &tau[r],
                &set,
            )?;
            row[..nv].copy_from_slice(a);
            row[nv..].copy_from_slice(f);
            Ok(())
        })?;
        split_out(py, sq.batch, nv, &set, out)
    }

    /// Impulse dynamics of a rigid impact (a foot touching down): the velocity after it and the
    /// contact impulses, from ``H (v⁺ − v⁻) = Jᵀ Λ`` and ``J v⁺ = −restitution · J v⁻`` (as
    /// Pinocchio's ``impulseDynamics``). Never adds kinetic energy.
    ///
    /// Args:
    ///     q: ``(nq,)`` or ``(N, nq)``; qd: the velocity before, ``(nv,)`` or ``(N, nv)``.
    ///     contacts, kind, damping: as ``contact_dynamics``.
    ///     restitution: in [0, 1]; 0 (default) stops the contacts.
    ///
    /// Returns:
    ///     ``(v_plus, impulses)``, shaped as ``contact_dynamics``'s ``(qdd, forces)`` (N·s,
    ///     N·m·s).
    #[pyo3(signature = (q, qd, contacts, restitution=0.0, kind=None, damping=0.0), text_signature = "(self, q, qd, contacts, restitution=0.0, kind=\"6d\", damping=0.0)")]
    #[allow(clippy::too_many_arguments)]
    fn impulse_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        contacts: &Bound<'py, PyAny>,
        restitution: f64,
        kind: Option<&Bound<'py, PyAny>>,
        damping: f64,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let model: &SpModel = &self.model;
        let set = contact_set(model, contacts, kind, damping)?;
        if !(0.0..=1.0).contains(&restitution) {
            return Err(PyValueError::new_err(format!(
                "restitution: must be in [0, 1], got {restitution}"
            )));
        }
        let (sq, sv) = state_args(model, q, &[("qd", qd)])?;
        let (nq, nv, m) = (model.nq(), model.nv(), set.dim());
        let (q, qd) = (sq.slice(0), sv.slice(0));
        let out = run(py, model, sq.batch, nv + m, |d, i, row| {
            let (v, l) = spatial::impulse_dynamics(
                model,
                d,
                &q[i * nq..(i + 1) * nq],
                &qd[i * nv..(i + 1) * nv],
                &set,
                restitution,
            )?;
            row[..nv].copy_from_slice(v);
            row[nv..].copy_from_slice(l);
            Ok(())
        })?;
        split_out(py, sq.batch, nv, &set, out)
    }

    /// Inverse dynamics with contacts: the torques and contact forces that produce the motion
    /// ``(q, qd, qdd)`` with the listed contacts held. With a floating base its six coordinates
    /// get no torque and, by default (``distribution=None``), the forces are those of minimum
    /// Euclidean norm that give the base its wrench; on a fixed base every coordinate is
    /// actuated, the motion does not determine the forces, and the minimum-norm answer is zero
    /// forces and ``tau = rnea(q, qd, qdd)``.
    ///
    /// ``distribution="qp"`` (``hoap3-floating``: the soles ``R_FOOT`` and ``L_FOOT``) splits the
    /// ground wrench as a balance controller would (``hoap3::contacts``, docs/CONTACTS.md): all
    /// on the sole in single support; in double support the quadratic program minimising
    /// ``Σ γ_s w_sᵀ diag(1/ℓ², 1/ℓ², 1/ℓ², 1, 1, 1) w_s`` (ℓ = 0.02 m) under the base's
    /// Newton–Euler equations, ``f_z ≥ 0``, a friction pyramid inscribed in the cone of
    /// coefficient ``friction`` and the centre of pressure inside each sole. A batch is taken as
    /// a trajectory in time order: the sole weights ``γ`` move the load smoothly from one foot
    /// to the other through each double support. The motion itself is not checked.
    ///
    /// Args:
    ///     q: ``(nq,)`` or ``(N, nq)``; qd, qdd: ``(nv,)`` or ``(N, nv)``.
    ///     contacts: link or frame names (a str or a list). With ``"qp"`` also a field
    ///         ``"R_FOOT+L_FOOT"``, or for a batch one entry per state, a list of N lists (or
    ///         fields): ``[["R_FOOT"], ["R_FOOT", "L_FOOT"], …]``.
    ///     kind: ``"6d"`` (default) or ``"3d"``, or one per contact (``"qp"``: 6d only).
    ///     distribution: ``None`` (minimum norm) or ``"qp"``.
    ///     friction: ``"qp"`` only: the friction coefficient μ ≥ 0 (default 0.7).
    ///     soles: ``"qp"`` only: the sole rectangle ``(length, width)`` in m, centred on the
    ///         sole frame (default ``(0.091, 0.071)``, HOAP-3's).
    ///     on_infeasible: ``"qp"`` only: ``"error"`` (default) raises for a state with no
    ///         admissible wrenches; ``"relax"`` drops the violated constraint family and names
    ///         it in ``relaxed``.
    ///
    /// Returns:
    ///     ``(tau, forces)``, shaped as ``contact_dynamics``'s ``(qdd, forces)``. With ``"qp"``:
    ///     ``(tau, wrenches, cop, relaxed)``: ``tau`` ``(nv,)`` / ``(N, nv)`` (base entries zero to
    ///     rounding); ``wrenches`` ``(2, 6)`` / ``(N, 2, 6)``, the right then the left sole's
    ///     ``[n; f]`` on the robot in its sole frame about its centre (zero off the ground; the
    ///     normal force is ``wrenches[..., 5]``); ``cop`` ``(2, 2)`` / ``(N, 2, 2)``, each sole's
    ///     centre of pressure ``(x, y)`` in its frame (NaN without normal force); ``relaxed``:
    ///     ``None`` or ``"unilateral"``, ``"friction"``, ``"cop"`` (a list of N for a batch).
    ///
    /// Raises:
    ///     DynamicsError: the motion moves a contact (``|J qdd + J̇ qd|`` above 1e-8), or the
    ///         contacts cannot hold the floating base; the message states the residual. With
    ///         ``"qp"``: no admissible contact wrenches (the message names the constraint, and
    ///         the sample of a batch).
    ///     ValueError: unknown contact names, bad shapes or values.
    #[pyo3(signature = (q, qd, qdd, contacts, kind=None, distribution=None, friction=0.7, soles=None, on_infeasible=None), text_signature = "(self, q, qd, qdd, contacts, kind=\"6d\", distribution=None, friction=0.7, soles=None, on_infeasible=\"error\")")]
    #[allow(clippy::too_many_arguments)]
    fn contact_inverse_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
        contacts: &Bound<'py, PyAny>,
        kind: Option<&Bound<'py, PyAny>>,
        distribution: Option<&Bound<'py, PyAny>>,
        friction: f64,
        soles: Option<&Bound<'py, PyAny>>,
        on_infeasible: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyTuple>> {
        let model: &SpModel = &self.model;
        match distribution.filter(|d| !d.is_none()) {
            None => {}
            Some(d) => match convert::str_arg(d, "distribution")?.as_str() {
                "qp" => {
                    return qp_inverse(
                        py,
                        model,
                        [q, qd, qdd],
                        contacts,
                        kind,
                        friction,
                        soles,
                        on_infeasible,
                    )
                }
                "min_norm" => {}
                other => {
                    return Err(PyValueError::new_err(format!(
                        "distribution: expected None, \"min_norm\" or \"qp\", got {other:?}"
                    )))
                }
            },
        }
        let set = contact_set(model, contacts, kind, 0.0)?;
        let (sq, sv) = state_args(model, q, &[("qd", qd), ("qdd", qdd)])?;
        let (nq, nv, m) = (model.nq(), model.nv(), set.dim());
        let (q, qd, qdd) = (sq.slice(0), sv.slice(0), sv.slice(1));
        let out = run(py, model, sq.batch, nv + m, |d, i, row| {
            let r = i * nv..(i + 1) * nv;
            let (t, f) = spatial::contact_inverse_dynamics(
                model,
                d,
                &q[i * nq..(i + 1) * nq],
                &qd[r.clone()],
                &qdd[r],
                &set,
            )?;
            row[..nv].copy_from_slice(t);
            row[nv..].copy_from_slice(f);
            Ok(())
        })?;
        split_out(py, sq.batch, nv, &set, out)
    }
}

/// The soles on the ground of a `contacts` argument of the QP distribution: one entry (a str
/// field or a list of names) for every state, or a list of lists with one per state.
fn qp_contacts(contacts: &Bound<'_, PyAny>, batch: Option<usize>) -> PyResult<Vec<Contacts>> {
    let parse = |field: &str| {
        Contacts::parse(field).map_err(|e| match e {
            ContactError::Model(m) => PyValueError::new_err(format!("contacts: {m}")),
            other => PyValueError::new_err(format!("contacts: {other}")),
        })
    };
    let n = batch.unwrap_or(1);
    if let Ok(s) = contacts.extract::<String>() {
        return Ok(vec![parse(&s)?; n]);
    }
    if let Ok(names) = contacts.extract::<Vec<String>>() {
        if names.is_empty() {
            return Err(PyValueError::new_err("contacts: the list is empty"));
        }
        return Ok(vec![parse(&names.join("+"))?; n]);
    }
    let per_row: Vec<Bound<'_, PyAny>> = contacts.extract().map_err(|_| {
        pyo3::exceptions::PyTypeError::new_err(
            "contacts: expected a str, a list of frame names, or one list per state",
        )
    })?;
    if batch.is_none() || per_row.len() != n {
        return Err(PyValueError::new_err(format!(
            "contacts: {} per-state entries for {} state{}",
            per_row.len(),
            n,
            if n == 1 { "" } else { "s" }
        )));
    }
    per_row
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let field = if let Ok(s) = c.extract::<String>() {
                s
            } else {
                c.extract::<Vec<String>>()
                    .map_err(|_| {
                        pyo3::exceptions::PyTypeError::new_err(format!(
                            "contacts[{i}]: expected a str or a list of frame names"
                        ))
                    })?
                    .join("+")
            };
            parse(&field).map_err(|e| PyValueError::new_err(format!("contacts[{i}]: {e}")))
        })
        .collect()
}

/// `contact_inverse_dynamics(…, distribution="qp")`.
#[allow(clippy::too_many_arguments)]
fn qp_inverse<'py>(
    py: Python<'py>,
    model: &SpModel,
    [q, qd, qdd]: [&Bound<'py, PyAny>; 3],
    contacts: &Bound<'py, PyAny>,
    kind: Option<&Bound<'py, PyAny>>,
    friction: f64,
    soles: Option<&Bound<'py, PyAny>>,
    on_infeasible: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyTuple>> {
    use rayon::prelude::*;
    if let Some(k) = kind.filter(|k| !k.is_none()) {
        let ok = k
            .extract::<String>()
            .map(|s| s == "6d" || s == "6D")
            .unwrap_or(false);
        if !ok {
            return Err(PyValueError::new_err(
                "kind: the \"qp\" distribution takes 6D sole contacts only (kind=\"6d\")",
            ));
        }
    }
    FloatingSoles::of(model).map_err(|e| {
        PyValueError::new_err(format!(
            "distribution=\"qp\": {}",
            match e {
                ContactError::Model(m) => m,
                other => other.to_string(),
            }
        ))
    })?;
    let mut params = ContactParams {
        friction,
        ..ContactParams::default()
    };
    if !(friction.is_finite() && friction >= 0.0) {
        return Err(PyValueError::new_err(format!(
            "friction: must be finite and >= 0, got {friction}"
        )));
    }
    if let Some(s) = soles.filter(|s| !s.is_none()) {
        let v: Vec<f64> = s.extract().map_err(|_| {
            pyo3::exceptions::PyTypeError::new_err("soles: expected (length, width) in m")
        })?;
        if v.len() != 2 || !v.iter().all(|x| x.is_finite() && *x > 0.0) {
            return Err(PyValueError::new_err(format!(
                "soles: expected (length, width), two finite sizes > 0 in m, got {v:?}"
            )));
        }
        params.sole_half_extents = [v[0] / 2.0, v[1] / 2.0];
    }
    params.on_infeasible = match on_infeasible.filter(|o| !o.is_none()) {
        None => OnInfeasible::Error,
        Some(o) => match convert::str_arg(o, "on_infeasible")?.as_str() {
            "error" => OnInfeasible::Error,
            "relax" => OnInfeasible::Relax,
            other => {
                return Err(PyValueError::new_err(format!(
                    "on_infeasible: expected \"error\" or \"relax\", got {other:?}"
                )))
            }
        },
    };
    let (sq, sv) = state_args(model, q, &[("qd", qd), ("qdd", qdd)])?;
    let list = qp_contacts(contacts, sq.batch)?;
    let weights = load_transfer_weights(&list);
    let (nq, nv) = (model.nq(), model.nv());
    let (qs, vs, as_) = (sq.slice(0), sv.slice(0), sv.slice(1));
    let n = list.len();
    let results: Vec<Result<FloatingDistribution, ContactError>> = py.detach(|| {
        (0..n)
            .into_par_iter()
            .map_init(
                || Data::new(model),
                |d, i| {
                    distribute_floating(
                        model,
                        d,
                        &qs[i * nq..(i + 1) * nq],
                        &vs[i * nv..(i + 1) * nv],
                        &as_[i * nv..(i + 1) * nv],
                        list[i],
                        weights[i],
                        &params,
                    )
                },
            )
            .collect()
    });
    let mut tau = Vec::with_capacity(n * nv);
    let mut wrenches = Vec::with_capacity(n * 12);
    let mut cop = Vec::with_capacity(n * 4);
    let mut relaxed: Vec<Option<&'static str>> = Vec::with_capacity(n);
    for (i, r) in results.into_iter().enumerate() {
        let d = r.map_err(|e| {
            let message = match sq.batch {
                Some(_) => format!("sample {i}: {e}"),
                None => e.to_string(),
            };
            match e {
                ContactError::Infeasible { .. } | ContactError::Solver(_) => {
                    crate::errors::no_zmp_error(py, message, sq.batch.map(|_| i))
                }
                _ => PyValueError::new_err(message),
            }
        })?;
        tau.extend_from_slice(&d.tau);
        for s in 0..2 {
            wrenches.extend_from_slice(d.wrenches[s].to_vector().as_slice());
            match d.centre_of_pressure(s) {
                Some(c) => cop.extend_from_slice(&c),
                None => cop.extend_from_slice(&[f64::NAN, f64::NAN]),
            }
        }
        relaxed.push(d.relaxed.map(|c| c.name()));
    }
    if let Some(k) = crate::errors::first_non_finite(&tau) {
        return Err(PyValueError::new_err(format!(
            "the result is not finite at sample {} (the inputs are too large)",
            k / nv.max(1)
        )));
    }
    let tau = convert::rows_out(py, sq.batch, nv, tau)?;
    let wrenches = convert::matrices_out(py, sq.batch, 2, 6, wrenches)?;
    let cop = convert::matrices_out(py, sq.batch, 2, 2, cop)?;
    let relaxed: Bound<'py, PyAny> = match sq.batch {
        None => relaxed[0].into_pyobject(py)?.into_any(),
        Some(_) => relaxed.into_pyobject(py)?.into_any(),
    };
    PyTuple::new(py, [tau, wrenches, cop, relaxed])
}
