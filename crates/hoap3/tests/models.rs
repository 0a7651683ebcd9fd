//! Physical checks of the HOAP-3 models: mass, height, CoM, mirror symmetry, gravity
//! torques at rest, and the transformations on the real robot.
use hoap3::models::{self, builtin, BUILTIN_NAMES};
use nalgebra::{Matrix3, Vector3};
use spatial::model::{lock::lock, reroot::reroot};
use spatial::random::{random_state, Rng};
use spatial::{
    center_of_mass, forward_kinematics, gravity_torques, pose_of, rnea, Data, Inertia, Location,
    Model,
};

fn zero(m: &Model) -> Vec<f64> {
    vec![0.0; m.dof()]
}

#[test]
fn builtins_have_the_documented_sizes_roots_and_joint_orders() {
    let expect = [
        ("hoap3-upper", 8, "CHEST"),
        ("hoap3-right", 23, "R_FOOT"),
        ("hoap3-left", 23, "L_FOOT"),
        ("hoap3", 26, "WAIST"),
        ("hoap3-floating", 29, "WAIST"),
    ];
    for (name, dof, root) in expect {
        let m = builtin(name).unwrap();
        assert_eq!((m.dof(), m.root_name()), (dof, root), "{name}");
    }
    assert_eq!(BUILTIN_NAMES.len(), 5);
    let right = models::joint_order(&builtin("hoap3-right").unwrap());
    assert_eq!(
        &right[..6],
        [
            "R_AFE_R_AAA_joint",
            "R_KN_R_AFE_joint",
            "R_LFE_R_KN_joint",
            "R_LAA_R_LFE_joint",
            "R_LR_R_LAA_joint",
            "WAIST_R_LR_joint"
        ]
    );
    let upper = models::joint_order(&builtin("hoap3-upper").unwrap());
    let expected: Vec<&str> = models::RIGHT_ARM
        .iter()
        .chain(&models::LEFT_ARM)
        .copied()
        .collect();
    assert_eq!(upper, expected);
    assert!(builtin("hoap4")
        .unwrap_err()
        .to_string()
        .contains("hoap3-upper"));
}

#[test]
fn total_mass_height_and_centre_of_mass() {
    for name in BUILTIN_NAMES {
        let m = builtin(name).unwrap();
        assert!(
            (m.total_mass() - 8.80).abs() < 0.01,
            "{name}: {}",
            m.total_mass()
        );
    }
    let m = builtin("hoap3-right").unwrap();
    let mut data = Data::new(&m);
    forward_kinematics(&m, &mut data, &zero(&m));
    let head = pose_of(&m, &data, m.locate("HEAD").unwrap()).translation;
    assert!((head.z - 0.603).abs() < 0.002, "height {}", head.z);
    // Gravity is along −z of the sole frame: the robot stands upright.
    assert_eq!(m.gravity(), Vector3::new(0.0, 0.0, -9.81));
    let com = center_of_mass(&m, &mut data, &zero(&m));
    // models/README.md: 0.3174 m above the soles, 0.8 mm behind the sole-centre line, 44.3 mm
    // to the left of the right sole centre (in the R_FOOT frame: x forward, y left, z up).
    assert!(
        (com - Vector3::new(-0.000771, 0.044346, 0.317432)).norm() < 2e-6,
        "{com:?}"
    );
    let left = pose_of(&m, &data, m.locate("L_FOOT").unwrap());
    assert!(
        (left.translation - Vector3::new(0.0, 0.088, 0.0)).norm() < 1e-12,
        "{:?}",
        left.translation
    );
    assert!((left.rotation - Matrix3::identity()).abs().max() < 1e-12);
}

/// WAIST is (forward x, up y, right z): the sagittal mirror is z → −z.
const MIRROR: Matrix3<f64> = Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, -1.0);

fn mirror_joint(name: &str) -> String {
    // CHEST_R_SFE_joint ↔ CHEST_L_SFE_joint, R_LR_R_LAA_joint ↔ L_LR_L_LAA_joint: swap the
    // one-letter side tokens.
    name.split('_')
        .map(|t| match t {
            "R" => "L",
            "L" => "R",
            t => t,
        })
        .collect::<Vec<_>>()
        .join("_")
}

