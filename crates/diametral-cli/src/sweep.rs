//! `diametral sweep`: a grid of designs around a config, one CSV row per design.
//!
//! `--vary KEY=START:STOP:STEP` (repeatable) names any numeric config key of
//! [`crate::schema`] (float or integer; `gait.profile.*` keys of the config's profile kind).
//! Values run from START to STOP inclusive (STOP counts when it is within 1e-9 relative of
//! a step), the grid is the Cartesian product, and rows come in lexicographic order of the
//! `--vary` flags (the first key varies slowest). Each design is a summary-only
//! [`diametral::evaluate_design`]; designs are evaluated in parallel (rayon) with the row
//! order fixed by the index. A design the library rejects (e.g. theta0 outside its range
//! for that N) is a row with status `invalid` and the reason, not an abort.
//!
//! The CSV is written through [`crate::output::OutputSet`] only after every design has been
//! evaluated: interrupting a sweep leaves no file, and never a half-written one (sweeps are
//! not resumable: a rerun starts over).

use std::fmt::Write as _;
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, Result};
use clap::Args;
use diametral::{DesignSummary, Profile, Status, evaluate_design};
use rayon::prelude::*;
use serde::Serialize;

use crate::cli::ConfigSource;
use crate::config::{self, Config, LoadedConfig};
use crate::error::InputError;
use crate::heatmap;
use crate::output::OutputSet;
use crate::schema::{self, KeySpec, ValueKind};
use crate::summary::{SourceRecord, Tool};

/// Most designs one sweep may have.
pub const MAX_DESIGNS: u64 = 10_000_000;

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
    /// Also write an SVG map of METRIC (a numeric result column) over the first two varied
    /// keys, with the feasible region outlined.
    #[arg(long, value_name = "METRIC")]
    pub heatmap: Option<String>,
    /// Where to write the heatmap (default: the CSV path with extension .svg).
    #[arg(long, value_name = "FILE.svg")]
    pub heatmap_out: Option<PathBuf>,
    /// Worker threads (default: one per core).
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// One varied key and its values.
#[derive(Debug, Clone)]
pub struct Axis {
    /// The key's schema entry.
    pub spec: &'static KeySpec,
    /// Its values, in order.
    pub values: Vec<f64>,
}

impl Axis {
    /// Whether the key is an integer key.
    pub fn integer(&self) -> bool {
        self.spec.kind == ValueKind::Integer
    }

    /// A value as CSV text: shortest round-trip float, or an integer.
    pub fn text(&self, v: f64) -> String {
        if self.integer() {
            format!("{}", v as u64)
        } else {
            format!("{v}")
        }
    }
}

/// The outcome of one design of the grid.
#[derive(Debug, Clone, PartialEq)]
pub enum Row {
    /// Evaluated.
    Done(DesignSummary),
    /// Rejected by the library, with the reason.
    Invalid(String),
}

impl Row {
    /// Whether the design is feasible.
    pub fn feasible(&self) -> bool {
        matches!(self, Row::Done(s) if s.feasible)
    }

    /// The value of a numeric result column, if it has one.
    pub fn metric(&self, column: &str) -> Option<f64> {
        let Row::Done(s) = self else { return None };
        match column {
            "first_failed_margin" => s.first_failed_margin,
            "step_length_m" => Some(s.step_length_m),
            "period_s" => s.period_s,
            "average_speed_mps" => s.average_speed_mps,
            "peak_actuator_force_n" => s.peak_actuator_force_n,
            "max_mu_required" => s.max_mu_required,
            "cost_of_transport" => s.cost_of_transport,
            _ => None,
        }
    }
}

/// Numeric result columns a heatmap can show.
pub const METRICS: &[&str] = &[
    "first_failed_margin",
    "step_length_m",
    "period_s",
    "average_speed_mps",
    "peak_actuator_force_n",
    "max_mu_required",
    "cost_of_transport",
];

fn profile_kind(p: &Profile) -> &'static str {
    match p {
        Profile::ConstantRate { .. } => "constant_rate",
        Profile::ConstantAcceleration { .. } => "constant_acceleration",
        Profile::Smooth { .. } => "smooth",
        Profile::Spline { .. } => "spline",
    }
}

/// The keys `--vary` accepts for a config whose profile is `kind`.
fn numeric_keys(kind: &str) -> Vec<&'static str> {
    schema::KEYS
        .iter()
        .filter(|k| !matches!(k.kind, ValueKind::Choice(_) | ValueKind::FloatList))
        .filter(|k| k.applies_to_profile(kind))
        .map(|k| k.path)
        .collect()
}

