//! The true extremes of the force checks inside each mode.
//!
//! The force checks read four quantities over time: the least normal force of a contact
//! (`normal_force`), the largest friction ratio it needs (`friction`), the largest |F_m| of
//! a leg (`actuator_force_limit`) and the largest |p-dot| of a leg (`actuator_speed_limit`).
//! A scan of `check_points_per_mode` interior instants plus the exact mode ends brackets
//! their extremes; a scan alone can miss a peak between two of its points (feasible-72:
//! the largest |F_m| by 0.027 N at 64 points per mode). This module refines them:
//!
//! * each quantity is taken per component (contact or leg), so every function searched is
//!   smooth between the mode's events (the aggregate max over legs or contacts has kinks
//!   where its arg-max switches; its maxima are maxima of a component, which is searched
//!   instead);
//! * every local extremum of the scan of a component (including a mode end that is more
//!   extreme than its neighbouring scan point) is bracketed by the scan points either
//!   side, and Brent's method (parabolic interpolation safeguarded by golden section;
//!   Brent 1973, ch. 5) finds the extremum inside the bracket to 2e-8 of the mode's
//!   parameter, so the value is exact to rounding;
//! * a bracket from a mode end (the scan's exact end value more extreme than the point
//!   next to it) is not searched when the end, the bracket's midpoint and the next two scan
//!   points show the quantity falling away from the end with a curvature far too small to
//!   turn back within the bracket ([`crate::math::minimize::end_bracket_is_monotone`]):
//!   the end is then the bracket's extreme, and a search would only crawl to it;
//! * a bracket is searched only where it can matter: when its scan value plus four times
//!   its second difference reaches the worst value known so far (for a parabola the peak
//!   exceeds the best scan point of its bracket by at most half the second difference, so
//!   this is an eightfold safety margin); the force analysis of the outputs searches every
//!   bracket (it reports per-leg and per-phase peaks).
//!
//! Where a contact's normal force reaches zero in a mode (at a scan point or a refined
//! minimum) its friction ratio is unbounded nearby and the `normal_force` check fails; that
//! contact's friction ratio is then not refined in that mode (its scan values stand).
//!
//! The parameter of a mode is the scan's own: time in Phase I, beta in Phase II (over the
//! rise, and the fall back after a stall), mapped to [0, 1].

use super::config::ForceModel;
use super::kinematics::{
    Kinematics, fill_phase_one_contacts, fill_phase_two_contacts, fill_phase_two_state,
    kinematics_at,
};
use super::solver::{ForceSolver, InstantForces, LegForce};
use crate::math::minimize::{Tolerance, brent_max, end_bracket_is_monotone};
use crate::motion::phase_two::PhaseTwoEnd;
use crate::motion::phase_two::PhaseTwoState;
use crate::motion::run::{Mode, Motion};

/// The refinement's tolerance on the mode parameter (in [0, 1]): 2e-8 of it, so the value at
/// a smooth extremum is exact to rounding.
const BRENT_TOL: Tolerance = Tolerance {
    rel: 2e-8,
    abs: 1e-14,
};

/// A quantity of the force checks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Quantity {
    /// A contact's normal force (least is worst).
    Normal,
    /// A contact's required friction ratio, where its normal force is positive.
    Mu,
    /// A leg's |F_m|.
    Force,
    /// A leg's |p-dot| (kinematic: the same under every force model).
    Speed,
}

impl Quantity {
    /// All four, in slot order.
    pub const ALL: [Quantity; 4] = [
        Quantity::Normal,
        Quantity::Mu,
        Quantity::Force,
        Quantity::Speed,
    ];

    fn index(self) -> usize {
        self as usize
    }

    /// Whether the quantity needs the forces solved (not only the kinematics).
    fn needs_forces(self) -> bool {
        self != Quantity::Speed
    }
}

