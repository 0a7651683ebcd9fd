//! Analytical derivatives of contact dynamics: `∂q̈/∂(q, q̇, τ)` (nv × nv each) and
//! `∂λ/∂(q, q̇, τ)` (m × nv each) of [`contact_dynamics`] (Pinocchio's
//! `computeConstraintDynamicsDerivatives`, derived here in the engine's own terms).
//!
//! The solution `(q̈, λ)` of [`contact_dynamics`] satisfies, for all `(q, q̇, τ)`,
//!
//! ```text
//! τ_id(q, q̇, q̈, λ) = τ              τ_id = RNEA(q, q̇, q̈; f_ext = λ on the contact bodies)
//!                                          = H q̈ + c − Jᵀ λ
//! a_c(q, q̇, q̈) + μ λ = a*(q, q̇)     a_c = J q̈ + γ, μ the damping (0 by default)
//! ```
//!
//! with `a_c` the contact frame's LOCAL spatial acceleration `[α; a]` (6D) or the classical
//! acceleration `a + ω × v` of its origin in the contact frame (3D), λ fixed in the contact
//! frame (`[n; f]` or `f`, acting on the robot), and the Baumgarte target
//! `a* = −(Kp e + Kd ė)`. Differentiating with respect to x ∈ {q (tangent space, nv
//! columns), q̇} at fixed τ, and with respect to τ:
//!
//! ```text
//! H ∂q̈/∂x − Jᵀ ∂λ/∂x = −∂τ_id/∂x          (rnea_derivatives at (q, q̇, q̈), f_ext = λ)
//! J ∂q̈/∂x + μ ∂λ/∂x  = ∂a*/∂x − ∂a_c/∂x    (∂a_c at fixed q̈)
//! ⇒ X = H⁻¹ [−∂τ_id/∂q  −∂τ_id/∂q̇  1]                              (nv × 3·nv)
//!   (K + μ 1) Λ = [∂a*/∂q − ∂a_c/∂q   ∂a*/∂q̇ − ∂a_c/∂q̇   0] − J X   (m × 3·nv)
//!   [∂λ/∂q  ∂λ/∂q̇  ∂λ/∂τ] = Λ,   [∂q̈/∂q  ∂q̈/∂q̇  ∂q̈/∂τ] = X + Y Λ,   Y = H⁻¹ Jᵀ
//! ```
//!
//! so `∂λ/∂τ = −(K + μ)⁻¹ Yᵀ` and `∂q̈/∂τ = H⁻¹ − Y (K + μ)⁻¹ Yᵀ` (symmetric); the damped
//! system is differentiated exactly, as it is solved. `K = J H⁻¹ Jᵀ` and its LDLᵀ are those
//! of the [`contact_dynamics`] call made first; `X` is computed as in
//! [`aba_derivatives`](crate::aba_derivatives) (H⁻¹ from the LᵀDL factors, then the products
//! with the RNEA derivatives at the forces λ).
//!
//! **The contact terms.** In world coordinates (as in [`rnea_derivatives`](crate::rnea_derivatives)),
//! a change of coordinate j moves its subtree rigidly by the twist `S_j`, so a LOCAL quantity of
//! a frame on body k (k in the subtree of j) loses the `S_j ×` term of its world derivative.
//! With `Ad⁻¹` the world → contact-frame motion transform, `Ψ̇_j = v_λ(j) × S_j`,
//! `Ψ̈_j = a_λ(j) × S_j + v_λ(j) × Ψ̇_j` (accelerations with the gravity offset `g = −a_g`) and
//! `v_k` the body's world velocity:
//!
//! ```text
//! J_j       = Ad⁻¹ S_j                              (the LOCAL Jacobian column)
//! ∂v/∂q_j   = Ad⁻¹ Ψ̇_j                              ∂v/∂q̇_j = J_j
//! ∂a/∂q_j   = Ad⁻¹ (Ψ̈_j − g × S_j + Ψ̇_j × v_k)      ∂a/∂q̇_j = Ad⁻¹ (2 Ψ̇_j − v_k × S_j)
//! ```
//!
//! for joints; the floating base's six columns (`S_l = Ad(base) e_l`, the whole tree moves
//! with them) give `∂v/∂q_l = ∂a/∂q_l = 0` and `∂a/∂q̇_l = Ad⁻¹ ((v_base − v_k) × S_l)`.
//! The 3D rows add the derivative of `ω × v` (both LOCAL): `∂ω × v + ω × ∂v`.
//!
//! **Baumgarte.** `ė` is the LOCAL velocity (6D) or its linear part (3D): `∂ė/∂q = ∂v/∂q`,
//! `∂ė/∂q̇ = J`. For the error of the pose `(R, p)` against the reference `(R_r, p_r)`, a column
//! moves the frame by its LOCAL twist `J_j = [ω_j; u_j]`: `δR = R [ω_j]×`, `δp = R u_j`, so
//! `∂(Rᵀ (p − p_r))/∂q_j = u_j + e_lin × ω_j` and
//! `∂ log(R_rᵀ R)/∂q_j = J_log(R_rᵀ R) ω_j`, with the inverse right Jacobian of SO(3)
//! `J_log(θ) = 1 + ½ [θ]× + (1/θ² − (1 + cos θ)/(2 θ sin θ)) [θ]×²`.
//!
//! Rows are λ's (per contact `[n; f]` or `f`, in the order of the set), columns the
//! differentiated coordinates in model order (a floating base's `[ω; v]` first; Pinocchio
//! orders its tangent `[v; ω]`). Cost: the contact dynamics, one RNEA-derivatives pass, the
//! sparse solve of [`aba_derivatives`](crate::aba_derivatives), then dense products over the
//! contacts' chains (O(m · nv · (nv + m))).
use super::aba_derivatives::solve_all;
use super::contact_dynamics::{contact_dynamics, log3, ContactKind, ContactSet};
use super::rnea::motion_of;
use super::rnea_derivatives::rnea_derivatives_dispatch;
use super::{check_len, check_q, multiversion, DynamicsError};
use crate::algebra::{skew, Force, Motion, Pose};
use crate::data::Data;
use crate::model::Model;
#[allow(unused_imports)] // mul_add, sqrt without std
use nalgebra::ComplexField;
use nalgebra::{DMatrix, Matrix3, Vector3};

