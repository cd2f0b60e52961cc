//! Batched ort inference of a policy at 1, 64 and 1024 observations.
//!
//! Prints one JSON line per batch size (`{"impl":"rust-ort","batch":…,
//! "us_per_call":…,"obs_per_s":…}`); `pipeline/bench/ort_bench.py` runs this
//! and Python onnxruntime on the same model and prints both side by side
//! (`make bench-ort`).
//!
//!     cargo bench --bench ort_infer -- MODEL.onnx [BATCH ...]
//!
//! With `--eval --od OD.json --winds W.h5... --policies P.onnx...` it times
//! instead a whole evaluation: `teevtol eval`'s rollout (`policy::rollout`,
//! greedy) of every policy × field × pool pair, then the bare ort inference
//! of exactly the observation batches that rollout fed the policies, and
//! prints one JSON line; `pipeline/bench/eval_bench.py` flies the same
//! flights through the Gymnasium vector env + onnxruntime and prints all
//! three side by side (`make bench-eval`).

use std::path::PathBuf;
use std::time::Instant;

use teevtol::flight::{load_world, BatchEnv, EnergyConfig, EnvConfig, EvalEpisode, OBS_DIM, STAY_ACTION};
use teevtol::policy::{rollout, ActionMode, Case, OnnxPolicy, RolloutConfig, OBS_WIDTH};

/// Values following `flag` up to the next `--flag`.
mod common;
use common::cpu_s;

fn values_of(args: &[String], flag: &str) -> Vec<String> {
    args.iter().skip_while(|a| *a != flag).skip(1).take_while(|a| !a.starts_with("--")).cloned().collect()
}

/// `--eval`: rollout vs bare inference on the same observations.
fn eval_throughput(args: &[String]) {
    let od = PathBuf::from(values_of(args, "--od").first().expect("--od OD.json"));
    let winds: Vec<PathBuf> = values_of(args, "--winds").into_iter().map(PathBuf::from).collect();
    let paths: Vec<PathBuf> = values_of(args, "--policies").into_iter().map(PathBuf::from).collect();
    let aw = load_world(&winds, &od, &EnergyConfig::default()).expect("assets load");
    let world = aw.world.clone();
    let load =
        || -> Vec<OnnxPolicy> { paths.iter().map(|p| OnnxPolicy::load(p).expect("policy loads")).collect() };
    let mut policies = load();
    // Policy-major, then field, then the pools' pairs in near, mid, far order
    // (the Python side builds the same list).
    let pairs: Vec<_> = world.pools.stages.iter().flatten().cloned().collect();
    let mut cases = Vec::new();
    for p in 0..policies.len() {
        for field in 0..world.scenes.len() {
            for pair in &pairs {
                cases.push(Case {
                    policy: p,
                    episode: EvalEpisode { field, origin: pair.origin, dest: pair.dest },
                });
            }
        }
    }
    let cfg = EnvConfig::default();
    // `teevtol eval --greedy`'s options: greedy, seed 0 (and whatever else defaults to).
    let options = RolloutConfig::default();
    assert_eq!(options.mode, ActionMode::Greedy);
    // Warm-up (ort's first calls allocate), then the timed rollout.
    rollout(world.clone(), &cfg, &mut policies, &cases[..cases.len().min(64)], options, |_, _| {})
        .expect("warm-up rollout");
    let (t0, c0) = (Instant::now(), cpu_s());
    let outcomes = rollout(world.clone(), &cfg, &mut policies, &cases, options, |_, _| {}).expect("rollout");
    let (rollout_s, rollout_cpu_s) = (t0.elapsed().as_secs_f64(), cpu_s() - c0);
    let successes = outcomes.iter().filter(|o| o.success()).count();
    let steps: u64 = outcomes.iter().map(|o| o.steps as u64).sum();

    // The same observation batches, recorded by stepping the same env with
    // the same greedy actions (the rollout's loop, keeping the batches).
    let episodes: Vec<EvalEpisode> = cases.iter().map(|c| c.episode).collect();
    let mut env = BatchEnv::evaluation(world.clone(), &cfg, &episodes).expect("env");
    let n = cases.len();
    let mut obs = vec![0.0f32; n * OBS_DIM];
    env.reset(Some(0), &mut obs).expect("reset");
    let (mut reward, mut term, mut trunc) = (vec![0.0f32; n], vec![false; n], vec![false; n]);
    let mut actions = vec![STAY_ACTION as i64; n];
    let rows_of: Vec<Vec<usize>> =
        (0..policies.len()).map(|p| (0..n).filter(|&i| cases[i].policy == p).collect()).collect();
    let mut recorded: Vec<(usize, Vec<f32>)> = Vec::new();
    let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(0);
    while !env.all_finished() {
        for (p, rows) in rows_of.iter().enumerate() {
            let active: Vec<usize> = rows.iter().copied().filter(|&i| !env.is_finished(i)).collect();
            if active.is_empty() {
                continue;
            }
            let batch: Vec<f32> =
                active.iter().flat_map(|&i| obs[i * OBS_DIM..(i + 1) * OBS_DIM].to_vec()).collect();
            let chosen = policies[p].act(&batch, ActionMode::Greedy, &mut rng).expect("inference");
            for (&i, a) in active.iter().zip(chosen) {
                actions[i] = a as i64;
            }
            recorded.push((p, batch));
        }
        env.step_into(&actions, &mut obs, &mut reward, &mut term, &mut trunc).expect("step");
    }
    let (t0, c0) = (Instant::now(), cpu_s());
    for (p, batch) in &recorded {
        policies[*p].infer(batch).expect("inference");
    }
    let (bare_s, bare_cpu_s) = (t0.elapsed().as_secs_f64(), cpu_s() - c0);
    let obs_rows: usize = recorded.iter().map(|(_, b)| b.len() / OBS_WIDTH).sum();
    println!(
        "{{\"impl\":\"rust-rollout\",\"flights\":{},\"fields\":{},\"pairs\":{},\"policies\":{},\"rollout_s\":{rollout_s:.4},\"rollout_cpu_s\":{rollout_cpu_s:.4},\"bare_inference_s\":{bare_s:.4},\"bare_inference_cpu_s\":{bare_cpu_s:.4},\"ort_calls\":{},\"obs_rows\":{obs_rows},\"env_steps\":{steps},\"successes\":{successes}}}",
        n,
        world.scenes.len(),
        pairs.len(),
        policies.len(),
        recorded.len(),
    );
}

