//! Environment behaviour: every termination cause, seeded determinism,
//! batched vs single stepping, shaping, evaluation-mode paths.

use std::sync::Arc;

use teevtol::city::{OdClass, OdPair};
use teevtol::flight::synthetic::{scene_of, synthetic_world, SyntheticSpec};
use teevtol::flight::{
    action_index, obs, BatchEnv, EnergyConfig, EnvConfig, EvalEpisode, FlightEnv, OdPools, StepBuffers,
    Termination, Transition, World, OBS_DIM, STAY_ACTION,
};
use teevtol::wind::WindField;
use teevtol::Grid;

/// A 6×4×4 box with one solid cell at (3, 1, 1) and a 2 m/s +x wind.
fn tiny_world(energy: EnergyConfig) -> Arc<World> {
    let grid = Grid { origin: [0.0; 3], spacing: [10.0; 3], shape: [6, 4, 4] };
    let mut solid = vec![0u8; grid.n_cells()];
    solid[grid.index([3, 1, 1])] = 1;
    let field = WindField::uniform(grid, solid, [2.0, 0.0, 0.0]);
    let pair = OdPair::on_grid(&grid, "pool-near-000".into(), OdClass::Near, [0, 1, 1], [2, 1, 1]);
    let pools = OdPools { stages: [vec![pair], vec![], vec![]] };
    World::new(vec![scene_of(&field)], &energy, pools).unwrap()
}

fn run(env: &mut FlightEnv, actions: &[[i8; 3]]) -> Vec<Transition> {
    actions.iter().map(|d| env.step(action_index(*d) as i64).unwrap()).collect()
}

#[test]
fn success_reward_and_observation_layout() {
    let world = tiny_world(EnergyConfig::default());
    let cfg = EnvConfig::default();
    let mut env = FlightEnv::new(world.clone(), &cfg, 7);
    let obs = env.observation();
    assert_eq!(&obs[obs::CELL], &[0.0, 1.0, 1.0]);
    assert_eq!(&obs[obs::DEST], &[2.0, 1.0, 1.0]);
    // Obstacles: +x: solid at i=3 → (3 − 0.5)·10; −x: the boundary 5 m away.
    assert_eq!(&obs[obs::OBSTACLE], &[25.0, 5.0, 25.0, 15.0, 25.0, 15.0]);
    assert_eq!(&obs[obs::POSITION], &[5.0, 15.0, 15.0]);
    assert_eq!(&obs[obs::WIND], &[2.0, 0.0, 0.0]);
    assert_eq!(obs[obs::ENERGY_REMAINING], 1.0);
    assert_eq!(&obs[obs::ENERGY_HISTORY], &[0.0, 0.0, 0.0]);
    let t = run(&mut env, &[[1, 0, 0], [1, 0, 0]]);
    let c = world.model.move_cost(action_index([1, 0, 0]), [2.0, 0.0, 0.0], [2.0, 0.0, 0.0]);
    let step_r = -3.5 * c.energy_j * 1e-3 - 1.25 * c.time_s - 0.04 * -10.0;
    assert!((t[0].reward - step_r).abs() < 1e-9, "{} vs {step_r}", t[0].reward);
    assert!(!t[0].terminated && t[1].terminated && !t[1].truncated);
    assert!((t[1].reward - (step_r + 1000.0)).abs() < 1e-9);
    let info = t[1].info.unwrap();
    assert_eq!(info.cause, Termination::Success);
    assert_eq!(info.steps, 2);
    assert_eq!(info.energy_j, c.energy_j + c.energy_j);
    assert_eq!(info.path_m, 20.0);
    let history = &t[1].obs[obs::ENERGY_HISTORY];
    assert_eq!(history[..2], [(c.energy_j * 1e-3) as f32; 2], "newest first: E_t, E_t-1");
    assert!(env.step(0).is_err(), "stepping a finished episode is an error");
    assert!(env.step(27).is_err());
}

