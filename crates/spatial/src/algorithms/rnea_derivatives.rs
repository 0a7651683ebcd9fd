//! Analytical derivatives of inverse dynamics: `∂τ/∂q`, `∂τ/∂q̇` and `∂τ/∂q̈ = H`, in one
//! forward and one backward pass over the tree (the world-frame recursion of Carpentier &
//! Mansard, RSS 2018, derived here in Featherstone's notation).
//!
//! `τ = ID(q, q̇, q̈, f_ext)`; the three results are nv × nv (n × n for a fixed base), row r the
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
//! 6-vector dot products after O(n) 6 × 6 work.
//!
//! `∂τ/∂q̈ = H` is computed by the same pass (no separate CRBA) and written to the mass matrix
//! of `Data`. The derivative with respect to the external forces needs no algorithm:
//! `τ` is affine in them, `∂τ/∂f_ext,k = −J_kᵀ` with `J_k` the 6 × n Jacobian of body k in
//! body-k coordinates (`f_ext,k` is given in body k's frame; world-frame
//! [`frame_jacobian`](crate::frame_jacobian) columns rotated by body k's pose).
use super::{check_len, multiversion, update_transforms};
use crate::algebra::{Force, Motion};
use crate::data::Data;
use crate::model::{Model, NO_PARENT};
use crate::workspaces::derivatives::DerivativeWorkspace;
use nalgebra::{DMatrix, Matrix3, Matrix6, Vector3, Vector6};

/// Three nv × nv results borrowed from a [`Data`]: `(∂τ/∂q, ∂τ/∂q̇, H)` or
/// `(∂q̈/∂q, ∂q̈/∂q̇, H⁻¹)`.
pub type DerivativeMatrices<'d> = (&'d DMatrix<f64>, &'d DMatrix<f64>, &'d DMatrix<f64>);

/// The owned form of [`DerivativeMatrices`] (the allocating functions).
pub type OwnedDerivativeMatrices = (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>);

