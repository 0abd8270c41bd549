//! The hybrid run with leg mass: every cycle's braking, Phase II and touchdown solved with
//! the whole robot (core and legs), on the library's leg schedule.
//!
//! Phase I is prescribed (the profile drives the rear leg, the geometry the front one), so
//! every Phase I is the same motion; it is the free legs' plans that make cycles differ.
//! A free leg moves by its rest-to-rest quintic from its lift-off (a braking) to its next
//! touchdown (the end of a later Phase II), so the plan that drives a Phase II depends on
//! when that and later Phase IIs end, which with leg mass depends on the plans. The run is
//! therefore solved as a fixed point over the Phase II durations T2(c) of all cycles
//! (first guess the massless closed form).
//!
//! First by a quasi-Newton iteration on the vector of durations (`newton_fixed_point`):
//! the residual g(x) = F(x) - x with every cycle integrated on the schedule of x, a
//! finite-difference Jacobian at the guess (banded: cycle c's plans involve only the
//! durations within N - 2 cycles of it, so its columns are taken in 2 (N - 2) + 1 groups),
//! then Broyden's updates (beyond 16 cycles a band matrix and Schubert's band-keeping
//! update, so that memory and time stay linear in the cycles); converged when
//! max |g| <= [`FIXED_POINT_TOL_S`] (the first guess, the Jacobian and the steps from a
//! residual above 2e-7 s integrated coarsely, [`LegPhaseTwo::solve_coarse`]: ~6e-12 s in a
//! duration, far below the residuals they lead to; the last steps at the full tolerance;
//! 4-5 steps and 22-25 integrations for 3 cycles of the paper robot, and
//! it also converges next to the least rate, where the sweeps below contract by only ~0.6
//! per sweep). It hands over to the Gauss-Seidel sweeps when a cycle stalls (at the guess
//! or on every halving of a step) or it stops making progress (below the fold of the
//! completing plans its residual bottoms out); in the narrow band just above that fold
//! where both a completing and a stalled consistent plan exist, the completing one is
//! found.
//!
//! The sweeps: a cycle's own duration enters its own plan (the
//! landing leg's move ends at its touchdown), and near a stall the duration is arbitrarily
//! sensitive to it, so each cycle is solved for its own consistency: T2(c) is the root of
//! g(T) = F(T) - T, F(T) the duration of the Phase II integrated on the schedule in which
//! it lasts T, bracketed and refined by false position to [`FIXED_POINT_TOL_S`] (a plain
//! iteration T <- F(T) diverges there: the previous version oscillated by 1e-2 s near the
//! stall and never converged). The later cycles' durations enter through the plans of legs
//! aimed at later touchdowns, a weaker coupling, handled by Gauss-Seidel sweeps over the
//! cycles until no duration changes by more than [`FIXED_POINT_TOL_S`]. The converged run is
//! consistent: its schedule is exactly the one [`crate::motion::run::build_schedule`] builds
//! from its own events, and every cycle was integrated with it (tested). Cycles differ: the
//! first (legs that have not yet touched down hold), the last ones (legs whose next
//! touchdown is outside the run hold) and, by a decaying amount, their neighbours; each is
//! solved.
//!
//! A stall ends the run; the legs aimed at touchdowns that do not happen hold from their
//! lift-off (the library's schedule). As a completing Phase II approaches the stall its
//! duration grows without bound, so the legs aimed at its touchdown move ever slower and
//! their plan tends to that hold: the outcome and the motion are continuous at the least
//! rate that completes. When the Phase II stalls on every plan aimed at its touchdown that
//! the search tries and completes with those legs holding, no plan is consistent: the run
//! is reported stalled (with the stall found) and `consistent` is false.

use crate::math::band::BandMatrix;
use crate::model::Model;
use crate::motion::body::{Kinematics, fill_phase_one_with};
use crate::motion::impact_legs::{
    braking_with_legs, kinetic_inner, phase_one_unit, touchdown_with_legs,
};
use crate::motion::phase_two::PhaseTwoEnd;
use crate::motion::phase_two_legs::{LegPhaseTwo, LegPhaseTwoSetup, MAX_DURATION_S};
use crate::motion::run::{
    CycleRecord, CycleSpan, Motion, Outcome, SimulationParams, Status, build_schedule, solve,
};
use crate::motion::schedule::LegSchedule;

/// The fixed point is reached when no Phase II duration changes by more than this [s].
pub const FIXED_POINT_TOL_S: f64 = 1e-11;
/// Most Gauss-Seidel sweeps over the cycles.
pub const MAX_SWEEPS: usize = 30;
/// Most changes of the outcome (stall or completion) between sweeps before the run is
/// reported without a consistent plan.
pub const MAX_FLIPS: usize = 4;

pub use crate::motion::phase_two_legs::LegCycle;

/// A run with leg mass: the motion (timing, records, schedule) and each cycle's solution.
#[derive(Debug, Clone)]
pub struct LegRun {
    /// The run. Its spans' closed-form `phase_two` is the massless Eq. (19) from the same
    /// post-braking rate (kept for reference); the motion is `cycles[c].phase_two`.
    pub motion: Motion,
    /// One entry per started cycle.
    pub cycles: Vec<LegCycle>,
    /// Gauss-Seidel sweeps used (0 when the quasi-Newton iteration converged).
    pub sweeps: usize,
    /// Quasi-Newton steps used (0 when the Gauss-Seidel sweeps decided).
    pub newton_iterations: usize,
    /// Phase II integrations used.
    pub integrations: usize,
    /// Largest change of a Phase II duration in the last sweep [s].
    pub fixed_point_change_s: f64,
    /// Whether the schedule the cycles were integrated with is the one their events give.
    pub consistent: bool,
}

/// One cycle of the run from the durations of the Phase IIs.
#[derive(Clone)]
struct Pass {
    spans: Vec<CycleSpan>,
    cycles: Vec<LegCycle>,
    stalled: bool,
}

/// Spans for Phase II durations `t2` (the last one stalled if `stalled`).
fn spans_of(motion: &Motion, t2: &[f64], stalled: bool) -> Vec<CycleSpan> {
    let t1 = motion.model.phase_one.duration_s();
    let p2 = motion.model.phase_two(0.0);
    let mut t = 0.0;
    t2.iter()
        .enumerate()
        .map(|(c, &d)| {
            let s = CycleSpan {
                t1s: t,
                t1e: t + t1,
                t2e: t + t1 + d,
                completed: !(stalled && c + 1 == t2.len()),
                phase_two: p2,
            };
            t = s.t2e;
            s
        })
        .collect()
}

