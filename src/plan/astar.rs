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

use super::dijkstra::dijkstra;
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
    landmarks: Option<Landmarks>,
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
        LowerBound { per_m, climb_per_m, subset_len, shape: graph.shape, dz: s[2], landmarks: None }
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

    /// Adds ALT landmark bounds (Goldberg & Harrelson 2005): exact costs
    /// to and from `k` landmark cells spread over the grid's perimeter
    /// (2k complete searches, done once per field), so that
    /// `h(v) = max(lattice bound, max_L d(v,L) − d(t,L), d(L,t) − d(L,v))`.
    /// Each landmark term is a lower bound by the triangle inequality and
    /// consistent (a difference of exact shortest-path distances), and a
    /// maximum of consistent bounds is consistent. `objective` must be the
    /// one this bound was built for.
    pub fn with_landmarks(mut self, graph: &CellGraph<'_>, objective: Objective, k: usize) -> Self {
        self.landmarks = (k > 0).then(|| Landmarks::new(graph, objective, k));
        self
    }

    /// The landmark cells (empty without landmarks).
    pub fn landmark_cells(&self) -> &[usize] {
        self.landmarks.as_ref().map_or(&[], |l| &l.cells)
    }

    #[inline]
    fn cell(&self, idx: usize) -> [usize; 3] {
        let [nx, ny, _] = self.shape;
        [idx % nx, (idx / nx) % ny, idx / (nx * ny)]
    }
}

/// Exact costs between every cell and a few landmark cells, laid out per
/// cell (`k` costs to the landmarks, then `k` from them) so that one
/// heuristic evaluation reads one or two cache lines.
#[derive(Clone, Debug)]
struct Landmarks {
    k: usize,
    cells: Vec<usize>,
    table: Vec<f64>,
    /// Subtracted from every landmark bound: the rounding of the searches'
    /// sums (< 1e-13 relative) must not make a bound exceed a real cost.
    margin: f64,
}

impl Landmarks {
    fn new(graph: &CellGraph<'_>, objective: Objective, k: usize) -> Self {
        let cells = perimeter_cells(graph, k);
        let k = cells.len();
        let n = graph.n_cells();
        use rayon::prelude::*;
        let searches: Vec<Vec<f64>> = (0..2 * k)
            .into_par_iter()
            .map(|j| dijkstra(graph, objective, cells[j % k], None, j < k).dist)
            .collect();
        let mut table = vec![f64::INFINITY; n * 2 * k];
        let mut max_d = 0.0f64;
        for (j, d) in searches.iter().enumerate() {
            for (v, &x) in d.iter().enumerate() {
                table[v * 2 * k + j] = x;
                if x.is_finite() {
                    max_d = max_d.max(x);
                }
            }
        }
        Landmarks { k, cells, table, margin: 1e-12 * max_d }
    }

    /// The destination's own entries, read once per query.
    fn at(&self, v: usize) -> &[f64] {
        &self.table[v * 2 * self.k..(v + 1) * 2 * self.k]
    }

    /// max over landmarks of d(v,L) − d(t,L) and d(L,t) − d(L,v); terms
    /// with an infinite subtrahend say nothing and drop out (NaN or −∞
    /// lose to any number in `max`). An infinite d(v,L) with a finite
    /// d(t,L) means v cannot reach t: +∞ is then exact.
    #[inline(always)]
    fn h(&self, v: usize, dest: &[f64]) -> f64 {
        let k = self.k;
        let row = &self.table[v * 2 * k..(v + 1) * 2 * k];
        let mut best = f64::NEG_INFINITY;
        for j in 0..k {
            best = best.max(row[j] - dest[j]);
            best = best.max(dest[k + j] - row[k + j]);
        }
        best - self.margin
    }
}

/// `k` free cells spread evenly along the grid's lateral perimeter at mid
/// height (the nearest free cell of each column, searching up then down).
fn perimeter_cells(graph: &CellGraph<'_>, k: usize) -> Vec<usize> {
    let [nx, ny, nz] = graph.shape;
    let (w, h) = ((nx - 1) as f64, (ny - 1) as f64);
    let perimeter = 2.0 * (w + h);
    let mut out = Vec::with_capacity(k);
    for j in 0..k {
        // Arc length along the edges y = 0, x = w, y = h, x = 0 in turn.
        let s = perimeter * j as f64 / k as f64;
        let (x, y) = if s < w {
            (s, 0.0)
        } else if s < w + h {
            (w, s - w)
        } else if s < 2.0 * w + h {
            (w - (s - w - h), h)
        } else {
            (0.0, h - (s - 2.0 * w - h))
        };
        let (i, jj) = (x.round() as usize, y.round() as usize);
        let zs = (nz / 2..nz).chain((0..nz / 2).rev());
        let free = zs.map(|z| (z * ny + jj) * nx + i).find(|&c| graph.is_free(c));
        if let Some(c) = free.filter(|c| !out.contains(c)) {
            out.push(c);
        }
    }
    out
}

