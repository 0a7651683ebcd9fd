//! [`TrajectoryReader`]: the header against a request, then rows into chunks.
use crate::chunk::Chunk;
use crate::error::{excerpt, Error, Result};
use crate::input_display_name;
use crate::layout::{Layout, Request, Target, Wanted};
use crate::tokenizer::{Next, RowView, Span, Tokenizer, MAX_ROW_BYTES};
use std::fs::File;
use std::io::{self, Read};
use std::path::Path;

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
pub(crate) fn open_input(path: &Path) -> Result<(Box<dyn Read + Send>, String)> {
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

    pub(crate) fn with_wanted(input: R, name: &str, wanted: Wanted) -> Result<Self> {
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
    pub(crate) fn parse_row(&self, row: RowView, line: u64, chunk: &mut Chunk) -> Result<()> {
        if row.field_count() != self.targets.len() {
            return Err(Error::FieldCount {
                file: self.file.clone(),
                line,
                expected: self.targets.len(),
                found: row.field_count(),
            });
        }
        let row_index = chunk.rows;
        for (v, &w) in chunk.values.iter_mut().zip(&self.widths) {
            v.resize((row_index + 1) * w, 0.0);
        }
        let texts = row.texts();
        for &(i, target) in &self.plan {
            let text = row.field_text(i, texts);
            match target {
                Target::Value {
                    group,
                    offset,
                    width,
                } => {
                    let value =
                        parse_number(text).map_err(|bad| self.field_error(bad, row, line, i))?;
                    chunk.values[group][row_index * width + offset] = value;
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
                Target::Contacts => match text {
                    Some(list) => chunk.contacts.push(list.trim_ascii()),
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
