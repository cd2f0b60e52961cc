//! `teevtol info FILE.h5|NAME [--stats] [--json]`: print the checked metadata
//! of a wind asset, as text or as one JSON document (`teevtol-info/1`).

use std::path::PathBuf;

use anyhow::Context;
use serde_json::json;

/// Schema tag of `info --json`.
pub const INFO_SCHEMA: &str = "teevtol-info/1";

/// Root string attributes worth showing next to the metadata.
const SHOWN_STRINGS: [&str; 5] = ["inputs_sha256", "preset", "compression", "resample_method", "source_case"];

#[derive(clap::Args, Debug)]
pub struct Args {
    /// A `teevtol-wind/1` asset, or a condition name (D090-S08, the paper's D90-8) looked up in --winds-dir.
    pub file: String,
    /// Folder where condition names are looked up.
    #[arg(long, default_value = super::args::WINDS_DIR)]
    pub winds_dir: PathBuf,
    /// Also read the arrays and print per-field ranges and the solid fraction.
    #[arg(long)]
    pub stats: bool,
    /// Print one JSON document (schema teevtol-info/1) instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Per-array ranges and the solid count of an asset.
struct Stats {
    n_solid: usize,
    ranges: Vec<(&'static str, f32, f32)>,
}

fn stats(path: &std::path::Path) -> anyhow::Result<Stats> {
    let f = teevtol::wind::read_asset(path).with_context(|| format!("reading {}", path.display()))?;
    let n_solid = f.solid.iter().filter(|&&s| s == 1).count();
    let ranges = [("u", &f.u), ("v", &f.v), ("w", &f.w), ("k", &f.k), ("epsilon", &f.epsilon)]
        .into_iter()
        .map(|(name, d)| {
            let (lo, hi) =
                d.iter().fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
            (name, lo, hi)
        })
        .collect();
    Ok(Stats { n_solid, ranges })
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let path = super::args::resolve_wind(&args.file, &args.winds_dir)?;
    let h = teevtol::wind::read_header(&path).with_context(|| format!("reading {}", path.display()))?;
    let st = if args.stats { Some(stats(&path)?) } else { None };
    let g = h.grid;
    let m = &h.meta;
    let strings: serde_json::Map<String, serde_json::Value> = h
        .strings
        .iter()
        .filter(|(k, _)| SHOWN_STRINGS.contains(&k.as_str()))
        .map(|(k, v)| (k.clone(), json!(v)))
        .collect();
    if args.json {
        let mut doc = json!({
            "schema": INFO_SCHEMA,
            "file": path.display().to_string(),
            "asset_schema": teevtol::wind::SCHEMA,
            "grid": g,
            "n_cells": g.n_cells(),
            "meta": m,
            "attributes": strings,
        });
        if let Some(s) = &st {
            doc["stats"] = json!({
                "solid_voxels": s.n_solid,
                "solid_fraction": s.n_solid as f64 / g.n_cells() as f64,
                "ranges": s.ranges.iter().map(|(n, lo, hi)| (n.to_string(), json!({"min": lo, "max": hi})))
                    .collect::<serde_json::Map<_, _>>(),
            });
        }
        println!("{}", serde_json::to_string_pretty(&doc)?);
        return Ok(());
    }
    println!("file               {}", path.display());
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
    for (k, v) in &strings {
        println!("{k:<18} {}", v.as_str().unwrap_or_default());
    }
    if let Some(s) = st {
        println!("solid voxels       {} ({:.1} %)", s.n_solid, 100.0 * s.n_solid as f64 / g.n_cells() as f64);
        for (name, lo, hi) in s.ranges {
            println!("  {name:<8} min {lo:>10.4} max {hi:>10.4}");
        }
    }
    Ok(())
}
