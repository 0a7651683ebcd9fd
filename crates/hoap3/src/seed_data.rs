//! The paper authors' recorded HOAP-3 trajectories, converted to URDF joint coordinates.
//!
//! The raw files come from the first author's repository (miguelgfierro/hoap3_dynamics at f0210fc), committed
//! in `data/seed-raw/` (provenance in `data/README.md`):
//!
//! * `circles/q.csv`: both arms drawing loops in front of the body, 8 rows (row `2i-1` = left arm joint `i`,
//!   row `2i` = right arm joint `i`; joints shoulder pitch, shoulder roll, upper-arm yaw, elbow) × 50 samples,
//!   radians, 0.02 s period (one 1 s cycle).
//! * `walk_m03/m03.csv`: the robot's own forward-walking motion file, 17902 rows at 1 ms, joint angles in encoder
//!   counts (209 counts per degree).
//!
//! Each source channel is mapped to a URDF joint coordinate as `q_urdf = sign * q_source + offset`
//! ([`JointMap`], tables [`CIRCLES_MAP`] and [`WALK_MAP`]); every offset is zero. How each sign was found is in
//! the tables' `reason` strings and in `data/README.md`; in short: URDF versus manual limits, the rest posture,
//! and forward kinematics of the whole walk (soles stay parallel to the pelvis, the pelvis shifts over the lower
//! foot, the knees bend forward, the lifted foot moves forward, the arms hang and swing in anti-phase).
//!
//! Derivatives come from cubic splines ([`UniformCubicSpline`]) and their analytic derivatives, never from raw
//! differences:
//!
//! * walk: two inserted (repeated) frames are dropped ([`inserted_frames`]), then each joint's counts are fitted
//!   by a cubic smoothing spline (Reinsch; pentadiagonal LDLᵀ, O(n)) with half-gain frequency
//!   [`WALK_CUTOFF_HZ`] = 25 Hz. The residual-equals-quantisation-noise rule (RMS 1/sqrt(12) count) does not
//!   work on this file: the counts are 100 Hz keyframes linearly interpolated to 1 kHz, plus a ±1-count jitter
//!   on the roll joints, so that rule ends at λ ≈ 0.05–0.3 (cut-off 300–400 Hz) and peak accelerations of
//!   1400 rad/s²; see `data/README.md`;
//! * circles: the not-a-knot interpolating cubic spline through the 50 samples.
//!
//! Everything here avoids platform-dependent floating point (no `exp`, `ln`, `powf`, trigonometry in the data
//! path), so the generated CSV files are byte-identical across machines.

use std::error::Error;
use std::fmt;
use std::fs;
use std::io;
use std::path::{Path, PathBuf};

pub use crate::spline::{SmoothingFit, SplineError, UniformCubicSpline};
pub use crate::trajectory::JointTrajectory;

/// Encoder counts per degree of joint rotation (HOAP-3 manual; S6 `relation`).
pub const COUNTS_PER_DEGREE: f64 = 209.0;

/// RMS of the rounding error of an integer encoder reading, in counts: a uniform error on \[-1/2, 1/2\] has RMS
/// `1/sqrt(12)`. Target for [`UniformCubicSpline::smoothing_to_rms`] on data that are smooth plus rounding; the
/// walk's residuals are larger (0.6–2 counts, see [`WALK_CUTOFF_HZ`]) because its counts are not that.
pub const QUANTISATION_RMS_COUNTS: f64 = 0.288_675_134_594_812_9;

/// Sample rate of `walk_m03/m03.csv` \[Hz\].
pub const WALK_RATE_HZ: f64 = 1000.0;

/// Sample rate of the circles and up-and-down files \[Hz\] (period 0.02 s).
pub const CIRCLES_RATE_HZ: f64 = 50.0;

/// The committed walk CSV keeps every `WALK_CSV_DECIMATION`-th sample of the 1 kHz spline evaluation
/// (200 Hz). q, q̇ and q̈ of the kept rows are the 1 kHz spline's values, not re-fitted.
pub const WALK_CSV_DECIMATION: usize = 5;

