//! The OpenFOAM reader on a real 2×2×2 blockMesh case (tests/foam_read_fixtures/cube:
//! ASCII as written by blockMesh/postProcess, binary by foamFormatConvert,
//! decomposed by decomposePar into 2 subdomains) and on damaged copies of it:
//! every defect of issue 11 has a test here that failed before the reader
//! validated its input.

use std::path::{Path, PathBuf};

use teevtol::foam::foamfile::FoamFile;
use teevtol::foam::read::{read_case, read_internal_field, CellData, PolyMesh};
use teevtol::foam::resample::resample;
use teevtol::wind::WindMeta;
use teevtol::Grid;

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/foam_read_fixtures/cube").join(name)
}

/// A writable copy of fixture `name`.
fn copy(name: &str) -> (tempfile::TempDir, PathBuf) {
    let tmp = tempfile::tempdir().unwrap();
    let dst = tmp.path().join(name);
    copy_dir(&fixture(name), &dst);
    (tmp, dst)
}

fn copy_dir(src: &Path, dst: &Path) {
    std::fs::create_dir_all(dst).unwrap();
    for e in std::fs::read_dir(src).unwrap() {
        let e = e.unwrap();
        let to = dst.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &to);
        } else {
            std::fs::copy(e.path(), to).unwrap();
        }
    }
}

fn assert_close(a: &CellData, b: &CellData, tol: f64, what: &str) {
    assert_eq!(a.centres.len(), b.centres.len(), "{what}: cell count");
    for i in 0..a.centres.len() {
        for d in 0..3 {
            assert!((a.centres[i][d] - b.centres[i][d]).abs() <= tol * 20.0, "{what}: centre {i}");
            assert!((a.u[i][d] - b.u[i][d]).abs() <= tol * a.u[i][d].abs().max(1.0), "{what}: U {i}");
        }
        assert!((a.k[i] - b.k[i]).abs() <= tol * a.k[i].abs(), "{what}: k {i}");
        assert!((a.epsilon[i] - b.epsilon[i]).abs() <= tol * a.epsilon[i].abs(), "{what}: epsilon {i}");
    }
}

fn err(r: Result<CellData, teevtol::foam::FoamError>) -> String {
    match r {
        Ok(c) => panic!("expected an error, read {} cells", c.centres.len()),
        Err(e) => e.to_string(),
    }
}

fn edit(path: &Path, from: &str, to: &str) {
    let t = std::fs::read_to_string(path).unwrap();
    assert!(t.contains(from), "{} lacks {from:?}", path.display());
    std::fs::write(path, t.replacen(from, to, 1)).unwrap();
}

#[test]
fn ascii_binary_and_decomposed_versions_agree() {
    let a = read_case(&fixture("ascii"), None).unwrap();
    assert_eq!((a.centres.len(), a.time.as_str(), a.decomposed), (8, "1", false));
    assert_eq!(a.centres[0], [5.0, 5.0, 5.0]);
    assert_eq!(a.u[3], [2.25, -1.5, 0.375]);
    let b = read_case(&fixture("binary"), None).unwrap();
    assert_close(&a, &b, 1e-12, "binary");
    let d = read_case(&fixture("decomposed"), None).unwrap();
    assert!(d.decomposed);
    // cellProcAddressing puts the subdomains' cells back in the whole mesh's order.
    assert_close(&a, &d, 1e-12, "decomposed");
}

