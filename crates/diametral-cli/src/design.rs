//! `diametral design`: the optimal theta0 of Schemes 1 and 2 for any N, the feasible range
//! of the Phase I actuation of a configured robot, and periodic (jump-free) gaits.
//!
//! Each command prints a short text for people, or with `--json` one JSON object (the
//! layouts are documented in `docs/output.md`). Design commands write no files.

use std::fmt::Write as _;

use anyhow::Result;
use clap::{Args, Subcommand};
use diametral::design::{SchemeOptimum, departures, scheme1, scheme2};
use diametral::limits::{Limits, Verdict, actuation_limits, parameter_of};
use diametral::periodic::{PeriodicGait, periodic_gait, return_map};
use diametral::{
    DesignSummary, Gait, Model, Profile, Robot, SimulationParams, Status, evaluate_design, simulate,
};
use serde::Serialize;

use crate::cli::ConfigSource;
use crate::config::{self, LoadedConfig, Source};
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

/// The `--json` object of `design scheme1` / `design scheme2`.
#[derive(Debug, Clone, Serialize)]
pub struct SchemeRecord {
    /// 1 or 2.
    pub scheme: u8,
    /// Leg count N.
    pub legs: u32,
    /// Optimal theta0 [deg].
    pub theta0_deg: f64,
    /// Phase I departure of C above h per metre of r + r_{1,0} [m/m].
    pub q_max1_m_per_m: f64,
    /// Phase II departure per metre of r + r_{1,0} [m/m].
    pub q_max2_m_per_m: f64,
    /// The minimised objective: max(q1, q2) (Scheme 1) or q1 + q2 (Scheme 2) [m/m].
    pub objective_m_per_m: f64,
    /// How `theta0_deg` is obtained.
    pub method: &'static str,
    /// The minimiser found by direct numerical minimisation of the objective [deg].
    pub numerical_theta0_deg: f64,
    /// The objective there [m/m].
    pub numerical_objective_m_per_m: f64,
    /// The feasible theta0 interval (lo, hi] for N legs [deg].
    pub theta0_range_deg: [f64; 2],
}

fn objective(scheme: u8, legs: u32, theta0: f64) -> f64 {
    let (q1, q2) = departures(legs, theta0);
    if scheme == 1 { q1.max(q2) } else { q1 + q2 }
}

/// Minimises the scheme's objective over the feasible theta0 range by a dense scan and a
/// golden-section refinement, independently of the closed form [rad].
fn minimise(scheme: u8, legs: u32) -> f64 {
    let (lo, hi) = diametral::theta0_range_deg(legs);
    let (lo, hi) = (lo.to_radians(), hi.to_radians());
    let f = |t: f64| objective(scheme, legs, t);
    let n = 2000;
    let step = (hi - lo) / n as f64;
    let best = (1..=n)
        .map(|i| lo + step * i as f64)
        .min_by(|a, b| f(*a).total_cmp(&f(*b)))
        .unwrap_or(hi);
    let (mut a, mut b) = ((best - step).max(lo), (best + step).min(hi));
    let golden = 0.5 * (5f64.sqrt() - 1.0);
    let mut c = b - golden * (b - a);
    let mut d = a + golden * (b - a);
    for _ in 0..200 {
        if f(c) < f(d) {
            b = d;
        } else {
            a = c;
        }
        c = b - golden * (b - a);
        d = a + golden * (b - a);
        if b - a < 1e-15 {
            break;
        }
    }
    0.5 * (a + b)
}

