//! The voxel grid over a city and its `solid` mask (1 = cell centre inside
//! a building or below ground).
//!
//! [`solid_mask`] is a column scan: every non-vertical triangle is
//! rasterised onto the (x, y) cell-centre lattice with a bottom-left fill rule
//! (so a centre on an edge shared by two triangles is counted exactly once),
//! giving the heights where each vertical line through a column enters
//! (downward-facing triangle) and leaves (upward-facing) the solids. A cell
//! centre is solid when the winding number below it is positive, which also
//! handles overlapping solids (a building and its parts). It is exact in f64
//! for the analytic boxes of the tests and linear in triangles + cells.
//! [`solid_mask_parry`] answers the same question cell by cell with
//! parry3d's point containment on each object's `TriMesh` (pseudo-normals);
//! it is the slow reference the tests and the benchmark compare against.

use parry3d::math::Vector;
use parry3d::query::PointQuery;
use parry3d::shape::{TriMesh, TriMeshFlags};
use rayon::prelude::*;

use super::mesh::CityMesh;
use crate::Grid;

/// Default voxel size.
pub const DEFAULT_SPACING_M: f64 = 10.0;
/// Free margin around the buildings' bounding box, before aligning the grid
/// to whole cells, so that flights can pass around the outermost buildings.
pub const GRID_MARGIN_M: f64 = 20.0;
/// The flight ceiling lies this far above the tallest building (rounded up
/// to whole cells).
pub const CEILING_ABOVE_TALLEST_M: f64 = 30.0;

/// The grid over `mesh`: horizontal extent = bounding box plus
/// [`GRID_MARGIN_M`] on each side, with the corners on multiples of
/// `spacing_m` in the local frame; vertical from the ground (z = 0) to
/// [`CEILING_ABOVE_TALLEST_M`] above the tallest point, rounded up to whole
/// cells. Cubic cells of `spacing_m`.
///
/// # Panics
/// If `spacing_m` is not positive or the mesh is empty (both are caller bugs;
/// the CLI checks them).
pub fn grid_for_mesh(mesh: &CityMesh, spacing_m: f64) -> Grid {
    assert!(spacing_m > 0.0, "grid spacing must be positive");
    let bb = mesh.bbox().expect("grid_for_mesh needs a non-empty mesh");
    let s = spacing_m;
    let mut origin = [0.0; 3];
    let mut shape = [0usize; 3];
    for a in 0..2 {
        let lo = ((bb.min[a] - GRID_MARGIN_M) / s).floor();
        let hi = ((bb.max[a] + GRID_MARGIN_M) / s).ceil();
        origin[a] = lo * s;
        shape[a] = (hi - lo) as usize;
    }
    shape[2] = ((bb.max[2].max(0.0) + CEILING_ABOVE_TALLEST_M) / s).ceil() as usize;
    Grid { origin, spacing: [s; 3], shape }
}

/// Whether the edge a→b (of a counter-clockwise triangle) owns the points
/// lying exactly on it (a bottom-left fill rule). The neighbour across the
/// edge walks it b→a and so does not own it. So a box holds the centres
/// with min <= x < max and min <= y < max (as `Grid::cell_of_point` splits
/// space), and min <= z <= max: a centre exactly at roof height is solid,
/// the conservative choice for flight (and what parry's containment says).
#[inline]
fn owns_edge(dx: f64, dy: f64) -> bool {
    dy < 0.0 || (dy == 0.0 && dx > 0.0)
}

