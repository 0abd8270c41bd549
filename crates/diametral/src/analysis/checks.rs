//! Feasibility checks. Each has a pass/fail, a signed margin (positive = passes by that
//! much, in the check's unit), a one-line reason and, where it varies in time, when it is
//! worst.

use super::boundary::{GridMinimum, shortfall};
use crate::math::elliptic::carlson_rf;
use crate::model::Model;
use crate::motion::phase_two::{PhaseTwo, PhaseTwoEnd};
use crate::motion::phase_two_legs::LegPhaseTwo;
use crate::motion::run::{Mode, Motion};
use crate::motion::schedule::{Segment, quintic_blend, repeats_an_earlier_cycle};

pub use crate::analysis::check_kind::{
    Check, CheckKind, CheckValue, DynamicExtrema, Measurements, StaticMeasure,
};

/// The static numbers of `model` (no motion): what the static checks read.
pub fn static_measure(model: &Model) -> StaticMeasure {
    let g = &model.geometry;
    let robot = &model.robot;
    let (lo, hi) = g.theta0_range_deg;
    // Lowest C over the gait is h (Phase I: y = R[cos phi - cos(phi + 2 theta)] is least at
    // the ends of [beta0, theta0]; Phase II: y = rho sin beta >= rho sin theta0). Contact
    // ends span [r10, max_extension]; the opposite end of a leg protrudes L - 2r - p. Free
    // legs move monotonically between such values.
    // Eq. (5), corrected: 1/2 J beta-dot+^2 >= M_d g rho (1 - sin theta0) with beta-dot+ from
    // the impact model, expressed as the least speed of C before braking.
    let p1 = &model.phase_one;
    let end = p1.state(p1.duration_s());
    let speed = end.velocity.norm();
    let probe = p1.state_from_extension(g.max_extension_m, 1.0, 0.0);
    let gain = crate::motion::transition::braking(model.gait.impact_model, p1, &probe, model.mass)
        .rate_after
        / probe.velocity.norm();
    let need = model.required_beta_rate() / gain;
    StaticMeasure {
        legs: robot.legs,
        theta0_deg: model.gait.theta0_deg,
        theta0_lo_deg: lo,
        theta0_hi_deg: hi,
        r10_m: model.gait.r10_m,
        min_protrusion_m: robot.min_protrusion_m,
        transition_height_m: g.transition_height_m,
        core_radius_m: robot.core_radius_m,
        max_extension_m: g.max_extension_m,
        max_protrusion_m: robot.max_protrusion_m(),
        speed_before_braking_mps: speed,
        speed_needed_mps: need,
        impact_model: model.gait.impact_model,
        simulated_apex: None,
    }
}

/// Checks that need no simulation: theta0 range, r_{1,0}, core clearance, leg travel and
/// the Phase II energy condition (the corrected Eq. 5).
pub fn static_checks(model: &Model) -> Vec<Check> {
    let statics = static_measure(model);
    Measurements {
        statics: Some(&statics),
        clearance: None,
        forces: None,
        impulses: None,
    }
    .checks()
}

/// One instant of the check grid, relative to its mode: time since the mode's start,
/// centre height, sin/cos of the direction of the cycle's rear end (end c) from C, and the
/// rear and front contact protrusions.
#[derive(Debug, Clone, Copy, Default)]
struct GridPoint {
    tau: f64,
    y: f64,
    sin_b: f64,
    cos_b: f64,
    r1: f64,
    r2: f64,
}

/// Reusable buffers of [`dynamic_extrema_with`]: owned by the caller (one per worker), so a
/// design evaluation allocates nothing once they have grown.
#[derive(Debug, Default, Clone)]
pub struct ClearanceScratch {
    p1: Vec<GridPoint>,
    p2: Vec<GridPoint>,
    rot: Vec<(f64, f64)>,
    cursor: Vec<usize>,
    plans: Vec<Plan>,
    half: Vec<(f64, f64)>,
    /// Every local minimum of every end's scan (filled by [`grid_extrema_with`]).
    pub(crate) minima: Vec<GridMinimum>,
    /// One end's local minima in one mode: (value, second difference, grid index).
    local: Vec<(f64, f64, u32)>,
    /// Every end's value at every mode's ends (see `boundary::include_boundaries_and_minima`).
    at_ends: Vec<f64>,
}

/// The least of sin over the angle interval [lo, hi] (hi - lo < 2 pi) [rad], given the sines
/// `sin_lo`, `sin_hi` of its ends.
fn min_sin(lo: f64, hi: f64, sin_lo: f64, sin_hi: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let k = ((lo - 1.5 * PI) / TAU).ceil();
    if 1.5 * PI + k * TAU <= hi {
        -1.0
    } else {
        sin_lo.min(sin_hi)
    }
}

/// sin(a + j phi) from (sin a, cos a) and (sin j phi, cos j phi) (the grid's table): the
/// sines of the floor's angle range for every end from one `sin_cos` per end of the range
/// (a few ulps from the direct sine, far inside the floor's 1e-12 m shave).
#[inline]
fn rotated_sin((s, c): (f64, f64), (sj, cj): (f64, f64)) -> f64 {
    s * cj + c * sj
}

/// A floor under the height of a free end over a mode [m], from the range [lo, hi] of its
/// direction angle with the sines of its ends, the floor `y_lo` of the centre's height and
/// the range [p_lo, p_hi] of its protrusion (0 <= p_lo <= p_hi): the height
/// y_C + (r + p) sin(alpha) is at least y_lo + (r + p_lo) s when the least sine s over the
/// range is >= 0, and y_lo + (r + p_hi) s when it is negative (r + p > 0). Shaved by
/// 1e-12 m against rounding.
fn free_end_height_floor(
    (lo, hi): (f64, f64),
    (sin_lo, sin_hi): (f64, f64),
    y_lo: f64,
    r: f64,
    (p_lo, p_hi): (f64, f64),
) -> f64 {
    let s = min_sin(lo, hi, sin_lo, sin_hi);
    let p = if s < 0.0 { p_hi } else { p_lo };
    y_lo + (r + p) * s - 1e-12 * (1.0 + y_lo.abs() + r + p)
}

/// The range [lo, hi] of the protrusion an end with leg plan `plan` has over a mode (`flip`:
/// the leg's other end): a constant, a quintic move between its ends, else the leg's whole
/// travel [0, `travel`] [m].
fn protrusion_range(plan: Plan, flip: bool, travel: f64) -> (f64, f64) {
    let (a, b) = match plan {
        Plan::Fixed(p) => (p, p),
        Plan::Move { p0, dp, .. } => (p0.min(p0 + dp), p0.max(p0 + dp)),
        Plan::Contact { .. } | Plan::Lookup => return (0.0, travel),
    };
    if flip {
        (travel - b, travel - a)
    } else {
        (a, b)
    }
}

