//! Gait optimiser: the best Phase I actuation (a `spline` profile of K knots) and, optionally,
//! other numeric design keys, under every check of the verdict.
//!
//! # Problem
//! Decision variables, each mapped to [0, 1] for the solver: the K knot rates (log scale
//! between the rate bounds; with `periodic` the first knot is not free but set to the rate
//! the touchdown leaves, see [`touchdown_rate_gain`]; with leg mass the whole robot's
//! steady touchdown), then each free key (linear between its
//! bounds), then for the `robustness` objective the epigraph level t.
//!
//! Constraints: every check of the verdict as a signed margin, normalised by the check's
//! scale ([`check_scale`]) after subtracting the extra margin asked for ([`Margins`]):
//! c_j = (margin_j - required_j) / scale_j >= 0. A design is feasible when the full run
//! passes its verdict ([`crate::Simulation::feasible`]) and every margin is at least its
//! required extra.
//!
//! Objectives: `average_speed` (maximised), `cost_of_transport` and `peak_actuator_force`
//! (minimised), `robustness` = min_j c_j (maximised, as max t subject to c_j >= t).
//!
//! # Method
//! COBYLA (the `cobyla` crate: NLopt's COBYLA in pure Rust, no dependencies; derivative-free,
//! each inequality constraint handled on its own, which suits a simulation whose margins have
//! kinks where the worst instant moves). Every design evaluation is one summary run with
//! forces (the pipeline's summary evaluation, [`crate::pipeline::evaluate::evaluate_run`]).
//!
//! 1. The constant-rate family: a scan of [`CONSTANT_SCAN_POINTS`] rates, geometric over the
//!    rate bounds, at the base values of the free keys; then COBYLA over (rate, free keys)
//!    from the best scanned design. Its best feasible design is the "best constant-rate
//!    design" every result is compared with.
//! 2. With K >= 2 knots: `starts` COBYLA runs in parallel (rayon), start 0 from the best
//!    constant-rate design (all knots equal: exactly that design), the others from
//!    deterministic perturbations of it (SplitMix64 from `seed` and the start index).
//!
//! Each run remembers the best feasible design it evaluated (not only its last point), and
//! the result is the best over the constant-rate stage and all starts, ties to the earlier:
//! it is never worse than the best constant-rate design, and the same inputs give the same
//! result, whatever the thread count.

use std::cell::RefCell;
use std::str::FromStr;
use std::sync::atomic::{AtomicU64, Ordering};

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::analysis::check_kind::CheckKind;
use crate::analysis::forces::config::ForceConfig;
use crate::design::keys::Config;
use crate::design::periodic::touchdown_fixed_point;
use crate::error::ParamError;
use crate::model::Model;
use crate::model::gait::Gait;
use crate::model::profile::Profile;
use crate::model::robot::Robot;
use crate::model::spline::MAX_KNOTS;
use crate::motion::run::{SimulationParams, Status};
use crate::motion::transition::{braking, touchdown};
use crate::pipeline::evaluate::{DesignSummary, RunOptions, Workspace, evaluate_run};

/// Rates of the constant-rate scan (stage 1).
pub const CONSTANT_SCAN_POINTS: usize = 48;

/// One complete design: what a config holds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Design {
    /// The robot.
    pub robot: Robot,
    /// The gait.
    pub gait: Gait,
    /// Run parameters (the verdict's cycles and check points; the sample rate is not used
    /// while optimising: the verdict does not depend on it).
    pub simulation: SimulationParams,
    /// Force analysis settings.
    pub forces: ForceConfig,
}

/// Sets the numeric config key `key` of a design to a value (normally [`set_key`], the
/// library's key table); `Err` says why the key cannot be set.
pub type KeySetter<'a> = dyn Fn(&mut Design, &str, f64) -> Result<(), String> + Sync + 'a;

impl From<Config> for Design {
    fn from(c: Config) -> Self {
        Self {
            robot: c.robot,
            gait: c.gait,
            simulation: c.simulation,
            forces: c.forces,
        }
    }
}

impl From<Design> for Config {
    fn from(d: Design) -> Self {
        Self {
            robot: d.robot,
            gait: d.gait,
            simulation: d.simulation,
            forces: d.forces,
        }
    }
}

/// The optimiser's key setter through the library's config key table
/// ([`crate::keys::set_key`]: any numeric key of the config's profile kind, by its dotted
/// path; the value's range is checked later, when the design is built).
pub fn set_key(design: &mut Design, key: &str, value: f64) -> Result<(), String> {
    let mut c = Config::from(std::mem::take(design));
    let r = crate::keys::set_key(&mut c, key, value).map_err(|e| e.to_string());
    *design = Design::from(c);
    r
}

/// What to optimise.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Objective {
    /// Step length / period [m/s], maximised.
    AverageSpeed,
    /// Actuator input per unit weight and distance [-], minimised.
    CostOfTransport,
    /// Largest actuator force over the run [N], minimised.
    PeakActuatorForce,
    /// Smallest normalised check margin [-], maximised.
    Robustness,
}

impl Objective {
    /// Every objective.
    pub const ALL: [Objective; 4] = [
        Objective::AverageSpeed,
        Objective::CostOfTransport,
        Objective::PeakActuatorForce,
        Objective::Robustness,
    ];

    /// Snake-case name.
    pub fn name(self) -> &'static str {
        match self {
            Objective::AverageSpeed => "average_speed",
            Objective::CostOfTransport => "cost_of_transport",
            Objective::PeakActuatorForce => "peak_actuator_force",
            Objective::Robustness => "robustness",
        }
    }

    /// Unit of the value.
    pub fn unit(self) -> &'static str {
        match self {
            Objective::AverageSpeed => "m/s",
            Objective::PeakActuatorForce => "N",
            Objective::CostOfTransport | Objective::Robustness => "-",
        }
    }

    /// Whether larger is better.
    pub fn maximise(self) -> bool {
        matches!(self, Objective::AverageSpeed | Objective::Robustness)
    }

    /// The value of the objective for an evaluated design (`None` where undefined, e.g.
    /// the speed of a run whose first cycle did not complete).
    pub fn of(self, e: &Evaluation) -> Option<f64> {
        match self {
            Objective::AverageSpeed => e.summary.average_speed_mps,
            Objective::CostOfTransport => e.summary.cost_of_transport,
            Objective::PeakActuatorForce => e.summary.peak_actuator_force_n,
            Objective::Robustness => e.robustness.is_finite().then_some(e.robustness),
        }
    }

    /// Whether `a` is strictly better than `b`.
    pub fn better(self, a: f64, b: f64) -> bool {
        if self.maximise() { a > b } else { a < b }
    }
}

