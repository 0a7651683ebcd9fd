//! Ground contact wrenches of the two soles and the joint torques with both feet loaded.
//!
//! # The model
//!
//! The robot is computed on a model **welded at one sole** (`hoap3-right`, root `R_FOOT`, or
//! `hoap3-left`); the other sole is a frame welded to its foot. A fixed-base model is right
//! only while its root sole is really at rest on the ground: in single support the model welded
//! at the support sole (the paper's method), in double support either (both soles are at
//! rest). [`distribute`] refuses a row whose root sole is off the ground;
//! [`distribute_trajectory`] picks the model per row. Let `W` be the support wrench the
//! root must transmit for the motion `(q, q̇, q̈)` with no other external force
//! ([`support_wrench`]: root coordinates, moment about the root origin, `[n; f]`). It is the
//! **total** ground wrench the motion needs: exact, from the motion alone (Newton–Euler of the
//! whole robot: `f = m (c̈ − g)`, `n = L̇_o + c × m(c̈ − g)… `; nothing here is a choice).
//!
//! Each sole `s` carries a wrench `w_s = [n_s; f_s]` in its own sole frame, about the sole-frame
//! origin (the centre of the sole's contact rectangle, on the sole surface). With `X_o` the pose
//! of the other sole in root coordinates, the two balance the total exactly:
//!
//! ```text
//! w_root + X_oᵀ w_other = W          (6 equations; X_oᵀ maps a wrench in the other sole's frame
//!                                      to root coordinates about the root origin)
//! ```
//!
//! - **Single support** (one sole on the ground, the root): it carries `W`, the other nothing.
//!   Nothing is chosen; the row is still checked against the constraints below.
//! - **Double support**: twelve unknowns, six equations. The split is a **choice**, made as a
//!   balance controller would: the quadratic program
//!
//! ```text
//! minimise   Σ_s γ_s w_sᵀ M w_s,   M = diag(1/ℓ², 1/ℓ², 1/ℓ², 1, 1, 1)  (N⁻², moments over ℓ)
//! subject to w_root = W − X_oᵀ w_other                  (balance: eliminated, so exact)
//!            f_z ≥ 0                                     (unilateral, each sole frame)
//!            |f_x| ≤ μ' f_z,  |f_y| ≤ μ' f_z             (4-sided friction pyramid)
//!            |c_x| ≤ a, |c_y| ≤ b,  c = (−n_y, n_x)/f_z   (centre of pressure in the sole)
//! ```
//!
//!   with `a × b` = 45.5 × 35.5 mm ([`SOLE_HALF_EXTENTS`]). The CoP rows are linear:
//!   `|n_y| ≤ a f_z`, `|n_x| ≤ b f_z`. The variables are the other sole's six components only
//!   (the root sole's follow from the balance), so the sum equals `W` to rounding whatever the
//!   solver's tolerance. The weights ([`ContactParams::moment_length`] `ℓ` = 0.02 m): one N·m of
//!   sole moment costs as much as 50 N of force, so the solution keeps each sole's moments small
//!   and each CoP near its sole's centre, and splits the normal force between the feet by the
//!   lever rule of the global CoP (the ZMP) between the two sole centres, as long as that is
//!   admissible. The sole weights `γ_s` are 1 in [`distribute`]; [`distribute_trajectory`]
//!   uses [`load_transfer_weights`], which grow as `1/share` for the sole about to lift off
//!   (share falling to 0 along a smoothstep through the double support) and for the sole that
//!   has just touched down (share rising from 0), so the load moves continuously from one foot
//!   to the other. The solver is [`clarabel`] (interior point, pure Rust).
//! - The **inner** pyramid `μ' = μ/√2` lies inside the Coulomb cone `‖f_t‖ ≤ μ f_z` (a solution
//!   satisfies the real cone); the **outer** one `μ' = μ` contains it (admits up to √2 μ along a
//!   diagonal). Default: inner, μ = 0.7.
//!
//! The **joint torques with both feet loaded** are the root model's RNEA with the other sole's
//! wrench applied as an external force on the other foot's body ([`contact_torques`]):
//! `τ = ID(q, q̇, q̈, f_ext)`, `f_ext,b = X_bᵀ w_other` (`X_b` = the sole frame's placement on
//! its body `b`). The root sole's wrench is then what the root transmits. In single support this
//! is the paper's method (the re-rooted model alone). In double support the torques are the
//! same on either model (each with the other sole's wrench as external force): the test
//! `tests/contacts.rs` checks this to 1e-9.
//!
//! # Why in `hoap3`, not in the engine
//!
//! The distribution needs a QP solver that allocates (`clarabel`), a contact model of two flat
//! rectangular soles with their dimensions, and a gait phase per row: none of that fits the
//! engine's no-std, allocation-free, model-agnostic algorithms. The engine provides what is exact
//! (`rnea` with `f_ext`, the support wrench, the ZMP); this module adds the choice.
use crate::walk::SOLE_HALF_EXTENTS;
use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus,
};
use nalgebra::{Matrix6, Vector3, Vector6};
use spatial::algorithms::zmp::support_wrench;
use spatial::{
    forward_kinematics, frame_kinematics, jacobian, pose_of, rnea, Data, Force, Location, Model,
    Pose, ReferenceFrame, Transform,
};
use std::fmt;

/// Which soles are on the ground.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Contacts {
    /// Only the right sole (`R_FOOT`).
    Right,
    /// Only the left sole (`L_FOOT`).
    Left,
    /// Both soles (double support): the split is the QP's.
    Both,
}

/// The linearisation of the Coulomb cone `‖f_t‖ ≤ μ f_z` by a 4-sided pyramid.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Pyramid {
    /// `|f_x|, |f_y| ≤ μ/√2 f_z`: inscribed in the cone (conservative).
    Inner,
    /// `|f_x|, |f_y| ≤ μ f_z`: circumscribing the cone.
    Outer,
}

