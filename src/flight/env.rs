//! [`FlightEnv`]: one episode at a time (the Gymnasium single env, tests,
//! replaying planned paths).

use std::sync::Arc;

use rand::Rng;

use super::actions::N_ACTIONS;
use super::config::EnvConfig;
use super::curriculum::OdDraw;
use super::energy::MoveCost;
use super::episode::{Episode, EpisodeInfo, Progress, Rules, Termination};
use super::error::FlightError;
use super::path::PathRecord;
use super::rng::EnvRng;
use super::scene::World;

/// What one step returns.
#[derive(Clone, Debug)]
pub struct Transition {
    /// The observation (layout `env.obs_version`: 22, 79 or 187 entries).
    pub obs: Vec<f32>,
    pub reward: f64,
    pub terminated: bool,
    pub truncated: bool,
    /// Cost of the move (`None` when the step failed before moving).
    pub cost: Option<MoveCost>,
    /// Set on the last step of an episode.
    pub info: Option<EpisodeInfo>,
}

/// A single eVTOL episode over a [`World`].
#[derive(Clone, Debug)]
pub struct FlightEnv {
    world: Arc<World>,
    config: EnvConfig,
    rules: Rules,
    rng: EnvRng,
    episode: Episode,
    running: bool,
    progress: Progress,
    path: PathRecord,
}

impl FlightEnv {
    /// The env starts with an episode drawn from the pools (or, with empty
    /// pools, from origin = dest = the first free cell, until
    /// [`FlightEnv::reset_to`] is called).
    pub fn new(world: Arc<World>, config: &EnvConfig, seed: u64) -> Self {
        let rules = Rules::new(config, world.model.config().battery_j);
        let progress = Progress::new(config, &world);
        let first_free = (0..world.grid().n_cells()).find(|&i| !world.scenes[0].is_solid(i)).unwrap_or(0);
        let c = world.grid().cell(first_free);
        let draw = OdDraw::explicit(c, c);
        let episode = Episode::start(&world, 0, draw);
        let mut env = FlightEnv {
            world,
            config: config.clone(),
            rules,
            rng: EnvRng::new(seed, 0),
            episode,
            running: false,
            progress,
            path: PathRecord::starting_at(c),
        };
        env.reset(Some(seed));
        env
    }

    pub fn world(&self) -> &Arc<World> {
        &self.world
    }

    pub fn config(&self) -> &EnvConfig {
        &self.config
    }

    /// Observation length of this env's layout (`env.obs_version`).
    pub fn obs_dim(&self) -> usize {
        self.rules.obs_dim()
    }

    /// Starts an episode on a random field with a pair from the curriculum;
    /// `seed` reseeds the generator (same seed, same episode).
    pub fn reset(&mut self, seed: Option<u64>) -> Vec<f32> {
        if let Some(s) = seed {
            self.rng = EnvRng::new(s, 0);
        }
        let field = self.rng.random_range(0..self.world.scenes.len()) as u32;
        match self.progress.curriculum().draw(&self.world.pools, &mut self.rng) {
            Some(draw) => self.start(field, draw),
            None => self.start(field, self.episode.draw),
        }
    }

    /// Starts an episode on `field` between an explicit pair (no shaping).
    ///
    /// # Errors
    /// Field out of range, or a cell outside the grid or solid.
    pub fn reset_to(
        &mut self,
        field: usize,
        origin: [usize; 3],
        dest: [usize; 3],
    ) -> Result<Vec<f32>, FlightError> {
        if field >= self.world.scenes.len() {
            return Err(FlightError::FieldIndex { found: field, n: self.world.scenes.len() });
        }
        self.world.check_pair(origin, dest, "explicit pair")?;
        Ok(self.start(field as u32, OdDraw::explicit(origin, dest)))
    }

    fn start(&mut self, field: u32, draw: OdDraw) -> Vec<f32> {
        self.episode = Episode::start(&self.world, field, draw);
        self.running = true;
        self.path = PathRecord::starting_at(draw.origin);
        self.observation()
    }

    pub fn observation(&self) -> Vec<f32> {
        let mut obs = vec![0f32; self.obs_dim()];
        self.episode.write_obs(&self.world, &self.rules, &mut obs);
        obs
    }

    /// The current episode's field, origin and destination.
    pub fn current(&self) -> (usize, [usize; 3], [usize; 3]) {
        let d = &self.episode.draw;
        (self.episode.field as usize, d.origin, d.dest)
    }

    /// Legal actions from the current cell ([`World::action_mask`], bit a = action a).
    pub fn action_mask(&self) -> u32 {
        let (field, ..) = self.current();
        self.world.action_mask(field, self.episode.cell.map(|c| c as usize))
    }

    /// Path flown so far in this episode.
    pub fn path(&self) -> &PathRecord {
        &self.path
    }

    /// One step with action index `a`.
    ///
    /// # Errors
    /// `a` outside 0..27, or the episode already ended.
    pub fn step(&mut self, a: i64) -> Result<Transition, FlightError> {
        if !(0..N_ACTIONS as i64).contains(&a) {
            return Err(FlightError::InvalidAction(a));
        }
        if !self.running {
            return Err(FlightError::EpisodeOver);
        }
        let r = self.episode.step(&self.world, &self.rules, a as usize, &mut self.rng);
        let mut reward = r.reward;
        if let Some(c) = &r.cost {
            self.path.push(self.episode.cell.map(|x| x as usize), c.energy_j, c.time_s);
        }
        let info = if r.cause == Termination::Running {
            None
        } else {
            self.running = false;
            let mut info = self.episode.info(r.cause);
            if let Some(bonus) = self.progress.episode_ended(&self.rules, &self.world.pools, &info) {
                reward += bonus;
                self.episode.ret += bonus;
                info.episode_return += bonus;
            }
            Some(info)
        };
        Ok(Transition {
            obs: self.observation(),
            reward,
            terminated: r.cause.is_terminal(),
            truncated: r.cause.is_truncation(),
            cost: r.cost,
            info,
        })
    }

    /// The curriculum and shaping table carried across episodes.
    pub fn progress(&self) -> &Progress {
        &self.progress
    }

    pub fn set_stage(&mut self, stage: usize) {
        self.progress.set_stage(stage, &self.world.pools);
    }
}
