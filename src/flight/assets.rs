//! Building a [`World`] from shipped assets: wind tensors (`teevtol-wind/1`
//! HDF5, read by `wind`) and an OD set (`teevtol-od/1` JSON, read by
//! `city`). The only IO of the flight stage besides config files; the
//! readers themselves live in their stages.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::city::{ObstacleDistances, OdSet};
use crate::wind::{read_asset, WindField};

use super::curriculum::{OdPair, OdPools};
use super::energy::EnergyConfig;
use super::error::FlightError;
use super::scene::{Scene, World};

/// A world with the OD set it was built from (for the evaluation pairs).
#[derive(Clone, Debug)]
pub struct AssetWorld {
    pub world: Arc<World>,
    pub od: OdSet,
    pub wind_paths: Vec<PathBuf>,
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
    let conv =
        |v: &[crate::city::OdPair]| v.iter().map(|p| OdPair { origin: p.origin, dest: p.dest }).collect();
    OdPools { stages: [conv(&od.pools.near), conv(&od.pools.mid), conv(&od.pools.far)] }
}

/// Reads the wind assets and the OD set and checks they share one grid.
///
/// # Errors
/// Unreadable or malformed assets (the readers' errors, naming the file),
/// fields on different grids, an OD set on another grid, or an OD cell that
/// is solid in some field.
pub fn load_world(
    wind_paths: &[PathBuf],
    od_path: &Path,
    energy: &EnergyConfig,
) -> Result<AssetWorld, FlightError> {
    if wind_paths.is_empty() {
        return Err(FlightError::Empty("no wind assets given".into()));
    }
    let od = OdSet::load(od_path)?;
    let mut scenes = Vec::with_capacity(wind_paths.len());
    for p in wind_paths {
        let mut field = read_asset(p)?;
        if field.meta.name.is_empty() {
            field.meta.name = p.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        }
        scenes.push(Scene::new(&field));
    }
    if scenes[0].grid != od.grid {
        return Err(FlightError::OdGridMismatch {
            path: od_path.to_owned(),
            found: Box::new(od.grid),
            expected: Box::new(scenes[0].grid),
        });
    }
    let world = World::new(scenes, energy, pools_of(&od))?;
    for e in &od.eval {
        world.check_pair(&OdPair { origin: e.origin, dest: e.dest }, &format!("eval pair {}", e.name))?;
    }
    Ok(AssetWorld { world, od, wind_paths: wind_paths.to_vec() })
}
