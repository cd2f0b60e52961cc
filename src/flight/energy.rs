//! The eVTOL energy model: THE move cost function every consumer calls
//! (environment, Dijkstra, Pareto search, Python bindings, ONNX evaluation).
//!
//! Per move between adjacent cell centres a → b (DESIGN.md "Energy and time"):
//! ground velocity `v_g = V_g (b - a)/|b - a|`, wind `w` = mean of the wind at
//! a and b, airspeed `V = |v_g - w|` clamped to `[V_min, V_max]`, time
//! `T = L / V_g`, energy `E = T P(V) / (η_P η_M η_ESC)` with
//! `P(V) = ½ ρ V³ S C_D0 + 2 k M² g² / (ρ S V)`.
//!
//! The paper writes `E = L / (V η) [...]`; we read its `L/V` as the flight
//! time of the move, `L / V_g`, because the ground speed is what fixes how
//! long the aircraft spends on the move while the airspeed fixes the power.
//! With this reading the time-optimal path does not depend on the wind, which
//! matches the paper's Table I (Dijkstra-time equal across wind fields).
//!
//! ```
//! use teevtol::flight::{EnergyConfig, EnergyModel, STAY_ACTION};
//! let model = EnergyModel::new(&EnergyConfig::default(), [10.0, 10.0, 10.0]);
//! let east = teevtol::flight::action_index([1, 0, 0]);
//! let calm = model.move_cost(east, [0.0; 3], [0.0; 3]);
//! assert!((calm.time_s - 10.0 / 15.0).abs() < 1e-12);
//! // A tailwind lowers the airspeed and, above the minimum-power speed, the energy.
//! let tail = model.move_cost(east, [4.0, 0.0, 0.0], [4.0, 0.0, 0.0]);
//! assert!(tail.energy_j < calm.energy_j);
//! let hover = model.move_cost(STAY_ACTION, [0.0; 3], [0.0; 3]);
//! assert!(hover.energy_j > 0.0);
//! ```

use serde::{Deserialize, Serialize};

use super::actions::{ACTION_OFFSETS, N_ACTIONS};

/// Whether climbing costs potential energy on top of the paper's formula.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EnergyMode {
    /// The paper's formula only (climbing and descending cost the same).
    #[default]
    Paper,
    /// Adds `M g Δz / (η_P η_M η_ESC)` for every upward move (Δz > 0);
    /// descending recovers nothing (no regeneration assumed).
    Extended,
}

/// What happens to a move that needs more airspeed than V_max (a headwind
/// stronger than V_max − V_g along it).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum AirspeedLimit {
    /// Allowed, priced at V_max (under-costs it; counted as "capped").
    #[default]
    Clamp,
    /// Not allowed: the planners never take it and the environment ends the
    /// episode (`airspeed_limit`) when a policy tries it.
    Infeasible,
}

