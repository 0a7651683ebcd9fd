//! Walking pattern generation (Kajita's cart-table ZMP preview control).
pub mod preview;
