//! Whole trajectories in memory: [`Trajectory`], [`read_trajectory`], [`write_trajectory`].
use crate::error::{Error, Result};
use crate::layout::Wanted;
use crate::output::AtomicOutput;
use crate::reader::{open_input, TrajectoryReader};
use crate::writer::{OutputLayout, TrajectoryWriter};
use crate::{CONTACTS, ROOT, TIME};
use std::collections::HashMap;
use std::io::{Read, Write};
use std::path::Path;

/// A whole trajectory in memory: every numeric column by name.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Trajectory {
    /// The `time` column, if any.
    pub time: Option<Vec<f64>>,
    /// The `root` column, if any.
    pub root: Option<Vec<String>>,
    /// The `contacts` column, if any: per row the field as written, frame names separated by
    /// `+` (see [`contact_frames`](crate::contact_frames)).
    pub contacts: Option<Vec<String>>,
    /// The numeric column names (every column but `time`, `root` and `contacts`), in file
    /// order.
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
        } else if let Some(c) = &self.contacts {
            c.len()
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
        contacts: layout.has_contacts.then(Vec::new),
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
        if let Some(contacts) = &mut trajectory.contacts {
            contacts.extend((0..chunk.rows()).map(|r| chunk.contacts(r).unwrap_or("").to_owned()));
        }
    }
    Ok(trajectory)
}

/// Write a whole trajectory to `path` atomically (`-` is standard output): `time`, `root`,
/// `contacts`, then the numeric columns.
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
        if seen_as == TIME || seen_as == ROOT || seen_as == CONTACTS {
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
        .with_root(trajectory.root.is_some())
        .with_contacts(trajectory.contacts.is_some());
    let mut writer = TrajectoryWriter::new(out, name, layout)?;
    writer.write_rows_with_contacts(
        rows,
        trajectory.time.as_deref(),
        trajectory.root.as_deref(),
        trajectory.contacts.as_deref(),
        &[&trajectory.data],
    )?;
    writer.finish()
}
