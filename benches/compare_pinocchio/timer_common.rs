//! Shared by `rigidtree_timer` and `dynibo_timer` (included with `#[path]`): the command line,
//! the state and output files, the timing loops and the JSON report, all mirroring
//! `pinocchio_bench.cpp` so that every engine is timed the same way.
//!
//! State file: one ASCII header line `rtstates 1 N DOF name_0 … name_{DOF-1}\n`, then four
//! row-major N × DOF blocks of little-endian f64: q, q̇, q̈, τ, columns in header joint order.
//! Output file: header line `rtout 1 K DOF ENGINE\n`, then in header joint order
//! τ = RNEA(q, q̇, q̈) (K × DOF), H(q) (K × DOF × DOF), q̈ = FD_crba(q, q̇, τ) (K × DOF),
//! q̈ = ABA(q, q̇, τ) (K × DOF); a block an engine lacks is NaN.
#![allow(dead_code)]

use std::fmt::Write as _;
use std::hint::black_box;
use std::io::{BufRead, BufReader, Read, Write};
use std::time::{Duration, Instant};

/// Command-line options (the same flags as pinocchio_bench).
#[derive(Clone, Debug)]
pub struct Options {
    pub urdf: String,
    pub states: String,
    pub json: String,
    pub out: String,
    pub rounds: usize,
    pub calls: usize,
    pub single_states: usize,
    pub warmup_ms: f64,
    pub batch_rounds: usize,
    pub check: usize,
    /// Gravity magnitude for a check-only run (no timing, outputs only).
    pub gravity: Option<f64>,
}

pub fn parse_args() -> Options {
    let mut o = Options {
        urdf: String::new(),
        states: String::new(),
        json: String::new(),
        out: String::new(),
        rounds: 7,
        calls: 20_000,
        single_states: 256,
        warmup_ms: 200.0,
        batch_rounds: 5,
        check: 64,
        gravity: None,
    };
    let args: Vec<String> = std::env::args().skip(1).collect();
    let usage = || -> ! {
        eprintln!(
            "usage: TIMER --urdf F --states F --out F [--json F] [--rounds R] [--calls C] \
             [--single-states M] [--warmup-ms W] [--batch-rounds B] [--check K] [--gravity G]\n\
             (--gravity: check-only run with |g| = G, no timing)"
        );
        std::process::exit(2)
    };
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let v = it.next().unwrap_or_else(|| usage());
        let num = |v: &str| v.parse::<f64>().unwrap_or_else(|_| usage());
        match a.as_str() {
            "--urdf" => o.urdf = v.clone(),
            "--states" => o.states = v.clone(),
            "--json" => o.json = v.clone(),
            "--out" => o.out = v.clone(),
            "--rounds" => o.rounds = num(v) as usize,
            "--calls" => o.calls = num(v) as usize,
            "--single-states" => o.single_states = num(v) as usize,
            "--warmup-ms" => o.warmup_ms = num(v),
            "--batch-rounds" => o.batch_rounds = num(v) as usize,
            "--check" => o.check = num(v) as usize,
            "--gravity" => o.gravity = Some(num(v)),
            _ => usage(),
        }
    }
    if o.urdf.is_empty() || o.states.is_empty() || o.out.is_empty() {
        usage();
    }
    if o.json.is_empty() && o.gravity.is_none() {
        usage();
    }
    o
}

/// The shared states, in file joint order.
pub struct States {
    pub n: usize,
    pub dof: usize,
    pub names: Vec<String>,
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub qdd: Vec<f64>,
    pub tau: Vec<f64>,
}

pub fn read_states(path: &str) -> States {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("cannot open {path}: {e}"));
    let mut r = BufReader::new(file);
    let mut header = String::new();
    r.read_line(&mut header).expect("header");
    let words: Vec<&str> = header.split_whitespace().collect();
    assert!(
        words.len() >= 4 && words[0] == "rtstates" && words[1] == "1",
        "{path}: not a state file"
    );
    let n: usize = words[2].parse().expect("N");
    let dof: usize = words[3].parse().expect("DOF");
    let names: Vec<String> = words[4..].iter().map(|s| s.to_string()).collect();
    assert_eq!(names.len(), dof, "{path}: {dof} DoF but {} names", names.len());
    let mut block = || {
        let mut bytes = vec![0u8; n * dof * 8];
        r.read_exact(&mut bytes).unwrap_or_else(|e| panic!("{path}: {e}"));
        bytes
            .chunks_exact(8)
            .map(|b| f64::from_le_bytes(b.try_into().unwrap()))
            .collect::<Vec<f64>>()
    };
    let (q, qd, qdd, tau) = (block(), block(), block(), block());
    States {
        n,
        dof,
        names,
        q,
        qd,
        qdd,
        tau,
    }
}

