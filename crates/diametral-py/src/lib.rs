//! `diametral._native`: the Python bindings of the `diametral` library (PyO3).
//!
//! This module is the thin native layer under the pure-Python package `diametral`
//! (`python/diametral/`), which adds the public names, docstrings, dict-like access,
//! numpy object arrays and pandas. Everything here reuses the library and the CLI crate
//! (`diametral-cli` as a library): configs are parsed and validated by the CLI's config code,
//! runs are written by the CLI's writers (so `Run.save` is byte-identical to
//! `diametral simulate` by construction), sweeps run the CLI's sweep plan.
//!
//! Errors: invalid input is `ConfigError` (a `ValueError`) with the CLI's message; a panic
//! in Rust is caught at this boundary and raised as `InternalError` (a `RuntimeError`);
//! failures while writing files are `OSError`.
#![warn(missing_docs)]

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;
use std::sync::OnceLock;

use diametral::Simulation;
use diametral::forces::{ForceAnalysis, ForceSeries, simulate_with_forces};
use diametral_cli::config::{self, LoadedConfig, Source};
use diametral_cli::error::InputError;
use diametral_cli::schema::{self, ValueKind};
use diametral_cli::sweep::{self as cli_sweep, Axis, Plan, Row};
use diametral_cli::{commands, design, show, tables};
use numpy::PyArray1;
use pyo3::create_exception;
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyBytes, PyDict, PyFloat, PyInt, PyList, PyString};

create_exception!(
    diametral,
    ConfigError,
    PyValueError,
    "Invalid input: a bad config, key or value. The message is the one the CLI prints \
     (without its `error: ` prefix): it names the source, the field, its value and the \
     allowed range."
);
create_exception!(
    diametral,
    InternalError,
    PyRuntimeError,
    "A bug in diametral: a Rust panic caught at the Python boundary (please report it)."
);

fn config_error(e: InputError) -> PyErr {
    ConfigError::new_err(e.message().to_string())
}

/// Runs `f`, turning a Rust panic into `InternalError` so that no panic crosses into Python.
fn guard<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(r) => r,
        Err(payload) => {
            let what = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".to_string());
            Err(InternalError::new_err(format!(
                "internal error in diametral (please report it): {what}"
            )))
        }
    }
}

// ---------------------------------------------------------------------------------------
// Configs

/// A validated config with its source (preset or file); immutable.
#[pyclass(frozen, module = "diametral._native", name = "NativeConfig")]
#[derive(Clone)]
pub struct NativeConfig {
    loaded: LoadedConfig,
}

impl NativeConfig {
    fn validated(loaded: LoadedConfig) -> PyResult<Self> {
        loaded.validate().map_err(config_error)?;
        Ok(Self { loaded })
    }
}

/// The value of a Python object as a TOML value (`None` for Python `None`: remove the key).
fn toml_value(source: &Source, key: &str, v: &Bound<'_, PyAny>) -> PyResult<Option<toml::Value>> {
    if v.is_none() {
        return Ok(None);
    }
    if v.is_instance_of::<PyBool>() {
        return Ok(Some(toml::Value::Boolean(v.extract()?)));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(Some(toml::Value::Float(v.extract()?)));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(Some(toml::Value::String(v.extract()?)));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, item) in d.iter() {
            let k: String = k.extract().map_err(|_| {
                ConfigError::new_err(format!("{source}: `{key}`: table keys must be strings"))
            })?;
            if let Some(value) = toml_value(source, &format!("{key}.{k}"), &item)? {
                t.insert(k, value);
            }
        }
        return Ok(Some(toml::Value::Table(t)));
    }
    // Python ints and anything with __index__ (numpy integers).
    if let Ok(i) = v.extract::<i64>() {
        return Ok(Some(toml::Value::Integer(i)));
    }
    if v.is_instance_of::<PyInt>() {
        let range =
            schema::key(key).map_or("integer that fits in 64 bits".to_string(), |s| s.range());
        return Err(ConfigError::new_err(format!(
            "{source}: {key} = {v} is invalid: must be an {range}"
        )));
    }
    // Other numbers (numpy float32, objects with __float__).
    if let Ok(f) = v.extract::<f64>() {
        return Ok(Some(toml::Value::Float(f)));
    }
    let ty = v.get_type().name()?.to_string();
    Err(ConfigError::new_err(format!(
        "{source}: {key} = {} has the wrong type ({ty}): expected a number, an integer, a string, a dict or None",
        v.repr()?
    )))
}

