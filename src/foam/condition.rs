//! The wind conditions: speed × direction, named `D090-S08`.

use std::fmt;

use super::error::FoamError;

/// Paper speeds (m/s) and directions (degrees, the direction the wind blows
/// towards, measured from +X).
pub const SPEEDS_MS: [u32; 5] = [4, 8, 12, 16, 20];
pub const DIRECTIONS_DEG: [u32; 4] = [0, 90, 180, 270];

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Condition {
    pub direction_deg: u32,
    pub speed_ms: u32,
}

impl Condition {
    /// All 20 conditions, direction-major.
    pub fn all() -> Vec<Condition> {
        DIRECTIONS_DEG
            .iter()
            .flat_map(|&d| SPEEDS_MS.iter().map(move |&s| Condition { direction_deg: d, speed_ms: s }))
            .collect()
    }

    /// The order the shipped assets are produced in: the 4 m/s field of each
    /// direction and the first 0° fields first (consumers start with those),
    /// then the rest direction by direction, slowest first so that every
    /// later speed can warm-start from the previous one.
    pub fn shipping_order() -> Vec<Condition> {
        let c = |d, s| Condition { direction_deg: d, speed_ms: s };
        let mut v = vec![c(0, 4), c(90, 4), c(180, 4), c(270, 4), c(0, 8), c(0, 12)];
        for d in DIRECTIONS_DEG {
            for s in SPEEDS_MS {
                if !v.contains(&c(d, s)) {
                    v.push(c(d, s));
                }
            }
        }
        v
    }

    /// `D090-S08`.
    pub fn name(&self) -> String {
        format!("D{:03}-S{:02}", self.direction_deg, self.speed_ms)
    }

    /// Parses `D090-S08`, `D90-8` (the paper's form) or `d90-s8`.
    pub fn parse(s: &str) -> Result<Condition, FoamError> {
        let bad = || FoamError::Condition(s.to_string());
        let t = s.trim().to_ascii_uppercase();
        let t = t.strip_prefix('D').ok_or_else(bad)?;
        let (d, sp) = t.split_once('-').ok_or_else(bad)?;
        let sp = sp.strip_prefix('S').unwrap_or(sp);
        let d: u32 = d.parse().map_err(|_| bad())?;
        let sp: u32 = sp.parse().map_err(|_| bad())?;
        if d >= 360 || sp == 0 || sp > 100 {
            return Err(bad());
        }
        Ok(Condition { direction_deg: d, speed_ms: sp })
    }

    /// Unit vector the wind blows towards.
    pub fn unit(&self) -> [f64; 2] {
        let a = (self.direction_deg as f64).to_radians();
        let (s, c) = a.sin_cos();
        // Exact zeros for the axis directions keep the dictionaries tidy.
        let r = |v: f64| if v.abs() < 1e-12 { 0.0 } else { v };
        [r(c), r(s)]
    }

    /// The inflow velocity (m/s).
    pub fn velocity(&self) -> [f64; 3] {
        let u = self.unit();
        [u[0] * self.speed_ms as f64, u[1] * self.speed_ms as f64, 0.0]
    }
}

impl fmt::Display for Condition {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_aliases_agree() {
        let c = Condition { direction_deg: 90, speed_ms: 8 };
        assert_eq!(c.name(), "D090-S08");
        for s in ["D090-S08", "D90-8", "d90-s8", "D090-8"] {
            assert_eq!(Condition::parse(s).unwrap(), c, "{s}");
        }
        for s in ["", "X90-8", "D90", "D400-8", "D90-0", "D90-S"] {
            assert!(Condition::parse(s).is_err(), "{s}");
        }
    }

    #[test]
    fn shipping_order_covers_all_twenty_once_and_starts_with_slow_fields() {
        let o = Condition::shipping_order();
        assert_eq!(o.len(), 20);
        let mut s = o.clone();
        s.sort();
        s.dedup();
        assert_eq!(s.len(), 20);
        assert_eq!(o[0].name(), "D000-S04");
        assert_eq!(o[5].name(), "D000-S12");
    }

    #[test]
    fn direction_is_where_the_wind_blows_towards() {
        assert_eq!(Condition { direction_deg: 90, speed_ms: 4 }.velocity(), [0.0, 4.0, 0.0]);
        assert_eq!(Condition { direction_deg: 180, speed_ms: 4 }.velocity(), [-4.0, 0.0, 0.0]);
    }
}
