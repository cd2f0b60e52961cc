//! THE observation layouts as named ranges, their names and their bounds.
//! Every other place (the step rule, the ONNX contract, the bindings, the
//! crash analysis) takes offsets from here.
//!
//! - Version 1 (DESIGN.md order): 22 raw floats, the wind at the current
//!   cell only.
//! - Version 2: version 1 unchanged as its first 22 entries, then per action
//!   (in [`super::ACTION_OFFSETS`] order, stay included) the energy that
//!   move would cost in the steady field and whether it is legal, then the
//!   previous move. Version 1 showed the wind where the aircraft is but not
//!   where a move goes; the energy-optimal choice depends on both (the
//!   crash and gap analysis in `assets/policies/README.md`). Because
//!   version 1 is a prefix, an env writing version 2 serves a version-1
//!   policy with the first 22 columns of each row.
//! - Version 3: version 2 unchanged as its first 79 entries, then per
//!   action the mean energy per move of flying it straight 2, 4 and 8 moves
//!   ahead (a move that the grid, a building or the airspeed rule stops
//!   counts as the largest move energy), and how many of those 8 moves are
//!   possible. Version 2 showed one move ahead; the energy optimum in strong
//!   wind follows weak-wind corridors (street canyons, lee of blocks) that
//!   one move does not reveal.
//! - Version 4: version 3 unchanged as its first 187 entries, then for each
//!   of the 8 horizontal moves and each of the lowest 10 cell layers, the
//!   mean energy per move of flying that move 16 times at that layer from
//!   the column of the current cell, and how many of the 16 are possible.
//!   Version 3 looked along the moves from the current cell only; the
//!   energy optimum picks a layer (in strong wind a quarter to a half of its
//!   cells lie in the ground layer) and a street for 10-20 cells, and the
//!   gap grew with the wind speed (4 % at 4 m/s, 22 % at 20 m/s): a vertical
//!   profile of the energy ahead shows which layer to fly in.

use std::ops::Range;

use super::scene::World;

/// Current cell index `cx, cy, cz`.
pub const CELL: Range<usize> = 0..3;
/// Destination cell index `dx_, dy_, dz_`.
pub const DEST: Range<usize> = 3..6;
/// Distances (m) to the nearest solid cell face or domain boundary along
/// +x, −x, +y, −y, +z, −z (`d_front, d_back, d_left, d_right, d_up, d_down`).
pub const OBSTACLE: Range<usize> = 6..12;
/// Cell-centre position `px, py, pz` (m).
pub const POSITION: Range<usize> = 12..15;
/// Wind `u, v, w` at the cell (m/s, the steady field).
pub const WIND: Range<usize> = 15..18;
/// Remaining battery fraction `E_rem`.
pub const ENERGY_REMAINING: usize = 18;
/// Energy of the last three moves `E_t, E_t−1, E_t−2` (kJ, newest first).
pub const ENERGY_HISTORY: Range<usize> = 19..22;

/// Observation length of version 1.
pub const OBS_DIM: usize = ENERGY_HISTORY.end;

/// Version 2: energy (kJ, steady field, [`super::EnergyModel::move_cost`])
/// of each of the 27 actions from the current cell; an illegal action
/// (out of the grid, into a solid cell, or forbidden by the airspeed rule)
/// shows the largest move energy the model can charge, so it never looks cheap.
pub const MOVE_ENERGY: Range<usize> = 22..49;
/// Version 2: 1 for each action [`super::World::action_mask`] allows, else 0.
pub const MOVE_LEGAL: Range<usize> = 49..76;
/// Version 2: the cell offset (dx, dy, dz in −1..=1) of the previous move;
/// 0 before the first and after a hover.
pub const LAST_MOVE: Range<usize> = 76..79;

/// Observation length of version 2.
pub const OBS_DIM_V2: usize = LAST_MOVE.end;

