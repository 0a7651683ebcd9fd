//! Throughput of the trajectory CSV contract on 100,000 rows of 23 joints × (q, qd, qdd) plus
//! time (≈ 130 MB, full-precision numbers, columns shuffled), writing time + 23 tau columns:
//! reading whole chunks, its two halves (splitting rows into fields, the CLI's sequential
//! part; converting numbers, done by its workers), writing, and read + write on one thread.
//! `cargo bench -p rigidtree-trajectory --bench throughput`.
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use rigidtree_trajectory::*;
use std::path::{Path, PathBuf};

const ROWS: usize = 100_000;
const JOINTS: usize = 23;
const CHUNK: usize = 4096;

/// splitmix64: a small deterministic generator, enough for bench data.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self, half_width: f64) -> f64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^= z >> 31;
        ((z >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0) * half_width
    }
}

fn joint_names() -> Vec<String> {
    (0..JOINTS).map(|i| format!("joint_{i:02}")).collect()
}

/// The input file, written once per bench run.
fn synthetic_file(dir: &Path, joints: &[String]) -> PathBuf {
    let path = dir.join("synthetic.csv");
    let mut rng = Rng(5);
    let mut names: Vec<String> = vec![TIME.to_owned()];
    for q in [Q, QD, QDD] {
        names.extend(joints.iter().map(|j| column_name(q, j)));
    }
    for i in (1..names.len()).rev() {
        let j = ((rng.uniform(0.5) + 0.5) * (i as f64 + 1.0)) as usize;
        names.swap(i, j.min(i));
    }
    let out = AtomicOutput::create(&path).unwrap();
    let mut writer =
        TrajectoryWriter::new(out, "synthetic", OutputLayout::from_columns(&names)).unwrap();
    let mut row = vec![0.0; names.len()];
    for r in 0..ROWS {
        for (k, name) in names.iter().enumerate() {
            row[k] = if name == TIME {
                r as f64 * 1e-3
            } else if name.starts_with("q:") {
                rng.uniform(std::f64::consts::PI)
            } else {
                rng.uniform(100.0)
            };
        }
        writer.write_row(None, None, &[&row]).unwrap();
    }
    writer.finish().unwrap().commit().unwrap();
    path
}

fn bench(c: &mut Criterion) {
    let dir = std::env::temp_dir().join(format!("rigidtree-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let joints = joint_names();
    let input = synthetic_file(&dir, &joints);
    let request = Request::new(&joints, &[Q, QD, QDD]);
    let bytes = std::fs::metadata(&input).unwrap().len();

    let mut group = c.benchmark_group("trajectory_csv");
    group.sample_size(10);
    group.throughput(Throughput::Bytes(bytes));
    group.bench_function("read", |b| {
        b.iter(|| {
            let mut reader = TrajectoryReader::open(&input, &request).unwrap();
            let mut chunk = reader.new_chunk(CHUNK);
            let mut rows = 0;
            while reader.read_chunk(CHUNK, &mut chunk).unwrap() > 0 {
                rows += chunk.rows();
            }
            assert_eq!(rows, ROWS);
        })
    });
    group.bench_function("split", |b| {
        b.iter(|| {
            let mut reader = TrajectoryReader::open(&input, &request).unwrap();
            let mut raw = RawChunk::default();
            let mut rows = 0;
            while reader.read_raw_chunk(CHUNK, &mut raw).unwrap() > 0 {
                rows += raw.rows();
            }
            assert_eq!(rows, ROWS);
        })
    });

    // The first chunk, split and parsed, for the conversion and writing benches.
    let mut reader = TrajectoryReader::open(&input, &request).unwrap();
    let layout = reader.layout().clone();
    let mut raw = RawChunk::default();
    reader.read_raw_chunk(CHUNK, &mut raw).unwrap();
    let mut chunk = Chunk::new(&layout, CHUNK);
    raw.parse(&layout, &mut chunk).unwrap();
    let chunk_bytes = bytes / ROWS as u64 * CHUNK as u64;
    group.throughput(Throughput::Bytes(chunk_bytes));
    group.bench_function("parse_chunk", |b| {
        let mut out = Chunk::new(&layout, CHUNK);
        b.iter(|| raw.parse(&layout, &mut out).unwrap())
    });
    group.bench_function("write_chunk", |b| {
        let out_layout = OutputLayout::new(&joints, &[TAU]).with_time(true);
        let mut text = Vec::with_capacity(4 << 20);
        b.iter(|| {
            text.clear();
            let mut writer = TrajectoryWriter::new(&mut text, "mem", out_layout.clone()).unwrap();
            writer.write_chunk(&chunk, &[chunk.values(2)]).unwrap();
            writer.finish().unwrap();
        })
    });
    group.bench_function("format_rows", |b| {
        let mut format = RowFormatter::new(OutputLayout::new(&joints, &[TAU]).with_time(true));
        let time = chunk.time().unwrap();
        let mut text = Vec::with_capacity(4 << 20);
        b.iter(|| {
            text.clear();
            for (r, &t) in time.iter().enumerate() {
                let tau = chunk.row(2, r);
                format.format_row(&mut text, Some(t), None, &[tau]).unwrap();
            }
        })
    });

    group.throughput(Throughput::Bytes(bytes));
    group.bench_function("read_compute_write", |b| {
        let output = dir.join("synthetic.tau.csv");
        b.iter(|| {
            let mut reader = TrajectoryReader::open(&input, &request).unwrap();
            let layout = OutputLayout::new(&joints, &[TAU]).with_time(true);
            let out = AtomicOutput::create(&output).unwrap();
            let mut writer = TrajectoryWriter::new(out, "synthetic.tau.csv", layout).unwrap();
            let mut chunk = reader.new_chunk(CHUNK);
            let mut tau = Vec::with_capacity(CHUNK * JOINTS);
            while reader.read_chunk(CHUNK, &mut chunk).unwrap() > 0 {
                tau.clear();
                tau.extend(
                    chunk
                        .values(0)
                        .iter()
                        .zip(chunk.values(1))
                        .zip(chunk.values(2))
                        .map(|((q, qd), qdd)| q + 0.5 * qd + 2.0 * qdd),
                );
                writer.write_chunk(&chunk, &[&tau]).unwrap();
            }
            writer.finish().unwrap().commit().unwrap();
        })
    });
    group.finish();
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, bench);
criterion_main!(benches);