/// Every parameter of the energy model. Defaults describe a delivery-class
/// multicopter eVTOL of 25 kg; with them the calm cruise draws ≈ 1.29 kW
/// electric, so an 80 s flight costs ≈ 103 kJ, in the range the paper's
/// Table I implies (≈ 100 kJ for ≈ 80 s).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EnergyConfig {
    /// "paper" (default) or "extended" (adds climb energy).
    pub mode: EnergyMode,
    /// Total take-off mass M, kg. 25 kg: a parcel-delivery multicopter
    /// (airframe + battery ≈ 20 kg, payload ≈ 5 kg), "a few tens of kg".
    pub mass_kg: f64,
    /// Windward (reference) area S, m². 1.0 m²: frontal area of a
    /// ~1.5 m-span multicopter with arms, rotors and payload box.
    pub area_m2: f64,
    /// Zero-lift drag coefficient C_D0. 0.3: a bluff multicopter body
    /// (flat-plate-like parts, no fairing), so the drag area S·C_D0 = 0.3 m².
    pub cd0: f64,
    /// Induced drag factor k. 0.04: chosen so the minimum-power airspeed
    /// (V⁴ = 4kM²g²/(3ρ²S²C_D0), ≈ 9.2 m/s) lies below cruise, so tailwinds
    /// save energy as the paper's discussion assumes.
    pub k_induced: f64,
    /// Air density ρ, kg/m³ (ISA sea level, 15 °C).
    pub rho_kg_m3: f64,
    /// Gravity g, m/s² (the paper uses 9.8; we keep the standard value).
    pub g_m_s2: f64,
    /// Propeller efficiency η_P. 0.80: typical of small fixed-pitch rotors.
    pub eta_propeller: f64,
    /// Brushless motor efficiency η_M. 0.90: typical outrunner at cruise load.
    pub eta_motor: f64,
    /// Electronic speed control efficiency η_ESC. 0.95: typical ESC.
    pub eta_esc: f64,
    /// Cruise ground speed V_g, m/s. 15 m/s: common delivery-drone cruise;
    /// at 10 m cells an axis move takes 0.67 s.
    pub ground_speed_m_s: f64,
    /// Lower airspeed clamp V_min, m/s. 5 m/s: below this the paper's
    /// fixed-wing-style induced term 1/V diverges; we cost such moves (and
    /// hover in calm air) at V_min, ≈ 1.18 kW electric.
    pub airspeed_min_m_s: f64,
    /// Upper airspeed clamp V_max, m/s. 30 m/s: a move that would need more
    /// airspeed (strong headwind) is still allowed but costed at V_max, so
    /// the planners never lose connectivity in 20 m/s winds.
    pub airspeed_max_m_s: f64,
    /// Usable battery energy, J. 1.8 MJ = 0.5 kWh: a 25 kg delivery
    /// eVTOL's pack, ≈ 23 min of calm cruise.
    pub battery_j: f64,
    /// "clamp" (default: price at V_max) or "infeasible" (forbid) for moves
    /// needing more than V_max; see [`AirspeedLimit`].
    pub airspeed_limit: AirspeedLimit,
}

impl Default for EnergyConfig {
    fn default() -> Self {
        EnergyConfig {
            mode: EnergyMode::Paper,
            mass_kg: 25.0,
            area_m2: 1.0,
            cd0: 0.3,
            k_induced: 0.04,
            rho_kg_m3: 1.225,
            g_m_s2: 9.81,
            eta_propeller: 0.80,
            eta_motor: 0.90,
            eta_esc: 0.95,
            ground_speed_m_s: 15.0,
            airspeed_min_m_s: 5.0,
            airspeed_max_m_s: 30.0,
            battery_j: 1.8e6,
            airspeed_limit: AirspeedLimit::Clamp,
        }
    }
}

impl EnergyConfig {
    /// Names the first parameter that makes the model meaningless, or `None`.
    pub fn invalid_parameter(&self) -> Option<(&'static str, f64, &'static str)> {
        let positive = [
            ("mass_kg", self.mass_kg),
            ("area_m2", self.area_m2),
            ("rho_kg_m3", self.rho_kg_m3),
            ("ground_speed_m_s", self.ground_speed_m_s),
            ("airspeed_min_m_s", self.airspeed_min_m_s),
            ("battery_j", self.battery_j),
        ];
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Some((name, v, "a finite value > 0"));
            }
        }
        for (name, v) in [("cd0", self.cd0), ("k_induced", self.k_induced), ("g_m_s2", self.g_m_s2)] {
            if !(v.is_finite() && v >= 0.0) {
                return Some((name, v, "a finite value >= 0"));
            }
        }
        for (name, v) in
            [("eta_propeller", self.eta_propeller), ("eta_motor", self.eta_motor), ("eta_esc", self.eta_esc)]
        {
            if !(v > 0.0 && v <= 1.0) {
                return Some((name, v, "a value in (0, 1]"));
            }
        }
        if !(self.airspeed_max_m_s.is_finite() && self.airspeed_max_m_s >= self.airspeed_min_m_s) {
            return Some(("airspeed_max_m_s", self.airspeed_max_m_s, "a finite value >= airspeed_min_m_s"));
        }
        None
    }

    /// Product η_P η_M η_ESC.
    pub fn eta_total(&self) -> f64 {
        self.eta_propeller * self.eta_motor * self.eta_esc
    }

    /// Shaft power P(V) in W at airspeed `v` (no clamping).
    pub fn shaft_power_w(&self, v: f64) -> f64 {
        let weight = self.mass_kg * self.g_m_s2;
        0.5 * self.rho_kg_m3 * v.powi(3) * self.area_m2 * self.cd0
            + 2.0 * self.k_induced * weight * weight / (self.rho_kg_m3 * self.area_m2 * v)
    }

    /// Electric power in calm cruise (airspeed = V_g), W.
    pub fn calm_cruise_power_w(&self) -> f64 {
        self.shaft_power_w(self.ground_speed_m_s.clamp(self.airspeed_min_m_s, self.airspeed_max_m_s))
            / self.eta_total()
    }
}

