//! The checking reader on the 20 shipped assets (written before the CF
//! names, the named grid attributes and the grid mapping existed) and on an
//! asset written now: both read, with the same grid, and only the new one
//! carries the city frame.

use std::path::PathBuf;

use teevtol::city::CityGridFile;
use teevtol::wind::{read_asset, read_header, write_asset, WriteOptions};

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn shipped_and_newly_written_assets_both_read() {
    let city = CityGridFile::load(root().join("assets/city/helsinki.grid.json")).unwrap();
    let mut shipped: Vec<PathBuf> = std::fs::read_dir(root().join("assets/winds"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "h5"))
        .collect();
    shipped.sort();
    assert!(shipped.len() >= 20, "{shipped:?}");
    let dir = tempfile::tempdir().unwrap();
    for (i, p) in shipped.iter().take(20).enumerate() {
        let f = read_asset(p).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(f.grid, city.grid, "{}", p.display());
        let h = read_header(p).unwrap();
        assert!(h.meta.converged && h.meta.require_converged(p, false).is_ok());
        assert_eq!(h.frame, None, "the shipped assets predate the grid mapping");
        if i < 2 {
            // Rewritten today (from the shipped data), it gains the frame and reads the same.
            let q = dir.path().join(p.file_name().unwrap());
            let opts = WriteOptions { frame: city.frame, ..Default::default() };
            write_asset(&q, &f, &opts).unwrap();
            assert_eq!(read_asset(&q).unwrap(), f);
            assert_eq!(read_header(&q).unwrap().frame, city.frame);
        }
    }
}