/// Version 3: look-ahead lengths (moves) of [`RAY_ENERGY`], shortest first.
pub const RAY_HORIZONS: [usize; 3] = [2, 4, 8];
/// Version 3: the longest look-ahead, also [`RAY_FREE`]'s upper bound.
pub const RAY_LEN: usize = RAY_HORIZONS[RAY_HORIZONS.len() - 1];
/// Version 3: per horizon h of [`RAY_HORIZONS`] (horizon-major, then
/// action), the mean energy per move (kJ) of repeating the action h times
/// from the current cell; from the first move the grid, a solid cell or the
/// airspeed rule stops on, each remaining move counts as the largest move
/// energy. Stay: the hover energy.
pub const RAY_ENERGY: Range<usize> = OBS_DIM_V2..OBS_DIM_V2 + RAY_HORIZONS.len() * super::N_ACTIONS;
/// Version 3: per action, how many of [`RAY_LEN`] repeated moves are
/// possible before the first stopped one (stay: [`RAY_LEN`]).
pub const RAY_FREE: Range<usize> = RAY_ENERGY.end..RAY_ENERGY.end + super::N_ACTIONS;

/// Observation length of version 3.
pub const OBS_DIM_V3: usize = RAY_FREE.end;

/// Version 4: the horizontal move actions the profile looks along, in
/// [`super::ACTION_OFFSETS`] order (every offset with dz = 0 but the stay).
pub const PROFILE_ACTIONS: [usize; 8] = [1, 4, 7, 10, 16, 19, 22, 25];
/// Version 4: the cell layers profiled, counted from the ground (layer k is
/// the k-th layer of cells; on a grid with fewer layers the missing ones
/// show as blocked).
pub const PROFILE_LAYERS: usize = 10;
/// Version 4: moves per profile ray.
pub const PROFILE_LEN: usize = 16;
/// Version 4: per profile action (outer, [`PROFILE_ACTIONS`] order) and
/// layer k (inner), the mean energy per move (kJ) of repeating the action
/// [`PROFILE_LEN`] times from the cell at layer k above or below the
/// current one; stopped moves as in [`RAY_ENERGY`], and all of them when
/// that start cell is solid or outside the grid.
pub const PROFILE_ENERGY: Range<usize> = OBS_DIM_V3..OBS_DIM_V3 + PROFILE_ACTIONS.len() * PROFILE_LAYERS;
/// Version 4: per profile action and layer, how many of the
/// [`PROFILE_LEN`] moves are possible (0 from a solid start cell).
pub const PROFILE_FREE: Range<usize> =
    PROFILE_ENERGY.end..PROFILE_ENERGY.end + PROFILE_ACTIONS.len() * PROFILE_LAYERS;

/// Observation length of version 4.
pub const OBS_DIM_V4: usize = PROFILE_FREE.end;

/// The longest layout (buffers sized for any version).
pub const OBS_DIM_MAX: usize = OBS_DIM_V4;

/// Every layout version this build writes and reads.
pub const OBS_VERSIONS: [u32; 4] = [1, 2, 3, 4];

/// Length of layout `version`, or `None` for an unknown version.
pub const fn obs_dim(version: u32) -> Option<usize> {
    match version {
        1 => Some(OBS_DIM),
        2 => Some(OBS_DIM_V2),
        3 => Some(OBS_DIM_V3),
        4 => Some(OBS_DIM_V4),
        _ => None,
    }
}

/// The layout version whose length is `width`, or `None`.
pub const fn version_of_width(width: usize) -> Option<u32> {
    match width {
        OBS_DIM => Some(1),
        OBS_DIM_V2 => Some(2),
        OBS_DIM_V3 => Some(3),
        OBS_DIM_V4 => Some(4),
        _ => None,
    }
}

/// Version 2's ranges after version 1's, in order.
pub const OBS_RANGES_V2_EXTRA: [(&str, Range<usize>); 3] =
    [("move_energy", MOVE_ENERGY), ("move_legal", MOVE_LEGAL), ("last_move", LAST_MOVE)];

/// Version 3's ranges after version 2's, in order.
pub const OBS_RANGES_V3_EXTRA: [(&str, Range<usize>); 2] =
    [("ray_energy", RAY_ENERGY), ("ray_free", RAY_FREE)];

/// Version 4's ranges after version 3's, in order.
pub const OBS_RANGES_V4_EXTRA: [(&str, Range<usize>); 2] =
    [("profile_energy", PROFILE_ENERGY), ("profile_free", PROFILE_FREE)];

