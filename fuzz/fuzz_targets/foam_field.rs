//! Arbitrary bytes as an OpenFOAM field or mesh list: the reader must return
//! an error (never panic, never allocate without bound beyond the input).
#![no_main]

use libfuzzer_sys::fuzz_target;
use teevtol::foam::foamfile::FoamFile;

fuzz_target!(|data: &[u8]| {
    if let Ok(f) = FoamFile::from_bytes("fuzz".into(), data.to_vec()) {
        if let Ok(mut c) = f.after_keyword("internalField") {
            let _ = c.word();
            let _ = c.number_list(3, false);
        }
        let _ = f.cursor().label_list();
        let _ = f.cursor().face_list_ascii();
    }
});
