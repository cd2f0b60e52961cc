//! One episode's state and THE step rule shared by [`super::FlightEnv`] and
//! [`super::BatchEnv`]: move, cost, reward, termination, observation.

use rand::Rng;
use rand_distr::StandardNormal;

use super::actions::ACTION_OFFSETS;
use super::config::EnvConfig;
use super::curriculum::{Curriculum, OdDraw, OdPools, ShapingTable};
use super::energy::MoveCost;
use super::obs::{self, OBS_DIM};
use super::rng::EnvRng;
use super::scene::World;

/// Why an episode ended (`Running` while it has not).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum Termination {
    #[default]
    Running = 0,
    Success = 1,
    OutOfBounds = 2,
    Collision = 3,
    BatteryDepleted = 4,
    /// The step limit; reported as `truncated` (not `terminated`), with the
    /// failure reward.
    StepLimit = 5,
    /// A move needing more airspeed than V_max under the "infeasible"
    /// airspeed limit ([`super::EnergyModel::allows`]).
    AirspeedLimit = 6,
}

impl Termination {
    /// Names by code, for the bindings and reports.
    pub const NAMES: [&'static str; 7] = [
        "running",
        "success",
        "out_of_bounds",
        "collision",
        "battery_depleted",
        "step_limit",
        "airspeed_limit",
    ];

    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }

    /// Ended, but by the step limit rather than by the MDP.
    pub fn is_truncation(self) -> bool {
        self == Termination::StepLimit
    }

    pub fn is_terminal(self) -> bool {
        !matches!(self, Termination::Running | Termination::StepLimit)
    }
}

/// Summary of a finished episode.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct EpisodeInfo {
    pub field: u32,
    pub stage: u8,
    /// Flat pool pair id, `u32::MAX` for explicit pairs.
    pub pair_id: u32,
    pub origin: [usize; 3],
    pub dest: [usize; 3],
    pub energy_j: f64,
    pub time_s: f64,
    /// Ground distance flown, m.
    pub path_m: f64,
    /// Steps taken (moves and hovers, plus the failing step if any).
    pub steps: u32,
    pub cause: Termination,
    /// Undiscounted sum of rewards including terminal reward and shaping.
    pub episode_return: f64,
    /// Moves that needed more airspeed than V_max (priced at V_max under
    /// the default "clamp" airspeed limit).
    pub capped_moves: u32,
}

/// The reward/termination rules with the strategy applied.
#[derive(Clone, Debug)]
pub(crate) struct Rules {
    /// (per kJ, per s, per m of distance change).
    pub weights: [f64; 3],
    pub success: f64,
    pub failure: f64,
    pub kappa: f64,
    pub max_steps: u32,
    pub gusts: bool,
    pub battery_j: f64,
    /// Layout written by [`Episode::write_obs`] (a version in [`obs::OBS_VERSIONS`]).
    pub obs_version: u32,
}

impl Rules {
    pub fn new(cfg: &EnvConfig, battery_j: f64) -> Self {
        Rules {
            weights: cfg.reward.weights(cfg.strategy),
            success: cfg.reward.success_reward,
            failure: cfg.reward.failure_reward,
            kappa: cfg.reward.shaping_kappa,
            max_steps: cfg.max_steps,
            gusts: cfg.gusts,
            battery_j,
            obs_version: cfg.obs_version,
        }
    }

    /// Length of the observation layout.
    ///
    /// # Panics
    /// On an unknown version: configs from files and the bindings are
    /// validated first (`FlightConfig::validate`), so this is a caller's bug;
    /// every env asks at construction, so it fails there.
    pub fn obs_dim(&self) -> usize {
        obs::obs_dim(self.obs_version).unwrap_or_else(|| {
            panic!("env.obs_version {} is none of {:?}", self.obs_version, obs::OBS_VERSIONS)
        })
    }

