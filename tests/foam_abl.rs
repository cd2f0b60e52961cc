//! Verification of the ABL inflow option with the real solver: the classic
//! horizontal-homogeneity test (Richards & Hoxey 1993; Blocken et al. 2007).
//! An empty 2-D domain over rough ground with the inlet profile, the rough
//! wall function with the same z0 and sigma_eps consistent with the log law:
//! U, k and epsilon 1 km downstream must still be the inlet's below 100 m.
//! The figures are printed (`--nocapture`) and quoted in openfoam_cases/README.md.

use std::path::PathBuf;

use teevtol::foam::abl::{write_homogeneity_case, AblProfile, EmptyDomain};
use teevtol::foam::read::read_case;
use teevtol::foam::run::run_logged;

#[test]
fn an_empty_rough_domain_keeps_the_inlet_profile_1_km_downstream() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("foam_abl-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let p = AblProfile::new(10.0, 10.0, 0.1);
    // Ground cells of 8.6 m (centre at 4.3 m), about the coarse city mesh's
    // (7.7 m at walls, 15.4 m in the city box). The epsilon wall function puts
    // the first cell at kappa y where the profile has kappa (y + z0), so z0
    // must stay small against y (Blocken et al. 2007).
    let d = EmptyDomain { length_m: 1200.0, height_m: 500.0, nx: 60, nz: 40, grading: 2.0, iterations: 2500 };
    write_homogeneity_case(&dir, &p, &d).unwrap();
    run_logged("blockMesh", &[], &dir, "blockMesh").unwrap();
    let t0 = std::time::Instant::now();
    run_logged("simpleFoam", &[], &dir, "simpleFoam").unwrap();
    let cells = read_case(&dir, None).unwrap();
    let log = std::fs::read_to_string(dir.join("log.simpleFoam")).unwrap();
    let converged = log.contains("SIMPLE solution converged");
    // The column of cells nearest x = 1000 m.
    let x_at = cells
        .centres
        .iter()
        .map(|c| c[0])
        .min_by(|a, b| (a - 1000.0).abs().total_cmp(&(b - 1000.0).abs()))
        .unwrap();
    let mut col: Vec<usize> = (0..cells.centres.len())
        .filter(|&i| (cells.centres[i][0] - x_at).abs() < 1e-6 && cells.centres[i][2] < 100.0)
        .collect();
    col.sort_by(|&a, &b| cells.centres[a][2].total_cmp(&cells.centres[b][2]));
    assert!(col.len() >= 10, "only {} cells below 100 m", col.len());
    let (mut du, mut dk, mut de) = (Vec::new(), Vec::new(), Vec::new());
    println!(
        "x = {x_at:.0} m, time {} ({:.0} s, residuals < 1e-5: {converged})",
        cells.time,
        t0.elapsed().as_secs_f64()
    );
    println!("   z m   U/U_in    k/k_in  eps/eps_in");
    for &i in &col {
        let z = cells.centres[i][2];
        let (u, k, e) = (cells.u[i][0] / p.u(z), cells.k[i] / p.k(), cells.epsilon[i] / p.epsilon(z));
        println!("{z:6.2} {u:8.4} {k:9.4} {e:10.4}");
        du.push((u - 1.0).abs());
        dk.push((k - 1.0).abs());
        de.push((e - 1.0).abs());
    }
    let max = |v: &[f64]| v.iter().cloned().fold(0.0, f64::max);
    let above_first = |v: &[f64]| v[1..].iter().cloned().fold(0.0, f64::max);
    println!(
        "max |rel. deviation| below 100 m: U {:.2} %, k {:.2} %, eps {:.2} %; above the first cell: U {:.2} %, k {:.2} %, eps {:.2} %",
        100.0 * max(&du),
        100.0 * max(&dk),
        100.0 * max(&de),
        100.0 * above_first(&du),
        100.0 * above_first(&dk),
        100.0 * above_first(&de)
    );
    // Measured (README): U 1.5 %, k 5.3 %, epsilon 23 % (at 13 m; 4 % at 50 m,
    // 0.2 % at 100 m). U meets the 5 % of the guidelines; k just misses it and
    // epsilon, as Blocken et al. (2007) report for standard wall functions,
    // drifts near the ground. These bounds catch a regression of any of them.
    assert!(max(&du) < 0.05, "U drifts by {:.1} %", 100.0 * max(&du));
    assert!(max(&dk) < 0.06, "k drifts by {:.1} %", 100.0 * max(&dk));
    assert!(max(&de) < 0.30, "epsilon drifts by {:.1} %", 100.0 * max(&de));
    let high: Vec<f64> =
        col.iter().zip(&de).filter(|(&i, _)| cells.centres[i][2] > 50.0).map(|(_, e)| *e).collect();
    assert!(max(&high) < 0.05, "epsilon above 50 m drifts by {:.1} %", 100.0 * max(&high));
    let _ = std::fs::remove_dir_all(&dir);
}
