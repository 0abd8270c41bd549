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
//!   Brent 1973, ch. 5) finds the extremum inside the bracket to 1e-6 of the bracket,
//!   and the vertex of the parabola through three values 4e-5 of the bracket apart
//!   around it locates it to ~1e-10 ([`vertex_max`]): the same instant whatever the
//!   rounding of the arithmetic (a search alone stops anywhere within ~1e-8, the square
//!   root of the rounding, of a smooth extremum), and its value exact to rounding;
//! * a mode end's value is exact (it is a scan instant), so its bracket is skipped where
//!   the values falling away from it (the end, a point a quarter of a scan spacing in, and
//!   the two scan points next to it) prove by the mean value theorem, with the same 32-fold
//!   curvature margin as the clearance refinement's, that nothing in it is more extreme
//!   ([`end_bracket_is_monotone`], shared with the clearance refinement; where the
//!   curvature is too large at the scan's scale, the same proof a quarter of the scale
//!   closer to the end, [`end_half_step_is_monotone`], three more evaluations): most mode ends
//!   that are extreme are a monotone approach to a transition, where a search only
//!   converges onto the end (25-55 evaluations at the interior tolerance; a mode end's
//!   bracket that is searched is searched to [`END_TOL`]);
//! * a bracket is searched only where it can matter: when its scan value plus four times
//!   its second difference reaches the worst value known so far (for a parabola the peak
//!   exceeds the best scan point of its bracket by at most half the second difference, so
//!   this is an eightfold safety margin); the force analysis of the outputs searches every
//!   bracket (it reports per-leg and per-phase peaks).
//!
//! With massless legs (`lean`) the scan holds every quantity per contact (8 rows whatever
//! N; a free massless leg carries no force and its speed is taken in closed form) and an
//! instant is solved by [`ForceSolver::contact_loads`], the contacts only.
//!
//! Where a contact's normal force reaches zero in a mode (at a scan point or a refined
//! minimum) its friction ratio is unbounded nearby and the `normal_force` check fails; that
//! contact's friction ratio is then not refined in that mode (its scan values stand).
//!
//! The parameter of a mode is the scan's own: time in Phase I, beta in Phase II (over the
//! rise, and the fall back after a stall), mapped to [0, 1].

use super::config::ForceModel;
use super::kinematics::{
    Kinematics, fill_phase_one_contacts, fill_phase_two_contacts_with, fill_phase_two_state,
    kinematics_at,
};
use super::solver::{ContactLoad, ForceSolver, InstantForces, LegForce};
use crate::math::minimize::{
    Tolerance, Untrusted, brent_max, end_bracket_is_monotone, end_bracket_may_be_monotone,
    end_half_step_is_monotone, vertex_max,
};
use crate::motion::phase_two::PhaseTwoEnd;
use crate::motion::phase_two::PhaseTwoState;
use crate::motion::run::{Mode, Motion};

/// The search's tolerance inside an interior bracket, as a fraction of the bracket; the
/// extremum is then located by the vertex of the parabola around the search's result
/// ([`vertex_max`], step [`VERTEX_STEP`] of the bracket): the same instant under any
/// rounding of the arithmetic (to ~1e-10 of the bracket), its value exact to rounding.
const SEARCH_TOL: f64 = 1e-6;

/// The vertex step, as a fraction of the bracket: 40 times the search's tolerance.
const VERTEX_STEP: f64 = 4e-5;

/// The tolerance of an interior bracket where the vertex is not used: 2e-8 of the mode's
/// parameter, so that the value at a smooth extremum is exact to rounding.
const TIGHT_TOL: Tolerance = Tolerance {
    rel: 2e-8,
    abs: 1e-14,
};

