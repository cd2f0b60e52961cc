//! `World.dijkstra` / `World.pareto`: the crate's planners, wrapped (run
//! with the GIL released).

use numpy::{PyArray1, PyArray2, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use teevtol::flight::World;
use teevtol::plan::{pareto_front, shortest_path, CellGraph, Objective};

use crate::{path_dict, value_err};

fn endpoints(world: &World, o: (usize, usize, usize), d: (usize, usize, usize)) -> PyResult<(usize, usize)> {
    let g = world.grid();
    for c in [[o.0, o.1, o.2], [d.0, d.1, d.2]] {
        if !(0..3).all(|a| c[a] < g.shape[a]) {
            return Err(value_err(format!("cell {c:?} outside the grid of shape {:?}", g.shape)));
        }
    }
    Ok((g.index([o.0, o.1, o.2]), g.index([d.0, d.1, d.2])))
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
    let obj = match (objective, weight) {
        ("energy", None) => Objective::Energy,
        ("time", None) => Objective::Time,
        ("weighted", Some(w)) if (0.0..=1.0).contains(&w) => Objective::Weighted(w),
        _ => {
            return Err(value_err(format!(
                "objective must be \"energy\", \"time\" or \"weighted\" with weight in [0, 1]; got {objective:?}, {weight:?}"
            )))
        }
    };
    let (o, d) = endpoints(world, origin, dest)?;
    let path = py.detach(|| {
        let g = CellGraph::new(&world.scenes[field], &world.model);
        shortest_path(&g, obj, o, d)
    });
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
    let front = py.detach(|| {
        let g = CellGraph::new(&world.scenes[field], &world.model);
        pareto_front(&g, o, d)
    });
    let flat: Vec<f64> = front.points.iter().flat_map(|p| [p.energy_j, p.time_s]).collect();
    PyArray1::from_vec(py, flat).reshape([front.points.len(), 2])
}
