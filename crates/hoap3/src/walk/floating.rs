//! The walk in floating-base coordinates (`hoap3-floating`: free-flyer at WAIST), with the
//! velocities and accelerations of the generator's own kinematics.
//!
//! # What the generator fixes, and its derivatives
//!
//! At every sample the whole-body IK ([`leg_ik`](super::leg_ik)) solves the posture `q` and the
//! pelvis position `p` from three kinds of targets, each an explicit function of time:
//!
//! - both soles level at the planned positions `f_s(t)` (at rest on a foothold, or on the swing
//!   path `f₀ + (f₁ − f₀) s(τ)`, `z = h b(τ)` of [`swing`](super::swing));
//! - the whole-body CoM at the cart's `c(t) = (x(t), y(t), z_c)` (preview controller: the cart
//!   path has exact velocity and acceleration at each sample);
//! - the pelvis level (constant orientation `R₀`), the hip yaws, chest, head and arms constant.
//!
//! Differentiating these constraints gives the velocity and acceleration exactly (no numerical
//! differentiation). With `x` = the 13 free rates (the pelvis velocity `v_b = R₀ᵀ ṗ` in the base
//! frame and the 10 leg joints below the hip yaws), the base angular velocity and every other
//! rate zero, and the floating model's LOCAL_WORLD_ALIGNED sole Jacobians `J_s` (6 × 29) and CoM
//! Jacobian `J_c` (3 × 29, the linear rows of the centroidal momentum matrix over `m`):
//!
//! ```text
//! [J_R; J_L; J_c]|_x  x      = [0; ḟ_R;  0; ḟ_L;  ċ]                    (15 × 13)
//! [J_R; J_L; J_c]|_x  x_acc  = [0; f̈_R;  0; f̈_L;  c̈] − [J̇_R v; J̇_L v; J̇_c v]
//! ```
//!
//! (`J̇ v` from the engine: the soles' classical accelerations and the CoM acceleration at
//! `q̈ = 0`). The 15 equations have rank 13 (a level sole's yaw rate follows from its pitch
//! rate when the hip yaw is fixed); they are consistent, and are solved by least squares
//! (Householder QR) to rounding (residual ≈ 1e-15).
//! So the soles on the ground have world velocity and acceleration zero to rounding (test
//! `floating_walk_keeps_the_soles_in_contact_still`: 1e-9), and the CoM height is constant
//! (`z̈_CoM` = 0, so `Σ f_z = m g`).
//!
//! The joint positions are those of `data/walk.csv` (the same IK postures); the joint rates
//! differ from that file's spline derivatives by the spline's `O(T²)` error (measured by the
//! test). The base columns follow the model's conventions: `q = [x y z qx qy qz qw]` (WAIST in
//! the world), `v = [ω; v]` and `q̈` in the WAIST frame (here `ω = 0`, so `v = R₀ᵀ ṗ` and the
//! base's `q̈` linear part is `R₀ᵀ p̈`).
use super::footsteps::FootstepPlan;
use super::gait::{walk, GaitParams, WalkError, WalkResult};
use super::leg_ik::WholeBodyIk;
use crate::contacts::Contacts;
use crate::models::{hoap3_floating, BuiltinError, LEFT_LEG, RIGHT_LEG};
use nalgebra::{DMatrix, DVector, Vector3};
use rigidtree_trajectory as tc;
use spatial::model::configuration::rotation_to_quaternion;
use spatial::{
    ccrba, centroidal_momentum_rate, forward_kinematics, frame_classical_acceleration,
    frame_kinematics, jacobian, Data, Model, ReferenceFrame,
};
use std::io::{self, Write};

/// The walk for `hoap3-floating`: one row per output sample.
#[derive(Clone, Debug, PartialEq)]
pub struct FloatingWalk {
    /// Sample times (s).
    pub time: Vec<f64>,
    /// Configurations (nq = 30, the model's `configuration_names` order).
    pub q: Vec<Vec<f64>>,
    /// Velocities (nv = 29, `velocity_names` order).
    pub v: Vec<Vec<f64>>,
    /// Accelerations (nv = 29).
    pub qdd: Vec<Vec<f64>>,
    /// The soles on the ground.
    pub contacts: Vec<Contacts>,
}

