//! Command-line glue: one file per subcommand, each with an `Args` struct and
//! a `run` function. Errors are `anyhow` here and only here; `exit` turns
//! them into the process's exit status, `args` holds the shared argument rules.

use clap::{Parser, Subcommand};

pub mod args;
mod baselines;
mod cases;
mod city;
mod config;
mod eval;
pub mod exit;
mod export;
mod import;
mod info;
mod report;
mod staging;
mod winds;
mod winds_metadata;
mod world_io;

/// Shown under every `--help`; the codes are decided in `exit.rs`.
const EXIT_STATUS: &str = "Exit status: 0 success, 64 bad command line, 65 malformed input data, \
66 input missing or unreadable, 69 ONNX Runtime library missing, 70 internal error, \
73 output cannot be created, 74 other I/O error.";

/// teevtol: city model → OpenFOAM wind fields → eVTOL flight planning.
#[derive(Parser, Debug)]
#[command(name = "teevtol", version, about, long_about = None, after_help = EXIT_STATUS)]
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

/// Puts SIGPIPE back to its default so that `teevtol … | head -1` ends the
/// process quietly when the reader goes away, as for any Unix filter (Rust
/// ignores SIGPIPE, which turns the closed pipe into a panic in `println!`).
pub fn restore_sigpipe() {
    // SAFETY: called first thing in main, before any thread exists.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

#[cfg(test)]
mod tests {
    use clap::CommandFactory;

    /// Every argument of every subcommand (at any depth) says what it is.
    #[test]
    fn every_argument_and_subcommand_has_help() {
        fn walk(cmd: &clap::Command, path: &str, missing: &mut Vec<String>) {
            for arg in cmd.get_arguments() {
                let id = arg.get_id().as_str();
                if matches!(id, "help" | "version") {
                    continue;
                }
                if arg.get_help().is_none() && arg.get_long_help().is_none() {
                    missing.push(format!("{path} {id}"));
                }
            }
            for sub in cmd.get_subcommands() {
                let p = format!("{path} {}", sub.get_name());
                if sub.get_about().is_none() && sub.get_long_about().is_none() && sub.get_name() != "help" {
                    missing.push(format!("{p} (subcommand)"));
                }
                walk(sub, &p, missing);
            }
        }
        let cmd = super::Cli::command();
        cmd.clone().debug_assert();
        let mut missing = Vec::new();
        walk(&cmd, "teevtol", &mut missing);
        assert!(missing.is_empty(), "arguments without help text: {missing:#?}");
        // The walk sees the real tree (guards against a test that cannot fail).
        assert!(cmd.get_subcommands().count() >= 10);
    }
}
