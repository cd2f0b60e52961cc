//! The exact bi-objective (energy, time) Pareto front of one OD pair:
//! BOA* (Hernández et al., "Simple and efficient bi-objective search
//! algorithms via fast dominance checks", 2023) with exact single-objective
//! distances-to-goal as (consistent) heuristics. Label-setting, so it finds
//! every non-dominated cost vector, convex or not — unlike a weighted-sum
//! sweep.
//!
//! The open list is a monotone radix heap on f1 (energy + energy-to-go)
//! rather than a binary heap ordered by (f1, f2): popping millions of labels
//! from a binary heap dominated the run time. Labels with equal f1 may then
//! pop out of f2 order, which only expands a few extra labels and can admit
//! a weakly dominated goal label; the front is filtered for that at the end.

use super::dijkstra::dijkstra;
use super::graph::{CellGraph, Objective, TIME_EPS_S};
use super::path::PlannedPath;
use super::radix_heap::RadixHeap;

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

/// The Pareto front from `origin` to `dest`; empty when unreachable.
pub fn pareto_front(graph: &CellGraph<'_>, origin: usize, dest: usize) -> ParetoFront {
    if !graph.is_free(origin) || !graph.is_free(dest) {
        return ParetoFront::default();
    }
    // Exact costs-to-go of each objective: admissible and consistent.
    let h1 = dijkstra(graph, Objective::Energy, dest, None, true).dist;
    let h2 = dijkstra(graph, Objective::Time, dest, None, true).dist;
    pareto_front_with(graph, origin, dest, &h1, &h2)
}

/// [`pareto_front`] with the exact energy-to-go `h1` and time-to-go `h2`
/// of `dest` over every cell (complete reverse searches: one per
/// destination serves every origin, and `h2` every field when time does not
/// depend on the wind).
pub fn pareto_front_with(
    graph: &CellGraph<'_>,
    origin: usize,
    dest: usize,
    h1: &[f64],
    h2: &[f64],
) -> ParetoFront {
    if !graph.is_free(origin) || !graph.is_free(dest) {
        return ParetoFront::default();
    }
    if !h1[origin].is_finite() {
        return ParetoFront::default();
    }
    let mut g2min = vec![f64::INFINITY; graph.n_cells()];
    let mut labels = vec![Label { node: origin as u32, parent: u32::MAX, g1: 0.0, g2: 0.0 }];
    let mut open = RadixHeap::new();
    open.push(h1[origin], 0);
    let mut solutions: Vec<u32> = Vec::new();
    while let Some((_, id)) = open.pop() {
        let l = labels[id as usize];
        let u = l.node as usize;
        if l.g2 >= g2min[u] - TIME_EPS_S || l.g2 + h2[u] >= g2min[dest] - TIME_EPS_S {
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
            if !g1.is_finite() {
                return; // forbidden by the airspeed rule
            }
            let nid = labels.len() as u32;
            labels.push(Label { node: v as u32, parent: id, g1, g2 });
            open.push_monotone(g1 + h1[v], nid);
        });
    }
    // Keep the strictly non-dominated goal labels (see the module note).
    solutions.sort_by(|&a, &b| {
        let (la, lb) = (labels[a as usize], labels[b as usize]);
        la.g1.total_cmp(&lb.g1).then(la.g2.total_cmp(&lb.g2))
    });
    let mut kept: Vec<u32> = Vec::with_capacity(solutions.len());
    for id in solutions {
        let g2 = labels[id as usize].g2;
        if kept.last().is_none_or(|&k| g2 < labels[k as usize].g2 - TIME_EPS_S) {
            kept.push(id);
        }
    }
    let grid = &graph.scene.grid;
    let points = kept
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
