//! A* for one (origin, destination) pair with a field-wide lower bound as
//! heuristic, on reusable per-thread scratch space (no O(cells) reset per
//! query: entries carry the query's generation stamp).
//!
//! The heuristic ([`LowerBound`]) is "the cheapest possible cost per metre
//! in that field times the distance", made exact for the lattice:
//!
//! - *Distance*: the shortest 26-neighbour lattice path between two cells in
//!   empty space, `L(Δ)`. With per-axis cell counts `n₁ ≥ n₂ ≥ n₃` (axes
//!   sorted by count) it is `n₃·ℓ(1,2,3) + (n₂−n₃)·ℓ(1,2) + (n₁−n₂)·ℓ(1)`,
//!   where `ℓ(S)` is the length of a move along the axes in `S`. Why this is
//!   the minimum: every lattice path that realises Δ uses axis `i` in at
//!   least `nᵢ` moves; ℓ(S) = √(Σ_{i∈S} sᵢ²) is a concave function of a
//!   modular function, hence submodular, so replacing two moves A, B by
//!   A∪B, A∩B never lengthens the path (uncrossing); repeated uncrossing
//!   ends at a chain of nested axis sets, and the chain with these counts is
//!   the one above. Obstacles only lengthen paths, so `L` is a lower bound
//!   of every path's length, and `L` satisfies the triangle inequality
//!   (it is a shortest-path metric).
//! - *Cost per metre*: every move of action `a` costs `time·P(V) + climb`
//!   with `time = len/V_g`. The airspeed is `V = |v_g − w|` with `|v_g| =
//!   V_g`, so `|V − V_g| ≤ |w| ≤ w_max` (the largest wind speed over the
//!   field's free cells: the planners' wind is the mean of two such cells).
//!   P is convex in V with its minimum at V*; clamping to `[V_min, V_max]`
//!   keeps V in `[clamp(V_g−w_max), clamp(V_g+w_max)]`, so
//!   `P(V) ≥ P_lo = P(clamp(V*, lo, hi))` and a move costs at least
//!   `len · P_lo / V_g` plus its climb energy.
//! - *Climb* (extended mode): a path from z to z_d climbs at least
//!   `max(0, z_d − z)` metres in up-moves, each metre costing `M g / η`.
//!
//! Admissible: h(u) ≤ every path's cost to the destination, by the three
//! bounds. Consistent: h(u) ≤ c(u, v) + h(v) for every move, because
//! `L(u,d) ≤ len(u,v) + L(v,d)`, `ρ·len(u,v) ≤ c(u,v)` and
//! `max(0, z_d−z_u) ≤ max(0, z_v−z_u) + max(0, z_d−z_v)`. The bound is
//! shrunk by 1e-10 relative so that rounding never makes it exceed a real
//! cost, and a node whose cost improves after expansion (possible only
//! through rounding) is reopened, so A* returns Dijkstra's optimum.

use super::graph::{CellGraph, Objective};
use super::path::PlannedPath;
use super::radix_heap::RadixHeap;

/// Relative safety margin of the heuristic against rounding.
const H_SHRINK: f64 = 1.0 - 1e-10;

/// The A* heuristic of one field and objective (see the module note).
#[derive(Clone, Debug)]
pub struct LowerBound {
    /// Cost per metre of path every move pays at least.
    per_m: f64,
    /// Cost per metre of net climb.
    climb_per_m: f64,
    /// Move length along the axis set of each bitmask (bit i: axis i).
    subset_len: [f64; 8],
    shape: [usize; 3],
    dz: f64,
}