/// Energy and time of one move (or one hover step).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MoveCost {
    pub energy_j: f64,
    pub time_s: f64,
    /// Airspeed after clamping, m/s.
    pub airspeed_m_s: f64,
    /// Electric power drawn, W (climb energy excluded).
    pub power_w: f64,
    /// Ground distance of the move, m (0 for hover).
    pub length_m: f64,
    /// The move needed more airspeed than V_max (priced at V_max under
    /// "clamp", not allowed under "infeasible": see [`EnergyModel::allows`]).
    pub capped: bool,
}

/// THE wind of a move between two cells: the mean of both cells' winds, in
/// f64. The first wind comes widened (every f32 is exactly an f64) so that a
/// search widens a settled node's wind once, not once per edge; the sum
/// commutes exactly, so either cell may come first.
#[inline(always)]
pub fn move_wind(wind_a: [f64; 3], wind_b: [f32; 3]) -> [f64; 3] {
    [0, 1, 2].map(|i| 0.5 * (wind_a[i] + wind_b[i] as f64))
}

/// [`EnergyConfig`] with the per-action geometry of one grid spacing
/// precomputed; cheap to copy into every environment and planner.
#[derive(Clone, Debug)]
pub struct EnergyModel {
    config: EnergyConfig,
    /// Ground velocity of each action, m/s.
    ground_velocity: [[f64; 3]; N_ACTIONS],
    length_m: [f64; N_ACTIONS],
    time_s: [f64; N_ACTIONS],
    climb_j: [f64; N_ACTIONS],
    parasitic_coef: f64,
    induced_coef: f64,
    inv_eta: f64,
    v_min: f64,
    v_max: f64,
    forbid_capped: bool,
}

impl EnergyModel {
    /// Precomputes the model for cells of `spacing_m` (dx, dy, dz).
    ///
    /// # Panics
    /// If the config is invalid (see [`EnergyConfig::invalid_parameter`]);
    /// configs read from files are checked with a proper error before this.
    pub fn new(config: &EnergyConfig, spacing_m: [f64; 3]) -> Self {
        if let Some((name, v, want)) = config.invalid_parameter() {
            panic!("invalid energy config: {name} = {v}, expected {want}");
        }
        let vg = config.ground_speed_m_s;
        let inv_eta = 1.0 / config.eta_total();
        let mut ground_velocity = [[0.0; 3]; N_ACTIONS];
        let mut length_m = [0.0; N_ACTIONS];
        let mut time_s = [0.0; N_ACTIONS];
        let mut climb_j = [0.0; N_ACTIONS];
        for (a, d) in ACTION_OFFSETS.iter().enumerate() {
            let step = [0, 1, 2].map(|i| d[i] as f64 * spacing_m[i]);
            let len = (step[0] * step[0] + step[1] * step[1] + step[2] * step[2]).sqrt();
            if len == 0.0 {
                // Hover lasts one axis-move time along x (DESIGN: dx / V_g).
                time_s[a] = spacing_m[0] / vg;
            } else {
                length_m[a] = len;
                time_s[a] = len / vg;
                ground_velocity[a] = step.map(|s| vg * s / len);
            }
            if config.mode == EnergyMode::Extended && step[2] > 0.0 {
                climb_j[a] = config.mass_kg * config.g_m_s2 * step[2] * inv_eta;
            }
        }
        let weight = config.mass_kg * config.g_m_s2;
        EnergyModel {
            config: config.clone(),
            ground_velocity,
            length_m,
            time_s,
            climb_j,
            parasitic_coef: 0.5 * config.rho_kg_m3 * config.area_m2 * config.cd0,
            induced_coef: 2.0 * config.k_induced * weight * weight / (config.rho_kg_m3 * config.area_m2),
            inv_eta,
            v_min: config.airspeed_min_m_s,
            v_max: config.airspeed_max_m_s,
            forbid_capped: config.airspeed_limit == AirspeedLimit::Infeasible,
        }
    }

