//! What an environment flies through: one wind field with its obstacle
//! distances ([`Scene`]), and a set of scenes on one grid with the energy
//! model and the OD pools ([`World`]).

use std::sync::Arc;

use crate::wind::WindField;
use crate::Grid;

use super::actions::legal_action_mask;
use super::curriculum::OdPools;
use super::energy::{EnergyConfig, EnergyModel};
use super::error::FlightError;

/// Everything the step loop reads about one cell, in one cache line: a
/// step's only likely cache miss is the record of the cell it moves into.
#[derive(Clone, Copy, Debug, Default)]
#[repr(C, align(64))]
pub(crate) struct CellRecord {
    pub wind: [f32; 3],
    /// Gust standard deviation √(2k/3), m/s.
    pub gust_sigma: f32,
    /// Distances (m) to the nearest solid cell or boundary along
    /// +x, −x, +y, −y, +z, −z (front, back, left, right, up, down).
    pub obstacle_m: [f32; 6],
    pub solid: u8,
}

/// One wind field laid out for the step loop (per-cell records) and for the
/// planners (compact wind and solid arrays, fewer bytes per neighbour).
#[derive(Clone, Debug)]
pub struct Scene {
    pub name: String,
    pub grid: Grid,
    pub(crate) wind: Vec<[f32; 3]>,
    pub(crate) solid: Vec<u8>,
    pub(crate) cells: Vec<CellRecord>,
}

impl Scene {
    /// Builds a scene from a field and its obstacle distances in DESIGN order
    /// (front, back, left, right, up, down), as `city::ObstacleDistances`
    /// computes them.
    ///
    /// # Errors
    /// An array whose length is not the field's cell count.
    pub fn from_parts(field: &WindField, obstacle_m: [&[f32]; 6]) -> Result<Scene, FlightError> {
        let n = field.grid.n_cells();
        let names = ["u", "v", "w", "k", "solid"];
        let lens = [field.u.len(), field.v.len(), field.w.len(), field.k.len(), field.solid.len()];
        for (name, len) in names.iter().zip(lens) {
            if len != n {
                return Err(FlightError::ArrayLength {
                    what: format!("wind `{name}`"),
                    found: len,
                    expected: n,
                });
            }
        }
        let dir = ["front", "back", "left", "right", "up", "down"];
        for (name, d) in dir.iter().zip(obstacle_m.iter()) {
            if d.len() != n {
                return Err(FlightError::ArrayLength {
                    what: format!("obstacle distance `{name}`"),
                    found: d.len(),
                    expected: n,
                });
            }
        }
        let wind: Vec<[f32; 3]> = (0..n).map(|i| [field.u[i], field.v[i], field.w[i]]).collect();
        let cells = (0..n)
            .map(|i| CellRecord {
                wind: wind[i],
                gust_sigma: (2.0 * field.k[i].max(0.0) / 3.0).sqrt(),
                obstacle_m: obstacle_m.map(|d| d[i]),
                solid: field.solid[i],
            })
            .collect();
        Ok(Scene { name: field.meta.name.clone(), grid: field.grid, wind, solid: field.solid.clone(), cells })
    }

    /// This scene with its wind and gust sigma (sqrt of k, which scales with
    /// the square of the speed) times `factor`, named `<name>x<factor>`
    /// (the name unchanged for a factor of 1).
    pub fn scaled(&self, factor: f64) -> Scene {
        if factor == 1.0 {
            return self.clone();
        }
        let f = factor as f32;
        let scale = |w: [f32; 3]| w.map(|c| c * f);
        let mut cells = self.cells.clone();
        for c in &mut cells {
            c.wind = scale(c.wind);
            c.gust_sigma *= f;
        }
        Scene {
            name: format!("{}x{factor}", self.name),
            grid: self.grid,
            wind: self.wind.iter().map(|&w| scale(w)).collect(),
            solid: self.solid.clone(),
            cells,
        }
    }

    #[inline]
    pub fn wind_at(&self, idx: usize) -> [f32; 3] {
        self.wind[idx]
    }

    #[inline]
    pub fn is_solid(&self, idx: usize) -> bool {
        self.solid[idx] != 0
    }

    pub fn solid(&self) -> &[u8] {
        &self.solid
    }

    #[inline]
    pub fn obstacle_m(&self, idx: usize) -> [f32; 6] {
        self.cells[idx].obstacle_m
    }

    /// Hints the CPU to fetch cell `idx`'s record (the batched step issues
    /// these for a chunk of envs before stepping them, overlapping misses).
    #[inline]
    pub(crate) fn prefetch(&self, idx: usize) {
        #[cfg(target_arch = "x86_64")]
        if let Some(r) = self.cells.get(idx) {
            // SAFETY: prefetching is a hint with no memory effects; the pointer is valid.
            #[allow(unused_unsafe)]
            unsafe {
                std::arch::x86_64::_mm_prefetch(
                    r as *const CellRecord as *const i8,
                    std::arch::x86_64::_MM_HINT_T0,
                )
            };
        }
        #[cfg(not(target_arch = "x86_64"))]
        let _ = idx;
    }
}

