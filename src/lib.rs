//! teevtol: energy/time-balanced eVTOL path planning across city-scale CFD
//! wind fields.
//!
//! The pipeline, dependencies pointing one way:
//! [`city`] (OSM → OBJ → voxel mask, obstacle distances, OD sets) →
//! [`foam`] (OpenFOAM case writer, runner, field reader) →
//! [`wind`] (voxel wind tensors, HDF5 assets) →
//! [`flight`] (energy model and the POMDP environment) →
//! [`plan`] (Dijkstra, Pareto fronts) and [`policy`] (ONNX policies via ort) →
//! [`report`] (tables, statistics). The CLI in `main.rs`/`cli` is the only glue.

pub mod city;
pub mod flight;
pub mod foam;
pub mod grid;
pub mod plan;
pub mod policy;
pub mod report;
pub mod util;
pub mod wind;

pub use grid::Grid;
