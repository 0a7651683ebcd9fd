//! The authors' recorded HOAP-3 trajectories (`data/seed-raw/`): regeneration of the committed CSV files,
//! the spline, the encoder mapping, and sanity bounds on the converted walk and circles.
//!
//! The raw recordings are committed in `data/seed-raw/` (provenance in `data/README.md`), so these tests need
//! nothing outside the repository. With `RIGIDTREE_REGENERATE=1` the committed CSV files are rewritten instead of
//! compared.

#![allow(clippy::needless_range_loop)] // index loops read better in numerical checks

mod common;

use hoap3::seed_data::*;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// `data/seed-raw/`, the raw recordings the committed files are regenerated from.
fn seed_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/seed-raw")
}

fn data_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data")
}

/// The 1 kHz walk and its report, computed once per test binary.
fn walk() -> &'static (JointTrajectory, WalkReport) {
    static WALK: OnceLock<(JointTrajectory, WalkReport)> = OnceLock::new();
    WALK.get_or_init(|| {
        walk_m03_with_report(&seed_dir().join("walk_m03/m03.csv"))
            .unwrap_or_else(|e| panic!("walk conversion: {e}"))
    })
}

/// The raw counts of `m03.csv`, all 17902 rows.
fn raw_walk_counts() -> Vec<[i64; 23]> {
    let path = seed_dir().join("walk_m03/m03.csv");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    parse_walk_m03(&text, &path).unwrap_or_else(|e| panic!("{e}"))
}

/// URDF limits [deg] of the 23 whole-body joints, from the S3 URDF (`shared/hoap3/README.md` joint table).
const URDF_LIMITS_DEG: [(&str, f64, f64); 23] = [
    ("WAIST_R_LR_joint", -90.0, 30.0),
    ("R_LR_R_LAA_joint", -30.0, 20.0),
    ("R_LAA_R_LFE_joint", -80.0, 70.0),
    ("R_LFE_R_KN_joint", 5.0, 130.0),
    ("R_KN_R_AFE_joint", -60.0, 60.0),
    ("R_AFE_R_AAA_joint", -25.0, 25.0),
    ("WAIST_L_LR_joint", -30.0, 90.0),
    ("L_LR_L_LAA_joint", -20.0, 30.0),
    ("L_LAA_L_LFE_joint", -80.0, 70.0),
    ("L_LFE_L_KN_joint", 5.0, 130.0),
    ("L_KN_L_AFE_joint", -60.0, 60.0),
    ("L_AFE_L_AAA_joint", -25.0, 25.0),
    ("WAIST_CHEST_joint", 0.0, 35.0),
    ("CHEST_R_SFE_joint", -90.0, 140.0),
    ("R_SFE_R_SAA_joint", -90.0, 0.0),
    ("R_SAA_R_SHR_joint", -90.0, 90.0),
    ("R_SHR_R_EB_joint", -115.0, 0.0),
    ("CHEST_L_SFE_joint", -90.0, 140.0),
    ("L_SFE_L_SAA_joint", 0.0, 90.0),
    ("L_SAA_L_SHR_joint", -91.0, 91.0),
    ("L_SHR_L_EB_joint", -115.0, 0.0),
    ("CHEST_H_PAN_joint", -60.0, 60.0),
    ("H_PAN_H_TILT_joint", -45.0, 15.0),
];

fn limits_deg(joint: &str) -> (f64, f64) {
    let (_, lo, hi) = URDF_LIMITS_DEG
        .iter()
        .find(|(n, _, _)| *n == joint)
        .expect("joint in limit table");
    (*lo, *hi)
}

/// Deterministic pseudo-random numbers in [0, 1) (64-bit LCG, top 53 bits).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

// ------------------------------------------------------------------------------------------------------------
// Committed files
// ------------------------------------------------------------------------------------------------------------

#[test]
fn committed_seed_csvs_match_regenerated() {
    let files =
        generate_committed_csvs(&seed_dir()).unwrap_or_else(|e| panic!("regeneration failed: {e}"));
    for (name, bytes) in files {
        common::compare_or_regenerate(&data_dir().join(name), &bytes);
    }
}

