//! `teevtol city`: OSM PBF (or a user OBJ) → checked OBJ, voxel grid json,
//! OD set and a JSON summary.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use serde_json::json;

use teevtol::city::{
    city_from_osm, count_solid, parse_bbox, sample_od_set, City, CityGridFile, CityMesh, OdConfig, OdSet,
    RepairLog, DEFAULT_SPACING_M,
};
use teevtol::util::sha256_file;

const LONG_ABOUT: &str = "\
Build the city model: closed building solids (OBJ), its voxel grid and the OD-pair set.

From OpenStreetMap:
  teevtol city --osm build/osm/Helsinki.osm.pbf --out assets/city/helsinki.obj --od assets/od/helsinki.json
Buildings come from closed ways and multipolygon relations (outer + inner rings) tagged building or
building:part. Height: `height` (m, ft, commas tolerated), else building:levels x 3 m, else 9 m.
An outline whose building:parts cover >= 50 % of it is dropped in favour of the parts. Coordinates:
local equirectangular frame about the centre of the buildings' lon/lat box; x east, y north, z up,
metres, ground at z = 0.

From a user OBJ:
  teevtol city --obj user.obj --out assets/city/user.obj
checks it (every edge shared by exactly two faces, consistent outward winding, no degenerate faces,
extent plausible in metres), repairs what is safe (welds identical vertices, drops degenerate faces,
flips faces/inside-out shells) and refuses the rest, naming the object and the problem.

Grid: cubic cells of --spacing m, buildings' bounding box + 20 m per side (corners on multiples of
the spacing), ground z = 0 up to 30 m above the tallest building (whole cells). OD set: 18 areas
(6 along the longer horizontal axis x 3), pairs of free cells 10-60 m above ground, connected
through free space (26-neighbour moves), classed near [150, 400) m, mid [400, 800) m, far >= 800 m;
OD1/OD2/OD3 are the median pairs of each class. The evaluation population (100 pairs per class,
own seed) shares no cell with a pool pair or OD1-3.

Writes next to the OBJ: <name>.grid.json (grid, parameters, OBJ sha256) and <name>.summary.json.";

#[derive(clap::Args, Debug)]
#[command(after_long_help = LONG_ABOUT)]
pub struct Args {
    /// OpenStreetMap PBF to read buildings from.
    #[arg(long, value_name = "FILE.osm.pbf", conflicts_with = "obj", required_unless_present = "obj")]
    osm: Option<PathBuf>,
    /// A user OBJ (metres, z up, ground at z = 0) to check and use instead of OSM.
    #[arg(long, value_name = "FILE.obj")]
    obj: Option<PathBuf>,
    /// Keep only buildings entirely inside lon0,lat0,lon1,lat1 (degrees; --osm only).
    #[arg(long, value_name = "LON0,LAT0,LON1,LAT1", requires = "osm", allow_hyphen_values = true)]
    bbox: Option<String>,
    /// Where to write the (checked) city OBJ.
    #[arg(long, value_name = "assets/city/NAME.obj")]
    out: PathBuf,
    /// Voxel size in metres.
    #[arg(long, default_value_t = DEFAULT_SPACING_M, value_parser = super::args::spacing_m)]
    spacing: f64,
    /// Also sample the OD-pair set and write it here.
    #[arg(long, value_name = "assets/od/NAME.json")]
    od: Option<PathBuf>,
    /// Seed of the OD sampling.
    #[arg(long, default_value_t = OdConfig::default().seed)]
    seed: u64,
    /// Training pairs per distance class.
    #[arg(long, default_value_t = OdConfig::default().pool_size)]
    pool_size: usize,
    /// Evaluation-population pairs per distance class (0: none); disjoint from the pools and OD1-3.
    #[arg(long, default_value_t = OdConfig::default().population_size)]
    population_size: usize,
    /// Seed of the evaluation population (drawn after the pools, so it leaves them unchanged).
    #[arg(long, default_value_t = OdConfig::default().population_seed)]
    population_seed: u64,
    /// City name recorded in the assets (default: the output file's stem).
    #[arg(long)]
    name: Option<String>,
}

fn sibling(obj: &Path, suffix: &str) -> PathBuf {
    let stem = obj.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "city".into());
    obj.with_file_name(format!("{stem}{suffix}"))
}

/// Refuses a city whose grid at --spacing would not fit in memory, before
/// anything is written.
fn check_grid(mesh: &CityMesh, args: &Args) -> Result<()> {
    let grid = teevtol::city::grid_for_mesh(mesh, args.spacing);
    super::args::check_voxels(&grid, &format!("the city at --spacing {}", args.spacing))
}

