//! rigidtree side of the floating-base section of benches/compare_pinocchio/run.py (the
//! counterpart of pinocchio_floating.cpp): the URDF with a free-flyer at its root link
//! (`Model::with_floating_base`), the floating-base state file, median ns per call of RNEA, ABA
//! and contact dynamics with 6D contacts at the given frames, and the outputs of the first
//! states (state and output formats: see pinocchio_floating.cpp; rigidtree's conventions are
//! the file's, so only the joints are mapped by name).
#[path = "../../../timer_common.rs"]
mod common;

use spatial::{ContactKind, ContactSet, Data, Model};
use std::io::{BufRead, BufReader, Read, Write};

struct Args {
    urdf: String,
    states: String,
    json: String,
    out: String,
    contacts: String,
    o: common::Options,
}

fn parse() -> Args {
    let mut a = Args {
        urdf: String::new(),
        states: String::new(),
        json: String::new(),
        out: String::new(),
        contacts: String::new(),
        o: common::Options {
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
        },
    };
    let args: Vec<String> = std::env::args().skip(1).collect();
    let mut it = args.iter();
    while let Some(k) = it.next() {
        let v = it.next().unwrap_or_else(|| panic!("{k}: no value"));
        let num = |v: &str| v.parse::<f64>().unwrap_or_else(|_| panic!("{k}: not a number"));
        match k.as_str() {
            "--urdf" => a.urdf = v.clone(),
            "--states" => a.states = v.clone(),
            "--json" => a.json = v.clone(),
            "--out" => a.out = v.clone(),
            "--contacts" => a.contacts = v.clone(),
            "--rounds" => a.o.rounds = num(v) as usize,
            "--calls" => a.o.calls = num(v) as usize,
            "--single-states" => a.o.single_states = num(v) as usize,
            "--warmup-ms" => a.o.warmup_ms = num(v),
            "--check" => a.o.check = num(v) as usize,
            "--batch-rounds" => a.o.batch_rounds = num(v) as usize,
            _ => panic!("unknown option {k}"),
        }
    }
    assert!(
        !a.urdf.is_empty() && !a.states.is_empty() && !a.json.is_empty() && !a.out.is_empty(),
        "usage: rigidtree_floating --urdf F --states F --json F --out F --contacts A,B [...]"
    );
    a
}

struct States {
    n: usize,
    nq: usize,
    nv: usize,
    names: Vec<String>,
    q: Vec<f64>,
    v: Vec<f64>,
    tau: Vec<f64>,
}

fn read_states(path: &str) -> States {
    let mut r = BufReader::new(std::fs::File::open(path).unwrap_or_else(|e| panic!("{path}: {e}")));
    let mut header = String::new();
    r.read_line(&mut header).unwrap();
    let w: Vec<&str> = header.split_whitespace().collect();
    assert!(w.len() >= 5 && w[0] == "rtfloat" && w[1] == "1", "{path}: not a floating state file");
    let (n, nq, nv): (usize, usize, usize) = (w[2].parse().unwrap(), w[3].parse().unwrap(), w[4].parse().unwrap());
    let names: Vec<String> = w[5..].iter().map(|s| s.to_string()).collect();
    assert_eq!(names.len(), nv - 6);
    let mut block = |len: usize| {
        let mut bytes = vec![0u8; len * 8];
        r.read_exact(&mut bytes).unwrap();
        bytes.chunks_exact(8).map(|b| f64::from_le_bytes(b.try_into().unwrap())).collect::<Vec<f64>>()
    };
    let (q, v, tau) = (block(n * nq), block(n * nv), block(n * nv));
    States { n, nq, nv, names, q, v, tau }
}

