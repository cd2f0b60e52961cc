//! [`BatchEnv`]: N episodes stepped in parallel (rayon) into
//! structure-of-arrays buffers: observations `[N, obs_dim]` (22 in layout
//! version 1, 79 in version 2: [`super::obs`]), rewards, terminated
//! and truncated flags. Training mode auto-resets a finished env in the same
//! step (its last observation goes to [`BatchEnv::final_obs`]); evaluation
//! mode runs an explicit list of episodes once and records their paths.

use std::sync::Arc;

use rand::Rng;
use rayon::prelude::*;

use super::actions::{write_mask_bytes, N_ACTIONS};
use super::config::EnvConfig;
use super::curriculum::{Curriculum, OdDraw};
use super::episode::{Episode, EpisodeInfo, Progress, Rules, Termination};
use super::error::FlightError;
use super::obs::OBS_DIM;
use super::path::PathRecord;
use super::rng::EnvRng;
use super::scene::World;

/// One evaluation episode: a field index and an explicit pair of cells.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EvalEpisode {
    pub field: usize,
    pub origin: [usize; 3],
    pub dest: [usize; 3],
}

/// Output buffers of a batched step, owned (for Rust callers; the Python
/// bindings pass numpy memory to [`BatchEnv::step_into`] instead).
#[derive(Clone, Debug)]
pub struct StepBuffers {
    pub obs: Vec<f32>,
    pub reward: Vec<f32>,
    pub terminated: Vec<bool>,
    pub truncated: Vec<bool>,
}

impl StepBuffers {
    /// Buffers for `n` envs of observation layout version 1.
    pub fn new(n: usize) -> Self {
        Self::with_obs_dim(n, OBS_DIM)
    }

    /// Buffers sized for `env` (its count and observation length).
    pub fn for_env(env: &BatchEnv) -> Self {
        Self::with_obs_dim(env.num_envs(), env.obs_dim())
    }

    fn with_obs_dim(n: usize, obs_dim: usize) -> Self {
        StepBuffers {
            obs: vec![0.0; n * obs_dim],
            reward: vec![0.0; n],
            terminated: vec![false; n],
            truncated: vec![false; n],
        }
    }
}

/// When a training-mode env that ended starts its next episode.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Autoreset {
    /// In the step that ended it: that step returns the new episode's first
    /// observation and the last one goes to [`BatchEnv::final_obs`]
    /// (Gymnasium `SAME_STEP`, Stable-Baselines3).
    #[default]
    SameStep,
    /// In the following step, whose action is ignored: it returns the new
    /// first observation with reward 0 and both flags false (Gymnasium's
    /// default `NEXT_STEP`, which its observation wrappers require).
    NextStep,
}

/// Per-env state. What every step touches stays inline; what only resets,
/// gusts and evaluation touch is boxed, so the hot array stays small
/// (≈ 2 cache lines per env) at large batch sizes.
#[derive(Clone, Debug)]
struct Slot {
    episode: Episode,
    /// Evaluation mode: the episode ended and the env is frozen.
    finished: bool,
    /// [`Autoreset::NextStep`]: the episode ended; the next step resets.
    pending_reset: bool,
    cold: Box<ColdSlot>,
}

#[derive(Clone, Debug)]
struct ColdSlot {
    rng: EnvRng,
    /// Info of the episode that ended most recently.
    last_info: EpisodeInfo,
    /// Evaluation mode: the path so far.
    path: Option<PathRecord>,
}

/// Per-cause episode counters since construction.
pub type CauseCounts = [u64; Termination::NAMES.len()];

/// N environments over one [`World`].
#[derive(Clone, Debug)]
pub struct BatchEnv {
    world: Arc<World>,
    config: EnvConfig,
    rules: Rules,
    slots: Vec<Slot>,
    final_obs: Vec<f32>,
    evaluation: bool,
    autoreset: Autoreset,
    progress: Progress,
    counts: CauseCounts,
    seed: u64,
}

fn env_rng(seed: u64, i: usize) -> EnvRng {
    EnvRng::new(seed, i as u64)
}

