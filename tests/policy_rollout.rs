//! ONNX rollouts through the evaluation BatchEnv: one batch equals the same
//! policy flown case by case in the single env, runs are deterministic, and
//! the reported totals are the path's own sums.

use std::path::PathBuf;

use rand::SeedableRng;
use teevtol::flight::synthetic::{synthetic_world, SyntheticSpec};
use teevtol::flight::{EnergyConfig, EnvConfig, EvalEpisode, FlightEnv, Termination};
use teevtol::policy::{rollout, ActionMode, Case, OnnxPolicy, RolloutConfig};

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/policy_fixtures").join(name)
}

fn setup() -> (std::sync::Arc<teevtol::flight::World>, Vec<Case>) {
    let spec = SyntheticSpec { n_fields: 2, n_pairs: 4, ..Default::default() };
    let world = synthetic_world(&spec, &EnergyConfig::default());
    let mut cases = Vec::new();
    for policy in 0..2 {
        for field in 0..2 {
            for stage in &world.pools.stages {
                for pair in stage.iter().take(2) {
                    cases.push(Case { policy, episode: EvalEpisode { field, pair: *pair } });
                }
            }
        }
    }
    (world, cases)
}

#[test]
fn batched_rollout_equals_single_env_rollout() {
    let (world, cases) = setup();
    let config = EnvConfig::default();
    let mut policies = vec![
        OnnxPolicy::load(&fixture("good.onnx")).unwrap(),
        OnnxPolicy::load(&fixture("logits_only.onnx")).unwrap(),
    ];
    let out =
        rollout(world.clone(), &config, &mut policies, &cases, RolloutConfig::default(), |_, _| {}).unwrap();
    assert_eq!(out.len(), cases.len());
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
    for o in &out {
        assert_ne!(o.cause, Termination::Running);
        let mut env = FlightEnv::new(world.clone(), &config, 0);
        let mut obs = env.reset_to(o.case.episode.field, o.case.episode.pair).unwrap();
        loop {
            let a = policies[o.case.policy].act(&obs, ActionMode::Greedy, &mut rng).unwrap()[0];
            let t = env.step(a as i64).unwrap();
            obs = t.obs;
            if let Some(info) = t.info {
                assert_eq!(info.cause, o.cause, "case {:?}", o.case);
                assert_eq!(info.energy_j, o.energy_j);
                assert_eq!(info.time_s, o.time_s);
                break;
            }
        }
        // The single env's path ends with the failing/arriving move's cell.
        let single = env.path();
        assert_eq!(single.cells, o.path.cells, "case {:?}", o.case);
        assert_eq!(o.path.total_energy_j(), o.energy_j);
    }
}

#[test]
fn rollout_is_deterministic() {
    let (world, cases) = setup();
    let config = EnvConfig::default();
    let run = || {
        let mut p = vec![
            OnnxPolicy::load(&fixture("good.onnx")).unwrap(),
            OnnxPolicy::load(&fixture("good.onnx")).unwrap(),
        ];
        let opts = RolloutConfig { mode: ActionMode::Sample, seed: 5, mask: false };
        rollout(world.clone(), &config, &mut p, &cases, opts, |_, _| {}).unwrap()
    };
    assert_eq!(run(), run());
}

#[test]
fn a_case_naming_a_missing_policy_is_refused() {
    let (world, mut cases) = setup();
    cases[0].policy = 7;
    let mut p = vec![OnnxPolicy::load(&fixture("good.onnx")).unwrap()];
    let err = rollout(world, &EnvConfig::default(), &mut p, &cases, RolloutConfig::default(), |_, _| {})
        .unwrap_err();
    assert!(err.to_string().contains("policy 7"), "{err}");
}
