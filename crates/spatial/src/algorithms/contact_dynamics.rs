//! Forward dynamics with rigid contact constraints (Featherstone 2008, §8.1–8.3, the
//! range-space method; Pinocchio's `constraintDynamics`, RBDL's
//! `ForwardDynamicsConstraintsDirect` with the range-space solver).
//!
//! Unknowns q̈ (nv) and the contact forces λ (m = Σ 6 or 3 per contact), for
//! ```text
//! H q̈ + c(q, q̇) = τ + Jᵀ λ          (dynamics, nv equations)
//! J q̈ + γ       = a*               (constraints, m equations)
//! ```
//! with J (m × nv) the LOCAL Jacobian rows of the contacts (6D: all six `[angular; linear]`
//! rows of the contact frame; 3D: its three linear rows), `γ = J̇ q̇` the LOCAL drift (6D: the
//! frame's spatial acceleration at q̈ = 0; 3D: the classical acceleration `a + ω × v` of its
//! origin at q̈ = 0) and `a* = −(Kp e + Kd ė)` the Baumgarte stabilisation (zero by default).
//! λ is what the world applies to the robot, in the contact frame: `[n; f]` (moment about the
//! contact frame's origin) for a 6D contact, `f` for a 3D one.
//!
//! Solved tree-sparse, not as a dense (nv + m) KKT system: H by the CRBA and its LᵀDL (O(Σ
//! depth²)); `q̈₀ = H⁻¹ (τ − c)`; `Y = H⁻¹ Jᵀ` by m sparse solves; the m × m Schur complement
//! `K = J H⁻¹ Jᵀ` (+ μ I with the optional damping μ) by a dense LDLᵀ;
//! `K λ = a* − γ − J q̈₀`; `q̈ = q̈₀ + Y λ`.
//!
//! A redundant or singular contact set (two 6D contacts on one body, a contact on the fixed
//! root, more constraints than the chain can move) makes K singular: [`contact_dynamics`] then
//! fails with [`DynamicsError::SingularContacts`] naming the first contact whose rows depend on
//! the ones before it, unless a damping `μ > 0` is set ([`ContactSet::with_damping`]): then it
//! solves `(K + μ I) λ = …`, the constraints hold only approximately (a least-squares compromise,
//! λ of minimum norm among the near-solutions) and the error is not raised.
use super::frames::{attachment, body_world_pose, jacobian_columns, local_drift, ReferenceFrame};
use super::DynamicsError;
use crate::algebra::{Motion, Pose, Transform};
use crate::data::Data;
use crate::model::{Location, Model, ModelError};
use alloc::string::{String, ToString};
use alloc::vec::Vec;
#[allow(unused_imports)] // atan2 without std
use nalgebra::RealField;
use nalgebra::{Rotation3, Vector3};

/// What a contact holds fixed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ContactKind {
    /// A flat contact (a sole held on the ground): the contact frame's spatial acceleration in
    /// its own frame is prescribed (6 rows, force `[n; f]`).
    SixD,
    /// A point contact: the classical linear acceleration of the frame's origin, in the contact
    /// frame, is prescribed (3 rows, force `f`).
    ThreeD,
}

impl ContactKind {
    /// The number of constraint rows: 6 or 3.
    pub fn dim(self) -> usize {
        match self {
            ContactKind::SixD => 6,
            ContactKind::ThreeD => 3,
        }
    }
}

/// One contact: a link or frame of a model, its kind, and optional Baumgarte gains (Pinocchio's
/// `RigidConstraintModel`). Made once from the model ([`Contact::new`]).
#[derive(Clone, Debug, PartialEq)]
pub struct Contact {
    /// The link or frame name.
    pub name: String,
    /// Where it is in the model.
    pub location: Location,
    /// 6D or 3D.
    pub kind: ContactKind,
    /// Baumgarte stiffness `Kp` (1/s²), 0 by default.
    pub kp: f64,
    /// Baumgarte damping `Kd` (1/s), 0 by default.
    pub kd: f64,
    /// The world pose the contact frame is held at, for the `Kp` term (identity by default).
    pub reference: Pose,
    /// The body it moves with (`None`: the root link) and `ᶜX_b`.
    pub(crate) body: Option<usize>,
    pub(crate) placement: Transform,
}

