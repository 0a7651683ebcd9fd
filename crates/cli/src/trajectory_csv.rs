//! The trajectory CSV contract: how `rigidtree` reads joint trajectories and writes results.
//!
//! # Format
//!
//! A trajectory file is comma-separated text (RFC 4180 quoting), UTF-8, one sample per row.
//!
//! * **A header row is required.** An empty file is an error; a file with only a header row is
//!   a trajectory of zero rows. Lines end with LF or CRLF; empty lines (and lines of only white
//!   space) are skipped; a UTF-8 byte-order mark is ignored; white space around names and values
//!   is ignored.
//! * **Inputs are found by name**, in any column order. Per-joint columns are named
//!   `<quantity>:<joint>`:
//!   * `q:<joint>` joint position, `qd:<joint>` joint velocity,
//!   * `qdd:<joint>` joint acceleration (inverse dynamics, validation),
//!   * `tau:<joint>` joint force/torque (forward dynamics).
//!
//!   The caller says which joints (model order) and which quantities it needs ([`Request`]).
//!   Every requested column must be present: missing columns are an error naming all of them.
//!   Columns nobody asked for are ignored, unless the request is *strict*, which makes them an
//!   error. Two columns with the same name are an error.
//! * **`time`** (optional) is a number per row; it is passed through to the output.
//! * **`root`** (optional) is a string per row naming the link or frame the tree is fixed at
//!   for that row; it is handed to the caller per row (an empty field is passed as `""`, the
//!   caller decides what that means) and may be passed through to the output.
//! * **Numbers** are anything Rust's `f64` parser accepts (`1`, `-0.5`, `1e-3`, `.5`, ...), and
//!   must be finite: `nan`, `inf` and `-inf` (or a literal that overflows to infinity) are
//!   errors.
//! * **Every row has exactly as many fields as the header.**
//!
//! Output files have `time` first (if the input had it), then `root` (if passed through), then
//! the result columns in model joint order (`tau:<joint>` or `qdd:<joint>`). Every number is
//! printed in the shortest form that parses back to the same `f64` bits (`0.1`, `-0.0`,
//! `1e300`, `5e-324`), so a write followed by a read is lossless. Non-finite results are
//! refused, as the reader would refuse them.
//!
//! # Errors
//!
//! Every error is one line naming the file (the display name given by the caller; `-` is shown
//! as `<stdin>` or `<stdout>`), the 1-based physical line of the row (the first line of a row
//! that spans several lines) and the column, for example:
//!
//! ```text
//! walk.csv: empty file: a header row is required
//! walk.csv:1: missing columns "qd:R_KN_joint", "qdd:R_KN_joint"
//! walk.csv:1: duplicate column "q:R_KN_joint" (fields 3 and 17)
//! walk.csv:1: unknown columns "q:R_KNEE" (strict mode)
//! walk.csv:12: expected 70 fields, found 69
//! walk.csv:1043: column "q:R_KN_joint": not a number: "abc"
//! walk.csv:1044: column "q:R_KN_joint": not finite: "nan"
//! walk.csv:1045: column "root": not valid UTF-8: "�base"
//! walk.csv:1046: unterminated quoted field
//! ```
//!
//! # Streaming
//!
//! [`TrajectoryReader`] reads a file chunk by chunk into a reusable [`Chunk`] of flat row-major
//! buffers (one `[rows × dof]` buffer per requested quantity, in model joint order), so memory
//! does not grow with the length of the file. [`TrajectoryWriter`] writes rows from the same
//! kind of flat buffers. [`AtomicOutput`] writes to a temporary file beside the target and
//! renames it into place only on [`AtomicOutput::commit`], so a failed run leaves no output and
//! never clobbers an existing file.
//!
//! Converting numbers is most of the cost of reading. To spread it over threads, split reading
//! in two: [`TrajectoryReader::read_raw_chunk`] (sequential, cheap) splits rows into fields in
//! a [`RawChunk`] of owned bytes, and [`RawChunk::parse`] (on any thread) converts it into a
//! [`Chunk`], with the same checks and error messages as [`TrajectoryReader::read_chunk`].
//!
//! ```no_run
//! use rigidtree_cli::trajectory_csv::*;
//! # fn main() -> Result<()> {
//! let joints = ["R_HIP_joint", "R_KN_joint"];
//! let request = Request::new(&joints, &[Q, QD, QDD]);
//! let mut reader = TrajectoryReader::open("walk.csv", &request)?;
//! let layout = OutputLayout::new(&joints, &[TAU]).with_time(reader.layout().has_time());
//! let out = AtomicOutput::create("walk.tau.csv")?;
//! let mut writer = TrajectoryWriter::new(out, "walk.tau.csv", layout)?;
//! let mut chunk = reader.new_chunk(4096);
//! let mut tau = Vec::new();
//! while reader.read_chunk(4096, &mut chunk)? > 0 {
//!     tau.clear();
//!     tau.extend_from_slice(chunk.values(2)); // compute from chunk.values(0..3) here
//!     writer.write_chunk(&chunk, &[&tau])?;
//! }
//! writer.finish()?.commit()?;
//! # Ok(()) }
//! ```
//!
//! For whole files in memory (Python package, generators) see [`read_trajectory`] and
//! [`write_trajectory`].

use std::collections::HashMap;
use std::fs::{self, File, OpenOptions};
use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};

/// Name of the optional time column.
pub const TIME: &str = "time";
/// Name of the optional per-row root column.
pub const ROOT: &str = "root";
/// Quantity prefix of joint positions.
pub const Q: &str = "q";
/// Quantity prefix of joint velocities.
pub const QD: &str = "qd";
/// Quantity prefix of joint accelerations.
pub const QDD: &str = "qdd";
/// Quantity prefix of joint forces/torques.
pub const TAU: &str = "tau";

/// Longest excerpt of an offending field quoted in an error message, in characters.
const EXCERPT_CHARS: usize = 64;
/// Size of the write buffer, in bytes.
const IO_BUFFER: usize = 64 * 1024;

/// Result type of this module.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Every error of the trajectory CSV contract. Its `Display` is the one-line message shown to
/// the user, starting with the file name (and the line, where there is one).
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The input has no header row.
    #[error("{file}: empty file: a header row is required")]
    EmptyFile { file: String },
    /// Requested columns absent from the header.
    #[error("{file}:{line}: missing columns {}", quote_list(.columns))]
    MissingColumns {
        file: String,
        line: u64,
        columns: Vec<String>,
    },
    /// A column name appears twice in the header (`first`, `second` are 1-based field numbers).
    #[error("{file}:{line}: duplicate column {column:?} (fields {first} and {second})")]
    DuplicateColumn {
        file: String,
        line: u64,
        column: String,
        first: usize,
        second: usize,
    },
    /// Columns nobody asked for, in strict mode.
    #[error("{file}:{line}: unknown columns {} (strict mode)", quote_list(.columns))]
    UnknownColumns {
        file: String,
        line: u64,
        columns: Vec<String>,
    },
    /// A row whose field count differs from the header's.
    #[error("{file}:{line}: expected {expected} fields, found {found}")]
    FieldCount {
        file: String,
        line: u64,
        expected: usize,
        found: usize,
    },
    /// A numeric field that does not parse as a number.
    #[error("{file}:{line}: column {column:?}: not a number: {text:?}")]
    NotANumber {
        file: String,
        line: u64,
        column: String,
        text: String,
    },
    /// A numeric field that parses to NaN or ±infinity.
    #[error("{file}:{line}: column {column:?}: not finite: {text:?}")]
    NotFinite {
        file: String,
        line: u64,
        column: String,
        text: String,
    },
    /// A field that is not valid UTF-8 (`column` is `None` for a header field; `field` is
    /// 1-based; `text` is a lossy excerpt).
    #[error("{file}:{line}: {}: not valid UTF-8: {text:?}", field_label(.column, *.field))]
    NotUtf8 {
        file: String,
        line: u64,
        field: usize,
        column: Option<String>,
        text: String,
    },
    /// A row that cannot be split into fields (an unterminated quoted field).
    #[error("{file}:{line}: {message}")]
    Malformed {
        file: String,
        line: u64,
        message: String,
    },
    /// The writer was given a NaN or infinite value (`line` is the output line).
    #[error("{file}:{line}: column {column:?}: cannot write non-finite value {value}")]
    WriteNotFinite {
        file: String,
        line: u64,
        column: String,
        value: f64,
    },
    /// The caller's data does not fit the layout (wrong lengths, missing time, ...).
    #[error("{file}: {message}")]
    Invalid { file: String, message: String },
    /// Opening, reading, writing or renaming failed.
    #[error("{file}: {action}: {source}")]
    Io {
        file: String,
        action: &'static str,
        #[source]
        source: io::Error,
    },
}

