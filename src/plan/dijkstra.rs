//! Single-objective Dijkstra over the implicit graph: Dinitz's bucket queue
//! (every edge weighs at least the bucket width, so a bucket is settled as a
//! whole, in memory order), lazy deletion, one flat record per node.
//!
//! A bucket's nodes are all final, so their relaxations can also be split
//! between threads ([`dijkstra_threads`]): each thread costs its share of
//! the bucket's edges against the distances as they stood when the bucket
//! opened and lists the improving candidates; one thread then applies the
//! lists in bucket order with the serial test. Every candidate the serial
//! search would apply is on a list (distances only fall, so a candidate
//! better than the current distance was better than the opening one), and
//! applying in the same order with the same test gives the same distances,
//! parents and queue order: bit-identical to one thread.

use std::sync::atomic::{AtomicBool, AtomicU32, AtomicU64, AtomicUsize, Ordering::*};
use std::sync::Mutex;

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
/// `dist = -inf`, which the "cannot improve" test skips for free. Atomics
/// (relaxed: plain loads and stores on x86-64) only so that the threads of
/// a split bucket can read the records the applying thread writes between
/// buckets; within a bucket's costing nothing writes them.
#[repr(C)]
struct Node {
    dist: AtomicU64,
    wind: [f32; 3],
    parent: AtomicU32,
}

impl Node {
    #[inline(always)]
    fn dist(&self) -> f64 {
        f64::from_bits(self.dist.load(Relaxed))
    }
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
    dijkstra_threads(graph, objective, source, targets, reverse, 1)
}

/// Buckets with fewer live nodes than this are relaxed by one thread: below
/// it the hand-over costs more than the second thread saves.
const MIN_SPLIT_BUCKET: usize = 256;

/// [`dijkstra_until`] with each large bucket's relaxations split between
/// `threads` threads (1: the serial search; more than 2 are not used, one
/// applying thread keeps up with two costing ones at most). The result is
/// bit-identical to one thread's. For a single large search on an otherwise
/// idle machine; many searches are better run one per thread.
pub fn dijkstra_threads(
    graph: &CellGraph<'_>,
    objective: Objective,
    source: usize,
    targets: &[usize],
    reverse: bool,
    threads: usize,
) -> ShortestPaths {
    search_split(graph, objective, source, targets, reverse, threads, MIN_SPLIT_BUCKET)
}

fn search_split(
    graph: &CellGraph<'_>,
    objective: Objective,
    source: usize,
    targets: &[usize],
    reverse: bool,
    threads: usize,
    min_split: usize,
) -> ShortestPaths {
    let split = if threads > 1 { Some(min_split.max(2)) } else { None };
    // One copy of the search per objective kind and direction, so the
    // weight's objective match and the direction tests fold away in the
    // relaxation loop instead of being decided again for every edge.
    let weight = if let Objective::Weighted(w) = objective { w } else { 0.0 };
    match (objective, reverse) {
        (Objective::Energy, false) => {
            search(&Relax::<ENERGY, false>::new(graph, weight), source, targets, split)
        }
        (Objective::Energy, true) => {
            search(&Relax::<ENERGY, true>::new(graph, weight), source, targets, split)
        }
        (Objective::Time, false) => search(&Relax::<TIME, false>::new(graph, weight), source, targets, split),
        (Objective::Time, true) => search(&Relax::<TIME, true>::new(graph, weight), source, targets, split),
        (Objective::Weighted(_), false) => {
            search(&Relax::<WEIGHTED, false>::new(graph, weight), source, targets, split)
        }
        (Objective::Weighted(_), true) => {
            search(&Relax::<WEIGHTED, true>::new(graph, weight), source, targets, split)
        }
    }
}

const ENERGY: u8 = 0;
const TIME: u8 = 1;
const WEIGHTED: u8 = 2;

/// Edge-number arrays are 32 long (26 used) so that an edge number taken
/// from a bit mask (`& 31`) indexes them without a bounds check.
const EDGE_SLOTS: usize = 32;
const ALL_EDGES: u32 = (1 << 26) - 1;

/// What a relaxation does with an improving candidate: apply it at once
/// (one thread) or list it for the applying thread (a split bucket).
trait Sink {
    fn offer(&mut self, nodes: &[Node], v: usize, parent: u32, nd: f64);
}