impl Contact {
    /// A contact at the link or frame `name` of `model`, without stabilisation.
    pub fn new(model: &Model, name: &str, kind: ContactKind) -> Result<Contact, ModelError> {
        let location = model
            .locate(name)
            .ok_or_else(|| ModelError::UnknownName(name.to_string()))?;
        let (body, placement) = attachment(model, location);
        Ok(Contact {
            name: name.to_string(),
            location,
            kind,
            kp: 0.0,
            kd: 0.0,
            reference: Pose::IDENTITY,
            body,
            placement,
        })
    }

    /// The same contact with Baumgarte gains: the prescribed acceleration is
    /// `a* = −(Kp e + Kd ė)`, with, in the contact frame at world pose `(R, p)` and the
    /// reference `(R_r, p_r)`: 6D `e = [log(R_rᵀ R); Rᵀ (p − p_r)]`, `ė` = the frame's LOCAL
    /// spatial velocity; 3D `e = Rᵀ (p − p_r)`, `ė` = the LOCAL linear velocity (a first-order
    /// error, exact at e = 0). Panics unless `kp` and `kd` are finite and ≥ 0.
    pub fn with_baumgarte(mut self, kp: f64, kd: f64, reference: Pose) -> Contact {
        assert!(
            kp.is_finite() && kd.is_finite() && kp >= 0.0 && kd >= 0.0,
            "Baumgarte gains must be finite and >= 0 (got Kp = {kp}, Kd = {kd})"
        );
        self.kp = kp;
        self.kd = kd;
        self.reference = reference;
        self
    }
}

/// The contacts of one model, with their row layout and solver settings.
#[derive(Clone, Debug, PartialEq)]
pub struct ContactSet {
    model: usize,
    nv: usize,
    contacts: Vec<Contact>,
    /// First constraint row of each contact, and m at the end.
    rows: Vec<usize>,
    damping: f64,
    tolerance: f64,
}

impl ContactSet {
    /// The contacts at these links or frames of `model`, all of one kind.
    pub fn new(model: &Model, names: &[&str], kind: ContactKind) -> Result<ContactSet, ModelError> {
        let contacts = names
            .iter()
            .map(|n| Contact::new(model, n, kind))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(ContactSet::from_contacts(model, contacts))
    }

    /// A set of contacts made for `model` (by [`Contact::new`]).
    pub fn from_contacts(model: &Model, contacts: Vec<Contact>) -> ContactSet {
        let mut rows = Vec::with_capacity(contacts.len() + 1);
        let mut m = 0;
        for c in &contacts {
            rows.push(m);
            m += c.kind.dim();
        }
        rows.push(m);
        ContactSet {
            model: model.identity.0,
            nv: model.nv(),
            contacts,
            rows,
            damping: 0.0,
            tolerance: 1e-8,
        }
    }

    /// The same set with the damping μ ≥ 0 added to the diagonal of `J H⁻¹ Jᵀ` (and of the
    /// impulse system): a singular or redundant set is then solved approximately instead of
    /// refused (see the module documentation). Panics unless μ is finite and ≥ 0.
    pub fn with_damping(mut self, damping: f64) -> ContactSet {
        assert!(
            damping.is_finite() && damping >= 0.0,
            "damping must be finite and >= 0"
        );
        self.damping = damping;
        self
    }

    /// The same set with another tolerance for
    /// [`contact_inverse_dynamics`](super::contact_inverse_dynamics::contact_inverse_dynamics):
    /// the largest `|J q̈ + γ − a*|` (m/s², rad/s²) accepted, 1e-8 by default.
    pub fn with_tolerance(mut self, tolerance: f64) -> ContactSet {
        assert!(
            tolerance.is_finite() && tolerance >= 0.0,
            "tolerance must be finite and >= 0"
        );
        self.tolerance = tolerance;
        self
    }

    /// The contacts.
    pub fn contacts(&self) -> &[Contact] {
        &self.contacts
    }

    /// The number of constraint rows m (the length of the force vector).
    pub fn dim(&self) -> usize {
        self.rows[self.contacts.len()]
    }

