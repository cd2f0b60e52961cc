//! The `teevtol-wind/1` HDF5 asset: writer and checking reader.
//!
//! Layout (DESIGN.md): datasets `u v w k epsilon` (float32) and `solid`
//! (uint8) stored (z, y, x), chunked, shuffled and compressed; coordinate
//! datasets `x y z` (cell centres, metres) marked as HDF5 dimension scales
//! and attached to every data dataset, so netCDF-aware readers
//! (`xarray.open_dataset(path, engine="h5netcdf")`) see named dimensions.
//! Root attributes carry the [`WindMeta`] record plus `schema` and the grid
//! as `origin_xyz`, `spacing_xyz`, `shape_xyz` (named for their (x, y, z)
//! order, unlike the arrays' (z, y, x)); assets written before that carry
//! `origin`, `spacing`, `shape` (same order), still written and read.
//!
//! CF-1.8: `standard_name`s on u, v, w (eastward_wind, northward_wind,
//! upward_air_velocity) and the coordinates (projection_x/y_coordinate,
//! height with `positive = "up"`); k and epsilon have no CF standard name and
//! carry `long_name` only. With [`WriteOptions::frame`] the local frame is
//! written as the grid mapping `crs` (WKT2 of the spherical equidistant
//! cylindrical projection the city uses, `crs_wkt` and `spatial_ref`, plus
//! the origin's lon/lat) and every data variable names it in `grid_mapping`.
//!
//! Reading checks what it trusts: dtypes (float32 data, uint8 solid),
//! shapes, coordinates against the grid, finite values, k and epsilon ≥ 0,
//! solid ∈ {0, 1}; writing checks the same before touching disk.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use hdf5::types::VarLenUnicode;

use super::error::WindError;
use super::{h5ds, h5file};
use super::{WindField, WindMeta};
use crate::city::LocalFrame;
use crate::Grid;

/// Value of the root attribute `schema`.
pub const SCHEMA: &str = "teevtol-wind/1";

/// The compressor of the data datasets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Compression {
    /// No filter at all (for measurements).
    None,
    /// Byte shuffle + deflate at the given level (1..=9): readable by stock
    /// h5py, xarray and netCDF tools without plugins, hence the default.
    ShuffleDeflate(u8),
    /// Blosc with zstd and byte shuffle; smaller and faster, but readers need
    /// the Blosc filter plugin (`hdf5plugin` in Python).
    BloscZstd(u8),
    /// Blosc with its own fast LZ codec and byte shuffle (plugin needed, as for zstd).
    BloscLz(u8),
}

impl Default for Compression {
    fn default() -> Self {
        Compression::ShuffleDeflate(4)
    }
}

impl FromStr for Compression {
    type Err = String;

    /// Parses `none`, `deflate[:LEVEL]`, `zstd[:LEVEL]` or `blosclz[:LEVEL]`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let (name, level) = match s.split_once(':') {
            Some((n, l)) => {
                let l: u8 = l.parse().map_err(|_| format!("compression level `{l}` is not an integer"))?;
                (n, Some(l))
            }
            None => (s, None),
        };
        match name {
            "none" => Ok(Compression::None),
            "deflate" | "gzip" => Ok(Compression::ShuffleDeflate(level.unwrap_or(4).clamp(1, 9))),
            "zstd" | "blosc-zstd" => Ok(Compression::BloscZstd(level.unwrap_or(5).clamp(1, 9))),
            "blosclz" => Ok(Compression::BloscLz(level.unwrap_or(5).clamp(1, 9))),
            _ => {
                Err(format!("unknown compression `{s}`, expected none, deflate[:L], zstd[:L] or blosclz[:L]"))
            }
        }
    }
}

impl std::fmt::Display for Compression {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Compression::None => write!(f, "none"),
            Compression::ShuffleDeflate(l) => write!(f, "deflate:{l}"),
            Compression::BloscZstd(l) => write!(f, "zstd:{l}"),
            Compression::BloscLz(l) => write!(f, "blosclz:{l}"),
        }
    }
}

/// How an asset is written.
#[derive(Clone, Debug, Default)]
pub struct WriteOptions {
    pub compression: Compression,
    /// Chunk shape (z, y, x); `None` picks whole horizontal slabs of a few
    /// levels, which matches how the flight stage and plots read the data.
    pub chunk_zyx: Option<[usize; 3]>,
    /// Extra string attributes stored at the root (provenance that is not
    /// part of [`WindMeta`], such as the runner's inputs hash).
    pub extra_attrs: BTreeMap<String, String>,
    /// The city's local frame (`frame` of its grid.json): written as the
    /// CF grid mapping so GIS tools place the field.
    pub frame: Option<LocalFrame>,
}

const DATA_F32: [&str; 5] = ["u", "v", "w", "k", "epsilon"];

fn h5err(path: &Path, action: impl Into<String>) -> impl FnOnce(hdf5::Error) -> WindError + '_ {
    let action = action.into();
    move |cause| WindError::Hdf5 { path: path.to_path_buf(), action, cause }
}