fn schedule_of(motion: &mut Motion, spans: Vec<CycleSpan>) -> LegSchedule {
    motion.end_time_s = spans.last().map_or(0.0, |s| s.t2e);
    motion.spans = spans;
    build_schedule(motion)
}

/// Solves cycle `c` (Phase I from the profile, braking, Phase II, touchdown) on `schedule`.
fn solve_cycle(model: &Model, schedule: &LegSchedule, c: u32, t1s: f64) -> LegCycle {
    solve_cycle_with(model, schedule, c, t1s, Trial::Kept)
}

/// How a cycle of the fixed point is integrated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Trial {
    /// At [`crate::motion::phase_two_legs::COARSE_TOL`], no steps kept, no actuator work
    /// ([`LegPhaseTwo::solve_coarse`]): far from the fixed point, where the residual is much
    /// larger than this integration's error.
    Coarse,
    /// At the integration's tolerance with its steps, but without the touchdown impact.
    Lean,
    /// At the integration's tolerance, the steps and the touchdown impact kept: a cycle of
    /// the run.
    Kept,
}

/// [`solve_cycle`] integrated as `trial` says (the touchdown impact only for a kept cycle:
/// the trials' residual needs only the duration).
fn solve_cycle_with(
    model: &Model,
    schedule: &LegSchedule,
    c: u32,
    t1s: f64,
    trial: Trial,
) -> LegCycle {
    let p1 = &model.phase_one;
    let t1 = p1.duration_s();
    let n = model.robot.legs as usize;
    let im = model.gait.impact_model;
    let mut before = Kinematics::new(n);
    fill_phase_one_with(model, schedule, c, t1s, t1, &p1.state(t1), &mut before);
    // At the braking instant the lifted leg's plan starts; the other free legs are mid-move.
    let braking = braking_with_legs(model, im, &before);
    let setup = LegPhaseTwoSetup::for_cycle(model, schedule, c, t1s + t1, braking.rate_after);
    let phase_two = match trial {
        Trial::Coarse => LegPhaseTwo::solve_coarse(setup),
        Trial::Lean | Trial::Kept => LegPhaseTwo::solve(setup),
    };
    let touchdown = match trial {
        Trial::Kept => touchdown_of(model, c, &phase_two),
        Trial::Coarse | Trial::Lean => None,
    };
    LegCycle {
        braking,
        phase_two,
        touchdown,
    }
}

/// The touchdown impact of cycle `c` at the end of `phase_two` (`None` if it stalls).
fn touchdown_of(
    model: &Model,
    c: u32,
    phase_two: &LegPhaseTwo,
) -> Option<crate::motion::impact_legs::LegImpact> {
    phase_two.completes().then(|| {
        let mut at = Kinematics::new(model.robot.legs as usize);
        phase_two
            .system()
            .fill_kinematics(phase_two.duration_s, &phase_two.end_state, &mut at);
        let unit = phase_one_unit(model, &at, c);
        touchdown_with_legs(model, model.gait.impact_model, &at, &unit)
    })
}

/// How a cycle's own consistency search ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum CycleFound {
    /// Completes, on the schedule in which it lasts its own duration (to the tolerance).
    Completed,
    /// Stalls with the legs aimed at its touchdown holding (the schedule of a stall).
    Stalled,
    /// No consistent plan: it stalls on every schedule that aims at its touchdown tried, and
    /// completes with those legs holding. Reported as a stall.
    Inconsistent,
}

/// Cycle `c` integrated on the schedule of durations `t2` with its own entry set to `x`;
/// with `hyp` the last entry of `t2` is a stalled cycle (the legs aimed at its touchdown
/// hold).
#[allow(clippy::too_many_arguments)]
fn try_duration(
    motion: &mut Motion,
    model: &Model,
    t2: &mut [f64],
    hyp: bool,
    c: usize,
    t1s: f64,
    x: f64,
) -> LegCycle {
    t2[c] = x;
    let spans = spans_of(motion, t2, hyp);
    // The schedule's own start time (a sum in another order could differ by an ulp and
    // put the braking instant before a lift-off).
    let t1s = spans.get(c).map_or(t1s, |s| s.t1s);
    let schedule = schedule_of(motion, spans);
    solve_cycle(model, &schedule, c as u32, t1s)
}

/// Cycle `c` on the schedule of a stall in it (`t2` truncated after it).
fn try_stall(
    motion: &mut Motion,
    model: &Model,
    t2: &mut Vec<f64>,
    c: usize,
    t1s: f64,
) -> LegCycle {
    t2.truncate(c + 1);
    let spans = spans_of(motion, t2, true);
    let t1s = spans.get(c).map_or(t1s, |s| s.t1s);
    let schedule = schedule_of(motion, spans);
    solve_cycle(model, &schedule, c as u32, t1s)
}

