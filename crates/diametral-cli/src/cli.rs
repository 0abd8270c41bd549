//! Command-line arguments (clap derive).

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};
use diametral::CheckKind;
use diametral::forces::ForceModel;

pub use crate::config::ConfigSource;

/// Simulate circular robots with N equispaced diametral legs.
#[derive(Debug, Parser)]
#[command(
    name = "diametral",
    version,
    about,
    long_about = None,
    after_help = "Exit codes: 0 success, 1 failure while writing outputs, 2 invalid input,\n\
                  128 + N after signal N (130: Ctrl-C; temporary outputs removed).\n\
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
    /// Run the hybrid simulation and write summary.json, trajectory.csv, legs.csv,
    /// forces.csv, report.html and the figure SVGs.
    ///
    /// With neither CONFIG nor --preset, runs the `paper-sim1` preset.
    Simulate(SimulateArgs),
    /// Validate a config and print its geometry, the static checks and every check of the
    /// run (the summary evaluation `simulate` makes, force checks included) with the
    /// verdict; writes no files.
    ///
    /// Exits 0 even when a check fails (it is a report); 2 on invalid input. With neither
    /// CONFIG nor --preset, checks the `paper-sim1` preset.
    Check(ConfigArgs),
    /// List the built-in presets, one per line.
    Presets,
    /// Print a config as complete, commented TOML that parses back to the same config.
    ShowConfig(ConfigArgs),
    /// Rebuild DIR/report.html (and the figure SVGs) from a run's outputs.
    Report(ReportArgs),
    /// Compare two or more runs: one HTML page with their Fig. 7 and Fig. 8 curves overlaid
    /// (one colour per run) and a table of their summaries (verdict, outcome, every check's
    /// margin, speeds, energy), read from their `simulate` output directories.
    Compare(crate::compare::CompareArgs),
    /// Gait design: optimal theta0 (Schemes 1 and 2), actuation limits, periodic gaits.
    Design(crate::design::DesignArgs),
    /// Evaluate a grid of designs around a config: one CSV row per design.
    Sweep(crate::sweep::SweepArgs),
    /// Export the robot and its schedule to other tools: `export mjcf` writes a MuJoCo
    /// model, the servo targets and a README on replaying it.
    Export(crate::export::ExportArgs),
}

/// Arguments of `report`.
#[derive(Debug, Args)]
pub struct ReportArgs {
    /// A `simulate` output directory.
    #[arg(value_name = "DIR")]
    pub dir: PathBuf,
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
    /// Force model deciding the force checks, overriding `forces.model`:
    /// particle, min-norm or min-friction.
    #[arg(long, value_name = "MODEL", value_parser = parse_force_model)]
    pub forces: Option<ForceModel>,
    /// Refuse a run with more samples (rows of each CSV file) than N; the size is
    /// estimated before the run, and runs above 100000 samples are announced on stderr.
    #[arg(long, value_name = "N", default_value_t = crate::budget::DEFAULT_MAX_SAMPLES)]
    pub max_samples: u64,
    /// Run the motion past these failing static checks (comma-separated names of the checks
    /// that stop a run: theta0_range, initial_extension, core_ground_clearance, leg_travel).
    /// The verdict stays infeasible; the allowed failures are listed as such.
    #[arg(long, value_name = "CHECK[,CHECK...]", value_delimiter = ',', value_parser = parse_allowed)]
    pub allow: Vec<CheckKind>,
}

/// A check `--allow` accepts: one whose failure stops the run ([`CheckKind::stops_run`]).
fn parse_allowed(s: &str) -> Result<CheckKind, String> {
    let stopping = || {
        CheckKind::ALL
            .into_iter()
            .filter(|k| k.stops_run())
            .map(CheckKind::name)
            .collect::<Vec<_>>()
            .join(", ")
    };
    let kind = s.parse::<CheckKind>().map_err(|_| {
        format!(
            "unknown check `{s}`; checks that stop a run: {}",
            stopping()
        )
    })?;
    if !kind.stops_run() {
        return Err(format!(
            "`{s}` does not stop a run (the motion is simulated anyway), so it cannot be allowed; \
             checks that stop a run: {}",
            stopping()
        ));
    }
    Ok(kind)
}

fn parse_force_model(s: &str) -> Result<ForceModel, String> {
    s.parse::<ForceModel>().map_err(|e| e.to_string())
}

/// Arguments of the commands that take a config (CONFIG, --preset, or neither: `paper-sim1`).
#[derive(Debug, Args)]
pub struct ConfigArgs {
    /// The config.
    #[command(flatten)]
    pub source: ConfigSource,
}
