//! Parse throughput of the OpenFOAM field reader on a ~1M-cell
//! volVectorField, ASCII and binary, next to Python's fluidfoam on the same
//! files in the same run; plus resampling throughput (cells/s) onto the
//! Helsinki-sized voxel grid. Run: `make bench-foam-parse`.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use teevtol::foam::read::{read_internal_field, CellData};
use teevtol::foam::resample::resample;
use teevtol::wind::WindMeta;
use teevtol::Grid;

const N: usize = 1_000_000;

mod common;
use common::cpu_s;

fn header(binary: bool) -> String {
    format!(
        "FoamFile\n{{\n    version     2.0;\n    format      {};\n    class       volVectorField;\n{}    \
         location    \"1\";\n    object      U;\n}}\n\ndimensions      [0 1 -1 0 0 0 0];\n\n",
        if binary { "binary" } else { "ascii" },
        if binary { "    arch        \"LSB;label=32;scalar=64\";\n" } else { "" }
    )
}

fn value(i: usize) -> [f64; 3] {
    // Deterministic, full-precision values (no RNG needed).
    let f = i as f64;
    [
        (f * 0.618_033_988_7).fract() * 20.0 - 10.0,
        (f * 0.414_213_562_3).fract() * 8.0 - 4.0,
        (f * 0.732_050_807_5).fract() - 0.5,
    ]
}

fn write_case(dir: &Path, binary: bool) -> PathBuf {
    let t = dir.join("1");
    std::fs::create_dir_all(&t).unwrap();
    let p = t.join("U");
    let mut f = std::io::BufWriter::new(std::fs::File::create(&p).unwrap());
    f.write_all(header(binary).as_bytes()).unwrap();
    write!(f, "internalField   nonuniform List<vector> \n{N}\n(").unwrap();
    if binary {
        for i in 0..N {
            for c in value(i) {
                f.write_all(&c.to_le_bytes()).unwrap();
            }
        }
        f.write_all(b")\n;\n\n").unwrap();
    } else {
        f.write_all(b"\n").unwrap();
        for i in 0..N {
            let v = value(i);
            writeln!(f, "({:.8e} {:.8e} {:.8e})", v[0], v[1], v[2]).unwrap();
        }
        f.write_all(b")\n;\n\n").unwrap();
    }
    f.write_all(b"boundaryField\n{\n}\n").unwrap();
    // fluidfoam looks for constant/ and system/ to recognise a case.
    std::fs::create_dir_all(dir.join("constant")).unwrap();
    std::fs::create_dir_all(dir.join("system")).unwrap();
    p
}

/// (best wall s, median CPU s, output) of `n` runs.
fn best_of<F: FnMut() -> usize>(n: usize, mut f: F) -> (f64, f64, usize) {
    let mut best = f64::INFINITY;
    let mut cpu = Vec::new();
    let mut out = 0;
    for _ in 0..n {
        let (t, c) = (Instant::now(), cpu_s());
        out = f();
        best = best.min(t.elapsed().as_secs_f64());
        cpu.push(cpu_s() - c);
    }
    cpu.sort_by(f64::total_cmp);
    (best, cpu[n / 2], out)
}

/// The 1-minute load average, printed beside the timings.
fn load() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map_or("?".into(), |s| s.split_whitespace().next().unwrap_or("?").into())
}

fn met(ok: bool) -> &'static str {
    if ok {
        "met"
    } else {
        "NOT met"
    }
}

fn fluidfoam_seconds(case: &Path) -> Option<f64> {
    let py = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(".venv/bin/python");
    let code = format!(
        "import time, fluidfoam\nbest=1e9\nfor _ in range(2):\n    t=time.perf_counter(); v=fluidfoam.readvector('{}', '1', 'U', verbose=False); best=min(best,time.perf_counter()-t)\nassert v.shape==(3,{N}), v.shape\nprint(best)",
        case.display()
    );
    let out = std::process::Command::new(py).args(["-c", &code]).output().ok()?;
    if !out.status.success() {
        eprintln!("fluidfoam failed: {}", String::from_utf8_lossy(&out.stderr));
        return None;
    }
    String::from_utf8_lossy(&out.stdout).trim().lines().last()?.parse().ok()
}

