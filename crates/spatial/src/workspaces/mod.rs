//! The buffers that algorithms keep in [`Data`](crate::Data), one struct per family of
//! algorithms and one field of `Data` each. They live below `data` (beside `model`) so that
//! `data` needs nothing from `algorithms` (tests/module_graph.rs); each algorithm's file holds
//! the code and the accessors (`impl Data`).
pub(crate) mod centroidal;
pub(crate) mod contact_derivatives;
pub(crate) mod contacts;
pub(crate) mod derivatives;
