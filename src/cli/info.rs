//! `teevtol info FILE.h5`: print the checked metadata of a wind asset.

use std::path::PathBuf;

use anyhow::Context;

#[derive(clap::Args, Debug)]
pub struct Args {
    /// A `teevtol-wind/1` asset.
    pub file: PathBuf,
    /// Also read the arrays and print per-field ranges.
    #[arg(long)]
    pub stats: bool,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let h =
        teevtol::wind::read_header(&args.file).with_context(|| format!("reading {}", args.file.display()))?;
    let g = h.grid;
    let m = &h.meta;
    println!("file               {}", args.file.display());
    println!("schema             {}", teevtol::wind::SCHEMA);
    println!("name               {}", m.name);
    println!("speed_ms           {}", m.speed_ms);
    println!("direction_deg      {}", m.direction_deg);
    println!("shape (x,y,z)      {:?}  ({} cells)", g.shape, g.n_cells());
    println!("origin (m)         {:?}", g.origin);
    println!("spacing (m)        {:?}", g.spacing);
    println!("solver             {} (OpenFOAM {})", m.solver, m.openfoam_version);
    println!("CFD cells          {}", m.n_cfd_cells);
    println!("iterations         {}", m.iterations);
    println!("converged          {} ({})", m.converged, m.convergence_criterion);
    for (k, v) in &m.final_residuals {
        println!("  final residual   {k:<6} {v:.3e}");
    }
    println!("geometry_sha256    {}", m.geometry_sha256);
    println!("generator          {}", m.generator_version);
    println!("created            {}", m.created);
    for (k, v) in &h.strings {
        if matches!(
            k.as_str(),
            "inputs_sha256" | "preset" | "compression" | "resample_method" | "source_case"
        ) {
            println!("{k:<18} {v}");
        }
    }
    if args.stats {
        let f = teevtol::wind::read_asset(&args.file)?;
        let n_solid = f.solid.iter().filter(|&&s| s == 1).count();
        println!("solid voxels       {n_solid} ({:.1} %)", 100.0 * n_solid as f64 / g.n_cells() as f64);
        for (name, d) in [("u", &f.u), ("v", &f.v), ("w", &f.w), ("k", &f.k), ("epsilon", &f.epsilon)] {
            let (lo, hi) =
                d.iter().fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
            println!("  {name:<8} min {lo:>10.4} max {hi:>10.4}");
        }
    }
    Ok(())
}
