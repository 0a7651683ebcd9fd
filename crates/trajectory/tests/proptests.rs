//! Property tests (proptest) of the trajectory CSV contract: a trajectory written by
//! `rigidtree_trajectory` and read back gives the same f64 bits, for any finite f64
//! (subnormals, −0.0, ±f64::MAX, every exponent), any column order, any chunk size, with or
//! without `time` and `root` columns, through every reader (chunked, split raw + parse, and the
//! whole-file `read_trajectory_from`).
//!
//! Deterministic (fixed proptest seed, 512 cases) unless `PROPTEST_RNG_SEED` or `PROPTEST_CASES`
//! are set; failures are not persisted to files.
use proptest::prelude::*;
use proptest::test_runner::RngSeed;
use rigidtree_trajectory::*;
use std::io::Cursor;

const CASES: u32 = 512;
const SEED: u64 = 0x5EED_0008;

fn config() -> ProptestConfig {
    let mut config = ProptestConfig::default();
    if std::env::var_os("PROPTEST_CASES").is_none() {
        config.cases = CASES;
    }
    if std::env::var_os("PROPTEST_RNG_SEED").is_none() {
        config.rng_seed = RngSeed::Fixed(SEED);
    }
    config.failure_persistence = None;
    config
}

/// Any finite f64, with the edges over-represented.
fn finite() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => any::<u64>()
            .prop_map(f64::from_bits)
            .prop_filter("finite", |x| x.is_finite()),
        1 => prop::sample::select(vec![
            0.0,
            -0.0,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            5e-324,
            -5e-324,
            f64::MIN_POSITIVE - 5e-324, // largest subnormal
            f64::MAX,
            f64::MIN,
            f64::EPSILON,
            1.0,
            0.1,
            1e300,
            1e-300,
            123456789012345680.0,
        ]),
        // Subnormals.
        1 => (1u64..(1 << 52), any::<bool>())
            .prop_map(|(m, neg)| f64::from_bits(m | if neg { 1 << 63 } else { 0 })),
        2 => -1e3..1e3f64,
    ]
}

/// Joint names as a model may have them: no white space around, but commas, quotes, spaces,
/// colons and non-ASCII inside.
fn joint_name() -> impl Strategy<Value = String> {
    "[A-Za-z_][A-Za-z0-9_ ,\":é]{0,6}[A-Za-z0-9_]"
}

/// Root names: anything without white space around (the reader trims it), empty allowed.
fn root_name() -> impl Strategy<Value = String> {
    prop_oneof![
        Just(String::new()),
        "[A-Za-z_]{1,8}",
        "[A-Za-z][A-Za-z ,\"\n\r:ü]{0,8}[A-Za-z]",
    ]
}

const QUANTITIES: [&str; 4] = [Q, QD, QDD, TAU];

/// A trajectory to write: joints, quantities, rows of values, optional time and root columns,
/// the column order in the file and the chunk size to read with.
#[derive(Clone, Debug)]
struct Case {
    joints: Vec<String>,
    quantities: Vec<&'static str>,
    rows: usize,
    /// `values[k]`: rows × joints values of quantity k, row-major.
    values: Vec<Vec<f64>>,
    time: Option<Vec<f64>>,
    root: Option<Vec<String>>,
    /// File column order: a permutation of (quantity, joint) pairs.
    order: Vec<(usize, usize)>,
    chunk_rows: usize,
}

