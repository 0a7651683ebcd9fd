//! Frame quantities against finite differences of poses and velocities, on HOAP-3 (URDF frames),
//! HOAP-3 re-rooted at a sole (link offsets) and random trees with prismatic joints.
mod common;
use nalgebra::{DMatrix, DVector, Vector3};
use spatial::model::reroot::reroot;
use spatial::model::urdf;
use spatial::random::{random_tree, Rng, TreeOptions};
use spatial::*;

const REFS: [ReferenceFrame; 3] = [
    ReferenceFrame::Local,
    ReferenceFrame::World,
    ReferenceFrame::LocalWorldAligned,
];

fn hoap3() -> Model {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/hoap3.urdf");
    urdf::from_file(path).unwrap()
}

fn models() -> Vec<Model> {
    let h = hoap3();
    vec![
        reroot(&h, "R_FOOT").unwrap(),
        h,
        random_tree(3, 9, &TreeOptions::default()),
        random_tree(
            4,
            7,
            &TreeOptions {
                prismatic_probability: 0.5,
                ..TreeOptions::default()
            },
        ),
    ]
}

fn locations(m: &Model) -> Vec<Location> {
    let mut l = vec![Location::Root];
    l.extend((0..m.dof()).map(Location::Body));
    l.extend((0..m.frames().len()).map(Location::Frame));
    l
}

fn pose_at(m: &Model, d: &mut Data, q: &[f64], loc: Location) -> Pose {
    forward_kinematics(m, d, q);
    pose_of(m, d, loc)
}

/// The rotation vector of a small rotation (θ < 1e-4: the skew part, exact to θ³/6).
fn log3(r: &nalgebra::Matrix3<f64>) -> Vector3<f64> {
    let s = Vector3::new(
        r[(2, 1)] - r[(1, 2)],
        r[(0, 2)] - r[(2, 0)],
        r[(1, 0)] - r[(0, 1)],
    ) * 0.5;
    assert!(s.norm() < 1e-4);
    s
}

fn axpy(q: &[f64], t: f64, v: &[f64]) -> Vec<f64> {
    q.iter().zip(v).map(|(a, b)| a + t * b).collect()
}

#[test]
fn jacobians_are_the_derivatives_of_the_poses() {
    let mut rng = Rng::new(11);
    let h = 1e-6;
    let mut worst: f64 = 0.0;
    for m in models() {
        let mut d = Data::new(&m);
        let n = m.nv();
        let q = rng.vec(n, 1.0);
        let qd = rng.vec(n, 1.0);
        for loc in locations(&m) {
            let p0 = pose_at(&m, &mut d, &q, loc);
            let mut jl = DMatrix::zeros(6, n);
            jacobian(&m, &d, loc, ReferenceFrame::Local, &mut jl);
            let v = &jl * DVector::from_column_slice(&qd);
            let pp = pose_at(&m, &mut d, &axpy(&q, h, &qd), loc);
            let pm = pose_at(&m, &mut d, &axpy(&q, -h, &qd), loc);
            let w = (log3(&p0.rotation.tr_mul(&pp.rotation))
                - log3(&p0.rotation.tr_mul(&pm.rotation)))
                / (2.0 * h);
            let lin = p0.rotation.tr_mul(&(pp.translation - pm.translation)) / (2.0 * h);
            for r in 0..3 {
                let e = (v[r] - w[r]).abs().max((v[r + 3] - lin[r]).abs());
                worst = worst.max(e);
            }
        }
    }
    assert!(
        worst < 1e-7,
        "LOCAL Jacobian vs finite differences: {worst:e}"
    );
}

