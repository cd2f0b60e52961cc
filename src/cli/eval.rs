//! `teevtol eval --policy P.onnx … --wind W.h5 … [--pairs eval|pools|population]
//! [--sample-pairs N] [--mask on|off|both]`: every (policy × field × pair)
//! case flown as ONE batch of the evaluation env through ort (per mask
//! setting), next to the energy optimum, the lexicographic time optimum and
//! the exact Pareto front. Writes eval.csv, eval.md (per policy × field
//! class, and the policy × field matrix), eval.json and, with `--vtk`, the
//! flights' paths into `--out`, as one folder renamed into place at the end.

use std::collections::{BTreeMap, HashSet};
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context};
use indicatif::{ProgressBar, ProgressStyle};
use teevtol::city::OdPair;
use teevtol::flight::{action_offset, load_world_with, obs, EvalEpisode, FlightConfig, LoadOptions};
use teevtol::policy::{rollout, ActionMode, Case, OnnxPolicy, Outcome, RolloutConfig};
use teevtol::report::{Crash, EvalRow, EvalRun, Reference, EVAL_SCHEMA};

use super::staging::Staging;
use super::world_io::{self, PairSet};

/// Which rollouts to fly.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum MaskArg {
    /// Moves into solid or out-of-grid cells masked (logit −∞) for every policy with logits.
    On,
    /// The policy's own choice, unmasked.
    Off,
    /// Both, reported side by side.
    Both,
}

#[derive(clap::Args, Debug)]
pub struct Args {
    /// ONNX policies (the DESIGN contract, or an SB3 action export); repeatable.
    #[arg(long = "policy", required = true, num_args = 1..)]
    policies: Vec<PathBuf>,
    /// Wind assets: paths, or condition names looked up in --winds-dir (D090-S08 or the paper's D90-8).
    #[arg(long = "wind", required = true, num_args = 1..)]
    winds: Vec<String>,
    /// OD set whose pairs are flown.
    #[arg(long, default_value = "assets/od/helsinki.json")]
    od: PathBuf,
    /// Which pairs: the paper's OD1-3 (Table I), the training pools, or the evaluation population.
    #[arg(long = "pairs", value_enum, default_value_t = PairSet::Eval)]
    pair_set: PairSet,
    /// Only these pairs (names such as OD1, pool-near-007, pop-far-042); default: all of the set.
    #[arg(long = "pair", num_args = 1..)]
    pairs: Vec<String>,
    /// Fly N pairs of the set drawn without replacement with --seed.
    #[arg(long, value_name = "N")]
    sample_pairs: Option<usize>,
    /// Invalid-action masking in the rollout.
    #[arg(long, value_enum, default_value_t = MaskArg::Both)]
    mask: MaskArg,
    /// Greedy actions (argmax of the logits; the default).
    #[arg(long, conflicts_with = "sample")]
    greedy: bool,
    /// Actions sampled from softmax(logits) with --seed.
    #[arg(long)]
    sample: bool,
    /// Seed of the sampler, of --sample-pairs (and of gusts, if the config turns them on).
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
    /// Skip the planner references (policy costs only).
    #[arg(long)]
    no_baselines: bool,
    /// Skip the exact Pareto front (the slow part).
    #[arg(long)]
    no_pareto: bool,
    /// Compute the Pareto front for only N pairs of the set (drawn with --seed, stratified by
    /// nothing: a plain sample), the rest get energy/time optima only.
    #[arg(long, value_name = "N", conflicts_with = "no_pareto")]
    pareto_pairs: Option<usize>,
    /// Keep the cells of every flight in eval.json (default only for --pairs eval; with other
    /// sets only failed flights keep theirs, which keeps a population run's JSON small).
    #[arg(long)]
    keep_paths: bool,
    /// Fly wind assets whose `converged` attribute is false (refused otherwise).
    #[arg(long)]
    allow_unconverged: bool,
    /// Also write every flight's path as VTK XML PolyData (`<out>/vtk/<policy>_<field>_<pair>_mask-<on|off>.vtp`,
    /// with every per-move array), for ParaView.
    #[arg(long)]
    vtk: bool,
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

/// The failing step of a failed flight, from the observation before it.
fn crash_of(o: &Outcome, spacing: [f64; 3], pool_dests: &HashSet<[usize; 3]>, dest: [usize; 3]) -> Crash {
    let obs_row = &o.last_obs;
    let offset = action_offset(o.last_action).unwrap_or([0, 0, 0]);
    let nonzero = offset.iter().filter(|&&d| d != 0).count();
    let cell = [0, 1, 2].map(|a| obs_row[obs::CELL.start + a].max(0.0) as usize);
    let half = |a: usize| 0.5 * spacing[a] as f32 * (1.0 + 1e-5);
    let axis_distances_m: Vec<f32> =
        (0..3).filter(|&a| offset[a] != 0).map(|a| obs_row[obs::obstacle_index(a, offset[a])]).collect();
    let blocked: Vec<bool> = (0..3)
        .filter(|&a| offset[a] != 0)
        .map(|a| obs_row[obs::obstacle_index(a, offset[a])] <= half(a))
        .collect();
    let dest_distance_m =
        (0..3).map(|a| ((cell[a] as f64 - dest[a] as f64) * spacing[a]).powi(2)).sum::<f64>().sqrt();
    Crash {
        action: o.last_action,
        offset,
        move_kind: match nonzero {
            0 => "stay",
            1 => "axis",
            2 => "diagonal-2",
            _ => "diagonal-3",
        }
        .into(),
        cell,
        altitude_m: f64::from(obs_row[obs::POSITION.start + 2]),
        dest_distance_m,
        shown_in_obs: nonzero == 1 && blocked[0],
        component_blocked: blocked.iter().any(|&b| b),
        axis_distances_m,
        dest_in_pools: pool_dests.contains(&dest),
    }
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
        let trained = policy.meta().training_fields();
        eprintln!(
            "policy {}: {}, obs_version {} ([N, {}]) (strategy {}, trained on {})",
            p.display(),
            policy.form(),
            policy.obs_version(),
            policy.obs_width(),
            policy.meta().strategy.as_deref().unwrap_or("?"),
            if trained.is_empty() { "?".to_string() } else { trained.join(",") }
        );
        policies.push(policy);
    }
    let names: Vec<String> = args.policies.iter().map(|p| policy_name(p)).collect();
    if names.iter().collect::<std::collections::BTreeSet<_>>().len() != names.len() {
        bail!("two --policy files share a file name ({names:?}); rows are keyed by it");
    }
    let mut notes = Vec::new();
    if args.mask != MaskArg::Off {
        for (n, p) in names.iter().zip(&policies) {
            if !p.maskable() {
                let note = format!(
                    "{n}: an SB3 action output ({}) cannot be masked; its `mask on` rows are flown \
                     unmasked and marked `unmaskable`",
                    p.form()
                );
                eprintln!("note: {note}");
                notes.push(note);
            }
        }
    }

