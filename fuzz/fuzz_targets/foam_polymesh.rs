//! Arbitrary bytes as the four polyMesh files (points, faces, owner,
//! neighbour), split at `\n@@\n`: a mesh that reads is consistent (every
//! label in range, every cell closed), and its centres and volumes compute
//! without panicking.
#![no_main]

use libfuzzer_sys::fuzz_target;
use teevtol::foam::foamfile::FoamFile;
use teevtol::foam::read::PolyMesh;

fuzz_target!(|data: &[u8]| {
    let mut parts = Vec::with_capacity(4);
    let mut rest = data;
    for _ in 0..3 {
        let Some(at) = rest.windows(4).position(|w| w == b"\n@@\n") else { return };
        parts.push(&rest[..at]);
        rest = &rest[at + 4..];
    }
    parts.push(rest);
    let names = ["points", "faces", "owner", "neighbour"];
    let mut files = Vec::with_capacity(4);
    for (p, name) in parts.iter().zip(names) {
        match FoamFile::from_bytes(format!("fuzz/polyMesh/{name}").into(), p.to_vec()) {
            Ok(f) => files.push(f),
            Err(_) => return,
        }
    }
    let Ok(m) = PolyMesh::from_files(&files[0], &files[1], &files[2], &files[3]) else { return };
    assert!(m.face_labels.iter().all(|&l| l < m.points.len()));
    assert_eq!(m.owner.len() + 1, m.face_offsets.len());
    assert!(m.owner.iter().chain(&m.neighbour).all(|&c| c < m.n_cells));
    assert!(m.n_cells <= m.owner.len());
    assert!(m.points.iter().flatten().all(|x| x.is_finite()));
    let (c, v) = m.cell_centres_and_volumes();
    assert_eq!((c.len(), v.len()), (m.n_cells, m.n_cells));
});