/// Sets (or, with `None`, removes) the value at dotted `path` of `table`.
fn set_path(table: &mut toml::Table, path: &str, value: Option<toml::Value>) -> Result<(), String> {
    let parts: Vec<&str> = path.split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(format!(
            "invalid key `{path}`: a key is a dotted path such as `gait.theta0_deg`"
        ));
    }
    let (last, parents) = parts.split_last().expect("split yields one part");
    let mut t = table;
    for (i, p) in parents.iter().enumerate() {
        let entry = t
            .entry(p.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()));
        t = entry.as_table_mut().ok_or_else(|| {
            format!(
                "unknown key `{path}`: `{}` is a value, not a table",
                parts[..=i].join(".")
            )
        })?;
    }
    match value {
        Some(v) => {
            t.insert(last.to_string(), v);
        }
        None => {
            t.remove(*last);
        }
    }
    Ok(())
}

/// `message` without the `, line L, column C` its source prefix may carry (the location is
/// in a TOML text the caller never saw).
fn unlocated(message: &str, source: &Source) -> String {
    let prefix = format!("{source}, line ");
    match message.strip_prefix(&prefix) {
        Some(rest) => match rest.split_once(": ") {
            Some((_, msg)) => format!("{source}: {msg}"),
            None => message.to_string(),
        },
        None => message.to_string(),
    }
}

#[pymethods]
impl NativeConfig {
    /// The built-in preset `name`.
    #[staticmethod]
    fn preset(name: &str) -> PyResult<Self> {
        guard(|| {
            let loaded = config::load(None, Some(name), None).map_err(config_error)?;
            Self::validated(loaded)
        })
    }

    /// The TOML config file at `path`.
    #[staticmethod]
    fn load(path: PathBuf) -> PyResult<Self> {
        guard(|| Self::validated(config::load_file(&path).map_err(config_error)?))
    }

    /// A config from TOML `text`; `name` names it in messages and in `summary.json`.
    #[staticmethod]
    fn from_toml(text: String, name: String) -> PyResult<Self> {
        guard(|| {
            let loaded = LoadedConfig::from_text(Source::File(PathBuf::from(name)), text)
                .map_err(config_error)?;
            Self::validated(loaded)
        })
    }

    /// The config as complete, commented TOML (what `diametral show-config` prints).
    fn to_toml(&self) -> PyResult<String> {
        guard(|| Ok(show::render(&self.loaded.config, &self.loaded.source)))
    }

    /// The effective config as JSON (the `config` object of `summary.json`).
    fn to_json(&self) -> PyResult<String> {
        guard(|| {
            serde_json::to_string(&self.loaded.config)
                .map_err(|e| InternalError::new_err(e.to_string()))
        })
    }

    /// `("preset", name)` or `("file", path)`.
    fn source(&self) -> (String, String) {
        match &self.loaded.source {
            Source::Preset(n) => ("preset".into(), n.clone()),
            Source::File(p) => ("file".into(), p.display().to_string()),
        }
    }

