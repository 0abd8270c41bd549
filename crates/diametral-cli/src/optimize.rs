//! `diametral design optimize`: the best Phase I actuation (a `spline` profile) and optionally
//! other numeric keys of a config, under every check of the verdict
//! ([`diametral::design::optimize`]); with `--pareto`, the trade-off front of two objectives.
//!
//! Outputs: a text summary (or `--json`: one object, layout in docs/output.md), the optimum
//! as a ready config (`--out FILE.toml`, commented like `show-config`), and for `--pareto` a
//! CSV and an SVG of the front. Files are written atomically after the optimisation; nothing
//! is written when no feasible design is found (exit code 2, one line naming the least
//! infeasible design and its failing checks).

use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, Result, anyhow};
use clap::Args;
use diametral::analysis::check_kind::CheckKind;
use diametral::design::optimize::{
    self as opt, Candidate, Design, FreeKey, Margins, Objective, Optimum, ParetoFront,
};
use plotters::prelude::*;
use serde::Serialize;

use crate::config::{self, Config, ConfigSource, LoadedConfig, Source};
use crate::console::num;
use crate::error::InputError;
use crate::output::OutputSet;
use crate::progress::Progress;
use crate::schema::{self, ValueKind};
use crate::summary::{SourceRecord, Tool};

/// Arguments of `design optimize`.
#[derive(Debug, Args)]
pub struct OptimizeArgs {
    /// The base config (robot, gait, run parameters, force model and limits).
    #[command(flatten)]
    pub source: ConfigSource,
    /// What to optimise: average_speed (max), cost_of_transport (min), peak_actuator_force
    /// (min) or robustness (max: the smallest normalised check margin).
    #[arg(long, value_name = "NAME", default_value = "average_speed")]
    pub objective: String,
    /// Knots K of the spline profile (1..=12; 1 is a constant rate).
    #[arg(
        long,
        value_name = "K",
        default_value = "4",
        allow_hyphen_values = true
    )]
    pub knots: String,
    /// A numeric config key left free within bounds, KEY=LO:HI (repeatable), e.g.
    /// gait.theta0_deg=70:80.
    #[arg(long = "free", value_name = "KEY=LO:HI", allow_hyphen_values = true)]
    pub free: Vec<String>,
    /// An extra margin a check must keep, NAME=VALUE in the check's unit (repeatable), e.g.
    /// normal_force=2 (N) or friction=0.05.
    #[arg(
        long = "margin",
        value_name = "CHECK=VALUE",
        allow_hyphen_values = true
    )]
    pub margin: Vec<String>,
    /// Phase II apex margin X >= 0: the kinetic energy after braking at least (1 + X) times
    /// the barrier of the upright.
    #[arg(long, value_name = "X", allow_hyphen_values = true)]
    pub apex_margin: Option<String>,
    /// The first knot is the rate the touchdown leaves (no speed jump at touchdown).
    #[arg(long)]
    pub periodic: bool,
    /// Bounds of every knot rate, LO:HI in m/s (0 < LO < HI).
    #[arg(
        long,
        value_name = "LO:HI",
        default_value = "0.01:3",
        allow_hyphen_values = true
    )]
    pub rate_bounds: String,
    /// COBYLA runs of the spline from different starts (start 0: the best constant rate).
    #[arg(
        long,
        value_name = "N",
        default_value = "8",
        allow_hyphen_values = true
    )]
    pub starts: String,
    /// Most design evaluations of one COBYLA run.
    #[arg(
        long,
        value_name = "N",
        default_value = "400",
        allow_hyphen_values = true
    )]
    pub max_evals: String,
    /// Seed of the start perturbations.
    #[arg(
        long,
        value_name = "S",
        default_value = "1",
        allow_hyphen_values = true
    )]
    pub seed: String,
    /// Worker threads (default: one per core).
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub threads: Option<String>,
    /// Write the optimum as a config file (TOML, commented).
    #[arg(long, value_name = "FILE.toml")]
    pub out: Option<PathBuf>,
    /// The trade-off front of two objectives instead of one optimum: --pareto (average
    /// speed vs cost of transport) or --pareto=FIRST,SECOND.
    #[arg(long, value_name = "FIRST,SECOND", num_args = 0..=1,
          default_missing_value = "average_speed,cost_of_transport")]
    pub pareto: Option<String>,
    /// Points of the front (2..=100).
    #[arg(
        long,
        value_name = "P",
        default_value = "7",
        allow_hyphen_values = true
    )]
    pub pareto_points: String,
    /// Where to write the front's CSV (the SVG goes next to it, extension .svg).
    #[arg(long, value_name = "FILE.csv", default_value = "pareto.csv")]
    pub pareto_out: PathBuf,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

