//! `teevtol._teevtol`: the Rust flight environment for Python. Everything
//! here is glue: worlds are built, stepped and costed by the `teevtol`
//! crate; this file converts arguments and results to and from numpy.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyUntypedArrayMethods};
use pyo3::exceptions::{PyIndexError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PySlice, PyTuple};

use teevtol::city::OdPair;
use teevtol::flight::synthetic::{synthetic_world, SyntheticSpec};
use teevtol::flight::{
    obs, obs_bounds, obs_bounds_of, Autoreset, BatchEnv, EpisodeInfo, EvalEpisode, FlightConfig, FlightEnv,
    PathRecord, Strategy, Termination, World, ACTION_OFFSETS, N_ACTIONS, OBS_DIM, OBS_DIM_V2, OBS_DIM_V3,
    OBS_DIM_V4, OBS_NAMES, OBS_VERSION, OBS_VERSIONS, STAGE_NAMES, STAY_ACTION,
};

mod assets;
mod plan;
mod rules;

fn value_err(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// The effective config: defaults, a JSON string (partial) or a file; then
/// the strategy override.
pub(crate) fn parse_config(
    config_json: Option<&str>,
    config_path: Option<&str>,
    strategy: Option<&str>,
) -> PyResult<FlightConfig> {
    let mut cfg = match (config_json, config_path) {
        (Some(j), _) => {
            let cfg: FlightConfig =
                serde_json::from_str(j).map_err(|e| value_err(format!("config dict: {e}")))?;
            cfg.validate(Path::new("<config dict>")).map_err(value_err)?;
            cfg
        }
        (None, Some(p)) => FlightConfig::load(Path::new(p)).map_err(value_err)?,
        (None, None) => FlightConfig::default(),
    };
    if let Some(s) = strategy {
        cfg.env.strategy = s.parse::<Strategy>().map_err(value_err)?;
    }
    Ok(cfg)
}

/// `config=` of every constructor: None (defaults), a dict (partial, same
/// keys as `teevtol config show`) or a path to a TOML/JSON file.
pub(crate) fn config_from_py(
    config: Option<&Bound<'_, PyAny>>,
    strategy: Option<&str>,
) -> PyResult<FlightConfig> {
    let Some(obj) = config.filter(|o| !o.is_none()) else {
        return parse_config(None, None, strategy);
    };
    let py = obj.py();
    if obj.is_instance_of::<PyDict>() {
        let text: String = py.import("json")?.call_method1("dumps", (obj,))?.extract()?;
        return parse_config(Some(&text), None, strategy);
    }
    match py.import("os")?.call_method1("fspath", (obj,)) {
        Ok(p) => parse_config(None, Some(&p.extract::<String>()?), strategy),
        Err(_) => Err(PyTypeError::new_err(format!(
            "config must be None, a dict or a path; got {}",
            obj.get_type().name()?
        ))),
    }
}

/// How a world was built, so that pickling sends the recipe (a few paths or
/// numbers) and the receiving process rebuilds it, instead of shipping
/// hundreds of MB of fields through a pipe.
#[derive(Clone, Debug)]
pub(crate) enum Recipe {
    Synthetic(SyntheticSpec),
    /// Absolute paths, so a worker with another working directory finds them.
    Assets {
        wind_paths: Vec<PathBuf>,
        od: PathBuf,
        allow_unconverged: bool,
        wind_scales: Vec<f64>,
    },
}

/// Wind fields + OD pools + energy model, shared by every env built on it.
#[pyclass(name = "World", module = "teevtol._teevtol", frozen)]
pub struct PyWorld {
    pub(crate) world: Arc<World>,
    pub(crate) config: FlightConfig,
    /// OD1-3 of the OD set (synthetic worlds: the first pair of each stage).
    pub(crate) eval_pairs: Vec<OdPair>,
    pub(crate) recipe: Recipe,
}

impl PyWorld {
    fn check_field(&self, field: usize) -> PyResult<()> {
        if field >= self.world.scenes.len() {
            return Err(PyIndexError::new_err(format!(
                "field {field} out of range, the world has {} fields",
                self.world.scenes.len()
            )));
        }
        Ok(())
    }
}

#[pymethods]
impl PyWorld {
    /// Seeded synthetic world (box buildings, sheared wind rotated 90° per field).
    #[staticmethod]
    #[pyo3(signature = (shape=(24, 16, 6), spacing=10.0, wind=(4.0, 0.0), n_fields=1, n_pairs=16,
                        building_cover=0.12, seed=0, config=None))]
    #[allow(clippy::too_many_arguments)]
    fn synthetic(
        shape: (usize, usize, usize),
        spacing: f64,
        wind: (f32, f32),
        n_fields: usize,
        n_pairs: usize,
        building_cover: f64,
        seed: u64,
        config: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        if shape.0 < 2 || shape.1 < 2 || shape.2 < 3 || spacing <= 0.0 || n_fields == 0 {
            return Err(value_err(format!(
                "synthetic world needs shape >= (2, 2, 3), spacing > 0 and n_fields >= 1; got {shape:?}, {spacing}, {n_fields}"
            )));
        }
        let config = config_from_py(config, None)?;
        let spec = SyntheticSpec {
            shape: [shape.0, shape.1, shape.2],
            spacing_m: spacing,
            wind_m_s: [wind.0, wind.1],
            n_fields,
            n_pairs,
            building_cover,
            seed,
        };
        let world = synthetic_world(&spec, &config.energy);
        let eval_pairs = world
            .pools
            .stages
            .iter()
            .filter_map(|pool| pool.first())
            .enumerate()
            .map(|(i, p)| OdPair { name: format!("OD{}", i + 1), ..p.clone() })
            .collect();
        Ok(PyWorld { world, config, eval_pairs, recipe: Recipe::Synthetic(spec) })
    }

    /// Pickling sends how the world was built; unpickling rebuilds it (asset
    /// worlds re-read their files, which must exist where the copy is made,
    /// as with `AsyncVectorEnv` workers on the same machine).
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<(Bound<'py, PyAny>, Bound<'py, PyTuple>)> {
        let py = slf.py();
        let me = slf.get();
        let cls = slf.get_type();
        let config = py.import("json")?.call_method1("loads", (me.config_json()?,))?;
        match &me.recipe {
            Recipe::Synthetic(s) => {
                let args = (
                    (s.shape[0], s.shape[1], s.shape[2]),
                    s.spacing_m,
                    (s.wind_m_s[0], s.wind_m_s[1]),
                    s.n_fields,
                    s.n_pairs,
                    s.building_cover,
                    s.seed,
                    config,
                );
                Ok((cls.getattr("synthetic")?, args.into_pyobject(py)?))
            }
            Recipe::Assets { wind_paths, od, allow_unconverged, wind_scales } => {
                let args = (wind_paths.clone(), od.clone(), config, *allow_unconverged, wind_scales.clone());
                Ok((cls.getattr("from_assets")?, args.into_pyobject(py)?))
            }
        }
    }

    /// Worlds are immutable: copies share the Rust object (gym.make deep-copies kwargs).
    fn __copy__(slf: Py<Self>) -> Py<Self> {
        slf
    }

    fn __deepcopy__(slf: Py<Self>, _memo: &Bound<'_, PyAny>) -> Py<Self> {
        slf
    }

    /// Wind assets (teevtol-wind/1 HDF5) on one grid plus an OD set JSON;
    /// paths as `str` or `os.PathLike`. Assets marked `converged = 0` are
    /// refused unless `allow_unconverged=True`. `wind_scales` (training's
    /// wind-speed randomisation): one field per asset and factor, its wind
    /// and gust sigma times the factor, named `<asset>x<factor>` (factor 1:
    /// the asset's own name); empty or None: each asset once, as it is.
    #[staticmethod]
    #[pyo3(signature = (wind_paths, od, config=None, allow_unconverged=false, wind_scales=None))]
    fn from_assets(
        wind_paths: Vec<PathBuf>,
        od: PathBuf,
        config: Option<&Bound<'_, PyAny>>,
        allow_unconverged: bool,
        wind_scales: Option<Vec<f64>>,
    ) -> PyResult<Self> {
        let config = config_from_py(config, None)?;
        assets::load(&wind_paths, &od, config, allow_unconverged, wind_scales.unwrap_or_default())
    }

    #[getter]
    fn n_fields(&self) -> usize {
        self.world.scenes.len()
    }

    #[getter]
    fn field_names(&self) -> Vec<String> {
        self.world.scenes.iter().map(|s| s.name.clone()).collect()
    }

    #[getter]
    fn grid_shape(&self) -> (usize, usize, usize) {
        let s = self.world.grid().shape;
        (s[0], s[1], s[2])
    }

    #[getter]
    fn spacing(&self) -> (f64, f64, f64) {
        let s = self.world.grid().spacing;
        (s[0], s[1], s[2])
    }

    #[getter]
    fn origin(&self) -> (f64, f64, f64) {
        let s = self.world.grid().origin;
        (s[0], s[1], s[2])
    }

    #[getter]
    fn pool_sizes(&self) -> (usize, usize, usize) {
        let p = &self.world.pools.stages;
        (p[0].len(), p[1].len(), p[2].len())
    }

    /// The effective flight config (energy + env defaults of this world) as JSON.
    #[getter]
    fn config_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.config).map_err(value_err)
    }

    #[getter]
    fn eval_pairs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let out = PyList::empty(py);
        for p in &self.eval_pairs {
            let d = PyDict::new(py);
            d.set_item("name", &p.name)?;
            d.set_item("class", p.class.name())?;
            d.set_item("origin", (p.origin[0], p.origin[1], p.origin[2]))?;
            d.set_item("dest", (p.dest[0], p.dest[1], p.dest[2]))?;
            d.set_item("distance_m", p.distance_m)?;
            out.append(d)?;
        }
        Ok(out)
    }

    /// Lower bounds of the observation entries (`flight::obs_bounds`).
    #[getter]
    fn obs_low<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        PyArray1::from_slice(py, &obs_bounds(&self.world).0)
    }

    /// Upper bounds of the observation entries (`flight::obs_bounds`).
    #[getter]
    fn obs_high<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        PyArray1::from_slice(py, &obs_bounds(&self.world).1)
    }

    /// `(low, high)` of observation layout `version` (`flight::obs::obs_bounds_of`).
    #[pyo3(signature = (version=1))]
    #[allow(clippy::type_complexity)]
    fn obs_bounds<'py>(
        &self,
        py: Python<'py>,
        version: u32,
    ) -> PyResult<(Bound<'py, PyArray1<f32>>, Bound<'py, PyArray1<f32>>)> {
        check_obs_version(version)?;
        let (lo, hi) = obs_bounds_of(&self.world, version);
        Ok((PyArray1::from_vec(py, lo), PyArray1::from_vec(py, hi)))
    }

    /// THE Rust move cost of `action` from `cell` on `field` (None when the
    /// move leaves the grid or enters a solid cell).
    fn move_cost<'py>(
        &self,
        py: Python<'py>,
        field: usize,
        cell: (usize, usize, usize),
        action: usize,
    ) -> PyResult<Option<Bound<'py, PyDict>>> {
        self.check_field(field)?;
        if action >= N_ACTIONS {
            return Err(value_err(format!("action {action} out of range, expected 0..{N_ACTIONS}")));
        }
        let ia = plan::cell_index(&self.world, cell)?;
        let g = self.world.grid();
        let c = [cell.0, cell.1, cell.2];
        let d = ACTION_OFFSETS[action];
        let n = [0, 1, 2].map(|a| c[a] as i64 + d[a] as i64);
        if !g.contains(n) {
            return Ok(None);
        }
        let nb = n.map(|x| x as usize);
        let scene = &self.world.scenes[field];
        let ib = g.index(nb);
        if scene.is_solid(ib) {
            return Ok(None);
        }
        let mc = self.world.model.move_cost(action, scene.wind_at(ia), scene.wind_at(ib));
        let out = PyDict::new(py);
        out.set_item("energy_j", mc.energy_j)?;
        out.set_item("time_s", mc.time_s)?;
        out.set_item("airspeed_m_s", mc.airspeed_m_s)?;
        out.set_item("power_w", mc.power_w)?;
        out.set_item("length_m", mc.length_m)?;
        Ok(Some(out))
    }
}

