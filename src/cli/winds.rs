//! `teevtol winds`: mesh once, solve every condition with the convergence
//! gate, parse, resample and write `assets/winds/<NAME>.h5`. Resumable.

use std::path::{Path, PathBuf};

use anyhow::Context;
use std::collections::HashMap;
use std::sync::Mutex;

use indicatif::{MultiProgress, ProgressBar, ProgressStyle};
use teevtol::foam::winds::{run_winds, ConditionResult, WindsEvent, WindsJob};
use teevtol::foam::{Condition, Preset, Surface};
use teevtol::wind::{Compression, WriteOptions};
use teevtol::Grid;

use super::cases::{load_case_set, parse_conditions, CityArgs, InflowArgs};

#[derive(clap::Args, Debug)]
pub struct Args {
    // The OBJ is meshed for the cases and voxelised for the solid mask.
    #[command(flatten)]
    pub city: CityArgs,
    /// Voxel size (m) of a grid derived from the city's bounding box; only used when
    /// neither --grid nor a shipped grid next to the OBJ exists.
    #[arg(long, default_value_t = 10.0, value_parser = super::args::spacing_m)]
    pub spacing: f64,
    /// Mesh/solver preset (coarse = the shipped assets).
    #[arg(long, value_enum, default_value = "coarse")]
    pub preset: Preset,
    /// Root of the OpenFOAM cases: `<cases>/mesh` plus one folder per condition.
    #[arg(long, default_value = "openfoam_cases")]
    pub cases: PathBuf,
    /// Folder the wind assets (`<NAME>.h5`) are written to.
    #[arg(long, default_value = "assets/winds")]
    pub out: PathBuf,
    /// Conditions (D090-S08 or D90-8), comma separated; default all 20 in shipping order.
    #[arg(long, value_delimiter = ',')]
    pub conditions: Vec<String>,
    /// Cases solved at once.
    #[arg(long, default_value_t = 2)]
    pub jobs: usize,
    /// MPI ranks per case (hierarchical decomposition); 1 = serial.
    #[arg(long, default_value_t = 1)]
    pub np: usize,
    /// Start every condition from a uniform field instead of the previous speed's result.
    #[arg(long)]
    pub no_warm_start: bool,
    /// Asset compression: deflate[:L] (default, readable everywhere), zstd[:L], blosclz[:L], none.
    #[arg(long, default_value = "deflate:4")]
    pub compression: Compression,
    /// Only build (or check) the shared mesh, then stop.
    #[arg(long)]
    pub mesh_only: bool,
    /// Instead of running, write a Slurm job-array script (one task per direction,
    /// its speeds solved in order so each warm-starts from the previous) to this file.
    #[arg(long)]
    pub slurm: Option<PathBuf>,
    #[command(flatten)]
    pub inflow: InflowArgs,
    /// Solve nothing: rewrite the metadata of the finished assets in --out (CF names, the
    /// city's lon/lat grid mapping, inflow, blockage, margins, --mesh-uncertainty) to what
    /// this version writes. Refuses an asset made from other inputs; the arrays stay as they are.
    #[arg(long)]
    pub refresh_metadata: bool,
    /// JSON `{"attrs": {name: text}}` of measured mesh-uncertainty attributes recorded in
    /// every asset written or refreshed (openfoam_cases/mesh_uncertainty.json for the shipped ones).
    #[arg(long)]
    pub mesh_uncertainty: Option<PathBuf>,
}

/// Recorded in every asset: the solid voxels are the city stage's mask.
pub const SOLID_SOURCE: &str = "teevtol::city::solid_mask of the city OBJ";

/// The grid the assets use: given, or the city's footprint at `spacing`
/// from the ground to 1.5 × the tallest building.
pub fn asset_grid(surface: &Surface, grid: Option<&Path>, spacing: f64) -> anyhow::Result<Grid> {
    if let Some(p) = grid {
        return super::cases::read_grid(p);
    }
    let origin = [surface.min[0] - spacing, surface.min[1] - spacing, 0.0];
    let shape = [
        ((surface.max[0] - surface.min[0]) / spacing).ceil() as usize + 2,
        ((surface.max[1] - surface.min[1]) / spacing).ceil() as usize + 2,
        ((1.5 * surface.max[2]) / spacing).ceil() as usize,
    ];
    Ok(Grid { origin, spacing: [spacing; 3], shape })
}

