//! OpenStreetMap PBF → `CityMesh`: filter, project, clean, resolve
//! building/part overlaps, extrude, check, and report what was kept and why
//! the rest was dropped.

use std::collections::BTreeMap;
use std::path::Path;

use serde::Serialize;

use super::error::CityError;
use super::extrude::extrude;
use super::footprint::{Footprint, LocalFrame};
use super::height::HeightSource;
use super::mesh::{CityMesh, MeshObject};
use super::osm::{point_in_ring, read_buildings, BuildingKind, DroppedBuilding, OsmBuilding, OsmCounts};

/// A `building` outline is dropped in favour of its `building:part`s when
/// the parts whose centroids lie inside it cover at least this fraction of
/// its footprint: the parts then model it (with their own heights), and
/// keeping the outline would stack a second, overlapping solid on them.
/// Below that the outline is kept and the overlap is counted in the report
/// (the mask's winding rule and snappyHexMesh both handle overlaps).
pub const PART_COVER_FRACTION: f64 = 0.5;

/// Longitude/latitude box `[lon0, lat0, lon1, lat1]`, degrees.
pub type LonLatBbox = [f64; 4];

/// Parses `lon0,lat0,lon1,lat1`.
///
/// # Errors
/// [`CityError::BadBbox`] when it is not four ordered numbers in range.
pub fn parse_bbox(text: &str) -> Result<LonLatBbox, CityError> {
    let bad = |reason: &str| CityError::BadBbox { text: text.to_string(), reason: reason.to_string() };
    let v: Vec<f64> = text
        .split(',')
        .map(|s| s.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| bad("not four numbers"))?;
    let [lon0, lat0, lon1, lat1] = <[f64; 4]>::try_from(v).map_err(|_| bad("not four numbers"))?;
    if !(lon0 < lon1 && lat0 < lat1) {
        return Err(bad("needs lon0 < lon1 and lat0 < lat1"));
    }
    if lon0 < -180.0 || lon1 > 180.0 || lat0 < -90.0 || lat1 > 90.0 {
        return Err(bad("outside -180..180 / -90..90"));
    }
    Ok([lon0, lat0, lon1, lat1])
}

#[derive(Clone, Debug, Default, Serialize)]
pub struct HeightSources {
    pub height_tag: usize,
    pub levels_tag: usize,
    pub default: usize,
}

/// What happened to the OSM buildings.
#[derive(Clone, Debug, Serialize)]
pub struct OsmBuildReport {
    pub source_counts: OsmCounts,
    pub frame: LocalFrame,
    pub kept: usize,
    pub kept_buildings: usize,
    pub kept_parts: usize,
    /// Kept building outlines that partly overlap kept parts.
    pub outlines_overlapping_parts: usize,
    pub height_sources: HeightSources,
    pub dropped: usize,
    pub dropped_by_reason: BTreeMap<String, usize>,
    pub dropped_list: Vec<DroppedBuilding>,
}

struct Candidate {
    b: OsmBuilding,
    footprints: Vec<Footprint>,
}

fn centroid(fp: &Footprint) -> [f64; 2] {
    let r = &fp.outer;
    let n = r.len();
    let (mut cx, mut cy, mut a) = (0.0, 0.0, 0.0);
    for i in 0..n {
        let (p, q) = (r[i], r[(i + 1) % n]);
        let c = p[0] * q[1] - q[0] * p[1];
        cx += (p[0] + q[0]) * c;
        cy += (p[1] + q[1]) * c;
        a += c;
    }
    [cx / (3.0 * a), cy / (3.0 * a)]
}

fn covers(fp: &Footprint, p: [f64; 2]) -> bool {
    point_in_ring(p, &fp.outer) && !fp.holes.iter().any(|h| point_in_ring(p, h))
}

/// The reason's category for the summary table: numbers replaced by `N`.
fn reason_key(reason: &str) -> String {
    let mut out = String::with_capacity(reason.len());
    let mut in_num = false;
    for ch in reason.chars() {
        let numeric = ch.is_ascii_digit() || (in_num && ch == '.');
        if numeric && !in_num {
            out.push('N');
        } else if !numeric {
            out.push(ch);
        }
        in_num = numeric;
    }
    out
}

