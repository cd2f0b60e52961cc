//! The 27 actions `{-1, 0, 1}^3` and their index encoding
//! `a = (ax + 1) * 9 + (ay + 1) * 3 + (az + 1)`, and the mask of the
//! actions that are legal in a cell (the policy side applies it; the step
//! rule itself still ends an episode on an illegal move).

use super::scene::Scene;

/// Number of discrete actions.
pub const N_ACTIONS: usize = 27;

/// Index of the stay (hover) action `(0, 0, 0)`.
pub const STAY_ACTION: usize = 13;

/// Cell offset `(ax, ay, az)` of every action, in index order.
pub const ACTION_OFFSETS: [[i8; 3]; N_ACTIONS] = {
    let mut out = [[0i8; 3]; N_ACTIONS];
    let mut a = 0;
    while a < N_ACTIONS {
        out[a] = [(a / 9) as i8 - 1, ((a / 3) % 3) as i8 - 1, (a % 3) as i8 - 1];
        a += 1;
    }
    out
};

/// Action index of offset `d` (each component in -1..=1).
#[inline]
pub const fn action_index(d: [i8; 3]) -> usize {
    ((d[0] + 1) as usize) * 9 + ((d[1] + 1) as usize) * 3 + (d[2] + 1) as usize
}

/// The offset of action `a`, or `None` when `a >= N_ACTIONS`.
#[inline]
pub fn action_offset(a: usize) -> Option<[i8; 3]> {
    ACTION_OFFSETS.get(a).copied()
}

/// The 26 move actions (every action but stay), in index order.
pub fn move_actions() -> impl Iterator<Item = usize> {
    (0..N_ACTIONS).filter(|&a| a != STAY_ACTION)
}

/// Mask with every action legal.
pub const ALL_ACTIONS_MASK: u32 = (1 << N_ACTIONS) - 1;

/// Bit `a` set iff action `a` from `cell` lands inside the grid on a free
/// cell: exactly the moves the step rule does not end as out-of-bounds or
/// collision. Stay (13) is always set, so a mask is never empty (even in a
/// solid cell, which no episode occupies).
#[inline]
pub fn legal_action_mask(scene: &Scene, cell: [usize; 3]) -> u32 {
    let shape = scene.grid.shape;
    let mut mask = 1u32 << STAY_ACTION;
    for (a, d) in ACTION_OFFSETS.iter().enumerate() {
        if a == STAY_ACTION {
            continue;
        }
        let mut t = [0usize; 3];
        let mut inside = true;
        for (((ti, &c), &o), &n) in t.iter_mut().zip(&cell).zip(d).zip(&shape) {
            let v = c as i64 + o as i64;
            inside &= v >= 0 && v < n as i64;
            *ti = v.max(0) as usize;
        }
        if inside && !scene.is_solid(scene.grid.index(t)) {
            mask |= 1 << a;
        }
    }
    mask
}