impl Error {
    /// The display name of the file the error is about.
    pub fn file(&self) -> &str {
        match self {
            Error::EmptyFile { file }
            | Error::MissingColumns { file, .. }
            | Error::DuplicateColumn { file, .. }
            | Error::UnknownColumns { file, .. }
            | Error::FieldCount { file, .. }
            | Error::NotANumber { file, .. }
            | Error::NotFinite { file, .. }
            | Error::NotUtf8 { file, .. }
            | Error::Malformed { file, .. }
            | Error::WriteNotFinite { file, .. }
            | Error::Invalid { file, .. }
            | Error::Io { file, .. } => file,
        }
    }

    /// The 1-based line the error is about, where there is one.
    pub fn line(&self) -> Option<u64> {
        match self {
            Error::MissingColumns { line, .. }
            | Error::DuplicateColumn { line, .. }
            | Error::UnknownColumns { line, .. }
            | Error::FieldCount { line, .. }
            | Error::NotANumber { line, .. }
            | Error::NotFinite { line, .. }
            | Error::NotUtf8 { line, .. }
            | Error::Malformed { line, .. }
            | Error::WriteNotFinite { line, .. } => Some(*line),
            Error::EmptyFile { .. } | Error::Invalid { .. } | Error::Io { .. } => None,
        }
    }

    fn invalid(file: &str, message: impl Into<String>) -> Error {
        Error::Invalid {
            file: file.to_owned(),
            message: message.into(),
        }
    }

    fn io(file: &str, action: &'static str, source: io::Error) -> Error {
        Error::Io {
            file: file.to_owned(),
            action,
            source,
        }
    }
}

fn quote_list(columns: &[String]) -> String {
    let quoted: Vec<String> = columns.iter().map(|c| format!("{c:?}")).collect();
    quoted.join(", ")
}

fn field_label(column: &Option<String>, field: usize) -> String {
    match column {
        Some(c) => format!("column {c:?}"),
        None => format!("header field {field}"),
    }
}

/// A lossy, shortened copy of a field for an error message.
fn excerpt(bytes: &[u8]) -> String {
    let text = String::from_utf8_lossy(bytes);
    let mut chars = text.chars();
    let mut out: String = chars.by_ref().take(EXCERPT_CHARS).collect();
    if chars.next().is_some() {
        out.push('…');
    }
    out
}

/// The name shown for an input path: `-` is `<stdin>`.
pub fn input_display_name(path: &Path) -> String {
    if path == Path::new("-") {
        "<stdin>".to_owned()
    } else {
        path.display().to_string()
    }
}

/// The name shown for an output path: `-` is `<stdout>`.
pub fn output_display_name(path: &Path) -> String {
    if path == Path::new("-") {
        "<stdout>".to_owned()
    } else {
        path.display().to_string()
    }
}

/// The name of a per-joint column: `column_name("q", "R_KN_joint")` is `q:R_KN_joint`.
pub fn column_name(quantity: &str, joint: &str) -> String {
    format!("{quantity}:{joint}")
}

// ---------------------------------------------------------------------------------------------
// Request and layout
// ---------------------------------------------------------------------------------------------

/// What the caller needs from an input file: the model's joints (in model order) and the
/// quantities (`q`, `qd`, `qdd`, `tau`, ...), each of which must be present for every joint.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Request {
    joints: Vec<String>,
    quantities: Vec<String>,
    strict: bool,
}

impl Request {
    /// Request columns `<quantity>:<joint>` for every quantity and joint.
    ///
    /// # Panics
    /// If a joint or a quantity is listed twice (a caller bug).
    pub fn new<J: AsRef<str>, Q: AsRef<str>>(joints: &[J], quantities: &[Q]) -> Request {
        let joints: Vec<String> = joints.iter().map(|j| j.as_ref().to_owned()).collect();
        let quantities: Vec<String> = quantities.iter().map(|q| q.as_ref().to_owned()).collect();
        assert_unique(&joints, "joint");
        assert_unique(&quantities, "quantity");
        Request {
            joints,
            quantities,
            strict: false,
        }
    }

    /// In strict mode, columns other than `time`, `root` and the requested ones are an error.
    pub fn strict(mut self, strict: bool) -> Request {
        self.strict = strict;
        self
    }

    /// The joints, in model order.
    pub fn joints(&self) -> &[String] {
        &self.joints
    }

    /// The requested quantities, in the order of [`Chunk::values`].
    pub fn quantities(&self) -> &[String] {
        &self.quantities
    }

    /// Whether unknown columns are an error.
    pub fn is_strict(&self) -> bool {
        self.strict
    }
}

fn assert_unique(names: &[String], what: &str) {
    let mut seen = std::collections::HashSet::new();
    for n in names {
        assert!(seen.insert(n.as_str()), "{what} {n:?} listed twice");
    }
}

/// Where one input field goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Target {
    Skip,
    Time,
    Root,
    Value { group: usize, offset: usize },
}

/// What to pick from the header.
enum Wanted<'a> {
    Request(&'a Request),
    /// Every column other than `time` and `root`, as one group, in file order.
    AllNumeric,
}

/// The header of an input file matched against a [`Request`].
#[derive(Debug, Clone)]
pub struct Layout {
    file: String,
    header_line: u64,
    header: Vec<String>,
    targets: Vec<Target>,
    /// The fields that are read, with where they go.
    plan: Vec<(usize, Target)>,
    has_time: bool,
    has_root: bool,
    quantities: Vec<String>,
    width: usize,
    /// Column names of every group, `columns[group * width + offset]`.
    columns: Vec<String>,
    ignored: Vec<String>,
}

impl Layout {
    /// The display name of the file.
    pub fn file(&self) -> &str {
        &self.file
    }

    /// The 1-based line of the header row.
    pub fn header_line(&self) -> u64 {
        self.header_line
    }

    /// The header's column names, as in the file (trimmed).
    pub fn header(&self) -> &[String] {
        &self.header
    }

    /// The number of fields of every row.
    pub fn field_count(&self) -> usize {
        self.header.len()
    }

    /// Whether the file has a `time` column.
    pub fn has_time(&self) -> bool {
        self.has_time
    }

    /// Whether the file has a `root` column.
    pub fn has_root(&self) -> bool {
        self.has_root
    }

    /// The quantities, in the order of [`Chunk::values`].
    pub fn quantities(&self) -> &[String] {
        &self.quantities
    }

    /// The index of a quantity for [`Chunk::values`].
    pub fn quantity_index(&self, quantity: &str) -> Option<usize> {
        self.quantities.iter().position(|q| q == quantity)
    }

    /// Values per row and quantity (the number of joints).
    pub fn dof(&self) -> usize {
        self.width
    }

    /// The column name of joint `joint` of quantity `quantity`.
    pub fn column(&self, quantity: usize, joint: usize) -> &str {
        assert!(joint < self.width, "joint index {joint} out of range");
        &self.columns[quantity * self.width + joint]
    }