/// File name of the committed circles trajectory under `data/`.
pub const CIRCLES_CSV_NAME: &str = "seed_circles.csv";

/// File name of the committed walk trajectory under `data/`.
pub const WALK_CSV_NAME: &str = "seed_walk_m03.csv";

/// The 23-DoF whole-body joint set, in the order used for the walk CSV (hoap3-right model order).
pub const WHOLE_BODY_JOINTS: [&str; 23] = [
    "WAIST_R_LR_joint",
    "R_LR_R_LAA_joint",
    "R_LAA_R_LFE_joint",
    "R_LFE_R_KN_joint",
    "R_KN_R_AFE_joint",
    "R_AFE_R_AAA_joint",
    "WAIST_L_LR_joint",
    "L_LR_L_LAA_joint",
    "L_LAA_L_LFE_joint",
    "L_LFE_L_KN_joint",
    "L_KN_L_AFE_joint",
    "L_AFE_L_AAA_joint",
    "WAIST_CHEST_joint",
    "CHEST_R_SFE_joint",
    "R_SFE_R_SAA_joint",
    "R_SAA_R_SHR_joint",
    "R_SHR_R_EB_joint",
    "CHEST_L_SFE_joint",
    "L_SFE_L_SAA_joint",
    "L_SAA_L_SHR_joint",
    "L_SHR_L_EB_joint",
    "CHEST_H_PAN_joint",
    "H_PAN_H_TILT_joint",
];

/// The 8 arm joints of the upper-body (circles) CSV: right arm, then left arm.
pub const UPPER_BODY_JOINTS: [&str; 8] = [
    "CHEST_R_SFE_joint",
    "R_SFE_R_SAA_joint",
    "R_SAA_R_SHR_joint",
    "R_SHR_R_EB_joint",
    "CHEST_L_SFE_joint",
    "L_SFE_L_SAA_joint",
    "L_SAA_L_SHR_joint",
    "L_SHR_L_EB_joint",
];

/// How one source channel becomes one URDF joint coordinate: `q_urdf = sign * q_source + offset` \[rad\], where
/// `q_source` is the source value in radians (walk: `counts / 209` degrees converted to radians).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointMap {
    /// URDF joint name.
    pub joint: &'static str,
    /// Source channel, 1-based: the comma-separated field of `m03.csv`, or the row of `circles/q.csv`.
    pub source: usize,
    /// +1 or -1.
    pub sign: f64,
    /// Added after the sign \[rad\].
    pub offset: f64,
    /// Why this sign and offset.
    pub reason: &'static str,
}

const fn jm(joint: &'static str, source: usize, sign: f64, reason: &'static str) -> JointMap {
    JointMap {
        joint,
        source,
        sign,
        offset: 0.0,
        reason,
    }
}