impl BatchEnv {
    /// Training mode: `n` envs with auto-reset, pairs from the curriculum,
    /// fields drawn uniformly. Env `i` uses stream `i` of a SplitMix64
    /// generator seeded with `seed`.
    ///
    /// # Errors
    /// `n == 0` or empty OD pools.
    pub fn new(world: Arc<World>, config: &EnvConfig, n: usize, seed: u64) -> Result<Self, FlightError> {
        if n == 0 {
            return Err(FlightError::Empty("a batch needs at least one env".into()));
        }
        if world.pools.is_empty() {
            return Err(FlightError::Empty("training mode needs OD pools; none given".into()));
        }
        let mut env = Self::empty(world, config, n, seed, false);
        env.reset(Some(seed), &mut vec![0.0; n * env.obs_dim()])?;
        Ok(env)
    }

    /// Evaluation mode: one env per episode, no auto-reset, paths recorded.
    /// After an episode ends its env stays finished (reward 0, flags false).
    ///
    /// # Errors
    /// No episodes, a field index out of range, or a pair cell outside the
    /// grid or solid.
    pub fn evaluation(
        world: Arc<World>,
        config: &EnvConfig,
        episodes: &[EvalEpisode],
    ) -> Result<Self, FlightError> {
        if episodes.is_empty() {
            return Err(FlightError::Empty("evaluation needs at least one episode".into()));
        }
        for (i, e) in episodes.iter().enumerate() {
            if e.field >= world.scenes.len() {
                return Err(FlightError::FieldIndex { found: e.field, n: world.scenes.len() });
            }
            world.check_pair(e.origin, e.dest, &format!("evaluation episode {i}"))?;
        }
        let mut env = Self::empty(world, config, episodes.len(), 0, true);
        for (slot, e) in env.slots.iter_mut().zip(episodes) {
            slot.episode = Episode::start(&env.world, e.field as u32, OdDraw::explicit(e.origin, e.dest));
            slot.cold.path = Some(PathRecord::starting_at(e.origin));
        }
        Ok(env)
    }

    fn empty(world: Arc<World>, config: &EnvConfig, n: usize, seed: u64, evaluation: bool) -> Self {
        let rules = Rules::new(config, world.model.config().battery_j);
        let obs_dim = rules.obs_dim();
        let c = [0usize; 3];
        let proto = Episode::start(&world, 0, OdDraw::explicit(c, c));
        let slots = (0..n)
            .map(|i| Slot {
                episode: proto.clone(),
                finished: false,
                pending_reset: false,
                cold: Box::new(ColdSlot {
                    rng: env_rng(seed, i),
                    last_info: EpisodeInfo::default(),
                    path: None,
                }),
            })
            .collect();
        BatchEnv {
            progress: Progress::new(config, &world),
            rules,
            config: config.clone(),
            slots,
            final_obs: vec![0.0; n * obs_dim],
            evaluation,
            autoreset: Autoreset::SameStep,
            counts: [0; Termination::NAMES.len()],
            seed,
            world,
        }
    }

    pub fn num_envs(&self) -> usize {
        self.slots.len()
    }

    /// Observation length of this env's layout (`env.obs_version`).
    pub fn obs_dim(&self) -> usize {
        self.rules.obs_dim()
    }

    pub fn world(&self) -> &Arc<World> {
        &self.world
    }

    pub fn config(&self) -> &EnvConfig {
        &self.config
    }

    pub fn is_evaluation(&self) -> bool {
        self.evaluation
    }

    pub fn autoreset(&self) -> Autoreset {
        self.autoreset
    }

    /// Chooses when training-mode envs restart (evaluation mode never does).
    pub fn set_autoreset(&mut self, mode: Autoreset) {
        self.autoreset = mode;
    }

