//! Voxel wind tensors and their HDF5 assets (schema `teevtol-wind/1`).
//!
//! [`WindField`] is the in-memory tensor; [`write_asset`] / [`read_asset`]
//! move it to and from `assets/winds/<NAME>.h5` (layout in `asset.rs` and
//! DESIGN.md); [`WindError`] says what went wrong, naming file and field.

mod asset;
mod error;
mod field;
mod h5ds;
mod h5file;
mod vti;

pub use asset::{
    has_dimension_scales, read_asset, read_header, write_asset, AssetHeader, Compression, WriteOptions,
    SCHEMA,
};
pub use error::WindError;
pub use field::{require_converged, WindField, WindMeta};
pub use vti::write_vti;
