//! Planners against brute force: exhaustive simple-path enumeration on a
//! tiny grid, Bellman–Ford on a synthetic city; replay through the env gives
//! exactly the reported cost; Pareto fronts are non-dominated and hold both
//! single-objective optima.

use std::sync::Arc;

use teevtol::flight::synthetic::{scene_of, synthetic_field, synthetic_world, SyntheticSpec};
use teevtol::flight::{EnergyConfig, EnergyMode, EnvConfig, FlightEnv, OdPools, Termination, World};
use teevtol::plan::{
    astar, dijkstra, lexicographic_time_path, lexicographic_time_path_with, pareto_front, shortest_path,
    CellGraph, LowerBound, Objective, PlannedPath, TimeToGo, Workspace, TIME_EPS_S,
};
use teevtol::Grid;

/// 3×2×2 grid, one solid cell, sheared wind: 11 free cells (a few hundred
/// thousand simple paths per pair at most).
fn tiny() -> Arc<World> {
    let grid = Grid { origin: [0.0; 3], spacing: [10.0, 10.0, 5.0], shape: [3, 2, 2] };
    let mut solid = vec![0u8; grid.n_cells()];
    solid[grid.index([1, 1, 0])] = 1;
    let field = synthetic_field(grid, solid, [9.0, -5.0], "tiny");
    World::new(vec![scene_of(&field)], &EnergyConfig::default(), OdPools::default()).unwrap()
}

/// Every simple path from `o` to `d`, as (energy, time) in-order sums.
fn all_simple_paths(g: &CellGraph<'_>, o: usize, d: usize) -> Vec<(f64, f64)> {
    fn go(
        g: &CellGraph<'_>,
        u: usize,
        d: usize,
        seen: &mut Vec<bool>,
        cost: (f64, f64),
        out: &mut Vec<(f64, f64)>,
    ) {
        if u == d {
            out.push(cost);
            return;
        }
        let grid = &g.scene.grid;
        let c = grid.cell(u);
        for a in teevtol::flight::move_actions() {
            let off = teevtol::flight::ACTION_OFFSETS[a];
            let n = [0, 1, 2].map(|i| c[i] as i64 + off[i] as i64);
            if !grid.contains(n) {
                continue;
            }
            let v = grid.index(n.map(|x| x as usize));
            if seen[v] || !g.is_free(v) {
                continue;
            }
            let (e, t) = g.edge_cost(a, u, v);
            seen[v] = true;
            go(g, v, d, seen, (cost.0 + e, cost.1 + t), out);
            seen[v] = false;
        }
    }
    let mut seen = vec![false; g.n_cells()];
    seen[o] = true;
    let mut out = Vec::new();
    go(g, o, d, &mut seen, (0.0, 0.0), &mut out);
    out
}

fn non_dominated(mut pts: Vec<(f64, f64)>) -> Vec<(f64, f64)> {
    pts.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
    let mut front: Vec<(f64, f64)> = Vec::new();
    for p in pts {
        if front.last().is_none_or(|l| p.1 < l.1 - 1e-9) {
            front.push(p);
        }
    }
    front
}

#[test]
fn dijkstra_and_pareto_match_exhaustive_search_on_a_tiny_grid() {
    let world = tiny();
    let g = CellGraph::new(&world.scenes[0], &world.model);
    let grid = world.grid();
    for (o, d) in [([0, 0, 0], [2, 1, 1]), ([2, 0, 0], [0, 1, 0]), ([0, 1, 1], [2, 0, 1])] {
        let (o, d) = (grid.index(o), grid.index(d));
        let all = all_simple_paths(&g, o, d);
        assert!(all.len() > 100, "enumeration covers many paths ({})", all.len());
        let best_e = all.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
        let best_t = all.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
        let pe = shortest_path(&g, Objective::Energy, o, d).unwrap();
        let pt = shortest_path(&g, Objective::Time, o, d).unwrap();
        assert!((pe.energy_j() - best_e).abs() < 1e-9, "energy {} vs exhaustive {best_e}", pe.energy_j());
        assert!((pt.time_s() - best_t).abs() < 1e-12, "time {} vs exhaustive {best_t}", pt.time_s());
        let w = 0.3;
        let best_w = all.iter().map(|p| w * p.0 + (1.0 - w) * p.1).fold(f64::INFINITY, f64::min);
        let pw = shortest_path(&g, Objective::Weighted(w), o, d).unwrap();
        assert!((w * pw.energy_j() + (1.0 - w) * pw.time_s() - best_w).abs() < 1e-9);

        let expected = non_dominated(all);
        let front = pareto_front(&g, o, d);
        let got: Vec<(f64, f64)> = front.points.iter().map(|p| (p.energy_j, p.time_s)).collect();
        assert_eq!(got.len(), expected.len(), "front sizes: got {got:?}, expected {expected:?}");
        for (a, b) in got.iter().zip(&expected) {
            assert!((a.0 - b.0).abs() < 1e-9 && (a.1 - b.1).abs() < 1e-9, "{a:?} vs {b:?}");
        }
    }
}

