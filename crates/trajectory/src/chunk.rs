//! [`Chunk`]: a block of rows as flat buffers, reused from block to block.
use crate::layout::Layout;
use std::collections::HashMap;

/// A block of consecutive rows as plain buffers, filled by [`TrajectoryReader::read_chunk`] and
/// reused from chunk to chunk (its buffers keep their capacity).
///
/// Per quantity (in [`Layout::quantities`] order) one flat row-major buffer of
/// `rows × dof` values in model joint order: joint `j` of row `r` is `values(k)[r * dof + j]`.
#[derive(Debug, Clone, Default)]
pub struct Chunk {
    pub(crate) rows: usize,
    pub(crate) width: usize,
    pub(crate) has_time: bool,
    pub(crate) has_root: bool,
    pub(crate) time: Vec<f64>,
    pub(crate) lines: Vec<u64>,
    pub(crate) values: Vec<Vec<f64>>,
    pub(crate) root_index: Vec<u32>,
    pub(crate) root_names: Vec<String>,
    pub(crate) root_lookup: HashMap<String, u32>,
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
    pub(crate) fn truncate_to_rows(&mut self) {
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