    /// The rows of contact `i` in J and in the force vector.
    pub fn rows_of(&self, i: usize) -> core::ops::Range<usize> {
        self.rows[i]..self.rows[i + 1]
    }

    /// The damping μ.
    pub fn damping(&self) -> f64 {
        self.damping
    }

    /// The consistency tolerance of contact inverse dynamics.
    pub fn tolerance(&self) -> f64 {
        self.tolerance
    }

    #[track_caller]
    pub(crate) fn check(&self, model: &Model, algorithm: &str) {
        assert!(
            self.model == model.identity.0 && self.nv == model.nv(),
            "{algorithm}: this ContactSet was made for another model"
        );
    }

    /// The contact owning constraint row `r`.
    pub(crate) fn contact_of_row(&self, r: usize) -> usize {
        (0..self.contacts.len())
            .rfind(|&i| self.rows[i] <= r)
            .unwrap_or(0)
    }

    pub(crate) fn names(&self) -> Vec<String> {
        self.contacts.iter().map(|c| c.name.clone()).collect()
    }
}

impl Data {
    /// Sizes the contact buffers for `contacts` now, so that no later contact call allocates.
    pub fn reserve_contacts(&mut self, contacts: &ContactSet) {
        let nv = self.contact.out.len();
        self.contact.reserve(contacts.dim(), nv);
    }

    /// The contact forces (or impulses) of the last contact call, m entries in the order of the
    /// set: per contact `[n; f]` (6D) or `f` (3D), in the contact frame, acting on the robot.
    pub fn contact_forces(&self) -> &[f64] {
        &self.contact.lambda[..self.contact.last_m]
    }
}

/// Fills rows `0..m` of `data.contact.jac` with the LOCAL contact Jacobian and
/// `data.contact.rhs` with `a* − γ` (`with_drift`; γ from the accelerations of a q̈ = 0
/// [`frame_kinematics`](super::frames::frame_kinematics) pass) or with zero. Poses (and, with
/// drift, velocities and accelerations) must be current.
pub(crate) fn contact_rows(
    model: &Model,
    data: &mut Data,
    contacts: &ContactSet,
    with_drift: bool,
) {
    let nv = model.nv();
    let m = contacts.dim();
    data.contact.reserve(m, nv);
    data.contact.last_m = m;
    // Moved out while `data` is read (no allocation: an empty Vec takes its place).
    let mut jac = core::mem::take(&mut data.contact.jac);
    let mut rhs = core::mem::take(&mut data.contact.rhs);
    jac[..m * nv].fill(0.0);
    for (i, c) in contacts.contacts.iter().enumerate() {
        let row = contacts.rows[i];
        let three = c.kind == ContactKind::ThreeD;
        jacobian_columns(
            model,
            data,
            c.body,
            &c.placement,
            ReferenceFrame::Local,
            |col, s| {
                if three {
                    for r in 0..3 {
                        jac[(row + r) * nv + col] = s.linear[r];
                    }
                } else {
                    for r in 0..3 {
                        jac[(row + r) * nv + col] = s.angular[r];
                        jac[(row + 3 + r) * nv + col] = s.linear[r];
                    }
                }
            },
        );
        let rows = &mut rhs[row..row + c.kind.dim()];
        if !with_drift {
            rows.fill(0.0);
            continue;
        }
        let (spatial, classical) = local_drift(data, c.body, &c.placement);
        let desired = baumgarte(data, c);
        match c.kind {
            ContactKind::SixD => {
                let d = desired - spatial;
                rows[..3].copy_from_slice(d.angular.as_slice());
                rows[3..].copy_from_slice(d.linear.as_slice());
            }
            ContactKind::ThreeD => {
                rows.copy_from_slice((desired.linear - classical).as_slice());
            }
        }
    }
    data.contact.jac = jac;
    data.contact.rhs = rhs;
}

