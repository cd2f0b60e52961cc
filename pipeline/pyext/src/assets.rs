//! `World.from_assets`: the crate's asset loader, wrapped.

use std::path::PathBuf;

use pyo3::PyResult;
use teevtol::flight::{load_world, FlightConfig, OdPair};

use crate::{value_err, NamedPair, PyWorld};

pub(crate) fn load(wind_paths: &[String], od: &str, config: FlightConfig) -> PyResult<PyWorld> {
    let paths: Vec<PathBuf> = wind_paths.iter().map(PathBuf::from).collect();
    let aw = load_world(&paths, od.as_ref(), &config.energy).map_err(value_err)?;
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
    Ok(PyWorld { world: aw.world, config, eval_pairs })
}