    /// A new config with the values of `items` (dotted key, value) replaced, validated as a
    /// config file with those values would be (`None` removes a key: its default applies).
    /// Setting `gait.profile.kind` to another kind starts that profile afresh.
    fn replace(&self, items: Vec<(String, Bound<'_, PyAny>)>) -> PyResult<Self> {
        guard(|| {
            let source = self.loaded.source.clone();
            let mut table = toml::Table::try_from(&self.loaded.config)
                .map_err(|e| InternalError::new_err(e.to_string()))?;
            let mut values = Vec::with_capacity(items.len());
            for (key, v) in &items {
                values.push((key.as_str(), toml_value(&source, key, v)?));
            }
            // A new profile kind drops the old profile's keys first.
            let current_kind = self.loaded.config.gait.profile_kind_name();
            if let Some((_, Some(toml::Value::String(kind)))) =
                values.iter().find(|(k, _)| *k == "gait.profile.kind")
            {
                if kind != current_kind {
                    set_path(&mut table, "gait.profile", Some(toml::Table::new().into()))
                        .map_err(|e| ConfigError::new_err(format!("{source}: {e}")))?;
                }
            }
            for (key, v) in values {
                set_path(&mut table, key, v)
                    .map_err(|e| ConfigError::new_err(format!("{source}: {e}")))?;
            }
            let text =
                toml::to_string(&table).map_err(|e| InternalError::new_err(e.to_string()))?;
            let config = config::parse_str(&text, &source)
                .map_err(|e| ConfigError::new_err(unlocated(e.message(), &source)))?;
            Self::validated(LoadedConfig::from_config(source, config))
        })
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<NativeConfig>()
            .is_ok_and(|o| o.get().loaded.config == self.loaded.config)
    }
}

/// The profile kind name of a gait, as the config spells it.
trait ProfileKind {
    fn profile_kind_name(&self) -> &'static str;
}

impl ProfileKind for diametral::Gait {
    fn profile_kind_name(&self) -> &'static str {
        match self.profile {
            diametral::Profile::ConstantRate { .. } => "constant_rate",
            diametral::Profile::ConstantAcceleration { .. } => "constant_acceleration",
            diametral::Profile::Smooth { .. } => "smooth",
            diametral::Profile::Spline { .. } => "spline",
        }
    }
}

/// Every preset: (name, description).
#[pyfunction]
fn presets() -> Vec<(&'static str, &'static str)> {
    diametral_cli::presets::PRESETS
        .iter()
        .map(|p| (p.name, p.description))
        .collect()
}

// ---------------------------------------------------------------------------------------
// Runs

/// A finished run: the simulation and its force analysis.
#[pyclass(frozen, module = "diametral._native", name = "NativeRun")]
pub struct NativeRun {
    loaded: LoadedConfig,
    sim: Simulation,
    forces: Option<ForceAnalysis>,
    files: OnceLock<Vec<(String, Vec<u8>)>>,
}

impl NativeRun {
    fn outputs(&self) -> PyResult<&[(String, Vec<u8>)]> {
        if let Some(f) = self.files.get() {
            return Ok(f);
        }
        let f = commands::run_files(&self.sim, self.forces.as_ref(), &self.loaded)
            .map_err(|e| InternalError::new_err(format!("{e:#}")))?;
        Ok(self.files.get_or_init(|| f))
    }
}

fn columns_dict<'py>(
    py: Python<'py>,
    names: &[String],
    columns: Vec<Vec<f64>>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (name, col) in names.iter().zip(columns) {
        d.set_item(name, PyArray1::from_vec(py, col))?;
    }
    Ok(d)
}

#[pymethods]
impl NativeRun {
    /// `summary.json`, the text.
    fn summary_json(&self) -> PyResult<String> {
        guard(|| {
            let b = commands::summary_json(&self.sim, self.forces.as_ref(), &self.loaded)
                .map_err(|e| InternalError::new_err(format!("{e:#}")))?;
            String::from_utf8(b).map_err(|e| InternalError::new_err(e.to_string()))
        })
    }

    /// Whether every check passed and every cycle completed.
    fn feasible(&self) -> bool {
        self.sim.feasible()
    }

