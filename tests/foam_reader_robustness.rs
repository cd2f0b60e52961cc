//! The reader on damaged input: every truncation and a sweep of byte
//! corruptions of real-format ASCII and binary fields must give an error or
//! a value, never a panic (the deterministic companion of fuzz/).

use std::path::PathBuf;

use teevtol::foam::foamfile::FoamFile;

fn parse(bytes: &[u8]) {
    if let Ok(f) = FoamFile::from_bytes(PathBuf::from("damaged/U"), bytes.to_vec()) {
        if let Ok(mut c) = f.after_keyword("internalField") {
            if c.word().is_ok() {
                let _ = c.number_list(3, false);
            }
        }
        let _ = f.cursor().label_list();
        let _ = f.cursor().face_list_ascii();
    }
}

fn binary_field() -> Vec<u8> {
    let mut b = b"FoamFile\n{\n    version 2.0;\n    format binary;\n    class volVectorField;\n    arch \"LSB;label=32;scalar=64\";\n    object U;\n}\ndimensions [0 1 -1 0 0 0 0];\ninternalField nonuniform List<vector> 4\n(".to_vec();
    for i in 0..12 {
        b.extend_from_slice(&(i as f64 * 0.5).to_le_bytes());
    }
    b.extend_from_slice(b")\n;\nboundaryField { }\n");
    b
}

fn ascii_field() -> Vec<u8> {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/golden/foam/D090-S08.U");
    let mut t = std::fs::read_to_string(p).unwrap();
    t = t.replace(
        "internalField   uniform (0 8 0);",
        "internalField   nonuniform List<vector>\n3\n(\n(1 2 3)\n(4 5 6)\n(7 8 9)\n)\n;",
    );
    t.into_bytes()
}

#[test]
fn every_truncation_and_byte_corruption_is_an_error_not_a_panic() {
    for base in [ascii_field(), binary_field()] {
        let f = FoamFile::from_bytes("ok/U".into(), base.clone()).unwrap();
        let mut c = f.after_keyword("internalField").unwrap();
        assert_eq!(c.word().unwrap(), "nonuniform");
        assert!(c.word().unwrap().starts_with("List<vector>"));
        for cut in 0..base.len() {
            parse(&base[..cut]);
        }
        for pos in 0..base.len() {
            for byte in [b'(', b')', b'{', b'}', b';', b'"', b'9', b'-', 0u8, 0xff] {
                let mut m = base.clone();
                m[pos] = byte;
                parse(&m);
            }
        }
    }
}

#[test]
fn truncated_binary_list_names_bytes_expected_and_found() {
    let b = binary_field();
    let cut = b.len() - 40;
    let f = FoamFile::from_bytes("cut/U".into(), b[..cut].to_vec()).unwrap();
    let mut c = f.after_keyword("internalField").unwrap();
    c.word().unwrap();
    c.word().unwrap();
    let e = c.number_list(3, false).unwrap_err().to_string();
    assert!(
        e.starts_with("cut/U:11:") && e.contains("4 binary items of 3×8 bytes") && e.contains("only"),
        "{e}"
    );
}