/// `walk_m03/m03.csv` field → URDF joint, in [`WHOLE_BODY_JOINTS`] order.
///
/// Pattern found: roll-type encoders read the same as the URDF on both sides (except ankle roll, reversed on
/// both sides); pitch-type encoders of the left side read the opposite of the right side's, so that the
/// symmetric stance has `counts_left = -counts_right` for hip pitch, knee, ankle pitch, shoulder pitch and elbow.
pub const WALK_MAP: [JointMap; 23] = [
    jm("WAIST_R_LR_joint", 3, 1.0, "hip yaw: constant 0 counts in the file, sign not observable; +1 by convention"),
    jm(
        "R_LR_R_LAA_joint",
        4,
        1.0,
        "hip roll: with +1 the pelvis shifts over the lower (stance) foot; -1 would put it over the lifted foot",
    ),
    jm(
        "R_LAA_R_LFE_joint",
        5,
        -1.0,
        "hip pitch: sole parallel to pelvis needs LFE+KN+AFE=0 (first row: -17.7+45.6-27.9=0 deg); +1 tilts the sole 72 deg",
    ),
    jm("R_LFE_R_KN_joint", 6, 1.0, "knee: counts 34..64 deg, URDF knee range 5..130 deg"),
    jm("R_KN_R_AFE_joint", 7, 1.0, "ankle pitch: sole parallel to pelvis (LFE+KN+AFE=0); -1 tilts the sole 94 deg"),
    jm(
        "R_AFE_R_AAA_joint",
        8,
        -1.0,
        "ankle roll: field 8 tracks field 4 (corr +0.9995); sole parallel to pelvis needs LAA+AAA=0",
    ),
    jm("WAIST_L_LR_joint", 13, 1.0, "hip yaw: constant 0 counts in the file, sign not observable; +1 by convention"),
    jm(
        "L_LR_L_LAA_joint",
        14,
        1.0,
        "hip roll: field 14 equals field 4 (parallel legs in lateral sway); same argument as the right hip roll",
    ),
    jm("L_LAA_L_LFE_joint", 15, 1.0, "hip pitch: sole parallel to pelvis (LFE+KN+AFE=0), mirror of field 5"),
    jm("L_LFE_L_KN_joint", 16, -1.0, "knee: counts -64..-34 deg, URDF knee range 5..130 deg"),
    jm("L_KN_L_AFE_joint", 17, -1.0, "ankle pitch: sole parallel to pelvis (LFE+KN+AFE=0), mirror of field 7"),
    jm("L_AFE_L_AAA_joint", 18, -1.0, "ankle roll: sole parallel to pelvis needs LAA+AAA=0, as on the right"),
    jm("WAIST_CHEST_joint", 23, 1.0, "waist: constant +2.0 deg; URDF range 0..35 deg (-1 would be outside)"),
    jm(
        "CHEST_R_SFE_joint",
        9,
        1.0,
        "shoulder pitch: counts 80..100 deg = arm hanging (URDF +90 deg = down); -1 would hold the arm up",
    ),
    jm("R_SFE_R_SAA_joint", 10, 1.0, "shoulder roll: constant -9.6 deg; URDF right range -90..0 (abduction)"),
    jm("R_SAA_R_SHR_joint", 11, 1.0, "upper-arm yaw: constant 0 counts, sign not observable; +1 by convention"),
    jm("R_SHR_R_EB_joint", 12, -1.0, "elbow: counts +25..+59 deg; URDF elbow range -115..0 deg"),
    jm(
        "CHEST_L_SFE_joint",
        19,
        -1.0,
        "shoulder pitch: counts -100..-80 deg; -1 makes the arm hang (80..100 deg) like the right one, +1 would hold it up",
    ),
    jm("L_SFE_L_SAA_joint", 20, 1.0, "shoulder roll: constant +9.6 deg; URDF left range 0..90 (abduction)"),
    jm("L_SAA_L_SHR_joint", 21, 1.0, "upper-arm yaw: constant 0 counts, sign not observable; +1 by convention"),
    jm("L_SHR_L_EB_joint", 22, 1.0, "elbow: counts -59..-25 deg; URDF elbow range -115..0 deg"),
    jm("CHEST_H_PAN_joint", 24, 1.0, "head pan: constant 60 counts = 0.29 deg, sign not observable; +1"),
    jm("H_PAN_H_TILT_joint", 25, 1.0, "head tilt: constant 60 counts = 0.29 deg, sign not observable; +1"),
];

