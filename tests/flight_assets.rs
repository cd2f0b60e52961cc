//! From files to results: wind assets written by the wind stage's writer and
//! an OD set from the city stage's sampler load into a world whose planned
//! paths replay exactly; `teevtol baselines` writes every promised output.

use std::path::{Path, PathBuf};
use std::process::Command;

use teevtol::city::{sample_od_set, OdConfig};
use teevtol::flight::synthetic::{synthetic_field, synthetic_solid};
use teevtol::flight::{
    load_world, load_world_with, EnergyConfig, EnvConfig, FlightEnv, LoadOptions, Termination,
};
use teevtol::plan::{shortest_path, CellGraph, Objective};
use teevtol::wind::{write_asset, WriteOptions};
use teevtol::Grid;

fn write_fixture(dir: &Path) -> (Vec<PathBuf>, PathBuf) {
    let grid = Grid { origin: [-300.0, -200.0, 0.0], spacing: [10.0; 3], shape: [60, 40, 8] };
    let solid = synthetic_solid(&grid, 0.1, 5);
    let winds: Vec<PathBuf> = [("T000-S08", [8.0f32, 0.0]), ("T090-S12", [0.0, 12.0])]
        .iter()
        .map(|(name, w)| {
            let mut field = synthetic_field(grid, solid.clone(), *w, name);
            field.meta.converged = true;
            let p = dir.join(format!("{name}.h5"));
            write_asset(&p, &field, &WriteOptions::default()).unwrap();
            p
        })
        .collect();
    let cfg = OdConfig {
        pool_size: 8,
        near_m: [60.0, 150.0],
        mid_m: [150.0, 300.0],
        far_min_m: 300.0,
        altitude_m: [10.0, 40.0],
        ..Default::default()
    };
    let od = sample_od_set("testcity", &grid, &solid, &cfg).unwrap();
    let od_path = dir.join("od.json");
    od.save(&od_path).unwrap();
    (winds, od_path)
}

#[test]
fn assets_load_into_a_world_whose_paths_replay_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let (winds, od_path) = write_fixture(dir.path());
    let aw = load_world(&winds, &od_path, &EnergyConfig::default()).unwrap();
    assert_eq!(aw.world.scenes.len(), 2);
    assert_eq!(aw.world.scenes[1].name, "T090-S12");
    assert!(aw.world.pools.stages.iter().all(|s| s.len() == 8));
    let e = &aw.od.eval[2];
    let g = CellGraph::new(&aw.world.scenes[1], &aw.world.model);
    let grid = aw.world.grid();
    let path = shortest_path(&g, Objective::Energy, grid.index(e.origin), grid.index(e.dest)).unwrap();
    let mut env = FlightEnv::new(aw.world.clone(), &EnvConfig { max_steps: 10_000, ..Default::default() }, 0);
    env.reset_to(1, e.origin, e.dest).unwrap();
    let mut info = None;
    for &a in &path.actions {
        info = env.step(a as i64).unwrap().info;
    }
    let info = info.unwrap();
    assert_eq!(info.cause, Termination::Success);
    assert_eq!(info.energy_j, path.energy_j());

    // An OD set on another grid is refused with both grids named.
    let mut od = aw.od.clone();
    od.grid.shape = [61, 40, 8];
    let other = dir.path().join("other.json");
    od.save(&other).unwrap();
    let err = load_world(&winds, &other, &EnergyConfig::default()).unwrap_err().to_string();
    assert!(err.contains("other.json") && err.contains("61"), "{err}");
}