fn config_of(
    world: &PyWorld,
    config: Option<&Bound<'_, PyAny>>,
    strategy: Option<&str>,
) -> PyResult<FlightConfig> {
    if config.is_none_or(|c| c.is_none()) {
        let mut cfg = world.config.clone();
        if let Some(s) = strategy {
            cfg.env.strategy = s.parse::<Strategy>().map_err(value_err)?;
        }
        Ok(cfg)
    } else {
        // Only the `env` part applies here: the world precomputed its energy
        // model. An `energy` part is accepted when it is the world's (or
        // simply absent, i.e. the defaults).
        let mut cfg = config_from_py(config, strategy)?;
        if cfg.energy != world.config.energy && cfg.energy != teevtol::flight::EnergyConfig::default() {
            return Err(value_err(
                "an env's energy config must equal its world's (the world precomputes the energy model); \
                 pass the energy part when building the World",
            ));
        }
        cfg.energy = world.config.energy.clone();
        Ok(cfg)
    }
}

fn check_obs_version(version: u32) -> PyResult<()> {
    if obs::obs_dim(version).is_none() {
        return Err(value_err(format!("observation version {version}: expected one of {OBS_VERSIONS:?}")));
    }
    Ok(())
}

fn cell3(c: (usize, usize, usize)) -> [usize; 3] {
    [c.0, c.1, c.2]
}