    /// The strategy's episode cost C = −(α1·E_kJ + α2·T) used by the shaping.
    pub fn episode_cost(&self, energy_j: f64, time_s: f64) -> f64 {
        -(self.weights[0] * energy_j * 1e-3 + self.weights[1] * time_s)
    }
}

/// The strategy cost of an episode, as the shaping sees it.
pub fn strategy_cost(cfg: &EnvConfig, energy_j: f64, time_s: f64) -> f64 {
    Rules::new(cfg, 1.0).episode_cost(energy_j, time_s)
}

/// What an env carries from one episode to the next: the curriculum (stage
/// and success window) and the shaping table (best cost per field and pool
/// pair). [`super::FlightEnv`] and [`super::BatchEnv`] each hold one and end
/// every episode through [`Progress::episode_ended`], the one place of that rule.
#[derive(Clone, Debug)]
pub struct Progress {
    curriculum: Curriculum,
    shaping: ShapingTable,
}

impl Progress {
    pub(crate) fn new(config: &EnvConfig, world: &World) -> Self {
        Progress {
            curriculum: Curriculum::new(&config.curriculum, &world.pools),
            shaping: ShapingTable::new(world.scenes.len(), world.pools.len()),
        }
    }

    pub fn curriculum(&self) -> &Curriculum {
        &self.curriculum
    }

    pub fn shaping(&self) -> &ShapingTable {
        &self.shaping
    }

    pub(crate) fn set_stage(&mut self, stage: usize, pools: &OdPools) {
        self.curriculum.set_stage(stage, pools);
    }

    /// The end of episode `info` (its return before shaping): on a pool
    /// pair the curriculum records the outcome and a success earns the
    /// shaping bonus, returned for the caller to add to the last step's
    /// reward and to the return. An explicit pair (`pair_id == u32::MAX`)
    /// changes nothing and earns none.
    pub(crate) fn episode_ended(
        &mut self,
        rules: &Rules,
        pools: &OdPools,
        info: &EpisodeInfo,
    ) -> Option<f64> {
        if info.pair_id == u32::MAX {
            return None;
        }
        let success = info.cause == Termination::Success;
        let bonus = success.then(|| {
            let cost = rules.episode_cost(info.energy_j, info.time_s);
            self.shaping.on_success(info.field as usize, info.pair_id as usize, cost, rules.kappa)
        });
        self.curriculum.record(info.stage as usize, success, pools);
        bonus
    }
}

/// Live state of one episode.
#[derive(Clone, Debug)]
pub(crate) struct Episode {
    pub field: u32,
    pub draw: OdDraw,
    pub cell: [i32; 3],
    pub cell_idx: u32,
    pub dest_idx: u32,
    pub steps: u32,
    pub energy_j: f64,
    pub time_s: f64,
    pub path_m: f64,
    pub ret: f64,
    pub dist_m: f64,
    /// Energy of the last three moves, kJ, newest first.
    pub last_e_kj: [f32; 3],
    pub capped_moves: u32,
    /// Offset of the previous move (0 before the first and after a hover).
    pub last_move: [i8; 3],
}

/// Result of one step.
#[derive(Clone, Copy, Debug)]
pub(crate) struct StepResult {
    pub reward: f64,
    pub cause: Termination,
    /// The move's cost when the aircraft moved (or hovered).
    pub cost: Option<MoveCost>,
}

#[inline]
fn dist_m(a: [i32; 3], b: [usize; 3], spacing: &[f64; 3]) -> f64 {
    let dx = (a[0] - b[0] as i32) as f64 * spacing[0];
    let dy = (a[1] - b[1] as i32) as f64 * spacing[1];
    let dz = (a[2] - b[2] as i32) as f64 * spacing[2];
    (dx * dx + dy * dy + dz * dz).sqrt()
}

