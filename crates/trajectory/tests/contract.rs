//! The trajectory CSV contract: round trips, layout, errors, streaming and atomic output.

use std::fs;
use std::io::Cursor;
use std::os::unix::fs::FileTypeExt;
use std::path::{Path, PathBuf};

use rigidtree_trajectory::*;

/// Test data from the project's one SplitMix64 generator (`spatial::random::Rng`).
use spatial::random::Rng;

/// Any finite f64, every exponent equally likely (subnormals included).
fn any_finite(rng: &mut Rng) -> f64 {
    loop {
        let v = f64::from_bits(rng.next_u64());
        if v.is_finite() {
            return v;
        }
    }
}

/// A fresh, empty directory under the system temp dir.
fn temp_dir(tag: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "rigidtree-trajectory-csv-{tag}-{}",
        std::process::id()
    ));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

fn dir_entries(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

fn bits(values: &[f64]) -> Vec<u64> {
    values.iter().map(|v| v.to_bits()).collect()
}

const JOINTS: [&str; 2] = ["R_HIP_joint", "R_KN_joint"];

fn request() -> Request {
    Request::new(&JOINTS, &[Q, QD, QDD])
}

fn open(text: &str, req: &Request) -> Result<TrajectoryReader<Cursor<Vec<u8>>>> {
    TrajectoryReader::from_reader(Cursor::new(text.as_bytes().to_vec()), "walk.csv", req)
}

/// Read everything in one chunk.
fn read_all(text: &str, req: &Request) -> Result<Chunk> {
    let mut reader = open(text, req)?;
    let mut chunk = reader.new_chunk(16);
    reader.read_chunk(1 << 20, &mut chunk)?;
    Ok(chunk)
}

fn err_message(text: &str, req: &Request) -> String {
    match read_all(text, req) {
        Ok(_) => panic!("expected an error for {text:?}"),
        Err(e) => e.to_string(),
    }
}

const HEADER: &str =
    "time,q:R_HIP_joint,q:R_KN_joint,qd:R_HIP_joint,qd:R_KN_joint,qdd:R_HIP_joint,qdd:R_KN_joint";

// ---------------------------------------------------------------------------------------------
// Round trips
// ---------------------------------------------------------------------------------------------

fn special_values() -> Vec<f64> {
    vec![
        0.0,
        -0.0,
        1e300,
        -1e300,
        std::f64::consts::PI,
        -std::f64::consts::E,
        0.1,
        1.0 / 3.0,
        f64::MAX,
        f64::MIN,
        f64::MIN_POSITIVE,
        f64::MIN_POSITIVE / 3.0, // subnormal
        f64::from_bits(1),       // smallest subnormal, 5e-324
        -f64::from_bits(1),
        f64::from_bits(0x000f_ffff_ffff_ffff), // largest subnormal
        f64::EPSILON,
        1.0 + f64::EPSILON,
        123456789012345680.0,
        9007199254740993.0,
        -1.5e-310,
    ]
}

#[test]
fn round_trip_in_memory_preserves_bits() {
    let mut rng = Rng::new(1);
    let columns: Vec<String> = (0..7).map(|i| format!("c{i}")).collect();
    let mut data = special_values();
    // Fill the last row.
    for _ in 0..(columns.len() - data.len() % columns.len()) % columns.len() {
        data.push(any_finite(&mut rng));
    }
    for _ in 0..(500 * columns.len()) {
        data.push(any_finite(&mut rng));
    }
    let rows = data.len() / columns.len();
    let time: Vec<f64> = (0..rows).map(|_| rng.range(-1e3, 1e3)).collect();
    let trajectory = Trajectory {
        time: Some(time),
        root: None,
        contacts: None,
        columns: columns.clone(),
        data,
    };
    let bytes = write_trajectory_to(Vec::new(), "mem.csv", &trajectory).unwrap();
    let back = read_trajectory_from(Cursor::new(&bytes), "mem.csv").unwrap();
    assert_eq!(back.columns, columns);
    assert_eq!(back.rows(), rows);
    assert_eq!(bits(&back.data), bits(&trajectory.data));
    assert_eq!(
        bits(back.time.as_ref().unwrap()),
        bits(trajectory.time.as_ref().unwrap())
    );
    assert_eq!(back.root, None);
    // Shortest round-trip form, exponent notation for huge and tiny values.
    let text = String::from_utf8(bytes).unwrap();
    let first_row = text.lines().nth(1).unwrap();
    let fields: Vec<&str> = first_row.split(',').collect();
    assert_eq!(
        &fields[1..8],
        &[
            "0.0",
            "-0.0",
            "1e300",
            "-1e300",
            "3.141592653589793",
            "-2.718281828459045",
            "0.1"
        ]
    );
    assert!(text.contains(",5e-324,"), "{}", &text[..400]);
}

#[test]
fn round_trip_through_files_preserves_bits() {
    let dir = temp_dir("files");
    let path = dir.join("traj.csv");
    let mut rng = Rng::new(2);
    let columns = vec!["q:a".to_owned(), "q:b".to_owned(), "tau:a".to_owned()];
    let data: Vec<f64> = special_values()
        .into_iter()
        .chain((0..300).map(|_| any_finite(&mut rng)))
        .collect();
    let data = data[..data.len() / 3 * 3].to_vec();
    let rows = data.len() / 3;
    let roots: Vec<String> = (0..rows)
        .map(|r| ["base", "l_foot", "r_foot, \"left\""][r % 3].to_owned())
        .collect();
    let trajectory = Trajectory {
        time: None,
        root: Some(roots.clone()),
        contacts: None,
        columns: columns.clone(),
        data: data.clone(),
    };
    write_trajectory(&path, &trajectory).unwrap();
    assert_eq!(dir_entries(&dir), vec!["traj.csv"]);
    let back = read_trajectory(&path).unwrap();
    assert_eq!(back.time, None);
    assert_eq!(back.root.as_ref().unwrap(), &roots);
    assert_eq!(back.columns, columns);
    assert_eq!(bits(&back.data), bits(&data));
    assert_eq!(bits(&back.column("q:b").unwrap())[0], (-0.0f64).to_bits());
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn round_trip_streaming_writer_and_reader() {
    let mut rng = Rng::new(3);
    let rows = 257;
    let dof = JOINTS.len();
    let time: Vec<f64> = (0..rows).map(|r| r as f64 * 0.001).collect();
    let q: Vec<f64> = (0..rows * dof).map(|_| any_finite(&mut rng)).collect();
    let qd: Vec<f64> = (0..rows * dof).map(|_| rng.range(-10.0, 10.0)).collect();
    let qdd: Vec<f64> = (0..rows * dof)
        .map(|_| rng.range(-1e-300, 1e-300))
        .collect();
    let layout = OutputLayout::new(&JOINTS, &[Q, QD, QDD]).with_time(true);
    assert_eq!(layout.header().join(","), HEADER);
    let mut writer = TrajectoryWriter::new(Vec::new(), "gen.csv", layout).unwrap();
    // Two blocks and one single row.
    writer
        .write_rows(
            100,
            Some(&time[..100]),
            None,
            &[&q[..100 * dof], &qd[..100 * dof], &qdd[..100 * dof]],
        )
        .unwrap();
    writer
        .write_rows(
            156,
            Some(&time[100..256]),
            None,
            &[
                &q[100 * dof..256 * dof],
                &qd[100 * dof..256 * dof],
                &qdd[100 * dof..256 * dof],
            ],
        )
        .unwrap();
    writer
        .write_row(
            Some(time[256]),
            None,
            &[&q[256 * dof..], &qd[256 * dof..], &qdd[256 * dof..]],
        )
        .unwrap();
    let bytes = writer.finish().unwrap();
    let text = String::from_utf8(bytes).unwrap();
    let chunk = read_all(&text, &request()).unwrap();
    assert_eq!(chunk.rows(), rows);
    assert_eq!(bits(chunk.time().unwrap()), bits(&time));
    assert_eq!(bits(chunk.values(0)), bits(&q));
    assert_eq!(bits(chunk.values(1)), bits(&qd));
    assert_eq!(bits(chunk.values(2)), bits(&qdd));
}

/// Read one numeric column `x` through the reader.
fn read_column(values: &[String]) -> Result<Vec<f64>> {
    let mut text = String::from("x\n");
    for v in values {
        text.push_str(v);
        text.push('\n');
    }
    let t = read_trajectory_from(Cursor::new(text), "numbers.csv")?;
    Ok(t.data)
}

#[test]
fn numbers_parse_exactly_like_the_standard_library() {
    let mut rng = Rng::new(7);
    let mut texts: Vec<String> = Vec::new();
    let digits = |rng: &mut Rng, n: usize| -> String {
        (0..n)
            .map(|_| char::from(b'0' + (rng.next_u64() % 10) as u8))
            .collect()
    };
    for _ in 0..20_000 {
        let v = any_finite(&mut rng);
        let e = (rng.next_u64() % 12) as i32 - 4;
        let u = rng.range(-10f64.powi(e), 10f64.powi(e));
        let p = (rng.next_u64() % 21) as usize;
        texts.push(format!("{v}"));
        texts.push(format!("{v:e}"));
        texts.push(format!("{u}"));
        texts.push(format!("{u:E}"));
        texts.push(format!("{u:.p$}"));
        texts.push(format!("{u:.p$e}"));
        // Arbitrary digit strings, with and without fraction and exponent.
        let sign = ["", "-", "+"][(rng.next_u64() % 3) as usize];
        let (ni, nf) = (
            (rng.next_u64() % 21) as usize,
            (rng.next_u64() % 21) as usize,
        );
        let int = digits(&mut rng, ni);
        let frac = digits(&mut rng, nf);
        let exp = match rng.next_u64() % 4 {
            0 => String::new(),
            1 => format!("e{}", (rng.next_u64() % 61) as i64 - 30),
            2 => format!("E+{}", rng.next_u64() % 25),
            _ => format!("e-{:03}", rng.next_u64() % 25),
        };
        let dot = if rng.next_u64() % 5 < 1 { "" } else { "." };
        texts.push(format!("{sign}{int}{dot}{frac}{exp}"));
    }
    // Exact halfway points between two doubles, and their neighbours: (2m + 1) / 2^k written
    // with k decimals, for k = 1..=3.
    for k in 1..=3u32 {
        for _ in 0..2_000 {
            let m = (1u64 << 52) | (rng.next_u64() >> 12);
            let w = (2 * m + 1) * 5u64.pow(k);
            for w in [w - 1, w, w + 1] {
                let s = w.to_string();
                let (a, b) = s.split_at(s.len() - k as usize);
                texts.push(format!("{a}.{b}"));
            }
        }
    }
    for n in [
        (1u64 << 53) - 1,
        1 << 53,
        (1 << 53) + 1,
        (1 << 53) + 3,
        u64::MAX,
        u64::MAX - 1,
        10_000_000_000_000_000_000,
    ] {
        texts.push(n.to_string());
        texts.push(format!("{n}.0"));
        texts.push(format!("{n}e-19"));
        texts.push(format!("0.{n}"));
    }
    for t in [
        "0",
        "-0",
        "+0",
        "0.0",
        "-0.0",
        "0e0",
        "1.",
        ".5",
        "-.5e-3",
        "1.e5",
        "00001.5000",
        "9e-400",
    ] {
        texts.push(t.to_owned());
    }
    let texts: Vec<String> = texts
        .into_iter()
        .filter(|t| t.parse::<f64>().is_ok_and(f64::is_finite))
        .collect();
    assert!(texts.len() > 100_000, "{}", texts.len());
    let values = read_column(&texts).unwrap();
    assert_eq!(values.len(), texts.len());
    for (t, v) in texts.iter().zip(&values) {
        assert_eq!(v.to_bits(), t.parse::<f64>().unwrap().to_bits(), "{t}");
    }
}

#[test]
fn malformed_numbers_are_refused() {
    for bad in [
        "1.2.3",
        "1e",
        "1e+",
        "--1",
        "+-1",
        ".",
        "-",
        "e5",
        "0x10",
        "1 2",
        "1_000",
        "\u{661}",
        "1e5x",
        "12345678901234567890123x",
    ] {
        let err = read_column(&[bad.to_owned()]).unwrap_err();
        assert_eq!(
            err.to_string(),
            format!("numbers.csv:2: column \"x\": not a number: {bad:?}")
        );
    }
}

// ---------------------------------------------------------------------------------------------
// Layout
// ---------------------------------------------------------------------------------------------

#[test]
fn columns_in_any_order_land_in_model_order() {
    let text = "\
qdd:R_KN_joint,extra,q:R_KN_joint,qd:R_HIP_joint,q:R_HIP_joint,qdd:R_HIP_joint,qd:R_KN_joint
6,x,2,3,1,5,4
-6, y ,-2,-3,-1,-5,-4
";
    let mut reader = open(text, &request()).unwrap();
    let layout = reader.layout();
    assert!(!layout.has_time());
    assert!(!layout.has_root());
    assert_eq!(layout.dof(), 2);
    assert_eq!(layout.quantities(), &["q", "qd", "qdd"]);
    assert_eq!(layout.quantity_index("qdd"), Some(2));
    assert_eq!(layout.column(1, 1), "qd:R_KN_joint");
    assert_eq!(layout.ignored_columns(), &["extra"]);
    let mut chunk = reader.new_chunk(4);
    assert_eq!(reader.read_chunk(10, &mut chunk).unwrap(), 2);
    assert_eq!(chunk.time(), None);
    assert_eq!(chunk.root(0), None);
    assert_eq!(chunk.values(0), &[1.0, 2.0, -1.0, -2.0]);
    assert_eq!(chunk.values(1), &[3.0, 4.0, -3.0, -4.0]);
    assert_eq!(chunk.values(2), &[5.0, 6.0, -5.0, -6.0]);
    assert_eq!(chunk.row(2, 1), &[-5.0, -6.0]);
    assert_eq!(chunk.lines(), &[2, 3]);
    assert_eq!(reader.read_chunk(10, &mut chunk).unwrap(), 0);
    assert!(chunk.is_empty());
}

#[test]
fn only_requested_quantities_are_needed() {
    let text = "tau:R_KN_joint,q:R_KN_joint,q:R_HIP_joint,tau:R_HIP_joint\n1,2,3,4\n";
    let req = Request::new(&JOINTS, &[Q, TAU]);
    let chunk = read_all(text, &req).unwrap();
    assert_eq!(chunk.quantities(), 2);
    assert_eq!(chunk.values(0), &[3.0, 2.0]);
    assert_eq!(chunk.values(1), &[4.0, 1.0]);
}

#[test]
fn time_is_passed_through_to_the_output() {
    let text = "\
q:R_KN_joint,qdd:R_KN_joint,time,qd:R_KN_joint,q:R_HIP_joint,qd:R_HIP_joint,qdd:R_HIP_joint
1,2,0.25,3,4,5,6
1.5,2.5,0.5,3.5,4.5,5.5,6.5
";
    let mut reader = open(text, &request()).unwrap();
    assert!(reader.layout().has_time());
    let mut chunk = reader.new_chunk(8);
    reader.read_chunk(8, &mut chunk).unwrap();
    assert_eq!(chunk.time().unwrap(), &[0.25, 0.5]);
    // tau = q + qd (a stand-in for the dynamics).
    let tau: Vec<f64> = chunk
        .values(0)
        .iter()
        .zip(chunk.values(1))
        .map(|(a, b)| a + b)
        .collect();
    let layout = OutputLayout::new(&JOINTS, &[TAU]).with_time(reader.layout().has_time());
    let mut writer = TrajectoryWriter::new(Vec::new(), "out.csv", layout).unwrap();
    writer.write_chunk(&chunk, &[&tau]).unwrap();
    let out = String::from_utf8(writer.finish().unwrap()).unwrap();
    assert_eq!(
        out,
        "time,tau:R_HIP_joint,tau:R_KN_joint\n0.25,9.0,4.0\n0.5,10.0,5.0\n"
    );
}

#[test]
fn root_column_is_given_per_row_and_passed_through() {
    let text = "\
time,root,q:R_HIP_joint,q:R_KN_joint
0,base,1,2
0.1,l_foot,3,4
0.2,l_foot,5,6
0.3, base ,7,8
0.4,\"r_foot, sole\",9,10
0.5,,11,12
";
    let req = Request::new(&JOINTS, &[Q]);
    let mut reader = open(text, &req).unwrap();
    assert!(reader.layout().has_root());
    let mut chunk = reader.new_chunk(8);
    assert_eq!(reader.read_chunk(8, &mut chunk).unwrap(), 6);
    let roots: Vec<&str> = (0..6).map(|r| chunk.root(r).unwrap()).collect();
    assert_eq!(
        roots,
        ["base", "l_foot", "l_foot", "base", "r_foot, sole", ""]
    );
    assert_eq!(chunk.root_names(), &["base", "l_foot", "r_foot, sole", ""]);
    assert_eq!(chunk.root_indices(), &[0, 1, 1, 0, 2, 3]);

    let layout = OutputLayout::new(&JOINTS, &[QDD])
        .with_time(true)
        .with_root(true);
    let mut writer = TrajectoryWriter::new(Vec::new(), "out.csv", layout).unwrap();
    let qdd = chunk.values(0).to_vec();
    writer.write_chunk(&chunk, &[&qdd]).unwrap();
    let out = String::from_utf8(writer.finish().unwrap()).unwrap();
    assert_eq!(
        out,
        "time,root,qdd:R_HIP_joint,qdd:R_KN_joint\n\
         0.0,base,1.0,2.0\n\
         0.1,l_foot,3.0,4.0\n\
         0.2,l_foot,5.0,6.0\n\
         0.3,base,7.0,8.0\n\
         0.4,\"r_foot, sole\",9.0,10.0\n\
         0.5,\"\",11.0,12.0\n"
    );
    // Root passthrough is optional.
    let layout = OutputLayout::new(&JOINTS, &[QDD]);
    let mut writer = TrajectoryWriter::new(Vec::new(), "out.csv", layout).unwrap();
    writer.write_chunk(&chunk, &[&qdd]).unwrap();
    let out = String::from_utf8(writer.finish().unwrap()).unwrap();
    assert!(out.starts_with("qdd:R_HIP_joint,qdd:R_KN_joint\n1.0,2.0\n"));
}

#[test]
fn header_only_file_has_zero_rows() {
    let chunk = read_all(&format!("{HEADER}\n"), &request()).unwrap();
    assert_eq!(chunk.rows(), 0);
    let chunk = read_all(HEADER, &request()).unwrap();
    assert_eq!(chunk.rows(), 0);
    let t = read_trajectory_from(Cursor::new("time,a,b\n"), "x.csv").unwrap();
    assert_eq!(t.rows(), 0);
    assert_eq!(t.columns, ["a", "b"]);
    assert_eq!(t.time, Some(vec![]));
}

#[test]
fn whitespace_blank_lines_crlf_and_bom_are_tolerated() {
    let text = "\u{feff}time , q:R_HIP_joint,q:R_KN_joint\r\n\r\n 1 ,\t2,3\r\n\n4,5,6";
    let req = Request::new(&JOINTS, &[Q]);
    let chunk = read_all(text, &req).unwrap();
    assert_eq!(chunk.time().unwrap(), &[1.0, 4.0]);
    assert_eq!(chunk.values(0), &[2.0, 3.0, 5.0, 6.0]);
    assert_eq!(chunk.lines(), &[3, 5]);
    // CRLF everywhere, a blank line of spaces, and an error on line 6.
    let text = "time,q:R_HIP_joint,q:R_KN_joint\r\n0,1,2\r\n\r\n   \r\n\"1\",3,\"4\"\r\n,4,5\r\n";
    let text_ok = &text[..text.len() - 7];
    let chunk = read_all(text_ok, &req).unwrap();
    assert_eq!(chunk.values(0), &[1.0, 2.0, 3.0, 4.0]);
    assert_eq!(chunk.lines(), &[2, 5]);
    assert_eq!(
        err_message(text, &req),
        "walk.csv:6: column \"time\": not a number: \"\""
    );
}

// ---------------------------------------------------------------------------------------------
// Errors
// ---------------------------------------------------------------------------------------------

#[test]
fn error_not_a_number_names_file_line_and_column() {
    let text = format!("{HEADER}\n0,1,2,3,4,5,6\n0.1,1,abc,3,4,5,6\n");
    assert_eq!(
        err_message(&text, &request()),
        "walk.csv:3: column \"q:R_KN_joint\": not a number: \"abc\""
    );
    let text = format!("{HEADER}\n0,1,,3,4,5,6\n");
    assert_eq!(
        err_message(&text, &request()),
        "walk.csv:2: column \"q:R_KN_joint\": not a number: \"\""
    );
    let text = format!("{HEADER}\nnow,1,2,3,4,5,6\n");
    assert_eq!(
        err_message(&text, &request()),
        "walk.csv:2: column \"time\": not a number: \"now\""
    );
    // Long junk is shortened.
    let junk = "x".repeat(500);
    let text = format!("{HEADER}\n0,1,2,3,4,5,{junk}\n");
    let expected = format!(
        "walk.csv:2: column \"qdd:R_KN_joint\": not a number: \"{}…\"",
        "x".repeat(64)
    );
    assert_eq!(err_message(&text, &request()), expected);
}

#[test]
fn error_not_finite() {
    for (field, shown) in [
        ("nan", "nan"),
        ("NaN", "NaN"),
        ("inf", "inf"),
        ("-inf", "-inf"),
        (" +infinity", "+infinity"),
        ("1e400", "1e400"),
    ] {
        let text = format!("{HEADER}\n0,1,2,3,{field},5,6\n");
        assert_eq!(
            err_message(&text, &request()),
            format!("walk.csv:2: column \"qd:R_KN_joint\": not finite: \"{shown}\"")
        );
    }
}

#[test]
fn error_wrong_field_count() {
    let text = format!("{HEADER}\n0,1,2,3,4,5,6\n0,1,2,3,4,5\n");
    assert_eq!(
        err_message(&text, &request()),
        "walk.csv:3: expected 7 fields, found 6"
    );
    let text = format!("{HEADER}\n0,1,2,3,4,5,6,7\n");
    assert_eq!(
        err_message(&text, &request()),
        "walk.csv:2: expected 7 fields, found 8"
    );
}

#[test]
fn error_empty_file() {
    for text in ["", "\n", "\r\n\n"] {
        assert_eq!(
            err_message(text, &request()),
            "walk.csv: empty file: a header row is required"
        );
    }
    let err = read_trajectory_from(Cursor::new(""), "-").unwrap_err();
    assert_eq!(
        err.to_string(),
        "<stdin>: empty file: a header row is required"
    );
    assert_eq!(err.file(), "<stdin>");
    assert_eq!(err.line(), None);
}

#[test]
fn error_missing_columns_names_all_of_them() {
    let text = "time,q:R_HIP_joint,q:R_KN_joint,qd:R_HIP_joint,qdd:R_HIP_joint\n";
    let err = read_all(text, &request()).unwrap_err();
    assert_eq!(
        err.to_string(),
        "walk.csv:1: missing columns \"qd:R_KN_joint\", \"qdd:R_KN_joint\""
    );
    assert_eq!(err.line(), Some(1));
    match err {
        Error::MissingColumns { columns, .. } => {
            assert_eq!(columns, ["qd:R_KN_joint", "qdd:R_KN_joint"])
        }
        other => panic!("unexpected {other:?}"),
    }
}

#[test]
fn error_duplicate_column() {
    let text = "time,q:R_HIP_joint,q:R_KN_joint,qd:R_HIP_joint,qd:R_KN_joint,q:R_KN_joint\n";
    assert_eq!(
        err_message(text, &request()),
        "walk.csv:1: duplicate column \"q:R_KN_joint\" (fields 3 and 6)"
    );
    // Also among columns nobody asked for, and for `time`.
    let text = format!("{HEADER},x,time\n");
    assert_eq!(
        err_message(&text, &request()),
        "walk.csv:1: duplicate column \"time\" (fields 1 and 9)"
    );
}

#[test]
fn error_non_utf8_field() {
    let mut bytes = format!("{HEADER}\n0,1,2,3,4,5,6\n0,1,2,").into_bytes();
    bytes.extend_from_slice(b"\xff\xfe3");
    bytes.extend_from_slice(b",4,5,6\n");
    let err = TrajectoryReader::from_reader(Cursor::new(bytes), "walk.csv", &request())
        .and_then(|mut r| {
            let mut c = r.new_chunk(4);
            r.read_chunk(4, &mut c)
        })
        .unwrap_err();
    assert_eq!(
        err.to_string(),
        "walk.csv:3: column \"qd:R_HIP_joint\": not valid UTF-8: \"\u{fffd}\u{fffd}3\""
    );

    let bytes = b"root,q:R_HIP_joint,q:R_KN_joint\n\xc3base,1,2\n".to_vec();
    let err =
        TrajectoryReader::from_reader(Cursor::new(bytes), "walk.csv", &Request::new(&JOINTS, &[Q]))
            .and_then(|mut r| {
                let mut c = r.new_chunk(4);
                r.read_chunk(4, &mut c)
            })
            .unwrap_err();
    assert_eq!(
        err.to_string(),
        "walk.csv:2: column \"root\": not valid UTF-8: \"\u{fffd}base\""
    );

    let bytes = b"time,q:R_\xe9\n".to_vec();
    let err = read_trajectory_from(Cursor::new(bytes), "walk.csv").unwrap_err();
    assert_eq!(
        err.to_string(),
        "walk.csv:1: header field 2: not valid UTF-8: \"q:R_\u{fffd}\""
    );
}

#[test]
fn error_lines_are_physical_lines() {
    // Blank lines and a quoted field spanning two lines before the bad row.
    let text = "root,q:R_HIP_joint,q:R_KN_joint\n\nbase,1,2\n\n\n\"two\nlines\",3,4\nbase,5,x\n";
    let err = read_all(text, &Request::new(&JOINTS, &[Q])).unwrap_err();
    assert_eq!(
        err.to_string(),
        "walk.csv:8: column \"q:R_KN_joint\": not a number: \"x\""
    );
    let chunk_text =
        "root,q:R_HIP_joint,q:R_KN_joint\n\nbase,1,2\n\n\n\"two\nlines\",3,4\nbase,5,6";
    let chunk = read_all(chunk_text, &Request::new(&JOINTS, &[Q])).unwrap();
    assert_eq!(chunk.lines(), &[3, 6, 8]);
}

#[test]
fn error_from_a_missing_file_names_it() {
    let err = read_trajectory("/nonexistent/rigidtree/walk.csv").unwrap_err();
    let message = err.to_string();
    assert!(
        message.starts_with("/nonexistent/rigidtree/walk.csv: cannot open: "),
        "{message}"
    );
    assert!(!message.contains('\n'));
}

#[test]
fn errors_are_one_line() {
    let text = format!("{HEADER}\n0,1,\"a\nb\",3,4,5,6\n");
    let message = err_message(&text, &request());
    assert_eq!(
        message,
        "walk.csv:2: column \"q:R_KN_joint\": not a number: \"a\\nb\""
    );
    assert!(!message.contains('\n'));
}

#[test]
fn strict_mode_rejects_unknown_columns() {
    let text = format!("{HEADER},comment,q:R_KNEE\n0,1,2,3,4,5,6,hi,7\n");
    let lenient = read_all(&text, &request()).unwrap();
    assert_eq!(lenient.rows(), 1);
    assert_eq!(lenient.values(0), &[1.0, 2.0]);
    assert_eq!(
        err_message(&text, &request().strict(true)),
        "walk.csv:1: unknown columns \"comment\", \"q:R_KNEE\" (strict mode)"
    );
    // time and root are always known.
    let text = "time,root,q:R_HIP_joint,q:R_KN_joint\n0,base,1,2\n";
    let req = Request::new(&JOINTS, &[Q]).strict(true);
    assert!(req.is_strict());
    assert_eq!(read_all(text, &req).unwrap().rows(), 1);
}

#[test]
fn writer_refuses_non_finite_values_and_bad_shapes() {
    let layout = OutputLayout::new(&JOINTS, &[TAU]).with_time(true);
    let mut writer = TrajectoryWriter::new(Vec::new(), "out.csv", layout.clone()).unwrap();
    writer.write_row(Some(0.0), None, &[&[1.0, 2.0]]).unwrap();
    let err = writer
        .write_row(Some(0.1), None, &[&[1.0, f64::NAN]])
        .unwrap_err();
    assert_eq!(
        err.to_string(),
        "out.csv:3: column \"tau:R_KN_joint\": cannot write non-finite value NaN"
    );
    let mut writer = TrajectoryWriter::new(Vec::new(), "-", layout.clone()).unwrap();
    let err = writer
        .write_row(Some(f64::INFINITY), None, &[&[1.0, 2.0]])
        .unwrap_err();
    assert_eq!(
        err.to_string(),
        "<stdout>:2: column \"time\": cannot write non-finite value inf"
    );
    let mut writer = TrajectoryWriter::new(Vec::new(), "out.csv", layout).unwrap();
    let err = writer.write_row(None, None, &[&[1.0, 2.0]]).unwrap_err();
    assert_eq!(
        err.to_string(),
        "out.csv: no time values for the time column"
    );
    let err = writer
        .write_rows(2, Some(&[0.0, 1.0]), None, &[&[1.0, 2.0, 3.0]])
        .unwrap_err();
    assert_eq!(
        err.to_string(),
        "out.csv: value buffer 0 has 3 values, expected 2 rows × 2 = 4"
    );
}

// ---------------------------------------------------------------------------------------------
// Streaming
// ---------------------------------------------------------------------------------------------

/// A synthetic trajectory file: time, then q, qd, qdd per joint, columns shuffled.
/// `decimals`: round q, qd, qdd to that many decimals (as `%.6f`-style exports do); `None`
/// keeps full precision (17 significant digits, the worst case for parsing).
fn synthetic_file(path: &Path, joints: &[String], rows: usize, seed: u64, decimals: Option<i32>) {
    let mut rng = Rng::new(seed);
    let mut names: Vec<String> = vec![TIME.to_owned()];
    for q in [Q, QD, QDD] {
        names.extend(joints.iter().map(|j| format!("{q}:{j}")));
    }
    // A deterministic shuffle, to exercise the by-name lookup.
    for i in (1..names.len()).rev() {
        let j = (rng.next_u64() % (i as u64 + 1)) as usize;
        names.swap(i, j);
    }
    let out = AtomicOutput::create(path).unwrap();
    let mut writer =
        TrajectoryWriter::new(out, "synthetic", OutputLayout::from_columns(&names)).unwrap();
    let mut row = vec![0.0; names.len()];
    for r in 0..rows {
        for (k, name) in names.iter().enumerate() {
            row[k] = if name == TIME {
                r as f64 * 1e-3
            } else if name.starts_with("q:") {
                rng.range(-std::f64::consts::PI, std::f64::consts::PI)
            } else if name.starts_with("qd:") {
                rng.range(-10.0, 10.0)
            } else {
                rng.range(-100.0, 100.0)
            };
            if let (Some(d), false) = (decimals, name == TIME) {
                let scale = 10f64.powi(d);
                row[k] = (row[k] * scale).round() / scale;
            }
        }
        writer.write_row(None, None, &[&row]).unwrap();
    }
    writer.finish().unwrap().commit().unwrap();
}

fn joint_names(n: usize) -> Vec<String> {
    (0..n).map(|i| format!("joint_{i:02}")).collect()
}

#[test]
fn chunked_reading_equals_reading_whole() {
    let dir = temp_dir("chunks");
    let path = dir.join("long.csv");
    let joints = joint_names(5);
    synthetic_file(&path, &joints, 10_000, 4, None);
    let req = Request::new(&joints, &[Q, QD, QDD]);

    let mut whole = TrajectoryReader::open(&path, &req).unwrap();
    let mut all = whole.new_chunk(10_000);
    assert_eq!(whole.read_chunk(usize::MAX, &mut all).unwrap(), 10_000);
    let mut rest = whole.new_chunk(1);
    assert_eq!(whole.read_chunk(usize::MAX, &mut rest).unwrap(), 0);

    let mut reader = TrajectoryReader::open(&path, &req).unwrap();
    let mut chunk = reader.new_chunk(333);
    let mut time = Vec::new();
    let mut values = vec![Vec::new(); 3];
    let mut lines = Vec::new();
    let mut sizes = Vec::new();
    loop {
        let n = reader.read_chunk(333, &mut chunk).unwrap();
        if n == 0 {
            break;
        }
        sizes.push(n);
        assert_eq!(chunk.rows(), n);
        assert_eq!(chunk.values(0).len(), n * joints.len());
        time.extend_from_slice(chunk.time().unwrap());
        for (k, v) in values.iter_mut().enumerate() {
            v.extend_from_slice(chunk.values(k));
        }
        lines.extend_from_slice(chunk.lines());
    }
    assert_eq!(sizes.len(), 31);
    assert!(sizes[..30].iter().all(|&n| n == 333));
    assert_eq!(sizes[30], 10_000 - 30 * 333);
    assert_eq!(bits(&time), bits(all.time().unwrap()));
    for (k, v) in values.iter().enumerate() {
        assert_eq!(bits(v), bits(all.values(k)), "quantity {k}");
    }
    assert_eq!(lines, all.lines());
    assert_eq!(lines[0], 2);
    assert_eq!(lines[9_999], 10_001);
    assert_eq!(time[1234], 1234.0 * 1e-3);

    // The in-memory reader sees the same numbers under their names.
    let t = read_trajectory(&path).unwrap();
    assert_eq!(t.rows(), 10_000);
    let k = t.column_index("qd:joint_03").unwrap();
    let column: Vec<f64> = (0..10_000).map(|r| t.row(r)[k]).collect();
    let expected: Vec<f64> = (0..10_000).map(|r| all.row(1, r)[3]).collect();
    assert_eq!(bits(&column), bits(&expected));
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn raw_chunks_parsed_on_other_threads_equal_read_chunk() {
    let dir = temp_dir("raw");
    let path = dir.join("long.csv");
    let joints = joint_names(4);
    synthetic_file(&path, &joints, 3_000, 8, None);
    let req = Request::new(&joints, &[QDD, Q]);
    let mut whole = TrajectoryReader::open(&path, &req).unwrap();
    let mut all = whole.new_chunk(0);
    assert_eq!(whole.read_chunk(usize::MAX, &mut all).unwrap(), 3_000);

    let mut reader = TrajectoryReader::open(&path, &req).unwrap();
    let layout = reader.layout().clone();
    let mut raws = Vec::new();
    loop {
        let mut raw = RawChunk::default();
        if reader.read_raw_chunk(250, &mut raw).unwrap() == 0 {
            assert!(raw.is_empty());
            break;
        }
        raws.push(raw);
    }
    assert_eq!(raws.len(), 12);
    // Parse on worker threads, then put back in order.
    let chunks: Vec<Chunk> = std::thread::scope(|scope| {
        let handles: Vec<_> = raws
            .iter()
            .map(|raw| {
                let layout = &layout;
                scope.spawn(move || {
                    let mut chunk = Chunk::new(layout, raw.rows());
                    assert_eq!(raw.parse(layout, &mut chunk).unwrap(), raw.rows());
                    chunk
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    let mut time = Vec::new();
    let mut qdd = Vec::new();
    let mut q = Vec::new();
    let mut lines = Vec::new();
    for chunk in &chunks {
        time.extend_from_slice(chunk.time().unwrap());
        qdd.extend_from_slice(chunk.values(0));
        q.extend_from_slice(chunk.values(1));
        lines.extend_from_slice(chunk.lines());
    }
    assert_eq!(bits(&time), bits(all.time().unwrap()));
    assert_eq!(bits(&qdd), bits(all.values(0)));
    assert_eq!(bits(&q), bits(all.values(1)));
    assert_eq!(lines, all.lines());
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn raw_chunks_report_the_same_errors() {
    let text = format!("{HEADER}\n0,1,2,3,4,5,6\n\n0.1,1,\"x\"\"y\",3,4,5,6\n");
    let mut reader = open(&text, &request()).unwrap();
    let mut raw = RawChunk::default();
    assert_eq!(reader.read_raw_chunk(10, &mut raw).unwrap(), 2);
    let mut chunk = reader.new_chunk(2);
    let err = raw.parse(reader.layout(), &mut chunk).unwrap_err();
    assert_eq!(
        err.to_string(),
        "walk.csv:4: column \"q:R_KN_joint\": not a number: \"x\\\"y\""
    );
    assert_eq!(chunk.rows(), 1);
    assert_eq!(err_message(&text, &request()), err.to_string());

    let text = format!("{HEADER}\n0,1,2,3,4,5\n");
    let mut reader = open(&text, &request()).unwrap();
    reader.read_raw_chunk(10, &mut raw).unwrap();
    let err = raw.parse(reader.layout(), &mut chunk).unwrap_err();
    assert_eq!(err.to_string(), "walk.csv:2: expected 7 fields, found 6");
}

#[test]
fn quoted_fields_follow_rfc_4180() {
    let text = "\
\"time\",\"q:R_HIP_joint\",q:R_KN_joint,\"root\"
\"0.5\",\"1\",2,\"a \"\"quoted\"\", name\"
1,3,\"4\",\"line
break\"
2,5,6,\"\"
";
    let req = Request::new(&JOINTS, &[Q]);
    let chunk = read_all(text, &req).unwrap();
    assert_eq!(chunk.time().unwrap(), &[0.5, 1.0, 2.0]);
    assert_eq!(chunk.values(0), &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
    assert_eq!(chunk.root(0), Some("a \"quoted\", name"));
    assert_eq!(chunk.root(1), Some("line\nbreak"));
    assert_eq!(chunk.root(2), Some(""));
    assert_eq!(chunk.lines(), &[2, 3, 5]);
    // The writer quotes what needs quoting, and the reader gets it back.
    let layout = OutputLayout::new(&JOINTS, &[Q]).with_root(true);
    let mut writer = TrajectoryWriter::new(Vec::new(), "out.csv", layout).unwrap();
    writer.write_chunk(&chunk, &[chunk.values(0)]).unwrap();
    let out = String::from_utf8(writer.finish().unwrap()).unwrap();
    assert_eq!(
        out,
        "root,q:R_HIP_joint,q:R_KN_joint\n\
         \"a \"\"quoted\"\", name\",1.0,2.0\n\
         \"line\nbreak\",3.0,4.0\n\
         \"\",5.0,6.0\n"
    );
    let back = read_all(&out, &req).unwrap();
    assert_eq!(back.root(0), chunk.root(0));
    assert_eq!(back.root(1), chunk.root(1));
    assert_eq!(back.lines(), &[2, 3, 5]);
    // An unterminated quote is reported at the row where it starts.
    let text = "time,q:R_HIP_joint,q:R_KN_joint\n0,1,2\n1,\"3,4\n2,5,6\n";
    assert_eq!(
        err_message(text, &req),
        "walk.csv:3: unterminated quoted field"
    );
}

/// A reader that hands out at most `step` bytes per call, to exercise rows split across reads.
struct Trickle<'a> {
    data: &'a [u8],
    step: usize,
}

impl std::io::Read for Trickle<'_> {
    fn read(&mut self, buf: &mut [u8]) -> std::io::Result<usize> {
        let n = self.step.min(buf.len()).min(self.data.len());
        buf[..n].copy_from_slice(&self.data[..n]);
        self.data = &self.data[n..];
        Ok(n)
    }
}

#[test]
fn rows_split_across_reads_and_rows_longer_than_the_buffer() {
    let req = Request::new(&JOINTS, &[Q]);
    let text = "\u{feff}time,root,q:R_HIP_joint,q:R_KN_joint\r\n\
                0,\"a,\"\"b\"\"\",1,2\r\n\
                \r\n\
                1,\"multi\nline\",3,4\n\
                2,plain,5,\"6\"";
    let expected = read_all(text, &req).unwrap();
    assert_eq!(expected.values(0), &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
    assert_eq!(expected.lines(), &[2, 4, 6]);
    for step in [1, 2, 3, 5, 7, 64] {
        let input = Trickle {
            data: text.as_bytes(),
            step,
        };
        let mut reader = TrajectoryReader::from_reader(input, "walk.csv", &req).unwrap();
        let mut chunk = reader.new_chunk(4);
        assert_eq!(reader.read_chunk(10, &mut chunk).unwrap(), 3, "step {step}");
        assert_eq!(chunk.values(0), expected.values(0), "step {step}");
        assert_eq!(chunk.time(), expected.time(), "step {step}");
        assert_eq!(chunk.lines(), expected.lines(), "step {step}");
        for r in 0..3 {
            assert_eq!(chunk.root(r), expected.root(r), "step {step}");
        }
    }
    // A row of 1 MB (a long root name): the buffer grows.
    let long = "x".repeat(1 << 20);
    let text = format!("root,q:R_HIP_joint,q:R_KN_joint\n{long},1,2\nshort,3,4\n");
    for step in [4096, 1 << 16, 1 << 22] {
        let input = Trickle {
            data: text.as_bytes(),
            step,
        };
        let mut reader = TrajectoryReader::from_reader(input, "long.csv", &req).unwrap();
        let mut chunk = reader.new_chunk(4);
        assert_eq!(reader.read_chunk(10, &mut chunk).unwrap(), 2);
        assert_eq!(chunk.root(0).unwrap().len(), 1 << 20);
        assert_eq!(chunk.root(1), Some("short"));
        assert_eq!(chunk.values(0), &[1.0, 2.0, 3.0, 4.0]);
        assert_eq!(chunk.lines(), &[2, 3]);
    }
}

// ---------------------------------------------------------------------------------------------
// Atomic output
// ---------------------------------------------------------------------------------------------

#[test]
fn atomic_output_leaves_no_file_when_dropped() {
    let dir = temp_dir("atomic-drop");
    let target = dir.join("out.csv");
    {
        let mut out = AtomicOutput::create(&target).unwrap();
        let temp = out.temp_path().unwrap().to_path_buf();
        assert_eq!(temp.parent(), Some(dir.as_path()));
        assert_eq!(
            temp.file_name().unwrap().to_string_lossy(),
            format!(".out.csv.tmp-{}", std::process::id())
        );
        std::io::Write::write_all(&mut out, b"partial").unwrap();
        assert!(temp.exists());
        assert!(!target.exists());
    }
    assert!(dir_entries(&dir).is_empty(), "{:?}", dir_entries(&dir));
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn atomic_output_keeps_an_existing_file_untouched_unless_committed() {
    let dir = temp_dir("atomic-keep");
    let target = dir.join("out.csv");
    fs::write(&target, "old contents\n").unwrap();
    {
        let mut out = AtomicOutput::create(&target).unwrap();
        std::io::Write::write_all(&mut out, b"new contents\n").unwrap();
        assert_eq!(fs::read_to_string(&target).unwrap(), "old contents\n");
    }
    assert_eq!(fs::read_to_string(&target).unwrap(), "old contents\n");
    assert_eq!(dir_entries(&dir), vec!["out.csv"]);

    // A failing write (non-finite value) leaves the old file as it was and no temp file.
    let bad = Trajectory {
        time: None,
        root: None,
        contacts: None,
        columns: vec!["tau:a".to_owned()],
        data: vec![1.0, f64::NAN],
    };
    let err = write_trajectory(&target, &bad).unwrap_err();
    assert_eq!(
        err.to_string(),
        format!(
            "{}:3: column \"tau:a\": cannot write non-finite value NaN",
            target.display()
        )
    );
    assert_eq!(fs::read_to_string(&target).unwrap(), "old contents\n");
    assert_eq!(dir_entries(&dir), vec!["out.csv"]);

    // Commit replaces it.
    let mut out = AtomicOutput::create(&target).unwrap();
    std::io::Write::write_all(&mut out, b"new contents\n").unwrap();
    out.commit().unwrap();
    assert_eq!(fs::read_to_string(&target).unwrap(), "new contents\n");
    assert_eq!(dir_entries(&dir), vec!["out.csv"]);
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn atomic_output_errors_name_the_file() {
    let err = AtomicOutput::create("/nonexistent/rigidtree/out.csv").unwrap_err();
    assert_eq!(
        err.to_string(),
        "/nonexistent/rigidtree/out.csv: directory /nonexistent/rigidtree does not exist"
    );
    assert_eq!(err.io_kind(), Some(std::io::ErrorKind::NotFound));
    let dir = temp_dir("atomic-dir");
    let err = AtomicOutput::create(&dir).unwrap_err();
    assert_eq!(
        err.to_string(),
        format!("{}: is a directory", dir.display())
    );
    fs::remove_dir_all(&dir).unwrap();
    let out = AtomicOutput::create("-").unwrap();
    assert_eq!(out.name(), "<stdout>");
    assert_eq!(out.temp_path(), None);
}

// ---------------------------------------------------------------------------------------------
// Output targets that are not regular files
// ---------------------------------------------------------------------------------------------

fn write_and_commit(path: &Path, bytes: &[u8]) -> Result<()> {
    let mut out = AtomicOutput::create(path)?;
    std::io::Write::write_all(&mut out, bytes).unwrap();
    out.commit()
}

#[test]
fn atomic_output_follows_a_symlink_and_keeps_it() {
    use std::os::unix::fs::PermissionsExt;
    let dir = temp_dir("atomic-symlink");
    let target = dir.join("target.csv");
    fs::write(&target, "old\n").unwrap();
    fs::set_permissions(&target, fs::Permissions::from_mode(0o600)).unwrap();
    // A chain of two links, one relative and one absolute.
    std::os::unix::fs::symlink(&target, dir.join("abs.csv")).unwrap();
    std::os::unix::fs::symlink("abs.csv", dir.join("link.csv")).unwrap();
    let out = AtomicOutput::create(dir.join("link.csv")).unwrap();
    assert!(out.is_atomic());
    assert_eq!(
        out.temp_path().unwrap().parent().unwrap(),
        target.parent().unwrap()
    );
    drop(out);
    write_and_commit(&dir.join("link.csv"), b"new\n").unwrap();
    assert!(fs::symlink_metadata(dir.join("link.csv"))
        .unwrap()
        .file_type()
        .is_symlink());
    assert_eq!(
        fs::read_link(dir.join("link.csv")).unwrap(),
        Path::new("abs.csv")
    );
    assert_eq!(fs::read_to_string(&target).unwrap(), "new\n");
    let mode = fs::metadata(&target).unwrap().permissions().mode();
    assert_eq!(mode & 0o777, 0o600);
    assert_eq!(dir_entries(&dir), vec!["abs.csv", "link.csv", "target.csv"]);
    // A dangling link makes its target.
    std::os::unix::fs::symlink("new.csv", dir.join("dangling.csv")).unwrap();
    write_and_commit(&dir.join("dangling.csv"), b"made\n").unwrap();
    assert_eq!(fs::read_to_string(dir.join("new.csv")).unwrap(), "made\n");
    assert!(fs::symlink_metadata(dir.join("dangling.csv"))
        .unwrap()
        .file_type()
        .is_symlink());
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn atomic_output_writes_devices_and_descriptors_in_place() {
    let out = AtomicOutput::create("/dev/null").unwrap();
    assert!(!out.is_atomic());
    assert_eq!(out.temp_path(), None);
    write_and_commit(Path::new("/dev/null"), b"nothing\n").unwrap();
    assert!(fs::metadata("/dev/null")
        .unwrap()
        .file_type()
        .is_char_device());
    // A descriptor path is never replaced, whatever it points to.
    let dir = temp_dir("atomic-fd");
    let file = fs::File::create(dir.join("fd-target.csv")).unwrap();
    use std::os::fd::AsRawFd;
    let fd_path = PathBuf::from(format!("/dev/fd/{}", file.as_raw_fd()));
    let out = AtomicOutput::create(&fd_path).unwrap();
    assert!(!out.is_atomic());
    drop(out);
    write_and_commit(&fd_path, b"through the descriptor\n").unwrap();
    drop(file);
    assert_eq!(
        fs::read_to_string(dir.join("fd-target.csv")).unwrap(),
        "through the descriptor\n"
    );
    assert_eq!(dir_entries(&dir), vec!["fd-target.csv"]);
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn atomic_output_refuses_read_only_files_and_changes_nothing() {
    use std::os::unix::fs::PermissionsExt;
    let dir = temp_dir("atomic-read-only");
    let path = dir.join("ro.csv");
    fs::write(&path, "old\n").unwrap();
    fs::set_permissions(&path, fs::Permissions::from_mode(0o444)).unwrap();
    let err = AtomicOutput::create(&path).unwrap_err();
    assert_eq!(
        err.to_string(),
        format!("{}: is read-only: not replaced", path.display())
    );
    assert_eq!(err.io_kind(), Some(std::io::ErrorKind::PermissionDenied));
    assert_eq!(fs::read_to_string(&path).unwrap(), "old\n");
    assert_eq!(dir_entries(&dir), vec!["ro.csv"]);
    let err = AtomicOutput::create(dir.join("ro.csv/x.csv")).unwrap_err();
    assert!(
        err.to_string().ends_with("ro.csv is not a directory"),
        "{err}"
    );
    fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_header_that_matches_nothing_says_why() {
    let req = Request::new(&["panda_joint1", "panda_joint2"], &[Q]);
    // Another separator: one field holding every name.
    let err = err_message("time;q:panda_joint1;q:panda_joint2\n0;1;2\n", &req);
    assert_eq!(
        err,
        "walk.csv:1: missing columns \"q:panda_joint1\", \"q:panda_joint2\"; header has 1 field: \
         is the file `;`-separated?"
    );
    let err = err_message("time\tq:panda_joint1\tq:panda_joint2\n", &req);
    assert!(
        err.ends_with("header has 1 field: is the file tab-separated?"),
        "{err}"
    );
    // Names spelled nearly right, each matched with its closest missing column.
    let err = err_message(
        "time,q_panda_joint1,Q:PANDA_JOINT2,comment\n0,1,2,x\n",
        &req,
    );
    assert_eq!(
        err,
        "walk.csv:1: missing columns \"q:panda_joint1\", \"q:panda_joint2\"; `q_panda_joint1` \
         ignored: did you mean `q:panda_joint1`?; `Q:PANDA_JOINT2` ignored: did you mean \
         `q:panda_joint2`?"
    );
    // Nothing close: only the list.
    let err = err_message("time,q:elbow,q:wrist\n0,1,2\n", &req);
    assert_eq!(
        err,
        "walk.csv:1: missing columns \"q:panda_joint1\", \"q:panda_joint2\""
    );
}