/// Scenes sharing one grid, the energy model for that grid's spacing, and
/// the OD pools; shared read-only by every environment.
#[derive(Clone, Debug)]
pub struct World {
    pub scenes: Vec<Scene>,
    pub model: EnergyModel,
    pub pools: OdPools,
}

impl World {
    /// # Errors
    /// No scenes, scenes on different grids, or an OD cell that is outside
    /// the grid or solid in some scene.
    pub fn new(scenes: Vec<Scene>, energy: &EnergyConfig, pools: OdPools) -> Result<Arc<World>, FlightError> {
        let first =
            scenes.first().ok_or_else(|| FlightError::Empty("a world needs at least one scene".into()))?;
        let grid = first.grid;
        for (i, s) in scenes.iter().enumerate() {
            if s.grid != grid {
                return Err(FlightError::GridMismatch {
                    index: i,
                    found: Box::new(s.grid),
                    expected: Box::new(grid),
                });
            }
        }
        for (stage, pool) in pools.stages.iter().enumerate() {
            for (i, p) in pool.iter().enumerate() {
                for (what, cell) in [("origin", p.origin), ("dest", p.dest)] {
                    check_free(&scenes, &grid, cell, &format!("stage {stage} #{i} {what}"))?;
                }
            }
        }
        let model = EnergyModel::new(energy, grid.spacing);
        Ok(Arc::new(World { scenes, model, pools }))
    }

    pub fn grid(&self) -> &Grid {
        &self.scenes[0].grid
    }

    /// The actions allowed from `cell` of field `field` (bit a = action a):
    /// moves inside the grid into free cells ([`legal_action_mask`]), less
    /// those the airspeed rule forbids under "infeasible"
    /// ([`EnergyModel::forbidden_moves`]; none under the default "clamp").
    /// The env, the bindings and every rollout mask with this, so a masked
    /// move is exactly one that would end the flight.
    pub fn action_mask(&self, field: usize, cell: [usize; 3]) -> u32 {
        let scene = &self.scenes[field];
        legal_action_mask(scene, cell) & !self.model.forbidden_moves(scene, scene.grid.index(cell))
    }

    /// Checks an explicit (evaluation) pair of cells against every scene.
    ///
    /// # Errors
    /// A cell outside the grid or solid in some scene.
    pub fn check_pair(&self, origin: [usize; 3], dest: [usize; 3], what: &str) -> Result<(), FlightError> {
        check_free(&self.scenes, self.grid(), origin, &format!("{what} origin"))?;
        check_free(&self.scenes, self.grid(), dest, &format!("{what} dest"))
    }
}

fn check_free(scenes: &[Scene], grid: &Grid, cell: [usize; 3], what: &str) -> Result<(), FlightError> {
    if !(0..3).all(|a| cell[a] < grid.shape[a]) {
        return Err(FlightError::BadOdCell {
            what: what.to_owned(),
            cell,
            problem: format!("is outside the grid of shape {:?}", grid.shape),
        });
    }
    let idx = grid.index(cell);
    if let Some(s) = scenes.iter().find(|s| s.is_solid(idx)) {
        return Err(FlightError::BadOdCell {
            what: what.to_owned(),
            cell,
            problem: format!("is solid in scene `{}`", s.name),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::flight::synthetic::{synthetic_field, synthetic_solid};

    #[test]
    fn a_scaled_scene_scales_wind_and_gust_sigma_and_keeps_the_obstacles() {
        let grid = Grid { origin: [0.0; 3], spacing: [10.0; 3], shape: [12, 10, 5] };
        let solid = synthetic_solid(&grid, 0.2, 3);
        let mut field = synthetic_field(grid, solid, [6.0, -2.0], "T");
        field.k.iter_mut().enumerate().for_each(|(i, k)| *k = 0.01 * (i % 7) as f32);
        let base = Scene::new(&field);
        let s = base.scaled(2.0);
        assert_eq!(s.name, "Tx2");
        for (a, b) in base.cells.iter().zip(&s.cells) {
            assert_eq!(b.wind, a.wind.map(|c| c * 2.0));
            assert_eq!(b.gust_sigma, a.gust_sigma * 2.0);
            assert_eq!((b.obstacle_m, b.solid), (a.obstacle_m, a.solid));
        }
        assert!(base.cells.iter().any(|c| c.gust_sigma > 0.0));
        let same = base.scaled(1.0);
        assert_eq!((same.name.as_str(), same.wind.as_slice()), ("T", base.wind.as_slice()));
    }
}