/// Per-node search state in one 16-byte record: cost, parent, and the
/// generation stamp (`2·generation`, `+1` once expanded).
#[derive(Clone, Copy)]
struct Rec {
    g: f64,
    parent: u32,
    stamp: u32,
}

/// Reusable scratch space of point-to-point searches on one grid size.
pub struct Workspace {
    rec: Vec<Rec>,
    generation: u32,
    /// Nodes expanded by the last search.
    pub expanded: usize,
}

impl Workspace {
    pub fn new(n_cells: usize) -> Self {
        Workspace {
            rec: vec![Rec { g: f64::INFINITY, parent: u32::MAX, stamp: 0 }; n_cells],
            generation: 0,
            expanded: 0,
        }
    }

    /// Starts a search: a new generation (entries of older ones read as unseen).
    fn begin(&mut self, n_cells: usize) -> u32 {
        if self.rec.len() != n_cells {
            *self = Workspace::new(n_cells);
        }
        self.generation += 1;
        if self.generation >= u32::MAX / 2 {
            self.rec.iter_mut().for_each(|r| r.stamp = 0);
            self.generation = 1;
        }
        self.expanded = 0;
        2 * self.generation
    }

    fn cells_to(&self, origin: usize, dest: usize) -> Vec<usize> {
        let mut cells = vec![dest];
        let mut c = dest;
        while c != origin {
            c = self.rec[c].parent as usize;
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
    let seen = ws.begin(graph.n_cells());
    let closed = seen | 1;
    if !graph.is_free(origin) || !graph.is_free(dest) {
        return None;
    }
    let [nx, ny, nz] = graph.shape;
    let dc = bound.cell(dest);
    let lm = bound.landmarks.as_ref();
    let dest_lm: Vec<f64> = lm.map(|l| l.at(dest).to_vec()).unwrap_or_default();
    let h = |v: usize, vc: [usize; 3]| {
        let base = bound.h(vc, dc);
        match lm {
            Some(l) => base.max(l.h(v, &dest_lm)),
            None => base,
        }
    };
    // Least possible weight of each edge, to skip neighbours that cannot
    // improve before costing the move (as in dijkstra.rs).
    let lower = graph.edge_lower_bounds(objective);
    let solid = graph.scene.solid();
    let scene = graph.scene;
    let mut open = RadixHeap::new();
    ws.rec[origin] = Rec { g: 0.0, parent: u32::MAX, stamp: seen };
    open.push(h(origin, bound.cell(origin)), origin as u32);
    while let Some((_, node)) = open.pop() {
        let u = node as usize;
        let me = ws.rec[u];
        // An entry of an expanded node is stale: its lowest entry, pushed
        // with its current cost, came out first.
        if me.stamp == closed {
            continue;
        }
        ws.rec[u].stamp = closed;
        ws.expanded += 1;
        if u == dest {
            let cells = ws.cells_to(origin, dest);
            return Some(PlannedPath::from_cells(graph, &graph.scene.grid, cells));
        }
        let gu = me.g;
        let c = [u % nx, (u / nx) % ny, u / (nx * ny)];
        let interior = c[0] >= 1 && c[0] + 1 < nx && c[1] >= 1 && c[1] + 1 < ny && c[2] >= 1 && c[2] + 1 < nz;
        let wu = scene.wind_at(u);
        for (e, lo) in graph.edges.iter().zip(&lower) {
            let vc = [0, 1, 2].map(|i| c[i].wrapping_add_signed(e.d[i] as isize));
            if !interior && !(0..3).all(|i| vc[i] < graph.shape[i]) {
                continue;
            }
            let v = u.wrapping_add_signed(e.delta);
            if solid[v] != 0 {
                continue;
            }
            let r = ws.rec[v];
            let gv = if r.stamp & !1 == seen { r.g } else { f64::INFINITY };
            if gv <= gu + lo {
                continue;
            }
            let nd = gu + graph.weight_in(objective, e.action as usize, wu, scene.wind_at(v));
            if nd < gv {
                // Also reopens an expanded node (rounding only; module note).
                ws.rec[v] = Rec { g: nd, parent: node, stamp: seen };
                open.push_monotone(nd + h(v, vc), v as u32);
            }
        }
    }
    None
}