    pub fn config(&self) -> &EnergyConfig {
        &self.config
    }

    /// Whether a move's time (or whether it may be flown at all) depends on
    /// the wind. When not, time-optimal paths are the same in every field
    /// of one grid and solid mask, and planners compute them once.
    pub fn time_depends_on_wind(&self) -> bool {
        self.forbid_capped
    }

    /// THE airspeed rule: whether a move of this cost may be flown. Every
    /// consumer (environment, planners, rollout masks) asks this.
    #[inline(always)]
    pub fn allows(&self, cost: &MoveCost) -> bool {
        !(self.forbid_capped && cost.capped)
    }

    /// Bit `a` set for every move action from cell `from` that the airspeed
    /// rule forbids (always 0 under "clamp"); moves out of the grid or into
    /// solid cells are the action mask's business, not this one's.
    pub fn forbidden_moves(&self, scene: &super::scene::Scene, from: usize) -> u32 {
        if !self.forbid_capped {
            return 0;
        }
        let grid = &scene.grid;
        let c = grid.cell(from);
        let mut bits = 0u32;
        for (a, d) in ACTION_OFFSETS.iter().enumerate() {
            let n = [0, 1, 2].map(|i| c[i] as i64 + d[i] as i64);
            if !grid.contains(n) {
                continue;
            }
            let to = grid.index(n.map(|x| x as usize));
            if scene.is_solid(to) {
                continue;
            }
            if !self.allows(&self.move_cost(a, scene.wind_at(from), scene.wind_at(to))) {
                bits |= 1 << a;
            }
        }
        bits
    }

    /// Time of action `a`, s (independent of the wind).
    #[inline]
    pub fn time_s(&self, a: usize) -> f64 {
        self.time_s[a]
    }

    /// Ground length of action `a`, m.
    #[inline]
    pub fn length_m(&self, a: usize) -> f64 {
        self.length_m[a]
    }

    /// Electric power at airspeed `v` (no clamping), W.
    #[inline]
    pub fn electric_power_w(&self, v: f64) -> f64 {
        (self.parasitic_coef * v * v * v + self.induced_coef / v) * self.inv_eta
    }

    /// The airspeed of least power, V* with V*⁴ = induced / (3 parasitic)
    /// (P is convex in V > 0); unclamped. V_max when there is no parasitic drag.
    pub fn min_power_airspeed(&self) -> f64 {
        if self.parasitic_coef > 0.0 {
            (self.induced_coef / (3.0 * self.parasitic_coef)).powf(0.25)
        } else {
            self.v_max
        }
    }

    /// Climb energy per metre of upward move, J/m (0 in paper mode).
    pub fn climb_j_per_m(&self) -> f64 {
        match self.config.mode {
            EnergyMode::Paper => 0.0,
            EnergyMode::Extended => self.config.mass_kg * self.config.g_m_s2 * self.inv_eta,
        }
    }

    /// Lower bound of action `a`'s energy in any wind, J: its time at the
    /// least electric power over the clamped airspeed range (the power is
    /// convex in V with its minimum at V⁴ = induced/(3·parasitic)), plus
    /// its climb energy. Planners use it to skip costing hopeless edges.
    pub fn min_move_energy_j(&self, a: usize) -> f64 {
        let pmin = self.electric_power_w(self.min_power_airspeed().clamp(self.v_min, self.v_max));
        // A hair below the exact bound so rounding never makes it exceed a real cost.
        (self.time_s[a] * pmin + self.climb_j[a]) * (1.0 - 1e-12)
    }

    /// Upper bound of any move's energy, J: the longest move at the
    /// costlier airspeed clamp plus its climb energy.
    pub fn max_move_energy_j(&self) -> f64 {
        let p = |v: f64| (self.parasitic_coef * v * v * v + self.induced_coef / v) * self.inv_eta;
        let pmax = p(self.v_min).max(p(self.v_max));
        (0..N_ACTIONS).map(|a| self.time_s[a] * pmax + self.climb_j[a]).fold(0.0, f64::max)
    }