/// The record of Scheme `scheme` for `legs` legs.
pub fn scheme_record(scheme: u8, legs: u32) -> Result<SchemeRecord, InputError> {
    let opt: SchemeOptimum = if scheme == 1 {
        scheme1(legs)
    } else {
        scheme2(legs)
    }
    .map_err(|e| InputError::new(format!("invalid --legs: {e}")))?;
    let numeric = minimise(scheme, legs);
    let (lo, hi) = diametral::theta0_range_deg(legs);
    Ok(SchemeRecord {
        scheme,
        legs,
        theta0_deg: opt.theta0_deg,
        q_max1_m_per_m: opt.q_max1_m_per_m,
        q_max2_m_per_m: opt.q_max2_m_per_m,
        objective_m_per_m: objective(scheme, legs, opt.theta0_deg.to_radians()),
        method: if scheme == 1 {
            "closed form: theta0 = 180 - 180/N - asin(cos^2(90/N)) (q1 = q2)"
        } else {
            "root of dD/dtheta0 = -(1 + cos phi) cos(phi + theta0) / (2 sin^2(phi + theta0)) - 2 cos theta0 (bisection; no closed form)"
        },
        numerical_theta0_deg: numeric.to_degrees(),
        numerical_objective_m_per_m: objective(scheme, legs, numeric),
        theta0_range_deg: [lo, hi],
    })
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
        "  feasible theta0 range for N = {legs}: ({}, {}] deg",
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
    /// Least feasible value (`null` when none is feasible).
    pub lower: Option<BoundRecord>,
    /// Largest feasible value (`null` when none is feasible).
    pub upper: Option<BoundRecord>,
    /// Feasible sub-intervals found by the scan (more than 1: `lower`/`upper` describe the
    /// first).
    pub intervals: usize,
    /// Why nothing is feasible (`null` otherwise).
    pub reason: Option<String>,
    /// The scan.
    pub scan: ScanRecord,
}

fn profile_kind(p: &Profile) -> &'static str {
    match p {
        Profile::ConstantRate { .. } => "constant_rate",
        Profile::ConstantAcceleration { .. } => "constant_acceleration",
        Profile::Smooth { .. } => "smooth",
        Profile::Spline { .. } => "spline",
    }
}