fn info_dict<'py>(py: Python<'py>, i: &EpisodeInfo) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("cause", i.cause.name())?;
    d.set_item("energy_j", i.energy_j)?;
    d.set_item("time_s", i.time_s)?;
    d.set_item("path_m", i.path_m)?;
    d.set_item("steps", i.steps)?;
    d.set_item("return", i.episode_return)?;
    d.set_item("field", i.field)?;
    d.set_item("stage", i.stage)?;
    d.set_item("origin", (i.origin[0], i.origin[1], i.origin[2]))?;
    d.set_item("dest", (i.dest[0], i.dest[1], i.dest[2]))?;
    Ok(d)
}

pub(crate) fn path_dict<'py>(py: Python<'py>, p: &PathRecord) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let cells: Vec<i64> = p.cells.iter().flat_map(|c| c.map(|x| x as i64)).collect();
    let cells = PyArray1::from_vec(py, cells).reshape([p.cells.len(), 3])?;
    d.set_item("cells", cells)?;
    d.set_item("energy_j", PyArray1::from_slice(py, &p.energy_j))?;
    d.set_item("time_s", PyArray1::from_slice(py, &p.time_s))?;
    d.set_item("total_energy_j", p.total_energy_j())?;
    d.set_item("total_time_s", p.total_time_s())?;
    Ok(d)
}

