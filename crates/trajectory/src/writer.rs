//! [`TrajectoryWriter`] and [`RowFormatter`]: rows into CSV text.
use crate::chunk::Chunk;
use crate::error::{Error, Result};
use crate::{column_name, ROOT, TIME};
use std::io::Write;

const IO_BUFFER: usize = 64 * 1024;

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

/// A value the writer refused: the header index of its column and the value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NotFinite {
    /// Index into [`OutputLayout::header`].
    pub column: usize,
    /// The value (NaN or ±infinity).
    pub value: f64,
}

/// Formats rows of an [`OutputLayout`] into a byte buffer, with no I/O: the text
/// [`TrajectoryWriter`] writes, for callers that format blocks of rows on several threads
/// and write them in order themselves (the header is [`RowFormatter::header`]).
#[derive(Clone)]
pub struct RowFormatter {
    layout: OutputLayout,
    number: ryu::Buffer,
}

impl std::fmt::Debug for RowFormatter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RowFormatter")
            .field("layout", &self.layout)
            .finish_non_exhaustive()
    }
}

impl RowFormatter {
    /// A formatter of rows of `layout`.
    pub fn new(layout: OutputLayout) -> RowFormatter {
        RowFormatter {
            layout,
            number: ryu::Buffer::new(),
        }
    }

    /// The layout being formatted.
    pub fn layout(&self) -> &OutputLayout {
        &self.layout
    }

    /// Append the header row (with its line break) to `buf`.
    pub fn header(&self, buf: &mut Vec<u8>) {
        for (i, column) in self.layout.header().iter().enumerate() {
            if i > 0 {
                buf.push(b',');
            }
            push_text(buf, column);
        }
        buf.push(b'\n');
    }

    /// Append one row (with its line break) to `buf`: `time` and `root` where the layout has
    /// those columns (ignored otherwise), then `values[k]`, the `dof` values of quantity `k`.
    /// Numbers are written in the shortest form that reads back to the same bits; a NaN or
    /// infinite value leaves `buf` as it was and is returned.
    ///
    /// # Panics
    /// If `values` does not hold one slice of `dof` values per quantity, or `time` or `root`
    /// is missing for a layout that has it (callers check shapes once per block).
    #[inline]
    pub fn format_row(
        &mut self,
        buf: &mut Vec<u8>,
        time: Option<f64>,
        root: Option<&str>,
        values: &[&[f64]],
    ) -> std::result::Result<(), NotFinite> {
        let start = buf.len();
        let mut column = 0;
        if self.layout.time {
            let t = time.expect("a time value for the time column");
            if let Err(e) = self.push_number(buf, t, column) {
                buf.truncate(start);
                return Err(e);
            }
            column += 1;
        }
        if self.layout.root {
            if column > 0 {
                buf.push(b',');
            }
            push_text(buf, root.expect("a root name for the root column"));
            column += 1;
        }
        assert_eq!(
            values.len(),
            self.layout.quantities.len(),
            "one value slice per quantity"
        );
        for group in values {
            assert_eq!(group.len(), self.layout.width, "dof values per quantity");
            for &v in *group {
                if let Err(e) = self.push_number(buf, v, column) {
                    buf.truncate(start);
                    return Err(e);
                }
                column += 1;
            }
        }
        buf.push(b'\n');
        Ok(())
    }

    #[inline(always)]
    fn push_number(
        &mut self,
        buf: &mut Vec<u8>,
        v: f64,
        column: usize,
    ) -> std::result::Result<(), NotFinite> {
        if column > 0 {
            buf.push(b',');
        }
        if !v.is_finite() {
            return Err(NotFinite { column, value: v });
        }
        buf.extend_from_slice(self.number.format_finite(v).as_bytes());
        Ok(())
    }
}

/// Writes an output trajectory row by row or block by block, buffering internally.
///
/// After an error the output is incomplete (possibly ending in a partial row): drop it (an
/// [`AtomicOutput`](crate::AtomicOutput) on a regular file then leaves nothing behind).
pub struct TrajectoryWriter<W: Write> {
    out: W,
    file: String,
    format: RowFormatter,
    /// The line the next row goes to.
    line: u64,
    buf: Vec<u8>,
}

impl<W: Write> TrajectoryWriter<W> {
    /// Write the header of `layout` to `out`. `name` is the file name shown in errors (`-` is
    /// shown as `<stdout>`).
    pub fn new(out: W, name: &str, layout: OutputLayout) -> Result<Self> {
        let name = if name == "-" { "<stdout>" } else { name };
        if layout.header().is_empty() {
            return Err(Error::invalid(name, "an output needs at least one column"));
        }
        let mut writer = TrajectoryWriter {
            out,
            file: name.to_owned(),
            format: RowFormatter::new(layout),
            line: 1,
            buf: Vec::with_capacity(IO_BUFFER + 4096),
        };
        writer.format.header(&mut writer.buf);
        writer.line += 1;
        writer.maybe_flush()?;
        Ok(writer)
    }

    /// The layout being written.
    pub fn layout(&self) -> &OutputLayout {
        &self.format.layout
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
        let layout = &self.format.layout;
        let (width, has_time, has_root) = (layout.width, layout.time, layout.root);
        let mut row_values: Vec<&[f64]> = Vec::with_capacity(values.len());
        for row in 0..rows {
            row_values.clear();
            row_values.extend(values.iter().map(|g| &g[row * width..(row + 1) * width]));
            let t = if has_time { time.map(|t| t[row]) } else { None };
            let r = if has_root {
                root.map(|r| r.get(row))
            } else {
                None
            };
            if let Err(e) = self.format.format_row(&mut self.buf, t, r, &row_values) {
                return Err(Error::WriteNotFinite {
                    file: self.file.clone(),
                    line: self.line,
                    column: self.format.layout.header()[e.column].to_owned(),
                    value: e.value,
                });
            }
            // Quoted line breaks in a root name move the line count on.
            if let Some(name) = r {
                self.line += name.bytes().filter(|&b| b == b'\n').count() as u64;
            }
            self.line += 1;
            self.maybe_flush()?;
        }
        Ok(())
    }

    fn check_shapes(
        &self,
        rows: usize,
        time: Option<&[f64]>,
        root: Option<Roots>,
        values: &[&[f64]],
    ) -> Result<()> {
        let file = &self.file;
        let layout = &self.format.layout;
        if layout.time {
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
        if layout.root {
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
        if values.len() != layout.quantities.len() {
            return Err(Error::invalid(
                file,
                format!(
                    "{} value buffers given, the layout has {} quantities",
                    values.len(),
                    layout.quantities.len()
                ),
            ));
        }
        for (k, group) in values.iter().enumerate() {
            if group.len() != rows * layout.width {
                return Err(Error::invalid(
                    file,
                    format!(
                        "value buffer {k} has {} values, expected {rows} rows × {} = {}",
                        group.len(),
                        layout.width,
                        rows * layout.width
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

    /// Flush and return the underlying writer (e.g. an [`AtomicOutput`](crate::AtomicOutput)
    /// to commit).
    pub fn finish(mut self) -> Result<W> {
        self.flush()?;
        Ok(self.out)
    }
}