/// Mirror sign of each joint of `m` (WAIST-rooted, q = 0): +1 if the mirrored joint rotates the
/// same way, −1 if opposite (axial vectors mirror as a ↦ −M a).
fn mirror_signs(whole: &Model) -> Vec<(String, String, f64)> {
    let mut data = Data::new(whole);
    forward_kinematics(whole, &mut data, &zero(whole));
    whole
        .bodies()
        .iter()
        .enumerate()
        .map(|(i, b)| {
            let other = mirror_joint(&b.joint_name);
            let j = whole
                .joint_index(&other)
                .unwrap_or_else(|| panic!("{other}"));
            let a = data.body_poses()[i].rotation * b.joint.axis();
            let a2 = data.body_poses()[j].rotation * whole.bodies()[j].joint.axis();
            let s = a2.dot(&(-(MIRROR * a)));
            assert!(
                (s.abs() - 1.0).abs() < 1e-12,
                "{}: axes do not mirror ({s})",
                b.joint_name
            );
            (b.joint_name.clone(), other, s.signum())
        })
        .collect()
}

/// The WAIST-rooted model with mirror-symmetric mass properties: each left body gets the mirror
/// image of its right partner, centre bodies the average of themselves and their mirror.
fn symmetrised(whole: &Model) -> Model {
    let mut data = Data::new(whole);
    forward_kinematics(whole, &mut data, &zero(whole));
    let world = |i: Option<usize>| i.map_or(spatial::Pose::IDENTITY, |i| data.body_poses()[i]);
    let mirrored = |from: Option<usize>, into: Option<usize>, inertia: &Inertia| {
        let (pa, pb) = (world(from), world(into));
        let c = pb.rotation.transpose()
            * (MIRROR * pa.transform_point(&inertia.com()) - pb.translation);
        let r = pb.rotation.transpose() * MIRROR * pa.rotation;
        Inertia::from_com(
            inertia.mass,
            c,
            r * inertia.inertia_about_com() * r.transpose(),
        )
    };
    let average = |a: &Inertia, b: &Inertia| {
        Inertia::new(
            0.5 * (a.mass + b.mass),
            0.5 * (a.first_moment + b.first_moment),
            0.5 * (a.rotational + b.rotational),
        )
    };
    let root = whole.root_inertia();
    let mut m = whole
        .with_inertia(
            whole.root_name(),
            average(root, &mirrored(None, None, root)),
        )
        .unwrap();
    for (i, b) in whole.bodies().iter().enumerate() {
        let j = whole.body_index(&mirror_joint(&b.name)).unwrap_or(i);
        let new = if j == i {
            average(&b.inertia, &mirrored(Some(i), Some(i), &b.inertia))
        } else if b.name.starts_with("L_") {
            let right = &whole.bodies()[j];
            mirrored(Some(j), Some(i), &right.inertia)
        } else {
            b.inertia
        };
        m = m.with_inertia(&b.name, new).unwrap();
    }
    m
}

fn support_models(whole: &Model) -> (Model, Model) {
    let locked: Vec<(String, f64)> = models::LOCKED_IN_WHOLE_BODY
        .iter()
        .map(|j| (j.to_string(), 0.0))
        .collect();
    let reduced = lock(whole, &locked).unwrap();
    (
        reroot(&reduced, "R_FOOT").unwrap(),
        reroot(&reduced, "L_FOOT").unwrap(),
    )
}

/// Largest |τ_left(mirrored state) − s τ_right(state)| relative to max |τ|, over random states.
fn mirror_torque_error(whole: &Model, right: &Model, left: &Model) -> f64 {
    let signs = mirror_signs(whole);
    let sign_of = |j: &str| signs.iter().find(|s| s.0 == j).unwrap();
    let mut rng = Rng::new(42);
    let mut worst = 0.0f64;
    for _ in 0..20 {
        let (q, qd, qdd) = random_state(&mut rng, right.dof());
        let mut ql = vec![0.0; left.dof()];
        let mut qdl = ql.clone();
        let mut qddl = ql.clone();
        for (k, name) in right.joint_names().enumerate() {
            let (_, other, s) = sign_of(name);
            let kl = left.joint_index(other).unwrap();
            ql[kl] = s * q[k];
            qdl[kl] = s * qd[k];
            qddl[kl] = s * qdd[k];
        }
        let mut dr = Data::new(right);
        let mut dl = Data::new(left);
        let tr = rnea(right, &mut dr, &q, &qd, &qdd, None).to_vec();
        let tl = rnea(left, &mut dl, &ql, &qdl, &qddl, None).to_vec();
        let scale = tr.iter().fold(0.0f64, |m, t| m.max(t.abs()));
        for (k, name) in right.joint_names().enumerate() {
            let (_, other, s) = sign_of(name);
            let kl = left.joint_index(other).unwrap();
            worst = worst.max((tl[kl] - s * tr[k]).abs() / scale);
        }
    }
    worst
}

