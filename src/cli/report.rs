//! `teevtol report`: the paper's Table I, Table II, t-tests, Pareto summary
//! and generalisation matrix from an evaluation run (`teevtol eval` over the
//! shipped policies), with the figures `make paper` draws, into
//! `results/report.md` (+ `table1.csv`).

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::Context;
use teevtol::report::eval_table::{matrix, to_markdown};
use teevtol::report::paper::{
    comparisons, comparisons_markdown, paper_name, pareto_summary, table1, table1_csv, table1_markdown,
    table2_markdown, TABLE1_FIELDS, TABLE2_FIELDS,
};
use teevtol::report::{population, EvalRun};
use teevtol::util::write_atomic;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Evaluation run of the energy, time and all policies (teevtol eval's eval.json).
    #[arg(long, default_value = "results/eval/eval.json")]
    eval: PathBuf,
    /// Folder of the shipped policies and their training logs (<strategy>/summary.json).
    #[arg(long, default_value = "assets/policies")]
    policies: PathBuf,
    /// Folder of the figures (relative links are written from the report's folder).
    #[arg(long, default_value = "results/figures")]
    figures: PathBuf,
    /// The OD of Table II and of the example paths.
    #[arg(long, default_value = "OD3")]
    example_od: String,
    /// Population evaluation (`teevtol eval --pairs population`'s eval.json); skipped with a note
    /// when the file does not exist.
    #[arg(long, default_value = "results/eval-population/eval.json")]
    population: PathBuf,
    /// Folder of the wind assets the evaluations flew (their recorded mesh
    /// uncertainty goes beside the policy gaps).
    #[arg(long, default_value = "assets/winds")]
    winds: PathBuf,
    /// Output Markdown file.
    #[arg(long, default_value = "results/report.md")]
    out: PathBuf,
}

/// The rows of one mask setting for the paper's tables: the masked flights
/// when the run has them (the policies' deployment mode), else all rows.
fn paper_rows(rows: &[teevtol::report::EvalRow]) -> (Vec<teevtol::report::EvalRow>, &'static str) {
    if rows.iter().any(|r| r.mask != "off") {
        (rows.iter().filter(|r| r.mask != "off").cloned().collect(), "with invalid-action masking")
    } else {
        (rows.to_vec(), "unmasked")
    }
}

fn population_section(s: &mut String, path: &Path, winds: &Path) -> anyhow::Result<()> {
    s.push_str("## Population: per policy × field class\n\n");
    if !path.exists() {
        let _ = writeln!(s, "*(no population run at {}: `make eval-population` flies it)*\n", path.display());
        return Ok(());
    }
    let run = EvalRun::read(path).with_context(|| format!("reading {}", path.display()))?;
    let fields: std::collections::BTreeSet<&str> = run.rows.iter().map(|r| r.field.as_str()).collect();
    let pairs: std::collections::BTreeSet<&str> = run.rows.iter().map(|r| r.od.as_str()).collect();
    let _ = writeln!(
        s,
        "From `{}`: {} pairs of the OD set's evaluation population (disjoint from the training pools \
         and OD1-3) × {} fields, {} rollout, masked and unmasked. Field classes per policy: `trained` \
         (in its ONNX metadata `teevtol.train_fields`), `held-out` (one of the paper's 20 conditions, \
         not trained on), `unseen` (a condition outside the 20). Time references are the lexicographic \
         optimum (least energy among the time-optimal paths).\n",
        path.display(),
        pairs.len(),
        fields.len(),
        run.mode
    );
    for n in &run.notes {
        let _ = writeln!(s, "- note: {n}");
    }
    s.push_str(&population::summary_markdown(&population::summarise(&run.rows)));
    let fields: Vec<&str> = fields.into_iter().collect();
    mesh_uncertainty_note(s, winds, &fields);
    s.push_str("\n### Why they crash\n\n");
    s.push_str(&population::crash_markdown(&run.rows, run.spacing[0]));
    s.push('\n');
    Ok(())
}

