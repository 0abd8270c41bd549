//! `diametral compare RUN_DIR RUN_DIR...`: one HTML page comparing the outputs of two or
//! more `simulate` runs: their key figures overlaid (the paper's Fig. 7 quantities beta and
//! |v_C| against time, Fig. 8's signed friction ratios mu_1 and mu_2), one colour per run
//! with a legend naming each, and a table of their summaries side by side (verdict,
//! outcome, every check's margin, step length, speeds, energy, peaks), differing rows
//! marked.
//!
//! The runs are read from their output files only, as the report reads them ([`RunData`]):
//! `summary.json` through the typed records of [`crate::summary`] ([`SummaryRecord`]), the
//! CSV files by column name. Every run must have been written by this version of the tool
//! (the output layout is a per-version contract). Invalid input (a missing directory, one that is not a run, fewer than two runs, another
//! version) is one error naming the directory, exit 2, before anything is written; the page
//! is written atomically ([`OutputSet`]): never half a file.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::Args;
use serde::Deserialize;

use diametral::CheckKind;
use diametral::simulation::Status;

use crate::error::InputError;
use crate::output::OutputSet;
use crate::report::RunData;
use crate::report::data::contact_end_force;
use crate::report::style::{self, Colour, coord, esc, num};
use crate::summary::{CycleRow, PeakRecord, PeaksRecord, SummaryRecord, Tool};

/// Arguments of `compare`.
#[derive(Debug, Args)]
pub struct CompareArgs {
    /// Two or more `simulate` output directories.
    #[arg(value_name = "RUN_DIR", num_args = 1.., required = true)]
    pub runs: Vec<PathBuf>,
    /// The HTML file to write (atomically).
    #[arg(long, value_name = "FILE.html", default_value = "compare.html")]
    pub out: PathBuf,
}

/// The average forward speed over the completed cycles of `s`: their distance over their
/// time (touchdown of the last completed cycle minus the start of the first) \[m/s\].
pub fn average_speed_mps(s: &SummaryRecord) -> Option<f64> {
    let done: Vec<&CycleRow> = s
        .cycles
        .iter()
        .filter(|c| c.phase2_end_s.is_some())
        .collect();
    let (first, last) = (done.first()?, done.last()?);
    let dt = last.phase2_end_s? - first.phase1_start_s?;
    let dz = last.end_z_m? - first.start_z_m?;
    (dt > 0.0).then(|| dz / dt)
}

/// Kinetic energy lost at the impacts, braking and touchdown, over every cycle of `s` \[J\].
pub fn impact_loss_j(s: &SummaryRecord) -> Option<f64> {
    if s.cycles.is_empty() {
        return None;
    }
    Some(
        s.cycles
            .iter()
            .map(|c| c.braking_loss_j.unwrap_or(0.0) + c.touchdown_loss_j.unwrap_or(0.0))
            .sum(),
    )
}

/// One run to compare.
#[derive(Debug, Clone)]
pub struct Run {
    /// Its directory, as given.
    pub dir: PathBuf,
    /// Its short name in legends and tables (the directory's name, made unique).
    pub name: String,
    /// The output files, as the report reads them (`summary.json` typed, the CSV files).
    pub data: RunData,
}

/// Reads the run in `dir`; every failure is an [`InputError`] naming it.
pub fn read_run(dir: &Path) -> Result<RunData, InputError> {
    let bad = |why: String| InputError::new(format!("{}: {why}", dir.display()));
    if !dir.exists() {
        return Err(bad("no such directory".into()));
    }
    if !dir.is_dir() {
        return Err(bad("not a directory".into()));
    }
    let path = dir.join(crate::summary::FILE_NAME);
    let bytes = std::fs::read(&path).map_err(|e| {
        bad(format!(
            "not a diametral run directory (cannot read `{}`: {e})",
            crate::summary::FILE_NAME
        ))
    })?;
    // The tool and version first, so that another version is named as such and not as a
    // parse error of a changed layout.
    #[derive(Deserialize)]
    struct Head {
        tool: Tool,
    }
    let head: Head = serde_json::from_slice(&bytes).map_err(|e| {
        bad(format!(
            "not a diametral run directory (`summary.json` has no tool record: {e})"
        ))
    })?;
    if head.tool.name != "diametral" {
        return Err(bad(format!(
            "not a diametral run directory (`summary.json` was written by `{}`)",
            head.tool.name
        )));
    }
    let here = env!("CARGO_PKG_VERSION");
    if head.tool.version != here {
        return Err(bad(format!(
            "written by diametral {}, this is diametral {here}: the output layouts may differ; \
             rerun it with this version (`diametral simulate`)",
            head.tool.version
        )));
    }
    RunData::from_dir(dir).map_err(|e| bad(format!("not a diametral run: {e:#}")))
}

