//! The authors' recorded trajectories give torques of plausible size: the inverse dynamics of
//! `data/seed_circles.csv` (upper body) and `data/seed_walk_m03.csv` (whole body; the recording
//! does not say which foot supports, so a sample counts as single support on one sole when the
//! other is lifted by at least half its peak swing height, and uses that sole's model) stay
//! within a stated factor of the effort limits; the peak per joint is printed.
use hoap3::models::builtin;
use spatial::{forward_kinematics, pose_of, rnea, Data, Model};

/// Reads a trajectory CSV of the project's format: returns (q, qd, qdd) rows in model order.
fn read(path: &str, model: &Model) -> Vec<[Vec<f64>; 3]> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let col = |prefix: &str, joint: &str| {
        let name = format!("{prefix}:{joint}");
        header
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("{path}: no column {name}"))
    };
    let idx: Vec<[usize; 3]> = model
        .joint_names()
        .map(|j| [col("q", j), col("qd", j), col("qdd", j)])
        .collect();
    lines
        .map(|line| {
            let f: Vec<f64> = line
                .split(',')
                .map(|x| x.parse().unwrap_or(f64::NAN))
                .collect();
            let pick = |k: usize| idx.iter().map(|c| f[c[k]]).collect::<Vec<f64>>();
            [pick(0), pick(1), pick(2)]
        })
        .collect()
}

/// Largest |τ| per joint over the file, and the largest ratio to the effort limit.
fn peaks(model: &Model, rows: &[[Vec<f64>; 3]]) -> (Vec<f64>, f64) {
    let mut data = Data::new(model);
    let mut peak = vec![0.0f64; model.dof()];
    for [q, qd, qdd] in rows {
        let tau = rnea(model, &mut data, q, qd, qdd, None);
        for (p, t) in peak.iter_mut().zip(tau) {
            *p = p.max(t.abs());
        }
    }
    let worst = model
        .bodies()
        .iter()
        .zip(&peak)
        .map(|(b, p)| p / b.limits.effort.unwrap())
        .fold(0.0, f64::max);
    (peak, worst)
}

fn report(name: &str, model: &Model, peak: &[f64]) {
    for (b, p) in model.bodies().iter().zip(peak) {
        println!(
            "{name:18} {:22} peak |τ| {p:7.3} N·m (limit {})",
            b.joint_name,
            b.limits.effort.unwrap()
        );
    }
}

#[test]
fn seed_circles_torques_are_within_the_effort_limits() {
    let model = builtin("hoap3-upper").unwrap();
    let rows = read(
        concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/seed_circles.csv"),
        &model,
    );
    assert_eq!(rows.len(), 50);
    let (peak, worst) = peaks(&model, &rows);
    report("seed_circles", &model, &peak);
    // Slow arm circles: every torque below its limit (factor 1).
    assert!(worst < 1.0, "largest |τ|/limit = {worst}");
    assert!(
        peak.iter().all(|p| *p > 1e-3),
        "every arm joint carries load"
    );
}

#[test]
fn seed_walk_torques_are_plausible() {
    let right = builtin("hoap3-right").unwrap();
    let left = builtin("hoap3-left").unwrap();
    let rows = read(
        concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/seed_walk_m03.csv"),
        &right,
    );
    assert!(rows.len() > 3000);
    // The lower sole supports: compare the soles' heights in the right-support model (z up).
    let mut data = Data::new(&right);
    let left_foot = right.locate("L_FOOT").unwrap();
    let map: Vec<usize> = right
        .joint_names()
        .map(|j| left.joint_index(j).unwrap())
        .collect();
    let to_left = |v: &[f64]| {
        let mut o = vec![0.0; v.len()];
        for (i, &j) in map.iter().enumerate() {
            o[j] = v[i];
        }
        o
    };
    // Height of the left sole above the right one (right-support model, z up).
    let dz: Vec<f64> = rows
        .iter()
        .map(|[q, _, _]| {
            forward_kinematics(&right, &mut data, q);
            pose_of(&right, &data, left_foot).translation.z
        })
        .collect();
    // Single support: the other sole lifted by at least half its peak swing height (17.8 mm
    // for the left, 25.3 mm for the right). With a fixed 5 mm instead, left support would take
    // in samples with the right sole 5–12.7 mm up, during the weight transfer (double support,
    // statically indeterminate, not what these models describe): there the left-stance torques
    // reached 3.05× the effort limits, against 1.02× for the right stance.
    let lift_left = dz.iter().cloned().fold(0.0, f64::max);
    let lift_right = -dz.iter().cloned().fold(0.0, f64::min);
    assert!(
        lift_left > 0.01 && lift_right > 0.01,
        "each foot swings at least 1 cm"
    );
    let (mut on_right, mut on_left) = (Vec::new(), Vec::new());
    for ([q, qd, qdd], &h) in rows.iter().zip(&dz) {
        if h <= -0.5 * lift_right {
            on_left.push([to_left(q), to_left(qd), to_left(qdd)]);
        } else if h >= 0.5 * lift_left {
            on_right.push([q.clone(), qd.clone(), qdd.clone()]);
        }
    }
    println!(
        "{} samples on the right sole, {} on the left",
        on_right.len(),
        on_left.len()
    );
    assert!(
        on_right.len() > 300 && on_left.len() > 300,
        "both feet support in turn"
    );
    let (peak_r, worst_r) = peaks(&right, &on_right);
    let (peak_l, worst_l) = peaks(&left, &on_left);
    report("walk, right sole", &right, &peak_r);
    report("walk, left sole", &left, &peak_l);
    // Both single supports stay within the effort limits up to 10 % (peaks 1.02× on the right
    // sole, at the right hip roll, and 0.97× on the left): the mirrored phases agree.
    println!("largest |τ|/limit: right support {worst_r:.3}, left support {worst_l:.3}");
    assert!(
        worst_r < 1.1,
        "right support: largest |τ|/limit = {worst_r}"
    );
    assert!(worst_l < 1.1, "left support: largest |τ|/limit = {worst_l}");
}
