//! The paper's HOAP-3 dynamic models, built from `models/hoap3.urdf` by general transformations.
//!
//! | name | DoF | root | what |
//! |---|---|---|---|
//! | `hoap3` | 26 | `WAIST` (pelvis) | the whole robot as in the URDF, standing upright |
//! | `hoap3-upper` | 8 | `CHEST` | two 4-DoF arms; everything else rigid with the chest, wrists at 0 |
//! | `hoap3-right` | 23 | `R_FOOT` (right sole) | right-support model: wrists and head roll locked at 0 |
//! | `hoap3-left` | 23 | `L_FOOT` (left sole) | left-support model, the mirror of `hoap3-right` |
//! | `hoap3-floating` | 23 + 6 | free-flyer at `WAIST` | the joints of `hoap3-right`, a floating base (nq = 30, nv = 29) |
//!
//! Gravity is −9.81 m/s² along the world vertical. In the URDF's `WAIST` frame the robot's up is
//! +y (forward +x, left −z), so the `hoap3` model has gravity `(0, −9.81, 0)` in WAIST
//! coordinates; the re-rooted models carry the same physical gravity into their root frames (the
//! soles' z is up: `(0, 0, −9.81)`). The joint order of each model, which is the CSV column order
//! of outputs, is given by [`joint_order`] and listed in the README.
//!
//! `hoap3-floating` lives in a world with gravity `(0, 0, −9.81)` (z up, as Pinocchio's default):
//! its neutral configuration (base quaternion = identity) lays the robot on its back, and
//! [`STANDING_BASE_QUATERNION`] (+90° about x: WAIST's +y to the world's +z) stands it up.
use spatial::model::{lock::lock, reroot::reroot, urdf};
use spatial::{Model, ModelError};
use std::fmt;

/// The bundled URDF (`models/hoap3.urdf`).
pub const HOAP3_URDF: &str = include_str!("../../../models/hoap3.urdf");

/// The names accepted by [`builtin`].
pub const BUILTIN_NAMES: [&str; 5] = [
    "hoap3-upper",
    "hoap3-right",
    "hoap3-left",
    "hoap3",
    "hoap3-floating",
];

/// The base quaternion `[qx, qy, qz, qw]` of `hoap3-floating` standing upright in its z-up
/// world: +90° about x.
pub const STANDING_BASE_QUATERNION: [f64; 4] = [
    std::f64::consts::FRAC_1_SQRT_2,
    0.0,
    0.0,
    std::f64::consts::FRAC_1_SQRT_2,
];

/// The robot's up direction in the URDF's WAIST frame.
pub const WAIST_UP: [f64; 3] = [0.0, 1.0, 0.0];

/// The four arm joints of each side: shoulder pitch (SFE), shoulder roll (SAA), upper-arm yaw
/// (SHR), elbow (EB).
pub const RIGHT_ARM: [&str; 4] = [
    "CHEST_R_SFE_joint",
    "R_SFE_R_SAA_joint",
    "R_SAA_R_SHR_joint",
    "R_SHR_R_EB_joint",
];
/// Left arm joints, in the order of [`RIGHT_ARM`].
pub const LEFT_ARM: [&str; 4] = [
    "CHEST_L_SFE_joint",
    "L_SFE_L_SAA_joint",
    "L_SAA_L_SHR_joint",
    "L_SHR_L_EB_joint",
];
/// Right leg joints from the hip: yaw (LR), roll (LAA), pitch (LFE), knee (KN), ankle pitch (AFE),
/// ankle roll (AAA).
pub const RIGHT_LEG: [&str; 6] = [
    "WAIST_R_LR_joint",
    "R_LR_R_LAA_joint",
    "R_LAA_R_LFE_joint",
    "R_LFE_R_KN_joint",
    "R_KN_R_AFE_joint",
    "R_AFE_R_AAA_joint",
];
/// Left leg joints, in the order of [`RIGHT_LEG`].
pub const LEFT_LEG: [&str; 6] = [
    "WAIST_L_LR_joint",
    "L_LR_L_LAA_joint",
    "L_LAA_L_LFE_joint",
    "L_LFE_L_KN_joint",
    "L_KN_L_AFE_joint",
    "L_AFE_L_AAA_joint",
];
/// Joints locked at 0 in the 23-DoF models: the wrists and the head roll.
pub const LOCKED_IN_WHOLE_BODY: [&str; 3] =
    ["R_EB_R_WR_joint", "L_EB_L_WR_joint", "H_TILT_H_ROLL_joint"];