/// The serial rule: a candidate better than the current distance replaces
/// it and is queued.
struct Apply<'q> {
    queue: &'q mut Buckets,
}

impl Sink for Apply<'_> {
    #[inline(always)]
    fn offer(&mut self, nodes: &[Node], v: usize, parent: u32, nd: f64) {
        let nv = &nodes[v];
        if nd < nv.dist() {
            nv.dist.store(nd.to_bits(), Relaxed);
            nv.parent.store(parent, Relaxed);
            self.queue.push(nd, v as u32);
        }
    }
}

/// An improving candidate of a split bucket, applied later in bucket order.
#[derive(Clone, Copy)]
struct Candidate {
    nd: f64,
    v: u32,
    parent: u32,
}

impl Sink for Vec<Candidate> {
    #[inline(always)]
    fn offer(&mut self, _: &[Node], v: usize, parent: u32, nd: f64) {
        self.push(Candidate { nd, v: v as u32, parent });
    }
}

/// The relaxation of settled nodes' edges for one objective kind and
/// direction: per-edge constants, the border masks, the graph.
struct Relax<'g, 'a, const KIND: u8, const REV: bool> {
    graph: &'g CellGraph<'a>,
    weight: f64,
    n: usize,
    deltas: [isize; EDGE_SLOTS],
    /// Least possible weight of each edge: with it, a neighbour that cannot
    /// improve is skipped before its (costly) move cost is computed.
    lower: [f64; EDGE_SLOTS],
    actions: [usize; EDGE_SLOTS],
    /// Per axis, the edges that leave the grid from a cell on its low (high)
    /// face: a border cell's legal edges are the complement of a few masks
    /// instead of 26 edges tested axis by axis (city grids are flat, so the
    /// ground and top layers make a large share of the border cells).
    off_low: [u32; 3],
    off_high: [u32; 3],
    /// Neighbour rows (dy, dz) of a cell, for prefetching.
    rows: [isize; 9],
}

impl<'g, 'a, const KIND: u8, const REV: bool> Relax<'g, 'a, KIND, REV> {
    fn new(graph: &'g CellGraph<'a>, weight: f64) -> Self {
        let mut r = Relax {
            graph,
            weight,
            n: graph.n_cells(),
            deltas: [0; EDGE_SLOTS],
            lower: [0.0; EDGE_SLOTS],
            actions: [0; EDGE_SLOTS],
            off_low: [0; 3],
            off_high: [0; 3],
            rows: [0; 9],
        };
        let sign: isize = if REV { -1 } else { 1 };
        let lower = graph.edge_lower_bounds(r.objective());
        for (k, e) in graph.edges.iter().enumerate() {
            r.deltas[k] = sign * e.delta;
            r.lower[k] = lower[k];
            r.actions[k] = e.action as usize;
            for a in 0..3 {
                match (sign * e.d[a] as isize).signum() {
                    -1 => r.off_low[a] |= 1 << k,
                    1 => r.off_high[a] |= 1 << k,
                    _ => {}
                }
            }
        }
        let (sy, sz) = (graph.shape[0] as isize, (graph.shape[0] * graph.shape[1]) as isize);
        r.rows = std::array::from_fn(|k| (k as isize % 3 - 1) * sy + (k as isize / 3 - 1) * sz);
        r
    }

    /// The objective rebuilt from the constant kind (the weighted one keeps
    /// its runtime weight), so `weight_from` is specialised per copy.
    #[inline(always)]
    fn objective(&self) -> Objective {
        match KIND {
            ENERGY => Objective::Energy,
            TIME => Objective::Time,
            _ => Objective::Weighted(self.weight),
        }
    }

    /// Relaxes the edges of every node of `settled` (final, in bucket order),
    /// offering each improvement on the distance it reads to `sink`.
    #[inline(always)]
    fn relax_all<S: Sink>(&self, nodes: &[Node], border: &[u64], settled: &[u32], sink: &mut S) {
        // How far ahead in a bucket a node's neighbourhood is prefetched.
        const AHEAD: usize = 8;
        for (i, &node) in settled.iter().enumerate() {
            if let Some(&next) = settled.get(i + AHEAD) {
                // The node's record and the ends of the nine rows (dy, dz)
                // that hold its neighbours, so their misses overlap.
                let base = nodes.as_ptr().wrapping_add(next as usize);
                for r in &self.rows {
                    prefetch(base.wrapping_offset(r - 1));
                    prefetch(base.wrapping_offset(r + 1));
                }
            }
            self.relax_node(nodes, border, node, sink);
        }
    }