fn configured_parameter(p: &Profile) -> f64 {
    match *p {
        Profile::ConstantRate { rate_mps } => rate_mps,
        Profile::ConstantAcceleration {
            acceleration_mps2, ..
        } => acceleration_mps2,
        Profile::Smooth { end_rate_mps, .. } => end_rate_mps,
        Profile::Spline { ref rates_mps } => rates_mps.iter().copied().fold(0.0, f64::max),
    }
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

/// The run parameters of one evaluation: the config's, with at least 2 cycles.
fn evaluation_params(loaded: &LoadedConfig) -> SimulationParams {
    let mut p = loaded.config.simulation.clone();
    p.cycles = p.cycles.max(2);
    p.sample_rate_hz = 0.0;
    p
}

/// The verdict of one design for the limits search: feasible, or the name of the first
/// failing check (whatever checks the library's design evaluation has).
pub fn verdict(
    robot: &Robot,
    gait: &Gait,
    params: &SimulationParams,
    forces: &diametral::forces::ForceConfig,
) -> Verdict {
    match evaluate_design(robot, gait, params, forces) {
        Err(e) => Err(format!("invalid {}", e.field)),
        Ok(s) if s.feasible => Ok(()),
        Ok(s) => Err(s
            .first_failed_check
            .unwrap_or(diametral::evaluate::NOT_COMPLETED)
            .to_string()),
    }
}

/// The limits record of a loaded (valid) config.
pub fn limits_record(
    loaded: &LoadedConfig,
    scan: Option<(f64, f64)>,
) -> Result<LimitsRecord, InputError> {
    loaded.validate()?;
    let c = &loaded.config;
    let (key, unit) = parameter_of(&c.gait.profile);
    let (lo, hi) = scan.unwrap_or(if unit == "m/s" {
        (1e-3, 50.0)
    } else {
        (1e-3, 500.0)
    });
    let params = evaluation_params(loaded);
    let result: Result<Limits, _> = actuation_limits(
        &c.gait,
        lo,
        hi,
        SCAN_POINTS,
        BISECTION_REL_TOL,
        |g: &Gait| verdict(&c.robot, g, &params, &c.forces),
    );
    let bound = |b: &diametral::limits::Bound, side: &str| BoundRecord {
        value: b.value,
        check: b.check.clone(),
        meaning: bound_meaning(&b.check, side, unit),
    };
    let (feasible, lower, upper, intervals, reason) = match &result {
        Ok(l) => (
            true,
            Some(bound(&l.lower, "lower")),
            Some(bound(&l.upper, "upper")),
            l.intervals,
            None,
        ),
        Err(e) => (false, None, None, 0, Some(e.allowed.clone())),
    };
    Ok(LimitsRecord {
        tool: Tool::current(),
        source: (&loaded.source).into(),
        profile_kind: profile_kind(&c.gait.profile),
        parameter: key.to_string(),
        unit: unit.to_string(),
        configured_value: configured_parameter(&c.gait.profile),
        feasible,
        lower,
        upper,
        intervals,
        reason,
        scan: ScanRecord {
            min: lo,
            max: hi,
            points: SCAN_POINTS,
            rel_tol: BISECTION_REL_TOL,
            cycles: params.cycles,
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
    let rec = limits_record(&loaded, scan)?;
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
                    "  note: the feasible set has {} separate intervals in the scan; these bounds are those of the first",
                    rec.intervals
                );
            }
            let inside = (lo.value..=hi.value).contains(&rec.configured_value);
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
    Ok(out)
}

// ---------------------------------------------------------------------------------------
// Periodic gaits

/// Cycles simulated to confirm a periodic gait.
pub const CONFIRM_CYCLES: u32 = 50;
/// Largest cycle-to-cycle state difference accepted as "repeats".
pub const REPEAT_TOL: f64 = 1e-9;

/// The fixed point of the cycle-to-cycle map.
#[derive(Debug, Clone, Serialize)]
pub struct FixedPointRecord {
    /// r1-dot at the start of Phase I, equal to the rate the touchdown leaves [m/s].
    pub start_rate_mps: f64,
    /// r1-dot at the end of Phase I [m/s].
    pub end_rate_mps: f64,
    /// Speed of C at the start of Phase I (= the speed the touchdown impact leaves) [m/s].
    pub start_speed_mps: f64,
    /// Speed of C just before braking [m/s].
    pub speed_before_braking_mps: f64,
    /// Speed of C just after braking [m/s].
    pub speed_after_braking_mps: f64,
    /// Speed of C just before touchdown [m/s].
    pub speed_before_touchdown_mps: f64,
    /// The return map evaluated at the fixed point, minus the fixed point [m/s].
    pub return_map_residual_mps: f64,
}

/// Energy per cycle.
#[derive(Debug, Clone, Serialize)]
pub struct EnergyRecord {
    /// Actuator work per cycle (all in Phase I) [J].
    pub work_j: f64,
    /// Kinetic energy lost at braking [J].
    pub braking_loss_j: f64,
    /// Kinetic energy lost at touchdown [J].
    pub touchdown_loss_j: f64,
    /// Work / (M_d g step length): the mechanical cost of transport [-].
    pub work_per_weight_distance: f64,
}

/// The confirming run.
#[derive(Debug, Clone, Serialize)]
pub struct ConfirmationRecord {
    /// Cycles simulated.
    pub cycles: u32,
    /// Cycles that completed.
    pub cycles_completed: u32,
    /// Largest magnitude of the touchdown speed jump over the run [m/s].
    pub max_speed_jump_mps: f64,
    /// Largest difference between consecutive cycles of: speeds before and after braking
    /// and touchdown [m/s], cycle duration [s] and forward travel [m].
    pub max_cycle_difference: f64,
    /// `max_cycle_difference <= 1e-9` and every cycle completed.
    pub repeats: bool,
    /// Whether the 50-cycle run passes every check.
    pub feasible: bool,
    /// First failing check of that run (`null` if none).
    pub first_failed_check: Option<&'static str>,
}

/// The `--json` object of `design periodic`.
#[derive(Debug, Clone, Serialize)]
pub struct PeriodicRecord {
    /// The tool.
    pub tool: Tool,
    /// Where the config came from.
    pub source: SourceRecord,
    /// Phase II apex margin X.
    pub apex_margin: f64,
    /// Whether a periodic gait was found and runs (`false`: see `reason`).
    pub found: bool,
    /// Why not (`null` when found).
    pub reason: Option<String>,
    /// The fixed point.
    pub fixed_point: Option<FixedPointRecord>,
    /// Phase I duration [s].
    pub phase1_duration_s: Option<f64>,
    /// Cycle period [s].
    pub period_s: Option<f64>,
    /// Average forward speed [m/s].
    pub average_speed_mps: Option<f64>,
    /// Step length [m].
    pub step_length_m: Option<f64>,
    /// Energy per cycle.
    pub energy_per_cycle: Option<EnergyRecord>,
    /// Derivative of the cycle-to-cycle return map of the incoming rate at the fixed point.
    pub return_map_derivative: Option<f64>,
    /// `|return_map_derivative| < 1`.
    pub stable: Option<bool>,
    /// The 50-cycle confirmation.
    pub confirmation: Option<ConfirmationRecord>,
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

fn confirm(
    robot: &Robot,
    p: &PeriodicGait,
    points: u32,
    forces: &diametral::forces::ForceConfig,
) -> Result<ConfirmationRecord, String> {
    let model = Model::new(robot, &p.gait).map_err(|e| e.to_string())?;
    let (sim, analysis) = diametral::forces::simulate_with_forces(
        &model,
        &SimulationParams {
            cycles: CONFIRM_CYCLES,
            sample_rate_hz: 0.0,
            check_points_per_mode: points,
        },
        forces,
    )
    .map_err(|e| e.to_string())?;
    let summary = DesignSummary::of(&sim, analysis.as_ref());
    let mut jump: f64 = 0.0;
    let mut diff: f64 = 0.0;
    let key = |c: &diametral::simulation::CycleRecord| {
        [
            c.speed_before_braking_mps,
            c.speed_after_braking_mps,
            c.speed_before_touchdown_mps.unwrap_or(f64::NAN),
            c.speed_after_touchdown_mps.unwrap_or(f64::NAN),
            c.phase2_end_s.unwrap_or(f64::NAN) - c.phase1_start_s,
            c.end_z_m.unwrap_or(f64::NAN) - c.start_z_m,
        ]
    };
    for c in &sim.cycles {
        jump = jump.max(c.touchdown_speed_jump_mps.unwrap_or(f64::INFINITY).abs());
    }
    for w in sim.cycles.windows(2) {
        for (a, b) in key(&w[0]).iter().zip(key(&w[1])) {
            let d = (a - b).abs();
            diff = if d.is_nan() {
                f64::INFINITY
            } else {
                diff.max(d)
            };
        }
    }
    let completed = sim.outcome.status == Status::Completed;
    Ok(ConfirmationRecord {
        cycles: CONFIRM_CYCLES,
        cycles_completed: sim.outcome.cycles_completed,
        max_speed_jump_mps: jump,
        max_cycle_difference: diff,
        repeats: completed && diff <= REPEAT_TOL,
        feasible: summary.feasible,
        first_failed_check: summary.first_failed_check,
    })
}

/// The periodic-gait record of a loaded config.
pub fn periodic_record(loaded: &LoadedConfig, margin: f64) -> Result<PeriodicRecord, InputError> {
    let valid = loaded.validate()?;
    let c = &loaded.config;
    let mut rec = PeriodicRecord {
        tool: Tool::current(),
        source: (&loaded.source).into(),
        apex_margin: margin,
        found: false,
        reason: None,
        fixed_point: None,
        phase1_duration_s: None,
        period_s: None,
        average_speed_mps: None,
        step_length_m: None,
        energy_per_cycle: None,
        return_map_derivative: None,
        stable: None,
        confirmation: None,
        profile_toml: None,
    };
    let p = match periodic_gait(&c.robot, &c.gait, margin) {
        Ok(p) => p,
        Err(e) => {
            rec.reason = Some(format!("no periodic gait: {e}"));
            return Ok(rec);
        }
    };
    let next = return_map(&c.robot, &p.gait, p.end_rate_mps, p.start_rate_mps)
        .map_or(f64::NAN, |n| n - p.start_rate_mps);
    let confirmation = confirm(&c.robot, &p, valid.params.check_points_per_mode, &c.forces);
    let model = Model::new(&c.robot, &p.gait).ok();
    let first = model.as_ref().and_then(|m| {
        simulate(
            m,
            &SimulationParams {
                cycles: 1,
                sample_rate_hz: 0.0,
                check_points_per_mode: valid.params.check_points_per_mode,
            },
        )
        .ok()
    });
    let cycle0 = first.as_ref().and_then(|s| s.cycles.first().cloned());
    let step = valid.model.geometry.step_length_m;
    let weight = c.robot.core_mass_kg * c.robot.gravity_mps2;
    rec.found = true;
    rec.fixed_point = Some(FixedPointRecord {
        start_rate_mps: p.start_rate_mps,
        end_rate_mps: p.end_rate_mps,
        start_speed_mps: cycle0
            .as_ref()
            .and_then(|c| c.profile_start_speed_mps)
            .unwrap_or(f64::NAN),
        speed_before_braking_mps: cycle0
            .as_ref()
            .map_or(f64::NAN, |c| c.speed_before_braking_mps),
        speed_after_braking_mps: cycle0
            .as_ref()
            .map_or(f64::NAN, |c| c.speed_after_braking_mps),
        speed_before_touchdown_mps: cycle0
            .as_ref()
            .and_then(|c| c.speed_before_touchdown_mps)
            .unwrap_or(f64::NAN),
        return_map_residual_mps: next,
    });
    rec.phase1_duration_s = Some(p.phase1_duration_s);
    rec.period_s = Some(p.period_s);
    rec.average_speed_mps = Some(p.average_speed_mps);
    rec.step_length_m = Some(step);
    rec.energy_per_cycle = Some(EnergyRecord {
        work_j: p.work_per_cycle_j,
        braking_loss_j: p.braking_loss_j,
        touchdown_loss_j: p.touchdown_loss_j,
        work_per_weight_distance: p.work_per_cycle_j / (weight * step),
    });
    rec.return_map_derivative = Some(p.return_map_derivative);
    rec.stable = Some(p.return_map_derivative.abs() < 1.0);
    rec.profile_toml = Some(profile_toml(&p.gait.profile));
    match confirmation {
        Ok(conf) => rec.confirmation = Some(conf),
        Err(e) => {
            rec.found = false;
            rec.reason = Some(format!("the periodic gait does not run: {e}"));
        }
    }
    Ok(rec)
}

fn periodic(args: &PeriodicArgs) -> Result<String> {
    let margin = parse_apex_margin(&args.apex_margin)?;
    let loaded = load(&args.source)?;
    let rec = periodic_record(&loaded, margin)?;
    if args.json {
        return json_text(&rec);
    }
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
    kv(
        "checks over the 50 cycles",
        match conf.first_failed_check {
            None if conf.feasible => "all pass".to_string(),
            Some(c) => format!("infeasible: `{c}` fails"),
            None => "infeasible".to_string(),
        },
    );
    let _ = writeln!(out, "paste into the config:");
    out.push_str(rec.profile_toml.as_deref().unwrap_or(""));
    Ok(out)
}
