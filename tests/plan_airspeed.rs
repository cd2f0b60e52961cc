//! The airspeed limit: under "infeasible" no planner takes a move needing
//! more than V_max and the environment ends an episode that tries one; under
//! "clamp" (the default) such moves are priced at V_max and counted, the
//! same count in the planner's path and the environment's episode.

use std::sync::Arc;

use teevtol::city::OdPair;
use teevtol::flight::synthetic::{synthetic_world, SyntheticSpec};
use teevtol::flight::{
    AirspeedLimit, EnergyConfig, EnvConfig, FlightConfig, FlightEnv, Termination, World, ACTION_OFFSETS,
};
use teevtol::plan::{
    astar, dijkstra, lexicographic_time_path, pareto_front, references, shortest_path, CellGraph, LowerBound,
    Objective, PlannedPath, RefRequest, Workspace,
};

/// 24 m/s at the top: headwind moves need up to ≈ 39 m/s > V_max = 30.
fn windy(limit: AirspeedLimit) -> Arc<World> {
    let spec = SyntheticSpec {
        shape: [22, 16, 6],
        wind_m_s: [24.0, 6.0],
        building_cover: 0.15,
        n_fields: 2,
        n_pairs: 6,
        seed: 9,
        ..Default::default()
    };
    synthetic_world(&spec, &EnergyConfig { airspeed_limit: limit, ..EnergyConfig::default() })
}

fn pairs(world: &World) -> Vec<OdPair> {
    world.pools.stages.iter().flatten().cloned().collect()
}

/// Replays a planned path through the env: (cause, energy, capped moves).
fn replay(world: &Arc<World>, field: usize, path: &PlannedPath) -> (Termination, f64, u32) {
    let mut env = FlightEnv::new(world.clone(), &EnvConfig { max_steps: 100_000, ..Default::default() }, 0);
    let cells = &path.record.cells;
    env.reset_to(field, cells[0], *cells.last().unwrap()).unwrap();
    let mut info = None;
    for &a in &path.actions {
        info = env.step(a as i64).unwrap().info;
    }
    let i = info.expect("the path ends the episode");
    (i.cause, i.energy_j, i.capped_moves)
}

#[test]
fn clamp_counts_capped_moves_the_same_in_planner_and_env() {
    let world = windy(AirspeedLimit::Clamp);
    assert!(!world.model.time_depends_on_wind());
    let mut total_capped = 0;
    for field in 0..2 {
        let g = CellGraph::new(&world.scenes[field], &world.model);
        for p in pairs(&world) {
            let (o, d) = (world.grid().index(p.origin), world.grid().index(p.dest));
            for path in [
                shortest_path(&g, Objective::Time, o, d).unwrap(),
                lexicographic_time_path(&g, o, d).unwrap(),
            ] {
                let (cause, e, capped) = replay(&world, field, &path);
                assert_eq!(cause, Termination::Success);
                assert_eq!(e, path.energy_j());
                assert_eq!(capped as usize, path.capped_moves);
                total_capped += path.capped_moves;
            }
        }
    }
    assert!(total_capped > 0, "time-optimal paths fly into this headwind");
}

