//! [`TrajectoryWriter`] and [`RowFormatter`]: rows into CSV text.
use crate::chunk::Chunk;
use crate::error::{Error, Result};
use crate::layout::common_width;
use crate::{column_name, CONTACTS, ROOT, TIME};
use std::io::Write;

const IO_BUFFER: usize = 64 * 1024;

/// The columns of an output file: `time` (optional), `root` (optional), `contacts`
/// (optional), then per quantity one column per coordinate in model order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OutputLayout {
    time: bool,
    root: bool,
    contacts: bool,
    quantities: Vec<String>,
    widths: Vec<usize>,
    columns: Vec<String>,
}

impl OutputLayout {
    /// Columns `<quantity>:<joint>`, quantity by quantity, joints in the order given (the same
    /// names for every quantity, as for a fixed-base model; see [`OutputLayout::with_names`]);
    /// no `time`, `root` or `contacts` (see [`OutputLayout::with_time`],
    /// [`OutputLayout::with_root`], [`OutputLayout::with_contacts`]).
    pub fn new<J: AsRef<str>, Q: AsRef<str>>(joints: &[J], quantities: &[Q]) -> OutputLayout {
        let groups: Vec<(&str, &[J])> = quantities.iter().map(|q| (q.as_ref(), joints)).collect();
        OutputLayout::with_names(&groups)
    }

    /// Columns `<quantity>:<name>` for every `(quantity, names)` pair in order, each quantity
    /// with its own coordinate names (see [`Request::with_names`](crate::Request::with_names)).
    pub fn with_names<Q: AsRef<str>, N: AsRef<str>>(groups: &[(Q, &[N])]) -> OutputLayout {
        let columns = groups
            .iter()
            .flat_map(|(q, names)| {
                names
                    .iter()
                    .map(move |n| column_name(q.as_ref(), n.as_ref()))
            })
            .collect();
        OutputLayout {
            time: false,
            root: false,
            contacts: false,
            quantities: groups.iter().map(|(q, _)| q.as_ref().to_owned()).collect(),
            widths: groups.iter().map(|(_, names)| names.len()).collect(),
            columns,
        }
    }

