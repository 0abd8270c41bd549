//! Clearance at the mode boundaries and between check points.
//!
//! The check grid ([`super::checks::dynamic_extrema`]) samples `check_points_per_mode`
//! interior instants of every mode. A leg end's lowest point can fall at a mode boundary
//! (feasible-72: the lowest free end is at the braking instant, 0.2055 m, where the interior
//! grid saw 0.2083 m) or between two check points. This module adds both:
//!
//! * every free end's height, and every swing end's clearance ratio, at the exact event
//!   instants of every cycle (the start and end of each mode; a lifting end at its lift-off
//!   or when a stalled robot falls back onto it, and a landing end at its touchdown, are on
//!   the ground by definition and excluded there);
//! * the true minimum inside the bracket of every local minimum of every end's grid values
//!   in every mode (the grid instant no higher than its neighbours, the bracket reaching to
//!   the neighbouring check points, or to the mode's end from its first or last check
//!   point), by Brent's method ([`crate::math::minimize`]) over the mode's grid parameter (time in Phase I, beta
//!   in Phase II over the rise and the fall back after a stall; time with leg mass). Refining
//!   only the worst grid instant could miss a lower minimum of another end, mode or
//!   stretch between check points. A bracket is searched only where it can reach the lowest
//!   value known so far: when its grid value minus four times its second difference is no
//!   higher (for a parabola the minimum lies below the lowest grid value of its bracket by
//!   at most an eighth of the second difference: a 32-fold margin), brackets taken from the
//!   lowest grid value up. A bracket that reaches a mode's end (the first or last check
//!   point's) is skipped when the end's exact value there (from the event-instant pass)
//!   shows that no point of the bracket can be lower than it ([`crate::math::minimize::end_bracket_is_monotone`],
//!   and where the curvature is too large at the grid's scale the same proof one scale
//!   closer to the end, [`crate::math::minimize::end_half_step_is_monotone`], three more
//!   evaluations): a search there would only crawl to the mode's end, whose value is
//!   already taken.
//!
//! Heights are computed directly from the core's state and the leg schedule
//! ([`crate::motion::run::core_state`], [`crate::motion::run::leg_protrusion`]), the same
//! functions the output samples use.

use crate::analysis::forces::refine::{phase_two_param, time_at_param};
use crate::math::minimize::{
    Tolerance, Untrusted, brent_min, end_bracket_is_monotone, end_bracket_may_be_monotone,
    end_half_step_is_monotone, vertex_min,
};
use crate::motion::phase_two::{PhaseTwoEnd, PhaseTwoState};
use crate::motion::run::{
    EventKind, Mode, Motion, Sample, core_state, leg_protrusion, phase_two_sample,
};
use crate::motion::schedule::{Segment, repeats_an_earlier_cycle};

/// A local minimum of one end's values over the check grid of one mode: a grid instant no
/// higher than its neighbours (a mode's first or last instant has one neighbour, the mode
/// end is the other side of its bracket). The true minimum of that stretch lies between the
/// neighbouring grid instants (refined below).
#[derive(Debug, Clone, Copy)]
pub(crate) struct GridMinimum {
    /// The value at the grid instant.
    pub value: f64,
    /// The second difference `left + right - 2 value` (twice `right - value` or `left -
    /// value` with one neighbour): how far the stretch can dip below `value`.
    pub d2: f64,
    /// Cycle.
    pub cycle: u32,
    /// Mode.
    pub mode: Mode,
    /// Index of the grid instant in the mode.
    pub index: u32,
    /// End.
    pub end: u32,
    /// A swing end's ratio (not a free end's height).
    pub swing: bool,
}

/// How far protrusion `p` falls short of the locked extension `x` [m]: zero within rounding
/// (1e-14 of the extension; an end's protrusion is computed as the leg travel minus the other
/// end's, so an end at `x` can be off by an ulp, which the ratio of a swing end near the
/// ground would magnify).
#[inline(always)]
pub(crate) fn shortfall(x: f64, p: f64) -> f64 {
    let d = x - p;
    if d.abs() <= 1e-14 * x.abs() { 0.0 } else { d }
}

/// Which clearance: a free end's height [m] or a swing end's ratio to a locked leg's.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Free,
    Swing,
}

