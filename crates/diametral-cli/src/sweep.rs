//! `diametral sweep`: a grid of designs around a config, one CSV row per design.
//!
//! The grid is the library's [`diametral::sweep::SweepGrid`]; this module parses the flags,
//! runs the grid's designs in parallel and writes the CSV. `--vary KEY=START:STOP:STEP`
//! (repeatable) names any numeric config key of the key table that can change a result
//! (float or integer; `gait.profile.*` keys of the config's profile kind; output-only keys
//! such as `simulation.sample_rate_hz` are refused). Values run from START to STOP
//! inclusive (STOP counts when it is within 1e-9 relative of a step), the grid is the
//! Cartesian product, and rows come in lexicographic order of the `--vary` flags (the first
//! key varies slowest). Each design is [`diametral::sweep::evaluate_config`] (the config
//! validated against the key table, then the summary-only evaluation); designs are
//! evaluated in parallel (rayon) with the row order fixed by the index. A design the
//! library rejects (e.g. theta0 outside its range for that N) is a row with status
//! `invalid` and the reason, not an abort.
//!
//! The CSV is written through [`crate::output::OutputSet`] only after every design has been
//! evaluated: interrupting a sweep leaves no file, and never a half-written one (sweeps are
//! not resumable: a rerun starts over).

use std::fmt::Write as _;
use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result};
use clap::Args;
use rayon::prelude::*;
use serde::Serialize;

use crate::config::{self, ConfigSource, LoadedConfig};
use crate::error::InputError;
use crate::heatmap;
use crate::output::OutputSet;
use crate::progress::Progress;
use crate::summary::{SourceRecord, Tool};

pub use diametral::sweep::{Axis, MAX_DESIGNS, METRICS, Row, SweepGrid};

/// Result columns of `sweep.csv`, after one column per varied key.
pub const RESULT_COLUMNS: &[&str] = &[
    "feasible",
    "status",
    "first_failed_check",
    "first_failed_margin",
    "step_length_m",
    "period_s",
    "average_speed_mps",
    "peak_actuator_force_n",
    "max_mu_required",
    "cost_of_transport",
    "reason",
];

/// Arguments of `sweep`.
#[derive(Debug, Args)]
pub struct SweepArgs {
    /// The base config.
    #[command(flatten)]
    pub source: ConfigSource,
    /// A numeric config key and its values, KEY=START:STOP:STEP (START <= STOP, STEP > 0;
    /// STOP included). Repeat for a grid; the first key varies slowest.
    #[arg(
        long = "vary",
        value_name = "KEY=START:STOP:STEP",
        allow_hyphen_values = true
    )]
    pub vary: Vec<String>,
    /// The CSV file to write (atomically, when every design is done).
    #[arg(long, value_name = "FILE.csv", default_value = "sweep.csv")]
    pub out: PathBuf,
    /// Also write an SVG of METRIC (a numeric result column) over the first two varied
    /// keys (every design with a value coloured, infeasible ones hatched, the feasible
    /// region outlined) and a map of each design's first failing check.
    #[arg(long, value_name = "METRIC")]
    pub heatmap: Option<String>,
    /// Where to write the heatmap (default: the CSV path with extension .svg).
    #[arg(long, value_name = "FILE.svg")]
    pub heatmap_out: Option<PathBuf>,
    /// Worker threads, 1 to 4 per core (default: one per core).
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Parses one `--vary KEY=START:STOP:STEP` for a config whose profile is `kind`.
pub fn parse_vary(text: &str, kind: &'static str) -> Result<Axis, InputError> {
    let bad = |why: String| InputError::new(format!("invalid --vary `{text}`: {why}"));
    let (key, range) = text
        .split_once('=')
        .ok_or_else(|| bad("must be KEY=START:STOP:STEP".into()))?;
    let key = key.trim();
    // The key first, so a bad key is named even when the values are bad too.
    diametral::sweep::sweepable(key, kind).map_err(|e| bad(e.to_string()))?;
    let parts: Vec<&str> = range.split(':').collect();
    let [a, b, c] = parts[..] else {
        return Err(bad("the values must be START:STOP:STEP".into()));
    };
    let num = |name: &str, s: &str| -> Result<f64, InputError> {
        let v: f64 = s
            .trim()
            .parse()
            .map_err(|_| bad(format!("{name} = `{s}` is not a number")))?;
        if !v.is_finite() {
            return Err(bad(format!("{name} = `{s}` must be finite")));
        }
        Ok(v)
    };
    let (start, stop, step) = (num("START", a)?, num("STOP", b)?, num("STEP", c)?);
    Axis::stepped(key, start, stop, step, kind).map_err(|e| bad(e.to_string()))
}

