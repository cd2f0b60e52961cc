//! City geometry: OpenStreetMap buildings → closed solids (OBJ), user OBJ
//! checks, the voxel `solid` mask and obstacle distances, the 18 areas and
//! OD-pair sets.
//!
//! The API other stages code against:
//! - [`CityMesh`] — named closed solids; [`CityMesh::load_obj`] reads an OBJ
//!   with tobj and checks it (watertight: every edge in exactly two faces;
//!   consistent winding; no degenerate faces; outward; sane extent),
//!   repairing what is safe (welding, dropping degenerate faces, flipping
//!   faces or inward shells) and refusing the rest with the object named;
//!   [`CityMesh::write_obj`]; [`CityMesh::bbox`].
//! - [`grid_for_mesh`] — the [`Grid`](crate::Grid) over a mesh: origin at
//!   the lower corner, ground at z = 0, horizontal extent = bounding box +
//!   [`GRID_MARGIN_M`] (20 m) per side with corners on multiples of the
//!   spacing, ceiling [`CEILING_ABOVE_TALLEST_M`] (30 m) above the tallest
//!   building rounded up to whole cells; [`DEFAULT_SPACING_M`] = 10 m.
//! - [`solid_mask`] — 1 where a cell centre is inside a building or below
//!   ground ((z, y, x) order). A column scan with a winding number, so
//!   overlapping solids (a building and its parts) are fine. Ties: a box
//!   [min, max) holds the centres with min <= x < max and min <= y < max
//!   (half-open like `Grid::cell_of_point`) and min <= z <= max (a centre
//!   exactly at roof height is solid). [`solid_mask_parry`] is the parry3d point-containment reference
//!   it is tested (identical on Helsinki at 10 m) and benchmarked against.
//! - [`ObstacleDistances::compute`] — metres from each cell centre to the
//!   nearest solid cell face or domain face along ±x, ±y, ±z.
//! - [`OdSet`] (`teevtol-od/1`, [`OdSet::load`]/[`OdSet::save`]) and
//!   [`sample_od_set`]; [`areas`] gives the 18 areas.
//! - [`CityGridFile`] (`<name>.grid.json`) and [`City::load`], which loads
//!   grid json + OBJ (sha256 checked) and recomputes mask and distances.
//!
//! The local frame of OSM-derived cities is [`LocalFrame`]: equirectangular
//! about the centre of the buildings' lon/lat box, x east, y north, z up,
//! metres, ground at z = 0. Heights: `height`, else `building:levels` ×
//! [`STOREY_HEIGHT_M`] (3 m), else [`DEFAULT_HEIGHT_M`] (9 m). Every solid
//! stands on the ground: `min_height` / `building:min_level` are not used,
//! so raised parts and roofs on pillars are filled down to z = 0. A
//! `building` outline whose `building:part`s cover at least
//! [`PART_COVER_FRACTION`] of it is replaced by the parts.
//!
//! The OBJ has one `g` group per building (`way_<id>`, `relation_<id>`,
//! `relation_<id>_<k>` for touching outer rings of one relation); OpenFOAM
//! reads each group as a surface region.
//!
//! ```
//! use teevtol::city::{box_object, grid_for_mesh, solid_mask, CityMesh, ObstacleDistances};
//! let mesh = CityMesh { objects: vec![box_object("b", [0.0, 0.0, 0.0], [20.0, 20.0, 20.0])] };
//! let grid = grid_for_mesh(&mesh, 10.0);
//! let solid = solid_mask(&mesh, &grid);
//! assert_eq!(solid.iter().filter(|&&s| s == 1).count(), 8);
//! let d = ObstacleDistances::compute(&grid, &solid);
//! assert_eq!(d.up.len(), grid.n_cells());
//! ```

mod build;
mod distances;
mod error;
mod extrude;
mod footprint;
mod grid_file;
mod height;
mod mesh;
mod od;
mod osm;
mod voxel;

pub use build::{city_from_osm, parse_bbox, HeightSources, LonLatBbox, OsmBuildReport, PART_COVER_FRACTION};
pub use distances::ObstacleDistances;
pub use error::CityError;
pub use footprint::{LocalFrame, EARTH_RADIUS_M};
pub use grid_file::{City, CityGridFile, CITY_GRID_SCHEMA};
pub use height::{
    building_height, parse_height_m, parse_levels, HeightSource, DEFAULT_HEIGHT_M, STOREY_HEIGHT_M,
};
pub use mesh::{box_object, Aabb, CityMesh, MeshObject, RepairLog, MAX_EXTENT_M, MIN_EXTENT_M};
pub use od::{
    area_of, areas, cell_distance_m, free_components, pair_name, sample_od_set, Area, DistanceBounds,
    OdClass, OdConfig, OdPair, OdSet, Pools, Population, AREAS_LONG, AREAS_SHORT, OD_SCHEMA, POOL_PREFIX,
    POPULATION_PREFIX,
};
pub use osm::{read_buildings, BuildingKind, DroppedBuilding, OsmBuilding, OsmBuildings, OsmCounts};
pub use voxel::{
    count_solid, grid_for_mesh, solid_mask, solid_mask_parry, CEILING_ABOVE_TALLEST_M, DEFAULT_SPACING_M,
    GRID_MARGIN_M,
};