/// The state of cycle `c`'s `mode` at local time `tau`, marked as the mode's last instant
/// when `at_end` (so that a leg lifting off or landing then is still in its old segment).
pub(crate) fn state_at(m: &Motion, mode: Mode, c: u32, tau: f64, at_end: bool) -> Sample {
    let mut s = core_state(m, mode, c, tau);
    if at_end {
        let span = &m.spans[c as usize];
        s.event = Some(match mode {
            Mode::PhaseOne => EventKind::Braking,
            Mode::PhaseTwo if span.completed => EventKind::Touchdown,
            Mode::PhaseTwo => EventKind::FallBack,
        });
    }
    s
}

/// Height of end `e` (0-based) above the ground at state `s` [m], the height it would
/// have with its leg locked at the largest extension, and the shortfall of its protrusion
/// from that extension times the sine of its direction (locked minus height).
fn end_height(m: &Motion, s: &Sample, e: usize) -> (f64, f64, f64) {
    let model = &m.model;
    let n = model.robot.legs as usize;
    let r = model.robot.core_radius_m;
    let leg = e % n;
    let (p_ref, _) = leg_protrusion(m, leg, s);
    let p = if e < n {
        p_ref
    } else {
        model.leg_travel_m() - p_ref
    };
    let x = model.geometry.max_extension_m;
    let sin_a = (s.core_angle_rad + e as f64 * model.geometry.phi_rad).sin();
    (
        s.center.y + (r + p) * sin_a,
        s.center.y + (r + x) * sin_a,
        shortfall(x, p) * sin_a,
    )
}

/// Below this height [m] of a locked end a swing end's ratio is not refined: the end meets
/// the ground at the mode's end there (lift-off, touchdown, fall back), where the ratio is
/// 0/0 and its value rounding (the instant itself is excluded by definition).
const RATIO_FLOOR_M: f64 = 1e-6;

/// The clearance value of end `e` of kind `kind` at state `s` (the ratio as in
/// [`super::checks::dynamic_extrema`], `1 - shortfall / locked`, exact at the locked
/// extension).
fn value(m: &Motion, s: &Sample, e: usize, kind: Kind) -> f64 {
    let (h, locked, short) = end_height(m, s, e);
    match kind {
        Kind::Free => h,
        Kind::Swing if locked > 0.0 => 1.0 - short / locked,
        Kind::Swing => h,
    }
}

/// [`value`] where a refinement may take it: not where a swing end's locked height is below
/// [`RATIO_FLOOR_M`] (+inf there).
fn refined_value(m: &Motion, s: &Sample, e: usize, kind: Kind) -> f64 {
    let (h, locked, short) = end_height(m, s, e);
    match kind {
        Kind::Free => h,
        Kind::Swing if locked.abs() < RATIO_FLOOR_M => f64::INFINITY,
        Kind::Swing if locked > 0.0 => 1.0 - short / locked,
        Kind::Swing => h,
    }
}

/// The kind of end `e` in `mode` of cycle `c` (`None` for a contact end).
fn kind_of(m: &Motion, mode: Mode, c: u32, e: usize) -> Option<Kind> {
    let n_ends = 2 * m.model.robot.legs as usize;
    let j = (e + n_ends - (c as usize % n_ends)) % n_ends;
    let completed = m.spans[c as usize].completed;
    match mode {
        Mode::PhaseOne if j == 0 || j == 1 => None,
        Mode::PhaseOne => Some(Kind::Free),
        Mode::PhaseTwo if j == 1 => None,
        Mode::PhaseTwo if j == 0 || (completed && j == 2 % n_ends) => Some(Kind::Swing),
        Mode::PhaseTwo => Some(Kind::Free),
    }
}

/// Lowers `best` = (value, time, end) to `(v, t, e)` when strictly lower (or as low and
/// earlier).
fn offer(best: &mut Option<(f64, f64, usize)>, v: f64, t: f64, e: usize) {
    if !v.is_finite() {
        return;
    }
    match best {
        Some(b) if v > b.0 || (v == b.0 && t >= b.1) => {}
        _ => *best = Some((v, t, e)),
    }
}

