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

/// The report's figures as standalone SVG files, `(file name, contents)`: `gait.svg`,
/// `motion.svg`, `forces.svg` (only when the run has forces) and `energy.svg`, the same
/// drawings the page shows. Empty when the run has no motion (not started).
pub fn figure_files(run: &RunData) -> Result<Vec<(&'static str, String)>> {
    if !run.has_motion() {
        return Ok(Vec::new());
    }
    let mut out = vec![
        ("gait.svg", gait_svg(run)?),
        ("motion.svg", plots::motion_svg(run)?),
    ];
    if let Some(svg) = plots::forces_svg(run)? {
        out.push(("forces.svg", svg));
    }
    out.push(("energy.svg", plots::energy_svg(run)?));
    Ok(out)
}

/// Reads the run outputs in `dir` and renders the report page (what `diametral report DIR`
/// writes to `DIR/report.html`).
pub fn build_from_dir(dir: &Path) -> Result<String> {
    render_html(&RunData::from_dir(dir)?)
}
