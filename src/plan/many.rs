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
//! - Energy: A* with the field's lower bound (astar.rs; with ALT landmarks
//!   when the field has many queries) per pair, or one
//!   reverse Dijkstra per (field, destination) when at least
//!   [`REVERSE_MIN_ORIGINS`] origins share the destination (stopped once all
//!   of them are settled).
//! - Pareto (on request): BOA* with both exact costs-to-go as heuristics; the
//!   complete reverse energy search of a (field, destination) and the
//!   complete time-to-go of a destination serve every origin (and the
//!   energy references then come from that same search).
//! - rayon over destinations (time, Pareto: and over fields), fields one
//!   after another for energy (one landmark table in memory at a time).

use std::cell::RefCell;

use rayon::prelude::*;

use crate::city::OdPair;
use crate::flight::{Scene, World};

use super::astar::{astar, LowerBound, Workspace};
use super::dijkstra::dijkstra_until;
use super::graph::{CellGraph, Objective};
use super::lexi::{lexicographic_time_path_with, TimeToGo};
use super::pareto::{pareto_front_with, ParetoFront};
use super::path::PlannedPath;

/// From this many origins per destination, one reverse energy search
/// replaces the per-pair A* searches (measured on the city grid: a reverse
/// search to the farthest of several origins costs about as much as three
/// to four A* queries).
pub const REVERSE_MIN_ORIGINS: usize = 4;

/// From this many A* queries in a field, the field's bound gets
/// [`LANDMARKS`] ALT landmarks: building them costs 2·LANDMARKS complete
/// searches (≈ 0.4 CPU-s on the city grid), and they cut a query's median
/// from ≈ 10 to ≈ 1.7 CPU-ms there.
pub const LANDMARK_MIN_QUERIES: usize = 40;

/// Landmarks per field when a field has many queries.
pub const LANDMARKS: usize = 8;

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
    let mut groups: Vec<Group> = Vec::new();
    let mut slot = std::collections::HashMap::new();
    for (i, &(o, d)) in flat.iter().enumerate() {
        let g = *slot.entry(d).or_insert_with(|| {
            groups.push(Group { dest: d, members: Vec::new(), origins: Vec::new() });
            groups.len() - 1
        });
        groups[g].members.push(i);
        groups[g].origins.push(o);
    }
    let scenes: Vec<&Scene> = fields.iter().map(|&f| &world.scenes[f]).collect();
    let shared_time =
        !world.model.time_depends_on_wind() && scenes.windows(2).all(|w| w[0].solid() == w[1].solid());
    let mut out: Vec<Vec<PairReferences>> = vec![vec![PairReferences::default(); pairs.len()]; fields.len()];
    if request.pareto {
        pareto_references(world, &scenes, &groups, shared_time, request, &mut out);
        return out;
    }
    if request.time {
        // Destinations in parallel; one time-to-go per destination serves
        // every field when time does not depend on the wind.
        let per_group: Vec<Vec<Vec<Option<PlannedPath>>>> = groups
            .par_iter()
            .map(|grp| {
                let ttg_in =
                    |s: &Scene| TimeToGo::new(&CellGraph::new(s, &world.model), grp.dest, &grp.origins);
                let shared = shared_time.then(|| ttg_in(scenes[0]));
                scenes
                    .iter()
                    .map(|s| {
                        let own = (!shared_time).then(|| ttg_in(s));
                        let ttg = shared.as_ref().or(own.as_ref()).expect("one of the two is built");
                        let graph = CellGraph::new(s, &world.model);
                        grp.origins.iter().map(|&o| lexicographic_time_path_with(&graph, ttg, o)).collect()
                    })
                    .collect()
            })
            .collect();
        for (grp, per_field) in groups.iter().zip(per_group) {
            for (f, paths) in per_field.into_iter().enumerate() {
                for (&i, p) in grp.members.iter().zip(paths) {
                    out[f][i].time = p;
                }
            }
        }
    }
    if request.energy {
        // Fields one after another (each builds its own landmark table),
        // destinations of a field in parallel.
        for (f, scene) in scenes.iter().enumerate() {
            let graph = CellGraph::new(scene, &world.model);
            let n_astar: usize = groups
                .iter()
                .filter(|g| g.origins.len() < REVERSE_MIN_ORIGINS)
                .map(|g| g.origins.len())
                .sum();
            let mut bound = LowerBound::new(&graph, Objective::Energy);
            if n_astar >= LANDMARK_MIN_QUERIES {
                bound = bound.with_landmarks(&graph, Objective::Energy, LANDMARKS);
            }
            let per_group: Vec<Vec<Option<PlannedPath>>> =
                groups.par_iter().map(|grp| energy_paths(&graph, grp, &bound)).collect();
            for (grp, paths) in groups.iter().zip(per_group) {
                for (&i, p) in grp.members.iter().zip(paths) {
                    out[f][i].energy = p;
                }
            }
        }
    }
    out
}

