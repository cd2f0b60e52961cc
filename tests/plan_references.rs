//! The many-pair references against per-pair planners: the same optima for
//! every (field, pair), whether a destination is shared by many origins
//! (reverse search) or not (A*), the time objective independent of the
//! wind, and the Pareto fronts identical to per-pair BOA*.

use teevtol::city::OdPair;
use teevtol::flight::synthetic::{synthetic_world, SyntheticSpec};
use teevtol::flight::{EnergyConfig, EnergyMode};
use teevtol::plan::{
    dijkstra, lexicographic_time_path, pareto_front, references, CellGraph, Objective, RefRequest,
    REVERSE_MIN_ORIGINS,
};

fn spec() -> SyntheticSpec {
    SyntheticSpec {
        shape: [28, 20, 6],
        wind_m_s: [12.0, -5.0],
        building_cover: 0.18,
        n_fields: 3,
        n_pairs: 16,
        seed: 5,
        ..Default::default()
    }
}

/// Pool pairs plus one destination shared by enough origins to take the
/// reverse-search route.
fn pairs(world: &teevtol::flight::World) -> Vec<OdPair> {
    let mut pairs: Vec<OdPair> = world.pools.stages.iter().flatten().cloned().collect();
    let shared = pairs[0].dest;
    let extra: Vec<OdPair> = pairs
        .iter()
        .skip(1)
        .take(REVERSE_MIN_ORIGINS + 1)
        .map(|p| OdPair { dest: shared, ..p.clone() })
        .collect();
    pairs.extend(extra);
    pairs
}

#[test]
fn references_equal_per_pair_optima_in_every_field() {
    // Enough A* queries per field for the landmark route.
    assert!(3 * spec().n_pairs >= teevtol::plan::LANDMARK_MIN_QUERIES);
    for mode in [EnergyMode::Paper, EnergyMode::Extended] {
        let world = synthetic_world(&spec(), &EnergyConfig { mode, ..EnergyConfig::default() });
        let grid = world.grid();
        let pairs = pairs(&world);
        let fields = [2, 0, 1];
        let refs = references(&world, &fields, &pairs, RefRequest::default());
        assert_eq!(refs.len(), 3);
        for (k, &f) in fields.iter().enumerate() {
            let g = CellGraph::new(&world.scenes[f], &world.model);
            for (i, p) in pairs.iter().enumerate() {
                let (o, d) = (grid.index(p.origin), grid.index(p.dest));
                let r = &refs[k][i];
                let e = r.energy.as_ref().expect("reachable");
                let want = dijkstra(&g, Objective::Energy, o, Some(d), false).dist[d];
                assert!(
                    (e.energy_j() - want).abs() <= 1e-10 * want,
                    "{mode:?} field {f} pair {i}: {} vs {want}",
                    e.energy_j()
                );
                assert_eq!(e.record.cells.first(), Some(&p.origin));
                assert_eq!(e.record.cells.last(), Some(&p.dest));
                let lex = lexicographic_time_path(&g, o, d).unwrap();
                let t = r.time.as_ref().expect("reachable");
                assert!((t.time_s() - lex.time_s()).abs() <= 1e-9);
                assert!((t.energy_j() - lex.energy_j()).abs() <= 1e-10 * lex.energy_j());
                assert!(r.pareto.is_none());
            }
        }
    }
}

#[test]
fn the_time_optimum_does_not_depend_on_the_wind() {
    // The fields differ (the wind turns by 90 degrees from one to the next),
    // the fastest time does not; its least energy does.
    let world = synthetic_world(&spec(), &EnergyConfig::default());
    let top = world.grid().n_cells() - 1;
    assert_ne!(world.scenes[0].wind_at(top), world.scenes[1].wind_at(top));
    assert!(!world.model.time_depends_on_wind());
    let pairs = pairs(&world);
    let refs =
        references(&world, &[0, 1, 2], &pairs, RefRequest { energy: false, time: true, pareto: false });
    let mut energy_differs = false;
    assert_eq!(refs[0].len(), pairs.len());
    for i in 0..pairs.len() {
        let t: Vec<_> = refs.iter().map(|field| field[i].time.as_ref().unwrap()).collect();
        for (f, tf) in t.iter().enumerate().skip(1) {
            // Equal up to the rounding of other moves summed in another order.
            assert!(
                (tf.time_s() - t[0].time_s()).abs() <= 1e-12 * t[0].time_s(),
                "pair {i}: same fastest time in every field"
            );
            assert!(refs[f][i].energy.is_none());
        }
        energy_differs |= (t[1].energy_j() - t[0].energy_j()).abs() > 1e-6 * t[0].energy_j();
    }
    assert!(energy_differs);
}

#[test]
fn pareto_fronts_equal_per_pair_boa() {
    let world = synthetic_world(&spec(), &EnergyConfig::default());
    let grid = world.grid();
    let pairs: Vec<OdPair> = pairs(&world).into_iter().step_by(3).collect();
    let refs = references(&world, &[1], &pairs, RefRequest { energy: true, time: true, pareto: true });
    let g = CellGraph::new(&world.scenes[1], &world.model);
    for (i, p) in pairs.iter().enumerate() {
        let want = pareto_front(&g, grid.index(p.origin), grid.index(p.dest));
        let got = refs[0][i].pareto.as_ref().unwrap();
        let costs = |f: &teevtol::plan::ParetoFront| {
            f.points.iter().map(|q| (q.energy_j, q.time_s)).collect::<Vec<_>>()
        };
        assert_eq!(costs(got), costs(&want), "pair {i}");
        // The front's ends are the two references.
        let r = &refs[0][i];
        assert!(
            (got.points[0].energy_j - r.energy.as_ref().unwrap().energy_j()).abs()
                <= 1e-9 * got.points[0].energy_j
        );
        let last = got.points.last().unwrap();
        assert!((last.time_s - r.time.as_ref().unwrap().time_s()).abs() <= 1e-9);
        assert!((last.energy_j - r.time.as_ref().unwrap().energy_j()).abs() <= 1e-9 * last.energy_j);
    }
}