fn bad(flag: &str, text: &str, why: impl std::fmt::Display) -> InputError {
    InputError::new(format!("invalid {flag} `{text}`: {why}"))
}

fn parse_int(flag: &str, text: &str, lo: u64, hi: u64) -> Result<u64, InputError> {
    text.trim()
        .parse::<u64>()
        .ok()
        .filter(|n| (lo..=hi).contains(n))
        .ok_or_else(|| bad(flag, text, format!("must be an integer in {lo}..={hi}")))
}

fn parse_num(flag: &str, text: &str) -> Result<f64, InputError> {
    text.trim()
        .parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| bad(flag, text, "must be a finite number"))
}

fn parse_range(flag: &str, text: &str, range: &str) -> Result<(f64, f64), InputError> {
    let (a, b) = range
        .split_once(':')
        .ok_or_else(|| bad(flag, text, "the bounds must be LO:HI"))?;
    let (lo, hi) = (parse_num(flag, a)?, parse_num(flag, b)?);
    if lo >= hi {
        return Err(bad(
            flag,
            text,
            format!("empty bounds: LO = {lo} must be < HI = {hi}"),
        ));
    }
    Ok((lo, hi))
}

/// The keys `--free` accepts: the float keys outside `[gait.profile]` and `[simulation]`.
pub fn free_keys() -> Vec<&'static str> {
    schema::KEYS
        .iter()
        .filter(|k| k.kind == ValueKind::Float)
        .filter(|k| !k.path.starts_with("gait.profile") && !k.path.starts_with("simulation."))
        .map(|k| k.path)
        .collect()
}

/// Parses one `--free KEY=LO:HI`.
pub fn parse_free(text: &str, base: &Config) -> Result<FreeKey, InputError> {
    let (key, range) = text
        .split_once('=')
        .ok_or_else(|| bad("--free", text, "must be KEY=LO:HI"))?;
    let key = key.trim();
    let allowed = free_keys();
    if !allowed.contains(&key) {
        let why = match schema::key(key) {
            None => format!("unknown key `{key}`"),
            Some(k) if k.kind == ValueKind::Integer => {
                format!("`{key}` is an integer key (use `sweep --vary` for it)")
            }
            Some(_) if key.starts_with("gait.profile") => {
                format!("`{key}` is the profile, which the knots replace")
            }
            Some(_) => format!("`{key}` cannot be a decision variable"),
        };
        return Err(bad(
            "--free",
            text,
            format!("{why}; free keys are {}", allowed.join(", ")),
        ));
    }
    let (lower, upper) = parse_range("--free", text, range)?;
    Ok(FreeKey {
        key: key.to_string(),
        lower,
        upper,
        start: current_value(base, key),
    })
}

fn current_value(c: &Config, key: &str) -> Option<f64> {
    let table = toml::Table::try_from(c).ok()?;
    let mut parts = key.split('.');
    let mut v = table.get(parts.next()?)?;
    for p in parts {
        v = v.as_table()?.get(p)?;
    }
    v.as_float().or_else(|| v.as_integer().map(|i| i as f64))
}

/// Parses one `--margin CHECK=VALUE`.
pub fn parse_margin(text: &str) -> Result<(CheckKind, f64), InputError> {
    let (name, value) = text
        .split_once('=')
        .ok_or_else(|| bad("--margin", text, "must be CHECK=VALUE"))?;
    let name = name.trim();
    let kind = name.parse::<CheckKind>().map_err(|_| {
        bad(
            "--margin",
            text,
            format!(
                "unknown check `{name}`; checks are {}",
                CheckKind::ALL.map(CheckKind::name).join(", ")
            ),
        )
    })?;
    let v = parse_num("--margin", value)?;
    if v < 0.0 {
        return Err(bad("--margin", text, "must be >= 0 (in the check's unit)"));
    }
    Ok((kind, v))
}

