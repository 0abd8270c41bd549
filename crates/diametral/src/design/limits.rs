//! Feasibility limits of the Phase I actuation: every range of the profile's parameter (the
//! rate for `constant_rate`) over which a design passes every check, each bound with the
//! check that sets it.
//!
//! The search cannot miss a window between its scan points, because every check's margin is
//! a continuous function of the parameter:
//!
//! 1. The parameter is scanned on a geometric grid (`scan_points` values from `lo` to `hi`),
//!    and each scan point records the verdict and the signed margin of every check
//!    ([`Probe`]).
//! 2. A segment between two infeasible points can hold a feasible window only if every check
//!    failing at an end can reach a margin >= 0 inside it. A check that fails at one end and
//!    passes at the other crosses zero there; a check failing at both ends can reach zero
//!    only if its margins allow it under the segment's Lipschitz bound:
//!    max <= (m_a + m_b) / 2 + L (u_b - u_a) / 2 in u = ln(parameter), with L estimated
//!    from the neighbouring scan segments (times a safety factor of 2, never decreasing
//!    as segments are split). Segments that pass this test are split at their geometric
//!    midpoint, recursively, until a feasible point is found or the segment is shorter than
//!    `rel_tol` (relative). The same test on feasible segments finds infeasible gaps (a
//!    passing check that could dip below zero).
//! 3. Every feasible/infeasible transition is bisected to `rel_tol` (relative); the check
//!    that fails just outside a bound is the one that sets it.
//!
//! The work is bounded: the scan, at most `max_evaluations` evaluations in all (the result
//! says whether the search finished within it), and the caller sees the progress.

use serde::{Deserialize, Serialize};

use crate::design::keys::Config;
use crate::error::{ParamError, fmt_num};
use crate::model::gait::Gait;
use crate::model::profile::Profile;

/// One bound of a feasible range.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Bound {
    /// Parameter value at the bound, in the profile's unit.
    pub value: f64,
    /// Name of the check that fails just beyond the bound, or `scan_limit` when nothing
    /// failed up to the end of the scanned range.
    pub check: String,
}

/// One feasible interval of the parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Window {
    /// Least feasible value.
    pub lower: Bound,
    /// Largest feasible value.
    pub upper: Bound,
}

/// The feasible range of one actuation parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Limits {
    /// Dotted config key of the parameter, e.g. `gait.profile.rate_mps`.
    pub parameter: String,
    /// Unit of the parameter.
    pub unit: String,
    /// Least feasible value of the first window.
    pub lower: Bound,
    /// Largest feasible value of the first window.
    pub upper: Bound,
    /// Number of feasible windows (more than one means the feasible set is not an
    /// interval; `lower` and `upper` then describe the first).
    pub intervals: usize,
    /// Every feasible window, in increasing order.
    pub windows: Vec<Window>,
}

/// What one design evaluation says: feasible, or the name of the first failing check.
pub type Verdict = Result<(), String>;

/// One check's margin at one parameter value.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CheckMargin {
    /// The check's name.
    pub name: String,
    /// Signed margin in the check's unit (>= 0 passes, except where the boundary fails).
    pub margin: f64,
    /// Whether it passes.
    pub ok: bool,
}

/// One evaluation of the search: the verdict and every check's margin (empty when the
/// evaluator gives only verdicts; then no window between scan points can be found).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Probe {
    /// Feasible, or the first failing check.
    pub verdict: Verdict,
    /// Every check, in the evaluation's order.
    pub margins: Vec<CheckMargin>,
}

impl Probe {
    /// A probe with a verdict only.
    pub fn verdict_only(verdict: Verdict) -> Self {
        Self {
            verdict,
            margins: Vec::new(),
        }
    }
}

/// The search settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LimitsSearch {
    /// Lower end of the scanned range (> 0).
    pub lo: f64,
    /// Upper end of the scanned range (> lo).
    pub hi: f64,
    /// Geometric scan points (>= 2).
    pub scan_points: usize,
    /// Relative tolerance of each bound and of the window search.
    pub rel_tol: f64,
    /// Most evaluations in all (scan included).
    pub max_evaluations: usize,
}

