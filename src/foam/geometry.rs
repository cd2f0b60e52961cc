//! The city surface as the case writer needs it: triangles from the OBJ, the
//! bounding box, an ASCII STL for `constant/triSurface`, and a point-inside
//! test (vertical ray parity) for probe placement.

use std::path::Path;

use super::error::FoamError;

/// Triangulated building surface in the local metric frame (z up, ground z = 0).
#[derive(Clone, Debug)]
pub struct Surface {
    pub triangles: Vec<[[f64; 3]; 3]>,
    pub min: [f64; 3],
    pub max: [f64; 3],
    /// Horizontal bucket index over triangles for ray queries.
    buckets: Buckets,
}

#[derive(Clone, Debug)]
struct Buckets {
    origin: [f64; 2],
    size: f64,
    n: [usize; 2],
    cells: Vec<Vec<u32>>,
}

impl Surface {
    /// Loads and triangulates every object of an OBJ file.
    ///
    /// # Errors
    /// [`FoamError::Geometry`] naming the file when it cannot be parsed or holds no triangles.
    pub fn load_obj(path: &Path) -> Result<Surface, FoamError> {
        let opts = tobj::LoadOptions { triangulate: true, single_index: true, ..Default::default() };
        let (models, _) = tobj::load_obj(path, &opts).map_err(|e| FoamError::Geometry {
            path: path.to_path_buf(),
            msg: format!("cannot read OBJ: {e}"),
        })?;
        let mut tris = Vec::new();
        for m in &models {
            let p = &m.mesh.positions;
            let v = |i: u32| {
                let i = i as usize * 3;
                [p[i] as f64, p[i + 1] as f64, p[i + 2] as f64]
            };
            for t in m.mesh.indices.chunks_exact(3) {
                tris.push([v(t[0]), v(t[1]), v(t[2])]);
            }
        }
        Surface::from_triangles(tris)
            .ok_or_else(|| FoamError::Geometry { path: path.to_path_buf(), msg: "no triangles found".into() })
    }

    /// Builds a surface from triangles; `None` when there are none.
    pub fn from_triangles(triangles: Vec<[[f64; 3]; 3]>) -> Option<Surface> {
        if triangles.is_empty() {
            return None;
        }
        let mut min = [f64::INFINITY; 3];
        let mut max = [f64::NEG_INFINITY; 3];
        for t in &triangles {
            for v in t {
                for a in 0..3 {
                    min[a] = min[a].min(v[a]);
                    max[a] = max[a].max(v[a]);
                }
            }
        }
        let ext = (max[0] - min[0]).max(max[1] - min[1]).max(1.0);
        let size = (ext / (triangles.len() as f64).sqrt().clamp(1.0, 512.0)).max(1.0);
        let n = [((max[0] - min[0]) / size) as usize + 1, ((max[1] - min[1]) / size) as usize + 1];
        let mut cells = vec![Vec::new(); n[0] * n[1]];
        for (ti, t) in triangles.iter().enumerate() {
            let lo = [0, 1].map(|a| t.iter().map(|v| v[a]).fold(f64::INFINITY, f64::min));
            let hi = [0, 1].map(|a| t.iter().map(|v| v[a]).fold(f64::NEG_INFINITY, f64::max));
            let c0 = [0, 1].map(|a| (((lo[a] - min[a]) / size) as usize).min(n[a] - 1));
            let c1 = [0, 1].map(|a| (((hi[a] - min[a]) / size) as usize).min(n[a] - 1));
            for j in c0[1]..=c1[1] {
                for i in c0[0]..=c1[0] {
                    cells[j * n[0] + i].push(ti as u32);
                }
            }
        }
        let buckets = Buckets { origin: [min[0], min[1]], size, n, cells };
        Some(Surface { triangles, min, max, buckets })
    }

    /// Heights (z) where the vertical line through (x, y) crosses the surface, sorted.
    pub fn column_crossings(&self, x: f64, y: f64) -> Vec<f64> {
        let b = &self.buckets;
        let i = ((x - b.origin[0]) / b.size).floor();
        let j = ((y - b.origin[1]) / b.size).floor();
        if i < 0.0 || j < 0.0 || i as usize >= b.n[0] || j as usize >= b.n[1] {
            return Vec::new();
        }
        let mut zs = Vec::new();
        for &ti in &b.cells[j as usize * b.n[0] + i as usize] {
            if let Some(z) = vertical_hit(&self.triangles[ti as usize], x, y) {
                zs.push(z);
            }
        }
        zs.sort_by(f64::total_cmp);
        // A ray through a shared edge hits both triangles at the same height.
        zs.dedup_by(|a, b| (*a - *b).abs() < 1e-9);
        zs
    }

