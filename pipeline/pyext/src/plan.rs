//! `World.dijkstra` / `World.pareto` / `World.expert_actions`: the crate's planners, wrapped (run
//! with the GIL released). A second `#[pymethods]` block of `World` (pyo3's `multiple-pymethods`),
//! so each planner is declared once, here, rather than once per file.

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use teevtol::flight::{World, N_ACTIONS};
use teevtol::plan::{pareto_front, shortest_path, CellGraph, CostToGo, Objective};

use crate::{path_dict, value_err, PyWorld};

/// The flat index of cell `c`, refused with a `ValueError` outside the grid.
pub(crate) fn cell_index(world: &World, c: (usize, usize, usize)) -> PyResult<usize> {
    let g = world.grid();
    let c = [c.0, c.1, c.2];
    if !(0..3).all(|a| c[a] < g.shape[a]) {
        return Err(value_err(format!("cell {c:?} outside the grid of shape {:?}", g.shape)));
    }
    Ok(g.index(c))
}

/// Flat indices of `cells` (int64 [N, 3]), refused with a `ValueError`
/// naming the first row outside the grid.
fn cell_indices(world: &World, cells: &numpy::ndarray::ArrayView2<'_, i64>) -> PyResult<Vec<usize>> {
    if cells.ncols() != 3 {
        return Err(value_err(format!("cells must have shape [N, 3], found {:?}", cells.shape())));
    }
    let g = world.grid();
    let mut idx = Vec::with_capacity(cells.nrows());
    for (r, c) in cells.rows().into_iter().enumerate() {
        if !(0..3).all(|a| c[a] >= 0 && (c[a] as usize) < g.shape[a]) {
            return Err(value_err(format!("cells[{r}] = {c} outside the grid of shape {:?}", g.shape)));
        }
        idx.push(g.index([c[0] as usize, c[1] as usize, c[2] as usize]));
    }
    Ok(idx)
}

fn objective_of(objective: &str, weight: Option<f64>) -> PyResult<Objective> {
    match (objective, weight) {
        ("energy", None) => Ok(Objective::Energy),
        ("time", None) => Ok(Objective::Time),
        ("weighted", Some(w)) if (0.0..=1.0).contains(&w) => Ok(Objective::Weighted(w)),
        _ => Err(value_err(format!(
            "objective must be \"energy\", \"time\" or \"weighted\" with weight in [0, 1]; got {objective:?}, {weight:?}"
        ))),
    }
}

