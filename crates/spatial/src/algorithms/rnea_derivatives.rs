//! Analytical derivatives of inverse dynamics: `∂τ/∂q`, `∂τ/∂q̇` and `∂τ/∂q̈ = H`, in one
//! forward and one backward pass over the tree (the world-frame recursion of Carpentier &
//! Mansard, RSS 2018, derived here in Featherstone's notation).
//!
//! `τ = ID(q, q̇, q̈, f_ext)`; the three results are nv × nv (n × n for a fixed base, 6 + n
//! with a floating one), row r the
//! torque of coordinate r, column c the coordinate differentiated, both in model order (body
//! i's joint at `v_index(i)`).
//!
//! Every quantity below is in **world (root) coordinates**, moments about the world origin:
//! `Sᵢ` the joint's motion subspace, `vᵢ`, `aᵢ` the body velocity and acceleration (with
//! `a₀ = −a_g`), `Iᵢ` the body inertia, `fᵢ` the force its joint transmits to it and
//! `Fᵢ = Σ_{k⪰i} f_k`. In that frame a change of `q_j` moves the subtree of j rigidly by the
//! twist `S_j`: every motion vector `m` fixed in it changes by `S_j × m` and every force `f` by
//! `S_j ×* f`. With `λ = λ(j)` and
//!
//! ```text
//! Ψ̇_j = v_λ × S_j                       (= Ṡ_j; v_λ = 0 at the root)
//! Ψ̈_j = a_λ × S_j + v_λ × Ψ̇_j           (a_λ = −a_g at the root)
//! B_k m = v_k ×* (I_k m) − I_k (v_k × m) + m ×* (I_k v_k)      (a 6 × 6 matrix)
//! I^C_i = Σ_{k⪰i} I_k,   B^C_i = Σ_{k⪰i} B_k                     (world frame: plain sums)
//! ```
//!
//! the derivatives of a body k in the subtree of j are `∂v_k/∂q_j = S_j × v_k + Ψ̇_j`,
//! `∂a_k/∂q_j = S_j × a_k + Ψ̈_j + Ψ̇_j × v_k`, `∂v_k/∂q̇_j = S_j`,
//! `∂a_k/∂q̇_j = 2Ψ̇_j − v_k × S_j`, hence `∂f_k/∂q_j = S_j ×* f_k + I_k Ψ̈_j + B_k Ψ̇_j` and
//! `∂f_k/∂q̇_j = 2 I_k Ψ̇_j + B_k S_j` (f_ext is fixed in its body, so it only turns). Summing
//! over the subtree and using `(S_j × S_i)·F + S_i·(S_j ×* F) = 0`:
//!
//! ```text
//! j ⪯ i (j = i or an ancestor):  ∂τ_i/∂q_j  = S_iᵀ (I^C_i Ψ̈_j + B^C_i Ψ̇_j)  = P_i·Ψ̈_j + Q_i·Ψ̇_j
//!                                ∂τ_i/∂q̇_j  = S_iᵀ (2 I^C_i Ψ̇_j + B^C_i S_j) = 2 P_i·Ψ̇_j + Q_i·S_j
//!                                ∂τ_i/∂q̈_j  = H_ij = S_iᵀ I^C_i S_j          = P_i·S_j
//! i ≺ j (j a descendant):        ∂τ_i/∂q_j  = S_iᵀ (S_j ×* F_j + I^C_j Ψ̈_j + B^C_j Ψ̇_j)
//!                                ∂τ_i/∂q̇_j  = S_iᵀ (2 I^C_j Ψ̇_j + B^C_j S_j),   H_ij = H_ji
//! ```
//!
//! with `P_i = I^C_i S_i` and `Q_i = B^C_iᵀ S_i`; all other entries (joints on different
//! branches) are zero. The backward pass visits i once, when `I^C_i`, `B^C_i` and `F_i` are
//! complete, and writes row i over i's ancestors and column i over the same rows: O(Σ depth)
//! 6-vector dot products after O(n) structured work.
//!
//! **No 6 × 6 matrix is formed.** With the world inertia `I = [Ī [h]×; [h]×ᵀ m1]`, `v = [w; u]`
//! and the momentum `p = I v = [p_n; p_f]`, the blocks of `B` multiply out to
//!
//! ```text
//! B = [ Σ − [p_n]×   0 ]      Σ = [w]× Ī + ([w]× Ī)ᵀ − (u hᵀ + h uᵀ) + 2 (u·h) 1   (symmetric)
//!     [ −2 [p_f]×    0 ]
//! ```
//!
//! (the two right blocks cancel because `p_f = m u + w × h`), so `B^C_i` is the symmetric 3 × 3
//! `Σ^C_i = Σ_k Σ_k` and the subtree momentum `p^C_i = Σ_k p_k`, `I^C_i` the structured
//! `(m, h, Ī)` sum, and `Q_i` has a zero linear part: `Q_i,ω = Σ^C s_ω + p^C_n × s_ω + 2 p^C_f × s_v`.
//!
//! **Floating base.** The free-flyer is one six-column joint on the world: q ⊕ δ moves the base
//! by `exp(δ)` in its own frame (`Model::integrate`), so its world subspace is `S_base = Ad(pose)`
//! (columns `[R e_l; p × R e_l]` and `[0; R e_l]`), with `Ψ̇ = 0` and `Ψ̈ = −a_g × S` (its parent
//! is the world at rest). Within that joint `∂S_l/∂δ_k = S_k × S_l`, which is the rigid-motion rule
//! above, so the same two formulas give the 6 × 6 base block and the base rows and columns of
//! every joint: the derivative with respect to q in the tangent space (nv columns), as Pinocchio
//! defines it. Rows and columns are `[ω; v]` for the base (Pinocchio orders them `[v; ω]`).
//!
//! `∂τ/∂q̈ = H` is computed by the same pass (no separate CRBA) and written to the mass matrix
//! of `Data`. The derivative with respect to the external forces needs no algorithm:
//! `τ` is affine in them, `∂τ/∂f_ext,k = −J_kᵀ` with `J_k` the 6 × n Jacobian of body k in
//! body-k coordinates (`f_ext,k` is given in body k's frame; world-frame
//! [`frame_jacobian`](crate::frame_jacobian) columns rotated by body k's pose).
use super::rnea::motion_of;
use super::{check_f_ext, check_len, check_q, multiversion, split_f_ext, update_transforms};
use crate::algebra::{skew, Force, Inertia, Motion};
use crate::data::Data;
use crate::model::{Model, NO_PARENT};
#[allow(unused_imports)] // mul_add, sqrt without std
use nalgebra::ComplexField;
use nalgebra::{DMatrix, Matrix3, Vector3};