/// `circles/q.csv` row → URDF joint, in [`UPPER_BODY_JOINTS`] order. The authors' upper-body model uses the
/// URDF's (and manual's) signs and zero for every arm joint.
pub const CIRCLES_MAP: [JointMap; 8] = [
    jm(
        "CHEST_R_SFE_joint",
        2,
        1.0,
        "0.67..1.00 rad around the rest posture's 0.873; hands 11-13 cm in front of the shoulders (-1: above the head)",
    ),
    jm("R_SFE_R_SAA_joint", 4, 1.0, "-0.0835 rad (1000 counts); URDF right range -90..0 deg (abduction)"),
    jm("R_SAA_R_SHR_joint", 6, 1.0, "+1 count (8.4e-5 rad), opposite to the left's: mirror-symmetric motion"),
    jm("R_SHR_R_EB_joint", 8, 1.0, "-1.67..-1.33 rad; URDF elbow range -115..0 deg"),
    jm("CHEST_L_SFE_joint", 1, 1.0, "identical to row 2: mirror-symmetric motion (URDF pitch axes are both +y)"),
    jm("L_SFE_L_SAA_joint", 3, 1.0, "+0.0835 rad; URDF left range 0..90 deg (abduction)"),
    jm("L_SAA_L_SHR_joint", 5, 1.0, "-1 count, mirror of row 6"),
    jm("L_SHR_L_EB_joint", 7, 1.0, "identical to row 8; URDF elbow range -115..0 deg"),
];

/// Everything that can go wrong reading or converting the seed data.
#[derive(Debug)]
pub enum SeedError {
    /// The file could not be read.
    Io { path: PathBuf, source: io::Error },
    /// A field is not a number of the expected kind. `line` and `field` are 1-based.
    Parse {
        path: PathBuf,
        line: usize,
        field: usize,
        text: String,
        expected: &'static str,
    },
    /// A line has the wrong number of fields, or the file the wrong number of rows or columns.
    Shape {
        path: PathBuf,
        line: Option<usize>,
        message: String,
    },
    /// The spline fit failed.
    Spline(SplineError),
}

impl fmt::Display for SeedError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SeedError::Io { path, source } => write!(f, "{}: {}", path.display(), source),
            SeedError::Parse {
                path,
                line,
                field,
                text,
                expected,
            } => {
                write!(
                    f,
                    "{}: line {}, field {}: {:?} is not {}",
                    path.display(),
                    line,
                    field,
                    text,
                    expected
                )
            }
            SeedError::Shape {
                path,
                line: Some(line),
                message,
            } => {
                write!(f, "{}: line {}: {}", path.display(), line, message)
            }
            SeedError::Shape {
                path,
                line: None,
                message,
            } => write!(f, "{}: {}", path.display(), message),
            SeedError::Spline(e) => write!(f, "spline fit: {}", e),
        }
    }
}

impl Error for SeedError {
    fn source(&self) -> Option<&(dyn Error + 'static)> {
        match self {
            SeedError::Io { source, .. } => Some(source),
            SeedError::Spline(e) => Some(e),
            _ => None,
        }
    }
}

impl From<SplineError> for SeedError {
    fn from(e: SplineError) -> Self {
        SeedError::Spline(e)
    }
}

// ---------------------------------------------------------------------------------------------------------------
// Parsers
// ---------------------------------------------------------------------------------------------------------------

fn read_text(path: &Path) -> Result<String, SeedError> {
    fs::read_to_string(path).map_err(|source| SeedError::Io {
        path: path.to_path_buf(),
        source,
    })
}

/// The records of a headerless CSV text (the `csv` crate: RFC 4180 quoting, LF or CRLF
/// endings, rows of any length), skipping blank lines, with their 1-based line numbers. The
/// authors' files have no header row, so the trajectory contract (which requires one) does not
/// read them.
fn records<'t>(
    text: &'t str,
    path: &'t Path,
) -> impl Iterator<Item = Result<(usize, csv::StringRecord), SeedError>> + 't {
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .from_reader(text.as_bytes());
    let mut record = csv::StringRecord::new();
    // Lines are counted here from the record's byte offset: the `csv` crate counts a CRLF's
    // `\n` on the next record (its offset is that `\n`, so it is counted in).
    let (mut counted_to, mut newlines) = (0usize, 0usize);
    let bytes = text.as_bytes();
    std::iter::from_fn(move || loop {
        match reader.read_record(&mut record) {
            Ok(false) => return None,
            Ok(true) => {
                let start = record.position().map_or(0, |p| p.byte() as usize);
                let end = (start + 1).min(bytes.len()).max(counted_to);
                newlines += bytes[counted_to..end]
                    .iter()
                    .filter(|&&b| b == b'\n')
                    .count();
                counted_to = end;
                let line = newlines + 1;
                if record.iter().all(|f| f.trim().is_empty()) && record.len() <= 1 {
                    continue;
                }
                return Some(Ok((line, record.clone())));
            }
            Err(e) => {
                let line = e.position().map(|p| p.line() as usize);
                return Some(Err(SeedError::Shape {
                    path: path.to_path_buf(),
                    line,
                    message: e.to_string(),
                }));
            }
        }
    })
}