impl FloatingWalk {
    /// Number of rows.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// True without rows.
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    /// Writes the walk in the project's trajectory CSV format for `model` (`hoap3-floating`):
    /// `time`, `contacts` (`R_FOOT`, `L_FOOT` or `R_FOOT+L_FOOT`), then `q:` of the
    /// configuration names, `qd:` and `qdd:` of the velocity names; numbers in their shortest
    /// round-trip form, `\n` endings.
    pub fn to_csv<W: Write>(&self, model: &Model, writer: W) -> io::Result<()> {
        let (cn, vn) = (model.configuration_names(), model.velocity_names());
        let layout = tc::OutputLayout::with_names(&[
            (tc::Q, &cn[..]),
            (tc::QD, &vn[..]),
            (tc::QDD, &vn[..]),
        ])
        .with_time(true)
        .with_contacts(true);
        let invalid = |e: tc::Error| match e {
            tc::Error::Io { source, .. } => source,
            other => io::Error::new(io::ErrorKind::InvalidData, other.to_string()),
        };
        let mut out = tc::TrajectoryWriter::new(writer, "trajectory", layout).map_err(invalid)?;
        let n = self.len();
        let flat = |rows: &[Vec<f64>]| rows.concat();
        let (q, v, a) = (flat(&self.q), flat(&self.v), flat(&self.qdd));
        let contacts: Vec<String> = self.contacts.iter().map(|c| c.field().into()).collect();
        out.write_rows_with_contacts(n, Some(&self.time), None, Some(&contacts), &[&q, &v, &a])
            .map_err(invalid)?;
        out.finish().map_err(invalid)?;
        Ok(())
    }

    /// [`to_csv`](Self::to_csv) into a byte vector.
    ///
    /// # Panics
    /// If a value is not finite.
    pub fn to_csv_bytes(&self, model: &Model) -> Vec<u8> {
        let mut out = Vec::new();
        if let Err(e) = self.to_csv(model, &mut out) {
            panic!("FloatingWalk::to_csv_bytes: {e}");
        }
        out
    }
}

/// Position, velocity and acceleration of both planned soles `[right, left]` at sample `k`
/// (world, m, m/s, m/s²): at rest on a foothold, or on the swing path.
pub fn feet_motion(plan: &FootstepPlan, k: usize) -> [[Vector3<f64>; 3]; 2] {
    let feet = plan.feet(k);
    let mut out = feet.map(|p| [p, Vector3::zeros(), Vector3::zeros()]);
    if let Some(s) = plan.swing_at(k) {
        let span = (s.touch_down - s.lift_off) as f64;
        let tau = (k - s.lift_off) as f64 / span;
        let rate = 1.0 / (span * plan.dt); // dτ/dt
        let [_, s1, s2] = super::swing::smoothstep7(tau);
        let [_, b1, b2] = super::swing::bump8(tau);
        let d = s.to - s.from;
        let mut vel = d * (s1 * rate);
        let mut acc = d * (s2 * rate * rate);
        vel.z = d.z * s1 * rate + plan.swing_height * b1 * rate;
        acc.z = (d.z * s2 + plan.swing_height * b2) * rate * rate;
        out[s.foot.index()][1] = vel;
        out[s.foot.index()][2] = acc;
    }
    out
}

