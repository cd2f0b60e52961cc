//! OD pools (near / mid / far), the stage-training sampler with promotion on
//! the rolling success rate, and the per-pair best-cost table of the reward
//! shaping.

use std::collections::VecDeque;

use rand::Rng;

use super::config::CurriculumConfig;
use crate::city::{OdClass, OdPair};

/// Stage names in order: the OD classes (`city::OdClass`), stage i = class i.
pub const STAGE_NAMES: [&str; 3] = [OdClass::Near.name(), OdClass::Mid.name(), OdClass::Far.name()];

/// Training OD pairs by distance class (stage i = `OdClass::ALL[i]`):
/// `city::OdSet`'s pools.
#[derive(Clone, Debug, Default)]
pub struct OdPools {
    pub stages: [Vec<OdPair>; 3],
}

impl OdPools {
    /// Number of pairs over all stages.
    pub fn len(&self) -> usize {
        self.stages.iter().map(Vec::len).sum()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Flat id of pair `i` of `stage` (stages concatenated).
    pub fn flat_id(&self, stage: usize, i: usize) -> usize {
        self.stages[..stage].iter().map(Vec::len).sum::<usize>() + i
    }
}

/// An episode's two cells and where they came from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct OdDraw {
    pub stage: u8,
    /// Flat pair id ([`OdPools::flat_id`]), or `u32::MAX` for explicit pairs.
    pub pair_id: u32,
    pub origin: [usize; 3],
    pub dest: [usize; 3],
}

impl OdDraw {
    /// An explicit pair of cells (not from the pools: no shaping).
    pub fn explicit(origin: [usize; 3], dest: [usize; 3]) -> Self {
        OdDraw { stage: 0, pair_id: u32::MAX, origin, dest }
    }
}

/// Stage-training state: the current stage and the rolling success window
/// of that stage.
#[derive(Clone, Debug)]
pub struct Curriculum {
    config: CurriculumConfig,
    stage: usize,
    recent: VecDeque<bool>,
    promotions: u32,
}

impl Curriculum {
    pub fn new(config: &CurriculumConfig, pools: &OdPools) -> Self {
        let mut c = Curriculum {
            config: config.clone(),
            stage: 0,
            recent: VecDeque::with_capacity(config.window),
            promotions: 0,
        };
        c.set_stage(config.start_stage, pools);
        c
    }

    pub fn stage(&self) -> usize {
        self.stage
    }

    pub fn promotions(&self) -> u32 {
        self.promotions
    }

    /// Moves to `stage` (clamped to the last non-empty stage) and clears the window.
    pub fn set_stage(&mut self, stage: usize, pools: &OdPools) {
        let last_nonempty = (0..3).rev().find(|&s| !pools.stages[s].is_empty()).unwrap_or(0);
        let mut s = stage.min(2);
        while s < 2 && pools.stages[s].is_empty() {
            s += 1;
        }
        self.stage = s.min(last_nonempty);
        self.recent.clear();
    }

    /// Rolling success rate of the current stage, `None` before any episode.
    pub fn success_rate(&self) -> Option<f64> {
        if self.recent.is_empty() {
            None
        } else {
            Some(self.recent.iter().filter(|&&s| s).count() as f64 / self.recent.len() as f64)
        }
    }

    /// Episodes in the window.
    pub fn window_len(&self) -> usize {
        self.recent.len()
    }

    /// Records the end of an episode drawn from `stage`; returns true when
    /// this promoted the curriculum to the next stage. Episodes of another
    /// stage (started before a promotion) do not count.
    pub fn record(&mut self, stage: usize, success: bool, pools: &OdPools) -> bool {
        if !self.config.enabled || stage != self.stage {
            return false;
        }
        if self.recent.len() == self.config.window {
            self.recent.pop_front();
        }
        self.recent.push_back(success);
        let full = self.recent.len() == self.config.window;
        if full && self.stage < 2 && self.success_rate().unwrap_or(0.0) >= self.config.promote_threshold {
            let before = self.stage;
            self.set_stage(self.stage + 1, pools);
            if self.stage != before {
                self.promotions += 1;
                return true;
            }
        }
        false
    }