impl FromStr for Objective {
    type Err = ParamError;
    fn from_str(s: &str) -> Result<Self, ParamError> {
        let t = s.trim().replace('-', "_");
        Objective::ALL
            .into_iter()
            .find(|o| o.name() == t)
            .ok_or_else(|| {
                ParamError::new(
                    "objective",
                    s,
                    "must be one of average_speed, cost_of_transport, peak_actuator_force, robustness",
                )
            })
    }
}

/// Extra margins beyond the verdict's own (each check passes at margin 0).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Margins {
    /// (check, least margin in the check's unit), e.g. (normal_force, 2.0) N.
    pub checks: Vec<(CheckKind, f64)>,
    /// Phase II apex margin X: the kinetic energy after braking at least (1 + X) times the
    /// barrier of the upright, i.e. a `phase2_energy` speed margin of need (sqrt(1 + X) - 1).
    pub apex_margin: Option<f64>,
}

impl Margins {
    /// Validates names and values.
    pub fn validate(&self) -> Result<(), ParamError> {
        for (kind, v) in &self.checks {
            if !(v.is_finite() && *v >= 0.0) {
                return Err(ParamError::new(
                    &format!("margin.{}", kind.name()),
                    v,
                    "must be a finite number >= 0 (in the check's unit)",
                ));
            }
        }
        if let Some(x) = self.apex_margin
            && !(x.is_finite() && (0.0..=1e6).contains(&x))
        {
            return Err(ParamError::new(
                "apex_margin",
                x,
                "must be a finite number in [0, 1e6]",
            ));
        }
        Ok(())
    }

    /// The least margin of check `kind` [its unit]; `need_speed` is the Phase II speed need.
    pub fn required(&self, kind: CheckKind, need_speed: f64) -> f64 {
        let mut r = self
            .checks
            .iter()
            .filter(|(k, _)| *k == kind)
            .map(|(_, v)| *v)
            .fold(0.0, f64::max);
        if kind == CheckKind::Phase2Energy
            && let Some(x) = self.apex_margin
        {
            r = r.max(need_speed * ((1.0 + x).sqrt() - 1.0));
        }
        r
    }
}

/// The scale that normalises a check's margin (the one place these are defined):
///
/// | check | scale |
/// |---|---|
/// | `theta0_range` [deg] | width of the theta0 range, 90/N deg |
/// | `initial_extension`, `leg_travel` [m] | the leg stroke L - 2r |
/// | `core_ground_clearance`, `free_end_clearance` [m] | the core radius r |
/// | `swing_end_clearance` [ratio] | 1 |
/// | `phase2_energy` [m/s] | the speed Phase II needs before braking |
/// | `normal_force` [N] | the robot's weight (M_d + N M_r) g |
/// | `friction`, `*_impulse_friction` [ratio] | the available friction coefficient |
/// | `braking_impulse`, `touchdown_impulse` [N s] | the momentum (M_d + N M_r) x that speed |
/// | `actuator_force_limit`, `actuator_speed_limit` | the limit |
pub fn check_scale(kind: CheckKind, model: &Model, forces: &ForceConfig, need_speed: f64) -> f64 {
    let r = &model.robot;
    let s = match kind {
        CheckKind::Theta0Range => 90.0 / f64::from(r.legs),
        CheckKind::InitialExtension | CheckKind::LegTravel => {
            r.leg_length_m - 2.0 * r.core_radius_m
        }
        CheckKind::CoreGroundClearance | CheckKind::FreeEndClearance => r.core_radius_m,
        CheckKind::SwingEndClearance => 1.0,
        CheckKind::Phase2Energy => need_speed,
        CheckKind::NormalForce => {
            (r.core_mass_kg + f64::from(r.legs) * r.leg_mass_kg) * r.gravity_mps2
        }
        CheckKind::Friction
        | CheckKind::BrakingImpulseFriction
        | CheckKind::TouchdownImpulseFriction => r.friction_coefficient,
        CheckKind::BrakingImpulse | CheckKind::TouchdownImpulse => {
            (r.core_mass_kg + f64::from(r.legs) * r.leg_mass_kg) * need_speed
        }
        CheckKind::ActuatorForceLimit => forces.max_actuator_force_n.unwrap_or(1.0),
        CheckKind::ActuatorSpeedLimit => forces.max_actuator_speed_mps.unwrap_or(1.0),
    };
    if s.is_finite() && s > 0.0 { s } else { 1.0 }
}

/// G with r1-dot(start of Phase I) = G r1-dot(end of Phase I) when the next Phase I starts
/// at the rate the touchdown leaves, with massless legs: both reset maps are linear in the
/// rates, and Phase II returns to the braking height with the braking beta-dot (see
/// [`crate::design::periodic`]). With leg mass (`robot.leg_mass_kg` > 0) there is no such
/// gain (Phase II is not conservative and the free legs' plans depend on the timing): the
/// optimiser's `periodic` first knot is then the fixed point of the whole robot's steady
/// touchdown ([`crate::design::periodic::touchdown_fixed_point`]), from G's value as the
/// first guess.
pub fn touchdown_rate_gain(model: &Model) -> f64 {
    let p1 = &model.phase_one;
    let g = &model.geometry;
    let end_probe = p1.state_from_extension(g.max_extension_m, 1.0, 0.0);
    let gain_brake = braking(model.gait.impact_model, p1, &end_probe, model.mass).rate_after;
    let td = touchdown(model.gait.impact_model, p1, 1.0, model.mass);
    let gain_touch = p1.extension_per_theta(g.theta0_rad) * td.rate_after;
    gain_touch * gain_brake
}