#[test]
fn wind_scales_give_one_scene_per_factor_with_the_wind_scaled_and_the_rest_as_loaded() {
    let dir = tempfile::tempdir().unwrap();
    let (winds, od_path) = write_fixture(dir.path());
    let energy = EnergyConfig::default();
    let plain = load_world(&winds, &od_path, &energy).unwrap();
    let options = LoadOptions { wind_scales: vec![1.0, 1.5], ..Default::default() };
    let aw = load_world_with(&winds, &od_path, &energy, &options).unwrap();
    let names: Vec<&str> = aw.world.scenes.iter().map(|s| s.name.as_str()).collect();
    assert_eq!(names, ["T000-S08", "T000-S08x1.5", "T090-S12", "T090-S12x1.5"]);
    assert_eq!(aw.fields.len(), 4);
    assert_eq!(aw.fields[3].name, "T090-S12x1.5");
    let (base, scaled) = (&plain.world.scenes[1], &aw.world.scenes[3]);
    let mut checked = 0;
    for i in 0..base.grid.n_cells() {
        assert_eq!(scaled.is_solid(i), base.is_solid(i));
        assert_eq!(scaled.obstacle_m(i), base.obstacle_m(i));
        assert_eq!(scaled.wind_at(i), base.wind_at(i).map(|c| c * 1.5));
        checked += (base.wind_at(i) != [0.0; 3]) as usize;
    }
    assert!(checked > 0, "the fixture has wind to scale");
    // The factor-1 scene is the asset as loaded: same wind, same costs.
    assert_eq!(aw.world.scenes[2].wind_at(7), base.wind_at(7));

    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        let options = LoadOptions { wind_scales: vec![1.0, bad], ..Default::default() };
        let err = load_world_with(&winds, &od_path, &energy, &options).unwrap_err().to_string();
        assert!(err.contains("wind scale") && err.contains("expected a finite factor > 0"), "{err}");
    }
}

#[test]
fn baselines_cli_writes_tables_paths_vtk_and_fronts() {
    let dir = tempfile::tempdir().unwrap();
    let (_winds, od_path) = write_fixture(dir.path());
    let out = dir.path().join("out");
    let status = Command::new(env!("CARGO_BIN_EXE_teevtol"))
        .args(["baselines", "--winds"])
        .arg(dir.path())
        .arg("--od")
        .arg(&od_path)
        .arg("--out")
        .arg(&out)
        .arg("--slices")
        .arg(dir.path().join("slices"))
        .status()
        .unwrap();
    assert!(status.success());
    let csv = std::fs::read_to_string(out.join("baselines.csv")).unwrap();
    assert_eq!(csv.lines().count(), 1 + 2 * 3, "{csv}");
    assert!(csv.lines().nth(1).unwrap().starts_with("T000-S08,OD1,near,"));
    let md = std::fs::read_to_string(out.join("baselines.md")).unwrap();
    assert!(md.contains("| T090-S12 | OD3 | far |"));
    let doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("paths/T090-S12_OD2_time.json")).unwrap())
            .unwrap();
    assert_eq!(doc["schema"], "teevtol-path/1");
    let e: f64 = doc["energy_j"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).sum();
    assert!((e - doc["total_energy_j"].as_f64().unwrap()).abs() < 1e-6);
    assert!(std::fs::read_to_string(out.join("vtk/T000-S08_OD1_energy.vtp"))
        .unwrap()
        .contains("<VTKFile type=\"PolyData\""));
    let front = std::fs::read_to_string(out.join("pareto/T000-S08_OD3.csv")).unwrap();
    assert!(front.lines().count() >= 2);
    assert!(dir.path().join("slices/T000-S08.json").exists());

    let bad = Command::new(env!("CARGO_BIN_EXE_teevtol"))
        .args(["baselines", "--winds"])
        .arg(dir.path().join("nowhere"))
        .arg("--od")
        .arg(&od_path)
        .output()
        .unwrap();
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("nowhere"));
}

#[test]
fn config_show_prints_the_effective_config_with_a_file_merged_over_defaults() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("f.toml");
    std::fs::write(&p, "[energy]\nmode = \"extended\"\n[env]\nstrategy = \"energy\"\n").unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_teevtol"))
        .args(["config", "show", "--config"])
        .arg(&p)
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["energy"]["mode"], "extended");
    assert_eq!(v["energy"]["mass_kg"], 25.0);
    assert_eq!(v["env"]["strategy"], "energy");
    let p_calm = v["derived"]["calm_cruise_power_w"].as_f64().unwrap();
    assert!((p_calm - 1289.51).abs() < 0.01, "{p_calm}");
    std::fs::write(&p, "[energy]\nrho_kg_m3 = -1.0\n").unwrap();
    let bad = Command::new(env!("CARGO_BIN_EXE_teevtol"))
        .args(["config", "show", "--config"])
        .arg(&p)
        .output()
        .unwrap();
    assert!(!bad.status.success());
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(err.contains("energy.rho_kg_m3") && err.contains("f.toml"), "{err}");
}

