//! Cell data → voxel grid.
//!
//! Method: inverse-distance weighting (power 2) of the `K_NEAREST` = 8
//! nearest CFD cell centres of each free voxel centre, found with a uniform
//! bucket grid over the cell centres; a voxel centre that coincides with a
//! cell centre takes its value. Voxels flagged solid by the mask get zero
//! wind and zero turbulence. Without a mask, a voxel is taken to be where
//! the mesh has no cells (inside a building), i.e. solid, when its nearest
//! cell centre is farther than 0.9 × the largest size (cube root of volume)
//! of its 8 nearest cells: any point inside a cell lies within half that
//! cell's diagonal (0.87 × size for a cube) of its centre. Without cell
//! volumes the bound is 1.5 × the voxel spacing.

use rayon::prelude::*;

use super::read::CellData;
use crate::wind::{WindField, WindMeta};
use crate::Grid;

pub const K_NEAREST: usize = 8;
pub const METHOD: &str = "inverse-distance (p=2) of the 8 nearest CFD cell centres; solid voxels zero";

/// Bucket index over points.
pub struct PointIndex<'a> {
    pts: &'a [[f64; 3]],
    origin: [f64; 3],
    size: f64,
    n: [usize; 3],
    start: Vec<u32>,
    items: Vec<u32>,
}

