//! `teevtol eval --policy P.onnx … --wind W.h5 … [--od FILE] [--greedy|--sample]`:
//! every (policy × field × evaluation OD) case flown as ONE batch of the
//! evaluation env through ort, next to Dijkstra-energy / Dijkstra-time and
//! the exact Pareto front. Writes eval.csv, eval.md (with the policy × field
//! generalisation matrix) and eval.json (paths) into `--out`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context};
use indicatif::{ProgressBar, ProgressStyle};
use teevtol::flight::{EvalEpisode, FlightConfig, OdPair, OdPools};
use teevtol::policy::{rollout, ActionMode, Case, OnnxPolicy, RolloutConfig};
use teevtol::report::{EvalRow, EvalRun, Reference, EVAL_SCHEMA};

use super::world_io::{self, EvalPairSpec};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// ONNX policies (the DESIGN contract, or an SB3 action export); repeatable.
    #[arg(long = "policy", required = true, num_args = 1..)]
    policies: Vec<PathBuf>,
    /// Wind assets: paths, or condition names looked up in --winds-dir (D090-S08 or the paper's D90-8).
    #[arg(long = "wind", required = true, num_args = 1..)]
    winds: Vec<String>,
    /// OD set whose evaluation pairs are flown.
    #[arg(long, default_value = "assets/od/helsinki.json")]
    od: PathBuf,
    /// Only these evaluation pairs (names such as OD1); default: all.
    #[arg(long = "pair", num_args = 1..)]
    pairs: Vec<String>,
    /// Greedy actions (argmax of the logits; the default).
    #[arg(long, conflicts_with = "sample")]
    greedy: bool,
    /// Actions sampled from softmax(logits) with --seed.
    #[arg(long)]
    sample: bool,
    /// Seed of the sampler (and of gusts, if the config turns them on).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Flight config (TOML/JSON); unset fields keep the defaults.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Folder looked in for wind names.
    #[arg(long, default_value = "assets/winds")]
    winds_dir: PathBuf,
    /// Output folder.
    #[arg(long, default_value = "results/eval")]
    out: PathBuf,
    /// Skip the Dijkstra / Pareto references (policy costs only).
    #[arg(long)]
    no_baselines: bool,
    /// Skip the exact Pareto front (Dijkstra only); the front is the slow part.
    #[arg(long)]
    no_pareto: bool,
}

fn policy_name(path: &Path) -> String {
    path.file_stem().map_or_else(|| path.display().to_string(), |s| s.to_string_lossy().into_owned())
}

