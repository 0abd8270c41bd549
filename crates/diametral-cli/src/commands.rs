//! The commands: each loads its input, calls the library and returns the text for stdout.
//! Invalid input is an [`InputError`]; writing failures are other errors.

use anyhow::{Context, Result};

use crate::cli::{Command, ConfigSource, SimulateArgs};
use crate::config::{self, LoadedConfig};
use crate::error::InputError;
use crate::output::OutputSet;
use crate::presets::DEFAULT_PRESET;
use crate::summary::{self, Summary};
use crate::tables::{self, FORCES_FILE, LEGS_FILE, TRAJECTORY_FILE};
use crate::{console, report, show};
use diametral::forces::simulate_with_forces;

/// Runs `command` and returns what it prints on stdout.
pub fn run(command: &Command) -> Result<String> {
    match command {
        Command::Simulate(args) => simulate(args),
        Command::Check(args) => check(&args.source),
        Command::Presets => Ok(console::presets()),
        Command::Report(args) => rebuild_report(&args.dir),
        Command::ShowConfig(args) => show_config(&args.source),
        Command::Design(args) => crate::design::run(args),
        Command::Sweep(args) => crate::sweep::run(args),
        Command::Export(args) => crate::export::run(args),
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
    if let Some(m) = args.forces {
        loaded.override_force_model(m);
    }
    let valid = loaded.validate()?;
    // Forces of every started run; their checks join the verdict.
    let (sim, forces) = simulate_with_forces(&valid.model, &valid.params, &valid.forces)
        .map_err(|e| InputError::new(format!("{}: {e}", loaded.source)))?;

    // Nothing touches the file system before this point.
    let mut files: Vec<String> = [summary::FILE_NAME, TRAJECTORY_FILE, LEGS_FILE, FORCES_FILE]
        .iter()
        .map(|s| s.to_string())
        .collect();
    files.push(report::REPORT_FILE.to_string());
    let has_motion = !sim.samples.is_empty();
    files.extend(
        report::figure_names(has_motion, has_motion)
            .iter()
            .map(|s| s.to_string()),
    );
    let summary = Summary::new(
        &sim,
        forces.as_ref(),
        &loaded.config,
        &loaded.source,
        files.clone(),
    );
    // The report is built from exactly the bytes written, so `diametral report DIR` rebuilds
    // the same file.
    let bytes = |write: &dyn Fn(&mut Vec<u8>) -> Result<()>| -> Result<Vec<u8>> {
        let mut b = Vec::new();
        write(&mut b)?;
        Ok(b)
    };
    let summary_b = bytes(&|w| summary.write(w))?;
    let trajectory_b = bytes(&|w| tables::write_trajectory(&sim, w))?;
    let legs_b = bytes(&|w| tables::write_legs(&sim, w))?;
    let forces_b = bytes(&|w| tables::write_forces(forces.as_ref(), sim.model.robot.legs, w))?;
    let run = report::RunData::from_bytes(&summary_b, &trajectory_b, &legs_b, Some(&forces_b))?;
    let html = report::render_html(&run)?;
    let figures = report::figure_files(&run)?;
    let mut set = OutputSet::create(&args.out)?;
    for (name, data) in [
        (summary::FILE_NAME, &summary_b),
        (TRAJECTORY_FILE, &trajectory_b),
        (LEGS_FILE, &legs_b),
        (FORCES_FILE, &forces_b),
    ] {
        set.stage(name, |w| Ok(w.write_all(data)?))?;
    }
    set.stage(report::REPORT_FILE, |w| Ok(w.write_all(html.as_bytes())?))?;
    for (name, svg) in &figures {
        set.stage(name, |w| Ok(w.write_all(svg.as_bytes())?))?;
    }
    debug_assert_eq!(set.names(), files);
    set.commit()
        .with_context(|| format!("cannot write the outputs to `{}`", args.out.display()))?;
    Ok(console::simulation(
        &sim,
        forces.as_ref(),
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

/// `report DIR`: rebuild `DIR/report.html` and the figure files from the run's outputs.
pub fn rebuild_report(dir: &std::path::Path) -> Result<String> {
    // A directory that is not a run is invalid input (exit 2), not a write failure.
    let run = report::RunData::from_dir(dir)
        .map_err(|e| InputError::new(format!("{}: not a diametral run: {e:#}", dir.display())))?;
    let html = report::render_html(&run)?;
    let figures = report::figure_files(&run)?;
    let mut set = OutputSet::create(dir)?;
    set.stage(report::REPORT_FILE, |w| Ok(w.write_all(html.as_bytes())?))?;
    for (name, svg) in &figures {
        set.stage(name, |w| Ok(w.write_all(svg.as_bytes())?))?;
    }
    set.commit()
        .with_context(|| format!("cannot write the report to `{}`", dir.display()))?;
    Ok(format!(
        "wrote {}\n",
        dir.join(report::REPORT_FILE).display()
    ))
}
