//! Shared helpers of the integration tests.
#![allow(dead_code)]
use nalgebra::DMatrix;

/// max |a − b| / max(1, max |b|): relative error of a vector against a reference.
pub fn rel_err(a: &[f64], b: &[f64]) -> f64 {
    assert_eq!(a.len(), b.len());
    let scale = b.iter().fold(1.0f64, |m, x| m.max(x.abs()));
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()))
        / scale
}

/// Relative error of a matrix against a reference (max-norm).
pub fn rel_err_mat(a: &DMatrix<f64>, b: &DMatrix<f64>) -> f64 {
    rel_err(a.as_slice(), b.as_slice())
}

use spatial::{aba, crba, rnea, Data, Model};

/// For each joint of `a`, its index in `b` (by name).
pub fn joint_map(a: &Model, b: &Model) -> Vec<usize> {
    a.joint_names()
        .map(|n| {
            b.joint_index(n)
                .unwrap_or_else(|| panic!("joint {n} missing"))
        })
        .collect()
}

/// Permutes a vector given in `a`'s joint order into `b`'s.
pub fn to_order(v: &[f64], map: &[usize]) -> Vec<f64> {
    let mut out = vec![0.0; v.len()];
    for (i, &j) in map.iter().enumerate() {
        out[j] = v[i];
    }
    out
}

/// Max relative difference of RNEA, CRBA and ABA between two models of the same joints (matched
/// by name) at the state (q, q̇, q̈) given in `a`'s order.
pub fn dynamics_difference(a: &Model, b: &Model, q: &[f64], qd: &[f64], qdd: &[f64]) -> f64 {
    let map = joint_map(a, b);
    let (qb, qdb, qddb) = (to_order(q, &map), to_order(qd, &map), to_order(qdd, &map));
    let mut da = Data::new(a);
    let mut db = Data::new(b);
    let ta = rnea(a, &mut da, q, qd, qdd, None).to_vec();
    let tb = rnea(b, &mut db, &qb, &qdb, &qddb, None).to_vec();
    let mut worst = rel_err(&to_order(&ta, &map), &tb);
    let ha = crba(a, &mut da, q).clone();
    let hb = crba(b, &mut db, &qb).clone();
    let n = a.dof();
    let mut ha_b = nalgebra::DMatrix::zeros(n, n);
    for i in 0..n {
        for j in 0..n {
            ha_b[(map[i], map[j])] = ha[(i, j)];
        }
    }
    worst = worst.max(rel_err_mat(&ha_b, &hb));
    let aa = aba(a, &mut da, q, qd, &ta, None).unwrap().to_vec();
    let ab = aba(b, &mut db, &qb, &qdb, &tb, None).unwrap().to_vec();
    worst.max(rel_err(&to_order(&aa, &map), &ab))
}
