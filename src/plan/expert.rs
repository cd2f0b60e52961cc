//! The optimal next move from any cell towards one destination: the
//! cost-to-go of a reverse Dijkstra, then per cell the move minimising
//! move weight + cost-to-go of where it lands. Labels for imitation
//! learning (pipeline/teevtol_train/expert.py, DAgger) at states no single
//! optimal path visits.

use super::dijkstra::dijkstra;
use super::graph::{CellGraph, Objective};
use crate::flight::N_ACTIONS;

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

    /// How much worse than the best each action is from `cell`: per action
    /// (move weight + cost-to-go where it lands) minus the best such sum,
    /// INFINITY for an action that is illegal or leads nowhere; and the
    /// cheapest legal move's own weight (a scale for the regrets). `None`
    /// where [`CostToGo::best_move`] is. Soft labels for imitation: a
    /// near-tie costs nothing, a long detour a lot, which hard labels of the
    /// best move alone cannot say.
    pub fn regrets(&self, graph: &CellGraph<'_>, cell: usize) -> Option<([f64; N_ACTIONS], f64)> {
        if cell == self.dest || !self.dist[cell].is_finite() {
            return None;
        }
        let mut q = [f64::INFINITY; N_ACTIONS];
        let mut cheapest = f64::INFINITY;
        graph.for_each_neighbour(cell, false, |a, n| {
            let w = graph.weight(self.objective, a, cell, n);
            q[a] = w + self.dist[n];
            cheapest = cheapest.min(w);
        });
        let best = q.iter().copied().fold(f64::INFINITY, f64::min);
        best.is_finite().then(|| (q.map(|v| v - best), cheapest))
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

    /// The regrets are zero at the best move, each one the action's weight
    /// plus the cost-to-go where it lands minus the cell's own cost-to-go,
    /// infinite for moves out of the grid or into buildings; the scale is
    /// the cheapest move's weight.
    #[test]
    fn regrets_measure_each_move_against_the_cost_to_go() {
        let spec = SyntheticSpec { wind_m_s: [9.0, -3.0], building_cover: 0.2, ..Default::default() };
        let world = synthetic_world(&spec, &EnergyConfig::default());
        let g = CellGraph::new(&world.scenes[0], &world.model);
        let grid = world.grid();
        let (mut finite, mut infinite) = (0, 0);
        for obj in [Objective::Energy, Objective::Weighted(1e-3)] {
            let pair = &world.pools.stages[2][0];
            let d = grid.index(pair.dest);
            let ctg = CostToGo::new(&g, obj, d);
            assert!(ctg.regrets(&g, d).is_none());
            for cell in (0..grid.n_cells()).step_by(7).filter(|&c| ctg.dist[c].is_finite() && c != d) {
                let (r, cheapest) = ctg.regrets(&g, cell).expect("a reachable cell has regrets");
                let best = ctg.best_move(&g, cell).unwrap();
                assert_eq!(r[best], 0.0);
                let c = grid.cell(cell);
                let mut least = f64::INFINITY;
                for (a, off) in ACTION_OFFSETS.iter().enumerate() {
                    let n = [0, 1, 2].map(|i| c[i] as i64 + off[i] as i64);
                    let free = a != crate::flight::STAY_ACTION
                        && grid.contains(n)
                        && !world.scenes[0].is_solid(grid.index(n.map(|x| x as usize)));
                    if !free {
                        assert_eq!(r[a], f64::INFINITY, "action {a}");
                        infinite += 1;
                        continue;
                    }
                    let n = grid.index(n.map(|x| x as usize));
                    let w = g.weight(obj, a, cell, n);
                    least = least.min(w);
                    let want = w + ctg.dist[n] - ctg.dist[cell];
                    assert!(r[a] >= 0.0);
                    if want.is_finite() {
                        assert!((r[a] - want).abs() <= 1e-9 * ctg.dist[cell].max(1.0), "action {a}");
                        finite += 1;
                    }
                }
                assert_eq!(cheapest, least);
            }
        }
        assert!(finite > 1000 && infinite > 100, "{finite} finite, {infinite} infinite regrets");
    }
}