    /// THE move cost: action `a` (index into [`ACTION_OFFSETS`]) from a cell
    /// with wind `wind_a` to the adjacent cell with wind `wind_b`. For the
    /// stay action pass the same wind twice: it costs hover at airspeed |w|.
    #[inline(always)]
    pub fn move_cost(&self, a: usize, wind_a: [f32; 3], wind_b: [f32; 3]) -> MoveCost {
        self.move_cost_in_wind(a, move_wind(wind_a.map(f64::from), wind_b))
    }

    /// The move cost in an already averaged (possibly gust-perturbed) wind
    /// `w`; [`EnergyModel::move_cost`] is this with the mean of both cells.
    #[inline(always)]
    pub fn move_cost_in_wind(&self, a: usize, w: [f64; 3]) -> MoveCost {
        let vg = &self.ground_velocity[a];
        let rx = vg[0] - w[0];
        let ry = vg[1] - w[1];
        let rz = vg[2] - w[2];
        let needed = (rx * rx + ry * ry + rz * rz).sqrt();
        // `needed.clamp(v_min, v_max)` spelled out: the same result for
        // every input (NaN included) without clamp's `min <= max` assertion
        // on every move, which `new` already checked (about 4 % of a full
        // Dijkstra solve's instructions went to it).
        let v = if needed < self.v_min { self.v_min } else { needed };
        let v = if v > self.v_max { self.v_max } else { v };
        let power_w = (self.parasitic_coef * v * v * v + self.induced_coef / v) * self.inv_eta;
        let time_s = self.time_s[a];
        MoveCost {
            energy_j: time_s * power_w + self.climb_j[a],
            time_s,
            airspeed_m_s: v,
            power_w,
            length_m: self.length_m[a],
            capped: needed > self.v_max,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::flight::actions::{action_index, STAY_ACTION};

    fn close(a: f64, b: f64, rel: f64) -> bool {
        (a - b).abs() <= rel * b.abs().max(1e-12)
    }

    #[test]
    fn calm_cruise_matches_the_hand_computed_value() {
        // P = ½·1.225·15³·1·0.3 + 2·0.04·(25·9.81)²/(1.225·1·15)
        //   = 620.15625 + 261.8706... = 882.0268... W shaft;
        // η = 0.8·0.9·0.95 = 0.684 → 1289.513 W electric.
        let cfg = EnergyConfig::default();
        let shaft = 620.15625 + 2.0 * 0.04 * (25.0f64 * 9.81).powi(2) / (1.225 * 15.0);
        assert!(close(cfg.calm_cruise_power_w(), shaft / 0.684, 1e-12));
        assert!(close(cfg.calm_cruise_power_w(), 1289.51, 1e-4));
        let m = EnergyModel::new(&cfg, [10.0, 10.0, 5.0]);
        let c = m.move_cost(action_index([1, 1, 0]), [0.0; 3], [0.0; 3]);
        let l = 200f64.sqrt();
        assert!(close(c.length_m, l, 1e-15));
        assert!(close(c.time_s, l / 15.0, 1e-15));
        assert!(close(c.energy_j, l / 15.0 * shaft / 0.684, 1e-12));
        // An 80 s calm flight is in the paper's range (≈ 100 kJ).
        assert!(close(80.0 * cfg.calm_cruise_power_w() / 1000.0, 103.16, 1e-3));
    }

    #[test]
    fn wind_mean_clamps_and_hover() {
        let cfg = EnergyConfig::default();
        let m = EnergyModel::new(&cfg, [10.0; 3]);
        let east = action_index([1, 0, 0]);
        // Headwind 5 m/s (mean of 4 and 6) → airspeed 20 m/s.
        let c = m.move_cost(east, [-4.0, 0.0, 0.0], [-6.0, 0.0, 0.0]);
        assert!(close(c.airspeed_m_s, 20.0, 1e-15));
        assert!(close(c.power_w, cfg.shaft_power_w(20.0) / 0.684, 1e-12));
        // 20 m/s tailwind: airspeed 5 m/s, exactly the lower clamp.
        let c = m.move_cost(east, [14.0, 0.0, 0.0], [14.0, 0.0, 0.0]);
        assert!(close(c.airspeed_m_s, 5.0, 1e-12));
        // 30 m/s headwind: airspeed 45 clamps to V_max = 30.
        let c = m.move_cost(east, [-30.0, 0.0, 0.0], [-30.0, 0.0, 0.0]);
        assert_eq!(c.airspeed_m_s, 30.0);
        // Hover: one x-move time, airspeed |w| = 5 (3-4-0 wind), calm → V_min.
        let h = m.move_cost(STAY_ACTION, [3.0, 4.0, 0.0], [3.0, 4.0, 0.0]);
        assert!(close(h.airspeed_m_s, 5.0, 1e-12));
        assert!(close(h.time_s, 10.0 / 15.0, 1e-15));
        assert_eq!(h.length_m, 0.0);
        let calm = m.move_cost(STAY_ACTION, [0.0; 3], [0.0; 3]);
        assert!(close(calm.energy_j, h.energy_j, 1e-12));
    }

    #[test]
    fn extended_mode_adds_climb_energy_only_upwards() {
        let paper = EnergyModel::new(&EnergyConfig::default(), [10.0; 3]);
        let cfg = EnergyConfig { mode: EnergyMode::Extended, ..Default::default() };
        let ext = EnergyModel::new(&cfg, [10.0; 3]);
        let up = action_index([0, 0, 1]);
        let down = action_index([0, 0, -1]);
        let w = [1.0, 2.0, 0.5];
        let climb = 25.0 * 9.81 * 10.0 / 0.684;
        assert!(close(ext.move_cost(up, w, w).energy_j - paper.move_cost(up, w, w).energy_j, climb, 1e-9));
        assert_eq!(ext.move_cost(down, w, w).energy_j, paper.move_cost(down, w, w).energy_j);
    }

    #[test]
    fn min_move_energy_bounds_every_wind() {
        let m = EnergyModel::new(
            &EnergyConfig { mode: EnergyMode::Extended, ..Default::default() },
            [10.0, 10.0, 5.0],
        );
        for a in 0..N_ACTIONS {
            let lo = m.min_move_energy_j(a);
            for wx in [-25.0f32, -9.0, -3.0, 0.0, 4.0, 9.2, 15.0, 30.0] {
                for wy in [-12.0f32, 0.0, 7.0] {
                    let c = m.move_cost(a, [wx, wy, 0.5], [wx, wy, -0.5]);
                    assert!(lo <= c.energy_j, "action {a} wind ({wx}, {wy}): bound {lo} > {}", c.energy_j);
                }
            }
        }
    }

    #[test]
    fn capped_moves_are_flagged_and_forbidden_only_when_infeasible() {
        let east = action_index([1, 0, 0]);
        let clamp = EnergyModel::new(&EnergyConfig::default(), [10.0; 3]);
        let cfg = EnergyConfig { airspeed_limit: AirspeedLimit::Infeasible, ..Default::default() };
        let strict = EnergyModel::new(&cfg, [10.0; 3]);
        // 15 m/s headwind: airspeed exactly 30 = V_max, not capped.
        let at = clamp.move_cost(east, [-15.0, 0.0, 0.0], [-15.0, 0.0, 0.0]);
        assert!(!at.capped && clamp.allows(&at) && strict.allows(&at));
        // 16 m/s headwind: needs 31 m/s, priced at 30 under clamp, forbidden under infeasible.
        let over = clamp.move_cost(east, [-16.0, 0.0, 0.0], [-16.0, 0.0, 0.0]);
        assert!(over.capped && over.airspeed_m_s == 30.0);
        assert!(clamp.allows(&over) && !strict.allows(&over));
        assert_eq!(strict.move_cost(east, [-16.0, 0.0, 0.0], [-16.0, 0.0, 0.0]), over);
        assert!(!clamp.time_depends_on_wind() && strict.time_depends_on_wind());
    }

    #[test]
    fn invalid_parameters_are_named() {
        let cfg = EnergyConfig { eta_motor: 1.5, ..Default::default() };
        assert_eq!(cfg.invalid_parameter().map(|p| p.0), Some("eta_motor"));
        let cfg = EnergyConfig { airspeed_max_m_s: 1.0, ..Default::default() };
        assert_eq!(cfg.invalid_parameter().map(|p| p.0), Some("airspeed_max_m_s"));
        assert_eq!(EnergyConfig::default().invalid_parameter(), None);
    }
}