#[test]
fn every_failure_cause() {
    let world = tiny_world(EnergyConfig::default());
    let cfg = EnvConfig::default();
    let mut env = FlightEnv::new(world.clone(), &cfg, 1);
    let t = run(&mut env, &[[-1, 0, 0]]);
    assert_eq!(t[0].info.unwrap().cause, Termination::OutOfBounds);
    assert_eq!(t[0].reward, -100.0);
    assert!(t[0].terminated);

    env.reset_to(0, [2, 1, 1], [0, 1, 1]).unwrap();
    let t = run(&mut env, &[[1, 0, 0]]);
    assert_eq!(t[0].info.unwrap().cause, Termination::Collision);
    assert_eq!(t[0].obs[obs::CELL.start], 2.0, "a failed move leaves the aircraft where it was");

    let short = EnvConfig { max_steps: 3, ..EnvConfig::default() };
    let mut env = FlightEnv::new(world.clone(), &short, 1);
    let t = run(&mut env, &[[0, 0, 0], [0, 0, 0], [0, 0, 0]]);
    let last = t.last().unwrap();
    assert_eq!(last.info.unwrap().cause, Termination::StepLimit);
    assert!(last.truncated && !last.terminated);

    let tiny_battery = EnergyConfig { battery_j: 1500.0, ..EnergyConfig::default() };
    let world = tiny_world(tiny_battery);
    let mut env = FlightEnv::new(world, &cfg, 1);
    let t = run(&mut env, &[[0, 0, 1], [0, 0, 1]]);
    assert_eq!(t[1].info.unwrap().cause, Termination::BatteryDepleted);
    assert_eq!(t[1].obs[obs::ENERGY_REMAINING], 0.0);
}

#[test]
fn same_seed_same_episodes_and_batch_matches_single() {
    let world =
        synthetic_world(&SyntheticSpec { n_fields: 2, ..Default::default() }, &EnergyConfig::default());
    let cfg = EnvConfig { gusts: true, max_steps: 40, ..EnvConfig::default() };
    let n = 8;
    let roll = |seed: u64| {
        let mut env = BatchEnv::new(world.clone(), &cfg, n, seed).unwrap();
        let mut buf = StepBuffers::new(n);
        env.reset(Some(seed), &mut buf.obs).unwrap();
        let mut trace = Vec::new();
        for t in 0..200u32 {
            let actions: Vec<u32> = (0..n as u32).map(|i| (i * 7 + t * 5) % 27).collect();
            env.step(&actions, &mut buf).unwrap();
            trace.push((buf.obs.clone(), buf.reward.clone(), buf.terminated.clone()));
        }
        trace
    };
    assert_eq!(roll(3), roll(3));
    assert_ne!(roll(3), roll(4));

    // A batch of one with gusts off replays exactly like the single env on
    // the pair it drew.
    let cfg = EnvConfig { max_steps: 40, ..EnvConfig::default() };
    let mut batch = BatchEnv::new(world.clone(), &cfg, 1, 11).unwrap();
    let mut buf = StepBuffers::new(1);
    batch.reset(Some(11), &mut buf.obs).unwrap();
    let cells =
        |r: std::ops::Range<usize>| -> [usize; 3] { std::array::from_fn(|a| buf.obs[r.start + a] as usize) };
    let (origin, dest) = (cells(obs::CELL), cells(obs::DEST));
    let field = (0..2)
        .find(|&f| world.scenes[f].wind_at(world.grid().index(origin))[0] == buf.obs[obs::WIND.start])
        .unwrap();
    let mut single = FlightEnv::new(world.clone(), &cfg, 0);
    let first = single.reset_to(field, origin, dest).unwrap();
    assert_eq!(&first[..], &buf.obs[..OBS_DIM]);
    for t in 0..10u32 {
        let a = (t * 11 + 4) % 27;
        let s = single.step(a as i64).unwrap();
        batch.step(&[a], &mut buf).unwrap();
        assert_eq!(s.reward as f32, buf.reward[0]);
        if s.terminated || s.truncated {
            assert_eq!(&s.obs[..], &batch.final_obs()[..OBS_DIM]);
            break;
        }
        assert_eq!(&s.obs[..], &buf.obs[..]);
    }
}

