//! `diametral design`: the optimal theta0 of Schemes 1 and 2 for any N, the feasible range
//! of the Phase I actuation of a configured robot, and periodic (jump-free) gaits.
//!
//! Each command prints a short text for people, or with `--json` one JSON object (the
//! layouts are documented in `docs/output.md`). Design commands write no files.

use std::fmt::Write as _;

use anyhow::Result;
use clap::{Args, Subcommand};
use diametral::Profile;
use diametral::design::{Scheme, SchemeSolution, solve};
use diametral::limits::{
    LimitsSearch, find_limits, parameter_of, parameter_value, probe, with_parameter,
};
use diametral::periodic::periodic_report;
use rayon::prelude::*;
use serde::Serialize;

use crate::config::{self, ConfigSource, LoadedConfig, Source};
use crate::console::num;
use crate::error::InputError;
use crate::summary::{SourceRecord, Tool};

/// Arguments of `design`.
#[derive(Debug, Args)]
pub struct DesignArgs {
    /// The design question.
    #[command(subcommand)]
    pub command: DesignCommand,
}

/// The design questions.
#[derive(Debug, Subcommand)]
pub enum DesignCommand {
    /// Scheme 1: the theta0 that minimises the larger vertical departure of the centre
    /// (closed form, confirmed by numerical minimisation).
    Scheme1(SchemeArgs),
    /// Scheme 2: the theta0 that minimises the sum of the vertical departures (root of
    /// dD/dtheta0, confirmed by numerical minimisation).
    Scheme2(SchemeArgs),
    /// The range of the Phase I actuation (the rate, for `constant_rate`) over which the
    /// configured design passes every check, each bound with the check that sets it.
    Limits(LimitsArgs),
    /// A smooth Phase I profile that starts at the speed the touchdown leaves and carries
    /// Phase II over its apex with a margin: a gait that repeats with no speed jump.
    Periodic(PeriodicArgs),
    /// The best Phase I actuation (a spline of K knots) and optionally other numeric keys
    /// under every check: maximise speed or robustness, minimise cost of transport or peak
    /// actuator force; `--pareto` for a trade-off front.
    Optimize(Box<crate::optimize::OptimizeArgs>),
}

/// Arguments of `design scheme1` and `design scheme2`.
#[derive(Debug, Args)]
pub struct SchemeArgs {
    /// Number of legs N, an integer in 2..=1000.
    #[arg(
        long,
        value_name = "N",
        default_value = "3",
        allow_hyphen_values = true
    )]
    pub legs: String,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `design limits`.
#[derive(Debug, Args)]
pub struct LimitsArgs {
    /// The config.
    #[command(flatten)]
    pub source: ConfigSource,
    /// Scanned range LO:HI of the parameter, 0 < LO < HI (default 0.001:50 for rates in
    /// m/s, 0.001:500 for accelerations in m/s^2).
    #[arg(long, value_name = "LO:HI", allow_hyphen_values = true)]
    pub scan: Option<String>,
    /// Worker threads for the scan, 1 to 4 per core (default: one per core).
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `design periodic`.
#[derive(Debug, Args)]
pub struct PeriodicArgs {
    /// The config (robot, theta0, r10 and impact model; the profile is replaced).
    #[command(flatten)]
    pub source: ConfigSource,
    /// Phase II apex margin X > 0: the kinetic energy after braking is (1 + X) times the
    /// energy barrier of the upright.
    #[arg(
        long,
        value_name = "X",
        default_value = "0.2",
        allow_hyphen_values = true
    )]
    pub apex_margin: String,
    /// Print one JSON object instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Runs a `design` command and returns what it prints.
pub fn run(args: &DesignArgs) -> Result<String> {
    match &args.command {
        DesignCommand::Scheme1(a) => scheme(1, a),
        DesignCommand::Scheme2(a) => scheme(2, a),
        DesignCommand::Limits(a) => limits(a),
        DesignCommand::Periodic(a) => periodic(a),
        DesignCommand::Optimize(a) => crate::optimize::run(a),
    }
}