/// The wind fields' own uncertainty (the Dijkstra-energy change against a
/// finer mesh that each asset records, openfoam_cases/README.md), so a reader
/// sees the policy gaps beside the error of the fields they are measured on.
fn mesh_uncertainty_note(s: &mut String, winds: &Path, fields: &[&str]) {
    let mut mean = Vec::new();
    let mut p95 = Vec::new();
    for f in fields {
        let Ok(h) = teevtol::wind::read_header(&winds.join(format!("{f}.h5"))) else { continue };
        let num = |k: &str| h.strings.get(k).and_then(|v| v.parse::<f64>().ok());
        if let (Some(m), Some(p)) = (
            num("mesh_uncertainty_dijkstra_energy_mean_pct"),
            num("mesh_uncertainty_dijkstra_energy_p95_pct"),
        ) {
            mean.push(m);
            p95.push(p);
        }
    }
    if mean.is_empty() {
        let _ = writeln!(
            s,
            "\n*(no mesh uncertainty recorded in the wind assets under {}: the gaps above have no CFD error beside them)*",
            winds.display()
        );
        return;
    }
    let range = |v: &[f64]| {
        let (lo, hi) = v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
        if (hi - lo).abs() < 1e-9 {
            format!("{lo:.2}")
        } else {
            format!("{lo:.2}–{hi:.2}")
        }
    };
    let _ = writeln!(
        s,
        "\n**Beside the gaps: the wind fields' own mesh uncertainty.** {} of {} fields record it \
         (asset attributes `mesh_uncertainty_dijkstra_energy_{{mean,p95}}_pct`, measured against a finer \
         mesh, `openfoam_cases/README.md`): the Dijkstra-energy optimum moves by mean {} %, p95 {} % \
         when the mesh is refined. An energy gap smaller than that is within the CFD error of the \
         fields it is measured on.",
        mean.len(),
        fields.len(),
        range(&mean),
        range(&p95)
    );
}

/// `target` relative to `from_dir` (both made absolute), for links in the report.
fn rel(from_dir: &Path, target: &Path) -> String {
    let abs = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf());
    let (f, t) = (abs(from_dir), abs(target));
    let (fc, tc): (Vec<_>, Vec<_>) = (f.components().collect(), t.components().collect());
    let common = fc.iter().zip(&tc).take_while(|(a, b)| a == b).count();
    let mut parts: Vec<String> = vec!["..".to_string(); fc.len() - common];
    parts.extend(tc[common..].iter().map(|c| c.as_os_str().to_string_lossy().into_owned()));
    parts.join("/")
}

fn figure(s: &mut String, out_dir: &Path, path: &Path, caption: &str) {
    if path.exists() {
        let _ = writeln!(s, "![{caption}]({})\n\n*{caption}*\n", rel(out_dir, path));
    } else {
        let _ = writeln!(s, "*(figure missing: {} — `make paper` draws it)*\n", path.display());
    }
}

