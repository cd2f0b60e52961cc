//! Building a [`World`] from shipped assets: wind tensors (`teevtol-wind/1`
//! HDF5, read by `wind`) and an OD set (`teevtol-od/1` JSON, read by
//! `city`). The only IO of the flight stage besides config files; the
//! readers themselves live in their stages.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::city::{ObstacleDistances, OdSet};
use crate::wind::{read_asset, WindField, WindMeta};

use super::curriculum::OdPools;
use super::energy::EnergyConfig;
use super::error::FlightError;
use super::scene::{Scene, World};

/// A world with the OD set it was built from (for the evaluation pairs)
/// and the metadata of each field, in scene order.
#[derive(Clone, Debug)]
pub struct AssetWorld {
    pub world: Arc<World>,
    pub od: OdSet,
    pub wind_paths: Vec<PathBuf>,
    pub fields: Vec<WindMeta>,
}

/// Choices of [`load_world_with`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LoadOptions {
    /// Accept assets whose `converged` attribute is false (the CLI's
    /// `--allow-unconverged`); refused otherwise.
    pub allow_unconverged: bool,
    /// Wind-speed randomisation for training: every asset gives one scene
    /// per factor, its wind (and gust sigma) times the factor (empty: each
    /// asset once, as it is). The shipped RANS fields are self-similar in
    /// the inflow speed (D000-S12 times 16/12 is D000-S16 within 0.2 % rms
    /// of U_in), so a scaled field stands for a solved one at that speed.
    pub wind_scales: Vec<f64>,
}

impl Scene {
    /// A scene from a wind field, computing its obstacle distances from the
    /// field's solid mask.
    pub fn new(field: &WindField) -> Scene {
        let d = ObstacleDistances::compute(&field.grid, &field.solid);
        Scene::from_parts(field, [&d.front, &d.back, &d.left, &d.right, &d.up, &d.down])
            .expect("distances computed on the field's own grid have its length")
    }
}

/// Training pools of an OD set, by class.
pub fn pools_of(od: &OdSet) -> OdPools {
    OdPools { stages: [od.pools.near.clone(), od.pools.mid.clone(), od.pools.far.clone()] }
}

/// [`load_world_with`] with the default options (converged assets only).
///
/// # Errors
/// As [`load_world_with`].
pub fn load_world(
    wind_paths: &[PathBuf],
    od_path: &Path,
    energy: &EnergyConfig,
) -> Result<AssetWorld, FlightError> {
    load_world_with(wind_paths, od_path, energy, &LoadOptions::default())
}

/// THE world loader (CLI, bindings, tests): reads the wind assets and the
/// OD set, refuses unconverged assets unless allowed, checks that every
/// asset and the OD set share one grid (naming the files and what differs),
/// and that every OD pair (pools, OD1-3, population) lies on free cells of
/// every field.
///
/// # Errors
/// Unreadable or malformed assets (the readers' errors, naming the file),
/// an unconverged asset, fields on different grids, an OD set on another
/// grid, or an OD cell that is solid in some field.
pub fn load_world_with(
    wind_paths: &[PathBuf],
    od_path: &Path,
    energy: &EnergyConfig,
    options: &LoadOptions,
) -> Result<AssetWorld, FlightError> {
    if wind_paths.is_empty() {
        return Err(FlightError::Empty("no wind assets given".into()));
    }
    if let Some(&bad) = options.wind_scales.iter().find(|f| !(f.is_finite() && **f > 0.0)) {
        return Err(FlightError::WindScale(bad));
    }
    let od = OdSet::load(od_path)?;
    let mut scenes = Vec::with_capacity(wind_paths.len());
    let mut fields = Vec::with_capacity(wind_paths.len());
    for p in wind_paths {
        let mut field = read_asset(p)?;
        field.meta.require_converged(p, options.allow_unconverged)?;
        if field.meta.name.is_empty() {
            field.meta.name = p.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        }
        if let Some(difference) = field.grid.difference(&od.grid) {
            return Err(FlightError::OdGridMismatch {
                path: od_path.to_owned(),
                wind: p.clone(),
                difference,
            });
        }
        if let (Some(first), Some(s0)) = (wind_paths.first(), scenes.first()) {
            let s0: &Scene = s0;
            if let Some(difference) = field.grid.difference(&s0.grid) {
                return Err(FlightError::AssetGridMismatch {
                    path: p.clone(),
                    first: first.clone(),
                    difference,
                });
            }
        }
        let scene = Scene::new(&field);
        if options.wind_scales.is_empty() {
            scenes.push(scene);
            fields.push(field.meta);
            continue;
        }
        for &factor in &options.wind_scales {
            let scaled = scene.scaled(factor);
            let mut meta = field.meta.clone();
            meta.name = scaled.name.clone();
            scenes.push(scaled);
            fields.push(meta);
        }
    }
    let world = World::new(scenes, energy, pools_of(&od))?;
    for e in &od.eval {
        world.check_pair(e.origin, e.dest, &format!("eval pair {}", e.name))?;
    }
    if let Some(pop) = &od.population {
        for (class, p) in pop.pairs.iter() {
            world.check_pair(p.origin, p.dest, &format!("population {class:?} pair"))?;
        }
    }
    Ok(AssetWorld { world, od, wind_paths: wind_paths.to_vec(), fields })
}
