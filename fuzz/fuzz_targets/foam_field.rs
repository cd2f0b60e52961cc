//! Arbitrary bytes as an OpenFOAM field file (plain or gzip): the reader
//! returns values that satisfy the schema it claims, or an error; it never
//! panics and never allocates beyond what the bytes or the cell count allow.
#![no_main]

use libfuzzer_sys::fuzz_target;
use teevtol::foam::foamfile::{gunzip_capped, FoamFile};
use teevtol::foam::read::internal_field;

fuzz_target!(|data: &[u8]| {
    let bytes = if data.starts_with(&[0x1f, 0x8b]) {
        match gunzip_capped("fuzz/U.gz".as_ref(), data, 1 << 20) {
            Ok(b) => b,
            Err(_) => return,
        }
    } else {
        data.to_vec()
    };
    let Ok(f) = FoamFile::from_bytes("fuzz/U".into(), bytes) else { return };
    for (n_comp, n_cells) in [(3, Some(4)), (1, Some(4)), (3, None), (1, None)] {
        if let Ok(v) = internal_field(&f, n_comp, n_cells) {
            assert!(v.iter().all(|x| x.is_finite()), "non-finite value accepted");
            assert_eq!(v.len() % n_comp, 0);
            if let Some(n) = n_cells {
                assert_eq!(v.len(), n * n_comp, "wrong cell count accepted");
            }
        }
    }
    if let Ok(v) = f.cursor().label_list() {
        assert!(v.len() <= f.bytes.len().max(1 << 20));
    }
    let _ = f.cursor().face_list_ascii();
});