/// The contact constraints, in the order they are checked and reported.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Constraint {
    /// `f_z ≥ 0` in a sole frame.
    Unilateral,
    /// The friction pyramid.
    Friction,
    /// The centre of pressure inside the sole rectangle.
    CentreOfPressure,
}

impl Constraint {
    /// A short name (`unilateral`, `friction`, `cop`).
    pub fn name(self) -> &'static str {
        match self {
            Constraint::Unilateral => "unilateral",
            Constraint::Friction => "friction",
            Constraint::CentreOfPressure => "cop",
        }
    }
}

/// What to do with a row that has no admissible distribution.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OnInfeasible {
    /// Return [`ContactError::Infeasible`].
    Error,
    /// Drop the violated constraint family, solve, and flag it in [`Distribution::relaxed`].
    Relax,
}

/// Parameters of the distribution (SI units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactParams {
    /// Friction coefficient μ: 0.7.
    pub friction: f64,
    /// Pyramid: [`Pyramid::Inner`].
    pub pyramid: Pyramid,
    /// Half-extents `[a, b]` of each sole's contact rectangle (m): [`SOLE_HALF_EXTENTS`].
    pub sole_half_extents: [f64; 2],
    /// `ℓ` (m) of the weight `M = diag(1/ℓ² ×3, 1 ×3)`: 0.02.
    pub moment_length: f64,
    /// [`OnInfeasible::Error`].
    pub on_infeasible: OnInfeasible,
}

impl Default for ContactParams {
    fn default() -> Self {
        ContactParams {
            friction: 0.7,
            pyramid: Pyramid::Inner,
            sole_half_extents: SOLE_HALF_EXTENTS,
            moment_length: 0.02,
            on_infeasible: OnInfeasible::Error,
        }
    }
}

/// Why a distribution failed.
#[derive(Clone, Debug, PartialEq)]
pub enum ContactError {
    /// The model is not welded at a sole with the other sole as a frame.
    Model(String),
    /// A parameter is out of range.
    InvalidParameter(String),
    /// No wrenches satisfy the constraints (the first family whose removal makes the row
    /// feasible, in the order of [`Constraint`]).
    Infeasible {
        /// The violated constraint.
        constraint: Constraint,
    },
    /// The QP solver stopped without a solution (its status).
    Solver(String),
}

impl fmt::Display for ContactError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ContactError::Model(s) => write!(f, "contact model: {s}"),
            ContactError::InvalidParameter(s) => write!(f, "contact parameter: {s}"),
            ContactError::Infeasible { constraint } => write!(
                f,
                "no admissible contact wrenches: the {} constraint cannot be met",
                constraint.name()
            ),
            ContactError::Solver(s) => write!(f, "contact QP solver: {s}"),
        }
    }
}

impl std::error::Error for ContactError {}

/// The two soles' wrenches of one row.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Distribution {
    /// `[right, left]` sole wrenches `[n; f]`, each in its own sole frame about its origin
    /// (N·m, N).
    pub wrenches: [Force; 2],
    /// The total support wrench `W` of the root model (root coordinates, about the root origin).
    pub total: Force,
    /// The constraint family dropped to solve this row ([`OnInfeasible::Relax`]), if any.
    pub relaxed: Option<Constraint>,
}

impl Distribution {
    /// The normal force `f_z` of sole `s` (0 right, 1 left) (N).
    pub fn normal_force(&self, s: usize) -> f64 {
        self.wrenches[s].linear.z
    }

    /// The centre of pressure of sole `s` in its sole frame, `(−n_y, n_x) / f_z` (m); `None`
    /// when the sole carries no normal force.
    pub fn centre_of_pressure(&self, s: usize) -> Option<[f64; 2]> {
        let w = &self.wrenches[s];
        (w.linear.z > 0.0).then(|| [-w.angular.y / w.linear.z, w.angular.x / w.linear.z])
    }
}

/// The soles of a model welded at one of them.
#[derive(Clone, Debug, PartialEq)]
pub struct Soles {
    /// 0 if the root is `R_FOOT`, 1 if it is `L_FOOT`.
    pub root: usize,
    /// The other sole's frame index.
    pub other_frame: usize,
    /// The body the other sole is welded to.
    pub other_body: usize,
}

impl Soles {
    /// Finds the soles of `model` (`hoap3-right` or `hoap3-left`).
    pub fn of(model: &Model) -> Result<Soles, ContactError> {
        let root = match model.root_name() {
            "R_FOOT" => 0,
            "L_FOOT" => 1,
            r => {
                return Err(ContactError::Model(format!(
                    "the model's root is `{r}`, not a sole (R_FOOT or L_FOOT): use hoap3-right \
                     or hoap3-left"
                )))
            }
        };
        let other = ["L_FOOT", "R_FOOT"][root];
        let other_frame = model
            .frame_index(other)
            .ok_or_else(|| ContactError::Model(format!("no frame `{other}`")))?;
        let other_body = model.frames()[other_frame]
            .body
            .ok_or_else(|| ContactError::Model(format!("`{other}` is welded to the root")))?;
        Ok(Soles {
            root,
            other_frame,
            other_body,
        })
    }
}

/// `[n; f]` as a 6-vector.
fn vec6(w: &Force) -> Vector6<f64> {
    Vector6::new(
        w.angular.x,
        w.angular.y,
        w.angular.z,
        w.linear.x,
        w.linear.y,
        w.linear.z,
    )
}

fn force6(v: &Vector6<f64>) -> Force {
    Force::new(
        Vector3::new(v[0], v[1], v[2]),
        Vector3::new(v[3], v[4], v[5]),
    )
}

/// The 6×6 matrix of `Xᵀ` on force vectors: a wrench in the frame of `x` to the reference.
fn transpose_force_matrix(x: &Transform) -> Matrix6<f64> {
    let mut m = Matrix6::zeros();
    for j in 0..6 {
        let mut e = Vector6::zeros();
        e[j] = 1.0;
        m.set_column(j, &vec6(&x.transpose_apply_force(&force6(&e))));
    }
    m
}

