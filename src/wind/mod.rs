//! Voxel wind tensors and their HDF5 assets (schema `teevtol-wind/1`).

mod field;

pub use field::{WindField, WindMeta};