#[test]
fn shaping_rewards_improvement_from_the_second_success() {
    let world = tiny_world(EnergyConfig::default());
    let cfg = EnvConfig::default();
    let mut env = FlightEnv::new(world.clone(), &cfg, 1);
    let cost = |t: &[Transition]| {
        let i = t.last().unwrap().info.unwrap();
        3.5 * i.energy_j * 1e-3 + 1.25 * i.time_s
    };
    let plain = |t: &[Transition]| t.iter().map(|x| x.reward).sum::<f64>();
    let direct = run(&mut env, &[[1, 0, 0], [1, 0, 0]]);
    let direct_plain = plain(&direct);
    env.reset(None);
    let detour = run(&mut env, &[[1, 0, 1], [1, 0, -1]]);
    env.reset(None);
    let direct2 = run(&mut env, &[[1, 0, 0], [1, 0, 0]]);
    // The first success has no shaping; the detour is penalised by its
    // extra cost; repeating the best earns exactly zero shaping.
    let detour_ret = detour.last().unwrap().info.unwrap().episode_return;
    assert!((plain(&detour) - detour_ret).abs() < 1e-9, "return includes the shaping");
    let (ca, cb) = (cost(&direct), cost(&detour));
    assert!(cb > ca);
    let expected_detour_shaping = ca - cb;
    let mut env2 = FlightEnv::new(world.clone(), &cfg, 1);
    let detour_alone = run(&mut env2, &[[1, 0, 1], [1, 0, -1]]);
    assert!((plain(&detour) - plain(&detour_alone) - expected_detour_shaping).abs() < 1e-9);
    assert!((plain(&direct2) - direct_plain).abs() < 1e-9);
    assert_eq!(env.progress().shaping().best(0, 0), Some(ca));
}

#[test]
fn evaluation_mode_records_paths_and_freezes_finished_envs() {
    let world = tiny_world(EnergyConfig::default());
    let cfg = EnvConfig::default();
    let cases = [
        EvalEpisode { field: 0, origin: [0, 1, 1], dest: [2, 1, 1] },
        EvalEpisode { field: 0, origin: [0, 0, 0], dest: [0, 0, 2] },
    ];
    let mut env = BatchEnv::evaluation(world.clone(), &cfg, &cases).unwrap();
    let mut buf = StepBuffers::new(2);
    env.reset(None, &mut buf.obs).unwrap();
    let up = action_index([0, 0, 1]) as u8;
    let east = action_index([1, 0, 0]) as u8;
    env.step(&[east, STAY_ACTION as u8], &mut buf).unwrap();
    env.step(&[east, up], &mut buf).unwrap();
    assert!(buf.terminated[0] && env.is_finished(0) && !env.is_finished(1));
    env.step(&[east, up], &mut buf).unwrap();
    assert_eq!(buf.reward[0], 0.0);
    assert!(buf.terminated[1] && env.all_finished());
    let p0 = env.path(0).unwrap();
    assert_eq!(p0.cells, vec![[0, 1, 1], [1, 1, 1], [2, 1, 1]]);
    assert_eq!(p0.total_energy_j(), env.last_info(0).energy_j);
    let p1 = env.path(1).unwrap();
    assert_eq!(p1.cells, vec![[0, 0, 0], [0, 0, 0], [0, 0, 1], [0, 0, 2]]);
    assert_eq!(p1.time_s[0], 10.0 / 15.0);
    let bad = [EvalEpisode { field: 0, origin: [3, 1, 1], dest: [0, 0, 0] }];
    assert!(BatchEnv::evaluation(world, &cfg, &bad).unwrap_err().to_string().contains("solid"));
}