/// One check of an evaluated design.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CheckMargin {
    /// The check (serialised as its name).
    #[serde(rename = "name")]
    pub kind: CheckKind,
    /// Whether the verdict's check passes.
    pub ok: bool,
    /// Signed margin [unit].
    pub margin: f64,
    /// Unit of the margin.
    pub unit: &'static str,
    /// Least margin asked for (0 unless an extra margin applies) [unit].
    pub required: f64,
    /// Normalising scale [unit] ([`check_scale`]).
    pub scale: f64,
    /// (margin - required) / scale [-]: >= 0 satisfies the constraint.
    pub normalised: f64,
}

/// One evaluated design.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Evaluation {
    /// The design summary (as `sweep` reports it).
    pub summary: DesignSummary,
    /// Every check of the verdict.
    pub checks: Vec<CheckMargin>,
    /// The verdict passes and every margin meets its required extra.
    pub feasible: bool,
    /// Smallest normalised margin.
    pub robustness: f64,
}

impl Evaluation {
    /// The checks that fail (verdict or extra margin).
    pub fn failing(&self) -> impl Iterator<Item = &CheckMargin> {
        self.checks.iter().filter(|c| !c.ok || c.normalised < 0.0)
    }
}

/// Evaluates `design` with every check and the extra `margins` (the summary evaluation of
/// the pipeline: no output samples).
pub fn evaluate(design: &Design, margins: &Margins) -> Result<Evaluation, ParamError> {
    evaluate_with(design, margins, &mut Workspace::default())
}

/// [`evaluate`] with a caller-owned workspace (one per worker).
pub fn evaluate_with(
    design: &Design,
    margins: &Margins,
    ws: &mut Workspace,
) -> Result<Evaluation, ParamError> {
    let model = Model::new(&design.robot, &design.gait)?;
    let (verdict, _) = evaluate_run(
        &model,
        &design.simulation,
        Some(&design.forces),
        &RunOptions::default(),
        ws,
    )?;
    let summary = DesignSummary::from_verdict(&verdict);
    let need = verdict.statics.speed_needed_mps;
    let checks: Vec<CheckMargin> = verdict
        .values()
        .map(|c| {
            let required = margins.required(c.kind, need);
            let scale = check_scale(c.kind, &model, &design.forces, need);
            CheckMargin {
                kind: c.kind,
                ok: c.ok,
                margin: c.margin,
                unit: c.kind.unit(),
                required,
                scale,
                normalised: (c.margin - required) / scale,
            }
        })
        .collect();
    let robustness = checks
        .iter()
        .map(|c| c.normalised)
        .filter(|v| !v.is_nan())
        .fold(f64::INFINITY, f64::min);
    let feasible = verdict.feasible() && checks.iter().all(|c| c.normalised >= 0.0);
    Ok(Evaluation {
        summary,
        checks,
        feasible,
        robustness,
    })
}

/// A free numeric config key and its bounds.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FreeKey {
    /// Dotted config key, e.g. `gait.theta0_deg`.
    pub key: String,
    /// Lower bound.
    pub lower: f64,
    /// Upper bound (> lower).
    pub upper: f64,
    /// Where the runs start (the base config's value); `None` or outside the bounds: the
    /// nearest bound, or the middle when `None`.
    pub start: Option<f64>,
}

/// A level an objective must reach (the epsilon constraint of a Pareto front).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ObjectiveBound {
    /// The constrained objective.
    pub objective: Objective,
    /// It must be at least (maximised objectives) or at most (minimised) this value.
    pub level: f64,
}

/// Settings of one optimisation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Options {
    /// What to optimise.
    pub objective: Objective,
    /// Knots K of the spline profile, 1..=[`MAX_KNOTS`] (1: constant rate).
    pub knots: usize,
    /// Bounds of every knot rate [m/s], 0 < lower < upper.
    pub rate_bounds: (f64, f64),
    /// Free config keys with bounds.
    pub free: Vec<FreeKey>,
    /// Extra margins.
    pub margins: Margins,
    /// First knot = the rate the touchdown leaves (no speed jump at touchdown); K >= 2.
    pub periodic: bool,
    /// COBYLA runs from different starts (>= 1).
    pub starts: usize,
    /// Most design evaluations of one COBYLA run.
    pub max_evaluations: usize,
    /// Seed of the start perturbations.
    pub seed: u64,
    /// Optional epsilon constraint on another objective.
    pub bound: Option<ObjectiveBound>,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            objective: Objective::AverageSpeed,
            knots: 4,
            rate_bounds: (0.01, 3.0),
            free: Vec::new(),
            margins: Margins::default(),
            periodic: false,
            starts: 8,
            max_evaluations: 400,
            seed: 1,
            bound: None,
        }
    }
}

/// A decision variable at the optimum.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Variable {
    /// `gait.profile.rates_mps[i]` or a free key.
    pub name: String,
    /// Value.
    pub value: f64,
    /// Lower bound (`None` for a knot set by `periodic`).
    pub lower: Option<f64>,
    /// Upper bound.
    pub upper: Option<f64>,
}

/// A design and what it scores.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Candidate {
    /// The design (its profile a spline of the problem's knots, or constant rate).
    pub design: Design,
    /// The objective value [its unit] (`None` where undefined).
    pub value: Option<f64>,
    /// The decision variables.
    pub variables: Vec<Variable>,
    /// Its evaluation.
    pub evaluation: Evaluation,
}

/// What one COBYLA run did.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StartRecord {
    /// `constant_rate` (stage 1) or `spline`.
    pub stage: String,
    /// Start index within its stage.
    pub index: usize,
    /// COBYLA's design evaluations (one per iteration).
    pub evaluations: u64,
    /// How COBYLA stopped.
    pub status: String,
    /// Best feasible objective value found by this run.
    pub best_value: Option<f64>,
}

