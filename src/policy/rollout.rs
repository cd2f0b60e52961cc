//! Rolling ONNX policies out over (policy × field × OD) cases as ONE batch of
//! the flight stage's evaluation env, one ort call per policy per step.

use std::sync::Arc;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::flight::{BatchEnv, EnvConfig, EvalEpisode, PathRecord, Termination, World, OBS_DIM, STAY_ACTION};

use super::error::PolicyError;
use super::onnx_policy::{ActionMode, OnnxPolicy};

/// One evaluation episode flown by one policy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Case {
    /// Index into the policy list given to [`rollout`].
    pub policy: usize,
    pub episode: EvalEpisode,
}

/// How a case ended.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    pub case: Case,
    pub cause: Termination,
    pub energy_j: f64,
    pub time_s: f64,
    pub path: PathRecord,
    pub steps: u32,
}

impl Outcome {
    pub fn success(&self) -> bool {
        self.cause == Termination::Success
    }
}

/// Options of a rollout.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RolloutConfig {
    pub mode: ActionMode,
    /// Seeds the env (gusts, if on) and the action sampler.
    pub seed: u64,
}

impl Default for RolloutConfig {
    fn default() -> Self {
        Self { mode: ActionMode::Greedy, seed: 0 }
    }
}

/// Rolls every case out until all have ended (the env's step limit bounds
/// this). `on_step(step, n_active)` is called once per step (progress bars).
///
/// # Errors
/// The env refuses a case ([`PolicyError::Flight`]) or a policy fails.
pub fn rollout(
    world: Arc<World>,
    config: &EnvConfig,
    policies: &mut [OnnxPolicy],
    cases: &[Case],
    options: RolloutConfig,
    mut on_step: impl FnMut(u32, usize),
) -> Result<Vec<Outcome>, PolicyError> {
    if let Some(c) = cases.iter().find(|c| c.policy >= policies.len()) {
        return Err(PolicyError::Case(format!(
            "case names policy {} but only {} were given",
            c.policy,
            policies.len()
        )));
    }
    let episodes: Vec<EvalEpisode> = cases.iter().map(|c| c.episode).collect();
    let mut env = BatchEnv::evaluation(world, config, &episodes)?;
    let n = cases.len();
    let mut obs = vec![0.0f32; n * OBS_DIM];
    env.reset(Some(options.seed), &mut obs)?;
    let mut reward = vec![0.0f32; n];
    let mut terminated = vec![false; n];
    let mut truncated = vec![false; n];
    let mut actions = vec![STAY_ACTION as i64; n];
    let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
    // Rows of each policy, so that each policy sees one contiguous batch.
    let rows_of: Vec<Vec<usize>> =
        (0..policies.len()).map(|p| (0..n).filter(|&i| cases[i].policy == p).collect()).collect();
    let mut batch: Vec<f32> = Vec::with_capacity(n * OBS_DIM);
    let mut step = 0u32;
    while !env.all_finished() {
        for (p, rows) in rows_of.iter().enumerate() {
            let active: Vec<usize> = rows.iter().copied().filter(|&i| !env.is_finished(i)).collect();
            if active.is_empty() {
                continue;
            }
            batch.clear();
            for &i in &active {
                batch.extend_from_slice(&obs[i * OBS_DIM..(i + 1) * OBS_DIM]);
            }
            let chosen = policies[p].act(&batch, options.mode, &mut rng)?;
            for (&i, a) in active.iter().zip(chosen) {
                actions[i] = a as i64;
            }
        }
        let n_active = (0..n).filter(|&i| !env.is_finished(i)).count();
        env.step_into(&actions, &mut obs, &mut reward, &mut terminated, &mut truncated)?;
        step += 1;
        on_step(step, n_active);
    }
    Ok((0..n)
        .map(|i| {
            let info = env.last_info(i);
            Outcome {
                case: cases[i],
                cause: info.cause,
                energy_j: info.energy_j,
                time_s: info.time_s,
                path: env.path(i).cloned().unwrap_or_default(),
                steps: info.steps,
            }
        })
        .collect())
}
