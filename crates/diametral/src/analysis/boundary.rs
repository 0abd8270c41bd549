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
//! * the true local minimum around the worst grid instant, by golden-section search over the
//!   mode's grid parameter (time in Phase I, beta in Phase II) between the neighbouring check
//!   points.
//!
//! Heights are computed directly from the core's state and the leg schedule
//! ([`crate::motion::run::core_state`], [`crate::motion::run::leg_protrusion`]), the same
//! functions the output samples use.

use crate::motion::phase_two::PhaseTwoEnd;
use crate::motion::run::{
    EventKind, Mode, Motion, Sample, core_state, leg_protrusion, phase_two_sample,
};

/// Which clearance: a free end's height [m] or a swing end's ratio to a locked leg's.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Free,
    Swing,
}

/// The state of cycle `c`'s `mode` at local time `tau`, marked as the mode's last instant
/// when `at_end` (so that a leg lifting off or landing then is still in its old segment).
fn state_at(m: &Motion, mode: Mode, c: u32, tau: f64, at_end: bool) -> Sample {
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

/// Height of end `e` (0-based) above the ground at state `s` [m], and the height it would
/// have with its leg locked at the largest extension.
fn end_height(m: &Motion, s: &Sample, e: usize) -> (f64, f64) {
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
    let sin_a = (s.core_angle_rad + e as f64 * model.geometry.phi_rad).sin();
    (
        s.center.y + (r + p) * sin_a,
        s.center.y + (r + model.geometry.max_extension_m) * sin_a,
    )
}

/// The clearance value of end `e` of kind `kind` at state `s` (the ratio as in
/// [`super::checks::dynamic_extrema`]).
fn value(m: &Motion, s: &Sample, e: usize, kind: Kind) -> f64 {
    let (h, locked) = end_height(m, s, e);
    match kind {
        Kind::Free => h,
        Kind::Swing if locked > 0.0 => h / locked,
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

/// Lowers the grid's extremes `free` and `swing` by the exact event instants and the refined
/// minimum around each worst grid instant (see the module docs).
pub fn include_boundaries_and_minima(
    m: &Motion,
    free: &mut Option<(f64, f64, usize)>,
    swing: &mut Option<(f64, f64, usize)>,
) {
    if m.spans.is_empty() || m.schedule.legs.is_empty() {
        return;
    }
    let n_ends = 2 * m.model.robot.legs as usize;
    let grid_free = *free;
    let grid_swing = *swing;
    // Exact event instants.
    for (ci, span) in m.spans.iter().enumerate() {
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
                    // On the ground by definition: the lifting end at lift-off (and when a
                    // stalled robot falls back onto it), the landing end at touchdown.
                    if mode == Mode::PhaseTwo
                        && ((j == 0 && (!at_end || !span.completed))
                            || (j == 2 % n_ends && at_end && span.completed))
                    {
                        continue;
                    }
                    let v = value(m, &s, e, kind);
                    match kind {
                        Kind::Free => offer(free, v, s.t_s, e),
                        Kind::Swing => offer(swing, v, s.t_s, e),
                    }
                }
            }
        }
    }
    // True minima around the worst grid instants.
    for (grid, kind, best) in [
        (grid_free, Kind::Free, free),
        (grid_swing, Kind::Swing, swing),
    ] {
        if let Some((g, r)) = grid.and_then(|g| refine(m, g, kind).map(|r| (g, r))) {
            offer(best, r.0, r.1, g.2);
        }
    }
}

/// The cycle and mode containing time `t` (a grid instant is interior to its mode).
fn locate(m: &Motion, t: f64) -> Option<(u32, Mode)> {
    m.spans.iter().enumerate().find_map(|(ci, s)| {
        if t > s.t1s && t < s.t1e {
            Some((ci as u32, Mode::PhaseOne))
        } else if t > s.t1e && t < s.t2e {
            Some((ci as u32, Mode::PhaseTwo))
        } else {
            None
        }
    })
}

/// Golden-section search for the least value of end `g.2` between the check points around
/// the grid instant `g.1`: in time over Phase I, in beta over Phase II (the grid's own
/// parameters). Returns (value, time).
fn refine(m: &Motion, g: (f64, f64, usize), kind: Kind) -> Option<(f64, f64)> {
    let (c, mode) = locate(m, g.1)?;
    let e = g.2;
    let span = m.spans[c as usize];
    let pts = f64::from(m.params.check_points_per_mode);
    match mode {
        Mode::PhaseOne => {
            let dur = span.t1e - span.t1s;
            let tau = g.1 - span.t1s;
            let h = dur / pts;
            let f = |x: f64| value(m, &core_state(m, mode, c, x), e, kind);
            let (x, v) = golden(f, (tau - h).max(0.0), (tau + h).min(dur));
            Some((v, span.t1s + x))
        }
        Mode::PhaseTwo if m.leg_cycle(c).is_some() => {
            // With leg mass the grid is uniform in time.
            let dur = span.t2e - span.t1e;
            let tau = g.1 - span.t1e;
            let h = dur / pts;
            let f = |x: f64| value(m, &core_state(m, mode, c, x), e, kind);
            let (x, v) = golden(f, (tau - h).max(0.0), (tau + h).min(dur));
            Some((v, span.t1e + x))
        }
        Mode::PhaseTwo => {
            let p2 = span.phase_two;
            let tau = g.1 - span.t1e;
            let (top, falling) = match p2.end {
                PhaseTwoEnd::Touchdown { .. } => (p2.beta_end, false),
                PhaseTwoEnd::Stall { apex_beta, .. } => {
                    (apex_beta, 2.0 * tau > span.t2e - span.t1e)
                }
            };
            let beta = p2.state(tau).beta;
            let step = match p2.end {
                PhaseTwoEnd::Touchdown { .. } => (top - p2.beta_start) / pts,
                PhaseTwoEnd::Stall { .. } => 2.0 * (top - p2.beta_start) / pts,
            };
            let lo = (beta - step).max(p2.beta_start);
            let hi = (beta + step).min(top);
            if hi <= lo {
                return None;
            }
            let at = |b: f64| {
                let (t, s) = p2.state_at_beta(b, falling);
                (t, phase_two_sample(m, c, t, &s))
            };
            let f = |b: f64| value(m, &at(b).1, e, kind);
            let (b, v) = golden(f, lo, hi);
            Some((v, span.t1e + at(b).0))
        }
    }
}

/// Golden-section search for the minimum of `f` inside (a, b) (to 1e-6 of the interval);
/// returns the argument and the value. The ends are not evaluated: they are check points
/// or mode boundaries, which the grid and the event-instant pass cover (and where a
/// lifting or landing end is on the ground by definition).
fn golden(f: impl Fn(f64) -> f64, mut a: f64, mut b: f64) -> (f64, f64) {
    let k = 0.5 * (5f64.sqrt() - 1.0);
    let mut x1 = b - k * (b - a);
    let mut x2 = a + k * (b - a);
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..30 {
        if f1 <= f2 {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - k * (b - a);
            f1 = f(x1);
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + k * (b - a);
            f2 = f(x2);
        }
    }
    if f1 <= f2 { (x1, f1) } else { (x2, f2) }
}
