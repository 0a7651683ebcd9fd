//! Splitting the bytes of a CSV file into records and fields.
//!
//! **Why this hand-written tokenizer and not `csv-core`** (issue 15: keep it only if it is
//! measured more than 10 % faster end to end). The contract tokenized through `csv-core` for a
//! while (git 5ac96ac). On an idle machine — the 2-core AMD EPYC VM, 1,000,000-row file of
//! docs/PERFORMANCE.md (889 MB, 71 columns with `root`), `rigidtree inverse --model
//! hoap3-right`, release profile, 5 interleaved rounds, outputs byte-identical — the median wall
//! times were 2.90 s with this tokenizer and 3.41 s with `csv-core` (user + sys CPU 4.2 s against
//! 5.2 s): `csv-core` took 18 % longer end to end, so this one is kept. (The first measurement,
//! on a loaded machine, had found 8 %; on the idle machine the reader thread, which tokenizes,
//! is on the critical path, and `csv-core`'s byte-at-a-time DFA plus its copy of every record
//! is twice this tokenizer's time there.) It scans eight bytes per step for `,` `"` `\n`,
//! slices unquoted fields in place and unescapes only fields with doubled quotes; a
//! differential run against `csv-core` over 200,000 random inputs (quotes, doubled quotes,
//! CRLF, lone CR, BOMs, split UTF-8, reads of 1–5 bytes) agreed on every record, line and
//! error, and on every field after the white-space trimming every reader of fields applies.
use std::io::{self, Read};

/// Size of the first read buffer, in bytes (it grows for rows longer than that).
const READ_BUFFER: usize = 256 * 1024;
/// Longest row accepted, in bytes (a guard against an unterminated quote swallowing the file).
pub(crate) const MAX_ROW_BYTES: usize = 64 * 1024 * 1024;

/// Where a field's text is.
#[derive(Debug, Clone, Copy)]
pub(crate) enum Span {
    /// `record[start..end]`, relative to the start of the record.
    Buf(usize, usize),
    /// `scratch[start..end]` (a quoted field with doubled quotes, unescaped).
    Scratch(usize, usize),
}

/// The outcome of scanning one record in the buffer.
pub(crate) enum Scan {
    /// A complete record ending before `end`, with `newlines` line breaks (terminator included).
    Record { end: usize, newlines: u64 },
    /// The buffer ends inside the record: read more.
    Incomplete,
    /// The input ends inside a quoted field.
    Unterminated,
}

/// The outcome of reading one record.
pub(crate) enum Next {
    /// A record starting on this 1-based line.
    Record(u64),
    End,
    Unterminated(u64),
    TooLong(u64),
}

/// A CSV tokenizer (RFC 4180: `,` separates fields, `"` quotes a field that starts with it,
/// `""` inside quotes is a quote; `\n` ends a record) over a growable buffer. Unquoted fields,
/// the common case, are found with a word-at-a-time scan and never copied.
pub(crate) struct Tokenizer<R> {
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
    pub(crate) fn new(input: R) -> Self {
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
    pub(crate) fn next_record(&mut self) -> io::Result<Next> {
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
    pub(crate) fn row(&self) -> RowView<'_> {
        RowView {
            record: &self.buf[self.record_start..self.record_end],
            scratch: &self.scratch,
            spans: &self.spans,
        }
    }
}

/// One record split into fields, wherever it is stored.
#[derive(Clone, Copy)]
pub(crate) struct RowView<'a> {
    pub(crate) record: &'a [u8],
    pub(crate) scratch: &'a [u8],
    pub(crate) spans: &'a [Span],
}

impl<'a> RowView<'a> {
    pub(crate) fn field_count(&self) -> usize {
        self.spans.len()
    }

    /// The bytes of field `i`.
    pub(crate) fn field(&self, i: usize) -> &'a [u8] {
        match self.spans[i] {
            Span::Buf(s, e) => &self.record[s..e],
            Span::Scratch(s, e) => &self.scratch[s..e],
        }
    }

    /// The record and the scratch as text, when both are valid UTF-8 (one check per row
    /// instead of one per field).
    pub(crate) fn texts(&self) -> Option<(&'a str, &'a str)> {
        let record = std::str::from_utf8(self.record).ok()?;
        let scratch = std::str::from_utf8(self.scratch).ok()?;
        Some((record, scratch))
    }

    /// Field `i` as text, given [`RowView::texts`] (`None` if it is not valid UTF-8).
    #[inline]
    pub(crate) fn field_text(
        &self,
        i: usize,
        texts: Option<(&'a str, &'a str)>,
    ) -> Option<&'a str> {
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
