//! `make bench-env`: env steps per second, single (`FlightEnv`) and batched
//! (`BatchEnv`, 1 and 2 threads, several batch sizes) on a seeded synthetic
//! city of the shipped grid's size. The reference figures (Gymnasium's
//! SyncVectorEnv over the single env, and the vector env through Python) are
//! printed by pipeline/bench/bench_env.py in the same make target. Last, the
//! batch in observation layouts 2-4 (each move's energy: 27 move costs per
//! step; layout 3 also 216 look-ahead costs, layout 4 another 1280 for the
//! profile) against layout 1 at the same size and threads.

use std::time::Instant;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use teevtol::flight::synthetic::{synthetic_world, SyntheticSpec};
use teevtol::flight::{BatchEnv, EnergyConfig, EnvConfig, FlightEnv, StepBuffers};

mod common;
use common::cpu_s;

fn main() {
    // The shipped Helsinki grid is 106 × 170 × 10 cells at 10 m.
    let spec = SyntheticSpec {
        shape: [106, 170, 10],
        wind_m_s: [8.0, 2.0],
        n_fields: 4,
        n_pairs: 64,
        ..Default::default()
    };
    let world = synthetic_world(&spec, &EnergyConfig::default());
    let cfg = EnvConfig::default();
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    // Actions biased towards "forward" moves so episodes last tens of steps,
    // like a partly trained policy, instead of colliding at once.
    let mut actions = |n: usize| -> Vec<u8> {
        (0..n).map(|_| if rng.random_bool(0.7) { 22 } else { rng.random_range(0..27) }).collect()
    };

    let steps = 5_000_000;
    let acts = actions(steps);
    let mut env = FlightEnv::new(world.clone(), &cfg, 1);
    let (mut episodes, t0, c0) = (0u64, Instant::now(), cpu_s());
    for &a in &acts {
        let t = env.step(a as i64).expect("valid action");
        if t.terminated || t.truncated {
            env.reset(None);
            episodes += 1;
        }
    }
    let (dt, dc) = (t0.elapsed().as_secs_f64(), cpu_s() - c0);
    println!(
        "env single   FlightEnv                      {:>7.2} M steps/s wall, {:>7.2} M steps per CPU-s  ({:.1} steps/episode)",
        steps as f64 / dt / 1e6,
        steps as f64 / dc.max(1e-9) / 1e6,
        steps as f64 / episodes.max(1) as f64
    );

    // Steps per measurement: 40 M for layout 1; the look-ahead layouts are far slower per step,
    // so they are timed over fewer (the rate, not the count, is what is compared).
    let batched = |cfg: &EnvConfig, n: usize, threads: usize, table: &[Vec<u8>]| -> (f64, f64, f64) {
        let steps = match cfg.obs_version {
            1 => 40_000_000,
            2 => 4_000_000,
            3 => 1_000_000,
            _ => 200_000,
        };
        let rounds = (steps / n).max(50);
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().expect("thread pool");
        pool.install(|| {
            let mut env = BatchEnv::new(world.clone(), cfg, n, 7).expect("batch env");
            let mut buf = StepBuffers::for_env(&env);
            for r in 0..20 {
                env.step(&table[r % 64], &mut buf).expect("step");
            }
            let (t0, c0) = (Instant::now(), cpu_s());
            let mut done = 0usize;
            for r in 0..rounds {
                done += env.step(&table[r % 64], &mut buf).expect("step");
            }
            let (dt, dc) = (t0.elapsed().as_secs_f64(), cpu_s() - c0);
            let total = (rounds * n) as f64;
            (total / dt / 1e6, total / dc.max(1e-9) / 1e6, total / done.max(1) as f64)
        })
    };
    for threads in [1, 2] {
        for n in [1024, 4096, 16384] {
            let table: Vec<Vec<u8>> = (0..64).map(|_| actions(n)).collect();
            let (wall, cpu, per_ep) = batched(&cfg, n, threads, &table);
            println!(
                "env batched  BatchEnv n={n:<6} threads={threads}  {wall:>7.2} M steps/s wall, {cpu:>7.2} M steps per CPU-s  ({per_ep:.1} steps/episode)"
            );
        }
    }
    let table: Vec<Vec<u8>> = (0..64).map(|_| actions(4096)).collect();
    for threads in [1, 2] {
        let (w1, ..) = batched(&cfg, 4096, threads, &table);
        // Layout 2 computes 27 move costs per step, layout 3 also 8 repeats of each (243),
        // layout 4 also 16 repeats of 8 moves at 10 layers (1523).
        for version in [2, 3, 4] {
            let cfg_v = EnvConfig { obs_version: version, ..EnvConfig::default() };
            let (w, c, _) = batched(&cfg_v, 4096, threads, &table);
            println!(
                "env batched  layout {version} n=4096   threads={threads}  {w:>7.2} M steps/s wall, {c:>7.2} M steps per CPU-s  ({:.3}x layout 1's {w1:.2} M, same run)",
                w / w1
            );
        }
    }
}
