//! The walk in `hoap3-floating` coordinates (`hoap3::walk::floating_walk`, `data/walk_floating.csv`):
//! exact rates of the generator's kinematics, checked with the engine (the soles on the ground do
//! not move, the swing sole follows its plan, the CoM its cart) and against `data/walk.csv`.
//!
//! With `RIGIDTREE_REGENERATE=1`, `committed_walk_floating_csv_matches_generator` rewrites
//! `data/walk_floating.csv` instead of comparing it.

#![allow(clippy::needless_range_loop)]

mod common;

use hoap3::contacts::{distribute_floating_trajectory, sole_motion, ContactParams, Contacts};
use hoap3::models::{hoap3_floating, STANDING_BASE_QUATERNION};
use hoap3::walk::{
    feet_motion, floating_walk, generate_committed_floating_csv, walk, FloatingWalk, GaitParams,
    WalkResult,
};
use spatial::{
    centroidal_momentum, frame_classical_acceleration, frame_kinematics, Data, ReferenceFrame,
};
use std::path::Path;
use std::sync::OnceLock;

fn the_walk() -> &'static (WalkResult, FloatingWalk) {
    static W: OnceLock<(WalkResult, FloatingWalk)> = OnceLock::new();
    W.get_or_init(|| {
        let params = GaitParams::default();
        let full = walk(&params).expect("default walk");
        let start = std::time::Instant::now();
        let fw = floating_walk(&full, params.csv_stride).expect("floating walk");
        println!(
            "{} floating-base rows with exact rates in {:.2?}",
            fw.len(),
            start.elapsed()
        );
        (full, fw)
    })
}

#[test]
fn floating_walk_keeps_the_soles_in_contact_still() {
    let (full, fw) = the_walk();
    let stride = GaitParams::default().csv_stride;
    let m = hoap3_floating().unwrap();
    let mut data = Data::new(&m);
    assert_eq!(fw.len(), full.trajectory.decimate(stride).len());
    let (mut still_v, mut still_a) = (0.0f64, 0.0f64);
    let (mut swing_v, mut swing_a, mut com_v, mut pose) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let soles = ["R_FOOT", "L_FOOT"].map(|n| m.locate(n).unwrap());
    let mut seen = [0; 3];
    for r in 0..fw.len() {
        let k = r * stride;
        let (q, v, a) = (&fw.q[r], &fw.v[r], &fw.qdd[r]);
        let c = fw.contacts[r];
        assert_eq!(c, Contacts::from(full.diagnostics.phase[k]), "row {r}");
        seen[c as usize] += 1;
        let (sv, sa) = sole_motion(&m, &mut data, q, v, a, c).unwrap();
        still_v = still_v.max(sv);
        still_a = still_a.max(sa);
        // The swing sole follows the plan (world velocity and acceleration of its origin).
        let feet = feet_motion(&full.plan, k);
        frame_kinematics(&m, &mut data, q, v, Some(a));
        for (s, on) in c.on_ground().into_iter().enumerate() {
            if on {
                continue;
            }
            let vel =
                spatial::frame_velocity(&m, &data, soles[s], ReferenceFrame::LocalWorldAligned);
            let acc = frame_classical_acceleration(
                &m,
                &data,
                soles[s],
                ReferenceFrame::LocalWorldAligned,
            );
            swing_v = swing_v
                .max((vel.linear - feet[s][1]).amax())
                .max(vel.angular.amax());
            swing_a = swing_a
                .max((acc.linear - feet[s][2]).amax())
                .max(acc.angular.amax());
        }
        // The base: the IK's pelvis, upright, not rotating.
        pose = pose.max(
            (q[..3].iter().zip(full.diagnostics.pelvis[k].iter()))
                .fold(0.0f64, |x, (a, b)| x.max((a - b).abs())),
        );
        for i in 0..4 {
            pose = pose.max((q[3 + i] - STANDING_BASE_QUATERNION[i]).abs());
        }
        assert_eq!(&v[..3], &[0.0; 3]);
        assert_eq!(&a[..3], &[0.0; 3]);
        // The CoM moves with the cart.
        centroidal_momentum(&m, &mut data, q, v);
        com_v = com_v.max((data.com_velocity() - full.diagnostics.com_velocity[k]).amax());
    }
    println!(
        "{} rows ({} double, {} right, {} left support): soles on the ground |v| {still_v:.1e}, \
         |a| {still_a:.1e}; swing sole vs its plan |Δv| {swing_v:.1e} m/s, |Δa| {swing_a:.1e} \
         m/s²; CoM velocity vs the cart {com_v:.1e} m/s; base pose vs the IK {pose:.1e}",
        fw.len(),
        seen[Contacts::Both as usize],
        seen[Contacts::Right as usize],
        seen[Contacts::Left as usize]
    );
    assert!(still_v < 1e-9 && still_a < 1e-9, "{still_v:e} {still_a:e}");
    assert!(swing_v < 1e-9 && swing_a < 1e-9, "{swing_v:e} {swing_a:e}");
    assert!(com_v < 1e-9, "{com_v:e}");
    assert!(pose < 1e-15, "{pose:e}");
    assert_eq!(seen.iter().sum::<usize>(), 3161);
}