/// `a* = −(Kp e + Kd ė)` of a contact (see [`Contact::with_baumgarte`]); for a 3D contact its
/// linear part. Velocities must be current.
pub(crate) fn baumgarte(data: &Data, c: &Contact) -> Motion {
    if c.kp == 0.0 && c.kd == 0.0 {
        return Motion::ZERO;
    }
    let fk = &data.contact.frames;
    let v_body = match c.body {
        Some(b) => fk.v[b],
        None => fk.base_v,
    };
    let v = c.placement.apply_motion(&v_body);
    let pose = body_world_pose(data, c.body).compose(&c.placement.to_pose());
    let e_lin = pose
        .rotation
        .tr_mul(&(pose.translation - c.reference.translation));
    match c.kind {
        ContactKind::SixD => {
            let e_rot = if c.kp == 0.0 {
                Vector3::zeros()
            } else {
                log3(&c.reference.rotation.tr_mul(&pose.rotation))
            };
            Motion::new(
                -(e_rot * c.kp + v.angular * c.kd),
                -(e_lin * c.kp + v.linear * c.kd),
            )
        }
        ContactKind::ThreeD => Motion::new(Vector3::zeros(), -(e_lin * c.kp + v.linear * c.kd)),
    }
}

/// The rotation vector θ u of a rotation matrix (`R = exp([θ u]×)`, θ ∈ [0, π]), accurate for
/// small angles: from the skew part `vee(R − Rᵀ)/2 = sin θ u` and `cos θ = (tr R − 1)/2`.
pub fn log3(r: &nalgebra::Matrix3<f64>) -> Vector3<f64> {
    let s = Vector3::new(
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    ) * 0.5;
    let c = 0.5 * (r.trace() - 1.0);
    if c < -0.9 {
        // Near π the skew part vanishes: the axis from the symmetric part.
        return Rotation3::from_matrix_unchecked(*r).scaled_axis();
    }
    let sn = s.norm();
    let theta = sn.atan2(c);
    if sn < 1e-300 {
        return s;
    }
    s * (theta / sn)
}

/// Solves with the current LᵀDL of H: `Y_r = H⁻¹ J_rᵀ` for the m rows, then
/// `K = J Y (+ μ I)` and its LDLᵀ. Fails, naming the contact, on a zero pivot.
pub(crate) fn schur_complement(
    model: &Model,
    data: &mut Data,
    contacts: &ContactSet,
) -> Result<(), DynamicsError> {
    let nv = model.nv();
    let m = contacts.dim();
    let mut y = core::mem::take(&mut data.contact.y);
    y[..m * nv].copy_from_slice(&data.contact.jac[..m * nv]);
    for r in 0..m {
        crate::ltdl_solve(model, data, &mut y[r * nv..(r + 1) * nv]);
    }
    let (jac, k) = (&data.contact.jac, &mut data.contact.k);
    for r in 0..m {
        for s in r..m {
            let jr = &jac[r * nv..(r + 1) * nv];
            let ys = &y[s * nv..(s + 1) * nv];
            let mut acc = 0.0;
            for (a, b) in jr.iter().zip(ys) {
                acc += a * b;
            }
            k[r * m + s] = acc;
            k[s * m + r] = acc;
        }
        k[r * m + r] += contacts.damping;
    }
    data.contact.y = y;
    let k = &mut data.contact.k[..m * m];
    // Undamped, a pivot below 1e-12 of the largest diagonal entry is a dependent row; damped
    // (K + μ I, positive definite), only a pivot that is not positive fails.
    let tol = if contacts.damping > 0.0 { 0.0 } else { 1e-12 };
    if let Err(r) = dense_ldlt(k, m, false, tol) {
        return Err(DynamicsError::SingularContacts {
            contacts: contacts.names(),
            contact: contacts.contacts[contacts.contact_of_row(r)].name.clone(),
        });
    }
    Ok(())
}

