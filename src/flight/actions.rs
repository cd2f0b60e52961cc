//! The 27 actions `{-1, 0, 1}^3` and their index encoding
//! `a = (ax + 1) * 9 + (ay + 1) * 3 + (az + 1)`.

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
}