/// Reads `pbf` and builds one closed, outward solid per kept building
/// (objects named `way_<id>` / `relation_<id>`), in the local frame centred
/// on the lon/lat bounding box of the buildings inside `bbox` (all of them
/// when `bbox` is `None`).
///
/// # Errors
/// [`CityError::Pbf`] when the file cannot be read;
/// [`CityError::NoBuildings`] when nothing survives.
pub fn city_from_osm(pbf: &Path, bbox: Option<LonLatBbox>) -> Result<(CityMesh, OsmBuildReport), CityError> {
    let osm = read_buildings(pbf)?;
    let mut dropped = osm.dropped;
    let mut inside = Vec::new();
    for b in osm.buildings {
        let all_in = bbox.is_none_or(|[x0, y0, x1, y1]| {
            b.polygons
                .iter()
                .all(|p| p.outer.iter().all(|q| q[0] >= x0 && q[0] <= x1 && q[1] >= y0 && q[1] <= y1))
        });
        if all_in {
            inside.push(b);
        } else {
            dropped.push(DroppedBuilding { osm_id: b.osm_id, reason: "not entirely inside the bbox".into() });
        }
    }
    if inside.is_empty() {
        return Err(CityError::NoBuildings {
            path: pbf.to_owned(),
            detail: format!("{} dropped", dropped.len()),
        });
    }
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in inside.iter().flat_map(|b| b.polygons.iter().flat_map(|p| p.outer.iter())) {
        for a in 0..2 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
        }
    }
    let frame = LocalFrame::new(0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]));

    let mut cands: Vec<Candidate> = Vec::new();
    for b in inside {
        let mut footprints = Vec::new();
        let mut first_err = None;
        for p in &b.polygons {
            match Footprint::from_lonlat(p, &frame) {
                Ok(fp) => footprints.push(fp),
                Err(e) => {
                    first_err.get_or_insert(e);
                }
            }
        }
        if footprints.is_empty() {
            dropped.push(DroppedBuilding { osm_id: b.osm_id, reason: first_err.unwrap_or_default() });
        } else {
            cands.push(Candidate { b, footprints });
        }
    }

    // Building outlines covered by their parts give way to the parts.
    let part_centroids: Vec<([f64; 2], f64)> = cands
        .iter()
        .filter(|c| c.b.kind == BuildingKind::Part)
        .flat_map(|c| c.footprints.iter().map(|f| (centroid(f), f.area())))
        .collect();
    let mut overlapping = 0;
    let mut kept_cands = Vec::with_capacity(cands.len());
    for c in cands {
        if c.b.kind == BuildingKind::Building {
            let area: f64 = c.footprints.iter().map(Footprint::area).sum();
            let (n_parts, part_area) = part_centroids
                .iter()
                .filter(|(p, _)| c.footprints.iter().any(|f| covers(f, *p)))
                .fold((0, 0.0), |(n, a), (_, pa)| (n + 1, a + pa));
            if n_parts > 0 && part_area >= PART_COVER_FRACTION * area {
                dropped.push(DroppedBuilding {
                    osm_id: c.b.osm_id,
                    reason: format!(
                        "outline covered by its building:part elements ({n_parts} parts, {:.0} % of the footprint)",
                        100.0 * (part_area / area).min(1.0)
                    ),
                });
                continue;
            }
            if n_parts > 0 {
                overlapping += 1;
            }
        }
        kept_cands.push(c);
    }

    let mut objects = Vec::new();
    let mut report_sources = HeightSources::default();
    let (mut kept_buildings, mut kept_parts) = (0, 0);
    for c in kept_cands {
        let name = c.b.osm_id.replace('/', "_");
        let mut obj = MeshObject { name: name.clone(), vertices: Vec::new(), triangles: Vec::new() };
        let mut err = None;
        for fp in &c.footprints {
            match extrude(fp, c.b.height_m) {
                Ok(prism) => {
                    let base = obj.vertices.len() as u32;
                    obj.vertices.extend(prism.vertices);
                    obj.triangles.extend(prism.triangles.iter().map(|t| t.map(|i| i + base)));
                }
                Err(e) => err = Some(e),
            }
        }
        if let Some(e) = err {
            dropped.push(DroppedBuilding { osm_id: c.b.osm_id, reason: e });
            continue;
        }
        // The same checks a user OBJ gets; a failure here drops the building.
        // Outer rings of one relation that touch each other share wall edges
        // (four faces on an edge); those become one object per ring instead.
        let n_polys = c.footprints.len();
        let checked = (CityMesh { objects: vec![obj.clone()] }).checked_strict(pbf).or_else(|e| {
            if n_polys < 2 {
                return Err(e);
            }
            let split = c
                .footprints
                .iter()
                .enumerate()
                .map(|(k, fp)| {
                    let prism = extrude(fp, c.b.height_m).expect("extruded above");
                    MeshObject {
                        name: format!("{name}_{k}"),
                        vertices: prism.vertices,
                        triangles: prism.triangles,
                    }
                })
                .collect();
            CityMesh { objects: split }.checked_strict(pbf).map_err(|_| e)
        });
        match checked {
            Ok((m, _)) => objects.extend(m.objects),
            Err(e) => {
                dropped.push(DroppedBuilding {
                    osm_id: c.b.osm_id,
                    reason: format!("solid fails its check: {e}"),
                });
                continue;
            }
        }
        match c.b.height_source {
            HeightSource::Height => report_sources.height_tag += 1,
            HeightSource::Levels => report_sources.levels_tag += 1,
            HeightSource::Default => report_sources.default += 1,
        }
        match c.b.kind {
            BuildingKind::Building => kept_buildings += 1,
            BuildingKind::Part => kept_parts += 1,
        }
    }
    if objects.is_empty() {
        return Err(CityError::NoBuildings {
            path: pbf.to_owned(),
            detail: format!("{} dropped", dropped.len()),
        });
    }
    let mut by_reason = BTreeMap::new();
    for d in &dropped {
        *by_reason.entry(reason_key(&d.reason)).or_insert(0) += 1;
    }
    let report = OsmBuildReport {
        source_counts: osm.counts,
        frame,
        kept: kept_buildings + kept_parts,
        kept_buildings,
        kept_parts,
        outlines_overlapping_parts: overlapping,
        height_sources: report_sources,
        dropped: dropped.len(),
        dropped_by_reason: by_reason,
        dropped_list: dropped,
    };
    Ok((CityMesh { objects }, report))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bbox_parsing() {
        assert_eq!(parse_bbox("24.9,60.1,25.0,60.2").unwrap(), [24.9, 60.1, 25.0, 60.2]);
        assert!(parse_bbox("25,60,24,61").is_err());
        assert!(parse_bbox("a,b,c,d").is_err());
        assert!(parse_bbox("1,2,3").is_err());
    }

    #[test]
    fn reason_keys_group_ids_away() {
        assert_eq!(reason_key("node 123 is missing from the extract"), "node N is missing from the extract");
        assert_eq!(reason_key("area 0.52 m² is below 1 m²"), "area N m² is below N m²");
    }
}
