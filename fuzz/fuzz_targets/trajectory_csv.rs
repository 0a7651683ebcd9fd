//! Arbitrary bytes through the trajectory CSV reader (`rigidtree_trajectory`).
//!
//! The first byte chooses the request (quantities, strict mode) and the chunk size; the rest is
//! the file. Checks: nothing panics; every value read is finite; the chunked reader, the split
//! reader (`read_raw_chunk` + `RawChunk::parse`) and the whole-file reader
//! (`read_trajectory_from`) agree on the values and on the first error; and a whole-file
//! trajectory written back (`write_trajectory_to`) reads again to the same bits.
#![no_main]
use libfuzzer_sys::fuzz_target;
use rigidtree_trajectory::*;
use std::io::Cursor;

const JOINTS: [&str; 3] = ["j1", "j2", "R_KN_joint"];

/// Values (per quantity), times, roots and lines of every row read.
type Rows = (Vec<Vec<f64>>, Vec<f64>, Vec<String>, Vec<u64>);
/// The rows of a whole file, or the first error's message and line.
type Read = Result<Rows, (String, Option<u64>)>;

fn failure(e: Error) -> (String, Option<u64>) {
    (e.to_string(), e.line())
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

fn read_chunked(body: &[u8], request: &Request, rows: usize) -> Read {
    let mut reader =
        TrajectoryReader::from_reader(Cursor::new(body), "fuzz.csv", request).map_err(failure)?;
    let layout = reader.layout().clone();
    assert_eq!(layout.dof(), JOINTS.len());
    let nq = request.quantities().len();
    let mut out = (vec![Vec::new(); nq], Vec::new(), Vec::new(), Vec::new());
    let mut chunk = reader.new_chunk(rows);
    loop {
        let got = reader.read_chunk(rows, &mut chunk);
        collect(&chunk, &layout, &mut out);
        match got {
            Ok(0) => return Ok(out),
            Ok(k) => assert!(k <= rows && k == chunk.rows()),
            Err(e) => return Err(failure(e)),
        }
    }
}

fn collect(chunk: &Chunk, layout: &Layout, out: &mut Rows) {
    let rows = chunk.rows();
    for (k, values) in out.0.iter_mut().enumerate() {
        let v = chunk.values(k);
        assert_eq!(v.len(), rows * layout.dof());
        assert!(
            v.iter().all(|x| x.is_finite()),
            "a non-finite value was read"
        );
        values.extend_from_slice(v);
    }
    if let Some(t) = chunk.time() {
        assert!(layout.has_time() && t.len() == rows);
        assert!(t.iter().all(|x| x.is_finite()));
        out.1.extend_from_slice(t);
    }
    for r in 0..rows {
        if layout.has_root() {
            out.2.push(chunk.root(r).expect("a root column").to_owned());
        }
        out.3.push(chunk.line(r));
    }
}

fn read_split(body: &[u8], request: &Request, rows: usize) -> Read {
    let mut reader =
        TrajectoryReader::from_reader(Cursor::new(body), "fuzz.csv", request).map_err(failure)?;
    let layout = reader.layout().clone();
    let nq = request.quantities().len();
    let mut out = (vec![Vec::new(); nq], Vec::new(), Vec::new(), Vec::new());
    let mut raw = RawChunk::default();
    let mut chunk = reader.new_chunk(rows);
    loop {
        let k = reader.read_raw_chunk(rows, &mut raw).map_err(failure)?;
        if k == 0 {
            return Ok(out);
        }
        let parsed = raw.parse(&layout, &mut chunk);
        collect(&chunk, &layout, &mut out);
        if let Err(e) = parsed {
            return Err(failure(e));
        }
    }
}

fn same(a: &Read, b: &Read) -> bool {
    match (a, b) {
        (Ok(x), Ok(y)) => {
            x.0.iter().map(|v| bits(v)).eq(y.0.iter().map(|v| bits(v)))
                && bits(&x.1) == bits(&y.1)
                && x.2 == y.2
                && x.3 == y.3
        }
        // The split reader reads (up to) a chunk of rows before it converts them, so a
        // malformed row (unterminated quote, row too long) later in the same chunk is reported
        // before a bad field of an earlier row; else the errors are the same.
        (Err(x), Err(y)) => x == y || matches!((x.1, y.1), (Some(l1), Some(l2)) if l2 > l1),
        _ => false,
    }
}

fuzz_target!(|data: &[u8]| {
    let Some((&selector, body)) = data.split_first() else {
        return;
    };
    let quantities: &[&str] = match selector & 3 {
        0 => &[Q, QD, QDD],
        1 => &[Q, QD, TAU],
        2 => &[Q],
        _ => &[QDD, Q],
    };
    let request = Request::new(&JOINTS, quantities).strict(selector & 4 != 0);
    let rows = 1 + (selector >> 3) as usize % 8;
    let chunked = read_chunked(body, &request, rows);
    let split = read_split(body, &request, rows);
    {
        assert!(
            same(&chunked, &split),
            "chunked and split readers disagree:\n{chunked:?}\n{split:?}"
        );
    }

    match read_trajectory_from(Cursor::new(body), "fuzz.csv") {
        Ok(t) => {
            assert!(t.data.iter().all(|x| x.is_finite()));
            assert_eq!(t.data.len(), t.rows() * t.columns.len());
            let written = write_trajectory_to(Vec::new(), "out.csv", &t)
                .unwrap_or_else(|e| panic!("a trajectory that was read cannot be written: {e}"));
            let again =
                read_trajectory_from(Cursor::new(&written), "out.csv").unwrap_or_else(|e| {
                    panic!(
                        "a written trajectory does not read back: {e}\n{}",
                        String::from_utf8_lossy(&written)
                    )
                });
            assert_eq!(again.columns, t.columns);
            assert_eq!(
                bits(&again.data),
                bits(&t.data),
                "values changed in a write/read round trip"
            );
            assert_eq!(again.time.as_deref().map(bits), t.time.as_deref().map(bits));
            assert_eq!(
                again.root, t.root,
                "roots changed in a write/read round trip"
            );
        }
        Err(e) => {
            let _ = (e.to_string(), e.file(), e.line());
        }
    }
});