fn json_text<T: Serialize>(value: &T) -> Result<String> {
    let mut s = serde_json::to_string_pretty(value)?;
    s.push('\n');
    Ok(s)
}

/// Parses `--legs`: an integer in 2..=1000.
pub fn parse_legs(text: &str) -> Result<u32, InputError> {
    text.trim()
        .parse::<i64>()
        .ok()
        .and_then(|n| u32::try_from(n).ok())
        .filter(|n| (2..=1000).contains(n))
        .ok_or_else(|| {
            InputError::new(format!(
                "invalid --legs: `{text}`: must be an integer in 2..=1000"
            ))
        })
}

// ---------------------------------------------------------------------------------------
// Schemes 1 and 2

/// The `--json` object of `design scheme1` / `design scheme2`: the library's solution.
pub type SchemeRecord = SchemeSolution;

/// The record of Scheme `scheme` (1 or 2) for `legs` legs.
pub fn scheme_record(scheme: u8, legs: u32) -> Result<SchemeRecord, InputError> {
    let which = if scheme == 1 {
        Scheme::MinMax
    } else {
        Scheme::MinSum
    };
    solve(which, legs).map_err(|e| InputError::new(format!("invalid --legs: {e}")))
}

fn scheme(which: u8, args: &SchemeArgs) -> Result<String> {
    let legs = parse_legs(&args.legs)?;
    let rec = scheme_record(which, legs)?;
    if args.json {
        return json_text(&rec);
    }
    let mut out = String::new();
    let what = if which == 1 {
        "minimise the larger vertical departure of C from h, max(q1, q2)"
    } else {
        "minimise the sum of the vertical departures of C from h, q1 + q2"
    };
    let _ = writeln!(out, "Scheme {which} ({what}), N = {legs}:");
    let _ = writeln!(out, "  theta0 = {} deg", num(rec.theta0_deg));
    let _ = writeln!(out, "    by the {}", rec.method);
    let _ = writeln!(
        out,
        "    numerical minimisation of the objective gives {} deg",
        num(rec.numerical_theta0_deg)
    );
    let _ = writeln!(
        out,
        "  Phase I departure  q_max1 = {} (r + r10)",
        num(rec.q_max1_m_per_m)
    );
    let _ = writeln!(
        out,
        "  Phase II departure q_max2 = {} (r + r10)",
        num(rec.q_max2_m_per_m)
    );
    let _ = writeln!(
        out,
        "  feasible theta0 range for N = {legs}: ({}, {}) deg",
        num(rec.theta0_range_deg[0]),
        num(rec.theta0_range_deg[1])
    );
    Ok(out)
}

// ---------------------------------------------------------------------------------------
// Limits

/// Points of the scan of `design limits`.
pub const SCAN_POINTS: usize = 96;
/// Relative tolerance of the bisection of each bound.
pub const BISECTION_REL_TOL: f64 = 1e-7;

/// One bound of the `--json` object of `design limits`.
#[derive(Debug, Clone, Serialize)]
pub struct BoundRecord {
    /// The bound, in the profile's own unit.
    pub value: f64,
    /// The check that fails just beyond it, or `scan_limit` when no check bounds it in the
    /// scanned range.
    pub check: String,
    /// The same in words.
    pub meaning: String,
}

/// One feasible window of the `--json` object of `design limits`.
#[derive(Debug, Clone, Serialize)]
pub struct WindowRecord {
    /// Least feasible value.
    pub lower: BoundRecord,
    /// Largest feasible value.
    pub upper: BoundRecord,
}

/// The scanned range.
#[derive(Debug, Clone, Serialize)]
pub struct ScanRecord {
    /// Lower end.
    pub min: f64,
    /// Upper end.
    pub max: f64,
    /// Geometric scan points.
    pub points: usize,
    /// Relative tolerance of the bisection of each bound.
    pub rel_tol: f64,
    /// Cycles simulated per evaluation.
    pub cycles: u32,
    /// Evaluations made (scan, refinement between scan points, bisections).
    pub evaluations: usize,
    /// Most evaluations the search may make.
    pub max_evaluations: usize,
    /// Whether the search finished within that budget (if not, a window narrower than the
    /// unexplored segments may be missing).
    pub complete: bool,
}

