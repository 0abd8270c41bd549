//! Extremes of the forces over a phase, a cycle or the run, and what each model needs.

use std::cmp::Ordering;

use serde::{Deserialize, Serialize};

use super::config::ForceModel;
use super::kinematics::Kinematics;
use super::solver::{InstantForces, LegForce};

/// The relative tolerance within which two candidates for an extreme count as equal, and two
/// instants as the same: 1e-13. Exactly equal extremes are common (the `particle` model's
/// friction ratio is constant through Phase I; a mode's end and the next mode's start are
/// one instant), and the computed copies of one value differ by rounding, a few 1e-16
/// relative per operation over the few dozen operations of an instant's kinematics and
/// inverse dynamics (measured: at most ~1e-15 over the goldens' ties). 1e-13 is far above
/// that and far below anything physical, and below the 1e-12 relative margin with which the
/// verdict's refinement keeps every bracket that can reach the worst value
/// ([`super::refine`]), so the verdict and the analysis of the outputs see the same
/// candidates for a tie.
pub const TIE_REL: f64 = 1e-13;

/// Whether `a` and `b` agree within [`TIE_REL`] (relative to the larger magnitude; equal
/// infinities agree).
pub fn tied(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= TIE_REL * a.abs().max(b.abs())
}

/// The tie rule of every reported extreme of the force analysis: whether candidate `v` at
/// time `t` [s] and index `i` (1-based contact or leg) is to be reported instead of the
/// current `cv` at `ct`, `ci` for a maximum (a minimum compares the negated values). The
/// larger value wins; values that are [`tied`] are one value, and of those the earliest
/// instant is reported (instants that are [`tied`] are one instant), then the lowest index.
/// Which of exactly equal extremes is reported is then a stated rule, not the rounding of
/// the candidates (which flips under any refactoring of the arithmetic).
pub fn worse_max(v: f64, t: f64, i: Option<u32>, cv: f64, ct: f64, ci: Option<u32>) -> bool {
    worse_max_with(v, i, cv, ci, || instant_order(t, ct))
}

/// The order of instants `t` and `ct` [s] for [`worse_max`]: `Equal` when [`tied`].
pub fn instant_order(t: f64, ct: f64) -> Ordering {
    if tied(t, ct) {
        Ordering::Equal
    } else if t < ct {
        Ordering::Less
    } else {
        Ordering::Greater
    }
}

/// [`worse_max`] with the order of the two instants given by `order` (called only for tied
/// values): for a caller that knows it without the times.
pub(crate) fn worse_max_with(
    v: f64,
    i: Option<u32>,
    cv: f64,
    ci: Option<u32>,
    order: impl FnOnce() -> Ordering,
) -> bool {
    if !tied(v, cv) {
        return v > cv;
    }
    match order() {
        Ordering::Less => true,
        Ordering::Equal => i < ci,
        Ordering::Greater => false,
    }
}

/// An extreme value over time: the value, when it occurs and where (a 1-based leg or
/// contact index, by field). `time_s` is `None` when nothing qualified (value 0 then).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Extreme {
    /// The value.
    pub value: f64,
    /// When [s].
    pub time_s: Option<f64>,
    /// Leg (1..=N) or contact (1 rear, 2 front / pivot), per field; `None` if not
    /// applicable.
    pub index: Option<u32>,
}