/// Three nv × nv results borrowed from a [`Data`]: `(∂τ/∂q, ∂τ/∂q̇, H)` or
/// `(∂q̈/∂q, ∂q̈/∂q̇, H⁻¹)`.
pub type DerivativeMatrices<'d> = (&'d DMatrix<f64>, &'d DMatrix<f64>, &'d DMatrix<f64>);

/// The owned form of [`DerivativeMatrices`] (the allocating functions).
pub type OwnedDerivativeMatrices = (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>);

impl Data {
    /// `∂τ/∂q` of the last [`rnea_derivatives`] (nv × nv; row = torque, column = coordinate).
    /// [`aba_derivatives`](crate::aba_derivatives) leaves it at the forward-dynamics acceleration.
    pub fn dtau_dq(&self) -> &DMatrix<f64> {
        &self.derivatives.dtau_dq
    }

    /// `∂τ/∂q̇` of the last [`rnea_derivatives`] (nv × nv).
    pub fn dtau_dqd(&self) -> &DMatrix<f64> {
        &self.derivatives.dtau_dqd
    }

    /// `∂q̈/∂q` of the last [`aba_derivatives`](crate::aba_derivatives) (nv × nv).
    pub fn dqdd_dq(&self) -> &DMatrix<f64> {
        &self.derivatives.dqdd_dq
    }

    /// `∂q̈/∂q̇` of the last [`aba_derivatives`](crate::aba_derivatives) (nv × nv).
    pub fn dqdd_dqd(&self) -> &DMatrix<f64> {
        &self.derivatives.dqdd_dqd
    }

