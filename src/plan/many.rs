//! References for many OD pairs on many fields at once: what a population
//! evaluation needs (least-energy path, lexicographic time optimum, and the
//! exact Pareto front on request) for every (field, pair).
//!
//! ```
//! use teevtol::flight::synthetic::{synthetic_world, SyntheticSpec};
//! use teevtol::flight::EnergyConfig;
//! use teevtol::plan::{references, RefRequest};
//! let spec = SyntheticSpec { n_fields: 2, ..Default::default() };
//! let world = synthetic_world(&spec, &EnergyConfig::default());
//! let pairs = world.pools.stages[2].clone();
//! let refs = references(&world, &[0, 1], &pairs, RefRequest::default());
//! assert_eq!((refs.len(), refs[0].len()), (2, pairs.len()));
//! let r = &refs[1][0];
//! let (e, t) = (r.energy.as_ref().unwrap(), r.time.as_ref().unwrap());
//! assert!(e.energy_j() <= t.energy_j() && t.time_s() <= e.time_s());
//! ```
//!
//! How it is fast (each step exact):
//! - Pairs are grouped by destination. The time-to-go of a destination is
//!   computed once and, when time does not depend on the wind and the fields
//!   share one solid mask, serves every field; the lexicographic time
//!   optimum of each (field, origin) is then a search over the small DAG of
//!   time-optimal moves (lexi.rs).
//! - Energy: A* with the field's lower bound (astar.rs) per pair, or one
//!   reverse Dijkstra per (field, destination) when at least
//!   [`REVERSE_MIN_ORIGINS`] origins share the destination (stopped once all
//!   of them are settled).
//! - Pareto (on request): BOA* with both exact costs-to-go as heuristics; the
//!   complete reverse energy search of a (field, destination) and the
//!   complete time-to-go of a destination serve every origin (and the
//!   energy references then come from that same search).
//! - rayon over destinations, and over fields within a destination.

use std::cell::RefCell;

use rayon::prelude::*;

use crate::flight::{OdPair, World};

use super::astar::{astar, LowerBound, Workspace};
use super::dijkstra::{dijkstra_until, ShortestPaths};
use super::graph::{CellGraph, Objective};
use super::lexi::{lexicographic_time_path_with, TimeToGo};
use super::pareto::{pareto_front_with, ParetoFront};
use super::path::PlannedPath;

/// From this many origins per destination, one reverse energy search
/// replaces the per-pair A* searches (measured on the city grid: a reverse
/// search to the farthest of several origins costs about as much as three
/// to four A* queries).
pub const REVERSE_MIN_ORIGINS: usize = 4;

/// Which references to compute.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RefRequest {
    /// Least-energy path.
    pub energy: bool,
    /// Lexicographic time optimum (fastest; least energy among the fastest).
    pub time: bool,
    /// The exact (energy, time) Pareto front (BOA*): much costlier.
    pub pareto: bool,
}

impl Default for RefRequest {
    fn default() -> Self {
        RefRequest { energy: true, time: true, pareto: false }
    }
}

/// The references of one pair in one field; `None` where not requested or
/// the destination cannot be reached.
#[derive(Clone, Debug, Default)]
pub struct PairReferences {
    pub energy: Option<PlannedPath>,
    pub time: Option<PlannedPath>,
    pub pareto: Option<ParetoFront>,
}

thread_local! {
    static WORKSPACE: RefCell<Workspace> = RefCell::new(Workspace::new(0));
}