#[test]
fn velocities_are_jacobian_times_qdot_in_every_frame() {
    let mut rng = Rng::new(12);
    let mut worst: f64 = 0.0;
    for m in models() {
        let mut d = Data::new(&m);
        let n = m.nv();
        let (q, qd) = (rng.vec(n, 1.0), rng.vec(n, 1.0));
        frame_kinematics(&m, &mut d, &q, &qd, None);
        let mut lwa = DMatrix::zeros(6, n);
        for loc in locations(&m) {
            for r in REFS {
                let j = jacobian_matrix(&m, &d, loc, r);
                let v = &j * DVector::from_column_slice(&qd);
                let got = frame_velocity(&m, &d, loc, r).to_vector();
                worst = worst.max((v - DVector::from_column_slice(got.as_slice())).amax());
            }
            // The world-aligned frame Jacobian is the IK's frame_jacobian.
            frame_jacobian(&m, &d, loc, &mut lwa);
            let j = jacobian_matrix(&m, &d, loc, ReferenceFrame::LocalWorldAligned);
            worst = worst.max((&lwa - j).amax());
        }
    }
    assert!(worst < 1e-12, "{worst:e}");
}

#[test]
fn accelerations_are_the_derivatives_of_the_velocities() {
    let mut rng = Rng::new(13);
    let h = 1e-5;
    let (mut spatial_err, mut classical_err): (f64, f64) = (0.0, 0.0);
    for m in models() {
        let mut d = Data::new(&m);
        let n = m.nv();
        let (q, qd, qdd) = (rng.vec(n, 1.0), rng.vec(n, 1.0), rng.vec(n, 1.0));
        // The trajectory q(t) = q + t q̇ + ½ t² q̈.
        let at = |t: f64| -> (Vec<f64>, Vec<f64>) {
            let qt: Vec<f64> = (0..n)
                .map(|i| q[i] + t * qd[i] + 0.5 * t * t * qdd[i])
                .collect();
            let vt: Vec<f64> = (0..n).map(|i| qd[i] + t * qdd[i]).collect();
            (qt, vt)
        };
        for loc in locations(&m) {
            frame_kinematics(&m, &mut d, &q, &qd, Some(&qdd));
            let a_world = frame_acceleration(&m, &d, loc, ReferenceFrame::World);
            let a_classical =
                frame_classical_acceleration(&m, &d, loc, ReferenceFrame::LocalWorldAligned);
            let a_local = frame_classical_acceleration(&m, &d, loc, ReferenceFrame::Local);
            let r0 = pose_of(&m, &d, loc).rotation;
            let p0 = pose_of(&m, &d, loc).translation;
            let mut vw = Vec::new();
            let mut p = Vec::new();
            for t in [-h, h] {
                let (qt, vt) = at(t);
                frame_kinematics(&m, &mut d, &qt, &vt, None);
                vw.push(frame_velocity(&m, &d, loc, ReferenceFrame::World));
                p.push(pose_of(&m, &d, loc).translation);
            }
            let fd = (vw[1] - vw[0]) * (1.0 / (2.0 * h));
            spatial_err = spatial_err.max((fd - a_world).to_vector().amax());
            let pdd = (p[1] - 2.0 * p0 + p[0]) / (h * h);
            classical_err = classical_err.max((pdd - a_classical.linear).amax());
            // LOCAL classical acceleration: the same vector in the frame's axes.
            classical_err = classical_err.max((r0 * a_local.linear - a_classical.linear).amax());
        }
    }
    assert!(
        spatial_err < 1e-7,
        "spatial acceleration vs FD: {spatial_err:e}"
    );
    assert!(
        classical_err < 1e-4,
        "classical acceleration vs FD: {classical_err:e}"
    );
}

#[test]
fn the_root_of_a_fixed_model_does_not_move() {
    let m = hoap3();
    let mut d = Data::new(&m);
    let n = m.nv();
    let mut rng = Rng::new(14);
    let (q, qd, qdd) = (rng.vec(n, 1.0), rng.vec(n, 1.0), rng.vec(n, 1.0));
    frame_kinematics(&m, &mut d, &q, &qd, Some(&qdd));
    for r in REFS {
        assert_eq!(frame_velocity(&m, &d, Location::Root, r), Motion::ZERO);
        assert_eq!(frame_acceleration(&m, &d, Location::Root, r), Motion::ZERO);
        assert_eq!(jacobian_matrix(&m, &d, Location::Root, r).amax(), 0.0);
    }
    let _ = common::rel_err(&[0.0], &[0.0]);
}