/// The `--json` object of `design limits`.
#[derive(Debug, Clone, Serialize)]
pub struct LimitsRecord {
    /// The tool.
    pub tool: Tool,
    /// Where the config came from.
    pub source: SourceRecord,
    /// The profile kind.
    pub profile_kind: &'static str,
    /// Dotted config key of the actuation parameter.
    pub parameter: String,
    /// Its unit.
    pub unit: String,
    /// The configured value.
    pub configured_value: f64,
    /// Whether some value in the scanned range passes every check.
    pub feasible: bool,
    /// Least feasible value of the first window (`null` when none is feasible).
    pub lower: Option<BoundRecord>,
    /// Largest feasible value of the first window (`null` when none is feasible).
    pub upper: Option<BoundRecord>,
    /// Number of feasible windows (more than 1: `lower`/`upper` describe the first).
    pub intervals: usize,
    /// Every feasible window, in increasing order.
    pub windows: Vec<WindowRecord>,
    /// Why nothing is feasible (`null` otherwise).
    pub reason: Option<String>,
    /// The scan.
    pub scan: ScanRecord,
}

/// What a failing check at a bound means, in words.
fn bound_meaning(check: &str, side: &str, unit: &str) -> String {
    let beyond = if side == "lower" { "below" } else { "above" };
    match check {
        "scan_limit" => format!(
            "no check bounds it in the scanned range: the design passes every check up to the {} end of the scan",
            if side == "lower" { "lower" } else { "upper" }
        ),
        "phase2_energy" => {
            format!("{beyond} it Phase II does not carry the robot over its apex (corrected Eq. 5)")
        }
        "not_completed" => format!("{beyond} it the run does not complete"),
        c if c.starts_with("invalid") => format!("{beyond} it the profile is invalid ({c})"),
        c => format!("{beyond} it the check `{c}` fails (value in {unit})"),
    }
}

/// Parses `LO:HI` of `--scan`.
fn parse_scan(text: &str) -> Result<(f64, f64), InputError> {
    let bad = |why: &str| InputError::new(format!("invalid --scan: `{text}`: {why}"));
    let (a, b) = text
        .split_once(':')
        .ok_or_else(|| bad("must be LO:HI with 0 < LO < HI"))?;
    let lo: f64 = a.trim().parse().map_err(|_| bad("LO is not a number"))?;
    let hi: f64 = b.trim().parse().map_err(|_| bad("HI is not a number"))?;
    if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && hi > lo) {
        return Err(bad("must be LO:HI with 0 < LO < HI, both finite"));
    }
    Ok((lo, hi))
}