    let wind_paths = world_io::resolve_winds(&args.winds, &args.winds_dir)?;
    let aw = load_world_with(
        &wind_paths,
        &args.od,
        &config.energy,
        &LoadOptions { allow_unconverged: args.allow_unconverged, ..Default::default() },
    )
    .context("loading the wind assets and the OD set")?;
    let pairs: Vec<OdPair> =
        world_io::select_pairs(&aw.od, &args.od, args.pair_set, &args.pairs, args.sample_pairs, args.seed)?;
    // Results (tables and VTK paths) are written into one temporary folder
    // beside --out, renamed into place at the end: a failed or killed run
    // leaves the previous results whole, and the next run removes the
    // killed run's folder.
    let staging = Staging::new(&args.out)?;
    let out = staging.dir.clone();
    let world = aw.world.clone();
    let field_names: Vec<String> = world.scenes.iter().map(|s| s.name.clone()).collect();
    let grid = *world.grid();
    let pool_dests: HashSet<[usize; 3]> = aw.od.pools.iter().map(|(_, p)| p.dest).collect();
    let trained: Vec<Vec<String>> = policies.iter().map(|p| p.meta().training_fields()).collect();

    let mut cases = Vec::new();
    let mut case_pair = Vec::new();
    for p in 0..policies.len() {
        for f in 0..field_names.len() {
            for (k, pair) in pairs.iter().enumerate() {
                case_pair.push(k);
                cases.push(Case {
                    policy: p,
                    episode: EvalEpisode { field: f, origin: pair.origin, dest: pair.dest },
                });
            }
        }
    }
    let masks: Vec<bool> = match args.mask {
        MaskArg::On => vec![true],
        MaskArg::Off => vec![false],
        MaskArg::Both => vec![false, true],
    };
    let calls_per_step: usize = policies.iter().map(|p| p.calls_for(1)).sum();
    eprintln!(
        "{} cases ({} policies x {} fields x {} {} pairs) per mask setting ({}), {} ort call(s) per step",
        cases.len(),
        policies.len(),
        field_names.len(),
        pairs.len(),
        args.pair_set.name(),
        masks.iter().map(|&m| if m { "on" } else { "off" }).collect::<Vec<_>>().join(", "),
        calls_per_step
    );

    let mut ort_calls = 0u64;
    let mut steps = 0u32;
    let t_roll = Instant::now();
    let mut flown: Vec<(bool, Vec<Outcome>)> = Vec::new();
    for &mask in &masks {
        let bar = ProgressBar::new(u64::from(config.env.max_steps));
        bar.set_style(
            ProgressStyle::with_template("rollout {bar:40} {pos}/{len} steps, {msg}")
                .expect("static template"),
        );
        let outcomes = rollout(
            world.clone(),
            &config.env,
            &mut policies,
            &cases,
            RolloutConfig { mode, seed: args.seed, mask },
            |step, active| {
                steps = steps.max(step);
                ort_calls += calls_per_step as u64;
                bar.set_position(u64::from(step));
                bar.set_message(format!("{active} active, mask {}", if mask { "on" } else { "off" }));
            },
        )?;
        bar.finish_and_clear();
        flown.push((mask, outcomes));
    }
    let rollout_s = t_roll.elapsed().as_secs_f64();

