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
fn population_is_free_reachable_classed_and_disjoint() {
    let city = City::load(asset("assets/city/helsinki.grid.json")).unwrap();
    let od = OdSet::load(asset("assets/od/helsinki.json")).unwrap();
    let pop = od.population.as_ref().expect("the shipped OD set has a population");
    let g = &city.grid;
    let taken = od.training_and_eval_cells();
    // Written out again here rather than trusting the helper above.
    let mut by_hand = std::collections::HashSet::new();
    for class in OdClass::ALL {
        for p in od.pools.of(class) {
            by_hand.extend([p.origin, p.dest]);
        }
    }
    for e in &od.eval {
        by_hand.extend([e.origin, e.dest]);
    }
    assert_eq!(taken, by_hand);
    let winds: Vec<_> = std::fs::read_dir(asset("assets/winds"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "h5"))
        .map(|p| (teevtol::wind::read_asset(&p).unwrap().solid, p))
        .collect();
    assert!(winds.len() >= 20, "{} wind assets", winds.len());
    for class in OdClass::ALL {
        let pairs = pop.pairs.of(class);
        assert_eq!(pairs.len(), 100, "{class:?}");
        let mut seen = std::collections::HashSet::new();
        for p in pairs {
            assert!(seen.insert((p.origin, p.dest)), "{class:?} pair {p:?} twice");
            assert_ne!(p.origin, p.dest);
            for c in [p.origin, p.dest] {
                assert!(!taken.contains(&c), "population cell {c:?} is a pool or OD1-3 cell");
                assert_eq!(city.solid[g.index(c)], 0, "{c:?} is solid in the city");
                for (solid, path) in &winds {
                    assert_eq!(solid[g.index(c)], 0, "{c:?} is solid in {}", path.display());
                }
                let z = g.centre(c)[2];
                assert!(z >= od.altitude_m[0] && z <= od.altitude_m[1], "{c:?} at {z} m");
                assert!(c[2] >= 1 && c[2] + 1 < g.shape[2], "{c:?} on the ground or top layer");
            }
            assert!((cell_distance_m(g, p.origin, p.dest) - p.distance_m).abs() < 1e-9);
            assert_eq!(od.bounds_m.classify(p.distance_m), Some(class), "{p:?}");
            assert!(reachable(g, &city.solid, p.origin, p.dest), "{p:?} unreachable");
        }
        let areas: std::collections::HashSet<usize> = pairs.iter().map(|p| p.origin_area).collect();
        assert!(areas.len() >= 12, "{class:?} origins come from only {} areas", areas.len());
    }
}

#[test]
fn population_is_reproducible_from_its_own_seed_and_leaves_the_pools_alone() {
    let city = City::load(asset("assets/city/helsinki.grid.json")).unwrap();
    let shipped = OdSet::load(asset("assets/od/helsinki.json")).unwrap();
    let pop = shipped.population.clone().unwrap();
    let cfg = OdConfig {
        seed: shipped.seed,
        population_seed: pop.seed,
        population_size: pop.pairs.near.len(),
        ..OdConfig::default()
    };
    let again = sample_od_set("helsinki", &city.grid, &city.solid, &cfg).unwrap();
    // Cells exactly; distances to 1e-9 m (serde_json may parse a float one ulp off).
    let cells = |p: &teevtol::city::Population| {
        OdClass::ALL
            .iter()
            .flat_map(|&c| {
                p.pairs.of(c).iter().map(move |q| (c, q.origin, q.dest, q.origin_area, q.dest_area))
            })
            .collect::<Vec<_>>()
    };
    let again_pop = again.population.as_ref().unwrap();
    assert_eq!(again_pop.seed, pop.seed);
    assert_eq!(cells(again_pop), cells(&pop));
    for c in OdClass::ALL {
        for (a, b) in again_pop.pairs.of(c).iter().zip(pop.pairs.of(c)) {
            assert!((a.distance_m - b.distance_m).abs() < 1e-9);
        }
    }
    let other = OdConfig { population_seed: pop.seed + 1, ..cfg.clone() };
    let other = sample_od_set("helsinki", &city.grid, &city.solid, &other).unwrap();
    assert_ne!(other.population.as_ref().unwrap().pairs.near, pop.pairs.near);
    // Another population seed (or none at all) changes nothing else.
    let none =
        sample_od_set("helsinki", &city.grid, &city.solid, &OdConfig { population_size: 0, ..cfg }).unwrap();
    assert_eq!(none.population, None);
    for s in [&other, &none] {
        assert_eq!(s.pools, again.pools);
        assert_eq!(s.eval, again.eval);
        assert_eq!(s.areas, again.areas);
    }
    // A set written without a population (as before it existed) reads back
    // without one, and writes no key.
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("od.json");
    none.save(&p).unwrap();
    assert!(!std::fs::read_to_string(&p).unwrap().contains("population"));
    assert_eq!(OdSet::load(&p).unwrap().population, None);
}

#[test]
fn od_set_is_reproducible_from_its_seed() {
    let city = City::load(asset("assets/city/helsinki.grid.json")).unwrap();
    let shipped = OdSet::load(asset("assets/od/helsinki.json")).unwrap();
    let pop = shipped.population.as_ref().expect("shipped population");
    let cfg = OdConfig { seed: shipped.seed, population_seed: pop.seed, ..OdConfig::default() };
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