/// The config of a design.
fn config_of(d: &Design) -> Config {
    Config::from(d.clone())
}

fn design_of(c: &Config) -> Design {
    Design::from(c.clone())
}

/// The free keys are set through the library's key table.
use diametral::design::optimize::set_key;

/// A validated `design optimize` run.
#[derive(Debug, Clone)]
pub struct Plan {
    /// The base config.
    pub loaded: LoadedConfig,
    /// Optimiser settings.
    pub options: opt::Options,
    /// `Some((first, second, points))` for `--pareto`.
    pub pareto: Option<(Objective, Objective, usize)>,
    /// Worker threads.
    pub threads: usize,
}

fn objective(flag: &str, text: &str) -> Result<Objective, InputError> {
    text.parse::<Objective>().map_err(|_| {
        bad(
            flag,
            text,
            format!(
                "unknown objective; objectives are {}",
                Objective::ALL.map(Objective::name).join(", ")
            ),
        )
    })
}

/// Parses and validates every flag (nothing runs yet).
pub fn plan(args: &OptimizeArgs) -> Result<Plan, InputError> {
    let loaded = config::load(
        args.source.config.as_deref(),
        args.source.preset.as_deref(),
        None,
    )?;
    plan_for(loaded, args)
}

/// Validates `loaded` as the base config and parses every other flag of `args` (its
/// config source is not read): what [`plan`] does after loading the config.
pub fn plan_for(loaded: LoadedConfig, args: &OptimizeArgs) -> Result<Plan, InputError> {
    loaded.validate()?;
    let base = &loaded.config;
    let knots = parse_int(
        "--knots",
        &args.knots,
        1,
        diametral::model::spline::MAX_KNOTS as u64,
    )? as usize;
    let free = args
        .free
        .iter()
        .map(|f| parse_free(f, base))
        .collect::<Result<Vec<_>, _>>()?;
    let mut margins = Margins {
        checks: args
            .margin
            .iter()
            .map(|m| parse_margin(m))
            .collect::<Result<Vec<_>, _>>()?,
        apex_margin: None,
    };
    if let Some(x) = &args.apex_margin {
        let v = parse_num("--apex-margin", x)?;
        if !(0.0..=1e6).contains(&v) {
            return Err(bad("--apex-margin", x, "must be a number in [0, 1e6]"));
        }
        margins.apex_margin = Some(v);
    }
    let rate_bounds = parse_range("--rate-bounds", &args.rate_bounds, &args.rate_bounds)?;
    if rate_bounds.0 <= 0.0 {
        return Err(bad(
            "--rate-bounds",
            &args.rate_bounds,
            "LO must be > 0 (m/s)",
        ));
    }
    let options = opt::Options {
        objective: objective("--objective", &args.objective)?,
        knots,
        rate_bounds,
        free,
        margins,
        periodic: args.periodic,
        starts: parse_int("--starts", &args.starts, 1, 1000)? as usize,
        max_evaluations: parse_int("--max-evals", &args.max_evals, 10, 1_000_000)? as usize,
        seed: args
            .seed
            .trim()
            .parse::<u64>()
            .map_err(|_| bad("--seed", &args.seed, "must be an integer >= 0"))?,
        bound: None,
    };
    let pareto = match &args.pareto {
        None => None,
        Some(text) => {
            let (a, b) = text
                .split_once(',')
                .ok_or_else(|| bad("--pareto", text, "must be FIRST,SECOND (two objectives)"))?;
            let (a, b) = (objective("--pareto", a)?, objective("--pareto", b)?);
            if a == b {
                return Err(bad("--pareto", text, "the two objectives must differ"));
            }
            let points = parse_int("--pareto-points", &args.pareto_points, 2, 100)? as usize;
            Some((a, b, points))
        }
    };
    let threads = match &args.threads {
        None => crate::workers::threads(None)?,
        Some(t) => {
            let n = t.trim().parse::<usize>().map_err(|_| {
                bad(
                    "--threads",
                    t,
                    "must be a positive integer (at most 4 per core)",
                )
            })?;
            crate::workers::threads(Some(n))?
        }
    };
    opt::validate(&design_of(base), &options, &set_key)
        .map_err(|e| InputError::new(format!("{}: {e}", loaded.source)))?;
    Ok(Plan {
        loaded,
        options,
        pareto,
        threads,
    })
}