/// Parses one `--vary KEY=START:STOP:STEP` for a config whose profile is `kind`.
pub fn parse_vary(text: &str, kind: &str) -> Result<Axis, InputError> {
    let bad = |why: String| InputError::new(format!("invalid --vary `{text}`: {why}"));
    let (key, range) = text
        .split_once('=')
        .ok_or_else(|| bad("must be KEY=START:STOP:STEP".into()))?;
    let key = key.trim();
    let allowed = || numeric_keys(kind).join(", ");
    let spec = schema::key(key).ok_or_else(|| {
        bad(format!(
            "unknown key `{key}`; numeric keys for profile kind \"{kind}\" are {}",
            allowed()
        ))
    })?;
    if matches!(spec.kind, ValueKind::Choice(_) | ValueKind::FloatList) {
        return Err(bad(format!(
            "`{key}` is not numeric (it is {}); numeric keys are {}",
            spec.range,
            allowed()
        )));
    }
    if !spec.applies_to_profile(kind) {
        return Err(bad(format!(
            "`{key}` is not a key of the config's profile kind \"{kind}\"; numeric keys are {}",
            allowed()
        )));
    }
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
        if spec.kind == ValueKind::Integer
            && (v.fract() != 0.0 || v < 0.0 || v > f64::from(u32::MAX))
        {
            return Err(bad(format!(
                "{name} = `{s}` must be a whole number in 0..={} for the integer key `{key}` ({})",
                u32::MAX,
                spec.range
            )));
        }
        Ok(v)
    };
    let (start, stop, step) = (num("START", a)?, num("STOP", b)?, num("STEP", c)?);
    if step <= 0.0 {
        return Err(bad(format!(
            "STEP = {step} must be > 0 (values run upwards from START to STOP)"
        )));
    }
    if start > stop {
        return Err(bad(format!(
            "START = {start} must be <= STOP = {stop} (give the range in increasing order)"
        )));
    }
    let q = (stop - start) / step;
    let k = q.round();
    let (count, snap) = if (q - k).abs() <= 1e-9 * q.max(1.0) {
        (k + 1.0, true)
    } else {
        (q.floor() + 1.0, false)
    };
    if count.is_nan() || count > MAX_DESIGNS as f64 {
        return Err(bad(format!(
            "{count} values is more than the limit of {MAX_DESIGNS} designs per sweep"
        )));
    }
    let count = count as usize;
    let mut values: Vec<f64> = match decimal_grid(a, c) {
        // START + i STEP in exact decimal arithmetic, then one rounding: 0.1:0.3:0.1 gives
        // 0.1, 0.2, 0.3 (not 0.30000000000000004).
        Some((s0, ds, scale)) => (0..count).map(|i| (s0 + i as f64 * ds) / scale).collect(),
        None => (0..count).map(|i| start + i as f64 * step).collect(),
    };
    if snap && let Some(last) = values.last_mut() {
        *last = stop;
    }
    Ok(Axis { spec, values })
}

/// START and STEP as integers over a common power of ten, `(START * 10^d, STEP * 10^d,
/// 10^d)`, when both are plain decimals small enough for exact integer arithmetic.
fn decimal_grid(start: &str, step: &str) -> Option<(f64, f64, f64)> {
    fn decimals(s: &str) -> Option<usize> {
        let s = s.trim().trim_start_matches(['+', '-']);
        if s.is_empty() || !s.chars().all(|c| c.is_ascii_digit() || c == '.') {
            return None;
        }
        Some(s.split_once('.').map_or(0, |(_, f)| f.len()))
    }
    let d = decimals(start)?.max(decimals(step)?);
    if d > 15 {
        return None;
    }
    let scale = 10f64.powi(d as i32);
    let as_int = |s: &str| -> Option<f64> {
        let digits: String = s.trim().chars().filter(|c| *c != '.').collect();
        let frac = s.trim().split_once('.').map_or(0, |(_, f)| f.len());
        let n: i64 = digits.parse().ok()?;
        let n = n.checked_mul(10i64.checked_pow((d - frac) as u32)?)?;
        (n.unsigned_abs() < (1u64 << 52)).then_some(n as f64)
    };
    let (s0, ds) = (as_int(start)?, as_int(step)?);
    Some((s0, ds, scale))
}