/// One episode at a time (behind `teevtol/UrbanWind-v0`).
#[pyclass(name = "FlightEnv", module = "teevtol._teevtol")]
pub struct PyFlightEnv {
    env: FlightEnv,
}

#[pymethods]
impl PyFlightEnv {
    #[new]
    #[pyo3(signature = (world, seed=0, strategy=None, config=None))]
    fn new(
        world: &PyWorld,
        seed: u64,
        strategy: Option<&str>,
        config: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let cfg = config_of(world, config, strategy)?;
        if world.world.pools.is_empty() {
            return Err(value_err("the world has no OD pools to draw episodes from"));
        }
        Ok(PyFlightEnv { env: FlightEnv::new(world.world.clone(), &cfg.env, seed) })
    }

    #[pyo3(signature = (seed=None))]
    fn reset<'py>(&mut self, py: Python<'py>, seed: Option<u64>) -> Bound<'py, PyArray1<f32>> {
        PyArray1::from_slice(py, &self.env.reset(seed))
    }

    fn reset_to<'py>(
        &mut self,
        py: Python<'py>,
        field: usize,
        origin: (usize, usize, usize),
        dest: (usize, usize, usize),
    ) -> PyResult<Bound<'py, PyArray1<f32>>> {
        let obs = self.env.reset_to(field, cell3(origin), cell3(dest)).map_err(value_err)?;
        Ok(PyArray1::from_slice(py, &obs))
    }

    /// `(obs, reward, terminated, truncated, info)`.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: i64,
    ) -> PyResult<(Bound<'py, PyArray1<f32>>, f64, bool, bool, Bound<'py, PyDict>)> {
        let t = self.env.step(action).map_err(value_err)?;
        let info = match &t.info {
            Some(i) => info_dict(py, i)?,
            None => PyDict::new(py),
        };
        info.set_item("move_energy_j", t.cost.map_or(0.0, |c| c.energy_j))?;
        info.set_item("move_time_s", t.cost.map_or(0.0, |c| c.time_s))?;
        Ok((PyArray1::from_slice(py, &t.obs), t.reward, t.terminated, t.truncated, info))
    }

    /// Path flown so far in this episode.
    fn path<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        path_dict(py, self.env.path())
    }

    /// Observation length of this env's layout (`env.obs_version`: 22, 79 or 187).
    #[getter]
    fn obs_dim(&self) -> usize {
        self.env.obs_dim()
    }

    #[getter]
    fn obs_version(&self) -> u32 {
        self.env.config().obs_version
    }

    /// Legal actions from the current cell, bool [27] (sb3-contrib's MaskablePPO name).
    fn action_masks<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        let m = self.env.action_mask();
        PyArray1::from_vec(py, (0..N_ACTIONS).map(|a| (m >> a) & 1 == 1).collect())
    }
}

/// The arrays one batched step writes, allocated once: Rust fills them in
/// place with the GIL released and `step` hands back the same objects.
struct StepArrays {
    obs: Py<PyArray2<f32>>,
    reward: Py<PyArray1<f32>>,
    terminated: Py<PyArray1<bool>>,
    truncated: Py<PyArray1<bool>>,
}

impl StepArrays {
    fn new(py: Python<'_>, n: usize, obs_dim: usize) -> Self {
        StepArrays {
            obs: PyArray2::zeros(py, [n, obs_dim], false).unbind(),
            reward: PyArray1::zeros(py, n, false).unbind(),
            terminated: PyArray1::zeros(py, n, false).unbind(),
            truncated: PyArray1::zeros(py, n, false).unbind(),
        }
    }
}