/// The six results of [`contact_dynamics_derivatives`], borrowed from a [`Data`].
#[derive(Clone, Copy, Debug)]
pub struct ContactDerivatives<'d> {
    /// `∂q̈/∂q` (nv × nv, tangent-space columns).
    pub dqdd_dq: &'d DMatrix<f64>,
    /// `∂q̈/∂q̇` (nv × nv).
    pub dqdd_dqd: &'d DMatrix<f64>,
    /// `∂q̈/∂τ = H⁻¹ − Y K⁻¹ Yᵀ` (nv × nv, symmetric to rounding).
    pub dqdd_dtau: &'d DMatrix<f64>,
    /// `∂λ/∂q` (m × nv).
    pub dforces_dq: &'d DMatrix<f64>,
    /// `∂λ/∂q̇` (m × nv).
    pub dforces_dqd: &'d DMatrix<f64>,
    /// `∂λ/∂τ = −K⁻¹ Yᵀ` (m × nv).
    pub dforces_dtau: &'d DMatrix<f64>,
}

/// The owned form of [`ContactDerivatives`] (the allocating function).
#[derive(Clone, Debug, PartialEq)]
pub struct OwnedContactDerivatives {
    /// `∂q̈/∂q` (nv × nv).
    pub dqdd_dq: DMatrix<f64>,
    /// `∂q̈/∂q̇` (nv × nv).
    pub dqdd_dqd: DMatrix<f64>,
    /// `∂q̈/∂τ` (nv × nv).
    pub dqdd_dtau: DMatrix<f64>,
    /// `∂λ/∂q` (m × nv).
    pub dforces_dq: DMatrix<f64>,
    /// `∂λ/∂q̇` (m × nv).
    pub dforces_dqd: DMatrix<f64>,
    /// `∂λ/∂τ` (m × nv).
    pub dforces_dtau: DMatrix<f64>,
}

