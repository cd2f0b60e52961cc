//! OpenFOAM: case writer, runner and result reader.
//!
//! [`Condition`] names a wind condition; [`CaseSet`] sizes the domain from
//! the city [`Surface`] and writes the shared mesh case plus one case per
//! condition; [`run`] meshes once and solves with the convergence [`gate`];
//! [`read`] parses polyMesh and fields (ASCII/binary, gzip, decomposed) and
//! [`resample`] puts them on the voxel grid. Reading is separate from running.

pub mod abl;
mod case;
mod condition;
mod dicts;
mod error;
pub mod foamfile;
pub mod gate;
mod geometry;
pub mod read;
pub mod resample;
pub mod run;
mod spec;
pub mod stop;
pub mod winds;

pub use condition::{Condition, DIRECTIONS_DEG, SPEEDS_MS};
pub use error::FoamError;
pub use geometry::{write_boxes_obj, Surface};
pub use spec::{
    inflow_turbulence, roles, Blockage, CaseSet, Domain, Inflow, Margins, Preset, PresetParams, Role, KAPPA,
    MESH_CASE, REFINE_RATIO,
};