/// Per-env info of the most recently finished episode, as arrays [N] kept in
/// one dict; rows are rewritten only for the envs that just ended.
struct EpisodeArrays {
    dict: Py<PyDict>,
    f64s: [(&'static str, Py<PyArray1<f64>>); 4],
    i64s: [(&'static str, Py<PyArray1<i64>>); 4],
    cause: Py<PyArray1<u8>>,
}

impl EpisodeArrays {
    const F64: [&'static str; 4] = ["energy_j", "time_s", "path_m", "return"];
    const I64: [&'static str; 4] = ["steps", "field", "stage", "pair_id"];

    fn new(py: Python<'_>, n: usize) -> PyResult<Self> {
        let dict = PyDict::new(py);
        let f64s = Self::F64.map(|k| (k, PyArray1::<f64>::zeros(py, n, false).unbind()));
        let i64s = Self::I64.map(|k| (k, PyArray1::<i64>::zeros(py, n, false).unbind()));
        let cause = PyArray1::<u8>::zeros(py, n, false).unbind();
        for (k, a) in &f64s {
            dict.set_item(*k, a.bind(py))?;
        }
        for (k, a) in &i64s {
            dict.set_item(*k, a.bind(py))?;
        }
        dict.set_item("cause", cause.bind(py))?;
        Ok(EpisodeArrays { dict: dict.unbind(), f64s, i64s, cause })
    }

    fn fill(&self, py: Python<'_>, env: &BatchEnv, rows: &[usize]) -> PyResult<()> {
        let f: [fn(&EpisodeInfo) -> f64; 4] =
            [|i| i.energy_j, |i| i.time_s, |i| i.path_m, |i| i.episode_return];
        let g: [fn(&EpisodeInfo) -> i64; 4] = [
            |i| i.steps.into(),
            |i| i.field.into(),
            |i| i.stage.into(),
            |i| if i.pair_id == u32::MAX { -1 } else { i.pair_id.into() },
        ];
        for ((_, a), get) in self.f64s.iter().zip(f) {
            let mut w = a.bind(py).readwrite();
            let s = w.as_slice_mut()?;
            rows.iter().for_each(|&r| s[r] = get(env.last_info(r)));
        }
        for ((_, a), get) in self.i64s.iter().zip(g) {
            let mut w = a.bind(py).readwrite();
            let s = w.as_slice_mut()?;
            rows.iter().for_each(|&r| s[r] = get(env.last_info(r)));
        }
        let mut w = self.cause.bind(py).readwrite();
        let s = w.as_slice_mut()?;
        rows.iter().for_each(|&r| s[r] = env.last_info(r).cause as u8);
        Ok(())
    }
}

fn parse_autoreset(mode: &str) -> PyResult<Autoreset> {
    match mode {
        "same_step" => Ok(Autoreset::SameStep),
        "next_step" => Ok(Autoreset::NextStep),
        _ => Err(value_err(format!("autoreset must be \"same_step\" or \"next_step\"; got {mode:?}"))),
    }
}

/// N envs stepped in parallel in Rust (behind `UrbanWindVectorEnv` and the
/// Stable-Baselines3 `VecEnv`).
///
/// Zero-copy: `reset`/`step` write into numpy arrays allocated once and
/// return those same objects. Training mode alternates two sets, so the
/// arrays of one step stay intact through the next step (Stable-Baselines3
/// stores the previous observation after stepping) and are overwritten by
/// the one after; evaluation mode keeps one set, so frozen rows stay frozen.
#[pyclass(name = "BatchEnv", module = "teevtol._teevtol")]
pub struct PyBatchEnv {
    env: BatchEnv,
    sets: Vec<StepArrays>,
    current: usize,
    final_obs: Py<PyArray2<f32>>,
    done: Py<PyArray1<bool>>,
    episode: EpisodeArrays,
    /// Rows of the envs that ended in the latest step (reused allocation).
    ended: Vec<usize>,
}

impl PyBatchEnv {
    fn wrap(py: Python<'_>, env: BatchEnv) -> PyResult<Self> {
        let n = env.num_envs();
        let od = env.obs_dim();
        let sets = (0..if env.is_evaluation() { 1 } else { 2 }).map(|_| StepArrays::new(py, n, od)).collect();
        let me = PyBatchEnv {
            sets,
            current: 0,
            final_obs: PyArray2::zeros(py, [n, od], false).unbind(),
            done: PyArray1::zeros(py, n, false).unbind(),
            episode: EpisodeArrays::new(py, n)?,
            ended: Vec::with_capacity(n),
            env,
        };
        me.episode.fill(py, &me.env, &(0..n).collect::<Vec<_>>())?;
        Ok(me)
    }

    /// After a step: the done mask, the final observations (same-step mode)
    /// and the episode infos of the envs that ended.
    fn collect_ended(&mut self, py: Python<'_>) -> PyResult<()> {
        let set = &self.sets[self.current];
        let (te, tr) = (set.terminated.bind(py).readonly(), set.truncated.bind(py).readonly());
        let (te, tr) = (te.as_slice()?, tr.as_slice()?);
        let mut done = self.done.bind(py).readwrite();
        let done = done.as_slice_mut()?;
        self.ended.clear();
        for (i, d) in done.iter_mut().enumerate() {
            *d = te[i] || tr[i];
            if *d {
                self.ended.push(i);
            }
        }
        let mut fo = self.final_obs.bind(py).readwrite();
        let fo = fo.as_slice_mut()?;
        let src = self.env.final_obs();
        let od = self.env.obs_dim();
        for &i in &self.ended {
            let row = i * od..(i + 1) * od;
            fo[row.clone()].copy_from_slice(&src[row]);
        }
        self.episode.fill(py, &self.env, &self.ended)
    }
}

#[pymethods]
impl PyBatchEnv {
    #[new]
    #[pyo3(signature = (world, num_envs, seed=0, strategy=None, config=None, autoreset="same_step"))]
    fn new(
        py: Python<'_>,
        world: &PyWorld,
        num_envs: usize,
        seed: u64,
        strategy: Option<&str>,
        config: Option<&Bound<'_, PyAny>>,
        autoreset: &str,
    ) -> PyResult<Self> {
        let cfg = config_of(world, config, strategy)?;
        let mut env = BatchEnv::new(world.world.clone(), &cfg.env, num_envs, seed).map_err(value_err)?;
        env.set_autoreset(parse_autoreset(autoreset)?);
        Self::wrap(py, env)
    }

    /// Evaluation mode over `cases = [(field, origin, dest), ...]`.
    #[staticmethod]
    #[pyo3(signature = (world, cases, strategy=None, config=None))]
    #[allow(clippy::type_complexity)]
    fn evaluation(
        py: Python<'_>,
        world: &PyWorld,
        cases: Vec<(usize, (usize, usize, usize), (usize, usize, usize))>,
        strategy: Option<&str>,
        config: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Self> {
        let cfg = config_of(world, config, strategy)?;
        let episodes: Vec<EvalEpisode> = cases
            .iter()
            .map(|&(field, o, d)| EvalEpisode { field, origin: cell3(o), dest: cell3(d) })
            .collect();
        let env = BatchEnv::evaluation(world.world.clone(), &cfg.env, &episodes).map_err(value_err)?;
        Self::wrap(py, env)
    }

    #[getter]
    fn num_envs(&self) -> usize {
        self.env.num_envs()
    }

    /// Observation length of this env's layout (`env.obs_version`: 22, 79 or 187).
    #[getter]
    fn obs_dim(&self) -> usize {
        self.env.obs_dim()
    }

    #[getter]
    fn obs_version(&self) -> u32 {
        self.env.config().obs_version
    }

    #[getter]
    fn is_evaluation(&self) -> bool {
        self.env.is_evaluation()
    }

    /// `"same_step"` (the default) or `"next_step"`; see `teevtol::flight::Autoreset`.
    #[getter]
    fn autoreset(&self) -> &'static str {
        match self.env.autoreset() {
            Autoreset::SameStep => "same_step",
            Autoreset::NextStep => "next_step",
        }
    }

    #[setter]
    fn set_autoreset(&mut self, mode: &str) -> PyResult<()> {
        self.env.set_autoreset(parse_autoreset(mode)?);
        Ok(())
    }

    /// Observations [N, 22] float32 of the restarted envs (a reused array).
    #[pyo3(signature = (seed=None))]
    fn reset<'py>(&mut self, py: Python<'py>, seed: Option<u64>) -> PyResult<Bound<'py, PyArray2<f32>>> {
        self.current = 0;
        let obs = self.sets[0].obs.bind(py).clone();
        {
            let mut w = obs.readwrite();
            let o = w.as_slice_mut()?;
            let env = &mut self.env;
            py.detach(|| env.reset(seed, o)).map_err(value_err)?;
        }
        Ok(obs)
    }

    /// `(obs [N,22] f32, reward [N] f32, terminated [N] bool, truncated [N] bool, n_done)`;
    /// Rust writes into this env's reused arrays with the GIL released
    /// (`actions`: int64 [N], contiguous).
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: PyReadonlyArray1<'py, i64>,
    ) -> PyResult<(
        Bound<'py, PyArray2<f32>>,
        Bound<'py, PyArray1<f32>>,
        Bound<'py, PyArray1<bool>>,
        Bound<'py, PyArray1<bool>>,
        usize,
    )> {
        let next = (self.current + 1) % self.sets.len();
        let set = &self.sets[next];
        let (obs, rew, term, trunc) =
            (set.obs.bind(py), set.reward.bind(py), set.terminated.bind(py), set.truncated.bind(py));
        let n_done = {
            let a = actions.as_slice()?;
            let (mut wo, mut wr, mut wte, mut wtr) =
                (obs.readwrite(), rew.readwrite(), term.readwrite(), trunc.readwrite());
            let (o, r, te, tr) =
                (wo.as_slice_mut()?, wr.as_slice_mut()?, wte.as_slice_mut()?, wtr.as_slice_mut()?);
            let env = &mut self.env;
            py.detach(|| env.step_into(a, o, r, te, tr)).map_err(value_err)?
        };
        let out = (obs.clone(), rew.clone(), term.clone(), trunc.clone(), n_done);
        self.current = next;
        if n_done > 0 {
            self.collect_ended(py)?;
        }
        Ok(out)
    }

    /// Benchmark reference: steps `rounds` times through `actions` (int64
    /// [R, N], row `r % R` in round `r`) entirely in Rust, into this env's
    /// buffers, with no Python between steps; returns the episodes ended.
    /// `pipeline/bench/bench_env.py` times it next to `step`.
    fn step_rounds_in_rust(
        &mut self,
        py: Python<'_>,
        actions: numpy::PyReadonlyArray2<'_, i64>,
        rounds: usize,
    ) -> PyResult<usize> {
        let n = self.env.num_envs();
        let table = actions.as_slice()?;
        if actions.shape()[1] != n || table.is_empty() {
            return Err(value_err(format!(
                "actions must be [R, {n}] with R >= 1; got {:?}",
                actions.shape()
            )));
        }
        let set = &self.sets[self.current];
        let (obs, rew, term, trunc) =
            (set.obs.bind(py), set.reward.bind(py), set.terminated.bind(py), set.truncated.bind(py));
        let (mut wo, mut wr, mut wte, mut wtr) =
            (obs.readwrite(), rew.readwrite(), term.readwrite(), trunc.readwrite());
        let (o, r, te, tr) =
            (wo.as_slice_mut()?, wr.as_slice_mut()?, wte.as_slice_mut()?, wtr.as_slice_mut()?);
        let env = &mut self.env;
        py.detach(|| {
            let mut done = 0;
            for a in table.chunks(n).cycle().take(rounds) {
                done += env.step_into(a, o, r, te, tr)?;
            }
            Ok::<usize, teevtol::flight::FlightError>(done)
        })
        .map_err(value_err)
    }

    /// Last observations [N, 22] of the envs that ended in the latest step
    /// (other rows keep older values); a reused array.
    fn final_obs<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f32>> {
        self.final_obs.bind(py).clone()
    }

    /// `terminated | truncated` of the latest step that ended an episode; a
    /// reused array, rewritten only by steps with `n_done > 0`.
    fn done_mask<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        self.done.bind(py).clone()
    }

    /// Most recent finished episode of every env, as arrays [N]: the reused
    /// dict that each step updates for the envs that ended (`copy=True` for
    /// a snapshot).
    #[pyo3(signature = (copy=true))]
    fn episode_info<'py>(&self, py: Python<'py>, copy: bool) -> PyResult<Bound<'py, PyDict>> {
        let d = self.episode.dict.bind(py);
        if !copy {
            return Ok(d.clone());
        }
        let out = PyDict::new(py);
        for (k, v) in d.iter() {
            out.set_item(k, v.call_method0("copy")?)?;
        }
        Ok(out)
    }

