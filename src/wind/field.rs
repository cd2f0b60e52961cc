//! In-memory voxel wind tensor: what every flight-stage consumer works on.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::Grid;

/// Provenance and convergence record of one wind condition; stored as the
/// root attributes of a `teevtol-wind/1` asset.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct WindMeta {
    /// Condition name such as `D090-S08`.
    pub name: String,
    pub speed_ms: f64,
    /// Angle between the direction the wind blows towards and +X, degrees.
    pub direction_deg: f64,
    pub geometry_sha256: String,
    pub openfoam_version: String,
    pub solver: String,
    pub n_cfd_cells: u64,
    pub iterations: u64,
    pub converged: bool,
    pub convergence_criterion: String,
    pub final_residuals: BTreeMap<String, f64>,
    pub generator_version: String,
    pub created: String,
}

/// Cell-centred wind on a [`Grid`], each array of length `grid.n_cells()` in
/// (z, y, x) order. `solid[i] == 1` marks a building or below-ground cell;
/// the wind there is zero.
#[derive(Clone, Debug, PartialEq)]
pub struct WindField {
    pub grid: Grid,
    pub u: Vec<f32>,
    pub v: Vec<f32>,
    pub w: Vec<f32>,
    pub k: Vec<f32>,
    pub epsilon: Vec<f32>,
    pub solid: Vec<u8>,
    pub meta: WindMeta,
}

impl WindField {
    /// Wind vector at flat cell index `idx`.
    #[inline]
    pub fn wind(&self, idx: usize) -> [f32; 3] {
        [self.u[idx], self.v[idx], self.w[idx]]
    }

    /// A uniform wind over a grid with the given solid mask, for tests and
    /// synthetic experiments.
    pub fn uniform(grid: Grid, solid: Vec<u8>, wind: [f32; 3]) -> Self {
        let n = grid.n_cells();
        assert_eq!(solid.len(), n, "solid mask length must equal the grid's cell count");
        let pick = |a: usize| (0..n).map(|i| if solid[i] == 1 { 0.0 } else { wind[a] }).collect();
        WindField {
            grid,
            u: pick(0),
            v: pick(1),
            w: pick(2),
            k: vec![0.0; n],
            epsilon: vec![0.0; n],
            solid,
            meta: WindMeta { name: "uniform".into(), ..Default::default() },
        }
    }
}