/// Lowers the grid's extremes `free` and `swing` by the exact event instants and the true
/// minima inside the brackets of the grid's local `minima` (see the module docs; `minima` is
/// reordered).
///
/// `at_ends` is a scratch buffer: every end's value at each mode's two ends (NaN where the
/// end is in contact or on the ground by definition), indexed by [`end_value_index`].
pub(crate) fn include_boundaries_and_minima(
    m: &Motion,
    minima: &mut [GridMinimum],
    at_ends: &mut Vec<f64>,
    free: &mut Option<(f64, f64, usize)>,
    swing: &mut Option<(f64, f64, usize)>,
) {
    if m.spans.is_empty() || m.schedule.legs.is_empty() {
        return;
    }
    let n_ends = 2 * m.model.robot.legs as usize;
    at_ends.clear();
    at_ends.resize(m.spans.len() * 4 * n_ends, f64::NAN);
    // Exact event instants, but not of an end whose motion an earlier solved cycle already
    // had, with its event instants (the grid skips those ends too, so no grid minimum of
    // theirs reads `at_ends`).
    let n = m.model.robot.legs as usize;
    let periodic = m.ends_repeat();
    for (ci, span) in m.spans.iter().enumerate() {
        if periodic && (0..n_ends).all(|j| repeats_an_earlier_cycle(n, ci, j)) {
            continue;
        }
        let c = ci as u32;
        for (mode, t0, t1) in [
            (Mode::PhaseOne, span.t1s, span.t1e),
            (Mode::PhaseTwo, span.t1e, span.t2e),
        ] {
            if t1 <= t0 {
                continue;
            }
            for (tau, at_end) in [(0.0, false), (t1 - t0, true)] {
                let s = state_at(m, mode, c, tau, at_end);
                for e in 0..n_ends {
                    let Some(kind) = kind_of(m, mode, c, e) else {
                        continue;
                    };
                    let j = (e + n_ends - ci % n_ends) % n_ends;
                    if periodic && repeats_an_earlier_cycle(n, ci, j) {
                        continue;
                    }
                    // On the ground by definition: the lifting end at lift-off (and when a
                    // stalled robot falls back onto it), the landing end at touchdown.
                    if mode == Mode::PhaseTwo
                        && ((j == 0 && (!at_end || !span.completed))
                            || (j == 2 % n_ends && at_end && span.completed))
                    {
                        continue;
                    }
                    let v = value(m, &s, e, kind);
                    at_ends[end_value_index(n_ends, c, mode, at_end, e)] = v;
                    match kind {
                        Kind::Free => offer(free, v, s.t_s, e),
                        Kind::Swing => offer(swing, v, s.t_s, e),
                    }
                }
            }
        }
    }
    // True minima inside the brackets that can reach the lowest value, lowest grid value
    // first (so the bound is tight early).
    // Equal grid values at the same instant of the same mode are the same end's motion in
    // another solved cycle (the motion relative to the contacts repeats, with the ends
    // rotated): refined once, in the earliest cycle (whose instant is reported).
    // A minimum whose reach is above the lowest value already known is passed over below
    // (that value only falls): dropped before the sort, which then orders only the few that
    // can matter (most of them with many legs).
    let (free_0, swing_0) = (free.map(|b| b.0), swing.map(|b| b.0));
    let kept = partition_reaching(minima, free_0, swing_0);
    let minima = &mut minima[..kept];
    minima.sort_unstable_by(|a, b| {
        a.value
            .total_cmp(&b.value)
            .then(a.cycle.cmp(&b.cycle))
            .then(a.end.cmp(&b.end))
    });
    let mut last: Option<&GridMinimum> = None;
    for g in minima.iter() {
        let repeat = last.is_some_and(|l| {
            l.value == g.value
                && l.d2 == g.d2
                && l.mode == g.mode
                && l.index == g.index
                && l.swing == g.swing
        });
        if repeat {
            continue;
        }
        let (kind, best) = if g.swing {
            (Kind::Swing, &mut *swing)
        } else {
            (Kind::Free, &mut *free)
        };
        if best.is_some_and(|b| reach(g) > b.0) {
            continue;
        }
        // A bracket reaching the mode's end: its end value is already offered above.
        let pts = m.params.check_points_per_mode;
        let at_end = if pts < 2 {
            None
        } else if g.index == 0 {
            Some(false)
        } else if g.index == pts - 1 {
            Some(true)
        } else {
            None
        };
        let same_kind = kind_of(m, g.mode, g.cycle, g.end as usize) == Some(kind);
        if let Some(at_end) = at_end.filter(|_| same_kind) {
            let b = at_ends[end_value_index(n_ends, g.cycle, g.mode, at_end, g.end as usize)];
            // A flat run from the mode's end (its exact value and the first two check points
            // equal, as a swing end held at the locked extension gives, ratio exactly 1):
            // the grid's rule for flat runs, which hold nothing below them.
            if b == g.value && g.d2 == 0.0 {
                continue;
            }
            let (f0, f1) = (g.value, g.value + 0.5 * g.d2);
            if end_bracket_may_be_monotone(b, f0, f1) {
                let q = 0.25 / f64::from(pts);
                let sq = if at_end { 1.0 - q } else { q };
                let fq = refined_value(
                    m,
                    &pose_at_param(m, g.mode, g.cycle, sq),
                    g.end as usize,
                    kind,
                );
                if end_bracket_is_monotone(b, fq, f0, f1) {
                    continue;
                }
                // One scale closer to the end (h/16, h/8, 3h/8 from it), as the force
                // refinement's end brackets.
                let (end, h) = if at_end {
                    (1.0, -1.0 / f64::from(pts))
                } else {
                    (0.0, 1.0 / f64::from(pts))
                };
                let z = [0.0625, 0.125, 0.375].map(|u| {
                    let pose = pose_at_param(m, g.mode, g.cycle, end + u * h);
                    refined_value(m, &pose, g.end as usize, kind)
                });
                if end_half_step_is_monotone(b, fq, f0, f1, z) {
                    continue;
                }
            }
        }
        // A swing bracket whose ratio cannot fall below 1 (the lifting end just after
        // lift-off, the landing end just before touchdown) when 1 is already known, earlier.
        if kind == Kind::Swing && best.is_some_and(|b| swing_bracket_cannot_lower(m, g, b)) {
            continue;
        }
        last = Some(g);
        if let Some((v, t)) = refine(m, g, kind) {
            offer(best, v, t, g.end as usize);
        }
    }
}