/// Reorders a row-major `rows × dof` block: `out[:, perm[k]] = block[:, k]` (file → engine).
pub fn to_engine(block: &[f64], dof: usize, perm: &[usize]) -> Vec<f64> {
    let mut out = vec![0.0; block.len()];
    for (src, dst) in block.chunks_exact(dof).zip(out.chunks_exact_mut(dof)) {
        for k in 0..dof {
            dst[perm[k]] = src[k];
        }
    }
    out
}

/// Outputs of the first states, in file joint order.
#[derive(Default)]
pub struct Outputs {
    pub tau: Vec<f64>,
    pub mass: Vec<f64>,
    pub fd_crba: Vec<f64>,
    pub aba: Vec<f64>,
}

impl Outputs {
    /// Appends engine-order vector `v` in file order.
    pub fn push_vec(dst: &mut Vec<f64>, v: &[f64], perm: &[usize]) {
        dst.extend(perm.iter().map(|&p| v[p]));
    }
    /// Appends an engine-order matrix given by `m(i, j)` in file order.
    pub fn push_mat(dst: &mut Vec<f64>, m: impl Fn(usize, usize) -> f64, perm: &[usize]) {
        for &a in perm {
            for &b in perm {
                dst.push(m(a, b));
            }
        }
    }

    pub fn write(&self, path: &str, k: usize, dof: usize, engine: &str) {
        let mut f = std::io::BufWriter::new(
            std::fs::File::create(path).unwrap_or_else(|e| panic!("cannot write {path}: {e}")),
        );
        write!(f, "rtout 1 {k} {dof} {engine}\n").unwrap();
        for (block, len) in [
            (&self.tau, k * dof),
            (&self.mass, k * dof * dof),
            (&self.fd_crba, k * dof),
            (&self.aba, k * dof),
        ] {
            for i in 0..len {
                let x = block.get(i).copied().unwrap_or(f64::NAN);
                f.write_all(&x.to_le_bytes()).unwrap();
            }
        }
    }
}

// The project's one median and CPU clocks (crates/cli/src/clock.rs).
#[path = "../../crates/cli/src/clock.rs"]
mod clock;
#[allow(unused_imports)] // process CPU time: the derivatives timer only
pub use clock::{median, process_cpu_ns, thread_cpu_ns};

/// ns per call of `f(k)` in each of `rounds` rounds of `calls` calls, k cycling through
/// `states`, after a warm-up (the loop of pinocchio_bench's `time_single`): (wall, thread CPU).
pub fn time_single(
    o: &Options,
    states: usize,
    mut f: impl FnMut(usize) -> f64,
) -> (Vec<f64>, Vec<f64>) {
    let mut sink = 0.0;
    let end = Instant::now() + Duration::from_micros((o.warmup_ms * 1000.0) as u64);
    let mut k = 0;
    while Instant::now() < end {
        for _ in 0..100 {
            sink += f(k);
            k = (k + 1) % states;
        }
    }
    let mut ns = Vec::with_capacity(o.rounds);
    let mut cpu = Vec::with_capacity(o.rounds);
    for _ in 0..o.rounds {
        let mut k = 0;
        let c0 = thread_cpu_ns();
        let t0 = Instant::now();
        for _ in 0..o.calls {
            sink += f(black_box(k));
            k += 1;
            if k == states {
                k = 0;
            }
        }
        ns.push(t0.elapsed().as_nanos() as f64 / o.calls as f64);
        cpu.push((thread_cpu_ns() - c0) / o.calls as f64);
    }
    black_box(sink);
    (ns, cpu)
}

/// ns per sample of `body()` over batch rounds, after one warm-up round.
pub fn time_batch(o: &Options, samples: usize, mut body: impl FnMut()) -> Vec<f64> {
    body();
    (0..o.batch_rounds)
        .map(|_| {
            let t0 = Instant::now();
            body();
            t0.elapsed().as_nanos() as f64 / samples as f64
        })
        .collect()
}

