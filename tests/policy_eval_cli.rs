//! `teevtol eval` end to end on small written assets: the population and
//! sampled pairs, masked and unmasked rollouts side by side (an SB3 action
//! export flown unmasked and said so), field classes, and the refusals of
//! issue 11 (grids that differ, unconverged assets, a pair whose origin is
//! its destination).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use teevtol::city::{sample_od_set, OdConfig, OdSet};
use teevtol::flight::synthetic::{synthetic_field, synthetic_solid};
use teevtol::report::EvalRun;
use teevtol::wind::{write_asset, WriteOptions};
use teevtol::Grid;

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/policy_fixtures").join(name)
}

const GRID: Grid = Grid { origin: [0.0, 0.0, 0.0], spacing: [10.0; 3], shape: [48, 32, 7] };

/// One asset of condition (speed, direction) named `name`.
fn write_wind(dir: &Path, name: &str, speed: f32, direction_deg: f64, converged: bool) -> PathBuf {
    let solid = synthetic_solid(&GRID, 0.08, 11);
    let r = direction_deg.to_radians();
    let mut f = synthetic_field(GRID, solid, [speed * r.cos() as f32, speed * r.sin() as f32], name);
    f.meta.converged = converged;
    f.meta.speed_ms = f64::from(speed);
    f.meta.direction_deg = direction_deg;
    let p = dir.join(format!("{name}.h5"));
    write_asset(&p, &f, &WriteOptions::default()).unwrap();
    p
}

/// Two paper conditions and one outside the 20, plus an OD set with a
/// population of 4 pairs per class.
fn assets(dir: &Path) -> (Vec<PathBuf>, PathBuf) {
    let winds = vec![
        write_wind(dir, "D000-S08", 8.0, 0.0, true),
        write_wind(dir, "D090-S04", 4.0, 90.0, true),
        write_wind(dir, "D030-S14", 14.0, 30.0, true),
    ];
    let cfg = OdConfig {
        pool_size: 6,
        population_size: 4,
        near_m: [40.0, 120.0],
        mid_m: [120.0, 220.0],
        far_min_m: 220.0,
        altitude_m: [10.0, 40.0],
        ..Default::default()
    };
    let od = sample_od_set("fixture", &GRID, &synthetic_solid(&GRID, 0.08, 11), &cfg).unwrap();
    let od_path = dir.join("od.json");
    od.save(&od_path).unwrap();
    (winds, od_path)
}

fn eval(winds: &[PathBuf], od: &Path, out: &Path, extra: &[&str]) -> Output {
    let mut c = Command::new(env!("CARGO_BIN_EXE_teevtol"));
    c.arg("eval").arg("--policy").arg(fixture("good.onnx")).arg(fixture("sb3_actions.onnx"));
    c.arg("--wind").args(winds).arg("--od").arg(od).arg("--out").arg(out).arg("--no-pareto");
    c.args(extra).output().unwrap()
}

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

#[test]
fn population_flown_masked_and_unmasked_with_field_classes() {
    let dir = tempfile::tempdir().unwrap();
    let (winds, od) = assets(dir.path());
    let out = dir.path().join("out");
    let o = eval(&winds, &od, &out, &["--pairs", "population", "--mask", "both"]);
    assert!(o.status.success(), "{}", text(&o));
    let run = EvalRun::read(&out.join("eval.json")).unwrap();
    // 2 policies × 3 fields × 12 pairs × 2 mask settings.
    assert_eq!(run.rows.len(), 2 * 3 * 12 * 2);
    let set = OdSet::load(&od).unwrap();
    let pop: Vec<_> = set.population.unwrap().pairs.iter().map(|(_, p)| (p.origin, p.dest)).collect();
    for r in &run.rows {
        assert_eq!(r.pair_set, "population");
        assert!(pop.contains(&(r.cells[0], *r.cells.last().unwrap())) || !r.success || r.cells.is_empty());
        let class = match r.field.as_str() {
            "D030-S14" => "unseen",
            _ => "held-out",
        };
        assert_eq!(r.field_class, class, "{} {}", r.policy, r.field);
        let mask = match (r.policy.as_str(), r.mask.as_str()) {
            ("good", m) => m,
            ("sb3_actions", "off") => "off",
            ("sb3_actions", m) => {
                assert_eq!(m, "unmaskable");
                "on"
            }
            (p, _) => panic!("unexpected policy {p}"),
        };
        if mask == "on" && r.policy == "good" {
            // A masked rollout never moves into solid or out of the grid.
            assert!(!["collision", "out_of_bounds"].contains(&r.cause.as_str()), "{r:?}");
        }
        assert_eq!(r.success, r.crash.is_none());
    }
    // The SB3 export is flown unmasked and the run says so.
    assert!(
        run.notes.iter().any(|n| n.contains("sb3_actions") && n.contains("cannot be masked")),
        "{:?}",
        run.notes
    );
    let md = std::fs::read_to_string(out.join("eval.md")).unwrap();
    assert!(md.contains("| good | unseen | on |") && md.contains("95 % CI"), "{md}");
}

