//! Library half of the `rigidtree` command line: the trajectory CSV contract and the batch driver,
//! shared with the Python module.
pub mod trajectory_csv;
