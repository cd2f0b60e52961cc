//! The eVTOL energy model and the POMDP environment (single and batched).
//!
//! - [`EnergyConfig`] / [`EnergyModel::move_cost`]: THE energy and time of a
//!   move; the planners, bindings and ONNX evaluation call it too.
//! - [`FlightConfig`] (`[energy]` + `[env]`): every knob, TOML or JSON.
//! - [`Scene`] (one wind field + obstacle distances) and [`World`] (scenes on
//!   one grid + energy model + OD pools).
//! - [`FlightEnv`] (one episode) and [`BatchEnv`] (N in parallel, training
//!   or evaluation mode), both on the step rule in `episode.rs` and on its
//!   end-of-episode rule ([`Progress`]: curriculum record and shaping bonus).
//!
//! Invariants: pure (no IO besides [`FlightConfig::load`] and [`load_world`],
//! which call the `wind` and `city` readers), deterministic for
//! a seed, no allocation per step in training mode.

mod actions;
mod assets;
mod batch;
mod config;
mod curriculum;
mod energy;
mod env;
mod episode;
mod error;
pub mod obs;
mod path;
mod rng;
mod scene;
pub mod synthetic;

pub use actions::{
    action_index, action_offset, legal_action_mask, move_actions, write_mask_bytes, ACTION_OFFSETS,
    ALL_ACTIONS_MASK, N_ACTIONS, STAY_ACTION,
};
pub use assets::{load_world, load_world_with, pools_of, AssetWorld, LoadOptions};
pub use batch::{Autoreset, BatchEnv, CauseCounts, EvalEpisode, StepBuffers};
pub use config::{CurriculumConfig, EnvConfig, FlightConfig, RewardConfig, Strategy};
pub use curriculum::{Curriculum, OdDraw, OdPools, ShapingTable, STAGE_NAMES};
pub use energy::{move_wind, AirspeedLimit, EnergyConfig, EnergyMode, EnergyModel, MoveCost};
pub use env::{FlightEnv, Transition};
pub use episode::{strategy_cost, EpisodeInfo, Progress, Termination};
pub use error::FlightError;
pub use obs::{
    obs_bounds, obs_bounds_of, obs_dim, OBS_DIM, OBS_DIM_MAX, OBS_DIM_V2, OBS_DIM_V3, OBS_DIM_V4, OBS_NAMES,
    OBS_VERSION, OBS_VERSIONS,
};
pub use path::PathRecord;
pub use scene::{Scene, World};