/// How bad component `comp` of quantity `q` is at one instant, as a number to maximise:
/// the normal force negated; -inf where the quantity does not apply (no such contact, or
/// the friction ratio of a contact whose normal force is not positive).
/// With `lean` (massless legs, free legs not filled) a free leg's speed is left out (-inf):
/// the free legs' quintics are taken in closed form instead.
fn badness(
    q: Quantity,
    comp: usize,
    kin: &Kinematics,
    f: &InstantForces,
    legs: &[LegForce],
    lean: bool,
) -> f64 {
    match q {
        Quantity::Speed if lean && !kin.contacts.iter().flatten().any(|c| c.leg == comp) => {
            f64::NEG_INFINITY
        }
        Quantity::Normal => f.contacts[comp].map_or(f64::NEG_INFINITY, |c| -c.normal_n),
        Quantity::Mu => match f.contacts[comp] {
            Some(c) if c.normal_n > 0.0 => c.mu_required,
            _ => f64::NEG_INFINITY,
        },
        Quantity::Force => legs[comp].axial_n.abs(),
        Quantity::Speed => kin.legs[comp].rate_mps.abs(),
    }
}

/// The scan of one mode: every component's badness at the sorted scan instants (the mode's
/// start, the interior points, its end), the buffer reused from mode to mode.
#[derive(Debug, Clone, Default)]
pub struct ModeScan {
    legs: usize,
    lean: bool,
    width: usize,
    pts: usize,
    vals: Vec<f64>,
}

impl ModeScan {
    /// Starts the scan of a mode with `pts` interior points for `legs` legs (`lean`: the
    /// free legs' speeds are left out, see [`fill_at_param_with`]).
    pub fn begin(&mut self, legs: usize, pts: usize, lean: bool) {
        self.legs = legs;
        self.lean = lean;
        self.pts = pts;
        self.width = pts + 2;
        self.vals.clear();
        self.vals
            .resize(self.slots() * self.width, f64::NEG_INFINITY);
    }

    fn slots(&self) -> usize {
        4 + 2 * self.legs
    }

    /// The slot of component `comp` of `q`: contacts 0, 1 of the normal force and of the
    /// friction ratio, then the legs' forces and speeds.
    fn slot(&self, q: Quantity, comp: usize) -> usize {
        match q {
            Quantity::Normal => comp,
            Quantity::Mu => 2 + comp,
            Quantity::Force => 4 + comp,
            Quantity::Speed => 4 + self.legs + comp,
        }
    }

    fn components(&self, q: Quantity) -> usize {
        match q {
            Quantity::Normal | Quantity::Mu => 2,
            Quantity::Force | Quantity::Speed => self.legs,
        }
    }

    /// Parameter in [0, 1] of sorted position `m`.
    fn param(&self, m: usize) -> f64 {
        if m == 0 {
            0.0
        } else if m > self.pts {
            1.0
        } else {
            (m as f64 - 0.5) / self.pts as f64
        }
    }

    /// Records scan instant `i` in the order of [`super::analysis::fill_check_instant`]
    /// (interior points `0..pts`, then the start, then the end).
    pub fn record(&mut self, i: usize, kin: &Kinematics, f: &InstantForces, legs: &[LegForce]) {
        let m = if i < self.pts {
            i + 1
        } else if i == self.pts {
            0
        } else {
            self.pts + 1
        };
        for q in Quantity::ALL {
            for comp in 0..self.components(q) {
                let s = self.slot(q, comp);
                self.vals[s * self.width + m] = badness(q, comp, kin, f, legs, self.lean);
            }
        }
    }
}

/// Fills `kin` with the state of `mode` of cycle `c` at parameter `s` in (0, 1): time
/// `s * duration` in Phase I; in Phase II beta `beta_start + s (beta_end - beta_start)`
/// over the top, or after a stall the rise to the apex for `s < 1/2` and the fall back
/// after (the check scan's parameterisation); with leg mass (a motion solved with it)
/// time `s * duration` in Phase II too.
pub fn fill_at_param(sim: &Motion, c: u32, mode: Mode, s: f64, kin: &mut Kinematics) {
    fill_at_param_with(sim, c, mode, s, kin, false);
}

/// The beta of parameter `s` in Phase II of cycle `c`, and whether it is on the fall back.
pub(crate) fn phase_two_param(p2: &crate::motion::phase_two::PhaseTwo, s: f64) -> (f64, bool) {
    let (top, falling, u) = match p2.end {
        PhaseTwoEnd::Touchdown { .. } => (p2.beta_end, false, s),
        PhaseTwoEnd::Stall { apex_beta, .. } => {
            if s < 0.5 {
                (apex_beta, false, 2.0 * s)
            } else {
                (apex_beta, true, 2.0 - 2.0 * s)
            }
        }
    };
    (p2.beta_start + (top - p2.beta_start) * u, falling)
}