    let t_ref = Instant::now();
    let references: Vec<Vec<Reference>> = if args.no_baselines {
        vec![vec![Reference::default(); pairs.len()]; field_names.len()]
    } else {
        let front_for: HashSet<usize> = match (args.no_pareto, args.pareto_pairs) {
            (true, _) => HashSet::new(),
            (false, None) => (0..pairs.len()).collect(),
            (false, Some(n)) => {
                use rand::SeedableRng;
                let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(args.seed ^ 0x9e37_79b9_7f4a_7c15);
                rand::seq::index::sample(&mut rng, pairs.len(), n.min(pairs.len())).into_iter().collect()
            }
        };
        eprintln!(
            "references: {} fields x {} pairs (energy A*, lexicographic time), Pareto fronts for {} pairs",
            field_names.len(),
            pairs.len(),
            front_for.len()
        );
        world_io::references(&world, &pairs, &|k| front_for.contains(&k))
    };
    let baselines_s = t_ref.elapsed().as_secs_f64();

    let keep_paths = args.keep_paths || args.pair_set == PairSet::Eval;
    let mut rows: Vec<EvalRow> = Vec::new();
    for (mask, outcomes) in &flown {
        for (i, o) in outcomes.iter().enumerate() {
            let f = o.case.episode.field;
            let k = case_pair[i];
            let p = o.case.policy;
            let policy = &policies[p];
            rows.push(EvalRow {
                policy: names[p].clone(),
                strategy: policy.meta().strategy.clone().unwrap_or_else(|| "?".into()),
                field: field_names[f].clone(),
                od: pairs[k].name.clone(),
                od_class: serde_json::to_value(pairs[k].class)?.as_str().unwrap_or_default().to_owned(),
                success: o.success(),
                cause: o.cause.name().to_string(),
                energy_kj: o.energy_j / 1e3,
                time_s: o.time_s,
                steps: o.steps,
                path_m: path_length_m(&o.path.cells, grid.spacing),
                capped_moves: o.capped_moves,
                reference: references[f][k].clone(),
                cells: if keep_paths || !o.success() { o.path.cells.clone() } else { Vec::new() },
                move_energy_kj: if keep_paths || !o.success() {
                    o.path.energy_j.iter().map(|e| e / 1e3).collect()
                } else {
                    Vec::new()
                },
                pair_set: args.pair_set.name().into(),
                field_class: world_io::field_class(&field_names[f], &aw.fields[f], &trained[p]).into(),
                mask: match (mask, o.masked) {
                    (false, _) => "off",
                    (true, true) => "on",
                    (true, false) => "unmaskable",
                }
                .into(),
                crash: (!o.success()).then(|| crash_of(o, grid.spacing, &pool_dests, pairs[k].dest)),
            });
        }
    }

    let training_fields: BTreeMap<String, Vec<String>> = names.iter().cloned().zip(trained).collect();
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
        notes,
        ort_calls,
        steps,
    };
    run.write(&out).with_context(|| format!("writing results into {}", out.display()))?;
    if args.vtk {
        let mut n = 0usize;
        for (mask, outcomes) in &flown {
            for (i, o) in outcomes.iter().enumerate() {
                let f = o.case.episode.field;
                let (pol, field, od) = (&names[o.case.policy], &field_names[f], &pairs[case_pair[i]].name);
                let tag = if *mask { "on" } else { "off" };
                let rel = format!("vtk/{pol}_{field}_{od}_mask-{tag}.vtp");
                let title =
                    format!("teevtol policy {pol} path {field} {od} (mask {tag}, {})", o.cause.name());
                super::export::write_path_vtp(
                    &out.join(&rel),
                    &o.path,
                    &world.scenes[f],
                    &world.model,
                    &title,
                )?;
                n += 1;
            }
        }
        println!("wrote {n} policy paths as VTK XML PolyData under {}/vtk", args.out.display());
    }
    staging.commit()?;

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
    for c in teevtol::report::population::summarise(&run.rows) {
        let (lo, hi) = c.wilson();
        println!(
            "  {} {} mask {}: success {}/{} [{:.1}, {:.1}] %, own gap mean {}",
            c.policy,
            c.field_class,
            c.mask,
            c.successes,
            c.episodes,
            100.0 * lo,
            100.0 * hi,
            c.own_gap.map_or("–".into(), |g| format!("{:.2} %", g.mean))
        );
    }
    for n in &run.notes {
        println!("  note: {n}");
    }
    println!("wrote {}/eval.{{csv,md,json}}", args.out.display());
    Ok(())
}
