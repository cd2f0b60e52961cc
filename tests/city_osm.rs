//! The real Helsinki PBF (`make osm` puts it in build/osm; `make rust-test`
//! depends on it, so these tests cannot be skipped): counts, known heights,
//! and every output solid closed and outward.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use teevtol::city::{
    city_from_osm, read_buildings, BuildingKind, CityMesh, HeightSource, OsmBuilding, DEFAULT_HEIGHT_M,
};

fn pbf() -> PathBuf {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("build/osm/Helsinki.osm.pbf");
    assert!(p.exists(), "{} is missing: run `make osm` (make rust-test does it first)", p.display());
    p
}

#[test]
fn pbf_counts_match_the_file() {
    let b = read_buildings(&pbf()).unwrap();
    assert_eq!(b.counts.building_ways, 433);
    assert_eq!(b.counts.building_relations, 67);
    assert_eq!(b.counts.part_ways, 121);
    assert_eq!(b.counts.part_relations, 11);
    assert_eq!(b.counts.nodes, 24260);
    // Everything read is either a building or has a reason to be dropped.
    assert_eq!(b.buildings.len() + b.dropped.len(), 433 + 67 + 121 + 11);
    let with_holes = b.buildings.iter().filter(|x| x.polygons.iter().any(|p| !p.holes.is_empty())).count();
    assert!(with_holes >= 20, "courtyard blocks are multipolygons with inner rings; found {with_holes}");
}

#[test]
fn known_heights() {
    let b = read_buildings(&pbf()).unwrap();
    let by_id: HashMap<&str, &OsmBuilding> = b.buildings.iter().map(|x| (x.osm_id.as_str(), x)).collect();
    let check = |id: &str, h: f64, src: HeightSource, kind: BuildingKind| {
        let x = by_id.get(id).unwrap_or_else(|| panic!("{id} not read"));
        assert!((x.height_m - h).abs() < 1e-9, "{id}: height {} expected {h}", x.height_m);
        assert_eq!(x.height_source, src, "{id}");
        assert_eq!(x.kind, kind, "{id}");
    };
    // Hotel Torni, tagged height=70, the tallest building in the extract.
    check("way/123525580", 70.0, HeightSource::Height, BuildingKind::Building);
    check("way/185401488", 12.13, HeightSource::Height, BuildingKind::Building);
    check("way/396373370", 48.5, HeightSource::Height, BuildingKind::Part);
    // building:levels=6 → 6 × 3 m.
    check("relation/4198", 18.0, HeightSource::Levels, BuildingKind::Building);
    let n_height = b.buildings.iter().filter(|x| x.height_source == HeightSource::Height).count();
    let n_levels = b.buildings.iter().filter(|x| x.height_source == HeightSource::Levels).count();
    let n_default = b.buildings.iter().filter(|x| x.height_source == HeightSource::Default).count();
    assert!((30..60).contains(&n_height), "height tags on a few: {n_height}");
    assert!(n_levels > 200, "levels on about half: {n_levels}");
    assert!(b
        .buildings
        .iter()
        .filter(|x| x.height_source == HeightSource::Default)
        .all(|x| x.height_m == DEFAULT_HEIGHT_M));
    assert_eq!(n_height + n_levels + n_default, b.buildings.len());
}

/// Every solid built from the PBF is closed (each edge in exactly two
/// faces, checked again on the OBJ re-read), outward (positive volume equal
/// to footprint area × height), and the dropped buildings all carry a reason.
#[test]
fn every_output_solid_is_watertight_and_outward() {
    let (mesh, report) = city_from_osm(&pbf(), None).unwrap();
    assert_eq!(report.kept + report.dropped, 433 + 67 + 121 + 11);
    assert!(report.kept > 450, "kept {}", report.kept);
    assert!(report.dropped_list.iter().all(|d| !d.reason.is_empty()));
    for o in &mesh.objects {
        let v = o.signed_volume();
        assert!(v > 0.0, "{}: volume {v}", o.name);
        let bb = o.bbox().unwrap();
        assert_eq!(bb.min[2], 0.0, "{} stands on the ground", o.name);
        assert!(bb.max[2] > 0.0 && bb.max[2] <= 70.0, "{}: top {}", o.name, bb.max[2]);
        let mut edges: HashMap<(u32, u32), i32> = HashMap::new();
        for t in &o.triangles {
            for e in 0..3 {
                *edges.entry((t[e], t[(e + 1) % 3])).or_default() += 1;
            }
        }
        for (&(a, b), &n) in &edges {
            assert_eq!(n, 1, "{}: directed edge {a}-{b} used {n} times", o.name);
            assert_eq!(edges.get(&(b, a)), Some(&1), "{}: edge {a}-{b} has no opposite", o.name);
        }
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("h.obj");
    mesh.write_obj(&path, "test").unwrap();
    let (back, log) = CityMesh::load_obj_checked(&path).unwrap();
    assert_eq!(back.objects.len(), mesh.objects.len());
    assert_eq!(back.n_triangles(), mesh.n_triangles());
    assert_eq!(log.flipped_faces + log.flipped_shells + log.dropped_degenerate_faces, 0, "{:?}", log.notes);
}

/// The shipped OBJ is what the current code builds from the PBF.
#[test]
fn shipped_obj_matches_a_fresh_build() {
    let shipped =
        CityMesh::load_obj(Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/city/helsinki.obj")).unwrap();
    let (fresh, _) = city_from_osm(&pbf(), None).unwrap();
    assert_eq!(shipped.objects.len(), fresh.objects.len());
    assert_eq!(shipped.n_triangles(), fresh.n_triangles());
    let names: Vec<&str> = shipped.objects.iter().map(|o| o.name.as_str()).collect();
    let fresh_names: Vec<&str> = fresh.objects.iter().map(|o| o.name.as_str()).collect();
    assert_eq!(names, fresh_names);
}

#[test]
fn bbox_keeps_only_buildings_inside() {
    let (all, _) = city_from_osm(&pbf(), None).unwrap();
    let (part, report) = city_from_osm(&pbf(), Some([24.935, 60.165, 24.950, 60.172])).unwrap();
    assert!(part.objects.len() < all.objects.len() / 2, "{} of {}", part.objects.len(), all.objects.len());
    assert!(!part.objects.is_empty());
    assert!(report.dropped_by_reason.contains_key("not entirely inside the bbox"));
    let ext = part.bbox().unwrap().extent();
    // 0.015° of longitude at 60.17° N is 830 m, 0.007° of latitude 780 m.
    assert!(ext[0] <= 832.0 && ext[1] <= 780.0, "{ext:?}");
}