/// Layout 2: the first 22 entries are layout 1's; each action's energy entry
/// is what stepping it costs, its legal flag says whether the step rule lets
/// it fly; the previous move is shown. Checked on every step of random legal
/// walks over a synthetic city (buildings, grid edges, wind varying by cell).
#[test]
fn layout_two_shows_each_moves_cost_and_legality_with_layout_one_as_prefix() {
    use rand::{Rng, SeedableRng};
    let spec = SyntheticSpec { n_fields: 2, n_pairs: 8, ..Default::default() };
    let world = synthetic_world(&spec, &EnergyConfig::default());
    let cfg1 = EnvConfig::default();
    let cfg2 = EnvConfig { obs_version: 2, ..EnvConfig::default() };
    let worst = (world.model.max_move_energy_j() * 1e-3) as f32;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let (mut legal_seen, mut illegal_seen) = (0, 0);
    for seed in 0..6u64 {
        let mut e1 = FlightEnv::new(world.clone(), &cfg1, seed);
        let mut e2 = FlightEnv::new(world.clone(), &cfg2, seed);
        let (mut o1, mut o2) = (e1.observation(), e2.observation());
        for _ in 0..40 {
            assert_eq!((o1.len(), o2.len()), (OBS_DIM, obs::OBS_DIM_V2));
            assert_eq!(o2[..OBS_DIM], o1[..]);
            let mask = e2.action_mask();
            for a in 0..27usize {
                let legal = o2[obs::MOVE_LEGAL.start + a];
                assert_eq!(legal == 1.0, (mask >> a) & 1 == 1, "action {a}");
                let t = e2.clone().step(a as i64).unwrap();
                let e = o2[obs::MOVE_ENERGY.start + a];
                if legal == 1.0 {
                    legal_seen += 1;
                    let cost = t.cost.expect("a legal move moves");
                    assert_eq!(e, (cost.energy_j * 1e-3) as f32, "action {a}");
                    assert!(!matches!(
                        t.info.map(|i| i.cause),
                        Some(Termination::Collision | Termination::OutOfBounds)
                    ));
                } else {
                    illegal_seen += 1;
                    assert_eq!(e, worst);
                    assert!(matches!(
                        t.info.map(|i| i.cause),
                        Some(Termination::Collision | Termination::OutOfBounds)
                    ));
                }
            }
            let legal: Vec<usize> = (0..27).filter(|&a| (mask >> a) & 1 == 1).collect();
            let a = legal[rng.random_range(0..legal.len())];
            let (t1, t2) = (e1.step(a as i64).unwrap(), e2.step(a as i64).unwrap());
            assert_eq!(t1.reward, t2.reward);
            if t2.info.is_some() {
                break;
            }
            let off = teevtol::flight::action_offset(a).unwrap();
            assert_eq!(t2.obs[obs::LAST_MOVE], off.map(f32::from));
            (o1, o2) = (t1.obs, t2.obs);
        }
    }
    assert!(
        legal_seen > 1000 && illegal_seen > 20,
        "{legal_seen} legal, {illegal_seen} illegal moves checked"
    );
}

/// A batch of layout 2 writes the single env's observations, row for row.
#[test]
fn batched_layout_two_equals_the_single_env() {
    let spec = SyntheticSpec { n_fields: 2, n_pairs: 8, ..Default::default() };
    let world = synthetic_world(&spec, &EnergyConfig::default());
    let cfg = EnvConfig { obs_version: 2, ..EnvConfig::default() };
    let episodes: Vec<EvalEpisode> = world.pools.stages[0]
        .iter()
        .take(6)
        .enumerate()
        .map(|(i, p)| EvalEpisode { field: i % 2, origin: p.origin, dest: p.dest })
        .collect();
    let mut batch = BatchEnv::evaluation(world.clone(), &cfg, &episodes).unwrap();
    assert_eq!(batch.obs_dim(), obs::OBS_DIM_V2);
    let mut buf = StepBuffers::for_env(&batch);
    batch.reset(None, &mut buf.obs).unwrap();
    let mut singles: Vec<FlightEnv> = episodes
        .iter()
        .map(|e| {
            let mut s = FlightEnv::new(world.clone(), &cfg, 0);
            s.reset_to(e.field, e.origin, e.dest).unwrap();
            s
        })
        .collect();
    let od = obs::OBS_DIM_V2;
    for step in 0..15usize {
        for (i, s) in singles.iter().enumerate() {
            if !batch.is_finished(i) {
                assert_eq!(buf.obs[i * od..(i + 1) * od], s.observation()[..], "env {i} step {step}");
            }
        }
        let acts: Vec<i64> = (0..episodes.len()).map(|i| ((step * 5 + i * 7) % 27) as i64).collect();
        for (i, s) in singles.iter_mut().enumerate() {
            if !batch.is_finished(i) {
                s.step(acts[i]).unwrap();
            }
        }
        batch.step(&acts, &mut buf).unwrap();
    }
}

