//! Reading buildings out of an OpenStreetMap PBF: closed ways and
//! `type=multipolygon` relations tagged `building=*` or `building:part=*`
//! (`building=no` and `building:part=no` are ignored), with their rings
//! assembled from member ways and resolved to lon/lat.

use std::collections::{HashMap, HashSet};
use std::path::Path;

use osmpbf::{Element, ElementReader, RelMemberType};

use super::error::CityError;
use super::height::{building_height, HeightSource};

/// Whether an OSM element is a whole building or a `building:part`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum BuildingKind {
    Building,
    Part,
}

/// One footprint polygon in lon/lat degrees: an outer ring and its holes,
/// each ring open (first vertex not repeated).
#[derive(Clone, Debug)]
pub struct LonLatPolygon {
    pub outer: Vec<[f64; 2]>,
    pub holes: Vec<Vec<[f64; 2]>>,
}

/// A building as read from OSM, before projection and extrusion.
#[derive(Clone, Debug)]
pub struct OsmBuilding {
    /// `way/<id>` or `relation/<id>`.
    pub osm_id: String,
    pub kind: BuildingKind,
    pub polygons: Vec<LonLatPolygon>,
    pub height_m: f64,
    pub height_source: HeightSource,
}

/// A building that could not be used, and why.
#[derive(Clone, Debug, serde::Serialize)]
pub struct DroppedBuilding {
    pub osm_id: String,
    pub reason: String,
}

/// What the PBF held.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct OsmCounts {
    pub nodes: usize,
    pub ways: usize,
    pub relations: usize,
    pub building_ways: usize,
    pub building_relations: usize,
    pub part_ways: usize,
    pub part_relations: usize,
}

#[derive(Clone, Debug)]
pub struct OsmBuildings {
    pub buildings: Vec<OsmBuilding>,
    pub dropped: Vec<DroppedBuilding>,
    pub counts: OsmCounts,
}

struct TaggedElement {
    id: i64,
    kind: BuildingKind,
    height: Option<String>,
    levels: Option<String>,
}

struct RelationRec {
    tags: TaggedElement,
    members: Vec<(i64, String)>,
}

fn building_kind(tags: &HashMap<&str, &str>) -> Option<BuildingKind> {
    let yes = |k: &str| tags.get(k).is_some_and(|v| *v != "no");
    if yes("building") {
        Some(BuildingKind::Building)
    } else if yes("building:part") {
        Some(BuildingKind::Part)
    } else {
        None
    }
}

fn tagged(id: i64, tags: &HashMap<&str, &str>) -> Option<TaggedElement> {
    Some(TaggedElement {
        id,
        kind: building_kind(tags)?,
        height: tags.get("height").map(|s| s.to_string()),
        levels: tags.get("building:levels").map(|s| s.to_string()),
    })
}

/// Reads every building and building part from `path`.
///
/// # Errors
/// [`CityError::Pbf`] when the file cannot be read or decoded.
pub fn read_buildings(path: &Path) -> Result<OsmBuildings, CityError> {
    let pbf_err = |e: osmpbf::Error| CityError::Pbf { path: path.to_owned(), message: e.to_string() };
    let reader = ElementReader::from_path(path).map_err(pbf_err)?;

    let mut nodes: HashMap<i64, [f64; 2]> = HashMap::new();
    let mut ways: HashMap<i64, Vec<i64>> = HashMap::new();
    let mut building_ways: Vec<TaggedElement> = Vec::new();
    let mut relations: Vec<RelationRec> = Vec::new();
    let mut counts = OsmCounts::default();

    reader
        .for_each(|el| match el {
            Element::Node(n) => {
                nodes.insert(n.id(), [n.lon(), n.lat()]);
            }
            Element::DenseNode(n) => {
                nodes.insert(n.id(), [n.lon(), n.lat()]);
            }
            Element::Way(w) => {
                counts.ways += 1;
                ways.insert(w.id(), w.refs().collect());
                let tags: HashMap<&str, &str> = w.tags().collect();
                if let Some(t) = tagged(w.id(), &tags) {
                    building_ways.push(t);
                }
            }
            Element::Relation(r) => {
                counts.relations += 1;
                let tags: HashMap<&str, &str> = r.tags().collect();
                if tags.get("type") != Some(&"multipolygon") {
                    return;
                }
                if let Some(t) = tagged(r.id(), &tags) {
                    let members = r
                        .members()
                        .filter(|m| m.member_type == RelMemberType::Way)
                        .map(|m| (m.member_id, m.role().unwrap_or("").to_string()))
                        .collect();
                    relations.push(RelationRec { tags: t, members });
                }
            }
        })
        .map_err(pbf_err)?;
    counts.nodes = nodes.len();

    let mut out = OsmBuildings { buildings: Vec::new(), dropped: Vec::new(), counts };
    let mut relation_outer_ways: HashMap<i64, i64> = HashMap::new();

    for rel in &relations {
        match rel.tags.kind {
            BuildingKind::Building => out.counts.building_relations += 1,
            BuildingKind::Part => out.counts.part_relations += 1,
        }
        let osm_id = format!("relation/{}", rel.tags.id);
        match relation_polygons(rel, &ways, &nodes) {
            Ok(polygons) => {
                for (way, role) in &rel.members {
                    if role != "inner" {
                        relation_outer_ways.insert(*way, rel.tags.id);
                    }
                }
                out.buildings.push(make_building(osm_id, &rel.tags, polygons));
            }
            Err(reason) => out.dropped.push(DroppedBuilding { osm_id, reason }),
        }
    }

    let kept_relations: HashSet<i64> = relation_outer_ways.values().copied().collect();
    for w in &building_ways {
        match w.kind {
            BuildingKind::Building => out.counts.building_ways += 1,
            BuildingKind::Part => out.counts.part_ways += 1,
        }
        let osm_id = format!("way/{}", w.id);
        // An outer way tagged like its relation would extrude the same
        // footprint twice (without the holes); the relation wins.
        if let Some(rel) = relation_outer_ways.get(&w.id).filter(|r| kept_relations.contains(r)) {
            out.dropped.push(DroppedBuilding {
                osm_id,
                reason: format!("outer member of building relation/{rel}, which is used instead"),
            });
            continue;
        }
        let refs = &ways[&w.id];
        let result = if refs.len() < 4 || refs.first() != refs.last() {
            Err(format!("way is not closed ({} nodes)", refs.len()))
        } else {
            resolve_ring(&refs[..refs.len() - 1], &nodes)
        };
        match result {
            Ok(outer) => {
                out.buildings.push(make_building(osm_id, w, vec![LonLatPolygon { outer, holes: Vec::new() }]))
            }
            Err(reason) => out.dropped.push(DroppedBuilding { osm_id, reason }),
        }
    }
    Ok(out)
}