/// Solves cycle `c` consistently with its own duration, the other entries of `t2` held
/// (with `hyp`, the last entry is a stalled later cycle): T2(c) is the root of
/// g(T) = F(T) - T, F(T) the duration of the Phase II integrated on the schedule in which it
/// lasts T (a stall counts as g = +inf: F grows without bound towards the stall). The root
/// is bracketed (from the current entry, stepping by F, doubling through stalls) and refined
/// by Illinois false position to [`FIXED_POINT_TOL_S`]. Without a completing root below
/// [`MAX_DURATION_S`], or when it stalls at once and also on the schedule of a stall, the
/// cycle is a stall, solved on the schedule of a stall. Returns the cycle, how it ended and
/// the integrations used; `t2[c]` is left at its duration (and `t2` truncated after a stall).
fn consistent_cycle(
    motion: &mut Motion,
    model: &Model,
    t2: &mut Vec<f64>,
    hyp: bool,
    c: usize,
    t1s: f64,
    slope: &mut Option<f64>,
) -> (LegCycle, CycleFound, usize) {
    let g_of = |cyc: &LegCycle, x: f64| {
        if cyc.phase_two.completes() {
            cyc.phase_two.duration_s - x
        } else {
            f64::INFINITY
        }
    };
    let mut x = t2[c].max(1e-3);
    let mut lo: Option<(f64, f64)> = None; // g > 0
    let mut hi: Option<(f64, f64)> = None; // g < 0
    let mut side = 0i8;
    let mut evals = 0;
    let mut last_stall: Option<LegCycle> = None;
    let mut prev: Option<(f64, f64)> = None;
    for _ in 0..200 {
        let cyc = try_duration(motion, model, t2, hyp, c, t1s, x);
        evals += 1;
        let g = g_of(&cyc, x);
        if g.abs() <= FIXED_POINT_TOL_S {
            t2[c] = cyc.phase_two.duration_s;
            return (cyc, CycleFound::Completed, evals);
        }
        if g > 0.0 {
            if g.is_infinite() {
                if last_stall.is_none() && lo.is_none() && hi.is_none() && !hyp {
                    // The first stall: if the schedule of a stall stalls too, that is the
                    // consistent outcome (slower legs, aimed further out, approach it).
                    let mut held = t2.clone();
                    let st = try_stall(motion, model, &mut held, c, t1s);
                    evals += 1;
                    if !st.phase_two.completes() {
                        held[c] = st.phase_two.duration_s;
                        *t2 = held;
                        return (st, CycleFound::Stalled, evals);
                    }
                }
                last_stall = Some(cyc);
            }
            if side == 1
                && let Some(h) = hi.as_mut()
            {
                h.1 *= 0.5;
            }
            lo = Some((x, g));
            side = 1;
        } else {
            if side == -1
                && let Some(l) = lo.as_mut()
                && l.1.is_finite()
            {
                l.1 *= 0.5;
            }
            hi = Some((x, g));
            side = -1;
        }
        let here = prev;
        prev = Some((x, g));
        let prev = here;
        if let Some((xp, gp)) = prev
            && g.is_finite()
            && gp.is_finite()
            && x != xp
        {
            *slope = Some((g - gp) / (x - xp));
        }
        // Without a previous point this time, the slope g' of the last solve of this cycle
        // (a later sweep moves the root only a little): a Newton step.
        let newton = match (prev, *slope) {
            (None, Some(d)) if g.is_finite() && d < 0.0 => Some(x - g / d),
            _ => None,
        };
        x = match (lo, hi) {
            (Some((a, ga)), Some((b, gb))) => {
                if (b - a).abs() <= FIXED_POINT_TOL_S {
                    // Bracketed to the tolerance: take the completing end.
                    let cyc = try_duration(motion, model, t2, hyp, c, t1s, b);
                    evals += 1;
                    t2[c] = cyc.phase_two.duration_s;
                    return (cyc, CycleFound::Completed, evals);
                }
                let mid = 0.5 * (a + b);
                if ga.is_finite() {
                    let s = (a * gb - b * ga) / (gb - ga);
                    if s > a.min(b) && s < a.max(b) { s } else { mid }
                } else {
                    mid
                }
            }
            // One side seen: the root lies beyond; the secant through the last two points
            // when it points there (not more than 100 steps of F away), else a step to F(x),
            // or a doubling through a stall.
            (Some((a, ga)), None) => match prev.filter(|_| ga.is_finite()) {
                Some((xp, gp)) if gp.is_finite() && gp != ga => {
                    let s = a - ga * (a - xp) / (ga - gp);
                    if s > a && s < a + 100.0 * ga {
                        s
                    } else {
                        a + ga
                    }
                }
                _ if ga.is_finite() => match newton {
                    Some(s) if s > a && s < a + 100.0 * ga => s,
                    _ => (a + ga).max(a * (1.0 + 1e-9)),
                },
                _ => 2.0 * a,
            },
            (None, Some((b, gb))) => match prev {
                Some((xp, gp)) if gp.is_finite() && gp != gb => {
                    let s = b - gb * (b - xp) / (gb - gp);
                    if s < b && s > b + 100.0 * gb && s > 0.0 {
                        s
                    } else {
                        b + gb
                    }
                }
                _ => match newton {
                    Some(s) if s < b && s > b + 100.0 * gb && s > 0.0 => s,
                    _ => b + gb,
                },
            },
            (None, None) => unreachable!("one side is set"),
        };
        if x > MAX_DURATION_S {
            break;
        }
    }
    // No completing root: the schedule of a stall (the legs aimed at its touchdown hold).
    let cyc = try_stall(motion, model, t2, c, t1s);
    evals += 1;
    if cyc.phase_two.completes() {
        let cyc = last_stall.unwrap_or(cyc);
        t2[c] = cyc.phase_two.duration_s;
        return (cyc, CycleFound::Inconsistent, evals);
    }
    t2[c] = cyc.phase_two.duration_s;
    (cyc, CycleFound::Stalled, evals)
}

/// One Gauss-Seidel sweep over the cycles from durations `t2` (updated in place; truncated
/// at a stall), each cycle solved consistently with its own duration. With `hyp` the last
/// entry of `t2` stalled in the previous sweep, and the cycles before it are solved on the
/// schedule of that stall; from that cycle on, the later cycles are first guessed to
/// complete (durations from `guess`). Returns the pass, whether every cycle was consistent
/// and the integrations used.
fn sweep(
    motion: &mut Motion,
    t2: &mut Vec<f64>,
    k: usize,
    hyp: bool,
    guess: &[f64],
    slopes: &mut Vec<Option<f64>>,
) -> (Pass, bool, usize) {
    slopes.resize(k, None);
    let model = motion.model.clone();
    let t1 = model.phase_one.duration_s();
    let mut cycles = Vec::with_capacity(k);
    let mut t = 0.0;
    let mut evals = 0;
    let mut hyp = hyp;
    let guess_of = |i: usize| guess.get(i).or(guess.last()).copied().unwrap_or(0.5);
    for c in 0..k {
        if hyp && c + 1 >= t2.len() {
            // The stalled cycle: try it as completing first.
            hyp = false;
            t2[c] = guess_of(c);
        }
        if !hyp {
            while t2.len() < k {
                t2.push(guess_of(t2.len()));
            }
        }
        let (cyc, found, e) = consistent_cycle(motion, &model, t2, hyp, c, t, &mut slopes[c]);
        evals += e;
        t += t1 + t2[c];
        cycles.push(cyc);
        if found != CycleFound::Completed {
            t2.truncate(c + 1);
            let spans = spans_of(motion, t2, true);
            let pass = Pass {
                spans,
                cycles,
                stalled: true,
            };
            return (pass, found == CycleFound::Stalled, evals);
        }
    }
    t2.truncate(k);
    let pass = Pass {
        spans: spans_of(motion, t2, false),
        cycles,
        stalled: false,
    };
    (pass, true, evals)
}

/// The schedule of the completing durations `x` and each cycle's start time, or `None` if
/// `x` leaves (0, [`MAX_DURATION_S`]).
fn schedule_for(motion: &mut Motion, x: &[f64]) -> Option<(LegSchedule, Vec<f64>)> {
    if x.iter().any(|&d| !(d > 0.0 && d < MAX_DURATION_S)) {
        return None;
    }
    let spans = spans_of(motion, x, false);
    let starts: Vec<f64> = spans.iter().map(|s| s.t1s).collect();
    Some((schedule_of(motion, spans), starts))
}

