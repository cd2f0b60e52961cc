//! Verification of the ABL inflow option with the real solver: the classic
//! horizontal-homogeneity test (Richards & Hoxey 1993; Blocken et al. 2007).
//! An empty 2-D domain over rough ground with the inlet profile, the rough
//! wall function with the same z0 and sigma_eps consistent with the log law:
//! U, k and epsilon 1 km downstream must still be the inlet's below 100 m.
//! The figures are printed (`--nocapture`) and quoted in openfoam_cases/README.md.

use std::path::{Path, PathBuf};

use teevtol::foam::abl::{write_homogeneity_case, AblProfile, EmptyDomain};
use teevtol::foam::read::read_case;
use teevtol::foam::run::run_logged;

/// One cell of the column nearest x = 1000 m: height and U, k, epsilon over
/// the inlet profile's values at that height.
#[derive(Clone, Copy)]
struct Ratio {
    z: f64,
    u: f64,
    k: f64,
    e: f64,
}

/// Writes the case, lets `tweak` edit it, solves it and returns the column
/// below 100 m at x ~ 1000 m and whether the residuals fell below 1e-5.
fn solve(name: &str, p: &AblProfile, d: &EmptyDomain, tweak: impl Fn(&Path)) -> (f64, Vec<Ratio>, bool) {
    let dir =
        PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("foam_abl-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    write_homogeneity_case(&dir, p, d).unwrap();
    tweak(&dir);
    run_logged("blockMesh", &[], &dir, "blockMesh").unwrap();
    run_logged("simpleFoam", &[], &dir, "simpleFoam").unwrap();
    let cells = read_case(&dir, None).unwrap();
    let log = std::fs::read_to_string(dir.join("log.simpleFoam")).unwrap();
    let converged = log.contains("SIMPLE solution converged");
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
    let ratios = col
        .iter()
        .map(|&i| {
            let z = cells.centres[i][2];
            Ratio { z, u: cells.u[i][0] / p.u(z), k: cells.k[i] / p.k(), e: cells.epsilon[i] / p.epsilon(z) }
        })
        .collect();
    let _ = std::fs::remove_dir_all(&dir);
    (x_at, ratios, converged)
}

fn max_dev(r: &[Ratio], f: impl Fn(&Ratio) -> f64) -> f64 {
    r.iter().map(|x| (f(x) - 1.0).abs()).fold(0.0, f64::max)
}

/// Ground cells of 8.6 m (centre at 4.3 m), about the coarse city mesh's
/// (7.7 m at walls, 15.4 m in the city box).
const CITY_LIKE: EmptyDomain =
    EmptyDomain { length_m: 1200.0, height_m: 500.0, nx: 60, nz: 40, grading: 2.0, iterations: 2500 };

#[test]
fn an_empty_rough_domain_keeps_the_inlet_profile_1_km_downstream() {
    let p = AblProfile::new(10.0, 10.0, 0.1);
    let t0 = std::time::Instant::now();
    let (x_at, col, converged) = solve("test", &p, &CITY_LIKE, |_| {});
    assert!(col.len() >= 10, "only {} cells below 100 m", col.len());
    println!("x = {x_at:.0} m ({:.0} s, residuals < 1e-5: {converged})", t0.elapsed().as_secs_f64());
    println!("   z m   U/U_in    k/k_in  eps/eps_in");
    for r in &col {
        println!("{:6.2} {:8.4} {:9.4} {:10.4}", r.z, r.u, r.k, r.e);
    }
    let (du, dk, de) = (max_dev(&col, |r| r.u), max_dev(&col, |r| r.k), max_dev(&col, |r| r.e));
    println!(
        "max |rel. deviation| below 100 m: U {:.2} %, k {:.2} %, eps {:.2} %",
        100.0 * du,
        100.0 * dk,
        100.0 * de
    );
    // Measured (README): U 1.5 %, k 5.3 %, epsilon 23 % (at 13 m; 4 % at 50 m,
    // 0.2 % at 100 m). U meets the 5 % of the guidelines; k just misses it and
    // epsilon, as Blocken et al. (2007) report for standard wall functions,
    // drifts near the ground (the scan below shows it is the second to fourth
    // cell on every mesh). These bounds catch a regression of any of them.
    assert!(du < 0.05, "U drifts by {:.1} %", 100.0 * du);
    assert!(dk < 0.06, "k drifts by {:.1} %", 100.0 * dk);
    assert!(de < 0.30, "epsilon drifts by {:.1} %", 100.0 * de);
    let high: Vec<Ratio> = col.into_iter().filter(|r| r.z > 50.0).collect();
    assert!(
        max_dev(&high, |r| r.e) < 0.05,
        "epsilon above 50 m drifts by {:.1} %",
        100.0 * max_dev(&high, |r| r.e)
    );
}

fn replace_in(path: &Path, from: &str, to: &str) {
    let text = std::fs::read_to_string(path).unwrap();
    assert!(text.contains(from), "{}: expected {from:?}", path.display());
    std::fs::write(path, text.replace(from, to)).unwrap();
}

/// What moves the near-ground epsilon excess (openfoam_cases/README.md):
/// vertical resolution, the gradient scheme of U (the production term), the
/// diffusivity's interpolation, the roughness. Not in `make test` (about
/// 2 min); run with `cargo test --release --test foam_abl -- --ignored --nocapture`.
#[test]
#[ignore]
fn homogeneity_scan_over_mesh_schemes_and_roughness() {
    let schemes = |from: &'static str, to: &'static str| {
        move |d: &Path| replace_in(&d.join("system/fvSchemes"), from, to)
    };
    let limited = "cellLimited Gauss linear 1;";
    let mesh = |nz, grading| EmptyDomain { nz, grading, ..CITY_LIKE };
    type Tweak = Box<dyn Fn(&Path)>;
    let runs: Vec<(&str, f64, EmptyDomain, Tweak)> = vec![
        ("as tested (40 cells, grading 2)", 0.1, CITY_LIKE, Box::new(|_: &Path| {})),
        ("80 cells, grading 2", 0.1, mesh(80, 2.0), Box::new(|_: &Path| {})),
        ("80 cells, grading 4", 0.1, mesh(80, 4.0), Box::new(|_: &Path| {})),
        ("120 cells, grading 6", 0.1, mesh(120, 6.0), Box::new(|_: &Path| {})),
        ("grad(U) Gauss linear", 0.1, CITY_LIKE, Box::new(schemes(limited, "Gauss linear;"))),
        ("grad(U) leastSquares", 0.1, CITY_LIKE, Box::new(schemes(limited, "leastSquares;"))),
        ("grad(U) fourth", 0.1, CITY_LIKE, Box::new(schemes(limited, "fourth;"))),
        ("first-order upwind", 0.1, CITY_LIKE, Box::new(schemes("bounded Gauss linearUpwind grad(U);", "bounded Gauss upwind;"))),
        (
            "harmonic diffusivity of epsilon",
            0.1,
            CITY_LIKE,
            Box::new(schemes(
                "default         Gauss linear corrected;",
                "default         Gauss linear corrected;\n    laplacian(DepsilonEff,epsilon) Gauss harmonic corrected;",
            )),
        ),
        ("z0 = 0.5 m", 0.5, CITY_LIKE, Box::new(|_: &Path| {})),
        ("z0 = 1 m", 1.0, CITY_LIKE, Box::new(|_: &Path| {})),
    ];
    println!("| variant | first cell m | max dev U | k | eps | eps at cells 1-4 | eps above 50 m |");
    println!("|---|---|---|---|---|---|---|");
    for (i, (name, z0, d, tweak)) in runs.into_iter().enumerate() {
        let p = AblProfile::new(10.0, 10.0, z0);
        let (_, col, _) = solve(&format!("scan{i}"), &p, &d, tweak);
        let first4: Vec<String> = col.iter().take(4).map(|r| format!("{:.3}", r.e)).collect();
        let high: Vec<Ratio> = col.iter().filter(|r| r.z > 50.0).copied().collect();
        println!(
            "| {name} | {:.2} | {:.1} % | {:.1} % | {:.1} % | {} | {:.1} % |",
            d.first_cell_m(),
            100.0 * max_dev(&col, |r| r.u),
            100.0 * max_dev(&col, |r| r.k),
            100.0 * max_dev(&col, |r| r.e),
            first4.join(" "),
            100.0 * max_dev(&high, |r| r.e)
        );
        assert!(col.len() >= 4, "{name}: only {} cells below 100 m", col.len());
    }
}