    /// Columns present in the file that nobody asked for (empty in strict mode).
    pub fn ignored_columns(&self) -> &[String] {
        &self.ignored
    }

    fn parse(file: &str, line: u64, fields: &[&[u8]], wanted: Wanted) -> Result<Layout> {
        let mut header = Vec::with_capacity(fields.len());
        for (i, field) in fields.iter().enumerate() {
            match std::str::from_utf8(field.trim_ascii()) {
                Ok(name) => header.push(name.to_owned()),
                Err(_) => {
                    return Err(Error::NotUtf8 {
                        file: file.to_owned(),
                        line,
                        field: i + 1,
                        column: None,
                        text: excerpt(field),
                    })
                }
            }
        }
        let mut position: HashMap<&str, usize> = HashMap::with_capacity(header.len());
        for (i, name) in header.iter().enumerate() {
            if let Some(first) = position.insert(name, i) {
                return Err(Error::DuplicateColumn {
                    file: file.to_owned(),
                    line,
                    column: name.clone(),
                    first: first + 1,
                    second: i + 1,
                });
            }
        }

        let mut targets = vec![Target::Skip; header.len()];
        let mut has_time = false;
        let mut has_root = false;
        for (i, name) in header.iter().enumerate() {
            if name == TIME {
                targets[i] = Target::Time;
                has_time = true;
            } else if name == ROOT {
                targets[i] = Target::Root;
                has_root = true;
            }
        }

        let (quantities, width, columns) = match wanted {
            Wanted::Request(request) => {
                let width = request.joints.len();
                let mut columns = Vec::with_capacity(width * request.quantities.len());
                let mut missing = Vec::new();
                for (group, quantity) in request.quantities.iter().enumerate() {
                    for (offset, joint) in request.joints.iter().enumerate() {
                        let name = column_name(quantity, joint);
                        match position.get(name.as_str()) {
                            Some(&i) if targets[i] == Target::Skip => {
                                targets[i] = Target::Value { group, offset }
                            }
                            _ => missing.push(name.clone()),
                        }
                        columns.push(name);
                    }
                }
                if !missing.is_empty() {
                    return Err(Error::MissingColumns {
                        file: file.to_owned(),
                        line,
                        columns: missing,
                    });
                }
                (request.quantities.clone(), width, columns)
            }
            Wanted::AllNumeric => {
                let mut columns = Vec::new();
                for (i, name) in header.iter().enumerate() {
                    if targets[i] == Target::Skip {
                        targets[i] = Target::Value {
                            group: 0,
                            offset: columns.len(),
                        };
                        columns.push(name.clone());
                    }
                }
                (vec![String::new()], columns.len(), columns)
            }
        };

        let ignored: Vec<String> = header
            .iter()
            .zip(&targets)
            .filter(|(_, t)| **t == Target::Skip)
            .map(|(n, _)| n.clone())
            .collect();
        if let Wanted::Request(request) = wanted {
            if request.strict && !ignored.is_empty() {
                return Err(Error::UnknownColumns {
                    file: file.to_owned(),
                    line,
                    columns: ignored,
                });
            }
        }

        let plan = targets
            .iter()
            .enumerate()
            .filter(|(_, t)| **t != Target::Skip)
            .map(|(i, t)| (i, *t))
            .collect();
        Ok(Layout {
            file: file.to_owned(),
            header_line: line,
            header,
            plan,
            targets,
            has_time,
            has_root,
            quantities,
            width,
            columns,
            ignored,
        })
    }
}

// ---------------------------------------------------------------------------------------------
// Chunk
// ---------------------------------------------------------------------------------------------

/// A block of consecutive rows as plain buffers, filled by [`TrajectoryReader::read_chunk`] and
/// reused from chunk to chunk (its buffers keep their capacity).
///
/// Per quantity (in [`Layout::quantities`] order) one flat row-major buffer of
/// `rows × dof` values in model joint order: joint `j` of row `r` is `values(k)[r * dof + j]`.
#[derive(Debug, Clone, Default)]
pub struct Chunk {
    rows: usize,
    width: usize,
    has_time: bool,
    has_root: bool,
    time: Vec<f64>,
    lines: Vec<u64>,
    values: Vec<Vec<f64>>,
    root_index: Vec<u32>,
    root_names: Vec<String>,
    root_lookup: HashMap<String, u32>,
}

impl Chunk {
    /// An empty chunk shaped for `layout`, with room for `capacity` rows.
    pub fn new(layout: &Layout, capacity: usize) -> Chunk {
        let mut chunk = Chunk::default();
        chunk.reset(layout, capacity);
        chunk
    }

    /// Empty the chunk and shape it for `layout`, keeping the buffers' capacity.
    fn reset(&mut self, layout: &Layout, capacity: usize) {
        self.rows = 0;
        self.width = layout.width;
        self.has_time = layout.has_time;
        self.has_root = layout.has_root;
        self.time.clear();
        self.lines.clear();
        self.root_index.clear();
        self.root_names.clear();
        self.root_lookup.clear();
        self.values.resize_with(layout.quantities.len(), Vec::new);
        for v in &mut self.values {
            v.clear();
            v.reserve(capacity * layout.width);
        }
        self.lines.reserve(capacity);
        if layout.has_time {
            self.time.reserve(capacity);
        }
        if layout.has_root {
            self.root_index.reserve(capacity);
        }
    }

    /// Cut the buffers back to `self.rows` rows (after a failed row).
    fn truncate_to_rows(&mut self) {
        let rows = self.rows;
        for v in &mut self.values {
            v.truncate(rows * self.width);
        }
        self.time.truncate(rows);
        self.root_index.truncate(rows);
        self.lines.truncate(rows);
    }

    /// The number of rows.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Whether the chunk has no rows.
    pub fn is_empty(&self) -> bool {
        self.rows == 0
    }

    /// Values per row and quantity (the number of joints).
    pub fn dof(&self) -> usize {
        self.width
    }

    /// The number of quantities.
    pub fn quantities(&self) -> usize {
        self.values.len()
    }

    /// The time of every row, if the file has a `time` column.
    pub fn time(&self) -> Option<&[f64]> {
        self.has_time.then_some(&self.time[..])
    }

    /// All values of quantity `quantity` (index into [`Layout::quantities`]), `rows × dof`
    /// row-major in model joint order.
    pub fn values(&self, quantity: usize) -> &[f64] {
        &self.values[quantity]
    }

    /// The values of quantity `quantity` in row `row`, in model joint order.
    pub fn row(&self, quantity: usize, row: usize) -> &[f64] {
        let w = self.width;
        &self.values[quantity][row * w..(row + 1) * w]
    }

    /// The root named in row `row`, if the file has a `root` column.
    pub fn root(&self, row: usize) -> Option<&str> {
        if self.has_root {
            Some(&self.root_names[self.root_index[row] as usize])
        } else {
            None
        }
    }

    /// The distinct root names of this chunk, in order of first appearance.
    pub fn root_names(&self) -> &[String] {
        &self.root_names
    }

    /// Per row, the index of its root in [`Chunk::root_names`] (empty without a `root` column).
    pub fn root_indices(&self) -> &[u32] {
        &self.root_index
    }

    /// The 1-based input line of row `row` (for the caller's own error messages).
    pub fn line(&self, row: usize) -> u64 {
        self.lines[row]
    }

    /// The 1-based input line of every row.
    pub fn lines(&self) -> &[u64] {
        &self.lines
    }

    fn push_root(&mut self, name: &str) {
        if let Some(&last) = self.root_index.last() {
            if self.root_names[last as usize] == name {
                self.root_index.push(last);
                return;
            }
        }
        let index = match self.root_lookup.get(name) {
            Some(&i) => i,
            None => {
                let i = u32::try_from(self.root_names.len()).expect("too many distinct roots");
                self.root_names.push(name.to_owned());
                self.root_lookup.insert(name.to_owned(), i);
                i
            }
        };
        self.root_index.push(index);
    }
}

