//! Planners over the implicit 26-neighbour graph of free cells, weighted by
//! THE move cost of [`crate::flight::EnergyModel`]:
//!
//! - [`shortest_path`] / [`dijkstra`]: single objective (energy, time, or a
//!   weighted sum); the path's in-order cost sums equal what the
//!   environment adds up when the path is replayed.
//! - [`pareto_front`]: the exact (energy, time) front, BOA*.
//! - [`CostToGo`]: the optimal next move from any cell to one destination.
//!
//! Invariants: pure, no IO, no edge list (neighbours come from precomputed
//! offsets), the only cost is the flight stage's move cost.
//!
//! ```
//! use teevtol::flight::synthetic::{synthetic_world, SyntheticSpec};
//! use teevtol::flight::EnergyConfig;
//! use teevtol::plan::{pareto_front, shortest_path, CellGraph, Objective};
//! let world = synthetic_world(&SyntheticSpec::default(), &EnergyConfig::default());
//! let g = CellGraph::new(&world.scenes[0], &world.model);
//! let p = &world.pools.stages[2][0];
//! let (o, d) = (world.grid().index(p.origin), world.grid().index(p.dest));
//! let e = shortest_path(&g, Objective::Energy, o, d).unwrap();
//! let t = shortest_path(&g, Objective::Time, o, d).unwrap();
//! let front = pareto_front(&g, o, d);
//! assert!((front.points.first().unwrap().energy_j - e.energy_j()).abs() < 1e-6);
//! assert!((front.points.last().unwrap().time_s - t.time_s()).abs() < 1e-9);
//! ```

mod astar;
mod buckets;
mod dijkstra;
mod expert;
mod export;
mod graph;
mod lexi;
mod many;
mod pareto;
mod path;
mod radix_heap;

pub use astar::{astar, LowerBound, Workspace};
pub use dijkstra::{dijkstra, dijkstra_threads, dijkstra_until, shortest_path, ShortestPaths};
pub use expert::CostToGo;
pub use export::{path_json, path_vtp, PATH_SCHEMA};
pub use graph::{CellGraph, Objective, TIME_EPS_S};
pub use lexi::{lexicographic_time_path, lexicographic_time_path_with, TimeToGo};
pub use many::{
    references, PairReferences, RefRequest, LANDMARKS, LANDMARK_MIN_QUERIES, REVERSE_MIN_ORIGINS,
};
pub use pareto::{pareto_front, pareto_front_with, ParetoFront, ParetoPoint};
pub use path::PlannedPath;
