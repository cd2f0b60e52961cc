//! OpenFOAM: case writer, runner and result reader.
//!
//! [`Condition`] names a wind condition; [`CaseSet`] sizes the domain from
//! the city [`Surface`] and writes the shared mesh case plus one case per
//! condition; the runner (`run`) meshes once, solves and gates convergence;
//! the reader (`read`) parses polyMesh and fields (ASCII/binary, gzip,
//! decomposed) and [`resample`] puts them on the voxel grid.

mod case;
mod condition;
mod dicts;
mod error;
mod geometry;

pub use case::{inflow_turbulence, roles, CaseSet, Domain, Preset, PresetParams, Role, MESH_CASE};
pub use condition::{Condition, DIRECTIONS_DEG, SPEEDS_MS};
pub use error::FoamError;
pub use geometry::{solid_mask, write_boxes_obj, Surface};