impl LimitsSearch {
    /// The default search of a profile: 96 points over 0.001..50 m/s for rates, 0.001..500
    /// m/s^2 for accelerations, bounds to 1e-7, at most 2000 evaluations.
    pub fn for_profile(profile: &Profile) -> Self {
        let (_, unit) = parameter_of(profile);
        Self {
            lo: 1e-3,
            hi: if unit == "m/s" { 50.0 } else { 500.0 },
            scan_points: 96,
            rel_tol: 1e-7,
            max_evaluations: 2000,
        }
    }

    fn validate(&self, key: &str) -> Result<(), ParamError> {
        if !(self.lo > 0.0
            && self.hi > self.lo
            && self.hi.is_finite()
            && self.scan_points >= 2
            && self.rel_tol > 0.0
            && self.max_evaluations >= self.scan_points)
        {
            return Err(ParamError::new(
                key,
                format!("[{}, {}]", fmt_num(self.lo), fmt_num(self.hi)),
                "scan range must satisfy 0 < lo < hi (finite), with at least 2 scan points, a tolerance > 0 and an evaluation budget of at least the scan",
            ));
        }
        Ok(())
    }
}

/// The outcome of a search.
#[derive(Debug, Clone, PartialEq)]
pub struct LimitsOutcome {
    /// The windows found, or why none is feasible.
    pub limits: Result<Limits, ParamError>,
    /// Evaluations made.
    pub evaluations: usize,
    /// Whether the search finished within its evaluation budget (if not, a window narrower
    /// than the unexplored segments may be missing).
    pub complete: bool,
}

/// The actuation parameter of a profile: its config key and unit.
pub fn parameter_of(profile: &Profile) -> (&'static str, &'static str) {
    match profile {
        Profile::ConstantRate { .. } => ("gait.profile.rate_mps", "m/s"),
        Profile::ConstantAcceleration { .. } => ("gait.profile.acceleration_mps2", "m/s^2"),
        Profile::Smooth { .. } => ("gait.profile.end_rate_mps", "m/s"),
        // The largest knot, the others scaled with it (the spline's shape kept).
        Profile::Spline { .. } => ("gait.profile.rates_mps", "m/s"),
    }
}

/// The configured value of the actuation parameter of a profile.
pub fn parameter_value(profile: &Profile) -> f64 {
    match *profile {
        Profile::ConstantRate { rate_mps } => rate_mps,
        Profile::ConstantAcceleration {
            acceleration_mps2, ..
        } => acceleration_mps2,
        Profile::Smooth { end_rate_mps, .. } => end_rate_mps,
        Profile::Spline { ref rates_mps } => rates_mps.iter().copied().fold(0.0, f64::max),
    }
}

/// `gait` with its actuation parameter set to `value`.
pub fn with_parameter(gait: &Gait, value: f64) -> Gait {
    let mut g = gait.clone();
    match &mut g.profile {
        Profile::ConstantRate { rate_mps } => *rate_mps = value,
        Profile::ConstantAcceleration {
            acceleration_mps2, ..
        } => *acceleration_mps2 = value,
        Profile::Smooth { end_rate_mps, .. } => *end_rate_mps = value,
        Profile::Spline { rates_mps } => {
            let top = rates_mps.iter().copied().fold(0.0, f64::max);
            for v in rates_mps.iter_mut() {
                *v *= value / top;
            }
        }
    }
    g
}

/// The run parameters of one evaluation of the search: the config's, with at least 2
/// cycles (so the steady cycle after a touchdown is checked) and no samples.
pub fn evaluation_params(config: &Config) -> crate::SimulationParams {
    let mut p = config.simulation.clone();
    p.cycles = p.cycles.max(2);
    p.sample_rate_hz = 0.0;
    p
}