/// The rows `G` of the constraints `G w ≤ 0` on one sole wrench `w = [n; f]` (sole frame), with
/// the family of each row: 1 unilateral, 4 friction, 4 CoP.
fn constraint_rows(p: &ContactParams) -> [([f64; 6], Constraint); 9] {
    let mu = match p.pyramid {
        Pyramid::Inner => p.friction / std::f64::consts::SQRT_2,
        Pyramid::Outer => p.friction,
    };
    let [a, b] = p.sole_half_extents;
    use Constraint::*;
    [
        ([0.0, 0.0, 0.0, 0.0, 0.0, -1.0], Unilateral),
        ([0.0, 0.0, 0.0, 1.0, 0.0, -mu], Friction),
        ([0.0, 0.0, 0.0, -1.0, 0.0, -mu], Friction),
        ([0.0, 0.0, 0.0, 0.0, 1.0, -mu], Friction),
        ([0.0, 0.0, 0.0, 0.0, -1.0, -mu], Friction),
        // c_x = −n_y / f_z ∈ [−a, a]
        ([0.0, 1.0, 0.0, 0.0, 0.0, -a], CentreOfPressure),
        ([0.0, -1.0, 0.0, 0.0, 0.0, -a], CentreOfPressure),
        // c_y = n_x / f_z ∈ [−b, b]
        ([1.0, 0.0, 0.0, 0.0, 0.0, -b], CentreOfPressure),
        ([-1.0, 0.0, 0.0, 0.0, 0.0, -b], CentreOfPressure),
    ]
}

/// The first constraint family that the single-sole wrench `w` violates by more than `tol`
/// times its scale `|W|`.
fn violated(w: &Force, p: &ContactParams, tol: f64) -> Option<Constraint> {
    let v = vec6(w);
    let scale = tol * (1.0 + v.norm());
    constraint_rows(p)
        .iter()
        .find(|(g, _)| Vector6::from_row_slice(g).dot(&v) > scale)
        .map(|&(_, c)| c)
}

fn check_params(p: &ContactParams) -> Result<(), ContactError> {
    let pos = |v: f64| v.is_finite() && v > 0.0;
    if !(p.friction.is_finite() && p.friction >= 0.0) {
        return Err(ContactError::InvalidParameter(format!(
            "friction must be finite and >= 0 (got {})",
            p.friction
        )));
    }
    if !(pos(p.sole_half_extents[0]) && pos(p.sole_half_extents[1])) {
        return Err(ContactError::InvalidParameter(
            "sole half-extents must be finite and > 0".into(),
        ));
    }
    if !pos(p.moment_length) {
        return Err(ContactError::InvalidParameter(
            "moment_length must be finite and > 0".into(),
        ));
    }
    Ok(())
}

/// Relative tolerance of the single-support admissibility check and of the QP's solution.
const TOLERANCE: f64 = 1e-9;

/// The contact wrenches of one row: the total support wrench of `model` (welded at a sole, see
/// [`Soles::of`]) for `(q, q̇, q̈)`, given to the sole(s) in `contacts`; in double support split
/// by the QP of the module overview with equal sole weights. `data` is `model`'s workspace (its
/// kinematics are left at `q`). Allocates (the QP); not for the engine's allocation-free paths.
pub fn distribute(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    contacts: Contacts,
    params: &ContactParams,
) -> Result<Distribution, ContactError> {
    distribute_weighted(model, data, q, qd, qdd, contacts, [1.0, 1.0], params)
}

/// [`distribute`] with the sole weights `γ = [right, left]` of the QP's cost
/// `Σ_s γ_s w_sᵀ M w_s` (> 0; only their ratio matters): a large `γ_s` unloads sole `s`.
/// [`load_transfer_weights`] gives the weights that unload a sole smoothly before it lifts off
/// and load it smoothly after it touches down.
#[allow(clippy::too_many_arguments)]
pub fn distribute_weighted(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    contacts: Contacts,
    weights: [f64; 2],
    params: &ContactParams,
) -> Result<Distribution, ContactError> {
    if !weights.iter().all(|w| w.is_finite() && *w > 0.0) {
        return Err(ContactError::InvalidParameter(format!(
            "sole weights must be finite and > 0 (got {weights:?})"
        )));
    }
    check_params(params)?;
    let soles = Soles::of(model)?;
    let total = support_wrench(model, data, q, qd, qdd);
    forward_kinematics(model, data, q);
    // Root ← other sole, on wrenches.
    let x_other = pose_of(model, data, Location::Frame(soles.other_frame)).to_transform();
    let a = transpose_force_matrix(&x_other);
    let b = vec6(&total);
    let (r, o) = (soles.root, 1 - soles.root);
    let gamma = [weights[r], weights[o]];
    let loaded = match contacts {
        Contacts::Right => Some(0),
        Contacts::Left => Some(1),
        Contacts::Both => None,
    };
    if loaded == Some(o) {
        return Err(ContactError::Model(format!(
            "the model is welded at {}, which is off the ground in this row: a fixed sole must be \
             a sole in contact (use the model welded at the support sole)",
            ["R_FOOT", "L_FOOT"][r]
        )));
    }
    let (wrenches, relaxed) = split(&a, &b, r, loaded, gamma, params)?;
    Ok(Distribution {
        wrenches,
        total,
        relaxed,
    })
}