// ---------------------------------------------------------------------------------------------
// Tokenizer
// ---------------------------------------------------------------------------------------------

/// Size of the first read buffer, in bytes (it grows for rows longer than that).
const READ_BUFFER: usize = 256 * 1024;
/// Longest row accepted, in bytes (a guard against an unterminated quote swallowing the file).
const MAX_ROW_BYTES: usize = 64 * 1024 * 1024;

/// Where a field's text is.
#[derive(Debug, Clone, Copy)]
enum Span {
    /// `record[start..end]`, relative to the start of the record.
    Buf(usize, usize),
    /// `scratch[start..end]` (a quoted field with doubled quotes, unescaped).
    Scratch(usize, usize),
}

/// The outcome of scanning one record in the buffer.
enum Scan {
    /// A complete record ending before `end`, with `newlines` line breaks (terminator included).
    Record { end: usize, newlines: u64 },
    /// The buffer ends inside the record: read more.
    Incomplete,
    /// The input ends inside a quoted field.
    Unterminated,
}

/// The outcome of reading one record.
enum Next {
    /// A record starting on this 1-based line.
    Record(u64),
    End,
    Unterminated(u64),
    TooLong(u64),
}

/// A CSV tokenizer (RFC 4180: `,` separates fields, `"` quotes a field that starts with it,
/// `""` inside quotes is a quote; `\n` ends a record) over a growable buffer. Unquoted fields,
/// the common case, are found with a word-at-a-time scan and never copied.
struct Tokenizer<R> {
    input: R,
    buf: Vec<u8>,
    /// Unread data is `buf[pos..len]`.
    pos: usize,
    len: usize,
    eof: bool,
    started: bool,
    /// The 1-based line of `buf[pos]`.
    line: u64,
    /// The fields of the current record.
    spans: Vec<Span>,
    scratch: Vec<u8>,
    /// The current record's bytes are `buf[record_start..record_end]`.
    record_start: usize,
    record_end: usize,
}

const LO: u64 = 0x0101_0101_0101_0101;
const HI: u64 = 0x8080_8080_8080_8080;

/// The high bit of every byte of `w` equal to `byte` (exact for the lowest such byte).
#[inline(always)]
fn byte_mask(w: u64, byte: u8) -> u64 {
    let x = w ^ (LO * u64::from(byte));
    x.wrapping_sub(LO) & !x & HI
}

/// The index of the first `,` or `\n` in `b` at or after `i`, or `b.len()`.
#[inline]
fn find_delimiter(b: &[u8], mut i: usize) -> usize {
    while i + 8 <= b.len() {
        let w = u64::from_le_bytes(b[i..i + 8].try_into().expect("8 bytes"));
        let m = byte_mask(w, b',') | byte_mask(w, b'\n');
        if m != 0 {
            return i + (m.trailing_zeros() / 8) as usize;
        }
        i += 8;
    }
    while i < b.len() && b[i] != b',' && b[i] != b'\n' {
        i += 1;
    }
    i
}

fn count_newlines(b: &[u8]) -> u64 {
    b.iter().filter(|&&c| c == b'\n').count() as u64
}

impl<R: Read> Tokenizer<R> {
    fn new(input: R) -> Self {
        Tokenizer {
            input,
            buf: vec![0; READ_BUFFER],
            pos: 0,
            len: 0,
            eof: false,
            started: false,
            line: 1,
            spans: Vec::new(),
            scratch: Vec::new(),
            record_start: 0,
            record_end: 0,
        }
    }

    /// Move the unread data to the front and read more (growing the buffer when full).
    fn fill(&mut self) -> io::Result<()> {
        if self.pos > 0 {
            self.buf.copy_within(self.pos..self.len, 0);
            self.len -= self.pos;
            self.pos = 0;
        }
        if self.len == self.buf.len() {
            let size = self.buf.len() * 2;
            self.buf.resize(size, 0);
        }
        loop {
            match self.input.read(&mut self.buf[self.len..]) {
                Ok(0) => {
                    self.eof = true;
                    return Ok(());
                }
                Ok(n) => {
                    self.len += n;
                    return Ok(());
                }
                Err(e) if e.kind() == io::ErrorKind::Interrupted => {}
                Err(e) => return Err(e),
            }
        }
    }

    /// Read the next record, skipping blank lines (empty or white space only).
    fn next_record(&mut self) -> io::Result<Next> {
        if !self.started {
            while self.len < 3 && !self.eof {
                self.fill()?;
            }
            if self.buf[..self.len].starts_with(b"\xef\xbb\xbf") {
                self.pos = 3;
            }
            self.started = true;
        }
        loop {
            if self.pos >= self.len {
                if self.eof {
                    return Ok(Next::End);
                }
                self.fill()?;
                continue;
            }
            match self.scan(self.eof) {
                Scan::Record { end, newlines } => {
                    let line = self.line;
                    self.record_start = self.pos;
                    self.record_end = end;
                    self.pos = end;
                    self.line += newlines;
                    if self.spans.len() == 1 && self.row().field(0).trim_ascii().is_empty() {
                        continue;
                    }
                    return Ok(Next::Record(line));
                }
                Scan::Incomplete => {
                    if self.len - self.pos >= MAX_ROW_BYTES {
                        return Ok(Next::TooLong(self.line));
                    }
                    self.fill()?;
                }
                Scan::Unterminated => return Ok(Next::Unterminated(self.line)),
            }
        }
    }

    /// Split the record at `buf[pos..]` into `spans`.
    fn scan(&mut self, at_eof: bool) -> Scan {
        let b = &self.buf[..self.len];
        let n = b.len();
        let base = self.pos;
        let mut i = base;
        let mut newlines = 0;
        self.spans.clear();
        self.scratch.clear();
        loop {
            if i < n && b[i] == b'"' {
                let start = i + 1;
                let mut j = start;
                let mut doubled = false;
                let end = loop {
                    let Some(k) = b[j..].iter().position(|&c| c == b'"') else {
                        return if at_eof {
                            Scan::Unterminated
                        } else {
                            Scan::Incomplete
                        };
                    };
                    let q = j + k;
                    if q + 1 < n && b[q + 1] == b'"' {
                        doubled = true;
                        j = q + 2;
                    } else if q + 1 >= n && !at_eof {
                        // The next byte decides between `""` and a closing quote.
                        return Scan::Incomplete;
                    } else {
                        break q;
                    }
                };
                newlines += count_newlines(&b[start..end]);
                // Text between the closing quote and the delimiter belongs to the field too.
                let k = find_delimiter(b, end + 1);
                let extra = &b[end + 1..k];
                if doubled || !extra.trim_ascii().is_empty() {
                    let s = self.scratch.len();
                    let mut quote = false;
                    for &c in &b[start..end] {
                        if c == b'"' && !quote {
                            quote = true;
                            continue;
                        }
                        quote = false;
                        self.scratch.push(c);
                    }
                    self.scratch.extend_from_slice(extra);
                    self.spans.push(Span::Scratch(s, self.scratch.len()));
                } else {
                    self.spans.push(Span::Buf(start - base, end - base));
                }
                i = k;
            } else {
                let k = find_delimiter(b, i);
                self.spans.push(Span::Buf(i - base, k - base));
                i = k;
            }
            if i >= n {
                return if at_eof {
                    Scan::Record { end: n, newlines }
                } else {
                    Scan::Incomplete
                };
            }
            if b[i] == b',' {
                i += 1;
            } else {
                return Scan::Record {
                    end: i + 1,
                    newlines: newlines + 1,
                };
            }
        }
    }

    /// The current record.
    fn row(&self) -> RowView<'_> {
        RowView {
            record: &self.buf[self.record_start..self.record_end],
            scratch: &self.scratch,
            spans: &self.spans,
        }
    }
}