    /// `∂q̈/∂τ = H⁻¹` of the last [`aba_derivatives`](crate::aba_derivatives) (nv × nv,
    /// symmetric to rounding).
    pub fn dqdd_dtau(&self) -> &DMatrix<f64> {
        &self.derivatives.minv
    }
}

/// The derivatives of inverse dynamics at `(q, q̇, q̈)` with optional external forces (one per
/// body, body coordinates, as for [`rnea`](crate::rnea)): returns `(∂τ/∂q, ∂τ/∂q̇, H)`, each
/// nv × nv (`∂τ/∂q̈ = H`), kept in `data` (also [`Data::dtau_dq`], [`Data::dtau_dqd`],
/// [`Data::mass_matrix`]); `data.tau()` holds `τ` itself. Allocates nothing.
///
/// For a floating-base model `q` has nq entries and the derivative with respect to q is taken
/// in the tangent space: column c is `d τ(q ⊕ ε e_c)/dε` at 0 (⊕ = [`Model::integrate`]), nv
/// columns, the base's `[ω; v]` first. `f_ext` then has the base's force first, as for the RNEA.
pub fn rnea_derivatives<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    f_ext: Option<&[Force]>,
) -> DerivativeMatrices<'d> {
    data.check(model, "rnea_derivatives");
    check_q(model, q);
    check_len(model, "qd", qd.len());
    check_len(model, "qdd", qdd.len());
    check_f_ext(model, f_ext);
    rnea_derivatives_dispatch(model, data, q, qd, qdd, f_ext);
    (
        &data.derivatives.dtau_dq,
        &data.derivatives.dtau_dqd,
        &data.mass_matrix,
    )
}