/// [`time_batch`] of `body(0)`, …, `body(ways − 1)` (e.g. one thread and all threads) with
/// their rounds interleaved, so that a change of machine load during the measurement affects
/// them alike (the ratio of two of them in the same round is a thread scaling). `work[w]` is
/// the number of samples `body(w)` evaluates. Returns one list of ns per sample per way.
pub fn time_batch_interleaved(
    o: &Options,
    work: &[usize],
    mut body: impl FnMut(usize),
) -> Vec<Vec<f64>> {
    for w in 0..work.len() {
        body(w);
    }
    let mut rounds = vec![Vec::new(); work.len()];
    for _ in 0..o.batch_rounds {
        for (w, out) in rounds.iter_mut().enumerate() {
            let t0 = Instant::now();
            body(w);
            out.push(t0.elapsed().as_nanos() as f64 / work[w] as f64);
        }
    }
    rounds
}

/// Timings of one algorithm; `None` where the engine lacks it.
pub struct Timing {
    pub name: &'static str,
    pub single: Option<Vec<f64>>,
    pub single_cpu: Option<Vec<f64>>,
    pub batch_all: Option<Vec<f64>>,
    pub batch_1: Option<Vec<f64>>,
    /// Two independent 1-thread batches at the same time, ns per sample of the two together:
    /// the machine's own 2-core scaling for this work at that moment (rigidtree only).
    pub batch_twin: Option<Vec<f64>>,
}

fn json_str(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            c if (c as u32) < 0x20 => write!(out, "\\u{:04x}", c as u32).unwrap(),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

fn json_num(x: Option<f64>) -> String {
    match x {
        Some(x) if x.is_finite() => format!("{x}"),
        _ => "null".into(),
    }
}

/// Writes the report with the keys of pinocchio_bench (and of the planned `rigidtree bench`):
/// `model`, `dof`, and per algorithm `ns_per_call`, `ns_per_sample_batch` (all threads),
/// `ns_per_sample_batch_1thread`.
#[allow(clippy::too_many_arguments)]
pub fn write_json(
    path: &str,
    engine: &str,
    version: &str,
    o: &Options,
    dof: usize,
    threads: usize,
    batch_samples: usize,
    joint_order: &[String],
    timings: &[Timing],
) {
    let mut s = String::new();
    writeln!(s, "{{\n  \"engine\": {},", json_str(engine)).unwrap();
    writeln!(s, "  \"version\": {},", json_str(version)).unwrap();
    writeln!(s, "  \"model\": {},\n  \"dof\": {dof},", json_str(&o.urdf)).unwrap();
    writeln!(s, "  \"threads\": {threads},\n  \"batch_samples\": {batch_samples},").unwrap();
    let names: Vec<String> = joint_order.iter().map(|n| json_str(n)).collect();
    writeln!(s, "  \"joint_order\": [{}],", names.join(", ")).unwrap();
    s.push_str("  \"algorithms\": {\n");
    for (i, t) in timings.iter().enumerate() {
        let list = |v: &Option<Vec<f64>>| {
            v.as_ref()
                .map(|r| r.iter().map(|x| format!("{x:.6}")).collect::<Vec<_>>().join(", "))
                .unwrap_or_default()
        };
        let (rounds, rounds_cpu) = (list(&t.single), list(&t.single_cpu));
        let (rounds_b1, rounds_ball) = (list(&t.batch_1), list(&t.batch_all));
        let rounds_twin = list(&t.batch_twin);
        writeln!(
            s,
            "    {}: {{\"ns_per_call\": {}, \"ns_per_call_cpu\": {}, \"ns_per_sample_batch\": {}, \
             \"ns_per_sample_batch_1thread\": {}, \"rounds_ns_per_call\": [{rounds}], \
             \"rounds_ns_per_call_cpu\": [{rounds_cpu}], \
             \"rounds_batch_1thread\": [{rounds_b1}], \"rounds_batch\": [{rounds_ball}], \
             \"rounds_batch_twin\": [{rounds_twin}]}}{}",
            json_str(t.name),
            json_num(t.single.clone().map(median)),
            json_num(t.single_cpu.clone().map(median)),
            json_num(t.batch_all.clone().map(median)),
            json_num(t.batch_1.clone().map(median)),
            if i + 1 < timings.len() { "," } else { "" }
        )
        .unwrap();
    }
    s.push_str("  }\n}\n");
    std::fs::write(path, s).unwrap_or_else(|e| panic!("cannot write {path}: {e}"));
}