    #[inline(always)]
    fn relax_node<S: Sink>(&self, nodes: &[Node], border: &[u64], node: u32, sink: &mut S) {
        let u = node as usize;
        let me = &nodes[u];
        let cost = me.dist();
        let my_wind = me.wind.map(f64::from);
        let objective = self.objective();
        // One relaxation of edge `k`; a macro, not a closure, so that it is
        // inlined in both loops below.
        macro_rules! relax {
            ($k:expr) => {{
                let k: usize = $k;
                let v = u.wrapping_add_signed(self.deltas[k]);
                debug_assert!(v < self.n);
                // SAFETY: `v` is a neighbour inside the grid (an interior
                // cell's, or one the border mask allows), so `v < n`.
                let nv = unsafe { nodes.get_unchecked(v) };
                let current = nv.dist();
                // Weights are >= lower[k]: a neighbour already at or below
                // `cost + lower[k]` (settled, as good, or solid at -inf)
                // cannot improve, and its (costly) move cost is never computed.
                if current > cost + self.lower[k] {
                    // Forward the move runs u -> v, reverse v -> u: the same
                    // action and the same pair of winds (move_wind).
                    let nd = cost + self.graph.weight_from(objective, self.actions[k], my_wind, nv.wind);
                    if nd < current {
                        sink.offer(nodes, v, node, nd);
                    }
                }
            }};
        }
        if border[u / 64] >> (u % 64) & 1 == 0 {
            // Unrolled: a constant edge number indexes the per-edge arrays
            // without a loop counter or bounds checks, about a third of the
            // interior loop's instructions otherwise.
            relax!(0);
            relax!(1);
            relax!(2);
            relax!(3);
            relax!(4);
            relax!(5);
            relax!(6);
            relax!(7);
            relax!(8);
            relax!(9);
            relax!(10);
            relax!(11);
            relax!(12);
            relax!(13);
            relax!(14);
            relax!(15);
            relax!(16);
            relax!(17);
            relax!(18);
            relax!(19);
            relax!(20);
            relax!(21);
            relax!(22);
            relax!(23);
            relax!(24);
            relax!(25);
        } else {
            let [nx, ny, _] = self.graph.shape;
            let c = [u % nx, (u / nx) % ny, u / (nx * ny)];
            let mut legal = ALL_EDGES;
            for (a, &ca) in c.iter().enumerate() {
                if ca == 0 {
                    legal &= !self.off_low[a];
                }
                if ca + 1 >= self.graph.shape[a] {
                    legal &= !self.off_high[a];
                }
            }
            // In edge order, as the interior loop, so ties resolve alike.
            while legal != 0 {
                let k = legal.trailing_zeros() as usize & (EDGE_SLOTS - 1);
                legal &= legal - 1;
                relax!(k);
            }
        }
    }
}

/// The second thread of split buckets: waits for a share, costs it against
/// the bucket's opening distances, hands its candidates back.
struct Helper {
    /// Bumped by the search for each share (`usize::MAX`: stop).
    posted: AtomicUsize,
    /// Set to the share's number when its candidates are in `out`.
    finished: AtomicUsize,
    share: Mutex<Vec<u32>>,
    out: Mutex<Vec<Candidate>>,
    stop: AtomicBool,
}

/// Spins on `cond`, yielding the core after a while (a descheduled partner
/// on a shared machine should not cost a whole time slice of spinning).
#[inline]
fn wait_for(mut cond: impl FnMut() -> bool) {
    let mut spins = 0u32;
    while !cond() {
        if spins < 1 << 12 {
            std::hint::spin_loop();
            spins += 1;
        } else {
            std::thread::yield_now();
        }
    }
}