/// One record split into fields, wherever it is stored.
#[derive(Clone, Copy)]
struct RowView<'a> {
    record: &'a [u8],
    scratch: &'a [u8],
    spans: &'a [Span],
}

impl<'a> RowView<'a> {
    fn field_count(&self) -> usize {
        self.spans.len()
    }

    /// The bytes of field `i`.
    fn field(&self, i: usize) -> &'a [u8] {
        match self.spans[i] {
            Span::Buf(s, e) => &self.record[s..e],
            Span::Scratch(s, e) => &self.scratch[s..e],
        }
    }

    /// The record and the scratch as text, when both are valid UTF-8 (one check per row
    /// instead of one per field).
    fn texts(&self) -> Option<(&'a str, &'a str)> {
        let record = std::str::from_utf8(self.record).ok()?;
        let scratch = std::str::from_utf8(self.scratch).ok()?;
        Some((record, scratch))
    }

    /// Field `i` as text, given [`RowView::texts`] (`None` if it is not valid UTF-8).
    #[inline]
    fn field_text(&self, i: usize, texts: Option<(&'a str, &'a str)>) -> Option<&'a str> {
        if let Some((record, scratch)) = texts {
            // Field boundaries are at ASCII bytes, so these slices always succeed.
            let text = match self.spans[i] {
                Span::Buf(s, e) => record.get(s..e),
                Span::Scratch(s, e) => scratch.get(s..e),
            };
            if text.is_some() {
                return text;
            }
        }
        std::str::from_utf8(self.field(i)).ok()
    }
}

// ---------------------------------------------------------------------------------------------
// Reader
// ---------------------------------------------------------------------------------------------

/// Why a numeric field was refused.
enum BadNumber {
    Utf8,
    NotANumber,
    NotFinite,
}

/// Parse a numeric field (surrounding white space allowed); `None` text is not UTF-8.
#[inline]
fn parse_number(text: Option<&str>) -> std::result::Result<f64, BadNumber> {
    let value: f64 = text
        .ok_or(BadNumber::Utf8)?
        .trim_ascii()
        .parse()
        .map_err(|_| BadNumber::NotANumber)?;
    if value.is_finite() {
        Ok(value)
    } else {
        Err(BadNumber::NotFinite)
    }
}

/// Open a path for reading; `-` is standard input.
fn open_input(path: &Path) -> Result<(Box<dyn Read + Send>, String)> {
    let name = input_display_name(path);
    if path == Path::new("-") {
        Ok((Box::new(io::stdin()), name))
    } else {
        let file = File::open(path).map_err(|e| Error::io(&name, "cannot open", e))?;
        Ok((Box::new(file), name))
    }
}

/// Streams an input trajectory chunk by chunk.
pub struct TrajectoryReader<R> {
    tokens: Tokenizer<R>,
    layout: Layout,
}

impl TrajectoryReader<Box<dyn Read + Send>> {
    /// Open `path` (`-` is standard input) and read its header against `request`.
    pub fn open(path: impl AsRef<Path>, request: &Request) -> Result<Self> {
        let (input, name) = open_input(path.as_ref())?;
        TrajectoryReader::from_reader(input, &name, request)
    }
}

impl<R: Read> TrajectoryReader<R> {
    /// Read the header from `input` against `request`. `name` is the file name shown in
    /// errors (`-` is shown as `<stdin>`). `input` need not be buffered.
    pub fn from_reader(input: R, name: &str, request: &Request) -> Result<Self> {
        Self::with_wanted(input, name, Wanted::Request(request))
    }

    fn with_wanted(input: R, name: &str, wanted: Wanted) -> Result<Self> {
        let name = if name == "-" { "<stdin>" } else { name };
        let mut tokens = Tokenizer::new(input);
        let line = match Self::next(&mut tokens, name)? {
            Some(line) => line,
            None => {
                return Err(Error::EmptyFile {
                    file: name.to_owned(),
                })
            }
        };
        let row = tokens.row();
        let fields: Vec<&[u8]> = (0..row.field_count()).map(|i| row.field(i)).collect();
        let layout = Layout::parse(name, line, &fields, wanted)?;
        Ok(TrajectoryReader { tokens, layout })
    }

    /// The next record's line, `None` at the end.
    fn next(tokens: &mut Tokenizer<R>, file: &str) -> Result<Option<u64>> {
        match tokens.next_record() {
            Ok(Next::Record(line)) => Ok(Some(line)),
            Ok(Next::End) => Ok(None),
            Ok(Next::Unterminated(line)) => Err(Error::Malformed {
                file: file.to_owned(),
                line,
                message: "unterminated quoted field".to_owned(),
            }),
            Ok(Next::TooLong(line)) => Err(Error::Malformed {
                file: file.to_owned(),
                line,
                message: format!(
                    "row longer than {MAX_ROW_BYTES} bytes (an unterminated quoted field?)"
                ),
            }),
            Err(e) => Err(Error::io(file, "read error", e)),
        }
    }

    /// The header matched against the request.
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// A chunk shaped for this file with room for `capacity` rows.
    pub fn new_chunk(&self, capacity: usize) -> Chunk {
        Chunk::new(&self.layout, capacity)
    }

    /// Replace `chunk`'s contents with the next (up to) `max_rows` rows and return how many
    /// were read; 0 means the end of the file. On error the chunk holds the rows before the
    /// failing one.
    ///
    /// # Panics
    /// If `max_rows` is 0.
    pub fn read_chunk(&mut self, max_rows: usize, chunk: &mut Chunk) -> Result<usize> {
        assert!(max_rows > 0, "read_chunk needs max_rows > 0");
        chunk.reset(&self.layout, 0);
        while chunk.rows < max_rows {
            let Some(line) = Self::next(&mut self.tokens, &self.layout.file)? else {
                break;
            };
            if let Err(e) = self.layout.parse_row(self.tokens.row(), line, chunk) {
                chunk.truncate_to_rows();
                return Err(e);
            }
        }
        Ok(chunk.rows)
    }

    /// The first half of [`TrajectoryReader::read_chunk`]: split the next (up to) `max_rows`
    /// rows into fields and copy them into `raw`, without converting numbers; return how many
    /// were read (0 at the end). Converting is [`RawChunk::parse`], which can run on another
    /// thread, so that number parsing, the bulk of the reading, is done in parallel while
    /// this thread splits the next chunk.
    ///
    /// # Panics
    /// If `max_rows` is 0.
    pub fn read_raw_chunk(&mut self, max_rows: usize, raw: &mut RawChunk) -> Result<usize> {
        assert!(max_rows > 0, "read_raw_chunk needs max_rows > 0");
        raw.clear();
        while raw.rows.len() < max_rows {
            let Some(line) = Self::next(&mut self.tokens, &self.layout.file)? else {
                break;
            };
            raw.push(self.tokens.row(), line);
        }
        Ok(raw.rows.len())
    }
}

/// Rows split into fields but not yet converted (see [`TrajectoryReader::read_raw_chunk`]).
/// Plain owned buffers: send it to a worker thread and [`RawChunk::parse`] it there.
#[derive(Debug, Clone, Default)]
pub struct RawChunk {
    bytes: Vec<u8>,
    scratch: Vec<u8>,
    spans: Vec<Span>,
    rows: Vec<RawRow>,
}

#[derive(Debug, Clone, Copy)]
struct RawRow {
    line: u64,
    bytes: (usize, usize),
    scratch: (usize, usize),
    spans: (usize, usize),
}

impl RawChunk {
    /// The number of rows.
    pub fn rows(&self) -> usize {
        self.rows.len()
    }

    /// Whether there are no rows.
    pub fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    fn clear(&mut self) {
        self.bytes.clear();
        self.scratch.clear();
        self.spans.clear();
        self.rows.clear();
    }