/// Evaluates `config` (with the search's run parameters) for the search: the verdict of
/// the summary evaluation and every check's margin, from one run with its force analysis.
pub fn probe(config: &Config) -> Probe {
    let params = evaluation_params(config);
    let run = config.validate().and_then(|model| {
        crate::pipeline::simulate::simulate_with_forces(&model, &params, &config.forces)
    });
    match run {
        Err(e) => Probe::verdict_only(Err(format!("invalid {}", e.field))),
        Ok((sim, forces)) => {
            let s = crate::DesignSummary::of(&sim, forces.as_ref());
            let verdict = if s.feasible {
                Ok(())
            } else {
                Err(s
                    .first_failed_check
                    .unwrap_or(crate::pipeline::evaluate::NOT_COMPLETED)
                    .to_string())
            };
            Probe {
                verdict,
                margins: sim
                    .checks
                    .iter()
                    .map(|c| CheckMargin {
                        name: c.name().to_string(),
                        margin: c.margin,
                        ok: c.ok,
                    })
                    .collect(),
            }
        }
    }
}

/// The limits of the actuation parameter of `config` (its profile's rate or acceleration)
/// over `search`. `evaluate` evaluates a batch of parameter values (the scan is one batch,
/// so a caller can run it in parallel; use [`probe`] on the config with the value set, or
/// see [`config_limits`]); `progress` is called with the evaluations made so far.
pub fn find_limits(
    gait: &Gait,
    search: &LimitsSearch,
    mut evaluate: impl FnMut(&[f64]) -> Vec<Probe>,
    mut progress: impl FnMut(usize),
) -> LimitsOutcome {
    let (key, unit) = parameter_of(&gait.profile);
    if let Err(e) = search.validate(key) {
        return LimitsOutcome {
            limits: Err(e),
            evaluations: 0,
            complete: true,
        };
    }
    let n = search.scan_points;
    let ratio = (search.hi / search.lo).powf(1.0 / (n - 1) as f64);
    let mut values: Vec<f64> = (0..n).map(|i| search.lo * ratio.powi(i as i32)).collect();
    // The scan ends exactly at hi (not at a rounding of lo * ratio^(n-1)).
    values[n - 1] = search.hi;
    let scan = evaluate(&values);
    assert_eq!(scan.len(), n, "one probe per value");
    let mut s = Search {
        evaluate: &mut evaluate,
        progress: &mut progress,
        evaluations: n,
        budget: search.max_evaluations,
        rel_tol: search.rel_tol,
        complete: true,
    };
    (s.progress)(s.evaluations);
    let points: Vec<(f64, Probe)> = values.into_iter().zip(scan).collect();
    let slopes = scan_slopes(&points);
    // Windows between scan points, found by refining segments whose margins allow one.
    let mut refined: Vec<(f64, Probe)> = Vec::with_capacity(points.len());
    for i in 0..points.len() {
        refined.push(points[i].clone());
        if i + 1 < points.len() {
            let (a, pa) = &points[i];
            let (b, pb) = &points[i + 1];
            if pa.verdict.is_ok() == pb.verdict.is_ok() {
                let lip = local_slopes(&slopes, i);
                s.refine(*a, pa, *b, pb, &lip, &mut refined);
            }
        }
    }
    // Bisect every transition.
    let mut windows: Vec<Window> = Vec::new();
    let mut open: Option<Bound> = None;
    for i in 0..refined.len() {
        let (v, p) = &refined[i];
        match (&open, p.verdict.is_ok()) {
            (None, true) => {
                open = Some(if i == 0 {
                    Bound {
                        value: *v,
                        check: "scan_limit".into(),
                    }
                } else {
                    let (bad, pb) = &refined[i - 1];
                    s.bisect(*v, *bad, pb.verdict.clone().unwrap_err())
                });
            }
            (Some(_), false) => {
                let (good, _) = &refined[i - 1];
                let upper = s.bisect(*good, *v, p.verdict.clone().unwrap_err());
                windows.push(Window {
                    lower: open.take().expect("open window"),
                    upper,
                });
            }
            _ => {}
        }
    }
    if let Some(lower) = open.take() {
        let (v, _) = refined.last().expect("scan points");
        windows.push(Window {
            lower,
            upper: Bound {
                value: *v,
                check: "scan_limit".into(),
            },
        });
    }
    let limits = match windows.first() {
        Some(w) => Ok(Limits {
            parameter: key.to_string(),
            unit: unit.to_string(),
            lower: w.lower.clone(),
            upper: w.upper.clone(),
            intervals: windows.len(),
            windows: windows.clone(),
        }),
        None => Err(ParamError::new(
            key,
            format!("[{}, {}]", fmt_num(search.lo), fmt_num(search.hi)),
            format!(
                "no feasible value in the scanned range; at the ends: {} / {}",
                points[0].1.verdict.clone().err().unwrap_or_default(),
                points[n - 1].1.verdict.clone().err().unwrap_or_default()
            ),
        )),
    };
    LimitsOutcome {
        limits,
        evaluations: s.evaluations,
        complete: s.complete,
    }
}

