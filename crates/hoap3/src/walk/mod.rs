//! Walking pattern generation for the 23-DoF HOAP-3: Kajita's cart-table ZMP preview control
//! (the paper's locomotion trajectory, §4: "step distance of 8 cm, COG height of 32 cm and a
//! preview time of 0.75 sec. The robot walks 12 steps forward").
//!
//! [`walk`] turns [`GaitParams`] into a [`JointTrajectory`](crate::trajectory::JointTrajectory)
//! (q, q̇, q̈ of the 23 joints of `hoap3_right()`, in its joint order, plus a `root` column naming
//! the support sole) and per-sample diagnostics ([`WalkDiagnostics`]). The pipeline:
//!
//! 1. **Footsteps** ([`footsteps`]): footholds at the sole frames, a timeline on the sample grid,
//!    a ZMP reference `p_ref(k)` at the support sole's centre in single support, moving to the
//!    next sole during each double support along a C³ smoothstep, and the root rule.
//! 2. **CoM** ([`preview`]): each horizontal axis is a cart on a table of height `z_c`,
//!    `p = x − (z_c/g) ẍ`, driven by its jerk; Katayama's integral-action preview law
//!    `u(k) = −G_i Σ e(i) − G_x x(k) − Σ_{j=1..N} G_d(j) p_ref(k+j)` (`N = 0.75 s / T`,
//!    `Q_e = 1`, `Q_x = 0`, `R = 1e-6`) gives the cart path `x(k), y(k)`, starting at rest.
//! 3. **Swing feet** ([`swing`]): `p = f₀ + (f₁ − f₀) s(τ)`, `z = h·256 τ⁴(1 − τ)⁴` with the
//!    degree-7 smoothstep `s`; zero velocity, acceleration and jerk at lift-off and touch-down.
//! 4. **Whole-body IK** ([`leg_ik`]): pelvis level (constant WAIST orientation), both soles level
//!    at their planned positions (6-DoF damped Newton per leg on the engine's kinematics), and the
//!    pelvis position solved so that the **whole-body CoM** (engine `center_of_mass`, all 23 DoF,
//!    arms included) is at `(x(k), y(k), z_c)`: `c(p) = p + R₀ c_W(q(p)) = c*`, to 1e-12 m.
//! 5. **Derivatives**: each joint's q(k) at 1 ms is interpolated by a not-a-knot cubic spline
//!    ([`UniformCubicSpline::not_a_knot`](crate::spline::UniformCubicSpline::not_a_knot)); q̇ and
//!    q̈ are its analytic derivatives at the knots. q(t) is C² (the cart path is piecewise cubic
//!    with continuous acceleration; the swing paths are C³), so the spline derivatives are the
//!    true ones to O(T²): the CoM velocity and acceleration recomputed from (q, q̇, q̈) match the
//!    cart's to 3.3e-7 m/s and 1.9e-5 m/s² (test `joint_rates_reproduce_cart_com_motion_and_swing_velocity`).
//! 6. **Multibody ZMP** (diagnostic): the model rooted at the sample's support sole
//!    (`hoap3_right()` / `hoap3_left()`, q mapped by joint name), `spatial::algorithms::zmp::zmp`
//!    on the sole plane z = 0 with normal z: `p = o + (n × N_o) / (n · F)` from the RNEA support
//!    wrench `W = [N; F]`.
//!
//! # Parameters ([`GaitParams::default`])
//!
//! | parameter | default | why |
//! |---|---|---|
//! | `steps`, `step_length` | 12, 0.08 m | the paper; each foothold lands 0.08 m ahead of the other foot, then a closing step brings the rear foot alongside (13 swings, 0.96 m in all) |
//! | `step_width` | 0.088 m | sole centre to sole centre at q = 0: hips at ±0.039 m, soles 5 mm further out, so the legs are vertical in the frontal plane with the pelvis centred |
//! | `com_height` | **0.29 m** | see below (the paper's 0.32 m is infeasible) |
//! | `preview_time`, `preview_r` | 0.75 s, 1e-6 | the paper; Kajita's weights |
//! | `dt` | 1 ms | generation period: the rate of the authors' recorded HOAP-3 walk (`m03.csv`, 1 kHz); the paper quotes 3 ms as HOAP-3's "usual sampling time" |
//! | `single_support`, `double_support` | 0.8 s, 0.2 s | 1.0 s per step, 20 % double support; see below |
//! | `initial_stand`, `final_stand` | 1.0 s, 2.0 s | the first ZMP transition starts at 0.8 s, beyond the 0.75 s horizon, so the walk starts exactly at rest; 2 s lets the CoM settle over the feet (|q̇| < 1e-4 rad/s at the end) |
//! | `swing_height` | 0.02 m | the authors' recorded walk lifts the foot up to 21 mm |
//! | `first_swing` | left | the paper's Fig. 10: a left step with the right leg supporting |
//! | `arm_posture` | SFE 50°, SAA ∓30°, SHR ∓30°, EB −60° | the `zeros.yaml` rest posture, held (no arm swing); chest, head pan/tilt and hip yaw stay 0 |
//! | `min_knee` | 15° | knees must stay bent: the URDF lower limit is 5° and straight knees are singular |
//! | `csv_stride` | 5 | `data/walk.csv` keeps every 5th sample: 200 Hz, like `data/seed_walk_m03.csv` (3.1 MB) |
//!
//! **CoM height.** 0.32 m is out of reach: the CoM is 0.3174 m above the soles with straight legs
//! and the arms forward (q = 0), and 0.3091 m with the arms at the rest posture; a CoM held
//! above the straight-leg height is impossible, and near it the knees straighten into the
//! singularity whenever the pelvis moves away from a foot. For the default gait the highest CoM
//! that kept both knees ≥ 15° at every sample was 0.2925 m (≥ 5°, the URDF limit: 0.2939 m; measured
//! with the former piecewise-constant ZMP reference, not re-measured; 0.30 m still fails); the
//! tightest sample is the closing step, when the rear leg reaches back 8 cm. The default
//! 0.29 m keeps the knees between 24.4° and 70.8°. A requested height that cannot be held
//! returns [`WalkError::ComHeightInfeasible`] with the reason (above the straight-leg height; a
//! knee below `min_knee` at a given time; a sole out of reach), never a panic.
//!
//! **Step timing.** The authors' recorded HOAP-3 walk (`data/seed_walk_m03.csv`) lifts a foot
//! every 1.1–1.3 s. With 1.0 s steps (0.8 s single + 0.2 s double support) the swing knee peaks
//! at 4.11 rad/s, below the 5 rad/s velocity limit of the model; 0.8 s steps (0.64 + 0.16 s)
//! needed 4.75 rad/s and 0.75 s steps 4.97 rad/s, at the limit (with the former
//! piecewise-constant ZMP reference).
//!
//! # Root rule
//!
//! The `root` of each sample is the sole that bears the reference ZMP: the support foot of each
//! swing from the middle of the double support before it to the middle of the one after it
//! (the root switches together with the reference ZMP). Before the first shift (the reference
//! between the feet) it is the first support foot, `R_FOOT`; after the last, the closing step's
//! support foot (`R_FOOT` for the default gait). In single support it is always the stance foot.
//!
//! # Sole rectangle
//!
//! [`SOLE_HALF_EXTENTS`]: 91 mm × 71 mm centred on the sole frame (x ±0.0455 m forward,
//! y ±0.0355 m lateral), from S3's contact-surface files `rsdf/RightFoot.rsdf` / `LeftFoot.rsdf`.
//!
//! # Measured (default gait; `cargo test -p hoap3 --release --test walk -- --nocapture`)
//!
//! - cart-table ZMP tracking: max |p − p_ref| = 1.62 mm per axis, anywhere (the reference moves
//!   along a C³ smoothstep through each double support; with the former piecewise-constant
//!   reference: 2.25 mm outside ±0.1 s of its 14 jumps);
//! - multibody ZMP in single support: at least 31.4 mm inside the support sole's edges;
//!   max |cart-table ZMP − multibody ZMP| 8.3 mm in single support and overall. The IK puts the whole-body CoM exactly on the cart path at constant height, so
//!   this gap is exactly the rate of change of the centroidal angular momentum over `m g`
//!   (`p_mb = c_xy − (z_c/g) c̈_xy + (n × L̇_c)/(m g)`), which the cart-table model neglects:
//!   the pendulum is close to the full model, to about a centimetre;
//! - footholds and swing paths reached to 3e-16 m (forward kinematics), soles and pelvis level to
//!   1e-15; CoM on the preview path to 1e-12 m;
//! - smallest joint-limit margin of a moving joint: 4.8° (right hip roll, −16.2…15.2° in
//!   −30…20°); knees 24.4…70.8°; peak |q̇| 4.11 rad/s (knee);
//! - q̈ without jumps: the largest change of any `qdd:` column between two 5 ms samples of
//!   `data/walk.csv` is 6.4 % of that column's range (0.84 rad/s², hip roll at the middle of a
//!   double support; 1.3 % between 1 ms samples, i.e. a continuous q̈), against 27.9 % (5.25
//!   rad/s²) with the piecewise-constant reference (test `joint_accelerations_have_no_jumps`,
//!   bound 7 %);
//! - generation: ≈ 0.5–1.3 s in release for the 15.8 s walk (15 801 samples).
//!
//! # Determinism
//!
//! The generator uses arithmetic, `sqrt` (Cholesky) and the engine's joint transforms
//! (`sin`/`cos` from Rust's std, i.e. the platform libm), with fixed iteration orders and
//! stopping rules: the same binary on the same platform produces the same bytes
//! (`committed_walk_csv_matches_generator`, `walk_is_deterministic`).
pub mod floating;
pub mod footsteps;
pub mod gait;
pub mod leg_ik;
pub mod preview;
pub mod swing;

pub use floating::{feet_motion, floating_walk, generate_committed_floating_csv, FloatingWalk};
pub use footsteps::{FootstepPlan, Phase, Side, Swing, SOLE_HALF_EXTENTS};
pub use gait::{
    generate_committed_csv, walk, GaitParams, WalkDiagnostics, WalkError, WalkResult,
    DEFAULT_COM_HEIGHT, DEFAULT_STEP_WIDTH, REST_ARM_POSTURE,
};