/// For `mode` of cycle `c`: the range [lo, hi] of the direction angle of the cycle's rear
/// end (end c) and a floor under the centre's height, both over the whole mode (not only its
/// grid instants) [rad, rad, m]. `None` with leg mass in Phase II (the integrated motion has
/// no closed-form range).
///
/// Phase I: every profile is monotone, so r1 and with it theta = pi - phi - asin((r + r1) /
/// 2R) move monotonically between their values at the mode's ends; the rear end points at
/// pi + theta; y_C = (r + r1) sin(theta) = R [cos(phi) - cos(phi + 2 theta)] has no interior
/// minimum for 0 < theta < pi - phi (its only critical point, phi + 2 theta = pi, is a
/// maximum), so it is least at an end. Phase II: beta runs from its start to touchdown or the
/// apex (and back), the rear end points at 2 pi - beta - phi, and y_C = rho sin(beta) is
/// least at an end of that range (sin is concave on [0, pi]).
fn free_end_floor(sim: &Motion, c: u32, mode: Mode) -> Option<(f64, f64, f64)> {
    use std::f64::consts::{PI, TAU};
    let model = &sim.model;
    let g = &model.geometry;
    match mode {
        Mode::PhaseOne => {
            let p1 = &model.phase_one;
            let two_r = 2.0 * p1.geometry.circle_radius_m;
            let at = |tau: f64| {
                let rho = p1.core_radius_m + p1.profile.at(tau).r;
                let theta = PI - g.phi_rad - (rho / two_r).clamp(-1.0, 1.0).asin();
                (theta, rho * theta.sin())
            };
            let (ta, ya) = at(0.0);
            let (tb, yb) = at(p1.duration_s());
            Some((PI + ta.min(tb), PI + ta.max(tb), ya.min(yb)))
        }
        Mode::PhaseTwo if sim.leg_cycle(c).is_some() => None,
        Mode::PhaseTwo => {
            let p2 = &sim.spans[c as usize].phase_two;
            let top = match p2.end {
                PhaseTwoEnd::Touchdown { .. } => p2.beta_end,
                PhaseTwoEnd::Stall { apex_beta, .. } => apex_beta,
            };
            let (b_lo, b_hi) = (p2.beta_start.min(top), p2.beta_start.max(top));
            let rho = g.pivot_radius_m;
            Some((
                TAU - b_hi - g.phi_rad,
                TAU - b_lo - g.phi_rad,
                rho * b_lo.sin().min(b_hi.sin()),
            ))
        }
    }
}

/// The Phase I grid, uniform in time: the same in every cycle (the profile restarts from
/// the same state).
fn phase_one_grid(model: &Model, pts: usize, out: &mut Vec<GridPoint>) {
    let p1 = &model.phase_one;
    let g = &p1.geometry;
    let two_r = 2.0 * g.circle_radius_m;
    let r = p1.core_radius_m;
    let (sphi, cphi) = g.phi_rad.sin_cos();
    let duration = p1.duration_s();
    out.clear();
    out.extend((0..pts).map(|i| {
        let tau = duration * ((i as f64 + 0.5) / pts as f64);
        // PhaseOne::state_from_extension, positions only: theta = pi - phi - asin(u) with
        // u = (r + r1) / 2R, so sin(theta) = sin(phi) w + cos(phi) u and
        // cos(theta) = sin(phi) u - cos(phi) w, w = sqrt(1 - u^2) (no inverse sine).
        let r1 = p1.profile.at(tau).r;
        let rho = r + r1;
        let u = (rho / two_r).clamp(-1.0, 1.0);
        let w = ((1.0 - u) * (1.0 + u)).sqrt();
        let st = sphi * w + cphi * u;
        let ct = sphi * u - cphi * w;
        GridPoint {
            tau,
            y: st * rho,
            // The rear end points along C - P reversed: angle pi + theta.
            sin_b: -st,
            cos_b: -ct,
            r1,
            r2: two_r * st - r,
        }
    }));
}

/// The Phase II grid, uniform in beta over the rise (and the fall back after a stall),
/// with the closed-form time of each angle: the same in every cycle (the braking state is).
fn phase_two_grid(
    model: &Model,
    p2: &PhaseTwo,
    pts: usize,
    out: &mut Vec<GridPoint>,
    xs_first: &mut Vec<(f64, f64)>,
) {
    let g = &model.geometry;
    let rho = g.pivot_radius_m;
    let (sphi, cphi) = g.phi_rad.sin_cos();
    let half_pi = std::f64::consts::FRAC_PI_2;
    out.clear();
    let point = |sb: f64, cb: f64, tau: f64| GridPoint {
        tau,
        y: 0.0 + sb * rho,
        // The rear end (end c) points at 2 pi - beta - phi.
        sin_b: -(sb * cphi + cb * sphi),
        cos_b: cb * cphi - sb * sphi,
        r1: g.max_extension_m,
        r2: g.min_extension_m,
    };
    match p2.end {
        PhaseTwoEnd::Touchdown { duration_s, .. } => {
            let a = p2.energy - 1.0;
            let clock = (2.0 / p2.k).sqrt();
            let g_start = p2.g_start;
            let span = p2.beta_end - p2.beta_start;
            // With x = (beta - 90 deg) / 2: sin(beta) = cos 2x, cos(beta) = -sin 2x, and the
            // time is clock (G(x) - G(xs)) with G(x) = sin x R_F(a cos^2 x, a + 2 sin^2 x, a)
            // (see phase_two). The motion is symmetric about the upright: the instant
            // mirrored about the middle of the grid is at -x, at time duration - tau.
            xs_first.clear();
            let half = pts.div_ceil(2);
            for i in 0..half {
                let beta = p2.beta_start + span * ((i as f64 + 0.5) / pts as f64);
                let x = 0.5 * (beta - half_pi);
                let (sx, cx) = x.sin_cos();
                let tau = clock * (sx * carlson_rf(a * cx * cx, a + 2.0 * sx * sx, a) - g_start);
                xs_first.push((sx, cx));
                out.push(point((cx - sx) * (cx + sx), -2.0 * sx * cx, tau));
            }
            for i in half..pts {
                let m = pts - 1 - i;
                let (sx, cx) = xs_first[m];
                let tau = duration_s - out[m].tau;
                out.push(point((cx - sx) * (cx + sx), 2.0 * sx * cx, tau));
            }
        }
        PhaseTwoEnd::Stall { apex_beta, .. } => {
            for i in 0..pts {
                let f = (i as f64 + 0.5) / pts as f64;
                let (falling, u) = if f < 0.5 {
                    (false, 2.0 * f)
                } else {
                    (true, 2.0 - 2.0 * f)
                };
                let beta = p2.beta_start + (apex_beta - p2.beta_start) * u;
                let (sb, cb) = beta.sin_cos();
                out.push(point(sb, cb, p2.time_at_beta(beta, falling)));
            }
        }
    }
}