#[test]
fn dijkstra_matches_bellman_ford_on_a_synthetic_city() {
    // Both energy modes (extended adds climb energy, which widens the spread
    // of edge weights the bucket queue's ring must span), every objective.
    let spec = SyntheticSpec { shape: [14, 10, 5], wind_m_s: [8.0, 3.0], ..Default::default() };
    for mode in [EnergyMode::Paper, EnergyMode::Extended] {
        let world = synthetic_world(&spec, &EnergyConfig { mode, ..EnergyConfig::default() });
        let g = CellGraph::new(&world.scenes[0], &world.model);
        let src = world.grid().index(world.pools.stages[0][0].origin);
        for obj in [Objective::Energy, Objective::Time, Objective::Weighted(0.3)] {
            let sp = dijkstra(&g, obj, src, None, false);
            let n = g.n_cells();
            let mut bf = vec![f64::INFINITY; n];
            bf[src] = 0.0;
            let grid = world.grid();
            loop {
                let mut changed = false;
                for u in 0..n {
                    if !bf[u].is_finite() {
                        continue;
                    }
                    for (a, v) in free_moves(&g, grid, u) {
                        let nd = bf[u] + g.weight(obj, a, u, v);
                        if nd < bf[v] - 1e-12 {
                            bf[v] = nd;
                            changed = true;
                        }
                    }
                }
                if !changed {
                    break;
                }
            }
            for (v, (&d, &b)) in sp.dist.iter().zip(&bf).enumerate() {
                assert!((d - b).abs() < 1e-6 || d == b, "{obj:?} node {v}: dijkstra {d} vs bellman-ford {b}");
            }
            // Reverse search gives costs to the source over incoming edges.
            let rev = dijkstra(&g, obj, src, None, true);
            let some = (0..n).find(|&v| v != src && rev.dist[v].is_finite()).unwrap();
            let fwd = dijkstra(&g, obj, some, Some(src), false);
            assert!((fwd.dist[src] - rev.dist[some]).abs() < 1e-9);
        }
    }
}

fn replay(world: &Arc<World>, field: usize, path: &PlannedPath) -> (f64, f64, Termination) {
    let cfg = EnvConfig { max_steps: 100_000, ..EnvConfig::default() };
    let mut env = FlightEnv::new(world.clone(), &cfg, 0);
    let cells = &path.record.cells;
    env.reset_to(field, cells[0], *cells.last().unwrap()).unwrap();
    let mut last = None;
    for &a in &path.actions {
        let t = env.step(a as i64).unwrap();
        last = t.info;
    }
    let i = last.expect("the path ends at the destination");
    (i.energy_j, i.time_s, i.cause)
}

#[test]
fn planned_paths_replay_through_the_env_at_exactly_their_cost() {
    let spec =
        SyntheticSpec { shape: [20, 14, 6], wind_m_s: [12.0, -4.0], n_fields: 2, ..Default::default() };
    let world = synthetic_world(&spec, &EnergyConfig::default());
    for field in 0..2 {
        let g = CellGraph::new(&world.scenes[field], &world.model);
        for p in world.pools.stages.iter().flat_map(|s| s.iter().take(3)) {
            let (o, d) = (world.grid().index(p.origin), world.grid().index(p.dest));
            for obj in [Objective::Energy, Objective::Time, Objective::Weighted(0.5)] {
                let path = shortest_path(&g, obj, o, d).unwrap();
                let (e, t, cause) = replay(&world, field, &path);
                assert_eq!(cause, Termination::Success);
                assert_eq!(e, path.energy_j(), "{obj:?}: env energy equals the planner's, bit for bit");
                assert_eq!(t, path.time_s());
                if obj == Objective::Energy {
                    let sp = dijkstra(&g, obj, o, Some(d), false);
                    assert_eq!(sp.dist[d], path.energy_j());
                }
            }
        }
    }
}