/// References for every pair in every field of `fields` (indices into
/// `world.scenes`), indexed `[field position][pair position]`. Deterministic
/// (the same paths whatever the thread count).
///
/// # Panics
/// If a field index is out of range or a pair's cell lies outside the grid.
pub fn references(
    world: &World,
    fields: &[usize],
    pairs: &[OdPair],
    request: RefRequest,
) -> Vec<Vec<PairReferences>> {
    let grid = world.grid();
    let flat: Vec<(usize, usize)> =
        pairs.iter().map(|p| (grid.index(p.origin), grid.index(p.dest))).collect();
    // Pair positions by destination, in order of first appearance.
    let mut groups: Vec<(usize, Vec<usize>)> = Vec::new();
    let mut slot = std::collections::HashMap::new();
    for (i, &(_, d)) in flat.iter().enumerate() {
        let g = *slot.entry(d).or_insert_with(|| {
            groups.push((d, Vec::new()));
            groups.len() - 1
        });
        groups[g].1.push(i);
    }
    let scenes: Vec<_> = fields.iter().map(|&f| &world.scenes[f]).collect();
    let shared_time =
        !world.model.time_depends_on_wind() && scenes.windows(2).all(|w| w[0].solid() == w[1].solid());
    let bounds: Vec<Option<LowerBound>> = scenes
        .par_iter()
        .map(|s| request.energy.then(|| LowerBound::new(&CellGraph::new(s, &world.model), Objective::Energy)))
        .collect();
    let need_time = request.time || request.pareto;
    let per_group: Vec<Vec<Vec<(usize, PairReferences)>>> = groups
        .par_iter()
        .map(|(dest, members)| {
            let dest = *dest;
            let origins: Vec<usize> = members.iter().map(|&i| flat[i].0).collect();
            // Complete when BOA* needs it at every cell, else stopped after the origins.
            let stop: &[usize] = if request.pareto { &[] } else { &origins };
            let shared = (need_time && shared_time)
                .then(|| TimeToGo::new(&CellGraph::new(scenes[0], &world.model), dest, stop));
            scenes
                .par_iter()
                .zip(&bounds)
                .map(|(scene, bound)| {
                    let graph = CellGraph::new(scene, &world.model);
                    let own = (need_time && !shared_time).then(|| TimeToGo::new(&graph, dest, stop));
                    let ttg = shared.as_ref().or(own.as_ref());
                    field_group(&graph, dest, members, &origins, ttg, bound.as_ref(), request)
                })
                .collect()
        })
        .collect();
    let mut out: Vec<Vec<PairReferences>> = vec![vec![PairReferences::default(); pairs.len()]; fields.len()];
    for group in per_group {
        for (f, results) in group.into_iter().enumerate() {
            for (i, r) in results {
                out[f][i] = r;
            }
        }
    }
    out
}

/// All references of one destination's pairs in one field.
fn field_group(
    graph: &CellGraph<'_>,
    dest: usize,
    members: &[usize],
    origins: &[usize],
    ttg: Option<&TimeToGo>,
    bound: Option<&LowerBound>,
    request: RefRequest,
) -> Vec<(usize, PairReferences)> {
    let grid = &graph.scene.grid;
    // One reverse energy search for the whole group when it pays (or BOA* needs it complete).
    let reverse: Option<ShortestPaths> = if request.pareto {
        Some(dijkstra_until(graph, Objective::Energy, dest, &[], true))
    } else if request.energy && origins.len() >= REVERSE_MIN_ORIGINS {
        Some(dijkstra_until(graph, Objective::Energy, dest, origins, true))
    } else {
        None
    };
    members
        .iter()
        .zip(origins)
        .map(|(&i, &o)| {
            let mut r = PairReferences::default();
            if request.energy {
                r.energy = match &reverse {
                    Some(sp) => sp.cells_from(o).map(|cells| PlannedPath::from_cells(graph, grid, cells)),
                    None => WORKSPACE.with(|ws| {
                        let bound = bound.expect("bounds are built when energy is requested");
                        astar(graph, Objective::Energy, bound, o, dest, &mut ws.borrow_mut())
                    }),
                };
            }
            if request.time {
                r.time =
                    lexicographic_time_path_with(graph, ttg.expect("time-to-go is built when needed"), o);
            }
            if request.pareto {
                let h1 = &reverse.as_ref().expect("complete for Pareto").dist;
                let h2 = &ttg.expect("time-to-go is built when needed").dist;
                r.pareto = Some(pareto_front_with(graph, o, dest, h1, h2));
            }
            (i, r)
        })
        .collect()
}
