//! The environment's knobs (rewards, terminations, shaping, curriculum,
//! gusts) and the whole flight config (`energy` + `env`), read from TOML or
//! JSON; every field has a default so a file only names what it changes.

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::energy::EnergyConfig;
use super::error::FlightError;

/// Which cost the agent minimises (paper §III-A: energy, time, all).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Strategy {
    Energy,
    Time,
    #[default]
    All,
}

impl Strategy {
    pub const ALL: [Strategy; 3] = [Strategy::Energy, Strategy::Time, Strategy::All];

    pub fn name(self) -> &'static str {
        match self {
            Strategy::Energy => "energy",
            Strategy::Time => "time",
            Strategy::All => "all",
        }
    }
}

impl std::str::FromStr for Strategy {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Strategy::ALL
            .into_iter()
            .find(|x| x.name() == s)
            .ok_or_else(|| format!("unknown strategy `{s}`, expected one of energy, time, all"))
    }
}

impl std::fmt::Display for Strategy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Reward weights and terminal rewards (DESIGN.md "Environment").
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RewardConfig {
    /// α1, per kJ of move energy (paper: −3.5).
    pub alpha_energy: f64,
    /// α2, per s of move time (paper: −1.25).
    pub alpha_time: f64,
    /// α3, per metre of change in distance to the goal; negative so that
    /// progress (a negative change) is rewarded (paper: −0.04).
    pub alpha_distance: f64,
    /// Reward on reaching the destination cell (paper: +1000).
    pub success_reward: f64,
    /// Reward on out of bounds, collision, battery depleted, step limit (paper: −100).
    pub failure_reward: f64,
    /// κ of the shaping term κ·(C_best − C) added on the second and later
    /// successes of an OD pair; C is the strategy's episode cost
    /// −(α1·E_kJ + α2·T) with the strategy's weights, so one unit of shaping
    /// equals one unit of the step reward.
    pub shaping_kappa: f64,
}

impl Default for RewardConfig {
    fn default() -> Self {
        RewardConfig {
            alpha_energy: -3.5,
            alpha_time: -1.25,
            alpha_distance: -0.04,
            success_reward: 1000.0,
            failure_reward: -100.0,
            shaping_kappa: 1.0,
        }
    }
}

impl RewardConfig {
    /// (α1, α2, α3) with the strategy's zeroes applied.
    pub fn weights(&self, strategy: Strategy) -> [f64; 3] {
        match strategy {
            Strategy::Energy => [self.alpha_energy, 0.0, self.alpha_distance],
            Strategy::Time => [0.0, self.alpha_time, self.alpha_distance],
            Strategy::All => [self.alpha_energy, self.alpha_time, self.alpha_distance],
        }
    }
}

/// Stage training over the OD pools near → mid → far.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CurriculumConfig {
    /// Stage training on; off samples every stage's pairs uniformly (the
    /// "without stage training" ablation).
    pub enabled: bool,
    /// Stage (0 near, 1 mid, 2 far) at the start.
    pub start_stage: usize,
    /// Promote when the success rate over the last `window` episodes of the
    /// current stage reaches this.
    pub promote_threshold: f64,
    /// Episodes in the rolling success-rate window (the window must be full
    /// before a promotion).
    pub window: usize,
}

impl Default for CurriculumConfig {
    fn default() -> Self {
        CurriculumConfig { enabled: true, start_stage: 0, promote_threshold: 0.8, window: 200 }
    }
}

/// Everything the environment needs besides the energy model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EnvConfig {
    pub strategy: Strategy,
    pub reward: RewardConfig,
    pub curriculum: CurriculumConfig,
    /// Episode step limit (−100 and `truncated`). 1000 covers the far
    /// pairs (≈ 100–200 moves) many times over.
    pub max_steps: u32,
    /// Per-step gusts: each wind component perturbed by N(0, σ²) with
    /// σ = √(2k/3) of the RANS k field (isotropic turbulence). Off by
    /// default: the paper's fields are steady and the planners ignore gusts.
    pub gusts: bool,
    /// Observation layout ([`super::obs`]): 1, DESIGN.md's 22 entries (the
    /// default), or 2, which adds each move's energy, its legality and the
    /// previous move (79 entries).
    pub obs_version: u32,
}

impl Default for EnvConfig {
    fn default() -> Self {
        EnvConfig {
            strategy: Strategy::All,
            reward: RewardConfig::default(),
            curriculum: CurriculumConfig::default(),
            max_steps: 1000,
            gusts: false,
            obs_version: super::obs::OBS_VERSION,
        }
    }
}

/// The whole flight config: `[energy]` and `[env]` tables.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FlightConfig {
    pub energy: EnergyConfig,
    pub env: EnvConfig,
}