/// Reads every run of `dirs` (at least two).
pub fn read_runs(dirs: &[PathBuf]) -> Result<Vec<Run>, InputError> {
    if dirs.len() < 2 {
        return Err(InputError::new(format!(
            "compare needs at least two run directories, {} given",
            dirs.len()
        )));
    }
    let mut runs = Vec::with_capacity(dirs.len());
    for dir in dirs {
        let data = read_run(dir)?;
        let base = dir
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .filter(|n| !n.is_empty() && n != "." && n != "..")
            .unwrap_or_else(|| dir.display().to_string());
        runs.push(Run {
            dir: dir.clone(),
            name: base,
            data,
        });
    }
    // Unique names: a repeated directory name gets its position.
    let names: Vec<String> = runs.iter().map(|r| r.name.clone()).collect();
    for (i, r) in runs.iter_mut().enumerate() {
        if names.iter().filter(|n| **n == r.name).count() > 1 {
            r.name = format!("{} (#{})", r.name, i + 1);
        }
    }
    Ok(runs)
}

/// The colour of run `i` (the report's series colours).
pub fn run_colour(i: usize) -> Colour {
    style::series(i)
}

/// Largest number of points drawn per curve (longer runs are thinned, keeping every event
/// row).
const MAX_POINTS: usize = 2000;

/// The rows drawn of a run with `n` samples and the event names `event`.
fn thinned(n: usize, event: &[String]) -> Vec<usize> {
    let stride = n.div_ceil(MAX_POINTS).max(1);
    (0..n)
        .filter(|&i| i % stride == 0 || i + 1 == n || !event[i].is_empty())
        .collect()
}

/// One curve: a run's values against time.
struct Curve {
    run: usize,
    points: Vec<(f64, f64)>,
}

/// A horizontal reference line.
struct Level {
    y: f64,
    label: String,
}

/// One panel of an overlay figure.
struct Panel {
    name: &'static str,
    y_desc: String,
    curves: Vec<Curve>,
    levels: Vec<Level>,
}

const FIG_WIDTH: f64 = 920.0;
const PLOT_LEFT: f64 = 78.0;
const PLOT_WIDTH: f64 = 800.0;
const PANEL_H: f64 = 200.0;
const PANEL_GAP: f64 = 54.0;
const HEAD: f64 = 40.0;