impl Data {
    /// `∂τ/∂q` of the last [`rnea_derivatives`] (nv × nv; row = torque, column = coordinate).
    /// [`aba_derivatives`](crate::aba_derivatives) leaves it at the ABA acceleration.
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

/// `m × ·` as a 6 × 6 matrix: `[[ω]× 0; [v]× [ω]×]`.
#[inline(always)]
fn motion_cross_matrix(m: &Motion) -> Matrix6<f64> {
    let (w, v) = (skew3(&m.angular), skew3(&m.linear));
    let mut x = Matrix6::zeros();
    x.fixed_view_mut::<3, 3>(0, 0).copy_from(&w);
    x.fixed_view_mut::<3, 3>(3, 3).copy_from(&w);
    x.fixed_view_mut::<3, 3>(3, 0).copy_from(&v);
    x
}

#[inline(always)]
fn skew3(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

#[inline(always)]
fn motion(v: &Vector6<f64>) -> Motion {
    Motion::from_vector(v)
}

/// `B = (v ×*) I − I (v ×) + (m ↦ m ×* (I v))`, with `I` the 6 × 6 inertia.
#[inline(always)]
fn b_matrix(v: &Motion, i: &Matrix6<f64>) -> Matrix6<f64> {
    let vx = motion_cross_matrix(v);
    // (v ×*) = −(v ×)ᵀ.
    let mut b = -(vx.transpose() * i) - i * vx;
    // m ×* h = [m_ω × h_n + m_v × h_f; m_ω × h_f] = [−[h_n]× m_ω − [h_f]× m_v; −[h_f]× m_ω].
    let h = i * v.to_vector();
    let hn = skew3(&Vector3::new(h[0], h[1], h[2]));
    let hf = skew3(&Vector3::new(h[3], h[4], h[5]));
    let mut top_left = b.fixed_view_mut::<3, 3>(0, 0);
    top_left -= hn;
    let mut top_right = b.fixed_view_mut::<3, 3>(0, 3);
    top_right -= hf;
    let mut bottom_left = b.fixed_view_mut::<3, 3>(3, 0);
    bottom_left -= hf;
    b
}

/// The derivatives of inverse dynamics at `(q, q̇, q̈)` with optional external forces (one per
/// body, body coordinates, as for [`rnea`](crate::rnea)): returns `(∂τ/∂q, ∂τ/∂q̇, H)`, each
/// nv × nv (`∂τ/∂q̈ = H`), kept in `data` (also [`Data::dtau_dq`], [`Data::dtau_dqd`],
/// [`Data::mass_matrix`]); `data.tau()` holds `τ` itself. Allocates nothing.
///
/// For a floating-base model the derivative with respect to q is meant in the tangent space
/// (nv columns); this version handles fixed-base models (it panics on a floating base).
pub fn rnea_derivatives<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
    f_ext: Option<&[Force]>,
) -> DerivativeMatrices<'d> {
    data.check(model, "rnea_derivatives");
    check_len(model, "q", q.len());
    check_len(model, "qd", qd.len());
    check_len(model, "qdd", qdd.len());
    if let Some(f) = f_ext {
        assert!(
            f.len() == model.bodies().len(),
            "f_ext has length {}, the model has {} bodies",
            f.len(),
            model.bodies().len()
        );
    }
    assert!(
        !model.is_floating(),
        "rnea_derivatives: floating-base models are not supported yet"
    );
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

multiversion! {
    /// The two passes; the caller has checked the lengths and that `data` is for `model`.
    pub(crate) fn rnea_derivatives_dispatch(
        model: &Model,
        data: &mut Data,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        f_ext: Option<&[Force]>,
    ) {
        let n = model.bodies().len();
        update_transforms(model, data, q);
        let a0 = Motion::new(Vector3::zeros(), -model.gravity);
        let ws = &mut data.derivatives;
        for (i, body) in model.bodies.iter().enumerate() {
            let p = model.parents[i];
            let x = &data.x_up[i];
            let local = x.to_pose();
            let (pose, vp, ap) = if p != NO_PARENT {
                (ws.pose[p].compose(&local), ws.v[p], ws.a[p])
            } else {
                (local, Motion::ZERO, a0)
            };
            let joint = &body.joint;
            let s = joint.subspace_at(&pose);
            let v = vp + s * qd[i];
            let psi_d = vp.cross_motion(&s);
            let psi_dd = ap.cross_motion(&s) + vp.cross_motion(&psi_d);
            let a = ap + s * qdd[i] + psi_d * qd[i];
            // World inertia: X_up chain gives the world → body transform of `pose`.
            let inertia = body.inertia.transform_to_parent(&pose.to_transform());
            let im = inertia.to_matrix();
            let mut f = inertia.mul_motion(&a) + v.cross_force(&inertia.mul_motion(&v));
            if let Some(fe) = f_ext {
                f -= pose.to_transform().transpose_apply_force(&fe[i]);
            }
            ws.pose[i] = pose;
            ws.v[i] = v;
            ws.a[i] = a;
            ws.f[i] = f;
            ws.s[i] = s.to_vector();
            ws.psi_d[i] = psi_d.to_vector();
            ws.psi_dd[i] = psi_dd.to_vector();
            ws.bc[i] = b_matrix(&v, &im);
            ws.ic[i] = im;
        }
        let (anc, off) = (&model.ancestors[..], &model.ancestor_offset[..]);
        let h = &mut data.mass_matrix;
        // Joints on different branches do not interact: those entries stay zero.
        ws.dtau_dq.fill(0.0);
        ws.dtau_dqd.fill(0.0);
        h.fill(0.0);
        for i in (0..n).rev() {
            let r = model.v_index(i);
            let s_i = ws.s[i];
            let p_i = ws.ic[i] * s_i;
            let q_i = ws.bc[i].tr_mul(&s_i);
            let f_i = ws.f[i];
            data.tau[r] = s_i.dot(&f_i.to_vector());
            // Column i below its ancestors (i a descendant of each row j).
            let g = motion(&s_i).cross_force(&f_i).to_vector()
                + ws.ic[i] * ws.psi_dd[i]
                + ws.bc[i] * ws.psi_d[i];
            let k = ws.ic[i] * ws.psi_d[i] * 2.0 + ws.bc[i] * s_i;
            // Row i over i and its ancestors j.
            let row = |j: usize, ws: &mut DerivativeWorkspace, h: &mut DMatrix<f64>| {
                let c = model.v_index(j);
                let (s_j, pd, pdd) = (ws.s[j], ws.psi_d[j], ws.psi_dd[j]);
                ws.dtau_dq[(r, c)] = p_i.dot(&pdd) + q_i.dot(&pd);
                ws.dtau_dqd[(r, c)] = 2.0 * p_i.dot(&pd) + q_i.dot(&s_j);
                let hij = p_i.dot(&s_j);
                h[(r, c)] = hij;
                h[(c, r)] = hij;
            };
            row(i, ws, h);
            for &j in &anc[off[i]..off[i + 1]] {
                row(j, ws, h);
                let c = model.v_index(j);
                let s_j = ws.s[j];
                ws.dtau_dq[(c, r)] = s_j.dot(&g);
                ws.dtau_dqd[(c, r)] = s_j.dot(&k);
            }
            let p = model.parents[i];
            if p != NO_PARENT {
                let (ic, bc) = (ws.ic[i], ws.bc[i]);
                ws.ic[p] += ic;
                ws.bc[p] += bc;
                ws.f[p] += f_i;
            }
        }
    }
}
