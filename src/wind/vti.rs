//! VTK ImageData (`.vti`, XML, raw appended binary) export for ParaView:
//! cell data `U` (vector), `k`, `epsilon` and `solid` on the voxel grid.

use std::path::Path;

use super::error::WindError;
use super::WindField;

/// Writes `field` as a `.vti` file atomically.
///
/// # Errors
/// [`WindError::Io`] naming the file.
pub fn write_vti(path: &Path, field: &WindField) -> Result<(), WindError> {
    let g = &field.grid;
    let n = g.n_cells();
    let [nx, ny, nz] = g.shape;
    let mut blobs: Vec<(String, Vec<u8>)> = Vec::new();
    let mut u = Vec::with_capacity(n * 12);
    for i in 0..n {
        for c in [field.u[i], field.v[i], field.w[i]] {
            u.extend_from_slice(&c.to_le_bytes());
        }
    }
    blobs.push((
        "<DataArray type=\"Float32\" Name=\"U\" NumberOfComponents=\"3\" format=\"appended\"".into(),
        u,
    ));
    for (name, d) in [("k", &field.k), ("epsilon", &field.epsilon)] {
        let b: Vec<u8> = d.iter().flat_map(|x| x.to_le_bytes()).collect();
        blobs.push((format!("<DataArray type=\"Float32\" Name=\"{name}\" format=\"appended\""), b));
    }
    blobs.push(("<DataArray type=\"UInt8\" Name=\"solid\" format=\"appended\"".into(), field.solid.clone()));
    let mut xml = format!(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n\
  <ImageData WholeExtent=\"0 {nx} 0 {ny} 0 {nz}\" Origin=\"{} {} {}\" Spacing=\"{} {} {}\">\n\
    <Piece Extent=\"0 {nx} 0 {ny} 0 {nz}\">\n      <CellData Vectors=\"U\" Scalars=\"k\">\n",
        g.origin[0], g.origin[1], g.origin[2], g.spacing[0], g.spacing[1], g.spacing[2]
    );
    let mut offset = 0usize;
    for (head, b) in &blobs {
        xml += &format!("        {head} offset=\"{offset}\"/>\n");
        offset += 8 + b.len();
    }
    xml += "      </CellData>\n    </Piece>\n  </ImageData>\n  <AppendedData encoding=\"raw\">\n   _";
    let mut bytes = xml.into_bytes();
    for (_, b) in &blobs {
        bytes.extend_from_slice(&(b.len() as u64).to_le_bytes());
        bytes.extend_from_slice(b);
    }
    bytes.extend_from_slice(b"\n  </AppendedData>\n</VTKFile>\n");
    crate::util::write_atomic(path, &bytes).map_err(|cause| WindError::Io { path: path.to_path_buf(), cause })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Grid;

    #[test]
    fn vti_header_and_payload_sizes_are_consistent() {
        let g = Grid { origin: [1.0, 2.0, 0.0], spacing: [10.0; 3], shape: [3, 2, 2] };
        let f = WindField::uniform(g, vec![0; 12], [1.0, 2.0, 3.0]);
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a.vti");
        write_vti(&p, &f).unwrap();
        let b = std::fs::read(&p).unwrap();
        let text = String::from_utf8_lossy(&b);
        assert!(text.contains("WholeExtent=\"0 3 0 2 0 2\"") && text.contains("Name=\"U\""));
        // 4 arrays: 12*12 + 12*4 + 12*4 + 12 payload bytes plus four 8-byte headers.
        let payload = 12 * 12 + 48 + 48 + 12 + 32;
        let us = b.iter().rposition(|&c| c == b'_').unwrap();
        let tail = b"\n  </AppendedData>\n</VTKFile>\n".len();
        assert_eq!(b.len() - us - 1 - tail, payload);
    }
}