    /// Draws a pair: from the current stage with stage training, else
    /// uniformly over all pairs. `None` when the pools are empty.
    pub fn draw<R: Rng>(&self, pools: &OdPools, rng: &mut R) -> Option<OdDraw> {
        let (stage, i) = if self.config.enabled {
            let pool = &pools.stages[self.stage];
            if pool.is_empty() {
                return None;
            }
            (self.stage, rng.random_range(0..pool.len()))
        } else {
            let n = pools.len();
            if n == 0 {
                return None;
            }
            let mut i = rng.random_range(0..n);
            let mut s = 0;
            while i >= pools.stages[s].len() {
                i -= pools.stages[s].len();
                s += 1;
            }
            (s, i)
        };
        let pair = &pools.stages[stage][i];
        Some(OdDraw {
            stage: stage as u8,
            pair_id: pools.flat_id(stage, i) as u32,
            origin: pair.origin,
            dest: pair.dest,
        })
    }
}

/// Best strategy cost so far per (field, pair), NaN before the first success.
#[derive(Clone, Debug)]
pub struct ShapingTable {
    n_pairs: usize,
    best: Vec<f64>,
}

impl ShapingTable {
    pub fn new(n_fields: usize, n_pairs: usize) -> Self {
        ShapingTable { n_pairs, best: vec![f64::NAN; n_fields * n_pairs] }
    }

    /// Shaping bonus κ·(C_best − C) for a success of cost `cost`, 0 on the
    /// first success of the pair; updates the best.
    pub fn on_success(&mut self, field: usize, pair_id: usize, cost: f64, kappa: f64) -> f64 {
        let slot = &mut self.best[field * self.n_pairs + pair_id];
        if slot.is_nan() {
            *slot = cost;
            return 0.0;
        }
        let bonus = kappa * (*slot - cost);
        if cost < *slot {
            *slot = cost;
        }
        bonus
    }

    pub fn best(&self, field: usize, pair_id: usize) -> Option<f64> {
        let b = self.best[field * self.n_pairs + pair_id];
        (!b.is_nan()).then_some(b)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn pools() -> OdPools {
        let g = crate::Grid { origin: [0.0; 3], spacing: [1.0; 3], shape: [8, 2, 1] };
        let p = |c: OdClass, a: usize| OdPair::on_grid(&g, format!("p{a}"), c, [a, 0, 0], [a, 1, 0]);
        let (n, m, f) = (OdClass::Near, OdClass::Mid, OdClass::Far);
        OdPools { stages: [vec![p(n, 0), p(n, 1)], vec![p(m, 2)], vec![p(f, 3), p(f, 4), p(f, 5)]] }
    }

    #[test]
    fn promotes_only_on_a_full_window_above_threshold() {
        let cfg = CurriculumConfig { enabled: true, start_stage: 0, promote_threshold: 0.75, window: 4 };
        let pools = pools();
        let mut c = Curriculum::new(&cfg, &pools);
        assert!(!c.record(0, true, &pools));
        assert!(!c.record(0, true, &pools));
        assert!(!c.record(0, false, &pools));
        assert!(c.record(0, true, &pools), "3/4 = 0.75 reaches the threshold");
        assert_eq!(c.stage(), 1);
        assert_eq!(c.window_len(), 0);
        assert!(!c.record(0, true, &pools), "late episodes of the old stage are ignored");
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        for _ in 0..10 {
            assert_eq!(c.draw(&pools, &mut rng).unwrap().origin[0], 2);
        }
    }

    #[test]
    fn shaping_starts_at_the_second_success() {
        let mut t = ShapingTable::new(2, 3);
        assert_eq!(t.on_success(1, 2, 100.0, 0.5), 0.0);
        assert_eq!(t.on_success(1, 2, 90.0, 0.5), 5.0);
        assert_eq!(t.on_success(1, 2, 95.0, 0.5), -2.5);
        assert_eq!(t.best(1, 2), Some(90.0));
        assert_eq!(t.best(0, 2), None);
    }
}