    /// Evaluation mode: every env's path (cells, per-move energy and time) and cause.
    fn paths<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let out = PyList::empty(py);
        for i in 0..self.env.num_envs() {
            let Some(p) = self.env.path(i) else {
                return Err(value_err("paths are recorded in evaluation mode only"));
            };
            let d = path_dict(py, p)?;
            let cause =
                if self.env.is_finished(i) { self.env.last_info(i).cause } else { Termination::Running };
            d.set_item("cause", cause.name())?;
            out.append(d)?;
        }
        Ok(out)
    }

    /// Legal actions from every env's current cell, bool [N, 27].
    fn action_masks<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<bool>>> {
        let mut m = vec![0u8; self.env.num_envs() * N_ACTIONS];
        self.env.action_masks_into(&mut m).map_err(value_err)?;
        PyArray1::from_vec(py, m.into_iter().map(|b| b == 1).collect())
            .reshape([self.env.num_envs(), N_ACTIONS])
    }

    #[getter]
    fn finished<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<bool>> {
        let v: Vec<bool> = (0..self.env.num_envs()).map(|i| self.env.is_finished(i)).collect();
        PyArray1::from_vec(py, v)
    }

    #[getter]
    fn all_finished(&self) -> bool {
        self.env.all_finished()
    }

    #[getter]
    fn promotions(&self) -> u32 {
        self.env.progress().curriculum().promotions()
    }

    #[getter]
    fn cause_counts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (name, c) in Termination::NAMES.iter().zip(self.env.cause_counts()) {
            d.set_item(*name, *c)?;
        }
        Ok(d)
    }

    fn best_cost(&self, field: usize, pair_id: usize) -> Option<f64> {
        let n_pairs = self.env.world().pools.len();
        if field >= self.env.world().scenes.len() || pair_id >= n_pairs {
            return None;
        }
        self.env.progress().shaping().best(field, pair_id)
    }
}