/// [`fill_at_param`]; with `lean` only what the inverse dynamics of massless legs needs:
/// the free legs are left out and a Phase II instant's time is not computed (`kin.t_s` is
/// NaN; see [`time_at_param`]).
pub fn fill_at_param_with(
    sim: &Motion,
    c: u32,
    mode: Mode,
    s: f64,
    kin: &mut Kinematics,
    lean: bool,
) {
    let span = &sim.spans[c as usize];
    match mode {
        Mode::PhaseOne => {
            let tau = (span.t1e - span.t1s) * s;
            if lean {
                let st = sim.model.phase_one.state(tau);
                fill_phase_one_contacts(&sim.model, c, span.t1s, tau, &st, kin);
            } else {
                kinematics_at(sim, mode, c, tau, kin);
            }
        }
        // With leg mass Phase II is the integrated motion: uniform in time.
        Mode::PhaseTwo if sim.leg_cycle(c).is_some() => {
            kinematics_at(sim, mode, c, (span.t2e - span.t1e) * s, kin)
        }
        Mode::PhaseTwo => {
            let p2 = &span.phase_two;
            let (beta, falling) = phase_two_param(p2, s);
            if lean {
                let rate = p2.rate_at(beta);
                let st = PhaseTwoState {
                    beta,
                    beta_rate: if falling { -rate } else { rate },
                    beta_accel: -p2.k * beta.cos(),
                };
                fill_phase_two_contacts(sim, c, span.t1e, f64::NAN, &st, kin);
            } else {
                let (tau, st) = p2.state_at_beta(beta, falling);
                fill_phase_two_state(sim, c, span.t1e, tau, &st, kin);
            }
        }
    }
}

/// The time [s] (of the solved motion) of parameter `s` of `mode` of cycle `c`: `s = 0` and
/// `s = 1` are the mode's exact ends.
pub fn time_at_param(sim: &Motion, c: u32, mode: Mode, s: f64) -> f64 {
    let span = &sim.spans[c as usize];
    match mode {
        Mode::PhaseOne => span.t1s + (span.t1e - span.t1s) * s,
        Mode::PhaseTwo if s <= 0.0 => span.t1e,
        Mode::PhaseTwo if s >= 1.0 => span.t1e + (span.t2e - span.t1e),
        Mode::PhaseTwo if sim.leg_cycle(c).is_some() => span.t1e + (span.t2e - span.t1e) * s,
        Mode::PhaseTwo => {
            let p2 = &span.phase_two;
            let (beta, falling) = phase_two_param(p2, s);
            span.t1e + p2.time_at_beta(beta, falling)
        }
    }
}

/// What a refinement works with: the motion, the mode, the force model and the buffers.
pub struct Refiner<'a> {
    /// The motion.
    pub sim: &'a Motion,
    /// Cycle.
    pub cycle: u32,
    /// Mode.
    pub mode: Mode,
    /// The force model solved.
    pub model: ForceModel,
    /// The solver (of `sim`'s model).
    pub solver: &'a mut ForceSolver,
    /// Kinematics buffer.
    pub kin: &'a mut Kinematics,
    /// Leg forces buffer (N entries).
    pub legs: &'a mut [LegForce],
    /// Massless legs: the lean instants of [`fill_at_param_with`] (no free legs, no Phase II
    /// time), and no free legs' speeds.
    pub lean: bool,
}