/// Sets the config key of `spec` to `v` (the value already checked for the key's type).
pub fn set_key(c: &mut Config, spec: &KeySpec, v: f64) -> Result<(), String> {
    let u = || v as u32;
    match spec.path {
        "robot.core_radius_m" => c.robot.core_radius_m = v,
        "robot.legs" => c.robot.legs = u(),
        "robot.leg_length_m" => c.robot.leg_length_m = v,
        "robot.core_mass_kg" => c.robot.core_mass_kg = v,
        "robot.core_inertia_kgm2" => c.robot.core_inertia_kgm2 = Some(v),
        "robot.gravity_mps2" => c.robot.gravity_mps2 = v,
        "robot.min_protrusion_m" => c.robot.min_protrusion_m = v,
        "robot.friction_coefficient" => c.robot.friction_coefficient = v,
        "robot.leg_mass_kg" => c.robot.leg_mass_kg = v,
        "gait.theta0_deg" => c.gait.theta0_deg = v,
        "gait.r10_m" => c.gait.r10_m = v,
        "simulation.cycles" => c.simulation.cycles = u(),
        "simulation.sample_rate_hz" => c.simulation.sample_rate_hz = v,
        "simulation.check_points_per_mode" => c.simulation.check_points_per_mode = u(),
        path => match (&mut c.gait.profile, path) {
            (Profile::ConstantRate { rate_mps }, "gait.profile.rate_mps") => *rate_mps = v,
            (
                Profile::ConstantAcceleration { start_rate_mps, .. }
                | Profile::Smooth { start_rate_mps, .. },
                "gait.profile.start_rate_mps",
            ) => *start_rate_mps = v,
            (
                Profile::ConstantAcceleration {
                    acceleration_mps2, ..
                },
                "gait.profile.acceleration_mps2",
            ) => *acceleration_mps2 = v,
            (Profile::Smooth { end_rate_mps, .. }, "gait.profile.end_rate_mps") => {
                *end_rate_mps = v
            }
            (Profile::Smooth { duration_s, .. }, "gait.profile.duration_s") => {
                *duration_s = Some(v)
            }
            // A key added to the schema later: set it through the TOML form.
            _ => set_key_via_toml(c, path, v, spec.kind == ValueKind::Integer)?,
        },
    }
    Ok(())
}

fn set_key_via_toml(c: &mut Config, path: &str, v: f64, integer: bool) -> Result<(), String> {
    let mut table = toml::Table::try_from(&*c).map_err(|e| e.to_string())?;
    let mut parts: Vec<&str> = path.split('.').collect();
    let last = parts.pop().ok_or("empty key")?;
    let mut t = &mut table;
    for p in parts {
        t = t
            .entry(p)
            .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            .as_table_mut()
            .ok_or_else(|| format!("`{path}` is not inside a table"))?;
    }
    t.insert(
        last.to_string(),
        if integer {
            toml::Value::Integer(v as i64)
        } else {
            toml::Value::Float(v)
        },
    );
    *c = toml::Value::Table(table)
        .try_into()
        .map_err(|e: toml::de::Error| e.message().to_string())?;
    Ok(())
}

/// Evaluates the design at grid `index` (row-major, last axis fastest).
pub fn evaluate_index(base: &Config, axes: &[Axis], index: u64) -> Row {
    let mut c = base.clone();
    let mut rest = index;
    let mut picks = [0usize; 32];
    for (k, axis) in axes.iter().enumerate().rev() {
        let n = axis.values.len() as u64;
        picks[k] = (rest % n) as usize;
        rest /= n;
    }
    for (k, axis) in axes.iter().enumerate() {
        if let Err(e) = set_key(&mut c, axis.spec, axis.values[picks[k]]) {
            return Row::Invalid(format!("{}: {e}", axis.spec.path));
        }
    }
    match evaluate_design(&c.robot, &c.gait, &c.simulation, &c.forces) {
        Ok(s) => Row::Done(s),
        Err(e) => Row::Invalid(e.to_string()),
    }
}

/// The grid values of row `index`.
pub fn values_of(axes: &[Axis], index: u64) -> Vec<f64> {
    let mut out = vec![0.0; axes.len()];
    let mut rest = index;
    for (k, axis) in axes.iter().enumerate().rev() {
        let n = axis.values.len() as u64;
        out[k] = axis.values[(rest % n) as usize];
        rest /= n;
    }
    out
}

/// A validated sweep, ready to run.
#[derive(Debug, Clone)]
pub struct Plan {
    /// The base config.
    pub loaded: LoadedConfig,
    /// The varied keys.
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
    let kind = profile_kind(&loaded.config.gait.profile);
    let mut axes: Vec<Axis> = Vec::new();
    for v in vary {
        let axis = parse_vary(v, kind)?;
        if axes.iter().any(|a| a.spec.path == axis.spec.path) {
            return Err(InputError::new(format!(
                "invalid --vary `{v}`: `{}` is varied twice",
                axis.spec.path
            )));
        }
        axes.push(axis);
    }
    let designs = axes
        .iter()
        .try_fold(1u64, |acc, a| acc.checked_mul(a.values.len() as u64))
        .filter(|n| *n <= MAX_DESIGNS)
        .ok_or_else(|| {
            let total: f64 = axes.iter().map(|a| a.values.len() as f64).product();
            InputError::new(format!(
                "invalid --vary: the grid has {total} designs, more than the limit of {MAX_DESIGNS} ({})",
                axes.iter()
                    .map(|a| format!("{} values of {}", a.values.len(), a.spec.path))
                    .collect::<Vec<_>>()
                    .join(" x ")
            ))
        })?;
    Ok(Plan {
        loaded,
        axes,
        designs,
    })
}

