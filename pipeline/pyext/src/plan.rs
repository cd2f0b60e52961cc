//! `World.dijkstra` / `World.pareto` / `World.expert_actions`: the crate's planners, wrapped (run
//! with the GIL released).

use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use teevtol::flight::World;
use teevtol::plan::{pareto_front, shortest_path, CellGraph, CostToGo, Objective};

use crate::{path_dict, value_err};

fn cell_index(world: &World, c: (usize, usize, usize)) -> PyResult<usize> {
    let g = world.grid();
    let c = [c.0, c.1, c.2];
    if !(0..3).all(|a| c[a] < g.shape[a]) {
        return Err(value_err(format!("cell {c:?} outside the grid of shape {:?}", g.shape)));
    }
    Ok(g.index(c))
}

fn endpoints(world: &World, o: (usize, usize, usize), d: (usize, usize, usize)) -> PyResult<(usize, usize)> {
    Ok((cell_index(world, o)?, cell_index(world, d)?))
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

/// The optimal next action from each of `cells` ([N, 3]) towards `dest`
/// (one reverse Dijkstra); -1 at the destination or where it is unreachable.
pub(crate) fn expert_actions<'py>(
    py: Python<'py>,
    world: &World,
    field: usize,
    dest: (usize, usize, usize),
    cells: PyReadonlyArray2<'py, i64>,
    objective: &str,
    weight: Option<f64>,
) -> PyResult<Bound<'py, PyArray1<i64>>> {
    let obj = objective_of(objective, weight)?;
    let d = cell_index(world, dest)?;
    let cells = cells.as_array();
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
    let actions: Vec<i64> = with_graph(py, world, field, |graph| {
        let ctg = CostToGo::new(graph, obj, d);
        idx.iter().map(|&i| ctg.best_move(graph, i).map_or(-1, |a| a as i64)).collect()
    });
    Ok(PyArray1::from_vec(py, actions))
}

/// `f` on the move graph of field `field`, with the GIL released.
fn with_graph<R: Send>(
    py: Python<'_>,
    world: &World,
    field: usize,
    f: impl FnOnce(&CellGraph<'_>) -> R + Send,
) -> R {
    py.detach(|| f(&CellGraph::new(&world.scenes[field], &world.model)))
}

pub(crate) fn dijkstra<'py>(
    py: Python<'py>,
    world: &World,
    field: usize,
    origin: (usize, usize, usize),
    dest: (usize, usize, usize),
    objective: &str,
    weight: Option<f64>,
) -> PyResult<Option<Bound<'py, PyDict>>> {
    let obj = objective_of(objective, weight)?;
    let (o, d) = endpoints(world, origin, dest)?;
    let path = with_graph(py, world, field, |g| shortest_path(g, obj, o, d));
    path.map(|p| path_dict(py, &p.record)).transpose()
}

pub(crate) fn pareto<'py>(
    py: Python<'py>,
    world: &World,
    field: usize,
    origin: (usize, usize, usize),
    dest: (usize, usize, usize),
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let (o, d) = endpoints(world, origin, dest)?;
    let front = with_graph(py, world, field, |g| pareto_front(g, o, d));
    let flat: Vec<f64> = front.points.iter().flat_map(|p| [p.energy_j, p.time_s]).collect();
    PyArray1::from_vec(py, flat).reshape([front.points.len(), 2])
}
