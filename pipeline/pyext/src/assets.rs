//! `World.from_assets`: the crate's asset loader, wrapped.

use std::path::{Path, PathBuf};

use pyo3::PyResult;
use teevtol::flight::{load_world, FlightConfig, OdPair};
use teevtol::wind::{read_header, require_converged};

use crate::{value_err, NamedPair, PyWorld, Recipe};

pub(crate) fn load(
    wind_paths: &[PathBuf],
    od: &Path,
    config: FlightConfig,
    allow_unconverged: bool,
) -> PyResult<PyWorld> {
    // The one convergence rule (wind::require_converged), on the headers
    // before any field is read.
    for p in wind_paths {
        let h = read_header(p).map_err(value_err)?;
        require_converged(p, &h.meta, allow_unconverged).map_err(value_err)?;
    }
    let aw = load_world(wind_paths, od, &config.energy).map_err(value_err)?;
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
