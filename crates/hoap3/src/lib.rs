//! HOAP-3 humanoid: models, trajectory generators, the authors' recorded data.
pub mod models;
pub mod seed_data;
pub mod walk;