/// The result of [`optimize`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Optimum {
    /// The settings.
    pub options: Options,
    /// Whether a feasible design was found.
    pub feasible: bool,
    /// The best feasible design, or (if none) the least infeasible one (largest
    /// robustness).
    pub best: Candidate,
    /// The best constant-rate design (stage 1), if any is feasible.
    pub constant_rate: Option<Candidate>,
    /// best - constant-rate objective value, in the sense of the objective (> 0 better).
    pub improvement: Option<f64>,
    /// improvement / |constant-rate value|.
    pub relative_improvement: Option<f64>,
    /// Every design evaluation (scan and all runs).
    pub evaluations: u64,
    /// The COBYLA runs.
    pub runs: Vec<StartRecord>,
}

/// Checks the options and the free keys (each set at both bounds on the base design and
/// built into a model), so a bad key or range is one clear error before any run.
pub fn validate(base: &Design, opts: &Options, set_key: &KeySetter) -> Result<(), ParamError> {
    if !(1..=MAX_KNOTS).contains(&opts.knots) {
        return Err(ParamError::new(
            "knots",
            opts.knots,
            format!("must be in 1..={MAX_KNOTS}"),
        ));
    }
    let (lo, hi) = opts.rate_bounds;
    if !(lo.is_finite() && hi.is_finite() && lo > 0.0 && hi > lo) {
        return Err(ParamError::new(
            "rate_bounds",
            format!("{lo}:{hi}"),
            "must satisfy 0 < LO < HI (finite, m/s)",
        ));
    }
    if opts.periodic && opts.knots < 2 {
        return Err(ParamError::new(
            "knots",
            opts.knots,
            "must be >= 2 with periodic (the first knot is set by the touchdown)",
        ));
    }
    if opts.starts == 0 || opts.starts > 1000 {
        return Err(ParamError::new(
            "starts",
            opts.starts,
            "must be in 1..=1000",
        ));
    }
    if opts.max_evaluations < 10 || opts.max_evaluations > 1_000_000 {
        return Err(ParamError::new(
            "max_evaluations",
            opts.max_evaluations,
            "must be in 10..=1000000",
        ));
    }
    opts.margins.validate()?;
    for (kind, _) in &opts.margins.checks {
        let name = kind.name();
        let limit_missing = (*kind == CheckKind::ActuatorForceLimit
            && base.forces.max_actuator_force_n.is_none())
            || (*kind == CheckKind::ActuatorSpeedLimit
                && base.forces.max_actuator_speed_mps.is_none());
        if limit_missing {
            return Err(ParamError::new(
                "margin",
                name,
                "is not part of this config's verdict (set the limit in [forces])",
            ));
        }
    }
    if let Some(b) = opts.bound
        && !b.level.is_finite()
    {
        return Err(ParamError::new("bound.level", b.level, "must be finite"));
    }
    base.simulation.validate()?;
    base.forces.validate()?;
    Model::new(&base.robot, &base.gait)?;
    for (i, f) in opts.free.iter().enumerate() {
        let field = format!("free.{}", f.key);
        if opts.free[..i].iter().any(|g| g.key == f.key) {
            return Err(ParamError::new(&field, &f.key, "is given twice"));
        }
        if f.key.starts_with("gait.profile") || f.key.starts_with("simulation.") {
            return Err(ParamError::new(
                &field,
                &f.key,
                "cannot be free: the profile is the spline's knots, and run parameters are not design keys",
            ));
        }
        if !(f.lower.is_finite() && f.upper.is_finite() && f.lower < f.upper) {
            return Err(ParamError::new(
                &field,
                format!("{}:{}", f.lower, f.upper),
                "bounds must be finite numbers with LO < HI",
            ));
        }
        for v in [f.lower, f.upper] {
            let mut d = base.clone();
            set_key(&mut d, &f.key, v).map_err(|e| ParamError::new(&field, v, e))?;
            Model::new(&d.robot, &d.gait).map_err(|e| {
                ParamError::new(&field, v, format!("the bound gives an invalid design: {e}"))
            })?;
            d.forces
                .validate()
                .map_err(|e| ParamError::new(&field, v, format!("invalid design: {e}")))?;
        }
    }
    Ok(())
}

/// The decision-vector layout of one problem.
struct Problem<'a> {
    base: Design,
    opts: &'a Options,
    knots: usize,
    set_key: &'a KeySetter<'a>,
    /// The constraints: the checks of the verdict.
    names: Vec<CheckKind>,
    epigraph: bool,
    /// Objective normalisation.
    obj_scale: f64,
    bound_scale: f64,
    counter: &'a AtomicU64,
    progress: &'a (dyn Fn(u64) + Sync),
}

/// Epigraph level bounds of the robustness objective (normalised margins).
const T_RANGE: (f64, f64) = (-2.0, 2.0);

