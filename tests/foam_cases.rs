//! Case writer: golden files for the dictionaries of a small box city, and
//! write → parse round trips of the `0/` fields with the project's own reader.
//! Regenerate the golden files after an intended change with
//! `UPDATE_GOLDEN=1 cargo test --release --test foam_cases`.

use std::path::{Path, PathBuf};

use teevtol::foam::foamfile::FoamFile;
use teevtol::foam::read::read_internal_field;
use teevtol::foam::{write_boxes_obj, CaseSet, Condition, Preset, Surface};
use teevtol::Grid;

fn case_set(dir: &Path) -> (CaseSet, Surface) {
    let obj = dir.join("city.obj");
    write_boxes_obj(&obj, &[([0.0, 0.0, 0.0], [40.0, 30.0, 30.0]), ([70.0, 10.0, 0.0], [100.0, 40.0, 50.0])])
        .unwrap();
    let s = Surface::load_obj(&obj).unwrap();
    let grid = Grid { origin: [-20.0, -20.0, 0.0], spacing: [10.0; 3], shape: [14, 8, 7] };
    (CaseSet::new(&s, "golden".into(), Some(&grid), Preset::Tiny, 2).unwrap(), s)
}

fn check_golden(name: &str, got: &str) {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/golden/foam").join(name);
    if std::env::var_os("UPDATE_GOLDEN").is_some() {
        std::fs::write(&p, got).unwrap();
        return;
    }
    let want = std::fs::read_to_string(&p)
        .unwrap_or_else(|e| panic!("{}: {e} (UPDATE_GOLDEN=1 to create)", p.display()));
    if want != got {
        let line = want.lines().zip(got.lines()).position(|(a, b)| a != b).unwrap_or(0);
        panic!(
            "{name} differs from {} at line {}:\n  want: {}\n  got:  {}",
            p.display(),
            line + 1,
            want.lines().nth(line).unwrap_or(""),
            got.lines().nth(line).unwrap_or("")
        );
    }
}

#[test]
fn dictionaries_match_the_golden_files() {
    let dir = tempfile::tempdir().unwrap();
    let (cs, _) = case_set(dir.path());
    let files = cs.case_files(&Condition::parse("D090-S08").unwrap());
    for (rel, golden) in [
        ("system/blockMeshDict", "blockMeshDict"),
        ("system/snappyHexMeshDict", "snappyHexMeshDict"),
        ("system/fvSchemes", "fvSchemes"),
        ("system/fvSolution", "fvSolution"),
        ("system/decomposeParDict", "decomposeParDict"),
        ("0/U", "D090-S08.U"),
        ("0/k", "D090-S08.k"),
        ("0/epsilon", "D090-S08.epsilon"),
        ("0/p", "D090-S08.p"),
        ("0/nut", "D090-S08.nut"),
    ] {
        check_golden(golden, &files[rel]);
    }
}

#[test]
fn zero_fields_parse_back_with_the_inflow_values_and_every_patch() {
    let dir = tempfile::tempdir().unwrap();
    let (cs, s) = case_set(dir.path());
    let root = dir.path().join("cases");
    let conds = Condition::all();
    cs.write_all(&root, &s, &conds).unwrap();
    for c in &conds {
        let case = root.join(c.name());
        let u = read_internal_field(&case.join("0/U"), 3, Some(2)).unwrap();
        let want = c.velocity();
        for a in 0..3 {
            assert!((u[a] - want[a]).abs() < 1e-9, "{c}: U {u:?} vs {want:?}");
        }
        let (k0, e0) = teevtol::foam::inflow_turbulence(c.speed_ms as f64, cs.domain.length_scale_m);
        let k = read_internal_field(&case.join("0/k"), 1, Some(1)).unwrap();
        let e = read_internal_field(&case.join("0/epsilon"), 1, Some(1)).unwrap();
        // Dictionaries carry 6 decimals (7 significant digits below 1e-3).
        assert!((k[0] - k0).abs() < 1e-4 * k0 && (e[0] - e0).abs() < 1e-4 * e0, "{c}: k {k:?} eps {e:?}");
        for f in ["U", "p", "k", "epsilon", "nut"] {
            let ff = FoamFile::open(&case.join("0").join(f)).unwrap();
            let text = String::from_utf8_lossy(&ff.bytes);
            for patch in ["xmin", "xmax", "ymin", "ymax", "top", "ground", "\"buildings.*\""] {
                assert!(text.contains(&format!("    {patch}")), "{c} 0/{f} lacks {patch}");
            }
        }
        let u_text = std::fs::read_to_string(case.join("0/U")).unwrap();
        let inlets = u_text.lines().filter(|l| l.contains("// inlet")).count();
        let outlets = u_text.lines().filter(|l| l.contains("// outlet")).count();
        assert_eq!((inlets, outlets), (1, 1), "{c}");
        assert!(case.join("Allrun").is_file() && case.join("constant/triSurface").exists());
    }
    // locationInMesh lies in free space inside the domain.
    let d = &cs.domain;
    let l = d.location_in_mesh;
    assert!((0..3).all(|a| l[a] > d.min[a] && l[a] < d.max[a]) && !s.contains(l));
    assert!(!d.probes.is_empty() && d.probes.iter().all(|p| !s.contains(*p)));
}