// ------------------------------------------------------------------------------------------------------------
// Spline
// ------------------------------------------------------------------------------------------------------------

#[test]
fn not_a_knot_spline_derivatives_of_sine_and_exact_cubic() {
    // sin(2πt) + 0.3 cos(4πt) sampled at 50 Hz for 1 s, like the circles.
    let w = 2.0 * std::f64::consts::PI;
    let f = |t: f64| {
        [
            (w * t).sin() + 0.3 * (2.0 * w * t).cos(),
            w * (w * t).cos() - 0.6 * w * (2.0 * w * t).sin(),
            -w * w * (w * t).sin() - 1.2 * w * w * (2.0 * w * t).cos(),
        ]
    };
    let y: Vec<f64> = (0..50).map(|i| f(i as f64 / 50.0)[0]).collect();
    let s = UniformCubicSpline::not_a_knot(0.0, 50.0, &y).unwrap();
    let (mut e0, mut e1, mut e2) = (0.0f64, 0.0f64, 0.0f64);
    for k in 0..=490 {
        let t = k as f64 / 500.0;
        let [v, d1, d2] = s.eval(t);
        let [tv, td1, td2] = f(t);
        e0 = e0.max((v - tv).abs());
        e1 = e1.max((d1 - td1).abs());
        e2 = e2.max((d2 - td2).abs());
    }
    println!(
        "not-a-knot spline, 50 Hz: max error q {e0:.2e}, qd {e1:.2e} (peak {:.1}), qdd {e2:.2e} (peak {:.1})",
        1.6 * w,
        2.2 * w * w
    );
    // Cubic-spline error orders O(h^4), O(h^3), O(h^2), h = 0.02 s; the largest errors are at the ends.
    assert!(e0 < 5e-4, "q error {e0}");
    assert!(e1 < 0.01 * w, "qd error {e1}");
    assert!(e2 < 0.08 * w * w, "qdd error {e2}");
    for i in 0..50 {
        assert_eq!(s.at_knot(i)[0], y[i]);
        let (a, b) = (s.eval(i as f64 / 50.0), s.at_knot(i));
        for c in 0..3 {
            assert!(
                (a[c] - b[c]).abs() <= 1e-9 * (1.0 + b[c].abs()),
                "knot {i} component {c}: {a:?} vs {b:?}"
            );
        }
    }
    // A cubic polynomial is reproduced exactly, derivatives at the ends included.
    let p = |t: f64| {
        [
            2.0 - t + 3.0 * t * t - 4.0 * t * t * t,
            -1.0 + 6.0 * t - 12.0 * t * t,
            6.0 - 24.0 * t,
        ]
    };
    for n in [4usize, 5, 6, 30] {
        let y: Vec<f64> = (0..n).map(|i| p(i as f64 / 10.0)[0]).collect();
        let s = UniformCubicSpline::not_a_knot(0.0, 10.0, &y).unwrap();
        for k in 0..=(10 * (n - 1)) {
            let t = k as f64 / 100.0;
            let (a, b) = (s.eval(t), p(t));
            for c in 0..3 {
                assert!(
                    (a[c] - b[c]).abs() < 1e-9,
                    "n {n}, t {t}, component {c}: {a:?} vs {b:?}"
                );
            }
        }
    }
    assert!(matches!(
        UniformCubicSpline::not_a_knot(0.0, 1.0, &[1.0, 2.0, 3.0]),
        Err(SplineError::TooFewSamples(3))
    ));
}

