//! Rules of the crate that Python callers need, exported so that Python
//! never restates them: the paper's field lists, the own-objective gap of
//! an evaluated episode, and the effective flight config of a `config=`.

use pyo3::prelude::*;
use pyo3::types::PyDict;

use teevtol::foam::Condition;
use teevtol::report::paper::{self, TABLE1_FIELDS, TABLE2_FIELDS};
use teevtol::report::{EvalRow, Reference};

use crate::{config_from_py, value_err};

/// The effective flight config (defaults, then `config`: None, a dict or a
/// TOML/JSON path; then `strategy`) as JSON, for `teevtol.load_config`.
#[pyfunction]
#[pyo3(signature = (config=None, strategy=None))]
fn load_config_json(config: Option<&Bound<'_, PyAny>>, strategy: Option<&str>) -> PyResult<String> {
    serde_json::to_string(&config_from_py(config, strategy)?).map_err(value_err)
}

/// Gaps of one episode against its Dijkstra references, % (None where
/// undefined: a failed episode or a missing reference), by the rule of
/// `teevtol eval`'s tables: `energy`, `time`, and `own` (the strategy's own
/// objective: energy, time, or for `all` the mean of both).
#[pyfunction]
#[pyo3(signature = (strategy, success, energy_kj, time_s, dijkstra_energy, dijkstra_time))]
fn gap_pct<'py>(
    py: Python<'py>,
    strategy: &str,
    success: bool,
    energy_kj: f64,
    time_s: f64,
    dijkstra_energy: Option<(f64, f64)>,
    dijkstra_time: Option<(f64, f64)>,
) -> PyResult<Bound<'py, PyDict>> {
    let row = EvalRow {
        policy: String::new(),
        strategy: strategy.to_owned(),
        field: String::new(),
        od: String::new(),
        od_class: String::new(),
        success,
        cause: String::new(),
        energy_kj,
        time_s,
        steps: 0,
        path_m: 0.0,
        capped_moves: 0,
        reference: Reference { dijkstra_energy, dijkstra_time, pareto: Vec::new() },
        cells: Vec::new(),
        move_energy_kj: Vec::new(),
        pair_set: String::new(),
        field_class: String::new(),
        mask: String::new(),
        crash: None,
    };
    let d = PyDict::new(py);
    d.set_item("energy", row.energy_gap_pct())?;
    d.set_item("time", row.time_gap_pct())?;
    d.set_item("own", row.own_gap_pct())?;
    Ok(d)
}

/// The paper's short name of an asset name: D090-S08 → D90-8 (other names
/// unchanged), as the report's tables write it.
#[pyfunction]
fn paper_name(field: &str) -> String {
    paper::paper_name(field)
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let conditions: Vec<String> = Condition::all().iter().map(Condition::name).collect();
    m.add("PAPER_FIELDS", conditions)?;
    m.add("TABLE1_FIELDS", TABLE1_FIELDS.to_vec())?;
    m.add("TABLE2_FIELDS", TABLE2_FIELDS.to_vec())?;
    // Where `make pyext` built the wheel from: the last place the Python
    // side looks for the shipped assets (after TEEVTOL_ASSETS and the cwd).
    m.add("SOURCE_ROOT", concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))?;
    m.add_function(wrap_pyfunction!(load_config_json, m)?)?;
    m.add_function(wrap_pyfunction!(gap_pct, m)?)?;
    m.add_function(wrap_pyfunction!(paper_name, m)?)?;
    Ok(())
}