/// With leg mass: the Phase II grid uniform in time over the integrated motion (each state
/// from the integration's interpolant; there is no closed-form time of an angle).
fn phase_two_grid_legs(model: &Model, p2: &LegPhaseTwo, pts: usize, out: &mut Vec<GridPoint>) {
    let g = &model.geometry;
    let rho = g.pivot_radius_m;
    let (sphi, cphi) = g.phi_rad.sin_cos();
    let duration = p2.duration_s;
    out.clear();
    out.extend((0..pts).map(|i| {
        let tau = duration * ((i as f64 + 0.5) / pts as f64);
        let (sb, cb) = p2.beta_at(tau).sin_cos();
        GridPoint {
            tau,
            y: sb * rho,
            sin_b: -(sb * cphi + cb * sphi),
            cos_b: cb * cphi - sb * sphi,
            r1: g.max_extension_m,
            r2: g.min_extension_m,
        }
    }));
}

/// How a leg's protrusion follows the grid through one mode.
#[derive(Debug, Clone, Copy)]
enum Plan {
    /// Constant protrusion.
    Fixed(f64),
    /// The rear (`rear`) or front contact protrusion of the grid point, of the reference
    /// end (`flip` false) or of the other end (`flip` true).
    Contact { rear: bool, flip: bool },
    /// Rest-to-rest quintic.
    Move {
        t0: f64,
        inv_dt: f64,
        p0: f64,
        dp: f64,
    },
    /// The segment changes inside the mode (only at rounding edges): look it up per instant.
    Lookup,
}

/// The plan of one schedule segment in `mode` of cycle `c`.
fn plan_of(
    seg: &Segment,
    mode: Mode,
    c: u32,
    g: &crate::motion::geometry::Geometry,
    travel: f64,
) -> Plan {
    match *seg {
        Segment::Hold { p, .. } => Plan::Fixed(p),
        Segment::Move { t0, t1, p0, p1 } => {
            let dt = t1 - t0;
            if dt <= 0.0 {
                Plan::Fixed(p1)
            } else {
                Plan::Move {
                    t0,
                    inv_dt: 1.0 / dt,
                    p0,
                    dp: p1 - p0,
                }
            }
        }
        Segment::Contact {
            end, reference_end, ..
        } => {
            let flip = !reference_end;
            let fixed = |ext: f64| Plan::Fixed(if flip { travel - ext } else { ext });
            match mode {
                Mode::PhaseOne if end == c => Plan::Contact { rear: true, flip },
                Mode::PhaseOne if end == c + 1 => Plan::Contact { rear: false, flip },
                Mode::PhaseTwo if end == c + 1 => fixed(g.min_extension_m),
                // The instant an end lands it has its touchdown protrusion.
                _ => fixed(g.max_extension_m),
            }
        }
    }
}

#[inline]
fn apply(plan: Plan, gp: &GridPoint, t: f64, travel: f64) -> f64 {
    match plan {
        Plan::Fixed(p) => p,
        Plan::Contact { rear, flip } => {
            let ext = if rear { gp.r1 } else { gp.r2 };
            if flip { travel - ext } else { ext }
        }
        Plan::Move { t0, inv_dt, p0, dp } => {
            let s = ((t - t0) * inv_dt).clamp(0.0, 1.0);
            p0 + dp * quintic_blend(s).0
        }
        Plan::Lookup => f64::NAN,
    }
}

/// Index of the segment of `segs` active at `t` (the last one starting at or before `t`, as
/// [`crate::LegSchedule::segment`]), starting the search from the previous answer `hint`:
/// the grid's times increase, so this is almost always `hint` or the next one.
#[inline]
fn segment_index(segs: &[Segment], hint: usize, t: f64) -> usize {
    let mut i = hint.min(segs.len() - 1);
    if i > 0 && segs[i].span().0 > t {
        return segs.partition_point(|s| s.span().0 <= t).saturating_sub(1);
    }
    while i + 1 < segs.len() && segs[i + 1].span().0 <= t {
        i += 1;
    }
    i
}

/// One leg end scanned over the instants of one mode.
struct EndScan<'a> {
    grid: &'a [GridPoint],
    /// Start time of the mode [s].
    t0: f64,
    r: f64,
    travel: f64,
    /// Whether this is the leg's other end (protrusion L - 2r - p).
    flip: bool,
    /// sin/cos of the end's offset j phi from the rear end.
    sin_j: f64,
    cos_j: f64,
    /// For a lifting or landing end: the extension of a locked leg, whose clearance the
    /// end's is compared with.
    locked_extension: Option<f64>,
}

impl EndScan<'_> {
    /// The lowest height (free end) or clearance ratio (swing end) over the grid and the
    /// index of its first instant, with `prot(point, t)` the protrusion of the leg's
    /// reference end.
    /// Every local minimum of the scan is pushed to `minima` as `(value, d2, index)`.
    #[inline(always)]
    fn scan(
        &self,
        prot: impl Fn(&GridPoint, f64) -> f64,
        minima: &mut Vec<(f64, f64, u32)>,
    ) -> Option<(f64, usize)> {
        match (self.flip, self.locked_extension) {
            (false, None) => self.scan_with::<false, false>(prot, 0.0, minima),
            (true, None) => self.scan_with::<true, false>(prot, 0.0, minima),
            (false, Some(x)) => self.scan_with::<false, true>(prot, x, minima),
            (true, Some(x)) => self.scan_with::<true, true>(prot, x, minima),
        }
    }

    /// [`Self::scan`] with the loop-invariant choices made at compile time.
    #[inline(always)]
    fn scan_with<const FLIP: bool, const SWING: bool>(
        &self,
        prot: impl Fn(&GridPoint, f64) -> f64,
        locked_extension: f64,
        minima: &mut Vec<(f64, f64, u32)>,
    ) -> Option<(f64, usize)> {
        let mut best = f64::INFINITY;
        let mut at = usize::MAX;
        // The two previous values (NaN before the first: no neighbour).
        let (mut prev2, mut prev) = (f64::NAN, f64::NAN);
        for (i, gp) in self.grid.iter().enumerate() {
            let p_ref = prot(gp, self.t0 + gp.tau);
            let p = if FLIP { self.travel - p_ref } else { p_ref };
            // sin(direction of end c + j phi)
            let sin_a = gp.sin_b * self.cos_j + gp.cos_b * self.sin_j;
            let height = gp.y + (self.r + p) * sin_a;
            let v = if SWING {
                let locked = gp.y + (self.r + locked_extension) * sin_a;
                if locked > 0.0 {
                    // height / locked, as 1 minus the shortfall's share: exact where the
                    // end is at the locked extension (to rounding of the protrusion).
                    1.0 - shortfall(locked_extension, p) * sin_a / locked
                } else {
                    height
                }
            } else {
                height
            };
            if v < best {
                best = v;
                at = i;
            }
            // Instant i - 1 is a local minimum when no higher than either neighbour (and
            // not inside a flat run, which has nothing below it).
            if prev <= v && (prev2.is_nan() || prev <= prev2) && !(prev2 == prev && prev == v) {
                let d2 = if prev2.is_nan() {
                    2.0 * (v - prev)
                } else {
                    prev2 + v - 2.0 * prev
                };
                minima.push((prev, d2, i as u32 - 1));
            }
            prev2 = prev;
            prev = v;
        }
        // The last instant, with the mode's end on its other side.
        if prev.is_finite() && prev2 > prev {
            minima.push((prev, 2.0 * (prev2 - prev), self.grid.len() as u32 - 1));
        }
        (at < self.grid.len()).then_some((best, at))
    }
}

