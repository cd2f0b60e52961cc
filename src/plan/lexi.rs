//! Lexicographic (time, energy) optimum: the least-energy path among the
//! time-optimal ones. Dijkstra-time alone returns an arbitrary path among
//! equally fast ones, whose energy can be far above the least.
//!
//! Method: the exact time-to-go `T_d` to the destination (a reverse
//! time search, stopped once the origin is settled), then an energy search
//! from the origin over the *tight* moves only, `u → v` with
//! `T_d(u) = t(u,v) + T_d(v)`. A path is time-optimal iff every move on it
//! is tight (each suffix of a shortest path is shortest, and a tight path
//! from the origin arrives in exactly `T_d(origin)`), so the least-energy
//! tight path is the lexicographic optimum. Tight moves decrease `T_d`
//! strictly, so they form a DAG and the second search is small (the
//! corridor of equally fast paths).
//!
//! Exactness: equal real times may differ in floating point by rounding
//! (the same moves summed in another order), so "equal" means within
//! [`TIME_EPS_S`](super::graph::TIME_EPS_S) = 1e-9 s. Rounding of sums of a
//! few thousand move times (each ≤ 2 s) stays below 1e-11 s, so no
//! time-optimal move is missed; and a move is only wrongly taken as tight if
//! two paths' real times differ by a non-zero amount below 1e-9 s: on a
//! uniform grid path times are `(a + b√2 + c√3)·dx/V_g` with move counts
//! a, b, c, and such a sum below 1e-9 s while non-zero needs counts in the
//! thousands (|a + b√2 + c√3| ≥ 1/(4.15 N)³ for counts ≤ N, from the norm of
//! this algebraic integer). The tests check the result against an exhaustive
//! enumeration and a lexicographic Bellman–Ford.
//!
//! When time does not depend on the wind (airspeed limit `clamp`), `T_d` is
//! the same in every field of a world: compute one [`TimeToGo`] per
//! destination and reuse it for every field and origin.

use super::dijkstra::dijkstra_until;
use super::graph::{CellGraph, Objective, TIME_EPS_S};
use super::path::PlannedPath;
use super::radix_heap::RadixHeap;

/// Time from cells to one destination, exact at least for every cell no
/// slower than the slowest origin it was computed for (or everywhere).
#[derive(Clone, Debug)]
pub struct TimeToGo {
    pub dest: usize,
    /// Seconds to the destination; INFINITY where not computed/unreachable.
    pub dist: Vec<f64>,
    /// The origins the search stopped after; empty for a complete search.
    pub origins: Vec<usize>,
}

impl TimeToGo {
    /// Reverse time search from `dest`, stopped once every cell of `origins`
    /// is settled (complete when `origins` is empty). Then it is exact for
    /// every cell no slower than the slowest origin: every cell in the
    /// bucket being settled already has its final cost (dijkstra.rs).
    pub fn new(graph: &CellGraph<'_>, dest: usize, origins: &[usize]) -> Self {
        let sp = dijkstra_until(graph, Objective::Time, dest, origins, true);
        TimeToGo { dest, dist: sp.dist, origins: origins.to_vec() }
    }

    /// Whether this time-to-go serves `origin` (complete, or stopped after it).
    pub fn serves(&self, origin: usize) -> bool {
        self.origins.is_empty() || self.origins.contains(&origin)
    }
}

/// The least-energy path among the time-optimal paths from `origin` to
/// `dest`, or `None` when unreachable.
pub fn lexicographic_time_path(graph: &CellGraph<'_>, origin: usize, dest: usize) -> Option<PlannedPath> {
    if !graph.is_free(origin) || !graph.is_free(dest) {
        return None;
    }
    let ttg = TimeToGo::new(graph, dest, &[origin]);
    lexicographic_time_path_with(graph, &ttg, origin)
}

/// [`lexicographic_time_path`] with a precomputed time-to-go of this
/// graph's grid and solid mask (any field of a world when time does not
/// depend on the wind).
///
/// # Panics
/// If `ttg` was stopped after other origins (its times may be incomplete).
pub fn lexicographic_time_path_with(
    graph: &CellGraph<'_>,
    ttg: &TimeToGo,
    origin: usize,
) -> Option<PlannedPath> {
    assert!(ttg.serves(origin), "time-to-go stopped after {:?}, not after origin {origin}", ttg.origins);
    let dest = ttg.dest;
    let td = &ttg.dist;
    if !graph.is_free(origin) || !td[origin].is_finite() {
        return None;
    }
    // Energy Dijkstra over the tight DAG; lazy deletion by cost.
    let mut energy: std::collections::HashMap<u32, (f64, u32)> = std::collections::HashMap::new();
    let mut open = RadixHeap::new();
    energy.insert(origin as u32, (0.0, u32::MAX));
    open.push(0.0, origin as u32);
    let mut done = std::collections::HashSet::new();
    while let Some((e, node)) = open.pop() {
        let u = node as usize;
        if !done.insert(node) {
            continue;
        }
        if u == dest {
            break;
        }
        let tu = td[u];
        let wu = graph.scene.wind_at(u);
        graph.for_each_neighbour(u, false, |a, v| {
            let t = graph.weight_in(Objective::Time, a, wu, graph.scene.wind_at(v));
            let tv = td[v];
            if !(tv.is_finite() && t.is_finite() && (tu - t - tv).abs() <= TIME_EPS_S) {
                return;
            }
            let ne = e + graph.weight_in(Objective::Energy, a, wu, graph.scene.wind_at(v));
            let slot = energy.entry(v as u32).or_insert((f64::INFINITY, u32::MAX));
            if ne < slot.0 {
                *slot = (ne, node);
                open.push_monotone(ne, v as u32);
            }
        });
    }
    energy.get(&(dest as u32))?;
    let mut cells = vec![dest];
    let mut c = dest as u32;
    while c as usize != origin {
        c = energy[&c].1;
        cells.push(c as usize);
    }
    cells.reverse();
    Some(PlannedPath::from_cells(graph, &graph.scene.grid, cells))
}