/// The `--json` record of one optimisation.
#[derive(Debug, Clone, Serialize)]
pub struct OptimizeRecord {
    /// The tool.
    pub tool: Tool,
    /// The base config's source.
    pub source: SourceRecord,
    /// The objective: name, unit, sense, value at the optimum.
    pub objective: ObjectiveRecord,
    /// Whether the optimum is feasible (always true in a printed record: no feasible design
    /// is an error).
    pub feasible: bool,
    /// Knots of the spline.
    pub knots: usize,
    /// Whether the first knot is set by the touchdown.
    pub periodic: bool,
    /// Decision variables at the optimum.
    pub variables: Vec<opt::Variable>,
    /// Every check of the verdict at the optimum, with its margin and normalised margin.
    pub checks: Vec<opt::CheckMargin>,
    /// The optimum's design summary (speed, period, forces, cost of transport).
    pub summary: diametral::DesignSummary,
    /// The best constant-rate design.
    pub constant_rate: Option<ConstantRecord>,
    /// Optimum minus constant-rate value, in the objective's better direction.
    pub improvement: Option<f64>,
    /// Improvement / |constant-rate value|.
    pub relative_improvement: Option<f64>,
    /// Design evaluations in all.
    pub evaluations: u64,
    /// Per COBYLA run: stage, start, evaluations (= iterations: one per iteration), stop
    /// status, best value.
    pub runs: Vec<opt::StartRecord>,
    /// The full re-run of the optimum (every check, with samples) agrees: feasible.
    pub confirmed_by_simulate: bool,
    /// Wall time [s] (the only field that changes between identical runs).
    pub elapsed_s: f64,
    /// Worker threads.
    pub threads: usize,
    /// Files written.
    pub files: Vec<String>,
}

/// An objective and its value.
#[derive(Debug, Clone, Serialize)]
pub struct ObjectiveRecord {
    /// Name.
    pub name: &'static str,
    /// Unit.
    pub unit: &'static str,
    /// `maximise` or `minimise`.
    pub sense: &'static str,
    /// Value at the optimum.
    pub value: Option<f64>,
}

/// The best constant-rate design in a record.
#[derive(Debug, Clone, Serialize)]
pub struct ConstantRecord {
    /// Its objective value.
    pub value: Option<f64>,
    /// Its variables (the rate, then the free keys).
    pub variables: Vec<opt::Variable>,
    /// Its checks.
    pub checks: Vec<opt::CheckMargin>,
}

fn objective_record(o: Objective, value: Option<f64>) -> ObjectiveRecord {
    ObjectiveRecord {
        name: o.name(),
        unit: o.unit(),
        sense: if o.maximise() { "maximise" } else { "minimise" },
        value,
    }
}

/// A full `simulate`-grade run of a design (every check, output samples, forces).
fn confirm(d: &Design, margins: &Margins) -> Result<bool, InputError> {
    let model = diametral::Model::new(&d.robot, &d.gait)
        .map_err(|e| InputError::new(format!("the optimum is not a valid design: {e}")))?;
    let (sim, _) = diametral::forces::simulate_with_forces(&model, &d.simulation, &d.forces)
        .map_err(|e| InputError::new(format!("the optimum does not run: {e}")))?;
    let e = opt::evaluate(d, margins).map_err(|e| InputError::new(e.to_string()))?;
    Ok(sim.feasible() && e.feasible)
}

fn failing_text(c: &Candidate) -> String {
    c.evaluation
        .failing()
        .map(|m| {
            format!(
                "{} (margin {} {}, needs >= {})",
                m.kind.name(),
                num(m.margin),
                m.unit,
                num(m.required)
            )
        })
        .collect::<Vec<_>>()
        .join(", ")
}

fn variables_text(vars: &[opt::Variable]) -> String {
    vars.iter()
        .map(|v| format!("{} = {}", v.name, num(v.value)))
        .collect::<Vec<_>>()
        .join(", ")
}

fn no_feasible(source: &Source, r: &Optimum) -> InputError {
    InputError::new(format!(
        "{source}: no feasible design found in {} evaluations; the least infeasible design ({}) fails {}",
        r.evaluations,
        variables_text(&r.best.variables),
        failing_text(&r.best)
    ))
}