/// The exact rates against `data/walk.csv`'s spline derivatives (the same postures) and the
/// pelvis velocity against central differences of the 1 kHz pelvis positions: both `O(T²)`.
#[test]
fn exact_rates_agree_with_the_spline_and_differences() {
    let (full, fw) = the_walk();
    let stride = GaitParams::default().csv_stride;
    let m = hoap3_floating().unwrap();
    let tr = &full.trajectory;
    let cols: Vec<usize> = m
        .joint_names()
        .map(|n| tr.joint_index(n).unwrap())
        .collect();
    let nj = cols.len();
    let (mut range_qd, mut range_qdd) = (vec![0.0f64; nj], vec![0.0f64; nj]);
    for k in 0..tr.len() {
        for (i, &c) in cols.iter().enumerate() {
            range_qd[i] = range_qd[i].max(tr.qd[k][c].abs());
            range_qdd[i] = range_qdd[i].max(tr.qdd[k][c].abs());
        }
    }
    let (mut gap_qd, mut gap_qdd, mut gap_q) = (0.0f64, 0.0f64, 0.0f64);
    for r in 0..fw.len() {
        let k = r * stride;
        for (i, &c) in cols.iter().enumerate() {
            gap_q = gap_q.max((fw.q[r][7 + i] - tr.q[k][c]).abs());
            gap_qd = gap_qd.max((fw.v[r][6 + i] - tr.qd[k][c]).abs() / range_qd[i].max(1e-3));
            gap_qdd = gap_qdd.max((fw.qdd[r][6 + i] - tr.qdd[k][c]).abs() / range_qdd[i].max(1e-3));
        }
    }
    // Pelvis: world velocity R₀ v_b against (p(k+1) − p(k−1)) / 2T.
    let p = &full.diagnostics.pelvis;
    let dt = GaitParams::default().dt;
    let r0 = spatial::model::configuration::quaternion_to_rotation(
        STANDING_BASE_QUATERNION[0],
        STANDING_BASE_QUATERNION[1],
        STANDING_BASE_QUATERNION[2],
        STANDING_BASE_QUATERNION[3],
    );
    let (mut gap_p, mut peak_p) = (0.0f64, 0.0f64);
    for r in 1..fw.len() - 1 {
        let k = r * stride;
        let vb = nalgebra::Vector3::new(fw.v[r][3], fw.v[r][4], fw.v[r][5]);
        let central = (p[k + 1] - p[k - 1]) / (2.0 * dt);
        gap_p = gap_p.max((r0 * vb - central).amax());
        peak_p = peak_p.max(central.amax());
    }
    println!(
        "joint positions = walk.csv's to {gap_q:.1e} rad; rates vs its spline: q̇ {gap_qd:.1e}, \
         q̈ {gap_qdd:.1e} of each column's peak; pelvis velocity vs central differences \
         {gap_p:.1e} m/s (peak {peak_p:.3} m/s)"
    );
    assert_eq!(gap_q, 0.0);
    assert!(gap_qd < 1e-6 && gap_qdd < 1e-3, "{gap_qd:e} {gap_qdd:e}");
    assert!(gap_p < 2e-5, "{gap_p:e}");
}

/// The contact distribution on the floating walk: every row admissible, the vertical force
/// exactly `m g` (the CoM height is constant), and the single-support torques those of the
/// paper's method up to the spline error of `data/walk.csv`.
#[test]
fn distribution_on_the_floating_walk() {
    let (_, fw) = the_walk();
    let m = hoap3_floating().unwrap();
    let start = std::time::Instant::now();
    let rows = distribute_floating_trajectory(
        &m,
        &fw.time,
        &fw.q,
        &fw.v,
        &fw.qdd,
        &fw.contacts,
        &ContactParams::default(),
    )
    .expect("every row admissible");
    let elapsed = start.elapsed();
    let mg = m.total_mass() * 9.81;
    let mut worst_fz = 0.0f64;
    for d in &rows {
        let fz = d.normal_force(0) + d.normal_force(1);
        worst_fz = worst_fz.max((fz - mg).abs());
    }
    // Time per row: single support (no QP) against double support (one QP).
    let weights = hoap3::contacts::load_transfer_weights(&fw.contacts);
    let mut data = spatial::Data::new(&m);
    let mut spent = [(0.0f64, 0usize); 2];
    for r in 0..fw.len() {
        let t = std::time::Instant::now();
        hoap3::contacts::distribute_floating(
            &m,
            &mut data,
            &fw.q[r],
            &fw.v[r],
            &fw.qdd[r],
            fw.contacts[r],
            weights[r],
            &ContactParams::default(),
        )
        .unwrap();
        let k = usize::from(fw.contacts[r] == Contacts::Both);
        spent[k].0 += t.elapsed().as_secs_f64();
        spent[k].1 += 1;
    }
    let per = spent.map(|(s, n)| s / n as f64);
    let qp = spent[1].1 as f64 * (per[1] - per[0]);
    println!(
        "{} rows distributed in {elapsed:.2?} (serial); per row {:.1} µs in single support, {:.1} µs \
         in double support: the QPs take {:.0} % of the total; |Σ f_z − m g| ≤ {worst_fz:.1e} N \
         (m g = {mg:.3} N)",
        rows.len(),
        per[0] * 1e6,
        per[1] * 1e6,
        100.0 * qp / (spent[0].0 + spent[1].0)
    );
    assert!(worst_fz < 1e-9 * mg, "{worst_fz:e}");
}

#[test]
fn committed_walk_floating_csv_matches_generator() {
    let bytes = generate_committed_floating_csv().unwrap();
    let text = std::str::from_utf8(&bytes).unwrap();
    let header = text.lines().next().unwrap();
    assert!(
        header.starts_with("time,contacts,q:root_joint:x,q:root_joint:y,q:root_joint:z,"),
        "{header}"
    );
    assert_eq!(header.split(',').count(), 2 + 30 + 29 + 29);
    assert_eq!(text.lines().count(), 1 + 3161);
    let second = text.lines().nth(1).unwrap();
    assert!(second.starts_with("0.0,R_FOOT+L_FOOT,"), "{second}");
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data/walk_floating.csv");
    common::compare_or_regenerate(&path, &bytes);
}