/// The solid mask over `grid` in the grid's (z, y, x) order.
pub fn solid_mask(mesh: &CityMesh, grid: &Grid) -> Vec<u8> {
    let [nx, ny, nz] = grid.shape;
    let (sx, sy) = (grid.spacing[0], grid.spacing[1]);
    let (ox, oy) = (grid.origin[0], grid.origin[1]);
    // Per column: (z of the crossing, +1 entering upward / -1 leaving).
    let mut crossings: Vec<Vec<(f64, i8)>> = vec![Vec::new(); nx * ny];
    for o in &mesh.objects {
        for t in &o.triangles {
            let [a, mut b, mut c] = t.map(|i| o.vertices[i as usize]);
            let area2 = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
            if area2 == 0.0 {
                continue; // vertical walls never cross a vertical line
            }
            // Downward-facing (clockwise from above) triangles are where a
            // vertical line enters the solid going up.
            let delta = if area2 > 0.0 { -1 } else { 1 };
            if area2 < 0.0 {
                std::mem::swap(&mut b, &mut c);
            }
            let area2 = area2.abs();
            let xmin = a[0].min(b[0]).min(c[0]);
            let xmax = a[0].max(b[0]).max(c[0]);
            let ymin = a[1].min(b[1]).min(c[1]);
            let ymax = a[1].max(b[1]).max(c[1]);
            // Column centres ox + (i + 0.5) sx within [xmin, xmax].
            let i0 = (((xmin - ox) / sx - 0.5).ceil().max(0.0)) as usize;
            let i1 = ((xmax - ox) / sx - 0.5).floor();
            let j0 = (((ymin - oy) / sy - 0.5).ceil().max(0.0)) as usize;
            let j1 = ((ymax - oy) / sy - 0.5).floor();
            if i1 < 0.0 || j1 < 0.0 {
                continue;
            }
            let i1 = (i1 as usize).min(nx.saturating_sub(1));
            let j1 = (j1 as usize).min(ny.saturating_sub(1));
            let edges = [(a, b), (b, c), (c, a)];
            let own = edges.map(|(p, q)| owns_edge(q[0] - p[0], q[1] - p[1]));
            for j in j0..=j1 {
                let y = oy + (j as f64 + 0.5) * sy;
                for i in i0..=i1 {
                    let x = ox + (i as f64 + 0.5) * sx;
                    let mut w = [0.0; 3];
                    let mut inside = true;
                    for (e, (p, q)) in edges.iter().enumerate() {
                        let ef = (q[0] - p[0]) * (y - p[1]) - (q[1] - p[1]) * (x - p[0]);
                        if ef < 0.0 || (ef == 0.0 && !own[e]) {
                            inside = false;
                            break;
                        }
                        w[e] = ef;
                    }
                    if !inside {
                        continue;
                    }
                    // Barycentric weights: w[0] is opposite c, w[1] opposite a, w[2] opposite b.
                    let z = (w[1] * a[2] + w[2] * b[2] + w[0] * c[2]) / area2;
                    crossings[j * nx + i].push((z, delta));
                }
            }
        }
    }
    let mut mask = vec![0u8; grid.n_cells()];
    let (oz, sz) = (grid.origin[2], grid.spacing[2]);
    let plane = nx * ny;
    let (mut enter, mut leave) = (Vec::new(), Vec::new());
    for (col, list) in crossings.iter().enumerate() {
        enter.clear();
        leave.clear();
        for &(z, d) in list {
            if d > 0 {
                enter.push(z)
            } else {
                leave.push(z)
            }
        }
        enter.sort_by(f64::total_cmp);
        leave.sort_by(f64::total_cmp);
        let (mut ne, mut nl) = (0usize, 0usize);
        for k in 0..nz {
            let zc = oz + (k as f64 + 0.5) * sz;
            // Surfaces at exactly zc count as inside: entries up to and
            // including zc, exits strictly below it.
            while ne < enter.len() && enter[ne] <= zc {
                ne += 1;
            }
            while nl < leave.len() && leave[nl] < zc {
                nl += 1;
            }
            if ne > nl || zc < 0.0 {
                mask[k * plane + col] = 1;
            }
        }
    }
    mask
}

/// The same mask from parry3d point containment, one query per cell centre
/// inside each object's bounding box. Slow; the reference for tests and
/// benchmarks. Objects parry refuses to build (non-manifold) are skipped and
/// counted in the second return value.
pub fn solid_mask_parry(mesh: &CityMesh, grid: &Grid) -> (Vec<u8>, usize) {
    let results: Vec<Option<Vec<usize>>> = mesh
        .objects
        .par_iter()
        .map(|o| {
            let verts: Vec<Vector> =
                o.vertices.iter().map(|v| Vector::new(v[0] as f32, v[1] as f32, v[2] as f32)).collect();
            let tm = TriMesh::with_flags(verts, o.triangles.clone(), TriMeshFlags::ORIENTED).ok()?;
            let bb = o.bbox()?;
            let lo = grid.cell_of_point(clamp_in(grid, bb.min));
            let hi = grid.cell_of_point(clamp_in(grid, bb.max));
            let (lo, hi) = (lo?, hi?);
            let mut inside = Vec::new();
            for k in lo[2]..=hi[2] {
                for j in lo[1]..=hi[1] {
                    for i in lo[0]..=hi[0] {
                        let c = grid.centre([i, j, k]);
                        if tm.contains_local_point(Vector::new(c[0] as f32, c[1] as f32, c[2] as f32)) {
                            inside.push(grid.index([i, j, k]));
                        }
                    }
                }
            }
            Some(inside)
        })
        .collect();
    let mut mask = vec![0u8; grid.n_cells()];
    let mut skipped = 0;
    for r in results {
        match r {
            Some(cells) => cells.into_iter().for_each(|c| mask[c] = 1),
            None => skipped += 1,
        }
    }
    for (idx, m) in mask.iter_mut().enumerate() {
        if grid.centre(grid.cell(idx))[2] < 0.0 {
            *m = 1;
        }
    }
    (mask, skipped)
}

fn clamp_in(grid: &Grid, p: [f64; 3]) -> [f64; 3] {
    let up = grid.upper();
    [0, 1, 2].map(|a| p[a].clamp(grid.origin[a], up[a] - 1e-9 * grid.spacing[a]))
}

/// Number of solid cells.
pub fn count_solid(mask: &[u8]) -> usize {
    mask.iter().filter(|&&m| m != 0).count()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::city::mesh::box_object;

    #[test]
    fn one_box_exact() {
        let mesh = CityMesh { objects: vec![box_object("b", [0.0, 0.0, 0.0], [20.0, 30.0, 20.0])] };
        let g = Grid { origin: [-10.0, -10.0, 0.0], spacing: [10.0; 3], shape: [5, 6, 4] };
        let m = solid_mask(&mesh, &g);
        for (idx, &solid) in m.iter().enumerate() {
            let c = g.centre(g.cell(idx));
            let inside = (0.0..20.0).contains(&c[0]) && (0.0..30.0).contains(&c[1]) && c[2] < 20.0;
            assert_eq!(solid == 1, inside, "cell {:?}", g.cell(idx));
        }
    }
}