/// Parses a headerless CSV matrix of real numbers (one row per line, all rows the same length). `path` is used
/// in error messages only.
pub fn parse_matrix_csv(text: &str, path: &Path) -> Result<Vec<Vec<f64>>, SeedError> {
    let mut rows: Vec<Vec<f64>> = Vec::new();
    for record in records(text, path) {
        let (line_no, record) = record?;
        let mut row = Vec::with_capacity(record.len());
        for (k, field) in record.iter().enumerate() {
            let t = field.trim();
            let v: f64 = t
                .parse()
                .ok()
                .filter(|v: &f64| v.is_finite())
                .ok_or_else(|| SeedError::Parse {
                    path: path.to_path_buf(),
                    line: line_no,
                    field: k + 1,
                    text: t.to_string(),
                    expected: "a finite real number",
                })?;
            row.push(v);
        }
        if let Some(first) = rows.first() {
            if first.len() != row.len() {
                return Err(SeedError::Shape {
                    path: path.to_path_buf(),
                    line: Some(line_no),
                    message: format!("{} fields, the first row has {}", row.len(), first.len()),
                });
            }
        }
        rows.push(row);
    }
    Ok(rows)
}

/// Reads a headerless CSV matrix of real numbers.
pub fn read_matrix_csv(path: &Path) -> Result<Vec<Vec<f64>>, SeedError> {
    parse_matrix_csv(&read_text(path)?, path)
}

/// Number of comma-separated fields in each line of `m03.csv`.
pub const WALK_FIELDS: usize = 29;

/// Parses `m03.csv` text into encoder counts: one `[i64; 23]` per sample holding fields 3..=25 (index
/// `field - 3`). Every line must have 29 fields; fields 3..=25 must be integers. Fields 1–2 and 26–29 (the
/// constants 1, 2 and the flags `R`) are not checked. `path` is used in error messages only.
pub fn parse_walk_m03(text: &str, path: &Path) -> Result<Vec<[i64; 23]>, SeedError> {
    Ok(parse_walk_lines(text, path)?
        .into_iter()
        .map(|(_, c)| c)
        .collect())
}

/// [`parse_walk_m03`] with the 1-based file line of each sample.
fn parse_walk_lines(text: &str, path: &Path) -> Result<Vec<(usize, [i64; 23])>, SeedError> {
    let mut out = Vec::new();
    for record in records(text, path) {
        let (line_no, fields) = record?;
        if fields.len() != WALK_FIELDS {
            return Err(SeedError::Shape {
                path: path.to_path_buf(),
                line: Some(line_no),
                message: format!("{} fields, expected {}", fields.len(), WALK_FIELDS),
            });
        }
        let mut counts = [0i64; 23];
        for (k, c) in counts.iter_mut().enumerate() {
            let t = fields[k + 2].trim();
            *c = t.parse().map_err(|_| SeedError::Parse {
                path: path.to_path_buf(),
                line: line_no,
                field: k + 3,
                text: t.to_string(),
                expected: "an integer encoder count",
            })?;
        }
        out.push((line_no, counts));
    }
    if out.len() < 3 {
        return Err(SeedError::Shape {
            path: path.to_path_buf(),
            line: None,
            message: format!("{} samples, need at least 3", out.len()),
        });
    }
    Ok(out)
}