impl Problem<'_> {
    fn free_knots(&self) -> usize {
        if self.opts.periodic {
            self.knots - 1
        } else {
            self.knots
        }
    }

    fn dim(&self) -> usize {
        self.free_knots() + self.opts.free.len() + usize::from(self.epigraph)
    }

    fn rate_of(&self, z: f64) -> f64 {
        let (lo, hi) = self.opts.rate_bounds;
        lo * (hi / lo).powf(z.clamp(0.0, 1.0))
    }

    fn z_of_rate(&self, v: f64) -> f64 {
        let (lo, hi) = self.opts.rate_bounds;
        ((v / lo).ln() / (hi / lo).ln()).clamp(0.0, 1.0)
    }

    fn free_value(&self, i: usize, z: f64) -> f64 {
        let f = &self.opts.free[i];
        f.lower + (f.upper - f.lower) * z.clamp(0.0, 1.0)
    }

    /// The design and variables of decision vector `z`.
    fn decode(&self, z: &[f64]) -> Result<(Design, Vec<Variable>), String> {
        let mut d = self.base.clone();
        let mut vars = Vec::new();
        let nk = self.free_knots();
        for (i, f) in self.opts.free.iter().enumerate() {
            let v = self.free_value(i, z[nk + i]);
            (self.set_key)(&mut d, &f.key, v)?;
            vars.push(Variable {
                name: f.key.clone(),
                value: v,
                lower: Some(f.lower),
                upper: Some(f.upper),
            });
        }
        let mut rates: Vec<f64> = z[..nk].iter().map(|&x| self.rate_of(x)).collect();
        if self.opts.periodic {
            let model = Model::new(&d.robot, &d.gait).map_err(|e| e.to_string())?;
            let g = touchdown_rate_gain(&model);
            rates.insert(0, g * rates[nk - 1]);
            if d.robot.leg_mass_kg > 0.0 {
                // The whole robot's maps on the steady cycle: the first knot is the fixed
                // point of the rate its touchdown leaves (the massless value the guess).
                let rest = rates[1..].to_vec();
                let gait = d.gait.clone();
                let make = |s: f64| {
                    let mut g = gait.clone();
                    let mut r = vec![s];
                    r.extend_from_slice(&rest);
                    g.profile = Profile::Spline { rates_mps: r };
                    g
                };
                let (s, ..) =
                    touchdown_fixed_point(&d.robot, rates[0], make).map_err(|e| e.to_string())?;
                rates[0] = s;
            }
        }
        let (lo, hi) = self.opts.rate_bounds;
        let knot_vars: Vec<Variable> = rates
            .iter()
            .enumerate()
            .map(|(i, &v)| {
                let derived = self.opts.periodic && i == 0;
                Variable {
                    name: format!("gait.profile.rates_mps[{i}]"),
                    value: v,
                    lower: (!derived).then_some(lo),
                    upper: (!derived).then_some(hi),
                }
            })
            .collect();
        d.gait.profile = if self.knots == 1 {
            Profile::ConstantRate { rate_mps: rates[0] }
        } else {
            Profile::Spline { rates_mps: rates }
        };
        vars.splice(0..0, knot_vars);
        Ok((d, vars))
    }

    fn evaluate(&self, z: &[f64], ws: &mut Workspace) -> Option<Candidate> {
        let n = self.counter.fetch_add(1, Ordering::Relaxed) + 1;
        (self.progress)(n);
        let (design, variables) = self.decode(z).ok()?;
        let evaluation = evaluate_with(&design, &self.opts.margins, ws).ok()?;
        let value = self.opts.objective.of(&evaluation);
        Some(Candidate {
            design,
            value,
            variables,
            evaluation,
        })
    }

    /// Whether a candidate is feasible for this problem (verdict, margins, bound).
    fn admissible(&self, c: &Candidate) -> bool {
        c.evaluation.feasible && c.value.is_some() && self.bound_slack(c).is_none_or(|s| s >= 0.0)
    }

    /// The epsilon constraint's normalised slack (`None` without a bound; -1 where the
    /// bounded objective is undefined).
    fn bound_slack(&self, c: &Candidate) -> Option<f64> {
        let b = self.opts.bound?;
        Some(match b.objective.of(&c.evaluation) {
            Some(v) if b.objective.maximise() => (v - b.level) / self.bound_scale,
            Some(v) => (b.level - v) / self.bound_scale,
            None => -1.0,
        })
    }

    /// The constraint values c_j >= 0 of a candidate (or of a failed evaluation).
    fn constraints(&self, c: Option<&Candidate>, t: f64) -> Vec<f64> {
        let mut out = Vec::with_capacity(self.names.len() + 1);
        let Some(c) = c else {
            out.resize(
                self.names.len() + usize::from(self.opts.bound.is_some()),
                -1.0,
            );
            return out;
        };
        let e = &c.evaluation;
        let started = e.summary.status != Status::NotStarted;
        let worst = e.robustness.min(-1e-3);
        for name in &self.names {
            let v = match e.checks.iter().find(|m| m.kind == *name) {
                Some(m) if m.normalised.is_finite() => {
                    // A check that fails at margin 0 (strict) must be pushed past it.
                    if !m.ok && m.normalised >= 0.0 {
                        -1e-9
                    } else {
                        m.normalised
                    }
                }
                Some(_) => -1.0,
                // Absent: not applicable to a started run; unknown for one that did not
                // start (as bad as its failing check).
                None if started => 1.0,
                None => worst,
            };
            out.push(v - t);
        }
        if let Some(s) = self.bound_slack(c) {
            out.push(s);
        }
        out
    }
}

/// What a run tracks: the best admissible candidate, the least infeasible one, evaluations.
#[derive(Default)]
struct Tracker {
    best: Option<Candidate>,
    /// Decision vector of `best`.
    best_z: Vec<f64>,
    least_bad: Option<(f64, Candidate)>,
    evaluations: u64,
    /// The last evaluation, by its decision vector's bits.
    cache: Option<(Vec<u64>, f64, Vec<f64>)>,
    /// Worst normalised objective seen (the stand-in where the objective is undefined).
    worst: f64,
}

impl Tracker {
    fn offer(&mut self, p: &Problem, c: &Candidate, z: &[f64]) {
        let obj = p.opts.objective;
        if p.admissible(c) {
            let v = c.value.unwrap_or(f64::NAN);
            let better = match &self.best {
                None => true,
                Some(b) => obj.better(v, b.value.unwrap_or(f64::NAN)),
            };
            if better {
                self.best = Some(c.clone());
                self.best_z = z.to_vec();
            }
        }
        let bad = c
            .evaluation
            .robustness
            .min(p.bound_slack(c).unwrap_or(f64::INFINITY));
        if self.least_bad.as_ref().is_none_or(|(b, _)| bad > *b) {
            self.least_bad = Some((bad, c.clone()));
        }
    }
}

/// One constraint function as COBYLA takes it.
type ConstraintFn<'a> = dyn Fn(&[f64], &mut ()) -> f64 + 'a;

