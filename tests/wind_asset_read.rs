//! The checking reader on an asset as first shipped (written before the CF
//! names, the named grid attributes and the grid mapping existed: the same
//! bytes as `assets/winds/D000-S08.h5` before `make winds-metadata`), on the
//! shipped assets now and on an asset written now: all read, with the same
//! grid and data; the first-shipped form carries no frame.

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
        assert_eq!(
            h.frame,
            city.frame,
            "{}: make winds-metadata gave every shipped asset the frame",
            p.display()
        );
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

#[test]
fn an_asset_as_first_shipped_still_reads_and_equals_the_refreshed_one() {
    let old = root().join("tests/wind_fixtures/D000-S08-as-first-shipped.h5");
    let h = read_header(&old).unwrap();
    assert_eq!(h.frame, None, "the first-shipped form has no grid mapping");
    assert!(!h.strings.contains_key("blockage_ratio"));
    let (a, b) = (read_asset(&old).unwrap(), read_asset(&root().join("assets/winds/D000-S08.h5")).unwrap());
    assert_eq!(a, b, "the metadata refresh kept the arrays and the solver record");
}