impl ContactDerivatives<'_> {
    /// Copies the six matrices.
    pub fn to_owned(&self) -> OwnedContactDerivatives {
        OwnedContactDerivatives {
            dqdd_dq: self.dqdd_dq.clone(),
            dqdd_dqd: self.dqdd_dqd.clone(),
            dqdd_dtau: self.dqdd_dtau.clone(),
            dforces_dq: self.dforces_dq.clone(),
            dforces_dqd: self.dforces_dqd.clone(),
            dforces_dtau: self.dforces_dtau.clone(),
        }
    }
}

impl Data {
    /// The results of the last [`contact_dynamics_derivatives`] (see [`ContactDerivatives`]).
    pub fn contact_derivatives(&self) -> ContactDerivatives<'_> {
        let w = &self.contact_derivatives;
        ContactDerivatives {
            dqdd_dq: &w.dqdd_dq,
            dqdd_dqd: &w.dqdd_dqd,
            dqdd_dtau: &w.dqdd_dtau,
            dforces_dq: &w.dlambda_dq,
            dforces_dqd: &w.dlambda_dqd,
            dforces_dtau: &w.dlambda_dtau,
        }
    }
}

/// The inverse right Jacobian of SO(3) at the rotation vector `theta`: `∂ log(R exp([δ]×))/∂δ`
/// at δ = 0 for `R = exp([θ]×)`, `1 + ½ [θ]× + (1/θ² − (1 + cos θ)/(2 θ sin θ)) [θ]×²`
/// (the last coefficient by its series `1/12 + θ²/720 + θ⁴/30240` for small θ).
pub(crate) fn jlog3(theta: &Vector3<f64>) -> Matrix3<f64> {
    let t2 = theta.norm_squared();
    let t = t2.sqrt();
    let coef = if t < 1e-3 {
        1.0 / 12.0 + t2 / 720.0 + t2 * t2 / 30240.0
    } else {
        1.0 / t2 - (1.0 + t.cos()) / (2.0 * t * t.sin())
    };
    let s = skew(theta);
    Matrix3::identity() + s * 0.5 + s * s * coef
}

