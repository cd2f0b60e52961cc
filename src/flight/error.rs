//! Errors of the flight stage: only configuration and scene construction can
//! fail; once built, environments and planners cannot.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum FlightError {
    #[error("cannot read config {path}: {source}")]
    ReadConfig { path: PathBuf, source: std::io::Error },
    #[error("config {path}: {message}")]
    ParseConfig { path: PathBuf, message: String },
    #[error("config {path}: field `{field}` = {found}, expected {expected}")]
    InvalidConfig { path: PathBuf, field: String, found: String, expected: String },
    #[error("scene: {what} has length {found}, expected {expected} (one value per grid cell)")]
    ArrayLength { what: String, found: usize, expected: usize },
    #[error("scene {index}: grid {found:?} differs from the first scene's grid {expected:?}")]
    GridMismatch { index: usize, found: Box<crate::Grid>, expected: Box<crate::Grid> },
    #[error("OD pair {what}: cell {cell:?} {problem}")]
    BadOdCell { what: String, cell: [usize; 3], problem: String },
    #[error("{0}")]
    Empty(String),
    #[error(transparent)]
    Wind(Box<crate::wind::WindError>),
    #[error(transparent)]
    City(Box<crate::city::CityError>),
    #[error("OD set {path} and wind asset {wind} are on different grids: {difference}")]
    OdGridMismatch { path: PathBuf, wind: PathBuf, difference: String },
    #[error("wind asset {path} and wind asset {first} are on different grids: {difference}")]
    AssetGridMismatch { path: PathBuf, first: PathBuf, difference: String },
    #[error("action {0} is out of range, expected 0..27")]
    InvalidAction(i64),
    #[error("got {found} actions for {expected} environments")]
    ActionCount { found: usize, expected: usize },
    #[error("buffer `{what}` has length {found}, expected {expected}")]
    BufferLength { what: &'static str, found: usize, expected: usize },
    #[error("step called on a finished episode; call reset first")]
    EpisodeOver,
    #[error("wind scale {0}: expected a finite factor > 0")]
    WindScale(f64),
    #[error("field index {found} out of range, the world has {n} scenes")]
    FieldIndex { found: usize, n: usize },
}

impl From<crate::wind::WindError> for FlightError {
    fn from(e: crate::wind::WindError) -> Self {
        FlightError::Wind(Box::new(e))
    }
}

impl From<crate::city::CityError> for FlightError {
    fn from(e: crate::city::CityError) -> Self {
        FlightError::City(Box::new(e))
    }
}
