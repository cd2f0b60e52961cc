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
                    cases.push(Case {
                        policy,
                        episode: EvalEpisode { field, origin: pair.origin, dest: pair.dest },
                    });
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
        let e = o.case.episode;
        let mut obs = env.reset_to(e.field, e.origin, e.dest).unwrap();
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

#[test]
fn masked_rollout_takes_the_best_legal_action_and_never_an_illegal_one() {
    use teevtol::flight::{legal_action_mask, N_ACTIONS};
    use teevtol::policy::argmax;
    let (world, cases) = setup();
    let config = EnvConfig::default();
    let mut policies = vec![
        OnnxPolicy::load(&fixture("good.onnx")).unwrap(),
        OnnxPolicy::load(&fixture("logits_only.onnx")).unwrap(),
    ];
    let opts = RolloutConfig { mask: true, ..Default::default() };
    let out = rollout(world.clone(), &config, &mut policies, &cases, opts, |_, _| {}).unwrap();
    let unmasked =
        rollout(world.clone(), &config, &mut policies, &cases, RolloutConfig::default(), |_, _| {}).unwrap();
    let crashes = |o: &[teevtol::policy::Outcome]| {
        o.iter().filter(|o| matches!(o.cause, Termination::Collision | Termination::OutOfBounds)).count()
    };
    assert_eq!(crashes(&out), 0, "a masked rollout moved into solid or out of the grid");
    // The fixtures do crash unmasked, so the assertion above has something to catch.
    assert!(crashes(&unmasked) > 0);
    for o in &out {
        assert!(o.masked);
        // Replay with the mask computed here, from the scene, cell by cell.
        let mut env = FlightEnv::new(world.clone(), &config, 0);
        let e = o.case.episode;
        let mut obs = env.reset_to(e.field, e.origin, e.dest).unwrap();
        let scene = &world.scenes[o.case.episode.field];
        let mut cell = o.case.episode.origin;
        loop {
            let logits = policies[o.case.policy].infer(&obs).unwrap().logits.unwrap();
            let bits = legal_action_mask(scene, cell);
            let legal: Vec<usize> = (0..N_ACTIONS).filter(|a| bits >> a & 1 == 1).collect();
            let best = legal
                .iter()
                .copied()
                .max_by(|&a, &b| logits[a].total_cmp(&logits[b]).then(b.cmp(&a)))
                .unwrap();
            let masked_row: Vec<f32> = (0..N_ACTIONS)
                .map(|a| if bits >> a & 1 == 1 { logits[a] } else { f32::NEG_INFINITY })
                .collect();
            assert_eq!(argmax(&masked_row), best);
            let t = env.step(best as i64).unwrap();
            obs = t.obs;
            let d = teevtol::flight::ACTION_OFFSETS[best];
            cell = [0, 1, 2].map(|a| (cell[a] as i64 + d[a] as i64) as usize);
            if let Some(info) = t.info {
                assert_eq!(info.cause, o.cause, "case {:?}", o.case);
                assert_eq!(info.energy_j, o.energy_j);
                assert_eq!(o.last_action, best);
                break;
            }
        }
    }
}

#[test]
fn sb3_action_output_cannot_be_masked_and_says_so() {
    let (world, cases) = setup();
    let mut policies = vec![OnnxPolicy::load(&fixture("sb3_actions.onnx")).unwrap()];
    let cases: Vec<Case> = cases.into_iter().filter(|c| c.policy == 0).collect();
    let opts = RolloutConfig { mask: true, ..Default::default() };
    let out = rollout(world, &EnvConfig::default(), &mut policies, &cases, opts, |_, _| {}).unwrap();
    assert!(!policies[0].maskable());
    assert!(out.iter().all(|o| !o.masked));
}