#[test]
fn pareto_fronts_are_non_dominated_and_hold_both_optima() {
    let spec = SyntheticSpec { shape: [20, 14, 6], wind_m_s: [10.0, 4.0], ..Default::default() };
    let world = synthetic_world(&spec, &EnergyConfig::default());
    let g = CellGraph::new(&world.scenes[0], &world.model);
    let mut some_front_has_interior_points = false;
    for p in world.pools.stages.iter().flat_map(|s| s.iter().take(4)) {
        let (o, d) = (world.grid().index(p.origin), world.grid().index(p.dest));
        let front = pareto_front(&g, o, d);
        let pts = &front.points;
        assert!(!pts.is_empty());
        for (i, a) in pts.iter().enumerate() {
            for b in &pts[i + 1..] {
                assert!(b.energy_j > a.energy_j && b.time_s < a.time_s, "sorted and mutually non-dominated");
            }
            assert!(
                (a.path.energy_j() - a.energy_j).abs() < 1e-9 && (a.path.time_s() - a.time_s).abs() < 1e-9
            );
        }
        let e = shortest_path(&g, Objective::Energy, o, d).unwrap();
        let t = shortest_path(&g, Objective::Time, o, d).unwrap();
        assert!((pts[0].energy_j - e.energy_j()).abs() < 1e-9 * e.energy_j());
        assert!((pts.last().unwrap().time_s - t.time_s()).abs() < 1e-9);
        some_front_has_interior_points |= pts.len() > 2;
    }
    assert!(some_front_has_interior_points);
}

/// (action, neighbour) of every move from `u` into a free cell, written out
/// independently of the planner's own neighbour walk.
fn free_moves(g: &CellGraph<'_>, grid: &Grid, u: usize) -> Vec<(usize, usize)> {
    let c = grid.cell(u);
    teevtol::flight::move_actions()
        .filter_map(|a| {
            let off = teevtol::flight::ACTION_OFFSETS[a];
            let nb = [0, 1, 2].map(|i| c[i] as i64 + off[i] as i64);
            grid.contains(nb)
                .then(|| grid.index(nb.map(|x| x as usize)))
                .filter(|&v| g.is_free(v))
                .map(|v| (a, v))
        })
        .collect()
}

/// Textbook Dijkstra (binary heap, one pop at a time) with the same edge
/// weights and the same in-order float sums: every label-setting order must
/// end at bit-identical distances.
fn heap_dijkstra(g: &CellGraph<'_>, grid: &Grid, obj: Objective, src: usize) -> Vec<f64> {
    use std::cmp::Reverse;
    use std::collections::BinaryHeap;
    let mut dist = vec![f64::INFINITY; g.n_cells()];
    let mut heap = BinaryHeap::new();
    dist[src] = 0.0;
    heap.push(Reverse((0u64, src)));
    while let Some(Reverse((bits, u))) = heap.pop() {
        let d = f64::from_bits(bits);
        if d > dist[u] {
            continue;
        }
        for (a, v) in free_moves(g, grid, u) {
            let nd = d + g.weight(obj, a, u, v);
            if nd < dist[v] {
                dist[v] = nd;
                heap.push(Reverse((nd.to_bits(), v)));
            }
        }
    }
    dist
}

#[test]
fn bucket_dijkstra_equals_textbook_dijkstra_bit_for_bit() {
    // Strong wind over a larger city: many near-equal labels share a bucket,
    // which a bucket width above the least edge weight would get wrong.
    let spec = SyntheticSpec {
        shape: [40, 32, 12],
        wind_m_s: [14.0, -6.0],
        building_cover: 0.2,
        seed: 7,
        ..Default::default()
    };
    for mode in [EnergyMode::Paper, EnergyMode::Extended] {
        let world = synthetic_world(&spec, &EnergyConfig { mode, ..EnergyConfig::default() });
        let g = CellGraph::new(&world.scenes[0], &world.model);
        let src = world.grid().index(world.pools.stages[2][0].origin);
        for obj in [Objective::Energy, Objective::Time, Objective::Weighted(0.02)] {
            let want = heap_dijkstra(&g, world.grid(), obj, src);
            let got = dijkstra(&g, obj, src, None, false);
            let differ = want.iter().zip(&got.dist).filter(|(a, b)| a.to_bits() != b.to_bits()).count();
            assert_eq!(differ, 0, "{mode:?} {obj:?}: {differ} distances differ from the textbook Dijkstra");
            assert_eq!(got.settled, want.iter().filter(|d| d.is_finite()).count());
        }
    }
}

/// (time, energy) lexicographic minimum of a list of (energy, time) costs,
/// times equal within TIME_EPS_S.
fn lexicographic_min(all: &[(f64, f64)]) -> (f64, f64) {
    let t_min = all.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
    let e = all.iter().filter(|p| p.1 <= t_min + TIME_EPS_S).map(|p| p.0).fold(f64::INFINITY, f64::min);
    (t_min, e)
}