/// The limits of `config`'s actuation parameter, each evaluation a [`probe`] of the
/// config with the parameter set (run sequentially; `progress` sees the count).
pub fn config_limits(
    config: &Config,
    search: &LimitsSearch,
    progress: impl FnMut(usize),
) -> LimitsOutcome {
    find_limits(
        &config.gait,
        search,
        |values| {
            values
                .iter()
                .map(|&v| {
                    let mut c = config.clone();
                    c.gait = with_parameter(&config.gait, v);
                    probe(&c)
                })
                .collect()
        },
        progress,
    )
}

/// Finds the feasible range of the actuation parameter of `gait` in [lo, hi] (both > 0)
/// from verdicts alone: a scan of `scan_points` geometric points, then each bound bisected
/// to `rel_tol`. Without margins no window between scan points can be found: prefer
/// [`find_limits`] with [`probe`].
pub fn actuation_limits(
    gait: &Gait,
    lo: f64,
    hi: f64,
    scan_points: usize,
    rel_tol: f64,
    evaluate: impl Fn(&Gait) -> Verdict + Sync,
) -> Result<Limits, ParamError> {
    let search = LimitsSearch {
        lo,
        hi,
        scan_points,
        rel_tol,
        max_evaluations: usize::MAX,
    };
    find_limits(
        gait,
        &search,
        |values| {
            values
                .iter()
                .map(|&v| Probe::verdict_only(evaluate(&with_parameter(gait, v))))
                .collect()
        },
        |_| (),
    )
    .limits
}

struct Search<'a, E, P> {
    evaluate: &'a mut E,
    progress: &'a mut P,
    evaluations: usize,
    budget: usize,
    rel_tol: f64,
    complete: bool,
}

/// Safety factor on the estimated Lipschitz constants.
const SAFETY: f64 = 2.0;

impl<E: FnMut(&[f64]) -> Vec<Probe>, P: FnMut(usize)> Search<'_, E, P> {
    fn one(&mut self, v: f64) -> Option<Probe> {
        if self.evaluations >= self.budget {
            self.complete = false;
            return None;
        }
        self.evaluations += 1;
        let p = (self.evaluate)(&[v]).pop().expect("one probe per value");
        (self.progress)(self.evaluations);
        Some(p)
    }

    /// Bisects between a feasible `good` and an infeasible `bad` value (failing `why`).
    fn bisect(&mut self, mut good: f64, mut bad: f64, mut why: String) -> Bound {
        while (good - bad).abs() > self.rel_tol * good.abs() {
            let mid = 0.5 * (good + bad);
            // The bisection is not cut short by the budget: it is at most ~50 steps.
            self.evaluations += 1;
            let p = (self.evaluate)(&[mid]).pop().expect("one probe per value");
            (self.progress)(self.evaluations);
            match p.verdict {
                Ok(()) => good = mid,
                Err(c) => {
                    bad = mid;
                    why = c;
                }
            }
        }
        Bound {
            value: good,
            check: why,
        }
    }

    /// Refines the segment (a, b) whose ends have the same feasibility, pushing every
    /// interior point evaluated (in increasing order) to `out`.
    fn refine(
        &mut self,
        a: f64,
        pa: &Probe,
        b: f64,
        pb: &Probe,
        lip: &[(String, f64)],
        out: &mut Vec<(f64, Probe)>,
    ) {
        let (ua, ub) = (a.ln(), b.ln());
        if ub - ua <= self.rel_tol || !may_change(pa, pb, ub - ua, lip) {
            return;
        }
        let mid = (0.5 * (ua + ub)).exp();
        let Some(pm) = self.one(mid) else { return };
        // The slopes seen on the two halves join the estimate (it never decreases).
        let mut lip2 = lip.to_vec();
        for (x, px, y, py) in [(a, pa, mid, &pm), (mid, &pm, b, pb)] {
            for (name, slope) in slopes_between(x, px, y, py) {
                match lip2.iter_mut().find(|(n, _)| *n == name) {
                    Some((_, l)) => *l = l.max(SAFETY * slope),
                    None => lip2.push((name, SAFETY * slope)),
                }
            }
        }
        let same = pm.verdict.is_ok() == pa.verdict.is_ok();
        if same {
            self.refine(a, pa, mid, &pm, &lip2, out);
        }
        // A half whose ends differ is a transition, bisected later. Points pushed by the
        // right half come after `mid`, so `out` stays sorted.
        let right = pm.clone();
        out.push((mid, pm));
        if same {
            self.refine(mid, &right, b, pb, &lip2, out);
        }
    }
}

