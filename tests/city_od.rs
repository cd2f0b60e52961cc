//! The shipped OD set and grid json: reachable pairs, correct classes and
//! areas, reproducible from the seed, and a loader that checks the schema.

use std::collections::VecDeque;
use std::path::{Path, PathBuf};

use teevtol::city::{
    cell_distance_m, grid_for_mesh, sample_od_set, City, CityError, CityGridFile, OdClass, OdConfig, OdSet,
};
use teevtol::Grid;

fn asset(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

/// Breadth-first search over 26-neighbour free cells, written out here
/// independently of the sampler's component labelling.
fn reachable(grid: &Grid, solid: &[u8], from: [usize; 3], to: [usize; 3]) -> bool {
    let mut seen = vec![false; grid.n_cells()];
    let mut queue = VecDeque::from([from]);
    seen[grid.index(from)] = true;
    while let Some(c) = queue.pop_front() {
        if c == to {
            return true;
        }
        for d in 0..27 {
            let off = [d % 3, (d / 3) % 3, d / 9].map(|v| v as i64 - 1);
            let n = [0, 1, 2].map(|a| c[a] as i64 + off[a]);
            if !grid.contains(n) {
                continue;
            }
            let n = n.map(|v| v as usize);
            let idx = grid.index(n);
            if solid[idx] == 0 && !seen[idx] {
                seen[idx] = true;
                queue.push_back(n);
            }
        }
    }
    false
}

#[test]
fn shipped_grid_json_describes_the_shipped_obj() {
    let city = City::load(asset("assets/city/helsinki.grid.json")).unwrap();
    let f = CityGridFile::load(asset("assets/city/helsinki.grid.json")).unwrap();
    assert_eq!(f.grid, grid_for_mesh(&city.mesh, 10.0));
    assert_eq!(f.solid_cells, city.solid.iter().filter(|&&s| s == 1).count());
    assert_eq!(f.solid_cells + f.free_cells, f.grid.n_cells());
    assert_eq!(f.ceiling_m, f.grid.upper()[2]);
    assert!(f.ceiling_m >= f.tallest_m + 30.0 && f.ceiling_m < f.tallest_m + 40.0);
}

#[test]
fn shipped_od_pairs_are_free_reachable_and_classed() {
    let city = City::load(asset("assets/city/helsinki.grid.json")).unwrap();
    let od = OdSet::load(asset("assets/od/helsinki.json")).unwrap();
    assert_eq!(od.grid, city.grid);
    assert_eq!(od.areas.len(), 18);
    let names: Vec<(&str, OdClass)> = od.eval.iter().map(|e| (e.name.as_str(), e.class)).collect();
    assert_eq!(names, [("OD1", OdClass::Near), ("OD2", OdClass::Mid), ("OD3", OdClass::Far)]);
    let g = &city.grid;
    let check = |o: [usize; 3], d: [usize; 3], dist: f64, class: OdClass, oa: usize, da: usize| {
        for c in [o, d] {
            assert_eq!(city.solid[g.index(c)], 0, "{c:?} is solid");
            let z = g.centre(c)[2];
            assert!(z >= od.altitude_m[0] && z <= od.altitude_m[1], "{c:?} at {z} m");
        }
        assert!((cell_distance_m(g, o, d) - dist).abs() < 1e-9);
        assert_eq!(od.bounds_m.classify(dist), Some(class), "{o:?}->{d:?} {dist} m");
        for (c, a) in [(o, oa), (d, da)] {
            let ar = &od.areas[a];
            assert!(
                (ar.i_range[0]..ar.i_range[1]).contains(&c[0])
                    && (ar.j_range[0]..ar.j_range[1]).contains(&c[1])
            );
        }
        assert!(reachable(g, &city.solid, o, d), "{o:?} -> {d:?} unreachable");
    };
    for class in OdClass::ALL {
        let pool = od.pools.of(class);
        assert_eq!(pool.len(), 64, "{class:?}");
        for p in pool {
            check(p.origin, p.dest, p.distance_m, class, p.origin_area, p.dest_area);
        }
        let areas: std::collections::HashSet<usize> = pool.iter().map(|p| p.origin_area).collect();
        assert!(areas.len() >= 12, "{class:?} origins come from only {} areas", areas.len());
    }
    for e in &od.eval {
        check(e.origin, e.dest, e.distance_m, e.class, e.origin_area, e.dest_area);
        assert!(!od.pools.of(e.class).iter().any(|p| p.origin == e.origin && p.dest == e.dest));
    }
}

#[test]
fn od_set_is_reproducible_from_its_seed() {
    let city = City::load(asset("assets/city/helsinki.grid.json")).unwrap();
    let shipped = OdSet::load(asset("assets/od/helsinki.json")).unwrap();
    let cfg = OdConfig { seed: shipped.seed, ..OdConfig::default() };
    let again = sample_od_set("helsinki", &city.grid, &city.solid, &cfg).unwrap();
    // Compared as the written text: serde_json may parse a float one ulp off.
    let text = std::fs::read_to_string(asset("assets/od/helsinki.json")).unwrap();
    assert!(
        serde_json::to_string_pretty(&again).unwrap() == text,
        "resampled OD set differs from the shipped one"
    );
    let other = sample_od_set("helsinki", &city.grid, &city.solid, &OdConfig { seed: 1, ..cfg }).unwrap();
    assert_ne!(other.pools.near, shipped.pools.near);
}

#[test]
fn od_round_trip_and_schema_check() {
    let od = OdSet::load(asset("assets/od/helsinki.json")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("od.json");
    od.save(&p).unwrap();
    assert_eq!(OdSet::load(&p).unwrap(), od);
    let text = std::fs::read_to_string(&p).unwrap().replace("teevtol-od/1", "teevtol-od/0");
    std::fs::write(&p, text).unwrap();
    assert!(matches!(OdSet::load(&p), Err(CityError::Schema { .. })));
    std::fs::write(&p, "{\"schema\": ").unwrap();
    let e = OdSet::load(&p).unwrap_err();
    assert!(e.to_string().contains("line 1"), "{e}");
}

#[test]
fn tiny_domain_reports_the_missing_class() {
    let g = Grid { origin: [0.0; 3], spacing: [10.0; 3], shape: [60, 20, 6] };
    let solid = vec![0u8; g.n_cells()];
    let e = sample_od_set("tiny", &g, &solid, &OdConfig::default()).unwrap_err();
    assert!(e.to_string().contains("Far"), "{e}");
}