#[test]
fn smoothing_spline_recovers_quantised_sine() {
    // A 1 Hz sine of ±2000 counts sampled at 1 kHz for 5 s and rounded to integer counts, like an encoder.
    let rate = 1000.0;
    let (amp, w) = (2000.0, 2.0 * std::f64::consts::PI);
    let n = 5000;
    let t: Vec<f64> = (0..n).map(|i| i as f64 / rate).collect();
    let truth: Vec<[f64; 3]> = t
        .iter()
        .map(|&t| {
            [
                amp * (w * t).sin(),
                amp * w * (w * t).cos(),
                -amp * w * w * (w * t).sin(),
            ]
        })
        .collect();
    let y: Vec<f64> = truth.iter().map(|v| v[0].round()).collect();
    let (s, fit) =
        UniformCubicSpline::smoothing_to_rms(0.0, rate, &y, QUANTISATION_RMS_COUNTS).unwrap();
    assert!(
        (fit.residual_rms - QUANTISATION_RMS_COUNTS).abs() < 1e-6,
        "{fit:?}"
    );
    // Away from the natural end conditions (the sine has curvature at the ends), 0.25 s margin.
    let (mut e0, mut e1, mut e2) = (0.0f64, 0.0f64, 0.0f64);
    let (mut raw1, mut raw2) = (0.0f64, 0.0f64);
    for i in 250..n - 250 {
        let [v, d1, d2] = s.at_knot(i);
        e0 = e0.max((v - truth[i][0]).abs());
        e1 = e1.max((d1 - truth[i][1]).abs());
        e2 = e2.max((d2 - truth[i][2]).abs());
        raw1 = raw1.max(((y[i + 1] - y[i - 1]) * rate / 2.0 - truth[i][1]).abs());
        raw2 = raw2.max(((y[i + 1] - 2.0 * y[i] + y[i - 1]) * rate * rate - truth[i][2]).abs());
    }
    println!(
        "smoothing spline on quantised sine: lambda {:.3e}, rms {:.4} counts; max error q {e0:.3} counts, \
         qd {e1:.2} counts/s ({:.3}% of peak; raw central difference {raw1:.0}), qdd {e2:.0} counts/s^2 \
         ({:.2}% of peak; raw second difference {raw2:.0})",
        fit.lambda,
        fit.residual_rms,
        100.0 * e1 / (amp * w),
        100.0 * e2 / (amp * w * w)
    );
    assert!(e0 < 0.5, "q error {e0} counts");
    assert!(e1 < 0.005 * amp * w, "qd error {e1}");
    assert!(e2 < 0.05 * amp * w * w, "qdd error {e2}");
    assert!(
        raw2 > 20.0 * e2,
        "the spline should beat raw differences by far"
    );
}

#[test]
fn smoothing_spline_gain_is_one_half_at_the_cutoff() {
    // Sines at f_c/4, f_c and 4 f_c through the smoothing spline of lambda_for_cutoff(rate, f_c): gains
    // 1/(1+1/256), 1/2 and 1/257 (exact discrete gain differs by O(ω²/6); ends excluded).
    let (rate, fc) = (1000.0, WALK_CUTOFF_HZ);
    let lambda = lambda_for_cutoff(rate, fc);
    for (f, expect) in [
        (fc / 4.0, 256.0 / 257.0),
        (fc, 0.5),
        (4.0 * fc, 1.0 / 257.0),
    ] {
        let w = 2.0 * std::f64::consts::PI * f;
        let y: Vec<f64> = (0..4000).map(|i| (w * i as f64 / rate).sin()).collect();
        let s = UniformCubicSpline::smoothing(0.0, rate, &y, lambda).unwrap();
        let amp = (1000..3000)
            .map(|i| s.at_knot(i)[0].abs())
            .fold(0.0, f64::max);
        println!("f = {f:6.2} Hz: gain {amp:.4}, expected {expect:.4}");
        assert!(
            (amp - expect).abs() < 0.02 * expect.max(0.05),
            "{f} Hz: gain {amp}, expected {expect}"
        );
    }
}