/// The sole wrenches `[right, left]` (sole frames) of a total wrench `b` given in the frame of
/// sole `r` (moment about its origin), with `A = X_oᵀ` taking the other sole's wrench to that
/// frame: all of `b` on sole `r` in single support (`loaded = Some(r)`, checked against the
/// constraints), the QP of the module overview (weights `gamma = [γ_r, γ_o]`) in double support
/// (`loaded = None`). Returns the wrenches and the relaxed family.
fn split(
    a: &Matrix6<f64>,
    b: &Vector6<f64>,
    r: usize,
    loaded: Option<usize>,
    gamma: [f64; 2],
    params: &ContactParams,
) -> Result<([Force; 2], Option<Constraint>), ContactError> {
    let (a, b) = (*a, *b);
    let o = 1 - r;
    let total = force6(&b);
    let mut wrenches = [Force::ZERO; 2];
    let mut relaxed = None;
    match loaded {
        Some(s) => {
            wrenches[r] = total;
            if let Some(c) = violated(&wrenches[s], params, TOLERANCE) {
                match params.on_infeasible {
                    OnInfeasible::Error => return Err(ContactError::Infeasible { constraint: c }),
                    OnInfeasible::Relax => relaxed = Some(c),
                }
            }
        }
        None => {
            let x = match solve_qp(&a, &b, gamma, params, None) {
                Ok(x) => x,
                Err(QpFailure::Infeasible) => {
                    // Which family: the first whose removal makes the row feasible.
                    let c = [
                        Constraint::Unilateral,
                        Constraint::Friction,
                        Constraint::CentreOfPressure,
                    ]
                    .into_iter()
                    .find(|&c| solve_qp(&a, &b, gamma, params, Some(c)).is_ok())
                    .unwrap_or(Constraint::Unilateral);
                    match params.on_infeasible {
                        OnInfeasible::Error => {
                            return Err(ContactError::Infeasible { constraint: c })
                        }
                        OnInfeasible::Relax => {
                            relaxed = Some(c);
                            solve_qp(&a, &b, gamma, params, Some(c))
                                .map_err(|e| ContactError::Solver(e.to_string()))?
                        }
                    }
                }
                Err(e) => return Err(ContactError::Solver(e.to_string())),
            };
            wrenches[o] = force6(&x);
            wrenches[r] = force6(&(b - a * x));
        }
    }
    Ok((wrenches, relaxed))
}

enum QpFailure {
    Infeasible,
    Other(String),
}

impl fmt::Display for QpFailure {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            QpFailure::Infeasible => write!(f, "infeasible"),
            QpFailure::Other(s) => write!(f, "{s}"),
        }
    }
}

/// The QP in the other sole's wrench `x` (6), with `w_root = b − A x`, dropping the constraint
/// family `drop` if given.
fn solve_qp(
    a: &Matrix6<f64>,
    b: &Vector6<f64>,
    [g_root, g_other]: [f64; 2],
    params: &ContactParams,
    drop: Option<Constraint>,
) -> Result<Vector6<f64>, QpFailure> {
    let l2 = 1.0 / (params.moment_length * params.moment_length);
    let m = Matrix6::from_diagonal(&Vector6::new(l2, l2, l2, 1.0, 1.0, 1.0));
    // Cost γ_r (b − A x)ᵀ M (b − A x) + γ_o xᵀ M x = xᵀ (γ_r AᵀMA + γ_o M) x − 2 γ_r bᵀMA x +
    // const; clarabel minimises ½ xᵀ P x + cᵀ x: P = 2 (γ_r AᵀMA + γ_o M), c = −2 γ_r AᵀM b.
    // Scaled by 1/((γ_r + γ_o)(1 + |b|²)) so the objective is of order one.
    let s = 1.0 / ((g_root + g_other) * (1.0 + b.norm_squared()));
    let p_dense = (a.transpose() * m * a * g_root + m * g_other) * (2.0 * s);
    let c = -(a.transpose() * m * b) * (2.0 * g_root * s);
    let rows: Vec<([f64; 6], Constraint)> = constraint_rows(params)
        .into_iter()
        .filter(|&(_, k)| Some(k) != drop)
        .collect();
    // Other sole: G x ≤ 0. Root sole: G (b − A x) ≤ 0 ⇔ −G A x ≤ −G b.
    let mut g = Vec::with_capacity(2 * rows.len());
    let mut h = Vec::with_capacity(2 * rows.len());
    for (row, _) in &rows {
        g.push(Vector6::from_row_slice(row).transpose());
        h.push(0.0);
    }
    for (row, _) in &rows {
        let gr = Vector6::from_row_slice(row).transpose();
        g.push(-(gr * a));
        h.push(-(gr * b)[0]);
    }
    let p_upper: Vec<Vec<f64>> = (0..6)
        .map(|i| {
            (0..6)
                .map(|j| if j >= i { p_dense[(i, j)] } else { 0.0 })
                .collect()
        })
        .collect();
    let p_csc = CscMatrix::from(&p_upper);
    let a_rows: Vec<Vec<f64>> = g.iter().map(|r| r.iter().copied().collect()).collect();
    let a_csc = CscMatrix::from(&a_rows);
    let cones = [NonnegativeConeT(h.len())];
    let settings = DefaultSettingsBuilder::default()
        .verbose(false)
        .tol_gap_abs(1e-12)
        .tol_gap_rel(1e-12)
        .tol_feas(1e-12)
        .build()
        .map_err(|e| QpFailure::Other(format!("{e:?}")))?;
    let c_vec: Vec<f64> = c.iter().copied().collect();
    let mut solver = DefaultSolver::new(&p_csc, &c_vec, &a_csc, &h, &cones, settings)
        .map_err(|e| QpFailure::Other(format!("{e:?}")))?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {
            Ok(Vector6::from_column_slice(&solver.solution.x))
        }
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
            Err(QpFailure::Infeasible)
        }
        other => Err(QpFailure::Other(format!("{other:?}"))),
    }
}

/// The joint torques with the soles loaded as in `dist`: the RNEA of `model` (welded at a sole)
/// with the other sole's wrench `w_o` applied to the other foot's body, `f_ext,b = X_bᵀ w_o`
/// (body coordinates; `X_b` the sole frame's placement on its body). `f_ext` is a buffer of one
/// force per body (overwritten). Returns `data.tau` (N·m, model joint order).
pub fn contact_torques<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    dist: &Distribution,
    f_ext: &mut [Force],
) -> Result<&'d [f64], ContactError> {
    let soles = Soles::of(model)?;
    let placement = model.frames()[soles.other_frame].placement;
    f_ext.fill(Force::ZERO);
    f_ext[soles.other_body] = placement.transpose_apply_force(&dist.wrenches[1 - soles.root]);
    Ok(rnea(model, data, q, qd, qdd, Some(f_ext)))
}