    /// The columns of `trajectory.csv` but `event`: name -> float64 array; and the event
    /// column as (codes: uint8 array, names: list of str), code 0 the empty name.
    #[allow(clippy::type_complexity)]
    fn trajectory<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(
        Bound<'py, PyDict>,
        Bound<'py, PyArray1<u8>>,
        Vec<&'static str>,
    )> {
        guard(|| {
            let samples = &self.sim.samples;
            let n = samples.len();
            let numeric: Vec<String> = tables::TRAJECTORY_COLUMNS
                .iter()
                .filter(|c| **c != "event")
                .map(|c| c.to_string())
                .collect();
            let mut cols: Vec<Vec<f64>> = vec![Vec::with_capacity(n); numeric.len()];
            let mut names: Vec<&'static str> = vec![""];
            let mut codes = Vec::with_capacity(n);
            for s in samples {
                let code = match s.event {
                    None => 0,
                    Some(e) => match names.iter().position(|x| *x == e.name()) {
                        Some(p) => p,
                        None => {
                            names.push(e.name());
                            names.len() - 1
                        }
                    },
                };
                codes.push(code as u8);
                // The columns of tables::TRAJECTORY_COLUMNS but `event`, in its order.
                let prefix = [s.t_s, f64::from(s.mode.number()), f64::from(s.cycle)];
                let row = prefix.into_iter().chain(tables::trajectory_numbers(s));
                for (c, v) in cols.iter_mut().zip(row) {
                    c.push(v);
                }
            }
            Ok((
                columns_dict(py, &numeric, cols)?,
                PyArray1::from_vec(py, codes),
                names,
            ))
        })
    }

    /// The columns of `legs.csv`: name -> float64 array.
    fn legs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        guard(|| {
            let legs = self.sim.model.robot.legs as usize;
            let names = tables::legs_columns(legs);
            let n = self.sim.samples.len();
            let mut cols: Vec<Vec<f64>> = vec![Vec::with_capacity(n); names.len()];
            for (i, s) in self.sim.samples.iter().enumerate() {
                cols[0].push(s.t_s);
                cols[1].push(f64::from(s.mode.number()));
                cols[2].push(f64::from(s.cycle));
                for (k, &p) in self.sim.legs_at(i).iter().enumerate() {
                    cols[3 + k].push(p);
                }
                for (k, &r) in self.sim.leg_rate_mps[i * legs..(i + 1) * legs]
                    .iter()
                    .enumerate()
                {
                    cols[3 + legs + k].push(r);
                }
            }
            columns_dict(py, &names, cols)
        })
    }

    /// The columns of `forces.csv`: name -> float64 array (NaN where the CSV cell is empty).
    fn forces<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        guard(|| {
            let empty = ForceSeries {
                legs: self.sim.model.robot.legs,
                ..ForceSeries::default()
            };
            let series = self.forces.as_ref().map_or(&empty, |f| &f.series);
            let names = series.columns();
            let n = series.samples.len();
            let mut cols: Vec<Vec<f64>> = vec![Vec::with_capacity(n); names.len()];
            let mut row = Vec::with_capacity(names.len());
            for i in 0..n {
                series.row(i, &mut row);
                for (c, v) in cols.iter_mut().zip(&row) {
                    c.push(v.unwrap_or(f64::NAN));
                }
            }
            columns_dict(py, &names, cols)
        })
    }

    /// Every output file of the run: (name, contents), in writing order.
    fn files<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let files = guard(|| self.outputs())?;
        let items: Vec<(String, Bound<'py, PyBytes>)> = files
            .iter()
            .map(|(n, b)| (n.clone(), PyBytes::new(py, b)))
            .collect();
        PyList::new(py, items)
    }

    /// Writes the run's files into `directory` (created if needed), as `diametral simulate
    /// --out DIRECTORY` does.
    fn save(&self, py: Python<'_>, directory: PathBuf) -> PyResult<Vec<String>> {
        let files = guard(|| self.outputs())?;
        py.detach(|| {
            guard(|| {
                commands::write_run_files(&directory, files)
                    .map_err(|e| PyOSError::new_err(format!("{e:#}")))?;
                Ok(files.iter().map(|(n, _)| n.clone()).collect())
            })
        })
    }

    /// `report.html`, the text.
    fn report_html(&self) -> PyResult<String> {
        guard(|| {
            let files = self.outputs()?;
            let (_, html) = files
                .iter()
                .find(|(n, _)| n == "report.html")
                .ok_or_else(|| InternalError::new_err("the run has no report.html"))?;
            String::from_utf8(html.clone()).map_err(|e| InternalError::new_err(e.to_string()))
        })
    }
}

