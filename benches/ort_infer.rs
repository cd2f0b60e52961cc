//! Batched ort inference of a policy at 1, 64 and 1024 observations.
//!
//! Prints one JSON line per batch size (`{"impl":"rust-ort","batch":…,
//! "us_per_call":…,"obs_per_s":…}`); `pipeline/bench/ort_bench.py` runs this
//! and Python onnxruntime on the same model and prints both side by side
//! (`make bench-ort`).
//!
//!     cargo bench --bench ort_infer -- MODEL.onnx [BATCH ...]

use std::time::Instant;

use teevtol::policy::{OnnxPolicy, OBS_WIDTH};

fn main() {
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