/// The limits record of a loaded (valid) config. The scan is evaluated on the current
/// rayon pool; `progress` sees the number of evaluations made.
pub fn limits_record(
    loaded: &LoadedConfig,
    scan: Option<(f64, f64)>,
    mut progress: impl FnMut(usize),
) -> Result<LimitsRecord, InputError> {
    loaded.validate()?;
    let c = &loaded.config;
    let (_, unit) = parameter_of(&c.gait.profile);
    let mut search = LimitsSearch::for_profile(&c.gait.profile);
    search.scan_points = SCAN_POINTS;
    search.rel_tol = BISECTION_REL_TOL;
    if let Some((lo, hi)) = scan {
        search.lo = lo;
        search.hi = hi;
    }
    let params = diametral::limits::evaluation_params(c);
    let outcome = find_limits(
        &c.gait,
        &search,
        |values| {
            let probe_at = |v: f64| {
                let mut d = c.clone();
                d.gait = with_parameter(&c.gait, v);
                probe(&d)
            };
            if values.len() > 1 {
                values.par_iter().map(|&v| probe_at(v)).collect()
            } else {
                values.iter().map(|&v| probe_at(v)).collect()
            }
        },
        &mut progress,
    );
    let bound = |b: &diametral::limits::Bound, side: &str| BoundRecord {
        value: b.value,
        check: b.check.clone(),
        meaning: bound_meaning(&b.check, side, unit),
    };
    let (feasible, lower, upper, intervals, windows, reason) = match &outcome.limits {
        Ok(l) => (
            true,
            Some(bound(&l.lower, "lower")),
            Some(bound(&l.upper, "upper")),
            l.intervals,
            l.windows
                .iter()
                .map(|w| WindowRecord {
                    lower: bound(&w.lower, "lower"),
                    upper: bound(&w.upper, "upper"),
                })
                .collect(),
            None,
        ),
        Err(e) => (false, None, None, 0, Vec::new(), Some(e.allowed.clone())),
    };
    let (key, unit) = parameter_of(&c.gait.profile);
    Ok(LimitsRecord {
        tool: Tool::current(),
        source: (&loaded.source).into(),
        profile_kind: c.profile_kind(),
        parameter: key.to_string(),
        unit: unit.to_string(),
        configured_value: parameter_value(&c.gait.profile),
        feasible,
        lower,
        upper,
        intervals,
        windows,
        reason,
        scan: ScanRecord {
            min: search.lo,
            max: search.hi,
            points: search.scan_points,
            rel_tol: search.rel_tol,
            cycles: params.cycles,
            evaluations: outcome.evaluations,
            max_evaluations: search.max_evaluations,
            complete: outcome.complete,
        },
    })
}

fn load(source: &ConfigSource) -> Result<LoadedConfig, InputError> {
    config::load(source.config.as_deref(), source.preset.as_deref(), None)
}

fn header(out: &mut String, source: &Source) {
    let _ = writeln!(out, "diametral {}: {source}", env!("CARGO_PKG_VERSION"));
}

fn limits(args: &LimitsArgs) -> Result<String> {
    let scan = args.scan.as_deref().map(parse_scan).transpose()?;
    let loaded = load(&args.source)?;
    let threads = crate::workers::threads(args.threads)?;
    let pool = crate::workers::pool(threads)?;
    // A spinner on a terminal: the count of evaluations (the total is not known ahead).
    let bar = crate::progress::Progress::with_template(
        true,
        None,
        "{spinner} [{elapsed_precise}] design limits: {pos} evaluations ({per_sec})",
    );
    let rec = pool.install(|| limits_record(&loaded, scan, |n| bar.set_position(n as u64)));
    drop(bar);
    let rec = rec?;
    if args.json {
        return json_text(&rec);
    }
    let mut out = String::new();
    header(&mut out, &loaded.source);
    let _ = writeln!(
        out,
        "feasible range of {} [{}] ({} profile; configured {} {}):",
        rec.parameter,
        rec.unit,
        rec.profile_kind,
        num(rec.configured_value),
        rec.unit
    );
    match (&rec.lower, &rec.upper) {
        (Some(lo), Some(hi)) => {
            for (side, b) in [("lower", lo), ("upper", hi)] {
                let _ = writeln!(
                    out,
                    "  {side}: {} {}, set by {}: {}",
                    num(b.value),
                    rec.unit,
                    b.check,
                    b.meaning
                );
            }
            if rec.intervals > 1 {
                let _ = writeln!(
                    out,
                    "  note: the feasible set has {} separate intervals; these bounds are those of the first; all of them:",
                    rec.intervals
                );
                for w in &rec.windows {
                    let _ = writeln!(
                        out,
                        "    {} .. {} {} (set by {} and {})",
                        num(w.lower.value),
                        num(w.upper.value),
                        rec.unit,
                        w.lower.check,
                        w.upper.check
                    );
                }
            }
            let inside = rec
                .windows
                .iter()
                .any(|w| (w.lower.value..=w.upper.value).contains(&rec.configured_value));
            let _ = writeln!(
                out,
                "  the configured value {} {} is {} this range",
                num(rec.configured_value),
                rec.unit,
                if inside { "inside" } else { "outside" }
            );
        }
        _ => {
            let _ = writeln!(
                out,
                "  none: no value in the scanned range passes every check ({})",
                rec.reason.as_deref().unwrap_or("")
            );
        }
    }
    let s = &rec.scan;
    let _ = writeln!(
        out,
        "scanned [{}, {}] {} at {} geometric points, each bound bisected to {:e} relative; {} cycles per evaluation",
        num(s.min),
        num(s.max),
        rec.unit,
        s.points,
        s.rel_tol,
        s.cycles
    );
    let _ = writeln!(
        out,
        "{} evaluations (scan, refinement where a check's margin allows a window between scan points, bisections){}",
        s.evaluations,
        if s.complete {
            String::new()
        } else {
            format!(
                "; STOPPED at the budget of {}: a narrow window may be missing",
                s.max_evaluations
            )
        }
    );
    Ok(out)
}