/// Runs `config` (validated) with its forces, with the GIL released.
#[pyfunction]
fn simulate(py: Python<'_>, config: &NativeConfig) -> PyResult<NativeRun> {
    let loaded = config.loaded.clone();
    py.detach(move || {
        guard(|| {
            let valid = loaded.validate().map_err(config_error)?;
            let (sim, forces) = simulate_with_forces(&valid.model, &valid.params, &valid.forces)
                .map_err(|e| ConfigError::new_err(format!("{}: {e}", loaded.source)))?;
            Ok(NativeRun {
                loaded,
                sim,
                forces,
                files: OnceLock::new(),
            })
        })
    })
}

// ---------------------------------------------------------------------------------------
// Sweeps

/// The numeric keys a sweep may vary for a config whose profile is `kind`.
fn numeric_keys(kind: &str) -> String {
    schema::KEYS
        .iter()
        .filter(|k| !matches!(k.kind, ValueKind::Choice(_)))
        .filter(|k| k.applies_to_profile(kind))
        .map(|k| k.path)
        .collect::<Vec<_>>()
        .join(", ")
}

/// One varied key with its values, checked as `--vary` checks its values.
fn axis(key: &str, values: Vec<f64>, kind: &str) -> Result<Axis, String> {
    let bad = |why: String| format!("invalid vary key `{key}`: {why}");
    let spec = schema::key(key).ok_or_else(|| {
        bad(format!(
            "unknown key; numeric keys for profile kind \"{kind}\" are {}",
            numeric_keys(kind)
        ))
    })?;
    if matches!(spec.kind, ValueKind::Choice(_)) {
        return Err(bad(format!(
            "not numeric (it is one of {}); numeric keys are {}",
            spec.range(),
            numeric_keys(kind)
        )));
    }
    if !spec.applies_to_profile(kind) {
        return Err(bad(format!(
            "not a key of the config's profile kind \"{kind}\"; numeric keys are {}",
            numeric_keys(kind)
        )));
    }
    if values.is_empty() {
        return Err(bad("no values given".into()));
    }
    for &v in &values {
        if !v.is_finite() {
            return Err(bad(format!("value {v} must be finite")));
        }
        if spec.kind == ValueKind::Integer
            && (v.fract() != 0.0 || v < 0.0 || v > f64::from(u32::MAX))
        {
            return Err(bad(format!(
                "value {v} must be a whole number in 0..={} for an integer key ({})",
                u32::MAX,
                spec.range()
            )));
        }
    }
    Ok(Axis { spec, values })
}

