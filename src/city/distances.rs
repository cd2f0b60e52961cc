//! Directional obstacle distances for the flight observation: per cell,
//! metres from the cell centre to the nearest solid cell's face or the
//! domain boundary along +x, -x, +y, -y, +z, -z.

use crate::Grid;

/// Six distance fields in the grid's (z, y, x) order, metres. For a cell
/// whose first solid neighbour along a direction is n cells away the
/// distance is (n - 0.5)·spacing; with no solid cell in that direction it
/// is the distance to the domain face. Solid cells hold 0.
#[derive(Clone, Debug, PartialEq)]
pub struct ObstacleDistances {
    /// +x
    pub front: Vec<f32>,
    /// -x
    pub back: Vec<f32>,
    /// +y
    pub left: Vec<f32>,
    /// -y
    pub right: Vec<f32>,
    /// +z
    pub up: Vec<f32>,
    /// -z
    pub down: Vec<f32>,
}

impl ObstacleDistances {
    /// One linear sweep per direction.
    ///
    /// # Panics
    /// If `solid.len() != grid.n_cells()` (a caller bug).
    pub fn compute(grid: &Grid, solid: &[u8]) -> Self {
        assert_eq!(solid.len(), grid.n_cells(), "solid mask does not match the grid");
        let [nx, ny, nz] = grid.shape;
        let n = grid.n_cells();
        let mut d = ObstacleDistances {
            front: vec![0.0; n],
            back: vec![0.0; n],
            left: vec![0.0; n],
            right: vec![0.0; n],
            up: vec![0.0; n],
            down: vec![0.0; n],
        };
        // (length of the line, stride between cells, starts of every line, spacing)
        let lines_x: Vec<usize> = (0..nz * ny).map(|r| r * nx).collect();
        let lines_y: Vec<usize> = (0..nz).flat_map(|k| (0..nx).map(move |i| k * nx * ny + i)).collect();
        let lines_z: Vec<usize> = (0..nx * ny).collect();
        sweep(solid, &lines_x, nx, 1, grid.spacing[0], &mut d.front, &mut d.back);
        sweep(solid, &lines_y, ny, nx, grid.spacing[1], &mut d.left, &mut d.right);
        sweep(solid, &lines_z, nz, nx * ny, grid.spacing[2], &mut d.up, &mut d.down);
        d
    }

    /// The six distances of one cell in observation order
    /// (front, back, left, right, up, down).
    pub fn at(&self, idx: usize) -> [f32; 6] {
        [self.front[idx], self.back[idx], self.left[idx], self.right[idx], self.up[idx], self.down[idx]]
    }
}

/// Along each line, `plus` gets the distance towards increasing index and
/// `minus` towards decreasing index. The domain face acts as a solid cell
/// just outside the line, which gives the same (n - 0.5)·spacing formula.
fn sweep(
    solid: &[u8],
    starts: &[usize],
    len: usize,
    stride: usize,
    spacing: f64,
    plus: &mut [f32],
    minus: &mut [f32],
) {
    for &s in starts {
        let mut last_solid: i64 = len as i64; // virtual solid beyond the upper face
        for t in (0..len).rev() {
            let idx = s + t * stride;
            if solid[idx] != 0 {
                last_solid = t as i64;
                plus[idx] = 0.0;
            } else {
                plus[idx] = ((last_solid - t as i64) as f64 - 0.5) as f32 * spacing as f32;
            }
        }
        let mut last_solid: i64 = -1; // virtual solid below the lower face
        for t in 0..len {
            let idx = s + t * stride;
            if solid[idx] != 0 {
                last_solid = t as i64;
                minus[idx] = 0.0;
            } else {
                minus[idx] = ((t as i64 - last_solid) as f64 - 0.5) as f32 * spacing as f32;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_row() {
        let g = Grid { origin: [0.0; 3], spacing: [10.0; 3], shape: [5, 1, 1] };
        let solid = [0, 0, 1, 0, 0];
        let d = ObstacleDistances::compute(&g, &solid);
        assert_eq!(d.front, vec![15.0, 5.0, 0.0, 15.0, 5.0]);
        assert_eq!(d.back, vec![5.0, 15.0, 0.0, 5.0, 15.0]);
        assert_eq!(d.up, vec![5.0, 5.0, 0.0, 5.0, 5.0]);
    }
}