/// Writes `mask` as 27 bytes (1 = legal) into `out[..27]`.
#[inline]
pub fn write_mask_bytes(mask: u32, out: &mut [u8]) {
    for (a, o) in out[..N_ACTIONS].iter_mut().enumerate() {
        *o = ((mask >> a) & 1) as u8;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn encoding_round_trips_and_matches_the_design_formula() {
        for (a, d) in ACTION_OFFSETS.iter().enumerate() {
            assert_eq!(action_index(*d), a);
        }
        assert_eq!(ACTION_OFFSETS[STAY_ACTION], [0, 0, 0]);
        assert_eq!(action_index([1, 0, 0]), 22);
        assert_eq!(action_index([-1, -1, -1]), 0);
        assert_eq!(move_actions().count(), 26);
        assert_eq!(action_offset(27), None);
    }

    use std::sync::Arc;

    use crate::flight::synthetic::{synthetic_world, SyntheticSpec};
    use crate::flight::{
        BatchEnv, EnergyConfig, EnvConfig, EvalEpisode, FlightEnv, OdPools, StepBuffers, Termination, World,
    };

    /// Ground truth by stepping: for every cell and action, does the env
    /// end the move as a collision, out of bounds or (under "infeasible")
    /// beyond V_max? Flies one evaluation batch per action over all `cells`
    /// and compares with the mask, both from [`World::action_mask`] and from
    /// `BatchEnv::action_masks_into`.
    fn check_masks_against_the_step_rule(world: &Arc<World>, field: usize, cells: &[[usize; 3]]) -> usize {
        let scene = &world.scenes[field];
        let dest = cells[0];
        let episodes: Vec<EvalEpisode> =
            cells.iter().map(|&c| EvalEpisode { field, origin: c, dest }).collect();
        let cfg = EnvConfig::default();
        let mut masks = vec![0u8; cells.len() * N_ACTIONS];
        BatchEnv::evaluation(world.clone(), &cfg, &episodes).unwrap().action_masks_into(&mut masks).unwrap();
        let mut illegal = 0;
        for a in 0..N_ACTIONS {
            let mut env = BatchEnv::evaluation(world.clone(), &cfg, &episodes).unwrap();
            let mut out = StepBuffers::new(cells.len());
            env.step(&vec![a as i64; cells.len()], &mut out).unwrap();
            for (i, &c) in cells.iter().enumerate() {
                let ended = out.terminated[i] || out.truncated[i];
                let cause = if ended { env.last_info(i).cause } else { Termination::Running };
                let stepped_legal = !matches!(
                    cause,
                    Termination::Collision | Termination::OutOfBounds | Termination::AirspeedLimit
                );
                let bit = (world.action_mask(field, c) >> a) & 1 == 1;
                if (legal_action_mask(scene, c) >> a) & 1 == 0 {
                    assert!(!bit, "cell {c:?} action {a}: the airspeed rule never frees a blocked move");
                }
                assert_eq!(bit, stepped_legal, "cell {c:?} action {a}: mask {bit}, step ended {cause:?}");
                assert_eq!(masks[i * N_ACTIONS + a] == 1, bit, "batch mask of cell {c:?} action {a}");
                illegal += usize::from(!bit);
            }
        }
        illegal
    }

    #[test]
    fn mask_equals_the_step_rule_on_every_free_cell_of_a_synthetic_scene() {
        let spec = SyntheticSpec { n_fields: 2, building_cover: 0.25, ..Default::default() };
        let world = synthetic_world(&spec, &EnergyConfig::default());
        let grid = *world.grid();
        let free: Vec<[usize; 3]> =
            (0..grid.n_cells()).filter(|&i| !world.scenes[0].is_solid(i)).map(|i| grid.cell(i)).collect();
        assert!(free.len() > 1000);
        let illegal = check_masks_against_the_step_rule(&world, 1, &free);
        // The ground, the domain faces and the boxes make many moves illegal.
        assert!(illegal > free.len() * 5, "only {illegal} illegal moves");
        for &c in &free {
            assert!((legal_action_mask(&world.scenes[0], c) >> STAY_ACTION) & 1 == 1);
        }
    }

    #[test]
    fn under_infeasible_the_mask_also_removes_exactly_the_moves_beyond_v_max() {
        use crate::flight::AirspeedLimit;
        // A wind near V_max: some moves into it need more airspeed than V_max.
        let energy = EnergyConfig { airspeed_limit: AirspeedLimit::Infeasible, ..EnergyConfig::default() };
        let spec = SyntheticSpec {
            n_fields: 2,
            building_cover: 0.15,
            wind_m_s: [energy.airspeed_max_m_s as f32 - 2.0, 0.0],
            ..Default::default()
        };
        let world = synthetic_world(&spec, &energy);
        let clamp = synthetic_world(&spec, &EnergyConfig::default());
        let grid = *world.grid();
        let free: Vec<[usize; 3]> =
            (0..grid.n_cells()).filter(|&i| !world.scenes[0].is_solid(i)).map(|i| grid.cell(i)).collect();
        check_masks_against_the_step_rule(&world, 1, &free);
        let forbidden: u32 =
            free.iter().map(|&c| (clamp.action_mask(1, c) & !world.action_mask(1, c)).count_ones()).sum();
        assert!(forbidden > 0, "the test wind forbids no move; raise it");
        // Under "clamp" the mask is the scene's alone.
        for &c in &free {
            assert_eq!(clamp.action_mask(1, c), legal_action_mask(&clamp.scenes[1], c));
        }
    }

    #[test]
    fn single_env_mask_follows_the_episode() {
        let world = synthetic_world(&SyntheticSpec::default(), &EnergyConfig::default());
        let mut env = FlightEnv::new(world.clone(), &EnvConfig::default(), 3);
        for _ in 0..20 {
            env.reset(None);
            let (field, origin, _) = env.current();
            assert_eq!(env.action_mask(), legal_action_mask(&world.scenes[field], origin));
            // Fly legal moves only: never a collision or out-of-bounds end.
            for step in 0..30usize {
                let mask = env.action_mask();
                let legal: Vec<usize> = (0..N_ACTIONS).filter(|&a| (mask >> a) & 1 == 1).collect();
                let t = env.step(legal[(step * 7 + 3) % legal.len()] as i64).unwrap();
                if let Some(info) = t.info {
                    assert!(!matches!(info.cause, Termination::Collision | Termination::OutOfBounds));
                    break;
                }
            }
        }
    }

    #[test]
    fn mask_equals_the_step_rule_on_a_sample_of_the_shipped_grid() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/winds/D000-S08.h5");
        let field = crate::wind::read_asset(&path).unwrap();
        let scene = Scene::new(&field);
        let grid = scene.grid;
        let world = World::new(vec![scene], &EnergyConfig::default(), OdPools::default()).unwrap();
        // Every free cell of the lowest three layers (where the shipped
        // policies crashed) plus every 7th free cell above.
        let cells: Vec<[usize; 3]> = (0..grid.n_cells())
            .filter(|&i| !world.scenes[0].is_solid(i))
            .map(|i| grid.cell(i))
            .enumerate()
            .filter(|(n, c)| c[2] < 3 || n % 7 == 0)
            .map(|(_, c)| c)
            .collect();
        assert!(cells.len() > 20_000, "{} cells", cells.len());
        let illegal = check_masks_against_the_step_rule(&world, 0, &cells);
        assert!(illegal > cells.len(), "only {illegal} illegal moves");
    }
}