/// Most worker threads a sweep may have: 4 per core.
fn max_threads() -> usize {
    4 * std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Evaluates the grid of `axes` (key, values; the first key varies slowest) around
/// `config` on `threads` workers, with the GIL released. Returns (numeric columns as
/// float64 arrays, feasible as a bool array, text columns as lists of str, elapsed seconds
/// of the evaluation, worker threads).
#[pyfunction]
#[pyo3(signature = (config, axes, threads=None))]
#[allow(clippy::type_complexity)]
fn sweep<'py>(
    py: Python<'py>,
    config: &NativeConfig,
    axes: Vec<(String, Vec<f64>)>,
    threads: Option<i64>,
) -> PyResult<(
    Bound<'py, PyDict>,
    Bound<'py, PyArray1<bool>>,
    Vec<(&'static str, Vec<String>)>,
    f64,
    usize,
)> {
    let plan = guard(|| {
        let loaded = config.loaded.clone();
        let kind = loaded.config.gait.profile_kind_name();
        if axes.is_empty() {
            return Err(ConfigError::new_err(
                "give at least one key to vary, e.g. vary={\"gait.theta0_deg\": [70, 72, 74]}",
            ));
        }
        if axes.len() > 32 {
            return Err(ConfigError::new_err(format!(
                "invalid vary: {} keys given, at most 32",
                axes.len()
            )));
        }
        let mut out = Vec::with_capacity(axes.len());
        for (key, values) in axes {
            out.push(axis(&key, values, kind).map_err(ConfigError::new_err)?);
        }
        let designs = out
            .iter()
            .try_fold(1u64, |acc, a| acc.checked_mul(a.values.len() as u64))
            .filter(|n| *n <= cli_sweep::MAX_DESIGNS)
            .ok_or_else(|| {
                ConfigError::new_err(format!(
                    "invalid vary: the grid has more than the limit of {} designs",
                    cli_sweep::MAX_DESIGNS
                ))
            })?;
        let grid = cli_sweep::SweepGrid::new(loaded.config.clone(), out.clone())
            .map_err(|e| ConfigError::new_err(format!("invalid vary: {e}")))?;
        Ok(Plan {
            loaded,
            grid,
            axes: out,
            designs,
        })
    })?;
    let threads = match threads {
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
        Some(n) if n >= 1 && (n as u64) <= max_threads() as u64 => n as usize,
        Some(n) => {
            return Err(ConfigError::new_err(format!(
                "invalid threads = {n}: must be an integer in 1..={} (4 per core)",
                max_threads()
            )));
        }
    };
    let (rows, elapsed) = py.detach(|| {
        guard(|| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .map_err(|e| PyRuntimeError::new_err(format!("cannot start the workers: {e}")))?;
            let started = std::time::Instant::now();
            let rows = pool.install(|| cli_sweep::run_plan(&plan, |_| {}));
            Ok((rows, started.elapsed().as_secs_f64()))
        })
    })?;
    guard(|| {
        let n = rows.len();
        let mut numeric: Vec<String> = plan.axes.iter().map(|a| a.spec.path.to_string()).collect();
        let mut cols: Vec<Vec<f64>> = vec![Vec::with_capacity(n); plan.axes.len()];
        for i in 0..n as u64 {
            for (c, v) in cols.iter_mut().zip(plan.grid.values(i)) {
                c.push(v);
            }
        }
        let mut feasible = Vec::with_capacity(n);
        let mut status = Vec::with_capacity(n);
        let mut first = Vec::with_capacity(n);
        let mut reason = Vec::with_capacity(n);
        for r in &rows {
            feasible.push(r.feasible());
            match r {
                Row::Done(s) => {
                    status.push(s.status.name().to_string());
                    first.push(s.first_failed_check.unwrap_or("").to_string());
                    reason.push(String::new());
                }
                Row::Invalid(why) => {
                    status.push("invalid".to_string());
                    first.push(String::new());
                    reason.push(why.clone());
                }
            }
        }
        for m in cli_sweep::METRICS {
            numeric.push(m.to_string());
            cols.push(
                rows.iter()
                    .map(|r| r.metric(m).unwrap_or(f64::NAN))
                    .collect(),
            );
        }
        Ok((
            columns_dict(py, &numeric, cols)?,
            PyArray1::from_vec(py, feasible),
            vec![
                ("status", status),
                ("first_failed_check", first),
                ("reason", reason),
            ],
            elapsed,
            threads,
        ))
    })
}

// ---------------------------------------------------------------------------------------
// Design tools

fn json<T: serde::Serialize>(v: &T) -> PyResult<String> {
    serde_json::to_string(v).map_err(|e| InternalError::new_err(e.to_string()))
}

/// The record of Scheme `scheme` (1 or 2) for `legs` legs, as the CLI's JSON.
#[pyfunction]
fn scheme(py: Python<'_>, scheme: u8, legs: &Bound<'_, PyAny>) -> PyResult<String> {
    let text = legs.str()?.to_string();
    let legs = design::parse_legs(&text)
        .map_err(|e| ConfigError::new_err(e.message().replace("--legs", "legs")))?;
    py.detach(|| {
        guard(|| {
            let rec = design::scheme_record(scheme, legs)
                .map_err(|e| ConfigError::new_err(e.message().replace("--legs", "legs")))?;
            json(&rec)
        })
    })
}