/// A validated sweep, ready to run.
#[derive(Debug, Clone)]
pub struct Plan {
    /// The base config.
    pub loaded: LoadedConfig,
    /// The grid of designs (the library's).
    pub grid: SweepGrid,
    /// The varied keys (the grid's axes).
    pub axes: Vec<Axis>,
    /// Number of designs.
    pub designs: u64,
}

/// Validates the config and the `--vary` flags.
pub fn plan(loaded: LoadedConfig, vary: &[String]) -> Result<Plan, InputError> {
    loaded.validate()?;
    if vary.is_empty() {
        return Err(InputError::new(
            "give at least one --vary KEY=START:STOP:STEP (e.g. --vary gait.theta0_deg=62:88:2)",
        ));
    }
    if vary.len() > 32 {
        return Err(InputError::new(format!(
            "invalid --vary: {} keys given, at most 32",
            vary.len()
        )));
    }
    let kind = loaded.config.profile_kind();
    let mut axes: Vec<Axis> = Vec::new();
    for v in vary {
        axes.push(parse_vary(v, kind)?);
    }
    let grid = SweepGrid::new(loaded.config.clone(), axes.clone()).map_err(|e| match e {
        diametral::sweep::GridError::Duplicate { axis, .. } => {
            InputError::new(format!("invalid --vary `{}`: {e}", vary[axis]))
        }
        e => InputError::new(format!("invalid --vary: {e}")),
    })?;
    Ok(Plan {
        loaded,
        designs: grid.len(),
        grid,
        axes,
    })
}

/// Evaluates every design of `plan` on the current rayon pool, in row order, calling
/// `progress` with the number done after each chunk.
pub fn run_plan(plan: &Plan, mut progress: impl FnMut(u64)) -> Vec<Row> {
    const CHUNK: u64 = 8192;
    let mut rows = Vec::with_capacity(plan.designs as usize);
    let mut start = 0;
    while start < plan.designs {
        let end = (start + CHUNK).min(plan.designs);
        let chunk: Vec<Row> = (start..end)
            .into_par_iter()
            // One workspace per rayon work split, reused for its designs.
            .map_init(diametral::Workspace::default, |ws, i| {
                plan.grid.evaluate_with(i, ws)
            })
            .collect();
        rows.extend(chunk);
        start = end;
        progress(start);
    }
    rows
}