/// A built-in model name that does not exist, or a failure to build one.
#[derive(Clone, Debug, PartialEq)]
pub enum BuiltinError {
    /// No built-in of that name.
    Unknown(String),
    /// The bundled URDF or a transformation failed (a bug).
    Model(String),
}

impl fmt::Display for BuiltinError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            BuiltinError::Unknown(n) => write!(
                f,
                "unknown model \"{n}\": not a file, and not a built-in ({})",
                BUILTIN_NAMES.join(", ")
            ),
            BuiltinError::Model(e) => write!(f, "building the bundled HOAP-3 model: {e}"),
        }
    }
}

impl std::error::Error for BuiltinError {}

impl From<ModelError> for BuiltinError {
    fn from(e: ModelError) -> Self {
        BuiltinError::Model(e.to_string())
    }
}

/// The whole robot, fixed at the pelvis (WAIST), upright: 26 DoF.
pub fn hoap3() -> Result<Model, BuiltinError> {
    let model = urdf::from_str(HOAP3_URDF).map_err(|e| BuiltinError::Model(e.to_string()))?;
    let up = nalgebra::Vector3::from(WAIST_UP);
    Ok(model.with_gravity(-spatial::model::STANDARD_GRAVITY * up))
}

/// Upper body, 8 DoF: root fixed at CHEST, the two 4-DoF arms (right arm first).
pub fn hoap3_upper() -> Result<Model, BuiltinError> {
    let whole = reroot(&hoap3()?, "CHEST")?;
    let free: Vec<&str> = RIGHT_ARM.iter().chain(&LEFT_ARM).copied().collect();
    let locked: Vec<(String, f64)> = whole
        .joint_names()
        .filter(|j| !free.contains(j))
        .map(|j| (j.to_string(), 0.0))
        .collect();
    Ok(lock(&whole, &locked)?)
}

fn whole_body(sole: &str) -> Result<Model, BuiltinError> {
    let locked: Vec<(String, f64)> = LOCKED_IN_WHOLE_BODY
        .iter()
        .map(|j| (j.to_string(), 0.0))
        .collect();
    let reduced = lock(&hoap3()?, &locked)?;
    Ok(reroot(&reduced, sole)?)
}

/// Whole body in right single support, 23 DoF, fixed at the right sole frame `R_FOOT`.
pub fn hoap3_right() -> Result<Model, BuiltinError> {
    whole_body("R_FOOT")
}

/// Whole body in left single support, 23 DoF, fixed at the left sole frame `L_FOOT`.
pub fn hoap3_left() -> Result<Model, BuiltinError> {
    whole_body("L_FOOT")
}

/// The whole body with a floating base at the pelvis: the 23 joints of [`hoap3_right`] (wrists
/// and head roll locked at 0) and a free-flyer `root_joint` at `WAIST`; nq = 30, nv = 29, gravity
/// `(0, 0, −9.81)` in the world (see the module documentation).
pub fn hoap3_floating() -> Result<Model, BuiltinError> {
    let locked: Vec<(String, f64)> = LOCKED_IN_WHOLE_BODY
        .iter()
        .map(|j| (j.to_string(), 0.0))
        .collect();
    let model = urdf::from_str(HOAP3_URDF).map_err(|e| BuiltinError::Model(e.to_string()))?;
    let model = model.with_gravity(nalgebra::Vector3::new(
        0.0,
        0.0,
        -spatial::model::STANDARD_GRAVITY,
    ));
    Ok(lock(&model, &locked)?.with_floating_base()?)
}

/// A built-in model by name (see [`BUILTIN_NAMES`]).
pub fn builtin(name: &str) -> Result<Model, BuiltinError> {
    match name {
        "hoap3" => hoap3(),
        "hoap3-upper" => hoap3_upper(),
        "hoap3-right" => hoap3_right(),
        "hoap3-left" => hoap3_left(),
        "hoap3-floating" => hoap3_floating(),
        _ => Err(BuiltinError::Unknown(name.to_string())),
    }
}

/// The joint names of a model in model order (the CSV column order of its outputs).
pub fn joint_order(model: &Model) -> Vec<String> {
    model.joint_names().map(String::from).collect()
}