pub fn run(args: Args) -> anyhow::Result<()> {
    install_stop_handler();
    let conds = parse_conditions(&args.conditions)?;
    if let Some(script) = &args.slurm {
        return write_slurm(script, &args, &conds);
    }
    let grid_file = args.city.grid_file();
    let (cs, surface, grid) =
        load_case_set(&args.city.obj, grid_file.as_deref(), args.preset, args.np, args.inflow.inflow())?;
    let grid = match grid {
        Some(g) => {
            if args.city.grid.is_none() {
                eprintln!(
                    "grid: {} (the city's shipped grid)",
                    grid_file.as_deref().unwrap_or(Path::new("")).display()
                );
            }
            g
        }
        None => {
            let g = asset_grid(&surface, None, args.spacing)?;
            eprintln!(
                "grid: no --grid and no <stem>.grid.json next to {}; derived {:?} voxels of {} m \
                 (not the grid of any shipped OD set)",
                args.city.obj.display(),
                g.shape,
                args.spacing
            );
            g
        }
    };
    super::args::check_voxels(&grid, &format!("the asset grid of {}", args.city.obj.display()))?;
    let uncertainty = match &args.mesh_uncertainty {
        Some(p) => super::winds_metadata::read_uncertainty(p)?,
        None => Default::default(),
    };
    if args.refresh_metadata {
        let refresh = super::winds_metadata::Refresh {
            cases: &cs,
            solid_source: SOLID_SOURCE,
            assets: &args.out,
            frame: city_frame(grid_file.as_deref()),
            uncertainty,
        };
        for c in &conds {
            let p = refresh.one(c)?;
            println!("{}: metadata refreshed ({})", c.name(), p.display());
        }
        return Ok(());
    }
    if args.mesh_only {
        let n = teevtol::foam::winds::ensure_mesh(&cs, &surface, &args.cases)?;
        println!("shared mesh {}/mesh: {n} cells", args.cases.display());
        return Ok(());
    }
    let city = teevtol::city::CityMesh::load_obj(&args.city.obj)
        .with_context(|| format!("loading {} for the solid mask", args.city.obj.display()))?;
    let solid = teevtol::city::solid_mask(&city, &grid);
    let job = WindsJob {
        cases: &cs,
        surface: &surface,
        grid,
        solid,
        solid_source: SOLID_SOURCE.into(),
        root: args.cases.clone(),
        assets: args.out.clone(),
        conditions: conds,
        jobs: args.jobs,
        warm_start: !args.no_warm_start,
        write: WriteOptions {
            compression: args.compression,
            frame: city_frame(grid_file.as_deref()),
            extra_attrs: uncertainty,
            ..Default::default()
        },
    };
    let bars = Bars::new();
    let outcome = run_winds(&job, &|e| bars.draw(e));
    bars.total.finish_and_clear();
    let results = match (outcome, teevtol::foam::stop::requested()) {
        (Ok(r), _) => r,
        // Interrupted before any condition (while meshing): nothing was kept.
        (Err(_), Some(_)) => Vec::new(),
        (Err(e), None) => return Err(e).context("running the wind stage"),
    };
    let count = |f: fn(&ConditionResult) -> bool| results.iter().filter(|(_, r)| f(r)).count();
    let failed = count(|r| matches!(r, ConditionResult::Failed { .. }));
    for (c, r) in &results {
        println!("{c}: {}", teevtol::foam::winds::describe(r));
    }
    if let Some(sig) = teevtol::foam::stop::requested() {
        let kept: Vec<String> = results
            .iter()
            .filter(|(_, r)| matches!(r, ConditionResult::Written { .. } | ConditionResult::Skipped { .. }))
            .map(|(c, _)| c.name())
            .collect();
        let stopped: Vec<String> = results
            .iter()
            .filter(|(_, r)| matches!(r, ConditionResult::Interrupted))
            .map(|(c, _)| c.name())
            .collect();
        let not_started = job.conditions.len() - results.len();
        eprintln!(
            "interrupted by {}: kept {} finished asset(s) in {} [{}]; stopped {} solve(s) [{}] (solvers ended, \
             partial results removed, no asset written); {not_started} condition(s) not started. \
             Run the same command again to resume: finished conditions are not redone.",
            if sig == libc::SIGTERM { "SIGTERM" } else { "SIGINT" },
            kept.len(),
            args.out.display(),
            kept.join(" "),
            stopped.len(),
            stopped.join(" ")
        );
        std::process::exit(128 + sig);
    }
    if failed > 0 {
        anyhow::bail!(
            "{failed} of {} conditions did not converge; see the logs under {}",
            results.len(),
            args.cases.display()
        );
    }
    Ok(())
}

