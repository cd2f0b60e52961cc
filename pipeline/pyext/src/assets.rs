//! `World.from_assets`: the crate's asset loader, wrapped.

use std::path::{Path, PathBuf};

use pyo3::PyResult;
use teevtol::flight::{load_world_with, FlightConfig, LoadOptions};

use crate::{value_err, PyWorld, Recipe};

pub(crate) fn load(
    wind_paths: &[PathBuf],
    od: &Path,
    config: FlightConfig,
    allow_unconverged: bool,
    wind_scales: Vec<f64>,
) -> PyResult<PyWorld> {
    // The one loader applies the one convergence rule (wind::require_converged).
    let options = LoadOptions { allow_unconverged, wind_scales };
    let aw = load_world_with(wind_paths, od, &config.energy, &options).map_err(value_err)?;
    let eval_pairs = aw.od.eval.clone();
    // The files were just read, so they exist and canonicalize.
    let absolute = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_owned());
    let recipe = Recipe::Assets {
        wind_paths: wind_paths.iter().map(|p| absolute(p)).collect(),
        od: absolute(od),
        allow_unconverged,
        wind_scales: options.wind_scales,
    };
    Ok(PyWorld { world: aw.world, config, eval_pairs, recipe })
}