#[test]
fn lexicographic_time_matches_exhaustive_search_on_a_tiny_grid() {
    // Spacing [10, 10, 5]: a body diagonal (15 m) lasts exactly as long as an
    // x move plus a z move, so equally fast paths of different move mixes
    // exist and their float times differ by rounding.
    let world = tiny();
    let g = CellGraph::new(&world.scenes[0], &world.model);
    let grid = world.grid();
    let mut some_tie_broken = false;
    for (o, d) in
        [([0, 0, 0], [2, 1, 1]), ([2, 0, 0], [0, 1, 0]), ([0, 1, 1], [2, 0, 1]), ([0, 0, 1], [2, 1, 0])]
    {
        let (o, d) = (grid.index(o), grid.index(d));
        let all = all_simple_paths(&g, o, d);
        let (t, e) = lexicographic_min(&all);
        let p = lexicographic_time_path(&g, o, d).unwrap();
        assert!((p.time_s() - t).abs() <= TIME_EPS_S, "time {} vs exhaustive {t}", p.time_s());
        assert!((p.energy_j() - e).abs() <= 1e-9 * e, "energy {} vs exhaustive {e}", p.energy_j());
        let n_fastest = all.iter().filter(|c| c.1 <= t + TIME_EPS_S).count();
        let worst_fastest = all.iter().filter(|c| c.1 <= t + TIME_EPS_S).map(|c| c.0).fold(0.0, f64::max);
        some_tie_broken |= n_fastest > 1 && worst_fastest > e * (1.0 + 1e-6);
    }
    assert!(some_tie_broken, "the scene must have equally fast paths of different energy");
}

/// Lexicographic (time, energy) Bellman–Ford from `src` over every cell.
fn lexicographic_bellman_ford(g: &CellGraph<'_>, grid: &Grid, src: usize) -> Vec<(f64, f64)> {
    let n = g.n_cells();
    let mut best = vec![(f64::INFINITY, f64::INFINITY); n];
    best[src] = (0.0, 0.0);
    loop {
        let mut changed = false;
        for u in 0..n {
            let (tu, eu) = best[u];
            if !tu.is_finite() {
                continue;
            }
            for (a, v) in free_moves(g, grid, u) {
                let (e, t) = g.edge_cost(a, u, v);
                let (nt, ne) = (tu + t, eu + e);
                let (bt, be) = best[v];
                if nt < bt - TIME_EPS_S || (nt <= bt + TIME_EPS_S && ne < be - 1e-9 * be) {
                    best[v] = (nt, ne);
                    changed = true;
                }
            }
        }
        if !changed {
            return best;
        }
    }
}

#[test]
fn lexicographic_time_matches_lexicographic_bellman_ford() {
    let spec =
        SyntheticSpec { shape: [16, 12, 5], wind_m_s: [11.0, -4.0], n_fields: 2, ..Default::default() };
    let world = synthetic_world(&spec, &EnergyConfig::default());
    let grid = world.grid();
    let mut gains = 0;
    for field in 0..2 {
        let g = CellGraph::new(&world.scenes[field], &world.model);
        for p in world.pools.stages.iter().flat_map(|s| s.iter().take(2)) {
            let o = grid.index(p.origin);
            let bf = lexicographic_bellman_ford(&g, grid, o);
            for q in world.pools.stages.iter().flat_map(|s| s.iter().take(3)) {
                let d = grid.index(q.dest);
                let (t, e) = bf[d];
                let lex = lexicographic_time_path(&g, o, d).unwrap();
                assert!((lex.time_s() - t).abs() <= TIME_EPS_S, "time {} vs {t}", lex.time_s());
                assert!((lex.energy_j() - e).abs() <= 1e-9 * e, "energy {} vs {e}", lex.energy_j());
                // A complete time-to-go serves every origin the same way.
                let ttg = TimeToGo::new(&g, d, &[]);
                let again = lexicographic_time_path_with(&g, &ttg, o).unwrap();
                assert!((again.energy_j() - e).abs() <= 1e-9 * e);
                let plain = shortest_path(&g, Objective::Time, o, d).unwrap();
                assert!((plain.time_s() - t).abs() <= TIME_EPS_S);
                assert!(plain.energy_j() >= e * (1.0 - 1e-12), "no time-optimal path is cheaper");
                gains += usize::from(plain.energy_j() > e * (1.0 + 1e-6));
            }
        }
    }
    assert!(gains > 0, "plain Dijkstra-time must pick a costlier fastest path somewhere");
}