extern "C" fn on_stop_signal(sig: libc::c_int) {
    teevtol::foam::stop::request(sig);
}

/// SIGINT and SIGTERM end the child solvers and let `run` say what was kept.
fn install_stop_handler() {
    // SAFETY: the handler only calls the async-signal-safe `stop::request`.
    unsafe {
        let mut sa: libc::sigaction = std::mem::zeroed();
        sa.sa_sigaction = on_stop_signal as *const () as usize;
        libc::sigemptyset(&mut sa.sa_mask);
        for sig in [libc::SIGINT, libc::SIGTERM] {
            libc::sigaction(sig, &sa, std::ptr::null_mut());
        }
    }
}

/// Progress of the wind stage: one bar per condition in flight and plain
/// timestamped lines (so a nohup log shows progress too).
struct Bars {
    mp: MultiProgress,
    total: ProgressBar,
    per: Mutex<HashMap<Condition, ProgressBar>>,
}

fn style(template: &str) -> ProgressStyle {
    ProgressStyle::with_template(template).unwrap_or_else(|_| ProgressStyle::default_bar())
}

fn now() -> String {
    chrono::Utc::now().format("%H:%M:%S").to_string()
}

impl Bars {
    fn new() -> Bars {
        let mp = MultiProgress::new();
        let total = mp.add(ProgressBar::new_spinner());
        total.set_style(style("{prefix:>10} {spinner} {pos} conditions done {elapsed_precise}"));
        total.set_prefix("winds");
        Bars { mp, total, per: Mutex::new(HashMap::new()) }
    }

    fn line(&self, text: String) {
        self.mp.suspend(|| eprintln!("{} {text}", now()));
    }

    fn draw(&self, e: WindsEvent<'_>) {
        let mut per = self.per.lock().unwrap_or_else(|e| e.into_inner());
        match e {
            WindsEvent::Meshing => self.line("meshing the shared mesh (blockMesh, snappyHexMesh)".into()),
            WindsEvent::Meshed { cells } => self.line(format!("shared mesh: {cells} cells")),
            WindsEvent::Solving { condition, warm_from, max_iterations } => {
                self.line(format!(
                    "{condition}: solving{}",
                    warm_from.map(|w| format!(" (warm start from {w})")).unwrap_or_default()
                ));
                let bar = self.mp.add(ProgressBar::new(max_iterations as u64));
                bar.set_style(style("{prefix:>10} [{bar:30}] {pos:>5}/{len} it {elapsed_precise} {msg}"));
                bar.set_prefix(condition.name());
                per.insert(condition, bar);
            }
            WindsEvent::Iteration { condition, iteration, note } => {
                if let Some(bar) = per.get(&condition) {
                    bar.set_position(iteration.time);
                    let r = |f: &str| iteration.residuals.get(f).copied().unwrap_or(f64::NAN);
                    bar.set_message(format!(
                        "Ux {:.1e} Uy {:.1e} p {:.1e} k {:.1e} eps {:.1e} {note}",
                        r("Ux"),
                        r("Uy"),
                        r("p"),
                        r("k"),
                        r("epsilon"),
                    ));
                }
            }
            WindsEvent::Note { condition, message } => self.line(format!("{condition}: {message}")),
            WindsEvent::Finished { condition, result } => {
                if let Some(bar) = per.remove(&condition) {
                    bar.finish_and_clear();
                    self.mp.remove(&bar);
                }
                self.total.inc(1);
                self.line(format!("{condition}: {}", teevtol::foam::winds::describe(result)));
            }
        }
    }
}

