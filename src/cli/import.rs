//! `teevtol import CASE_DIR --out FILE.h5`: any finished OpenFOAM case
//! (reconstructed or decomposed, ASCII or binary; latest time by default)
//! into a wind asset, through the same reader and resampler as `teevtol winds`.

use std::path::PathBuf;

use anyhow::Context;
use teevtol::foam::{read, resample};
use teevtol::wind::{Compression, WindMeta, WriteOptions};

#[derive(clap::Args, Debug)]
pub struct Args {
    /// The OpenFOAM case directory.
    pub case: PathBuf,
    /// The wind asset (.h5) to write.
    #[arg(long)]
    pub out: PathBuf,
    /// Voxel grid JSON; default: the mesh's cell-centre box at --spacing.
    #[arg(long)]
    pub grid: Option<PathBuf>,
    /// Voxel size (m) of the derived grid when --grid is not given.
    #[arg(long, default_value_t = 10.0, value_parser = super::args::spacing_m)]
    pub spacing: f64,
    /// City OBJ for the solid mask; without it, voxels far from every cell centre are solid.
    #[arg(long)]
    pub obj: Option<PathBuf>,
    /// Time directory to read (default: the latest).
    #[arg(long)]
    pub time: Option<String>,
    /// Inflow speed and direction recorded in the asset (the case does not know them).
    #[arg(long, default_value_t = 0.0, value_parser = super::args::finite)]
    pub speed: f64,
    /// Inflow direction (degrees, the direction the wind blows towards, from +X) recorded in the asset.
    #[arg(long, default_value_t = 0.0, value_parser = super::args::finite)]
    pub direction: f64,
    /// Asset compression: deflate[:L] (default, readable everywhere), zstd[:L], blosclz[:L], none.
    #[arg(long, default_value = "deflate:4")]
    pub compression: Compression,
}

pub fn run(args: Args) -> anyhow::Result<()> {
    let cells = read::read_case(&args.case, args.time.as_deref())
        .with_context(|| format!("reading OpenFOAM case {}", args.case.display()))?;
    let grid = match &args.grid {
        Some(p) => super::cases::read_grid(p)?,
        None => resample::grid_for_cells(&cells, args.spacing),
    };
    let what = match &args.grid {
        Some(p) => p.display().to_string(),
        None => format!("{} at --spacing {}", args.case.display(), args.spacing),
    };
    super::args::check_voxels(&grid, &what)?;
    let (solid, sha) = match &args.obj {
        Some(o) => {
            let city =
                teevtol::city::CityMesh::load_obj(o).with_context(|| format!("loading {}", o.display()))?;
            (Some(teevtol::city::solid_mask(&city, &grid)), teevtol::util::sha256_file(o).unwrap_or_default())
        }
        None => (None, String::new()),
    };
    let name = args.case.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    let meta = WindMeta {
        name,
        speed_ms: args.speed,
        direction_deg: args.direction,
        geometry_sha256: sha,
        openfoam_version: teevtol::foam::winds::openfoam_version(&args.case),
        solver: "imported OpenFOAM case".into(),
        n_cfd_cells: cells.centres.len() as u64,
        converged: false,
        convergence_criterion: "unknown (imported)".into(),
        generator_version: format!("teevtol {}", env!("CARGO_PKG_VERSION")),
        created: chrono::Utc::now().to_rfc3339_opts(chrono::SecondsFormat::Secs, true),
        ..Default::default()
    };
    let field = resample::resample(&cells, &grid, solid.as_deref(), meta);
    let mut opts = WriteOptions {
        compression: args.compression,
        frame: super::winds::city_frame(args.grid.as_deref()),
        ..Default::default()
    };
    opts.extra_attrs.insert("resample_method".into(), resample::METHOD.into());
    opts.extra_attrs.insert(
        "solid_mask".into(),
        if args.obj.is_some() {
            super::winds::SOLID_SOURCE.into()
        } else {
            "voxels farther than 1.5 cells from every CFD cell centre".into()
        },
    );
    opts.extra_attrs.insert(
        "source_case".into(),
        format!(
            "{} (time {}{})",
            args.case.display(),
            cells.time,
            if cells.decomposed { ", decomposed" } else { "" }
        ),
    );
    teevtol::wind::write_asset(&args.out, &field, &opts)?;
    println!(
        "{}: {} CFD cells at time {}{} -> {} voxels {:?} -> {}",
        args.case.display(),
        cells.centres.len(),
        cells.time,
        if cells.decomposed { " (decomposed)" } else { "" },
        grid.n_cells(),
        grid.shape,
        args.out.display()
    );
    Ok(())
}