impl Contacts {
    /// The `contacts` column field: `R_FOOT`, `L_FOOT` or `R_FOOT+L_FOOT`.
    pub fn field(self) -> &'static str {
        match self {
            Contacts::Right => "R_FOOT",
            Contacts::Left => "L_FOOT",
            Contacts::Both => "R_FOOT+L_FOOT",
        }
    }

    /// The soles named by a `contacts` field (frames separated by `+`, white space ignored, in
    /// any order): `R_FOOT`, `L_FOOT`, or both. An empty field, another frame name, or a sole
    /// named twice is an error naming it.
    pub fn parse(field: &str) -> Result<Contacts, ContactError> {
        let mut on = [false; 2];
        let mut any = false;
        for name in rigidtree_trajectory::contact_frames(field) {
            any = true;
            let s = match name {
                "R_FOOT" => 0,
                "L_FOOT" => 1,
                other => {
                    return Err(ContactError::Model(format!(
                        "unknown contact frame `{other}` in `{field}`: the soles are R_FOOT and \
                         L_FOOT"
                    )))
                }
            };
            if on[s] {
                return Err(ContactError::Model(format!(
                    "contact frame `{name}` named twice in `{field}`"
                )));
            }
            on[s] = true;
        }
        match (any, on) {
            (_, [true, true]) => Ok(Contacts::Both),
            (_, [true, false]) => Ok(Contacts::Right),
            (_, [false, true]) => Ok(Contacts::Left),
            _ => Err(ContactError::Model(
                "empty contacts field: at least one sole (R_FOOT, L_FOOT) must be on the ground"
                    .into(),
            )),
        }
    }

    /// The soles on the ground, `[right, left]`.
    pub fn on_ground(self) -> [bool; 2] {
        match self {
            Contacts::Right => [true, false],
            Contacts::Left => [false, true],
            Contacts::Both => [true, true],
        }
    }
}

impl From<crate::walk::Phase> for Contacts {
    /// The soles on the ground in a gait phase (the initial and final stances are double
    /// support).
    fn from(phase: crate::walk::Phase) -> Contacts {
        use crate::walk::{Phase, Side};
        match phase {
            Phase::DoubleSupport => Contacts::Both,
            Phase::SingleSupport(Side::Right) => Contacts::Right,
            Phase::SingleSupport(Side::Left) => Contacts::Left,
        }
    }
}

/// A row of a trajectory with no admissible distribution, or another failure at a row.
#[derive(Clone, Debug, PartialEq)]
pub struct RowError {
    /// Row index (0-based, data rows).
    pub row: usize,
    /// Its time (s).
    pub time: f64,
    /// What failed.
    pub error: ContactError,
}

impl fmt::Display for RowError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "row {} (t = {} s): {}", self.row, self.time, self.error)
    }
}

impl std::error::Error for RowError {}

/// The smallest load share of [`load_transfer_weights`] (its largest weight is the inverse).
const MIN_SHARE: f64 = 1e-6;

/// Sole weights `[right, left]` for each row of a contact sequence that make the load move
/// smoothly between the feet through each double support (the time-varying weights of the QP's
/// cost). For a run of double-support rows between the last single-support row `a` before it
/// and the first one `b` after it, with `τ = (row − a)/(b − a)` and the degree-7 smoothstep
/// `s(τ)` ([`smoothstep7`](crate::walk::swing::smoothstep7)):
///
/// ```text
/// share of the sole that was lifted at a:   s(τ)        (0 at touch-down, rising)
/// share of the sole that is lifted at b:    1 − s(τ)    (falling to 0 at lift-off)
/// weight γ = 1 / max(share, 1e-6)                        (other soles: share 1)
/// ```
///
/// A run without a single-support row before (the initial stance) or after (the final stance)
/// has no rising (falling) factor, and its window is as long as that of the first run between
/// two single supports (τ clamped to [0, 1]: the initial stance's shares are equal until one
/// double support before the first lift-off, the final stance's after one double support).
/// So the lifting sole's wrench goes to zero as it leaves the ground and the landing sole's
/// grows from zero, and the joint torques have no step at lift-off or touch-down; in the middle of the double support the weights are equal (the lever rule of
/// the module overview). Single-support rows get `[1, 1]` (unused).
pub fn load_transfer_weights(contacts: &[Contacts]) -> Vec<[f64; 2]> {
    let n = contacts.len();
    let lifted = |c: Contacts| match c {
        Contacts::Right => Some(1),
        Contacts::Left => Some(0),
        Contacts::Both => None,
    };
    // Runs of double support: (start, end (exclusive), foot lifted before, foot lifted after).
    let mut runs = Vec::new();
    let mut i = 0;
    while i < n {
        if contacts[i] != Contacts::Both {
            i += 1;
            continue;
        }
        let start = i;
        while i < n && contacts[i] == Contacts::Both {
            i += 1;
        }
        let before = start.checked_sub(1).and_then(|a| lifted(contacts[a]));
        let after = if i < n { lifted(contacts[i]) } else { None };
        runs.push((start, i, before, after));
    }
    // The window length b − a of the first run between two single supports.
    let typical = runs
        .iter()
        .find(|r| r.2.is_some() && r.3.is_some())
        .map(|&(s, e, _, _)| (e - s + 1) as f64);
    let mut w = vec![[1.0, 1.0]; n];
    for &(start, end, before, after) in &runs {
        let (mut a, mut b) = (start as f64 - 1.0, end as f64);
        match (before.is_some(), after.is_some(), typical) {
            (false, true, Some(t)) => a = a.max(b - t),
            (true, false, Some(t)) => b = b.min(a + t),
            _ => {}
        }
        for (row, wr) in w.iter_mut().enumerate().take(end).skip(start) {
            let s = crate::walk::swing::smoothstep7((row as f64 - a) / (b - a))[0];
            let mut share = [1.0, 1.0];
            if let Some(foot) = before {
                share[foot] *= s;
            }
            if let Some(foot) = after {
                share[foot] *= 1.0 - s;
            }
            *wr = share.map(|x: f64| 1.0 / x.max(MIN_SHARE));
        }
    }
    w
}