/// The lowest value the bracket of grid minimum `g` can reach (a parabola through its grid
/// values dips below the lowest by at most an eighth of the second difference: a 32-fold
/// margin, and 1e-12 of the value for rounding).
fn reach(g: &GridMinimum) -> f64 {
    g.value - 4.0 * g.d2.max(0.0) - 1e-12 * g.value.abs()
}

/// Moves the minima that can reach below the lowest free (`free`) and swing (`swing`) value
/// known (every one where none is known) to the front of `minima`, in their order; returns
/// how many.
fn partition_reaching(minima: &mut [GridMinimum], free: Option<f64>, swing: Option<f64>) -> usize {
    let mut kept = 0;
    for i in 0..minima.len() {
        let g = minima[i];
        let best = if g.swing { swing } else { free };
        if best.is_none_or(|b| reach(&g) <= b) {
            minima[kept] = g;
            kept += 1;
        }
    }
    kept
}

/// Where end `e`'s value at the start (`at_end` false) or end of `mode` of cycle `c` is kept
/// in [`include_boundaries_and_minima`]'s buffer.
#[inline]
fn end_value_index(n_ends: usize, c: u32, mode: Mode, at_end: bool, e: usize) -> usize {
    let m = match mode {
        Mode::PhaseOne => 0,
        Mode::PhaseTwo => 1,
    };
    ((c as usize * 2 + m) * 2 + usize::from(at_end)) * n_ends + e
}

/// The sample of `mode` of cycle `c` at grid parameter `s` in (0, 1) (the grid's own
/// parameterisation, as [`crate::analysis::forces::refine::fill_at_param`]), and its time,
/// for the heights of the ends: in the closed-form Phase II only the pose and the time are
/// computed, the pendulum's rate and acceleration are left zero (a height needs neither;
/// this saves a sine, a square root and a cosine per instant of a search), so the sample's
/// velocity, acceleration and kinetic energy are not the motion's there.
fn pose_at_param(m: &Motion, mode: Mode, c: u32, s: f64) -> Sample {
    let span = &m.spans[c as usize];
    match mode {
        Mode::PhaseOne => core_state(m, mode, c, (span.t1e - span.t1s) * s),
        // With leg mass the grid is uniform in time.
        Mode::PhaseTwo if m.leg_cycle(c).is_some() => {
            core_state(m, mode, c, (span.t2e - span.t1e) * s)
        }
        Mode::PhaseTwo => {
            let p2 = &span.phase_two;
            let (beta, falling) = phase_two_param(p2, s);
            let pose = PhaseTwoState {
                beta,
                beta_rate: 0.0,
                beta_accel: 0.0,
            };
            phase_two_sample(m, c, p2.time_at_beta(beta, falling), &pose)
        }
    }
}

