//! Position-only inverse kinematics of one 4-DoF arm with a joint-limit null-space term, its
//! analytic time derivative, and the second-order Taylor step (see the module overview of
//! [`crate::dance`] for the equations).
use nalgebra::{DMatrix, Matrix3, Matrix3x4, Matrix4, Matrix4x3, SymmetricEigen, Vector3, Vector4};
use spatial::{forward_kinematics, point_jacobian, pose_of, Data, Location, Model};

/// The numbers that parametrise the IK law.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Gains {
    /// Position feedback gain K (1/s).
    pub k: f64,
    /// Joint-limit gain k_l (rad²/s).
    pub kl: f64,
    /// Damping λ of the pseudo-inverse (m); 0 = Moore–Penrose.
    pub damping: f64,
}

/// One arm: its four joints (a chain from the root) and its hand frame.
#[derive(Clone, Debug)]
pub(crate) struct Arm {
    pub joints: [usize; 4],
    pub hand: Location,
    pub mid: [f64; 4],
    pub inv_range2: [f64; 4],
}

/// The arm's rates at one instant.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ArmRates {
    pub qd: Vector4<f64>,
    pub qdd: Vector4<f64>,
    /// Hand position k(q) (m).
    pub position: Vector3<f64>,
    /// Smallest singular value of the 3 × 4 position Jacobian (m).
    pub sigma_min: f64,
}

/// Why the rates could not be computed.
#[derive(Clone, Copy, Debug)]
pub(crate) enum RateError {
    /// `J Jᵀ + λ² I` is not invertible (or σ_min ≤ 1e-9 with λ = 0).
    Singular(f64),
}

impl Arm {
    /// Checks that `joints` form a chain from the root ending at the hand frame's body, and reads
    /// the limits.
    pub fn new(model: &Model, names: &[&str; 4], hand: &str) -> Result<Arm, String> {
        let mut joints = [0; 4];
        for (k, name) in names.iter().enumerate() {
            joints[k] = model
                .joint_index(name)
                .ok_or_else(|| format!("no joint {name}"))?;
            let parent = model.parent(joints[k]);
            let expected = if k == 0 { None } else { Some(joints[k - 1]) };
            if parent != expected {
                return Err(format!(
                    "joint {name} is not the child of the previous arm joint"
                ));
            }
        }
        let loc = model
            .locate(hand)
            .ok_or_else(|| format!("no frame {hand}"))?;
        let body = match loc {
            Location::Frame(f) => model.frames()[f].body,
            Location::Body(b) => Some(b),
            Location::Root => None,
        };
        if body != Some(joints[3]) {
            return Err(format!("{hand} is not on the last arm body"));
        }
        let mut mid = [0.0; 4];
        let mut inv_range2 = [0.0; 4];
        for k in 0..4 {
            let [lo, hi] = model.bodies()[joints[k]]
                .limits
                .position
                .ok_or_else(|| format!("joint {} has no position limits", names[k]))?;
            mid[k] = 0.5 * (lo + hi);
            inv_range2[k] = 1.0 / ((hi - lo) * (hi - lo));
        }
        Ok(Arm {
            joints,
            hand: loc,
            mid,
            inv_range2,
        })
    }