#[test]
fn smoothing_spline_satisfies_reinsch_conditions() {
    // For any λ the fit must satisfy y - g = λ Q γ and Qᵀ g = R γ (sample units), γ the knot second derivatives.
    let mut rng = Lcg(12345);
    let y: Vec<f64> = (0..40)
        .map(|i| (i as f64 * 0.3).sin() * 10.0 + rng.next())
        .collect();
    for lambda in [0.0, 0.01, 1.0, 100.0, 1e6] {
        let s = UniformCubicSpline::smoothing(0.0, 1.0, &y, lambda).unwrap();
        let n = y.len();
        let g: Vec<f64> = (0..n).map(|i| s.at_knot(i)[0]).collect();
        let m: Vec<f64> = (0..n).map(|i| s.at_knot(i)[2]).collect();
        assert_eq!(m[0], 0.0);
        assert_eq!(m[n - 1], 0.0);
        let scale = 1.0 + lambda;
        for i in 0..n {
            let gm = if i > 0 { m[i - 1] } else { 0.0 };
            let gp = if i + 1 < n { m[i + 1] } else { 0.0 };
            let r = y[i] - g[i] - lambda * (gm - 2.0 * m[i] + gp);
            assert!(
                r.abs() < 1e-9 * scale,
                "lambda {lambda}, knot {i}: y - g - λQγ = {r}"
            );
        }
        for j in 1..n - 1 {
            let r = (g[j - 1] - 2.0 * g[j] + g[j + 1]) - (m[j - 1] + 4.0 * m[j] + m[j + 1]) / 6.0;
            assert!(r.abs() < 1e-9, "lambda {lambda}, knot {j}: Qᵀg - Rγ = {r}");
        }
        // C² continuity across an interior knot.
        let (a, b) = (s.eval(17.0 - 1e-7), s.eval(17.0 + 1e-7));
        assert!(
            (a[1] - b[1]).abs() < 1e-5 && (a[2] - b[2]).abs() < 1e-5,
            "{a:?} {b:?}"
        );
    }
    // λ = 0 interpolates, straight data are reproduced exactly.
    let s = UniformCubicSpline::interpolating(0.0, 1.0, &y).unwrap();
    assert_eq!(s.knot_values(), &y[..]);
    let line: Vec<f64> = (0..10).map(|i| 3.0 - 2.0 * i as f64).collect();
    let (s, fit) = UniformCubicSpline::smoothing_to_rms(0.0, 10.0, &line, 0.1).unwrap();
    assert!(fit.straight);
    for i in 0..10 {
        assert_eq!(s.at_knot(i), [line[i], -20.0, 0.0]);
    }
    assert!(matches!(
        UniformCubicSpline::interpolating(0.0, 1.0, &[1.0, 2.0]),
        Err(SplineError::TooFewSamples(2))
    ));
    assert!(UniformCubicSpline::smoothing(0.0, 1.0, &y, -1.0).is_err());
    assert!(UniformCubicSpline::not_a_knot(0.0, 1.0, &[1.0, f64::NAN, 3.0, 4.0]).is_err());
}

// ------------------------------------------------------------------------------------------------------------
// Parsing and the encoder mapping
// ------------------------------------------------------------------------------------------------------------

const FIRST_WALK_ROW: &str =
    "1,2,0,39,3696,9537,-5841,-334,18810,-2000,0,8800,0,39,-3730,-9537,5806,425,-18810,2000,0,-8800,418,60,60,R,R,R,R\r\n";

#[test]
fn walk_encoder_row_to_urdf_radians() {
    let rows = parse_walk_m03(&FIRST_WALK_ROW.repeat(3), Path::new("literal")).unwrap();
    assert_eq!(rows.len(), 3);
    assert_eq!(rows[0][0], 0); // field 3
    assert_eq!(rows[0][3], 9537); // field 6, right knee
    let q = walk_counts_to_urdf(&rows[0]);
    let get = |name: &str| q[WHOLE_BODY_JOINTS.iter().position(|n| *n == name).unwrap()];
    let close = |a: f64, b: f64| assert!((a - b).abs() < 1e-15, "{a} vs {b}");
    // 9537 counts / 209 = 45.6316 deg.
    close(get("R_LFE_R_KN_joint"), 0.7964212955153072);
    close(get("L_LFE_L_KN_joint"), 0.7964212955153072); // field 16 = -9537, sign -1
    close(get("R_LAA_R_LFE_joint"), -0.30864769930004987); // field 5 = 3696, sign -1
    close(get("R_KN_R_AFE_joint"), -0.48777359621525734); // field 7 = -5841, sign +1
    close(get("R_LR_R_LAA_joint"), 0.0032568344893674096); // field 4 = 39
    close(get("R_AFE_R_AAA_joint"), 0.02789186460124909); // field 8 = -334, sign -1
    close(get("CHEST_R_SFE_joint"), std::f64::consts::FRAC_PI_2); // 18810 counts = 90 deg: arm hanging
    close(get("CHEST_L_SFE_joint"), std::f64::consts::FRAC_PI_2); // field 19 = -18810, sign -1
    close(get("R_SFE_R_SAA_joint"), -0.16701715330089278);
    close(get("L_SFE_L_SAA_joint"), 0.16701715330089278);
    close(get("R_SHR_R_EB_joint"), -0.7348754745239282); // field 12 = 8800, sign -1
    close(get("L_SHR_L_EB_joint"), -0.7348754745239282);
    close(get("WAIST_CHEST_joint"), 0.03490658503988659); // 418 counts = 2 deg
    close(get("CHEST_H_PAN_joint"), 0.005010514599026783);
    assert_eq!(
        get("WAIST_R_LR_joint").to_bits(),
        0.0f64.to_bits(),
        "no negative zero"
    );
    // The stance is symmetric and the soles are parallel to the pelvis: LFE + KN + AFE ≈ 0 on both sides.
    let r = get("R_LAA_R_LFE_joint") + get("R_LFE_R_KN_joint") + get("R_KN_R_AFE_joint");
    let l = get("L_LAA_L_LFE_joint") + get("L_LFE_L_KN_joint") + get("L_KN_L_AFE_joint");
    assert!(
        r.abs() < 0.1f64.to_radians() && l.abs() < 0.1f64.to_radians(),
        "sole pitch {r} {l}"
    );
    assert!((get("R_LFE_R_KN_joint") - get("L_LFE_L_KN_joint")).abs() < 1e-12);
}