/// Writes `field` to `path` atomically (temporary sibling + rename).
///
/// # Errors
/// [`WindError::FieldLength`] when an array does not match the grid;
/// [`WindError::Hdf5`]/[`WindError::Io`] naming the file on write failures.
pub fn write_asset(path: &Path, field: &WindField, opts: &WriteOptions) -> Result<(), WindError> {
    check_grid(&field.grid, path)?;
    let n = field.grid.n_cells();
    for (name, len) in [
        ("u", field.u.len()),
        ("v", field.v.len()),
        ("w", field.w.len()),
        ("k", field.k.len()),
        ("epsilon", field.epsilon.len()),
        ("solid", field.solid.len()),
    ] {
        if len != n {
            return Err(WindError::FieldLength { field: name.into(), expected: n, found: len });
        }
    }
    check_values(field, path)?;
    if let Some(fr) = &opts.frame {
        if ![fr.lon0_deg, fr.lat0_deg, fr.earth_radius_m].iter().all(|v| v.is_finite())
            || fr.lat0_deg.abs() >= 90.0
            || fr.earth_radius_m <= 0.0
        {
            return Err(WindError::Invalid {
                path: path.to_path_buf(),
                field: "frame".into(),
                reason: format!(
                    "expected a finite lon/lat origin (|lat| < 90) and a positive radius, found {fr:?}"
                ),
            });
        }
    }
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(|cause| WindError::Io { path: dir.to_path_buf(), cause })?;
    let tmp = crate::util::tmp_path(path);
    let result = write_to(&tmp, field, opts);
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(e);
    }
    std::fs::rename(&tmp, path).map_err(|cause| WindError::Io { path: path.to_path_buf(), cause })
}

fn write_to(path: &Path, field: &WindField, opts: &WriteOptions) -> Result<(), WindError> {
    let g = &field.grid;
    let [nx, ny, nz] = g.shape;
    let file = h5file::open(path, h5file::Mode::Create).map_err(h5err(path, "creating the file"))?;

    // Coordinates first: they become the dimension scales.
    let mut scales = Vec::with_capacity(3);
    for (axis, name) in [(0usize, "x"), (1, "y"), (2, "z")] {
        let c: Vec<f64> =
            (0..g.shape[axis]).map(|i| g.origin[axis] + (i as f64 + 0.5) * g.spacing[axis]).collect();
        let ds = file
            .new_dataset_builder()
            .with_data(&c)
            .create(name)
            .map_err(h5err(path, format!("writing coordinate `{name}`")))?;
        let long = match name {
            "x" => "easting of cell centre (local frame)",
            "y" => "northing of cell centre (local frame)",
            _ => "height of cell centre above ground",
        };
        str_attr(&ds, "units", "m", path)?;
        str_attr(&ds, "long_name", long, path)?;
        str_attr(&ds, "axis", &name.to_uppercase(), path)?;
        let standard = match name {
            "x" => "projection_x_coordinate",
            "y" => "projection_y_coordinate",
            _ => "height",
        };
        str_attr(&ds, "standard_name", standard, path)?;
        if name == "z" {
            str_attr(&ds, "positive", "up", path)?;
        }
        h5ds::set_scale(&ds, name).map_err(|reason| WindError::Invalid {
            path: path.to_path_buf(),
            field: name.into(),
            reason,
        })?;
        scales.push(ds);
    }

    let chunk = opts.chunk_zyx.unwrap_or_else(|| default_chunk(g.shape));
    let chunk = [chunk[0].clamp(1, nz.max(1)), chunk[1].clamp(1, ny.max(1)), chunk[2].clamp(1, nx.max(1))];
    if let Some(fr) = &opts.frame {
        write_crs(&file, fr, path)?;
    }
    let attrs: [(&str, &str, &str, Option<&str>); 5] = [
        ("u", "m s-1", "wind velocity towards +x (eastward in the local frame)", Some("eastward_wind")),
        ("v", "m s-1", "wind velocity towards +y (northward in the local frame)", Some("northward_wind")),
        ("w", "m s-1", "upward wind velocity", Some("upward_air_velocity")),
        ("k", "m2 s-2", "turbulent kinetic energy", None),
        ("epsilon", "m2 s-3", "turbulent kinetic energy dissipation rate", None),
    ];
    for (name, units, long, standard) in attrs {
        let data = match name {
            "u" => &field.u,
            "v" => &field.v,
            "w" => &field.w,
            "k" => &field.k,
            _ => &field.epsilon,
        };
        let view = ndarray::ArrayView3::from_shape((nz, ny, nx), data.as_slice()).map_err(|e| {
            WindError::Invalid { path: path.to_path_buf(), field: name.into(), reason: e.to_string() }
        })?;
        let ds = data_builder(&file, opts.compression, chunk)
            .with_data(&view)
            .create(name)
            .map_err(h5err(path, format!("writing `{name}`")))?;
        str_attr(&ds, "units", units, path)?;
        str_attr(&ds, "long_name", long, path)?;
        if let Some(sn) = standard {
            str_attr(&ds, "standard_name", sn, path)?;
        }
        if opts.frame.is_some() {
            str_attr(&ds, "grid_mapping", "crs", path)?;
        }
        attach(&ds, &scales, path, name)?;
    }
    let view = ndarray::ArrayView3::from_shape((nz, ny, nx), field.solid.as_slice()).map_err(|e| {
        WindError::Invalid { path: path.to_path_buf(), field: "solid".into(), reason: e.to_string() }
    })?;
    let ds = data_builder(&file, opts.compression, chunk)
        .with_data(&view)
        .create("solid")
        .map_err(h5err(path, "writing `solid`"))?;
    str_attr(&ds, "long_name", "1 inside a building or below ground, else 0", path)?;
    str_attr(&ds, "units", "1", path)?;
    str_attr(&ds, "flag_values", "0 1", path)?;
    str_attr(&ds, "flag_meanings", "free solid", path)?;
    if opts.frame.is_some() {
        str_attr(&ds, "grid_mapping", "crs", path)?;
    }
    attach(&ds, &scales, path, "solid")?;

    write_root_attrs(&file, field, opts, path)?;
    file.flush().map_err(h5err(path, "flushing"))?;
    drop(scales);
    file.close().map_err(h5err(path, "closing"))?;
    // Make the bytes durable before the rename publishes them.
    std::fs::File::open(path)
        .and_then(|f| f.sync_all())
        .map_err(|cause| WindError::Io { path: path.to_path_buf(), cause })
}

