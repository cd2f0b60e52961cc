//! `teevtol cases`: write the shared mesh case and one OpenFOAM case per wind
//! condition from the city OBJ.

use std::path::PathBuf;

use anyhow::Context;
use teevtol::foam::{CaseSet, Condition, Inflow, Preset, Surface};

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(flatten)]
    pub city: CityArgs,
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
    #[command(flatten)]
    pub inflow: InflowArgs,
}

/// The city inputs `cases` and `winds` share: the OBJ and the asset grid.
#[derive(clap::Args, Debug, Clone)]
pub struct CityArgs {
    /// City geometry (closed building solids, metres, z up, ground at z = 0).
    #[arg(long, default_value = "assets/city/helsinki.obj")]
    pub obj: PathBuf,
    /// Asset voxel grid (JSON `Grid`); the domain is widened to contain it.
    /// Default: the city's shipped grid, `<obj stem>.grid.json` next to the OBJ.
    #[arg(long)]
    pub grid: Option<PathBuf>,
}

impl CityArgs {
    /// The grid file a command uses: the one given, else the city's shipped
    /// grid next to the OBJ (`helsinki.obj` -> `helsinki.grid.json`, what
    /// `teevtol city` writes), so that a plain command makes assets on the
    /// grid every consumer expects. `None` when neither exists.
    pub fn grid_file(&self) -> Option<PathBuf> {
        if let Some(g) = &self.grid {
            return Some(g.clone());
        }
        let stem = self.obj.file_stem()?.to_string_lossy().into_owned();
        let sibling = self.obj.with_file_name(format!("{stem}.grid.json"));
        sibling.is_file().then_some(sibling)
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum InflowKind {
    /// The paper's uniform inlet.
    Uniform,
    /// Neutral atmospheric boundary layer (log law, rough ground with the same z0).
    Abl,
}

/// The inlet profile options `cases` and `winds` share.
#[derive(clap::Args, Debug, Clone, Copy)]
pub struct InflowArgs {
    /// Inlet profile: uniform (the paper's, default) or abl.
    #[arg(long, value_enum, default_value = "uniform")]
    pub inflow: InflowKind,
    /// Aerodynamic roughness length z0 (m) of the ABL profile and the ground (with --inflow abl).
    #[arg(long, default_value_t = 0.5, value_parser = positive_metres)]
    pub z0: f64,
    /// Height (m) at which the ABL profile has the condition's speed (with --inflow abl).
    #[arg(long, default_value_t = 10.0, value_parser = positive_metres)]
    pub zref: f64,
}

impl InflowArgs {
    pub fn inflow(&self) -> Inflow {
        match self.inflow {
            InflowKind::Uniform => Inflow::Uniform,
            InflowKind::Abl => Inflow::Abl { z0_m: self.z0, zref_m: self.zref },
        }
    }
}

/// Parses a length in metres that must be finite and positive.
pub fn positive_metres(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        Ok(v) => Err(format!("expected a finite length > 0 m, found {v}")),
        Err(e) => Err(format!("expected a length in metres: {e}")),
    }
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
    inflow: Inflow,
) -> anyhow::Result<(CaseSet, Surface, Option<teevtol::Grid>)> {
    let surface = Surface::load_obj(obj)?;
    let sha = teevtol::util::sha256_file(obj).with_context(|| format!("hashing {}", obj.display()))?;
    let grid = match grid {
        Some(p) => Some(read_grid(p)?),
        None => None,
    };
    let cs = CaseSet::new(&surface, sha, grid.as_ref(), preset, np)?.with_inflow(inflow);
    if let Inflow::Abl { z0_m, .. } = inflow {
        let first = cs.domain.background_cell_m()[2] / 2f64.powi(cs.params.region_level as i32) / 2.0;
        if z0_m >= first {
            anyhow::bail!(
                "--z0 {z0_m} m: expected a roughness length below the first cell centre height ({first:.2} m) \
                 of the {} preset (Blocken et al. 2007)",
                preset.name()
            );
        }
    }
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
    let grid = args.city.grid_file();
    match (&grid, &args.city.grid) {
        (Some(g), None) => eprintln!("grid: {} (the city's shipped grid)", g.display()),
        (None, _) => eprintln!(
            "grid: none given and no <stem>.grid.json next to {}; the domain is sized from the city alone",
            args.city.obj.display()
        ),
        _ => {}
    }
    let (cs, surface, _) =
        load_case_set(&args.city.obj, grid.as_deref(), args.preset, args.np, args.inflow.inflow())?;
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