#[test]
fn parse_errors_name_file_line_and_field() {
    let path = Path::new("some/dir/m03.csv");
    let bad = format!(
        "{FIRST_WALK_ROW}{}",
        FIRST_WALK_ROW.replace(",-5841,", ",-58x1,")
    );
    let e = parse_walk_m03(&bad, path).unwrap_err();
    let msg = e.to_string();
    assert!(
        msg.contains("some/dir/m03.csv") && msg.contains("line 2") && msg.contains("field 7"),
        "{msg}"
    );
    assert!(msg.contains("-58x1"), "{msg}");
    let short = format!("{FIRST_WALK_ROW}1,2,3\n{FIRST_WALK_ROW}");
    let msg = parse_walk_m03(&short, path).unwrap_err().to_string();
    assert!(msg.contains("line 2") && msg.contains("3 fields"), "{msg}");
    let msg = parse_matrix_csv("1,2,3\n4,5,abc\n", Path::new("q.csv"))
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("q.csv") && msg.contains("line 2") && msg.contains("field 3"),
        "{msg}"
    );
    let msg = parse_matrix_csv("1,2,3\n4,5\n", Path::new("q.csv"))
        .unwrap_err()
        .to_string();
    assert!(msg.contains("line 2"), "{msg}");
    let msg = walk_m03(Path::new("/nonexistent/m03.csv"))
        .unwrap_err()
        .to_string();
    assert!(msg.contains("/nonexistent/m03.csv"), "{msg}");
    let msg = circles_from_rows(&vec![vec![0.0; 10]; 7], Path::new("q.csv"))
        .unwrap_err()
        .to_string();
    assert!(msg.contains("7 rows"), "{msg}");
}

#[test]
fn csv_header_and_number_format() {
    let t = JointTrajectory {
        time: vec![0.0, 0.005],
        joint_names: vec!["a".into(), "b".into()],
        q: vec![vec![-0.0, 0.1], vec![1.0 / 3.0, -2.5]],
        qd: vec![vec![0.0, 1e-7], vec![3.0, 4.0]],
        qdd: vec![vec![5.0, 6.0], vec![7.0, 8.0]],
        root: None,
    };
    let s = String::from_utf8(t.to_csv_bytes()).unwrap();
    assert_eq!(
        s,
        "time,q:a,q:b,qd:a,qd:b,qdd:a,qdd:b\n0.0,-0.0,0.1,0.0,1e-7,5.0,6.0\n0.005,0.3333333333333333,-2.5,3.0,4.0,7.0,8.0\n"
    );
    let d = t.decimate(2);
    assert_eq!(d.time, vec![0.0]);
}

// ------------------------------------------------------------------------------------------------------------
// Walk
// ------------------------------------------------------------------------------------------------------------

