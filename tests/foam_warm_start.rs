//! Warm start measured on the tiny preset with the real solver: D000-S08
//! cold (uniform field) versus warm (the converged D000-S04 field scaled by
//! the speed ratio). The warm start must save iterations and reach the same
//! field within the gate's own tolerance.

use std::path::PathBuf;

use teevtol::foam::winds::{run_winds, ConditionResult, WindsJob};
use teevtol::foam::{write_boxes_obj, CaseSet, Condition, Preset, Surface};
use teevtol::wind::{read_asset, WriteOptions};
use teevtol::Grid;

#[test]
fn warm_start_saves_iterations_and_reaches_the_same_field() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("foam_warm-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let obj = dir.join("city.obj");
    write_boxes_obj(&obj, &[([0.0, 0.0, 0.0], [40.0, 30.0, 30.0]), ([70.0, 10.0, 0.0], [100.0, 40.0, 50.0])])
        .unwrap();
    let surface = Surface::load_obj(&obj).unwrap();
    let grid = Grid { origin: [-20.0, -20.0, 0.0], spacing: [10.0; 3], shape: [14, 8, 7] };
    let cases = CaseSet::new(&surface, "test".into(), Some(&grid), Preset::Tiny, 1).unwrap();
    let job = |root: &str, conds: &[&str], warm: bool| WindsJob {
        cases: &cases,
        surface: &surface,
        grid,
        solid: teevtol::city::solid_mask(&teevtol::city::CityMesh::load_obj(&obj).unwrap(), &grid),
        solid_source: "city::solid_mask".into(),
        root: dir.join(root),
        assets: dir.join(root).join("assets"),
        conditions: conds.iter().map(|c| Condition::parse(c).unwrap()).collect(),
        jobs: 1,
        warm_start: warm,
        write: WriteOptions::default(),
    };
    let cold = run_winds(&job("cold", &["D000-S08"], false), &|_| {}).unwrap();
    let warm = run_winds(&job("warm", &["D000-S04", "D000-S08"], true), &|_| {}).unwrap();
    let its = |r: &ConditionResult| match r {
        ConditionResult::Written { iterations, warm_from, .. } => (*iterations, warm_from.clone()),
        other => panic!("{other:?}"),
    };
    let (n_cold, from_cold) = its(&cold[0].1);
    let (n_warm, from_warm) = its(&warm[1].1);
    assert_eq!(from_cold, None);
    assert_eq!(from_warm.as_deref(), Some("D000-S04"));
    let a = read_asset(&dir.join("cold/assets/D000-S08.h5")).unwrap();
    let b = read_asset(&dir.join("warm/assets/D000-S08.h5")).unwrap();
    let (mut max, mut sq, mut n) = (0.0f64, 0.0f64, 0.0f64);
    for i in 0..a.grid.n_cells() {
        let d =
            ((a.u[i] - b.u[i]).powi(2) + (a.v[i] - b.v[i]).powi(2) + (a.w[i] - b.w[i]).powi(2)).sqrt() as f64;
        max = max.max(d);
        sq += d * d;
        n += 1.0;
    }
    let rms = (sq / n).sqrt();
    eprintln!(
        "warm start D000-S08 (tiny): cold {n_cold} iterations, warm {n_warm}; |dU| max {max:.3} m/s ({:.2} % of U_in), rms {rms:.4} m/s",
        100.0 * max / 8.0
    );
    // Regression: the stop request was ignored within OpenFOAM's 10 s
    // modification skew and both runs went on to the cap of 1000.
    assert!(n_cold < 1000 && n_warm < 1000, "cap reached: cold {n_cold}, warm {n_warm}");
    assert!(n_warm < n_cold, "warm {n_warm} vs cold {n_cold}");
    assert!(max < 0.05 * 8.0 && rms < 0.005 * 8.0, "max {max}, rms {rms}");
}