    /// Whether `p` lies inside a closed building solid (odd number of
    /// crossings above it).
    pub fn contains(&self, p: [f64; 3]) -> bool {
        let above = self.column_crossings(p[0], p[1]).iter().filter(|&&z| z > p[2]).count();
        above % 2 == 1
    }

    /// Height of the tallest building.
    pub fn max_height(&self) -> f64 {
        self.max[2]
    }

    /// Writes an ASCII STL with one solid named `solid_name`. Vertices on the
    /// ground (z below `ground_tol`) are pushed to `z_base` so buildings
    /// pierce the domain floor instead of touching it, which snappyHexMesh
    /// handles far more cleanly.
    pub fn write_stl(
        &self,
        path: &Path,
        solid_name: &str,
        ground_tol: f64,
        z_base: f64,
    ) -> Result<(), FoamError> {
        use std::fmt::Write as _;
        let mut s = String::with_capacity(self.triangles.len() * 260);
        let _ = writeln!(s, "solid {solid_name}");
        for t in &self.triangles {
            let t = t.map(|v| if v[2] < ground_tol { [v[0], v[1], z_base] } else { v });
            let n = normal(&t);
            let _ = writeln!(s, "  facet normal {:.6e} {:.6e} {:.6e}\n    outer loop", n[0], n[1], n[2]);
            for v in t {
                let _ = writeln!(s, "      vertex {:.6} {:.6} {:.6}", v[0], v[1], v[2]);
            }
            let _ = writeln!(s, "    endloop\n  endfacet");
        }
        let _ = writeln!(s, "endsolid {solid_name}");
        crate::util::write_atomic(path, s.as_bytes()).map_err(FoamError::io(path))
    }

    /// Area (m²) of the city's silhouette seen along the horizontal unit
    /// vector `dir` (the wind's frontal area), rasterised at `pixel` metres:
    /// the union of the projected triangles above the ground, so buildings
    /// hidden behind others are not counted twice.
    pub fn frontal_area(&self, dir: [f64; 2], pixel: f64) -> f64 {
        // s: horizontal coordinate across the wind.
        let s_of = |p: &[f64; 3]| -dir[1] * p[0] + dir[0] * p[1];
        let corners = [
            [self.min[0], self.min[1], 0.0],
            [self.max[0], self.min[1], 0.0],
            [self.min[0], self.max[1], 0.0],
            [self.max[0], self.max[1], 0.0],
        ];
        let s0 = corners.iter().map(s_of).fold(f64::INFINITY, f64::min);
        let s1 = corners.iter().map(s_of).fold(f64::NEG_INFINITY, f64::max);
        let ns = ((s1 - s0) / pixel).ceil() as usize + 1;
        let nz = (self.max[2].max(0.0) / pixel).ceil() as usize + 1;
        let mut hit = vec![false; ns * nz];
        for t in &self.triangles {
            let q: Vec<[f64; 2]> = t.iter().map(|p| [s_of(p), p[2]]).collect();
            let area2 = (q[1][0] - q[0][0]) * (q[2][1] - q[0][1]) - (q[2][0] - q[0][0]) * (q[1][1] - q[0][1]);
            if area2.abs() < 1e-12 {
                continue; // seen edge-on: roofs, floors and walls along the wind
            }
            let lo = |a: usize| q.iter().map(|v| v[a]).fold(f64::INFINITY, f64::min);
            let hi = |a: usize| q.iter().map(|v| v[a]).fold(f64::NEG_INFINITY, f64::max);
            let i0 = (((lo(0) - s0) / pixel).floor().max(0.0)) as usize;
            let i1 = ((((hi(0) - s0) / pixel).ceil()) as usize).min(ns - 1);
            let k0 = ((lo(1).max(0.0) / pixel).floor()) as usize;
            let k1 = (((hi(1).max(0.0) / pixel).ceil()) as usize).min(nz - 1);
            for k in k0..=k1 {
                let z = (k as f64 + 0.5) * pixel;
                for i in i0..=i1 {
                    let x = s0 + (i as f64 + 0.5) * pixel;
                    let e =
                        |a: [f64; 2], b: [f64; 2]| (b[0] - a[0]) * (z - a[1]) - (x - a[0]) * (b[1] - a[1]);
                    let (d0, d1, d2) = (e(q[0], q[1]), e(q[1], q[2]), e(q[2], q[0]));
                    if (d0 >= 0.0 && d1 >= 0.0 && d2 >= 0.0) || (d0 <= 0.0 && d1 <= 0.0 && d2 <= 0.0) {
                        hit[k * ns + i] = true;
                    }
                }
            }
        }
        hit.iter().filter(|&&h| h).count() as f64 * pixel * pixel
    }
}

