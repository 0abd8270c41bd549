//! The Phase II energy check with leg mass, from the simulated Phase II.
//!
//! With massless legs the check is the corrected Eq. (5): the pendulum's energy integral
//! gives beta-dot^2 = w^2 - 2k (sin beta - sin theta0), so Phase II passes its apex iff
//! s = 2k (e - 1), the beta-dot^2 left at the upright, is positive; the margin is the speed
//! of C before braking in excess of the speed that leaves s = 0. With leg mass there is no
//! energy integral (the actuators do work), so s is read from the simulated motion:
//!
//! * a Phase II that completes: s = the least beta-dot^2 over the phase (for the pendulum,
//!   the value at the upright, 2k (e - 1));
//! * a stall with apex at (t_a, beta_a): near its bottleneck the motion has the normal
//!   form beta-dot^2 = s + kappa (beta - beta*)^2, so beta-ddot = kappa (beta - beta*) and,
//!   at the apex (beta-dot = 0), s = -beta-ddot_a^2 / kappa, with kappa the derivative of
//!   beta-ddot by beta at the apex (from the equation of motion, by central difference).
//!
//! Both sides tend to 0 as the braking rate approaches the least rate that completes Phase II
//! (at that rate the motion touches beta-dot = 0 with beta-ddot = 0), so s, and the margin,
//! are continuous across the stall. As the massless check, the margin is expressed as a
//! speed of C before braking: with gamma = w / v the braking's gain (beta-dot after per
//! speed of C before), margin = v - sqrt(v^2 - s / gamma^2), which for the pendulum is exactly
//! Eq. (5)'s v - v_needed. The worst cycle decides.
//!
//! Continuity holds where the stall is the Phase II's own (the plans do not depend on it,
//! as in a one-cycle run, where every free leg holds: tested to 1e-12 m/s). In a longer run
//! the free legs' plans depend on the touchdowns, and a leg aimed at a touchdown that does
//! not happen holds: at the least rate that completes, the completing fixed point of the
//! plans can end in a fold (it ceases to exist with a finite surplus) while the stall that
//! takes over has the legs holding, so the outcome and the margin jump there (the paper's
//! robot at M_r = 1 kg, K = 3, `rigid_body`: +0.011 m/s just above, -0.069 m/s just
//! below). When the fixed point does not converge (near such a fold) the check fails: the
//! outcome is not determined.

use crate::motion::phase_two::PhaseTwoEnd;
use crate::motion::phase_two_legs::LegCycle;
use crate::motion::run::Motion;

/// The simulated Phase II energy margin of a run with leg mass (its worst cycle).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimulatedApex {
    /// Signed beta-dot^2 surplus s at the bottleneck (see the module docs) [rad^2/s^2].
    pub surplus_rad2ps2: f64,
    /// The same as a speed margin of C before braking [m/s].
    pub margin_mps: f64,
    /// The cycle.
    pub cycle: u32,
    /// Run time of the bottleneck (least beta-dot) or of the stall apex [s].
    pub time_s: f64,
    /// beta there [deg].
    pub beta_deg: f64,
    /// Whether that cycle stalled.
    pub stalled: bool,
    /// Whether the run's leg plans are consistent with its events (see
    /// [`crate::motion::run_legs`]); if not, the check fails whatever the surplus.
    pub consistent: bool,
}

/// The signed surplus s of one cycle and where: (s, local time, beta [rad], stalled).
pub fn cycle_surplus(lc: &LegCycle) -> (f64, f64, f64, bool) {
    let p2 = &lc.phase_two;
    match p2.end {
        PhaseTwoEnd::Touchdown { .. } => {
            let (tau, w) = p2.least_rate();
            (w * w.abs(), tau, p2.state(tau).beta, false)
        }
        PhaseTwoEnd::Stall {
            apex_beta,
            apex_time_s,
        } => {
            if !apex_time_s.is_finite() {
                // Balanced on the upright for ever: exactly the threshold.
                return (0.0, p2.duration_s, apex_beta, true);
            }
            let sys = p2.system();
            let (acc, _) = sys.accel_power(apex_time_s, apex_beta, 0.0);
            let h = 1e-6;
            let kappa = (sys.accel_power(apex_time_s, apex_beta + h, 0.0).0
                - sys.accel_power(apex_time_s, apex_beta - h, 0.0).0)
                / (2.0 * h);
            let s = -acc * acc / kappa.max(1e-12);
            (s, apex_time_s, apex_beta, true)
        }
    }
}

/// The speed margin [m/s] of surplus `s` for braking from speed `v` [m/s] to beta-dot `w`.
pub fn speed_margin(s: f64, v: f64, w: f64) -> f64 {
    if !(v > 0.0 && w > 0.0) {
        return if s > 0.0 { 0.0 } else { -v.abs() };
    }
    let gamma = w / v;
    v - (v * v - s / (gamma * gamma)).max(0.0).sqrt()
}

/// The simulated Phase II margin of `motion` (`None` without the motion with leg mass).
pub fn simulated_apex(motion: &Motion) -> Option<SimulatedApex> {
    let mut worst: Option<SimulatedApex> = None;
    for (c, lc) in motion.legs.iter().enumerate() {
        let (s, tau, beta, stalled) = cycle_surplus(lc);
        let margin = speed_margin(s, lc.braking.speed_before_mps, lc.braking.rate_after);
        let here = SimulatedApex {
            surplus_rad2ps2: s,
            margin_mps: margin,
            cycle: c as u32,
            time_s: motion.spans[c].t1e + tau,
            beta_deg: beta.to_degrees(),
            stalled,
            consistent: motion.legs_consistent,
        };
        if worst.is_none_or(|w| here.margin_mps < w.margin_mps) {
            worst = Some(here);
        }
    }
    worst
}