fn main() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("build/bench/foam_parse");
    println!(
        "OpenFOAM volVectorField parse, {N} cells (best of 3; fluidfoam best of 2), machine: {}, load {}",
        std::env::consts::ARCH,
        load()
    );
    println!(
        "(teevtol on {} rayon threads; `read s` = reading the file's bytes alone, the memory-speed floor)",
        rayon::current_num_threads()
    );
    println!("| format | size MB | read s | teevtol s | teevtol CPU s (median) | teevtol MB/s | teevtol Mcells/s | fluidfoam s | fluidfoam MB/s | speed-up |");
    println!("|---|---|---|---|---|---|---|---|---|---|");
    let mut goals = Vec::new();
    for binary in [false, true] {
        let dir = root.join(if binary { "binary" } else { "ascii" });
        let p = write_case(&dir, binary);
        let mb = std::fs::metadata(&p).unwrap().len() as f64 / 1e6;
        let (t_read, _, _) = best_of(3, || std::fs::read(&p).unwrap().len());
        let (t, cpu, n) = best_of(3, || read_internal_field(&p, 3, Some(N)).unwrap().len() / 3);
        assert_eq!(n, N);
        let ff = fluidfoam_seconds(&dir);
        if binary {
            goals.push(format!("binary >= 2000 MB/s: {:.0} MB/s -> {}", mb / t, met(mb / t >= 2000.0)));
        } else {
            let x = ff.map_or(0.0, |s| s / t);
            goals.push(format!(
                "ascii <= 0.100 s and >= 20x fluidfoam: {t:.3} s, {x:.1}x -> {}",
                met(t <= 0.1 && x >= 20.0)
            ));
        }
        println!(
            "| {} | {mb:.1} | {t_read:.3} | {t:.3} | {cpu:.3} | {:.0} | {:.2} | {} | {} | {} |",
            if binary { "binary" } else { "ascii" },
            mb / t,
            N as f64 / t / 1e6,
            ff.map(|s| format!("{s:.3}")).unwrap_or("n/a".into()),
            ff.map(|s| format!("{:.0}", mb / s)).unwrap_or("n/a".into()),
            ff.map(|s| format!("{:.1}x", s / t)).unwrap_or("n/a".into()),
        );
    }
    for g in goals {
        println!("goal (issue 15) {g} (load {})", load());
    }
    // Resampling: 1M scattered cell centres in a 1.5 x 2.1 x 0.28 km box onto
    // the Helsinki asset grid (106 x 170 x 10 voxels of 10 m).
    let mut cells = CellData::default();
    for i in 0..N {
        let v = value(i);
        cells.centres.push([
            (v[0] + 10.0) * 75.0 - 750.0,
            (v[1] + 4.0) * 265.0 - 1060.0,
            (v[2] + 0.5) * 280.0,
        ]);
        cells.u.push(v);
        cells.k.push(0.1);
        cells.epsilon.push(0.01);
    }
    let grid = Grid { origin: [-530.0, -850.0, 0.0], spacing: [10.0; 3], shape: [106, 170, 10] };
    let (t, _, n) = best_of(3, || resample(&cells, &grid, None, WindMeta::default()).u.len());
    println!(
        "\nresample (IDW of 8 nearest, bucket search, rayon on {} threads, index build included): {N} CFD cells -> {n} voxels in {t:.3} s = {:.2} M voxels/s, {:.2} M CFD cells/s",
        rayon::current_num_threads(),
        n as f64 / t / 1e6,
        N as f64 / t / 1e6
    );
}