/// Whole horizontal levels, as many per chunk as fit in 1 MiB of float32,
/// balanced so the last chunk is not mostly padding (4-level chunks on a
/// 10-level grid stored 12 levels: +20 % for uncompressed files).
fn default_chunk(shape: [usize; 3]) -> [usize; 3] {
    let [nx, ny, nz] = shape;
    let per_level = (nx * ny * 4).max(1);
    let fit = ((1usize << 20) / per_level).clamp(1, nz.max(1));
    let n_chunks = nz.max(1).div_ceil(fit);
    [nz.max(1).div_ceil(n_chunks), ny, nx]
}

fn data_builder(file: &hdf5::File, c: Compression, chunk: [usize; 3]) -> hdf5::DatasetBuilder {
    let b = file.new_dataset_builder().chunk(chunk);
    match c {
        Compression::None => b,
        Compression::ShuffleDeflate(l) => b.shuffle().deflate(l),
        Compression::BloscZstd(l) => b.blosc_zstd(l, hdf5::filters::BloscShuffle::Byte),
        Compression::BloscLz(l) => b.blosc_blosclz(l, hdf5::filters::BloscShuffle::Byte),
    }
}

fn attach(ds: &hdf5::Dataset, scales: &[hdf5::Dataset], path: &Path, name: &str) -> Result<(), WindError> {
    // Dimension order of the data is (z, y, x); scales are stored x, y, z.
    for (dim, s) in [(0u32, &scales[2]), (1, &scales[1]), (2, &scales[0])] {
        h5ds::attach_scale(ds, s, dim).map_err(|reason| WindError::Invalid {
            path: path.to_path_buf(),
            field: name.into(),
            reason,
        })?;
    }
    Ok(())
}

fn str_attr(loc: &hdf5::Location, name: &str, value: &str, path: &Path) -> Result<(), WindError> {
    let v = VarLenUnicode::from_str(value).map_err(|e| WindError::Invalid {
        path: path.to_path_buf(),
        field: name.into(),
        reason: e.to_string(),
    })?;
    loc.new_attr::<VarLenUnicode>()
        .shape(())
        .create(name)
        .and_then(|a| a.as_writer().write_scalar(&v))
        .map_err(h5err(path, format!("writing attribute `{name}`")))
}

fn f64_attr(loc: &hdf5::Location, name: &str, value: &[f64], path: &Path) -> Result<(), WindError> {
    let r = if value.len() == 1 {
        loc.new_attr::<f64>().shape(()).create(name).and_then(|a| a.as_writer().write_scalar(&value[0]))
    } else {
        loc.new_attr_builder().with_data(value).create(name).map(|_| ())
    };
    r.map_err(h5err(path, format!("writing attribute `{name}`")))
}

fn i64_attr(loc: &hdf5::Location, name: &str, value: &[i64], path: &Path) -> Result<(), WindError> {
    let r = if value.len() == 1 {
        loc.new_attr::<i64>().shape(()).create(name).and_then(|a| a.as_writer().write_scalar(&value[0]))
    } else {
        loc.new_attr_builder().with_data(value).create(name).map(|_| ())
    };
    r.map_err(h5err(path, format!("writing attribute `{name}`")))
}

fn write_root_attrs(
    file: &hdf5::File,
    f: &WindField,
    opts: &WriteOptions,
    path: &Path,
) -> Result<(), WindError> {
    let m = &f.meta;
    let g = &f.grid;
    str_attr(file, "schema", SCHEMA, path)?;
    str_attr(file, "Conventions", "CF-1.8", path)?;
    str_attr(file, "title", &format!("teevtol RANS wind field {}", m.name), path)?;
    str_attr(file, "name", &m.name, path)?;
    f64_attr(file, "speed_ms", &[m.speed_ms], path)?;
    f64_attr(file, "direction_deg", &[m.direction_deg], path)?;
    f64_attr(file, "origin_xyz", &g.origin, path)?;
    f64_attr(file, "spacing_xyz", &g.spacing, path)?;
    i64_attr(file, "shape_xyz", &g.shape.map(|s| s as i64), path)?;
    // The names of schema teevtol-wind/1 as first shipped (same x, y, z order),
    // kept so readers of those assets keep working on new ones.
    f64_attr(file, "origin", &g.origin, path)?;
    f64_attr(file, "spacing", &g.spacing, path)?;
    i64_attr(file, "shape", &g.shape.map(|s| s as i64), path)?;
    str_attr(file, "axis_order_of_origin_spacing_shape", "x,y,z", path)?;
    str_attr(file, "axis_order_of_arrays", "z,y,x", path)?;
    str_attr(file, "geometry_sha256", &m.geometry_sha256, path)?;
    str_attr(file, "openfoam_version", &m.openfoam_version, path)?;
    str_attr(file, "solver", &m.solver, path)?;
    i64_attr(file, "n_cfd_cells", &[m.n_cfd_cells as i64], path)?;
    i64_attr(file, "iterations", &[m.iterations as i64], path)?;
    // netCDF has no boolean attribute type; 0/1 is what every reader handles.
    i64_attr(file, "converged", &[i64::from(m.converged)], path)?;
    str_attr(file, "convergence_criterion", &m.convergence_criterion, path)?;
    let json = serde_json::to_string(&m.final_residuals).unwrap_or_else(|_| "{}".into());
    str_attr(file, "final_residuals", &json, path)?;
    for (k, v) in &m.final_residuals {
        f64_attr(file, &format!("final_residual_{k}"), &[*v], path)?;
    }
    str_attr(file, "generator_version", &m.generator_version, path)?;
    str_attr(file, "created", &m.created, path)?;
    str_attr(file, "compression", &opts.compression.to_string(), path)?;
    for (k, v) in &opts.extra_attrs {
        str_attr(file, k, v, path)?;
    }
    Ok(())
}