/// Encoder counts to radians: `counts / 209` degrees.
pub fn counts_to_radians(counts: f64) -> f64 {
    counts / COUNTS_PER_DEGREE * (std::f64::consts::PI / 180.0)
}

/// One `m03.csv` sample (fields 3..=25) to URDF joint angles \[rad\] in [`WHOLE_BODY_JOINTS`] order, by
/// [`WALK_MAP`], without smoothing.
pub fn walk_counts_to_urdf(counts: &[i64; 23]) -> [f64; 23] {
    let mut q = [0.0; 23];
    for (qj, map) in q.iter_mut().zip(WALK_MAP.iter()) {
        *qj = map.sign * counts_to_radians(counts[map.source - 3] as f64) + map.offset + 0.0;
    }
    q
}

/// Minimum speed \[counts per sample\] on both sides of a repeated row for it to count as an inserted frame: at
/// 3 counts/ms or more, two consecutive rounded readings differ by at least 2 counts, so an exact repeat is not
/// rounding.
pub const INSERTED_FRAME_MIN_SPEED: i64 = 3;

/// Samples (0-based) that are exact repeats of the previous sample in all 23 channels while some channel moves
/// by at least [`INSERTED_FRAME_MIN_SPEED`] counts per sample both just before and just after. In `m03.csv` there
/// are two (file lines 7673 and 10234, 18 counts/ms on either side); the motion after each continues at full
/// speed and the file's 10 ms keyframe grid (see `data/README.md`) shifts by one sample at each, so they are
/// inserted frames (a 1 ms stall), not held poses.
pub fn inserted_frames(counts: &[[i64; 23]]) -> Vec<usize> {
    let mut out = Vec::new();
    for i in 2..counts.len().saturating_sub(1) {
        if counts[i] != counts[i - 1] {
            continue;
        }
        let moving = (0..23).any(|j| {
            (counts[i - 1][j] - counts[i - 2][j]).abs() >= INSERTED_FRAME_MIN_SPEED
                && (counts[i + 1][j] - counts[i][j]).abs() >= INSERTED_FRAME_MIN_SPEED
        });
        if moving {
            out.push(i);
        }
    }
    out
}

/// Smoothing parameter (sample units) of a cubic smoothing spline whose gain is 1/2 at `cutoff_hz`: for a
/// uniformly sampled signal the smoothing spline acts as the zero-phase low-pass `1 / (1 + λ ω⁴)`
/// (ω in rad/sample, to within `ω²/6`), so `λ = (rate / (2π f_c))⁴`.
pub fn lambda_for_cutoff(rate_hz: f64, cutoff_hz: f64) -> f64 {
    let w = rate_hz / (2.0 * std::f64::consts::PI * cutoff_hz);
    (w * w) * (w * w)
}

/// Half-gain frequency of the walk's smoothing splines \[Hz\]. The leg trajectories in `m03.csv` are 100 Hz
/// keyframes linearly interpolated to 1 kHz; 25 Hz is half the keyframes' Nyquist frequency, attenuates the
/// interpolation kinks (100 Hz and harmonics) by a factor ≥ 257, and keeps the leg joints' peak accelerations
/// within about 10 % of the second differences of the 100 Hz keyframes themselves (`data/README.md`).
pub const WALK_CUTOFF_HZ: f64 = 25.0;

/// What the walk conversion did besides mapping: the dropped inserted frames and the per-joint fits.
#[derive(Clone, Debug, PartialEq)]
pub struct WalkReport {
    /// 1-based lines of `m03.csv` dropped as inserted frames ([`inserted_frames`]).
    pub dropped_lines: Vec<usize>,
    /// Per joint, in [`WHOLE_BODY_JOINTS`] order: λ and the RMS residual in encoder counts.
    pub fits: Vec<SmoothingFit>,
}