pub fn run(args: Args) -> Result<()> {
    let name = args.name.clone().unwrap_or_else(|| {
        args.out.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "city".into())
    });

    let (mesh, source, osm_report, repairs, frame) = if let Some(pbf) = &args.osm {
        let bbox = args.bbox.as_deref().map(parse_bbox).transpose()?;
        let pbf_sha = sha256_file(pbf).with_context(|| format!("reading {}", pbf.display()))?;
        let (mesh, report) =
            city_from_osm(pbf, bbox).with_context(|| format!("building the city from {}", pbf.display()))?;
        let header = format!(
            "teevtol city '{name}' from {} (sha256 {pbf_sha})\n\
             Data © OpenStreetMap contributors, ODbL 1.0 (https://www.openstreetmap.org/copyright)\n\
             Frame: local equirectangular about lon {:.7}, lat {:.7}; x east, y north, z up, metres; ground z = 0\n\
             One group per building (way_<id> / relation_<id>), closed, outward-facing triangles",
            pbf.file_name().map(|s| s.to_string_lossy()).unwrap_or_default(),
            report.frame.lon0_deg,
            report.frame.lat0_deg
        );
        check_grid(&mesh, &args)?;
        mesh.write_obj(&args.out, &header)?;
        let frame = Some(report.frame);
        let source =
            json!({"kind": "osm", "file": pbf.display().to_string(), "sha256": pbf_sha, "bbox": bbox});
        (mesh, source, Some(report), RepairLog::default(), frame)
    } else {
        let obj = args.obj.as_ref().expect("clap requires --osm or --obj");
        let obj_sha = sha256_file(obj).with_context(|| format!("reading {}", obj.display()))?;
        let (mesh, log) = CityMesh::load_obj_checked(obj)?;
        let header = format!("teevtol city '{name}' checked from {} (sha256 {obj_sha})", obj.display());
        check_grid(&mesh, &args)?;
        mesh.write_obj(&args.out, &header)?;
        let source = json!({"kind": "obj", "file": obj.display().to_string(), "sha256": obj_sha});
        (mesh, source, None, log, None)
    };

    // Reload what was written: the assets describe the file on disk, as
    // every later stage will read it.
    let mesh_on_disk =
        CityMesh::load_obj(&args.out).with_context(|| format!("re-reading {}", args.out.display()))?;
    if mesh_on_disk.n_triangles() != mesh.n_triangles() {
        bail!(
            "{} re-read with {} triangles, wrote {}",
            args.out.display(),
            mesh_on_disk.n_triangles(),
            mesh.n_triangles()
        );
    }
    let obj_sha = sha256_file(&args.out)?;
    let city = City::from_mesh(&name, mesh_on_disk, args.spacing, args.out.clone(), obj_sha.clone());
    let grid_path = sibling(&args.out, ".grid.json");
    let grid_file =
        CityGridFile::describe(&name, &city.mesh, &city.grid, &city.solid, &args.out, &obj_sha, frame);
    grid_file.save(&grid_path)?;

    let od = match &args.od {
        Some(p) => {
            let cfg = OdConfig {
                seed: args.seed,
                pool_size: args.pool_size,
                population_size: args.population_size,
                population_seed: args.population_seed,
                ..OdConfig::default()
            };
            let set = sample_od_set(&name, &city.grid, &city.solid, &cfg)?;
            set.save(p)?;
            Some((p.clone(), set))
        }
        None => None,
    };

    let summary =
        summarise(&name, &city, &source, osm_report.as_ref(), &repairs, od.as_ref(), args.pool_size);
    let summary_path = sibling(&args.out, ".summary.json");
    teevtol::util::write_atomic(&summary_path, serde_json::to_string_pretty(&summary)?.as_bytes())
        .with_context(|| format!("writing {}", summary_path.display()))?;
    print_summary(&summary);
    println!("wrote {}, {}, {}", args.out.display(), grid_path.display(), summary_path.display());
    if let Some((p, _)) = &od {
        println!("wrote {}", p.display());
    }
    Ok(())
}

fn summarise(
    name: &str,
    city: &City,
    source: &serde_json::Value,
    osm: Option<&teevtol::city::OsmBuildReport>,
    repairs: &RepairLog,
    od: Option<&(PathBuf, OdSet)>,
    pool_size: usize,
) -> serde_json::Value {
    let bb = city.mesh.bbox().expect("checked mesh is not empty");
    let heights: Vec<f64> =
        city.mesh.objects.iter().filter_map(|o| o.bbox().map(|b| b.max[2] - b.min[2])).collect();
    let hmin = heights.iter().copied().fold(f64::INFINITY, f64::min);
    let hmax = heights.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let hmean = heights.iter().sum::<f64>() / heights.len() as f64;
    let solid = count_solid(&city.solid);
    let od_json = od.map(|(p, set)| {
        json!({
            "file": p.display().to_string(),
            "seed": set.seed,
            "bounds_m": set.bounds_m,
            "altitude_m": set.altitude_m,
            "pool_sizes": {"near": set.pools.near.len(), "mid": set.pools.mid.len(), "far": set.pools.far.len()},
            "pool_size_requested": pool_size,
            "population": set.population.as_ref().map(|p| json!({
                "seed": p.seed,
                "sizes": {"near": p.pairs.near.len(), "mid": p.pairs.mid.len(), "far": p.pairs.far.len()},
            })),
            "eval": set.eval,
        })
    });
    json!({
        "city": name,
        "source": source,
        "osm": osm.map(|r| json!({
            "source_counts": r.source_counts,
            "kept": r.kept,
            "kept_buildings": r.kept_buildings,
            "kept_parts": r.kept_parts,
            "outlines_overlapping_parts": r.outlines_overlapping_parts,
            "height_sources": r.height_sources,
            "dropped": r.dropped,
            "dropped_by_reason": r.dropped_by_reason,
            "dropped_list": r.dropped_list,
            "frame": r.frame,
        })),
        "repairs": repairs,
        "objects": city.mesh.objects.len(),
        "triangles": city.mesh.n_triangles(),
        "vertices": city.mesh.n_vertices(),
        "bbox_m": bb,
        "extent_m": bb.extent(),
        "building_height_m": {"min": hmin, "max": hmax, "mean": hmean},
        "grid": city.grid,
        "cells": city.grid.n_cells(),
        "solid_cells": solid,
        "free_cells": city.grid.n_cells() - solid,
        "obj_sha256": city.obj_sha256,
        "od": od_json,
    })
}