/// The feasible range of the Phase I actuation of `config`, as the CLI's JSON.
#[pyfunction]
#[pyo3(signature = (config, scan=None))]
fn limits(py: Python<'_>, config: &NativeConfig, scan: Option<(f64, f64)>) -> PyResult<String> {
    if let Some((lo, hi)) = scan {
        if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && hi > lo) {
            return Err(ConfigError::new_err(format!(
                "invalid scan: ({lo}, {hi}): must be (LO, HI) with 0 < LO < HI, both finite"
            )));
        }
    }
    let loaded = config.loaded.clone();
    py.detach(move || {
        guard(|| json(&design::limits_record(&loaded, scan, |_| ()).map_err(config_error)?))
    })
}

/// The periodic gait of `config` with apex margin `apex_margin`, as the CLI's JSON.
#[pyfunction]
fn periodic(py: Python<'_>, config: &NativeConfig, apex_margin: f64) -> PyResult<String> {
    let margin = design::parse_apex_margin(&format!("{apex_margin}"))
        .map_err(|e| ConfigError::new_err(e.message().replace("--apex-margin", "apex_margin")))?;
    let loaded = config.loaded.clone();
    py.detach(move || {
        guard(|| json(&design::periodic_record(&loaded, margin).map_err(config_error)?))
    })
}

/// The settings of one `optimize` or `pareto` call, as the CLI flags they stand for.
struct OptimizeSettings {
    objective: String,
    knots: i64,
    free: Vec<(String, f64, f64)>,
    margins: Vec<(String, f64)>,
    apex_margin: Option<f64>,
    periodic: bool,
    rate_bounds: (f64, f64),
    starts: i64,
    max_evaluations: i64,
    seed: i64,
    threads: Option<i64>,
    pareto: Option<(String, String, i64)>,
}

/// The CLI's flag names in a message, as the Python function's argument names.
fn python_names(message: &str) -> String {
    const NAMES: &[(&str, &str)] = &[
        ("`sweep --vary`", "`diametral.sweep`"),
        ("--pareto-points", "points"),
        ("--pareto", "objectives"),
        ("--objective", "objective"),
        ("--knots", "knots"),
        ("--free", "free"),
        ("--margin", "margins"),
        ("--apex-margin", "apex_margin"),
        ("--rate-bounds", "rate_bounds"),
        ("--starts", "starts"),
        ("--max-evals", "max_evaluations"),
        ("--seed", "seed"),
        ("--threads", "threads"),
        ("--periodic", "periodic"),
    ];
    let mut m = message.to_string();
    for (flag, name) in NAMES {
        m = m.replace(flag, name);
    }
    m
}

/// A CLI error as a Python exception: bad input is `ConfigError`, the rest `InternalError`.
fn cli_error(e: anyhow::Error) -> PyErr {
    match e.downcast_ref::<InputError>() {
        Some(i) => ConfigError::new_err(python_names(i.message())),
        None => InternalError::new_err(format!("{e:#}")),
    }
}

/// The `design optimize` plan of `settings` around `config`, validated as the CLI
/// validates its flags (the same parsers: numbers go through their shortest text).
fn optimize_plan(
    config: &NativeConfig,
    s: OptimizeSettings,
) -> PyResult<diametral_cli::optimize::Plan> {
    let num = |v: f64| format!("{v:?}");
    let args = diametral_cli::optimize::OptimizeArgs {
        source: diametral_cli::cli::ConfigSource {
            config: None,
            preset: None,
        },
        objective: s.objective,
        knots: s.knots.to_string(),
        free: s
            .free
            .iter()
            .map(|(k, lo, hi)| format!("{k}={}:{}", num(*lo), num(*hi)))
            .collect(),
        margin: s
            .margins
            .iter()
            .map(|(k, v)| format!("{k}={}", num(*v)))
            .collect(),
        apex_margin: s.apex_margin.map(num),
        periodic: s.periodic,
        rate_bounds: format!("{}:{}", num(s.rate_bounds.0), num(s.rate_bounds.1)),
        starts: s.starts.to_string(),
        max_evals: s.max_evaluations.to_string(),
        seed: s.seed.to_string(),
        threads: s.threads.map(|t| t.to_string()),
        out: None,
        pareto: s.pareto.as_ref().map(|(a, b, _)| format!("{a},{b}")),
        pareto_points: s.pareto.as_ref().map_or("7".into(), |p| p.2.to_string()),
        pareto_out: PathBuf::from("pareto.csv"),
        json: true,
    };
    diametral_cli::optimize::plan_for(config.loaded.clone(), &args)
        .map_err(|e| ConfigError::new_err(python_names(e.message())))
}

