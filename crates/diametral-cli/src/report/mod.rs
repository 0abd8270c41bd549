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
//! * [`figure_files`]: every figure as a standalone SVG file and as a PNG ([`png`]), for
//!   papers and slides.
//! * [`gait_svg`]: the gait diagram alone (the README's picture), and
//!   [`plots::motion_svg`], [`plots::forces_svg`], [`plots::energy_svg`] for the time plots.
//! * [`preview`]: the closed-form first Phase I of a run that did not start (its figures).
//! * [`style`]: the one style (fonts, colours, sizes, number formats) all of them share.

pub mod animation;
pub mod data;
pub mod gait;
pub mod html;
pub mod plots;
pub mod png;
pub mod preview;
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
/// `forces.svg` (only with forces) and `energy.svg`, each followed by its PNG; none for a
/// run without motion. Known before the run's files are written, for the `files` list of
/// `summary.json`.
pub fn figure_names(has_motion: bool, has_forces: bool) -> Vec<&'static str> {
    match (has_motion, has_forces) {
        (false, _) => Vec::new(),
        (true, false) => vec![
            "gait.svg",
            "gait.png",
            "motion.svg",
            "motion.png",
            "energy.svg",
            "energy.png",
        ],
        (true, true) => vec![
            "gait.svg",
            "gait.png",
            "motion.svg",
            "motion.png",
            "forces.svg",
            "forces.png",
            "energy.svg",
            "energy.png",
        ],
    }
}

/// The report's figures as standalone files, `(file name, contents)`, named as
/// [`figure_names`] says: each SVG is the drawing the page shows, with the run's label
/// added under its title (see [`standalone`]), and its PNG is rendered from that SVG.
pub fn figure_files(run: &RunData) -> Result<Vec<(&'static str, Vec<u8>)>> {
    let forces = plots::forces_svg(run)?;
    let names = figure_names(run.has_motion(), forces.is_some());
    let label = html::run_label(run);
    let mut out: Vec<(&'static str, Vec<u8>)> = Vec::with_capacity(names.len());
    let mut last_svg = String::new();
    for name in names {
        let bytes = match name {
            "gait.svg" => {
                last_svg = standalone(&gait_svg(run)?, &label);
                last_svg.clone().into_bytes()
            }
            "motion.svg" => {
                last_svg = standalone(&plots::motion_svg(run)?, &label);
                last_svg.clone().into_bytes()
            }
            "energy.svg" => {
                last_svg = standalone(&plots::energy_svg(run)?, &label);
                last_svg.clone().into_bytes()
            }
            "forces.svg" => {
                last_svg = standalone(&forces.clone().unwrap_or_default(), &label);
                last_svg.clone().into_bytes()
            }
            _ => png::svg_to_png(&last_svg)?,
        };
        out.push((name, bytes));
    }
    Ok(out)
}

/// Height of one line of the run-label strip added to a standalone figure \[px\].
pub const LABEL_LINE: u32 = 15;

/// Characters of the run label per line (at the small font, within the plot width).
const LABEL_CHARS: usize = 130;

/// A figure as a standalone file: the page's drawing with a strip at its bottom naming the
/// run (`label`: config or preset, key parameters, tool version; wrapped at its ` · `
/// separators), so that a figure copied into a paper or a slide still says what it shows.
/// The figure's own title stays on top.
pub fn standalone(svg: &str, label: &str) -> String {
    let attr = |name: &str| -> Option<u32> {
        let head = &svg[..svg.find('>')?];
        let key = format!(" {name}=\"");
        let i = head.find(&key)? + key.len();
        head[i..i + head[i..].find('"')?].parse().ok()
    };
    let (Some(w), Some(h)) = (attr("width"), attr("height")) else {
        return svg.to_string();
    };
    let mut lines: Vec<String> = vec![String::new()];
    for part in label.split(" \u{b7} ") {
        let cur = lines.last_mut().expect("one line");
        if cur.is_empty() {
            cur.push_str(part);
        } else if cur.chars().count() + 3 + part.chars().count() <= LABEL_CHARS {
            cur.push_str(" \u{b7} ");
            cur.push_str(part);
        } else {
            lines.push(part.to_string());
        }
    }
    let total = h + 7 + LABEL_LINE * lines.len() as u32;
    let mut text = String::new();
    for (k, line) in lines.iter().enumerate() {
        text.push_str(&format!(
            "<text class=\"run-label\" x=\"10\" y=\"{}\" font-family=\"{}\" font-size=\"{}\" fill=\"{}\">{}</text>\n",
            h + LABEL_LINE * (k as u32 + 1),
            style::esc(style::FONT),
            style::SMALL_SIZE,
            style::MUTED.hex(),
            style::esc(line)
        ));
    }
    format!(
        "<svg width=\"{w}\" height=\"{total}\" viewBox=\"0 0 {w} {total}\" xmlns=\"http://www.w3.org/2000/svg\">\n\
         <rect width=\"{w}\" height=\"{total}\" fill=\"#ffffff\"/>\n{}\n{text}</svg>\n",
        svg.trim(),
    )
}

/// Reads the run outputs in `dir` and renders the report page (what `diametral report DIR`
/// writes to `DIR/report.html`).
pub fn build_from_dir(dir: &Path) -> Result<String> {
    render_html(&RunData::from_dir(dir)?)
}