/// The derivatives of [`contact_dynamics`] at `(q, q̇, τ)` under `contacts`: `∂q̈/∂q`,
/// `∂q̈/∂q̇`, `∂q̈/∂τ` (nv × nv) and `∂λ/∂q`, `∂λ/∂q̇`, `∂λ/∂τ` (m × nv), kept in `data`
/// ([`Data::contact_derivatives`]); see the module documentation for the equations, the
/// frames and the order of rows and columns. Damping and Baumgarte gains of the set are
/// differentiated too. Also leaves q̈ and λ as [`contact_dynamics`] does, and overwrites the
/// RNEA and forward-dynamics derivatives of `data` (with the contact forces as fixed external
/// forces). Allocates nothing once the buffers have the set's size
/// ([`Data::reserve_contacts`]). Fails as [`contact_dynamics`] does (singular H or
/// `J H⁻¹ Jᵀ`).
pub fn contact_dynamics_derivatives<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    contacts: &ContactSet,
) -> Result<ContactDerivatives<'d>, DynamicsError> {
    data.check(model, "contact_dynamics_derivatives");
    contacts.check(model, "contact_dynamics_derivatives");
    check_q(model, q);
    check_len(model, "qd", qd.len());
    check_len(model, "tau", tau.len());
    contact_dynamics(model, data, q, qd, tau, contacts)?;
    let (nv, m) = (model.nv(), contacts.dim());
    let floating = model.is_floating();
    let nf = model.bodies().len() + usize::from(floating);
    data.contact_derivatives.reserve(nv, nf, m);
    // λ as external forces, fixed in the contact bodies (body coordinates, base first).
    let mut qdd = core::mem::take(&mut data.contact_derivatives.qdd);
    let mut f_ext = core::mem::take(&mut data.contact_derivatives.f_ext);
    qdd.copy_from_slice(&data.contact.out);
    f_ext.fill(Force::ZERO);
    for (ci, c) in contacts.contacts().iter().enumerate() {
        let l = &data.contact.lambda[contacts.rows_of(ci)];
        let fc = match c.kind {
            ContactKind::SixD => Force::new(
                Vector3::from_column_slice(&l[..3]),
                Vector3::from_column_slice(&l[3..]),
            ),
            ContactKind::ThreeD => Force::new(Vector3::zeros(), Vector3::from_column_slice(l)),
        };
        let fb = c.placement.transpose_apply_force(&fc);
        match c.body {
            Some(b) => f_ext[b + usize::from(floating)] += fb,
            None if floating => f_ext[0] += fb,
            None => {}
        }
    }
    // ∂τ_id/∂q, ∂τ_id/∂q̇ at (q, q̇, q̈, λ), then X = H⁻¹ [−∂τ_id/∂q  −∂τ_id/∂q̇  1] with the
    // LᵀDL factors of the contact dynamics (same H).
    rnea_derivatives_dispatch(model, data, q, qd, &qdd, Some(&f_ext));
    solve_all(model, data);
    data.contact_derivatives.qdd = qdd;
    data.contact_derivatives.f_ext = f_ext;
    contact_terms(model, data, contacts, qd);
    schur_derivatives(model, data, contacts);
    Ok(data.contact_derivatives())
}

/// `y −= a x` (contiguous).
#[inline(always)]
fn sub_scaled(y: &mut [f64], x: &[f64], a: f64) {
    for (y, x) in y.iter_mut().zip(x) {
        *y -= a * x;
    }
}