    /// `q̇` and `q̈` of this arm from the IK law, after `forward_kinematics(model, data, q)`.
    /// `j6` is a 6 × n scratch matrix. `target` = (x_d, ẋ_d, ẍ_d).
    #[allow(clippy::too_many_arguments)]
    pub fn rates(
        &self,
        model: &Model,
        data: &Data,
        j6: &mut DMatrix<f64>,
        q: &[f64],
        target: &[[f64; 3]; 3],
        gains: Gains,
    ) -> Result<ArmRates, RateError> {
        let p = pose_of(model, data, self.hand).translation;
        point_jacobian(model, data, self.hand, &p, j6);
        let mut jac = Matrix3x4::zeros();
        let mut axis = [Vector3::zeros(); 4];
        let mut origin = [Vector3::zeros(); 4];
        for (c, &j) in self.joints.iter().enumerate() {
            for r in 0..3 {
                jac[(r, c)] = j6[(r + 3, j)];
                axis[c][r] = j6[(r, j)];
            }
            origin[c] = data.body_poses()[j].translation;
        }
        let qa = Vector4::from_fn(|c, _| q[self.joints[c]]);
        let w = Vector4::from(self.inv_range2);
        let mid = Vector4::from(self.mid);
        let [xd, xd_dot, xd_ddot] = target.map(Vector3::from);

        let jjt = jac * jac.transpose();
        let sigma_min = SymmetricEigen::new(jjt).eigenvalues.min().max(0.0).sqrt();
        let a = jjt + Matrix3::identity() * (gains.damping * gains.damping);
        if gains.damping == 0.0 && sigma_min <= 1e-9 {
            return Err(RateError::Singular(sigma_min));
        }
        let a_inv = a.try_inverse().ok_or(RateError::Singular(sigma_min))?;
        let jp: Matrix4x3<f64> = jac.transpose() * a_inv;
        let null: Matrix4<f64> = Matrix4::identity() - jp * jac;

        // q̇ = J⁺ (ẋ_d + K e) + (I − J⁺J) q̇₀,  q̇₀ = −k_l W (q − q̄).
        let v = xd_dot + gains.k * (xd - p);
        let z = -gains.kl * w.component_mul(&(qa - mid));
        let qd = jp * v + null * z;

        // Time derivative along the motion.
        let p_dot = jac * qd;
        let mut jac_dot = Matrix3x4::zeros();
        let mut omega = Vector3::zeros(); // angular velocity of the current body
        for c in 0..4 {
            omega += axis[c] * qd[c];
            let mut o_dot = Vector3::zeros();
            for i in 0..c {
                o_dot += axis[i].cross(&(origin[c] - origin[i])) * qd[i];
            }
            let axis_dot = omega.cross(&axis[c]);
            let col = axis_dot.cross(&(p - origin[c])) + axis[c].cross(&(p_dot - o_dot));
            jac_dot.set_column(c, &col);
        }
        let a_dot = jac_dot * jac.transpose() + jac * jac_dot.transpose();
        let jp_dot = jac_dot.transpose() * a_inv - jp * a_dot * a_inv;
        let v_dot = xd_ddot + gains.k * (xd_dot - p_dot);
        let z_dot = -gains.kl * w.component_mul(&qd);
        let null_dot = -(jp_dot * jac + jp * jac_dot);
        let qdd = jp_dot * v + jp * v_dot + null_dot * z + null * z_dot;

        Ok(ArmRates {
            qd,
            qdd,
            position: p,
            sigma_min,
        })
    }
}

/// Both arms' rates at `(q, targets)`: runs forward kinematics, fills `qd`, `qdd` (model order;
/// joints of neither arm get 0) and returns the arms' rates.
#[allow(clippy::too_many_arguments)]
pub(crate) fn body_rates(
    model: &Model,
    data: &mut Data,
    j6: &mut DMatrix<f64>,
    arms: &[Arm; 2],
    q: &[f64],
    targets: &[[[f64; 3]; 3]; 2],
    gains: Gains,
    qd: &mut [f64],
    qdd: &mut [f64],
) -> Result<[ArmRates; 2], (usize, RateError)> {
    forward_kinematics(model, data, q);
    qd.fill(0.0);
    qdd.fill(0.0);
    let mut out = [None, None];
    for (side, arm) in arms.iter().enumerate() {
        let r = arm
            .rates(model, data, j6, q, &targets[side], gains)
            .map_err(|e| (side, e))?;
        for c in 0..4 {
            qd[arm.joints[c]] = r.qd[c];
            qdd[arm.joints[c]] = r.qdd[c];
        }
        out[side] = Some(r);
    }
    Ok([out[0].unwrap(), out[1].unwrap()])
}

/// The second-order Taylor step `q ← q + h q̇ + h²/2 q̈`.
pub(crate) fn taylor_step(q: &mut [f64], qd: &[f64], qdd: &[f64], h: f64) {
    for i in 0..q.len() {
        q[i] += h * qd[i] + 0.5 * h * h * qdd[i];
    }
}