/// Rewrites a binary label32/scalar64 file as `label_bits`/`scalar_bits`:
/// each binary list (`N\n(` + raw items) is converted, `vector` says how many
/// components its items have, `labels` whether they are labels.
fn convert(src: &Path, dst: &Path, label_bits: usize, scalar_bits: usize, labels: bool, comp: usize) {
    let b = std::fs::read(src).unwrap();
    let head_end = b.windows(2).position(|w| w == b"}\n").unwrap() + 2;
    let head = String::from_utf8_lossy(&b[..head_end])
        .replace("\"LSB;label=32;scalar=64\"", &format!("\"LSB;label={label_bits};scalar={scalar_bits}\""));
    assert!(head.contains(&format!("label={label_bits}")), "{}", src.display());
    let mut out = head.into_bytes();
    let mut pos = head_end;
    while let Some(off) = find_list(&b[pos..]) {
        let (n, open) = off;
        out.extend_from_slice(&b[pos..pos + open]);
        pos += open;
        let old = if labels { 4 } else { 8 };
        for item in b[pos..pos + n * comp * old].chunks_exact(old) {
            if labels {
                let v = i32::from_le_bytes(item.try_into().unwrap());
                match label_bits {
                    64 => out.extend_from_slice(&i64::from(v).to_le_bytes()),
                    _ => out.extend_from_slice(&v.to_le_bytes()),
                }
            } else {
                let v = f64::from_le_bytes(item.try_into().unwrap());
                match scalar_bits {
                    32 => out.extend_from_slice(&(v as f32).to_le_bytes()),
                    _ => out.extend_from_slice(&v.to_le_bytes()),
                }
            }
        }
        pos += n * comp * old;
    }
    out.extend_from_slice(&b[pos..]);
    std::fs::write(dst, out).unwrap();
}

/// (count, offset just past its `(`) of the next `N\n(` list start.
fn find_list(b: &[u8]) -> Option<(usize, usize)> {
    let mut i = 0;
    while i + 1 < b.len() {
        if b[i] == b'\n' && b[i + 1] == b'(' && i > 0 && b[i - 1].is_ascii_digit() {
            let mut s = i;
            while s > 0 && b[s - 1].is_ascii_digit() {
                s -= 1;
            }
            let n: usize = std::str::from_utf8(&b[s..i]).unwrap().parse().unwrap();
            return Some((n, i + 2));
        }
        i += 1;
    }
    None
}

#[test]
fn label64_and_single_precision_cases_are_read_as_their_arch_says() {
    // Regression: `arch` was cut at its first `;`, so these were read as
    // label=32/scalar=64 and failed with a misleading "found only N bytes".
    let a = read_case(&fixture("ascii"), None).unwrap();
    for (lb, sb) in [(64, 64), (32, 32), (64, 32)] {
        let (_t, case) = copy("binary");
        let mesh = case.join("constant/polyMesh");
        for (f, labels, comp) in
            [("faces", true, 1), ("owner", true, 1), ("neighbour", true, 1), ("points", false, 3)]
        {
            convert(&fixture("binary/constant/polyMesh").join(f), &mesh.join(f), lb, sb, labels, comp);
        }
        for (f, comp) in [("U", 3), ("k", 1), ("epsilon", 1), ("C", 3)] {
            convert(&fixture("binary/1").join(f), &case.join("1").join(f), lb, sb, false, comp);
        }
        let head = std::fs::read(mesh.join("owner")).unwrap();
        assert!(String::from_utf8_lossy(&head).contains(&format!("label={lb};scalar={sb}")));
        let r = read_case(&case, None).unwrap_or_else(|e| panic!("label={lb} scalar={sb}: {e}"));
        assert_close(&a, &r, if sb == 32 { 1e-6 } else { 1e-12 }, &format!("label={lb} scalar={sb}"));
    }
}

#[test]
fn a_lying_arch_header_is_refused_naming_the_arch() {
    let (_t, case) = copy("binary");
    let p = case.join("1/U");
    // The data are 64-bit scalars; the header claims 32.
    let b = std::fs::read(&p).unwrap();
    let text = String::from_utf8_lossy(&b).replace("scalar=64", "scalar=32");
    let mut fixed = b.clone();
    let at = String::from_utf8_lossy(&b).find("scalar=64").unwrap();
    fixed[at..at + 9].copy_from_slice(&text.as_bytes()[at..at + 9]);
    std::fs::write(&p, fixed).unwrap();
    let e = err(read_case(&case, None));
    assert!(e.contains("1/U") && e.contains("scalar=32"), "{e}");
}