fn baselines(winds: &Path, od: &Path, out: &Path, slices: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_teevtol"));
    c.arg("baselines").arg("--winds").arg(winds).arg("--od").arg(od).arg("--out").arg(out);
    c.arg("--slices").arg(slices);
    c
}

#[test]
fn baselines_failure_leaves_the_previous_results_whole_and_names_a_solid_pair_cell() {
    let dir = tempfile::tempdir().unwrap();
    let (winds, od_path) = write_fixture(dir.path());
    let out = dir.path().join("out");
    let slices = dir.path().join("slices");
    assert!(baselines(dir.path(), &od_path, &out, &slices).status().unwrap().success());
    let before = std::fs::read_to_string(out.join("baselines.csv")).unwrap();
    let n_files = std::fs::read_dir(out.join("paths")).unwrap().count();

    // OD3's destination moved into a building: refused as solid (not as
    // unreachable), and nothing of the failed run is left in --out.
    let mut od = teevtol::city::OdSet::load(&od_path).unwrap();
    let field = teevtol::wind::read_asset(&winds[0]).unwrap();
    let solid_cell =
        (0..field.grid.n_cells()).find(|&i| field.solid[i] != 0 && field.grid.cell(i)[2] >= 1).unwrap();
    od.eval[2].dest = field.grid.cell(solid_cell);
    let bad = dir.path().join("bad.json");
    od.save(&bad).unwrap();
    let o = baselines(dir.path(), &bad, &out, &slices).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(err.contains("OD3") && err.contains("is solid") && !err.contains("unreachable"), "{err}");
    assert_eq!(std::fs::read_to_string(out.join("baselines.csv")).unwrap(), before);
    assert_eq!(std::fs::read_dir(out.join("paths")).unwrap().count(), n_files);
    let leftovers: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with("out.tmp-"))
        .collect();
    // The failed run's staging folder is gone once the next run starts.
    assert!(baselines(dir.path(), &od_path, &out, &slices).status().unwrap().success());
    let after: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .flatten()
        .filter(|e| {
            e.file_name().to_string_lossy().contains(".tmp-")
                || e.file_name().to_string_lossy().contains(".old-")
        })
        .collect();
    assert!(after.is_empty(), "left behind: {:?} (before the rerun: {leftovers:?})", after);
}

#[test]
fn baselines_killed_midway_then_rerun_leaves_no_partial_or_stale_output() {
    let dir = tempfile::tempdir().unwrap();
    let (_winds, od_path) = write_fixture(dir.path());
    let out = dir.path().join("out");
    let slices = dir.path().join("slices");
    for (signal, delay_ms) in [("KILL", 150u64), ("INT", 300), ("KILL", 600)] {
        let mut child = baselines(dir.path(), &od_path, &out, &slices)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(std::time::Duration::from_millis(delay_ms));
        let _ = Command::new("kill").arg(format!("-{signal}")).arg(child.id().to_string()).status();
        let status = child.wait().unwrap();
        // Either it finished before the signal (complete results) or there
        // are no results at all: never a partial --out.
        if out.exists() {
            let csv = std::fs::read_to_string(out.join("baselines.csv")).unwrap();
            assert_eq!(csv.lines().count(), 1 + 2 * 3, "after {signal} at {delay_ms} ms ({status:?})");
        }
    }
    assert!(baselines(dir.path(), &od_path, &out, &slices).status().unwrap().success());
    assert_eq!(std::fs::read_to_string(out.join("baselines.csv")).unwrap().lines().count(), 7);
    let stale: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp-") || n.contains(".old-"))
        .collect();
    assert!(stale.is_empty(), "{stale:?}");
}
