//! The `tiny` preset end to end with the real OpenFOAM binaries: mesh once,
//! two conditions solved, gated, read, resampled and written as assets; then
//! the reader on ASCII, binary, gzip and decomposed versions of that real
//! result, and the resampler against OpenFOAM's own cellPoint sampling.
//!
//! One fixture (built once per test binary) serves every test here, so the
//! whole file costs one tiny mesh and two short solves.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use teevtol::foam::read::{read_case, CellData};
use teevtol::foam::winds::{run_winds, ConditionResult, WindsJob};
use teevtol::foam::{write_boxes_obj, CaseSet, Condition, Preset, Surface};
use teevtol::wind::{read_asset, WriteOptions};
use teevtol::Grid;

struct Fixture {
    dir: PathBuf,
    surface: Surface,
    grid: Grid,
    results: Vec<(Condition, ConditionResult)>,
}

fn foam(program: &str, args: &[&str], dir: &Path) {
    let out = Command::new(program)
        .args(args)
        .current_dir(dir)
        .env("WM_PROJECT_DIR", "/usr/share/openfoam")
        .output()
        .unwrap_or_else(|e| panic!("cannot start {program}: {e}"));
    assert!(out.status.success(), "{program} {args:?} failed:\n{}", String::from_utf8_lossy(&out.stdout));
}

fn fixture() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| {
        let dir =
            PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("foam_tiny-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let obj = dir.join("city.obj");
        write_boxes_obj(
            &obj,
            &[
                ([0.0, 0.0, 0.0], [40.0, 30.0, 30.0]),
                ([70.0, 10.0, 0.0], [100.0, 40.0, 50.0]),
                ([20.0, 60.0, 0.0], [50.0, 90.0, 20.0]),
            ],
        )
        .unwrap();
        let surface = Surface::load_obj(&obj).unwrap();
        let grid = Grid { origin: [-20.0, -20.0, 0.0], spacing: [10.0; 3], shape: [14, 13, 7] };
        let sha = teevtol::util::sha256_file(&obj).unwrap();
        let cases = CaseSet::new(&surface, sha, Some(&grid), Preset::Tiny, 1).unwrap();
        let job = WindsJob {
            cases: &cases,
            surface: &surface,
            grid,
            solid: teevtol::city::solid_mask(&teevtol::city::CityMesh::load_obj(&obj).unwrap(), &grid),
            solid_source: "city::solid_mask".into(),
            root: dir.join("cases"),
            assets: dir.join("assets"),
            conditions: vec![Condition::parse("D000-S04").unwrap(), Condition::parse("D90-4").unwrap()],
            jobs: 2,
            warm_start: true,
            write: WriteOptions::default(),
        };
        let results = run_winds(&job, &|_| {}).unwrap();
        // Resume: the same inputs skip both conditions without solving.
        let again = run_winds(&job, &|_| {}).unwrap();
        assert!(again.iter().all(|(_, r)| matches!(r, ConditionResult::Skipped { .. })), "{again:?}");
        Fixture { dir, surface, grid, results }
    })
}

fn case(name: &str) -> PathBuf {
    fixture().dir.join("cases").join(name)
}

/// A private copy of a solved case (sharing the mesh by copy, not link).
fn copy_case(name: &str, to: &str) -> PathBuf {
    let dst = fixture().dir.join(to);
    let _ = std::fs::remove_dir_all(&dst);
    let st = Command::new("cp").args(["-rL"]).arg(case(name)).arg(&dst).status().unwrap();
    assert!(st.success());
    dst
}