/// Layout 3: the first 79 entries are layout 2's; each action's look-ahead
/// energies are the mean energy of stepping it 2, 4 and 8 times (a stopped
/// move and every one after it at the largest move energy), its free length
/// how many of 8 repeats the step rule flies. Checked against repeated
/// stepping of a cloned env on random legal walks over a synthetic city.
#[test]
fn layout_three_looks_ahead_by_repeating_each_move() {
    use rand::{Rng, SeedableRng};
    let spec = SyntheticSpec { n_fields: 2, n_pairs: 8, ..Default::default() };
    let world = synthetic_world(&spec, &EnergyConfig::default());
    let cfg2 = EnvConfig { obs_version: 2, ..EnvConfig::default() };
    let cfg3 = EnvConfig { obs_version: 3, ..EnvConfig::default() };
    let worst = world.model.max_move_energy_j() * 1e-3;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
    let (mut stopped_seen, mut full_seen) = (0, 0);
    for seed in 0..4u64 {
        let mut e2 = FlightEnv::new(world.clone(), &cfg2, seed);
        let mut e3 = FlightEnv::new(world.clone(), &cfg3, seed);
        let mut o3 = e3.observation();
        assert_eq!(o3.len(), obs::OBS_DIM_V3);
        assert_eq!(o3[..obs::OBS_DIM_V2], e2.observation()[..]);
        for _ in 0..25 {
            for a in 0..27usize {
                let mut probe = e3.clone();
                let (mut sum, mut free, mut stopped) = (0.0f64, 0usize, false);
                for j in 1..=obs::RAY_LEN {
                    if !stopped {
                        let t = probe.step(a as i64).unwrap();
                        let flew = t.cost.is_some()
                            && !matches!(
                                t.info.map(|i| i.cause),
                                Some(Termination::Collision | Termination::OutOfBounds)
                            );
                        match (flew, t.cost) {
                            (true, Some(c)) => {
                                free += 1;
                                sum += c.energy_j * 1e-3;
                                if t.info.is_some() {
                                    // Success, battery or step limit end the episode but not
                                    // the geometric look-ahead: leave this action.
                                    break;
                                }
                            }
                            _ => {
                                stopped = true;
                                sum += worst;
                            }
                        }
                    } else {
                        sum += worst;
                    }
                    if let Some(h) = obs::RAY_HORIZONS.iter().position(|&h| h == j) {
                        let got = o3[obs::ray_energy_index(h, a)] as f64;
                        assert!(
                            (got - sum / j as f64).abs() <= 1e-5 * got.max(1.0),
                            "action {a} horizon {j}"
                        );
                    }
                }
                if free == obs::RAY_LEN || stopped {
                    assert_eq!(o3[obs::RAY_FREE.start + a], free as f32, "action {a}");
                    if stopped {
                        stopped_seen += 1;
                    } else {
                        full_seen += 1;
                    }
                }
            }
            let mask = e3.action_mask();
            let legal: Vec<usize> = (0..27).filter(|&a| (mask >> a) & 1 == 1 && a != STAY_ACTION).collect();
            let a = legal[rng.random_range(0..legal.len())];
            let (t2, t3) = (e2.step(a as i64).unwrap(), e3.step(a as i64).unwrap());
            if t3.info.is_some() {
                break;
            }
            assert_eq!(t3.obs[..obs::OBS_DIM_V2], t2.obs[..]);
            o3 = t3.obs;
        }
    }
    assert!(stopped_seen > 100 && full_seen > 100, "{stopped_seen} stopped, {full_seen} full rays checked");
}