/// In-place LDLᵀ of a symmetric m × m row-major matrix (lower triangle: L below the diagonal,
/// D on it). A pivot `≤ relative_tol · max diagonal` (or NaN) fails with its row, or, when
/// `semidefinite`, is set to zero and its column of L skipped (then [`dense_ldlt_solve`] gives
/// the zero component there).
pub(crate) fn dense_ldlt(
    k: &mut [f64],
    m: usize,
    semidefinite: bool,
    relative_tol: f64,
) -> Result<(), usize> {
    let mut scale = 0.0f64;
    for r in 0..m {
        scale = scale.max(k[r * m + r].abs());
    }
    let tol = relative_tol * scale;
    for j in 0..m {
        let mut d = k[j * m + j];
        for t in 0..j {
            d -= k[j * m + t] * k[j * m + t] * k[t * m + t];
        }
        if d.is_nan() || d <= tol {
            if !semidefinite {
                return Err(j);
            }
            k[j * m + j] = 0.0;
            for i in j + 1..m {
                k[i * m + j] = 0.0;
            }
            continue;
        }
        k[j * m + j] = d;
        for i in j + 1..m {
            let mut l = k[i * m + j];
            for t in 0..j {
                l -= k[i * m + t] * k[j * m + t] * k[t * m + t];
            }
            k[i * m + j] = l / d;
        }
    }
    Ok(())
}

/// Solves `K x = b` in place with the factors of [`dense_ldlt`] (zero pivots give zero).
pub(crate) fn dense_ldlt_solve(k: &[f64], m: usize, x: &mut [f64]) {
    for i in 0..m {
        let mut acc = x[i];
        for t in 0..i {
            acc -= k[i * m + t] * x[t];
        }
        x[i] = acc;
    }
    for i in 0..m {
        let d = k[i * m + i];
        x[i] = if d == 0.0 { 0.0 } else { x[i] / d };
    }
    for i in (0..m).rev() {
        let mut acc = x[i];
        for t in i + 1..m {
            acc -= k[t * m + i] * x[t];
        }
        x[i] = acc;
    }
}

/// Constrained forward dynamics: q̈ (nv) and the contact forces λ (m) for `(q, q̇, τ)` under
/// `contacts` (see the module documentation for the equations, frames and the method).
/// Writes the contact buffers of `data` (λ also in [`Data::contact_forces`]) and overwrites its
/// RNEA, CRBA, LᵀDL and kinematics results. Fails when H or `J H⁻¹ Jᵀ` is singular.
pub fn contact_dynamics<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    contacts: &ContactSet,
) -> Result<(&'d [f64], &'d [f64]), DynamicsError> {
    data.check(model, "contact_dynamics");
    contacts.check(model, "contact_dynamics");
    let nv = model.nv();
    assert!(
        tau.len() == nv,
        "tau has length {}, the model has nv = {nv}",
        tau.len()
    );
    // q̈₀ = H⁻¹ (τ − c).
    crate::nonlinear_effects(model, data, q, qd, None);
    for ((x, t), c) in data.contact.x.iter_mut().zip(tau).zip(&data.tau) {
        *x = t - c;
    }
    crate::crba(model, data, q);
    crate::ltdl(model, data)?;
    let mut x = core::mem::take(&mut data.contact.x);
    crate::ltdl_solve(model, data, &mut x);
    data.contact.x = x;
    // J, a* − γ, K.
    super::frames::frame_kinematics(model, data, q, qd, None);
    contact_rows(model, data, contacts, true);
    schur_complement(model, data, contacts)?;
    // K λ = a* − γ − J q̈₀;  q̈ = q̈₀ + Y λ.
    let m = contacts.dim();
    let ws = &mut data.contact;
    for r in 0..m {
        let jr = &ws.jac[r * nv..(r + 1) * nv];
        let mut acc = ws.rhs[r];
        for (a, b) in jr.iter().zip(&ws.x) {
            acc -= a * b;
        }
        ws.lambda[r] = acc;
    }
    dense_ldlt_solve(&ws.k[..m * m], m, &mut ws.lambda[..m]);
    ws.out.copy_from_slice(&ws.x);
    for r in 0..m {
        let l = ws.lambda[r];
        for (o, y) in ws.out.iter_mut().zip(&ws.y[r * nv..(r + 1) * nv]) {
            *o += l * y;
        }
    }
    Ok((&data.contact.out, &data.contact.lambda[..m]))
}

/// Allocating convenience form of [`contact_dynamics`]: `(q̈, λ)`.
pub fn constrained_forward_dynamics(
    model: &Model,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    contacts: &ContactSet,
) -> Result<(Vec<f64>, Vec<f64>), DynamicsError> {
    let mut data = Data::new(model);
    contact_dynamics(model, &mut data, q, qd, tau, contacts).map(|(a, f)| (a.to_vec(), f.to_vec()))
}