/// Pairs sharing one destination.
struct Group {
    dest: usize,
    /// Positions in the caller's pair list.
    members: Vec<usize>,
    origins: Vec<usize>,
}

/// Least-energy paths of one destination's origins: one reverse search for
/// many origins, else A* per origin.
fn energy_paths(graph: &CellGraph<'_>, grp: &Group, bound: &LowerBound) -> Vec<Option<PlannedPath>> {
    let grid = &graph.scene.grid;
    if grp.origins.len() >= REVERSE_MIN_ORIGINS {
        let sp = dijkstra_until(graph, Objective::Energy, grp.dest, &grp.origins, true);
        return grp
            .origins
            .iter()
            .map(|&o| sp.cells_from(o).map(|c| PlannedPath::from_cells(graph, grid, c)))
            .collect();
    }
    WORKSPACE.with(|ws| {
        let mut ws = ws.borrow_mut();
        grp.origins.iter().map(|&o| astar(graph, Objective::Energy, bound, o, grp.dest, &mut ws)).collect()
    })
}

/// With the Pareto front: per destination, the complete time-to-go (shared
/// by the fields when it can be), then per field one complete reverse
/// energy search serving the energy references and BOA*'s heuristic.
fn pareto_references(
    world: &World,
    scenes: &[&Scene],
    groups: &[Group],
    shared_time: bool,
    request: RefRequest,
    out: &mut [Vec<PairReferences>],
) {
    let per_group: Vec<Vec<Vec<PairReferences>>> = groups
        .par_iter()
        .map(|grp| {
            let shared =
                shared_time.then(|| TimeToGo::new(&CellGraph::new(scenes[0], &world.model), grp.dest, &[]));
            scenes
                .par_iter()
                .map(|scene| {
                    let graph = CellGraph::new(scene, &world.model);
                    let own = (!shared_time).then(|| TimeToGo::new(&graph, grp.dest, &[]));
                    let ttg = shared.as_ref().or(own.as_ref()).expect("one of the two is built");
                    field_group(&graph, grp, ttg, request)
                })
                .collect()
        })
        .collect();
    for (grp, per_field) in groups.iter().zip(per_group) {
        for (f, results) in per_field.into_iter().enumerate() {
            for (&i, r) in grp.members.iter().zip(results) {
                out[f][i] = r;
            }
        }
    }
}

/// All references (Pareto included) of one destination's pairs in one field.
fn field_group(
    graph: &CellGraph<'_>,
    grp: &Group,
    ttg: &TimeToGo,
    request: RefRequest,
) -> Vec<PairReferences> {
    let grid = &graph.scene.grid;
    let reverse = dijkstra_until(graph, Objective::Energy, grp.dest, &[], true);
    grp.origins
        .iter()
        .map(|&o| PairReferences {
            energy: request
                .energy
                .then(|| reverse.cells_from(o).map(|cells| PlannedPath::from_cells(graph, grid, cells)))
                .flatten(),
            time: request.time.then(|| lexicographic_time_path_with(graph, ttg, o)).flatten(),
            pareto: Some(pareto_front_with(graph, o, grp.dest, &reverse.dist, &ttg.dist)),
        })
        .collect()
}