fn search<const KIND: u8, const REV: bool>(
    relax: &Relax<'_, '_, KIND, REV>,
    source: usize,
    targets: &[usize],
    split: Option<usize>,
) -> ShortestPaths {
    let graph = relax.graph;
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
    let nodes: Vec<Node> = (0..n)
        .map(|i| Node {
            dist: AtomicU64::new(if solid[i] != 0 { f64::NEG_INFINITY } else { f64::INFINITY }.to_bits()),
            wind: graph.scene.wind_at(i),
            parent: AtomicU32::new(u32::MAX),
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
    // Bucket width a hair below the least edge weight, so a relaxation out of
    // a bucket lands in a later one despite rounding (see buckets.rs).
    let delta = relax.lower[..26].iter().copied().fold(f64::INFINITY, f64::min) * (1.0 - 1e-9);
    let max_t = graph.edges.iter().map(|e| graph.model.time_s(e.action as usize)).fold(0.0, f64::max);
    let max_weight = match relax.objective() {
        Objective::Energy => graph.model.max_move_energy_j(),
        Objective::Time => max_t,
        Objective::Weighted(w) => w * graph.model.max_move_energy_j() + (1.0 - w) * max_t,
    };
    let mut queue = Buckets::new(delta, max_weight);
    let mut done = vec![0u64; n.div_ceil(64)];
    let mut bucket: Vec<u32> = Vec::new();
    let mut settled = 0;
    if solid[source] == 0 {
        nodes[source].dist.store(0f64.to_bits(), Relaxed);
        queue.push_source(0.0, source as u32);
    }
    let helper = Helper {
        posted: AtomicUsize::new(0),
        finished: AtomicUsize::new(0),
        share: Mutex::new(Vec::new()),
        out: Mutex::new(Vec::new()),
        stop: AtomicBool::new(false),
    };
    std::thread::scope(|scope| {
        if split.is_some() {
            let (helper, nodes, border) = (&helper, &nodes, &border);
            scope.spawn(move || {
                let (mut seen, mut share, mut out) = (0, Vec::new(), Vec::new());
                loop {
                    wait_for(|| helper.posted.load(Acquire) != seen || helper.stop.load(Acquire));
                    if helper.stop.load(Acquire) {
                        return;
                    }
                    seen = helper.posted.load(Acquire);
                    std::mem::swap(&mut share, &mut *helper.share.lock().expect("share lock"));
                    out.clear();
                    relax.relax_all(nodes, border, &share, &mut out);
                    std::mem::swap(&mut out, &mut *helper.out.lock().expect("candidate lock"));
                    helper.finished.store(seen, Release);
                }
            });
        }
        let mut mine: Vec<Candidate> = Vec::new();
        let mut theirs: Vec<Candidate> = Vec::new();
        let mut shares = 0;
        'search: while queue.pop_bucket(&mut bucket) {
            // Settle the bucket's live entries: drop those of nodes settled
            // in earlier buckets (every improvement is pushed and only a
            // node's last one is live: 2.32 M entries for 0.97 M nodes on the
            // 1M-voxel bench) and repeats within it, keeping the order, so
            // neither their prefetches nor an unpredictable branch is paid.
            let mut live = 0;
            for i in 0..bucket.len() {
                let v = bucket[i] as usize;
                bucket[live] = v as u32;
                let (word, bit) = (v / 64, 1u64 << (v % 64));
                let fresh = done[word] & bit == 0;
                done[word] |= bit;
                live += fresh as usize;
                if stopping && fresh && is_target[v] {
                    to_settle -= 1;
                    if to_settle == 0 {
                        // The target is settled; the nodes before it in the
                        // bucket are relaxed, as a node-by-node search would.
                        settled += live;
                        bucket.truncate(live - 1);
                        relax.relax_all(&nodes, &border, &bucket, &mut Apply { queue: &mut queue });
                        break 'search;
                    }
                }
            }
            bucket.truncate(live);
            settled += live;
            match split {
                Some(min) if live >= min => {
                    // The helper takes the second half; both cost against
                    // the opening distances, then the lists are applied in
                    // bucket order with the serial test.
                    let mid = live / 2;
                    {
                        let mut share = helper.share.lock().expect("share lock");
                        share.clear();
                        share.extend_from_slice(&bucket[mid..]);
                    }
                    shares += 1;
                    helper.posted.store(shares, Release);
                    mine.clear();
                    relax.relax_all(&nodes, &border, &bucket[..mid], &mut mine);
                    wait_for(|| helper.finished.load(Acquire) == shares);
                    std::mem::swap(&mut theirs, &mut *helper.out.lock().expect("candidate lock"));
                    let mut apply = Apply { queue: &mut queue };
                    // The candidates' records were last read by either
                    // thread: fetched ahead, their misses overlap (a quarter
                    // of the applying time on the 1M-voxel bench).
                    for list in [&mine, &theirs] {
                        for (i, c) in list.iter().enumerate() {
                            if let Some(next) = list.get(i + 16) {
                                prefetch(nodes.as_ptr().wrapping_add(next.v as usize));
                            }
                            apply.offer(&nodes, c.v as usize, c.parent, c.nd);
                        }
                    }
                }
                _ => relax.relax_all(&nodes, &border, &bucket, &mut Apply { queue: &mut queue }),
            }
        }
        helper.stop.store(true, Release);
    });
    // One pass over the records for both outputs.
    let mut dist = Vec::with_capacity(n);
    let mut parent = Vec::with_capacity(n);
    for x in &nodes {
        let d = x.dist();
        dist.push(if d == f64::NEG_INFINITY { f64::INFINITY } else { d });
        parent.push(x.parent.load(Relaxed));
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::flight::synthetic::{synthetic_world, SyntheticSpec};
    use crate::flight::EnergyConfig;

    fn same(a: &ShortestPaths, b: &ShortestPaths) -> bool {
        a.settled == b.settled
            && a.parent == b.parent
            && a.dist.iter().zip(&b.dist).all(|(x, y)| x.to_bits() == y.to_bits())
    }

    #[test]
    fn split_buckets_give_the_serial_search_bit_for_bit() {
        let spec = SyntheticSpec {
            shape: [30, 22, 9],
            wind_m_s: [9.0, 3.0],
            building_cover: 0.2,
            ..Default::default()
        };
        let world = synthetic_world(&spec, &EnergyConfig::default());
        let g = CellGraph::new(&world.scenes[0], &world.model);
        let free: Vec<usize> = (0..g.n_cells()).filter(|&i| g.is_free(i)).collect();
        let (source, far) = (free[free.len() / 3], free[free.len() - 7]);
        let mut split_buckets = 0;
        for objective in [Objective::Energy, Objective::Time, Objective::Weighted(0.002)] {
            for reverse in [false, true] {
                for targets in [vec![], vec![far], vec![free[5], far, free[free.len() / 2]]] {
                    let serial = dijkstra_until(&g, objective, source, &targets, reverse);
                    // Every bucket of two or more live nodes split: the
                    // hand-over runs hundreds of times on this small grid.
                    let split = search_split(&g, objective, source, &targets, reverse, 2, 2);
                    assert!(same(&serial, &split), "{objective:?} reverse {reverse} targets {targets:?}");
                    split_buckets += 1;
                    // The serial search is still Dijkstra: a stopped one
                    // agrees with the full one on its targets.
                    if !targets.is_empty() {
                        let full = dijkstra_until(&g, objective, source, &[], reverse);
                        for &t in &targets {
                            assert_eq!(serial.dist[t].to_bits(), full.dist[t].to_bits());
                        }
                        assert!(serial.settled < full.settled);
                    }
                }
            }
        }
        assert_eq!(split_buckets, 18);
    }

    #[test]
    fn split_search_of_the_default_threshold_matches_on_a_larger_grid() {
        let spec = SyntheticSpec { shape: [64, 48, 16], wind_m_s: [12.0, 4.0], ..Default::default() };
        let world = synthetic_world(&spec, &EnergyConfig::default());
        let g = CellGraph::new(&world.scenes[0], &world.model);
        let source = (0..g.n_cells()).find(|&i| g.is_free(i)).expect("a free cell");
        let serial = dijkstra(&g, Objective::Energy, source, None, true);
        let two = dijkstra_threads(&g, Objective::Energy, source, &[], true, 2);
        assert!(same(&serial, &two));
        assert!(serial.settled > 40_000, "{}", serial.settled);
    }
}