/// The curriculum properties both env classes have (`stage`, settable, and
/// `success_rate`), written once: pyo3 builds a class's Python methods from
/// its `#[pymethods]` blocks, so the shared ones are a block of their own
/// for each class (pyo3's `multiple-pymethods` feature).
macro_rules! curriculum_properties {
    ($($class:ty),+) => {$(
        #[pymethods]
        impl $class {
            #[getter]
            fn stage(&self) -> usize {
                self.env.progress().curriculum().stage()
            }

            #[setter]
            fn set_stage(&mut self, stage: usize) {
                self.env.set_stage(stage)
            }

            #[getter]
            fn success_rate(&self) -> Option<f64> {
                self.env.progress().curriculum().success_rate()
            }
        }
    )+};
}

curriculum_properties!(PyFlightEnv, PyBatchEnv);

/// `(ax+1)*9 + (ay+1)*3 + (az+1)`.
#[pyfunction]
fn action_index(ax: i64, ay: i64, az: i64) -> PyResult<usize> {
    if ![ax, ay, az].iter().all(|v| (-1..=1).contains(v)) {
        return Err(value_err(format!("action components must be -1, 0 or 1; got ({ax}, {ay}, {az})")));
    }
    Ok(teevtol::flight::action_index([ax as i8, ay as i8, az as i8]))
}

