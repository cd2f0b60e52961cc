//! Single-objective Dijkstra over the implicit graph: Dinitz's bucket queue
//! (every edge weighs at least the bucket width, so a bucket is settled as a
//! whole, in memory order), lazy deletion, one flat record per node.

use super::buckets::Buckets;
use super::graph::{CellGraph, Objective};
use super::path::PlannedPath;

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

    /// Cells from `origin` to the source of a reverse search (following
    /// successors), or `None`.
    pub fn cells_from(&self, origin: usize) -> Option<Vec<usize>> {
        if !self.dist[origin].is_finite() {
            return None;
        }
        let mut cells = vec![origin];
        let mut c = origin;
        while c != self.source {
            c = self.parent[c] as usize;
            cells.push(c);
        }
        Some(cells)
    }
}

/// Per-node search state and the node's wind in one 24-byte record, so
/// looking at a neighbour costs one cache miss, not three. Solid cells hold
/// `dist = -inf`, which the "cannot improve" test skips for free.
#[derive(Clone, Copy)]
#[repr(C)]
struct Node {
    dist: f64,
    wind: [f32; 3],
    parent: u32,
}

#[inline(always)]
fn prefetch<T>(p: *const T) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: a prefetch is a hint without memory effects; callers pass
    // pointers into a live slice.
    #[allow(unused_unsafe)]
    unsafe {
        std::arch::x86_64::_mm_prefetch(p as *const i8, std::arch::x86_64::_MM_HINT_T0)
    };
    #[cfg(not(target_arch = "x86_64"))]
    let _ = p;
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
    dijkstra_until(graph, objective, source, stop_at.as_slice(), reverse)
}