/// The grid of the dynamic checks: `check_points_per_mode` interior instants of every mode,
/// uniform in time in Phase I and uniform in beta in Phase II (the closed-form time of an
/// angle needs no inversion), over the rise and the fall back after a stall. At each
/// instant the height of every leg end that is not in contact is
/// y_C + (r + p) sin(core angle + e phi), with p the end's scheduled protrusion.
///
/// This is the hot loop of a design evaluation. The motion of the core relative to its
/// contacts is the same in every cycle (the prescribed profile restarts from the same state
/// and every braking leaves the same rate), so the grid's kinematics are computed once per
/// design, and each cycle adds only its leg schedule: each leg's schedule segment is found
/// once per mode (a per-instant lookup only where a segment boundary falls inside a mode,
/// which happens only at rounding edges), and each end is scanned over the mode's instants
/// in a tight loop, its sine from the grid's sin/cos and a per-design table of sin/cos(j
/// phi) for end c + j. The extremes are the first occurrences in time order, as a scan
/// instant by instant would find them. Buffers are reused per thread. The results equal
/// those of the direct evaluation (full samples, one `sin` per end) to rounding.
pub fn dynamic_extrema(sim: &Motion) -> DynamicExtrema {
    dynamic_extrema_with(sim, &mut ClearanceScratch::default())
}

/// Whether the landing leg's two ends (offsets 2 and N + 2) of solved cycle `c` in Phase II
/// move as the mirror images of the lifting leg's (offsets 0 and N) of the earlier solved
/// cycle `c - (N - 2)`: each end's height (and the landing end's clearance ratio) at local
/// time T - tau equals its partner's at tau, T the Phase II duration, so the partner's lowest
/// value (earlier, and equal) is the pair's.
///
/// Why: they are one leg. It lifts off at the earlier cycle's braking and lands, on its
/// other end (end c + 2 = (c - N + 2) + N), at cycle c's touchdown, in one rest-to-rest
/// quintic from the locked extension x to the other end's touchdown protrusion x (its
/// reference protrusion from p0 to p1 = L - 2r - p0, the leg travel minus p0). The quintic's
/// blend B satisfies B(1 - s) = 1 - B(s), so each end's protrusion at t1 - tau is the other
/// end's at t0 + tau. A massless Phase II ending in a touchdown is symmetric about the
/// upright (beta(T - tau) = pi - beta(tau)), which maps the centre's height rho sin beta to
/// itself and the direction 2 pi - beta - phi + j phi of offset j at beta to that of offset
/// 2 - j at pi - beta (the same sine); the ratio's locked height maps the same way. Checked
/// here: N >= 3 (for N = 2 the pair is in one cycle), massless legs with every solved cycle
/// completed ([`Motion::ends_repeat`]), the two cycles' Phase IIs the same touchdown motion,
/// and the leg's schedule one `Move` from the earlier cycle's braking to cycle `c`'s
/// touchdown with p0 + p1 the travel to rounding.
fn landing_end_mirrors_a_lifting_end(sim: &Motion, c: usize) -> bool {
    let n = sim.model.robot.legs as usize;
    if n < 3 || c < n - 2 || !sim.ends_repeat() {
        return false;
    }
    let c0 = c - (n - 2);
    let (a, b) = (&sim.spans[c0], &sim.spans[c]);
    if a.phase_two != b.phase_two || !matches!(a.phase_two.end, PhaseTwoEnd::Touchdown { .. }) {
        return false;
    }
    let leg = (c0 % (2 * n)) % n;
    let Some(segs) = sim.schedule.legs.get(leg) else {
        return false;
    };
    let travel = sim.model.leg_travel_m();
    segs.iter().any(|seg| match *seg {
        Segment::Move { t0, t1, p0, p1 } => {
            t0 == a.t1e && t1 == b.t2e && (p0 + p1 - travel).abs() <= 4.0 * f64::EPSILON * travel
        }
        _ => false,
    })
}

/// [`dynamic_extrema`] with caller-owned buffers: the grid's extremes ([`grid_extrema_with`])
/// lowered by every end's value at the exact event instants and by the true minimum inside
/// the bracket of every local minimum of the grid that can reach the extreme
/// ([`super::boundary`]).
pub fn dynamic_extrema_with(sim: &Motion, scratch: &mut ClearanceScratch) -> DynamicExtrema {
    let mut ext = grid_extrema_with(sim, scratch);
    super::boundary::include_boundaries_and_minima(
        sim,
        &mut scratch.minima,
        &mut scratch.at_ends,
        &mut ext.free,
        &mut ext.swing,
    );
    ext
}

/// The extremes over the interior check grid only (what [`dynamic_extrema`] refines).
pub fn grid_extrema(sim: &Motion) -> DynamicExtrema {
    grid_extrema_with(sim, &mut ClearanceScratch::default())
}