fn training_section(s: &mut String, policies: &Path) {
    s.push_str("## Training\n\n");
    let mut any = false;
    s.push_str(
        "| policy | variant | wall time (s) | training fields | held-out fields |\n|---|---|---|---|---|\n",
    );
    for strategy in ["energy", "time", "all"] {
        let p = policies.join(strategy).join("summary.json");
        let Ok(text) = std::fs::read_to_string(&p) else { continue };
        let Ok(v) = serde_json::from_str::<serde_json::Value>(&text) else { continue };
        any = true;
        let list = |k: &str| {
            v[k].as_array()
                .map(|a| a.iter().filter_map(|x| x.as_str()).map(paper_name).collect::<Vec<_>>().join(", "))
                .unwrap_or_default()
        };
        let _ = writeln!(
            s,
            "| {strategy} | {} | {} | {} | {} |",
            v["variant"].as_str().unwrap_or("?"),
            v["wall_s"].as_f64().map_or("?".into(), |w| format!("{w:.0}")),
            list("train_fields"),
            list("heldout_fields"),
        );
    }
    if !any {
        s.push_str("| – | – | – | – | – |\n\n*(no training summaries in the policies folder)*\n");
    }
    s.push('\n');
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let run = EvalRun::read(&args.eval).with_context(|| format!("reading {}", args.eval.display()))?;
    let out_dir = args.out.parent().map(Path::to_path_buf).unwrap_or_else(|| PathBuf::from("."));
    let (paper, masking) = paper_rows(&run.rows);
    let rows = &paper;
    let strategies: BTreeMap<&str, &str> =
        rows.iter().map(|r| (r.strategy.as_str(), r.policy.as_str())).collect();

    let t1 = table1(rows, &TABLE1_FIELDS);
    let tests = comparisons(&t1);
    let mut s = String::from("# teevtol: the paper's results regenerated\n\n");
    let _ = writeln!(
        s,
        "From `{}` ({} episodes flown {masking}, {} mode, seed {}; policies: {}). Energy in kJ, time in s. \
         Everything below is computed by this project: the wind fields by its OpenFOAM runs, the baselines \
         by its Dijkstra / Pareto planners, the policies by its PPO trainer, all flown through the same \
         Rust environment.\n",
        args.eval.display(),
        rows.len(),
        run.mode,
        run.seed,
        strategies.iter().map(|(s, p)| format!("{s} = {p}.onnx")).collect::<Vec<_>>().join(", ")
    );
    let missing: Vec<&str> =
        TABLE1_FIELDS.iter().copied().filter(|f| !rows.iter().any(|r| r.field == *f)).collect();
    if !missing.is_empty() {
        let _ = writeln!(s, "**Fields of Table I missing from the run:** {}\n", missing.join(", "));
    }

    s.push_str("## Table I: energy and time, Dijkstra vs ours\n\n");
    s.push_str(
        "Ours' diff. (%) as in the paper: (Ours-all − Ours-energy) / Ours-all and (Ours-all − Ours-time) / \
         Ours-all. Dijkstra-time's energy is the lexicographic optimum: the least energy among the \
         time-optimal paths (ground speed is fixed, so many paths tie on time; an arbitrary one of them \
         can cost far more energy).\n\n",
    );
    s.push_str(&table1_markdown(&t1));
    s.push_str("\n## Unpaired t-tests (paper §IV-C)\n\n");
    s.push_str(
        "Over Table I's rows (successful episodes). The paper's own p values are reproduced by Student's \
         pooled test on its numbers (tests/report_ttest.rs); Welch's test is given next to it.\n\n",
    );
    s.push_str(&comparisons_markdown(&tests));
    s.push_str("\n## Table II: the three strategies on the example pair\n\n");
    s.push_str(&table2_markdown(rows, &TABLE2_FIELDS, &args.example_od));

    s.push_str("\n## Against the exact Pareto front\n\n");
    s.push_str(
        "Energy above the exact energy/time Pareto front at the policy's own flight time (0 % = on the \
         front), mean over the successful episodes on the Table I fields.\n\n| policy | episodes | on the \
         front | mean gap to the front (%) |\n|---|---|---|---|\n",
    );
    for (strategy, n, mean, on) in pareto_summary(rows, &TABLE1_FIELDS) {
        let _ = writeln!(
            s,
            "| {strategy} | {n} | {on} | {} |",
            mean.map_or_else(|| "–".to_string(), |m| format!("{m:.2}"))
        );
    }
    s.push('\n');
    figure(&mut s, &out_dir, &args.figures.join("pareto.png"), "Policies against the exact Pareto front");
    s.push_str("## Example paths\n\n");
    figure(
        &mut s,
        &out_dir,
        &args.figures.join("paths.png"),
        "Top row: Ours-energy vs Ours-all; bottom row: Ours-time vs Ours-all (colour: energy per move)",
    );

    s.push_str("## Generalisation over all fields\n\n");
    let m = matrix(rows);
    let n_fields = m.values().map(|f| f.len()).max().unwrap_or(0);
    let _ = writeln!(s, "{} policies × {} fields.\n", m.len(), n_fields);
    let md = to_markdown(&run.rows, &run.training_fields);
    if let Some(i) = md.find("## Generalisation") {
        // Reuse eval's matrix section without its heading.
        let body = &md[i..];
        let body = body.split_once('\n').map_or(body, |(_, b)| b);
        s.push_str(body);
    }
    s.push('\n');

    population_section(&mut s, &args.population, &args.winds)?;

    training_section(&mut s, &args.policies);
    figure(
        &mut s,
        &out_dir,
        &args.figures.join("training.png"),
        "Training: LEFT stage training vs not; MIDDLE ours vs vanilla PPO; RIGHT remaining distance",
    );
    for strategy in ["energy", "time", "all"] {
        let p = args.policies.join(strategy).join("curves.png");
        if p.exists() {
            figure(&mut s, &out_dir, &p, &format!("Training curves of `{strategy}`"));
        }
    }
    let _ = writeln!(
        s,
        "## Run\n\nEvaluation wall time {:.2} s ({} env steps, {} ort calls).\n",
        run.wall_s, run.steps, run.ort_calls
    );

    write_atomic(&args.out, s.as_bytes()).with_context(|| format!("writing {}", args.out.display()))?;
    let csv = out_dir.join("table1.csv");
    write_atomic(&csv, table1_csv(&t1).as_bytes()).with_context(|| format!("writing {}", csv.display()))?;
    println!("wrote {} and {}", args.out.display(), csv.display());
    Ok(())
}
