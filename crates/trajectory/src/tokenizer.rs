//! Splitting the bytes of a CSV file into records and fields, through `csv-core`.
//!
//! **Why `csv-core` and not the hand-written tokenizer it replaced.** Issue 15 keeps a
//! hand-written tokenizer only if it is more than 10 % faster end to end. Measured on the
//! 1,000,000-row file of docs/PERFORMANCE.md (889 MB, 71 columns with `root`), `rigidtree
//! inverse --model hoap3-right` end to end, interleaved rounds, 2-core AMD EPYC VM shared with
//! other builds, outputs byte-identical, medians (wall; user + sys CPU):
//!
//! | build (both variants alike) | rounds | load | hand-written (SWAR) | `csv-core` | SWAR faster by |
//! |---|---:|---|---:|---:|---:|
//! | release profile (fat LTO, 1 codegen unit) | 5 | 1.8–3.2 | 4.98 s; 7.34 s | 5.40 s; 8.11 s | 8 % wall, 10.5 % CPU |
//! | release without LTO, 16 codegen units | 6 | 4.4–5.7 | 9.00 s; 8.12 s | 9.54 s; 8.48 s | 6 % wall, 4 % CPU |
//!
//! ("faster by" is `csv-core`'s time over the hand-written one's, minus 1.) End to end — the
//! wall time of the command — the hand-written tokenizer is under the 10 % bar, so it was
//! deleted (about 200 lines of byte scanning); the CPU time of the release build is at the bar
//! (`csv-core`'s per-byte DFA and one more copy of each row, into `record`, against 8 bytes per
//! step), which is what to revisit if the reader thread ever becomes the critical path.
//! Behaviour is the same: a differential run of both over 200,000 random inputs (quotes,
//! doubled quotes, CRLF, lone CR, BOMs, split UTF-8, reads of 1–5 bytes) agreed on every
//! record, line and error and on every field after the white-space trimming all readers of
//! fields apply (the old one dropped white space between a closing quote and the delimiter;
//! this one keeps it).
use std::io::{self, Read};

/// Size of the read buffer, in bytes.
const READ_BUFFER: usize = 256 * 1024;
/// Longest row accepted, in bytes (a guard against an unterminated quote swallowing the file).
pub(crate) const MAX_ROW_BYTES: usize = 64 * 1024 * 1024;

/// The outcome of reading one record.
pub(crate) enum Next {
    /// A record starting on this 1-based line.
    Record(u64),
    End,
    Unterminated(u64),
    TooLong(u64),
}

/// A CSV tokenizer (RFC 4180: `,` separates fields, `"` quotes a field that starts with it,
/// `""` inside quotes is a quote; `\n` ends a record, so the `\r` of CRLF stays at the end of
/// the last field, where the white-space trimming of every reader of fields removes it). The
/// splitting is `csv-core`'s; this adds what the contract needs on top: the byte-order mark,
/// blank lines, the line of each row, the unterminated quote and the row-length guard.
pub(crate) struct Tokenizer<R> {
    input: R,
    csv: csv_core::Reader,
    buf: Vec<u8>,
    /// Unread data is `buf[pos..len]`.
    pos: usize,
    len: usize,
    eof: bool,
    started: bool,
    /// The fields of the current record, unescaped and back to back, ending at `ends`.
    record: Vec<u8>,
    ends: Vec<usize>,
    record_len: usize,
    fields: usize,
}

impl<R: Read> Tokenizer<R> {
    pub(crate) fn new(input: R) -> Self {
        Tokenizer {
            input,
            csv: csv_core::ReaderBuilder::new()
                .terminator(csv_core::Terminator::Any(b'\n'))
                .build(),
            buf: vec![0; READ_BUFFER],
            pos: 0,
            len: 0,
            eof: false,
            started: false,
            record: vec![0; 4096],
            ends: vec![0; 128],
            record_len: 0,
            fields: 0,
        }
    }