/// The optimum as a commented config file that `simulate` runs.
pub fn best_config_text(best: &Design, plan: &Plan, value: Option<f64>) -> String {
    let o = plan.options.objective;
    let mut text = format!(
        "# Optimum of `diametral design optimize` ({} {} = {} {}, {} knots{}) from {}.\n",
        if o.maximise() {
            "maximised"
        } else {
            "minimised"
        },
        o.name(),
        value.map_or("-".to_string(), |v| format!("{v:?}")),
        o.unit(),
        plan.options.knots,
        if plan.options.periodic {
            ", periodic"
        } else {
            ""
        },
        plan.loaded.source
    );
    text.push_str(&crate::show::render(&config_of(best), &plan.loaded.source));
    text
}

/// Runs the optimisation of a plan on its thread pool, with a progress bar when `bar` and
/// stderr is a terminal.
fn run_with_progress<T: Send>(
    plan: &Plan,
    budget: u64,
    bar: bool,
    work: impl FnOnce(&(dyn Fn(u64) + Sync)) -> T + Send,
) -> Result<(T, f64)> {
    let pool = crate::workers::pool(plan.threads)?;
    let bar = Progress::with_template(
        bar,
        Some(budget),
        "{spinner} [{elapsed_precise}] {bar:40} {pos} evaluations (at most {len}, {per_sec})",
    );
    let started = Instant::now();
    let out = pool.install(|| work(&|n| bar.set_position(n)));
    Ok((out, started.elapsed().as_secs_f64()))
}

fn budget(o: &opt::Options) -> u64 {
    let stage2 = if o.knots >= 2 { o.starts } else { 0 };
    (opt::CONSTANT_SCAN_POINTS + o.max_evaluations * (1 + stage2)) as u64
}

/// One optimisation of a plan, nothing written.
#[derive(Debug, Clone)]
pub struct Optimized {
    /// The result.
    pub result: Optimum,
    /// The `--json` record (no files; when no feasible design was found, the record of the
    /// least infeasible one, not confirmed).
    pub record: OptimizeRecord,
    /// The optimum as the config file `--out` writes ([`best_config_text`]).
    pub config_text: String,
    /// When no feasible design was found: the one-line message `design optimize` exits
    /// with (the least infeasible design and its failing checks).
    pub no_feasible: Option<String>,
}

/// Runs the optimisation of `plan` (on `plan.threads` workers; a progress bar on a
/// terminal when `bar`) and confirms a feasible optimum by a full `simulate`-grade run.
pub fn optimize_plan(plan: &Plan, bar: bool) -> Result<Optimized> {
    let base = design_of(&plan.loaded.config);
    let (result, elapsed) = run_with_progress(plan, budget(&plan.options), bar, |progress| {
        opt::optimize(&base, &plan.options, &set_key, progress)
    })?;
    let r = result.map_err(|e| InputError::new(format!("{}: {e}", plan.loaded.source)))?;
    let no_feasible =
        (!r.feasible).then(|| no_feasible(&plan.loaded.source, &r).message().to_string());
    let confirmed = r.feasible && confirm(&r.best.design, &plan.options.margins)?;
    if r.feasible && !confirmed {
        return Err(anyhow!(
            "internal error: the optimum ({}) fails the full re-run: {}",
            variables_text(&r.best.variables),
            failing_text(&r.best)
        ));
    }
    let record = OptimizeRecord {
        tool: Tool::current(),
        source: (&plan.loaded.source).into(),
        objective: objective_record(plan.options.objective, r.best.value),
        feasible: r.feasible,
        knots: plan.options.knots,
        periodic: plan.options.periodic,
        variables: r.best.variables.clone(),
        checks: r.best.evaluation.checks.clone(),
        summary: r.best.evaluation.summary,
        constant_rate: r.constant_rate.as_ref().map(|c| ConstantRecord {
            value: c.value,
            variables: c.variables.clone(),
            checks: c.evaluation.checks.clone(),
        }),
        improvement: r.improvement,
        relative_improvement: r.relative_improvement,
        evaluations: r.evaluations,
        runs: r.runs.clone(),
        confirmed_by_simulate: confirmed,
        elapsed_s: elapsed,
        threads: plan.threads,
        files: Vec::new(),
    };
    Ok(Optimized {
        config_text: best_config_text(&r.best.design, plan, r.best.value),
        result: r,
        record,
        no_feasible,
    })
}