/// Groups conditions by direction, each group's speeds ascending: one Slurm
/// array task per group solves them in order, so every later speed
/// warm-starts from the one before (as a local `--jobs 1` run does).
pub fn slurm_groups(conds: &[Condition]) -> Vec<Vec<Condition>> {
    let mut by_dir: std::collections::BTreeMap<u32, Vec<Condition>> = Default::default();
    for c in conds {
        by_dir.entry(c.direction_deg).or_default().push(*c);
    }
    by_dir
        .into_values()
        .map(|mut v| {
            v.sort_by_key(|c| c.speed_ms);
            v.dedup();
            v
        })
        .collect()
}

fn write_slurm(script: &Path, args: &Args, conds: &[Condition]) -> anyhow::Result<()> {
    let groups = slurm_groups(conds);
    let np = args.np.max(1);
    // The same grid a local run uses: given, or the city's shipped one.
    let grid = args.city.grid_file().map(|g| format!(" --grid {}", g.display())).unwrap_or_default();
    let inflow = match args.inflow.inflow() {
        teevtol::foam::Inflow::Uniform => String::new(),
        teevtol::foam::Inflow::Abl { z0_m, zref_m } => format!(" --inflow abl --z0 {z0_m} --zref {zref_m}"),
    };
    let tasks: Vec<String> =
        groups.iter().map(|g| g.iter().map(|c| c.name()).collect::<Vec<_>>().join(",")).collect();
    let text = format!(
        "#!/bin/bash\n\
# Slurm job array written by `teevtol winds --slurm`: one task per wind direction;\n\
# a task solves its speeds in ascending order, each warm-started from the one before,\n\
# each an MPI run of {np} ranks (hierarchical decomposition; scotch is not needed).\n\
# Submit from the repository root with `teevtol` on PATH:  sbatch {script}\n\
# The first task to take the lock builds the shared mesh; the others wait for it and reuse it.\n\
# Results resume like `teevtol winds`: finished conditions are skipped.\n\
#SBATCH --job-name=teevtol-winds\n\
#SBATCH --array=0-{last}\n\
#SBATCH --ntasks={np}\n\
#SBATCH --time=24:00:00\n\
#SBATCH --output=slurm-teevtol-%A_%a.log\n\
set -euo pipefail\n\
export WM_PROJECT_DIR=\"${{WM_PROJECT_DIR:-/usr/share/openfoam}}\"\n\
TASKS=({tasks})\n\
ARGS=\"--obj {obj}{grid} --preset {preset} --cases {cases} --out {out} --np {np} --jobs 1 --compression {comp}{inflow}\"\n\
mkdir -p {cases}\n\
flock {cases}/.mesh.lock teevtol winds $ARGS --mesh-only\n\
exec teevtol winds $ARGS --conditions \"${{TASKS[$SLURM_ARRAY_TASK_ID]}}\"\n",
        script = script.display(),
        last = tasks.len().saturating_sub(1),
        tasks = tasks.join(" "),
        obj = args.city.obj.display(),
        preset = args.preset.name(),
        cases = args.cases.display(),
        out = args.out.display(),
        comp = args.compression,
    );
    teevtol::util::write_atomic(script, text.as_bytes())
        .with_context(|| format!("writing {}", script.display()))?;
    println!(
        "wrote {} ({} array tasks, one per direction, {} conditions, {np} MPI ranks each)",
        script.display(),
        tasks.len(),
        conds.len()
    );
    Ok(())
}

/// The city's local frame (lon/lat of the origin) from a city grid.json, written into assets as their
/// CF grid mapping. A bare grid JSON (no `frame`) is valid input and gives none.
pub(crate) fn city_frame(grid_json: Option<&Path>) -> Option<teevtol::city::LocalFrame> {
    teevtol::city::CityGridFile::load(grid_json?).ok()?.frame
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn city_frame_comes_from_a_city_grid_only() {
        let city = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/city/helsinki.grid.json");
        assert!(city_frame(Some(&city)).is_some(), "the shipped city grid carries its lon/lat frame");
        assert!(city_frame(None).is_none());
        let dir = tempfile::tempdir().unwrap();
        let bare = dir.path().join("grid.json");
        std::fs::write(&bare, r#"{"origin":[0,0,0],"spacing":[10,10,10],"shape":[4,4,4]}"#).unwrap();
        assert!(city_frame(Some(&bare)).is_none());
    }
}
