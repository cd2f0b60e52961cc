//! `World.from_assets`: the crate's asset loader, wrapped.

use std::path::{Path, PathBuf};

use pyo3::PyResult;
use teevtol::flight::{load_world_with, FlightConfig, LoadOptions, OdPair};

use crate::{value_err, NamedPair, PyWorld, Recipe};

pub(crate) fn load(
    wind_paths: &[PathBuf],
    od: &Path,
    config: FlightConfig,
    allow_unconverged: bool,
) -> PyResult<PyWorld> {
    // The one loader applies the one convergence rule (wind::require_converged).
    let options = LoadOptions { allow_unconverged };
    let aw = load_world_with(wind_paths, od, &config.energy, &options).map_err(value_err)?;
    let eval_pairs = aw
        .od
        .eval
        .iter()
        .map(|e| NamedPair {
            name: e.name.clone(),
            class: serde_json::to_value(e.class)
                .ok()
                .and_then(|v| v.as_str().map(str::to_owned))
                .unwrap_or_default(),
            pair: OdPair { origin: e.origin, dest: e.dest },
            distance_m: e.distance_m,
        })
        .collect();
    // The files were just read, so they exist and canonicalize.
    let absolute = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_owned());
    let recipe = Recipe::Assets {
        wind_paths: wind_paths.iter().map(|p| absolute(p)).collect(),
        od: absolute(od),
        allow_unconverged,
    };
    Ok(PyWorld { world: aw.world, config, eval_pairs, recipe })
}