/// WKT2 of the city frame: `x = R cos(lat0) (lon - lon0)`, `y = R (lat - lat0)`
/// on a sphere of radius R is EPSG method 1029 with both latitudes lat0.
pub fn frame_wkt(fr: &LocalFrame) -> String {
    let deg = "ANGLEUNIT[\"degree\",0.0174532925199433]";
    let m = "LENGTHUNIT[\"metre\",1]";
    format!(
        "PROJCRS[\"teevtol local frame\",BASEGEOGCRS[\"sphere\",DATUM[\"sphere R={r}\",\
         ELLIPSOID[\"sphere\",{r},0,{m}]],PRIMEM[\"Greenwich\",0,{deg}]],\
         CONVERSION[\"local equirectangular\",METHOD[\"Equidistant Cylindrical (Spherical)\",ID[\"EPSG\",1029]],\
         PARAMETER[\"Latitude of 1st standard parallel\",{lat},{deg},ID[\"EPSG\",8823]],\
         PARAMETER[\"Latitude of natural origin\",{lat},{deg},ID[\"EPSG\",8801]],\
         PARAMETER[\"Longitude of natural origin\",{lon},{deg},ID[\"EPSG\",8802]],\
         PARAMETER[\"False easting\",0,{m},ID[\"EPSG\",8806]],\
         PARAMETER[\"False northing\",0,{m},ID[\"EPSG\",8807]]],\
         CS[Cartesian,2],AXIS[\"easting (x)\",east,ORDER[1],{m}],AXIS[\"northing (y)\",north,ORDER[2],{m}]]",
        r = fr.earth_radius_m,
        lat = fr.lat0_deg,
        lon = fr.lon0_deg,
    )
}

fn write_crs(file: &hdf5::File, fr: &LocalFrame, path: &Path) -> Result<(), WindError> {
    let ds = file
        .new_dataset::<i32>()
        .shape(())
        .create("crs")
        .map_err(h5err(path, "writing the grid mapping `crs`"))?;
    let wkt = frame_wkt(fr);
    // No CF grid_mapping_name exists for this projection; CF-1.7+ `crs_wkt`
    // carries it (`spatial_ref` is the same text, where GDAL looks).
    str_attr(&ds, "crs_wkt", &wkt, path)?;
    str_attr(&ds, "spatial_ref", &wkt, path)?;
    str_attr(&ds, "long_name", "local frame of the city: spherical equidistant cylindrical", path)?;
    f64_attr(&ds, "longitude_of_projection_origin", &[fr.lon0_deg], path)?;
    f64_attr(&ds, "latitude_of_projection_origin", &[fr.lat0_deg], path)?;
    f64_attr(&ds, "standard_parallel", &[fr.lat0_deg], path)?;
    f64_attr(&ds, "earth_radius", &[fr.earth_radius_m], path)?;
    f64_attr(&ds, "false_easting", &[0.0], path)?;
    f64_attr(&ds, "false_northing", &[0.0], path)
}

fn invalid(path: &Path, field: &str, reason: String) -> WindError {
    WindError::Invalid { path: path.to_path_buf(), field: field.into(), reason }
}

/// Largest grid an asset may claim (2^32 cells = 80 GiB of arrays).
pub const MAX_CELLS: usize = 1 << 32;

fn check_grid(g: &Grid, path: &Path) -> Result<(), WindError> {
    if !g.origin.iter().all(|o| o.is_finite()) {
        return Err(invalid(path, "origin", format!("expected three finite numbers, found {:?}", g.origin)));
    }
    if !g.spacing.iter().all(|s| s.is_finite() && *s > 0.0) {
        return Err(invalid(
            path,
            "spacing",
            format!("expected three positive numbers, found {:?}", g.spacing),
        ));
    }
    let cells = g.shape.iter().try_fold(1usize, |acc, &s| if s == 0 { None } else { acc.checked_mul(s) });
    if cells.is_none_or(|c| c > MAX_CELLS) {
        return Err(invalid(
            path,
            "shape",
            format!(
                "expected three positive integers of at most {MAX_CELLS} cells in all, found {:?}",
                g.shape
            ),
        ));
    }
    Ok(())
}

/// Finite wind and turbulence, k and epsilon non-negative, solid 0 or 1;
/// errors name the array, the (z, y, x) cell and the value.
fn check_values(f: &WindField, path: &Path) -> Result<(), WindError> {
    let [nx, ny, _] = f.grid.shape;
    let at = |i: usize| format!("(z, y, x) = ({}, {}, {})", i / (nx * ny), (i / nx) % ny, i % nx);
    for (name, data, nonneg) in [
        ("u", &f.u, false),
        ("v", &f.v, false),
        ("w", &f.w, false),
        ("k", &f.k, true),
        ("epsilon", &f.epsilon, true),
    ] {
        if let Some(i) = data.iter().position(|v| !v.is_finite() || (nonneg && *v < 0.0)) {
            let want = if nonneg { "finite non-negative values" } else { "finite values" };
            return Err(invalid(path, name, format!("expected {want}, found {} at {}", data[i], at(i))));
        }
    }
    if let Some(i) = f.solid.iter().position(|&s| s > 1) {
        return Err(invalid(path, "solid", format!("expected 0 or 1, found {} at {}", f.solid[i], at(i))));
    }
    Ok(())
}

/// The root attributes of an asset, checked against the schema, without
/// reading the arrays.
#[derive(Clone, Debug)]
pub struct AssetHeader {
    pub grid: Grid,
    pub meta: WindMeta,
    /// The local frame from the grid mapping `crs` (assets written with a frame).
    pub frame: Option<LocalFrame>,
    /// Every string attribute at the root (includes `extra_attrs`).
    pub strings: BTreeMap<String, String>,
}