/// One row of [`distribute_trajectory`].
#[derive(Clone, Debug, PartialEq)]
pub struct ContactRow {
    /// The sole wrenches.
    pub distribution: Distribution,
    /// The model used: 0 `hoap3-right`, 1 `hoap3-left` (its root sole is on the ground).
    pub root: usize,
    /// The joint torques with both soles loaded ([`contact_torques`]), in the trajectory's
    /// joint order (N·m).
    pub torques: Vec<f64>,
}

/// [`distribute`] and [`contact_torques`] for every row of `trajectory` (columns matched to
/// the models' joints by name), with the soles on the ground `contacts[row]`. `models` are the
/// robot welded at `R_FOOT` and at `L_FOOT` (`hoap3-right`, `hoap3-left`); each row uses the one
/// welded at a sole on the ground: the support sole in single support; in double support the
/// trajectory's `root` column if it has one, else the right. The first row that fails is
/// reported with its index and time (with [`OnInfeasible::Relax`], infeasible rows are solved
/// and flagged instead). In double support the sole weights are [`load_transfer_weights`], so
/// the load moves smoothly from one foot to the other. Allocates per row (the QP).
pub fn distribute_trajectory(
    models: [&Model; 2],
    trajectory: &crate::trajectory::JointTrajectory,
    contacts: &[Contacts],
    params: &ContactParams,
) -> Result<Vec<ContactRow>, RowError> {
    let at = |row: usize, error: ContactError| RowError {
        row,
        time: trajectory.time.get(row).copied().unwrap_or(f64::NAN),
        error,
    };
    if contacts.len() != trajectory.len() {
        return Err(at(
            0,
            ContactError::InvalidParameter(format!(
                "{} contact states for {} rows",
                contacts.len(),
                trajectory.len()
            )),
        ));
    }
    for (s, m) in models.iter().enumerate() {
        let soles = Soles::of(m).map_err(|e| at(0, e))?;
        if soles.root != s {
            return Err(at(
                0,
                ContactError::Model(format!(
                    "models[{s}] must be welded at {}",
                    ["R_FOOT", "L_FOOT"][s]
                )),
            ));
        }
    }
    // cols[s][i]: the trajectory column of model s's joint i.
    let mut cols: [Vec<usize>; 2] = [Vec::new(), Vec::new()];
    for (s, m) in models.iter().enumerate() {
        cols[s] = m
            .joint_names()
            .map(|n| {
                trajectory.joint_index(n).ok_or_else(|| {
                    at(
                        0,
                        ContactError::Model(format!("the trajectory has no joint `{n}`")),
                    )
                })
            })
            .collect::<Result<_, _>>()?;
    }
    let mut data = [Data::new(models[0]), Data::new(models[1])];
    let mut f_ext = [
        vec![Force::ZERO; models[0].dof()],
        vec![Force::ZERO; models[1].dof()],
    ];
    let weights = load_transfer_weights(contacts);
    let (mut q, mut qd, mut qdd) = (Vec::new(), Vec::new(), Vec::new());
    let mut out = Vec::with_capacity(trajectory.len());
    for (row, &c) in contacts.iter().enumerate() {
        let s = match c {
            Contacts::Right => 0,
            Contacts::Left => 1,
            Contacts::Both => match trajectory.root.as_ref().map(|r| r[row].as_str()) {
                Some("L_FOOT") => 1,
                _ => 0,
            },
        };
        let (m, cs) = (models[s], &cols[s]);
        q.clear();
        qd.clear();
        qdd.clear();
        for &j in cs {
            q.push(trajectory.q[row][j]);
            qd.push(trajectory.qd[row][j]);
            qdd.push(trajectory.qdd[row][j]);
        }
        let d = distribute_weighted(m, &mut data[s], &q, &qd, &qdd, c, weights[row], params)
            .map_err(|e| at(row, e))?;
        let tau = contact_torques(m, &mut data[s], &q, &qd, &qdd, &d, &mut f_ext[s])
            .map_err(|e| at(row, e))?;
        let mut torques = vec![0.0; trajectory.joint_names.len()];
        for (i, &j) in cs.iter().enumerate() {
            torques[j] = tau[i];
        }
        out.push(ContactRow {
            distribution: d,
            root: s,
            torques,
        });
    }
    Ok(out)
}

// ---------------------------------------------------------------------------------------------
// Floating base
// ---------------------------------------------------------------------------------------------

/// The two sole frames of a floating-base model (`hoap3-floating`): frame indices, the bodies
/// they are welded to and their placements on those bodies, `[right, left]`.
#[derive(Clone, Debug, PartialEq)]
pub struct FloatingSoles {
    /// Frame indices of `R_FOOT` and `L_FOOT`.
    pub frames: [usize; 2],
    /// The bodies the sole frames are welded to.
    pub bodies: [usize; 2],
    /// `X_b`: body → sole frame.
    pub placements: [Transform; 2],
}

impl FloatingSoles {
    /// Finds the soles of `model`, which must have a floating base and frames `R_FOOT` and
    /// `L_FOOT` on moving bodies.
    pub fn of(model: &Model) -> Result<FloatingSoles, ContactError> {
        if !model.is_floating() {
            return Err(ContactError::Model(format!(
                "the model (root `{}`) has a fixed base: the floating-base distribution needs \
                 hoap3-floating",
                model.root_name()
            )));
        }
        let mut frames = [0; 2];
        let mut bodies = [0; 2];
        let mut placements = [Transform::IDENTITY; 2];
        for (s, name) in ["R_FOOT", "L_FOOT"].into_iter().enumerate() {
            let f = model
                .frame_index(name)
                .ok_or_else(|| ContactError::Model(format!("no frame `{name}`")))?;
            let frame = &model.frames()[f];
            bodies[s] = frame
                .body
                .ok_or_else(|| ContactError::Model(format!("`{name}` is welded to the base")))?;
            frames[s] = f;
            placements[s] = frame.placement;
        }
        Ok(FloatingSoles {
            frames,
            bodies,
            placements,
        })
    }
}