fn fit(panel: &Panel) -> (f64, f64) {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for c in &panel.curves {
        for &(_, y) in &c.points {
            if y.is_finite() {
                lo = lo.min(y);
                hi = hi.max(y);
            }
        }
    }
    for l in &panel.levels {
        lo = lo.min(l.y);
        hi = hi.max(l.y);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if hi - lo < 1e-12 * hi.abs().max(1.0) {
        return (lo - 0.5, hi + 0.5);
    }
    let pad = 0.05 * (hi - lo);
    (lo - pad, hi + pad)
}

/// An overlay figure: `panels` stacked, time on x over `[0, t_end]`, one colour per run
/// (`names` in the legend above the panels).
fn overlay_svg(title: &str, names: &[String], panels: &[Panel], t_end: f64) -> String {
    let legend_rows = names.len().div_ceil(3);
    let legend_h = 16.0 * legend_rows as f64;
    let top0 = HEAD + legend_h + 12.0;
    let height = top0 + panels.len() as f64 * (PANEL_H + PANEL_GAP) + 10.0;
    let ink = style::INK.hex();
    let mut s = String::new();
    let _ = writeln!(
        s,
        "<svg width=\"{FIG_WIDTH}\" height=\"{h}\" viewBox=\"0 0 {FIG_WIDTH} {h}\" xmlns=\"http://www.w3.org/2000/svg\" font-family=\"{}\">",
        esc(style::FONT),
        h = coord(height, 2)
    );
    let _ = writeln!(
        s,
        "<rect width=\"{FIG_WIDTH}\" height=\"{}\" fill=\"#ffffff\"/>",
        coord(height, 2)
    );
    let _ = writeln!(
        s,
        "<text class=\"title\" x=\"16\" y=\"24\" font-size=\"{}\" font-weight=\"bold\" fill=\"{ink}\">{}</text>",
        style::TITLE_SIZE,
        esc(title)
    );
    for (i, name) in names.iter().enumerate() {
        let (row, col) = (i / 3, i % 3);
        let x = PLOT_LEFT + 270.0 * col as f64;
        let y = HEAD + 16.0 * row as f64;
        let c = run_colour(i).hex();
        let _ = writeln!(
            s,
            "<g class=\"legend-entry\" data-run=\"{i}\"><line x1=\"{}\" y1=\"{y2}\" x2=\"{}\" y2=\"{y2}\" stroke=\"{c}\" stroke-width=\"3\"/>\
             <text x=\"{}\" y=\"{y2}\" dy=\"0.35em\" font-size=\"{}\" fill=\"{ink}\">{}</text></g>",
            coord(x, 2),
            coord(x + 22.0, 2),
            coord(x + 28.0, 2),
            style::SMALL_SIZE,
            esc(name),
            y2 = coord(y, 2)
        );
    }
    let t_end = if t_end > 0.0 { t_end } else { 1.0 };
    let px = |t: f64| PLOT_LEFT + t / t_end * PLOT_WIDTH;
    for (k, p) in panels.iter().enumerate() {
        let top = top0 + k as f64 * (PANEL_H + PANEL_GAP);
        let (lo, hi) = fit(p);
        let py = |y: f64| top + PANEL_H - (y - lo) / (hi - lo) * PANEL_H;
        let _ = writeln!(s, "<g class=\"panel\" data-panel=\"{}\">", p.name);
        let _ = writeln!(
            s,
            "<rect x=\"{PLOT_LEFT}\" y=\"{}\" width=\"{PLOT_WIDTH}\" height=\"{PANEL_H}\" fill=\"none\" stroke=\"{ink}\"/>",
            coord(top, 2)
        );
        for t in style::ticks(0.0, t_end, 10) {
            let x = coord(px(t), 2);
            let _ = writeln!(
                s,
                "<line x1=\"{x}\" y1=\"{}\" x2=\"{x}\" y2=\"{}\" stroke=\"{}\"/>\
                 <text x=\"{x}\" y=\"{}\" font-size=\"{}\" text-anchor=\"middle\" fill=\"{ink}\">{}</text>",
                coord(top, 2),
                coord(top + PANEL_H, 2),
                style::GRID.hex(),
                coord(top + PANEL_H + 15.0, 2),
                style::SMALL_SIZE,
                style::tick(t, (0.0, t_end))
            );
        }
        for y in style::ticks(lo, hi, 5) {
            let yy = coord(py(y), 2);
            let _ = writeln!(
                s,
                "<line x1=\"{PLOT_LEFT}\" y1=\"{yy}\" x2=\"{}\" y2=\"{yy}\" stroke=\"{}\"/>\
                 <text x=\"{}\" y=\"{yy}\" dy=\"0.35em\" font-size=\"{}\" text-anchor=\"end\" fill=\"{ink}\">{}</text>",
                coord(PLOT_LEFT + PLOT_WIDTH, 2),
                style::GRID.hex(),
                coord(PLOT_LEFT - 6.0, 2),
                style::SMALL_SIZE,
                style::tick(y, (lo, hi))
            );
        }
        for l in &p.levels {
            let yy = coord(py(l.y), 2);
            let _ = writeln!(
                s,
                "<line class=\"level\" x1=\"{PLOT_LEFT}\" y1=\"{yy}\" x2=\"{}\" y2=\"{yy}\" stroke=\"{}\" stroke-dasharray=\"6 4\"/>\
                 <text x=\"{}\" y=\"{}\" font-size=\"{}\" text-anchor=\"end\" fill=\"{}\">{}</text>",
                coord(PLOT_LEFT + PLOT_WIDTH, 2),
                style::MUTED.hex(),
                coord(PLOT_LEFT + PLOT_WIDTH - 4.0, 2),
                coord(py(l.y) - 4.0, 2),
                style::SMALL_SIZE,
                style::MUTED.hex(),
                esc(&l.label)
            );
        }
        // Earlier runs wider, so that a later run's curve on top of an earlier one leaves
        // it visible as a halo.
        for c in &p.curves {
            let width = f64::from(style::SERIES_WIDTH) + 1.2 * (names.len() - 1 - c.run) as f64;
            let mut d = String::new();
            let mut pen = false;
            for &(t, y) in &c.points {
                if !(t.is_finite() && y.is_finite()) {
                    pen = false;
                    continue;
                }
                let _ = write!(
                    d,
                    "{}{} {}",
                    if pen { "L" } else { "M" },
                    coord(px(t), 2),
                    coord(py(y.clamp(lo, hi)), 2)
                );
                pen = true;
            }
            let _ = writeln!(
                s,
                "<path class=\"curve\" data-run=\"{}\" d=\"{d}\" fill=\"none\" stroke=\"{}\" stroke-width=\"{}\" stroke-linejoin=\"round\"/>",
                c.run,
                run_colour(c.run).hex(),
                coord(width, 2)
            );
        }
        let cy = coord(top + 0.5 * PANEL_H, 2);
        let _ = writeln!(
            s,
            "<text x=\"20\" y=\"{cy}\" font-size=\"{}\" text-anchor=\"middle\" fill=\"{ink}\" transform=\"rotate(-90 20 {cy})\">{}</text>",
            style::FONT_SIZE,
            esc(&p.y_desc)
        );
        let _ = writeln!(
            s,
            "<text x=\"{}\" y=\"{}\" font-size=\"{}\" text-anchor=\"middle\" fill=\"{ink}\">time t [s]</text>",
            coord(PLOT_LEFT + 0.5 * PLOT_WIDTH, 2),
            coord(top + PANEL_H + 33.0, 2),
            style::FONT_SIZE
        );
        s.push_str("</g>\n");
    }
    s.push_str("</svg>\n");
    s
}

/// The runs' beta and |v_C| against time (Fig. 7), with the 90 deg line of Phase II's
/// apex; runs without motion have no curve.
pub fn motion_svg(runs: &[Run]) -> String {
    let mut beta = Panel {
        name: "beta",
        y_desc: "\u{3b2} [deg]".into(),
        curves: Vec::new(),
        levels: vec![Level {
            y: 90.0,
            label: "90 deg: Phase II apex".into(),
        }],
    };
    let mut speed = Panel {
        name: "speed",
        y_desc: "|v_C| [m/s]".into(),
        curves: Vec::new(),
        levels: Vec::new(),
    };
    let mut t_end: f64 = 0.0;
    for (i, r) in runs.iter().enumerate() {
        let tr = &r.data.trajectory;
        if tr.is_empty() {
            continue;
        }
        t_end = t_end.max(tr.span().1);
        let rows = thinned(tr.len(), &tr.event);
        beta.curves.push(Curve {
            run: i,
            points: rows.iter().map(|&k| (tr.t[k], tr.beta_deg[k])).collect(),
        });
        speed.curves.push(Curve {
            run: i,
            points: rows.iter().map(|&k| (tr.t[k], tr.speed[k])).collect(),
        });
    }
    overlay_svg(
        "Fig. 7 compared: \u{3b2} and |v_C| against time",
        &legend_names(runs),
        &[beta, speed],
        t_end,
    )
}

/// The runs' signed friction ratios mu_1 (rear contact) and mu_2 (front contact) against
/// time (Fig. 8), with each available friction coefficient as +-mu lines; `None` when no
/// run has forces.
pub fn friction_svg(runs: &[Run]) -> Option<String> {
    let mut panels: Vec<Panel> = (1..=2)
        .map(|j| Panel {
            name: if j == 1 { "mu1" } else { "mu2" },
            y_desc: format!(
                "\u{3bc}{j} = tangential / normal ({})",
                if j == 1 { "rear" } else { "front" }
            ),
            curves: Vec::new(),
            levels: Vec::new(),
        })
        .collect();
    let mut t_end: f64 = 0.0;
    let mut mus: Vec<f64> = Vec::new();
    for (i, r) in runs.iter().enumerate() {
        let Some(f) = &r.data.forces else { continue };
        let tr = &r.data.trajectory;
        if f.t.is_empty() || f.t.len() != tr.len() {
            continue;
        }
        t_end = t_end.max(tr.span().1);
        let rows = thinned(tr.len(), &tr.event);
        for (j, panel) in panels.iter_mut().enumerate() {
            if let Some(c) = f.contacts.iter().find(|c| c.index == j + 1) {
                panel.curves.push(Curve {
                    run: i,
                    points: rows.iter().map(|&k| (f.t[k], c.mu_signed[k])).collect(),
                });
            }
        }
        if let Some(mu) = r.data.summary.config.robot.friction_coefficient
            && !mus.contains(&mu)
        {
            mus.push(mu);
        }
    }
    if panels.iter().all(|p| p.curves.is_empty()) {
        return None;
    }
    for p in &mut panels {
        for &mu in &mus {
            p.levels.push(Level {
                y: mu,
                label: format!("+\u{3bc} = {}", num(mu)),
            });
            p.levels.push(Level {
                y: -mu,
                label: format!("\u{2212}\u{3bc} = {}", num(mu)),
            });
        }
    }
    Some(overlay_svg(
        "Fig. 8 compared: signed friction ratios against time",
        &legend_names(runs),
        &panels,
        t_end,
    ))
}

/// The runs' actuator force along each contact end (Fig. 8's F_m1, F_m2), `None` without
/// forces.
pub fn contact_force_svg(runs: &[Run]) -> Option<String> {
    let mut panels: Vec<Panel> = (1..=2)
        .map(|j| Panel {
            name: if j == 1 { "fm1" } else { "fm2" },
            y_desc: format!(
                "F_m{j} [N] ({})",
                if j == 1 { "rear end" } else { "front end" }
            ),
            curves: Vec::new(),
            levels: Vec::new(),
        })
        .collect();
    let mut t_end: f64 = 0.0;
    for (i, r) in runs.iter().enumerate() {
        let tr = &r.data.trajectory;
        let rows = thinned(tr.len(), &tr.event);
        for (j, panel) in panels.iter_mut().enumerate() {
            if let Some(v) = contact_end_force(&r.data, j + 1) {
                t_end = t_end.max(tr.span().1);
                panel.curves.push(Curve {
                    run: i,
                    points: rows.iter().map(|&k| (tr.t[k], v[k])).collect(),
                });
            }
        }
    }
    if panels.iter().all(|p| p.curves.is_empty()) {
        return None;
    }
    Some(overlay_svg(
        "Fig. 8 compared: actuator force along the rear and front contact ends",
        &legend_names(runs),
        &panels,
        t_end,
    ))
}

fn legend_names(runs: &[Run]) -> Vec<String> {
    runs.iter()
        .map(|r| {
            if r.data.has_motion() {
                r.name.clone()
            } else {
                format!("{} (did not start: no curve)", r.name)
            }
        })
        .collect()
}

/// One row of the summary table: its label and one cell per run.
pub struct TableRow {
    /// Row id (`data-row`).
    pub id: String,
    /// What the row shows.
    pub label: String,
    /// One cell text per run.
    pub cells: Vec<String>,
    /// Per run: whether the cell shows a failure.
    pub failed: Vec<bool>,
}

fn opt(v: Option<f64>) -> String {
    v.map_or_else(|| "\u{2013}".to_string(), num)
}

fn opt_count(v: Option<impl ToString>) -> String {
    v.map_or_else(|| "\u{2013}".to_string(), |n| n.to_string())
}

/// The summary table: one row per quantity, one column per run.
pub fn table_rows(runs: &[Run]) -> Vec<TableRow> {
    let mut rows = Vec::new();
    let mut row = |id: &str, label: &str, f: &dyn Fn(&SummaryRecord) -> (String, bool)| {
        let (cells, failed) = runs.iter().map(|r| f(&r.data.summary)).unzip();
        rows.push(TableRow {
            id: id.to_string(),
            label: label.to_string(),
            cells,
            failed,
        });
    };
    row("source", "config", &|s| {
        (
            s.source
                .as_ref()
                .map_or("?".to_string(), ToString::to_string),
            false,
        )
    });
    row("verdict", "verdict", &|s| {
        (
            if s.feasible { "feasible" } else { "infeasible" }.to_string(),
            !s.feasible,
        )
    });
    row("outcome", "outcome", &|s| {
        (
            s.outcome.status.name().to_string(),
            s.outcome.status != Status::Completed,
        )
    });
    row("cycles_completed", "cycles completed", &|s| {
        (
            format!(
                "{} of {}",
                opt_count(s.outcome.cycles_completed),
                opt_count(s.config.simulation.cycles)
            ),
            false,
        )
    });
    row("failed_checks", "failed checks", &|s| {
        let failed: Vec<&str> = s
            .checks
            .iter()
            .filter(|c| !c.ok)
            .map(|c| c.name.as_str())
            .collect();
        if failed.is_empty() {
            ("none".into(), false)
        } else {
            (failed.join(", "), true)
        }
    });
    row("allowed_checks", "allowed (--allow)", &|s| {
        (
            if s.allowed_checks.is_empty() {
                "\u{2013}".into()
            } else {
                s.allowed_checks.join(", ")
            },
            false,
        )
    });
    // Every check any run has, in the library's order.
    for kind in CheckKind::ALL {
        if !runs
            .iter()
            .any(|r| r.data.summary.checks.iter().any(|c| c.name == kind.name()))
        {
            continue;
        }
        let label = format!("margin: {} [{}]", kind.name(), kind.unit());
        row(&format!("check:{}", kind.name()), &label, &|s| match s
            .checks
            .iter()
            .find(|c| c.name == kind.name())
        {
            Some(c) => (
                format!(
                    "{} {}",
                    if c.ok { "pass" } else { "FAIL" },
                    c.margin
                        .map_or_else(|| "\u{2013}".to_string(), style::signed)
                ),
                !c.ok,
            ),
            None => ("not evaluated".into(), false),
        });
    }
    row("theta0_deg", "\u{3b8}0 [deg]", &|s| {
        (opt(s.config.gait.theta0_deg), false)
    });
    row("legs", "N legs", &|s| {
        (s.config.robot.legs.to_string(), false)
    });
    row("impact_model", "impact model", &|s| {
        (
            s.config.gait.impact_model.clone().unwrap_or_default(),
            false,
        )
    });
    row("force_model", "force model", &|s| {
        (s.force_model().unwrap_or("\u{2013}").to_string(), false)
    });
    row("step_length_m", "step length a [m]", &|s| {
        (num(s.geometry.step_length_m), false)
    });
    row("phase1_duration_s", "Phase I duration [s]", &|s| {
        (num(s.geometry.phase1_duration_s), false)
    });
    row(
        "speed_before_braking_mps",
        "speed before braking, cycle 0 [m/s]",
        &|s| {
            (
                opt(s.cycles.first().and_then(|c| c.speed_before_braking_mps)),
                false,
            )
        },
    );
    row(
        "average_speed_mps",
        "average speed, completed cycles [m/s]",
        &|s| (opt(average_speed_mps(s)), false),
    );
    row(
        "impact_loss_j",
        "kinetic energy lost at the impacts [J]",
        &|s| (opt(impact_loss_j(s)), false),
    );
    let energy = |s: &SummaryRecord| s.forces.as_ref().and_then(|f| f.energy.clone());
    row(
        "total_input_j",
        "actuator input, completed cycles [J]",
        &|s| (opt(energy(s).and_then(|e| e.total_input_j)), false),
    );
    row("cost_of_transport", "cost of transport [-]", &|s| {
        (opt(energy(s).and_then(|e| e.cost_of_transport)), false)
    });
    let peak = |s: &SummaryRecord, f: fn(&PeaksRecord) -> &Option<PeakRecord>| {
        s.forces
            .as_ref()
            .and_then(|x| x.run.as_ref())
            .and_then(|r| f(&r.all).as_ref())
            .and_then(|p| p.value)
    };
    row("max_actuator_force_n", "peak |F_m| [N]", &|s| {
        (opt(peak(s, |p| &p.max_actuator_force_n)), false)
    });
    row("max_mu_required", "largest required friction ratio", &|s| {
        (opt(peak(s, |p| &p.max_mu_required)), false)
    });
    row("min_normal_force_n", "least normal force [N]", &|s| {
        (opt(peak(s, |p| &p.min_normal_force_n)), false)
    });
    row("samples", "samples", &|s| (opt_count(s.samples), false));
    row("end_time_s", "end time [s]", &|s| {
        (opt(s.end_time_s), false)
    });
    rows
}

/// The comparison page.
pub fn render_html(runs: &[Run]) -> String {
    let mut s = String::with_capacity(256 * 1024);
    let names: Vec<&str> = runs.iter().map(|r| r.name.as_str()).collect();
    crate::report::html::page_head(
        &mut s,
        &format!("diametral compare: {}", names.join(" vs ")),
        "\ntr.differs th { background: #fff4d6; }\n",
    );
    s.push_str("</head>\n<body>\n");
    let _ = writeln!(
        s,
        "<h1>Comparison of {} runs: {}</h1>",
        runs.len(),
        esc(&names.join(" vs "))
    );
    let _ = writeln!(
        s,
        "<p class=\"sub\">diametral {} \u{b7} one colour per run in every figure; rows whose values differ are marked.</p>",
        env!("CARGO_PKG_VERSION")
    );
    s.push_str("<ul id=\"runs\">\n");
    for (i, r) in runs.iter().enumerate() {
        let _ = writeln!(
            s,
            "<li data-run=\"{i}\"><span style=\"color:{}\">\u{25a0}</span> <b>{}</b>: {} \
             (<code>{}</code>)</li>",
            run_colour(i).hex(),
            esc(&r.name),
            esc(&crate::report::html::run_label(&r.data)),
            esc(&r.dir.display().to_string())
        );
    }
    s.push_str("</ul>\n<h2 id=\"summary\">Summaries</h2>\n<div class=\"scroll\">\n");
    s.push_str("<table id=\"compare-table\">\n<tr><th>quantity</th>");
    for (i, r) in runs.iter().enumerate() {
        let _ = write!(
            s,
            "<th data-run=\"{i}\"><span style=\"color:{}\">\u{25a0}</span> {}</th>",
            run_colour(i).hex(),
            esc(&r.name)
        );
    }
    s.push_str("</tr>\n");
    for row in table_rows(runs) {
        let differs = row.cells.iter().any(|c| *c != row.cells[0]);
        let _ = write!(
            s,
            "<tr data-row=\"{}\"{}><th>{}</th>",
            esc(&row.id),
            if differs { " class=\"differs\"" } else { "" },
            esc(&row.label)
        );
        for (c, bad) in row.cells.iter().zip(&row.failed) {
            let _ = write!(
                s,
                "<td{}>{}</td>",
                if *bad { " class=\"fail\"" } else { "" },
                esc(c)
            );
        }
        s.push_str("</tr>\n");
    }
    s.push_str("</table>\n</div>\n<h2 id=\"plots\">Figures</h2>\n");
    let figure = |s: &mut String, id: &str, svg: &str, caption: &str| {
        let _ = writeln!(
            s,
            "<figure class=\"plot\" id=\"{id}\">\n{}<figcaption>{}</figcaption>\n</figure>",
            svg,
            esc(caption)
        );
    };
    figure(
        &mut s,
        "fig-motion",
        &motion_svg(runs),
        "The paper's Fig. 7 quantities of every run: the angle \u{3b2} of the pivot leg (Phase II \
         passes its apex at 90 deg) and the speed of the centre C.",
    );
    match contact_force_svg(runs) {
        Some(svg) => figure(
            &mut s,
            "fig-contact-forces",
            &svg,
            "Fig. 8: the actuator force along the rear and front contact ends of every run with forces.",
        ),
        None => s.push_str("<p class=\"note\">No run has forces.</p>\n"),
    }
    if let Some(svg) = friction_svg(runs) {
        figure(
            &mut s,
            "fig-friction",
            &svg,
            "Fig. 8: the signed friction ratios \u{3bc}1 (rear) and \u{3bc}2 (front) of every run with \
             forces, with each run's available coefficient as \u{b1}\u{3bc} lines.",
        );
    }
    let _ = writeln!(
        s,
        "<footer>Made by diametral {} from the runs' summary.json, trajectory.csv, legs.csv and \
         forces.csv.</footer>\n</body>\n</html>",
        env!("CARGO_PKG_VERSION")
    );
    s
}

/// `compare`: read every run (input errors before anything is written), then write the page
/// atomically.
pub fn run(args: &CompareArgs) -> Result<String> {
    let runs = read_runs(&args.runs)?;
    if args
        .out
        .extension()
        .is_none_or(|e| !e.eq_ignore_ascii_case("html"))
    {
        return Err(InputError::new(format!(
            "invalid --out `{}`: must be an .html file",
            args.out.display()
        ))
        .into());
    }
    let (dir, name) = crate::output::split_file_path(&args.out)?;
    let html = render_html(&runs);
    let mut set = OutputSet::create(&dir)?;
    set.stage(&name, |w| Ok(w.write_all(html.as_bytes())?))?;
    set.commit()
        .with_context(|| format!("cannot write `{}`", args.out.display()))?;
    Ok(format!(
        "compared {} runs ({})\nwrote {}\n",
        runs.len(),
        runs.iter()
            .map(|r| r.name.as_str())
            .collect::<Vec<_>>()
            .join(", "),
        args.out.display()
    ))
}