/// One COBYLA run from `z0`; returns its tracker and how it stopped.
fn run_cobyla(
    p: &Problem,
    tracker: Tracker,
    z0: &[f64],
    rho: Vec<f64>,
    max_evaluations: usize,
) -> (Tracker, String) {
    let n = p.dim();
    let tracker = RefCell::new(tracker);
    let workspace = RefCell::new(Workspace::default());
    let eval_at = |z: &[f64]| -> (f64, Vec<f64>) {
        let key: Vec<u64> = z.iter().map(|v| v.to_bits()).collect();
        if let Some((k, f, c)) = &tracker.borrow().cache
            && *k == key
        {
            return (*f, c.clone());
        }
        let t = if p.epigraph {
            T_RANGE.0 + (T_RANGE.1 - T_RANGE.0) * z[n - 1].clamp(0.0, 1.0)
        } else {
            0.0
        };
        let cand = p.evaluate(z, &mut workspace.borrow_mut());
        let mut tr = tracker.borrow_mut();
        tr.evaluations += 1;
        if let Some(c) = &cand {
            tr.offer(p, c, z);
        }
        let cons = p.constraints(cand.as_ref(), t);
        let f = if p.epigraph {
            -t
        } else {
            let sign = if p.opts.objective.maximise() {
                -1.0
            } else {
                1.0
            };
            match cand.as_ref().and_then(|c| c.value) {
                Some(v) => {
                    let f = sign * v / p.obj_scale;
                    tr.worst = tr.worst.max(f);
                    f
                }
                None => tr.worst,
            }
        };
        tr.cache = Some((key, f, cons.clone()));
        (f, cons)
    };
    let objective = |z: &[f64], _: &mut ()| eval_at(z).0;
    let m = p.names.len() + usize::from(p.opts.bound.is_some());
    let cons_fns: Vec<Box<ConstraintFn>> = (0..m)
        .map(|j| {
            let e = &eval_at;
            Box::new(move |z: &[f64], _: &mut ()| e(z).1[j]) as Box<ConstraintFn>
        })
        .collect();
    let cons: Vec<&dyn cobyla::Func<()>> = cons_fns
        .iter()
        .map(|f| f as &dyn cobyla::Func<()>)
        .collect();
    let bounds = vec![(0.0, 1.0); n];
    let stop = cobyla::StopTols {
        xtol_abs: vec![1e-7; n],
        ..cobyla::StopTols::default()
    };
    let status = match cobyla::minimize(
        objective,
        z0,
        &bounds,
        &cons,
        (),
        max_evaluations,
        cobyla::RhoBeg::Set(rho),
        Some(stop),
    ) {
        Ok((s, _, _)) => format!("{s:?}"),
        Err((s, _, _)) => format!("{s:?}"),
    };
    drop(cons);
    drop(cons_fns);
    (tracker.into_inner(), status)
}

/// Initial COBYLA steps in the normalised variables: 5 % of a knot rate, 5 % of a free
/// key's range, 0.02 of the epigraph level's range.
fn initial_steps(p: &Problem) -> Vec<f64> {
    let (lo, hi) = p.opts.rate_bounds;
    let mut rho = vec![1.05f64.ln() / (hi / lo).ln(); p.free_knots()];
    rho.resize(rho.len() + p.opts.free.len(), 0.05);
    if p.epigraph {
        rho.push(0.02);
    }
    rho
}

/// One start: a COBYLA run from `z0` and, when it found a feasible design, a second run
/// from that design with a fifth of the initial steps (COBYLA's linear models stall at the
/// kinks of the margins, where the worst instant of a check moves; a restart rebuilds them).
fn run_start(p: &Problem, z0: &[f64]) -> (Tracker, String) {
    let rho = initial_steps(p);
    let tracker = Tracker {
        worst: 1.0,
        ..Tracker::default()
    };
    let (tracker, status) = run_cobyla(p, tracker, z0, rho.clone(), p.opts.max_evaluations);
    if tracker.best.is_none() {
        return (tracker, status);
    }
    let z = tracker.best_z.clone();
    let small: Vec<f64> = rho.iter().map(|r| r / 5.0).collect();
    let (tracker, polish) = run_cobyla(p, tracker, &z, small, p.opts.max_evaluations / 2);
    (tracker, format!("{status}, then {polish}"))
}