#[test]
fn walk_shape_inserted_frames_and_fits() {
    let ((traj, report), raw) = (walk(), raw_walk_counts());
    assert_eq!(raw.len(), 17902, "m03.csv has 17902 rows at 1 ms");
    // Two rows repeat the previous one while the legs move at 18 counts/ms: inserted frames, dropped.
    assert_eq!(report.dropped_lines, vec![7673, 10234]);
    for &line in &report.dropped_lines {
        let i = line - 1;
        assert_eq!(raw[i], raw[i - 1]);
        let speed = |a: usize, b: usize| {
            (0..23)
                .map(|j| (raw[b][j] - raw[a][j]).abs())
                .max()
                .unwrap()
        };
        println!(
            "line {line}: speed before {} after {} counts/ms",
            speed(i - 2, i - 1),
            speed(i, i + 1)
        );
    }
    assert_eq!(traj.len(), 17900);
    assert_eq!(traj.time[1], 0.001);
    assert_eq!(*traj.time.last().unwrap(), 17.899);
    assert_eq!(
        traj.joint_names,
        WHOLE_BODY_JOINTS.map(String::from).to_vec()
    );
    let lambda = lambda_for_cutoff(WALK_RATE_HZ, WALK_CUTOFF_HZ);
    for (name, fit) in traj.joint_names.iter().zip(&report.fits) {
        if fit.straight {
            println!("{name:>20}: constant");
            continue;
        }
        println!(
            "{name:>20}: residual rms {:.3} counts (quantisation alone: 0.289)",
            fit.residual_rms
        );
        assert_eq!(fit.lambda, lambda);
        // Above the rounding noise (the 10 ms keyframe interpolation and hip-roll jitter are removed too), but
        // far below the 209-counts-per-degree scale.
        assert!(
            fit.residual_rms > QUANTISATION_RMS_COUNTS && fit.residual_rms < 2.5,
            "{name}: {fit:?}"
        );
    }
    let moving = report.fits.iter().filter(|f| !f.straight).count();
    assert_eq!(
        moving, 14,
        "14 moving joints (legs 2x5 without hip yaw, shoulder pitch and elbow x2)"
    );
}

#[test]
fn walk_smoothed_angles_stay_near_the_raw_counts() {
    let ((traj, report), mut raw) = (walk(), raw_walk_counts());
    for &line in report.dropped_lines.iter().rev() {
        raw.remove(line - 1);
    }
    assert_eq!(raw.len(), traj.len());
    let mut worst = [0.0f64; 23];
    for (i, counts) in raw.iter().enumerate() {
        let q_raw = walk_counts_to_urdf(counts);
        for j in 0..23 {
            worst[j] = worst[j].max((traj.q[i][j] - q_raw[j]).abs());
        }
    }
    for (j, name) in traj.joint_names.iter().enumerate() {
        let c = worst[j] / counts_to_radians(1.0);
        println!(
            "{name:>20}: max |smoothed - raw| = {c:6.2} counts ({:.4} deg)",
            worst[j].to_degrees()
        );
        assert!(c < 25.0, "{name}: {c} counts");
    }
    // Constant channels are reproduced bit for bit, with zero derivatives.
    let q0 = walk_counts_to_urdf(&raw[0]);
    for name in [
        "WAIST_R_LR_joint",
        "R_SFE_R_SAA_joint",
        "WAIST_CHEST_joint",
        "H_PAN_H_TILT_joint",
    ] {
        let j = traj.joint_index(name).unwrap();
        assert!(traj.q.iter().all(|r| r[j] == q0[j]), "{name}");
        assert!(
            traj.qd.iter().chain(&traj.qdd).all(|r| r[j] == 0.0),
            "{name}"
        );
    }
}

