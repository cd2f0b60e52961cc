//! `teevtol baselines`: Dijkstra energy- and time-optimal paths and the exact
//! energy/time Pareto front for every wind field × evaluation OD pair.
//!
//! Writes into `--out` (default `results/baselines/`):
//! `baselines.csv`, `baselines.md` (the table), `summary.json` (every case
//! with its files, for the plot script), `paths/<field>_<od>_<energy|time>.json`
//! (schema `teevtol-path/1`, see `plan::path_json`), `vtk/…vtp` (VTK XML
//! PolyData with every per-move array, see `plan::path_vtp`), `pareto/<field>_<od>.csv`.
//! Wind slices for the plots go to `--slices` (default
//! `build/baselines/slices/`, not shipped).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde::Serialize;
use serde_json::json;
use teevtol::city::OdSet;
use teevtol::flight::{pools_of, Scene, World};
use teevtol::plan::{
    lexicographic_time_path, pareto_front, path_json, shortest_path, CellGraph, Objective, PlannedPath,
};
use teevtol::util::{sha256_file, write_atomic};
use teevtol::wind::read_asset;

use super::staging::Staging;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Folder of wind assets (`*.h5`), used when no --wind is given.
    #[arg(long, default_value = "assets/winds")]
    winds: PathBuf,
    /// Explicit wind assets (repeatable): paths, or condition names (D090-S08, D90-8) in --winds; overrides --winds.
    #[arg(long = "wind")]
    wind: Vec<String>,
    /// OD set (`teevtol-od/1`); its `eval` pairs are planned.
    #[arg(long, default_value = "assets/od/helsinki.json")]
    od: PathBuf,
    /// Only these eval pairs (comma separated names, e.g. OD1,OD3).
    #[arg(long, value_delimiter = ',')]
    pairs: Vec<String>,
    /// Output folder (tables, paths, VTK, Pareto fronts).
    #[arg(long, default_value = "results/baselines")]
    out: PathBuf,
    /// Where the wind slices for the plots go.
    #[arg(long, default_value = "build/baselines/slices")]
    slices: PathBuf,
    /// Flight config (TOML/JSON); only its `energy` part matters here.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Skip the Pareto fronts.
    #[arg(long)]
    no_pareto: bool,
    /// Plan through wind assets whose `converged` attribute is false (refused otherwise).
    #[arg(long)]
    allow_unconverged: bool,
}