/// Evaluates every design of `plan` on the current rayon pool, in row order, calling
/// `progress` with the number done after each chunk.
pub fn run_plan(plan: &Plan, mut progress: impl FnMut(u64)) -> Vec<Row> {
    const CHUNK: u64 = 8192;
    let base = &plan.loaded.config;
    let mut rows = Vec::with_capacity(plan.designs as usize);
    let mut start = 0;
    while start < plan.designs {
        let end = (start + CHUNK).min(plan.designs);
        let chunk: Vec<Row> = (start..end)
            .into_par_iter()
            .map(|i| evaluate_index(base, &plan.axes, i))
            .collect();
        rows.extend(chunk);
        start = end;
        progress(start);
    }
    rows
}

fn status_name(s: Status) -> &'static str {
    match s {
        Status::Completed => "completed",
        Status::Stalled => "stalled",
        Status::NotStarted => "not_started",
    }
}

fn opt(v: Option<f64>) -> String {
    v.map(|x| format!("{x}")).unwrap_or_default()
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
    let mut values = vec![0.0; axes.len()];
    let mut picks = vec![0usize; axes.len()];
    for row in rows {
        for (k, a) in axes.iter().enumerate() {
            values[k] = a.values[picks[k]];
        }
        for (a, v) in axes.iter().zip(&values) {
            out.write_field(a.text(*v))?;
        }
        match row {
            Row::Done(s) => {
                out.write_field(if s.feasible { "true" } else { "false" })?;
                out.write_field(status_name(s.status))?;
                out.write_field(s.first_failed_check.unwrap_or(""))?;
                out.write_field(opt(s.first_failed_margin))?;
                out.write_field(format!("{}", s.step_length_m))?;
                out.write_field(opt(s.period_s))?;
                out.write_field(opt(s.average_speed_mps))?;
                out.write_field(opt(s.peak_actuator_force_n))?;
                out.write_field(opt(s.max_mu_required))?;
                out.write_field(opt(s.cost_of_transport))?;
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
        // Advance the mixed-radix counter (last axis fastest).
        for k in (0..axes.len()).rev() {
            picks[k] += 1;
            if picks[k] < axes[k].values.len() {
                break;
            }
            picks[k] = 0;
        }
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

fn split_path(path: &Path) -> Result<(PathBuf, String), InputError> {
    let text = path.to_string_lossy();
    if text.ends_with(['/', '\\']) {
        return Err(InputError::new(format!(
            "invalid output path `{text}`: it must name a file, not a directory"
        )));
    }
    let name = path
        .file_name()
        .and_then(|n| n.to_str())
        .filter(|n| !n.is_empty() && !n.starts_with(crate::output::TEMP_PREFIX))
        .ok_or_else(|| {
            InputError::new(format!(
                "invalid output path `{}`: it must name a file",
                path.display()
            ))
        })?;
    let dir = match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    Ok((dir, name.to_string()))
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
    let threads = match args.threads {
        Some(0) => {
            return Err(InputError::new("invalid --threads: 0: must be an integer >= 1").into());
        }
        Some(n) => n,
        None => rayon::current_num_threads(),
    };
    let (csv_dir, csv_name) = split_path(&args.out)?;
    let svg = match &metric {
        None => None,
        Some(_) => {
            let path = args
                .heatmap_out
                .clone()
                .unwrap_or_else(|| args.out.with_extension("svg"));
            let (dir, name) = split_path(&path)?;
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
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .context("cannot start the worker threads")?;
    let bar = std::io::stderr().is_terminal().then(|| {
        let pb = indicatif::ProgressBar::new(plan.designs);
        pb.set_style(
            indicatif::ProgressStyle::with_template(
                "{spinner} [{elapsed_precise}] {bar:40} {pos}/{len} designs ({per_sec}, eta {eta})",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        pb
    });
    let started = Instant::now();
    let rows = pool.install(|| {
        run_plan(&plan, |done| {
            if let Some(pb) = &bar {
                pb.set_position(done);
            }
        })
    });
    let elapsed = started.elapsed().as_secs_f64();
    if let Some(pb) = &bar {
        pb.finish_and_clear();
    }

    let mut files = vec![args.out.display().to_string()];
    let mut csv_set = OutputSet::create(&csv_dir)?;
    csv_set.stage(&csv_name, |w| write_csv(&plan.axes, &rows, w))?;
    let mut svg_set = None;
    if let (Some(m), Some((dir, name))) = (&metric, &svg) {
        let text = heatmap::render(&plan.axes, &rows, m)?;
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