/// `design optimize` of `config`, with the GIL released; with `pareto` = (FIRST, SECOND,
/// POINTS) `design optimize --pareto FIRST,SECOND --pareto-points POINTS`. Returns the
/// `--json` record as JSON, then for an optimisation the optimum as the config file `--out`
/// writes and the CLI's message when no feasible design was found, for a front its CSV and
/// its SVG.
#[pyfunction]
#[pyo3(signature = (config, objective, knots, free, margins, apex_margin, periodic, rate_bounds, starts, max_evaluations, seed, threads, pareto=None))]
#[allow(clippy::too_many_arguments)]
fn optimize(
    py: Python<'_>,
    config: &NativeConfig,
    objective: String,
    knots: i64,
    free: Vec<(String, f64, f64)>,
    margins: Vec<(String, f64)>,
    apex_margin: Option<f64>,
    periodic: bool,
    rate_bounds: (f64, f64),
    starts: i64,
    max_evaluations: i64,
    seed: i64,
    threads: Option<i64>,
    pareto: Option<(String, String, i64)>,
) -> PyResult<(String, String, Option<String>)> {
    let front = pareto.is_some();
    let settings = OptimizeSettings {
        objective,
        knots,
        free,
        margins,
        apex_margin,
        periodic,
        rate_bounds,
        starts,
        max_evaluations,
        seed,
        threads,
        pareto,
    };
    let plan = guard(|| optimize_plan(config, settings))?;
    py.detach(move || {
        guard(|| {
            if front {
                let o = diametral_cli::optimize::pareto_plan(&plan, false).map_err(cli_error)?;
                Ok((json(&o.record)?, o.csv, Some(o.svg)))
            } else {
                let o = diametral_cli::optimize::optimize_plan(&plan, false).map_err(cli_error)?;
                Ok((json(&o.record)?, o.config_text, o.no_feasible))
            }
        })
    })
}

/// Panics on purpose, to test that no panic crosses into Python.
#[pyfunction]
fn _panic_for_test(py: Python<'_>, in_worker: bool) -> PyResult<()> {
    py.detach(|| {
        guard(|| {
            if in_worker {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(2)
                    .build()
                    .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
                pool.install(|| {
                    use rayon::prelude::*;
                    (0..4).into_par_iter().for_each(|i| {
                        if i == 3 {
                            panic!("test panic in a worker thread");
                        }
                    })
                });
            }
            panic!("test panic");
        })
    })
}

/// The native module `diametral._native`.
#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("ConfigError", py.get_type::<ConfigError>())?;
    m.add("InternalError", py.get_type::<InternalError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("DEFAULT_PRESET", diametral_cli::presets::DEFAULT_PRESET)?;
    m.add("TRAJECTORY_COLUMNS", tables::TRAJECTORY_COLUMNS.to_vec())?;
    m.add("SWEEP_RESULT_COLUMNS", cli_sweep::RESULT_COLUMNS.to_vec())?;
    m.add_class::<NativeConfig>()?;
    m.add_class::<NativeRun>()?;
    m.add_function(wrap_pyfunction!(presets, m)?)?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(sweep, m)?)?;
    m.add_function(wrap_pyfunction!(scheme, m)?)?;
    m.add_function(wrap_pyfunction!(limits, m)?)?;
    m.add_function(wrap_pyfunction!(periodic, m)?)?;
    m.add_function(wrap_pyfunction!(optimize, m)?)?;
    m.add_function(wrap_pyfunction!(_panic_for_test, m)?)?;
    Ok(())
}