impl FlightConfig {
    /// Reads a TOML (`.toml`) or JSON (anything else) config and checks it.
    ///
    /// # Errors
    /// Unreadable file, syntax errors or unknown fields (with line and column
    /// where the parser gives them), or a parameter out of range.
    pub fn load(path: &Path) -> Result<Self, FlightError> {
        let text = std::fs::read_to_string(path)
            .map_err(|source| FlightError::ReadConfig { path: path.to_owned(), source })?;
        let cfg: FlightConfig = if path.extension().is_some_and(|e| e == "toml") {
            toml::from_str(&text)
                .map_err(|e| FlightError::ParseConfig { path: path.to_owned(), message: e.to_string() })?
        } else {
            serde_json::from_str(&text)
                .map_err(|e| FlightError::ParseConfig { path: path.to_owned(), message: e.to_string() })?
        };
        cfg.validate(path)?;
        Ok(cfg)
    }

    /// Checks every range the model and environment rely on.
    ///
    /// # Errors
    /// [`FlightError::InvalidConfig`] naming the field, value and expectation.
    pub fn validate(&self, path: &Path) -> Result<(), FlightError> {
        let bad = |field: &str, found: String, expected: &str| FlightError::InvalidConfig {
            path: path.to_owned(),
            field: field.to_owned(),
            found,
            expected: expected.to_owned(),
        };
        if let Some((name, v, want)) = self.energy.invalid_parameter() {
            return Err(bad(&format!("energy.{name}"), v.to_string(), want));
        }
        let c = &self.env.curriculum;
        if c.start_stage > 2 {
            return Err(bad("env.curriculum.start_stage", c.start_stage.to_string(), "0, 1 or 2"));
        }
        if !(0.0..=1.0).contains(&c.promote_threshold) {
            return Err(bad("env.curriculum.promote_threshold", c.promote_threshold.to_string(), "0..=1"));
        }
        if c.window == 0 {
            return Err(bad("env.curriculum.window", "0".into(), "at least 1"));
        }
        if super::obs::obs_dim(self.env.obs_version).is_none() {
            return Err(bad(
                "env.obs_version",
                self.env.obs_version.to_string(),
                &format!("one of {:?}", super::obs::OBS_VERSIONS),
            ));
        }
        if self.env.max_steps == 0 {
            return Err(bad("env.max_steps", "0".into(), "at least 1"));
        }
        let r = &self.env.reward;
        for (name, v) in [
            ("alpha_energy", r.alpha_energy),
            ("alpha_time", r.alpha_time),
            ("alpha_distance", r.alpha_distance),
            ("success_reward", r.success_reward),
            ("failure_reward", r.failure_reward),
            ("shaping_kappa", r.shaping_kappa),
        ] {
            if !v.is_finite() {
                return Err(bad(&format!("env.reward.{name}"), v.to_string(), "a finite number"));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn partial_toml_keeps_defaults_and_unknown_fields_are_rejected() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("f.toml");
        std::fs::write(&p, "[energy]\nmass_kg = 30.0\n[env]\nstrategy = \"time\"\n").unwrap();
        let cfg = FlightConfig::load(&p).unwrap();
        assert_eq!(cfg.energy.mass_kg, 30.0);
        assert_eq!(cfg.energy.cd0, 0.3);
        assert_eq!(cfg.env.strategy, Strategy::Time);
        std::fs::write(&p, "[energy]\nmas_kg = 30.0\n").unwrap();
        let err = FlightConfig::load(&p).unwrap_err().to_string();
        assert!(err.contains("mas_kg"), "{err}");
        std::fs::write(&p, "[energy]\neta_esc = 2.0\n").unwrap();
        let err = FlightConfig::load(&p).unwrap_err().to_string();
        assert!(err.contains("energy.eta_esc") && err.contains("(0, 1]"), "{err}");
        std::fs::write(&p, "[env]\nobs_version = 5\n").unwrap();
        let err = FlightConfig::load(&p).unwrap_err().to_string();
        assert!(err.contains("env.obs_version") && err.contains("[1, 2, 3, 4]"), "{err}");
        std::fs::write(&p, "[env]\nobs_version = 2\n").unwrap();
        assert_eq!(FlightConfig::load(&p).unwrap().env.obs_version, 2);
    }

    #[test]
    fn strategy_weights_zero_the_other_objective() {
        let r = RewardConfig::default();
        assert_eq!(r.weights(Strategy::Energy), [-3.5, 0.0, -0.04]);
        assert_eq!(r.weights(Strategy::Time), [0.0, -1.25, -0.04]);
        assert_eq!(r.weights(Strategy::All), [-3.5, -1.25, -0.04]);
        assert_eq!("time".parse::<Strategy>(), Ok(Strategy::Time));
    }
}