#[test]
fn left_support_model_mirrors_right_support_model() {
    let whole = models::hoap3().unwrap();
    // Exactly, on a symmetrised copy of the mass data.
    let sym = symmetrised(&whole);
    let (r, l) = support_models(&sym);
    let e = mirror_torque_error(&sym, &r, &l);
    assert!(
        e < 1e-12,
        "symmetrised: mirrored torques differ by {e:e} (relative)"
    );
    // Within the small left/right asymmetry of the Fujitsu table on the real data.
    let (r, l) = (
        builtin("hoap3-right").unwrap(),
        builtin("hoap3-left").unwrap(),
    );
    let e = mirror_torque_error(&whole, &r, &l);
    println!(
        "real S1 data: mirrored torques differ by {:.3} % of the largest torque",
        100.0 * e
    );
    assert!(e < 0.02, "real data: mirrored torques differ by {e:e}");
}

#[test]
fn left_and_right_limbs_have_mirrored_mass_properties() {
    let whole = models::hoap3().unwrap();
    let mut data = Data::new(&whole);
    forward_kinematics(&whole, &mut data, &zero(&whole));
    for (i, b) in whole.bodies().iter().enumerate() {
        if !b.name.starts_with("R_") {
            continue;
        }
        let j = whole.body_index(&mirror_joint(&b.name)).unwrap();
        let (bi, bj) = (&b.inertia, &whole.bodies()[j].inertia);
        assert_eq!(bi.mass, bj.mass, "{}", b.name);
        if bi.mass < 1e-3 {
            continue; // wrist placeholders
        }
        let ci = data.body_poses()[i].transform_point(&bi.com());
        let cj = data.body_poses()[j].transform_point(&bj.com());
        assert!(
            (MIRROR * ci - cj).norm() < 1.5e-3,
            "{}: CoM {ci:?} vs mirrored {cj:?}",
            b.name
        );
        let ii = data.body_poses()[i].rotation
            * bi.inertia_about_com()
            * data.body_poses()[i].rotation.transpose();
        let ij = data.body_poses()[j].rotation
            * bj.inertia_about_com()
            * data.body_poses()[j].rotation.transpose();
        let rel = (MIRROR * ii * MIRROR - ij).abs().max() / ii.abs().max();
        assert!(rel < 0.1, "{}: inertia mirrors within {rel}", b.name);
    }
}