/// The tolerance of a mode end's bracket that its monotone test did not skip: 1e-6 of the
/// mode's parameter. There the search mostly converges onto the end, which is exact
/// already (the offer is then not taken); where it finds an interior extreme, its value is
/// still exact to rounding (an error d in the argument of a smooth extreme changes the
/// value by ~f'' d^2 / 2, about 1e-12 of it), only its instant is located more loosely.
const END_TOL: Tolerance = Tolerance {
    rel: 1e-6,
    abs: 1e-6,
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

/// How bad component `comp` (a contact for the normal force and the friction ratio, a leg
/// for |F_m| and |p-dot|) of quantity `q` is at one instant, as a number to maximise: the
/// normal force negated; -inf where the quantity does not apply (no such contact, or the
/// friction ratio of a contact whose normal force is not positive).
fn badness(
    q: Quantity,
    comp: usize,
    kin: &Kinematics,
    f: &InstantForces,
    legs: &[LegForce],
) -> f64 {
    match q {
        Quantity::Normal => f.contacts[comp].map_or(f64::NEG_INFINITY, |c| -c.normal_n),
        Quantity::Mu => match f.contacts[comp] {
            Some(c) if c.normal_n > 0.0 => c.mu_required,
            _ => f64::NEG_INFINITY,
        },
        Quantity::Force => legs[comp].axial_n.abs(),
        Quantity::Speed => kin.legs[comp].rate_mps.abs(),
    }
}

/// The badness of every slot of the lean layout (massless legs): per quantity, contact 0
/// then contact 1, where |F_m| and |p-dot| are those of the contact's leg (a free massless
/// leg carries no force, and its speed is taken in closed form); -inf for an absent
/// contact. The same numbers as [`badness`] of the contact legs.
pub(crate) fn lean_badness(kin: &Kinematics, loads: &[Option<ContactLoad>; 2]) -> [f64; 8] {
    let mut v = [f64::NEG_INFINITY; 8];
    for j in 0..2 {
        let (Some(c), Some(l)) = (kin.contacts[j], loads[j]) else {
            continue;
        };
        v[j] = -l.normal_n;
        if l.normal_n > 0.0 {
            v[2 + j] = l.mu_required;
        }
        v[4 + j] = l.axial_abs_n;
        v[6 + j] = kin.legs[c.leg].rate_mps.abs();
    }
    v
}

/// The scan of one mode: every component's badness at the sorted scan instants (the mode's
/// start, the interior points, its end), the buffer reused from mode to mode.
///
/// Two layouts: the full one (a component of |F_m| and |p-dot| is a leg, `4 + 2N` rows),
/// and the lean one of massless legs (`lean`: every quantity per contact, 8 rows whatever
/// N, the contact legs fixed within a mode; see [`lean_badness`]).
#[derive(Debug, Clone, Default)]
pub struct ModeScan {
    legs: usize,
    lean: bool,
    width: usize,
    pts: usize,
    vals: Vec<f64>,
    /// Lean layout: the leg of contact 0 and 1 in this mode (`usize::MAX` if absent).
    contact_legs: [usize; 2],
    /// The second half of the instants (in parameter order) are copies of the first
    /// half's mirror images ([`ModeScan::mirror_lean`]): only the first half's brackets
    /// are searched.
    mirrored: bool,
}

impl ModeScan {
    /// Starts the scan of a mode with `pts` interior points for `legs` legs (`lean`: the
    /// lean layout, recorded by [`ModeScan::record_lean`]).
    pub fn begin(&mut self, legs: usize, pts: usize, lean: bool) {
        self.legs = legs;
        self.lean = lean;
        self.pts = pts;
        self.width = pts + 2;
        self.contact_legs = [usize::MAX; 2];
        self.mirrored = false;
        self.vals.clear();
        self.vals
            .resize(self.slots() * self.width, f64::NEG_INFINITY);
    }

    fn slots(&self) -> usize {
        if self.lean { 8 } else { 4 + 2 * self.legs }
    }

    /// The slot of component `comp` of `q`: contacts 0, 1 of the normal force and of the
    /// friction ratio, then the legs' (lean: the contacts') forces and speeds.
    fn slot(&self, q: Quantity, comp: usize) -> usize {
        let per = if self.lean { 2 } else { self.legs };
        match q {
            Quantity::Normal => comp,
            Quantity::Mu => 2 + comp,
            Quantity::Force => 4 + comp,
            Quantity::Speed => 4 + per + comp,
        }
    }

    fn components(&self, q: Quantity) -> usize {
        match q {
            Quantity::Normal | Quantity::Mu => 2,
            Quantity::Force | Quantity::Speed if self.lean => 2,
            Quantity::Force | Quantity::Speed => self.legs,
        }
    }

    /// The component a refined extreme is reported under: a contact for the normal force
    /// and the friction ratio, a leg for |F_m| and |p-dot|.
    fn reported(&self, q: Quantity, comp: usize) -> usize {
        match q {
            Quantity::Force | Quantity::Speed if self.lean => self.contact_legs[comp],
            _ => comp,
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

    /// Sorted position of scan instant `i` in the order of
    /// [`super::analysis::fill_check_instant`] (interior points `0..pts`, then the start,
    /// then the end).
    fn position(&self, i: usize) -> usize {
        if i < self.pts {
            i + 1
        } else if i == self.pts {
            0
        } else {
            self.pts + 1
        }
    }

    /// Records scan instant `i` (see [`ModeScan::position`]) in the full layout.
    pub fn record(&mut self, i: usize, kin: &Kinematics, f: &InstantForces, legs: &[LegForce]) {
        debug_assert!(!self.lean, "the lean layout records through record_lean");
        let m = self.position(i);
        for q in Quantity::ALL {
            for comp in 0..self.components(q) {
                let s = self.slot(q, comp);
                self.vals[s * self.width + m] = badness(q, comp, kin, f, legs);
            }
        }
    }

    /// The scan instant whose mirror image instant `i` is in a mode symmetric about its
    /// middle (parameter `s` <-> `1 - s`), if it comes earlier in the order of
    /// [`super::analysis::fill_check_instant`]: interior point `pts - 1 - i` for the later
    /// half of the interior points, the start for the end.
    pub(crate) fn mirror_of(&self, i: usize) -> Option<usize> {
        if i < self.pts {
            let j = self.pts - 1 - i;
            (j < i).then_some(j)
        } else if i == self.pts + 1 {
            Some(self.pts)
        } else {
            None
        }
    }

    /// Records scan instant `i` in the lean layout as a copy of its mirror image `j`
    /// ([`ModeScan::mirror_of`], recorded before), and marks the scan mirrored; returns
    /// the copied values (the layout of [`lean_badness`]).
    pub(crate) fn mirror_lean(&mut self, i: usize, j: usize) -> [f64; 8] {
        debug_assert!(self.lean, "mirroring is for the lean layout");
        self.mirrored = true;
        let (mi, mj) = (self.position(i), self.position(j));
        let mut vals = [0.0; 8];
        for (slot, v) in vals.iter_mut().enumerate() {
            *v = self.vals[slot * self.width + mj];
            self.vals[slot * self.width + mi] = *v;
        }
        vals
    }

    /// Records scan instant `i` in the lean layout: `vals` from [`lean_badness`] at `kin`.
    pub(crate) fn record_lean(&mut self, i: usize, kin: &Kinematics, vals: &[f64; 8]) {
        debug_assert!(self.lean, "the full layout records through record");
        for (j, c) in kin.contacts.iter().enumerate() {
            if let Some(c) = c {
                self.contact_legs[j] = c.leg;
            }
        }
        let m = self.position(i);
        for (slot, v) in vals.iter().enumerate() {
            self.vals[slot * self.width + m] = *v;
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
/// the free legs are left out, a Phase I instant's core angle and a Phase II instant's time
/// are not computed (`kin.angle_rad`, `kin.t_s` are NaN; see [`time_at_param`]).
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
                // The loads of massless legs need no angle (the contact axes come from the
                // levers): `kin.angle_rad` is left NaN.
                let st = sim.model.phase_one.state_without_angle(tau);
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
                // One sin_cos for the pose and Eq. (19)'s beta-ddot = -k cos(beta) (the cos of
                // sin_cos is cos's, bit for bit: see the test in kinematics.rs).
                let (sb, cb) = beta.sin_cos();
                let st = PhaseTwoState {
                    beta,
                    beta_rate: if falling { -rate } else { rate },
                    beta_accel: -p2.k * cb,
                };
                fill_phase_two_contacts_with(sim, c, span.t1e, f64::NAN, &st, (sb, cb), kin);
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
    /// time) and the lean layout of the scan (which must then be lean too).
    pub lean: bool,
}

impl Refiner<'_> {
    /// Badness of component `comp` of `q` at parameter `s` (in the layout of the scan,
    /// `lean` or full); leaves the instant in `kin`.
    fn eval(&mut self, q: Quantity, comp: usize, s: f64) -> f64 {
        fill_at_param_with(self.sim, self.cycle, self.mode, s, self.kin, self.lean);
        if self.lean {
            let loads = if q.needs_forces() {
                self.solver.contact_loads(self.kin, self.model)
            } else {
                // Only the contact's presence matters for a speed.
                let l = ContactLoad {
                    normal_n: 0.0,
                    mu_required: 0.0,
                    axial_abs_n: 0.0,
                };
                [Some(l), Some(l)]
            };
            let slot = match q {
                Quantity::Normal => comp,
                Quantity::Mu => 2 + comp,
                Quantity::Force => 4 + comp,
                Quantity::Speed => 6 + comp,
            };
            lean_badness(self.kin, &loads)[slot]
        } else if q.needs_forces() {
            let f = self.solver.solve(self.kin, self.model, self.legs);
            badness(q, comp, self.kin, &f, self.legs)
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
            )
        }
    }

    /// Refines the scanned extremes of the quantities `qs`: for every bracket that can
    /// matter (see the module docs; with `thresholds` `None` every bracket, else those that
    /// can reach `thresholds[q]`, which is raised by each refined value), the true extreme
    /// inside it is offered to `offer(q, comp, badness, s, kin)` with its component (a
    /// contact for the normal force and the friction ratio, a leg for |F_m| and |p-dot|),
    /// its parameter `s` and `kin` at its instant.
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
        debug_assert_eq!(scan.lean, self.lean, "the scan's layout is the refiner's");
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
                // A row of one value throughout (an absent contact's -inf, a held leg's zero
                // speed) has no point above a neighbour and nothing inside: every point of
                // it would be passed over below.
                if row.iter().all(|&x| x == row[0]) {
                    continue;
                }
                // A mirrored scan's later half repeats the earlier one's brackets (the
                // middle bracket, around parameter 1/2, is the earlier half's last).
                let searched = if scan.mirrored { w.div_ceil(2) } else { w };
                for m in 0..searched {
                    let v = row[m];
                    // Most points: a point below a neighbour (the tests below, in a cheaper
                    // form: a missing neighbour of a mode end is -inf, below everything).
                    let l = if m > 0 { row[m - 1] } else { f64::NEG_INFINITY };
                    let r = if m + 1 < w {
                        row[m + 1]
                    } else {
                        f64::NEG_INFINITY
                    };
                    if l > v || r > v || !v.is_finite() {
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
                        // A mode end (exact already): skipped where the values falling away
                        // from it prove that nothing in the bracket is more extreme (see
                        // the module docs; the badness is maximised, the proof is for a
                        // minimum: negated).
                        let (f1, f2, quarter) = if m == 0 {
                            (row[1], row[2], 0.25 / scan.pts as f64)
                        } else {
                            (row[w - 2], row[w - 3], 1.0 - 0.25 / scan.pts as f64)
                        };
                        // The quarter point is the bracket's middle, where the search
                        // starts.
                        let fq = self.eval(q, comp, quarter);
                        if w >= 4 && end_bracket_may_be_monotone(-v, -f1, -f2) {
                            if end_bracket_is_monotone(-v, -fq, -f1, -f2) {
                                continue;
                            }
                            // One scale closer to the end (h/16, h/8, 3h/8 from it).
                            let (end, h) = if m == 0 {
                                (0.0, 1.0 / scan.pts as f64)
                            } else {
                                (1.0, -1.0 / scan.pts as f64)
                            };
                            let z =
                                [0.0625, 0.125, 0.375].map(|u| -self.eval(q, comp, end + u * h));
                            if end_half_step_is_monotone(-v, -fq, -f1, -f2, z) {
                                continue;
                            }
                        }
                        (quarter, fq)
                    } else {
                        (scan.param(m), v)
                    };
                    let tol = if m == 0 || m + 1 == w {
                        END_TOL
                    } else {
                        Tolerance {
                            rel: 0.0,
                            abs: SEARCH_TOL * (b - a),
                        }
                    };
                    let end = m == 0 || m + 1 == w;
                    let best = brent_max(|s| self.eval(q, comp, s), a, b, Some((x0, f0)), tol);
                    // Where the vertex cannot be trusted: curved but not a parabola at its scale,
                    // an interior bracket's search goes on to the tight tolerance; otherwise
                    // (a plateau, the extreme at the bracket's end, a mode end's bracket: see
                    // END_TOL) the search's result stands.
                    let best = match vertex_max(
                        |s| self.eval(q, comp, s),
                        best,
                        VERTEX_STEP * (b - a),
                        a,
                        b,
                    ) {
                        Ok(v) => v,
                        Err(Untrusted::NotParabolic) if !end => brent_max(
                            |s| self.eval(q, comp, s),
                            a,
                            b,
                            Some((best.x, best.f)),
                            TIGHT_TOL,
                        ),
                        Err(_) => best,
                    };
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
                    offer(q, scan.reported(q, comp), fx, x, self.kin);
                }
            }
        }
    }
}
