//! Single-objective Dijkstra over the implicit graph (binary heap, lazy
//! deletion, flat `f64` distance and `u32` parent arrays).

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use super::graph::{CellGraph, Objective};
use super::path::PlannedPath;

/// Min-heap entry ordered by cost (total order on f64; costs are finite).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Entry {
    pub cost: f64,
    pub node: u32,
}

impl Eq for Entry {}

impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        other.cost.total_cmp(&self.cost).then_with(|| other.node.cmp(&self.node))
    }
}

impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// Distances and parents of a (possibly early-stopped) search.
#[derive(Clone, Debug)]
pub struct ShortestPaths {
    /// Cost from the source (forward) or to the target (reverse); INFINITY
    /// where unreached.
    pub dist: Vec<f64>,
    /// Predecessor (forward) or successor (reverse); `u32::MAX` for none.
    pub parent: Vec<u32>,
    pub source: usize,
    /// Nodes settled.
    pub settled: usize,
}

impl ShortestPaths {
    /// Cells from the source to `target` (forward searches), or `None`.
    pub fn cells_to(&self, target: usize) -> Option<Vec<usize>> {
        if !self.dist[target].is_finite() {
            return None;
        }
        let mut cells = vec![target];
        let mut c = target;
        while c != self.source {
            c = self.parent[c] as usize;
            cells.push(c);
        }
        cells.reverse();
        Some(cells)
    }
}

/// Dijkstra from `source` (reverse: costs *to* `source` over incoming
/// edges), stopping once `stop_at` is settled when given.
pub fn dijkstra(
    graph: &CellGraph<'_>,
    objective: Objective,
    source: usize,
    stop_at: Option<usize>,
    reverse: bool,
) -> ShortestPaths {
    let n = graph.n_cells();
    let mut dist = vec![f64::INFINITY; n];
    let mut parent = vec![u32::MAX; n];
    let mut heap = BinaryHeap::with_capacity(1024);
    let mut settled = 0;
    if graph.is_free(source) {
        dist[source] = 0.0;
        heap.push(Entry { cost: 0.0, node: source as u32 });
    }
    while let Some(Entry { cost, node }) = heap.pop() {
        let u = node as usize;
        if cost > dist[u] {
            continue;
        }
        settled += 1;
        if stop_at == Some(u) {
            break;
        }
        graph.for_each_neighbour(u, reverse, |a, v| {
            let w = if reverse { graph.weight(objective, a, v, u) } else { graph.weight(objective, a, u, v) };
            let nd = cost + w;
            if nd < dist[v] {
                dist[v] = nd;
                parent[v] = node;
                heap.push(Entry { cost: nd, node: v as u32 });
            }
        });
    }
    ShortestPaths { dist, parent, source, settled }
}

/// The optimal path from `origin` to `dest` for `objective`, or `None` when
/// `dest` cannot be reached (or either cell is solid).
pub fn shortest_path(
    graph: &CellGraph<'_>,
    objective: Objective,
    origin: usize,
    dest: usize,
) -> Option<PlannedPath> {
    if !graph.is_free(dest) {
        return None;
    }
    let sp = dijkstra(graph, objective, origin, Some(dest), false);
    let cells = sp.cells_to(dest)?;
    Some(PlannedPath::from_cells(graph, &graph.scene.grid, cells))
}