/// One row of the floating-base distribution ([`distribute_floating`]).
#[derive(Clone, Debug, PartialEq)]
pub struct FloatingDistribution {
    /// `[right, left]` sole wrenches `[n; f]` acting on the robot, each in its own sole frame
    /// about its origin (N·m, N); zero for a sole off the ground.
    pub wrenches: [Force; 2],
    /// The total ground wrench the motion needs, world coordinates, moment about the world
    /// origin ([`support_wrench`] of the floating model).
    pub total: Force,
    /// The world poses of the sole frames `[right, left]`.
    pub sole_poses: [Pose; 2],
    /// The constraint family dropped to solve this row ([`OnInfeasible::Relax`]), if any.
    pub relaxed: Option<Constraint>,
    /// `τ = RNEA(q, v, q̇) − Σ_s J_sᵀ w_s` (nv, the model's velocity order): the first six
    /// entries are the wrench left on the base (zero to rounding), then the joint torques (N·m).
    pub tau: Vec<f64>,
}

impl FloatingDistribution {
    /// The joint torques (`tau[6..]`, model joint order, N·m).
    pub fn joint_torques(&self) -> &[f64] {
        &self.tau[6..]
    }

    /// The normal force `f_z` of sole `s` (0 right, 1 left) (N).
    pub fn normal_force(&self, s: usize) -> f64 {
        self.wrenches[s].linear.z
    }

    /// The centre of pressure of sole `s` in its sole frame, `(−n_y, n_x) / f_z` (m); `None`
    /// when the sole carries no normal force.
    pub fn centre_of_pressure(&self, s: usize) -> Option<[f64; 2]> {
        let w = &self.wrenches[s];
        (w.linear.z > 0.0).then(|| [-w.angular.y / w.linear.z, w.angular.x / w.linear.z])
    }

    /// The sum of the sole wrenches in world coordinates about the world origin
    /// (`Σ_s X_sᵀ w_s`; equals [`FloatingDistribution::total`] to rounding).
    pub fn world_sum(&self) -> Force {
        let mut sum = Force::ZERO;
        for s in 0..2 {
            sum += self.sole_poses[s]
                .to_transform()
                .transpose_apply_force(&self.wrenches[s]);
        }
        sum
    }

    /// The global centre of pressure of the two soles on the plane `z = height` of the world
    /// (m), `None` without a positive normal force.
    pub fn centre_of_pressure_world(&self, height: f64) -> Option<nalgebra::Vector3<f64>> {
        spatial::algorithms::zmp::zmp_of_wrench(
            &self.world_sum(),
            &nalgebra::Vector3::new(0.0, 0.0, height),
            &nalgebra::Vector3::z(),
        )
        .ok()
    }
}

/// The contact wrenches and joint torques of one row of a **floating-base** model
/// (`hoap3-floating`: free-flyer at WAIST) for `(q, v, q̇)` (lengths nq, nv, nv; the model's
/// conventions: `v = [ω; v]` of the base in the base frame), with the soles `contacts` on the
/// ground.
///
/// The base is unactuated, so the base's Newton–Euler equations (the first six rows of
/// `RNEA(q, v, q̇)`) fix the total ground wrench `W` ([`support_wrench`]: world, about the
/// world origin). It is split between the soles by the same rule as [`distribute_weighted`]:
/// all on the loaded sole in single support (checked against the contact constraints), the QP of
/// the module overview with the sole weights `weights = [γ_right, γ_left]` in double support
/// (the right sole's wrench eliminated by the balance, so `Σ_s X_sᵀ w_s = W` to rounding). The
/// joint torques are `τ = RNEA(q, v, q̇, f_ext)` with each sole's wrench applied to its foot
/// (`f_ext,b = X_bᵀ w_s`), i.e. `τ = RNEA − Σ_s J_sᵀ w_s`; its base entries are zero to
/// rounding. With the sole of a single support fixed in the world, this is exactly the
/// re-rooted model `hoap3-right` / `hoap3-left` (tests/floating_contacts.rs: 1e-9).
///
/// The motion is not checked against the contacts (a sole on the ground should have zero
/// velocity and acceleration; [`sole_motion`] measures it). `data` is the model's workspace.
/// Allocates (the QP and the result).
#[allow(clippy::too_many_arguments)]
pub fn distribute_floating(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    v: &[f64],
    qdd: &[f64],
    contacts: Contacts,
    weights: [f64; 2],
    params: &ContactParams,
) -> Result<FloatingDistribution, ContactError> {
    if !weights.iter().all(|w| w.is_finite() && *w > 0.0) {
        return Err(ContactError::InvalidParameter(format!(
            "sole weights must be finite and > 0 (got {weights:?})"
        )));
    }
    check_params(params)?;
    let soles = FloatingSoles::of(model)?;
    model
        .check_configuration(q)
        .map_err(|e| ContactError::InvalidParameter(e.to_string()))?;
    if v.len() != model.nv() || qdd.len() != model.nv() {
        return Err(ContactError::InvalidParameter(format!(
            "v and qdd need length nv = {} (got {} and {})",
            model.nv(),
            v.len(),
            qdd.len()
        )));
    }
    let total = support_wrench(model, data, q, v, qdd);
    forward_kinematics(model, data, q);
    let sole_poses = soles
        .frames
        .map(|f| pose_of(model, data, Location::Frame(f)));
    let (r, loaded) = match contacts {
        Contacts::Right => (0, Some(0)),
        Contacts::Left => (1, Some(1)),
        Contacts::Both => (0, None),
    };
    let o = 1 - r;
    // The total in the frame of sole r; the other sole's pose in that frame.
    let b = vec6(&sole_poses[r].to_transform().apply_force(&total));
    let rel = sole_poses[r].inverse().compose(&sole_poses[o]);
    let a = transpose_force_matrix(&rel.to_transform());
    let (wrenches, relaxed) = split(&a, &b, r, loaded, [weights[r], weights[o]], params)?;
    // One external force per moving body, the floating base first (body coordinates).
    let mut f_ext = vec![Force::ZERO; model.bodies().len() + 1];
    for s in 0..2 {
        f_ext[soles.bodies[s] + 1] += soles.placements[s].transpose_apply_force(&wrenches[s]);
    }
    let tau = rnea(model, data, q, v, qdd, Some(&f_ext)).to_vec();
    Ok(FloatingDistribution {
        wrenches,
        total,
        sole_poses,
        relaxed,
        tau,
    })
}

