//! The contract's one error type: every message is one line naming the file (and line).
use std::io;

/// Longest excerpt of an offending field quoted in an error message, in characters.
const EXCERPT_CHARS: usize = 64;

/// Result type of this module.
pub type Result<T, E = Error> = std::result::Result<T, E>;

/// Every error of the trajectory CSV contract. Its `Display` is the one-line message shown to
/// the user, starting with the file name (and the line, where there is one).
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The input has no header row.
    #[error("{file}: empty file: a header row is required")]
    EmptyFile { file: String },
    /// Requested columns absent from the header; `hints` say why, where a guess is possible
    /// (a header of one field that looks `;`-separated, a column spelled nearly like a missing
    /// one).
    #[error("{file}:{line}: missing columns {}{}", quote_list(.columns), hint_list(.hints))]
    MissingColumns {
        file: String,
        line: u64,
        columns: Vec<String>,
        hints: Vec<String>,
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
    /// An output that cannot go where it was asked to (a missing directory, a read-only
    /// file); `kind` is the I/O error it stands for.
    #[error("{file}: {message}")]
    Target {
        file: String,
        message: String,
        kind: io::ErrorKind,
    },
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
            | Error::Target { file, .. }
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
            Error::EmptyFile { .. }
            | Error::Invalid { .. }
            | Error::Target { .. }
            | Error::Io { .. } => None,
        }
    }

    /// The kind of I/O error behind this error, if it is one (a closed pipe is
    /// [`io::ErrorKind::BrokenPipe`], a missing file [`io::ErrorKind::NotFound`], ...).
    pub fn io_kind(&self) -> Option<io::ErrorKind> {
        match self {
            Error::Io { source, .. } => Some(source.kind()),
            Error::Target { kind, .. } => Some(*kind),
            _ => None,
        }
    }

    pub(crate) fn invalid(file: &str, message: impl Into<String>) -> Error {
        Error::Invalid {
            file: file.to_owned(),
            message: message.into(),
        }
    }

    pub(crate) fn io(file: &str, action: &'static str, source: io::Error) -> Error {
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

fn hint_list(hints: &[String]) -> String {
    hints.iter().map(|h| format!("; {h}")).collect()
}

fn field_label(column: &Option<String>, field: usize) -> String {
    match column {
        Some(c) => format!("column {c:?}"),
        None => format!("header field {field}"),
    }
}

/// A lossy, shortened copy of a field for an error message.
pub(crate) fn excerpt(bytes: &[u8]) -> String {
    let text = String::from_utf8_lossy(bytes);
    let mut chars = text.chars();
    let mut out: String = chars.by_ref().take(EXCERPT_CHARS).collect();
    if chars.next().is_some() {
        out.push('…');
    }
    out
}