impl Episode {
    pub fn start(world: &World, field: u32, draw: OdDraw) -> Self {
        let grid = world.grid();
        let o = draw.origin;
        Episode {
            field,
            draw,
            cell: o.map(|c| c as i32),
            cell_idx: grid.index(o) as u32,
            dest_idx: grid.index(draw.dest) as u32,
            steps: 0,
            energy_j: 0.0,
            time_s: 0.0,
            path_m: 0.0,
            ret: 0.0,
            dist_m: dist_m(o.map(|c| c as i32), draw.dest, &grid.spacing),
            last_e_kj: [0.0; 3],
            capped_moves: 0,
            last_move: [0; 3],
        }
    }

    /// Flat index of the cell action `a` leads to, or `None` outside the grid.
    #[inline]
    pub fn target(&self, world: &World, a: usize) -> Option<usize> {
        let shape = &world.scenes[self.field as usize].grid.shape;
        let d = ACTION_OFFSETS[a];
        let nc = [self.cell[0] + d[0] as i32, self.cell[1] + d[1] as i32, self.cell[2] + d[2] as i32];
        if (0..3).all(|i| nc[i] >= 0 && (nc[i] as usize) < shape[i]) {
            Some((nc[2] as usize * shape[1] + nc[1] as usize) * shape[0] + nc[0] as usize)
        } else {
            None
        }
    }

    /// THE step rule. `a` must be < 27 (callers validate).
    #[inline]
    pub fn step(&mut self, world: &World, rules: &Rules, a: usize, rng: &mut EnvRng) -> StepResult {
        let scene = &world.scenes[self.field as usize];
        let grid = &scene.grid;
        self.steps += 1;
        let fail = |ep: &mut Episode, cause| {
            ep.ret += rules.failure;
            StepResult { reward: rules.failure, cause, cost: None }
        };
        let Some(nidx) = self.target(world, a) else {
            return fail(self, Termination::OutOfBounds);
        };
        let to = &scene.cells[nidx];
        if to.solid != 0 {
            return fail(self, Termination::Collision);
        }
        let from = &scene.cells[self.cell_idx as usize];
        let (wa, wb) = (from.wind, to.wind);
        let cost = if rules.gusts {
            let sigma = 0.5 * (from.gust_sigma + to.gust_sigma) as f64;
            let w = [0, 1, 2].map(|i| {
                let n: f64 = rng.sample(StandardNormal);
                0.5 * (wa[i] as f64 + wb[i] as f64) + sigma * n
            });
            world.model.move_cost_in_wind(a, w)
        } else {
            world.model.move_cost(a, wa, wb)
        };
        if !world.model.allows(&cost) {
            return fail(self, Termination::AirspeedLimit);
        }
        self.capped_moves += u32::from(cost.capped);
        let d = ACTION_OFFSETS[a];
        let nc = [self.cell[0] + d[0] as i32, self.cell[1] + d[1] as i32, self.cell[2] + d[2] as i32];
        self.energy_j += cost.energy_j;
        self.time_s += cost.time_s;
        self.path_m += cost.length_m;
        let new_dist = dist_m(nc, self.draw.dest, &grid.spacing);
        let w = &rules.weights;
        let mut reward = w[0] * cost.energy_j * 1e-3 + w[1] * cost.time_s + w[2] * (new_dist - self.dist_m);
        self.dist_m = new_dist;
        self.cell = nc;
        self.cell_idx = nidx as u32;
        self.last_move = d;
        self.last_e_kj = [(cost.energy_j * 1e-3) as f32, self.last_e_kj[0], self.last_e_kj[1]];
        let cause = if nidx as u32 == self.dest_idx {
            reward += rules.success;
            Termination::Success
        } else if self.energy_j >= rules.battery_j {
            reward += rules.failure;
            Termination::BatteryDepleted
        } else if self.steps >= rules.max_steps {
            reward += rules.failure;
            Termination::StepLimit
        } else {
            Termination::Running
        };
        self.ret += reward;
        StepResult { reward, cause, cost: Some(cost) }
    }

