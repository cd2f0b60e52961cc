//! `teevtol export vti FILE.h5 --out FILE.vti`: a wind asset as VTK ImageData for ParaView.

use std::path::PathBuf;

use anyhow::Context;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// Output format (only `vti`: VTK XML ImageData with cell data U, k, epsilon, solid).
    #[arg(value_parser = ["vti"])]
    pub format: String,
    /// A `teevtol-wind/1` asset.
    pub file: PathBuf,
    /// Output path (default: the input with a .vti extension).
    #[arg(long)]
    pub out: Option<PathBuf>,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let f =
        teevtol::wind::read_asset(&args.file).with_context(|| format!("reading {}", args.file.display()))?;
    let out = args.out.unwrap_or_else(|| args.file.with_extension("vti"));
    teevtol::wind::write_vti(&out, &f)?;
    println!("wrote {} ({:?} cells)", out.display(), f.grid.shape);
    Ok(())
}