/// Writes `sweep.csv`.
pub fn write_csv(axes: &[Axis], rows: &[Row], w: &mut dyn Write) -> Result<()> {
    let mut out = csv::Writer::from_writer(w);
    let header: Vec<&str> = axes
        .iter()
        .map(|a| a.spec.path)
        .chain(RESULT_COLUMNS.iter().copied())
        .collect();
    out.write_record(&header)?;
    // Each axis value's text, formatted once (a row repeats one of them per axis).
    let texts: Vec<Vec<String>> = axes
        .iter()
        .map(|a| a.values.iter().map(|&v| a.text(v)).collect())
        .collect();
    let mut picks = vec![0usize; axes.len()];
    // One buffer for the numbers of every row, written as `Display` writes them (the
    // shortest round-trip digits, no exponent; `crate::decimal`).
    let mut num = String::new();
    let mut field = |out: &mut csv::Writer<&mut dyn Write>, v: Option<f64>| {
        num.clear();
        if let Some(x) = v {
            crate::decimal::push_display(&mut num, x);
        }
        out.write_field(&num)
    };
    for (index, row) in rows.iter().enumerate() {
        diametral::sweep::decode(axes, index as u64, &mut picks);
        for (t, &p) in texts.iter().zip(&picks) {
            out.write_field(&t[p])?;
        }
        match row {
            Row::Done(s) => {
                out.write_field(if s.feasible { "true" } else { "false" })?;
                out.write_field(s.status.name())?;
                out.write_field(s.first_failed_check.unwrap_or(""))?;
                field(&mut out, s.first_failed_margin)?;
                field(&mut out, Some(s.step_length_m))?;
                field(&mut out, s.period_s)?;
                field(&mut out, s.average_speed_mps)?;
                field(&mut out, s.peak_actuator_force_n)?;
                field(&mut out, s.max_mu_required)?;
                field(&mut out, s.cost_of_transport)?;
                out.write_field("")?;
            }
            Row::Invalid(reason) => {
                out.write_field("false")?;
                out.write_field("invalid")?;
                for _ in 0..8 {
                    out.write_field("")?;
                }
                out.write_field(reason)?;
            }
        }
        out.write_record(None::<&[u8]>)?;
    }
    out.flush()?;
    Ok(())
}

/// The `--json` object of `sweep`.
#[derive(Debug, Clone, Serialize)]
pub struct SweepRecord {
    /// The tool.
    pub tool: Tool,
    /// Where the base config came from.
    pub source: SourceRecord,
    /// The varied keys, in `--vary` order, with their number of values.
    pub keys: Vec<KeyRecord>,
    /// Number of designs (rows).
    pub designs: u64,
    /// Feasible designs.
    pub feasible: u64,
    /// Designs the library rejected (status `invalid`).
    pub invalid: u64,
    /// The files written.
    pub files: Vec<String>,
    /// Wall time of the evaluations [s].
    pub elapsed_s: f64,
    /// Designs per second (wall time).
    pub designs_per_s: f64,
    /// Worker threads.
    pub threads: usize,
}

/// One varied key in the `--json` object.
#[derive(Debug, Clone, Serialize)]
pub struct KeyRecord {
    /// Dotted config key.
    pub key: &'static str,
    /// First value.
    pub start: f64,
    /// Last value.
    pub stop: f64,
    /// Number of values.
    pub values: usize,
}