#[test]
fn astar_equals_dijkstra_on_many_random_pairs() {
    use rand::{Rng, SeedableRng};
    let spec = SyntheticSpec {
        shape: [40, 30, 8],
        wind_m_s: [14.0, -6.0],
        building_cover: 0.2,
        n_fields: 2,
        seed: 3,
        ..Default::default()
    };
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    for mode in [EnergyMode::Paper, EnergyMode::Extended] {
        let world = synthetic_world(&spec, &EnergyConfig { mode, ..EnergyConfig::default() });
        let grid = world.grid();
        let free: Vec<usize> = (0..grid.n_cells()).filter(|&i| !world.scenes[0].is_solid(i)).collect();
        let mut ws = Workspace::new(grid.n_cells());
        for field in 0..2 {
            let g = CellGraph::new(&world.scenes[field], &world.model);
            for obj in [Objective::Energy, Objective::Time, Objective::Weighted(0.01)] {
                for landmarks in [0, 6] {
                    let bound = LowerBound::new(&g, obj).with_landmarks(&g, obj, landmarks);
                    assert_eq!(bound.landmark_cells().len(), landmarks);
                    for _ in 0..30 {
                        let (o, d) =
                            (free[rng.random_range(0..free.len())], free[rng.random_range(0..free.len())]);
                        let want = dijkstra(&g, obj, o, Some(d), false).dist[d];
                        let got = astar(&g, obj, &bound, o, d, &mut ws);
                        match got {
                            None => {
                                assert!(
                                    !want.is_finite(),
                                    "{obj:?} {o}->{d}: A* found nothing, Dijkstra {want}"
                                )
                            }
                            Some(p) => {
                                let cost = match obj {
                                    Objective::Energy => p.energy_j(),
                                    Objective::Time => p.time_s(),
                                    Objective::Weighted(w) => w * p.energy_j() + (1.0 - w) * p.time_s(),
                                };
                                assert!(
                                    (cost - want).abs() <= 1e-10 * want.max(1.0),
                                    "{mode:?} {obj:?} {o}->{d}: A* {cost} vs Dijkstra {want}"
                                );
                                assert_eq!(p.record.cells.first(), Some(&grid.cell(o)));
                                assert_eq!(p.record.cells.last(), Some(&grid.cell(d)));
                            }
                        }
                    }
                }
            }
        }
    }
}

#[test]
fn the_lower_bound_is_admissible_everywhere_and_exact_for_time_in_empty_space() {
    let spec = SyntheticSpec {
        shape: [24, 18, 6],
        wind_m_s: [16.0, 5.0],
        building_cover: 0.2,
        ..Default::default()
    };
    for mode in [EnergyMode::Paper, EnergyMode::Extended] {
        let world = synthetic_world(&spec, &EnergyConfig { mode, ..EnergyConfig::default() });
        let grid = world.grid();
        let g = CellGraph::new(&world.scenes[0], &world.model);
        for obj in [Objective::Energy, Objective::Time, Objective::Weighted(0.3)] {
            let bound = LowerBound::new(&g, obj).with_landmarks(&g, obj, 4);
            for p in world.pools.stages.iter().flat_map(|s| s.iter().take(2)) {
                let d = grid.index(p.dest);
                let to_go = dijkstra(&g, obj, d, None, true).dist;
                for (v, &c) in to_go.iter().enumerate() {
                    if c.is_finite() {
                        let h = bound.h(grid.cell(v), p.dest);
                        assert!(h <= c, "{mode:?} {obj:?}: h {h} > cost-to-go {c} at {:?}", grid.cell(v));
                    }
                }
            }
        }
    }
    // Free space above the buildings: the lattice length is the exact
    // shortest path length, so the time bound is tight.
    let grid = Grid { origin: [0.0; 3], spacing: [10.0, 10.0, 5.0], shape: [9, 7, 5] };
    let field = synthetic_field(grid, vec![0u8; grid.n_cells()], [3.0, 1.0], "empty");
    let world = World::new(vec![scene_of(&field)], &EnergyConfig::default(), OdPools::default()).unwrap();
    let g = CellGraph::new(&world.scenes[0], &world.model);
    let bound = LowerBound::new(&g, Objective::Time);
    let src = [1, 2, 0];
    let sp = dijkstra(&g, Objective::Time, grid.index(src), None, false);
    for (v, &t) in sp.dist.iter().enumerate() {
        let h = bound.h(src, grid.cell(v));
        assert!(h <= t && t - h <= 1e-9 * t.max(1.0), "{:?}: time {t} vs bound {h}", grid.cell(v));
    }
}