/// Every cycle integrated on the schedule of the completing durations `x` (Jacobi), or
/// `None` as soon as one stalls (or `x` leaves (0, [`MAX_DURATION_S`])).
fn evaluate_all(
    motion: &mut Motion,
    model: &Model,
    x: &[f64],
    trial: Trial,
) -> Option<Vec<LegCycle>> {
    let (schedule, starts) = schedule_for(motion, x)?;
    let mut out = Vec::with_capacity(x.len());
    for (c, &t1s) in starts.iter().enumerate() {
        let cyc = solve_cycle_with(model, &schedule, c as u32, t1s, trial);
        if !cyc.phase_two.completes() {
            return None;
        }
        out.push(cyc);
    }
    Some(out)
}

/// The durations F(x)_c of the cycles `c` with `rows[c]`, integrated as `trial` says on the
/// schedule of the completing durations `x`, written to `out[c]` (the other entries
/// untouched); `None` as soon as one of them stalls (or `x` leaves (0,
/// [`MAX_DURATION_S`])). The Jacobian's columns, which move only the cycles within the band.
fn durations_into(
    motion: &mut Motion,
    model: &Model,
    x: &[f64],
    rows: &[bool],
    trial: Trial,
    out: &mut [f64],
) -> Option<()> {
    let (schedule, starts) = schedule_for(motion, x)?;
    for (c, &t1s) in starts.iter().enumerate().filter(|&(c, _)| rows[c]) {
        let cyc = solve_cycle_with(model, &schedule, c as u32, t1s, trial);
        if !cyc.phase_two.completes() {
            return None;
        }
        out[c] = cyc.phase_two.duration_s;
    }
    Some(())
}

/// The Jacobian of g(x) = F(x) - x over the Phase II durations of the run.
///
/// Dense for at most [`DENSE_JACOBIAN_MAX_CYCLES`] cycles, updated by Broyden's rank-one
/// formula (which fills it); banded beyond (K x (2 (N - 2) + 1) entries; with a dense
/// matrix, its O(K^3) elimination and a copy of every other cycle per column a 10,000-cycle
/// run had not finished after 600 s and 1.6 GB), updated by
/// Schubert's sparse form of Broyden's formula, row by row within the band (the true
/// Jacobian's pattern, so the update keeps the secant condition row by row), solved by
/// [`BandMatrix::solve`]: memory and time linear in K.
enum Jacobian {
    Dense(Vec<Vec<f64>>),
    Band(BandMatrix),
}

impl Jacobian {
    fn zeros(k: usize, band: usize) -> Self {
        if k <= DENSE_JACOBIAN_MAX_CYCLES {
            Jacobian::Dense(vec![vec![0.0; k]; k])
        } else {
            Jacobian::Band(BandMatrix::zeros(k, band, band))
        }
    }

    fn set(&mut self, i: usize, j: usize, v: f64) {
        match self {
            Jacobian::Dense(a) => a[i][j] = v,
            Jacobian::Band(a) => a.set(i, j, v),
        }
    }

    /// The Newton step s of J s = -g.
    fn step(&self, g: &[f64]) -> Option<Vec<f64>> {
        let minus_g: Vec<f64> = g.iter().map(|v| -v).collect();
        match self {
            Jacobian::Dense(a) => solve_linear(a.clone(), minus_g),
            Jacobian::Band(a) => a.solve(&minus_g),
        }
    }

    /// The secant update after the step `s` changed g by `dg`: Broyden's
    /// J += (dg - J s) s^T / (s^T s) for the dense matrix, Schubert's row by row over the
    /// band (s restricted to row i's band) for the band matrix.
    fn update(&mut self, s: &[f64], dg: &[f64]) {
        match self {
            Jacobian::Dense(jac) => {
                let k = s.len();
                let ss: f64 = s.iter().map(|v| v * v).sum();
                if ss > 0.0 {
                    for i in 0..k {
                        let js: f64 = (0..k).map(|j| jac[i][j] * s[j]).sum();
                        let r = (dg[i] - js) / ss;
                        for j in 0..k {
                            jac[i][j] += r * s[j];
                        }
                    }
                }
            }
            Jacobian::Band(a) => {
                for (i, &dgi) in dg.iter().enumerate().take(a.order()) {
                    let ss: f64 = a.band_of(i).map(|j| s[j] * s[j]).sum();
                    if ss > 0.0 {
                        let r = (dgi - a.row_dot(i, s)) / ss;
                        for j in a.band_of(i) {
                            let v = a.get(i, j) + r * s[j];
                            a.set(i, j, v);
                        }
                    }
                }
            }
        }
    }
}

/// g(x) = F(x) - x of the cycles solved on the schedule of `x`.
fn residual(cycles: &[LegCycle], x: &[f64]) -> Vec<f64> {
    cycles
        .iter()
        .zip(x)
        .map(|(c, &d)| c.phase_two.duration_s - d)
        .collect()
}

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, &a| m.max(a.abs()))
}