multiversion! {
    /// With `X = H⁻¹ [−∂τ/∂q  −∂τ/∂q̇  1]` from [`solve_all`] (its blocks `dqdd_dq`,
    /// `dqdd_dqd`, `minv` in `data.derivatives`, column-major), J and the constraint terms
    /// from [`contact_terms`]:
    /// `Λ = (K + μ)⁻¹ (rhs − J X)` with the LDLᵀ of the contact dynamics, `Y = H⁻¹ Jᵀ` and
    /// `∂q̈ = X + Y Λ`, into the result matrices. Every step is a contiguous row update
    /// (3·nv or nv long) over the rows of `rhs` (m × 3·nv, row-major).
    fn schur_derivatives(model: &Model, data: &mut Data, contacts: &ContactSet) {
        let (nv, m) = (model.nv(), contacts.dim());
        let w = 3 * nv;
        let (ws, cd) = (&data.derivatives, &mut data.contact_derivatives);
        let (jac, rhs, y) = (
            &cd.jac[..m * nv],
            &mut cd.rhs[..3 * m * nv],
            &mut cd.y[..m * nv],
        );
        let (xq, xqd, minv) = (
            ws.dqdd_dq.as_slice(),
            ws.dqdd_dqd.as_slice(),
            ws.minv.as_slice(),
        );
        // rhs −= J X over each contact's chain (J vanishes elsewhere); Y = H⁻¹ Jᵀ likewise.
        y.fill(0.0);
        for (ci, _) in contacts.contacts().iter().enumerate() {
            let chain = contacts.chain_of(ci);
            for row in contacts.rows_of(ci) {
                let rr = &mut rhs[row * w..(row + 1) * w];
                let yr = &mut y[row * nv..(row + 1) * nv];
                for &k in chain {
                    let a = jac[row * nv + k];
                    let hk = &minv[k * nv..(k + 1) * nv];
                    // Row k of X's first two blocks: every nv-th entry from k.
                    let (rq, rqd) = rr[..2 * nv].split_at_mut(nv);
                    for (c, (yq, yqd)) in rq.iter_mut().zip(rqd.iter_mut()).enumerate() {
                        *yq -= a * xq[c * nv + k];
                        *yqd -= a * xqd[c * nv + k];
                    }
                    sub_scaled(&mut rr[2 * nv..], hk, a);
                    sub_scaled(yr, hk, -a);
                }
            }
        }
        // Λ = (K + μ)⁻¹ rhs: the LDLᵀ solve of `dense_ldlt_solve` on all 3·nv columns at once.
        let kf = &data.contact.k[..m * m];
        for i in 0..m {
            let (done, rest) = rhs.split_at_mut(i * w);
            let ri = &mut rest[..w];
            for t in 0..i {
                sub_scaled(ri, &done[t * w..(t + 1) * w], kf[i * m + t]);
            }
        }
        for i in 0..m {
            let d = kf[i * m + i];
            let inv = if d == 0.0 { 0.0 } else { 1.0 / d };
            for x in &mut rhs[i * w..(i + 1) * w] {
                *x *= inv;
            }
        }
        for i in (0..m).rev() {
            let (head, done) = rhs.split_at_mut((i + 1) * w);
            let ri = &mut head[i * w..];
            for t in i + 1..m {
                sub_scaled(ri, &done[(t - i - 1) * w..(t - i) * w], kf[t * m + i]);
            }
        }
        // ∂λ = Λ; ∂q̈ = X + Y Λ (column c of each block: X's column plus Σ_r Λ_rc · Y_r).
        let outs = [
            (&mut cd.dqdd_dq, &mut cd.dlambda_dq, &ws.dqdd_dq),
            (&mut cd.dqdd_dqd, &mut cd.dlambda_dqd, &ws.dqdd_dqd),
            (&mut cd.dqdd_dtau, &mut cd.dlambda_dtau, &ws.minv),
        ];
        for (b, (dqdd, dlam, x)) in outs.into_iter().enumerate() {
            let dl = dlam.as_mut_slice();
            for c in 0..nv {
                for row in 0..m {
                    dl[c * m + row] = rhs[row * w + b * nv + c];
                }
            }
            let out = dqdd.as_mut_slice();
            out.copy_from_slice(x.as_slice());
            for c in 0..nv {
                let oc = &mut out[c * nv..(c + 1) * nv];
                for row in 0..m {
                    sub_scaled(oc, &y[row * nv..(row + 1) * nv], -dl[c * m + row]);
                }
            }
        }
    }
}