impl PyWorld {
    /// `f` on the move graph of `field` (checked by the caller), with the GIL released.
    fn with_graph<R: Send>(
        &self,
        py: Python<'_>,
        field: usize,
        f: impl FnOnce(&CellGraph<'_>) -> R + Send,
    ) -> R {
        let world = &*self.world;
        py.detach(|| f(&CellGraph::new(&world.scenes[field], &world.model)))
    }

    /// `f(graph, cost_to_go, cell)` for each of `cells` (int64 [N, 3], each
    /// checked against the grid) after one reverse Dijkstra towards `dest`
    /// on `field` under `objective`/`weight`, with the GIL released.
    fn per_cell_to<'py, R: Send>(
        &self,
        py: Python<'py>,
        (field, dest, cells): (usize, (usize, usize, usize), PyReadonlyArray2<'py, i64>),
        objective: &str,
        weight: Option<f64>,
        f: impl Fn(&CellGraph<'_>, &CostToGo, usize) -> R + Send + Sync,
    ) -> PyResult<Vec<R>> {
        self.check_field(field)?;
        let obj = objective_of(objective, weight)?;
        let d = cell_index(&self.world, dest)?;
        let idx = cell_indices(&self.world, &cells.as_array())?;
        Ok(self.with_graph(py, field, |graph| {
            let ctg = CostToGo::new(graph, obj, d);
            idx.iter().map(|&i| f(graph, &ctg, i)).collect()
        }))
    }

    /// `f(graph, origin, dest)` on the graph of `field` for a query between
    /// two cells, each checked against the grid.
    fn between<R: Send>(
        &self,
        py: Python<'_>,
        field: usize,
        cells: [(usize, usize, usize); 2],
        f: impl FnOnce(&CellGraph<'_>, usize, usize) -> R + Send,
    ) -> PyResult<R> {
        let (o, d) = (cell_index(&self.world, cells[0])?, cell_index(&self.world, cells[1])?);
        Ok(self.with_graph(py, field, |g| f(g, o, d)))
    }
}

#[pymethods]
impl PyWorld {
    /// Single-objective optimum (Dijkstra) from `origin` to `dest`; `objective`
    /// "energy", "time" or "weighted" (energy_j·w + time_s·(1−w) with `weight`=w).
    #[pyo3(signature = (field, origin, dest, objective="energy", weight=None))]
    fn dijkstra<'py>(
        &self,
        py: Python<'py>,
        field: usize,
        origin: (usize, usize, usize),
        dest: (usize, usize, usize),
        objective: &str,
        weight: Option<f64>,
    ) -> PyResult<Option<Bound<'py, PyDict>>> {
        self.check_field(field)?;
        let obj = objective_of(objective, weight)?;
        let path = self.between(py, field, [origin, dest], |g, o, d| shortest_path(g, obj, o, d))?;
        path.map(|p| path_dict(py, &p.record)).transpose()
    }

    /// The optimal next action from each of `cells` (int64 [N, 3]) towards
    /// `dest`, int64 [N] (-1 at `dest` or where it cannot be reached): labels
    /// for imitation learning at any state, from one reverse Dijkstra.
    #[pyo3(signature = (field, dest, cells, objective="energy", weight=None))]
    fn expert_actions<'py>(
        &self,
        py: Python<'py>,
        field: usize,
        dest: (usize, usize, usize),
        cells: PyReadonlyArray2<'py, i64>,
        objective: &str,
        weight: Option<f64>,
    ) -> PyResult<Bound<'py, PyArray1<i64>>> {
        let actions: Vec<i64> =
            self.per_cell_to(py, (field, dest, cells), objective, weight, |graph, ctg, i| {
                ctg.best_move(graph, i).map_or(-1, |a| a as i64)
            })?;
        Ok(PyArray1::from_vec(py, actions))
    }

    /// Regret of every action from each of `cells` (int64 [N, 3]) towards
    /// `dest`, float32 [N, 27]: (move weight + cost-to-go where it lands)
    /// minus the best such sum, in units of the cheapest legal move's weight
    /// from that cell; inf for an illegal action, and the whole row inf at
    /// `dest` or where it cannot be reached. Soft imitation labels (the
    /// expert's action is the row's zero), from one reverse Dijkstra.
    #[pyo3(signature = (field, dest, cells, objective="energy", weight=None))]
    fn expert_regrets<'py>(
        &self,
        py: Python<'py>,
        field: usize,
        dest: (usize, usize, usize),
        cells: PyReadonlyArray2<'py, i64>,
        objective: &str,
        weight: Option<f64>,
    ) -> PyResult<Bound<'py, PyArray2<f32>>> {
        let rows: Vec<[f32; N_ACTIONS]> =
            self.per_cell_to(py, (field, dest, cells), objective, weight, |graph, ctg, i| {
                match ctg.regrets(graph, i) {
                    Some((r, cheapest)) => r.map(|v| (v / cheapest) as f32),
                    None => [f32::INFINITY; N_ACTIONS],
                }
            })?;
        let flat: Vec<f32> = rows.concat();
        PyArray1::from_vec(py, flat).reshape([rows.len(), N_ACTIONS])
    }

    /// Exact (energy_j, time_s) Pareto front, float64 [P, 2] sorted by energy.
    fn pareto<'py>(
        &self,
        py: Python<'py>,
        field: usize,
        origin: (usize, usize, usize),
        dest: (usize, usize, usize),
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        self.check_field(field)?;
        let front = self.between(py, field, [origin, dest], pareto_front)?;
        let flat: Vec<f64> = front.points.iter().flat_map(|p| [p.energy_j, p.time_s]).collect();
        PyArray1::from_vec(py, flat).reshape([front.points.len(), 2])
    }
}
