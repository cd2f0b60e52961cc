//! `teevtol city` end to end: a user OBJ becomes checked OBJ + grid json +
//! summary + OD set; a broken one fails with a message and exit code 65 (EX_DATAERR)
//! (never a panic, which would be 101).

use std::process::Command;

use teevtol::city::{box_object, CityGridFile, CityMesh, OdSet};

fn teevtol() -> Command {
    Command::new(env!("CARGO_BIN_EXE_teevtol"))
}

/// A 1.2 km × 0.6 km block field: far pairs need room.
fn field() -> CityMesh {
    let mut objects = Vec::new();
    for i in 0..12 {
        for j in 0..6 {
            let (x, y) = (i as f64 * 100.0, j as f64 * 100.0);
            objects.push(box_object(
                &format!("b{i}_{j}"),
                [x, y, 0.0],
                [x + 40.0, y + 30.0, 10.0 + (i + j) as f64 * 3.0],
            ));
        }
    }
    CityMesh { objects }
}

#[test]
fn user_obj_to_grid_summary_and_od() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("in.obj");
    field().write_obj(&input, "test field").unwrap();
    let out = dir.path().join("city/field.obj");
    let od = dir.path().join("od/field.json");
    let run = teevtol()
        .args(["city", "--obj"])
        .arg(&input)
        .arg("--out")
        .arg(&out)
        .arg("--od")
        .arg(&od)
        .args(["--spacing", "10", "--seed", "3", "--pool-size", "8"])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(run.status.success(), "{stdout}\n{}", String::from_utf8_lossy(&run.stderr));
    assert!(stdout.contains("72 objects") && stdout.contains("solid"), "{stdout}");
    let g = CityGridFile::load(dir.path().join("city/field.grid.json")).unwrap();
    assert_eq!(g.obj, "field.obj");
    assert_eq!(g.tallest_m, 10.0 + 16.0 * 3.0);
    let set = OdSet::load(&od).unwrap();
    assert_eq!(set.pools.near.len(), 8);
    assert_eq!(set.grid, g.grid);
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("city/field.summary.json")).unwrap())
            .unwrap();
    assert_eq!(summary["objects"], 72);
    assert_eq!(summary["solid_cells"].as_u64().unwrap() as usize, g.solid_cells);
    assert_eq!(summary["od"]["eval"].as_array().unwrap().len(), 3);
}

#[test]
fn broken_obj_fails_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("open.obj");
    std::fs::write(&input, "o lid\nv 0 0 0\nv 10 0 0\nv 0 10 0\nv 0 0 10\nf 1 2 3\nf 1 2 4\nf 2 3 4\n")
        .unwrap();
    let run = teevtol()
        .args(["city", "--obj"])
        .arg(&input)
        .arg("--out")
        .arg(dir.path().join("x.obj"))
        .output()
        .unwrap();
    assert_eq!(run.status.code(), Some(65));
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(err.contains("object 'lid'") && err.contains("not watertight"), "{err}");
    assert!(!dir.path().join("x.obj").exists(), "nothing is written for a refused OBJ");
}

#[test]
fn help_explains_the_command() {
    let run = teevtol().args(["city", "--help"]).output().unwrap();
    let text = String::from_utf8_lossy(&run.stdout);
    for needle in
        ["--osm", "--obj", "--bbox", "--spacing", "--od", "--seed", "building:levels", "equirectangular"]
    {
        assert!(text.contains(needle), "--help lacks {needle}");
    }
}