/// Every named range of layout `version` in order (version 1's, then for
/// version 2 [`OBS_RANGES_V2_EXTRA`], for version 3 also
/// [`OBS_RANGES_V3_EXTRA`], for version 4 also [`OBS_RANGES_V4_EXTRA`]).
pub fn obs_ranges(version: u32) -> Vec<(&'static str, Range<usize>)> {
    let mut r = OBS_RANGES.to_vec();
    if version >= 2 {
        r.extend(OBS_RANGES_V2_EXTRA);
    }
    if version >= 3 {
        r.extend(OBS_RANGES_V3_EXTRA);
    }
    if version >= 4 {
        r.extend(OBS_RANGES_V4_EXTRA);
    }
    r
}

/// Entry names of layout `version`: [`OBS_NAMES`], then for version 2
/// `E_a0..E_a26`, `legal_a0..legal_a26`, `last_dx, last_dy, last_dz`; for
/// version 3 then `E2_a0..E2_a26`, `E4_a0..`, `E8_a0..`, `free_a0..free_a26`;
/// for version 4 then `P_a1_z0..P_a25_z9`, `Pfree_a1_z0..Pfree_a25_z9`.
pub fn obs_names(version: u32) -> Vec<String> {
    let mut v: Vec<String> = OBS_NAMES.iter().map(|s| s.to_string()).collect();
    if version >= 2 {
        v.extend(MOVE_ENERGY.map(|i| format!("E_a{}", i - MOVE_ENERGY.start)));
        v.extend(MOVE_LEGAL.map(|i| format!("legal_a{}", i - MOVE_LEGAL.start)));
        v.extend(["last_dx", "last_dy", "last_dz"].map(String::from));
    }
    if version >= 3 {
        for h in RAY_HORIZONS {
            v.extend((0..super::N_ACTIONS).map(|a| format!("E{h}_a{a}")));
        }
        v.extend((0..super::N_ACTIONS).map(|a| format!("free_a{a}")));
    }
    if version >= 4 {
        for prefix in ["P", "Pfree"] {
            for a in PROFILE_ACTIONS {
                v.extend((0..PROFILE_LAYERS).map(|k| format!("{prefix}_a{a}_z{k}")));
            }
        }
    }
    v
}

/// Offset of the profile energy of [`PROFILE_ACTIONS`]`[i]` at layer `k`.
pub const fn profile_energy_index(i: usize, k: usize) -> usize {
    PROFILE_ENERGY.start + i * PROFILE_LAYERS + k
}

/// Offset of the look-ahead energy of action `a` over horizon number `h`
/// (an index into [`RAY_HORIZONS`]).
pub const fn ray_energy_index(h: usize, a: usize) -> usize {
    RAY_ENERGY.start + h * super::N_ACTIONS + a
}

/// Every named range in order, as the bindings publish them
/// (`teevtol.OBS_SLICES`); `energy_remaining` is the one-entry range.
pub const OBS_RANGES: [(&str, Range<usize>); 7] = [
    ("cell", CELL),
    ("dest", DEST),
    ("obstacle", OBSTACLE),
    ("position", POSITION),
    ("wind", WIND),
    ("energy_remaining", ENERGY_REMAINING..ENERGY_REMAINING + 1),
    ("energy_history", ENERGY_HISTORY),
];

/// Observation entries in order; `teevtol.obs_version` 1 in ONNX metadata.
pub const OBS_NAMES: [&str; OBS_DIM] = [
    "cx", "cy", "cz", "dx_", "dy_", "dz_", "d_front", "d_back", "d_left", "d_right", "d_up", "d_down", "px",
    "py", "pz", "u", "v", "w", "E_rem", "E_t", "E_t-1", "E_t-2",
];

/// Version of the DESIGN.md layout ([`OBS_DIM`] entries), the default.
pub const OBS_VERSION: u32 = 1;

/// Offset of the obstacle distance along axis `axis` (0 = x, 1 = y, 2 = z)
/// in direction `sign` (> 0: +, < 0: −).
pub const fn obstacle_index(axis: usize, sign: i8) -> usize {
    OBSTACLE.start + 2 * axis + if sign > 0 { 0 } else { 1 }
}