#[test]
fn two_conditions_become_converged_assets_with_the_right_flow_direction() {
    let f = fixture();
    assert_eq!(f.results.len(), 2);
    for (c, r) in &f.results {
        let ConditionResult::Written { asset, iterations, criterion, .. } = r else {
            panic!("{c}: {r:?}");
        };
        let w = read_asset(asset).unwrap();
        assert!(w.meta.converged && w.meta.convergence_criterion == *criterion);
        assert_eq!(w.meta.iterations, *iterations);
        assert!(*iterations < 1000, "{c}: ran to the cap although the gate was met");
        assert!(w.meta.n_cfd_cells > 10_000, "tiny is a few tens of thousands of cells");
        assert_eq!(w.grid, f.grid);
        // Top layer, away from the buildings: the wind blows where the name says.
        let k = f.grid.shape[2] - 1;
        let (mut su, mut sv, mut n) = (0.0, 0.0, 0.0);
        for j in 0..f.grid.shape[1] {
            for i in 0..f.grid.shape[0] {
                let idx = f.grid.index([i, j, k]);
                su += w.u[idx] as f64;
                sv += w.v[idx] as f64;
                n += 1.0;
            }
        }
        let (mu, mv) = (su / n, sv / n);
        if c.direction_deg == 0 {
            assert!(mu > 2.5 && mv.abs() < 0.5, "{c}: mean (u, v) = ({mu}, {mv})");
        } else {
            assert!(mv > 2.5 && mu.abs() < 0.5, "{c}: mean (u, v) = ({mu}, {mv})");
        }
        for i in 0..w.grid.n_cells() {
            if w.solid[i] == 1 {
                assert_eq!((w.u[i], w.v[i], w.w[i]), (0.0, 0.0, 0.0));
            }
        }
        assert!(w.solid.contains(&1));
    }
}

fn assert_same(a: &CellData, b: &CellData, what: &str) {
    assert_eq!(a.centres.len(), b.centres.len(), "{what}: cell count");
    let key = |d: &CellData| {
        let mut v: Vec<(i64, i64, i64, usize)> = d
            .centres
            .iter()
            .enumerate()
            .map(|(i, c)| {
                ((c[0] * 1e4).round() as i64, (c[1] * 1e4).round() as i64, (c[2] * 1e4).round() as i64, i)
            })
            .collect();
        v.sort();
        v
    };
    let (ka, kb) = (key(a), key(b));
    for (x, y) in ka.iter().zip(&kb) {
        assert_eq!(x.0..x.2, y.0..y.2, "{what}: cell centres differ");
        let (ua, ub) = (a.u[x.3], b.u[y.3]);
        for d in 0..3 {
            assert!((ua[d] - ub[d]).abs() <= 1e-6 * ua[d].abs().max(1.0), "{what}: U {ua:?} vs {ub:?}");
        }
        assert!((a.k[x.3] - b.k[y.3]).abs() <= 1e-6 * a.k[x.3].abs().max(1e-6), "{what}: k");
    }
}

#[test]
fn reader_agrees_on_ascii_binary_gzip_and_decomposed_versions_of_a_real_result() {
    let ascii = read_case(&case("D000-S04"), None).unwrap();
    assert!(!ascii.decomposed);

    // Cell centres computed from the mesh equal OpenFOAM's own `C`.
    let with_c = copy_case("D000-S04", "with_c");
    foam("postProcess", &["-func", "writeCellCentres", "-latestTime"], &with_c);
    let from_c = read_case(&with_c, None).unwrap();
    for (a, b) in ascii.centres.iter().zip(&from_c.centres) {
        for d in 0..3 {
            assert!((a[d] - b[d]).abs() < 1e-6 * (1.0 + a[d].abs()), "computed {a:?} vs OpenFOAM C {b:?}");
        }
    }

    // Binary: foamFormatConvert rewrites the fields (and mesh) as binary.
    let bin = copy_case("D000-S04", "binary");
    let cd = bin.join("system/controlDict");
    let text =
        std::fs::read_to_string(&cd).unwrap().replace("writeFormat     ascii;", "writeFormat     binary;");
    std::fs::write(&cd, text).unwrap();
    foam("foamFormatConvert", &[], &bin);
    foam("foamFormatConvert", &["-constant"], &bin);
    let t = &ascii.time;
    let head = std::fs::read(bin.join(t).join("U")).unwrap();
    assert!(String::from_utf8_lossy(&head[..1200.min(head.len())]).contains("binary"));
    assert_same(&ascii, &read_case(&bin, None).unwrap(), "binary");

    // gzip: U.gz in place of U.
    let gz = copy_case("D000-S04", "gzip");
    assert!(Command::new("gzip").arg(gz.join(t).join("U")).status().unwrap().success());
    assert_same(&ascii, &read_case(&gz, None).unwrap(), "gzip");

    // Decomposed: processor*/ read directly, no reconstructPar.
    let dec = copy_case("D000-S04", "decomposed");
    let dict = dec.join("system/decomposeParDict");
    let text = std::fs::read_to_string(&dict)
        .unwrap()
        .replace("numberOfSubdomains 1;", "numberOfSubdomains 2;")
        .replace("(1 1 1)", "(2 1 1)");
    std::fs::write(&dict, text).unwrap();
    foam("decomposePar", &["-latestTime"], &dec);
    std::fs::remove_dir_all(dec.join(t)).unwrap();
    let d = read_case(&dec, None).unwrap();
    assert!(d.decomposed);
    assert_same(&ascii, &d, "decomposed");
}