#[test]
fn walk_accelerations_match_the_100hz_keyframes() {
    // The legs' counts are 100 Hz keyframes (every 10th row once the inserted frames are dropped) linearly
    // interpolated to 1 kHz. Second differences of the keyframes (noise ~0.6 rad/s^2) give the designed peak
    // accelerations; the 25 Hz spline should reproduce them within ~10 %.
    let ((traj, report), mut raw) = (walk(), raw_walk_counts());
    for &line in report.dropped_lines.iter().rev() {
        raw.remove(line - 1);
    }
    for name in [
        "R_LAA_R_LFE_joint",
        "R_LFE_R_KN_joint",
        "R_KN_R_AFE_joint",
        "L_LAA_L_LFE_joint",
        "L_LFE_L_KN_joint",
        "L_KN_L_AFE_joint",
    ] {
        let j = traj.joint_index(name).unwrap();
        let map = WALK_MAP[j];
        let key: Vec<f64> = raw
            .iter()
            .step_by(10)
            .map(|c| map.sign * counts_to_radians(c[map.source - 3] as f64))
            .collect();
        let peak_key = key
            .windows(3)
            .map(|w| ((w[0] - 2.0 * w[1] + w[2]) / 1e-4).abs())
            .fold(0.0, f64::max);
        let peak = traj.qdd.iter().map(|r| r[j].abs()).fold(0.0, f64::max);
        println!(
            "{name:>20}: peak |qdd| spline {peak:6.2}, 100 Hz keyframes {peak_key:6.2} rad/s^2"
        );
        assert!(
            (peak / peak_key - 1.0).abs() < 0.12,
            "{name}: {peak} vs {peak_key}"
        );
    }
}

#[test]
fn walk_within_urdf_limits() {
    let (traj, _) = walk();
    for (j, name) in traj.joint_names.iter().enumerate() {
        let (lo, hi) = limits_deg(name);
        let mn = traj
            .q
            .iter()
            .map(|r| r[j])
            .fold(f64::INFINITY, f64::min)
            .to_degrees();
        let mx = traj
            .q
            .iter()
            .map(|r| r[j])
            .fold(f64::NEG_INFINITY, f64::max)
            .to_degrees();
        println!("{name:>20}: {mn:8.3} .. {mx:8.3} deg   URDF {lo:7.1} .. {hi:6.1}");
        // No tolerance needed: the walk stays inside every URDF range.
        assert!(
            mn >= lo && mx <= hi,
            "{name}: {mn}..{mx} outside {lo}..{hi} deg"
        );
    }
}

#[test]
fn walk_velocity_and_acceleration_peaks() {
    let (traj, _) = walk();
    let (mut peak_qd, mut peak_qdd) = (0.0f64, 0.0f64);
    for (j, name) in traj.joint_names.iter().enumerate() {
        let pv = traj.qd.iter().map(|r| r[j].abs()).fold(0.0, f64::max);
        let pa = traj.qdd.iter().map(|r| r[j].abs()).fold(0.0, f64::max);
        println!("{name:>20}: peak |qd| {pv:7.3} rad/s, peak |qdd| {pa:8.2} rad/s^2");
        peak_qd = peak_qd.max(pv);
        peak_qdd = peak_qdd.max(pa);
    }
    println!("overall: peak |qd| {peak_qd:.3} rad/s, peak |qdd| {peak_qdd:.2} rad/s^2");
    // The raw data move at most 28 counts/ms (2.34 rad/s); one count per ms² is 84 rad/s^2, so raw second
    // differences are meaningless, while the smoothed peaks stay at the keyframes' ~60 rad/s^2.
    assert!(peak_qd < 2.5, "peak qd {peak_qd}");
    assert!(peak_qdd < 80.0, "peak qdd {peak_qdd}");
    // Analytic derivatives agree with differences of the spline itself.
    let h = 1.0 / WALK_RATE_HZ;
    for i in (1..traj.len() - 1).step_by(37) {
        for j in 0..23 {
            let cd = (traj.q[i + 1][j] - traj.q[i - 1][j]) / (2.0 * h);
            assert!(
                (cd - traj.qd[i][j]).abs() < 1e-3,
                "sample {i} joint {j}: {cd} vs {}",
                traj.qd[i][j]
            );
            let cd2 = (traj.qd[i + 1][j] - traj.qd[i - 1][j]) / (2.0 * h);
            assert!(
                (cd2 - traj.qdd[i][j]).abs() < 0.5,
                "sample {i} joint {j}: {cd2} vs {}",
                traj.qdd[i][j]
            );
        }
    }
}