/// Whether the feasibility could change inside a segment of width `du` (in ln of the
/// parameter) whose ends `pa`, `pb` have the same feasibility.
fn may_change(pa: &Probe, pb: &Probe, du: f64, lip: &[(String, f64)]) -> bool {
    if pa.margins.is_empty() || pb.margins.is_empty() {
        // No margins: nothing to go by (a verdict-only evaluator, or an invalid design).
        return pa.verdict != pb.verdict && !(pa.margins.is_empty() && pb.margins.is_empty());
    }
    let names_a: Vec<&str> = pa.margins.iter().map(|c| c.name.as_str()).collect();
    let names_b: Vec<&str> = pb.margins.iter().map(|c| c.name.as_str()).collect();
    if names_a != names_b {
        // Different checks were evaluated (e.g. a run that starts at one end only).
        return true;
    }
    let l_of = |name: &str| lip.iter().find(|(n, _)| n == name).map_or(0.0, |(_, l)| *l);
    let reach = |ma: f64, mb: f64, l: f64| l * du * 0.5 + 0.5 * (ma + mb);
    if pa.verdict.is_ok() {
        // A gap: some passing check could dip below zero (its least value on the segment
        // is >= (m_a + m_b)/2 - L du / 2).
        pa.margins.iter().zip(&pb.margins).any(|(ca, cb)| {
            // A margin that is not a number says nothing: it does not call for refinement.
            let low = 0.5 * (ca.margin + cb.margin) - 0.5 * l_of(&ca.name) * du;
            low <= 0.0
        })
    } else {
        // A window: every failing check must be able to reach zero.
        pa.margins.iter().zip(&pb.margins).all(|(ca, cb)| {
            if ca.ok || cb.ok {
                // Passes at both ends, or crosses zero inside.
                return true;
            }
            let high = reach(ca.margin, cb.margin, l_of(&ca.name));
            high >= 0.0
        })
    }
}

/// |d margin / d ln(parameter)| of every check between two probes.
fn slopes_between(a: f64, pa: &Probe, b: f64, pb: &Probe) -> Vec<(String, f64)> {
    let du = b.ln() - a.ln();
    pa.margins
        .iter()
        .filter_map(|ca| {
            let cb = pb.margins.iter().find(|c| c.name == ca.name)?;
            let s = ((cb.margin - ca.margin) / du).abs();
            s.is_finite().then(|| (ca.name.clone(), s))
        })
        .collect()
}

/// The slopes of every scan segment.
fn scan_slopes(points: &[(f64, Probe)]) -> Vec<Vec<(String, f64)>> {
    points
        .windows(2)
        .map(|w| slopes_between(w[0].0, &w[0].1, w[1].0, &w[1].1))
        .collect()
}

/// Lipschitz estimates for scan segment `i`: the largest slope of each check over the
/// segment and its two neighbours, times the safety factor.
fn local_slopes(slopes: &[Vec<(String, f64)>], i: usize) -> Vec<(String, f64)> {
    let mut out: Vec<(String, f64)> = Vec::new();
    let lo = i.saturating_sub(1);
    let hi = (i + 1).min(slopes.len().saturating_sub(1));
    for seg in &slopes[lo..=hi] {
        for (name, s) in seg {
            match out.iter_mut().find(|(n, _)| n == name) {
                Some((_, l)) => *l = l.max(SAFETY * s),
                None => out.push((name.clone(), SAFETY * s)),
            }
        }
    }
    out
}
