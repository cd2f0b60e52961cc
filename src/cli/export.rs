//! `teevtol export vti FILE.h5|NAME [--out FILE.vti]`: a wind asset as VTK
//! XML ImageData for ParaView; and the one writer of path `.vtp` files that
//! `baselines` and `eval --vtk` share.

use std::path::{Path, PathBuf};

use anyhow::Context;
use teevtol::flight::{EnergyModel, PathRecord, Scene};

use super::exit::{Exit, Fail};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Output format (only `vti`: VTK XML ImageData with cell data U, k, epsilon, solid).
    #[arg(value_parser = ["vti"])]
    pub format: String,
    /// A `teevtol-wind/1` asset, or a condition name (D090-S08, the paper's D90-8) looked up in --winds-dir.
    pub file: String,
    /// Folder where condition names are looked up.
    #[arg(long, default_value = super::args::WINDS_DIR)]
    pub winds_dir: PathBuf,
    /// Output path (default: the input with a .vti extension).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let path = super::args::resolve_wind(&args.file, &args.winds_dir)?;
    let f = teevtol::wind::read_asset(&path).with_context(|| format!("reading {}", path.display()))?;
    let out = args.out.unwrap_or_else(|| path.with_extension("vti"));
    teevtol::wind::write_vti(&out, &f).map_err(|e| cant_create(&out, &e))?;
    println!("wrote {} ({:?} cells)", out.display(), f.grid.shape);
    Ok(())
}

fn cant_create(out: &Path, e: &dyn std::fmt::Display) -> anyhow::Error {
    Fail { kind: Exit::CantCreate, msg: format!("writing {}: {e}", out.display()) }.into()
}

/// Writes `path` (flown in `scene` with `model`) to `out` as VTK XML
/// PolyData with every per-move array (see `teevtol::plan::path_vtp`),
/// atomically. `eval --vtk` and `baselines` call this.
///
/// # Errors
/// Exit 70 when the path is not a chain of neighbouring cells; exit 73 when
/// `out` cannot be written.
pub fn write_path_vtp(
    out: &Path,
    path: &PathRecord,
    scene: &Scene,
    model: &EnergyModel,
    title: &str,
) -> anyhow::Result<()> {
    let text = teevtol::plan::path_vtp(path, scene, model, title)
        .map_err(|e| anyhow::anyhow!("{}: {title}: {e}", out.display()))?;
    teevtol::util::write_atomic(out, text.as_bytes()).map_err(|e| cant_create(out, &e))
}