#[test]
fn a_missing_processor_directory_is_refused() {
    // Regression: processor1 gone, the case read as half the city.
    let (_t, case) = copy("decomposed");
    std::fs::remove_dir_all(case.join("processor1")).unwrap();
    let e = err(read_case(&case, None));
    assert!(e.contains("processor1") && e.contains("missing") && e.contains("numberOfSubdomains 2"), "{e}");
    // Without decomposeParDict the gap in the numbering tells.
    let (_t, case) = copy("decomposed");
    std::fs::remove_file(case.join("system/decomposeParDict")).unwrap();
    std::fs::rename(case.join("processor1"), case.join("processor2")).unwrap();
    let e = err(read_case(&case, None));
    assert!(e.contains("processor1") && e.contains("missing"), "{e}");
    // Without decomposeParDict and with the last one gone, the root mesh's cell count tells.
    let (_t, case) = copy("decomposed");
    std::fs::remove_file(case.join("system/decomposeParDict")).unwrap();
    std::fs::remove_dir_all(case.join("processor1")).unwrap();
    let e = err(read_case(&case, None));
    assert!(e.contains("4 cells") && e.contains("nCells:8"), "{e}");
    // A stale extra subdomain.
    let (_t, case) = copy("decomposed");
    copy_dir(&case.join("processor1"), &case.join("processor2"));
    let e = err(read_case(&case, None));
    assert!(e.contains("processor2") && e.contains("numberOfSubdomains 2"), "{e}");
    // A subdomain without the time the others have.
    let (_t, case) = copy("decomposed");
    std::fs::remove_file(case.join("processor1/1/U")).unwrap();
    let e = err(read_case(&case, None));
    assert!(e.contains("processor1") && e.contains("time 1"), "{e}");
}

#[test]
fn inconsistent_cell_addressing_is_refused() {
    let (_t, case) = copy("decomposed");
    // processor1 claims global cell 0, which processor0 has.
    edit(&case.join("processor1/constant/polyMesh/cellProcAddressing"), "4(1 3 5 7)", "4(0 3 5 7)");
    let e = err(read_case(&case, None));
    assert!(e.contains("cellProcAddressing") && e.contains("global cell 0"), "{e}");
    let (_t, case) = copy("decomposed");
    edit(&case.join("processor1/constant/polyMesh/cellProcAddressing"), "4(1 3 5 7)", "3(1 3 5)");
    let e = err(read_case(&case, None));
    assert!(e.contains("cellProcAddressing") && e.contains("4 items"), "{e}");
    let (_t, case) = copy("decomposed");
    std::fs::remove_file(case.join("processor0/constant/polyMesh/cellProcAddressing")).unwrap();
    let e = err(read_case(&case, None));
    assert!(e.contains("cellProcAddressing") && e.contains("missing"), "{e}");
    // Hand-made subdomains without any addressing read in processor order.
    let (_t, case) = copy("decomposed");
    for p in ["processor0", "processor1"] {
        std::fs::remove_file(case.join(p).join("constant/polyMesh/cellProcAddressing")).unwrap();
    }
    let d = read_case(&case, None).unwrap();
    assert_eq!(d.centres.len(), 8);
    assert_eq!(d.centres[0], [5.0, 5.0, 5.0]);
    assert_eq!(d.centres[1], [5.0, 15.0, 5.0], "processor0's second cell, global cell 2");
}

#[test]
fn huge_owner_labels_are_refused_before_allocating() {
    // Regression: the cell count was max(owner)+1: a label of 2e9 allocated
    // tens of GB for cell centres.
    let (_t, case) = copy("ascii");
    let owner = case.join("constant/polyMesh/owner");
    let t = std::fs::read_to_string(&owner).unwrap();
    let body_at = t.find("36\n(\n").unwrap() + 5;
    let mut t2 = t.clone();
    t2.replace_range(body_at..body_at + 1, "2000000000");
    std::fs::write(&owner, t2).unwrap();
    let e = PolyMesh::read(&case.join("constant/polyMesh")).unwrap_err().to_string();
    assert!(e.contains("owner") && e.contains("2000000000") && e.contains("below the face count"), "{e}");
}

