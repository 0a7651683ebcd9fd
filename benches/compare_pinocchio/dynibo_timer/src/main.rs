//! Times dynibo on a URDF and the shared states of benches/compare_pinocchio/run.py, the way
//! pinocchio_bench.cpp and rigidtree_timer time their engines. dynibo has RNEA
//! (`inverse_dynamics`), a mass matrix (`mass_matrix`) and ABA (`forward_dynamics`), but no
//! forward dynamics through the mass matrix: that row is left empty (NaN outputs, null timings).
//! dynibo has no batch API; the batch rows are a plain loop (1 thread) and a rayon loop over
//! blocks of 64 samples with one `Robot::fork()` per task (all threads), as for Pinocchio.
//! Its gravity is fixed at 9.80665 m/s² (run.py checks it against rigidtree run with the same).
#[path = "../../timer_common.rs"]
mod common;

use common::{Outputs, Timing};
use dynibo::Robot;
use rayon::prelude::*;

const BLOCK: usize = 64;

fn main() {
    let o = common::parse_args();
    let mut robot = Robot::from_urdf(&o.urdf).unwrap_or_else(|e| panic!("{}: {e}", o.urdf));
    let s = common::read_states(&o.states);
    let n = robot.joint_count();
    assert_eq!(robot.generalized_count(), n);
    assert_eq!(n, s.dof, "{}: dynibo has {n} DoF, the state file {}", o.urdf, s.dof);
    let order: Vec<String> = (0..n).map(|i| robot.joint_name(i).unwrap().to_string()).collect();
    let perm: Vec<usize> = s
        .names
        .iter()
        .map(|name| {
            order
                .iter()
                .position(|j| j == name)
                .unwrap_or_else(|| panic!("dynibo has no joint named {name}"))
        })
        .collect();
    let q = common::to_engine(&s.q, n, &perm);
    let qd = common::to_engine(&s.qd, n, &perm);
    let qdd = common::to_engine(&s.qdd, n, &perm);
    let tau = common::to_engine(&s.tau, n, &perm);
    let r = |k: usize| k * n..(k + 1) * n;

    let mut v = vec![0.0; n];
    let mut m = vec![0.0; n * n];
    let k_check = o.check.min(s.n);
    let mut out = Outputs::default();
    for k in 0..k_check {
        robot.inverse_dynamics(&q[r(k)], &qd[r(k)], &qdd[r(k)], &[], &mut v).unwrap();
        Outputs::push_vec(&mut out.tau, &v, &perm);
        robot.mass_matrix(&q[r(k)], &mut m).unwrap();
        Outputs::push_mat(&mut out.mass, |a, b| m[a + b * n], &perm); // column-major
        robot.forward_dynamics(&q[r(k)], &qd[r(k)], &tau[r(k)], &[], &mut v).unwrap();
        Outputs::push_vec(&mut out.aba, &v, &perm);
    }
    out.fd_crba = vec![f64::NAN; k_check * n];
    out.write(&o.out, k_check, n, "dynibo");

    let single = o.single_states.min(s.n);
    let all = rayon::ThreadPoolBuilder::new().build().unwrap();
    let mut out_v = vec![0.0; s.n * n];
    let mut out_m = vec![0.0; s.n * n * n];
    let mut timings = Vec::new();

    // One sample k of each algorithm into its output row.
    type One = fn(&mut Robot, &[f64], &[f64], &[f64], &mut [f64]);
    let algos: [(&'static str, One, usize); 3] = [
        ("rnea", |rb, q, qd, x, o| rb.inverse_dynamics(q, qd, x, &[], o).unwrap(), 1),
        ("crba", |rb, q, _, _, o| rb.mass_matrix(q, o).unwrap(), 0),
        ("aba", |rb, q, qd, x, o| rb.forward_dynamics(q, qd, x, &[], o).unwrap(), 2),
    ];
    for (name, f, input) in algos {
        let x: &[f64] = if input == 1 { &qdd } else { &tau };
        let width = if name == "crba" { n * n } else { n };
        let mut buf = vec![0.0; width];
        let t_single = common::time_single(&o, single, |k| {
            f(&mut robot, &q[r(k)], &qd[r(k)], &x[r(k)], &mut buf);
            buf[0]
        });
        let out: &mut Vec<f64> = if width == n { &mut out_v } else { &mut out_m };
        let b1 = common::time_batch(&o, s.n, || {
            for (k, row) in out.chunks_exact_mut(width).enumerate() {
                f(&mut robot, &q[r(k)], &qd[r(k)], &x[r(k)], row);
            }
        });
        let base = &robot;
        let ball = common::time_batch(&o, s.n, || {
            all.install(|| {
                out.par_chunks_mut(BLOCK * width).enumerate().for_each_init(
                    || base.fork(),
                    |rb, (b, chunk)| {
                        for (i, row) in chunk.chunks_exact_mut(width).enumerate() {
                            let k = b * BLOCK + i;
                            f(rb, &q[r(k)], &qd[r(k)], &x[r(k)], row);
                        }
                    },
                )
            })
        });
        timings.push(Timing { name, single: Some(t_single.0), single_cpu: Some(t_single.1), batch_all: Some(ball), batch_1: Some(b1), batch_twin: None });
    }
    timings.insert(2, Timing { name: "fd_crba", single: None, single_cpu: None, batch_all: None, batch_1: None, batch_twin: None });
    common::write_json(&o.json, "dynibo", "0.5.3", &o, n, all.current_num_threads(), s.n, &order, &timings);
}
