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
}

impl PlannedPath {
    /// Builds the record of a cell sequence by costing each move.
    pub fn from_cells(graph: &CellGraph<'_>, grid: &Grid, cells: Vec<usize>) -> Self {
        let mut record = PathRecord::starting_at(grid.cell(cells[0]));
        let mut actions = Vec::with_capacity(cells.len().saturating_sub(1));
        for w in cells.windows(2) {
            let (a, b) = (grid.cell(w[0]), grid.cell(w[1]));
            let d = [0, 1, 2].map(|i| (b[i] as i64 - a[i] as i64) as i8);
            let act = action_index(d);
            let (e, t) = graph.edge_cost(act, w[0], w[1]);
            record.push(b, e, t);
            actions.push(act);
        }
        PlannedPath { actions, record }
    }

    pub fn energy_j(&self) -> f64 {
        self.record.total_energy_j()
    }

    pub fn time_s(&self) -> f64 {
        self.record.total_time_s()
    }
}
