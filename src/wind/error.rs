//! Errors of the wind-asset layer: every variant names the file and, where it
//! applies, the dataset or attribute and what was expected.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum WindError {
    // The cause is part of the message (not a `#[source]`), so `{:#}` chains
    // in the CLI do not print it twice.
    #[error("{path}: HDF5 error while {action}: {cause}")]
    Hdf5 { path: PathBuf, action: String, cause: hdf5::Error },
    #[error("{path}: {cause}")]
    Io { path: PathBuf, cause: std::io::Error },
    #[error("{path}: attribute `schema` is {found:?}, expected {expected:?}")]
    Schema { path: PathBuf, found: String, expected: String },
    #[error("{path}: missing {what} `{name}`")]
    Missing { path: PathBuf, what: &'static str, name: String },
    #[error("{path}: `{field}` has shape {found:?}, expected {expected:?}")]
    Shape { path: PathBuf, field: String, expected: Vec<usize>, found: Vec<usize> },
    #[error("{path}: `{field}` is invalid: {reason}")]
    Invalid { path: PathBuf, field: String, reason: String },
    #[error(
        "{path}: wind field `{name}` is not converged ({criterion}, {iterations} iterations); \
         pass --allow-unconverged (CLI) or allow_unconverged=True (Python) to use it anyway"
    )]
    Unconverged { path: PathBuf, name: String, criterion: String, iterations: u64 },
    #[error("wind field `{field}` has {found} values, the grid has {expected} cells")]
    FieldLength { field: String, expected: usize, found: usize },
}
