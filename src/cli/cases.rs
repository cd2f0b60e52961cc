//! `teevtol cases`: write the shared mesh case and one OpenFOAM case per wind
//! condition from the city OBJ.

use std::path::PathBuf;

use anyhow::Context;
use teevtol::foam::{CaseSet, Condition, Preset, Surface};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// City geometry (closed building solids, metres, z up, ground at z = 0).
    #[arg(long, default_value = "assets/city/helsinki.obj")]
    pub obj: PathBuf,
    /// Asset voxel grid (JSON `Grid`); the domain is widened to contain it.
    #[arg(long)]
    pub grid: Option<PathBuf>,
    /// Mesh/solver preset (coarse = the shipped assets).
    #[arg(long, value_enum, default_value = "coarse")]
    pub preset: Preset,
    /// Output root: `<out>/mesh` plus `<out>/<NAME>` per condition.
    #[arg(long, default_value = "openfoam_cases")]
    pub out: PathBuf,
    /// Conditions (D090-S08 or the paper's D90-8), comma separated; default all 20.
    #[arg(long, value_delimiter = ',')]
    pub conditions: Vec<String>,
    /// MPI ranks written into decomposeParDict and the Allrun default.
    #[arg(long, default_value_t = 1)]
    pub np: usize,
}

/// Parses condition names (or all 20 in shipping order when empty).
pub fn parse_conditions(names: &[String]) -> anyhow::Result<Vec<Condition>> {
    if names.is_empty() {
        return Ok(Condition::shipping_order());
    }
    names.iter().map(|s| Condition::parse(s).map_err(anyhow::Error::from)).collect()
}

/// Loads the OBJ and grid and builds the case set both `cases` and `winds` use.
pub fn load_case_set(
    obj: &std::path::Path,
    grid: Option<&std::path::Path>,
    preset: Preset,
    np: usize,
) -> anyhow::Result<(CaseSet, Surface, Option<teevtol::Grid>)> {
    let surface = Surface::load_obj(obj)?;
    let sha = teevtol::util::sha256_file(obj).with_context(|| format!("hashing {}", obj.display()))?;
    let grid = match grid {
        Some(p) => Some(read_grid(p)?),
        None => None,
    };
    let cs = CaseSet::new(&surface, sha, grid.as_ref(), preset, np)?;
    Ok((cs, surface, grid))
}

/// Reads a grid JSON: either a bare `Grid` or an object with a `grid` member.
pub fn read_grid(p: &std::path::Path) -> anyhow::Result<teevtol::Grid> {
    let text = std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
    let v: serde_json::Value =
        serde_json::from_str(&text).with_context(|| format!("parsing {}", p.display()))?;
    let g = if v.get("origin").is_some() { v } else { v.get("grid").cloned().unwrap_or(v) };
    serde_json::from_value(g)
        .with_context(|| format!("{}: expected a grid with origin, spacing and shape", p.display()))
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let conds = parse_conditions(&args.conditions)?;
    let (cs, surface, _) = load_case_set(&args.obj, args.grid.as_deref(), args.preset, args.np)?;
    cs.write_all(&args.out, &surface, &conds)?;
    let d = &cs.domain;
    println!(
        "wrote {} cases + {}/mesh: domain {:?}..{:?} m, background {:?} cells ({} total), H_max {:.1} m, {} probes",
        conds.len(),
        args.out.display(),
        d.min,
        d.max,
        d.n_cells,
        d.n_cells.iter().product::<usize>(),
        d.h_max,
        d.probes.len()
    );
    Ok(())
}
