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
use super::crba::crba_with_sin_cos;
use super::frames::{attachment, body_world_pose, jacobian_columns, local_drift, ReferenceFrame};
use super::ltdl::{ltdl, ltdl_solve_scaled_lower, ltdl_solve_transposed};
use super::rnea::rnea_general;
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
    /// The velocity coordinates that move each contact, leaf first (its body's coordinate,
    /// then that coordinate's `Model::dof_ancestors`: the supporting joints, then a floating
    /// base's coordinates 5, …, 0), concatenated: contact i's are
    /// `chain[chain_offset[i]..chain_offset[i + 1]]`. Coordinate `chain[t]`'s ancestors are
    /// exactly `chain[t + 1..]`, the order of its packed row of L.
    chain: Vec<usize>,
    chain_offset: Vec<usize>,
    /// `shared[i · k + j]`: how many coordinates the chains of contacts i and j have in common
    /// (their common ancestors, a common suffix of both lists).
    shared: Vec<usize>,
    /// Where contact i's block of the compact Jacobian starts (`Σ` chain length × rows of
    /// the contacts before it), and the total at the end.
    block: Vec<usize>,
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
        let (mut chain, mut chain_offset) = (Vec::new(), Vec::with_capacity(contacts.len() + 1));
        let (mut block, mut size) = (Vec::with_capacity(contacts.len() + 1), 0);
        for c in &contacts {
            chain_offset.push(chain.len());
            block.push(size);
            let first = match c.body {
                Some(b) => Some(model.v_index(b)),
                None => model.base_nv().checked_sub(1),
            };
            if let Some(k) = first {
                let (a, b) = (
                    model.dof_ancestor_offset[k],
                    model.dof_ancestor_offset[k + 1],
                );
                chain.push(k);
                chain.extend_from_slice(&model.dof_ancestors[a..b]);
            }
            size += (chain.len() - chain_offset[chain_offset.len() - 1]) * c.kind.dim();
        }
        chain_offset.push(chain.len());
        block.push(size);
        let k = contacts.len();
        let mut shared = Vec::with_capacity(k * k);
        for i in 0..k {
            for j in 0..k {
                let a = &chain[chain_offset[i]..chain_offset[i + 1]];
                let b = &chain[chain_offset[j]..chain_offset[j + 1]];
                let common = a
                    .iter()
                    .rev()
                    .zip(b.iter().rev())
                    .take_while(|(x, y)| x == y)
                    .count();
                shared.push(common);
            }
        }
        ContactSet {
            model: model.identity.0,
            nv: model.nv(),
            contacts,
            rows,
            damping: 0.0,
            tolerance: 1e-8,
            chain,
            chain_offset,
            shared,
            block,
        }
    }

    /// The velocity coordinates that move contact `i`, leaf first (see the field `chain`).
    #[inline(always)]
    pub(crate) fn chain_of(&self, i: usize) -> &[usize] {
        &self.chain[self.chain_offset[i]..self.chain_offset[i + 1]]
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
    /// Sizes the contact buffers for `contacts` now (also those of
    /// [`contact_dynamics_derivatives`](super::contact_dynamics_derivatives::contact_dynamics_derivatives)),
    /// so that no later contact call allocates.
    pub fn reserve_contacts(&mut self, contacts: &ContactSet) {
        let nv = self.contact.out.len();
        self.contact.reserve(contacts.dim(), nv);
        // The forces of the derivatives: one per moving body, a floating base's first (its six
        // coordinates are the only ones without a body).
        let n = self.v.len();
        self.contact_derivatives
            .reserve(nv, n + usize::from(nv > n), contacts.dim());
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
/// linear part. Velocities (of `frame_kinematics`) and, with `Kp`, poses must be current.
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
    baumgarte_at(data, c, &v)
}

/// [`baumgarte`] for the contact frame's LOCAL velocity `v` (its world pose from
/// `data.body_pose` or the base pose, current when `Kp ≠ 0`).
fn baumgarte_at(data: &Data, c: &Contact, v: &Motion) -> Motion {
    if c.kp == 0.0 && c.kd == 0.0 {
        return Motion::ZERO;
    }
    let (e_rot, e_lin) = if c.kp == 0.0 {
        (Vector3::zeros(), Vector3::zeros())
    } else {
        let pose = body_world_pose(data, c.body).compose(&c.placement.to_pose());
        let e_lin = pose
            .rotation
            .tr_mul(&(pose.translation - c.reference.translation));
        let e_rot = match c.kind {
            ContactKind::SixD => log3(&c.reference.rotation.tr_mul(&pose.rotation)),
            ContactKind::ThreeD => Vector3::zeros(),
        };
        (e_rot, e_lin)
    };
    match c.kind {
        ContactKind::SixD => Motion::new(
            -(e_rot * c.kp + v.angular * c.kd),
            -(e_lin * c.kp + v.linear * c.kd),
        ),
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

/// Writes the compact LOCAL contact Jacobian into `data.contact.y`: for contact i, at
/// `contacts.block[i]`, one row per coordinate `t` of its chain (leaf first) holding that
/// coordinate's column of the contact's rows (6D: `[angular; linear]`, 3D: linear), the columns
/// of [`jacobian`](super::frames::jacobian) in `Local`. The world poses of the supporting
/// bodies are composed from `data.x_up` (as forward kinematics does, on the chains only, into
/// `data.body_pose`); with `qj` (the joint coordinates) the chains' `X_up` are first made from
/// `data.sin_cos` (and stored). `data.base_pose` must be current.
pub(crate) fn compact_jacobian(
    model: &Model,
    data: &mut Data,
    contacts: &ContactSet,
    qj: Option<&[f64]>,
) {
    let (floating, nb) = (model.is_floating(), model.base_nv());
    let mut g = core::mem::take(&mut data.contact.y);
    for (ci, c) in contacts.contacts.iter().enumerate() {
        let chain = contacts.chain_of(ci);
        for &k in chain[..chain.len() - nb.min(chain.len())].iter().rev() {
            let i = k - nb;
            if let Some(qj) = qj {
                let body = &model.bodies[i];
                let (s, co) = data.sin_cos[i];
                data.x_up[i] = body.joint.transform_sin_cos(qj[i], s, co, &body.placement);
            }
            let local = data.x_up[i].to_pose();
            data.body_pose[i] = match model.parent(i) {
                Some(p) => data.body_pose[p].compose(&local),
                None if floating => data.base_pose.compose(&local),
                None => local,
            };
        }
        let dim = c.kind.dim();
        let block = &mut g[contacts.block[ci]..contacts.block[ci + 1]];
        let len = chain.len();
        let mut t = 0;
        // Joint columns come leaf first (chain order); base column k sits at len − 1 − k.
        jacobian_columns(
            model,
            data,
            c.body,
            &c.placement,
            ReferenceFrame::Local,
            |col, m| {
                let at = if col < nb {
                    len - 1 - col
                } else {
                    t += 1;
                    t - 1
                };
                let row = &mut block[at * dim..(at + 1) * dim];
                if dim == 3 {
                    row.copy_from_slice(m.linear.as_slice());
                } else {
                    row[..3].copy_from_slice(m.angular.as_slice());
                    row[3..].copy_from_slice(m.linear.as_slice());
                }
            },
        );
    }
    data.contact.y = g;
}

/// `a* − γ` of every contact into `data.contact.rhs` (m), with the drift γ (the contact frame's
/// LOCAL spatial acceleration at q̈ = 0 without gravity, 6D; its classical linear acceleration,
/// 3D) from the velocities `data.v` and `data.x_up` of an RNEA pass, accumulated down the
/// contact's chain only: `a_j = X_up,j a_λ(j) + v_j × S_j q̇_j` from `a = 0` at the root.
fn contact_rhs(model: &Model, data: &mut Data, contacts: &ContactSet, qd: &[f64]) {
    let nb = model.base_nv();
    let base_v = if model.is_floating() {
        data.base_v
    } else {
        Motion::ZERO
    };
    let mut rhs = core::mem::take(&mut data.contact.rhs);
    for (ci, c) in contacts.contacts.iter().enumerate() {
        let chain = contacts.chain_of(ci);
        let bodies = &chain[..chain.len() - nb.min(chain.len())];
        let mut a = Motion::ZERO;
        for &k in bodies.iter().rev() {
            let i = k - nb;
            a = data.x_up[i].apply_motion(&a)
                + model.bodies[i].joint.cross_motion(&data.v[i], qd[k]);
        }
        let v_body = c.body.map_or(base_v, |b| data.v[b]);
        let (v, a) = (
            c.placement.apply_motion(&v_body),
            c.placement.apply_motion(&a),
        );
        let desired = baumgarte_at(data, c, &v);
        let rows = &mut rhs[contacts.rows[ci]..contacts.rows[ci + 1]];
        match c.kind {
            ContactKind::SixD => {
                let d = desired - a;
                rows[..3].copy_from_slice(d.angular.as_slice());
                rows[3..].copy_from_slice(d.linear.as_slice());
            }
            ContactKind::ThreeD => {
                let classical = a.linear + v.angular.cross(&v.linear);
                rows.copy_from_slice((desired.linear - classical).as_slice());
            }
        }
    }
    data.contact.rhs = rhs;
}

/// `data.contact.inv_d = 1 / D` of the current LᵀDL.
pub(crate) fn fill_inv_d(data: &mut Data) {
    for (x, d) in data.contact.inv_d.iter_mut().zip(&data.ltdl_d) {
        *x = 1.0 / d;
    }
}

/// With the current LᵀDL of H, `D⁻¹` in `data.contact.inv_d` ([`fill_inv_d`]) and the compact
/// Jacobian in `data.contact.y`: each contact's block turned in place into `G = L⁻ᵀ Jᵀ` (the
/// transposed solve restricted to its chain: the columns of `Jᵀ` vanish off the chain, and
/// `L⁻ᵀ` keeps them there); `K = J H⁻¹ Jᵀ = Gᵀ D⁻¹ G` (+ μ I), whose block (i, j) sums over the
/// coordinates the chains of contacts i and j share; and the LDLᵀ of K. Fails, naming the
/// contact, on a zero pivot.
pub(crate) fn schur_complement(
    model: &Model,
    data: &mut Data,
    contacts: &ContactSet,
) -> Result<(), DynamicsError> {
    let (anc_off, l) = (&model.dof_ancestor_offset, &data.ltdl_l);
    let ws = &mut data.contact;
    let g = &mut ws.y;
    for (ci, c) in contacts.contacts.iter().enumerate() {
        let chain = contacts.chain_of(ci);
        let block = &mut g[contacts.block[ci]..contacts.block[ci + 1]];
        match c.kind {
            ContactKind::SixD => transposed_solve::<6>(chain, l, anc_off, block),
            ContactKind::ThreeD => transposed_solve::<3>(chain, l, anc_off, block),
        }
    }
    // Block (a, b) of K, b ≥ a: `G_aᵀ D⁻¹ G_b`, summed over the coordinates the two chains
    // share (the rows of G vanish off their chain).
    let m = contacts.dim();
    let nc = contacts.contacts.len();
    for a in 0..nc {
        for b in a..nc {
            let sh = contacts.shared[a * nc + b];
            let (chain_a, chain_b) = (contacts.chain_of(a), contacts.chain_of(b));
            let blk = Pair {
                chain: &chain_a[chain_a.len() - sh..],
                ga: &g[contacts.block[a]..contacts.block[a + 1]],
                gb: &g[contacts.block[b]..contacts.block[b + 1]],
                ta: chain_a.len() - sh,
                tb: chain_b.len() - sh,
                inv_d: &ws.inv_d,
            };
            let (ra, rb) = (contacts.rows[a], contacts.rows[b]);
            let k = &mut ws.k;
            let diag = a == b;
            use ContactKind::{SixD, ThreeD};
            match (contacts.contacts[a].kind, contacts.contacts[b].kind) {
                (SixD, SixD) => blk.write::<6, 6>(k, m, ra, rb, diag),
                (SixD, ThreeD) => blk.write::<6, 3>(k, m, ra, rb, diag),
                (ThreeD, SixD) => blk.write::<3, 6>(k, m, ra, rb, diag),
                (ThreeD, ThreeD) => blk.write::<3, 3>(k, m, ra, rb, diag),
            }
        }
    }
    for r in 0..m {
        ws.k[r * m + r] += contacts.damping;
    }
    let k = &mut ws.k[..m * m];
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

/// `z ← z + G λ` (`L⁻ᵀ Jᵀ λ`), scattered over the contacts' chains.
pub(crate) fn add_impulse(contacts: &ContactSet, ws: &mut ContactWorkspaceRef<'_>, z: &mut [f64]) {
    for (ci, c) in contacts.contacts.iter().enumerate() {
        let dim = c.kind.dim();
        let chain = contacts.chain_of(ci);
        let block = &ws.g[contacts.block[ci]..contacts.block[ci + 1]];
        let lam = &ws.lambda[contacts.rows[ci]..contacts.rows[ci + 1]];
        for (t, &k) in chain.iter().enumerate() {
            let mut acc = 0.0;
            for (l, x) in lam.iter().zip(&block[t * dim..(t + 1) * dim]) {
                acc += x * l;
            }
            z[k] += acc;
        }
    }
}

/// `Lᵀ w = j` for the D rows of one contact at once, in place on its compact block (one row
/// of D values per chain coordinate, leaf first): coordinate `chain[t]`'s packed row of L runs
/// over `chain[t + 1..]`.
#[inline(always)]
#[allow(clippy::needless_range_loop)] // constant-length index loops: unrolled, vectorised
fn transposed_solve<const D: usize>(
    chain: &[usize],
    l: &[f64],
    anc_off: &[usize],
    block: &mut [f64],
) {
    let (rows, _) = block.as_chunks_mut::<D>();
    for (t, &k) in chain.iter().enumerate() {
        let row = &l[anc_off[k]..anc_off[k + 1]];
        let (head, rest) = rows.split_at_mut(t + 1);
        let xt = head[t];
        for (lu, dst) in row.iter().zip(rest.iter_mut()) {
            for r in 0..D {
                dst[r] -= lu * xt[r];
            }
        }
    }
}

/// The inputs of one block `G_aᵀ D⁻¹ G_b` of K (see [`schur_complement`]).
struct Pair<'a> {
    /// The shared coordinates (the common end of both chains).
    chain: &'a [usize],
    /// The contacts' compact `G = L⁻ᵀ Jᵀ`; the shared coordinates from rows `ta`, `tb` on.
    ga: &'a [f64],
    gb: &'a [f64],
    ta: usize,
    tb: usize,
    inv_d: &'a [f64],
}

impl Pair<'_> {
    /// Writes the block (rows `ra..ra + DA`, columns `rb..rb + DB`) and its transpose into the
    /// m × m `k`; on the diagonal (`diag`) the upper triangle mirrored.
    #[inline(always)]
    #[allow(clippy::needless_range_loop)] // constant-length index loops: unrolled, vectorised
    fn write<const DA: usize, const DB: usize>(
        &self,
        k: &mut [f64],
        m: usize,
        ra: usize,
        rb: usize,
        diag: bool,
    ) {
        let (ga, _) = self.ga.as_chunks::<DA>();
        let (gb, _) = self.gb.as_chunks::<DB>();
        let sh = self.chain.len();
        let mut acc = [[0.0; DB]; DA];
        for ((x, y), &c) in ga[self.ta..self.ta + sh]
            .iter()
            .zip(&gb[self.tb..self.tb + sh])
            .zip(self.chain)
        {
            let d = self.inv_d[c];
            let mut yd = [0.0; DB];
            for s in 0..DB {
                yd[s] = y[s] * d;
            }
            for r in 0..DA {
                for s in 0..DB {
                    acc[r][s] += x[r] * yd[s];
                }
            }
        }
        for r in 0..DA {
            let s0 = if diag { r } else { 0 };
            for s in s0..DB {
                let (i, j) = (ra + r, rb + s);
                k[i * m + j] = acc[r][s];
                k[j * m + i] = acc[r][s];
            }
        }
    }
}

/// `out ← J v` (m) from the compact Jacobian in `g` (before [`schur_complement`] turns it).
pub(crate) fn jacobian_times(contacts: &ContactSet, g: &[f64], v: &[f64], out: &mut [f64]) {
    for (ci, c) in contacts.contacts.iter().enumerate() {
        let dim = c.kind.dim();
        let block = &g[contacts.block[ci]..contacts.block[ci + 1]];
        let rows = &mut out[contacts.rows[ci]..contacts.rows[ci + 1]];
        rows.fill(0.0);
        for (t, &k) in contacts.chain_of(ci).iter().enumerate() {
            for (o, x) in rows.iter_mut().zip(&block[t * dim..(t + 1) * dim]) {
                *o += x * v[k];
            }
        }
    }
}

/// The parts of the contact workspace [`add_impulse`] uses.
pub(crate) struct ContactWorkspaceRef<'w> {
    pub(crate) g: &'w [f64],
    pub(crate) lambda: &'w mut [f64],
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
    let k = &mut k[..m * m];
    for j in 0..m {
        let mut d = k[j * m + j];
        for (t, x) in k[j * m..j * m + j].iter().enumerate() {
            d -= x * x * k[t * m + t];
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
            let (upper, lower) = k.split_at_mut(i * m);
            let (row_j, row_i) = (&upper[j * m..j * m + j], &mut lower[..j + 1]);
            let mut l = row_i[j];
            for (t, (a, b)) in row_i[..j].iter().zip(row_j).enumerate() {
                l -= a * b * upper[t * m + t];
            }
            row_i[j] = l / d;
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
/// RNEA, CRBA and LᵀDL results (and the world poses of the bodies that support a contact).
/// Fails when H or `J H⁻¹ Jᵀ` is singular.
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
    let m = contacts.dim();
    data.contact.reserve(m, nv);
    data.contact.last_m = m;
    // c(q, q̇) by the RNEA (also X_up and the body velocities for J and γ); w = L⁻ᵀ (τ − c).
    rnea_general(model, data, q, Some(qd), None, None, true);
    let mut w = core::mem::take(&mut data.contact.x);
    for ((x, t), c) in w.iter_mut().zip(tau).zip(&data.tau) {
        *x = t - c;
    }
    crba_with_sin_cos(model, data, &q[model.base_nq()..]);
    if let Err(e) = ltdl(model, data) {
        data.contact.x = w;
        return Err(e);
    }
    // q̈₀ = H⁻¹ (τ − c) into `out`.
    fill_inv_d(data);
    let mut out = core::mem::take(&mut data.contact.out);
    let inv_d = core::mem::take(&mut data.contact.inv_d);
    ltdl_solve_transposed(model, data, &mut w);
    out.copy_from_slice(&w);
    ltdl_solve_scaled_lower(model, data, &inv_d, &mut out);
    data.contact.inv_d = inv_d;
    // J (compact, on the supporting chains), a* − γ − J q̈₀, G = L⁻ᵀ Jᵀ, K = Gᵀ D⁻¹ G.
    compact_jacobian(model, data, contacts, None);
    contact_rhs(model, data, contacts, qd);
    {
        let ws = &mut data.contact;
        jacobian_times(contacts, &ws.y, &out, &mut ws.lambda[..m]);
        for (l, r) in ws.lambda[..m].iter_mut().zip(&ws.rhs[..m]) {
            *l = r - *l;
        }
    }
    if let Err(e) = schur_complement(model, data, contacts) {
        data.contact.x = w;
        data.contact.out = out;
        return Err(e);
    }
    // K λ = a* − γ − J q̈₀;  q̈ = q̈₀ + L⁻¹ D⁻¹ G λ.
    let ws = &mut data.contact;
    dense_ldlt_solve(&ws.k[..m * m], m, &mut ws.lambda[..m]);
    w.fill(0.0);
    let mut view = ContactWorkspaceRef {
        g: &ws.y,
        lambda: &mut ws.lambda[..m],
    };
    add_impulse(contacts, &mut view, &mut w);
    let inv_d = core::mem::take(&mut data.contact.inv_d);
    ltdl_solve_scaled_lower(model, data, &inv_d, &mut w);
    for (o, x) in out.iter_mut().zip(&w) {
        *o += x;
    }
    data.contact.inv_d = inv_d;
    data.contact.x = w;
    data.contact.out = out;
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