/// Allocating convenience form of [`rnea_derivatives`] without external forces:
/// `(∂τ/∂q, ∂τ/∂q̇, H)`.
pub fn inverse_dynamics_derivatives(
    model: &Model,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> OwnedDerivativeMatrices {
    let mut data = Data::new(model);
    let (a, b, c) = rnea_derivatives(model, &mut data, q, qd, qdd, None);
    (a.clone(), b.clone(), c.clone())
}

/// `B^C m` for the structured `B^C = [[Σ − [p_n]×, 0]; [−2 [p_f]×, 0]]` (see the module
/// documentation): only the angular part of `m` enters.
#[inline(always)]
fn b_mul(sigma: &Matrix3<f64>, p: &Force, m: &Motion) -> Force {
    let w = &m.angular;
    Force::new(sigma * w - p.angular.cross(w), p.linear.cross(w) * -2.0)
}

/// The angular part of `B^Cᵀ m` (its linear part is zero): `Σ m_ω + p_n × m_ω + 2 p_f × m_v`.
#[inline(always)]
fn bt_mul(sigma: &Matrix3<f64>, p: &Force, m: &Motion) -> Vector3<f64> {
    sigma * m.angular + p.angular.cross(&m.angular) + p.linear.cross(&m.linear) * 2.0
}

/// The symmetric part `Σ` of one body's `B = (v ×*) I − I (v ×) + (· ×* I v)` for a world
/// inertia `(m, h, Ī)` and velocity `v = [w; u]`: `[w]× Ī + ([w]× Ī)ᵀ − (u hᵀ + h uᵀ) + 2 (u·h) 1`.
#[inline(always)]
fn b_sigma(inertia: &Inertia, v: &Motion) -> Matrix3<f64> {
    let (w, u, h) = (&v.angular, &v.linear, &inertia.first_moment);
    let wi = skew(w) * inertia.rotational;
    let d = 2.0 * u.dot(h);
    let mut s = wi + wi.transpose() - (u * h.transpose() + h * u.transpose());
    s[(0, 0)] += d;
    s[(1, 1)] += d;
    s[(2, 2)] += d;
    s
}

/// One column's contribution to a row: `(∂τ_r/∂q_c, ∂τ_r/∂q̇_c, H_rc)` for the row's
/// `P = I^C S`, `Q_ω` and the column's `S`, `Ψ̇`, `Ψ̈`.
#[inline(always)]
fn row_entry(
    p: &Force,
    q_w: &Vector3<f64>,
    s: &Motion,
    psi_d: &Motion,
    psi_dd: &Motion,
) -> (f64, f64, f64) {
    (
        psi_dd.dot(p) + q_w.dot(&psi_d.angular),
        2.0 * psi_d.dot(p) + q_w.dot(&s.angular),
        s.dot(p),
    )
}

/// The four dot products `(m·P, m·G, m·K, m_ω·Q_ω)` of a motion `m` with the columns of
/// `cols` (row t of `cols` holds component t of `P`, `G`, `K` and of `(Q_ω, 0)`): six
/// broadcasts and six fused multiply-adds on one register of four.
#[inline(always)]
fn dots4(m: &Motion, cols: &[[f64; 4]; 6]) -> [f64; 4] {
    let x = [
        m.angular.x,
        m.angular.y,
        m.angular.z,
        m.linear.x,
        m.linear.y,
        m.linear.z,
    ];
    let mut acc = [0.0; 4];
    for (x, col) in x.iter().zip(cols) {
        for (a, c) in acc.iter_mut().zip(col) {
            *a = x.mul_add(*c, *a);
        }
    }
    acc
}

/// The rows of [`dots4`]'s `cols` for `P`, `G`, `K` and `Q_ω`.
#[inline(always)]
fn columns(p: &Force, g: &Force, k: &Force, q_w: &Vector3<f64>) -> [[f64; 4]; 6] {
    let mut cols = [[0.0; 4]; 6];
    for t in 0..3 {
        cols[t] = [p.angular[t], g.angular[t], k.angular[t], q_w[t]];
        cols[t + 3] = [p.linear[t], g.linear[t], k.linear[t], 0.0];
    }
    cols
}

/// Writes `value` at `(r, c)` of the nv × nv matrix `m` stored with strides `(row, column)`:
/// `(1, nv)` column-major, `(nv, 1)` row-major.
#[inline(always)]
fn put(m: &mut [f64], (rs, cs): (usize, usize), r: usize, c: usize, value: f64) {
    debug_assert!(r * rs + c * cs < m.len());
    // SAFETY: r, c < nv, the strides are (1, nv) or (nv, 1) and m has nv² entries (checked
    // once by the caller).
    unsafe { *m.get_unchecked_mut(r * rs + c * cs) = value };
}

/// The two passes; the caller has checked the lengths and that `data` is for `model`.
pub(crate) fn rnea_derivatives_dispatch(
    model: &Model,
    data: &mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    f_ext: Option<&[Force]>,
) {
    rnea_derivatives_passes(model, data, q, qd, qdd, f_ext, Output::Data);
}

/// Where [`rnea_derivatives_passes`] writes `∂τ/∂q`, `∂τ/∂q̇` and H.
pub(crate) enum Output<'o> {
    /// `data`'s matrices.
    Data,
    /// `data`'s matrices, after the CRBA and a [`forward_pass`] (with [`add_accelerations`]) at
    /// the q̈ wanted: only the backward pass runs, H kept.
    DataAfterForward,
    /// `[∂τ/∂q, ∂τ/∂q̇, H]` row-major one after the other (3·nv² values: the batch's layout).
    #[cfg_attr(not(feature = "std"), allow(dead_code))] // the batch module needs std
    RowMajor(&'o mut [f64]),
}

multiversion! {
    /// The two passes, into `output`.
    pub(crate) fn rnea_derivatives_passes(
        model: &Model,
        data: &mut Data,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        f_ext: Option<&[Force]>,
        output: Output<'_>,
    ) {
        match output {
            Output::DataAfterForward => {}
            Output::Data | Output::RowMajor(_) => {
                update_transforms(model, data, q);
                forward_pass(model, data, qd, Some(qdd), f_ext);
            }
        }
        backward_pass(model, data, output);
    }
}

/// Root to leaves, in world coordinates: every body's pose, `Sᵢ`, `vᵢ`, `aᵢ`, `fᵢ`, `Ψ̇ᵢ`,
/// `Ψ̈ᵢ`, `Σᵢ`, `pᵢ` and world inertia into `data.derivatives` (and the floating base's), from
/// `data.x_up` and `data.base_pose` (set by the caller). `qdd = None` is q̈ = 0: then `fᵢ` are
/// the bias forces and `aᵢ`, `Ψ̈ᵢ` those of q̈ = 0 (see [`add_accelerations`]).
#[inline(always)]
pub(crate) fn forward_pass(
    model: &Model,
    data: &mut Data,
    qd: &[f64],
    qdd: Option<&[f64]>,
    f_ext: Option<&[Force]>,
) {
    let nv0 = model.base_nv();
    let (fe0, fe) = split_f_ext(model, f_ext);
    let (qd0, qd) = qd.split_at(nv0);
    // q̈ = 0 (the bias) where none is given: the products with it are left out.
    let (qdd0, qdd) = qdd.map_or((&[][..], &[][..]), |x| x.split_at(nv0));
    let g = Motion::new(Vector3::zeros(), -model.gravity);
    let ws = &mut data.derivatives;
    // The root: a fixed base (world, v = 0, a = −a_g), or the floating base, a six-column
    // joint on the world whose world subspace is Ad(pose) (Ψ̇ = 0, Ψ̈ = −a_g × S).
    let base_pose = data.base_pose;
    let (v0, a0) = if nv0 > 0 {
        let x = base_pose.to_transform();
        let vb = x.inverse_apply_motion(&motion_of(qd0));
        let ab = if qdd0.is_empty() {
            Motion::ZERO
        } else {
            x.inverse_apply_motion(&motion_of(qdd0))
        };
        let r = &base_pose.rotation;
        for l in 0..3 {
            let e = r.column(l).into_owned();
            ws.base_s[l] = Motion::new(e, base_pose.translation.cross(&e));
            ws.base_s[l + 3] = Motion::new(Vector3::zeros(), e);
        }
        for l in 0..6 {
            ws.base_psi_dd[l] = g.cross_motion(&ws.base_s[l]);
            ws.base_psi_v[l] = vb.cross_motion(&ws.base_s[l]);
        }
        let inertia = model.root_inertia.transform_to_parent(&x);
        let (v, a) = (vb, ab + g);
        let h = inertia.mul_motion(&v);
        ws.base_f = inertia.mul_motion(&a) + v.cross_force(&h) - x.transpose_apply_force(&fe0);
        ws.base_sigma = b_sigma(&inertia, &v);
        ws.base_p = h;
        ws.base_ic = inertia;
        (v, a)
    } else {
        (Motion::ZERO, g)
    };
    for (i, body) in model.bodies.iter().enumerate() {
        let p = model.parents[i];
        let local = data.x_up[i].to_pose();
        let (pose, vp, ap) = if p != NO_PARENT {
            (ws.pose[p].compose(&local), ws.v[p], ws.a[p])
        } else {
            (base_pose.compose(&local), v0, a0)
        };
        let s = body.joint.subspace_at(&pose);
        let v = vp + s * qd[i];
        let psi_d = vp.cross_motion(&s);
        let psi_dd = ap.cross_motion(&s) + vp.cross_motion(&psi_d);
        let a = match qdd.get(i) {
            Some(&qddi) => ap + s * qddi + psi_d * qd[i],
            None => ap + psi_d * qd[i],
        };
        let x = pose.to_transform();
        let inertia = body.inertia.transform_to_parent(&x);
        let h = inertia.mul_motion(&v);
        let mut f = inertia.mul_motion(&a) + v.cross_force(&h);
        if let Some(fe) = fe {
            f -= x.transpose_apply_force(&fe[i]);
        }
        ws.pose[i] = pose;
        ws.v[i] = v;
        ws.a[i] = a;
        ws.f[i] = f;
        ws.s[i] = s;
        ws.psi_d[i] = psi_d;
        ws.psi_dd[i] = psi_dd;
        ws.sigma[i] = b_sigma(&inertia, &v);
        ws.p[i] = h;
        ws.ic[i] = inertia;
    }
}

/// Adds what q̈ changes to a [`forward_pass`] run with q̈ = 0: with `Δa_i = Δa_λ + S_i q̈_i`
/// (world coordinates, additive; `Δa` of the floating base `Ad(pose)` of its q̈), `aᵢ += Δaᵢ`,
/// `Ψ̈ᵢ += Δa_λ × Sᵢ` and `fᵢ += Iᵢ Δaᵢ` (the base's force too). `data.a` holds the `Δaᵢ`.
#[inline(always)]
pub(crate) fn add_accelerations(model: &Model, data: &mut Data, qdd: &[f64]) {
    let nv0 = model.base_nv();
    let ws = &mut data.derivatives;
    let (qdd0, qdd) = qdd.split_at(nv0);
    let da0 = if nv0 > 0 {
        let da = data
            .base_pose
            .to_transform()
            .inverse_apply_motion(&motion_of(qdd0));
        ws.base_f += ws.base_ic.mul_motion(&da);
        da
    } else {
        Motion::ZERO
    };
    let da = &mut data.a[..];
    assert!(da.len() == qdd.len() && ws.s.len() == qdd.len());
    for (i, &qddi) in qdd.iter().enumerate() {
        let p = model.parents[i];
        let dap = if p != NO_PARENT { da[p] } else { da0 };
        let s = ws.s[i];
        ws.psi_dd[i] += dap.cross_motion(&s);
        let dai = dap + s * qddi;
        ws.a[i] += dai;
        ws.f[i] += ws.ic[i].mul_motion(&dai);
        da[i] = dai;
    }
}

/// `τ(q, q̇, 0)` = C (with the external forces) from a [`forward_pass`] run with q̈ = 0:
/// `Cᵢ = Sᵢ·Fᵢ` with `Fᵢ = Σ_{k⪰i} f_k` (world coordinates; `data.f` holds the sums), the base
/// rows `S_base,l·F_base`; into `c` (nv).
#[inline(always)]
pub(crate) fn bias_torques(model: &Model, data: &mut Data, c: &mut [f64]) {
    let nv0 = model.base_nv();
    let ws = &data.derivatives;
    let sum = &mut data.f[..];
    sum.copy_from_slice(&ws.f);
    let mut base = ws.base_f;
    for i in (0..sum.len()).rev() {
        let fi = sum[i];
        c[nv0 + i] = ws.s[i].dot(&fi);
        let p = model.parents[i];
        if p != NO_PARENT {
            sum[p] += fi;
        } else {
            base += fi;
        }
    }
    for (c, s) in c[..nv0].iter_mut().zip(&ws.base_s) {
        *c = s.dot(&base);
    }
}

/// Leaves to root: the entries of `∂τ/∂q`, `∂τ/∂q̇` (and H unless `DataAfterForward`) into
/// `output`, and τ into `data.tau`, from a [`forward_pass`] at the q̈ wanted.
#[inline(always)]
fn backward_pass(model: &Model, data: &mut Data, output: Output<'_>) {
    let after_crba = matches!(output, Output::DataAfterForward);
    let n = model.bodies().len();
    let nv = model.nv();
    let nv0 = model.base_nv();
    let ws = &mut data.derivatives;
    let (anc, off) = (&model.ancestors[..], &model.ancestor_offset[..]);
    // Into `data` (column-major), or into `out`: `[∂τ/∂q, ∂τ/∂q̇, H]` row-major, one after
    // the other (the batch's layout, written in place).
    // Joints on different branches do not interact: those entries are zero. The same
    // entries are written at every call, so in `data`'s own matrices (zero when made, written
    // by this function only) the others stay zero; `out` is cleared first.
    let (dq, dqd, h, st) = match output {
        Output::RowMajor(out) => {
            out.fill(0.0);
            let (dq, rest) = out.split_at_mut(nv * nv);
            let (dqd, h) = rest.split_at_mut(nv * nv);
            (dq, dqd, h, (nv, 1))
        }
        Output::Data | Output::DataAfterForward => (
            ws.dtau_dq.as_mut_slice(),
            ws.dtau_dqd.as_mut_slice(),
            data.mass_matrix.as_mut_slice(),
            (1, nv),
        ),
    };
    assert!(dq.len() == nv * nv && dqd.len() == nv * nv && h.len() == nv * nv);
    // The mass matrix is written by other algorithms too.
    if !after_crba && st == (1, nv) {
        h.fill(0.0);
    }
    for i in (0..n).rev() {
        let r = i + nv0;
        let (s_i, ic, sigma, p_i, f_i) = (ws.s[i], ws.ic[i], ws.sigma[i], ws.p[i], ws.f[i]);
        let pf = ic.mul_motion(&s_i);
        let q_w = bt_mul(&sigma, &p_i, &s_i);
        data.tau[r] = s_i.dot(&f_i);
        // Column i below its ancestors (i a descendant of each row j).
        let gc = s_i.cross_force(&f_i)
            + ic.mul_motion(&ws.psi_dd[i])
            + b_mul(&sigma, &p_i, &ws.psi_d[i]);
        let kc = ic.mul_motion(&ws.psi_d[i]) * 2.0 + b_mul(&sigma, &p_i, &s_i);
        // Row i over i and its ancestors j.
        let (a, b, c) = row_entry(&pf, &q_w, &s_i, &ws.psi_d[i], &ws.psi_dd[i]);
        put(dq, st, r, r, a);
        put(dqd, st, r, r, b);
        if !after_crba {
            put(h, st, r, r, c);
        }
        // Per ancestor j: S_j and Ψ̇_j against P, G, K, Q_ω at once (`dots4`), Ψ̈_j·P alone.
        let cols = columns(&pf, &gc, &kc, &q_w);
        for &j in &anc[off[i]..off[i + 1]] {
            let cj = j + nv0;
            let sd = dots4(&ws.s[j], &cols);
            let pd = dots4(&ws.psi_d[j], &cols);
            let pdd = ws.psi_dd[j].dot(&pf);
            put(dq, st, r, cj, pdd + pd[3]);
            put(dqd, st, r, cj, 2.0 * pd[0] + sd[3]);
            if !after_crba {
                put(h, st, r, cj, sd[0]);
                put(h, st, cj, r, sd[0]);
            }
            put(dq, st, cj, r, sd[1]);
            put(dqd, st, cj, r, sd[2]);
        }
        // The floating base is an ancestor of every joint.
        for l in 0..nv0 {
            let s_l = &ws.base_s[l];
            put(dq, st, r, l, ws.base_psi_dd[l].dot(&pf));
            put(
                dqd,
                st,
                r,
                l,
                ws.base_psi_v[l].dot(&pf) + q_w.dot(&s_l.angular),
            );
            if !after_crba {
                let c = s_l.dot(&pf);
                put(h, st, r, l, c);
                put(h, st, l, r, c);
            }
            put(dq, st, l, r, s_l.dot(&gc));
            put(dqd, st, l, r, s_l.dot(&kc));
        }
        let p = model.parents[i];
        if p != NO_PARENT {
            ws.ic[p] += ic;
            ws.sigma[p] += sigma;
            ws.p[p] += p_i;
            ws.f[p] += f_i;
        } else if nv0 > 0 {
            ws.base_ic += ic;
            ws.base_sigma += sigma;
            ws.base_p += p_i;
            ws.base_f += f_i;
        }
    }
    if nv0 > 0 {
        let (ic, sigma, p_b, f_b) = (ws.base_ic, ws.base_sigma, ws.base_p, ws.base_f);
        for l in 0..6 {
            let s_l = ws.base_s[l];
            let pf = ic.mul_motion(&s_l);
            let q_w = bt_mul(&sigma, &p_b, &s_l);
            data.tau[l] = s_l.dot(&f_b);
            for k in 0..6 {
                let s_k = &ws.base_s[k];
                put(dq, st, l, k, ws.base_psi_dd[k].dot(&pf));
                put(
                    dqd,
                    st,
                    l,
                    k,
                    ws.base_psi_v[k].dot(&pf) + q_w.dot(&s_k.angular),
                );
                if !after_crba {
                    put(h, st, l, k, s_k.dot(&pf));
                }
            }
        }
    }
}
