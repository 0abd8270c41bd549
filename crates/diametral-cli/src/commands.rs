//! The commands: each loads its input, calls the library and returns the text for stdout.
//! Invalid input is an [`InputError`]; writing failures are other errors.

use anyhow::{Context, Result};

use crate::cli::{Command, ConfigSource, SimulateArgs};
use crate::config::{self, LoadedConfig};
use crate::error::InputError;
use crate::output::OutputSet;
use crate::presets::DEFAULT_PRESET;
use crate::summary::{self, Summary};
use crate::tables::{self, LEGS_FILE, TRAJECTORY_FILE};
use crate::{console, show};

/// Runs `command` and returns what it prints on stdout.
pub fn run(command: &Command) -> Result<String> {
    match command {
        Command::Simulate(args) => simulate(args),
        Command::Check(args) => check(&args.source),
        Command::Presets => Ok(console::presets()),
        Command::ShowConfig(args) => show_config(&args.source),
        Command::Design(args) => crate::design::run(args),
        Command::Sweep(args) => crate::sweep::run(args),
    }
}

fn load(source: &ConfigSource, default_preset: Option<&str>) -> Result<LoadedConfig, InputError> {
    config::load(
        source.config.as_deref(),
        source.preset.as_deref(),
        default_preset,
    )
}

/// `simulate`: validate everything, run, then write all files atomically.
pub fn simulate(args: &SimulateArgs) -> Result<String> {
    let mut loaded = load(&args.source, Some(DEFAULT_PRESET))?;
    if let Some(k) = args.cycles {
        loaded.override_cycles(k);
    }
    let valid = loaded.validate()?;
    let sim = diametral::simulate(&valid.model, &valid.params)
        .map_err(|e| InputError::new(format!("{}: {e}", loaded.source)))?;

    // Nothing touches the file system before this point.
    let files: Vec<String> = [summary::FILE_NAME, TRAJECTORY_FILE, LEGS_FILE]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let mut set = OutputSet::create(&args.out)?;
    let summary = Summary::new(&sim, &loaded.config, &loaded.source, files.clone());
    set.stage(summary::FILE_NAME, |w| summary.write(w))?;
    set.stage(TRAJECTORY_FILE, |w| tables::write_trajectory(&sim, w))?;
    set.stage(LEGS_FILE, |w| tables::write_legs(&sim, w))?;
    debug_assert_eq!(set.names(), files);
    set.commit()
        .with_context(|| format!("cannot write the outputs to `{}`", args.out.display()))?;
    Ok(console::simulation(
        &sim,
        &loaded.config,
        &loaded.source,
        &args.out,
        &files,
    ))
}

/// `check`: validate and report geometry and static checks.
pub fn check(source: &ConfigSource) -> Result<String> {
    let loaded = load(source, None)?;
    let valid = loaded.validate()?;
    let checks = diametral::checks::static_checks(&valid.model);
    Ok(console::check(
        &valid.model,
        &loaded.config,
        &loaded.source,
        &checks,
    ))
}

/// `show-config`: print the effective config as commented TOML.
pub fn show_config(source: &ConfigSource) -> Result<String> {
    let loaded = load(source, None)?;
    loaded.validate()?;
    Ok(show::render(&loaded.config, &loaded.source))
}
