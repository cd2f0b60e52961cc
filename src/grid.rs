//! The regular voxel grid every stage shares: the city mask, the wind tensors
//! and the flight environment all index cells the same way.
//!
//! Cells are stored in (z, y, x) order, x fastest, matching the HDF5 layout of
//! the wind assets: `index = (k * ny + j) * nx + i`.

use serde::{Deserialize, Serialize};

/// Origin (lower corner, metres, local frame), spacing (metres) and shape
/// `[nx, ny, nz]` of a regular grid. Cell centres are
/// `origin[a] + (i + 0.5) * spacing[a]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Grid {
    pub origin: [f64; 3],
    pub spacing: [f64; 3],
    pub shape: [usize; 3],
}

impl Grid {
    pub fn n_cells(&self) -> usize {
        self.shape[0] * self.shape[1] * self.shape[2]
    }

    /// Flat index of cell `[i, j, k]` (x fastest).
    #[inline]
    pub fn index(&self, c: [usize; 3]) -> usize {
        (c[2] * self.shape[1] + c[1]) * self.shape[0] + c[0]
    }

    /// Inverse of [`Grid::index`].
    #[inline]
    pub fn cell(&self, idx: usize) -> [usize; 3] {
        let nx = self.shape[0];
        let ny = self.shape[1];
        [idx % nx, (idx / nx) % ny, idx / (nx * ny)]
    }

    /// Whether a signed cell index lies inside the grid.
    #[inline]
    pub fn contains(&self, c: [i64; 3]) -> bool {
        (0..3).all(|a| c[a] >= 0 && (c[a] as usize) < self.shape[a])
    }

    /// Cell-centre position in metres.
    #[inline]
    pub fn centre(&self, c: [usize; 3]) -> [f64; 3] {
        [0, 1, 2].map(|a| self.origin[a] + (c[a] as f64 + 0.5) * self.spacing[a])
    }

    /// The cell containing point `p`, if any.
    pub fn cell_of_point(&self, p: [f64; 3]) -> Option<[usize; 3]> {
        let mut c = [0usize; 3];
        for a in 0..3 {
            let f = ((p[a] - self.origin[a]) / self.spacing[a]).floor();
            if f < 0.0 || f >= self.shape[a] as f64 {
                return None;
            }
            c[a] = f as usize;
        }
        Some(c)
    }

    /// Upper corner of the grid in metres.
    pub fn upper(&self) -> [f64; 3] {
        [0, 1, 2].map(|a| self.origin[a] + self.shape[a] as f64 * self.spacing[a])
    }

    /// What differs between two grids, `self` first (e.g. "shape [103, 168,
    /// 11] vs [106, 170, 10]"), or `None` when they are equal.
    pub fn difference(&self, other: &Grid) -> Option<String> {
        let mut parts = Vec::new();
        if self.shape != other.shape {
            parts.push(format!("shape {:?} vs {:?}", self.shape, other.shape));
        }
        if self.origin != other.origin {
            parts.push(format!("origin {:?} vs {:?} m", self.origin, other.origin));
        }
        if self.spacing != other.spacing {
            parts.push(format!("spacing {:?} vs {:?} m", self.spacing, other.spacing));
        }
        (!parts.is_empty()).then(|| parts.join(", "))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn difference_names_what_differs() {
        let a = Grid { origin: [0.0; 3], spacing: [10.0; 3], shape: [4, 3, 2] };
        assert_eq!(a.difference(&a), None);
        let b = Grid { shape: [4, 3, 3], origin: [0.0, -5.0, 0.0], ..a };
        assert_eq!(
            a.difference(&b).unwrap(),
            "shape [4, 3, 2] vs [4, 3, 3], origin [0.0, 0.0, 0.0] vs [0.0, -5.0, 0.0] m"
        );
    }

    #[test]
    fn index_round_trips_and_x_is_fastest() {
        let g = Grid { origin: [0.0; 3], spacing: [10.0; 3], shape: [4, 3, 2] };
        for idx in 0..g.n_cells() {
            assert_eq!(g.index(g.cell(idx)), idx);
        }
        assert_eq!(g.index([1, 0, 0]), 1);
        assert_eq!(g.index([0, 1, 0]), 4);
        assert_eq!(g.index([0, 0, 1]), 12);
        assert_eq!(g.cell_of_point([15.0, 25.0, 5.0]), Some([1, 2, 0]));
        assert_eq!(g.cell_of_point([-0.1, 25.0, 5.0]), None);
        assert_eq!(g.centre([1, 2, 0]), [15.0, 25.0, 5.0]);
    }
}