    /// Read more after the unread data (moved to the front).
    fn fill(&mut self) -> io::Result<()> {
        if self.pos > 0 {
            self.buf.copy_within(self.pos..self.len, 0);
            self.len -= self.pos;
            self.pos = 0;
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
            // csv-core strips a byte-order mark from its first input too; this call, which has
            // no room for output and so consumes nothing, keeps it from stripping a second one.
            self.csv.read_record(b",", &mut [], &mut []);
            self.started = true;
        }
        loop {
            let next = self.read_one()?;
            if let Next::Record(_) = next {
                if self.fields == 1 && self.row().field(0).trim_ascii().is_empty() {
                    continue;
                }
            }
            return Ok(next);
        }
    }

    /// Read one record, blank or not.
    fn read_one(&mut self) -> io::Result<Next> {
        // Empty lines: skipped here, where they are counted, so the record's line is known.
        loop {
            if self.pos >= self.len {
                if self.eof {
                    return Ok(Next::End);
                }
                self.fill()?;
                continue;
            }
            match self.buf[self.pos..self.len]
                .iter()
                .position(|&c| c != b'\n')
            {
                Some(k) => {
                    self.csv.set_line(self.csv.line() + k as u64);
                    self.pos += k;
                    break;
                }
                None => {
                    self.csv
                        .set_line(self.csv.line() + (self.len - self.pos) as u64);
                    self.pos = self.len;
                }
            }
        }
        let line = self.csv.line();
        let mut consumed = 0;
        self.record_len = 0;
        self.fields = 0;
        loop {
            if self.record_len == self.record.len() {
                self.record.resize(self.record.len() * 2, 0);
            }
            if self.fields == self.ends.len() {
                self.ends.resize(self.ends.len() * 2, 0);
            }
            let at_end = self.pos >= self.len;
            if at_end && !self.eof {
                if consumed >= MAX_ROW_BYTES {
                    return Ok(Next::TooLong(line));
                }
                self.fill()?;
                continue;
            }
            // At the end of the input, a line break ends the record unless a quoted field is
            // still open (then it is field text and the record is not complete).
            let input = if at_end {
                &b"\n"[..]
            } else {
                &self.buf[self.pos..self.len]
            };
            let (result, nin, nout, nends) = self.csv.read_record(
                input,
                &mut self.record[self.record_len..],
                &mut self.ends[self.fields..],
            );
            self.record_len += nout;
            self.fields += nends;
            if !at_end {
                self.pos += nin;
                consumed += nin;
            }
            match result {
                csv_core::ReadRecordResult::Record => return Ok(Next::Record(line)),
                csv_core::ReadRecordResult::InputEmpty if at_end => {
                    return Ok(Next::Unterminated(line))
                }
                csv_core::ReadRecordResult::End => return Ok(Next::End),
                _ => {}
            }
        }
    }

    /// The current record.
    pub(crate) fn row(&self) -> RowView<'_> {
        RowView {
            record: &self.record[..self.record_len],
            ends: &self.ends[..self.fields],
        }
    }
}

/// One record split into fields: the fields' bytes back to back, and where each ends.
#[derive(Clone, Copy)]
pub(crate) struct RowView<'a> {
    pub(crate) record: &'a [u8],
    pub(crate) ends: &'a [usize],
}

impl<'a> RowView<'a> {
    pub(crate) fn field_count(&self) -> usize {
        self.ends.len()
    }

    #[inline]
    fn range(&self, i: usize) -> std::ops::Range<usize> {
        let start = if i == 0 { 0 } else { self.ends[i - 1] };
        start..self.ends[i]
    }

    /// The bytes of field `i`.
    pub(crate) fn field(&self, i: usize) -> &'a [u8] {
        &self.record[self.range(i)]
    }

    /// The record as text, when it is valid UTF-8 (one check per row instead of one per
    /// field).
    pub(crate) fn text(&self) -> Option<&'a str> {
        std::str::from_utf8(self.record).ok()
    }

    /// Field `i` as text, given [`RowView::text`] (`None` if it is not valid UTF-8).
    #[inline]
    pub(crate) fn field_text(&self, i: usize, text: Option<&'a str>) -> Option<&'a str> {
        // A field of a valid record is valid on its own unless a character straddles two
        // fields; then the slice fails and the field alone is checked.
        if let Some(field) = text.and_then(|t| t.get(self.range(i))) {
            return Some(field);
        }
        std::str::from_utf8(self.field(i)).ok()
    }
}
