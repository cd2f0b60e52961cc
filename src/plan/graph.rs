//! The implicit 26-neighbour graph of free cells: no edge list, only the
//! precomputed action offsets and THE move cost for edge weights.

use crate::flight::{move_actions, move_wind, EnergyModel, Scene, ACTION_OFFSETS};

/// Two path times closer than this are one time value: sums of the same
/// move times in another order differ by rounding only (see lexi.rs for
/// why 1e-9 s separates equal from different times).
pub const TIME_EPS_S: f64 = 1e-9;

/// What a planner minimises.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Objective {
    Energy,
    Time,
    /// `w · energy_j + (1 − w) · time_s` with `w` in [0, 1].
    Weighted(f64),
}

impl Objective {
    pub fn name(&self) -> String {
        match self {
            Objective::Energy => "energy".into(),
            Objective::Time => "time".into(),
            Objective::Weighted(w) => format!("weighted({w})"),
        }
    }
}

/// One move of the graph: action index, cell offset, flat index delta.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Edge {
    pub action: u8,
    pub d: [i8; 3],
    pub delta: isize,
}

/// The graph of one scene: grid strides, the 26 edges, and the cost model.
pub struct CellGraph<'a> {
    pub scene: &'a Scene,
    pub model: &'a EnergyModel,
    pub(crate) edges: [Edge; 26],
    pub(crate) shape: [usize; 3],
}

impl<'a> CellGraph<'a> {
    pub fn new(scene: &'a Scene, model: &'a EnergyModel) -> Self {
        let shape = scene.grid.shape;
        let (sx, sy) = (1isize, shape[0] as isize);
        let sz = (shape[0] * shape[1]) as isize;
        let mut edges = [Edge { action: 0, d: [0; 3], delta: 0 }; 26];
        for (e, a) in edges.iter_mut().zip(move_actions()) {
            let d = ACTION_OFFSETS[a];
            *e = Edge {
                action: a as u8,
                d,
                delta: d[0] as isize * sx + d[1] as isize * sy + d[2] as isize * sz,
            };
        }
        CellGraph { scene, model, edges, shape }
    }

    /// Least possible weight of each of the 26 edges under `objective` (the cheapest airspeed for
    /// energy), so a search can skip a neighbour that cannot improve before costing the move.
    pub fn edge_lower_bounds(&self, objective: Objective) -> [f64; 26] {
        self.edges.map(|e| {
            let a = e.action as usize;
            let (lo_e, t) = (self.model.min_move_energy_j(a), self.model.time_s(a));
            match objective {
                Objective::Energy => lo_e,
                Objective::Time => t,
                Objective::Weighted(w) => (w * lo_e + (1.0 - w) * t) * (1.0 - 1e-12),
            }
        })
    }

    pub fn n_cells(&self) -> usize {
        self.shape[0] * self.shape[1] * self.shape[2]
    }

    #[inline]
    pub fn is_free(&self, idx: usize) -> bool {
        !self.scene.is_solid(idx)
    }

    /// Calls `f(action, neighbour)` for every free neighbour of `idx`
    /// (reverse: every free cell that reaches `idx` in one move, with the
    /// action that does it).
    #[inline(always)]
    pub(crate) fn for_each_neighbour(&self, idx: usize, reverse: bool, mut f: impl FnMut(usize, usize)) {
        let nx = self.shape[0];
        let ny = self.shape[1];
        let c = [idx % nx, (idx / nx) % ny, idx / (nx * ny)];
        let interior = (0..3).all(|a| c[a] >= 1 && c[a] + 1 < self.shape[a]);
        let solid = self.scene.solid();
        for e in &self.edges {
            if !interior {
                let s: i8 = if reverse { -1 } else { 1 };
                let inside = (0..3).all(|a| {
                    let v = c[a] as isize + (s * e.d[a]) as isize;
                    v >= 0 && (v as usize) < self.shape[a]
                });
                if !inside {
                    continue;
                }
            }
            let n = idx.wrapping_add_signed(if reverse { -e.delta } else { e.delta });
            if solid[n] == 0 {
                f(e.action as usize, n);
            }
        }
    }

    /// (energy J, time s) of action `a` from `from` to `to`; both infinite
    /// for a move the airspeed rule forbids.
    #[inline(always)]
    pub fn edge_cost(&self, a: usize, from: usize, to: usize) -> (f64, f64) {
        let c = self.model.move_cost(a, self.scene.wind_at(from), self.scene.wind_at(to));
        if self.model.allows(&c) {
            (c.energy_j, c.time_s)
        } else {
            (f64::INFINITY, f64::INFINITY)
        }
    }

    #[inline(always)]
    pub fn weight(&self, obj: Objective, a: usize, from: usize, to: usize) -> f64 {
        self.weight_in(obj, a, self.scene.wind_at(from), self.scene.wind_at(to))
    }

    /// [`CellGraph::weight`] from the winds of both cells.
    #[inline(always)]
    /// Infinite for a move the airspeed rule forbids (no search relaxes it).
    pub fn weight_in(&self, obj: Objective, a: usize, wind_from: [f32; 3], wind_to: [f32; 3]) -> f64 {
        self.weight_from(obj, a, wind_from.map(f64::from), wind_to)
    }

    /// [`CellGraph::weight_in`] with one cell's wind already widened to f64
    /// ([`move_wind`]: either cell may be the widened one), so a search
    /// widens a settled node's wind once instead of once per edge.
    #[inline(always)]
    pub(crate) fn weight_from(
        &self,
        obj: Objective,
        a: usize,
        wind_from: [f64; 3],
        wind_to: [f32; 3],
    ) -> f64 {
        if matches!(obj, Objective::Time) && !self.model.time_depends_on_wind() {
            return self.model.time_s(a);
        }
        let c = self.model.move_cost_in_wind(a, move_wind(wind_from, wind_to));
        if !self.model.allows(&c) {
            return f64::INFINITY;
        }
        match obj {
            Objective::Time => c.time_s,
            Objective::Energy => c.energy_j,
            Objective::Weighted(w) => w * c.energy_j + (1.0 - w) * c.time_s,
        }
    }
}