#[test]
fn huge_compact_lists_are_refused_before_allocating() {
    // Regression: `N{v}` expanded whatever N said (2e9 points = 48 GB).
    let (_t, case) = copy("ascii");
    let points = case.join("constant/polyMesh/points");
    let t = std::fs::read_to_string(&points).unwrap();
    let at = t.find("27\n(").unwrap();
    std::fs::write(&points, format!("{}2000000000{{(1 2 3)}}\n", &t[..at])).unwrap();
    let e = PolyMesh::read(&case.join("constant/polyMesh")).unwrap_err().to_string();
    assert!(e.contains("points") && e.contains("2000000000"), "{e}");
    let (_t, case) = copy("ascii");
    let u = case.join("1/U");
    let t = std::fs::read_to_string(&u).unwrap();
    let at = t.find("internalField").unwrap();
    let end = t.find("boundaryField").unwrap();
    std::fs::write(
        &u,
        format!("{}internalField nonuniform List<vector> 1500000000{{(1 2 3)}};\n{}", &t[..at], &t[end..]),
    )
    .unwrap();
    let e = err(read_case(&case, None));
    assert!(e.contains("1/U") && e.contains("8 items") && e.contains("1500000000"), "{e}");
}

#[test]
fn non_finite_points_and_values_are_refused_naming_file_and_line() {
    // Regression: NaN/inf points became NaN cell centres and NaN voxels.
    let (_t, case) = copy("ascii");
    let points = case.join("constant/polyMesh/points");
    edit(&points, "(20 20 20)", "(20 nan 20)");
    let line = std::fs::read_to_string(&points).unwrap().lines().position(|l| l.contains("nan")).unwrap() + 1;
    let e = err(read_case(&case, None));
    assert!(e.contains(&format!("points:{line}:")) && e.contains("finite"), "{e}");
    let (_t, case) = copy("ascii");
    let u = case.join("1/U");
    edit(&u, "(2.25 -1.5 0.375)", "(2.25 inf 0.375)");
    let line = std::fs::read_to_string(&u).unwrap().lines().position(|l| l.contains("inf")).unwrap() + 1;
    let e = err(read_case(&case, None));
    assert!(e.contains(&format!("1/U:{line}:")) && e.contains("finite"), "{e}");
    assert!(read_internal_field(&u, 3, Some(8)).is_err());
}

#[test]
fn gzip_is_inflated_under_a_size_cap() {
    use std::io::Write;
    let (_t, case) = copy("ascii");
    let u = case.join("1/U");
    let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::best());
    enc.write_all(&std::fs::read(&u).unwrap()).unwrap();
    std::fs::write(case.join("1/U.gz"), enc.finish().unwrap()).unwrap();
    std::fs::remove_file(&u).unwrap();
    let a = read_case(&fixture("ascii"), None).unwrap();
    assert_close(&a, &read_case(&case, None).unwrap(), 0.0, "gzip");
    // A gzip bomb: 64 MiB of spaces in a few kB, inflated no further than the cap.
    let bomb = case.join("1/k.gz");
    std::fs::remove_file(case.join("1/k")).unwrap();
    let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::best());
    enc.write_all(b"FoamFile { format ascii; class volScalarField; }\n").unwrap();
    let spaces = vec![b' '; 1 << 20];
    for _ in 0..64 {
        enc.write_all(&spaces).unwrap();
    }
    std::fs::write(&bomb, enc.finish().unwrap()).unwrap();
    let e = FoamFile::open_capped(&case.join("1/k"), 1 << 20).err().unwrap().to_string();
    assert!(e.contains("k.gz") && e.contains("at most 1048576 bytes"), "{e}");
}

#[test]
fn far_away_cell_centres_do_not_break_the_resampler() {
    // Regression: a 1e30 coordinate overflowed the bucket count of the point
    // index and panicked with an index out of bounds.
    let mut cells = read_case(&fixture("ascii"), None).unwrap();
    cells.centres[7] = [1e30, 5.0, 5.0];
    let grid = Grid { origin: [0.0; 3], spacing: [10.0; 3], shape: [2, 2, 2] };
    let f = resample(&cells, &grid, None, WindMeta::default());
    assert_eq!(f.u.len(), 8);
    assert!(f.u.iter().chain(&f.k).all(|v| v.is_finite()));
    cells.centres[6] = [-1e300, 1e300, 5.0];
    let f = resample(&cells, &grid, None, WindMeta::default());
    assert!(f.u.iter().all(|v| v.is_finite()));
}