/// Lower and upper bounds of every entry over a world: cell indices within
/// the shape, positions within the domain, obstacle distances up to the
/// longest extent, winds over the fields' range (the observation shows the
/// steady field, never gusts), battery in [0, 1], move energies up to the
/// largest move energy the model can charge.
pub fn obs_bounds(world: &World) -> ([f32; OBS_DIM], [f32; OBS_DIM]) {
    let g = world.grid();
    let up = g.upper();
    let extent = (0..3).map(|a| up[a] - g.origin[a]).fold(0.0, f64::max) as f32;
    let mut lo = [0f32; OBS_DIM];
    let mut hi = [f32::INFINITY; OBS_DIM];
    let mut w_lo = [f32::INFINITY; 3];
    let mut w_hi = [f32::NEG_INFINITY; 3];
    for s in &world.scenes {
        for i in 0..g.n_cells() {
            let w = s.wind_at(i);
            for a in 0..3 {
                w_lo[a] = w_lo[a].min(w[a]);
                w_hi[a] = w_hi[a].max(w[a]);
            }
        }
    }
    for a in 0..3 {
        hi[CELL.start + a] = (g.shape[a] - 1) as f32;
        hi[DEST.start + a] = (g.shape[a] - 1) as f32;
        lo[POSITION.start + a] = g.origin[a] as f32;
        hi[POSITION.start + a] = up[a] as f32;
        lo[WIND.start + a] = w_lo[a];
        hi[WIND.start + a] = w_hi[a];
    }
    hi[OBSTACLE].fill(extent);
    hi[ENERGY_REMAINING] = 1.0;
    hi[ENERGY_HISTORY].fill((world.model.max_move_energy_j() * 1e-3) as f32);
    (lo, hi)
}

