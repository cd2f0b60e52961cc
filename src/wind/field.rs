//! In-memory voxel wind tensor: what every flight-stage consumer works on.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::WindError;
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

impl WindMeta {
    /// The one convergence rule every consumer applies (eval, baselines,
    /// training, bindings): an asset whose `converged` attribute is 0 is
    /// refused unless the user explicitly allowed unconverged fields.
    ///
    /// # Errors
    /// [`WindError::Unconverged`] naming the file, the field and its criterion.
    pub fn require_converged(&self, path: &Path, allow: bool) -> Result<(), WindError> {
        if self.converged || allow {
            return Ok(());
        }
        Err(WindError::Unconverged {
            path: path.to_path_buf(),
            name: self.name.clone(),
            criterion: if self.convergence_criterion.is_empty() {
                "no criterion recorded".into()
            } else {
                format!("criterion {}", self.convergence_criterion)
            },
            iterations: self.iterations,
        })
    }
}

/// [`WindMeta::require_converged`] as a free function, for consumers that
/// hold a [`WindField`] or an [`AssetHeader`](super::AssetHeader).
///
/// # Errors
/// As [`WindMeta::require_converged`].
pub fn require_converged(path: &Path, meta: &WindMeta, allow: bool) -> Result<(), WindError> {
    meta.require_converged(path, allow)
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unconverged_is_refused_unless_allowed() {
        let mut m = WindMeta {
            name: "D090-S08".into(),
            iterations: 1000,
            convergence_criterion: "residuals<1e-5".into(),
            ..Default::default()
        };
        let p = Path::new("assets/winds/D090-S08.h5");
        let e = require_converged(p, &m, false).unwrap_err().to_string();
        assert!(
            e.contains("D090-S08.h5")
                && e.contains("not converged")
                && e.contains("residuals<1e-5")
                && e.contains("--allow-unconverged"),
            "{e}"
        );
        assert!(require_converged(p, &m, true).is_ok());
        m.converged = true;
        assert!(m.require_converged(p, false).is_ok());
    }
}