// ---------------------------------------------------------------------------------------
// Periodic gaits

pub use diametral::periodic::{
    CONFIRM_CYCLES, ConfirmationRecord, EnergyRecord, FixedPointRecord, PeriodicReport, REPEAT_TOL,
};

/// The `--json` object of `design periodic`: the library's report with its source and the
/// profile block to paste.
#[derive(Debug, Clone, Serialize)]
pub struct PeriodicRecord {
    /// The tool.
    pub tool: Tool,
    /// Where the config came from.
    pub source: SourceRecord,
    /// The library's report.
    #[serde(flatten)]
    pub report: PeriodicReport,
    /// The `[gait.profile]` TOML block of the periodic profile.
    pub profile_toml: Option<String>,
}

/// Parses `--apex-margin`: a finite number > 0.
pub fn parse_apex_margin(text: &str) -> Result<f64, InputError> {
    text.trim()
        .parse::<f64>()
        .ok()
        .filter(|x| x.is_finite() && *x > 0.0 && *x <= 1e6)
        .ok_or_else(|| {
            InputError::new(format!(
                "invalid --apex-margin: `{text}`: must be a number > 0 (and <= 1e6); 0 is the stall boundary"
            ))
        })
}

/// The `[gait.profile]` block of a profile, with exact (round-trip) numbers.
pub fn profile_toml(p: &Profile) -> String {
    match *p {
        Profile::Smooth {
            start_rate_mps,
            end_rate_mps,
            duration_s,
        } => {
            let mut s = format!(
                "[gait.profile]\nkind = \"smooth\"\nstart_rate_mps = {start_rate_mps:?}\nend_rate_mps = {end_rate_mps:?}\n"
            );
            if let Some(d) = duration_s {
                let _ = writeln!(s, "duration_s = {d:?}");
            }
            s
        }
        Profile::ConstantRate { rate_mps } => {
            format!("[gait.profile]\nkind = \"constant_rate\"\nrate_mps = {rate_mps:?}\n")
        }
        Profile::ConstantAcceleration {
            start_rate_mps,
            acceleration_mps2,
        } => format!(
            "[gait.profile]\nkind = \"constant_acceleration\"\nstart_rate_mps = {start_rate_mps:?}\nacceleration_mps2 = {acceleration_mps2:?}\n"
        ),
        Profile::Spline { ref rates_mps } => format!(
            "[gait.profile]\nkind = \"spline\"\nrates_mps = [{}]\n",
            rates_mps
                .iter()
                .map(|v| format!("{v:?}"))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// The periodic-gait record of a loaded config.
pub fn periodic_record(loaded: &LoadedConfig, margin: f64) -> Result<PeriodicRecord, InputError> {
    loaded.validate()?;
    let report = periodic_report(&loaded.config, margin)
        .map_err(|e| InputError::new(format!("{}: {e}", loaded.source)))?;
    Ok(PeriodicRecord {
        tool: Tool::current(),
        source: (&loaded.source).into(),
        profile_toml: report.profile.as_ref().map(profile_toml),
        report,
    })
}

fn periodic(args: &PeriodicArgs) -> Result<String> {
    let margin = parse_apex_margin(&args.apex_margin)?;
    let loaded = load(&args.source)?;
    let record = periodic_record(&loaded, margin)?;
    if args.json {
        return json_text(&record);
    }
    let rec = &record.report;
    let mut out = String::new();
    header(&mut out, &loaded.source);
    let _ = writeln!(
        out,
        "periodic smooth gait with apex margin X = {}:",
        num(margin)
    );
    let (Some(fp), Some(e), Some(conf)) =
        (&rec.fixed_point, &rec.energy_per_cycle, &rec.confirmation)
    else {
        let _ = writeln!(out, "  none: {}", rec.reason.as_deref().unwrap_or(""));
        return Ok(out);
    };
    let mut kv = |k: &str, v: String| {
        let _ = writeln!(out, "  {k:<40} {v}");
    };
    kv(
        "fixed point: start rate r1-dot",
        format!(
            "{} m/s (= the rate the touchdown leaves)",
            num(fp.start_rate_mps)
        ),
    );
    kv("end rate r1-dot", format!("{} m/s", num(fp.end_rate_mps)));
    kv(
        "speed of C at the start of Phase I",
        format!("{} m/s", num(fp.start_speed_mps)),
    );
    kv(
        "speed of C before / after braking",
        format!(
            "{} / {} m/s",
            num(fp.speed_before_braking_mps),
            num(fp.speed_after_braking_mps)
        ),
    );
    kv(
        "speed of C before touchdown",
        format!("{} m/s", num(fp.speed_before_touchdown_mps)),
    );
    kv(
        "Phase I duration / period",
        format!(
            "{} s / {} s",
            num(rec.phase1_duration_s.unwrap_or(f64::NAN)),
            num(rec.period_s.unwrap_or(f64::NAN))
        ),
    );
    kv(
        "average speed",
        format!("{} m/s", num(rec.average_speed_mps.unwrap_or(f64::NAN))),
    );
    kv(
        "energy per cycle: actuator work",
        format!(
            "{} J (braking loss {} J + touchdown loss {} J)",
            num(e.work_j),
            num(e.braking_loss_j),
            num(e.touchdown_loss_j)
        ),
    );
    kv(
        "mechanical cost of transport",
        num(e.work_per_weight_distance),
    );
    let d = rec.return_map_derivative.unwrap_or(f64::NAN);
    kv(
        "return map derivative",
        format!(
            "{} ({})",
            num(d),
            if d.abs() < 1.0 {
                "stable: |d| < 1; 0 is deadbeat"
            } else {
                "unstable"
            }
        ),
    );
    kv(
        "confirmation",
        format!(
            "{} cycles: max |speed jump| {} m/s, max cycle-to-cycle difference {} ({})",
            conf.cycles,
            num(conf.max_speed_jump_mps),
            num(conf.max_cycle_difference),
            if conf.repeats {
                "repeats to 1e-9"
            } else {
                "does NOT repeat to 1e-9"
            }
        ),
    );
    if conf.edge_cycles > 0 {
        kv(
            "  (with leg mass: cycles left out)",
            format!(
                "the first and last {} (legs that have not landed, or will not land, hold); \
                 their largest |speed jump| {} m/s",
                conf.edge_cycles,
                num(conf.edge_max_speed_jump_mps)
            ),
        );
    }
    kv(
        "checks over the 50 cycles",
        match &conf.first_failed_check {
            None if conf.feasible => "all pass".to_string(),
            Some(c) => format!("infeasible: `{c}` fails"),
            None => "infeasible".to_string(),
        },
    );
    let _ = writeln!(out, "paste into the config:");
    out.push_str(record.profile_toml.as_deref().unwrap_or(""));
    Ok(out)
}