/// [`dijkstra`] stopping once every cell of `targets` is settled (a full
/// solve when `targets` is empty). On stopping, every cell whose cost is at
/// most the last settled target's is final too (the bucket being settled
/// holds final costs only; see buckets.rs).
pub fn dijkstra_until(
    graph: &CellGraph<'_>,
    objective: Objective,
    source: usize,
    targets: &[usize],
    reverse: bool,
) -> ShortestPaths {
    let n = graph.n_cells();
    // Targets still to settle, marked per cell (solid or repeated targets
    // are counted once; a solid one is never settled, so none means full).
    let mut is_target = vec![false; if targets.is_empty() { 0 } else { n }];
    let mut to_settle = 0usize;
    for &t in targets {
        if !is_target[t] && !graph.scene.is_solid(t) {
            is_target[t] = true;
            to_settle += 1;
        }
    }
    let stopping = to_settle > 0;
    let solid = graph.scene.solid();
    let mut nodes: Vec<Node> = (0..n)
        .map(|i| Node {
            dist: if solid[i] != 0 { f64::NEG_INFINITY } else { f64::INFINITY },
            wind: graph.scene.wind_at(i),
            parent: u32::MAX,
        })
        .collect();
    let [nx, ny, nz] = graph.shape;
    // Cells on the grid's faces, one bit each: the interior test is a bit
    // lookup instead of three 64-bit divisions per settled node (about a
    // tenth of a full solve's time went to them).
    let mut border = vec![0u64; n.div_ceil(64)];
    for z in 0..nz {
        for y in 0..ny {
            let row = (z * ny + y) * nx;
            if z == 0 || z + 1 == nz || y == 0 || y + 1 == ny {
                (row..row + nx).for_each(|i| border[i / 64] |= 1 << (i % 64));
            } else {
                for i in [row, row + nx - 1] {
                    border[i / 64] |= 1 << (i % 64);
                }
            }
        }
    }
    let sign: isize = if reverse { -1 } else { 1 };
    let deltas: [isize; 26] = graph.edges.map(|e| sign * e.delta);
    // Least possible weight of each edge: with it, a neighbour that cannot
    // improve is skipped before its (costly) move cost is computed.
    let lower = graph.edge_lower_bounds(objective);
    // Bucket width a hair below the least edge weight, so a relaxation out of
    // a bucket lands in a later one despite rounding (see buckets.rs).
    let delta = lower.iter().copied().fold(f64::INFINITY, f64::min) * (1.0 - 1e-9);
    let max_t = graph.edges.iter().map(|e| graph.model.time_s(e.action as usize)).fold(0.0, f64::max);
    let max_weight = match objective {
        Objective::Energy => graph.model.max_move_energy_j(),
        Objective::Time => max_t,
        Objective::Weighted(w) => w * graph.model.max_move_energy_j() + (1.0 - w) * max_t,
    };
    let mut queue = Buckets::new(delta, max_weight);
    let mut done = vec![0u64; n.div_ceil(64)];
    let mut bucket: Vec<u32> = Vec::new();
    let mut settled = 0;
    if solid[source] == 0 {
        nodes[source].dist = 0.0;
        queue.push_source(0.0, source as u32);
    }
    // How far ahead in a bucket a node's neighbourhood is prefetched.
    const AHEAD: usize = 8;
    let (sy, sz) = (nx as isize, (nx * ny) as isize);
    let rows: [isize; 9] = std::array::from_fn(|k| (k as isize % 3 - 1) * sy + (k as isize / 3 - 1) * sz);
    // Per-edge constants as plain arrays: the interior loop indexes them by
    // edge number with a constant trip count (a search is bound by
    // instructions, and the zipped iterators cost more than the loads).
    let actions: [usize; 26] = graph.edges.map(|e| e.action as usize);
    'search: while queue.pop_bucket(&mut bucket) {
        // Drop the entries of nodes settled in earlier buckets first (every
        // improvement is pushed and only a node's last one is live: 2.32 M
        // entries for 0.97 M nodes on the 1M-voxel bench), so neither their
        // prefetches nor their unpredictable branch is paid; the remaining
        // entries keep their order, so nodes settle in the same order.
        let mut live = 0;
        for i in 0..bucket.len() {
            let v = bucket[i] as usize;
            bucket[live] = v as u32;
            live += (done[v / 64] >> (v % 64) & 1 == 0) as usize;
        }
        bucket.truncate(live);
        for (i, &node) in bucket.iter().enumerate() {
            if let Some(&next) = bucket.get(i + AHEAD) {
                // The node's record and the ends of the nine rows (dy, dz)
                // that hold its neighbours, so their misses overlap.
                let base = nodes.as_ptr().wrapping_add(next as usize);
                for r in &rows {
                    prefetch(base.wrapping_offset(r - 1));
                    prefetch(base.wrapping_offset(r + 1));
                }
            }
            let u = node as usize;
            // A node pushed twice into this bucket is settled at its first entry.
            let (word, bit) = (u / 64, 1u64 << (u % 64));
            if done[word] & bit != 0 {
                continue;
            }
            done[word] |= bit;
            settled += 1;
            if stopping && is_target[u] {
                to_settle -= 1;
                if to_settle == 0 {
                    break 'search;
                }
            }
            let me = nodes[u];
            let cost = me.dist;
            // One relaxation of edge `k` to cell `v`; a macro, not a
            // closure, so that it is inlined in both loops below.
            macro_rules! relax {
                ($k:expr, $v:expr) => {{
                    let (k, v): (usize, usize) = ($k, $v);
                    debug_assert!(v < n);
                    // SAFETY: `v` is a neighbour inside the grid (an interior
                    // cell's, or one the border loop checked), so `v < n`.
                    let nv = unsafe { nodes.get_unchecked_mut(v) };
                    // Weights are >= lower[k]: a neighbour already at or below
                    // `cost + lower[k]` (settled, as good, or solid at -inf)
                    // cannot improve, and its (costly) move cost is never computed.
                    if nv.dist > cost + lower[k] {
                        let w = if reverse {
                            graph.weight_in(objective, actions[k], nv.wind, me.wind)
                        } else {
                            graph.weight_in(objective, actions[k], me.wind, nv.wind)
                        };
                        let nd = cost + w;
                        if nd < nv.dist {
                            nv.dist = nd;
                            nv.parent = node;
                            queue.push(nd, v as u32);
                        }
                    }
                }};
            }
            if border[word] & bit == 0 {
                // Unrolled: a constant edge number indexes the per-edge
                // arrays without a loop counter or bounds checks, about a
                // third of the interior loop's instructions otherwise.
                macro_rules! interior {
                    ($k:literal) => {
                        relax!($k, u.wrapping_add_signed(deltas[$k]))
                    };
                }
                interior!(0);
                interior!(1);
                interior!(2);
                interior!(3);
                interior!(4);
                interior!(5);
                interior!(6);
                interior!(7);
                interior!(8);
                interior!(9);
                interior!(10);
                interior!(11);
                interior!(12);
                interior!(13);
                interior!(14);
                interior!(15);
                interior!(16);
                interior!(17);
                interior!(18);
                interior!(19);
                interior!(20);
                interior!(21);
                interior!(22);
                interior!(23);
                interior!(24);
                interior!(25);
            } else {
                let c = [u % nx, (u / nx) % ny, u / (nx * ny)];
                for (k, e) in graph.edges.iter().enumerate() {
                    let inside = (0..3).all(|a| {
                        let v = c[a] as isize + sign * e.d[a] as isize;
                        v >= 0 && (v as usize) < graph.shape[a]
                    });
                    if inside {
                        relax!(k, u.wrapping_add_signed(deltas[k]));
                    }
                }
            }
        }
    }
    // One pass over the records for both outputs.
    let mut dist = Vec::with_capacity(n);
    let mut parent = Vec::with_capacity(n);
    for x in &nodes {
        dist.push(if x.dist == f64::NEG_INFINITY { f64::INFINITY } else { x.dist });
        parent.push(x.parent);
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
