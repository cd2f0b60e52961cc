//! Planners against brute force: exhaustive simple-path enumeration on a
//! tiny grid, Bellman–Ford on a synthetic city; replay through the env gives
//! exactly the reported cost; Pareto fronts are non-dominated and hold both
//! single-objective optima.

use std::sync::Arc;

use teevtol::flight::synthetic::{scene_of, synthetic_field, synthetic_world, SyntheticSpec};
use teevtol::flight::{EnergyConfig, EnergyMode, EnvConfig, FlightEnv, OdPair, OdPools, Termination, World};
use teevtol::plan::{dijkstra, pareto_front, shortest_path, CellGraph, Objective, PlannedPath};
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
    env.reset_to(field, OdPair { origin: cells[0], dest: *cells.last().unwrap() }).unwrap();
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
