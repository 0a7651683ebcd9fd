#![doc = include_str!("../README.md")]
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
/// Name of the optional per-row contacts column.
pub const CONTACTS: &str = "contacts";
/// The separator of the frame names in a `contacts` field (`R_FOOT+L_FOOT`): a character that
/// needs no CSV quoting.
pub const CONTACT_SEPARATOR: char = '+';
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

/// The frame names of a `contacts` field, white space around each removed: none for an empty
/// field, `["R_FOOT", "L_FOOT"]` for `R_FOOT+L_FOOT`. An empty name (`R_FOOT++L_FOOT`, a
/// leading or trailing `+`) is passed as `""`: the caller decides what that means.
pub fn contact_frames(field: &str) -> impl Iterator<Item = &str> + '_ {
    let field = field.trim_ascii();
    field
        .split(CONTACT_SEPARATOR)
        .map(str::trim_ascii)
        .take(if field.is_empty() { 0 } else { usize::MAX })
}

/// The `contacts` field of a list of frame names: `R_FOOT+L_FOOT`.
pub fn contacts_field<N: AsRef<str>>(frames: &[N]) -> String {
    let mut field = String::new();
    for (k, name) in frames.iter().enumerate() {
        if k > 0 {
            field.push(CONTACT_SEPARATOR);
        }
        field.push_str(name.as_ref());
    }
    field
}