    /// Seed given at construction or at the last seeded reset.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// Starts every env afresh (training: new draws; evaluation: the same
    /// episodes again) and writes the observations into `obs` (`[N, obs_dim]`).
    /// `seed` reseeds every env's generator.
    ///
    /// # Errors
    /// `obs` of the wrong length.
    pub fn reset(&mut self, seed: Option<u64>, obs: &mut [f32]) -> Result<(), FlightError> {
        let od = self.rules.obs_dim();
        check_len("obs", obs.len(), self.slots.len() * od)?;
        if let Some(s) = seed {
            self.seed = s;
            for (i, slot) in self.slots.iter_mut().enumerate() {
                slot.cold.rng = env_rng(s, i);
            }
        }
        let world = &*self.world;
        let curriculum = self.progress.curriculum();
        let evaluation = self.evaluation;
        let rules = &self.rules;
        self.slots.par_iter_mut().zip(obs.par_chunks_mut(od)).for_each(|(slot, o)| {
            if evaluation {
                let draw = slot.episode.draw;
                slot.episode = Episode::start(world, slot.episode.field, draw);
                slot.cold.path = Some(PathRecord::starting_at(draw.origin));
                slot.finished = false;
            } else {
                redraw(world, curriculum, slot);
            }
            slot.pending_reset = false;
            slot.episode.write_obs(world, rules, o);
        });
        Ok(())
    }

    /// Convenience: [`BatchEnv::step_into`] with owned buffers.
    ///
    /// # Errors
    /// As [`BatchEnv::step_into`].
    pub fn step<A: Copy + Into<i64> + Sync>(
        &mut self,
        actions: &[A],
        out: &mut StepBuffers,
    ) -> Result<usize, FlightError> {
        self.step_into(actions, &mut out.obs, &mut out.reward, &mut out.terminated, &mut out.truncated)
    }

    /// Steps every env with its action and writes the new observations,
    /// rewards and flags. Returns how many episodes ended.
    ///
    /// # Errors
    /// Wrong buffer or action counts, or an action outside 0..27 (checked
    /// before anything moves).
    pub fn step_into<A: Copy + Into<i64> + Sync>(
        &mut self,
        actions: &[A],
        obs: &mut [f32],
        reward: &mut [f32],
        terminated: &mut [bool],
        truncated: &mut [bool],
    ) -> Result<usize, FlightError> {
        let n = self.slots.len();
        if actions.len() != n {
            return Err(FlightError::ActionCount { found: actions.len(), expected: n });
        }
        let od = self.rules.obs_dim();
        check_len("obs", obs.len(), n * od)?;
        check_len("reward", reward.len(), n)?;
        check_len("terminated", terminated.len(), n)?;
        check_len("truncated", truncated.len(), n)?;
        if let Some(&bad) = actions.iter().find(|&&a| !(0..N_ACTIONS as i64).contains(&a.into())) {
            return Err(FlightError::InvalidAction(bad.into()));
        }
        let world = &*self.world;
        let rules = &self.rules;
        let curriculum = self.progress.curriculum();
        let evaluation = self.evaluation;
        let next_step = self.autoreset == Autoreset::NextStep;
        // Chunks of CHUNK envs: first every env's target record is
        // prefetched, then the envs are stepped, so their cache misses overlap.
        const CHUNK: usize = 32;
        let min_chunks = (n / CHUNK / (4 * rayon::current_num_threads().max(1))).clamp(1, 64);
        self.slots
            .par_chunks_mut(CHUNK)
            .zip(obs.par_chunks_mut(CHUNK * od))
            .zip(self.final_obs.par_chunks_mut(CHUNK * od))
            .zip(reward.par_chunks_mut(CHUNK))
            .zip(terminated.par_chunks_mut(CHUNK))
            .zip(truncated.par_chunks_mut(CHUNK))
            .zip(actions.par_chunks(CHUNK))
            .with_min_len(min_chunks)
            .for_each(|((((((slots, obs), fobs), rew), term), trunc), acts)| {
                for (slot, &a) in slots.iter().zip(acts) {
                    if let Some(t) = slot.episode.target(world, a.into() as usize) {
                        world.scenes[slot.episode.field as usize].prefetch(t);
                    }
                }
                for (j, (slot, &a)) in slots.iter_mut().zip(acts).enumerate() {
                    let o = &mut obs[j * od..(j + 1) * od];
                    let fo = &mut fobs[j * od..(j + 1) * od];
                    step_one(
                        world,
                        rules,
                        curriculum,
                        evaluation,
                        next_step,
                        slot,
                        a.into() as usize,
                        o,
                        fo,
                        &mut rew[j],
                        &mut term[j],
                        &mut trunc[j],
                    );
                }
            });
        // Shaping and curriculum statistics are shared across envs; applying
        // them in index order after the parallel phase keeps runs deterministic.
        let mut n_done = 0;
        for i in 0..n {
            if !(terminated[i] || truncated[i]) {
                continue;
            }
            n_done += 1;
            let info = &mut self.slots[i].cold.last_info;
            self.counts[info.cause as usize] += 1;
            if let Some(bonus) = self.progress.episode_ended(&self.rules, &self.world.pools, info) {
                reward[i] += bonus as f32;
                info.episode_return += bonus;
            }
        }
        Ok(n_done)
    }