/// The walk at 1 kHz in URDF coordinates with the default cut-off [`WALK_CUTOFF_HZ`], see
/// [`walk_m03_from_str_with_cutoff`].
pub fn walk_m03_from_str(
    text: &str,
    path: &Path,
) -> Result<(JointTrajectory, WalkReport), SeedError> {
    walk_m03_from_str_with_cutoff(text, path, WALK_CUTOFF_HZ)
}

/// The walk at 1 kHz in URDF coordinates.
///
/// 1. Parse the counts ([`parse_walk_m03`]) and drop the inserted frames ([`inserted_frames`]); the remaining
///    samples are taken as consecutive, sample `i` at `i / 1000` s.
/// 2. Per joint, fit the counts with the cubic smoothing spline of half-gain frequency `cutoff_hz`
///    ([`lambda_for_cutoff`], [`UniformCubicSpline::smoothing`]); channels that are exactly straight (the
///    constant ones) are reproduced exactly, with zero derivatives.
/// 3. q, q̇, q̈ are the spline value and analytic derivatives at the samples, mapped by [`WALK_MAP`]
///    (sign, `counts → rad` scale, offset).
pub fn walk_m03_from_str_with_cutoff(
    text: &str,
    path: &Path,
    cutoff_hz: f64,
) -> Result<(JointTrajectory, WalkReport), SeedError> {
    if !(cutoff_hz > 0.0 && cutoff_hz.is_finite()) {
        return Err(SplineError::BadParameter("cut-off frequency must be > 0").into());
    }
    let lines = parse_walk_lines(text, path)?;
    let mut counts: Vec<[i64; 23]> = lines.iter().map(|(_, c)| *c).collect();
    let dropped = inserted_frames(&counts);
    let dropped_lines = dropped.iter().map(|&i| lines[i].0).collect();
    for &i in dropped.iter().rev() {
        counts.remove(i);
    }
    let n = counts.len();
    let lambda = lambda_for_cutoff(WALK_RATE_HZ, cutoff_hz);
    let mut q = vec![vec![0.0; WALK_MAP.len()]; n];
    let mut qd = q.clone();
    let mut qdd = q.clone();
    let mut fits = Vec::with_capacity(WALK_MAP.len());
    for (j, map) in WALK_MAP.iter().enumerate() {
        let y: Vec<f64> = counts.iter().map(|c| c[map.source - 3] as f64).collect();
        let straight = y.windows(3).all(|w| w[0] - 2.0 * w[1] + w[2] == 0.0);
        let lam = if straight { 0.0 } else { lambda };
        let spline = UniformCubicSpline::smoothing(0.0, WALK_RATE_HZ, &y, lam)?;
        let residual_rms = spline.residual_rms(&y);
        for i in 0..n {
            let [v, d1, d2] = spline.at_knot(i);
            q[i][j] = map.sign * counts_to_radians(v) + map.offset + 0.0;
            qd[i][j] = map.sign * counts_to_radians(d1) + 0.0;
            qdd[i][j] = map.sign * counts_to_radians(d2) + 0.0;
        }
        fits.push(SmoothingFit {
            lambda: lam,
            residual_rms,
            straight,
        });
    }
    let time = (0..n).map(|i| i as f64 / WALK_RATE_HZ).collect();
    let joint_names = WALK_MAP.iter().map(|m| m.joint.to_string()).collect();
    Ok((
        JointTrajectory {
            time,
            joint_names,
            q,
            qd,
            qdd,
            root: None,
        },
        WalkReport {
            dropped_lines,
            fits,
        },
    ))
}

/// Reads `walk_m03/m03.csv` and returns the smoothed 1 kHz walk in URDF coordinates
/// (see [`walk_m03_from_str_with_cutoff`]).
pub fn walk_m03(path: &Path) -> Result<JointTrajectory, SeedError> {
    walk_m03_with_report(path).map(|(t, _)| t)
}