/// SplitMix64: deterministic numbers in [-1, 1).
fn perturbations(seed: u64, count: usize) -> Vec<f64> {
    let mut x = seed;
    (0..count)
        .map(|_| {
            x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
            let mut z = x;
            z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
            z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
            2.0 * (((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64) - 1.0
        })
        .collect()
}

fn better_candidate(obj: Objective, a: &Option<Candidate>, b: &Candidate) -> bool {
    match a {
        None => true,
        Some(a) => obj.better(b.value.unwrap_or(f64::NAN), a.value.unwrap_or(f64::NAN)),
    }
}

/// Runs the optimisation (see the module docs). `set_key` applies the free keys;
/// `progress` is called with the number of design evaluations so far (from any thread).
pub fn optimize(
    base: &Design,
    opts: &Options,
    set_key: &KeySetter,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<Optimum, ParamError> {
    validate(base, opts, set_key)?;
    let counter = AtomicU64::new(0);
    let names: Vec<CheckKind> = CheckKind::ALL
        .into_iter()
        .filter(|k| match k {
            CheckKind::ActuatorForceLimit => base.forces.max_actuator_force_n.is_some(),
            CheckKind::ActuatorSpeedLimit => base.forces.max_actuator_speed_mps.is_some(),
            _ => true,
        })
        .collect();
    // Start of the free keys: their base values, inside the bounds.
    let mut start_design = base.clone();
    let mut free_z = Vec::with_capacity(opts.free.len());
    for f in &opts.free {
        let z = f.start.map_or(0.5, |v| {
            ((v - f.lower) / (f.upper - f.lower)).clamp(0.0, 1.0)
        });
        let v = f.lower + (f.upper - f.lower) * z;
        set_key(&mut start_design, &f.key, v).map_err(|e| ParamError::new(&f.key, v, e))?;
        free_z.push(z);
    }
    let bound_scale = opts.bound.map_or(1.0, |b| b.level.abs().max(1e-9));
    let objective = opts.objective;
    let mut runs = Vec::new();

    // Stage 1: the constant-rate family.
    let constant_opts = Options {
        knots: 1,
        periodic: false,
        ..opts.clone()
    };
    let mut stage1 = Problem {
        base: base.clone(),
        opts: &constant_opts,
        knots: 1,
        set_key,
        names: names.clone(),
        epigraph: objective == Objective::Robustness,
        obj_scale: 1.0,
        bound_scale,
        counter: &counter,
        progress,
    };
    let (lo, hi) = opts.rate_bounds;
    let scan: Vec<(Vec<f64>, Option<Candidate>)> = (0..CONSTANT_SCAN_POINTS)
        .into_par_iter()
        .map_init(Workspace::default, |ws, i| {
            let mut z = vec![i as f64 / (CONSTANT_SCAN_POINTS - 1) as f64];
            z.extend_from_slice(&free_z);
            if stage1.epigraph {
                z.push(1.0);
            }
            let c = stage1.evaluate(&z, ws);
            (z, c)
        })
        .collect();
    let mut scan_tracker = Tracker::default();
    let mut scan_best_i = None;
    let mut scan_least_bad = (f64::NEG_INFINITY, 0usize);
    for (i, (z, c)) in scan.iter().enumerate() {
        if let Some(c) = c {
            let before = scan_tracker.best.as_ref().map(|b| b.value);
            scan_tracker.offer(&stage1, c, z);
            if scan_tracker.best.as_ref().map(|b| b.value) != before {
                scan_best_i = Some(i);
            }
            let bad = c
                .evaluation
                .robustness
                .min(stage1.bound_slack(c).unwrap_or(f64::INFINITY));
            if bad > scan_least_bad.0 {
                scan_least_bad = (bad, i);
            }
        }
    }
    let i0 = scan_best_i.unwrap_or(scan_least_bad.1);
    let mut z0 = vec![i0 as f64 / (CONSTANT_SCAN_POINTS - 1) as f64];
    z0.extend_from_slice(&free_z);
    if let Some(c) = scan_tracker.best.as_ref().and_then(|c| c.value) {
        stage1.obj_scale = c.abs().max(1e-12);
    }
    if stage1.epigraph {
        let r = scan[i0].1.as_ref().map_or(0.0, |c| c.evaluation.robustness);
        z0.push(
            ((r.clamp(T_RANGE.0, T_RANGE.1) - T_RANGE.0) / (T_RANGE.1 - T_RANGE.0)).clamp(0.0, 1.0),
        );
    }
    let (tr1, status1) = run_start(&stage1, &z0);
    runs.push(StartRecord {
        stage: "constant_rate".into(),
        index: 0,
        evaluations: tr1.evaluations,
        status: status1,
        best_value: tr1.best.as_ref().and_then(|c| c.value),
    });
    let mut constant = scan_tracker.best.clone();
    if let Some(c) = &tr1.best
        && better_candidate(objective, &constant, c)
    {
        constant = Some(c.clone());
    }
    let mut least_bad = [scan_tracker.least_bad.take(), tr1.least_bad]
        .into_iter()
        .flatten()
        .fold(None::<(f64, Candidate)>, |acc, (b, c)| match acc {
            Some((a, _)) if a >= b => acc,
            _ => Some((b, c)),
        });

    // Stage 2: the spline, from the best constant-rate design and perturbations of it.
    let mut best = constant.clone();
    if opts.knots >= 2 {
        let reference = constant
            .as_ref()
            .or(least_bad.as_ref().map(|(_, c)| c))
            .cloned();
        let (r_star, free_star) = match &reference {
            Some(c) => (
                c.variables[0].value,
                c.variables[1..]
                    .iter()
                    .zip(&opts.free)
                    .map(|(v, f)| (v.value - f.lower) / (f.upper - f.lower))
                    .collect::<Vec<f64>>(),
            ),
            None => ((lo * hi).sqrt(), free_z.clone()),
        };
        let mut stage2 = Problem {
            base: base.clone(),
            opts,
            knots: opts.knots,
            set_key,
            names: names.clone(),
            epigraph: objective == Objective::Robustness,
            obj_scale: constant
                .as_ref()
                .and_then(|c| c.value)
                .map_or(stage1.obj_scale, |v| v.abs().max(1e-12)),
            bound_scale,
            counter: &counter,
            progress,
        };
        stage2.obj_scale = stage2.obj_scale.max(1e-12);
        let nk = stage2.free_knots();
        let zr = stage2.z_of_rate(r_star);
        let log_span = (hi / lo).ln();
        let first_free_knot = opts.knots - nk;
        let starts: Vec<Vec<f64>> = (0..opts.starts)
            .map(|s| {
                let u = perturbations(
                    opts.seed
                        .wrapping_mul(0x1000_0000_01B3)
                        .wrapping_add(s as u64),
                    nk + opts.free.len(),
                );
                // Start 0: the best constant rate. Odd starts: rates falling linearly to it
                // at the end of Phase I, by 10 %, 20 %, ... at the start (the end rate is
                // what the braking and the front contact's unloading bound). Even starts:
                // random perturbations of the constant rate (8 % in rate, 3 % of each free
                // key's range).
                let mut z: Vec<f64> = (0..nk)
                    .map(|i| {
                        let tau = (first_free_knot + i) as f64 / (opts.knots - 1) as f64;
                        let dz = match s {
                            0 => 0.0,
                            s if s % 2 == 1 => {
                                (1.0 + 0.1 * s.div_ceil(2) as f64 * (1.0 - tau)).ln() / log_span
                            }
                            _ => 0.08 * u[i] / log_span,
                        };
                        (zr + dz).clamp(0.0, 1.0)
                    })
                    .collect();
                let amp = if s == 0 || s % 2 == 1 { 0.0 } else { 0.03 };
                z.extend(
                    free_star
                        .iter()
                        .enumerate()
                        .map(|(i, &f)| (f + amp * u[nk + i]).clamp(0.0, 1.0)),
                );
                if stage2.epigraph {
                    let r = reference.as_ref().map_or(0.0, |c| c.evaluation.robustness);
                    z.push(
                        ((r.clamp(T_RANGE.0, T_RANGE.1) - T_RANGE.0) / (T_RANGE.1 - T_RANGE.0))
                            .clamp(0.0, 1.0)
                            - if s == 0 { 0.0 } else { 0.05 },
                    );
                }
                z
            })
            .collect();
        let results: Vec<(Tracker, String)> =
            starts.par_iter().map(|z| run_start(&stage2, z)).collect();
        for (s, (tr, status)) in results.into_iter().enumerate() {
            runs.push(StartRecord {
                stage: "spline".into(),
                index: s,
                evaluations: tr.evaluations,
                status,
                best_value: tr.best.as_ref().and_then(|c| c.value),
            });
            if let Some(c) = tr.best
                && better_candidate(objective, &best, &c)
            {
                best = Some(c);
            }
            if let Some((b, c)) = tr.least_bad
                && least_bad.as_ref().is_none_or(|(a, _)| b > *a)
            {
                least_bad = Some((b, c));
            }
        }
    }
    let evaluations = counter.load(Ordering::Relaxed);
    let (feasible, best) = match best {
        Some(b) => (true, b),
        None => match least_bad {
            Some((_, c)) => (false, c),
            None => {
                return Err(ParamError::new(
                    "design",
                    "every evaluation",
                    "no design could be evaluated (every decision vector gave an invalid config)",
                ));
            }
        },
    };
    let (improvement, relative) = match (&constant, feasible) {
        (Some(c), true) => {
            let (b, k) = (best.value.unwrap_or(f64::NAN), c.value.unwrap_or(f64::NAN));
            let d = if objective.maximise() { b - k } else { k - b };
            (Some(d), (k != 0.0).then(|| d / k.abs()))
        }
        _ => (None, None),
    };
    Ok(Optimum {
        options: opts.clone(),
        feasible,
        best,
        constant_rate: constant,
        improvement,
        relative_improvement: relative,
        evaluations,
        runs,
    })
}

/// One point of a Pareto front.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ParetoPoint {
    /// First objective's value.
    pub first: f64,
    /// Second objective's value.
    pub second: f64,
    /// The design.
    pub candidate: Candidate,
}

/// The trade-off front between two objectives.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ParetoFront {
    /// First objective (the swept constraint).
    pub first: Objective,
    /// Second objective (optimised at each level).
    pub second: Objective,
    /// Feasible, mutually non-dominated designs, in increasing order of the first objective.
    pub points: Vec<ParetoPoint>,
    /// Every design evaluation.
    pub evaluations: u64,
}

/// The Pareto front of `first` and `second` by the epsilon-constraint method: the two
/// single-objective optima give the range of `first`; at `points` levels evenly spaced over
/// it, `second` is optimised subject to `first` reaching the level. Every point is a
/// feasible design (infeasible or dominated results are dropped).
pub fn pareto(
    base: &Design,
    opts: &Options,
    first: Objective,
    second: Objective,
    points: usize,
    set_key: &KeySetter,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<ParetoFront, ParamError> {
    if first == second {
        return Err(ParamError::new(
            "pareto",
            format!("{} vs {}", first.name(), second.name()),
            "needs two different objectives",
        ));
    }
    if !(2..=100).contains(&points) {
        return Err(ParamError::new(
            "pareto.points",
            points,
            "must be in 2..=100",
        ));
    }
    let done = AtomicU64::new(0);
    let offset = AtomicU64::new(0);
    let report = |n: u64| progress(offset.load(Ordering::Relaxed) + n);
    let run = |objective: Objective, bound: Option<ObjectiveBound>| {
        let o = Options {
            objective,
            bound,
            ..opts.clone()
        };
        let r = optimize(base, &o, set_key, &report);
        if let Ok(r) = &r {
            offset.fetch_add(r.evaluations, Ordering::Relaxed);
            done.fetch_add(r.evaluations, Ordering::Relaxed);
        }
        r
    };
    let a = run(first, None)?;
    let b = run(second, None)?;
    if !(a.feasible && b.feasible) {
        return Err(ParamError::new(
            "pareto",
            "front",
            "no feasible design found: there is no front (run without --pareto for the least infeasible design)",
        ));
    }
    let value = |c: &Candidate, o: Objective| o.of(&c.evaluation);
    let (a1, b1) = (
        value(&a.best, first).unwrap_or(f64::NAN),
        value(&b.best, first).unwrap_or(f64::NAN),
    );
    let mut cands = vec![a.best.clone(), b.best.clone()];
    for j in 1..points - 1 {
        let level = b1 + (a1 - b1) * j as f64 / (points - 1) as f64;
        let r = run(
            second,
            Some(ObjectiveBound {
                objective: first,
                level,
            }),
        )?;
        if r.feasible {
            cands.push(r.best);
        }
    }
    let mut pts: Vec<ParetoPoint> = cands
        .into_iter()
        .filter_map(|c| {
            Some(ParetoPoint {
                first: value(&c, first)?,
                second: value(&c, second)?,
                candidate: c,
            })
        })
        .collect();
    let dominated = |p: &ParetoPoint, q: &ParetoPoint| {
        let ge1 = !first.better(p.first, q.first);
        let ge2 = !second.better(p.second, q.second);
        let gt = first.better(q.first, p.first) || second.better(q.second, p.second);
        ge1 && ge2 && gt
    };
    let keep: Vec<bool> = pts
        .iter()
        .map(|p| !pts.iter().any(|q| dominated(p, q)))
        .collect();
    let mut k = keep.iter();
    pts.retain(|_| *k.next().unwrap_or(&false));
    pts.sort_by(|p, q| {
        p.first
            .total_cmp(&q.first)
            .then(p.second.total_cmp(&q.second))
    });
    pts.dedup_by(|p, q| p.first == q.first && p.second == q.second);
    Ok(ParetoFront {
        first,
        second,
        points: pts,
        evaluations: done.load(Ordering::Relaxed),
    })
}
