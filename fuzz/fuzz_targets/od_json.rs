//! Arbitrary bytes as an OD set JSON: the loader returns a set whose pairs
//! lie inside its grid, or an error naming the file.
#![no_main]

use libfuzzer_sys::fuzz_target;
use teevtol::city::OdSet;

fuzz_target!(|data: &[u8]| {
    let path = std::env::temp_dir().join(format!("teevtol-fuzz-{}.json", std::process::id()));
    if std::fs::write(&path, data).is_err() {
        return;
    }
    match OdSet::load(&path) {
        Ok(set) => {
            for p in &set.eval {
                for c in [p.origin, p.dest] {
                    assert!(set.grid.contains(c.map(|v| v as i64)));
                }
            }
        }
        Err(e) => assert!(e.to_string().contains(&path.display().to_string()), "{e}"),
    }
});