/// `design optimize`.
pub fn run(args: &OptimizeArgs) -> Result<String> {
    let plan = plan(args)?;
    if plan.pareto.is_some() {
        return run_pareto(args, &plan);
    }
    let (csv_dir, out_name) = match &args.out {
        Some(p) => {
            let (d, n) = crate::output::split_file_path(p)?;
            (Some(d), Some(n))
        }
        None => (None, None),
    };
    let Optimized {
        result: r,
        record: mut rec,
        config_text,
        no_feasible,
    } = optimize_plan(&plan, true)?;
    if let Some(message) = no_feasible {
        return Err(InputError::new(message).into());
    }
    if let (Some(dir), Some(name), Some(path)) = (&csv_dir, &out_name, &args.out) {
        let mut set = OutputSet::create(dir)?;
        set.stage(name, |w| Ok(w.write_all(config_text.as_bytes())?))?;
        set.commit()
            .with_context(|| format!("cannot write `{}`", path.display()))?;
        rec.files.push(path.display().to_string());
    }
    if args.json {
        let mut s = serde_json::to_string_pretty(&rec)?;
        s.push('\n');
        return Ok(s);
    }
    Ok(summary_text(&plan, &r, &rec))
}

fn summary_text(plan: &Plan, r: &Optimum, rec: &OptimizeRecord) -> String {
    let o = plan.options.objective;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "diametral {}: design optimize of {}",
        env!("CARGO_PKG_VERSION"),
        plan.loaded.source
    );
    let _ = writeln!(
        out,
        "  {} {} over a {}-knot spline{}{}: {} {}",
        if o.maximise() {
            "maximised"
        } else {
            "minimised"
        },
        o.name(),
        plan.options.knots,
        if plan.options.periodic {
            " (periodic)"
        } else {
            ""
        },
        if plan.options.free.is_empty() {
            String::new()
        } else {
            format!(
                " and {}",
                plan.options
                    .free
                    .iter()
                    .map(|f| f.key.as_str())
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        },
        r.best.value.map_or("-".into(), num),
        o.unit()
    );
    for v in &r.best.variables {
        let _ = writeln!(out, "    {} = {}", v.name, num(v.value));
    }
    match (&r.constant_rate, r.improvement) {
        (Some(c), Some(d)) => {
            let _ = writeln!(
                out,
                "  best constant rate: {} m/s gives {} {}; improvement {} {}{}",
                num(c.variables[0].value),
                c.value.map_or("-".into(), num),
                o.unit(),
                num(d),
                o.unit(),
                r.relative_improvement
                    .map_or(String::new(), |x| format!(" ({:.2} %)", 100.0 * x))
            );
        }
        _ => {
            let _ = writeln!(out, "  no constant-rate design is feasible");
        }
    }
    let s = &r.best.evaluation.summary;
    let _ = writeln!(
        out,
        "  at the optimum: speed {} m/s, period {} s, cost of transport {}, peak actuator force {} N",
        s.average_speed_mps.map_or("-".into(), num),
        s.period_s.map_or("-".into(), num),
        s.cost_of_transport.map_or("-".into(), num),
        s.peak_actuator_force_n.map_or("-".into(), num)
    );
    let _ = writeln!(out, "  checks (margin, normalised):");
    for c in &r.best.evaluation.checks {
        let _ = writeln!(
            out,
            "    {:<22} {} {} ({}{})",
            c.kind.name(),
            num(c.margin),
            c.unit,
            num(c.normalised),
            if c.required > 0.0 {
                format!(", required {} {}", num(c.required), c.unit)
            } else {
                String::new()
            }
        );
    }
    let _ = writeln!(
        out,
        "  {} evaluations in {:.2} s on {} threads; confirmed feasible by a full simulate",
        r.evaluations, rec.elapsed_s, rec.threads
    );
    if !rec.files.is_empty() {
        let _ = writeln!(out, "wrote {}", rec.files.join(", "));
    }
    out
}

// ---------------------------------------------------------------------------------------
// Pareto front