fn read_str(file: &hdf5::File, name: &str, path: &Path) -> Result<String, WindError> {
    let a = file.attr(name).map_err(|_| WindError::Missing {
        path: path.to_path_buf(),
        what: "root attribute",
        name: name.into(),
    })?;
    let v: VarLenUnicode = a.read_scalar().map_err(|e| WindError::Invalid {
        path: path.to_path_buf(),
        field: name.into(),
        reason: format!("expected a string attribute: {e}"),
    })?;
    Ok(v.as_str().to_string())
}

fn read_f64s(file: &hdf5::File, name: &str, path: &Path, len: usize) -> Result<Vec<f64>, WindError> {
    let a = file.attr(name).map_err(|_| WindError::Missing {
        path: path.to_path_buf(),
        what: "root attribute",
        name: name.into(),
    })?;
    let v: Vec<f64> = a.read_raw().map_err(|e| WindError::Invalid {
        path: path.to_path_buf(),
        field: name.into(),
        reason: format!("expected numbers: {e}"),
    })?;
    if v.len() != len {
        return Err(WindError::Shape {
            path: path.to_path_buf(),
            field: name.into(),
            expected: vec![len],
            found: vec![v.len()],
        });
    }
    Ok(v)
}

/// Opens `path` and reads and checks its root attributes.
///
/// # Errors
/// [`WindError::Schema`] when `schema` is not `teevtol-wind/1`,
/// [`WindError::Missing`]/[`WindError::Invalid`] naming the attribute.
pub fn read_header(path: &Path) -> Result<AssetHeader, WindError> {
    let file = open(path)?;
    header_of(&file, path)
}

fn open(path: &Path) -> Result<hdf5::File, WindError> {
    if !path.exists() {
        return Err(WindError::Io {
            path: path.to_path_buf(),
            cause: std::io::Error::new(std::io::ErrorKind::NotFound, "no such file"),
        });
    }
    h5file::open(path, h5file::Mode::Read).map_err(h5err(path, "opening (is it an HDF5 file?)"))
}

fn header_of(file: &hdf5::File, path: &Path) -> Result<AssetHeader, WindError> {
    let schema = read_str(file, "schema", path)?;
    if schema != SCHEMA {
        return Err(WindError::Schema { path: path.to_path_buf(), found: schema, expected: SCHEMA.into() });
    }
    let origin = grid_attr(file, "origin", path)?;
    let spacing = grid_attr(file, "spacing", path)?;
    let shape = grid_attr(file, "shape", path)?;
    if shape.iter().any(|s| !(*s >= 1.0 && s.fract() == 0.0 && *s <= MAX_CELLS as f64)) {
        return Err(WindError::Invalid {
            path: path.to_path_buf(),
            field: "shape".into(),
            reason: format!("expected three positive integers, found {shape:?}"),
        });
    }
    let grid = Grid {
        origin: [origin[0], origin[1], origin[2]],
        spacing: [spacing[0], spacing[1], spacing[2]],
        shape: [shape[0] as usize, shape[1] as usize, shape[2] as usize],
    };
    check_grid(&grid, path)?;
    let mut strings = BTreeMap::new();
    for name in file.attr_names().map_err(h5err(path, "listing attributes"))? {
        if let Ok(a) = file.attr(&name) {
            if let Ok(v) = a.read_scalar::<VarLenUnicode>() {
                strings.insert(name, v.as_str().to_string());
            }
        }
    }
    let num = |name: &str| read_f64s(file, name, path, 1).map(|v| v[0]);
    let final_residuals: BTreeMap<String, f64> = serde_json::from_str(
        strings.get("final_residuals").map(String::as_str).unwrap_or("{}"),
    )
    .map_err(|e| WindError::Invalid {
        path: path.to_path_buf(),
        field: "final_residuals".into(),
        reason: e.to_string(),
    })?;
    let s = |name: &str| strings.get(name).cloned().unwrap_or_default();
    let c = num("converged")?;
    if c != 0.0 && c != 1.0 {
        return Err(invalid(path, "converged", format!("expected 0 or 1, found {c}")));
    }
    let converged = c == 1.0;
    let meta = WindMeta {
        name: s("name"),
        speed_ms: num("speed_ms")?,
        direction_deg: num("direction_deg")?,
        geometry_sha256: s("geometry_sha256"),
        openfoam_version: s("openfoam_version"),
        solver: s("solver"),
        n_cfd_cells: num("n_cfd_cells")? as u64,
        iterations: num("iterations")? as u64,
        converged,
        convergence_criterion: s("convergence_criterion"),
        final_residuals,
        generator_version: s("generator_version"),
        created: s("created"),
    };
    let frame = read_frame(file, path)?;
    Ok(AssetHeader { grid, meta, frame, strings })
}

/// `NAME_xyz` (new assets) or `NAME` (assets as first shipped); both must agree.
fn grid_attr(file: &hdf5::File, name: &str, path: &Path) -> Result<Vec<f64>, WindError> {
    let named = format!("{name}_xyz");
    let has = |n: &str| file.attr(n).is_ok();
    match (has(&named), has(name)) {
        (true, true) => {
            let a = read_f64s(file, &named, path, 3)?;
            let b = read_f64s(file, name, path, 3)?;
            if a.iter().zip(&b).any(|(x, y)| x.to_bits() != y.to_bits()) {
                return Err(invalid(path, &named, format!("{a:?} disagrees with `{name}` {b:?}")));
            }
            Ok(a)
        }
        (true, false) => read_f64s(file, &named, path, 3),
        _ => read_f64s(file, name, path, 3),
    }
}