    fn push(&mut self, row: RowView, line: u64) {
        let bytes = (self.bytes.len(), self.bytes.len() + row.record.len());
        let scratch = (self.scratch.len(), self.scratch.len() + row.scratch.len());
        let spans = (self.spans.len(), self.spans.len() + row.spans.len());
        self.bytes.extend_from_slice(row.record);
        self.scratch.extend_from_slice(row.scratch);
        self.spans.extend_from_slice(row.spans);
        self.rows.push(RawRow {
            line,
            bytes,
            scratch,
            spans,
        });
    }

    /// Convert the rows into `chunk` (shaped for `layout`, the layout of the reader these rows
    /// came from), with the same checks and errors as [`TrajectoryReader::read_chunk`].
    /// Returns the number of rows.
    pub fn parse(&self, layout: &Layout, chunk: &mut Chunk) -> Result<usize> {
        chunk.reset(layout, self.rows.len());
        for row in &self.rows {
            let view = RowView {
                record: &self.bytes[row.bytes.0..row.bytes.1],
                scratch: &self.scratch[row.scratch.0..row.scratch.1],
                spans: &self.spans[row.spans.0..row.spans.1],
            };
            if let Err(e) = layout.parse_row(view, row.line, chunk) {
                chunk.truncate_to_rows();
                return Err(e);
            }
        }
        Ok(chunk.rows)
    }
}

impl Layout {
    /// Convert one record and append it to `chunk`.
    fn parse_row(&self, row: RowView, line: u64, chunk: &mut Chunk) -> Result<()> {
        if row.field_count() != self.targets.len() {
            return Err(Error::FieldCount {
                file: self.file.clone(),
                line,
                expected: self.targets.len(),
                found: row.field_count(),
            });
        }
        let width = self.width;
        let base = chunk.rows * width;
        for v in &mut chunk.values {
            v.resize(base + width, 0.0);
        }
        let texts = row.texts();
        for &(i, target) in &self.plan {
            let text = row.field_text(i, texts);
            match target {
                Target::Value { group, offset } => {
                    let value =
                        parse_number(text).map_err(|bad| self.field_error(bad, row, line, i))?;
                    chunk.values[group][base + offset] = value;
                }
                Target::Time => {
                    let value =
                        parse_number(text).map_err(|bad| self.field_error(bad, row, line, i))?;
                    chunk.time.push(value);
                }
                Target::Root => match text {
                    Some(name) => chunk.push_root(name.trim_ascii()),
                    None => return Err(self.field_error(BadNumber::Utf8, row, line, i)),
                },
                Target::Skip => {}
            }
        }
        chunk.lines.push(line);
        chunk.rows += 1;
        Ok(())
    }