/// `sweep`: validate, evaluate every design, then write the CSV (and heatmap) atomically.
pub fn run(args: &SweepArgs) -> Result<String> {
    let loaded = config::load(
        args.source.config.as_deref(),
        args.source.preset.as_deref(),
        None,
    )?;
    let source = loaded.source.clone();
    let plan = plan(loaded, &args.vary)?;
    let metric = match &args.heatmap {
        None => None,
        Some(m) => {
            if !METRICS.contains(&m.as_str()) {
                return Err(InputError::new(format!(
                    "invalid --heatmap `{m}`: must be a numeric result column: {}",
                    METRICS.join(", ")
                ))
                .into());
            }
            if plan.axes.len() < 2 {
                return Err(InputError::new(format!(
                    "invalid --heatmap `{m}`: a heatmap needs at least two --vary keys (its axes), {} given",
                    plan.axes.len()
                ))
                .into());
            }
            let cells = plan.axes[0].values.len() * plan.axes[1].values.len();
            if cells > heatmap::MAX_CELLS {
                return Err(InputError::new(format!(
                    "invalid --heatmap `{m}`: the map would have {cells} cells ({} x {}), more than {}; use coarser steps for the first two --vary keys",
                    plan.axes[0].values.len(),
                    plan.axes[1].values.len(),
                    heatmap::MAX_CELLS
                ))
                .into());
            }
            Some(m.clone())
        }
    };
    if args.heatmap_out.is_some() && metric.is_none() {
        return Err(InputError::new("--heatmap-out needs --heatmap METRIC").into());
    }
    let threads = crate::workers::threads(args.threads)?;
    let (csv_dir, csv_name) = crate::output::split_file_path(&args.out)?;
    let svg = match &metric {
        None => None,
        Some(_) => {
            let path = args
                .heatmap_out
                .clone()
                .unwrap_or_else(|| args.out.with_extension("svg"));
            let (dir, name) = crate::output::split_file_path(&path)?;
            if dir == csv_dir && name == csv_name {
                return Err(InputError::new(format!(
                    "invalid --heatmap-out `{}`: it is the CSV file too",
                    path.display()
                ))
                .into());
            }
            Some((dir, name))
        }
    };

    // Nothing touches the file system before every design is evaluated.
    let pool = crate::workers::pool(threads)?;
    let bar = Progress::bar(true, plan.designs, "designs");
    let started = Instant::now();
    let rows = pool.install(|| run_plan(&plan, |done| bar.set_position(done)));
    let elapsed = started.elapsed().as_secs_f64();
    drop(bar);

    let mut files = vec![args.out.display().to_string()];
    let mut csv_set = OutputSet::create(&csv_dir)?;
    csv_set.stage(&csv_name, |w| write_csv(&plan.axes, &rows, w))?;
    let mut svg_set = None;
    if let (Some(m), Some((dir, name))) = (&metric, &svg) {
        // The title names the base config by its file name (not the path it was given by,
        // so the map is the same from any directory) or the preset.
        let label = match &source {
            config::Source::File(path) => format!(
                "config `{}`",
                path.file_name()
                    .unwrap_or(path.as_os_str())
                    .to_string_lossy()
            ),
            other => other.to_string(),
        };
        let text = heatmap::render(&plan.axes, &rows, m, &label)?;
        if *dir == csv_dir {
            csv_set.stage(name, |w| Ok(w.write_all(text.as_bytes())?))?;
        } else {
            let mut set = OutputSet::create(dir)?;
            set.stage(name, |w| Ok(w.write_all(text.as_bytes())?))?;
            svg_set = Some(set);
        }
        files.push(
            args.heatmap_out
                .clone()
                .unwrap_or_else(|| args.out.with_extension("svg"))
                .display()
                .to_string(),
        );
    }
    if let Some(set) = svg_set {
        set.commit()
            .with_context(|| "cannot write the heatmap".to_string())?;
    }
    csv_set
        .commit()
        .with_context(|| format!("cannot write `{}`", args.out.display()))?;

    let feasible = rows.iter().filter(|r| r.feasible()).count() as u64;
    let invalid = rows.iter().filter(|r| matches!(r, Row::Invalid(_))).count() as u64;
    let rec = SweepRecord {
        tool: Tool::current(),
        source: (&source).into(),
        keys: plan
            .axes
            .iter()
            .map(|a| KeyRecord {
                key: a.spec.path,
                start: a.values[0],
                stop: *a.values.last().unwrap_or(&a.values[0]),
                values: a.values.len(),
            })
            .collect(),
        designs: plan.designs,
        feasible,
        invalid,
        files,
        elapsed_s: elapsed,
        designs_per_s: plan.designs as f64 / elapsed.max(1e-12),
        threads,
    };
    if args.json {
        let mut s = serde_json::to_string_pretty(&rec)?;
        s.push('\n');
        return Ok(s);
    }
    let mut out = String::new();
    let _ = writeln!(
        out,
        "diametral {}: sweep of {source}: {} designs ({})",
        env!("CARGO_PKG_VERSION"),
        rec.designs,
        rec.keys
            .iter()
            .map(|k| format!("{} x {}", k.values, k.key))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let _ = writeln!(
        out,
        "  feasible {feasible}, infeasible {}, invalid {invalid}",
        rec.designs - feasible - invalid
    );
    let _ = writeln!(
        out,
        "  evaluated in {:.3} s on {threads} threads: {:.0} designs/s",
        elapsed, rec.designs_per_s
    );
    let _ = writeln!(out, "wrote {}", rec.files.join(", "));
    Ok(out)
}