/// Whether no point inside the bracket of swing grid minimum `g` can replace `best` (value,
/// time): true when `best` is below 1, or is 1 no later than the bracket's start, and every
/// refined value in the bracket is at least 1 (or +inf). With massless legs, in Phase II:
///
/// * the end points below the core's centre (the sine `sin_a` of its direction negative):
///   its direction turns with the pivot angle beta, linearly in the grid parameter, so
///   negative (below -1e-9) at both ends of a bracket turning less than 90 degrees, it is
///   negative throughout (its magnitude no less than at an end);
/// * the locked end's height `y + (r + x) sin_a` is a sinusoid in beta; over less than 90
///   degrees, positive at one end, it has no interior minimum (one, -A, would put both ends
///   below -A cos 90 deg = 0), so it is at least its value at the ends: above
///   -[`RATIO_FLOOR_M`] / 2, so every point is within the floor (+inf) or above it;
/// * the end's leg is in one free segment (a hold or a rest-to-rest quintic, monotone) over
///   the bracket, so its protrusion is at most the larger of the segment's two, which with
///   eight ulps of the leg travel for the arithmetic is within [`shortfall`]'s rounding of
///   the locked extension `x` or below it: the shortfall is not negative.
///
/// Then the ratio `1 - shortfall sin_a / locked` is at least 1, exactly so in floating point
/// (1 plus a non-negative number): the searches this skips (about 80 evaluations a
/// four-legs design) only crawled to the lifting end's lift-off or the landing end's
/// touchdown, where the ratio tends to 1 (0/0 at the instant itself), and stopped on the
/// plateau of exactly 1 the shortfall's rounding gives next to the floor, a value equal to
/// the one already known and later.
fn swing_bracket_cannot_lower(m: &Motion, g: &GridMinimum, best: (f64, f64, usize)) -> bool {
    // A grid value clearly below 1 (the grid's arithmetic differs from the refinement's
    // by rounding) already refutes it, the common case of a swing minimum away from the
    // contacts: no poses computed. Only a shortcut: a `false` here searches as before.
    if best.0 > 1.0
        || g.value < 1.0 - 1e-9
        || g.mode != Mode::PhaseTwo
        || m.leg_cycle(g.cycle).is_some()
    {
        return false;
    }
    let (lo, hi) = bracket(m, g);
    if hi <= lo {
        return false;
    }
    let span = &m.spans[g.cycle as usize];
    let stall = matches!(span.phase_two.end, PhaseTwoEnd::Stall { .. });
    if stall && lo < 0.5 && hi > 0.5 {
        return false;
    }
    let (a, b) = (
        pose_at_param(m, g.mode, g.cycle, lo),
        pose_at_param(m, g.mode, g.cycle, hi),
    );
    if best.0 == 1.0 && best.1 > a.t_s {
        return false;
    }
    if (b.beta - a.beta).abs() >= std::f64::consts::FRAC_PI_2 {
        return false;
    }
    let model = &m.model;
    let e = g.end as usize;
    let phi = model.geometry.phi_rad;
    let sines = [a.core_angle_rad, b.core_angle_rad].map(|c| (c + e as f64 * phi).sin());
    if !(sines[0] < -1e-9 && sines[1] < -1e-9) {
        return false;
    }
    let (la, lb) = (end_height(m, &a, e).1, end_height(m, &b, e).1);
    if !(la.min(lb) > -0.5 * RATIO_FLOOR_M && la.max(lb) > 0.0) {
        return false;
    }
    let n = model.robot.legs as usize;
    let (t1, q0, q1) = match *m.schedule.segment(e % n, a.t_s) {
        Segment::Move { t1, p0, p1, .. } => (t1, p0, p1),
        Segment::Hold { t1, p, .. } => (t1, p, p),
        Segment::Contact { .. } => return false,
    };
    if t1 < b.t_s {
        return false;
    }
    let travel = model.leg_travel_m();
    let end_p = |q: f64| if e < n { q } else { travel - q };
    let x = model.geometry.max_extension_m;
    end_p(q0).max(end_p(q1)) - x + 8.0 * f64::EPSILON * travel.abs() <= 1e-14 * x.abs()
}