/// [`grid_extrema`] with caller-owned buffers.
pub fn grid_extrema_with(sim: &Motion, scratch: &mut ClearanceScratch) -> DynamicExtrema {
    let model = &sim.model;
    let g = &model.geometry;
    let n = model.robot.legs as usize;
    let n_ends = 2 * n;
    let r = model.robot.core_radius_m;
    let travel = model.leg_travel_m();
    let x_ref = g.max_extension_m;
    let pts = sim.params.check_points_per_mode as usize;
    let legs = &sim.schedule.legs;
    let none = DynamicExtrema {
        free: None,
        swing: None,
    };
    let Some(first) = sim.spans.first() else {
        return none;
    };
    if legs.len() < n || legs.iter().any(Vec::is_empty) {
        return none;
    }
    let ClearanceScratch {
        p1,
        p2,
        rot,
        cursor,
        plans,
        half,
        minima,
        local,
        at_ends: _,
    } = scratch;
    minima.clear();
    phase_one_grid(model, pts, p1);
    let mut p2_of = first.phase_two;
    phase_two_grid(model, &p2_of, pts, p2, half);
    rot.clear();
    rot.extend((0..n_ends).map(|j| (j as f64 * g.phi_rad).sin_cos()));
    cursor.clear();
    cursor.resize(n, 0);
    plans.clear();
    plans.resize(n, Plan::Lookup);
    let mut free = (f64::INFINITY, 0.0, 0usize);
    let mut swing = (f64::INFINITY, 0.0, 0usize);
    let mut found = (false, false);
    // An end whose motion an earlier solved cycle already had is not scanned again (equal
    // values go to the earlier instant: the first occurrence is the one reported).
    let periodic = sim.ends_repeat();
    for (ci, span) in sim.spans.iter().enumerate() {
        let c = ci as u32;
        let rear = ci % n_ends;
        if let Some(lc) = sim.leg_cycle(c) {
            phase_two_grid_legs(model, &lc.phase_two, pts, p2);
        } else if span.phase_two != p2_of {
            p2_of = span.phase_two;
            phase_two_grid(model, &p2_of, pts, p2, half);
        }
        for mode in [Mode::PhaseOne, Mode::PhaseTwo] {
            let (t0, t1, grid) = match mode {
                Mode::PhaseOne => (span.t1s, span.t1e, &*p1),
                Mode::PhaseTwo => (span.t1e, span.t2e, &*p2),
            };
            if t1 <= t0 {
                continue;
            }
            // Contact and swing ends, as offsets j from the rear end c.
            let contact: [usize; 2] = match mode {
                Mode::PhaseOne => [0, 1],
                Mode::PhaseTwo => [1, usize::MAX],
            };
            let swings: [usize; 2] = match mode {
                Mode::PhaseOne => [usize::MAX; 2],
                Mode::PhaseTwo if span.completed => [0, 2 % n_ends],
                Mode::PhaseTwo => [0, usize::MAX],
            };
            // Each leg's plan for this mode: its segment at the first and the last instant
            // (the grid's times increase through a mode), looked up per instant only if
            // they differ.
            let (Some(first_gp), Some(last_gp)) = (grid.first(), grid.last()) else {
                continue;
            };
            for (leg, plan) in plans.iter_mut().enumerate() {
                let segs = &legs[leg];
                let k0 = segment_index(segs, cursor[leg], t0 + first_gp.tau);
                let k1 = segment_index(segs, k0, t0 + last_gp.tau);
                cursor[leg] = k0;
                *plan = if k0 == k1 {
                    plan_of(&segs[k0], mode, c, g, travel)
                } else {
                    Plan::Lookup
                };
            }
            // End by end (offset j from the rear end c), each over every instant of the
            // mode: the lowest value and its first instant. Ends are taken in order and a
            // later one replaces the best only when strictly lower, or as low and earlier,
            // so the result is the first occurrence in time (then end) order.
            let reach = free_end_floor(sim, c, mode);
            // sin/cos of the rear end's direction range, rotated to each end below.
            let reach_sc = reach.map(|(lo, hi, _)| (lo.sin_cos(), hi.sin_cos()));
            let mut e = rear;
            for (j, &(sj, cj)) in rot.iter().enumerate() {
                if j > 0 {
                    e += 1;
                    if e == n_ends {
                        e = 0;
                    }
                }
                if j == contact[0] || j == contact[1] {
                    continue;
                }
                if periodic && repeats_an_earlier_cycle(n, ci, j) {
                    continue;
                }
                // The mirror image of an end of an earlier cycle's lifting leg: its values,
                // later.
                if mode == Mode::PhaseTwo
                    && (j == 2 % n_ends || j == (n + 2) % n_ends)
                    && span.completed
                    && landing_end_mirrors_a_lifting_end(sim, ci)
                {
                    continue;
                }
                let (leg, flip) = if e < n { (e, false) } else { (e - n, true) };
                let is_swing = j == swings[0] || j == swings[1];
                // A free end that stays above the lowest free end found so far throughout
                // the mode (between the grid instants too) can neither be the lowest nor
                // hold a minimum worth refining: not scanned.
                if !is_swing
                    && let (Some((lo, hi, y_lo)), Some((sc_lo, sc_hi))) = (reach, reach_sc)
                    && free_end_height_floor(
                        (lo + j as f64 * g.phi_rad, hi + j as f64 * g.phi_rad),
                        (rotated_sin(sc_lo, (sj, cj)), rotated_sin(sc_hi, (sj, cj))),
                        y_lo,
                        r,
                        protrusion_range(plans[leg], flip, travel),
                    ) > free.0
                {
                    continue;
                }
                let end = EndScan {
                    grid,
                    t0,
                    r,
                    travel,
                    flip,
                    sin_j: sj,
                    cos_j: cj,
                    locked_extension: is_swing.then_some(x_ref),
                };
                local.clear();
                let found_here = match plans[leg] {
                    Plan::Fixed(p) => end.scan(|_, _| p, local),
                    Plan::Contact {
                        rear: true,
                        flip: f,
                    } => end.scan(|gp, _| if f { travel - gp.r1 } else { gp.r1 }, local),
                    Plan::Contact {
                        rear: false,
                        flip: f,
                    } => end.scan(|gp, _| if f { travel - gp.r2 } else { gp.r2 }, local),
                    plan @ Plan::Move { .. } => end.scan(|gp, t| apply(plan, gp, t, travel), local),
                    Plan::Lookup => {
                        let segs = &legs[leg];
                        let cur = std::cell::Cell::new(cursor[leg]);
                        end.scan(
                            |gp, t| {
                                let k = segment_index(segs, cur.get(), t);
                                cur.set(k);
                                apply(plan_of(&segs[k], mode, c, g, travel), gp, t, travel)
                            },
                            local,
                        )
                    }
                };
                minima.extend(local.iter().map(|&(value, d2, index)| GridMinimum {
                    value,
                    d2,
                    cycle: c,
                    mode,
                    index,
                    end: e as u32,
                    swing: is_swing,
                }));
                let Some((v, i)) = found_here else { continue };
                let t = t0 + grid[i].tau;
                let best = if is_swing {
                    (&mut swing, &mut found.1)
                } else {
                    (&mut free, &mut found.0)
                };
                if v < best.0.0 || (v == best.0.0 && t < best.0.1) {
                    *best.0 = (v, t, e);
                    *best.1 = true;
                }
            }
        }
    }
    DynamicExtrema {
        free: found.0.then_some(free),
        swing: found.1.then_some(swing),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::run::{Sample, core_state, leg_protrusion, phase_two_sample};
    use crate::{Gait, Model, Profile, Robot, SimulationParams, simulate};

    /// The straightforward form of the grid (full samples, schedule lookups, one `sin` per
    /// end): the optimised loop must find the same extremes.
    fn reference(sim: &Motion) -> [(f64, f64, usize); 2] {
        let model = &sim.model;
        let n = model.robot.legs as usize;
        let n_ends = 2 * n;
        let phi = model.geometry.phi_rad;
        let r = model.robot.core_radius_m;
        let travel = model.leg_travel_m();
        let x_ref = model.geometry.max_extension_m;
        let pts = sim.params.check_points_per_mode as usize;
        let mut free = (f64::INFINITY, 0.0, 0usize);
        let mut swing = (f64::INFINITY, 0.0, 0usize);
        let grid = |mode, c: u32, duration: f64, f: f64| -> Sample {
            match mode {
                Mode::PhaseOne => core_state(sim, mode, c, duration * f),
                Mode::PhaseTwo => {
                    let p2 = &sim.spans[c as usize].phase_two;
                    let (top, falling, u) = match p2.end {
                        PhaseTwoEnd::Touchdown { .. } => (p2.beta_end, false, f),
                        PhaseTwoEnd::Stall { apex_beta, .. } if f < 0.5 => {
                            (apex_beta, false, 2.0 * f)
                        }
                        PhaseTwoEnd::Stall { apex_beta, .. } => (apex_beta, true, 2.0 - 2.0 * f),
                    };
                    let beta = p2.beta_start + (top - p2.beta_start) * u;
                    let (tau, s) = p2.state_at_beta(beta, falling);
                    phase_two_sample(sim, c, tau, &s)
                }
            }
        };
        for (ci, span) in sim.spans.iter().enumerate() {
            let c = ci as u32;
            for (mode, t0, t1) in [
                (Mode::PhaseOne, span.t1s, span.t1e),
                (Mode::PhaseTwo, span.t1e, span.t2e),
            ] {
                let contact = match mode {
                    Mode::PhaseOne => [ci % n_ends, (ci + 1) % n_ends],
                    Mode::PhaseTwo => [(ci + 1) % n_ends, usize::MAX],
                };
                let swings = match mode {
                    Mode::PhaseOne => [usize::MAX; 2],
                    Mode::PhaseTwo if span.completed => [ci % n_ends, (ci + 2) % n_ends],
                    Mode::PhaseTwo => [ci % n_ends, usize::MAX],
                };
                if t1 <= t0 {
                    continue;
                }
                for i in 0..pts {
                    let s = grid(mode, c, t1 - t0, (i as f64 + 0.5) / pts as f64);
                    let prot: Vec<f64> = (0..n).map(|l| leg_protrusion(sim, l, &s).0).collect();
                    for e in (0..n_ends).filter(|e| !contact.contains(e)) {
                        let p = if e < n { prot[e] } else { travel - prot[e - n] };
                        let sin_a = (s.core_angle_rad + e as f64 * phi).sin();
                        let height = s.center.y + (r + p) * sin_a;
                        if swings.contains(&e) {
                            let locked = s.center.y + (r + x_ref) * sin_a;
                            let q = if locked > 0.0 {
                                height / locked
                            } else {
                                height
                            };
                            if q < swing.0 {
                                swing = (q, s.t_s, e);
                            }
                        } else if height < free.0 {
                            free = (height, s.t_s, e);
                        }
                    }
                }
            }
        }
        [free, swing]
    }

    /// The least sine over an interval against a dense scan of it, intervals anywhere.
    #[test]
    fn min_sin_equals_a_dense_scan() {
        for k in 0..2000 {
            let lo = -20.0 + 40.0 * f64::from(k) / 2000.0;
            let hi = lo + 6.2 * f64::from(k % 97) / 96.0;
            let dense = (0..=4000)
                .map(|i| (lo + (hi - lo) * f64::from(i) / 4000.0).sin())
                .fold(f64::INFINITY, f64::min);
            let m = min_sin(lo, hi, lo.sin(), hi.sin());
            assert!(
                m <= dense + 1e-15 && m >= dense - 2e-6,
                "[{lo}, {hi}]: {m} vs {dense}"
            );
        }
    }

    /// The floor under a free end's height that lets the grid skip an end is below every
    /// height of that end in that mode: a dense scan (1,000 instants per mode, full samples)
    /// over random designs, every cycle, mode and end, stalled runs included.
    #[test]
    fn the_free_end_floor_is_below_every_height_of_the_end() {
        let (mut checked, mut floors) = (0usize, 0usize);
        let mut lcg = crate::math::lcg::Lcg(7u64);
        let mut next = move || lcg.next();
        for k in 0..24 {
            let legs = 2 + (k % 7) as u32;
            let (lo, hi) = crate::theta0_range_deg(legs);
            let robot = Robot {
                legs,
                leg_length_m: 0.9 + 0.8 * next(),
                ..Robot::default()
            };
            let gait = Gait {
                theta0_deg: lo + (hi - lo) * (0.05 + 0.9 * next()),
                profile: Profile::ConstantRate {
                    rate_mps: 0.05 + 1.5 * next(),
                },
                ..Gait::default()
            };
            let Ok(model) = Model::new(&robot, &gait) else {
                continue;
            };
            let params = SimulationParams {
                cycles: 4,
                sample_rate_hz: 0.0,
                check_points_per_mode: 16,
            };
            let Ok(sim) = simulate(&model, &params) else {
                continue;
            };
            let n = legs as usize;
            let n_ends = 2 * n;
            let r = model.robot.core_radius_m;
            let phi = model.geometry.phi_rad;
            for (ci, span) in sim.spans.iter().enumerate() {
                let c = ci as u32;
                for (mode, t0, t1) in [
                    (Mode::PhaseOne, span.t1s, span.t1e),
                    (Mode::PhaseTwo, span.t1e, span.t2e),
                ] {
                    let Some((a_lo, a_hi, y_lo)) = free_end_floor(&sim, c, mode) else {
                        continue;
                    };
                    // The pieces, exact: the centre's least height and the rear end's
                    // direction range are those of the dense scan (both are reached at the
                    // mode's ends, which the scan includes).
                    let (mut y_min, mut a_min, mut a_max) =
                        (f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY);
                    for i in 0..=1000 {
                        let st = core_state(&sim, mode, c, (t1 - t0) * f64::from(i) / 1000.0);
                        y_min = y_min.min(st.center.y);
                        let a = st.core_angle_rad + ci as f64 * phi;
                        let a = a_lo + (a - a_lo + 1e-9).rem_euclid(std::f64::consts::TAU) - 1e-9;
                        a_min = a_min.min(a);
                        a_max = a_max.max(a);
                    }
                    assert!(
                        (y_lo - y_min).abs() < 1e-9,
                        "{k} {ci} {mode:?}: {y_lo} vs {y_min}"
                    );
                    assert!(
                        (a_min - a_lo).abs() < 1e-9 && (a_max - a_hi).abs() < 1e-9,
                        "{k} {ci} {mode:?}: [{a_lo}, {a_hi}] vs [{a_min}, {a_max}]"
                    );
                    let travel = model.leg_travel_m();
                    for j in 0..n_ends {
                        let e = (ci + j) % n_ends;
                        // The protrusion range from the leg's plan over the mode, as the grid
                        // takes it (its segment at the mode's first and last grid instants).
                        let segs = &sim.schedule.legs[e % n];
                        let grid_t = |i: f64| t0 + (t1 - t0) * (i + 0.5) / 16.0;
                        let k0 = segment_index(segs, 0, grid_t(0.0));
                        let k1 = segment_index(segs, k0, grid_t(15.0));
                        let plan = if k0 == k1 {
                            plan_of(&segs[k0], mode, c, &model.geometry, travel)
                        } else {
                            Plan::Lookup
                        };
                        let range = protrusion_range(plan, e >= n, travel);
                        // The sines as the grid takes them: rotated from the rear end's.
                        let rot = (j as f64 * phi).sin_cos();
                        let floor = free_end_height_floor(
                            (a_lo + j as f64 * phi, a_hi + j as f64 * phi),
                            (
                                rotated_sin(a_lo.sin_cos(), rot),
                                rotated_sin(a_hi.sin_cos(), rot),
                            ),
                            y_lo,
                            r,
                            range,
                        );
                        floors += 1;
                        for i in 0..=1000 {
                            let tau = (t1 - t0) * f64::from(i) / 1000.0;
                            let st = core_state(&sim, mode, c, tau);
                            let p_ref = leg_protrusion(&sim, e % n, &st).0;
                            let p = if e < n { p_ref } else { travel - p_ref };
                            // The whole mode, its ends included: a leg's segments change
                            // at the mode's events, where its protrusion is continuous.
                            assert!(
                                p >= range.0 - 1e-12 && p <= range.1 + 1e-12,
                                "design {k} cycle {ci} {mode:?} end {e}: {p} not in {range:?}"
                            );
                            let h =
                                st.center.y + (r + p) * (st.core_angle_rad + e as f64 * phi).sin();
                            assert!(
                                h >= floor,
                                "design {k} cycle {ci} {mode:?} end {e}: {h} < floor {floor}"
                            );
                            checked += 1;
                        }
                    }
                }
            }
        }
        assert!(floors > 100 && checked > 100_000, "{floors} {checked}");
    }

    /// Random completed runs of massless legs with at least two solved cycles, each with its
    /// draw's index: `designs` draws from `seed` of N = `min_legs` + (k mod 7), a leg of
    /// 1.0-1.8 m, theta0 inside its range and a constant rate of 0.6-2.1 m/s, over N + 1
    /// cycles at 8 check points per mode (invalid and stalled ones left out).
    fn random_completed_runs(seed: u64, designs: u32, min_legs: u32) -> Vec<(u32, Motion)> {
        let mut lcg = crate::math::lcg::Lcg(seed);
        let mut next = move || lcg.next();
        let mut runs = Vec::new();
        for k in 0..designs {
            let legs = min_legs + k % 7;
            let (lo, hi) = crate::theta0_range_deg(legs);
            let robot = Robot {
                legs,
                leg_length_m: 1.0 + 0.8 * next(),
                ..Robot::default()
            };
            let gait = Gait {
                theta0_deg: lo + (hi - lo) * (0.05 + 0.9 * next()),
                profile: Profile::ConstantRate {
                    rate_mps: 0.6 + 1.5 * next(),
                },
                ..Gait::default()
            };
            let Ok(model) = Model::new(&robot, &gait) else {
                continue;
            };
            let params = SimulationParams {
                cycles: legs + 1,
                sample_rate_hz: 0.0,
                check_points_per_mode: 8,
            };
            let sim = crate::motion::run::solve_distinct(&model, &params);
            if sim.spans.len() >= 2 && sim.spans.iter().all(|s| s.completed) {
                runs.push((k, sim));
            }
        }
        runs
    }

    /// The premise of the grid's skip of repeated ends ([`repeats_an_earlier_cycle`]): every
    /// end it skips has, at every instant of the mode relative to the cycle, the height of
    /// the same offset in an earlier solved cycle, from the full samples (core state and
    /// schedule lookup; at the mode's last instant the state marked as its event, as the
    /// event-instant pass of [`crate::analysis::boundary`] takes it, which skips the same ends),
    /// over random completed runs of massless legs (N = 3..9, up to N + 1
    /// cycles); and the ends it keeps include ones that differ (the rule is not vacuous).
    #[test]
    fn a_skipped_end_repeats_an_earlier_cycle() {
        let (mut skipped, mut differing) = (0usize, 0usize);
        for (k, sim) in random_completed_runs(11, 28, 3) {
            let model = &sim.model;
            let n = model.robot.legs as usize;
            let n_ends = 2 * n;
            let (phi, r) = (model.geometry.phi_rad, model.robot.core_radius_m);
            let height = |c: usize, mode: Mode, f: f64, j: usize| {
                let span = &sim.spans[c];
                let dur = match mode {
                    Mode::PhaseOne => span.t1e - span.t1s,
                    Mode::PhaseTwo => span.t2e - span.t1e,
                };
                let st =
                    crate::analysis::boundary::state_at(&sim, mode, c as u32, dur * f, f == 1.0);
                let e = (c + j) % n_ends;
                let p_ref = leg_protrusion(&sim, e % n, &st).0;
                let p = if e < n {
                    p_ref
                } else {
                    model.leg_travel_m() - p_ref
                };
                st.center.y + (r + p) * (st.core_angle_rad + e as f64 * phi).sin()
            };
            let cycles = sim.spans.len();
            let worst = |c: usize, c0: usize, mode: Mode, j: usize| {
                (0..=40)
                    .map(|i| {
                        let f = f64::from(i) / 40.0;
                        (height(c, mode, f, j) - height(c0, mode, f, j)).abs()
                    })
                    .fold(0.0, f64::max)
            };
            for c in 0..cycles {
                for mode in [Mode::PhaseOne, Mode::PhaseTwo] {
                    for j in 0..n_ends {
                        if repeats_an_earlier_cycle(n, c, j) {
                            // Equal to the earliest cycle where it is periodic.
                            let c0 = (0..c).find(|&c0| ((c0 + j) % n_ends) % n < c0 + 2).expect(
                                "an earlier cycle (legs 0 and 1, and leg l >= 2 after cycle l - 2)",
                            );
                            let w = worst(c, c0, mode, j);
                            assert!(w < 1e-9, "design {k} cycle {c} {mode:?} offset {j}: {w}");
                            skipped += 1;
                        } else if let Some(c1) =
                            (c + 1..cycles).find(|&c1| repeats_an_earlier_cycle(n, c1, j))
                        {
                            // Kept here, skipped later: a held leg's end differs from the
                            // periodic one (else the rule would be leaving work undone).
                            if ((c + j) % n_ends) % n >= c + 2 && worst(c1, c, mode, j) > 1e-6 {
                                differing += 1;
                            }
                        }
                    }
                }
            }
        }
        assert!(skipped > 200 && differing > 20, "{skipped} {differing}");
    }

    /// The premise of the grid's skip of mirrored landing legs
    /// ([`landing_end_mirrors_a_lifting_end`]): wherever it holds, each end of the cycle's
    /// landing leg at local time T - tau has the centre's height, the protrusion and the
    /// direction sine of its partner on the earlier cycle's lifting leg at tau (so the same
    /// height and clearance
    /// ratio), from the full samples (core state and schedule lookup) at 201 instants of the
    /// whole Phase II, over random completed runs of massless legs (N = 2..8, up to N + 1
    /// cycles); where it does not (the landing leg still holds its first touchdown
    /// protrusion, compared with the first cycle's lifting end), the mirrored poses differ
    /// somewhere (the rule is not vacuous); with two legs it never holds.
    #[test]
    fn a_skipped_landing_end_mirrors_a_lifting_end() {
        let (mut mirrored, mut differing) = (0usize, 0usize);
        for (k, sim) in random_completed_runs(29, 36, 2) {
            let model = &sim.model;
            let n = model.robot.legs as usize;
            let n_ends = 2 * n;
            let phi = model.geometry.phi_rad;
            // (centre height, protrusion, direction sine) of end offset j of cycle c at
            // fraction f of its Phase II.
            let pose = |c: usize, f: f64, j: usize| {
                let span = &sim.spans[c];
                let tau = (span.t2e - span.t1e) * f;
                let st = crate::analysis::boundary::state_at(
                    &sim,
                    Mode::PhaseTwo,
                    c as u32,
                    tau,
                    f == 1.0,
                );
                let e = (c + j) % n_ends;
                let p_ref = leg_protrusion(&sim, e % n, &st).0;
                let p = if e < n {
                    p_ref
                } else {
                    model.leg_travel_m() - p_ref
                };
                let sin_a = (st.core_angle_rad + e as f64 * phi).sin();
                (st.center.y, p, sin_a)
            };
            if n < 3 {
                // The pair would be in one cycle: never skipped.
                assert!((0..sim.spans.len()).all(|c| !landing_end_mirrors_a_lifting_end(&sim, c)));
                continue;
            }
            for c in 0..sim.spans.len() {
                // Before cycle N - 2 the landing leg holds: compared with cycle 0's lifting end.
                let c0 = c.saturating_sub(n - 2);
                // The lifting leg's ends (offsets 0 and N) against the landing leg's (2, N + 2).
                let worst = (0..=200)
                    .flat_map(|i| [(i, 0), (i, n)])
                    .map(|(i, j)| {
                        let f = f64::from(i) / 200.0;
                        let (ya, pa, sa) = pose(c0, f, j);
                        let (yb, pb, sb) = pose(c, 1.0 - f, j + 2);
                        (ya - yb).abs().max((pa - pb).abs()).max((sa - sb).abs())
                    })
                    .fold(0.0, f64::max);
                if landing_end_mirrors_a_lifting_end(&sim, c) {
                    assert!(worst < 1e-9, "design {k} cycle {c}: {worst}");
                    mirrored += 1;
                } else if c < n - 2 && worst > 1e-6 {
                    differing += 1;
                }
            }
        }
        assert!(mirrored > 20 && differing > 5, "{mirrored} {differing}");
    }

    #[test]
    fn optimised_grid_matches_the_straightforward_one() {
        let mut n_cases = 0;
        for legs in [2u32, 3, 4, 7] {
            let (lo, hi) = crate::theta0_range_deg(legs);
            for frac in [0.15, 0.5, 0.85] {
                for rate in [0.1, 0.25, 2.0] {
                    let robot = Robot {
                        legs,
                        leg_length_m: 1.2,
                        ..Robot::default()
                    };
                    let gait = Gait {
                        theta0_deg: lo + (hi - lo) * frac,
                        profile: Profile::ConstantRate { rate_mps: rate },
                        ..Gait::default()
                    };
                    let model = Model::new(&robot, &gait).unwrap();
                    let params = SimulationParams {
                        cycles: 5,
                        sample_rate_hz: 0.0,
                        check_points_per_mode: 16,
                    };
                    let sim = simulate(&model, &params).unwrap();
                    if sim.spans.is_empty() {
                        continue;
                    }
                    n_cases += 1;
                    let fast = grid_extrema(&sim);
                    let [free, swing] = reference(&sim);
                    let (f, s) = (fast.free.unwrap(), fast.swing.unwrap());
                    assert!(
                        (f.0 - free.0).abs() < 1e-12,
                        "{legs} {frac} {rate}: {f:?} {free:?}"
                    );
                    assert!(
                        (s.0 - swing.0).abs() < 1e-12,
                        "{legs} {frac} {rate}: {s:?} {swing:?}"
                    );
                    // Where two ends or two instants tie (to rounding: every cycle after
                    // the first N-2 repeats the steady one, and a massless Phase II is
                    // symmetric about its apex) either may be reported; otherwise the same
                    // end at the same instant.
                    for (a, b) in [(f, free), (s, swing)] {
                        if a.2 == b.2 && (a.0 - b.0).abs() > 1e-14 * b.0.abs().max(1.0) {
                            assert!((a.1 - b.1).abs() < 1e-12, "{a:?} {b:?}");
                        }
                    }
                }
            }
        }
        assert!(n_cases >= 20, "{n_cases}");
    }
}