#[test]
fn cases_without_grid_use_the_citys_shipped_grid_next_to_the_obj() {
    let dir = tempfile::tempdir().unwrap();
    let obj = dir.path().join("city.obj");
    write_boxes_obj(&obj, &[([0.0, 0.0, 0.0], [40.0, 30.0, 30.0]), ([70.0, 10.0, 0.0], [100.0, 40.0, 50.0])])
        .unwrap();
    // Wider than the city: a domain sized from the city alone would not contain it.
    let grid = r#"{"schema": "teevtol-city-grid/1", "grid": {"origin": [-60.0, -60.0, 0.0], "spacing": [10.0, 10.0, 10.0], "shape": [24, 16, 8]}}"#;
    let lone = dir.path().join("lone");
    std::fs::create_dir_all(&lone).unwrap();
    std::fs::copy(&obj, lone.join("city.obj")).unwrap();
    std::fs::write(dir.path().join("city.grid.json"), grid).unwrap();
    let cases = |obj: &Path, extra: &[&str], out: &str| {
        let out = dir.path().join(out);
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_teevtol"))
            .args(["cases", "--preset", "tiny", "--conditions", "D000-S04", "--obj"])
            .arg(obj)
            .arg("--out")
            .arg(&out)
            .args(extra)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        std::fs::read_to_string(out.join("mesh/system/blockMeshDict")).unwrap()
    };
    let explicit = dir.path().join("city.grid.json");
    let given = cases(&obj, &["--grid", explicit.to_str().unwrap()], "given");
    let plain = cases(&obj, &[], "plain");
    let without = cases(&lone.join("city.obj"), &[], "without");
    assert_eq!(plain, given, "a plain `teevtol cases` must use city.grid.json next to the OBJ");
    assert_ne!(without, given, "the test grid must widen the domain");
}

#[test]
fn abl_cases_relax_u_harder_and_may_run_twice_the_preset_cap() {
    let dir = tempfile::tempdir().unwrap();
    let (cs, _) = case_set(dir.path());
    let c = Condition::parse("D090-S08").unwrap();
    let cap = cs.params.max_iterations;
    let uniform = cs.case_files(&c);
    let abl = cs.with_inflow(teevtol::foam::Inflow::Abl { z0_m: 0.5, zref_m: 10.0 });
    assert_eq!(abl.params.max_iterations, 2 * cap);
    // Setting the same inflow again does not double the cap twice.
    let again = abl.clone().with_inflow(teevtol::foam::Inflow::Abl { z0_m: 0.3, zref_m: 10.0 });
    assert_eq!(again.params.max_iterations, 2 * cap);
    let files = abl.case_files(&c);
    let relax = |text: &str| {
        let factors = &text[text.find("relaxationFactors").expect("relaxationFactors")..];
        let line = factors.lines().find(|l| l.trim_start().starts_with("U ")).expect("a U relaxation line");
        line.split_whitespace().nth(1).unwrap().trim_end_matches(';').parse::<f64>().unwrap()
    };
    assert_eq!(relax(&uniform["system/fvSolution"]), 0.9);
    assert_eq!(relax(&files["system/fvSolution"]), 0.7);
    assert!(files["system/controlDict"].contains(&format!("endTime         {};", 2 * cap)));
    assert!(uniform["system/controlDict"].contains(&format!("endTime         {cap};")));
}