/// Layout 4: the first 187 entries are layout 3's; each horizontal move's
/// profile at layer k is the mean energy of 16 repeats from (cx, cy, k),
/// walked here cell by cell with the energy model (a stopped move and every
/// later one at the largest move energy, a solid start or a layer above the
/// grid all of them, free length 0), on random legal walks over a synthetic
/// city with 6 layers (so layers 6-9 show as blocked).
#[test]
fn layout_four_profiles_each_horizontal_move_at_every_layer() {
    use rand::{Rng, SeedableRng};
    let spec = SyntheticSpec { n_fields: 2, n_pairs: 8, ..Default::default() };
    let world = synthetic_world(&spec, &EnergyConfig::default());
    let cfg3 = EnvConfig { obs_version: 3, ..EnvConfig::default() };
    let cfg4 = EnvConfig { obs_version: 4, ..EnvConfig::default() };
    let worst = world.model.max_move_energy_j() * 1e-3;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
    let (mut solid_starts, mut stopped, mut full, mut above) = (0, 0, 0, 0);
    for seed in 0..4u64 {
        let mut e3 = FlightEnv::new(world.clone(), &cfg3, seed);
        let mut e4 = FlightEnv::new(world.clone(), &cfg4, seed);
        let mut o4 = e4.observation();
        for _ in 0..20 {
            assert_eq!(o4.len(), obs::OBS_DIM_V4);
            assert_eq!(o4[..obs::OBS_DIM_V3], e3.observation()[..]);
            let scene = &world.scenes[e4.current().0];
            let g = &scene.grid;
            let cell = [0, 1, 2].map(|i| o4[obs::CELL.start + i] as i64);
            for (i, &a) in obs::PROFILE_ACTIONS.iter().enumerate() {
                let d = teevtol::flight::ACTION_OFFSETS[a];
                for k in 0..obs::PROFILE_LAYERS {
                    let mut c = [cell[0], cell[1], k as i64];
                    let (mut sum, mut free) = (0.0f64, 0usize);
                    let start_free = g.contains(c) && !scene.is_solid(g.index(c.map(|x| x as usize)));
                    let mut blocked = !start_free;
                    for _ in 0..obs::PROFILE_LEN {
                        let n = [c[0] + d[0] as i64, c[1] + d[1] as i64, c[2]];
                        if !blocked && g.contains(n) && !scene.is_solid(g.index(n.map(|x| x as usize))) {
                            let (wa, wb) = (
                                scene.wind_at(g.index(c.map(|x| x as usize))),
                                scene.wind_at(g.index(n.map(|x| x as usize))),
                            );
                            sum += world.model.move_cost(a, wa, wb).energy_j * 1e-3;
                            free += 1;
                            c = n;
                        } else {
                            blocked = true;
                            sum += worst;
                        }
                    }
                    let want = sum / obs::PROFILE_LEN as f64;
                    let got = o4[obs::profile_energy_index(i, k)] as f64;
                    assert!(
                        (got - want).abs() <= 1e-5 * want.max(1.0),
                        "action {a} layer {k}: {got} vs {want}"
                    );
                    assert_eq!(o4[obs::PROFILE_FREE.start + i * obs::PROFILE_LAYERS + k], free as f32);
                    match (start_free, free) {
                        _ if k >= g.shape[2] => above += 1,
                        (false, _) => solid_starts += 1,
                        (true, f) if f == obs::PROFILE_LEN => full += 1,
                        _ => stopped += 1,
                    }
                }
            }
            let mask = e4.action_mask();
            let legal: Vec<usize> = (0..27).filter(|&a| (mask >> a) & 1 == 1 && a != STAY_ACTION).collect();
            let a = legal[rng.random_range(0..legal.len())];
            let (t3, t4) = (e3.step(a as i64).unwrap(), e4.step(a as i64).unwrap());
            if t4.info.is_some() {
                break;
            }
            assert_eq!(t4.obs[..obs::OBS_DIM_V3], t3.obs[..]);
            o4 = t4.obs;
        }
    }
    assert!(
        solid_starts > 0 && stopped > 0 && full > 0 && above > 0,
        "{solid_starts} {stopped} {full} {above}"
    );
}
