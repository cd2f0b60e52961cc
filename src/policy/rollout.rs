//! Rolling ONNX policies out over (policy × field × OD) cases as ONE batch of
//! the flight stage's evaluation env, one ort call per policy per step.

use std::sync::Arc;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::flight::{
    BatchEnv, EnvConfig, EvalEpisode, PathRecord, Termination, World, N_ACTIONS, STAY_ACTION,
};

use super::error::PolicyError;
use super::onnx_policy::{choose, ActionMode, Inference, OnnxPolicy};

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
    /// Moves that needed more airspeed than V_max (the env's own count).
    pub capped_moves: u32,
    /// The action of the step that ended the episode (for a failure: the
    /// move that crashed or left the grid).
    pub last_action: usize,
    /// The observation before that action, in the rollout's layout (the
    /// newest any of its policies takes; a layout-1 policy saw its first 22).
    pub last_obs: Vec<f32>,
    /// Whether the action mask was applied (asked for and the policy has
    /// logits; an SB3 action output cannot be masked).
    pub masked: bool,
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
    /// Invalid-action masking from the scene (moves into solid or out of
    /// the grid get logit −∞), for every policy with logits.
    pub mask: bool,
}

impl Default for RolloutConfig {
    fn default() -> Self {
        Self { mode: ActionMode::Greedy, seed: 0, mask: false }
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
    // One env for every policy, writing the newest layout any of them takes:
    // older layouts are its prefixes, so each policy gets its own width of
    // every row.
    let mut config = config.clone();
    config.obs_version = policies.iter().map(OnnxPolicy::obs_version).max().unwrap_or(config.obs_version);
    let mut env = BatchEnv::evaluation(world, &config, &episodes)?;
    let od = env.obs_dim();
    let widths: Vec<usize> = policies.iter().map(OnnxPolicy::obs_width).collect();
    let n = cases.len();
    let mut obs = vec![0.0f32; n * od];
    env.reset(Some(options.seed), &mut obs)?;
    let mut reward = vec![0.0f32; n];
    let mut terminated = vec![false; n];
    let mut truncated = vec![false; n];
    let mut actions = vec![STAY_ACTION as i64; n];
    let mut rng = ChaCha8Rng::seed_from_u64(options.seed);
    // Rows of each policy, so that each policy sees one contiguous batch.
    let rows_of: Vec<Vec<usize>> =
        (0..policies.len()).map(|p| (0..n).filter(|&i| cases[i].policy == p).collect()).collect();
    let n_pol = policies.len();
    let mut batches: Vec<Vec<f32>> = vec![Vec::new(); n_pol];
    let mut actives: Vec<Vec<usize>> = vec![Vec::new(); n_pol];
    let mut all_masks = vec![0u8; if options.mask { n * N_ACTIONS } else { 0 }];
    let mut batch_masks: Vec<Vec<u8>> = vec![Vec::new(); n_pol];
    let masked: Vec<bool> = policies.iter().map(|p| options.mask && p.maskable()).collect();
    let mut last_obs = vec![0.0f32; n * od];
    let mut step = 0u32;
    while !env.all_finished() {
        if options.mask {
            env.action_masks_into(&mut all_masks)?;
        }
        for (p, rows) in rows_of.iter().enumerate() {
            let (active, batch, bm) = (&mut actives[p], &mut batches[p], &mut batch_masks[p]);
            active.clear();
            active.extend(rows.iter().copied().filter(|&i| !env.is_finished(i)));
            batch.clear();
            bm.clear();
            for &i in active.iter() {
                batch.extend_from_slice(&obs[i * od..i * od + widths[p]]);
                if masked[p] {
                    bm.extend_from_slice(&all_masks[i * N_ACTIONS..(i + 1) * N_ACTIONS]);
                }
            }
        }
        // The policies' ort calls at once (independent sessions of one
        // intra-op thread each: inference is most of a rollout's time), then
        // the actions chosen in policy order, so a sampler draws exactly as
        // when the calls ran one after the other.
        let inferred: Vec<Option<Result<Inference, PolicyError>>> = policies
            .par_iter_mut()
            .zip(batches.par_iter())
            .zip(actives.par_iter())
            .map(|((policy, batch), active)| (!active.is_empty()).then(|| policy.infer(batch)))
            .collect();
        for (p, inf) in inferred.into_iter().enumerate() {
            let Some(inf) = inf else { continue };
            let mask = masked[p].then_some(batch_masks[p].as_slice());
            let (chosen, _) = choose(inf?, mask, options.mode, &mut rng)?;
            for (&i, a) in actives[p].iter().zip(chosen) {
                actions[i] = a as i64;
            }
        }
        let n_active = (0..n).filter(|&i| !env.is_finished(i)).count();
        for i in (0..n).filter(|&i| !env.is_finished(i)) {
            last_obs[i * od..(i + 1) * od].copy_from_slice(&obs[i * od..(i + 1) * od]);
        }
        // A finished env ignores its action, so `actions[i]` keeps the one
        // that ended episode i.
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
                capped_moves: info.capped_moves,
                last_action: actions[i] as usize,
                last_obs: last_obs[i * od..(i + 1) * od].to_vec(),
                masked: masked[cases[i].policy],
            }
        })
        .collect())
}