fn main() {
    let all: Vec<String> = std::env::args().skip(1).collect();
    if all.iter().any(|a| a == "--eval") {
        eval_throughput(&all);
        return;
    }
    let args: Vec<String> = std::env::args().skip(1).filter(|a| !a.starts_with("--")).collect();
    let Some(model) = args.first() else {
        eprintln!("usage: ort_infer MODEL.onnx [BATCH ...]");
        std::process::exit(2);
    };
    let batches: Vec<usize> = if args.len() > 1 {
        args[1..].iter().filter_map(|s| s.parse().ok()).collect()
    } else {
        vec![1, 64, 1024]
    };
    let mut policy = match OnnxPolicy::load(model.as_ref()) {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(1);
        }
    };
    for &n in &batches {
        // Deterministic, varied observations (a fixed LCG), same as the
        // Python side's seeded normal draws in spirit: values of order 1–100.
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let obs: Vec<f32> = (0..n * OBS_WIDTH)
            .map(|_| {
                state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
                ((state >> 40) as f32 / (1u64 << 24) as f32) * 50.0
            })
            .collect();
        for _ in 0..20 {
            policy.infer(&obs).expect("inference");
        }
        // Enough calls for ~0.5 s per batch size.
        let t0 = Instant::now();
        let mut calls = 0u64;
        while t0.elapsed().as_secs_f64() < 0.5 {
            policy.infer(&obs).expect("inference");
            calls += 1;
        }
        let secs = t0.elapsed().as_secs_f64();
        let us = secs / calls as f64 * 1e6;
        println!(
            "{{\"impl\":\"rust-ort\",\"batch\":{n},\"calls\":{calls},\"us_per_call\":{us:.3},\"obs_per_s\":{:.1}}}",
            n as f64 * calls as f64 / secs
        );
    }
}