/// Columns of the front's CSV, before one column per decision variable.
pub const PARETO_COLUMNS: &[&str] = &["point", "first", "second"];

/// The front as CSV: point index, the two objective values (named in the header), then the
/// decision variables.
pub fn pareto_csv(front: &ParetoFront) -> String {
    let mut s = String::new();
    let names: Vec<String> = front
        .points
        .first()
        .map(|p| {
            p.candidate
                .variables
                .iter()
                .map(|v| v.name.clone())
                .collect()
        })
        .unwrap_or_default();
    let _ = write!(
        s,
        "point,{}_{},{}_{}",
        front.first.name(),
        unit_tag(front.first),
        front.second.name(),
        unit_tag(front.second)
    );
    for n in &names {
        let _ = write!(s, ",{n}");
    }
    s.push_str(",feasible\n");
    for (i, p) in front.points.iter().enumerate() {
        let _ = write!(s, "{i},{:?},{:?}", p.first, p.second);
        for v in &p.candidate.variables {
            let _ = write!(s, ",{:?}", v.value);
        }
        let _ = writeln!(s, ",{}", p.candidate.evaluation.feasible);
    }
    s
}

fn unit_tag(o: Objective) -> &'static str {
    match o.unit() {
        "m/s" => "mps",
        "N" => "n",
        _ => "1",
    }
}

/// The front as an SVG scatter (first objective on x, second on y), points joined in order.
pub fn pareto_svg(front: &ParetoFront, title: &str) -> Result<String> {
    let err = |e: &dyn std::fmt::Display| anyhow!("cannot draw the Pareto front: {e}");
    let xs: Vec<f64> = front.points.iter().map(|p| p.first).collect();
    let ys: Vec<f64> = front.points.iter().map(|p| p.second).collect();
    let range = |v: &[f64]| {
        let (a, b) = v
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(*x), b.max(*x))
            });
        let pad = if b > a {
            0.08 * (b - a)
        } else {
            0.05 * a.abs().max(1e-3)
        };
        (a - pad, b + pad)
    };
    let (x0, x1) = range(&xs);
    let (y0, y1) = range(&ys);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (800, 560)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| err(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 16))
            .margin(14)
            .x_label_area_size(50)
            .y_label_area_size(80)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| err(&e))?;
        chart
            .configure_mesh()
            .label_style(("sans-serif", 13))
            .axis_desc_style(("sans-serif", 14))
            .x_desc(format!("{} [{}]", front.first.name(), front.first.unit()))
            .y_desc(format!("{} [{}]", front.second.name(), front.second.unit()))
            .draw()
            .map_err(|e| err(&e))?;
        let line = RGBColor(0x1F, 0x77, 0xB4);
        chart
            .draw_series(LineSeries::new(
                xs.iter().copied().zip(ys.iter().copied()),
                line.stroke_width(2),
            ))
            .map_err(|e| err(&e))?;
        chart
            .draw_series(
                xs.iter()
                    .zip(&ys)
                    .map(|(&x, &y)| Circle::new((x, y), 5, line.filled())),
            )
            .map_err(|e| err(&e))?;
        root.present().map_err(|e| err(&e))?;
    }
    Ok(svg)
}

/// The `--json` record of `--pareto`.
#[derive(Debug, Clone, Serialize)]
pub struct ParetoRecord {
    /// The tool.
    pub tool: Tool,
    /// The base config's source.
    pub source: SourceRecord,
    /// First objective (x).
    pub first: ObjectiveRecord,
    /// Second objective (y).
    pub second: ObjectiveRecord,
    /// The front's points: both values and the decision variables.
    pub points: Vec<ParetoPointRecord>,
    /// Design evaluations in all.
    pub evaluations: u64,
    /// Wall time [s].
    pub elapsed_s: f64,
    /// Files written.
    pub files: Vec<String>,
}

/// One point of the front.
#[derive(Debug, Clone, Serialize)]
pub struct ParetoPointRecord {
    /// First objective's value.
    pub first: f64,
    /// Second objective's value.
    pub second: f64,
    /// Decision variables.
    pub variables: Vec<opt::Variable>,
}

/// One Pareto front of a plan, nothing written.
#[derive(Debug, Clone)]
pub struct ParetoOutcome {
    /// The front.
    pub front: ParetoFront,
    /// The `--json` record (no files).
    pub record: ParetoRecord,
    /// The front's CSV ([`pareto_csv`]).
    pub csv: String,
    /// The front's SVG ([`pareto_svg`]).
    pub svg: String,
}