#[test]
fn parallel_inference_samples_exactly_as_the_policies_called_in_turn() {
    // The rollout runs the policies' ort calls at once; sampling must still
    // draw from the one seeded sampler in policy order. Reference: the same
    // batch env stepped with each policy's act() called one after the other.
    use teevtol::flight::{BatchEnv, OBS_DIM, STAY_ACTION};
    let (world, cases) = setup();
    let config = EnvConfig::default();
    let load = || {
        vec![
            OnnxPolicy::load(&fixture("good.onnx")).unwrap(),
            OnnxPolicy::load(&fixture("logits_only.onnx")).unwrap(),
        ]
    };
    let opts = RolloutConfig { mode: ActionMode::Sample, seed: 9, mask: false };
    let out = rollout(world.clone(), &config, &mut load(), &cases, opts, |_, _| {}).unwrap();

    let mut policies = load();
    let episodes: Vec<EvalEpisode> = cases.iter().map(|c| c.episode).collect();
    let mut env = BatchEnv::evaluation(world, &config, &episodes).unwrap();
    let n = cases.len();
    let mut obs = vec![0.0f32; n * OBS_DIM];
    env.reset(Some(9), &mut obs).unwrap();
    let (mut r, mut te, mut tr) = (vec![0.0f32; n], vec![false; n], vec![false; n]);
    let mut actions = vec![STAY_ACTION as i64; n];
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
    while !env.all_finished() {
        for (p, policy) in policies.iter_mut().enumerate() {
            let rows: Vec<usize> = (0..n).filter(|&i| cases[i].policy == p && !env.is_finished(i)).collect();
            if rows.is_empty() {
                continue;
            }
            let batch: Vec<f32> =
                rows.iter().flat_map(|&i| obs[i * OBS_DIM..(i + 1) * OBS_DIM].to_vec()).collect();
            for (&i, a) in rows.iter().zip(policy.act(&batch, ActionMode::Sample, &mut rng).unwrap()) {
                actions[i] = a as i64;
            }
        }
        env.step_into(&actions, &mut obs, &mut r, &mut te, &mut tr).unwrap();
    }
    for (i, o) in out.iter().enumerate() {
        let info = env.last_info(i);
        assert_eq!(
            (o.cause, o.energy_j, o.time_s, o.steps),
            (info.cause, info.energy_j, info.time_s, info.steps)
        );
        assert_eq!(Some(&o.path), env.path(i), "case {i}");
    }
}

/// One rollout may fly layouts 1 and 2 side by side: the env writes layout 2
/// and the layout-1 policy gets each row's first 22 entries, so it flies
/// exactly as it does alone; the layout-2 policy flies as in a single env of
/// that layout.
#[test]
fn layout_one_and_two_policies_share_a_rollout() {
    let (world, cases) = setup();
    let config = EnvConfig::default();
    let load = |n: &str| OnnxPolicy::load(&fixture(n)).unwrap();
    let alone = rollout(
        world.clone(),
        &config,
        &mut [load("good.onnx"), load("good.onnx")],
        &cases,
        RolloutConfig::default(),
        |_, _| {},
    )
    .unwrap();
    let mut mixed_policies = [load("good.onnx"), load("good_v2.onnx")];
    let mixed =
        rollout(world.clone(), &config, &mut mixed_policies, &cases, RolloutConfig::default(), |_, _| {})
            .unwrap();
    for (a, m) in alone.iter().zip(&mixed).filter(|(a, _)| a.case.policy == 0) {
        assert_eq!((a.cause, a.energy_j, a.time_s), (m.cause, m.energy_j, m.time_s));
        assert_eq!(a.path.cells, m.path.cells);
        assert_eq!((a.last_obs.len(), m.last_obs.len()), (22, 79));
        assert_eq!(a.last_obs[..], m.last_obs[..22]);
    }
    let cfg2 = EnvConfig { obs_version: 2, ..EnvConfig::default() };
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(0);
    for o in mixed.iter().filter(|o| o.case.policy == 1) {
        let mut env = FlightEnv::new(world.clone(), &cfg2, 0);
        let e = o.case.episode;
        let mut obs = env.reset_to(e.field, e.origin, e.dest).unwrap();
        loop {
            let a = mixed_policies[1].act(&obs, ActionMode::Greedy, &mut rng).unwrap()[0];
            let t = env.step(a as i64).unwrap();
            obs = t.obs;
            if let Some(info) = t.info {
                assert_eq!((info.cause, info.energy_j), (o.cause, o.energy_j), "case {:?}", o.case);
                break;
            }
        }
        assert_eq!(env.path().cells, o.path.cells);
    }
}