/// The observation layout version whose length is `width` (`flight::obs::version_of_width`).
#[pyfunction]
fn obs_version_of_width(width: usize) -> PyResult<u32> {
    obs::version_of_width(width).ok_or_else(|| {
        let widths: Vec<usize> = OBS_VERSIONS.iter().filter_map(|&v| obs::obs_dim(v)).collect();
        value_err(format!("observation width {width}: expected one of {widths:?}"))
    })
}

/// The default flight config as JSON (what `teevtol config show` prints, less `derived`).
#[pyfunction]
fn default_config_json() -> PyResult<String> {
    serde_json::to_string(&FlightConfig::default()).map_err(value_err)
}

#[pymodule]
fn _teevtol(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("OBS_DIM", OBS_DIM)?;
    m.add("OBS_DIM_V2", OBS_DIM_V2)?;
    m.add("OBS_DIM_V3", OBS_DIM_V3)?;
    m.add("OBS_DIM_V4", OBS_DIM_V4)?;
    m.add("N_ACTIONS", N_ACTIONS)?;
    m.add("OBS_VERSION", OBS_VERSION)?;
    m.add("OBS_VERSIONS", OBS_VERSIONS.to_vec())?;
    let dims = PyDict::new(py);
    let names = PyDict::new(py);
    for v in OBS_VERSIONS {
        dims.set_item(v, obs::obs_dim(v))?;
        names.set_item(v, obs::obs_names(v))?;
    }
    // OBS_DIMS[v], OBS_NAMES_OF[v]: each layout's length and entry names.
    m.add("OBS_DIMS", dims)?;
    m.add("OBS_NAMES_OF", names)?;
    m.add("STAY_ACTION", STAY_ACTION)?;
    m.add("OBS_NAMES", OBS_NAMES.to_vec())?;
    // The layouts' named ranges (flight::obs::obs_ranges of the newest
    // version: older ones are its prefixes) as Python slices: Python reads
    // columns through these, never by number.
    let slices = PyDict::new(py);
    for (name, r) in obs::obs_ranges(OBS_VERSIONS[OBS_VERSIONS.len() - 1]) {
        slices.set_item(name, PySlice::new(py, r.start as isize, r.end as isize, 1))?;
    }
    m.add("OBS_SLICES", slices)?;
    m.add("STRATEGIES", Strategy::ALL.iter().map(|s| s.name()).collect::<Vec<_>>())?;
    m.add("STAGE_NAMES", STAGE_NAMES.to_vec())?;
    m.add("TERMINATION_NAMES", Termination::NAMES.to_vec())?;
    let offsets: Vec<i8> = ACTION_OFFSETS.iter().flatten().copied().collect();
    m.add("ACTION_OFFSETS", PyArray1::from_vec(py, offsets).reshape([N_ACTIONS, 3])?)?;
    m.add_function(wrap_pyfunction!(action_index, m)?)?;
    m.add_function(wrap_pyfunction!(default_config_json, m)?)?;
    m.add_function(wrap_pyfunction!(obs_version_of_width, m)?)?;
    rules::register(m)?;
    m.add_class::<PyWorld>()?;
    m.add_class::<PyFlightEnv>()?;
    m.add_class::<PyBatchEnv>()?;
    Ok(())
}