/// One row of the table.
#[derive(Clone, Debug, Serialize)]
struct CaseResult {
    field: String,
    od: String,
    class: String,
    origin: [usize; 3],
    dest: [usize; 3],
    distance_m: f64,
    energy_opt_energy_kj: f64,
    energy_opt_time_s: f64,
    energy_opt_moves: usize,
    time_opt_time_s: f64,
    time_opt_energy_kj: f64,
    time_opt_moves: usize,
    /// Moves of each optimum that need more airspeed than V_max (priced at
    /// V_max under "clamp"; 0 under "infeasible", which forbids them).
    energy_opt_capped_moves: usize,
    time_opt_capped_moves: usize,
    /// Least energy among the time-optimal paths (the front's fastest point).
    time_opt_min_energy_kj: Option<f64>,
    pareto_points: Option<usize>,
    files: Vec<String>,
    seconds: f64,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let started = Instant::now();
    let cfg = super::config::load(args.config.as_deref())?;
    let winds = wind_files(&args)?;
    let od = OdSet::load(&args.od).with_context(|| format!("loading OD set {}", args.od.display()))?;
    let pairs: Vec<_> =
        od.eval.iter().filter(|p| args.pairs.is_empty() || args.pairs.contains(&p.name)).collect();
    if pairs.is_empty() {
        return Err(super::exit::usage(format!(
            "no evaluation pairs selected from {} (asked for {:?})",
            args.od.display(),
            args.pairs
        )));
    }
    // Everything is written into one temporary folder beside --out and
    // renamed into place at the end: a failed or killed run leaves the
    // previous results whole (and its own temporary folder, removed by the
    // next run).
    let staging = Staging::new(&args.out)?;
    let out = staging.dir.clone();
    for d in ["paths", "vtk", "pareto"] {
        std::fs::create_dir_all(out.join(d))
            .with_context(|| format!("creating {}", out.join(d).display()))?;
    }
    let bar = ProgressBar::new((winds.len() * pairs.len()) as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "baselines {bar:40} {pos}/{len} field×OD [{elapsed_precise}<{eta}] {msg}",
        )
        .expect("static template"),
    );
    let slice_k = pairs.iter().map(|p| p.origin[2]).min().unwrap_or(1);
    // Fields are loaded once each; then every field × pair case runs on the
    // pool, far pairs first so the longest Pareto searches start early.
    let worlds = winds
        .par_iter()
        .map(|path| {
            let field = read_asset(path).with_context(|| format!("reading wind asset {}", path.display()))?;
            field.meta.require_converged(path, args.allow_unconverged)?;
            let name = if field.meta.name.is_empty() {
                path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default()
            } else {
                field.meta.name.clone()
            };
            if let Some(d) = field.grid.difference(&od.grid) {
                return Err(teevtol::flight::FlightError::OdGridMismatch {
                    path: args.od.clone(),
                    wind: path.clone(),
                    difference: d.to_string(),
                }
                .into());
            }
            write_slice(&args.slices, &name, &field, slice_k)?;
            let world = World::new(vec![Scene::new(&field)], &cfg.energy, pools_of(&od))
                .with_context(|| format!("building the world of {}", path.display()))?;
            // A pair cell inside a building is named as solid, not as unreachable.
            for p in &pairs {
                world.check_pair(p.origin, p.dest, &format!("eval pair {}", p.name)).with_context(|| {
                    format!("{} of the OD set {} in {}", p.name, args.od.display(), path.display())
                })?;
            }
            let sha = sha256_file(path).with_context(|| format!("hashing {}", path.display()))?;
            Ok((name, world, path.display().to_string(), sha))
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    let inputs = json!({
        "od": { "path": args.od.display().to_string(), "sha256": sha256_file(&args.od)? },
        "winds": worlds.iter().map(|w| json!({ "field": w.0, "path": w.2, "sha256": w.3 })).collect::<Vec<_>>(),
    });
    let worlds: Vec<(String, Arc<World>)> = worlds.into_iter().map(|w| (w.0, w.1)).collect();
    let mut cases: Vec<(usize, usize)> =
        (0..worlds.len()).flat_map(|f| (0..pairs.len()).map(move |p| (f, p))).collect();
    cases.sort_by(|a, b| pairs[b.1].distance_m.total_cmp(&pairs[a.1].distance_m).then(a.cmp(b)));
    let results: Vec<((usize, usize), anyhow::Result<CaseResult>)> = cases
        .par_iter()
        .with_max_len(1)
        .map(|&(f, p)| {
            let (name, world) = &worlds[f];
            let graph = CellGraph::new(&world.scenes[0], &world.model);
            bar.set_message(format!("{name} {}", pairs[p].name));
            let r = plan_case(&out, world, &graph, name, pairs[p], !args.no_pareto);
            bar.inc(1);
            ((f, p), r)
        })
        .collect();
    bar.finish_and_clear();
    let mut results = results;
    results.sort_by_key(|r| r.0);
    let mut rows = Vec::new();
    for (_, r) in results {
        rows.push(r?);
    }
    write_tables(&out, &rows, &cfg.energy, &inputs)?;
    staging.commit()?;
    eprintln!(
        "baselines: {} fields × {} pairs in {:.1} s → {}",
        winds.len(),
        pairs.len(),
        started.elapsed().as_secs_f64(),
        args.out.display()
    );
    Ok(())
}

fn wind_files(args: &Args) -> anyhow::Result<Vec<PathBuf>> {
    if !args.wind.is_empty() {
        return args.wind.iter().map(|w| super::args::resolve_wind(w, &args.winds)).collect();
    }
    let mut v: Vec<PathBuf> = std::fs::read_dir(&args.winds)
        .with_context(|| format!("listing wind assets in {} (run `make winds` first)", args.winds.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "h5"))
        .collect();
    v.sort();
    if v.is_empty() {
        return Err(super::exit::no_input(format!("no *.h5 wind assets in {}", args.winds.display())));
    }
    Ok(v)
}

fn plan_case(
    out: &Path,
    world: &World,
    graph: &CellGraph<'_>,
    field: &str,
    p: &teevtol::city::OdPair,
    pareto: bool,
) -> anyhow::Result<CaseResult> {
    let t0 = Instant::now();
    let grid = world.grid();
    let (o, d) = (grid.index(p.origin), grid.index(p.dest));
    let unreachable =
        || anyhow::anyhow!("{field} {}: destination {:?} unreachable from {:?}", p.name, p.dest, p.origin);
    let pe = shortest_path(graph, Objective::Energy, o, d).ok_or_else(unreachable)?;
    // The lexicographic time optimum: least energy among the time-optimal
    // paths (plain Dijkstra-time returns an arbitrary one of many ties).
    let pt = lexicographic_time_path(graph, o, d).ok_or_else(unreachable)?;
    let stem = format!("{field}_{}", p.name);
    let mut files = Vec::new();
    for (obj, path) in [("energy", &pe), ("time", &pt)] {
        files.extend(write_path(out, &stem, obj, path, world, field, &p.name)?);
    }
    let (mut min_e, mut n_pareto) = (None, None);
    if pareto {
        let front = pareto_front(graph, o, d);
        let mut csv = String::from("energy_j,time_s,energy_kj,moves\n");
        for q in &front.points {
            let _ =
                writeln!(csv, "{},{},{},{}", q.energy_j, q.time_s, q.energy_j * 1e-3, q.path.actions.len());
        }
        let rel = format!("pareto/{stem}.csv");
        write_atomic(&out.join(&rel), csv.as_bytes()).with_context(|| format!("writing {rel}"))?;
        files.push(rel);
        min_e = front.points.last().map(|q| q.energy_j * 1e-3);
        n_pareto = Some(front.points.len());
    }
    Ok(CaseResult {
        field: field.to_owned(),
        od: p.name.clone(),
        class: serde_json::to_value(p.class)?.as_str().unwrap_or_default().to_owned(),
        origin: p.origin,
        dest: p.dest,
        distance_m: p.distance_m,
        energy_opt_energy_kj: pe.energy_j() * 1e-3,
        energy_opt_time_s: pe.time_s(),
        energy_opt_moves: pe.actions.len(),
        time_opt_time_s: pt.time_s(),
        time_opt_energy_kj: pt.energy_j() * 1e-3,
        time_opt_moves: pt.actions.len(),
        energy_opt_capped_moves: pe.capped_moves,
        time_opt_capped_moves: pt.capped_moves,
        time_opt_min_energy_kj: min_e,
        pareto_points: n_pareto,
        files,
        seconds: t0.elapsed().as_secs_f64(),
    })
}

fn write_path(
    out: &Path,
    stem: &str,
    obj: &str,
    path: &PlannedPath,
    world: &World,
    field: &str,
    od: &str,
) -> anyhow::Result<Vec<String>> {
    let grid = world.grid();
    let json_rel = format!("paths/{stem}_{obj}.json");
    let doc = path_json(&path.record, grid, field, od, &format!("dijkstra-{obj}"));
    write_atomic(&out.join(&json_rel), serde_json::to_string(&doc)?.as_bytes())
        .with_context(|| format!("writing {json_rel}"))?;
    let vtk_rel = format!("vtk/{stem}_{obj}.vtp");
    let title = format!("teevtol dijkstra-{obj} path {field} {od}");
    super::export::write_path_vtp(&out.join(&vtk_rel), &path.record, &world.scenes[0], &world.model, &title)?;
    Ok(vec![json_rel, vtk_rel])
}

/// Horizontal wind slice at layer `k` for the plots: speed, u, v, solid.
fn write_slice(dir: &Path, name: &str, field: &teevtol::wind::WindField, k: usize) -> anyhow::Result<()> {
    let g = &field.grid;
    let [nx, ny, _] = g.shape;
    let idx = |i, j| g.index([i, j, k]);
    let take = |f: &dyn Fn(usize) -> f32| -> Vec<f32> {
        (0..ny).flat_map(|j| (0..nx).map(move |i| (i, j))).map(|(i, j)| f(idx(i, j))).collect()
    };
    let doc = json!({
        "field": name, "k": k, "z_m": g.centre([0, 0, k])[2], "grid": g,
        "u": take(&|c| field.u[c]), "v": take(&|c| field.v[c]),
        "solid": take(&|c| field.solid[c] as f32),
    });
    let path = dir.join(format!("{name}.json"));
    write_atomic(&path, serde_json::to_string(&doc)?.as_bytes())
        .with_context(|| format!("writing {}", path.display()))
}

fn write_tables(
    out: &Path,
    rows: &[CaseResult],
    energy: &teevtol::flight::EnergyConfig,
    inputs: &serde_json::Value,
) -> anyhow::Result<()> {
    let mut csv = String::from(
        "field,od,class,distance_m,dijkstra_energy_kj,dijkstra_energy_time_s,dijkstra_time_s,dijkstra_time_energy_kj,\
         time_optimal_min_energy_kj,pareto_points,energy_path_moves,time_path_moves,\
         energy_path_capped_moves,time_path_capped_moves\n",
    );
    let opt = |v: Option<f64>| v.map(|x| format!("{x:.4}")).unwrap_or_default();
    for r in rows {
        let _ = writeln!(
            csv,
            "{},{},{},{:.1},{:.4},{:.4},{:.4},{:.4},{},{},{},{},{},{}",
            r.field,
            r.od,
            r.class,
            r.distance_m,
            r.energy_opt_energy_kj,
            r.energy_opt_time_s,
            r.time_opt_time_s,
            r.time_opt_energy_kj,
            opt(r.time_opt_min_energy_kj),
            r.pareto_points.map(|n| n.to_string()).unwrap_or_default(),
            r.energy_opt_moves,
            r.time_opt_moves,
            r.energy_opt_capped_moves,
            r.time_opt_capped_moves
        );
    }
    write_atomic(&out.join("baselines.csv"), csv.as_bytes()).context("writing baselines.csv")?;
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# Dijkstra baselines\n\nEnergy model: {} mode, M = {} kg, V_g = {} m/s, calm cruise {:.0} W \
         (`teevtol config show`). Dijkstra-energy minimises energy (its time shown beside it); \
         Dijkstra-time minimises time (its energy beside it; ties among time-optimal paths are broken \
         arbitrarily, the Pareto column gives the least energy among them).\n",
        serde_json::to_value(energy.mode)?.as_str().unwrap_or_default(),
        energy.mass_kg,
        energy.ground_speed_m_s,
        energy.calm_cruise_power_w()
    );
    let _ = writeln!(
        md,
        "| Field | OD | Class | Dijkstra-energy (kJ) | its time (s) | Dijkstra-time (s) | its energy (kJ) | \
         min energy at min time (kJ) | Pareto points | capped moves (energy / time path) |\n\
         |---|---|---|---:|---:|---:|---:|---:|---:|---:|"
    );
    for r in rows {
        let _ = writeln!(
            md,
            "| {} | {} | {} | {:.2} | {:.2} | {:.2} | {:.2} | {} | {} | {} / {} |",
            r.field,
            r.od,
            r.class,
            r.energy_opt_energy_kj,
            r.energy_opt_time_s,
            r.time_opt_time_s,
            r.time_opt_energy_kj,
            r.time_opt_min_energy_kj.map(|x| format!("{x:.2}")).unwrap_or_else(|| "–".into()),
            r.pareto_points.map(|n| n.to_string()).unwrap_or_else(|| "–".into()),
            r.energy_opt_capped_moves,
            r.time_opt_capped_moves,
        );
    }
    write_atomic(&out.join("baselines.md"), md.as_bytes()).context("writing baselines.md")?;
    let summary = json!({
        "schema": "teevtol-baselines/1",
        "generator": format!("teevtol {}", env!("CARGO_PKG_VERSION")),
        "inputs": inputs,
        "energy": energy,
        "cases": rows,
    });
    write_atomic(&out.join("summary.json"), serde_json::to_string_pretty(&summary)?.as_bytes())
        .context("writing summary.json")?;
    Ok(())
}