#[test]
fn resampling_agrees_with_openfoam_cellpoint_sampling() {
    let f = fixture();
    let dir = copy_case("D000-S04", "sampled");
    // A few hundred points in free space across the city and the wake.
    let mut pts = Vec::new();
    for k in 0..4 {
        for j in 0..9 {
            for i in 0..10 {
                let p = [-15.0 + 13.1 * i as f64, -15.0 + 12.7 * j as f64, 8.3 + 14.9 * k as f64];
                if !f.surface.contains(p) {
                    pts.push(p);
                }
            }
        }
    }
    assert!(pts.len() > 250, "{}", pts.len());
    let list: String = pts.iter().map(|p| format!("({} {} {})\n", p[0], p[1], p[2])).collect();
    let dict = format!(
        "FoamFile {{ version 2.0; format ascii; class dictionary; object sampleDict; }}\n\
         functions {{ cellPoint {{\n\
         type sets; libs (\"libsampling.so\"); interpolationScheme cellPoint; setFormat raw; fields (U);\n\
         sets ( pts {{ type cloud; axis xyz; points ( {list} ); }} ); }} }}\n"
    );
    std::fs::write(dir.join("system/sampleDict"), dict).unwrap();
    // postProcess only loads the fields named with -fields.
    foam("postProcess", &["-dict", "system/sampleDict", "-latestTime", "-fields", "(U)"], &dir);
    let cells = read_case(&dir, None).unwrap();
    let out = dir.join("postProcessing/cellPoint").join(&cells.time).join("pts_U.xy");
    let text = std::fs::read_to_string(&out).unwrap_or_else(|e| panic!("{}: {e}", out.display()));
    let idx = teevtol::foam::resample::PointIndex::new(&cells.centres);
    let mut errs = Vec::new();
    for line in text.lines() {
        let v: Vec<f64> = line.split_whitespace().filter_map(|s| s.parse().ok()).collect();
        if v.len() < 6 {
            continue;
        }
        let ours = teevtol::foam::resample::interpolate(&cells, &idx, [v[0], v[1], v[2]]).unwrap();
        let d = ((ours[0] - v[3]).powi(2) + (ours[1] - v[4]).powi(2) + (ours[2] - v[5]).powi(2)).sqrt();
        errs.push(d / 4.0);
    }
    assert!(errs.len() > 250, "OpenFOAM sampled only {} points", errs.len());
    errs.sort_by(f64::total_cmp);
    let median = errs[errs.len() / 2];
    let p90 = errs[errs.len() * 9 / 10];
    eprintln!(
        "IDW vs cellPoint over {} points: median {:.2} %, p90 {:.2} % of U_in",
        errs.len(),
        100.0 * median,
        100.0 * p90
    );
    assert!(median < 0.03 && p90 < 0.10, "median {median}, p90 {p90} (fractions of the inflow speed)");
}