    /// Writes the legal-action mask of every env's current cell into `out`
    /// (`[N, 27]`, 1 = legal; [`World::action_mask`]). After an auto-reset
    /// that is the new episode's origin; a finished evaluation env keeps
    /// the cell it ended in.
    ///
    /// # Errors
    /// `out` of the wrong length.
    pub fn action_masks_into(&self, out: &mut [u8]) -> Result<(), FlightError> {
        check_len("action masks", out.len(), self.slots.len() * N_ACTIONS)?;
        let world = &*self.world;
        self.slots.par_iter().zip(out.par_chunks_mut(N_ACTIONS)).with_min_len(256).for_each(|(slot, o)| {
            write_mask_bytes(
                world.action_mask(slot.episode.field as usize, slot.episode.cell.map(|c| c as usize)),
                o,
            );
        });
        Ok(())
    }

    /// Last observations of the envs that ended in the latest step (rows of
    /// other envs are stale).
    pub fn final_obs(&self) -> &[f32] {
        &self.final_obs
    }

    /// Info of env `i`'s most recently finished episode.
    pub fn last_info(&self, i: usize) -> &EpisodeInfo {
        &self.slots[i].cold.last_info
    }

    /// Evaluation mode: whether env `i`'s episode has ended.
    pub fn is_finished(&self, i: usize) -> bool {
        self.slots[i].finished
    }

    pub fn all_finished(&self) -> bool {
        self.slots.iter().all(|s| s.finished)
    }

    /// Evaluation mode: the path of env `i` (None in training mode).
    pub fn path(&self, i: usize) -> Option<&PathRecord> {
        self.slots[i].cold.path.as_ref()
    }

    /// Episodes ended per cause since construction.
    pub fn cause_counts(&self) -> &CauseCounts {
        &self.counts
    }

    /// The curriculum and shaping table carried across episodes.
    pub fn progress(&self) -> &Progress {
        &self.progress
    }

    pub fn set_stage(&mut self, stage: usize) {
        self.progress.set_stage(stage, &self.world.pools);
    }
}

#[allow(clippy::too_many_arguments)]
#[inline]
fn step_one(
    world: &World,
    rules: &Rules,
    curriculum: &Curriculum,
    evaluation: bool,
    next_step: bool,
    slot: &mut Slot,
    a: usize,
    o: &mut [f32],
    fo: &mut [f32],
    r: &mut f32,
    te: &mut bool,
    tr: &mut bool,
) {
    if slot.finished {
        *r = 0.0;
        *te = false;
        *tr = false;
        return;
    }
    if slot.pending_reset {
        slot.pending_reset = false;
        redraw(world, curriculum, slot);
        slot.episode.write_obs(world, rules, o);
        *r = 0.0;
        *te = false;
        *tr = false;
        return;
    }
    let res = slot.episode.step(world, rules, a, &mut slot.cold.rng);
    if evaluation {
        if let (Some(path), Some(c)) = (slot.cold.path.as_mut(), res.cost.as_ref()) {
            path.push(slot.episode.cell.map(|x| x as usize), c.energy_j, c.time_s);
        }
    }
    *r = res.reward as f32;
    *te = res.cause.is_terminal();
    *tr = res.cause.is_truncation();
    slot.episode.write_obs(world, rules, o);
    if res.cause != Termination::Running {
        slot.cold.last_info = slot.episode.info(res.cause);
        fo.copy_from_slice(o);
        if evaluation {
            slot.finished = true;
        } else if next_step {
            slot.pending_reset = true;
        } else {
            redraw(world, curriculum, slot);
            slot.episode.write_obs(world, rules, o);
        }
    }
}