fn print_summary(s: &serde_json::Value) {
    println!("city '{}'", s["city"].as_str().unwrap_or(""));
    if let Some(o) = s["osm"].as_object() {
        let c = &o["source_counts"];
        println!(
            "  OSM: {} building ways, {} building relations, {} building:part ways, {} building:part relations",
            c["building_ways"], c["building_relations"], c["part_ways"], c["part_relations"]
        );
        println!(
            "  kept {} ({} buildings, {} parts; {} outlines partly overlap parts); heights from tag {}, levels {}, default {}",
            o["kept"], o["kept_buildings"], o["kept_parts"], o["outlines_overlapping_parts"],
            o["height_sources"]["height_tag"], o["height_sources"]["levels_tag"], o["height_sources"]["default"]
        );
        println!("  dropped {}:", o["dropped"]);
        if let Some(r) = o["dropped_by_reason"].as_object() {
            for (reason, n) in r {
                println!("    {:>4}  {reason}", n.as_u64().unwrap_or(0));
            }
        }
    }
    let r = &s["repairs"];
    if r["notes"].as_array().is_some_and(|n| !n.is_empty()) {
        println!(
            "  repairs: welded {} vertices; dropped {} degenerate, {} duplicated faces and {} shared-wall face pairs; \
             flipped {} faces and {} inside-out shells; separated {} objects at edges where shells touch",
            r["welded_vertices"],
            r["dropped_degenerate_faces"],
            r["dropped_duplicate_faces"],
            r["dropped_internal_face_pairs"],
            r["flipped_faces"],
            r["flipped_shells"],
            r["split_objects"]
        );
        for n in r["notes"].as_array().into_iter().flatten().take(10) {
            println!("    {}", n.as_str().unwrap_or(""));
        }
    }
    let e = &s["extent_m"];
    let f = |v: &serde_json::Value| v.as_f64().unwrap_or(f64::NAN);
    println!(
        "  {} objects, {} triangles; extent {:.0} × {:.0} × {:.1} m; building heights {:.1}-{:.1} m (mean {:.1})",
        s["objects"], s["triangles"], f(&e[0]), f(&e[1]), f(&e[2]),
        f(&s["building_height_m"]["min"]), f(&s["building_height_m"]["max"]), f(&s["building_height_m"]["mean"])
    );
    let g = &s["grid"];
    println!(
        "  grid {} cells of {} m, origin {}: {} cells, {} solid, {} free",
        g["shape"], g["spacing"][0], g["origin"], s["cells"], s["solid_cells"], s["free_cells"]
    );
    if let Some(od) = s["od"].as_object() {
        println!(
            "  OD pools near/mid/far: {}/{}/{} pairs (bounds {})",
            od["pool_sizes"]["near"], od["pool_sizes"]["mid"], od["pool_sizes"]["far"], od["bounds_m"]
        );
        for class in ["near", "mid", "far"] {
            let (got, want) = (od["pool_sizes"][class].as_u64(), od["pool_size_requested"].as_u64());
            if got < want {
                println!(
                    "  warning: the {class} pool has {} of {} pairs (the domain is small for the class bounds)",
                    got.unwrap_or(0),
                    want.unwrap_or(0)
                );
            }
        }
        if let Some(p) = od["population"].as_object() {
            println!(
                "  evaluation population near/mid/far: {}/{}/{} pairs (seed {})",
                p["sizes"]["near"], p["sizes"]["mid"], p["sizes"]["far"], p["seed"]
            );
        }
        for e in od["eval"].as_array().into_iter().flatten() {
            println!(
                "    {} ({}): {} → {}, {:.0} m",
                e["name"].as_str().unwrap_or(""),
                e["class"].as_str().unwrap_or(""),
                e["origin"],
                e["dest"],
                f(&e["distance_m"])
            );
        }
    }
}