fn normal(t: &[[f64; 3]; 3]) -> [f64; 3] {
    let a = [t[1][0] - t[0][0], t[1][1] - t[0][1], t[1][2] - t[0][2]];
    let b = [t[2][0] - t[0][0], t[2][1] - t[0][1], t[2][2] - t[0][2]];
    let n = [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
    let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    if l > 0.0 {
        n.map(|c| c / l)
    } else {
        [0.0, 0.0, 0.0]
    }
}

/// Height at which the vertical line through (x, y) crosses triangle `t`
/// (half-open edge rule so shared edges count once), if it does.
fn vertical_hit(t: &[[f64; 3]; 3], x: f64, y: f64) -> Option<f64> {
    let [a, b, c] = t;
    let d = (b[0] - a[0]) * (c[1] - a[1]) - (c[0] - a[0]) * (b[1] - a[1]);
    if d.abs() < 1e-14 {
        return None; // vertical wall: parallel to the ray
    }
    let w0 = ((b[0] - x) * (c[1] - y) - (c[0] - x) * (b[1] - y)) / d;
    let w1 = ((c[0] - x) * (a[1] - y) - (a[0] - x) * (c[1] - y)) / d;
    let w2 = 1.0 - w0 - w1;
    let eps = -1e-12;
    if w0 >= eps && w1 >= eps && w2 >= eps {
        Some(w0 * a[2] + w1 * b[2] + w2 * c[2])
    } else {
        None
    }
}

/// Writes an OBJ of axis-aligned boxes (for tests and examples).
pub fn write_boxes_obj(path: &Path, boxes: &[([f64; 3], [f64; 3])]) -> Result<(), FoamError> {
    use std::fmt::Write as _;
    let mut s = String::from("# box buildings\n");
    for (bi, (lo, hi)) in boxes.iter().enumerate() {
        let _ = writeln!(s, "o b{bi}");
        for k in 0..8 {
            let x = if k & 1 == 0 { lo[0] } else { hi[0] };
            let y = if k & 2 == 0 { lo[1] } else { hi[1] };
            let z = if k & 4 == 0 { lo[2] } else { hi[2] };
            let _ = writeln!(s, "v {x} {y} {z}");
        }
        let o = bi * 8 + 1;
        // Outward-facing quads (counter-clockwise seen from outside).
        for f in [[0, 2, 3, 1], [4, 5, 7, 6], [0, 1, 5, 4], [2, 6, 7, 3], [0, 4, 6, 2], [1, 3, 7, 5]] {
            let _ = writeln!(s, "f {} {} {} {}", o + f[0], o + f[1], o + f[2], o + f[3]);
        }
    }
    crate::util::write_atomic(path, s.as_bytes()).map_err(FoamError::io(path))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frontal_area_of_boxes_counts_hidden_buildings_once() {
        let dir = tempfile::tempdir().unwrap();
        let obj = dir.path().join("b.obj");
        // A 40 (x) by 30 (y) by 30 m box, and a 20 m one straight behind it along +x.
        write_boxes_obj(
            &obj,
            &[([0.0, 0.0, 0.0], [40.0, 30.0, 30.0]), ([60.0, 5.0, 0.0], [80.0, 25.0, 20.0])],
        )
        .unwrap();
        let s = Surface::load_obj(&obj).unwrap();
        let along_x = s.frontal_area([1.0, 0.0], 0.5);
        assert!((along_x - 30.0 * 30.0).abs() < 0.03 * 900.0, "{along_x}");
        let along_y = s.frontal_area([0.0, 1.0], 0.5);
        assert!((along_y - (40.0 * 30.0 + 20.0 * 20.0)).abs() < 0.03 * 1600.0, "{along_y}");
    }

    #[test]
    fn boxes_round_trip_through_obj_and_inside_test_works() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("b.obj");
        write_boxes_obj(&p, &[([0.0, 0.0, 0.0], [10.0, 20.0, 30.0]), ([30.0, 0.0, 0.0], [40.0, 10.0, 15.0])])
            .unwrap();
        let s = Surface::load_obj(&p).unwrap();
        assert_eq!(s.triangles.len(), 24);
        assert_eq!(s.max, [40.0, 20.0, 30.0]);
        assert!(s.contains([5.0, 5.0, 10.0]));
        assert!(!s.contains([5.0, 5.0, 31.0]));
        assert!(!s.contains([20.0, 5.0, 1.0]));
        assert!(s.contains([35.0, 5.0, 14.0]));
        // Exactly on a shared diagonal edge of the roof triangulation.
        assert!(s.contains([5.0, 10.0, 29.0]));
    }
}