    /// Writes the observation of layout `rules.obs_version` ([`super::obs`])
    /// into `out[..rules.obs_dim()]`.
    #[inline]
    pub fn write_obs(&self, world: &World, rules: &Rules, out: &mut [f32]) {
        let scene = &world.scenes[self.field as usize];
        let g = &scene.grid;
        let rec = &scene.cells[self.cell_idx as usize];
        let dest = self.draw.dest;
        let (o, w) = (rec.obstacle_m, rec.wind);
        let (v1, rest) = out.split_at_mut(OBS_DIM);
        let out: &mut [f32; OBS_DIM] = v1.try_into().expect("obs slot of OBS_DIM floats");
        for a in 0..3 {
            out[obs::CELL.start + a] = self.cell[a] as f32;
            out[obs::DEST.start + a] = dest[a] as f32;
            out[obs::POSITION.start + a] = (g.origin[a] + (self.cell[a] as f64 + 0.5) * g.spacing[a]) as f32;
            out[obs::WIND.start + a] = w[a];
        }
        out[obs::ENERGY_HISTORY].copy_from_slice(&self.last_e_kj);
        out[obs::OBSTACLE].copy_from_slice(&o);
        out[obs::ENERGY_REMAINING] = (1.0 - self.energy_j / rules.battery_j).max(0.0) as f32;
        if rules.obs_version >= 2 {
            self.write_obs_v2(world, &mut rest[..obs::OBS_DIM_V2 - OBS_DIM]);
        }
        if rules.obs_version >= 3 {
            self.write_obs_v3(world, &mut rest[obs::OBS_DIM_V2 - OBS_DIM..obs::OBS_DIM_V3 - OBS_DIM]);
        }
        if rules.obs_version >= 4 {
            self.write_obs_v4(world, &mut rest[obs::OBS_DIM_V3 - OBS_DIM..obs::OBS_DIM_V4 - OBS_DIM]);
        }
    }

    /// Version 3's entries after the first 79: look-ahead energies and free
    /// lengths of every action repeated up to [`obs::RAY_LEN`] times, each
    /// move charged and checked exactly as the step rule would.
    fn write_obs_v3(&self, world: &World, out: &mut [f32]) {
        let scene = &world.scenes[self.field as usize];
        let (e0, f0) = (obs::RAY_ENERGY.start - obs::OBS_DIM_V2, obs::RAY_FREE.start - obs::OBS_DIM_V2);
        let worst = world.model.max_move_energy_j() * 1e-3;
        let start = self.cell.map(i64::from);
        let mut means = [0f32; obs::RAY_HORIZONS.len()];
        for a in 0..ACTION_OFFSETS.len() {
            let free = repeat_move(scene, &world.model, worst, start, a, &obs::RAY_HORIZONS, &mut means);
            for (h, m) in means.iter().enumerate() {
                out[e0 + h * ACTION_OFFSETS.len() + a] = *m;
            }
            out[f0 + a] = free as f32;
        }
    }

    /// Version 4's entries after the first 187: each horizontal move
    /// repeated [`obs::PROFILE_LEN`] times at each of the lowest
    /// [`obs::PROFILE_LAYERS`] layers of the current cell's column.
    fn write_obs_v4(&self, world: &World, out: &mut [f32]) {
        let scene = &world.scenes[self.field as usize];
        let worst = world.model.max_move_energy_j() * 1e-3;
        let (e0, f0) =
            (obs::PROFILE_ENERGY.start - obs::OBS_DIM_V3, obs::PROFILE_FREE.start - obs::OBS_DIM_V3);
        let mut mean = [0f32; 1];
        for (i, &a) in obs::PROFILE_ACTIONS.iter().enumerate() {
            for k in 0..obs::PROFILE_LAYERS {
                let start = [i64::from(self.cell[0]), i64::from(self.cell[1]), k as i64];
                let free = repeat_move(scene, &world.model, worst, start, a, &[obs::PROFILE_LEN], &mut mean);
                out[e0 + i * obs::PROFILE_LAYERS + k] = mean[0];
                out[f0 + i * obs::PROFILE_LAYERS + k] = free as f32;
            }
        }
    }

