//! A flown or planned path: cells with the cost of each move.

use serde::{Deserialize, Serialize};

/// Cells visited (origin first) and the energy/time of each move between
/// consecutive cells (a hover repeats the cell). `energy_j.len() ==
/// cells.len() - 1`. Totals are the in-order sums, the same additions the
/// environment and the planners make, so they agree exactly.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PathRecord {
    pub cells: Vec<[usize; 3]>,
    pub energy_j: Vec<f64>,
    pub time_s: Vec<f64>,
}

impl PathRecord {
    pub fn starting_at(cell: [usize; 3]) -> Self {
        PathRecord { cells: vec![cell], energy_j: Vec::new(), time_s: Vec::new() }
    }

    pub fn push(&mut self, cell: [usize; 3], energy_j: f64, time_s: f64) {
        self.cells.push(cell);
        self.energy_j.push(energy_j);
        self.time_s.push(time_s);
    }

    pub fn n_moves(&self) -> usize {
        self.energy_j.len()
    }

    pub fn total_energy_j(&self) -> f64 {
        self.energy_j.iter().fold(0.0, |s, e| s + e)
    }

    pub fn total_time_s(&self) -> f64 {
        self.time_s.iter().fold(0.0, |s, t| s + t)
    }
}
