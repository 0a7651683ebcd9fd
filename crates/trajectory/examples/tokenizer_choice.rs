//! The measurement behind the tokenizer choice (see `src/tokenizer.rs`): reading a trajectory
//! file end to end (split rows into fields, check UTF-8, convert every requested number) with
//! the contract's word-at-a-time tokenizer, and with `csv-core`'s DFA doing the splitting
//! (the same buffers, the same number conversion). Runs alternate (A, B, A, B, ...) and the
//! medians are printed.
//!
//! `cargo run --release -p rigidtree-trajectory --example tokenizer_choice -- FILE [ROUNDS]`
//! (FILE: the 1,000,000-row file of docs/PERFORMANCE.md).
use rigidtree_trajectory::*;
use std::fs::File;
use std::io::Read;
use std::time::Instant;

/// The joints of the file's `q:` columns, requested as q, qd, qdd.
fn request(path: &str) -> Request {
    let mut header = String::new();
    let mut f = File::open(path).unwrap();
    let mut buf = vec![0; 1 << 20];
    let n = f.read(&mut buf).unwrap();
    header.push_str(
        std::str::from_utf8(&buf[..n])
            .unwrap()
            .lines()
            .next()
            .unwrap(),
    );
    let joints: Vec<&str> = header
        .split(',')
        .filter_map(|c| c.strip_prefix("q:"))
        .collect();
    Request::new(&joints, &[Q, QD, QDD])
}

/// The contract: `read_chunk` to the end. Returns (rows, checksum).
fn contract(path: &str, request: &Request) -> (usize, f64) {
    let mut reader = TrajectoryReader::open(path, request).unwrap();
    let mut chunk = reader.new_chunk(4096);
    let (mut rows, mut sum) = (0, 0.0);
    while reader.read_chunk(4096, &mut chunk).unwrap() > 0 {
        rows += chunk.rows();
        sum += chunk.values(2)[0];
    }
    (rows, sum)
}

/// `csv-core` splitting, then the same conversion into flat buffers. Returns (rows, checksum).
fn csv_core(path: &str, request: &Request) -> (usize, f64) {
    let mut file = File::open(path).unwrap();
    let mut reader = csv_core::Reader::new();
    let mut input = vec![0u8; 256 * 1024];
    let (mut start, mut end) = (0, 0);
    let mut output = vec![0u8; 64 * 1024];
    let mut ends = vec![0usize; 1024];
    let (mut out_len, mut ends_len) = (0, 0);
    let mut eof = false;
    let mut plan: Option<Vec<(usize, usize)>> = None;
    let width = request.joints().len();
    let mut values = vec![0.0; 3 * width];
    let (mut rows, mut sum) = (0, 0.0);
    loop {
        if start == end && !eof {
            end = file.read(&mut input).unwrap();
            start = 0;
            eof = end == 0;
        }
        let (result, nin, nout, nend) = reader.read_record(
            &input[start..end],
            &mut output[out_len..],
            &mut ends[ends_len..],
        );
        start += nin;
        out_len += nout;
        ends_len += nend;
        match result {
            csv_core::ReadRecordResult::InputEmpty => continue,
            csv_core::ReadRecordResult::OutputFull => {
                let n = output.len();
                output.resize(2 * n, 0);
                continue;
            }
            csv_core::ReadRecordResult::OutputEndsFull => {
                let n = ends.len();
                ends.resize(2 * n, 0);
                continue;
            }
            csv_core::ReadRecordResult::End => break,
            csv_core::ReadRecordResult::Record => {}
        }
        let record = std::str::from_utf8(&output[..out_len]).unwrap();
        let field = |i: usize| {
            let s = if i == 0 { 0 } else { ends[i - 1] };
            record[s..ends[i]].trim_ascii()
        };
        match &plan {
            None => {
                // The header: where each requested column is.
                let mut p = Vec::new();
                for (k, q) in [Q, QD, QDD].iter().enumerate() {
                    for (j, joint) in request.joints().iter().enumerate() {
                        let name = column_name(q, joint);
                        let i = (0..ends_len).find(|&i| field(i) == name).unwrap();
                        p.push((i, k * width + j));
                    }
                }
                plan = Some(p);
            }
            Some(p) => {
                for &(i, to) in p {
                    let v: f64 = field(i).parse().unwrap();
                    assert!(v.is_finite());
                    values[to] = v;
                }
                rows += 1;
                if rows % 4096 == 1 {
                    sum += values[2 * width];
                }
            }
        }
        out_len = 0;
        ends_len = 0;
    }
    (rows, sum)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let path = args.get(1).expect("usage: tokenizer_choice FILE [ROUNDS]");
    let rounds: usize = args.get(2).map_or(5, |r| r.parse().unwrap());
    let request = request(path);
    let (mut a, mut b) = (Vec::new(), Vec::new());
    for round in 0..rounds {
        let t = Instant::now();
        let (rows_a, _) = contract(path, &request);
        a.push(t.elapsed().as_secs_f64());
        let t = Instant::now();
        let (rows_b, _) = csv_core(path, &request);
        b.push(t.elapsed().as_secs_f64());
        assert_eq!(rows_a, rows_b);
        eprintln!(
            "round {round}: contract {:.3} s, csv-core {:.3} s ({rows_a} rows)",
            a[round], b[round]
        );
    }
    let (ma, mb) = (median(a), median(b));
    println!(
        "median of {rounds}: contract (SWAR tokenizer) {ma:.3} s, csv-core {mb:.3} s: csv-core takes {:+.1} %",
        (mb / ma - 1.0) * 100.0
    );
}
