//! The commands: each loads its input, calls the library and returns the text for stdout.
//! Invalid input is an [`InputError`]; writing failures are other errors.

use anyhow::{Context, Result};

use crate::budget::Budget;
use crate::cli::{Command, ConfigSource, SimulateArgs};
use crate::config::{self, LoadedConfig};
use crate::error::InputError;
use crate::output::OutputDir;
use crate::presets::DEFAULT_PRESET;
use crate::progress::Progress;
use crate::summary::{self, Summary};
use crate::tables::{self, FORCES_FILE, LEGS_FILE, TRAJECTORY_FILE};
use crate::{console, report, show};
use diametral::Simulation;
use diametral::forces::{ForceAnalysis, simulate_with_forces};
use std::path::Path;

/// Runs `command` and returns what it prints on stdout.
pub fn run(command: &Command) -> Result<String> {
    match command {
        Command::Simulate(args) => simulate(args),
        Command::Check(args) => check(&args.source),
        Command::Presets => Ok(console::presets()),
        Command::Report(args) => rebuild_report(&args.dir),
        Command::Compare(args) => crate::compare::run(args),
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
    // The size of the run, before it runs: refused above --max-samples, announced if large.
    let options = diametral::RunOptions {
        allowed: args.allow.clone(),
    };
    let budget = Budget {
        estimate: diametral::budget::estimate_with(&valid.model, &valid.params, &options)
            .map_err(|e| InputError::new(format!("{}: {e}", loaded.source)))?,
        legs: valid.model.robot.legs,
        cycles: valid.params.cycles,
        sample_rate_hz: valid.params.sample_rate_hz,
    };
    budget.check(args.max_samples)?;
    if budget.is_large() {
        eprintln!("note: {}", budget.describe());
    }
    // Before any work: the output directory is usable (a new or empty directory, or a
    // previous run's) and writable; an empty staging directory is made next to it.
    let mut out = OutputDir::prepare(&args.out)?;
    let progress = Progress::spinner(budget.is_large(), "simulating");
    // Forces of every started run; their checks join the verdict.
    let (sim, forces) = diametral::run(
        &valid.model,
        &valid.params,
        Some(&valid.forces),
        &options,
        &mut diametral::Workspace::default(),
    )
    .map_err(|e| InputError::new(format!("{}: {e}", loaded.source)))?;

    progress.message("writing the outputs");
    let outputs = run_files(&sim, forces.as_ref(), &loaded)?;
    for (name, data) in &outputs {
        out.write(name, |w| Ok(w.write_all(data)?))?;
    }
    let files: Vec<String> = outputs.into_iter().map(|(name, _)| name).collect();
    debug_assert_eq!(out.names(), files);
    drop(progress);
    out.commit()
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

/// Names of the files `simulate` writes for `sim`, in writing order.
pub fn run_file_names(sim: &Simulation) -> Vec<String> {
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
    files
}

/// The bytes of `summary.json` of a run of `loaded`.
pub fn summary_json(
    sim: &Simulation,
    forces: Option<&ForceAnalysis>,
    loaded: &LoadedConfig,
) -> Result<Vec<u8>> {
    let summary = Summary::new(
        sim,
        forces,
        &loaded.config,
        &loaded.source,
        run_file_names(sim),
    );
    let mut b = Vec::new();
    summary.write(&mut b)?;
    Ok(b)
}

/// Every file `simulate` writes for a run of `loaded`: name and contents, in writing order.
/// Computed in memory; the Python package's `Run.save` writes the same list.
pub fn run_files(
    sim: &Simulation,
    forces: Option<&ForceAnalysis>,
    loaded: &LoadedConfig,
) -> Result<Vec<(String, Vec<u8>)>> {
    let files = run_file_names(sim);
    // The report is built from exactly the bytes written, so `diametral report DIR` rebuilds
    // the same file.
    let bytes = |write: &dyn Fn(&mut Vec<u8>) -> Result<()>| -> Result<Vec<u8>> {
        let mut b = Vec::new();
        write(&mut b)?;
        Ok(b)
    };
    let summary_b = summary_json(sim, forces, loaded)?;
    let trajectory_b = bytes(&|w| tables::write_trajectory(sim, w))?;
    let legs_b = bytes(&|w| tables::write_legs(sim, w))?;
    let forces_b = bytes(&|w| tables::write_forces(forces, sim.model.robot.legs, w))?;
    let run = report::RunData::from_bytes(&summary_b, &trajectory_b, &legs_b, Some(&forces_b))?;
    let html = report::render_html(&run)?;
    let figures = report::figure_files(&run)?;
    let mut out: Vec<(String, Vec<u8>)> = vec![
        (summary::FILE_NAME.to_string(), summary_b),
        (TRAJECTORY_FILE.to_string(), trajectory_b),
        (LEGS_FILE.to_string(), legs_b),
        (FORCES_FILE.to_string(), forces_b),
        (report::REPORT_FILE.to_string(), html.into_bytes()),
    ];
    out.extend(
        figures
            .into_iter()
            .map(|(name, bytes)| (name.to_string(), bytes)),
    );
    debug_assert!(out.iter().map(|(n, _)| n).eq(files.iter()));
    Ok(out)
}

/// Writes the files of a run (from [`run_files`]) as the output directory `dir`, as
/// `simulate` does: staged whole and swapped into place (see [`OutputDir`]).
pub fn write_run_files(dir: &Path, files: &[(String, Vec<u8>)]) -> Result<()> {
    let mut out = OutputDir::prepare(dir)?;
    for (name, data) in files {
        out.write(name, |w| Ok(w.write_all(data)?))?;
    }
    out.commit()
        .with_context(|| format!("cannot write the outputs to `{}`", dir.display()))?;
    Ok(())
}

/// `check`: validate, then report the geometry, the static checks and every check of the
/// run: the summary evaluation of `simulate` (the same cycles, check points and force
/// model; no samples, no files), so `check` and `simulate` give the same verdict.
pub fn check(source: &ConfigSource) -> Result<String> {
    let loaded = load(source, None)?;
    let valid = loaded.validate()?;
    let statics = diametral::checks::static_checks(&valid.model);
    // The verdict does not depend on the output sample rate (the checks have their own
    // points); with rate 0 the run keeps only its event instants.
    let params = diametral::SimulationParams {
        sample_rate_hz: 0.0,
        ..valid.params.clone()
    };
    let (sim, _) = simulate_with_forces(&valid.model, &params, &valid.forces)
        .map_err(|e| InputError::new(format!("{}: {e}", loaded.source)))?;
    Ok(console::check(
        &valid.model,
        &loaded.config,
        &loaded.source,
        &statics,
        &sim,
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
    drop(run);
    // The rebuilt directory replaces the old one whole; the run's other files are linked
    // into it. The lock keeps a concurrent `simulate` into DIR out until the swap.
    let mut out = OutputDir::prepare(dir)?;
    out.hold_lock()?;
    let run = report::RunData::from_dir(dir)
        .map_err(|e| InputError::new(format!("{}: not a diametral run: {e:#}", dir.display())))?;
    let html = report::render_html(&run)?;
    let figures = report::figure_files(&run)?;
    let listed = run.summary.files.clone();
    let rebuilt = |n: &str| n == report::REPORT_FILE || figures.iter().any(|(f, _)| *f == n);
    let mut kept: Vec<String> = vec![summary::FILE_NAME.to_string()];
    kept.extend(
        listed
            .into_iter()
            .filter(|n| n != summary::FILE_NAME && !rebuilt(n)),
    );
    for name in &kept {
        let src = dir.join(name);
        if src.is_file() {
            out.link(name, &src)?;
        }
    }
    out.write(report::REPORT_FILE, |w| Ok(w.write_all(html.as_bytes())?))?;
    for (name, bytes) in &figures {
        out.write(name, |w| Ok(w.write_all(bytes)?))?;
    }
    out.commit()
        .with_context(|| format!("cannot write the report to `{}`", dir.display()))?;
    Ok(format!(
        "wrote {}\n",
        dir.join(report::REPORT_FILE).display()
    ))
}
