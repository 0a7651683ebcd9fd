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
