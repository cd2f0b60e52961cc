//! The unseen-direction fields (issue 10: D030-S14, D225-S18, and since
//! 2026-12-21 D045-S10, D135-S10, D315-S10) are real
//! OpenFOAM solutions of their own condition on the shipped coarse mesh,
//! not rotated or rescaled copies of the 20 shipped fields; and every
//! shipped asset's inputs hash is still what the case writer produces today
//! (so the dictionaries behind the assets are the committed ones).

use std::path::{Path, PathBuf};

use teevtol::foam::{CaseSet, Condition, Preset, Surface};
use teevtol::wind::{read_asset, read_header, WindField};

const UNSEEN: [&str; 5] = ["D030-S14", "D225-S18", "D045-S10", "D135-S10", "D315-S10"];
/// Cells of the shipped coarse Helsinki mesh (openfoam_cases/README.md).
const SHIPPED_CELLS: u64 = 118_144;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn asset(name: &str) -> PathBuf {
    root().join("assets/winds").join(format!("{name}.h5"))
}

fn shipped_grid() -> teevtol::Grid {
    let text = std::fs::read_to_string(root().join("assets/city/helsinki.grid.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    serde_json::from_value(v["grid"].clone()).unwrap()
}

fn case_set() -> CaseSet {
    let obj = root().join("assets/city/helsinki.obj");
    let surface = Surface::load_obj(&obj).unwrap();
    let sha = teevtol::util::sha256_file(&obj).unwrap();
    CaseSet::new(&surface, sha, Some(&shipped_grid()), Preset::Coarse, 1).unwrap()
}

/// rms over free voxels at 10–60 m of |f − s·R(θ)g|, relative to f's inflow
/// speed, where R(θ) turns g's horizontal wind onto f's direction and s is
/// the least-squares scale: zero for a rotated and rescaled copy of g.
fn rel_rms_vs_rotated(f: &WindField, g: &WindField) -> f64 {
    let t = (f.meta.direction_deg - g.meta.direction_deg).to_radians();
    let (sn, cs) = t.sin_cos();
    let [nx, ny, nz] = f.grid.shape;
    let mut pairs = Vec::new();
    for k in 0..nz {
        let z = f.grid.origin[2] + (k as f64 + 0.5) * f.grid.spacing[2];
        if !(10.0..=60.0).contains(&z) {
            continue;
        }
        for j in 0..ny {
            for i in 0..nx {
                let idx = f.grid.index([i, j, k]);
                if f.solid[idx] == 1 {
                    continue;
                }
                let [gu, gv, gw] = g.wind(idx).map(|x| x as f64);
                let rot = [cs * gu - sn * gv, sn * gu + cs * gv, gw];
                pairs.push((f.wind(idx).map(|x| x as f64), rot));
            }
        }
    }
    let dot = |a: &[f64; 3], b: &[f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let s =
        pairs.iter().map(|(a, b)| dot(a, b)).sum::<f64>() / pairs.iter().map(|(_, b)| dot(b, b)).sum::<f64>();
    let ss: f64 = pairs
        .iter()
        .map(|(a, b)| {
            let d = [a[0] - s * b[0], a[1] - s * b[1], a[2] - s * b[2]];
            dot(&d, &d)
        })
        .sum();
    (ss / pairs.len() as f64).sqrt() / f.meta.speed_ms
}

fn shipped_names() -> Vec<String> {
    Condition::all().iter().map(|c| c.name()).collect()
}

#[test]
fn unseen_assets_are_solutions_of_their_own_condition_on_the_shipped_mesh() {
    let cs = case_set();
    let reference = read_header(&asset("D000-S04")).unwrap();
    for name in UNSEEN {
        let c = Condition::parse(name).unwrap();
        assert!(!Condition::all().contains(&c), "{name} is one of the paper's 20");
        let h = read_header(&asset(name)).unwrap_or_else(|e| panic!("{name}: {e} (make winds-unseen)"));
        let m = &h.meta;
        assert_eq!(m.name, name);
        assert_eq!((m.direction_deg, m.speed_ms), (c.direction_deg as f64, c.speed_ms as f64), "{name}");
        assert_eq!(m.n_cfd_cells, SHIPPED_CELLS, "{name}: not the shipped coarse mesh");
        assert_eq!(m.n_cfd_cells, reference.meta.n_cfd_cells, "{name}");
        assert_eq!(m.geometry_sha256, cs.geometry_sha256, "{name}: another city OBJ");
        assert_eq!(m.geometry_sha256, reference.meta.geometry_sha256, "{name}");
        assert_eq!(h.grid, shipped_grid(), "{name}: not assets/city/helsinki.grid.json");
        assert!(m.converged && m.iterations > 0 && m.openfoam_version.contains("1912"), "{name}: {m:?}");
        assert!(m.solver.starts_with("simpleFoam"), "{name}: {}", m.solver);
        assert_eq!(h.strings.get("preset").map(String::as_str), Some("coarse"), "{name}");
        // The case files behind the solve are exactly what the writer makes
        // for this condition on the shipped mesh: inlet, outlet and inflow
        // turbulence of its own direction and speed.
        assert_eq!(h.strings.get("inputs_sha256"), Some(&cs.inputs_hash(&c)), "{name}: inputs differ");
    }
}

#[test]
fn unseen_fields_blow_their_own_way_and_are_no_rotated_copy_of_a_shipped_field() {
    let shipped: Vec<WindField> = shipped_names().iter().map(|n| read_asset(&asset(n)).unwrap()).collect();
    for name in UNSEEN {
        let f = read_asset(&asset(name)).unwrap();
        // Mean wind over the free voxels of the top level: the inflow's direction and speed.
        let [nx, ny, nz] = f.grid.shape;
        let (mut su, mut sv, mut n) = (0.0, 0.0, 0.0);
        for j in 0..ny {
            for i in 0..nx {
                let idx = f.grid.index([i, j, nz - 1]);
                if f.solid[idx] == 0 {
                    su += f.u[idx] as f64;
                    sv += f.v[idx] as f64;
                    n += 1.0;
                }
            }
        }
        let dir = sv.atan2(su).to_degrees().rem_euclid(360.0);
        let speed = (su * su + sv * sv).sqrt() / n;
        assert!((dir - f.meta.direction_deg).abs() < 3.0, "{name}: mean top-level wind towards {dir:.1} deg");
        assert!((speed / f.meta.speed_ms - 1.0).abs() < 0.15, "{name}: mean top-level speed {speed:.2} m/s");
        for g in &shipped {
            assert_eq!(f.solid, g.solid, "{name} vs {}: another solid mask", g.meta.name);
            let r = rel_rms_vs_rotated(&f, g);
            // Measured: >= 0.20 against every shipped field (10–60 m).
            assert!(
                r > 0.05,
                "{name} is within {:.1} % rms of {} rotated and rescaled",
                100.0 * r,
                g.meta.name
            );
        }
    }
    // The comparison finds a copy when there is one: a shipped field turned
    // to 30 deg and rescaled is 0 % away from itself.
    let g = &shipped[0];
    let mut copy = g.clone();
    let t = (30.0 - g.meta.direction_deg).to_radians();
    for i in 0..copy.u.len() {
        let (u, v) = (g.u[i] as f64, g.v[i] as f64);
        copy.u[i] = (1.75 * (t.cos() * u - t.sin() * v)) as f32;
        copy.v[i] = (1.75 * (t.sin() * u + t.cos() * v)) as f32;
        copy.w[i] = 1.75 * g.w[i];
    }
    copy.meta.direction_deg = 30.0;
    copy.meta.speed_ms = 14.0;
    assert!(rel_rms_vs_rotated(&copy, g) < 1e-5);
}

#[test]
fn every_shipped_asset_was_made_from_the_dictionaries_written_today() {
    let cs = case_set();
    for name in shipped_names().iter().map(String::as_str).chain(UNSEEN) {
        let c = Condition::parse(name).unwrap();
        let h = read_header(Path::new(&asset(name))).unwrap();
        assert_eq!(
            h.strings.get("inputs_sha256"),
            Some(&cs.inputs_hash(&c)),
            "{name}: the case writer no longer produces the inputs this asset was solved from"
        );
    }
}
