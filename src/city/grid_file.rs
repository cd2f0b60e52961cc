//! `assets/city/<name>.grid.json`: the voxel grid of a city OBJ with the
//! parameters that made it and the OBJ's sha256, and [`City`], the loaded
//! bundle (mesh, grid, solid mask, obstacle distances) other stages use.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::distances::ObstacleDistances;
use super::error::CityError;
use super::footprint::LocalFrame;
use super::mesh::CityMesh;
use super::voxel::{count_solid, grid_for_mesh, solid_mask, CEILING_ABOVE_TALLEST_M, GRID_MARGIN_M};
use crate::util::{sha256_file, write_atomic};
use crate::Grid;

pub const CITY_GRID_SCHEMA: &str = "teevtol-city-grid/1";

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CityGridFile {
    pub schema: String,
    pub city: String,
    pub grid: Grid,
    pub spacing_m: f64,
    pub margin_m: f64,
    pub ceiling_above_tallest_m: f64,
    /// Top of the grid, metres above ground.
    pub ceiling_m: f64,
    pub tallest_m: f64,
    /// The OBJ's file name, relative to this file's folder.
    pub obj: String,
    pub obj_sha256: String,
    /// Present when the OBJ came from OSM: the projection it was made in.
    pub frame: Option<LocalFrame>,
    pub solid_cells: usize,
    pub free_cells: usize,
}

/// A city ready for the other stages.
#[derive(Clone, Debug)]
pub struct City {
    pub name: String,
    pub mesh: CityMesh,
    pub grid: Grid,
    /// (z, y, x) order, 1 = solid.
    pub solid: Vec<u8>,
    pub distances: ObstacleDistances,
    pub obj_path: PathBuf,
    pub obj_sha256: String,
}

impl CityGridFile {
    /// Describes the grid [`grid_for_mesh`] puts over `mesh`.
    pub fn describe(
        city: &str,
        mesh: &CityMesh,
        grid: &Grid,
        solid: &[u8],
        obj_path: &Path,
        obj_sha256: &str,
        frame: Option<LocalFrame>,
    ) -> Self {
        let tallest = mesh.bbox().map_or(0.0, |b| b.max[2]);
        let solid_cells = count_solid(solid);
        CityGridFile {
            schema: CITY_GRID_SCHEMA.into(),
            city: city.into(),
            grid: *grid,
            spacing_m: grid.spacing[0],
            margin_m: GRID_MARGIN_M,
            ceiling_above_tallest_m: CEILING_ABOVE_TALLEST_M,
            ceiling_m: grid.upper()[2],
            tallest_m: tallest,
            obj: obj_path.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default(),
            obj_sha256: obj_sha256.into(),
            frame,
            solid_cells,
            free_cells: grid.n_cells() - solid_cells,
        }
    }

    /// # Errors
    /// [`CityError::Io`], [`CityError::Json`], [`CityError::Schema`].
    pub fn load(path: impl AsRef<Path>) -> Result<Self, CityError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| CityError::io(path, e))?;
        let f: CityGridFile = serde_json::from_str(&text).map_err(|e| CityError::Json {
            path: path.to_owned(),
            message: format!("line {}, column {}: {e}", e.line(), e.column()),
        })?;
        if f.schema != CITY_GRID_SCHEMA {
            return Err(CityError::Schema {
                path: path.to_owned(),
                expected: CITY_GRID_SCHEMA,
                found: f.schema,
            });
        }
        Ok(f)
    }

    /// # Errors
    /// [`CityError::Io`].
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), CityError> {
        let path = path.as_ref();
        let text = serde_json::to_string_pretty(self).expect("grid file serialises");
        write_atomic(path, text.as_bytes()).map_err(|e| CityError::io(path, e))
    }
}

impl City {
    /// Loads `<name>.grid.json`, the OBJ it names (checking its sha256 and
    /// the mesh), and recomputes the solid mask and obstacle distances on the
    /// recorded grid.
    ///
    /// # Errors
    /// Any [`CityError`] from reading either file; [`CityError::Json`] when
    /// the OBJ's sha256 differs from the recorded one.
    pub fn load(grid_json: impl AsRef<Path>) -> Result<City, CityError> {
        let grid_json = grid_json.as_ref();
        let f = CityGridFile::load(grid_json)?;
        let obj_path = grid_json.parent().unwrap_or(Path::new(".")).join(&f.obj);
        let sha = sha256_file(&obj_path).map_err(|e| CityError::io(&obj_path, e))?;
        if sha != f.obj_sha256 {
            return Err(CityError::Json {
                path: grid_json.to_owned(),
                message: format!(
                    "obj_sha256 is {}, but {} has sha256 {sha}",
                    f.obj_sha256,
                    obj_path.display()
                ),
            });
        }
        let mesh = CityMesh::load_obj(&obj_path)?;
        let solid = solid_mask(&mesh, &f.grid);
        let distances = ObstacleDistances::compute(&f.grid, &solid);
        Ok(City { name: f.city, mesh, grid: f.grid, solid, distances, obj_path, obj_sha256: sha })
    }

    /// Builds the bundle from a mesh on the default grid of `spacing_m`.
    pub fn from_mesh(
        name: &str,
        mesh: CityMesh,
        spacing_m: f64,
        obj_path: PathBuf,
        obj_sha256: String,
    ) -> City {
        let grid = grid_for_mesh(&mesh, spacing_m);
        let solid = solid_mask(&mesh, &grid);
        let distances = ObstacleDistances::compute(&grid, &solid);
        City { name: name.into(), mesh, grid, solid, distances, obj_path, obj_sha256 }
    }
}
