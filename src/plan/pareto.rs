//! The exact bi-objective (energy, time) Pareto front of one OD pair:
//! BOA* (Hernández et al., "Simple and efficient bi-objective search
//! algorithms via fast dominance checks", 2023) with exact single-objective
//! distances-to-goal as (consistent) heuristics. Label-setting, so it finds
//! every non-dominated cost vector, convex or not — unlike a weighted-sum
//! sweep.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use super::dijkstra::dijkstra;
use super::graph::{CellGraph, Objective};
use super::path::PlannedPath;

/// Two labels whose times differ by less than this are one time value:
/// sums of the same move times in another order differ by rounding only.
const TIME_EPS_S: f64 = 1e-9;

/// One point of the front with its path.
#[derive(Clone, Debug, PartialEq)]
pub struct ParetoPoint {
    pub energy_j: f64,
    pub time_s: f64,
    pub path: PlannedPath,
}

/// The front, sorted by increasing energy (so decreasing time), with search statistics.
#[derive(Clone, Debug, Default)]
pub struct ParetoFront {
    pub points: Vec<ParetoPoint>,
    /// Labels created (a measure of the search effort).
    pub labels: usize,
}

#[derive(Clone, Copy)]
struct Label {
    node: u32,
    parent: u32,
    g1: f64,
    g2: f64,
}

#[derive(Clone, Copy, PartialEq)]
struct Open {
    f1: f64,
    f2: f64,
    id: u32,
}

impl Eq for Open {}

impl Ord for Open {
    fn cmp(&self, o: &Self) -> Ordering {
        o.f1.total_cmp(&self.f1).then_with(|| o.f2.total_cmp(&self.f2)).then_with(|| o.id.cmp(&self.id))
    }
}

impl PartialOrd for Open {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}

/// The Pareto front from `origin` to `dest`; empty when unreachable.
pub fn pareto_front(graph: &CellGraph<'_>, origin: usize, dest: usize) -> ParetoFront {
    if !graph.is_free(origin) || !graph.is_free(dest) {
        return ParetoFront::default();
    }
    // Exact costs-to-go of each objective: admissible and consistent.
    let h1 = dijkstra(graph, Objective::Energy, dest, None, true).dist;
    let h2 = dijkstra(graph, Objective::Time, dest, None, true).dist;
    if !h1[origin].is_finite() {
        return ParetoFront::default();
    }
    let mut g2min = vec![f64::INFINITY; graph.n_cells()];
    let mut labels = vec![Label { node: origin as u32, parent: u32::MAX, g1: 0.0, g2: 0.0 }];
    let mut open = BinaryHeap::new();
    open.push(Open { f1: h1[origin], f2: h2[origin], id: 0 });
    let mut solutions: Vec<u32> = Vec::new();
    while let Some(Open { f2, id, .. }) = open.pop() {
        let l = labels[id as usize];
        let u = l.node as usize;
        if l.g2 >= g2min[u] - TIME_EPS_S || f2 >= g2min[dest] - TIME_EPS_S {
            continue;
        }
        g2min[u] = l.g2;
        if u == dest {
            solutions.push(id);
            continue;
        }
        graph.for_each_neighbour(u, false, |a, v| {
            // Time is wind-independent and cheap: prune on it before costing
            // the energy of the move.
            let g2 = l.g2 + graph.model.time_s(a);
            if g2 >= g2min[v] - TIME_EPS_S || g2 + h2[v] >= g2min[dest] - TIME_EPS_S {
                return;
            }
            let g1 = l.g1 + graph.edge_cost(a, u, v).0;
            let nid = labels.len() as u32;
            labels.push(Label { node: v as u32, parent: id, g1, g2 });
            open.push(Open { f1: g1 + h1[v], f2: g2 + h2[v], id: nid });
        });
    }
    let grid = &graph.scene.grid;
    let points = solutions
        .iter()
        .map(|&id| {
            let mut cells = Vec::new();
            let mut c = id;
            while c != u32::MAX {
                cells.push(labels[c as usize].node as usize);
                c = labels[c as usize].parent;
            }
            cells.reverse();
            let l = labels[id as usize];
            ParetoPoint { energy_j: l.g1, time_s: l.g2, path: PlannedPath::from_cells(graph, grid, cells) }
        })
        .collect();
    ParetoFront { points, labels: labels.len() }
}