    /// Version 2's entries after the first 22: move energies, legality, previous move.
    fn write_obs_v2(&self, world: &World, out: &mut [f32]) {
        let field = self.field as usize;
        let scene = &world.scenes[field];
        let here = self.cell.map(|c| c as usize);
        let legal = world.action_mask(field, here);
        let wind = scene.cells[self.cell_idx as usize].wind;
        let worst = (world.model.max_move_energy_j() * 1e-3) as f32;
        let (e0, l0, m0) = (
            obs::MOVE_ENERGY.start - OBS_DIM,
            obs::MOVE_LEGAL.start - OBS_DIM,
            obs::LAST_MOVE.start - OBS_DIM,
        );
        for a in 0..ACTION_OFFSETS.len() {
            let ok = (legal >> a) & 1 == 1;
            out[l0 + a] = f32::from(u8::from(ok));
            out[e0 + a] = match (ok, self.target(world, a)) {
                (true, Some(to)) => {
                    (world.model.move_cost(a, wind, scene.cells[to].wind).energy_j * 1e-3) as f32
                }
                _ => worst,
            };
        }
        for i in 0..3 {
            out[m0 + i] = f32::from(self.last_move[i]);
        }
    }

    pub fn info(&self, cause: Termination) -> EpisodeInfo {
        EpisodeInfo {
            field: self.field,
            stage: self.draw.stage,
            pair_id: self.draw.pair_id,
            origin: self.draw.origin,
            dest: self.draw.dest,
            energy_j: self.energy_j,
            time_s: self.time_s,
            path_m: self.path_m,
            steps: self.steps,
            cause,
            episode_return: self.ret,
            capped_moves: self.capped_moves,
        }
    }
}

/// Repeats action `a` from the cell `start` up to the last of `horizons`
/// (increasing) times, each move charged and checked as the step rule would
/// (grid, solid cells, the airspeed rule); from the first move that is
/// stopped, it and every later one count as `worst_kj` (the model's largest
/// move energy), and all of them when `start` is solid or outside the grid.
/// Writes the mean energy per move (kJ) over the first `horizons[h]` moves
/// to `means[h]`; returns how many moves were possible before the first
/// stopped one.
fn repeat_move(
    scene: &super::Scene,
    model: &super::EnergyModel,
    worst_kj: f64,
    start: [i64; 3],
    a: usize,
    horizons: &[usize],
    means: &mut [f32],
) -> usize {
    let g = &scene.grid;
    let free_cell =
        |c: [i64; 3]| g.contains(c).then(|| g.index(c.map(|x| x as usize))).filter(|&i| !scene.is_solid(i));
    let Some(start_idx) = free_cell(start) else {
        means.fill(worst_kj as f32);
        return 0;
    };
    let d = ACTION_OFFSETS[a];
    let mut cell = start;
    let mut from = scene.cells[start_idx].wind;
    let (mut sum, mut free, mut stopped) = (0.0f64, 0usize, false);
    let mut h = 0;
    for j in 1..=horizons[horizons.len() - 1] {
        let e = if stopped {
            worst_kj
        } else {
            let n = [0, 1, 2].map(|i| cell[i] + i64::from(d[i]));
            match free_cell(n).map(|t| (t, model.move_cost(a, from, scene.cells[t].wind))) {
                Some((t, c)) if model.allows(&c) => {
                    free += 1;
                    cell = n;
                    from = scene.cells[t].wind;
                    c.energy_j * 1e-3
                }
                _ => {
                    stopped = true;
                    worst_kj
                }
            }
        };
        sum += e;
        if j == horizons[h] {
            means[h] = (sum / j as f64) as f32;
            h += 1;
        }
    }
    free
}
