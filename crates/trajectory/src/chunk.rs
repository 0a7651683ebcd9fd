//! [`Chunk`]: a block of rows as flat buffers, reused from block to block.
use crate::layout::{common_width, Layout};
use std::collections::HashMap;

/// A block of consecutive rows as plain buffers, filled by [`TrajectoryReader::read_chunk`] and
/// reused from chunk to chunk (its buffers keep their capacity).
///
/// Per quantity (in [`Layout::quantities`] order) one flat row-major buffer of
/// `rows × width(k)` values in model order: coordinate `j` of row `r` is
/// `values(k)[r * width(k) + j]`.
#[derive(Debug, Clone, Default)]
pub struct Chunk {
    pub(crate) rows: usize,
    pub(crate) widths: Vec<usize>,
    pub(crate) has_time: bool,
    pub(crate) has_root: bool,
    pub(crate) has_contacts: bool,
    pub(crate) time: Vec<f64>,
    pub(crate) lines: Vec<u64>,
    pub(crate) values: Vec<Vec<f64>>,
    pub(crate) root_index: Vec<u32>,
    pub(crate) root_names: Vec<String>,
    pub(crate) root_lookup: HashMap<String, u32>,
    pub(crate) contacts: Interned,
}

/// A text column stored as one index per row into its distinct values.
#[derive(Debug, Clone, Default)]
pub(crate) struct Interned {
    pub(crate) index: Vec<u32>,
    pub(crate) names: Vec<String>,
    lookup: HashMap<String, u32>,
}

impl Interned {
    fn clear(&mut self) {
        self.index.clear();
        self.names.clear();
        self.lookup.clear();
    }

    pub(crate) fn push(&mut self, text: &str) {
        if let Some(&last) = self.index.last() {
            if self.names[last as usize] == text {
                self.index.push(last);
                return;
            }
        }
        let index = match self.lookup.get(text) {
            Some(&i) => i,
            None => {
                let i = u32::try_from(self.names.len()).expect("too many distinct values");
                self.names.push(text.to_owned());
                self.lookup.insert(text.to_owned(), i);
                i
            }
        };
        self.index.push(index);
    }

    pub(crate) fn get(&self, row: usize) -> &str {
        &self.names[self.index[row] as usize]
    }
}

impl Chunk {
    /// An empty chunk shaped for `layout`, with room for `capacity` rows.
    pub fn new(layout: &Layout, capacity: usize) -> Chunk {
        let mut chunk = Chunk::default();
        chunk.reset(layout, capacity);
        chunk
    }

    /// Empty the chunk and shape it for `layout`, keeping the buffers' capacity.
    pub(crate) fn reset(&mut self, layout: &Layout, capacity: usize) {
        self.rows = 0;
        self.widths.clone_from(&layout.widths);
        self.has_time = layout.has_time;
        self.has_root = layout.has_root;
        self.has_contacts = layout.has_contacts;
        self.contacts.clear();
        self.time.clear();
        self.lines.clear();
        self.root_index.clear();
        self.root_names.clear();
        self.root_lookup.clear();
        self.values.resize_with(layout.quantities.len(), Vec::new);
        for (v, &w) in self.values.iter_mut().zip(&layout.widths) {
            v.clear();
            v.reserve(capacity * w);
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
    pub(crate) fn truncate_to_rows(&mut self) {
        let rows = self.rows;
        for (v, &w) in self.values.iter_mut().zip(&self.widths) {
            v.truncate(rows * w);
        }
        self.time.truncate(rows);
        self.root_index.truncate(rows);
        self.contacts.index.truncate(rows);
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

    /// Values per row of every quantity, when they all have the same number (a fixed-base
    /// model: the number of joints); see [`Chunk::width`] otherwise.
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

    /// The number of quantities.
    pub fn quantities(&self) -> usize {
        self.values.len()
    }

    /// The time of every row, if the file has a `time` column.
    pub fn time(&self) -> Option<&[f64]> {
        self.has_time.then_some(&self.time[..])
    }

    /// All values of quantity `quantity` (index into [`Layout::quantities`]),
    /// `rows × width(quantity)` row-major in model order.
    pub fn values(&self, quantity: usize) -> &[f64] {
        &self.values[quantity]
    }

    /// The values of quantity `quantity` in row `row`, in model joint order.
    pub fn row(&self, quantity: usize, row: usize) -> &[f64] {
        let w = self.widths[quantity];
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

    /// The `contacts` field of row `row` (white space around it removed), if the file has a
    /// `contacts` column: frame names separated by [`CONTACT_SEPARATOR`](crate::CONTACT_SEPARATOR),
    /// `""` for none; split it with [`contact_frames`](crate::contact_frames).
    pub fn contacts(&self, row: usize) -> Option<&str> {
        self.has_contacts.then(|| self.contacts.get(row))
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

    pub(crate) fn push_root(&mut self, name: &str) {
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