fn path_length_m(cells: &[[usize; 3]], spacing: [f64; 3]) -> f64 {
    cells
        .windows(2)
        .map(|w| (0..3).map(|a| ((w[1][a] as f64 - w[0][a] as f64) * spacing[a]).powi(2)).sum::<f64>().sqrt())
        .sum()
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let started = Instant::now();
    let mode = if args.sample { ActionMode::Sample } else { ActionMode::Greedy };
    let config = match &args.config {
        Some(p) => FlightConfig::load(p).with_context(|| format!("loading config {}", p.display()))?,
        None => FlightConfig::default(),
    };

    let mut policies = Vec::new();
    for p in &args.policies {
        let policy = OnnxPolicy::load(p).with_context(|| format!("loading policy {}", p.display()))?;
        eprintln!(
            "policy {}: {} (strategy {}, trained on {})",
            p.display(),
            policy.form(),
            policy.meta().strategy.as_deref().unwrap_or("?"),
            policy.meta().wind_fields.as_deref().unwrap_or("?")
        );
        policies.push(policy);
    }
    let names: Vec<String> = args.policies.iter().map(|p| policy_name(p)).collect();
    if names.iter().collect::<std::collections::BTreeSet<_>>().len() != names.len() {
        bail!("two --policy files share a file name ({names:?}); rows are keyed by it");
    }

    let wind_paths = world_io::resolve_winds(&args.winds, &args.winds_dir)?;
    let pairs = world_io::read_eval_pairs(&args.od)?;
    let pairs: Vec<EvalPairSpec> = if args.pairs.is_empty() {
        pairs
    } else {
        let mut chosen = Vec::new();
        for name in &args.pairs {
            match pairs.iter().find(|p| &p.name == name) {
                Some(p) => chosen.push(p.clone()),
                None => bail!(
                    "--pair {name}: not in {} (it has {})",
                    args.od.display(),
                    pairs.iter().map(|p| p.name.as_str()).collect::<Vec<_>>().join(", ")
                ),
            }
        }
        chosen
    };
    if pairs.is_empty() {
        bail!("{}: no evaluation pairs", args.od.display());
    }

    let (world, field_names) = world_io::load_world(&wind_paths, &config.energy, OdPools::default())?;
    let grid = *world.grid();

    let mut cases = Vec::new();
    let mut case_pair = Vec::new();
    for p in 0..policies.len() {
        for f in 0..field_names.len() {
            for (k, pair) in pairs.iter().enumerate() {
                case_pair.push(k);
                cases.push(Case {
                    policy: p,
                    episode: EvalEpisode { field: f, pair: OdPair { origin: pair.origin, dest: pair.dest } },
                });
            }
        }
    }
    let calls_per_step: usize = policies.iter().map(|p| p.calls_for(1)).sum();
    eprintln!(
        "{} cases ({} policies x {} fields x {} ODs) in one batch, {} ort call(s) per step",
        cases.len(),
        policies.len(),
        field_names.len(),
        pairs.len(),
        calls_per_step
    );

    let bar = ProgressBar::new(u64::from(config.env.max_steps));
    bar.set_style(
        ProgressStyle::with_template("rollout {bar:40} {pos}/{len} steps, {msg}").expect("static template"),
    );
    let mut ort_calls = 0u64;
    let mut steps = 0u32;
    let t_roll = Instant::now();
    let outcomes = rollout(
        world.clone(),
        &config.env,
        &mut policies,
        &cases,
        RolloutConfig { mode, seed: args.seed },
        |step, active| {
            steps = step;
            ort_calls += calls_per_step as u64;
            bar.set_position(u64::from(step));
            bar.set_message(format!("{active} active"));
        },
    )?;
    bar.finish_and_clear();
    let rollout_s = t_roll.elapsed().as_secs_f64();

    let t_ref = Instant::now();
    let mut references: BTreeMap<(usize, usize), Reference> = BTreeMap::new();
    if !args.no_baselines {
        use rayon::prelude::*;
        let bar = ProgressBar::new((field_names.len() * pairs.len()) as u64);
        bar.set_style(
            ProgressStyle::with_template("baselines {bar:40} {pos}/{len}").expect("static template"),
        );
        let keys: Vec<(usize, usize)> =
            (0..field_names.len()).flat_map(|f| (0..pairs.len()).map(move |k| (f, k))).collect();
        // Planner runs are independent and pure: one per (field, pair), in parallel.
        let found: Vec<((usize, usize), Reference)> = keys
            .into_par_iter()
            .map(|(f, k)| {
                let r = world_io::reference(&world, f, &pairs[k], !args.no_pareto);
                bar.inc(1);
                ((f, k), r)
            })
            .collect();
        references.extend(found);
        bar.finish_and_clear();
    }
    let baselines_s = t_ref.elapsed().as_secs_f64();

    let rows: Vec<EvalRow> = outcomes
        .iter()
        .enumerate()
        .map(|(i, o)| {
            let f = o.case.episode.field;
            let k = case_pair[i];
            let policy = &policies[o.case.policy];
            EvalRow {
                policy: names[o.case.policy].clone(),
                strategy: policy.meta().strategy.clone().unwrap_or_else(|| "?".into()),
                field: field_names[f].clone(),
                od: pairs[k].name.clone(),
                od_class: pairs[k].class.clone(),
                success: o.success(),
                cause: o.cause.name().to_string(),
                energy_kj: o.energy_j / 1e3,
                time_s: o.time_s,
                steps: o.steps,
                path_m: path_length_m(&o.path.cells, grid.spacing),
                reference: references.get(&(f, k)).cloned().unwrap_or_default(),
                cells: o.path.cells.clone(),
                move_energy_kj: o.path.energy_j.iter().map(|e| e / 1e3).collect(),
            }
        })
        .collect();

    let training_fields = names
        .iter()
        .zip(&policies)
        .map(|(n, p)| {
            let fields = p.meta().wind_fields.as_deref().unwrap_or("");
            (n.clone(), fields.split(',').filter(|s| !s.is_empty()).map(str::to_string).collect())
        })
        .collect();
    let forms = names.iter().zip(&policies).map(|(n, p)| (n.clone(), p.form().to_string())).collect();
    let run = EvalRun {
        schema: EVAL_SCHEMA.into(),
        training_fields,
        forms,
        mode: if args.sample { "sample" } else { "greedy" }.into(),
        seed: args.seed,
        origin: grid.origin,
        spacing: grid.spacing,
        rows,
        wall_s: started.elapsed().as_secs_f64(),
        ort_calls,
        steps,
    };
    run.write(&args.out).with_context(|| format!("writing results into {}", args.out.display()))?;

    let ok = run.rows.iter().filter(|r| r.success).count();
    println!(
        "{} / {} episodes reached their destination; rollout {:.2} s ({} steps, {} ort calls), baselines {:.2} s, total {:.2} s",
        ok,
        run.rows.len(),
        rollout_s,
        steps,
        ort_calls,
        baselines_s,
        run.wall_s
    );
    for (name, fields) in teevtol::report::eval_table::matrix(&run.rows) {
        let (n, s): (usize, usize) =
            fields.values().fold((0, 0), |(n, s), c| (n + c.episodes, s + c.successes));
        let gaps: Vec<f64> = fields.values().flat_map(|c| c.gaps.iter().copied()).collect();
        let mean = if gaps.is_empty() { f64::NAN } else { gaps.iter().sum::<f64>() / gaps.len() as f64 };
        println!("  {name}: success {s}/{n}, mean gap in own objective {mean:.2} %");
    }
    println!("wrote {}/eval.{{csv,md,json}}", args.out.display());
    Ok(())
}
