//! `teevtol config show [--config FILE]`: the effective energy/environment
//! configuration as JSON (defaults merged with the file), plus the derived
//! calm-cruise power so a reader sees what the parameters mean.

use std::path::PathBuf;

use anyhow::Context;
use teevtol::flight::FlightConfig;

#[derive(clap::Args, Debug)]
pub struct Args {
    #[command(subcommand)]
    action: Action,
}

#[derive(clap::Subcommand, Debug)]
enum Action {
    /// Print the effective config (defaults, overridden by --config) as JSON.
    Show {
        /// TOML (.toml) or JSON config; unset fields keep their defaults.
        #[arg(long)]
        config: Option<PathBuf>,
    },
}

pub fn run(args: Args) -> anyhow::Result<()> {
    match args.action {
        Action::Show { config } => {
            let cfg = load(config.as_deref())?;
            let mut value = serde_json::to_value(&cfg)?;
            let e = &cfg.energy;
            value["derived"] = serde_json::json!({
                "eta_total": e.eta_total(),
                "calm_cruise_power_w": e.calm_cruise_power_w(),
                "calm_cruise_energy_80s_kj": 80.0 * e.calm_cruise_power_w() * 1e-3,
                "hover_power_calm_w": e.shaft_power_w(e.airspeed_min_m_s) / e.eta_total(),
            });
            println!("{}", serde_json::to_string_pretty(&value)?);
            Ok(())
        }
    }
}

/// The effective flight config: defaults, or the file merged over them.
pub fn load(path: Option<&std::path::Path>) -> anyhow::Result<FlightConfig> {
    match path {
        Some(p) => FlightConfig::load(p).with_context(|| format!("loading flight config {}", p.display())),
        None => Ok(FlightConfig::default()),
    }
}