#[test]
fn truncated_and_malformed_real_files_name_file_line_and_expectation() {
    let dir = copy_case("D000-S04", "broken");
    let t = read_case(&dir, None).unwrap().time;
    let u = dir.join(&t).join("U");
    let text = std::fs::read_to_string(&u).unwrap();
    std::fs::write(&u, &text[..text.len() / 2]).unwrap();
    let e = read_case(&dir, None).unwrap_err().to_string();
    assert!(e.contains("/U:") && e.contains("expected"), "{e}");

    let bad = text.replacen(
        "internalField   nonuniform List<vector>",
        "internalField   nonuniform List<tensor>",
        1,
    );
    std::fs::write(&u, bad).unwrap();
    let e = read_case(&dir, None).unwrap_err().to_string();
    assert!(e.contains("List<vector>") && e.contains("List<tensor>"), "{e}");

    let k = dir.join(&t).join("k");
    let kt = std::fs::read_to_string(&k).unwrap();
    let pos = kt.find("(\n").unwrap() + 2;
    let broken = format!("{}1.0\nnot-a-number\n{}", &kt[..pos], &kt[pos..]);
    std::fs::write(&u, &text).unwrap();
    std::fs::write(&k, broken).unwrap();
    let e = read_case(&dir, None).unwrap_err().to_string();
    assert!(e.contains("/k:") && e.contains("a number") && e.contains("not-a-number"), "{e}");
}

#[test]
fn cli_import_info_and_export_work_on_a_real_case() {
    let f = fixture();
    let bin = env!("CARGO_BIN_EXE_teevtol");
    let out = f.dir.join("imported.h5");
    let grid = f.dir.join("grid.json");
    std::fs::write(&grid, serde_json::to_string(&f.grid).unwrap()).unwrap();
    let run = |args: &[&str]| {
        let o = Command::new(bin).args(args).output().unwrap();
        assert!(o.status.success(), "teevtol {args:?}: {}", String::from_utf8_lossy(&o.stderr));
        String::from_utf8_lossy(&o.stdout).into_owned()
    };
    let case = case("D000-S04");
    let obj = f.dir.join("city.obj");
    run(&[
        "import",
        case.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--grid",
        grid.to_str().unwrap(),
        "--obj",
        obj.to_str().unwrap(),
        "--speed",
        "4",
    ]);
    let a = read_asset(&out).unwrap();
    let b = read_asset(&f.dir.join("assets/D000-S04.h5")).unwrap();
    assert_eq!((a.u.clone(), a.solid.clone()), (b.u, b.solid), "import and winds share one path");
    // Without geometry, solid voxels are where the mesh has no cells: the
    // voxels inside buildings must come out solid.
    let bare = f.dir.join("bare.h5");
    run(&[
        "import",
        case.to_str().unwrap(),
        "--out",
        bare.to_str().unwrap(),
        "--grid",
        grid.to_str().unwrap(),
    ]);
    let c = read_asset(&bare).unwrap();
    let inside = (0..a.grid.n_cells()).filter(|&i| a.solid[i] == 1 && a.grid.centre(a.grid.cell(i))[2] > 0.0);
    let (mut agree, mut n) = (0, 0);
    for i in inside {
        n += 1;
        agree += usize::from(c.solid[i] == 1);
    }
    assert!(n > 0 && agree * 10 >= n * 8, "{agree} of {n} building voxels found solid without the OBJ");
    let info = run(&["info", out.to_str().unwrap()]);
    assert!(info.contains("teevtol-wind/1") && info.contains("resample_method"), "{info}");
    let vti = f.dir.join("a.vti");
    run(&["export", "vti", out.to_str().unwrap(), "--out", vti.to_str().unwrap()]);
    assert!(std::fs::metadata(&vti).unwrap().len() > (a.grid.n_cells() * 21) as u64);
    // A missing case names the directory.
    let o = Command::new(bin).args(["import", "/nonexistent-case", "--out", "/tmp/x.h5"]).output().unwrap();
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("/nonexistent-case"));
}
