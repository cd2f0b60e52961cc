//! Compression of the REAL wind fields: for every filter, the asset size,
//! ratio to the raw float32/uint8 payload, write and read speed (best of 3),
//! and h5py's read time of the same file where stock h5py can read it (the
//! reference reader of the users). Input: the assets under assets/winds
//! (or WIND_ASSETS). Run: `make bench-wind-compress`.

use std::path::PathBuf;
use std::time::Instant;

use teevtol::wind::{read_asset, write_asset, Compression, WriteOptions};

fn main() {
    let dir = std::env::var("WIND_ASSETS")
        .map(PathBuf::from)
        .unwrap_or_else(|_| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/winds"));
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .map(|r| r.flatten().map(|e| e.path()).filter(|p| p.extension().is_some_and(|e| e == "h5")).collect())
        .unwrap_or_default();
    files.sort();
    files.truncate(4);
    if files.is_empty() {
        eprintln!("no assets in {} (run `make winds` first)", dir.display());
        return;
    }
    let fields: Vec<_> = files.iter().map(|p| read_asset(p).unwrap()).collect();
    let raw: usize = fields.iter().map(|f| f.grid.n_cells() * (5 * 4 + 1)).sum();
    let tmp = tempfile::tempdir().unwrap();
    let py = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(".venv/bin/python");
    println!(
        "compression of {} real fields ({}; {:?} voxels each), raw payload {:.2} MB",
        fields.len(),
        files
            .iter()
            .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
            .collect::<Vec<_>>()
            .join(", "),
        fields[0].grid.shape,
        raw as f64 / 1e6
    );
    println!("| filter | total MB | ratio | write MB/s | read MB/s | h5py read MB/s | stock h5py/xarray |");
    println!("|---|---|---|---|---|---|---|");
    for c in [
        Compression::None,
        Compression::ShuffleDeflate(1),
        Compression::ShuffleDeflate(4),
        Compression::ShuffleDeflate(9),
        Compression::BloscLz(5),
        Compression::BloscZstd(3),
        Compression::BloscZstd(5),
        Compression::BloscZstd(9),
    ] {
        let opts = WriteOptions { compression: c, ..Default::default() };
        let paths: Vec<PathBuf> = (0..fields.len()).map(|i| tmp.path().join(format!("{c}-{i}.h5"))).collect();
        let mut tw = f64::INFINITY;
        for _ in 0..3 {
            let t = Instant::now();
            for (f, p) in fields.iter().zip(&paths) {
                write_asset(p, f, &opts).unwrap();
            }
            tw = tw.min(t.elapsed().as_secs_f64());
        }
        let mut tr = f64::INFINITY;
        for _ in 0..3 {
            let t = Instant::now();
            for (f, p) in fields.iter().zip(&paths) {
                let g = read_asset(p).unwrap();
                assert_eq!(g.u, f.u, "lossless");
            }
            tr = tr.min(t.elapsed().as_secs_f64());
        }
        let size: u64 = paths.iter().map(|p| std::fs::metadata(p).unwrap().len()).sum();
        let stock = matches!(c, Compression::None | Compression::ShuffleDeflate(_));
        let h5py = if stock {
            let list = paths.iter().map(|p| format!("'{}'", p.display())).collect::<Vec<_>>().join(",");
            let code = format!(
                "import time,h5py\nbest=1e9\nfor _ in range(3):\n    t=time.perf_counter()\n    for p in [{list}]:\n        f=h5py.File(p,'r'); [f[n][...] for n in ('u','v','w','k','epsilon','solid')]; f.close()\n    best=min(best,time.perf_counter()-t)\nprint(best)"
            );
            std::process::Command::new(&py)
                .args(["-c", &code])
                .output()
                .ok()
                .and_then(|o| String::from_utf8_lossy(&o.stdout).trim().parse::<f64>().ok())
                .map(|s| format!("{:.0}", raw as f64 / 1e6 / s))
                .unwrap_or_else(|| "n/a".into())
        } else {
            "needs hdf5plugin".into()
        };
        println!(
            "| {c} | {:.2} | {:.2} | {:.0} | {:.0} | {h5py} | {} |",
            size as f64 / 1e6,
            raw as f64 / size as f64,
            raw as f64 / 1e6 / tw,
            raw as f64 / 1e6 / tr,
            if stock { "yes" } else { "no (plugin)" }
        );
    }
}