impl Extreme {
    pub(crate) fn max() -> Self {
        Self {
            value: f64::NEG_INFINITY,
            time_s: None,
            index: None,
        }
    }
    pub(crate) fn min() -> Self {
        Self {
            value: f64::INFINITY,
            time_s: None,
            index: None,
        }
    }
    /// Takes (`v`, `t`, `i`) when it is the larger by [`worse_max`] (or the first).
    pub(crate) fn up(&mut self, v: f64, t: f64, i: Option<u32>) -> bool {
        let better = match self.time_s {
            None => true,
            Some(t0) => worse_max(v, t, i, self.value, t0, self.index),
        };
        if better {
            *self = Self {
                value: v,
                time_s: Some(t),
                index: i,
            };
        }
        better
    }
    /// Takes (`v`, `t`, `i`) when it is the smaller by [`worse_max`] of the negated values
    /// (or the first).
    pub(crate) fn down(&mut self, v: f64, t: f64, i: Option<u32>) -> bool {
        let better = match self.time_s {
            None => true,
            Some(t0) => worse_max(-v, t, i, -self.value, t0, self.index),
        };
        if better {
            *self = Self {
                value: v,
                time_s: Some(t),
                index: i,
            };
        }
        better
    }
    pub(crate) fn merge_max(&mut self, o: &Self) {
        if let Some(t) = o.time_s {
            self.up(o.value, t, o.index);
        }
    }
    pub(crate) fn merge_min(&mut self, o: &Self) {
        if let Some(t) = o.time_s {
            self.down(o.value, t, o.index);
        }
    }
    /// This extreme with the value of an empty one set to 0.
    pub fn finalized(mut self) -> Self {
        self.finalize();
        self
    }
    pub(crate) fn finalize(&mut self) {
        if self.time_s.is_none() {
            self.value = 0.0;
        }
    }
}

/// Peaks over one phase, one cycle or the run, under one force model, evaluated at every
/// output sample and at `check_points_per_mode` interior instants of every mode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PhasePeaks {
    /// Largest |F_m| over all legs [N] (index: leg).
    pub max_actuator_force_n: Extreme,
    /// Largest |F_m| of each leg [N].
    pub actuator_force_by_leg_n: Vec<f64>,
    /// Largest |F_t| [N] (index: leg).
    pub max_transverse_force_n: Extreme,
    /// Largest |T| [N m] (index: leg).
    pub max_bearing_torque_nm: Extreme,
    /// Largest |p-dot| of any actuator [m/s] (index: leg).
    pub max_actuator_speed_mps: Extreme,
    /// Largest |F_m p-dot| [W] (index: leg).
    pub max_actuator_power_w: Extreme,
    /// Least normal force [N] (index: contact).
    pub min_normal_force_n: Extreme,
    /// Largest normal force [N] (index: contact).
    pub max_normal_force_n: Extreme,
    /// Largest |tangential force| [N] (index: contact).
    pub max_tangential_force_n: Extreme,
    /// Largest required friction ratio over instants with n > 0 (index: contact).
    pub max_mu_required: Extreme,
    /// Number of evaluated contact instants with n <= 0.
    pub nonpositive_normal_instants: u32,
    /// Largest |residual moment| [N m] (Phase II with leg mass; 0 otherwise).
    pub max_residual_moment_nm: Extreme,
}

impl PhasePeaks {
    pub(crate) fn new(legs: usize) -> Self {
        Self {
            max_actuator_force_n: Extreme::max(),
            actuator_force_by_leg_n: vec![0.0; legs],
            max_transverse_force_n: Extreme::max(),
            max_bearing_torque_nm: Extreme::max(),
            max_actuator_speed_mps: Extreme::max(),
            max_actuator_power_w: Extreme::max(),
            min_normal_force_n: Extreme::min(),
            max_normal_force_n: Extreme::max(),
            max_tangential_force_n: Extreme::max(),
            max_mu_required: Extreme::max(),
            nonpositive_normal_instants: 0,
            max_residual_moment_nm: Extreme::max(),
        }
    }