#[test]
fn sampled_pairs_are_reproducible_from_the_seed() {
    let dir = tempfile::tempdir().unwrap();
    let (winds, od) = assets(dir.path());
    let names = |seed: &str, out: &str| {
        let out = dir.path().join(out);
        let o = eval(
            &winds[..1],
            &od,
            &out,
            &["--pairs", "pools", "--sample-pairs", "5", "--seed", seed, "--mask", "off"],
        );
        assert!(o.status.success(), "{}", text(&o));
        let run = EvalRun::read(&out.join("eval.json")).unwrap();
        let mut v: Vec<String> =
            run.rows.iter().filter(|r| r.policy == "good").map(|r| r.od.clone()).collect();
        v.dedup();
        v
    };
    let (a, b, c) = (names("7", "a"), names("7", "b"), names("8", "c"));
    assert_eq!(a.len(), 5);
    assert_eq!(a, b);
    assert_ne!(a, c);
    let o = eval(&winds[..1], &od, &dir.path().join("d"), &["--pairs", "pools", "--sample-pairs", "99"]);
    assert!(!o.status.success() && text(&o).contains("has 18 pairs"), "{}", text(&o));
}

#[test]
fn od_set_on_another_grid_is_refused_naming_the_difference() {
    let dir = tempfile::tempdir().unwrap();
    let (winds, od) = assets(dir.path());
    let mut set = OdSet::load(&od).unwrap();
    set.grid.origin[1] = -10.0;
    let other = dir.path().join("shifted.json");
    set.save(&other).unwrap();
    let o = eval(&winds, &other, &dir.path().join("out"), &[]);
    let t = text(&o);
    assert!(!o.status.success(), "{t}");
    assert!(t.contains("shifted.json") && t.contains("D000-S08.h5") && t.contains("origin"), "{t}");
    assert!(!dir.path().join("out").exists());

    // Wind fields on different grids: both files and the difference named.
    let sub = dir.path().join("big");
    std::fs::create_dir(&sub).unwrap();
    let solid = synthetic_solid(&Grid { shape: [48, 32, 8], ..GRID }, 0.08, 11);
    let mut f = synthetic_field(Grid { shape: [48, 32, 8], ..GRID }, solid, [4.0, 0.0], "D000-S04");
    f.meta.converged = true;
    let tall = sub.join("D000-S04.h5");
    write_asset(&tall, &f, &WriteOptions::default()).unwrap();
    let o = eval(&[winds[0].clone(), tall], &od, &dir.path().join("out"), &[]);
    let t = text(&o);
    assert!(!o.status.success() && t.contains("shape [48, 32, 8] vs [48, 32, 7]"), "{t}");
}

#[test]
fn unconverged_asset_is_refused_unless_allowed() {
    let dir = tempfile::tempdir().unwrap();
    let (mut winds, od) = assets(dir.path());
    winds.push(write_wind(dir.path(), "D180-S12", 12.0, 180.0, false));
    let o = eval(&winds, &od, &dir.path().join("out"), &["--mask", "off"]);
    let t = text(&o);
    assert!(!o.status.success() && t.contains("D180-S12") && t.contains("--allow-unconverged"), "{t}");
    let o = eval(&winds, &od, &dir.path().join("out"), &["--mask", "off", "--allow-unconverged"]);
    assert!(o.status.success(), "{}", text(&o));
}

#[test]
fn pair_whose_origin_is_its_destination_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let (winds, od) = assets(dir.path());
    let mut set = OdSet::load(&od).unwrap();
    set.eval[0].dest = set.eval[0].origin;
    set.save(&od).unwrap();
    let o = eval(&winds, &od, &dir.path().join("out"), &[]);
    let t = text(&o);
    assert!(!o.status.success() && t.contains("OD1") && t.contains("same cell"), "{t}");
}