fn read_frame(file: &hdf5::File, path: &Path) -> Result<Option<LocalFrame>, WindError> {
    let Ok(crs) = file.dataset("crs") else { return Ok(None) };
    let num = |name: &str| -> Result<f64, WindError> {
        let a = crs.attr(name).map_err(|_| WindError::Missing {
            path: path.to_path_buf(),
            what: "attribute of `crs`",
            name: name.into(),
        })?;
        let v: f64 = a.read_scalar().map_err(|e| invalid(path, name, format!("expected a number: {e}")))?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(invalid(path, name, format!("expected a finite number, found {v}")))
        }
    };
    let mut fr =
        LocalFrame::new(num("longitude_of_projection_origin")?, num("latitude_of_projection_origin")?);
    fr.earth_radius_m = num("earth_radius")?;
    Ok(Some(fr))
}

/// Reads and checks a whole asset.
///
/// # Errors
/// Everything [`read_header`] reports, plus [`WindError::Shape`] naming the
/// dataset whose shape is not the grid's (z, y, x) and
/// [`WindError::Missing`] for an absent dataset.
pub fn read_asset(path: &Path) -> Result<WindField, WindError> {
    let file = open(path)?;
    let h = header_of(&file, path)?;
    let [nx, ny, nz] = h.grid.shape;
    let expected = vec![nz, ny, nx];
    let get = |name: &str| -> Result<hdf5::Dataset, WindError> {
        let ds = file.dataset(name).map_err(|_| WindError::Missing {
            path: path.to_path_buf(),
            what: "dataset",
            name: name.into(),
        })?;
        let shape = ds.shape();
        if shape != expected {
            return Err(WindError::Shape {
                path: path.to_path_buf(),
                field: name.into(),
                expected: expected.clone(),
                found: shape,
            });
        }
        Ok(ds)
    };
    use hdf5::types::{FloatSize, IntSize, TypeDescriptor};
    // HDF5 converts on read (an int16 `u` or a float `solid` of 0.5 would
    // come back as numbers); the schema's dtypes are checked first instead.
    let typed = |name: &str, want: TypeDescriptor, want_name: &str| -> Result<hdf5::Dataset, WindError> {
        let ds = get(name)?;
        let td = ds
            .dtype()
            .and_then(|t| t.to_descriptor())
            .map_err(h5err(path, format!("reading the type of `{name}`")))?;
        if td != want {
            return Err(invalid(path, name, format!("stored as {}, expected {want_name}", type_name(&td))));
        }
        Ok(ds)
    };
    let mut f32s: Vec<Vec<f32>> = Vec::with_capacity(5);
    for name in DATA_F32 {
        let v = typed(name, TypeDescriptor::Float(FloatSize::U4), "float32")?
            .read_raw::<f32>()
            .map_err(h5err(path, format!("reading `{name}` as float32")))?;
        f32s.push(v);
    }
    let solid = typed("solid", TypeDescriptor::Unsigned(IntSize::U1), "uint8 (0 or 1)")?
        .read_raw::<u8>()
        .map_err(h5err(path, "reading `solid` as uint8"))?;
    check_coordinates(&file, &h.grid, path)?;
    let mut it = f32s.into_iter();
    let mut next = || it.next().unwrap_or_default();
    let field = WindField {
        grid: h.grid,
        u: next(),
        v: next(),
        w: next(),
        k: next(),
        epsilon: next(),
        solid,
        meta: h.meta,
    };
    check_values(&field, path)?;
    Ok(field)
}

fn type_name(td: &hdf5::types::TypeDescriptor) -> String {
    use hdf5::types::TypeDescriptor as T;
    match td {
        T::Integer(s) => format!("int{}", *s as usize * 8),
        T::Unsigned(s) => format!("uint{}", *s as usize * 8),
        T::Float(s) => format!("float{}", *s as usize * 8),
        T::Boolean => "bool".into(),
        other => format!("{other:?}"),
    }
}

/// The coordinate datasets `x y z` hold the cell centres the root attributes describe.
fn check_coordinates(file: &hdf5::File, g: &Grid, path: &Path) -> Result<(), WindError> {
    for (axis, name) in ["x", "y", "z"].into_iter().enumerate() {
        let ds = file.dataset(name).map_err(|_| WindError::Missing {
            path: path.to_path_buf(),
            what: "coordinate dataset",
            name: name.into(),
        })?;
        let n = g.shape[axis];
        if ds.shape() != vec![n] {
            return Err(WindError::Shape {
                path: path.to_path_buf(),
                field: name.into(),
                expected: vec![n],
                found: ds.shape(),
            });
        }
        let c: Vec<f64> = ds.read_raw().map_err(h5err(path, format!("reading `{name}`")))?;
        let tol = 1e-6 * g.spacing[axis].max(g.origin[axis].abs());
        if let Some(i) = (0..n).find(|&i| {
            let d = (c[i] - (g.origin[axis] + (i as f64 + 0.5) * g.spacing[axis])).abs();
            d.is_nan() || d > tol
        }) {
            return Err(invalid(
                path,
                name,
                format!(
                    "cell centre {i} is {}, the grid (origin {}, spacing {}) puts it at {}",
                    c[i],
                    g.origin[axis],
                    g.spacing[axis],
                    g.origin[axis] + (i as f64 + 0.5) * g.spacing[axis]
                ),
            ));
        }
    }
    Ok(())
}

