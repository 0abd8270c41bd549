//! Command-line arguments (clap derive).

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};

/// Simulate circular robots with N equispaced diametral legs.
#[derive(Debug, Parser)]
#[command(
    name = "diametral",
    version,
    about,
    long_about = None,
    after_help = "Exit codes: 0 success, 1 failure while writing outputs, 2 invalid input.\n\
                  Config format: docs/config.md. Outputs: docs/output.md."
)]
pub struct Cli {
    /// The command to run.
    #[command(subcommand)]
    pub command: Command,
}

/// The commands.
#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run the hybrid simulation and write summary.json, trajectory.csv and legs.csv.
    ///
    /// With neither CONFIG nor --preset, runs the `paper-sim1` preset.
    Simulate(SimulateArgs),
    /// Validate a config and print its geometry and static checks (no run, no files).
    ///
    /// Exits 0 even when a check fails (it is a report); 2 on invalid input.
    Check(ConfigArgs),
    /// List the built-in presets, one per line.
    Presets,
    /// Print a config as complete, commented TOML that parses back to the same config.
    ShowConfig(ConfigArgs),
    /// Gait design: optimal theta0 (Schemes 1 and 2), actuation limits, periodic gaits.
    Design(crate::design::DesignArgs),
    /// Evaluate a grid of designs around a config: one CSV row per design.
    Sweep(crate::sweep::SweepArgs),
}

/// Where the config comes from: a file or a preset, exactly one.
#[derive(Debug, Args)]
pub struct ConfigSource {
    /// TOML config file (see docs/config.md).
    #[arg(value_name = "CONFIG", conflicts_with = "preset")]
    pub config: Option<PathBuf>,
    /// Use the built-in preset NAME instead of a file (see `diametral presets`).
    #[arg(long, value_name = "NAME")]
    pub preset: Option<String>,
}

/// Arguments of `simulate`.
#[derive(Debug, Args)]
pub struct SimulateArgs {
    /// The config.
    #[command(flatten)]
    pub source: ConfigSource,
    /// Number of cycles, overriding `simulation.cycles`.
    #[arg(long, value_name = "K")]
    pub cycles: Option<u32>,
    /// Output directory (created if missing).
    #[arg(long, value_name = "DIR", default_value = "out")]
    pub out: PathBuf,
}

/// Arguments of the commands that need a config (exactly one of CONFIG and --preset).
#[derive(Debug, Args)]
pub struct ConfigArgs {
    /// The config.
    #[command(flatten)]
    pub source: ConfigSource,
}