/// The walk `result` in `hoap3-floating` coordinates at every `stride`-th sample (see the
/// module overview): the IK postures and pelvis positions, and their exact rates.
pub fn floating_walk(result: &WalkResult, stride: usize) -> Result<FloatingWalk, WalkError> {
    let model = hoap3_floating()?;
    let ik = WholeBodyIk::new()?;
    let r0 = ik.pelvis_rotation();
    let quat = rotation_to_quaternion(&r0);
    let tr = &result.trajectory;
    let diag = &result.diagnostics;
    let missing = |n: &str| WalkError::Model(BuiltinError::Model(format!("no joint {n}")));
    // Floating joint i = trajectory column cols[i].
    let cols: Vec<usize> = model
        .joint_names()
        .map(|n| tr.joint_index(n).ok_or_else(|| missing(n)))
        .collect::<Result<_, _>>()?;
    // The free rates: base linear velocity (v indices 3..6) and the leg joints below the hip yaws.
    let mut free: Vec<usize> = vec![3, 4, 5];
    for leg in [RIGHT_LEG, LEFT_LEG] {
        for name in &leg[1..] {
            free.push(6 + model.joint_index(name).ok_or_else(|| missing(name))?);
        }
    }
    let soles = ["R_FOOT", "L_FOOT"].map(|n| model.locate(n).expect("sole frame"));
    let (nv, mass) = (model.nv(), model.total_mass());
    let mut data = Data::new(&model);
    let mut jac = DMatrix::zeros(6, nv);
    let mut m = DMatrix::zeros(15, free.len());
    let zero = vec![0.0; nv];
    let stride = stride.max(1);
    let mut out = FloatingWalk {
        time: Vec::new(),
        q: Vec::new(),
        v: Vec::new(),
        qdd: Vec::new(),
        contacts: Vec::new(),
    };
    for k in (0..tr.len()).step_by(stride) {
        let mut q = Vec::with_capacity(model.nq());
        q.extend(diag.pelvis[k].iter());
        q.extend(quat);
        q.extend(cols.iter().map(|&c| tr.q[k][c]));
        // The constraint matrix on the free rates.
        forward_kinematics(&model, &mut data, &q);
        for (s, &loc) in soles.iter().enumerate() {
            jacobian(
                &model,
                &data,
                loc,
                ReferenceFrame::LocalWorldAligned,
                &mut jac,
            );
            for (c, &i) in free.iter().enumerate() {
                for r in 0..6 {
                    m[(6 * s + r, c)] = jac[(r, i)];
                }
            }
        }
        let ag = ccrba(&model, &mut data, &q);
        for (c, &i) in free.iter().enumerate() {
            for r in 0..3 {
                m[(12 + r, c)] = ag[(3 + r, i)] / mass;
            }
        }
        let qr = m.clone().qr();
        let (qm, rm) = (qr.q(), qr.r());
        let feet = feet_motion(&result.plan, k);
        let target = |d: usize, com: Vector3<f64>| {
            let mut t = DVector::zeros(15);
            for (s, foot) in feet.iter().enumerate() {
                t.fixed_rows_mut::<3>(6 * s + 3).copy_from(&foot[d]);
            }
            t.fixed_rows_mut::<3>(12).copy_from(&com);
            t
        };
        let solve = |rhs: &DVector<f64>, what: &str| -> Result<Vec<f64>, WalkError> {
            let x = rm
                .solve_upper_triangular(&(qm.transpose() * rhs))
                .ok_or_else(|| {
                    WalkError::Model(BuiltinError::Model(format!(
                        "{what} at sample {k}: singular constraint matrix"
                    )))
                })?;
            let mut full = vec![0.0; nv];
            for (c, &i) in free.iter().enumerate() {
                full[i] = x[c];
            }
            Ok(full)
        };
        let v = solve(&target(1, diag.com_velocity[k]), "rates")?;
        // Drift terms J̇ v: the soles' classical accelerations and the CoM's at q̈ = 0.
        frame_kinematics(&model, &mut data, &q, &v, None);
        let mut rhs = target(2, diag.com_acceleration[k]);
        for (s, &loc) in soles.iter().enumerate() {
            let a =
                frame_classical_acceleration(&model, &data, loc, ReferenceFrame::LocalWorldAligned);
            for r in 0..3 {
                rhs[6 * s + r] -= a.angular[r];
                rhs[6 * s + 3 + r] -= a.linear[r];
            }
        }
        let hdot = centroidal_momentum_rate(&model, &mut data, &q, &v, &zero);
        for r in 0..3 {
            rhs[12 + r] -= hdot.linear[r] / mass;
        }
        let a = solve(&rhs, "accelerations")?;
        out.time.push(tr.time[k]);
        out.q.push(q);
        out.v.push(v);
        out.qdd.push(a);
        out.contacts.push(Contacts::from(diag.phase[k]));
    }
    Ok(out)
}

/// The bytes of the committed `data/walk_floating.csv`: the default walk
/// ([`GaitParams::default`]) in `hoap3-floating` coordinates, every
/// [`GaitParams::csv_stride`]-th sample (200 Hz, the rows of `data/walk.csv`).
pub fn generate_committed_floating_csv() -> Result<Vec<u8>, WalkError> {
    let params = GaitParams::default();
    let result = walk(&params)?;
    let fw = floating_walk(&result, params.csv_stride)?;
    Ok(fw.to_csv_bytes(&hoap3_floating()?))
}