/// The bracket of grid minimum `g` in the grid parameter: from the check point before to
/// the one after (the mode's end beyond its first and last).
fn bracket(m: &Motion, g: &GridMinimum) -> (f64, f64) {
    let pts = f64::from(m.params.check_points_per_mode);
    let i = f64::from(g.index);
    (((i - 0.5) / pts).max(0.0), ((i + 1.5) / pts).min(1.0))
}

/// The least value of end `g.end` in the bracket of the grid minimum `g`: over the grid
/// parameter from the check point before to the one after (the mode's end beyond its first
/// and last). Returns (value, time).
fn refine(m: &Motion, g: &GridMinimum, kind: Kind) -> Option<(f64, f64)> {
    let (lo, hi) = bracket(m, g);
    if hi <= lo {
        return None;
    }
    let e = g.end as usize;
    let span = &m.spans[g.cycle as usize];
    let stall = matches!(span.phase_two.end, PhaseTwoEnd::Stall { .. });
    if g.mode == Mode::PhaseTwo && m.leg_cycle(g.cycle).is_none() && stall && lo < 0.5 && hi > 0.5 {
        // Across a stall's apex time goes as the square root of the angle: search in time,
        // in which the motion is smooth.
        let (t_lo, t_hi) = (
            time_at_param(m, g.cycle, g.mode, lo) - span.t1e,
            time_at_param(m, g.cycle, g.mode, hi) - span.t1e,
        );
        let f = |t: f64| refined_value(m, &core_state(m, g.mode, g.cycle, t), e, kind);
        let (t, v) = least(f, t_lo, t_hi);
        return Some((v, span.t1e + t));
    }
    let f = |s: f64| refined_value(m, &pose_at_param(m, g.mode, g.cycle, s), e, kind);
    let (s, v) = least(f, lo, hi);
    Some((v, pose_at_param(m, g.mode, g.cycle, s).t_s))
}

/// The search's tolerance, as a fraction of its bracket (in the grid parameter, or in time
/// across a stall's apex).
const SEARCH_TOL: f64 = 1e-6;

/// The vertex step of the located minimum ([`vertex_min`]), as a fraction of the bracket:
/// 40 times the search's tolerance.
const VERTEX_STEP: f64 = 4e-5;

/// The least value of `f` inside (a, b): Brent's method ([`brent_min`]) to [`SEARCH_TOL`] of
/// the bracket, then the vertex of the parabola around its result ([`vertex_min`]), which
/// locates a smooth minimum to ~1e-10 of the bracket (the same instant under any rounding
/// of the arithmetic) with its value exact to rounding. Returns the argument and the
/// value. The ends are not evaluated: they are check points or mode boundaries, which the
/// grid and the event-instant pass cover (and where a lifting or landing end is on the
/// ground by definition).
fn least(f: impl Fn(f64) -> f64, a: f64, b: f64) -> (f64, f64) {
    let w = (b - a).abs();
    let tol = Tolerance {
        rel: 0.0,
        abs: SEARCH_TOL * w,
    };
    let m = brent_min(&f, a, b, None, tol);
    // Where the vertex cannot be trusted: on a plateau the search's value stands (any
    // instant of it is a minimum to rounding); where the function is curved but not a
    // parabola at the vertex's scale (the vertex beyond its step, or above the search's
    // point), the search goes on to the tight tolerance.
    let m = match vertex_min(&f, m, VERTEX_STEP * w, a, b) {
        Ok(v) => v,
        Err(Untrusted::NotParabolic) => brent_min(&f, a, b, Some((m.x, m.f)), TIGHT_TOL),
        Err(_) => m,
    };
    (m.x, m.f)
}

/// The tolerance where the vertex is not used: 1e-9 of the parameter, so that the value
/// at a smooth minimum is exact to rounding.
const TIGHT_TOL: Tolerance = Tolerance {
    rel: 1e-9,
    abs: 1e-12,
};