impl<'a> PointIndex<'a> {
    pub fn new(pts: &'a [[f64; 3]]) -> PointIndex<'a> {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for p in pts {
            for a in 0..3 {
                lo[a] = lo[a].min(p[a]);
                hi[a] = hi[a].max(p[a]);
            }
        }
        if pts.is_empty() {
            lo = [0.0; 3];
            hi = [1.0; 3];
        }
        let vol: f64 = (0..3).map(|a| (hi[a] - lo[a]).max(1e-9)).product();
        // About two points per bucket.
        let size = (2.0 * vol / pts.len().max(1) as f64).cbrt().max(1e-9);
        // Clamped in floating point: a far-away centre (1e30) makes the ratio
        // exceed usize, and a saturated `as usize + 1` wrapped to 0 buckets.
        let n = [0, 1, 2].map(|a| {
            let r = (hi[a] - lo[a]) / size;
            if r.is_finite() {
                r.clamp(0.0, 1023.0) as usize + 1
            } else {
                1
            }
        });
        let bucket = |p: &[f64; 3]| {
            let c = [0, 1, 2].map(|a| (((p[a] - lo[a]) / size) as usize).min(n[a] - 1));
            (c[2] * n[1] + c[1]) * n[0] + c[0]
        };
        let nb = n[0] * n[1] * n[2];
        let mut count = vec![0u32; nb + 1];
        for p in pts {
            count[bucket(p) + 1] += 1;
        }
        for i in 0..nb {
            count[i + 1] += count[i];
        }
        let start = count.clone();
        let mut fill = count;
        let mut items = vec![0u32; pts.len()];
        for (i, p) in pts.iter().enumerate() {
            let b = bucket(p);
            items[fill[b] as usize] = i as u32;
            fill[b] += 1;
        }
        PointIndex { pts, origin: lo, size, n, start, items }
    }

    /// The `k` nearest points to `q` as (squared distance, index), nearest first.
    pub fn nearest(&self, q: [f64; 3], k: usize) -> Vec<(f64, u32)> {
        let mut best: Vec<(f64, u32)> = Vec::with_capacity(k + 1);
        if self.pts.is_empty() {
            return best;
        }
        let c = [0, 1, 2]
            .map(|a| (((q[a] - self.origin[a]) / self.size).floor() as i64).clamp(0, self.n[a] as i64 - 1));
        let n = self.n.map(|v| v as i64);
        // Beyond this radius every shell lies outside the buckets.
        let max_r = (0..3).map(|a| c[a].max(n[a] - 1 - c[a])).max().unwrap_or(0);
        for r in 0..=max_r {
            // Only the shell at Chebyshev radius r, clipped to the buckets (a
            // flat index, 1024 × 1 × 1, would otherwise walk (2r+1)³ offsets per shell).
            let lo = [0, 1, 2].map(|a| (-r).max(-c[a]));
            let hi = [0, 1, 2].map(|a| r.min(n[a] - 1 - c[a]));
            for dz in lo[2]..=hi[2] {
                for dy in lo[1]..=hi[1] {
                    let on_shell = dz.abs() == r || dy.abs() == r;
                    for dx in lo[0]..=hi[0] {
                        if !on_shell && dx.abs() != r {
                            continue;
                        }
                        let b = [c[0] + dx, c[1] + dy, c[2] + dz];
                        let bi = ((b[2] as usize * self.n[1]) + b[1] as usize) * self.n[0] + b[0] as usize;
                        for &i in &self.items[self.start[bi] as usize..self.start[bi + 1] as usize] {
                            let p = self.pts[i as usize];
                            let d = (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2);
                            if best.len() < k || d < best[best.len() - 1].0 {
                                let pos = best.partition_point(|x| x.0 < d);
                                best.insert(pos, (d, i));
                                best.truncate(k);
                            }
                        }
                    }
                }
            }
            // Every point outside the shells searched so far is at least r·size away.
            if best.len() == k && best[k - 1].0 <= (r as f64 * self.size).powi(2) {
                break;
            }
        }
        best
    }
}

/// (u, v, w, k, ε) at `q` by the stated method, with the squared distance
/// to the nearest cell centre and the largest size of the cells used
/// (0 when sizes are unknown); `None` when the case has no cells.
pub fn interpolate_with_distance(
    cells: &CellData,
    idx: &PointIndex<'_>,
    q: [f64; 3],
) -> Option<([f64; 5], f64, f64)> {
    let nb = idx.nearest(q, K_NEAREST);
    let d0 = nb.first()?.0;
    let h = nb.iter().filter_map(|(_, j)| cells.sizes.get(*j as usize)).cloned().fold(0.0, f64::max);
    let val = |j: usize| {
        let u = cells.u[j];
        [u[0], u[1], u[2], cells.k[j], cells.epsilon[j]]
    };
    if d0 < 1e-18 {
        return Some((val(nb[0].1 as usize), d0, h));
    }
    let mut acc = [0.0f64; 5];
    let mut wsum = 0.0;
    for (d2, j) in nb {
        let w = 1.0 / d2;
        let v = val(j as usize);
        for a in 0..5 {
            acc[a] += w * v[a];
        }
        wsum += w;
    }
    Some((acc.map(|v| v / wsum), d0, h))
}

/// (u, v, w, k, ε) at `q` by the stated method.
pub fn interpolate(cells: &CellData, idx: &PointIndex<'_>, q: [f64; 3]) -> Option<[f64; 5]> {
    interpolate_with_distance(cells, idx, q).map(|(v, _, _)| v)
}

/// Resamples `cells` onto `grid`; `solid` (when given) marks building and
/// below-ground voxels.
pub fn resample(cells: &CellData, grid: &Grid, solid: Option<&[u8]>, meta: WindMeta) -> WindField {
    let idx = PointIndex::new(&cells.centres);
    let n = grid.n_cells();
    let far2 = (1.5 * grid.spacing.iter().cloned().fold(0.0, f64::max)).powi(2);
    let vals: Vec<([f32; 5], u8)> = (0..n)
        .into_par_iter()
        .map(|i| {
            if solid.is_some_and(|s| s[i] == 1) {
                return ([0.0; 5], 1);
            }
            let q = grid.centre(grid.cell(i));
            match interpolate_with_distance(cells, &idx, q) {
                Some((v, d0, h)) => {
                    let limit2 = if h > 0.0 { (0.9 * h).powi(2) } else { far2 };
                    if solid.is_some() || d0 <= limit2 {
                        (v.map(|x| x as f32), 0)
                    } else {
                        ([0.0; 5], 1)
                    }
                }
                None => ([0.0; 5], 1),
            }
        })
        .collect();
    let mut f = WindField {
        grid: *grid,
        u: Vec::with_capacity(n),
        v: Vec::with_capacity(n),
        w: Vec::with_capacity(n),
        k: Vec::with_capacity(n),
        epsilon: Vec::with_capacity(n),
        solid: Vec::with_capacity(n),
        meta,
    };
    for (v, s) in vals {
        f.u.push(v[0]);
        f.v.push(v[1]);
        f.w.push(v[2]);
        f.k.push(v[3]);
        f.epsilon.push(v[4]);
        f.solid.push(s);
    }
    f
}

/// A grid derived from the mesh: the cell-centre bounding box at `spacing_m`.
pub fn grid_for_cells(cells: &CellData, spacing_m: f64) -> Grid {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in &cells.centres {
        for a in 0..3 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
        }
    }
    let shape = [0, 1, 2].map(|a| (((hi[a] - lo[a]) / spacing_m).floor() as usize).max(1));
    let origin =
        [0, 1, 2].map(|a| if a == 2 { 0.0f64.max(lo[a] - 0.5 * spacing_m).min(lo[a]) } else { lo[a] });
    Grid { origin, spacing: [spacing_m; 3], shape }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_matches_brute_force() {
        let pts: Vec<[f64; 3]> = (0..500)
            .map(|i| {
                let f = i as f64;
                [(f * 0.618).fract() * 100.0, (f * 0.414).fract() * 50.0, (f * 0.732).fract() * 20.0]
            })
            .collect();
        let idx = PointIndex::new(&pts);
        for q in [[50.0, 25.0, 10.0], [-10.0, 60.0, 5.0], [99.0, 0.0, 19.0]] {
            let got = idx.nearest(q, 8);
            let mut all: Vec<(f64, u32)> = pts
                .iter()
                .enumerate()
                .map(|(i, p)| {
                    ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2), i as u32)
                })
                .collect();
            all.sort_by(|a, b| a.0.total_cmp(&b.0));
            assert_eq!(
                got.iter().map(|x| x.1).collect::<Vec<_>>(),
                all[..8].iter().map(|x| x.1).collect::<Vec<_>>()
            );
        }
    }

    #[test]
    fn linear_field_is_reproduced_between_regular_centres() {
        let mut cells = CellData::default();
        for k in 0..6 {
            for j in 0..6 {
                for i in 0..6 {
                    let p = [i as f64 * 2.0 + 1.0, j as f64 * 2.0 + 1.0, k as f64 * 2.0 + 1.0];
                    cells.centres.push(p);
                    cells.u.push([p[0], 0.0, 0.0]);
                    cells.k.push(1.0);
                    cells.epsilon.push(2.0);
                }
            }
        }
        let g = Grid { origin: [4.0, 4.0, 4.0], spacing: [2.0; 3], shape: [2, 2, 2] };
        let f = resample(&cells, &g, None, WindMeta::default());
        // Voxel centres fall on cell centres: exact.
        assert_eq!(f.u[0], 5.0);
        assert_eq!(f.k[7], 1.0);
        assert!(f.solid.iter().all(|&s| s == 0));
        let mask = vec![1, 0, 0, 0, 0, 0, 0, 0];
        let f = resample(&cells, &g, Some(&mask), WindMeta::default());
        assert_eq!((f.u[0], f.solid[0]), (0.0, 1));
    }
}