    #[cold]
    fn field_error(&self, bad: BadNumber, row: RowView, line: u64, field: usize) -> Error {
        let file = self.file.clone();
        let column = self.header[field].clone();
        let text = excerpt(row.field(field).trim_ascii());
        match bad {
            BadNumber::Utf8 => Error::NotUtf8 {
                file,
                line,
                field: field + 1,
                column: Some(column),
                text,
            },
            BadNumber::NotANumber => Error::NotANumber {
                file,
                line,
                column,
                text,
            },
            BadNumber::NotFinite => Error::NotFinite {
                file,
                line,
                column,
                text,
            },
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Writer
// ---------------------------------------------------------------------------------------------

/// The columns of an output file: `time` (optional), `root` (optional), then per quantity
/// one column per joint in model joint order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OutputLayout {
    time: bool,
    root: bool,
    quantities: Vec<String>,
    width: usize,
    columns: Vec<String>,
}

impl OutputLayout {
    /// Columns `<quantity>:<joint>`, quantity by quantity, joints in the order given; no
    /// `time`, no `root` (see [`OutputLayout::with_time`], [`OutputLayout::with_root`]).
    pub fn new<J: AsRef<str>, Q: AsRef<str>>(joints: &[J], quantities: &[Q]) -> OutputLayout {
        let columns = quantities
            .iter()
            .flat_map(|q| {
                joints
                    .iter()
                    .map(move |j| column_name(q.as_ref(), j.as_ref()))
            })
            .collect();
        OutputLayout {
            time: false,
            root: false,
            quantities: quantities.iter().map(|q| q.as_ref().to_owned()).collect(),
            width: joints.len(),
            columns,
        }
    }

    /// Arbitrary numeric column names, as a single quantity.
    pub fn from_columns<C: AsRef<str>>(columns: &[C]) -> OutputLayout {
        OutputLayout {
            time: false,
            root: false,
            quantities: vec![String::new()],
            width: columns.len(),
            columns: columns.iter().map(|c| c.as_ref().to_owned()).collect(),
        }
    }

    /// Whether to write a `time` column first.
    pub fn with_time(mut self, time: bool) -> OutputLayout {
        self.time = time;
        self
    }

    /// Whether to write a `root` column (after `time`).
    pub fn with_root(mut self, root: bool) -> OutputLayout {
        self.root = root;
        self
    }

    /// Whether a `time` column is written.
    pub fn has_time(&self) -> bool {
        self.time
    }

    /// Whether a `root` column is written.
    pub fn has_root(&self) -> bool {
        self.root
    }

    /// Values per row and quantity.
    pub fn dof(&self) -> usize {
        self.width
    }

    /// The number of quantities (value buffers per row block).
    pub fn quantities(&self) -> usize {
        self.quantities.len()
    }

    /// The full header row.
    pub fn header(&self) -> Vec<&str> {
        let mut header = Vec::with_capacity(self.columns.len() + 2);
        if self.time {
            header.push(TIME);
        }
        if self.root {
            header.push(ROOT);
        }
        header.extend(self.columns.iter().map(String::as_str));
        header
    }
}

/// Append a text field, quoted when needed (and always when empty, so that a lone empty
/// field never makes an empty line).
fn push_text(buf: &mut Vec<u8>, text: &str) {
    let needs_quotes = text.is_empty()
        || text
            .bytes()
            .any(|b| matches!(b, b',' | b'"' | b'\n' | b'\r'))
        || text.trim() != text
        // A leading U+FEFF at the start of the file would be read back as a byte-order mark.
        || text.starts_with('\u{feff}');
    if needs_quotes {
        buf.push(b'"');
        for b in text.bytes() {
            if b == b'"' {
                buf.push(b'"');
            }
            buf.push(b);
        }
        buf.push(b'"');
    } else {
        buf.extend_from_slice(text.as_bytes());
    }
}

/// Root names of the rows to write.
#[derive(Clone, Copy)]
enum Roots<'a> {
    Strings(&'a [String]),
    Indexed(&'a [String], &'a [u32]),
    One(&'a str),
}

impl<'a> Roots<'a> {
    fn get(&self, row: usize) -> &'a str {
        match *self {
            Roots::Strings(s) => &s[row],
            Roots::Indexed(names, index) => &names[index[row] as usize],
            Roots::One(s) => s,
        }
    }
}

/// Writes an output trajectory row by row or block by block, buffering internally.
///
/// After an error the output is incomplete (possibly ending in a partial row): drop it (an
/// [`AtomicOutput`] then leaves nothing behind).
pub struct TrajectoryWriter<W: Write> {
    out: W,
    file: String,
    layout: OutputLayout,
    /// The line the next row goes to.
    line: u64,
    buf: Vec<u8>,
    number: ryu::Buffer,
}

impl<W: Write> TrajectoryWriter<W> {
    /// Write the header of `layout` to `out`. `name` is the file name shown in errors (`-` is
    /// shown as `<stdout>`).
    pub fn new(out: W, name: &str, layout: OutputLayout) -> Result<Self> {
        let name = if name == "-" { "<stdout>" } else { name };
        let mut writer = TrajectoryWriter {
            out,
            file: name.to_owned(),
            layout,
            line: 1,
            buf: Vec::with_capacity(IO_BUFFER + 4096),
            number: ryu::Buffer::new(),
        };
        if writer.layout.header().is_empty() {
            return Err(Error::invalid(name, "an output needs at least one column"));
        }
        for (i, column) in writer.layout.header().iter().enumerate() {
            if i > 0 {
                writer.buf.push(b',');
            }
            push_text(&mut writer.buf, column);
        }
        writer.buf.push(b'\n');
        writer.line += 1;
        writer.maybe_flush()?;
        Ok(writer)
    }

    /// The layout being written.
    pub fn layout(&self) -> &OutputLayout {
        &self.layout
    }

    /// Write one row. `values[k]` holds the `dof` values of quantity `k`. `time` and `root`
    /// are required when the layout has those columns and ignored otherwise.
    pub fn write_row(
        &mut self,
        time: Option<f64>,
        root: Option<&str>,
        values: &[&[f64]],
    ) -> Result<()> {
        let time = time.map(|t| [t]);
        self.write_block(
            1,
            time.as_ref().map(|t| &t[..]),
            root.map(Roots::One),
            values,
        )
    }

    /// Write `rows` rows from flat buffers: `values[k]` holds `rows × dof` values of quantity
    /// `k`, row-major. `time` and `root` (one per row) are required when the layout has those
    /// columns and ignored otherwise.
    pub fn write_rows(
        &mut self,
        rows: usize,
        time: Option<&[f64]>,
        root: Option<&[String]>,
        values: &[&[f64]],
    ) -> Result<()> {
        self.write_block(rows, time, root.map(Roots::Strings), values)
    }

    /// Write one row per row of `input`, taking `time` and `root` from `input` (as far as the
    /// layout has those columns) and the values from `values` (`values[k]` holds
    /// `input.rows() × dof` values of quantity `k`, row-major).
    pub fn write_chunk(&mut self, input: &Chunk, values: &[&[f64]]) -> Result<()> {
        let root = input
            .has_root
            .then(|| Roots::Indexed(&input.root_names, &input.root_index));
        self.write_block(input.rows, input.time(), root, values)
    }

    fn write_block(
        &mut self,
        rows: usize,
        time: Option<&[f64]>,
        root: Option<Roots>,
        values: &[&[f64]],
    ) -> Result<()> {
        self.check_shapes(rows, time, root, values)?;
        let width = self.layout.width;
        for row in 0..rows {
            let mut first = true;
            if self.layout.time {
                let t = time.expect("checked")[row];
                self.push_number(t, TIME, &mut first)?;
            }
            if self.layout.root {
                let name = root.expect("checked").get(row);
                if !first {
                    self.buf.push(b',');
                }
                first = false;
                push_text(&mut self.buf, name);
                // Quoted line breaks move the line count on.
                self.line += name.bytes().filter(|&b| b == b'\n').count() as u64;
            }
            for (k, group) in values.iter().enumerate() {
                for (j, &v) in group[row * width..(row + 1) * width].iter().enumerate() {
                    if !first {
                        self.buf.push(b',');
                    }
                    first = false;
                    if !v.is_finite() {
                        return Err(self.not_finite(v, k * width + j));
                    }
                    self.buf
                        .extend_from_slice(self.number.format_finite(v).as_bytes());
                }
            }
            self.buf.push(b'\n');
            self.line += 1;
            self.maybe_flush()?;
        }
        Ok(())
    }

    fn push_number(&mut self, v: f64, column: &str, first: &mut bool) -> Result<()> {
        if !*first {
            self.buf.push(b',');
        }
        *first = false;
        if !v.is_finite() {
            return Err(Error::WriteNotFinite {
                file: self.file.clone(),
                line: self.line,
                column: column.to_owned(),
                value: v,
            });
        }
        self.buf
            .extend_from_slice(self.number.format_finite(v).as_bytes());
        Ok(())
    }

    #[cold]
    fn not_finite(&self, value: f64, column: usize) -> Error {
        Error::WriteNotFinite {
            file: self.file.clone(),
            line: self.line,
            column: self.layout.columns[column].clone(),
            value,
        }
    }

    fn check_shapes(
        &self,
        rows: usize,
        time: Option<&[f64]>,
        root: Option<Roots>,
        values: &[&[f64]],
    ) -> Result<()> {
        let file = &self.file;
        if self.layout.time {
            match time {
                None => return Err(Error::invalid(file, "no time values for the time column")),
                Some(t) if t.len() != rows => {
                    return Err(Error::invalid(
                        file,
                        format!("{} time values for {rows} rows", t.len()),
                    ))
                }
                Some(_) => {}
            }
        }
        if self.layout.root {
            let count = match root {
                None => return Err(Error::invalid(file, "no root names for the root column")),
                Some(Roots::Strings(s)) => s.len(),
                Some(Roots::Indexed(_, index)) => index.len(),
                Some(Roots::One(_)) => 1,
            };
            if count != rows {
                return Err(Error::invalid(
                    file,
                    format!("{count} root names for {rows} rows"),
                ));
            }
        }
        if values.len() != self.layout.quantities.len() {
            return Err(Error::invalid(
                file,
                format!(
                    "{} value buffers given, the layout has {} quantities",
                    values.len(),
                    self.layout.quantities.len()
                ),
            ));
        }
        for (k, group) in values.iter().enumerate() {
            if group.len() != rows * self.layout.width {
                return Err(Error::invalid(
                    file,
                    format!(
                        "value buffer {k} has {} values, expected {rows} rows × {} = {}",
                        group.len(),
                        self.layout.width,
                        rows * self.layout.width
                    ),
                ));
            }
        }
        Ok(())
    }

    fn maybe_flush(&mut self) -> Result<()> {
        if self.buf.len() >= IO_BUFFER {
            self.flush_buffer()?;
        }
        Ok(())
    }

    fn flush_buffer(&mut self) -> Result<()> {
        self.out
            .write_all(&self.buf)
            .map_err(|e| Error::io(&self.file, "write error", e))?;
        self.buf.clear();
        Ok(())
    }

    /// Write out everything buffered and flush the underlying writer.
    pub fn flush(&mut self) -> Result<()> {
        self.flush_buffer()?;
        self.out
            .flush()
            .map_err(|e| Error::io(&self.file, "write error", e))
    }

    /// Flush and return the underlying writer (e.g. an [`AtomicOutput`] to commit).
    pub fn finish(mut self) -> Result<W> {
        self.flush()?;
        Ok(self.out)
    }
}

// ---------------------------------------------------------------------------------------------
// Atomic output
// ---------------------------------------------------------------------------------------------

/// An output that appears under its name only when complete.
///
/// For a path, writes go to `.<name>.tmp-<pid>` in the target's directory; [`commit`] syncs
/// and renames it over the target; dropping without commit deletes it, so a failed run leaves
/// no output and an existing file untouched. For `-`, writes go straight to standard output
/// and `commit` only flushes.
///
/// [`commit`]: AtomicOutput::commit
#[derive(Debug)]
pub struct AtomicOutput {
    name: String,
    sink: Sink,
}

#[derive(Debug)]
enum Sink {
    Stdout(io::Stdout),
    File {
        file: Option<File>,
        temp: PathBuf,
        target: PathBuf,
        committed: bool,
    },
}

impl AtomicOutput {
    /// Start writing `path` (`-` is standard output).
    pub fn create(path: impl AsRef<Path>) -> Result<AtomicOutput> {
        let path = path.as_ref();
        let name = output_display_name(path);
        if path == Path::new("-") {
            return Ok(AtomicOutput {
                name,
                sink: Sink::Stdout(io::stdout()),
            });
        }
        let Some(file_name) = path.file_name() else {
            return Err(Error::invalid(&name, "not a file name"));
        };
        if path.is_dir() {
            return Err(Error::invalid(&name, "is a directory"));
        }
        let dir = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let base = format!(
            ".{}.tmp-{}",
            file_name.to_string_lossy(),
            std::process::id()
        );
        let mut attempt = 0u32;
        loop {
            let temp = if attempt == 0 {
                dir.join(&base)
            } else {
                dir.join(format!("{base}.{attempt}"))
            };
            match OpenOptions::new().write(true).create_new(true).open(&temp) {
                Ok(file) => {
                    return Ok(AtomicOutput {
                        name,
                        sink: Sink::File {
                            file: Some(file),
                            temp,
                            target: path.to_path_buf(),
                            committed: false,
                        },
                    })
                }
                Err(e) if e.kind() == io::ErrorKind::AlreadyExists && attempt < 100 => {
                    attempt += 1;
                }
                Err(e) => return Err(Error::io(&name, "cannot create temporary file", e)),
            }
        }
    }

    /// The name shown in messages (`<stdout>` for `-`).
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The temporary file being written (`None` for standard output or after commit).
    pub fn temp_path(&self) -> Option<&Path> {
        match &self.sink {
            Sink::File {
                temp,
                committed: false,
                ..
            } => Some(temp),
            _ => None,
        }
    }

    /// Flush, sync and rename the temporary file over the target.
    pub fn commit(mut self) -> Result<()> {
        let name = self.name.clone();
        match &mut self.sink {
            Sink::Stdout(out) => out.flush().map_err(|e| Error::io(&name, "write error", e)),
            Sink::File {
                file,
                temp,
                target,
                committed,
            } => {
                let mut f = file.take().expect("file is open until commit");
                f.flush()
                    .and_then(|()| f.sync_all())
                    .map_err(|e| Error::io(&name, "write error", e))?;
                drop(f);
                fs::rename(&*temp, &*target)
                    .map_err(|e| Error::io(&name, "cannot rename temporary file", e))?;
                *committed = true;
                Ok(())
            }
        }
    }
}

impl Write for AtomicOutput {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        match &mut self.sink {
            Sink::Stdout(out) => out.write(buf),
            Sink::File { file, .. } => file.as_mut().expect("file is open").write(buf),
        }
    }

    fn write_all(&mut self, buf: &[u8]) -> io::Result<()> {
        match &mut self.sink {
            Sink::Stdout(out) => out.write_all(buf),
            Sink::File { file, .. } => file.as_mut().expect("file is open").write_all(buf),
        }
    }

    fn flush(&mut self) -> io::Result<()> {
        match &mut self.sink {
            Sink::Stdout(out) => out.flush(),
            Sink::File { file, .. } => file.as_mut().expect("file is open").flush(),
        }
    }
}

impl Drop for AtomicOutput {
    fn drop(&mut self) {
        if let Sink::File {
            file,
            temp,
            committed: false,
            ..
        } = &mut self.sink
        {
            drop(file.take());
            let _ = fs::remove_file(&*temp);
        }
    }
}

// ---------------------------------------------------------------------------------------------
// In-memory API
// ---------------------------------------------------------------------------------------------

/// A whole trajectory in memory: every numeric column by name.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trajectory {
    /// The `time` column, if any.
    pub time: Option<Vec<f64>>,
    /// The `root` column, if any.
    pub root: Option<Vec<String>>,
    /// The numeric column names (every column but `time` and `root`), in file order.
    pub columns: Vec<String>,
    /// `rows × columns.len()` values, row-major.
    pub data: Vec<f64>,
}