fn make_building(osm_id: String, t: &TaggedElement, polygons: Vec<LonLatPolygon>) -> OsmBuilding {
    let (height_m, height_source) = building_height(t.height.as_deref(), t.levels.as_deref());
    OsmBuilding { osm_id, kind: t.kind, polygons, height_m, height_source }
}

fn resolve_ring(refs: &[i64], nodes: &HashMap<i64, [f64; 2]>) -> Result<Vec<[f64; 2]>, String> {
    refs.iter()
        .map(|id| nodes.get(id).copied().ok_or_else(|| format!("node {id} is missing from the extract")))
        .collect()
}

/// Assembles the relation's outer and inner rings from its member ways
/// (joining ways end to end, either direction) and puts each inner ring into
/// the outer ring that contains it.
fn relation_polygons(
    rel: &RelationRec,
    ways: &HashMap<i64, Vec<i64>>,
    nodes: &HashMap<i64, [f64; 2]>,
) -> Result<Vec<LonLatPolygon>, String> {
    let mut outer_parts = Vec::new();
    let mut inner_parts = Vec::new();
    for (way, role) in &rel.members {
        let refs = ways.get(way).ok_or_else(|| format!("member way/{way} is missing from the extract"))?;
        match role.as_str() {
            "inner" => inner_parts.push(refs.clone()),
            // An empty role is an outer ring by the multipolygon convention.
            "outer" | "" => outer_parts.push(refs.clone()),
            other => return Err(format!("member way/{way} has unknown role '{other}'")),
        }
    }
    if outer_parts.is_empty() {
        return Err("multipolygon has no outer member".into());
    }
    let outers = join_rings(outer_parts)?;
    let inners = join_rings(inner_parts)?;
    let mut polygons: Vec<LonLatPolygon> = outers
        .iter()
        .map(|r| resolve_ring(r, nodes).map(|outer| LonLatPolygon { outer, holes: Vec::new() }))
        .collect::<Result<_, _>>()?;
    for inner in &inners {
        let ring = resolve_ring(inner, nodes)?;
        let host = polygons
            .iter_mut()
            .find(|p| point_in_ring(ring[0], &p.outer))
            .ok_or_else(|| "an inner ring lies in no outer ring".to_string())?;
        host.holes.push(ring);
    }
    Ok(polygons)
}

/// Joins way node lists into closed rings; each returned ring is open (the
/// closing node is not repeated).
fn join_rings(mut parts: Vec<Vec<i64>>) -> Result<Vec<Vec<i64>>, String> {
    let mut rings = Vec::new();
    while let Some(mut ring) = parts.pop() {
        if ring.len() < 2 {
            continue;
        }
        while ring.first() != ring.last() {
            let last = *ring.last().expect("ring has nodes");
            let Some(pos) = parts.iter().position(|p| p.first() == Some(&last) || p.last() == Some(&last))
            else {
                return Err(format!("ring starting at node {} does not close", ring[0]));
            };
            let mut next = parts.swap_remove(pos);
            if next.first() != Some(&last) {
                next.reverse();
            }
            ring.extend_from_slice(&next[1..]);
        }
        ring.pop();
        if ring.len() < 3 {
            return Err(format!(
                "ring at node {} has fewer than 3 nodes",
                ring.first().copied().unwrap_or(0)
            ));
        }
        rings.push(ring);
    }
    Ok(rings)
}

/// Even-odd point-in-polygon test.
pub fn point_in_ring(p: [f64; 2], ring: &[[f64; 2]]) -> bool {
    let mut inside = false;
    let n = ring.len();
    for i in 0..n {
        let a = ring[i];
        let b = ring[(i + n - 1) % n];
        if (a[1] > p[1]) != (b[1] > p[1]) && p[0] < (b[0] - a[0]) * (p[1] - a[1]) / (b[1] - a[1]) + a[0] {
            inside = !inside;
        }
    }
    inside
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rings_join_across_reversed_ways() {
        let rings = join_rings(vec![vec![1, 2, 3], vec![5, 4, 3], vec![5, 6, 1]]).unwrap();
        assert_eq!(rings.len(), 1);
        assert_eq!(rings[0].len(), 6);
        assert!(join_rings(vec![vec![1, 2, 3], vec![3, 4]]).is_err());
    }

    #[test]
    fn point_in_square() {
        let sq = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        assert!(point_in_ring([0.5, 0.5], &sq));
        assert!(!point_in_ring([1.5, 0.5], &sq));
    }
}
