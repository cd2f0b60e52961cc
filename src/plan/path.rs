//! A planned path and its replay through THE move cost.

use crate::flight::{action_index, PathRecord};
use crate::Grid;

use super::graph::CellGraph;

/// A path from a planner: cells, the action of each move, and the per-move
/// energy/time record; totals are in-order sums (what the env adds up).
#[derive(Clone, Debug, PartialEq)]
pub struct PlannedPath {
    pub actions: Vec<usize>,
    pub record: PathRecord,
    /// Moves that needed more airspeed than V_max (priced at V_max under
    /// the default "clamp" rule; none under "infeasible").
    pub capped_moves: usize,
}

impl PlannedPath {
    /// Builds the record of a cell sequence by costing each move.
    pub fn from_cells(graph: &CellGraph<'_>, grid: &Grid, cells: Vec<usize>) -> Self {
        let mut record = PathRecord::starting_at(grid.cell(cells[0]));
        let mut actions = Vec::with_capacity(cells.len().saturating_sub(1));
        let mut capped_moves = 0;
        for w in cells.windows(2) {
            let (a, b) = (grid.cell(w[0]), grid.cell(w[1]));
            let d = [0, 1, 2].map(|i| (b[i] as i64 - a[i] as i64) as i8);
            let act = action_index(d);
            let c = graph.model.move_cost(act, graph.scene.wind_at(w[0]), graph.scene.wind_at(w[1]));
            capped_moves += usize::from(c.capped);
            record.push(b, c.energy_j, c.time_s);
            actions.push(act);
        }
        PlannedPath { actions, record, capped_moves }
    }

    pub fn energy_j(&self) -> f64 {
        self.record.total_energy_j()
    }

    pub fn time_s(&self) -> f64 {
        self.record.total_time_s()
    }
}