impl Trajectory {
    /// The number of rows.
    pub fn rows(&self) -> usize {
        if !self.columns.is_empty() {
            self.data.len() / self.columns.len()
        } else if let Some(t) = &self.time {
            t.len()
        } else if let Some(r) = &self.root {
            r.len()
        } else {
            0
        }
    }

    /// The index of a numeric column.
    pub fn column_index(&self, name: &str) -> Option<usize> {
        self.columns.iter().position(|c| c == name)
    }

    /// The values of row `row`, one per column.
    pub fn row(&self, row: usize) -> &[f64] {
        let n = self.columns.len();
        &self.data[row * n..(row + 1) * n]
    }

    /// A copy of the numeric column `name`.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let k = self.column_index(name)?;
        let n = self.columns.len();
        Some(self.data.iter().skip(k).step_by(n).copied().collect())
    }
}

/// Read a whole trajectory file (`-` is standard input).
pub fn read_trajectory(path: impl AsRef<Path>) -> Result<Trajectory> {
    let (input, name) = open_input(path.as_ref())?;
    read_trajectory_from(input, &name)
}

/// Read a whole trajectory from `input`; `name` is the file name shown in errors.
pub fn read_trajectory_from<R: Read>(input: R, name: &str) -> Result<Trajectory> {
    let mut reader = TrajectoryReader::with_wanted(input, name, Wanted::AllNumeric)?;
    let layout = reader.layout();
    let mut trajectory = Trajectory {
        time: layout.has_time.then(Vec::new),
        root: layout.has_root.then(Vec::new),
        columns: layout.columns.clone(),
        data: Vec::new(),
    };
    const ROWS: usize = 4096;
    let mut chunk = reader.new_chunk(ROWS);
    while reader.read_chunk(ROWS, &mut chunk)? > 0 {
        trajectory.data.extend_from_slice(chunk.values(0));
        if let (Some(time), Some(t)) = (&mut trajectory.time, chunk.time()) {
            time.extend_from_slice(t);
        }
        if let Some(root) = &mut trajectory.root {
            root.extend((0..chunk.rows()).map(|r| chunk.root(r).unwrap_or("").to_owned()));
        }
    }
    Ok(trajectory)
}

/// Write a whole trajectory to `path` atomically (`-` is standard output): `time`, `root`,
/// then the numeric columns.
pub fn write_trajectory(path: impl AsRef<Path>, trajectory: &Trajectory) -> Result<()> {
    let out = AtomicOutput::create(path)?;
    let name = out.name().to_owned();
    write_trajectory_to(out, &name, trajectory)?.commit()
}

/// Write a whole trajectory to `out` and return it; `name` is the file name shown in errors.
pub fn write_trajectory_to<W: Write>(out: W, name: &str, trajectory: &Trajectory) -> Result<W> {
    let cols = trajectory.columns.len();
    let leftover = if cols > 0 {
        trajectory.data.len() % cols
    } else {
        0
    };
    if leftover > 0 {
        return Err(Error::invalid(
            name,
            format!(
                "{} values do not fill rows of {cols} columns",
                trajectory.data.len()
            ),
        ));
    }
    if cols == 0 && !trajectory.data.is_empty() {
        return Err(Error::invalid(name, "values given without column names"));
    }
    // Names the reader would not give back: a duplicate or a reserved name (the reader trims
    // ASCII white space around names, so compare what it would see).
    let mut seen: HashMap<&str, usize> = HashMap::with_capacity(cols);
    for (i, column) in trajectory.columns.iter().enumerate() {
        let seen_as = column.trim_ascii();
        if seen_as == TIME || seen_as == ROOT {
            return Err(Error::invalid(
                name,
                format!(
                    "columns[{i}] is {seen_as:?}, a reserved name (the {seen_as} column is \
                     written from the {seen_as} values)"
                ),
            ));
        }
        if let Some(first) = seen.insert(seen_as, i) {
            return Err(Error::invalid(
                name,
                format!("duplicate column {seen_as:?} (columns[{first}] and columns[{i}])"),
            ));
        }
    }
    let rows = trajectory.rows();
    let layout = OutputLayout::from_columns(&trajectory.columns)
        .with_time(trajectory.time.is_some())
        .with_root(trajectory.root.is_some());
    let mut writer = TrajectoryWriter::new(out, name, layout)?;
    writer.write_rows(
        rows,
        trajectory.time.as_deref(),
        trajectory.root.as_deref(),
        &[&trajectory.data],
    )?;
    writer.finish()
}
