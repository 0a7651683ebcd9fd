//! Times rigidtree (crate `spatial`) on a URDF and the shared states of
//! benches/compare_pinocchio/run.py, the way pinocchio_bench.cpp times Pinocchio: median ns per
//! call of RNEA, CRBA, forward dynamics through CRBA + LᵀDL, and ABA, plus ns per sample of the
//! `spatial::batch` functions on all states with 1 thread and with all threads.
#[path = "../../timer_common.rs"]
mod common;

use common::{Outputs, Timing};
use spatial::batch::{self, Backend, ForwardMethod};
use spatial::{Data, Model};

fn main() {
    let o = common::parse_args();
    let mut model: Model = spatial::model::urdf::from_file(&o.urdf)
        .unwrap_or_else(|e| panic!("{e}"));
    if let Some(g) = o.gravity {
        // Same direction, magnitude g (dynibo's 9.80665 against Pinocchio's 9.81).
        let cur = model.gravity();
        model = model.with_gravity(cur * (g / cur.norm()));
    }
    let s = common::read_states(&o.states);
    let n = model.dof();
    assert_eq!(n, s.dof, "{}: rigidtree has {n} DoF, the state file {}", o.urdf, s.dof);
    // perm[k] = model index of file column k (joints mapped by name).
    let perm: Vec<usize> = s
        .names
        .iter()
        .map(|name| {
            model
                .joint_index(name)
                .unwrap_or_else(|| panic!("rigidtree has no joint named {name}"))
        })
        .collect();
    let q = common::to_engine(&s.q, n, &perm);
    let qd = common::to_engine(&s.qd, n, &perm);
    let qdd = common::to_engine(&s.qdd, n, &perm);
    let tau = common::to_engine(&s.tau, n, &perm);
    let row = |k: usize| k * n..(k + 1) * n;

    let mut data = Data::new(&model);
    // Outputs of the first states, file order.
    let k_check = o.check.min(s.n);
    let mut out = Outputs::default();
    for k in 0..k_check {
        let r = row(k);
        let t = spatial::rnea(&model, &mut data, &q[r.clone()], &qd[r.clone()], &qdd[r.clone()], None);
        Outputs::push_vec(&mut out.tau, t, &perm);
        let h = spatial::crba(&model, &mut data, &q[r.clone()]);
        Outputs::push_mat(&mut out.mass, |a, b| h[(a, b)], &perm);
        let x = spatial::forward_dynamics_crba(&model, &mut data, &q[r.clone()], &qd[r.clone()], &tau[r.clone()], None)
            .expect("regular");
        Outputs::push_vec(&mut out.fd_crba, x, &perm);
        let x = spatial::aba(&model, &mut data, &q[r.clone()], &qd[r.clone()], &tau[r], None).expect("regular");
        Outputs::push_vec(&mut out.aba, x, &perm);
    }
    out.write(&o.out, k_check, n, "rigidtree");
    if o.gravity.is_some() {
        return; // check-only run
    }

    let single = o.single_states.min(s.n);
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let one_more = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let all = rayon::ThreadPoolBuilder::new().build().unwrap();
    let (mut out_a, mut out_b) = (vec![0.0; s.n * n * n], vec![0.0; s.n * n * n]);
    // A second copy of the inputs, for the second of the two independent batches below.
    let inputs = [[q.clone(), qd.clone(), qdd.clone(), tau.clone()], [q, qd, qdd, tau]];
    let (q, qd, qdd, tau) = (&inputs[0][0], &inputs[0][1], &inputs[0][2], &inputs[0][3]);
    // Batch rounds of `f(inputs, output)`, interleaved three ways: 1 thread; all threads; and
    // two independent 1-thread batches at once on two OS threads, each with its own pool, inputs
    // and output (2N samples, nothing shared: the machine's own scaling for this work).
    let mut batch_rounds = |width: usize, f: &(dyn Fn(&[Vec<f64>; 4], &mut [f64]) + Sync)| {
        let (a, b) = (&mut out_a[..s.n * width], &mut out_b[..s.n * width]);
        let mut r = common::time_batch_interleaved(&o, &[s.n, s.n, 2 * s.n], |w| match w {
            0 => one.install(|| f(&inputs[0], a)),
            1 => all.install(|| f(&inputs[0], a)),
            _ => std::thread::scope(|scope| {
                scope.spawn(|| one_more.install(|| f(&inputs[1], b)));
                one.install(|| f(&inputs[0], a));
            }),
        });
        let twin = r.pop();
        let (ball, b1) = (r.pop(), r.pop());
        (b1, ball, twin)
    };
    let mut timings = Vec::new();

    // RNEA
    let t_single = common::time_single(&o, single, |k| {
        let r = k * n..(k + 1) * n;
        spatial::rnea(&model, &mut data, &q[r.clone()], &qd[r.clone()], &qdd[r], None)[0]
    });
    let (b1, ball, twin) = batch_rounds(n, &|[q, qd, qdd, _], out| batch::inverse_dynamics_batch(&model, Backend::Auto, q, qd, qdd, out));
    timings.push(Timing { name: "rnea", single: Some(t_single.0), single_cpu: Some(t_single.1), batch_all: ball, batch_1: b1, batch_twin: twin });

    // CRBA
    let t_single = common::time_single(&o, single, |k| {
        spatial::crba(&model, &mut data, &q[k * n..(k + 1) * n])[(0, n - 1)]
    });
    let (b1, ball, twin) = batch_rounds(n * n, &|[q, ..], out| batch::mass_matrix_batch(&model, Backend::Auto, q, out));
    timings.push(Timing { name: "crba", single: Some(t_single.0), single_cpu: Some(t_single.1), batch_all: ball, batch_1: b1, batch_twin: twin });

    // FD through CRBA + LᵀDL, and ABA
    for (name, method) in [("fd_crba", ForwardMethod::Crba), ("aba", ForwardMethod::Aba)] {
        let t_single = common::time_single(&o, single, |k| {
            let r = k * n..(k + 1) * n;
            let (q, qd, tau) = (&q[r.clone()], &qd[r.clone()], &tau[r]);
            match method {
                ForwardMethod::Crba => spatial::forward_dynamics_crba(&model, &mut data, q, qd, tau, None),
                ForwardMethod::Aba => spatial::aba(&model, &mut data, q, qd, tau, None),
            }
            .expect("regular")[0]
        });
        let (b1, ball, twin) = batch_rounds(n, &|[q, qd, _, tau], out| {
            batch::forward_dynamics_batch(&model, Backend::Auto, method, q, qd, tau, out).expect("regular")
        });
        timings.push(Timing { name, single: Some(t_single.0), single_cpu: Some(t_single.1), batch_all: ball, batch_1: b1, batch_twin: twin });
    }

    let order: Vec<String> = model.joint_names().map(String::from).collect();
    common::write_json(
        &o.json,
        "rigidtree",
        env!("CARGO_PKG_VERSION"),
        &o,
        n,
        all.current_num_threads(),
        s.n,
        &order,
        &timings,
    );
}
