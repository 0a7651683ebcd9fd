//! HOAP-3 humanoid: models, trajectory generators, the authors' recorded data.
pub mod contacts;
pub mod dance;
pub mod models;
pub mod seed_data;
pub mod spline;
pub mod trajectory;
pub mod walk;

/// The README's Rust examples, compiled and run as doctests.
#[doc = include_str!("../../../README.md")]
#[cfg(doctest)]
pub struct ReadmeDoctests;
