//! `--np 2` for real: the tiny case solved with two MPI ranks (hierarchical
//! decomposition, the reader on `processor*/`) gives the serial asset within
//! the solver's tolerance.

use std::path::{Path, PathBuf};
use std::process::Command;

use teevtol::foam::write_boxes_obj;
use teevtol::wind::read_asset;

fn winds(dir: &Path, out: &str, np: &str) {
    let o = Command::new(env!("CARGO_BIN_EXE_teevtol"))
        .args(["winds", "--preset", "tiny", "--conditions", "D000-S04", "--jobs", "1", "--np", np, "--obj"])
        .arg(dir.join("city.obj"))
        .arg("--cases")
        .arg(dir.join(out).join("cases"))
        .arg("--out")
        .arg(dir.join(out).join("assets"))
        .env("WM_PROJECT_DIR", "/usr/share/openfoam")
        .output()
        .unwrap();
    assert!(o.status.success(), "--np {np}: {}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn two_mpi_ranks_give_the_serial_asset() {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join(format!("foam_mpi-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    write_boxes_obj(
        &dir.join("city.obj"),
        &[([0.0, 0.0, 0.0], [40.0, 30.0, 30.0]), ([70.0, 10.0, 0.0], [100.0, 40.0, 50.0])],
    )
    .unwrap();
    let grid = teevtol::Grid { origin: [-20.0, -20.0, 0.0], spacing: [10.0; 3], shape: [14, 8, 7] };
    std::fs::write(dir.join("city.grid.json"), serde_json::json!({ "grid": grid }).to_string()).unwrap();
    winds(&dir, "serial", "1");
    winds(&dir, "mpi", "2");
    assert!(dir.join("mpi/cases/D000-S04/processor1").is_dir(), "the MPI run was not decomposed");
    let a = read_asset(&dir.join("serial/assets/D000-S04.h5")).unwrap();
    let b = read_asset(&dir.join("mpi/assets/D000-S04.h5")).unwrap();
    assert_eq!(a.grid, b.grid);
    assert_eq!(a.solid, b.solid);
    let d: Vec<f64> = (0..a.u.len())
        .map(|i| {
            let (p, q) = (a.wind(i), b.wind(i));
            (((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)) as f64).sqrt()
        })
        .collect();
    let max = d.iter().cloned().fold(0.0, f64::max);
    let rms = (d.iter().map(|x| x * x).sum::<f64>() / d.len() as f64).sqrt();
    println!(
        "serial {} iterations, 2 ranks {} iterations: max |dU| {max:.2e} m/s, rms {rms:.2e} m/s (U_in 4 m/s)",
        a.meta.iterations, b.meta.iterations
    );
    // The gate stops each run when its probes change < 0.5 % over the window:
    // the two runs may stop at different iterations, so the tolerance is the gate's.
    assert!(max < 0.02 * 4.0 && rms < 0.002 * 4.0, "max {max} rms {rms}");
    let _ = std::fs::remove_dir_all(&dir);
}
