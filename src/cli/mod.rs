//! Command-line glue: one file per subcommand, each with an `Args` struct and
//! a `run` function. Errors are `anyhow` here and only here.

use clap::{Parser, Subcommand};

mod baselines;
mod cases;
mod city;
mod config;
mod eval;
mod export;
mod import;
mod info;
mod report;
mod winds;
mod world_io;

/// teevtol: city model → OpenFOAM wind fields → eVTOL flight planning.
#[derive(Parser, Debug)]
#[command(name = "teevtol", version, about, long_about = None)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Build a city OBJ, voxel grid and OD set from an OpenStreetMap PBF (or check a user OBJ).
    City(city::Args),
    /// Write one OpenFOAM case per wind condition from the city OBJ.
    Cases(cases::Args),
    /// Mesh, solve, parse and resample every wind condition into HDF5 assets.
    Winds(winds::Args),
    /// Turn any finished OpenFOAM case into a wind asset.
    Import(import::Args),
    /// Print the metadata of a wind asset.
    Info(info::Args),
    /// Export a wind asset for other tools (VTK ImageData for ParaView).
    Export(export::Args),
    /// Show the effective energy/environment configuration.
    Config(config::Args),
    /// Dijkstra energy/time baselines and exact Pareto fronts over wind fields and OD sets.
    Baselines(baselines::Args),
    /// Roll out ONNX policies over wind fields and OD pairs through ort.
    Eval(eval::Args),
    /// Regenerate the paper's tables, t-tests and figures.
    Report(report::Args),
}

pub fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::City(a) => city::run(a),
        Command::Cases(a) => cases::run(a),
        Command::Winds(a) => winds::run(a),
        Command::Import(a) => import::run(a),
        Command::Info(a) => info::run(a),
        Command::Export(a) => export::run(a),
        Command::Config(a) => config::run(a),
        Command::Baselines(a) => baselines::run(a),
        Command::Eval(a) => eval::run(a),
        Command::Report(a) => report::run(a),
    }
}