fn redraw(world: &World, curriculum: &Curriculum, slot: &mut Slot) {
    let field = slot.cold.rng.random_range(0..world.scenes.len()) as u32;
    let draw = curriculum.draw(&world.pools, &mut slot.cold.rng).unwrap_or(slot.episode.draw);
    slot.episode = Episode::start(world, field, draw);
}

fn check_len(what: &'static str, found: usize, expected: usize) -> Result<(), FlightError> {
    if found == expected {
        Ok(())
    } else {
        Err(FlightError::BufferLength { what, found, expected })
    }
}

#[cfg(test)]
mod autoreset_tests {
    use super::*;
    use crate::flight::synthetic::{synthetic_world, SyntheticSpec};
    use crate::flight::EnergyConfig;

    /// Next-step mode: the ending step returns the last observation itself,
    /// the following step ignores its action and returns a fresh start; the
    /// episodes and their order match same-step mode for the same seed.
    #[test]
    fn next_step_resets_one_step_later_with_the_same_episodes() {
        let world = synthetic_world(&SyntheticSpec::default(), &EnergyConfig::default());
        let cfg = EnvConfig::default();
        let n = 16;
        let mut same = BatchEnv::new(world.clone(), &cfg, n, 5).unwrap();
        let mut next = BatchEnv::new(world, &cfg, n, 5).unwrap();
        next.set_autoreset(Autoreset::NextStep);
        let (mut bs, mut bn) = (StepBuffers::new(n), StepBuffers::new(n));
        let mut pending = vec![false; n];
        let mut ended = 0;
        for t in 0..200usize {
            let acts: Vec<u8> = (0..n).map(|i| ((t * 7 + i * 3) % 27) as u8).collect();
            // Next-step envs that must reset get a step of their own first.
            if pending.iter().any(|&p| p) {
                let before = bn.obs.clone();
                next.step(&acts, &mut bn).unwrap();
                for (i, &was_pending) in pending.iter().enumerate() {
                    let row = i * OBS_DIM..(i + 1) * OBS_DIM;
                    if was_pending {
                        assert_eq!(bn.obs[row.clone()], bs.obs[row], "env {i} restarts where same-step did");
                        assert!(bn.reward[i] == 0.0 && !bn.terminated[i] && !bn.truncated[i]);
                    } else {
                        assert_ne!(bn.obs[row.clone()], before[row], "env {i} moved");
                    }
                }
                // Keep the two batches in lockstep: re-step the others in same-step mode.
                break;
            }
            same.step(&acts, &mut bs).unwrap();
            next.step(&acts, &mut bn).unwrap();
            for (i, pend) in pending.iter_mut().enumerate() {
                let row = i * OBS_DIM..(i + 1) * OBS_DIM;
                assert_eq!(bs.reward[i], bn.reward[i]);
                assert_eq!((bs.terminated[i], bs.truncated[i]), (bn.terminated[i], bn.truncated[i]));
                if bs.terminated[i] || bs.truncated[i] {
                    assert_eq!(bn.obs[row.clone()], same.final_obs()[row], "env {i}: the last observation");
                    *pend = true;
                    ended += 1;
                } else {
                    assert_eq!(bn.obs[row.clone()], bs.obs[row]);
                }
            }
        }
        assert!(ended > 0, "some episode ended");
    }
}