/// Solves the dense system `a s = b` by Gaussian elimination with partial pivoting (`None`
/// if singular).
fn solve_linear(mut a: Vec<Vec<f64>>, mut b: Vec<f64>) -> Option<Vec<f64>> {
    let n = b.len();
    for col in 0..n {
        let piv = (col..n).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        let p = a[piv][col];
        if p == 0.0 || !p.is_finite() {
            return None;
        }
        a.swap(col, piv);
        b.swap(col, piv);
        let (top, rest) = a.split_at_mut(col + 1);
        let pivot_row = &top[col];
        for (r, row) in rest.iter_mut().enumerate() {
            let f = row[col] / pivot_row[col];
            if f != 0.0 {
                for (x, &y) in row[col..].iter_mut().zip(&pivot_row[col..]) {
                    *x -= f * y;
                }
                b[col + 1 + r] -= f * b[col];
            }
        }
    }
    let mut x = vec![0.0; n];
    for i in (0..n).rev() {
        let s: f64 = (i + 1..n).map(|j| a[i][j] * x[j]).sum();
        x[i] = (b[i] - s) / a[i][i];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// Finite-difference step of the Jacobian [s].
const JACOBIAN_STEP_S: f64 = 1e-6;
/// Runs of up to this many cycles keep a dense Jacobian ([`Jacobian`]).
const DENSE_JACOBIAN_MAX_CYCLES: usize = 16;
/// Most integrations of the quasi-Newton iteration, per cycle, before it gives up.
const NEWTON_MAX_EVALS: usize = 24;
/// A step from a residual below this [s] is expected to converge: its integrations keep
/// their steps.
const NEWTON_STORE_S: f64 = 1e-8;
/// Steps without a new least residual after which the quasi-Newton iteration gives up.
const NEWTON_STUCK: usize = 3;
/// A step from a residual above this [s] is integrated coarsely ([`Trial::Coarse`]), and
/// so are the first guess and the Jacobian: the step contracts the residual by ~1e-3 (less
/// next to the least rate), so the next residual is above ~2e-10 s, some thirty times the
/// coarse integration's error in a duration (within 5.8e-12 s, tested; the same ratio as
/// 1e-5 s had to the Verner integrator's ~3e-10 s until session 10). The converged run's
/// integrations are never coarse.
const NEWTON_COARSE_S: f64 = 2e-7;

/// The result of the quasi-Newton iteration on the schedule's fixed point.
struct NewtonRun {
    pass: Pass,
    change: f64,
    iterations: usize,
}

/// The fixed point of the completing run by a quasi-Newton iteration on the vector of
/// Phase II durations: the residual g(x) = F(x) - x, F(x) every cycle's duration
/// integrated on the schedule of `x` (all cycles on the same schedule); the Jacobian of g
/// by finite differences at the first guess (cycle c's plans depend only on the durations
/// of the cycles within N - 2 of it: the free legs in its Phase II lifted at most N - 2
/// brakings before and land at most N - 2 touchdowns after, so each column re-integrates
/// only those cycles), then Broyden's rank-one updates, each step halved while it leads to a
/// stall. Converged when max_c |g_c| <= [`FIXED_POINT_TOL_S`] (the schedule the cycles were
/// integrated on is, to that tolerance, the one their events give). `None` when a cycle
/// stalls at the guess, a step cannot avoid a stall, or it has not converged within
/// [`NEWTON_MAX_EVALS`] evaluations: the Gauss-Seidel iteration then decides (with its
/// stall logic). The integrations spent are added to `spent` either way.
fn newton_fixed_point(
    motion: &mut Motion,
    model: &Model,
    guess: &[f64],
    spent: &mut usize,
) -> Option<NewtonRun> {
    let k = guess.len();
    if k == 0 {
        return None;
    }
    let band = (model.robot.legs as usize).saturating_sub(2);
    let mut x = guess.to_vec();
    *spent += k;
    // The trials skip the touchdown impact until the iteration is about to converge, and
    // are coarse while the residual is large (the first guess, the massless timing, is
    // 1e-3..1e-1 s off).
    let mut trial = Trial::Coarse;
    let mut cycles = evaluate_all(motion, model, &x, trial)?;
    let mut g = residual(&cycles, &x);
    let budget = NEWTON_MAX_EVALS * k;
    // The Jacobian of g at x by finite differences, the columns in 2 band + 1 groups: the
    // columns j = r, r + (2 band + 1), ... moved together, each moving only the cycles within
    // `band` of it, so each cycle sees one of them (with at most 2 band + 1 cycles, one
    // column at a time). At the accuracy of the base point (a difference of like
    // integrations).
    let jacobian = |motion: &mut Motion,
                    x: &[f64],
                    g: &[f64],
                    trial: Trial,
                    spent: &mut usize|
     -> Option<Jacobian> {
        let mut jac = Jacobian::zeros(k, band);
        let stride = 2 * band + 1;
        let h = JACOBIAN_STEP_S;
        let mut dur = vec![0.0; k];
        for r in 0..stride.min(k) {
            let mut xp = x.to_vec();
            let mut rows = vec![false; k];
            for j in (r..k).step_by(stride) {
                xp[j] += h;
                for row in &mut rows[j.saturating_sub(band)..=(j + band).min(k - 1)] {
                    *row = true;
                }
            }
            *spent += rows.iter().filter(|&&m| m).count();
            durations_into(motion, model, &xp, &rows, trial, &mut dur)?;
            for i in (0..k).filter(|&i| rows[i]) {
                // The one moved column within the band of row i.
                let j = (i.saturating_sub(band)..=(i + band).min(k - 1))
                    .find(|j| j % stride == r)
                    .expect("a moved column within the band of every moved row");
                jac.set(i, j, ((dur[i] - xp[i]) - g[i]) / h);
            }
        }
        Some(jac)
    };
    let start = *spent;
    let mut jac = jacobian(motion, &x, &g, trial, spent)?;
    let mut iterations = 0;
    let mut best = f64::INFINITY;
    let mut stuck = 0;
    loop {
        let change = max_abs(&g);
        // Give up when the residual has not reached a new low in NEWTON_STUCK steps (below
        // the fold of the completing plans it bottoms out and wanders) or the budget is
        // spent.
        if change < best {
            best = change;
            stuck = 0;
        } else {
            stuck += 1;
        }
        if stuck >= NEWTON_STUCK || *spent - start > budget {
            return None;
        }
        if change <= FIXED_POINT_TOL_S && trial == Trial::Coarse {
            // Converged as far as a coarse integration can tell: the same point again at
            // the integration's tolerance decides.
            *spent += k;
            trial = Trial::Lean;
            cycles = evaluate_all(motion, model, &x, trial)?;
            g = residual(&cycles, &x);
            continue;
        }
        if change <= FIXED_POINT_TOL_S {
            // The same integrations, now with their touchdowns where the trial had none (a
            // lean trial kept its steps; a coarse one is never the last).
            *spent += cycles.iter().filter(|c| !c.phase_two.has_steps()).count();
            let cycles: Vec<LegCycle> = cycles
                .into_iter()
                .enumerate()
                .map(|(i, c)| {
                    let phase_two = c.phase_two.with_steps();
                    LegCycle {
                        touchdown: c
                            .touchdown
                            .or_else(|| touchdown_of(model, i as u32, &phase_two)),
                        phase_two,
                        ..c
                    }
                })
                .collect();
            let t2: Vec<f64> = cycles.iter().map(|c| c.phase_two.duration_s).collect();
            let pass = Pass {
                spans: spans_of(motion, &t2, false),
                cycles,
                stalled: false,
            };
            return Some(NewtonRun {
                pass,
                change,
                iterations,
            });
        }
        let step = jac.step(&g)?;
        // Halve the step while it leads to a stall.
        let mut scale = 1.0;
        let (xn, cn, next) = loop {
            let xn: Vec<f64> = x.iter().zip(&step).map(|(a, s)| a + scale * s).collect();
            *spent += k;
            let next = if change > NEWTON_COARSE_S {
                Trial::Coarse
            } else if change < NEWTON_STORE_S {
                Trial::Kept
            } else {
                Trial::Lean
            };
            if let Some(cn) = evaluate_all(motion, model, &xn, next) {
                break (xn, cn, next);
            }
            scale *= 0.5;
            if scale < 0.1 {
                return None;
            }
        };
        iterations += 1;
        let gn = residual(&cn, &xn);
        // The secant update ([`Jacobian::update`]); not across a change of accuracy, whose
        // difference of errors (~1e-10 s) is not the Jacobian's.
        let s: Vec<f64> = xn.iter().zip(&x).map(|(a, b)| a - b).collect();
        let dg: Vec<f64> = gn.iter().zip(&g).map(|(a, b)| a - b).collect();
        let like = (next == Trial::Coarse) == (trial == Trial::Coarse);
        if like {
            jac.update(&s, &dg);
        }
        x = xn;
        g = gn;
        cycles = cn;
        trial = next;
    }
}

/// Solves the run of `model` with leg mass for `params.cycles` cycles (no samples). The
/// caller has checked that the robot can start.
pub fn solve_with_legs(model: &Model, params: &SimulationParams) -> LegRun {
    // First guess: the massless motion's timing.
    let mut motion = solve(model, params);
    let k = params.cycles as usize;
    let guess: Vec<f64> = motion.spans.iter().map(|s| s.t2e - s.t1e).collect();
    let mut spent = 0;
    if guess.len() == k
        && let Some(nr) = newton_fixed_point(&mut motion, model, &guess, &mut spent)
    {
        let cycles = finish(model, &mut motion, nr.pass, true);
        return LegRun {
            motion,
            cycles,
            sweeps: 0,
            newton_iterations: nr.iterations,
            integrations: spent,
            fixed_point_change_s: nr.change,
            consistent: true,
        };
    }
    let mut t2 = guess.clone();
    let mut sweeps = 0;
    let mut integrations = spent;
    let mut change: f64;
    let mut pass;
    let mut cycles_ok;
    let mut hyp = false;
    let mut flips = 0;
    let mut stalled_pass: Option<Pass> = None;
    let mut slopes = Vec::new();
    loop {
        let x = t2.clone();
        let old = hyp;
        let (p, ok, e) = sweep(&mut motion, &mut t2, k, hyp, &guess, &mut slopes);
        cycles_ok = ok;
        integrations += e;
        sweeps += 1;
        hyp = p.stalled;
        change = if t2.len() == x.len() && hyp == old {
            t2.iter()
                .zip(&x)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
        } else {
            flips += 1;
            f64::INFINITY
        };
        if p.stalled {
            stalled_pass = Some(p.clone());
        }
        pass = p;
        if change <= FIXED_POINT_TOL_S || sweeps >= MAX_SWEEPS || flips > MAX_FLIPS {
            break;
        }
    }
    let consistent = cycles_ok && change <= FIXED_POINT_TOL_S;
    if !consistent && let Some(p) = stalled_pass {
        // No consistent plan: the outcome alternates between a stall and a completion as the
        // plans follow it. Reported as the stall (the run cannot be relied on to complete).
        pass = p;
    }
    let cycles = finish(model, &mut motion, pass, consistent);
    LegRun {
        motion,
        cycles,
        sweeps,
        newton_iterations: 0,
        integrations,
        fixed_point_change_s: change,
        consistent,
    }
}

/// Fills the motion's spans, records, outcome and schedule from the last pass.
fn finish(model: &Model, motion: &mut Motion, pass: Pass, consistent: bool) -> Vec<LegCycle> {
    let Pass {
        mut spans, cycles, ..
    } = pass;
    for (s, cyc) in spans.iter_mut().zip(&cycles) {
        s.phase_two = model.phase_two(cyc.braking.rate_after);
    }
    motion.end_time_s = spans.last().map_or(0.0, |s| s.t2e);
    motion.spans = spans;
    motion.schedule = build_schedule(motion);
    let n = model.robot.legs as usize;
    let start = model.phase_one.state(0.0);
    let mut kin = Kinematics::new(n);
    motion.cycles = cycles
        .iter()
        .enumerate()
        .map(|(c, cyc)| {
            let span = &motion.spans[c];
            let mut rec = cycle_record(model, c as u32, span, cyc);
            if let Some(td) = &cyc.touchdown {
                // The jump from the impact-left state to the profile's start, whole robot.
                fill_phase_one_with(
                    model,
                    &motion.schedule,
                    c as u32 + 1,
                    span.t2e,
                    0.0,
                    &start,
                    &mut kin,
                );
                let ke_profile = 0.5 * kinetic_inner(model, &kin, &kin);
                let dv = start.velocity
                    - model.phase_one.center_tangent(model.geometry.theta0_rad) * td.rate_after;
                rec.speed_jump_impulse_ns = Some(model.mass.mass_kg * dv.norm());
                rec.speed_jump_angular_impulse_nms =
                    Some(model.mass.inertia_kgm2 * (start.theta_rate - td.rate_after).abs());
                rec.speed_jump_energy_j = Some(ke_profile - td.kinetic_after_j);
            }
            rec
        })
        .collect();
    let completed = cycles.iter().filter(|c| c.phase_two.completes()).count() as u32;
    motion.outcome = match cycles.last().map(|c| (&c.phase_two, c.braking.rate_after)) {
        Some((p2, w)) if !p2.completes() => {
            let c = cycles.len() - 1;
            let t1e = motion.spans[c].t1e;
            let (apex, at) = match p2.end {
                PhaseTwoEnd::Stall {
                    apex_beta,
                    apex_time_s,
                } => (apex_beta.to_degrees(), t1e + apex_time_s),
                PhaseTwoEnd::Touchdown { .. } => (90.0, f64::NAN),
            };
            Outcome {
                status: Status::Stalled,
                reason: format!(
                    "cycle {c}: Phase II (with leg mass) stalled at beta = {apex:.4} deg (needs 90) \
                     at t = {at:.6} s; beta-dot after braking {w:.6} rad/s{}",
                    if consistent {
                        ""
                    } else {
                        "; no consistent leg plan (it completes only if the legs aimed at its \
                         touchdown hold)"
                    }
                ),
                cycles_completed: completed,
            }
        }
        _ => Outcome {
            status: Status::Completed,
            reason: format!("all {completed} cycles completed"),
            cycles_completed: completed,
        },
    };
    motion.legs = cycles.clone();
    motion.legs_consistent = consistent;
    cycles
}

/// The records of a cycle (as the massless run's, with the leg-mass impacts and Phase II).
pub fn cycle_record(model: &Model, c: u32, span: &CycleSpan, cyc: &LegCycle) -> CycleRecord {
    let g = &model.geometry;
    let n_ends = model.robot.ends() as u32;
    let start = model.phase_one.state(0.0);
    let start_z = f64::from(c) * g.step_length_m + start.center.z;
    let p2 = &cyc.phase_two;
    let (apex_deg, apex_s) = match p2.end {
        PhaseTwoEnd::Stall {
            apex_beta,
            apex_time_s,
        } => (
            apex_beta.to_degrees(),
            apex_time_s.is_finite().then_some(span.t1e + apex_time_s),
        ),
        PhaseTwoEnd::Touchdown { .. } => (90.0, p2.apex_time_s().map(|t| span.t1e + t)),
    };
    let mut rec = CycleRecord {
        index: c,
        rear_end: c % n_ends + 1,
        front_end: (c + 1) % n_ends + 1,
        phase1_start_s: span.t1s,
        phase1_end_s: span.t1e,
        speed_before_braking_mps: cyc.braking.speed_before_mps,
        speed_after_braking_mps: cyc.braking.speed_after_mps,
        braking_loss_j: cyc.braking.loss_j(),
        phase2_end_s: None,
        phase2_apex_deg: apex_deg,
        phase2_apex_s: apex_s,
        speed_before_touchdown_mps: None,
        speed_after_touchdown_mps: None,
        touchdown_loss_j: None,
        profile_start_speed_mps: None,
        touchdown_speed_jump_mps: None,
        speed_jump_impulse_ns: None,
        speed_jump_angular_impulse_nms: None,
        speed_jump_energy_j: None,
        start_z_m: start_z,
        end_z_m: None,
    };
    if let Some(td) = &cyc.touchdown {
        let j = model.phase_one.center_tangent(g.theta0_rad);
        let v_impact = j * td.rate_after;
        let dv = start.velocity - v_impact;
        let forward = if start.velocity.norm() > 0.0 {
            start.velocity
        } else {
            v_impact
        };
        let sign = if dv.dot(forward) >= 0.0 { 1.0 } else { -1.0 };
        rec.phase2_end_s = Some(span.t2e);
        rec.speed_before_touchdown_mps = Some(td.speed_before_mps);
        rec.speed_after_touchdown_mps = Some(td.speed_after_mps);
        rec.touchdown_loss_j = Some(td.loss_j());
        rec.profile_start_speed_mps = Some(start.velocity.norm());
        rec.touchdown_speed_jump_mps = Some(sign * dv.norm());
        rec.end_z_m = Some(start_z + g.step_length_m);
    }
    rec
}

/// The steady cycle with leg mass: the cycle of a run in which every Phase II lasts the
/// same time (the periodic orbit of an unbounded run, every cycle the same motion with the
/// roles rotated).
#[derive(Debug, Clone)]
pub struct SteadyCycle {
    /// The cycle (braking, Phase II, touchdown), solved on [`SteadyCycle::schedule`].
    pub cycle: LegCycle,
    /// Its index in that schedule (N - 1: every free leg's plan lies inside the schedule,
    /// from a lift-off of an earlier cycle to a touchdown of a later one).
    pub index: u32,
    /// Start of its Phase I in that schedule [s].
    pub phase_one_start_s: f64,
    /// Phase II duration T2 = F(T2): the duration every cycle of the schedule has [s].
    pub phase_two_s: f64,
    /// The periodic schedule: 2N - 1 cycles of Phase I plus T2.
    pub schedule: LegSchedule,
    /// Whether the Phase II completes and |F(T2) - T2| <= [`FIXED_POINT_TOL_S`].
    pub converged: bool,
    /// Phase II integrations used.
    pub integrations: usize,
}

impl SteadyCycle {
    /// r1-dot the touchdown leaves for the next Phase I, theta-dot+ dr1/dtheta (Eq. 3 at
    /// theta0) [m/s] (`None` after a stall).
    pub fn touchdown_rate_mps(&self, model: &Model) -> Option<f64> {
        let ext = model
            .phase_one
            .extension_per_theta(model.geometry.theta0_rad);
        self.cycle.touchdown.map(|td| ext * td.rate_after)
    }

    /// The whole robot's state at local time `tau` of this cycle's Phase I, as the profile
    /// prescribes it (the free legs on the periodic schedule).
    pub fn phase_one_kinematics(&self, model: &Model, tau: f64) -> Kinematics {
        let mut kin = Kinematics::new(model.robot.legs as usize);
        fill_phase_one_with(
            model,
            &self.schedule,
            self.index,
            self.phase_one_start_s,
            tau,
            &model.phase_one.state(tau),
            &mut kin,
        );
        kin
    }
}

/// Solves the steady cycle of `model` with leg mass (see [`SteadyCycle`]). The schedule has
/// 2N - 1 cycles of equal Phase II duration x, and cycle N - 1 is integrated on it; its
/// duration F(x) is a function of x through the free legs' plans (each spans a Phase II,
/// N - 3 whole cycles and a Phase I), and the steady T2 is the root of F(x) - x, found by
/// the secant method from the massless duration (a step to F(x) where the secant leaves the
/// positive axis). When the Phase II stalls on the schedule tried, that stalled cycle is
/// returned with `converged` false (its surplus, [`crate::analysis::apex::cycle_surplus`],
/// says by how much). The caller has checked that the robot can start.
pub fn steady_cycle(model: &Model) -> SteadyCycle {
    let n = model.robot.legs;
    let k = 2 * n - 1;
    let c = n - 1;
    let params = SimulationParams {
        cycles: k,
        sample_rate_hz: 0.0,
        ..SimulationParams::default()
    };
    let mut motion = solve(model, &params);
    let guess = motion
        .spans
        .first()
        .map_or(0.5, |s| s.t2e - s.t1e)
        .clamp(1e-3, MAX_DURATION_S);
    let mut integrations = 0;
    let mut eval = |motion: &mut Motion, x: f64| {
        let spans = spans_of(motion, &vec![x; k as usize], false);
        let t1s = spans[c as usize].t1s;
        let schedule = schedule_of(motion, spans);
        let cyc = solve_cycle(model, &schedule, c, t1s);
        integrations += 1;
        (cyc, schedule, t1s)
    };
    let mut x = guess;
    let mut prev: Option<(f64, f64)> = None;
    let mut out = eval(&mut motion, x);
    let mut converged = false;
    for _ in 0..60 {
        if !out.0.phase_two.completes() {
            break;
        }
        let g = out.0.phase_two.duration_s - x;
        if g.abs() <= FIXED_POINT_TOL_S {
            converged = true;
            break;
        }
        let step = match prev {
            Some((xp, gp)) if gp != g => {
                let s = x - g * (x - xp) / (g - gp);
                if s > 0.0 && s < MAX_DURATION_S {
                    s
                } else {
                    x + g
                }
            }
            _ => x + g,
        };
        prev = Some((x, g));
        x = step.clamp(1e-6, MAX_DURATION_S);
        out = eval(&mut motion, x);
    }
    let (cycle, schedule, t1s) = out;
    SteadyCycle {
        phase_two_s: cycle.phase_two.duration_s,
        cycle,
        index: c,
        phase_one_start_s: t1s,
        schedule,
        converged,
        integrations,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Gait, ImpactModel, Profile, Robot};

    /// Gaussian elimination against a system built from a known solution (with a zero
    /// leading entry, so the pivoting matters), and a singular system.
    #[test]
    fn solve_linear_recovers_a_known_solution() {
        let a = vec![
            vec![0.0, 2.0, -1.0, 0.5],
            vec![3.0, -1.0, 0.25, 1.0],
            vec![1.0, 1.0, 4.0, -2.0],
            vec![-2.0, 0.5, 1.0, 3.0],
        ];
        let x = [1.5, -0.75, 2.0, 0.125];
        let b: Vec<f64> = a
            .iter()
            .map(|row| row.iter().zip(&x).map(|(p, q)| p * q).sum())
            .collect();
        let s = solve_linear(a, b).unwrap();
        for (u, v) in s.iter().zip(&x) {
            assert!((u - v).abs() < 1e-14, "{s:?}");
        }
        let singular = vec![vec![1.0, 2.0], vec![2.0, 4.0]];
        assert!(solve_linear(singular, vec![1.0, 1.0]).is_none());
    }

    /// Both secant updates satisfy the secant condition J+ s = J s + dg - J s = dg exactly
    /// in exact arithmetic (row by row for Schubert's, over each row's band), the band
    /// update leaves every entry outside the band zero, and a row whose band sees no step
    /// is unchanged.
    #[test]
    fn the_secant_updates_satisfy_the_secant_condition() {
        let mut lcg = crate::math::lcg::Lcg(11);
        let mut noise = || lcg.signed();
        for (k, band) in [(4, 1), (20, 1), (30, 3)] {
            let mut jac = Jacobian::zeros(k, band);
            for i in 0..k {
                for j in i.saturating_sub(band)..=(i + band).min(k - 1) {
                    jac.set(i, j, noise());
                }
            }
            let mut s: Vec<f64> = (0..k).map(|_| noise()).collect();
            // Rows 0..=band see no step (their band's entries of s are zero): the band
            // update must leave row 0 unchanged.
            for v in &mut s[..=2 * band] {
                *v = 0.0;
            }
            let dg: Vec<f64> = (0..k).map(|_| noise()).collect();
            let before = match &jac {
                Jacobian::Band(a) => Some(a.clone()),
                Jacobian::Dense(_) => None,
            };
            jac.update(&s, &dg);
            for i in 0..k {
                let js = match &jac {
                    Jacobian::Dense(a) => (0..k).map(|j| a[i][j] * s[j]).sum::<f64>(),
                    Jacobian::Band(a) => a.row_dot(i, &s),
                };
                let band_sees_step = match &jac {
                    Jacobian::Dense(_) => true,
                    Jacobian::Band(a) => a.band_of(i).any(|j| s[j] != 0.0),
                };
                if band_sees_step {
                    assert!(
                        (js - dg[i]).abs() < 1e-12,
                        "k {k} row {i}: {js} vs {}",
                        dg[i]
                    );
                }
            }
            if let (Jacobian::Band(a), Some(b)) = (&jac, before) {
                for j in 0..k {
                    assert_eq!(a.get(0, j), b.get(0, j), "row 0 moved");
                    for i in 0..k {
                        if i.abs_diff(j) > band {
                            assert_eq!(a.get(i, j), 0.0, "({i}, {j}) outside the band");
                        }
                    }
                }
            }
        }
    }

    /// The quasi-Newton iteration with the band Jacobian (24 cycles, beyond the dense
    /// reach) and the Gauss-Seidel sweeps (each cycle solved for its own consistency by
    /// false position, a different algorithm on the same fixed point) reach the same Phase
    /// II durations.
    #[test]
    fn the_band_iteration_and_the_sweeps_reach_the_same_fixed_point() {
        let robot = Robot {
            core_radius_m: 0.15,
            legs: 3,
            leg_length_m: 0.6,
            core_mass_kg: 5.0,
            core_inertia_kgm2: Some(0.0562),
            leg_mass_kg: 1.0,
            ..Robot::default()
        };
        let gait = Gait {
            theta0_deg: 70.0,
            r10_m: 0.15,
            profile: Profile::ConstantRate { rate_mps: 0.3 },
            impact_model: ImpactModel::Paper,
        };
        let model = Model::new(&robot, &gait).unwrap();
        let k = 24;
        assert!(k > DENSE_JACOBIAN_MAX_CYCLES);
        let params = SimulationParams {
            cycles: k as u32,
            sample_rate_hz: 0.0,
            ..SimulationParams::default()
        };
        let run = solve_with_legs(&model, &params);
        assert!(run.consistent && run.sweeps == 0 && run.newton_iterations > 0);
        let mut motion = solve(&model, &params);
        let guess: Vec<f64> = motion.spans.iter().map(|s| s.t2e - s.t1e).collect();
        let mut t2 = guess.clone();
        let mut slopes = Vec::new();
        let mut change = f64::INFINITY;
        for _ in 0..MAX_SWEEPS {
            let x = t2.clone();
            let (pass, ok, _) = sweep(&mut motion, &mut t2, k, false, &guess, &mut slopes);
            assert!(ok && !pass.stalled);
            change = t2
                .iter()
                .zip(&x)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            if change <= FIXED_POINT_TOL_S {
                break;
            }
        }
        assert!(
            change <= FIXED_POINT_TOL_S,
            "the sweeps did not converge: {change:e}"
        );
        let worst = run
            .motion
            .spans
            .iter()
            .zip(&t2)
            .map(|(s, d)| ((s.t2e - s.t1e) - d).abs())
            .fold(0.0, f64::max);
        assert!(
            worst < 5.0 * FIXED_POINT_TOL_S,
            "durations differ by {worst:e} s"
        );
    }
}