impl Refiner<'_> {
    /// Badness of component `comp` of `q` at parameter `s`; leaves the instant in `kin`.
    fn eval(&mut self, q: Quantity, comp: usize, s: f64) -> f64 {
        fill_at_param_with(self.sim, self.cycle, self.mode, s, self.kin, self.lean);
        if q.needs_forces() {
            let f = self.solver.solve(self.kin, self.model, self.legs);
            badness(q, comp, self.kin, &f, self.legs, self.lean)
        } else {
            badness(
                q,
                comp,
                self.kin,
                &InstantForces {
                    contacts: [None, None],
                    residual_moment_nm: 0.0,
                },
                self.legs,
                self.lean,
            )
        }
    }

    /// Refines the scanned extremes of the quantities `qs`: for every bracket that can
    /// matter (see the module docs; with `thresholds` `None` every bracket, else those that
    /// can reach `thresholds[q]`, which is raised by each refined value), the true extreme
    /// inside it is offered to `offer(q, comp, badness, s, kin)` with its parameter `s` and
    /// `kin` at its instant.
    /// Offers are never less extreme than the bracket's scan value.
    pub fn refine(
        &mut self,
        scan: &ModeScan,
        qs: &[Quantity],
        mut thresholds: Option<&mut [f64; 4]>,
        mut offer: impl FnMut(Quantity, usize, f64, f64, &Kinematics),
    ) {
        let w = scan.width;
        if w < 3 {
            return;
        }
        // Contacts whose normal force reaches zero in this mode (at a scan point or at a
        // refined minimum): their friction ratio is unbounded near there (and the
        // `normal_force` check fails), so it is not refined.
        let mut unloaded = [false; 2];
        for (comp, u) in unloaded.iter_mut().enumerate() {
            let row = &scan.vals[scan.slot(Quantity::Normal, comp) * w..][..w];
            *u = row.iter().any(|&v| v >= 0.0);
        }
        for &q in qs {
            for comp in 0..scan.components(q) {
                if q == Quantity::Mu && unloaded.get(comp) == Some(&true) {
                    continue;
                }
                let row = &scan.vals[scan.slot(q, comp) * w..][..w];
                for m in 0..w {
                    let v = row[m];
                    if !v.is_finite() {
                        continue;
                    }
                    let left = (m > 0).then(|| row[m - 1]);
                    let right = (m + 1 < w).then(|| row[m + 1]);
                    if left.is_some_and(|l| l > v) || right.is_some_and(|r| r > v) {
                        continue;
                    }
                    // A flat run (a held leg's zero speed) has nothing inside.
                    if left.is_none_or(|l| l == v) && right.is_none_or(|r| r == v) {
                        continue;
                    }
                    if let Some(th) = thresholds.as_deref() {
                        let d2 = match (left, right) {
                            (Some(l), Some(r)) => 2.0 * v - l - r,
                            (Some(x), None) | (None, Some(x)) => 2.0 * (v - x),
                            (None, None) => 0.0,
                        };
                        let reach = if d2.is_finite() {
                            v + 4.0 * d2 + 1e-12 * v.abs()
                        } else {
                            f64::INFINITY
                        };
                        if reach < th[q.index()] {
                            continue;
                        }
                    }
                    // Interior points are searched on both sides; a mode end (exact already)
                    // only towards the inside.
                    let (a, b) = (
                        scan.param(m.saturating_sub(1)),
                        scan.param((m + 1).min(w - 1)),
                    );
                    let (x0, f0) = if m == 0 || m + 1 == w {
                        let x = 0.5 * (a + b);
                        (x, self.eval(q, comp, x))
                    } else {
                        (scan.param(m), v)
                    };
                    // A mode end falling away inward: the end (in the scan) is the bracket's
                    // extreme, a search would only crawl to it. The midpoint is the quarter
                    // step, the next two scan points half and one and a half steps in.
                    if w >= 4 && (m == 0 || m + 1 == w) {
                        let (n1, n2) = if m == 0 { (1, 2) } else { (w - 2, w - 3) };
                        if end_bracket_is_monotone(-v, -f0, -row[n1], -row[n2]) {
                            continue;
                        }
                    }
                    let best =
                        brent_max(|s| self.eval(q, comp, s), a, b, Some((x0, f0)), BRENT_TOL);
                    let (x, fx) = (best.x, best.f);
                    if !fx.is_finite() || fx <= v {
                        continue;
                    }
                    // Leave the instant of the optimum in `kin` for the offer.
                    let fx = self.eval(q, comp, x);
                    if let Some(th) = thresholds.as_deref_mut() {
                        th[q.index()] = th[q.index()].max(fx);
                    }
                    if q == Quantity::Normal && fx >= 0.0 {
                        unloaded[comp] = true;
                    }
                    offer(q, comp, fx, x, self.kin);
                }
            }
        }
    }
}