/// [`walk_m03`] plus what the conversion did.
pub fn walk_m03_with_report(path: &Path) -> Result<(JointTrajectory, WalkReport), SeedError> {
    walk_m03_from_str(&read_text(path)?, path)
}

/// Converts the 8 × N circles matrix (rows as in `circles/q.csv`) into an upper-body trajectory in
/// [`UPPER_BODY_JOINTS`] order: each row is mapped by [`CIRCLES_MAP`] and interpolated by the not-a-knot cubic
/// spline ([`UniformCubicSpline::not_a_knot`]); q is the data, q̇ and q̈ the spline's derivatives at the samples
/// (t = 0, 0.02, …). Not periodic: the file is one cycle, but the elbow's acceleration jumps by ~20 rad/s² from
/// the last sample to the first, so a periodic (C²) spline would smear that jump into both ends.
pub fn circles_from_rows(rows: &[Vec<f64>], path: &Path) -> Result<JointTrajectory, SeedError> {
    if rows.len() != 8 {
        return Err(SeedError::Shape {
            path: path.to_path_buf(),
            line: None,
            message: format!("{} rows, expected 8 (4 joints x 2 arms)", rows.len()),
        });
    }
    let n = rows[0].len();
    if let Some(k) = rows.iter().position(|r| r.len() != n) {
        return Err(SeedError::Shape {
            path: path.to_path_buf(),
            line: Some(k + 1),
            message: format!("{} samples, row 1 has {}", rows[k].len(), n),
        });
    }
    if n < 4 {
        return Err(SeedError::Shape {
            path: path.to_path_buf(),
            line: None,
            message: format!("{} samples, need at least 4", n),
        });
    }
    let mut q = vec![vec![0.0; CIRCLES_MAP.len()]; n];
    let mut qd = q.clone();
    let mut qdd = q.clone();
    for (j, map) in CIRCLES_MAP.iter().enumerate() {
        let y: Vec<f64> = rows[map.source - 1]
            .iter()
            .map(|v| map.sign * v + map.offset + 0.0)
            .collect();
        let spline = UniformCubicSpline::not_a_knot(0.0, CIRCLES_RATE_HZ, &y)?;
        for i in 0..n {
            let [v, d1, d2] = spline.at_knot(i);
            q[i][j] = v;
            qd[i][j] = d1 + 0.0;
            qdd[i][j] = d2 + 0.0;
        }
    }
    let time = (0..n).map(|i| i as f64 / CIRCLES_RATE_HZ).collect();
    let joint_names = CIRCLES_MAP.iter().map(|m| m.joint.to_string()).collect();
    Ok(JointTrajectory {
        time,
        joint_names,
        q,
        qd,
        qdd,
        root: None,
    })
}

/// Reads `dir/q.csv` (the `circles/` directory) and converts it, see [`circles_from_rows`]. The authors'
/// `qd.csv` and `qdd.csv` (forward differences) are not used.
pub fn circles(dir: &Path) -> Result<JointTrajectory, SeedError> {
    let path = dir.join("q.csv");
    let rows = read_matrix_csv(&path)?;
    circles_from_rows(&rows, &path)
}

/// The two committed files, regenerated from the seed-data directory (`data/seed-raw`): returns
/// `[(CIRCLES_CSV_NAME, bytes), (WALK_CSV_NAME, bytes)]`. The walk file holds every
/// [`WALK_CSV_DECIMATION`]-th sample (200 Hz) of the 1 kHz spline evaluation.
pub fn generate_committed_csvs(seed_dir: &Path) -> Result<Vec<(&'static str, Vec<u8>)>, SeedError> {
    let circ = circles(&seed_dir.join("circles"))?;
    let walk = walk_m03(&seed_dir.join("walk_m03").join("m03.csv"))?;
    Ok(vec![
        (CIRCLES_CSV_NAME, circ.to_csv_bytes()),
        (
            WALK_CSV_NAME,
            walk.decimate(WALK_CSV_DECIMATION).to_csv_bytes(),
        ),
    ])
}