// ------------------------------------------------------------------------------------------------------------
// Circles
// ------------------------------------------------------------------------------------------------------------

#[test]
fn circles_mapping_and_derivatives() {
    let dir = seed_dir();
    let traj = circles(&dir.join("circles")).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(traj.len(), 50);
    assert_eq!(traj.time[49], 0.98);
    assert_eq!(
        traj.joint_names,
        UPPER_BODY_JOINTS.map(String::from).to_vec()
    );
    // First sample, literal values of q.csv column 1 (rows 2,4,6,8 right arm; 1,3,5,7 left arm).
    assert_eq!(
        traj.q[0],
        vec![
            1.0021,
            -0.083509,
            8.3509e-05,
            -1.5032,
            1.0021,
            0.083509,
            -8.3509e-05,
            -1.5032
        ]
    );
    for (j, name) in traj.joint_names.iter().enumerate() {
        let (lo, hi) = limits_deg(name);
        for r in &traj.q {
            let d = r[j].to_degrees();
            assert!(d >= lo && d <= hi, "{name}: {d} deg outside {lo}..{hi}");
        }
    }
    // The file is one cycle, but not a C² periodic one: the elbow's second difference across the wrap-around
    // (last sample → first) jumps by ~20 rad/s², hence the not-a-knot spline rather than a periodic one.
    let rows = read_matrix_csv(&dir.join("circles/q.csv")).unwrap();
    let elbow = &rows[7];
    let n = elbow.len();
    let (first, last) = (
        (elbow[0] - 2.0 * elbow[1] + elbow[2]) * 2500.0,
        (elbow[n - 3] - 2.0 * elbow[n - 2] + elbow[n - 1]) * 2500.0,
    );
    println!("elbow second differences: first {first:.2}, last {last:.2} rad/s^2");
    assert!(first - last > 15.0);
    // Compare with the authors' finite differences: qd.csv = diff(q)/Ts ≈ q̇ at mid-intervals, qdd.csv =
    // diff(q,2)/Ts² ≈ q̈ at the interior samples (computed by the authors before rounding q to 5 digits, so they
    // are smoother than differences of q.csv).
    let qd_a = read_matrix_csv(&dir.join("circles/qd.csv")).unwrap();
    let qdd_a = read_matrix_csv(&dir.join("circles/qdd.csv")).unwrap();
    let mut spl = Vec::new();
    for map in CIRCLES_MAP.iter() {
        let y: Vec<f64> = rows[map.source - 1].iter().map(|v| map.sign * v).collect();
        spl.push(UniformCubicSpline::not_a_knot(0.0, CIRCLES_RATE_HZ, &y).unwrap());
    }
    let (mut e1, mut e2, mut p1, mut p2) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for (j, map) in CIRCLES_MAP.iter().enumerate() {
        let r = map.source - 1;
        assert_eq!((qd_a[r].len(), qdd_a[r].len()), (49, 48));
        for k in 0..qd_a[r].len() {
            let t = (k as f64 + 0.5) / CIRCLES_RATE_HZ;
            e1 = e1.max((spl[j].eval(t)[1] - map.sign * qd_a[r][k]).abs());
            p1 = p1.max(qd_a[r][k].abs());
        }
        for k in 0..qdd_a[r].len() {
            e2 = e2.max((traj.qdd[k + 1][j] - map.sign * qdd_a[r][k]).abs());
            p2 = p2.max(qdd_a[r][k].abs());
        }
    }
    let pv = traj
        .qd
        .iter()
        .flatten()
        .map(|v| v.abs())
        .fold(0.0, f64::max);
    let pa = traj
        .qdd
        .iter()
        .flatten()
        .map(|v| v.abs())
        .fold(0.0, f64::max);
    println!("circles: peak |qd| {pv:.3} rad/s, peak |qdd| {pa:.2} rad/s^2");
    println!("vs authors' differences: qd max diff {e1:.4} (peak {p1:.3}), qdd max diff {e2:.3} (peak {p2:.2})");
    assert!(e1 < 0.01 * p1, "qd differs from the authors' by {e1}");
    assert!(e2 < 0.12 * p2, "qdd differs from the authors' by {e2}");
}