/// [`distribute_floating`] for every row (`q[row]`, `v[row]`, `qdd[row]` in the model's
/// coordinates), with the sole weights [`load_transfer_weights`] of the contact sequence, so
/// that the load moves smoothly from one foot to the other through each double support. The
/// first row that fails is reported with its index and time. Allocates per row.
pub fn distribute_floating_trajectory(
    model: &Model,
    time: &[f64],
    q: &[Vec<f64>],
    v: &[Vec<f64>],
    qdd: &[Vec<f64>],
    contacts: &[Contacts],
    params: &ContactParams,
) -> Result<Vec<FloatingDistribution>, RowError> {
    let at = |row: usize, error: ContactError| RowError {
        row,
        time: time.get(row).copied().unwrap_or(f64::NAN),
        error,
    };
    let n = contacts.len();
    if [time.len(), q.len(), v.len(), qdd.len()] != [n; 4] {
        return Err(at(
            0,
            ContactError::InvalidParameter(format!(
                "{n} contact states for {} times and {}/{}/{} rows of q/v/qdd",
                time.len(),
                q.len(),
                v.len(),
                qdd.len()
            )),
        ));
    }
    let mut data = Data::new(model);
    let weights = load_transfer_weights(contacts);
    (0..n)
        .map(|row| {
            distribute_floating(
                model,
                &mut data,
                &q[row],
                &v[row],
                &qdd[row],
                contacts[row],
                weights[row],
                params,
            )
            .map_err(|e| at(row, e))
        })
        .collect()
}

/// The largest spatial velocity and acceleration components of the sole frames on the ground,
/// `(max |v_s|, max |a_s|)` over the soles of `contacts` (LOCAL frame; m/s, rad/s, m/s², rad/s²):
/// both are zero when the motion keeps the soles at rest.
pub fn sole_motion(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    v: &[f64],
    qdd: &[f64],
    contacts: Contacts,
) -> Result<(f64, f64), ContactError> {
    let soles = FloatingSoles::of(model)?;
    frame_kinematics(model, data, q, v, Some(qdd));
    let mut out = (0.0f64, 0.0f64);
    for (s, on) in contacts.on_ground().into_iter().enumerate() {
        if on {
            let loc = Location::Frame(soles.frames[s]);
            let vel = spatial::frame_velocity(model, data, loc, ReferenceFrame::Local);
            let acc = spatial::frame_acceleration(model, data, loc, ReferenceFrame::Local);
            out.0 = out.0.max(vel.to_vector().amax());
            out.1 = out.1.max(acc.to_vector().amax());
        }
    }
    Ok(out)
}

/// The floating-base state `(q, v, q̇)` of `model` (`hoap3-floating`) for a joint state
/// `(q_j, q̇_j, q̈_j)` (model joint order, nv − 6 each) with the sole `sole` (0 right, 1 left)
/// at rest at the world pose `sole_pose`: the base pose that puts the sole there, and the base
/// velocity and acceleration with `J_s v = 0` and `J_s q̇ + J̇_s v = 0` (LOCAL; the base block
/// of `J_s` is the invertible 6 × 6 `X_s←base`). This is a re-rooted model's row (the paper's
/// method, `hoap3-right` / `hoap3-left` on `data/walk.csv`) in floating-base coordinates.
pub fn floating_state_on_sole(
    model: &Model,
    data: &mut Data,
    joints: [&[f64]; 3],
    sole: usize,
    sole_pose: &Pose,
) -> Result<(Vec<f64>, Vec<f64>, Vec<f64>), ContactError> {
    use spatial::model::configuration::rotation_to_quaternion;
    let soles = FloatingSoles::of(model)?;
    let nj = model.nv() - 6;
    if joints.iter().any(|j| j.len() != nj) {
        return Err(ContactError::InvalidParameter(format!(
            "joint rows need {nj} values"
        )));
    }
    let loc = Location::Frame(soles.frames[sole]);
    let mut q = model.neutral();
    q[7..].copy_from_slice(joints[0]);
    forward_kinematics(model, data, &q);
    let base = sole_pose.compose(&pose_of(model, data, loc).inverse());
    q[..3].copy_from_slice(base.translation.as_slice());
    q[3..7].copy_from_slice(&rotation_to_quaternion(&base.rotation));
    let (mut v, mut a) = (vec![0.0; model.nv()], vec![0.0; model.nv()]);
    v[6..].copy_from_slice(joints[1]);
    a[6..].copy_from_slice(joints[2]);
    forward_kinematics(model, data, &q);
    let mut j = nalgebra::DMatrix::zeros(6, model.nv());
    jacobian(model, data, loc, ReferenceFrame::Local, &mut j);
    let jb = j.columns(0, 6).clone_owned().lu();
    let jj = j.columns(6, nj).clone_owned();
    let vb = jb
        .solve(&(-(&jj * nalgebra::DVector::from_column_slice(&v[6..]))))
        .ok_or_else(|| ContactError::Model("singular sole Jacobian".into()))?;
    v[..6].copy_from_slice(vb.as_slice());
    frame_kinematics(model, data, &q, &v, Some(&a));
    let drift = spatial::frame_acceleration(model, data, loc, ReferenceFrame::Local).to_vector();
    let ab = jb
        .solve(&(-drift))
        .ok_or_else(|| ContactError::Model("singular sole Jacobian".into()))?;
    a[..6].copy_from_slice(ab.as_slice());
    Ok((q, v, a))
}
