//! `teevtol winds`: mesh once, solve every condition with the convergence
//! gate, parse, resample and write `assets/winds/<NAME>.h5`. Resumable.

use std::path::{Path, PathBuf};

use anyhow::Context;
use indicatif::MultiProgress;
use teevtol::foam::winds::{run_winds, ConditionResult, WindsJob};
use teevtol::foam::{Condition, Preset, Surface};
use teevtol::wind::{Compression, WriteOptions};
use teevtol::Grid;

use super::cases::{load_case_set, parse_conditions};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// City geometry (closed building solids, metres, z up) meshed and voxelised for the solid mask.
    #[arg(long, default_value = "assets/city/helsinki.obj")]
    pub obj: PathBuf,
    /// Asset voxel grid JSON; default: the city's bounding box at --spacing.
    #[arg(long)]
    pub grid: Option<PathBuf>,
    /// Voxel size (m) of the derived grid when --grid is not given.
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
    /// Instead of running, write a Slurm job-array script (one task per condition) to this file.
    #[arg(long)]
    pub slurm: Option<PathBuf>,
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
    let conds = parse_conditions(&args.conditions)?;
    if let Some(script) = &args.slurm {
        return write_slurm(script, &args, &conds);
    }
    let (cs, surface, grid) = load_case_set(&args.obj, args.grid.as_deref(), args.preset, args.np)?;
    let grid = match grid {
        Some(g) => g,
        None => asset_grid(&surface, None, args.spacing)?,
    };
    super::args::check_voxels(&grid, &format!("the asset grid of {}", args.obj.display()))?;
    if args.mesh_only {
        let n = teevtol::foam::winds::ensure_mesh(&cs, &surface, &args.cases)?;
        println!("shared mesh {}/mesh: {n} cells", args.cases.display());
        return Ok(());
    }
    let city = teevtol::city::CityMesh::load_obj(&args.obj)
        .with_context(|| format!("loading {} for the solid mask", args.obj.display()))?;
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
        write: WriteOptions { compression: args.compression, ..Default::default() },
    };
    let mp = MultiProgress::new();
    let results = run_winds(&job, &mp).context("running the wind stage")?;
    let mut failed = 0;
    for (c, r) in &results {
        if matches!(r, ConditionResult::Failed { .. }) {
            failed += 1;
        }
        println!("{c}: {}", teevtol::foam::winds::describe(r));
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

fn write_slurm(script: &Path, args: &Args, conds: &[Condition]) -> anyhow::Result<()> {
    let names: Vec<String> = conds.iter().map(|c| c.name()).collect();
    let np = args.np.max(1);
    let grid = args.grid.as_ref().map(|g| format!(" --grid {}", g.display())).unwrap_or_default();
    let text = format!(
        "#!/bin/bash\n\
# Slurm job array written by `teevtol winds --slurm`: one task per wind condition,\n\
# each an MPI run of {np} ranks (hierarchical decomposition; scotch is not needed).\n\
# Submit from the repository root with `teevtol` on PATH:  sbatch {script}\n\
# The first task to take the lock builds the shared mesh; the others reuse it.\n\
# Results resume like `teevtol winds`: finished conditions are skipped.\n\
#SBATCH --job-name=teevtol-winds\n\
#SBATCH --array=0-{last}\n\
#SBATCH --ntasks={np}\n\
#SBATCH --time=24:00:00\n\
#SBATCH --output=slurm-teevtol-%A_%a.log\n\
set -euo pipefail\n\
export WM_PROJECT_DIR=\"${{WM_PROJECT_DIR:-/usr/share/openfoam}}\"\n\
CONDITIONS=({conds})\n\
ARGS=\"--obj {obj}{grid} --preset {preset} --cases {cases} --out {out} --np {np} --jobs 1 --compression {comp}\"\n\
mkdir -p {cases}\n\
flock {cases}/.mesh.lock teevtol winds $ARGS --mesh-only\n\
exec teevtol winds $ARGS --conditions \"${{CONDITIONS[$SLURM_ARRAY_TASK_ID]}}\"\n",
        script = script.display(),
        last = names.len().saturating_sub(1),
        conds = names.join(" "),
        obj = args.obj.display(),
        preset = args.preset.name(),
        cases = args.cases.display(),
        out = args.out.display(),
        comp = args.compression,
    );
    teevtol::util::write_atomic(script, text.as_bytes())
        .with_context(|| format!("writing {}", script.display()))?;
    println!("wrote {} ({} tasks, {np} MPI ranks each)", script.display(), names.len());
    Ok(())
}
