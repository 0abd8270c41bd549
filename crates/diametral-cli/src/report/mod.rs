//! The run report: the paper's plots, the gait diagram, an animation of the robot, and one
//! self-contained HTML page (`report.html`) that shows them with the parameters, the derived
//! geometry, the verdict with every check and the per-cycle table.
//!
//! The report is built from a run's output files only (`summary.json`, `trajectory.csv`,
//! `legs.csv` and, when forces were computed, `forces.csv`), so `simulate` (from the bytes
//! it is about to write) and `diametral report DIR` (from the files on disk) produce the same
//! bytes. Rendering is deterministic: no timestamps, random ids or hash-map order.
//!
//! * [`RunData`]: the parsed outputs ([`RunData::from_dir`], [`RunData::from_bytes`]).
//! * [`render_html`]: the page; [`build_from_dir`] reads a directory and renders it.
//! * [`figure_files`]: every figure as a standalone SVG file (for papers and slides).
//! * [`gait_svg`]: the gait diagram alone (the README's picture), and
//!   [`plots::motion_svg`], [`plots::forces_svg`], [`plots::energy_svg`] for the time plots.
//! * [`style`]: the one style (fonts, colours, sizes, number formats) all of them share.

pub mod animation;
pub mod data;
pub mod gait;
pub mod html;
pub mod plots;
pub mod style;

#[cfg(test)]
mod tests;

#[cfg(test)]
mod browser_tests;

use std::path::Path;

use anyhow::Result;

pub use data::RunData;
pub use gait::gait_svg;
pub use html::render_html;

/// Name of the report file written next to the other outputs.
pub const REPORT_FILE: &str = "report.html";

/// Names of the standalone figure files of a run, in order: `gait.svg`, `motion.svg`,
/// `forces.svg` (only with forces) and `energy.svg`; none for a run without motion. Known
/// before the run's files are written, for the `files` list of `summary.json`.
pub fn figure_names(has_motion: bool, has_forces: bool) -> Vec<&'static str> {
    match (has_motion, has_forces) {
        (false, _) => Vec::new(),
        (true, false) => vec!["gait.svg", "motion.svg", "energy.svg"],
        (true, true) => vec!["gait.svg", "motion.svg", "forces.svg", "energy.svg"],
    }
}

/// The report's figures as standalone SVG files, `(file name, contents)`, named as
/// [`figure_names`] says: the same drawings the page shows.
pub fn figure_files(run: &RunData) -> Result<Vec<(&'static str, String)>> {
    let forces = plots::forces_svg(run)?;
    let names = figure_names(run.has_motion(), forces.is_some());
    let mut out = Vec::with_capacity(names.len());
    for name in names {
        let svg = match name {
            "gait.svg" => gait_svg(run)?,
            "motion.svg" => plots::motion_svg(run)?,
            "energy.svg" => plots::energy_svg(run)?,
            _ => forces.clone().unwrap_or_default(),
        };
        out.push((name, svg));
    }
    Ok(out)
}

/// Reads the run outputs in `dir` and renders the report page (what `diametral report DIR`
/// writes to `DIR/report.html`).
pub fn build_from_dir(dir: &Path) -> Result<String> {
    render_html(&RunData::from_dir(dir)?)
}