/// Computes the Pareto front of `plan` (which must have `pareto` set) on `plan.threads`
/// workers and confirms every point by a full `simulate`-grade run.
pub fn pareto_plan(plan: &Plan, bar: bool) -> Result<ParetoOutcome> {
    let (first, second, points) = plan
        .pareto
        .ok_or_else(|| anyhow!("internal error: not a Pareto plan"))?;
    let base = design_of(&plan.loaded.config);
    let budget = budget(&plan.options) * points as u64;
    let (result, elapsed) = run_with_progress(plan, budget, bar, |progress| {
        opt::pareto(
            &base,
            &plan.options,
            first,
            second,
            points,
            &set_key,
            progress,
        )
    })?;
    let front = result.map_err(|e| InputError::new(format!("{}: {e}", plan.loaded.source)))?;
    for p in &front.points {
        if !confirm(&p.candidate.design, &plan.options.margins)? {
            return Err(anyhow!(
                "internal error: a point of the front fails the full re-run: {}",
                failing_text(&p.candidate)
            ));
        }
    }
    let csv = pareto_csv(&front);
    let title = format!(
        "Pareto front of {}: {} vs {} ({} knots)",
        plan.loaded.source,
        first.name(),
        second.name(),
        plan.options.knots
    );
    let svg = pareto_svg(&front, &title)?;
    let record = ParetoRecord {
        tool: Tool::current(),
        source: (&plan.loaded.source).into(),
        first: objective_record(first, None),
        second: objective_record(second, None),
        points: front
            .points
            .iter()
            .map(|p| ParetoPointRecord {
                first: p.first,
                second: p.second,
                variables: p.candidate.variables.clone(),
            })
            .collect(),
        evaluations: front.evaluations,
        elapsed_s: elapsed,
        files: Vec::new(),
    };
    Ok(ParetoOutcome {
        front,
        record,
        csv,
        svg,
    })
}

fn run_pareto(args: &OptimizeArgs, plan: &Plan) -> Result<String> {
    let (first, second, _) = plan.pareto.expect("pareto plan");
    let (dir, name) = crate::output::split_file_path(&args.pareto_out)?;
    let svg_path = args.pareto_out.with_extension("svg");
    let (_, svg_name) = crate::output::split_file_path(&svg_path)?;
    if svg_name == name {
        return Err(InputError::new(format!(
            "invalid --pareto-out `{}`: the SVG would overwrite the CSV",
            args.pareto_out.display()
        ))
        .into());
    }
    let ParetoOutcome {
        record: mut rec,
        csv,
        svg,
        ..
    } = pareto_plan(plan, true)?;
    let mut set = OutputSet::create(&dir)?;
    set.stage(&name, |w| Ok(w.write_all(csv.as_bytes())?))?;
    set.stage(&svg_name, |w| Ok(w.write_all(svg.as_bytes())?))?;
    set.commit()
        .with_context(|| format!("cannot write `{}`", args.pareto_out.display()))?;
    rec.files = vec![
        args.pareto_out.display().to_string(),
        svg_path.display().to_string(),
    ];
    if args.json {
        let mut s = serde_json::to_string_pretty(&rec)?;
        s.push('\n');
        return Ok(s);
    }
    let mut out = String::new();
    let _ = writeln!(
        out,
        "diametral {}: Pareto front of {} ({} vs {}, {} knots): {} feasible non-dominated points",
        env!("CARGO_PKG_VERSION"),
        plan.loaded.source,
        first.name(),
        second.name(),
        plan.options.knots,
        rec.points.len()
    );
    for p in &rec.points {
        let _ = writeln!(
            out,
            "  {} = {} {}, {} = {} {}",
            first.name(),
            num(p.first),
            first.unit(),
            second.name(),
            num(p.second),
            second.unit()
        );
    }
    let _ = writeln!(
        out,
        "  {} evaluations in {:.2} s; every point confirmed feasible by a full simulate",
        rec.evaluations, rec.elapsed_s
    );
    let _ = writeln!(out, "wrote {}", rec.files.join(", "));
    Ok(out)
}
