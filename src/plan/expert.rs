//! The optimal next move from any cell towards one destination: the
//! cost-to-go of a reverse Dijkstra, then per cell the move minimising
//! move weight + cost-to-go of where it lands. Labels for imitation
//! learning (pipeline/teevtol_train/expert.py, DAgger) at states no single
//! optimal path visits.

use super::dijkstra::dijkstra;
use super::graph::{CellGraph, Objective};

/// Cost from every cell to one destination, for [`CostToGo::best_move`].
pub struct CostToGo {
    pub dest: usize,
    pub objective: Objective,
    /// INFINITY where the destination cannot be reached (or the cell is solid).
    pub dist: Vec<f64>,
}

impl CostToGo {
    pub fn new(graph: &CellGraph<'_>, objective: Objective, dest: usize) -> Self {
        let sp = dijkstra(graph, objective, dest, None, true);
        CostToGo { dest, objective, dist: sp.dist }
    }

    /// The action of an optimal first move from `cell` (the lowest action
    /// index among equally good ones), or `None` at the destination itself
    /// or where it cannot be reached.
    pub fn best_move(&self, graph: &CellGraph<'_>, cell: usize) -> Option<usize> {
        if cell == self.dest || !self.dist[cell].is_finite() {
            return None;
        }
        let mut best: Option<(f64, usize)> = None;
        graph.for_each_neighbour(cell, false, |a, n| {
            let c = graph.weight(self.objective, a, cell, n) + self.dist[n];
            if c.is_finite() && best.is_none_or(|(b, ba)| c < b || (c == b && a < ba)) {
                best = Some((c, a));
            }
        });
        best.map(|(_, a)| a)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::flight::synthetic::{synthetic_world, SyntheticSpec};
    use crate::flight::{EnergyConfig, ACTION_OFFSETS};

    #[test]
    fn following_best_moves_costs_the_optimum() {
        let spec = SyntheticSpec { wind_m_s: [9.0, -3.0], building_cover: 0.2, ..Default::default() };
        let world = synthetic_world(&spec, &EnergyConfig::default());
        let g = CellGraph::new(&world.scenes[0], &world.model);
        let grid = world.grid();
        for obj in [Objective::Energy, Objective::Time] {
            for pair in world.pools.stages[2].iter().take(5) {
                let (o, d) = (grid.index(pair.origin), grid.index(pair.dest));
                let ctg = CostToGo::new(&g, obj, d);
                let (mut cell, mut cost, mut moves) = (o, 0.0, 0);
                while let Some(a) = ctg.best_move(&g, cell) {
                    let c = grid.cell(cell);
                    let n =
                        grid.index([0, 1, 2].map(|i| (c[i] as i64 + ACTION_OFFSETS[a][i] as i64) as usize));
                    cost += g.weight(obj, a, cell, n);
                    cell = n;
                    moves += 1;
                    assert!(moves < 10_000, "best moves must not loop");
                }
                assert_eq!(cell, d, "{obj:?}: the best moves reach the destination");
                assert!(
                    (cost - ctg.dist[o]).abs() <= 1e-9 * cost.max(1.0),
                    "{obj:?}: {cost} vs {}",
                    ctg.dist[o]
                );
                assert_eq!(ctg.best_move(&g, d), None);
            }
        }
    }
}