#[test]
fn infeasible_moves_are_never_planned_and_end_the_episode() {
    let clamp = windy(AirspeedLimit::Clamp);
    let world = windy(AirspeedLimit::Infeasible);
    assert!(world.model.time_depends_on_wind());
    let grid = world.grid();
    let mut forbidden_somewhere = false;
    let mut detours = 0;
    for field in 0..2 {
        let scene = &world.scenes[field];
        let g = CellGraph::new(scene, &world.model);
        let gc = CellGraph::new(&clamp.scenes[field], &clamp.model);
        let mut ws = Workspace::new(g.n_cells());
        for p in pairs(&world) {
            let (o, d) = (grid.index(p.origin), grid.index(p.dest));
            for obj in [Objective::Energy, Objective::Time] {
                let Some(path) = shortest_path(&g, obj, o, d) else { continue };
                assert_eq!(path.capped_moves, 0, "{obj:?}: no capped move on a planned path");
                let (cause, e, _) = replay(&world, field, &path);
                assert_eq!(cause, Termination::Success);
                assert_eq!(e, path.energy_j());
                let bound = LowerBound::new(&g, obj).with_landmarks(&g, obj, 4);
                let a = astar(&g, obj, &bound, o, d, &mut ws).unwrap();
                let want = dijkstra(&g, obj, o, Some(d), false).dist[d];
                let cost = if obj == Objective::Energy { a.energy_j() } else { a.time_s() };
                assert!((cost - want).abs() <= 1e-10 * want, "{obj:?}: A* {cost} vs Dijkstra {want}");
                // Forbidding moves can only make the optimum worse.
                let free = shortest_path(&gc, obj, o, d).unwrap();
                let free_cost = if obj == Objective::Energy { free.energy_j() } else { free.time_s() };
                if obj == Objective::Time {
                    assert!(want >= free_cost - 1e-9);
                    detours += usize::from(want > free_cost + 1e-9);
                }
            }
            let lex = lexicographic_time_path(&g, o, d).unwrap();
            assert_eq!(lex.capped_moves, 0);
            let front = pareto_front(&g, o, d);
            assert!(front.points.iter().all(|q| q.path.capped_moves == 0));
            assert!((front.points.last().unwrap().time_s - lex.time_s()).abs() <= 1e-9);
        }
        // The env ends an episode on a forbidden move, and the mask helper names it.
        for cell in (0..grid.n_cells()).filter(|&c| !scene.is_solid(c)) {
            let bits = world.model.forbidden_moves(scene, cell);
            assert_eq!(clamp.model.forbidden_moves(&clamp.scenes[field], cell), 0);
            let Some(a) = (0..27).find(|a| bits & (1 << a) != 0) else { continue };
            forbidden_somewhere = true;
            let c = grid.cell(cell);
            let to = [0, 1, 2].map(|i| (c[i] as i64 + ACTION_OFFSETS[a][i] as i64) as usize);
            let dest = pairs(&world).iter().map(|p| p.dest).find(|&d| d != c && d != to).unwrap();
            assert!(!scene.is_solid(grid.index(to)));
            let mut env = FlightEnv::new(world.clone(), &EnvConfig::default(), 0);
            env.reset_to(field, c, dest).unwrap();
            let t = env.step(a as i64).unwrap();
            let info = t.info.expect("the forbidden move ends the episode");
            assert_eq!(info.cause, Termination::AirspeedLimit);
            assert_eq!(info.energy_j, 0.0, "nothing is flown");
            break;
        }
    }
    assert!(forbidden_somewhere, "the scene must hold forbidden moves");
    assert!(detours > 0, "forbidding moves must lengthen some fastest path");
    // Per-field time references (time now depends on the wind) equal per-pair planners.
    let ps = pairs(&world);
    let refs = references(&world, &[0, 1], &ps, RefRequest::default());
    for (f, field_refs) in refs.iter().enumerate() {
        let g = CellGraph::new(&world.scenes[f], &world.model);
        for (p, r) in ps.iter().zip(field_refs) {
            let (o, d) = (grid.index(p.origin), grid.index(p.dest));
            let t = r.time.as_ref().unwrap();
            assert!((t.time_s() - lexicographic_time_path(&g, o, d).unwrap().time_s()).abs() <= 1e-9);
            assert_eq!(t.capped_moves, 0);
        }
    }
}

#[test]
fn the_flight_config_reads_the_airspeed_limit() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("f.toml");
    std::fs::write(&p, "[energy]\nairspeed_limit = \"infeasible\"\n").unwrap();
    assert_eq!(FlightConfig::load(&p).unwrap().energy.airspeed_limit, AirspeedLimit::Infeasible);
    std::fs::write(&p, "[energy]\nmass_kg = 20.0\n").unwrap();
    assert_eq!(FlightConfig::load(&p).unwrap().energy.airspeed_limit, AirspeedLimit::Clamp);
    std::fs::write(&p, "[energy]\nairspeed_limit = \"ignore\"\n").unwrap();
    let err = FlightConfig::load(&p).unwrap_err().to_string();
    assert!(err.contains("airspeed_limit") || err.contains("ignore"), "{err}");
}