fn case() -> impl Strategy<Value = Case> {
    (
        prop::collection::hash_set(joint_name(), 1..=5),
        prop::sample::subsequence(QUANTITIES.to_vec(), 1..=4),
        0..=12usize,
        any::<bool>(),
        any::<bool>(),
        1..=5usize,
    )
        .prop_flat_map(|(joints, quantities, rows, time, root, chunk_rows)| {
            let joints: Vec<String> = joints.into_iter().collect();
            let (nj, nq) = (joints.len(), quantities.len());
            let pairs: Vec<(usize, usize)> =
                (0..nq).flat_map(|k| (0..nj).map(move |j| (k, j))).collect();
            (
                Just(joints),
                Just(quantities),
                Just(rows),
                prop::collection::vec(prop::collection::vec(finite(), rows * nj), nq),
                if time {
                    prop::collection::vec(finite(), rows).prop_map(Some).boxed()
                } else {
                    Just(None).boxed()
                },
                if root {
                    prop::collection::vec(root_name(), rows)
                        .prop_map(Some)
                        .boxed()
                } else {
                    Just(None).boxed()
                },
                Just(pairs).prop_shuffle(),
                Just(chunk_rows),
            )
        })
        .prop_map(
            |(joints, quantities, rows, values, time, root, order, chunk_rows)| Case {
                joints,
                quantities,
                rows,
                values,
                time,
                root,
                order,
                chunk_rows,
            },
        )
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Writes the case with its columns in `order` (as numeric columns named `<quantity>:<joint>`).
fn write(case: &Case) -> Vec<u8> {
    let nj = case.joints.len();
    let columns: Vec<String> = case
        .order
        .iter()
        .map(|&(k, j)| column_name(case.quantities[k], &case.joints[j]))
        .collect();
    let mut flat = Vec::with_capacity(case.rows * columns.len());
    for r in 0..case.rows {
        for &(k, j) in &case.order {
            flat.push(case.values[k][r * nj + j]);
        }
    }
    let layout = OutputLayout::from_columns(&columns)
        .with_time(case.time.is_some())
        .with_root(case.root.is_some());
    let mut writer = TrajectoryWriter::new(Vec::new(), "out.csv", layout).unwrap();
    writer
        .write_rows(
            case.rows,
            case.time.as_deref(),
            case.root.as_deref(),
            &[&flat],
        )
        .unwrap();
    writer.finish().unwrap()
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn write_then_read_gives_the_same_bits(case in case()) {
        let bytes = write(&case);
        let request = Request::new(&case.joints, &case.quantities).strict(true);
        let text = String::from_utf8_lossy(&bytes).into_owned();

        // Chunked reader, in the request's (model) order.
        let mut reader = TrajectoryReader::from_reader(Cursor::new(&bytes), "in.csv", &request)
            .map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
        prop_assert_eq!(reader.layout().has_time(), case.time.is_some());
        prop_assert_eq!(reader.layout().has_root(), case.root.is_some());
        let mut chunk = reader.new_chunk(case.chunk_rows);
        let mut values = vec![Vec::new(); case.quantities.len()];
        let (mut time, mut root) = (Vec::new(), Vec::new());
        loop {
            let got = reader
                .read_chunk(case.chunk_rows, &mut chunk)
                .map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
            if got == 0 {
                break;
            }
            for (k, v) in values.iter_mut().enumerate() {
                v.extend_from_slice(chunk.values(k));
            }
            time.extend_from_slice(chunk.time().unwrap_or(&[]));
            root.extend((0..got).filter_map(|r| chunk.root(r).map(str::to_owned)));
        }
        for (k, v) in values.iter().enumerate() {
            prop_assert_eq!(
                bits(v),
                bits(&case.values[k]),
                "quantity {}\n{}",
                case.quantities[k],
                text
            );
        }
        prop_assert_eq!(bits(&time), bits(case.time.as_deref().unwrap_or(&[])));
        prop_assert_eq!(&root, &case.root.clone().unwrap_or_default());

        // Split reader: raw chunks parsed separately.
        let mut reader =
            TrajectoryReader::from_reader(Cursor::new(&bytes), "in.csv", &request).unwrap();
        let layout = reader.layout().clone();
        let mut raw = RawChunk::default();
        let mut split = vec![Vec::new(); case.quantities.len()];
        while reader.read_raw_chunk(case.chunk_rows, &mut raw).unwrap() > 0 {
            raw.parse(&layout, &mut chunk).unwrap();
            for (k, v) in split.iter_mut().enumerate() {
                v.extend_from_slice(chunk.values(k));
            }
        }
        for (k, v) in split.iter().enumerate() {
            prop_assert_eq!(bits(v), bits(&case.values[k]));
        }

        // Whole file, in file column order.
        let t = read_trajectory_from(Cursor::new(&bytes), "in.csv").unwrap();
        prop_assert_eq!(t.rows(), case.rows);
        let nj = case.joints.len();
        for (c, &(k, j)) in case.order.iter().enumerate() {
            prop_assert_eq!(&t.columns[c], &column_name(case.quantities[k], &case.joints[j]));
            for r in 0..case.rows {
                prop_assert_eq!(t.row(r)[c].to_bits(), case.values[k][r * nj + j].to_bits());
            }
        }
        prop_assert_eq!(t.time.as_deref().map(bits), case.time.as_deref().map(bits));
        prop_assert_eq!(&t.root, &case.root);

        // And written again from memory: the same bytes.
        let again = write_trajectory_to(Vec::new(), "again.csv", &t).unwrap();
        prop_assert_eq!(again, bytes);
    }
}

/// A first column whose name starts with U+FEFF was written unquoted at the start of the file, and
/// the reader took those bytes for a byte-order mark: the name lost its first character.
/// Found by the `trajectory_csv` fuzz target
/// (input: fuzz/regressions/trajectory_csv/bom_first_column.bin).
/// Fixed in crates/cli/src/trajectory_csv.rs, `push_text`, which now quotes text that starts
/// with U+FEFF.
#[test]
fn first_column_name_starting_with_bom_round_trips() {
    let t = Trajectory {
        time: None,
        root: None,
        contacts: None,
        columns: vec!["\u{feff}x".to_string()],
        data: vec![1.0],
    };
    let bytes = write_trajectory_to(Vec::new(), "out.csv", &t).unwrap();
    let again = read_trajectory_from(Cursor::new(&bytes), "out.csv").unwrap();
    assert_eq!(again, t);
}

/// The fuzz target's crashing input itself: read, write, read must give the same columns.
#[test]
fn fuzz_regression_bom_first_column() {
    let input = include_bytes!("../../../fuzz/regressions/trajectory_csv/bom_first_column.bin");
    // The fuzz target's first byte selects the request; the file is the rest.
    let t = read_trajectory_from(Cursor::new(&input[1..]), "fuzz.csv").unwrap();
    let bytes = write_trajectory_to(Vec::new(), "out.csv", &t).unwrap();
    let again = read_trajectory_from(Cursor::new(&bytes), "out.csv").unwrap();
    assert_eq!(again.columns, t.columns);
}

/// The reader side of the fix above: a quoted first field that starts with U+FEFF keeps it (only
/// unquoted leading bytes EF BB BF are a byte-order mark).
#[test]
fn quoted_leading_bom_in_the_first_column_name_is_kept() {
    let t = read_trajectory_from(Cursor::new("\"\u{feff}x\"\n1\n"), "in.csv").unwrap();
    assert_eq!(t.columns, ["\u{feff}x"]);
    let t = read_trajectory_from(Cursor::new("\u{feff}x\n1\n"), "in.csv").unwrap();
    assert_eq!(t.columns, ["x"], "an unquoted leading BOM is skipped");
}
