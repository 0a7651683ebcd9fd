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
//! kind of flat buffers; [`RowFormatter`] formats rows into a byte buffer without I/O, for
//! callers that format blocks on several threads and write them in order. [`AtomicOutput`]
//! writes a regular file through a temporary file beside it, renamed into place only on
//! [`AtomicOutput::commit`], so a failed run leaves no output and never clobbers an existing
//! file; a device, FIFO, socket or open descriptor is written in place (see [`AtomicOutput`]).
//!
//! Converting numbers is most of the cost of reading. To spread it over threads, split reading
//! in two: [`TrajectoryReader::read_raw_chunk`] (sequential, cheap) splits rows into fields in
//! a [`RawChunk`] of owned bytes, and [`RawChunk::parse`] (on any thread) converts it into a
//! [`Chunk`], with the same checks and error messages as [`TrajectoryReader::read_chunk`].
//!
//! ```no_run
//! use rigidtree_trajectory::*;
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

mod chunk;
mod error;
mod layout;
mod memory;
mod output;
mod reader;
mod tokenizer;
mod writer;

pub use chunk::Chunk;
pub use error::{Error, Result};
pub use layout::{Layout, Request};
pub use memory::{
    read_trajectory, read_trajectory_from, write_trajectory, write_trajectory_to, Trajectory,
};
pub use output::AtomicOutput;
pub use reader::{RawChunk, TrajectoryReader};
pub use writer::{NotFinite, OutputLayout, RowFormatter, TrajectoryWriter};

use std::path::Path;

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