/// [`obs_bounds`] for layout `version`: version 2's move energies lie in
/// [0, largest move energy] kJ, legal flags in [0, 1], the previous move's
/// offsets in [−1, 1]; version 3's look-ahead energies in the same range as
/// move energies, its free lengths in [0, [`RAY_LEN`]]; version 4's profile
/// likewise, its free lengths in [0, [`PROFILE_LEN`]].
///
/// # Panics
/// On a version not in [`OBS_VERSIONS`] (callers validate it first).
pub fn obs_bounds_of(world: &World, version: u32) -> (Vec<f32>, Vec<f32>) {
    let n = obs_dim(version).expect("a known observation version");
    let (lo1, hi1) = obs_bounds(world);
    let (mut lo, mut hi) = (lo1.to_vec(), hi1.to_vec());
    lo.resize(n, 0.0);
    hi.resize(n, 0.0);
    let worst = (world.model.max_move_energy_j() * 1e-3) as f32;
    if version >= 2 {
        hi[MOVE_ENERGY].fill(worst);
        hi[MOVE_LEGAL].fill(1.0);
        lo[LAST_MOVE].fill(-1.0);
        hi[LAST_MOVE].fill(1.0);
    }
    if version >= 3 {
        hi[RAY_ENERGY].fill(worst);
        hi[RAY_FREE].fill(RAY_LEN as f32);
    }
    if version >= 4 {
        hi[PROFILE_ENERGY].fill(worst);
        hi[PROFILE_FREE].fill(PROFILE_LEN as f32);
    }
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_tile_the_observation_in_design_order() {
        let mut covered = [0u8; OBS_DIM];
        for r in [CELL, DEST, OBSTACLE, POSITION, WIND, ENERGY_HISTORY] {
            covered[r].iter_mut().for_each(|c| *c += 1);
        }
        covered[ENERGY_REMAINING] += 1;
        assert!(covered.iter().all(|&c| c == 1), "{covered:?}");
        // The published list is the same ranges, in order, end to end.
        let mut next = 0;
        for (_, r) in OBS_RANGES {
            assert_eq!(r.start, next);
            next = r.end;
        }
        assert_eq!(next, OBS_DIM);
        // The DESIGN.md offsets, pinned here and nowhere else: the ONNX
        // contract (obs_version 1) of every shipped policy depends on them.
        let pinned = [0..3, 3..6, 6..12, 12..15, 15..18, 18..19, 19..22];
        assert_eq!(OBS_RANGES.map(|(_, r)| r), pinned);
        assert_eq!(OBS_VERSION, 1);
        assert_eq!(OBS_NAMES[obstacle_index(0, 1)], "d_front");
        assert_eq!(OBS_NAMES[obstacle_index(0, -1)], "d_back");
        assert_eq!(OBS_NAMES[obstacle_index(1, 1)], "d_left");
        assert_eq!(OBS_NAMES[obstacle_index(1, -1)], "d_right");
        assert_eq!(OBS_NAMES[obstacle_index(2, 1)], "d_up");
        assert_eq!(OBS_NAMES[obstacle_index(2, -1)], "d_down");
        assert_eq!(OBS_NAMES[ENERGY_REMAINING], "E_rem");
        assert_eq!(OBS_NAMES[WIND.start], "u");
        assert_eq!(OBS_NAMES[POSITION.start], "px");
    }

    #[test]
    fn version_two_extends_version_one_and_tiles_its_length() {
        let r2 = obs_ranges(2);
        assert_eq!(r2[..OBS_RANGES.len()], OBS_RANGES[..]);
        let mut next = 0;
        for (_, r) in &r2 {
            assert_eq!(r.start, next);
            next = r.end;
        }
        assert_eq!(next, OBS_DIM_V2);
        assert_eq!(MOVE_ENERGY.len(), crate::flight::N_ACTIONS);
        assert_eq!(MOVE_LEGAL.len(), crate::flight::N_ACTIONS);
        assert_eq!(obs_names(2).len(), OBS_DIM_V2);
        assert_eq!(obs_names(1), OBS_NAMES.map(String::from).to_vec());
        assert_eq!(obs_names(2)[MOVE_ENERGY.start], "E_a0");
        assert_eq!(obs_names(2)[LAST_MOVE.end - 1], "last_dz");
        for v in OBS_VERSIONS {
            assert_eq!(version_of_width(obs_dim(v).unwrap()), Some(v));
        }
        assert_eq!(obs_dim(5), None);
        assert_eq!(version_of_width(23), None);
    }

    #[test]
    fn version_three_extends_version_two_and_tiles_its_length() {
        let r3 = obs_ranges(3);
        assert_eq!(r3[..obs_ranges(2).len()], obs_ranges(2)[..]);
        let mut next = 0;
        for (_, r) in &r3 {
            assert_eq!(r.start, next);
            next = r.end;
        }
        assert_eq!(next, OBS_DIM_V3);
        assert_eq!(RAY_ENERGY.len(), RAY_HORIZONS.len() * crate::flight::N_ACTIONS);
        assert_eq!(RAY_FREE.len(), crate::flight::N_ACTIONS);
        let names = obs_names(3);
        assert_eq!(names.len(), OBS_DIM_V3);
        assert_eq!(names[..OBS_DIM_V2], obs_names(2)[..]);
        assert_eq!(names[ray_energy_index(0, 0)], "E2_a0");
        assert_eq!(names[ray_energy_index(2, 26)], "E8_a26");
        assert_eq!(names[RAY_FREE.start], "free_a0");
    }

    #[test]
    fn version_four_extends_version_three_and_profiles_the_horizontal_moves() {
        let r4 = obs_ranges(4);
        assert_eq!(r4[..obs_ranges(3).len()], obs_ranges(3)[..]);
        let mut next = 0;
        for (_, r) in &r4 {
            assert_eq!(r.start, next);
            next = r.end;
        }
        assert_eq!(next, OBS_DIM_V4);
        assert_eq!(OBS_DIM_MAX, OBS_DIM_V4);
        let horizontal: Vec<usize> = (0..crate::flight::N_ACTIONS)
            .filter(|&a| super::super::ACTION_OFFSETS[a][2] == 0 && a != crate::flight::STAY_ACTION)
            .collect();
        assert_eq!(PROFILE_ACTIONS.to_vec(), horizontal);
        let names = obs_names(4);
        assert_eq!(names.len(), OBS_DIM_V4);
        assert_eq!(names[..OBS_DIM_V3], obs_names(3)[..]);
        assert_eq!(names[profile_energy_index(0, 0)], "P_a1_z0");
        assert_eq!(names[profile_energy_index(7, 9)], "P_a25_z9");
        assert_eq!(names[PROFILE_FREE.start], "Pfree_a1_z0");
    }
}
