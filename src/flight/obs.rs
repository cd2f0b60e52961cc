//! THE observation layout (DESIGN.md order, `teevtol.obs_version` 1): 22
//! raw floats as named ranges, their names and their bounds. Every other
//! place (the step rule, the ONNX contract, the bindings, the crash
//! analysis) takes offsets from here.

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

/// Observation length.
pub const OBS_DIM: usize = ENERGY_HISTORY.end;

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

/// Version of this layout, written into policy metadata.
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
}