/// Whether the coordinate datasets of `path` are dimension scales (used by
/// tests and `teevtol info`).
pub fn has_dimension_scales(path: &Path) -> Result<bool, WindError> {
    let file = open(path)?;
    for name in ["x", "y", "z"] {
        let ds = file.dataset(name).map_err(|_| WindError::Missing {
            path: PathBuf::from(path),
            what: "dataset",
            name: name.into(),
        })?;
        if !h5ds::is_scale(&ds) {
            return Ok(false);
        }
    }
    Ok(true)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> WindField {
        let grid = Grid { origin: [-50.0, 20.0, 0.0], spacing: [10.0, 10.0, 5.0], shape: [7, 5, 3] };
        let n = grid.n_cells();
        let solid: Vec<u8> = (0..n).map(|i| u8::from(i % 11 == 0)).collect();
        let mut f = WindField::uniform(grid, solid, [3.0, -1.0, 0.25]);
        f.k = (0..n).map(|i| i as f32 * 0.01).collect();
        f.epsilon = (0..n).map(|i| (i as f32).sqrt()).collect();
        f.meta = WindMeta {
            name: "D090-S08".into(),
            speed_ms: 8.0,
            direction_deg: 90.0,
            geometry_sha256: "ab".repeat(32),
            openfoam_version: "v1912".into(),
            solver: "simpleFoam".into(),
            n_cfd_cells: 12345,
            iterations: 321,
            converged: true,
            convergence_criterion: "residuals<1e-5".into(),
            final_residuals: [("Ux".to_string(), 9e-6), ("p".to_string(), 8e-6)].into_iter().collect(),
            generator_version: "teevtol 0.1.0".into(),
            created: "2026-12-15T15:00:00Z".into(),
        };
        f
    }

    #[test]
    fn round_trip_keeps_every_value_and_attribute() {
        let dir = tempfile::tempdir().unwrap();
        for c in
            [Compression::default(), Compression::BloscZstd(5), Compression::None, Compression::BloscLz(5)]
        {
            let p = dir.path().join(format!("a-{c}.h5"));
            let f = sample();
            let mut opts = WriteOptions { compression: c, ..Default::default() };
            opts.extra_attrs.insert("inputs_sha256".into(), "cafe".into());
            write_asset(&p, &f, &opts).unwrap();
            let g = read_asset(&p).unwrap();
            assert_eq!(g, f, "round trip with {c}");
            assert!(has_dimension_scales(&p).unwrap());
            assert_eq!(read_header(&p).unwrap().strings["inputs_sha256"], "cafe");
        }
    }

    #[test]
    fn wrong_lengths_are_refused_before_touching_disk() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("bad.h5");
        let mut f = sample();
        f.k.pop();
        let e = write_asset(&p, &f, &WriteOptions::default()).unwrap_err();
        assert!(e.to_string().contains("`k`"), "{e}");
        assert!(!p.exists());
    }

    #[test]
    fn reader_names_file_and_field_on_bad_schema_and_shape() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("x.h5");
        write_asset(&p, &sample(), &WriteOptions::default()).unwrap();
        {
            let f = h5file::open(&p, h5file::Mode::ReadWrite).unwrap();
            f.delete_attr("schema").unwrap();
            f.new_attr::<VarLenUnicode>()
                .shape(())
                .create("schema")
                .unwrap()
                .write_scalar(&VarLenUnicode::from_str("other/2").unwrap())
                .unwrap();
        }
        let e = read_asset(&p).unwrap_err().to_string();
        assert!(e.contains("x.h5") && e.contains("other/2") && e.contains(SCHEMA), "{e}");

        let p2 = dir.path().join("y.h5");
        write_asset(&p2, &sample(), &WriteOptions::default()).unwrap();
        {
            let f = h5file::open(&p2, h5file::Mode::ReadWrite).unwrap();
            f.unlink("w").unwrap();
            f.new_dataset::<f32>().shape((1, 2, 3)).create("w").unwrap();
        }
        let e = read_asset(&p2).unwrap_err().to_string();
        assert!(e.contains("y.h5") && e.contains("`w`") && e.contains("[3, 5, 7]"), "{e}");
    }

    /// Writes `sample()` to `name` in `dir`, then lets `edit` change it with plain HDF5.
    fn edited(dir: &Path, name: &str, edit: impl FnOnce(&hdf5::File)) -> PathBuf {
        let p = dir.join(name);
        write_asset(&p, &sample(), &WriteOptions::default()).unwrap();
        let f = h5file::open(&p, h5file::Mode::ReadWrite).unwrap();
        edit(&f);
        f.close().unwrap();
        p
    }

    fn replace<T: hdf5::H5Type>(f: &hdf5::File, name: &str, data: &[T]) {
        f.unlink(name).unwrap();
        let view = ndarray::ArrayView3::from_shape((3, 5, 7), data).unwrap();
        f.new_dataset_builder().with_data(&view).create(name).unwrap();
    }

    #[test]
    fn wrong_dtypes_and_values_are_refused_on_read() {
        // Regressions: HDF5 converted an int16 `u` and a float `solid` (0.5 → 0,
        // the buildings vanished) silently; NaN wind passed.
        let dir = tempfile::tempdir().unwrap();
        let n = 105;
        type Edit<'a> = Box<dyn FnOnce(&hdf5::File) + 'a>;
        let cases: Vec<(&str, Edit<'_>, &str)> = vec![
            (
                "int16 u",
                Box::new(|f| replace(f, "u", &vec![3i16; n])),
                "`u` is invalid: stored as int16, expected float32",
            ),
            (
                "float solid",
                Box::new(|f| replace(f, "solid", &vec![0.5f64; n])),
                "`solid` is invalid: stored as float64",
            ),
            (
                "solid 2",
                Box::new(|f| replace(f, "solid", &vec![2u8; n])),
                "`solid` is invalid: expected 0 or 1, found 2",
            ),
            (
                "NaN v",
                Box::new(|f| {
                    let mut v = vec![1.0f32; n];
                    v[8] = f32::NAN;
                    replace(f, "v", &v)
                }),
                "`v` is invalid: expected finite values, found NaN at (z, y, x) = (0, 1, 1)",
            ),
            (
                "negative k",
                Box::new(|f| replace(f, "k", &vec![-1.0f32; n])),
                "`k` is invalid: expected finite non-negative",
            ),
            (
                "shifted x",
                Box::new(|f| {
                    f.unlink("x").unwrap();
                    f.new_dataset_builder().with_data(&[0.0f64; 7]).create("x").unwrap();
                }),
                "`x` is invalid: cell centre 0 is 0",
            ),
            (
                "NaN origin",
                Box::new(|f| {
                    for a in ["origin", "origin_xyz"] {
                        f.delete_attr(a).unwrap();
                        f.new_attr_builder().with_data(&[f64::NAN, 0.0, 0.0]).create(a).unwrap();
                    }
                }),
                "`origin` is invalid: expected three finite numbers",
            ),
            (
                "old and new grid names disagree",
                Box::new(|f| {
                    f.delete_attr("spacing").unwrap();
                    f.new_attr_builder().with_data(&[1.0f64, 1.0, 1.0]).create("spacing").unwrap();
                }),
                "`spacing_xyz` is invalid",
            ),
            (
                "converged 2",
                Box::new(|f| {
                    f.delete_attr("converged").unwrap();
                    f.new_attr::<i64>().shape(()).create("converged").unwrap().write_scalar(&2).unwrap();
                }),
                "`converged` is invalid: expected 0 or 1, found 2",
            ),
        ];
        for (i, (what, edit, says)) in cases.into_iter().enumerate() {
            let p = edited(dir.path(), &format!("e{i}.h5"), edit);
            let e = read_asset(&p).err().unwrap_or_else(|| panic!("{what}: read back")).to_string();
            assert!(e.contains(&format!("e{i}.h5")) && e.contains(says), "{what}: {e}");
        }
    }

    #[test]
    fn bad_values_are_refused_on_write_before_touching_disk() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("w.h5");
        let mut cases: Vec<(WindField, &str)> = Vec::new();
        let mut f = sample();
        f.u[3] = f32::INFINITY;
        cases.push((f, "`u` is invalid: expected finite values, found inf"));
        let mut f = sample();
        f.solid[0] = 3;
        cases.push((f, "`solid` is invalid: expected 0 or 1, found 3"));
        let mut f = sample();
        f.epsilon[1] = -0.5;
        cases.push((f, "`epsilon` is invalid"));
        let mut f = sample();
        f.grid.origin[1] = f64::NAN;
        cases.push((f, "`origin` is invalid"));
        for (f, says) in cases {
            let e = write_asset(&p, &f, &WriteOptions::default()).unwrap_err().to_string();
            assert!(e.contains("w.h5") && e.contains(says), "{e}");
            assert!(!p.exists());
        }
    }

    #[test]
    fn cf_names_and_the_grid_mapping_are_written_and_the_frame_reads_back() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("cf.h5");
        let frame = LocalFrame::new(24.944290350000003, 60.1715863);
        write_asset(&p, &sample(), &WriteOptions { frame: Some(frame), ..Default::default() }).unwrap();
        let h = read_header(&p).unwrap();
        assert_eq!(h.frame, Some(frame));
        let f = h5file::open(&p, h5file::Mode::Read).unwrap();
        let s = |ds: &str, a: &str| -> String {
            f.dataset(ds)
                .unwrap()
                .attr(a)
                .unwrap()
                .read_scalar::<VarLenUnicode>()
                .unwrap()
                .as_str()
                .to_string()
        };
        assert_eq!(s("u", "standard_name"), "eastward_wind");
        assert_eq!(s("w", "standard_name"), "upward_air_velocity");
        assert_eq!(s("z", "positive"), "up");
        assert_eq!(s("x", "standard_name"), "projection_x_coordinate");
        assert_eq!(s("solid", "grid_mapping"), "crs");
        assert!(s("crs", "crs_wkt").contains("Longitude of natural origin\",24.944290350000003"));
        let shape: Vec<i64> = f.attr("shape_xyz").unwrap().read_raw().unwrap();
        assert_eq!(shape, vec![7, 5, 3]);
        // Without a frame there is no grid mapping (and none is invented).
        let q = dir.path().join("plain.h5");
        write_asset(&q, &sample(), &WriteOptions::default()).unwrap();
        assert_eq!(read_header(&q).unwrap().frame, None);
    }

    #[test]
    fn assets_without_the_named_grid_attributes_still_read() {
        // Assets as first shipped carry only `origin`, `spacing`, `shape`.
        let dir = tempfile::tempdir().unwrap();
        let p = edited(dir.path(), "old.h5", |f| {
            for a in ["origin_xyz", "spacing_xyz", "shape_xyz", "axis_order_of_arrays"] {
                f.delete_attr(a).unwrap();
            }
        });
        assert_eq!(read_asset(&p).unwrap(), sample());
    }

    #[test]
    fn default_chunks_are_whole_balanced_levels_under_a_mebibyte() {
        assert_eq!(default_chunk([106, 170, 10]), [10, 170, 106]);
        let c = default_chunk([1000, 1000, 10]);
        assert_eq!(c, [1, 1000, 1000]);
        // 360 KB per level: two levels per chunk, five chunks, no padding.
        assert_eq!(default_chunk([300, 300, 10]), [2, 300, 300]);
        // 7 levels fit, 11 levels: two chunks of 6, not 7 + 4.
        assert_eq!(default_chunk([100, 360, 11]), [6, 360, 100]);
    }

    #[test]
    fn compression_parses_from_cli_strings() {
        assert_eq!("zstd".parse::<Compression>().unwrap(), Compression::BloscZstd(5));
        assert_eq!("deflate:9".parse::<Compression>().unwrap(), Compression::ShuffleDeflate(9));
        assert!("brotli".parse::<Compression>().is_err());
    }
}