    /// Arbitrary numeric column names, as a single quantity.
    pub fn from_columns<C: AsRef<str>>(columns: &[C]) -> OutputLayout {
        OutputLayout {
            time: false,
            root: false,
            contacts: false,
            quantities: vec![String::new()],
            widths: vec![columns.len()],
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

    /// Whether to write a `contacts` column (after `time` and `root`).
    pub fn with_contacts(mut self, contacts: bool) -> OutputLayout {
        self.contacts = contacts;
        self
    }

    /// Whether a `contacts` column is written.
    pub fn has_contacts(&self) -> bool {
        self.contacts
    }

    /// Whether a `time` column is written.
    pub fn has_time(&self) -> bool {
        self.time
    }

    /// Whether a `root` column is written.
    pub fn has_root(&self) -> bool {
        self.root
    }

    /// Values per row of every quantity, when they all have the same number; see
    /// [`OutputLayout::width`] otherwise.
    ///
    /// # Panics
    /// If the quantities have different widths.
    pub fn dof(&self) -> usize {
        common_width(&self.widths)
    }

    /// Values per row of quantity `quantity`.
    pub fn width(&self, quantity: usize) -> usize {
        self.widths[quantity]
    }

    /// The number of quantities (value buffers per row block).
    pub fn quantities(&self) -> usize {
        self.quantities.len()
    }

    /// The full header row.
    pub fn header(&self) -> Vec<&str> {
        let mut header = Vec::with_capacity(self.columns.len() + 3);
        if self.time {
            header.push(TIME);
        }
        if self.root {
            header.push(ROOT);
        }
        if self.contacts {
            header.push(CONTACTS);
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
    /// those columns (ignored otherwise), then `values[k]`, the `width(k)` values of quantity
    /// `k`. Numbers are written in the shortest form that reads back to the same bits; a NaN
    /// or infinite value leaves `buf` as it was and is returned.
    ///
    /// # Panics
    /// If `values` does not hold one slice of `width(k)` values per quantity, or `time` or
    /// `root` is missing for a layout that has it (callers check shapes once per block), or
    /// the layout has a `contacts` column (see [`RowFormatter::format_row_with_contacts`]).
    #[inline]
    pub fn format_row(
        &mut self,
        buf: &mut Vec<u8>,
        time: Option<f64>,
        root: Option<&str>,
        values: &[&[f64]],
    ) -> std::result::Result<(), NotFinite> {
        self.format_row_with_contacts(buf, time, root, None, values)
    }

    /// [`RowFormatter::format_row`] with the `contacts` field (a `+`-separated list of frame
    /// names, see [`contacts_field`](crate::contacts_field)) where the layout has that column.
    #[inline]
    pub fn format_row_with_contacts(
        &mut self,
        buf: &mut Vec<u8>,
        time: Option<f64>,
        root: Option<&str>,
        contacts: Option<&str>,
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
        if self.layout.contacts {
            if column > 0 {
                buf.push(b',');
            }
            push_text(
                buf,
                contacts.expect("a contacts field for the contacts column"),
            );
            column += 1;
        }
        assert_eq!(
            values.len(),
            self.layout.quantities.len(),
            "one value slice per quantity"
        );
        for (k, group) in values.iter().enumerate() {
            assert_eq!(
                group.len(),
                self.layout.widths[k],
                "width(k) values per quantity k"
            );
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
            None,
            values,
        )
    }

    /// Write `rows` rows from flat buffers: `values[k]` holds `rows × width(k)` values of
    /// quantity `k`, row-major. `time` and `root` (one per row) are required when the layout
    /// has those columns and ignored otherwise.
    pub fn write_rows(
        &mut self,
        rows: usize,
        time: Option<&[f64]>,
        root: Option<&[String]>,
        values: &[&[f64]],
    ) -> Result<()> {
        self.write_block(rows, time, root.map(Roots::Strings), None, values)
    }

    /// [`TrajectoryWriter::write_rows`] with one `contacts` field per row (required when the
    /// layout has that column, ignored otherwise).
    pub fn write_rows_with_contacts(
        &mut self,
        rows: usize,
        time: Option<&[f64]>,
        root: Option<&[String]>,
        contacts: Option<&[String]>,
        values: &[&[f64]],
    ) -> Result<()> {
        self.write_block(
            rows,
            time,
            root.map(Roots::Strings),
            contacts.map(Roots::Strings),
            values,
        )
    }

    /// Write one row per row of `input`, taking `time`, `root` and `contacts` from `input` (as
    /// far as the layout has those columns) and the values from `values` (`values[k]` holds
    /// `input.rows() × width(k)` values of quantity `k`, row-major).
    pub fn write_chunk(&mut self, input: &Chunk, values: &[&[f64]]) -> Result<()> {
        let root = input
            .has_root
            .then(|| Roots::Indexed(&input.root_names, &input.root_index));
        let contacts = input
            .has_contacts
            .then(|| Roots::Indexed(&input.contacts.names, &input.contacts.index));
        self.write_block(input.rows, input.time(), root, contacts, values)
    }

    fn write_block(
        &mut self,
        rows: usize,
        time: Option<&[f64]>,
        root: Option<Roots>,
        contacts: Option<Roots>,
        values: &[&[f64]],
    ) -> Result<()> {
        self.check_shapes(rows, time, root, contacts, values)?;
        let layout = &self.format.layout;
        let (has_time, has_root, has_contacts) = (layout.time, layout.root, layout.contacts);
        let widths = layout.widths.clone();
        let mut row_values: Vec<&[f64]> = Vec::with_capacity(values.len());
        for row in 0..rows {
            row_values.clear();
            row_values.extend(
                values
                    .iter()
                    .zip(&widths)
                    .map(|(g, &w)| &g[row * w..(row + 1) * w]),
            );
            let t = if has_time { time.map(|t| t[row]) } else { None };
            let r = if has_root {
                root.map(|r| r.get(row))
            } else {
                None
            };
            let c = if has_contacts {
                contacts.map(|c| c.get(row))
            } else {
                None
            };
            if let Err(e) =
                self.format
                    .format_row_with_contacts(&mut self.buf, t, r, c, &row_values)
            {
                return Err(Error::WriteNotFinite {
                    file: self.file.clone(),
                    line: self.line,
                    column: self.format.layout.header()[e.column].to_owned(),
                    value: e.value,
                });
            }
            // Quoted line breaks in a root name (or contacts field) move the line count on.
            for text in r.iter().chain(c.iter()) {
                self.line += text.bytes().filter(|&b| b == b'\n').count() as u64;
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
        contacts: Option<Roots>,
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
        for (wanted, given, what, column) in [
            (layout.root, root, "root names", ROOT),
            (layout.contacts, contacts, "contacts fields", CONTACTS),
        ] {
            if !wanted {
                continue;
            }
            let count = match given {
                None => {
                    return Err(Error::invalid(
                        file,
                        format!("no {what} for the {column} column"),
                    ))
                }
                Some(Roots::Strings(s)) => s.len(),
                Some(Roots::Indexed(_, index)) => index.len(),
                Some(Roots::One(_)) => 1,
            };
            if count != rows {
                return Err(Error::invalid(
                    file,
                    format!("{count} {what} for {rows} rows"),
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
        for (k, (group, &width)) in values.iter().zip(&layout.widths).enumerate() {
            if group.len() != rows * width {
                return Err(Error::invalid(
                    file,
                    format!(
                        "value buffer {k} has {} values, expected {rows} rows × {width} = {}",
                        group.len(),
                        rows * width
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