fn main() {
    let a = parse();
    let model: Model = spatial::model::urdf::from_file(&a.urdf)
        .unwrap_or_else(|e| panic!("{e}"))
        .with_floating_base()
        .unwrap_or_else(|e| panic!("{e}"));
    let s = read_states(&a.states);
    assert_eq!((model.nq(), model.nv()), (s.nq, s.nv), "nq/nv differ from the state file");
    let nj = s.nv - 6;
    // perm[k] = model joint index of file joint k.
    let perm: Vec<usize> = s
        .names
        .iter()
        .map(|n| model.joint_index(n).unwrap_or_else(|| panic!("rigidtree has no joint {n}")))
        .collect();
    let (mut q, mut v, mut tau) = (s.q.clone(), s.v.clone(), s.tau.clone());
    for i in 0..s.n {
        for k in 0..nj {
            q[i * s.nq + 7 + perm[k]] = s.q[i * s.nq + 7 + k];
            v[i * s.nv + 6 + perm[k]] = s.v[i * s.nv + 6 + k];
            tau[i * s.nv + 6 + perm[k]] = s.tau[i * s.nv + 6 + k];
        }
    }
    let names: Vec<&str> = a.contacts.split(',').collect();
    let set = ContactSet::new(&model, &names, ContactKind::SixD).unwrap_or_else(|e| panic!("{e}"));
    let (nq, nv) = (s.nq, s.nv);
    let mut data = Data::new(&model);
    data.reserve_contacts(&set);

    // Outputs of the first states, in file order.
    let file_order = |x: &[f64], out: &mut Vec<f64>| {
        out.extend_from_slice(&x[..6]);
        out.extend(perm.iter().map(|&p| x[6 + p]));
    };
    let k_check = a.o.check.min(s.n);
    let (mut o_tau, mut o_aba, mut o_cd, mut o_f) = (vec![], vec![], vec![], vec![]);
    for i in 0..k_check {
        let (qi, vi, ti) = (&q[i * nq..(i + 1) * nq], &v[i * nv..(i + 1) * nv], &tau[i * nv..(i + 1) * nv]);
        file_order(spatial::rnea(&model, &mut data, qi, vi, ti, None), &mut o_tau);
        file_order(spatial::aba(&model, &mut data, qi, vi, ti, None).unwrap(), &mut o_aba);
        let (x, f) = spatial::contact_dynamics(&model, &mut data, qi, vi, ti, &set).unwrap();
        file_order(x, &mut o_cd);
        o_f.extend_from_slice(f);
    }
    {
        let mut f = std::io::BufWriter::new(std::fs::File::create(&a.out).unwrap());
        write!(f, "rtfout 1 {k_check} {nv} {} rigidtree\n", set.dim()).unwrap();
        for b in [&o_tau, &o_aba, &o_cd, &o_f] {
            for x in b.iter() {
                f.write_all(&x.to_le_bytes()).unwrap();
            }
        }
    }

    let single = a.o.single_states.min(s.n);
    let row = |k: usize| (&q[k * nq..(k + 1) * nq], &v[k * nv..(k + 1) * nv], &tau[k * nv..(k + 1) * nv]);
    let mut timings = Vec::new();
    let t = common::time_single(&a.o, single, |k| {
        let (qi, vi, ti) = row(k);
        spatial::rnea(&model, &mut data, qi, vi, ti, None)[0]
    });
    timings.push(("rnea", t));
    let t = common::time_single(&a.o, single, |k| {
        let (qi, vi, ti) = row(k);
        spatial::aba(&model, &mut data, qi, vi, ti, None).unwrap()[0]
    });
    timings.push(("aba", t));
    let t = common::time_single(&a.o, single, |k| {
        let (qi, vi, ti) = row(k);
        spatial::contact_dynamics(&model, &mut data, qi, vi, ti, &set).unwrap().0[0]
    });
    timings.push(("contact_dynamics", t));

    let list = |v: &[f64]| v.iter().map(|x| format!("{x:.6}")).collect::<Vec<_>>().join(", ");
    let mut j = format!(
        "{{\n  \"engine\": \"rigidtree\",\n  \"model\": \"{}\",\n  \"nq\": {nq},\n  \"nv\": {nv},\n  \"contacts\": \"{}\",\n  \"algorithms\": {{\n",
        a.urdf, a.contacts
    );
    for (i, (name, (wall, cpu))) in timings.iter().enumerate() {
        j.push_str(&format!(
            "    \"{name}\": {{\"ns_per_call\": {}, \"ns_per_call_cpu\": {}, \"rounds_ns_per_call\": [{}], \"rounds_ns_per_call_cpu\": [{}]}}{}\n",
            common::median(wall.clone()),
            common::median(cpu.clone()),
            list(wall),
            list(cpu),
            if i + 1 < timings.len() { "," } else { "" }
        ));
    }
    j.push_str("  }\n}\n");
    std::fs::write(&a.json, j).unwrap();
}