#[test]
fn vtk_flag_writes_one_polydata_file_per_flight_with_its_cells() {
    let dir = tempfile::tempdir().unwrap();
    let (winds, od) = assets(dir.path());
    let out = dir.path().join("vtk-run");
    let o = eval(&winds[..1], &od, &out, &["--mask", "both", "--vtk"]);
    assert!(o.status.success(), "{}", text(&o));
    let run = EvalRun::read(&out.join("eval.json")).unwrap();
    let files: Vec<PathBuf> = std::fs::read_dir(out.join("vtk"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_file())
        .collect();
    assert_eq!(files.len(), run.rows.len(), "one .vtp per flight");
    for r in &run.rows {
        // The masked run's file (an SB3 action output's row there says `unmaskable`).
        let tag = if r.mask == "off" { "off" } else { "on" };
        let p = out.join(format!("vtk/{}_{}_{}_mask-{tag}.vtp", r.policy, r.field, r.od));
        let xml = std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        assert!(xml.contains("<VTKFile type=\"PolyData\""), "{}", p.display());
        assert!(
            xml.contains(&format!("NumberOfPoints=\"{}\"", r.cells.len())),
            "{}: points = cells",
            p.display()
        );
    }
}

/// Files under `dir` (relative), with their bytes, except eval.json whose
/// `wall_s` is a timing.
fn results_of(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.file_name().is_some_and(|n| n != "eval.json") {
                let rel = p.strip_prefix(dir).unwrap().to_string_lossy().into_owned();
                v.push((rel, std::fs::read(&p).unwrap()));
            }
        }
    }
    v.sort();
    v
}

fn leftovers(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.contains(".tmp-") || n.contains(".old-"))
        .collect()
}

#[test]
fn eval_killed_or_interrupted_at_several_points_keeps_the_previous_results_whole() {
    use std::os::unix::process::ExitStatusExt;
    let dir = tempfile::tempdir().unwrap();
    let (winds, od) = assets(dir.path());
    let out = dir.path().join("results");
    // The results on record (A), and those of the runs that get killed (B):
    // other pairs and mask settings, so a half-written folder would mix them.
    let a_args = ["--pairs", "population", "--mask", "both", "--vtk"];
    let b_args = ["--pairs", "pools", "--mask", "on", "--vtk"];
    let o = eval(&winds, &od, &dir.path().join("b"), &b_args);
    assert!(o.status.success(), "{}", text(&o));
    let b = results_of(&dir.path().join("b"));
    let t0 = std::time::Instant::now();
    let o = eval(&winds, &od, &out, &a_args);
    let full_s = t0.elapsed().as_secs_f64();
    assert!(o.status.success(), "{}", text(&o));
    let a = results_of(&out);
    assert!(a.iter().any(|(n, _)| n.starts_with("vtk/")) && a != b);
    // A hand-written note in the folder is not an output: every run keeps it.
    std::fs::write(out.join("README.md"), "kept").unwrap();
    let now = || {
        let mut v = results_of(&out);
        v.retain(|(n, _)| n != "README.md");
        v
    };

    let mut interrupted = 0;
    for (sig, frac) in [
        (libc::SIGKILL, 0.2),
        (libc::SIGINT, 0.4),
        (libc::SIGKILL, 0.6),
        (libc::SIGTERM, 0.75),
        (libc::SIGKILL, 0.9),
    ] {
        let mut c = Command::new(env!("CARGO_BIN_EXE_teevtol"));
        c.arg("eval").arg("--policy").arg(fixture("good.onnx")).arg(fixture("sb3_actions.onnx"));
        c.arg("--wind").args(&winds).arg("--od").arg(&od).arg("--out").arg(&out).arg("--no-pareto");
        let mut child = c
            .args(b_args)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null())
            .spawn()
            .unwrap();
        std::thread::sleep(std::time::Duration::from_secs_f64(full_s * frac));
        // SAFETY: signalling our own child by its pid.
        unsafe {
            libc::kill(child.id() as libc::pid_t, sig);
        }
        let status = child.wait().unwrap();
        let got = now();
        if status.signal().is_some() {
            // Killed before its results were swapped in (the results on
            // record, whole) or after (its own, whole): never a mixture.
            assert!(
                got == a || got == b,
                "signal {sig} at {frac} of a run: a mixture of results ({status:?})"
            );
            interrupted += usize::from(got == a);
            if got == b {
                assert!(eval(&winds, &od, &out, &a_args).status.success());
            }
        } else {
            // It finished before the signal: then the new results are whole.
            assert!(got == b, "a run that finished wrote other results than its own ({status:?})");
            assert!(eval(&winds, &od, &out, &a_args).status.success());
        }
        assert_eq!(std::fs::read_to_string(out.join("README.md")).unwrap(), "kept");
    }
    assert!(
        interrupted >= 3,
        "only {interrupted} of 5 signals stopped a run before it wrote ({full_s:.2} s per run)"
    );
    // The next run removes what the killed ones left and writes whole results.
    let o = eval(&winds, &od, &out, &b_args);
    assert!(o.status.success(), "{}", text(&o));
    assert!(now() == b, "the rerun wrote other results");
    assert!(leftovers(dir.path()).is_empty(), "left behind: {:?}", leftovers(dir.path()));
}