/// Fills `data.contact_derivatives.jac` with the LOCAL J and the first two blocks of
/// `rhs` with `∂a*/∂q − ∂a_c/∂q` and `∂a*/∂q̇ − ∂a_c/∂q̇` (its τ block with zero), from the
/// world-frame quantities of the last RNEA-derivatives pass (see the module documentation).
fn contact_terms(model: &Model, data: &mut Data, contacts: &ContactSet, qd: &[f64]) {
    let (nv, m, nb) = (model.nv(), contacts.dim(), model.base_nv());
    let g = Motion::new(Vector3::zeros(), -model.gravity);
    let base_pose = data.base_pose;
    let base_v = if model.is_floating() {
        base_pose
            .to_transform()
            .inverse_apply_motion(&motion_of(&qd[..6]))
    } else {
        Motion::ZERO
    };
    let (ws, cd) = (&data.derivatives, &mut data.contact_derivatives);
    let (jac, rhs) = (&mut cd.jac[..m * nv], &mut cd.rhs[..3 * m * nv]);
    jac.fill(0.0);
    rhs.fill(0.0);
    for (ci, c) in contacts.contacts().iter().enumerate() {
        let r0 = contacts.rows_of(ci).start;
        let (pose_b, v_b) = match c.body {
            Some(b) => (ws.pose[b], ws.v[b]),
            None if model.is_floating() => (base_pose, base_v),
            None => (Pose::IDENTITY, Motion::ZERO),
        };
        let pose = pose_b.compose(&c.placement.to_pose());
        let x = pose.to_transform();
        let v = x.apply_motion(&v_b);
        // Baumgarte error terms (only with Kp ≠ 0).
        let (e_lin, j_log) = if c.kp != 0.0 {
            let e_lin = pose
                .rotation
                .tr_mul(&(pose.translation - c.reference.translation));
            let j_log = match c.kind {
                ContactKind::SixD => jlog3(&log3(&c.reference.rotation.tr_mul(&pose.rotation))),
                ContactKind::ThreeD => Matrix3::zeros(),
            };
            (e_lin, j_log)
        } else {
            (Vector3::zeros(), Matrix3::zeros())
        };
        for &k in contacts.chain_of(ci) {
            // World S, ∂v/∂q, ∂a/∂q, ∂a/∂q̇ of column k (before the change to LOCAL).
            let (s, dv, da, dad) = if k < nb {
                let s = ws.base_s[k];
                let dad = ws.base_psi_v[k] - v_b.cross_motion(&s);
                (s, Motion::ZERO, Motion::ZERO, dad)
            } else {
                let i = k - nb;
                let (s, pd, pdd) = (ws.s[i], ws.psi_d[i], ws.psi_dd[i]);
                let da = pdd - g.cross_motion(&s) + pd.cross_motion(&v_b);
                let dad = pd * 2.0 - v_b.cross_motion(&s);
                (s, pd, da, dad)
            };
            let (s, dv, da, dad) = (
                x.apply_motion(&s),
                x.apply_motion(&dv),
                x.apply_motion(&da),
                x.apply_motion(&dad),
            );
            let de_lin = s.linear + e_lin.cross(&s.angular);
            let mut put = |r: usize, j: f64, rq: f64, rqd: f64| {
                let row = r0 + r;
                jac[row * nv + k] = j;
                rhs[row * 3 * nv + k] = rq;
                rhs[row * 3 * nv + nv + k] = rqd;
            };
            match c.kind {
                ContactKind::SixD => {
                    let de_rot = j_log * s.angular;
                    for r in 0..3 {
                        put(
                            r,
                            s.angular[r],
                            -c.kp * de_rot[r] - c.kd * dv.angular[r] - da.angular[r],
                            -c.kd * s.angular[r] - dad.angular[r],
                        );
                        put(
                            r + 3,
                            s.linear[r],
                            -c.kp * de_lin[r] - c.kd * dv.linear[r] - da.linear[r],
                            -c.kd * s.linear[r] - dad.linear[r],
                        );
                    }
                }
                ContactKind::ThreeD => {
                    let ac_q =
                        da.linear + dv.angular.cross(&v.linear) + v.angular.cross(&dv.linear);
                    let ac_qd =
                        dad.linear + s.angular.cross(&v.linear) + v.angular.cross(&s.linear);
                    for r in 0..3 {
                        put(
                            r,
                            s.linear[r],
                            -c.kp * de_lin[r] - c.kd * dv.linear[r] - ac_q[r],
                            -c.kd * s.linear[r] - ac_qd[r],
                        );
                    }
                }
            }
        }
    }
}

/// Allocating convenience form of [`contact_dynamics_derivatives`].
pub fn constrained_forward_dynamics_derivatives(
    model: &Model,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
    contacts: &ContactSet,
) -> Result<OwnedContactDerivatives, DynamicsError> {
    let mut data = Data::new(model);
    contact_dynamics_derivatives(model, &mut data, q, qd, tau, contacts).map(|d| d.to_owned())
}