impl LowerBound {
    /// The bound for `objective` in the graph's field: one pass over the
    /// free cells' winds (O(cells), no move costs).
    pub fn new(graph: &CellGraph<'_>, objective: Objective) -> Self {
        let scene = graph.scene;
        let w_max = (0..graph.n_cells())
            .filter(|&i| graph.is_free(i))
            .map(|i| {
                let w = scene.wind_at(i).map(|x| x as f64);
                (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt()
            })
            .fold(0.0, f64::max);
        Self::with_max_wind(graph, objective, w_max)
    }

    /// The bound for winds of speed at most `w_max` (m/s) anywhere.
    pub fn with_max_wind(graph: &CellGraph<'_>, objective: Objective, w_max: f64) -> Self {
        let model = graph.model;
        let cfg = model.config();
        let vg = cfg.ground_speed_m_s;
        let (vmin, vmax) = (cfg.airspeed_min_m_s, cfg.airspeed_max_m_s);
        let lo = (vg - w_max).clamp(vmin, vmax);
        let hi = (vg + w_max).clamp(vmin, vmax);
        let p_lo = model.electric_power_w(model.min_power_airspeed().clamp(lo, hi));
        let energy_per_m = p_lo / vg;
        let climb = model.climb_j_per_m();
        let (per_m, climb_per_m) = match objective {
            Objective::Energy => (energy_per_m, climb),
            Objective::Time => (1.0 / vg, 0.0),
            Objective::Weighted(w) => (w * energy_per_m + (1.0 - w) / vg, w * climb),
        };
        let s = graph.scene.grid.spacing;
        let subset_len = std::array::from_fn(|m| {
            (0..3).filter(|i| m & (1 << i) != 0).map(|i| s[i] * s[i]).sum::<f64>().sqrt()
        });
        LowerBound { per_m, climb_per_m, subset_len, shape: graph.shape, dz: s[2] }
    }

    /// Shortest empty-space lattice path length between two cells, m.
    #[inline]
    pub fn lattice_length_m(&self, a: [usize; 3], b: [usize; 3]) -> f64 {
        let n = [0, 1, 2].map(|i| a[i].abs_diff(b[i]));
        // Axes sorted by count, largest first.
        let (mut i1, mut i2, mut i3) = (0, 1, 2);
        if n[i1] < n[i2] {
            std::mem::swap(&mut i1, &mut i2);
        }
        if n[i2] < n[i3] {
            std::mem::swap(&mut i2, &mut i3);
        }
        if n[i1] < n[i2] {
            std::mem::swap(&mut i1, &mut i2);
        }
        let (m1, m12) = (1 << i1, (1 << i1) | (1 << i2));
        n[i3] as f64 * self.subset_len[7]
            + (n[i2] - n[i3]) as f64 * self.subset_len[m12]
            + (n[i1] - n[i2]) as f64 * self.subset_len[m1]
    }

    /// h(cell → dest).
    #[inline]
    pub fn h(&self, cell: [usize; 3], dest: [usize; 3]) -> f64 {
        let climb = dest[2].saturating_sub(cell[2]) as f64 * self.dz;
        (self.per_m * self.lattice_length_m(cell, dest) + self.climb_per_m * climb) * H_SHRINK
    }

    #[inline]
    fn cell(&self, idx: usize) -> [usize; 3] {
        let [nx, ny, _] = self.shape;
        [idx % nx, (idx / nx) % ny, idx / (nx * ny)]
    }
}

/// Reusable scratch space of point-to-point searches on one grid size.
pub struct Workspace {
    g: Vec<f64>,
    parent: Vec<u32>,
    /// Generation at which `g`/`parent` were last written.
    seen: Vec<u32>,
    /// Generation at which the node was last expanded.
    closed: Vec<u32>,
    generation: u32,
    /// Nodes expanded by the last search.
    pub expanded: usize,
}

impl Workspace {
    pub fn new(n_cells: usize) -> Self {
        Workspace {
            g: vec![f64::INFINITY; n_cells],
            parent: vec![u32::MAX; n_cells],
            seen: vec![0; n_cells],
            closed: vec![0; n_cells],
            generation: 0,
            expanded: 0,
        }
    }

    fn begin(&mut self, n_cells: usize) {
        if self.g.len() != n_cells {
            *self = Workspace::new(n_cells);
        }
        self.generation = self.generation.wrapping_add(1);
        if self.generation == 0 {
            self.seen.fill(0);
            self.closed.fill(0);
            self.generation = 1;
        }
        self.expanded = 0;
    }

    #[inline(always)]
    fn g(&self, v: usize) -> f64 {
        if self.seen[v] == self.generation {
            self.g[v]
        } else {
            f64::INFINITY
        }
    }

    #[inline(always)]
    fn set(&mut self, v: usize, g: f64, parent: u32) {
        self.g[v] = g;
        self.parent[v] = parent;
        self.seen[v] = self.generation;
    }

    fn cells_to(&self, origin: usize, dest: usize) -> Vec<usize> {
        let mut cells = vec![dest];
        let mut c = dest;
        while c != origin {
            c = self.parent[c] as usize;
            cells.push(c);
        }
        cells.reverse();
        cells
    }
}

/// The optimal `objective` path from `origin` to `dest` by A*, or `None`
/// when unreachable (or either cell is solid). `bound` must have been built
/// for this graph's field and this objective.
pub fn astar(
    graph: &CellGraph<'_>,
    objective: Objective,
    bound: &LowerBound,
    origin: usize,
    dest: usize,
    ws: &mut Workspace,
) -> Option<PlannedPath> {
    astar_cost(graph, objective, bound, origin, dest, ws)?;
    let cells = ws.cells_to(origin, dest);
    Some(PlannedPath::from_cells(graph, &graph.scene.grid, cells))
}

/// The optimal cost alone (the path stays in `ws` until the next search).
pub fn astar_cost(
    graph: &CellGraph<'_>,
    objective: Objective,
    bound: &LowerBound,
    origin: usize,
    dest: usize,
    ws: &mut Workspace,
) -> Option<f64> {
    ws.begin(graph.n_cells());
    if !graph.is_free(origin) || !graph.is_free(dest) {
        return None;
    }
    let dc = bound.cell(dest);
    let mut open = RadixHeap::new();
    ws.set(origin, 0.0, u32::MAX);
    open.push(bound.h(bound.cell(origin), dc), origin as u32);
    while let Some((_, node)) = open.pop() {
        let u = node as usize;
        let gu = ws.g(u);
        // An entry of an already expanded node is stale: its lowest entry,
        // pushed with its current cost, came out first.
        if ws.closed[u] == ws.generation {
            continue;
        }
        ws.closed[u] = ws.generation;
        ws.expanded += 1;
        if u == dest {
            return Some(gu);
        }
        let wu = graph.scene.wind_at(u);
        graph.for_each_neighbour(u, false, |a, v| {
            let nd = gu + graph.weight_in(objective, a, wu, graph.scene.wind_at(v));
            if nd < ws.g(v) {
                ws.set(v, nd, node);
                // Reopen (rounding only; see the module note).
                if ws.closed[v] == ws.generation {
                    ws.closed[v] = 0;
                }
                open.push_monotone(nd + bound.h(bound.cell(v), dc), v as u32);
            }
        });
    }
    None
}