#[test]
#[allow(clippy::approx_constant)] // the angles as zeros.yaml writes them
fn gravity_torques_at_the_rest_posture_are_below_the_effort_limits() {
    // zeros.yaml (S2) rest posture.
    let rest = [
        ("CHEST_R_SFE_joint", 0.872664625997),
        ("R_SFE_R_SAA_joint", -0.523598775598),
        ("R_SAA_R_SHR_joint", -0.523598775598),
        ("R_SHR_R_EB_joint", -1.0471975512),
        ("CHEST_L_SFE_joint", 0.872664625997),
        ("L_SFE_L_SAA_joint", 0.523598775598),
        ("L_SAA_L_SHR_joint", 0.523598775598),
        ("L_SHR_L_EB_joint", -1.0471975512),
        ("WAIST_R_LR_joint", -0.174532925199),
        ("R_LR_R_LAA_joint", -0.0872664625997),
        ("R_LAA_R_LFE_joint", -0.174532925199),
        ("R_LFE_R_KN_joint", 0.349065850399),
        ("R_KN_R_AFE_joint", -0.174532925199),
        ("R_AFE_R_AAA_joint", 0.10471975512),
        ("WAIST_L_LR_joint", 0.174532925199),
        ("L_LR_L_LAA_joint", 0.0872664625997),
        ("L_LAA_L_LFE_joint", -0.174532925199),
        ("L_LFE_L_KN_joint", 0.349065850399),
        ("L_KN_L_AFE_joint", -0.174532925199),
        ("L_AFE_L_AAA_joint", -0.10471975512),
    ];
    let posture = |m: &Model| {
        let mut q = zero(m);
        for (j, v) in rest {
            if let Some(i) = m.joint_index(j) {
                q[i] = v;
            }
        }
        q
    };
    let gravity = |m: &Model| {
        let mut data = Data::new(m);
        gravity_torques(m, &mut data, &posture(m)).to_vec()
    };
    let check = |name: &str, m: &Model, g: &[f64]| {
        for (i, b) in m.bodies().iter().enumerate() {
            let limit = b.limits.effort.expect("every joint has an effort limit");
            println!(
                "{name:12} {:22} {:+.3} N·m (limit {limit})",
                b.joint_name, g[i]
            );
            assert!(
                g[i].abs() < limit,
                "{name}: {} holds {:.3} N·m > {limit}",
                b.joint_name,
                g[i]
            );
        }
    };
    let upper = builtin("hoap3-upper").unwrap();
    check("hoap3-upper", &upper, &gravity(&upper));
    // Standing on both feet: the statics are linear in the contact wrenches, so half of the
    // right-support torques plus half of the left-support torques is an equilibrium with the
    // weight shared equally (the rest posture is symmetric).
    let (right, left) = (
        builtin("hoap3-right").unwrap(),
        builtin("hoap3-left").unwrap(),
    );
    let (gr, gl) = (gravity(&right), gravity(&left));
    let both: Vec<f64> = right
        .joint_names()
        .enumerate()
        .map(|(i, j)| 0.5 * (gr[i] + gl[left.joint_index(j).unwrap()]))
        .collect();
    check("both feet", &right, &both);
}

#[test]
fn support_model_rerooted_back_at_the_pelvis_is_the_locked_whole_robot() {
    let locked: Vec<(String, f64)> = models::LOCKED_IN_WHOLE_BODY
        .iter()
        .map(|j| (j.to_string(), 0.0))
        .collect();
    let reference = lock(&models::hoap3().unwrap(), &locked).unwrap();
    let back = reroot(&builtin("hoap3-right").unwrap(), "WAIST").unwrap();
    assert!((back.gravity() - reference.gravity()).norm() < 1e-12);
    let mut rng = Rng::new(9);
    let (q, qd, qdd) = random_state(&mut rng, 23);
    let map: Vec<usize> = reference
        .joint_names()
        .map(|n| back.joint_index(n).unwrap())
        .collect();
    let perm = |v: &[f64]| {
        let mut o = vec![0.0; v.len()];
        for (i, &j) in map.iter().enumerate() {
            o[j] = v[i];
        }
        o
    };
    let mut d0 = Data::new(&reference);
    let mut d1 = Data::new(&back);
    let t0 = rnea(&reference, &mut d0, &q, &qd, &qdd, None).to_vec();
    let t1 = rnea(&back, &mut d1, &perm(&q), &perm(&qd), &perm(&qdd), None).to_vec();
    let scale = t0.iter().fold(1e-3f64, |m, t| m.max(t.abs()));
    let e = t0
        .iter()
        .zip(map.iter())
        .map(|(a, &j)| (a - t1[j]).abs())
        .fold(0.0, f64::max)
        / scale;
    assert!(e < 1e-12, "{e:e}");
    let _ = Location::Root;
}

#[test]
fn committed_urdf_is_what_the_generator_writes() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models");
    let status = std::process::Command::new("python3")
        .arg(format!("{dir}/generate_hoap3.py"))
        .arg("--check")
        .arg("--verify-sources")
        .status()
        .expect("python3 runs");
    assert!(
        status.success(),
        "models/hoap3.urdf differs from models/generate_hoap3.py's output, or the script's S3 strings \
         differ from models/sources/"
    );
}