    pub(crate) fn add(&mut self, t: f64, kin: &Kinematics, legs: &[LegForce], f: &InstantForces) {
        for (k, (l, m)) in legs.iter().zip(&kin.legs).enumerate() {
            let i = Some(k as u32 + 1);
            let a = l.axial_n.abs();
            self.max_actuator_force_n.up(a, t, i);
            if a > self.actuator_force_by_leg_n[k] {
                self.actuator_force_by_leg_n[k] = a;
            }
            self.max_transverse_force_n.up(l.transverse_n.abs(), t, i);
            self.max_bearing_torque_nm.up(l.torque_nm.abs(), t, i);
            self.max_actuator_speed_mps.up(m.rate_mps.abs(), t, i);
            self.max_actuator_power_w.up(l.power_w.abs(), t, i);
        }
        for (j, c) in f.contacts.iter().enumerate() {
            let Some(c) = c else { continue };
            let i = Some(j as u32 + 1);
            self.min_normal_force_n.down(c.normal_n, t, i);
            self.max_normal_force_n.up(c.normal_n, t, i);
            self.max_tangential_force_n.up(c.tangential_n.abs(), t, i);
            if c.normal_n > 0.0 {
                self.max_mu_required.up(c.mu_required, t, i);
            } else {
                self.nonpositive_normal_instants += 1;
            }
        }
        self.max_residual_moment_nm
            .up(f.residual_moment_nm.abs(), t, None);
    }

    pub(crate) fn merge(&mut self, o: &Self) {
        self.max_actuator_force_n.merge_max(&o.max_actuator_force_n);
        for (a, b) in self
            .actuator_force_by_leg_n
            .iter_mut()
            .zip(&o.actuator_force_by_leg_n)
        {
            *a = a.max(*b);
        }
        self.max_transverse_force_n
            .merge_max(&o.max_transverse_force_n);
        self.max_bearing_torque_nm
            .merge_max(&o.max_bearing_torque_nm);
        self.max_actuator_speed_mps
            .merge_max(&o.max_actuator_speed_mps);
        self.max_actuator_power_w.merge_max(&o.max_actuator_power_w);
        self.min_normal_force_n.merge_min(&o.min_normal_force_n);
        self.max_normal_force_n.merge_max(&o.max_normal_force_n);
        self.max_tangential_force_n
            .merge_max(&o.max_tangential_force_n);
        self.max_mu_required.merge_max(&o.max_mu_required);
        self.nonpositive_normal_instants += o.nonpositive_normal_instants;
        self.max_residual_moment_nm
            .merge_max(&o.max_residual_moment_nm);
    }

    pub(crate) fn finalize(&mut self) {
        for e in [
            &mut self.max_actuator_force_n,
            &mut self.max_transverse_force_n,
            &mut self.max_bearing_torque_nm,
            &mut self.max_actuator_speed_mps,
            &mut self.max_actuator_power_w,
            &mut self.min_normal_force_n,
            &mut self.max_normal_force_n,
            &mut self.max_tangential_force_n,
            &mut self.max_mu_required,
            &mut self.max_residual_moment_nm,
        ] {
            e.finalize();
        }
    }
}

/// Peaks of one cycle under the chosen model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CyclePeaks {
    /// Cycle index.
    pub index: u32,
    /// Phase I.
    pub phase1: PhasePeaks,
    /// Phase II.
    pub phase2: PhasePeaks,
    /// The whole cycle.
    pub cycle: PhasePeaks,
}

/// Peaks of the whole run under the chosen model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunPeaks {
    /// Every Phase I.
    pub phase1: PhasePeaks,
    /// Every Phase II.
    pub phase2: PhasePeaks,
    /// Everything.
    pub all: PhasePeaks,
}

/// What one force model would need over the run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelNeeds {
    /// The model.
    pub model: ForceModel,
    /// Whether this is the model the checks use.
    pub chosen: bool,
    /// Largest required friction ratio over instants with n > 0 (index: contact).
    pub max_mu_required: Extreme,
    /// Least normal force [N] (index: contact).
    pub min_normal_force_n: Extreme,
    /// Largest |F_m| [N] (index: leg).
    pub max_actuator_force_n: Extreme,
    /// Whether every normal force is >= 0.
    pub normal_ok: bool,
    /// Whether the required friction stays within the available coefficient at every
    /// instant with n > 0 (lift-off is `normal_ok`'s business).
    pub friction_ok: bool,
    /// Number of evaluated contact instants with n <= 0.
    pub nonpositive_normal_instants: u32,
}
