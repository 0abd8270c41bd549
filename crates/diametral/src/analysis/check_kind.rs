//! Every check of the verdict, as one enum: its name, unit, pass rule, margin and detail text
//! in one place ([`CheckKind`]), evaluated from the quantities the analyses measure
//! ([`Measurements`]). A new check is a new variant: the compiler then asks for its name, unit
//! and evaluation here, and the verdict, the summary evaluation and the outputs all see it.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::analysis::forces::config::ForceModel;
use crate::analysis::forces::peaks::Extreme;
use crate::analysis::impulses as IMP;
use crate::error::ParamError;
use crate::model::impact::ImpactModel;
use crate::motion::run::Mode;

/// One check of the verdict. The order of [`CheckKind::ALL`] is the order of the checks in
/// every output (static, clearance, force checks), and so decides the "first failing" check.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum CheckKind {
    /// theta0 lies in (90 - 90/N, 90] deg.
    Theta0Range,
    /// r_{1,0} is at least the least protrusion.
    InitialExtension,
    /// The lowest centre height h exceeds the core radius.
    CoreGroundClearance,
    /// The largest extension fits the leg (L - 2r - least protrusion).
    LegTravel,
    /// The speed before braking carries Phase II over its apex (Eq. 5 corrected).
    Phase2Energy,
    /// Every free leg end stays above the ground.
    FreeEndClearance,
    /// The lifting and landing ends of Phase II keep a share of a locked leg's clearance.
    SwingEndClearance,
    /// The pivot's normal impulse at braking is >= 0.
    BrakingImpulse,
    /// The braking impulse lies within the friction cone.
    BrakingImpulseFriction,
    /// Both contacts' normal impulses at touchdown (impact and jump to the profile) are >= 0.
    TouchdownImpulse,
    /// The touchdown impulses lie within the friction cones.
    TouchdownImpulseFriction,
    /// Every contact's normal force is >= 0 (no lift-off, no hop).
    NormalForce,
    /// The required friction ratio stays within the available coefficient.
    Friction,
    /// |F_m| stays within `forces.max_actuator_force_n` (when set).
    ActuatorForceLimit,
    /// |p-dot| stays within `forces.max_actuator_speed_mps` (when set).
    ActuatorSpeedLimit,
}

/// Which analysis measures a check.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CheckStage {
    /// From the model alone, before any motion.
    Static,
    /// From the solved motion and the leg schedule (ground clearance).
    Clearance,
    /// From the transitions' contact impulses.
    Impulse,
    /// From the inverse dynamics.
    Force,
}

impl CheckKind {
    /// Every check, in output order.
    pub const ALL: [CheckKind; 15] = [
        CheckKind::Theta0Range,
        CheckKind::InitialExtension,
        CheckKind::CoreGroundClearance,
        CheckKind::LegTravel,
        CheckKind::Phase2Energy,
        CheckKind::FreeEndClearance,
        CheckKind::SwingEndClearance,
        CheckKind::BrakingImpulse,
        CheckKind::BrakingImpulseFriction,
        CheckKind::TouchdownImpulse,
        CheckKind::TouchdownImpulseFriction,
        CheckKind::NormalForce,
        CheckKind::Friction,
        CheckKind::ActuatorForceLimit,
        CheckKind::ActuatorSpeedLimit,
    ];

    /// Stable snake-case name (outputs, `--allow`).
    pub fn name(self) -> &'static str {
        match self {
            CheckKind::Theta0Range => "theta0_range",
            CheckKind::InitialExtension => "initial_extension",
            CheckKind::CoreGroundClearance => "core_ground_clearance",
            CheckKind::LegTravel => "leg_travel",
            CheckKind::Phase2Energy => "phase2_energy",
            CheckKind::FreeEndClearance => "free_end_clearance",
            CheckKind::SwingEndClearance => "swing_end_clearance",
            CheckKind::BrakingImpulse => IMP::BRAKING_IMPULSE,
            CheckKind::BrakingImpulseFriction => IMP::BRAKING_IMPULSE_FRICTION,
            CheckKind::TouchdownImpulse => IMP::TOUCHDOWN_IMPULSE,
            CheckKind::TouchdownImpulseFriction => IMP::TOUCHDOWN_IMPULSE_FRICTION,
            CheckKind::NormalForce => "normal_force",
            CheckKind::Friction => "friction",
            CheckKind::ActuatorForceLimit => "actuator_force_limit",
            CheckKind::ActuatorSpeedLimit => "actuator_speed_limit",
        }
    }

    /// Unit of the margin.
    pub fn unit(self) -> &'static str {
        match self {
            CheckKind::Theta0Range => "deg",
            CheckKind::InitialExtension
            | CheckKind::CoreGroundClearance
            | CheckKind::LegTravel
            | CheckKind::FreeEndClearance => "m",
            CheckKind::Phase2Energy | CheckKind::ActuatorSpeedLimit => "m/s",
            CheckKind::SwingEndClearance
            | CheckKind::Friction
            | CheckKind::BrakingImpulseFriction
            | CheckKind::TouchdownImpulseFriction => "ratio",
            CheckKind::BrakingImpulse | CheckKind::TouchdownImpulse => "N s",
            CheckKind::NormalForce | CheckKind::ActuatorForceLimit => "N",
        }
    }

    /// Which analysis measures it.
    pub fn stage(self) -> CheckStage {
        match self {
            CheckKind::Theta0Range
            | CheckKind::InitialExtension
            | CheckKind::CoreGroundClearance
            | CheckKind::LegTravel
            | CheckKind::Phase2Energy => CheckStage::Static,
            CheckKind::FreeEndClearance | CheckKind::SwingEndClearance => CheckStage::Clearance,
            CheckKind::BrakingImpulse
            | CheckKind::BrakingImpulseFriction
            | CheckKind::TouchdownImpulse
            | CheckKind::TouchdownImpulseFriction => CheckStage::Impulse,
            CheckKind::NormalForce
            | CheckKind::Friction
            | CheckKind::ActuatorForceLimit
            | CheckKind::ActuatorSpeedLimit => CheckStage::Force,
        }
    }

    /// Whether a failure means the robot cannot take the start pose or perform Phase I, so
    /// the run does not start (unless the run allows it, see
    /// [`crate::pipeline::evaluate::RunOptions::allowed`]). The energy check is static but
    /// does not stop the run: a short Phase II is simulated up to its stall.
    pub fn stops_run(self) -> bool {
        self.stage() == CheckStage::Static && self != CheckKind::Phase2Energy
    }

    /// The check's numbers from `m`; `None` when it does not apply (a clearance check of a
    /// run without such an end, a force check without the force analysis, a limit not set).
    pub fn value(self, m: &Measurements<'_>) -> Option<CheckValue> {
        if self.stage() == CheckStage::Static && m.statics.is_none() {
            return None;
        }
        let s = m.statics.unwrap_or(&NO_STATICS);
        let v = |ok: bool, margin: f64| {
            Some(CheckValue {
                kind: self,
                ok,
                margin,
            })
        };
        match self {
            CheckKind::Theta0Range => v(
                s.theta0_deg > s.theta0_lo_deg && s.theta0_deg <= s.theta0_hi_deg,
                (s.theta0_deg - s.theta0_lo_deg).min(s.theta0_hi_deg - s.theta0_deg),
            ),
            CheckKind::InitialExtension => v(s.r10_margin_m() >= 0.0, s.r10_margin_m()),
            CheckKind::CoreGroundClearance => {
                let m_core = s.transition_height_m - s.core_radius_m;
                v(m_core > 0.0, m_core)
            }
            CheckKind::LegTravel => {
                let m_travel = s.max_protrusion_m - s.max_extension_m;
                v(
                    m_travel >= 0.0 && s.r10_margin_m() >= 0.0,
                    m_travel.min(s.r10_margin_m()),
                )
            }
            CheckKind::Phase2Energy => match s.simulated_apex {
                Some(a) if a.consistent => v(a.surplus_rad2ps2 > 0.0, a.margin_mps),
                Some(a) => v(false, -a.margin_mps.abs()),
                None => {
                    let m_energy = s.speed_before_braking_mps - s.speed_needed_mps;
                    v(m_energy > 0.0, m_energy)
                }
            },
            CheckKind::FreeEndClearance => m
                .clearance
                .and_then(|c| c.free)
                .filter(|f| f.0.is_finite())
                .and_then(|(h, _, _)| v(h > 0.0, h)),
            CheckKind::SwingEndClearance => m
                .clearance
                .and_then(|c| c.swing)
                .filter(|f| f.0.is_finite())
                .and_then(|(q, _, _)| v(q > 0.0, q)),
            CheckKind::BrakingImpulse
            | CheckKind::BrakingImpulseFriction
            | CheckKind::TouchdownImpulse
            | CheckKind::TouchdownImpulseFriction => {
                let (x, _) = impulse_of(self, m.impulses?)?;
                v(x >= 0.0, x)
            }
            CheckKind::NormalForce => m.forces.and_then(|f| {
                let e = f.min_normal_force_n.finalized();
                v(e.time_s.is_none() || e.value >= 0.0, e.value)
            }),
            CheckKind::Friction => m.forces.and_then(|f| {
                let mu = f.max_mu_required.finalized().value;
                v(mu <= f.mu_available, f.mu_available - mu)
            }),
            CheckKind::ActuatorForceLimit => m.forces.and_then(|f| {
                let limit = f.force_limit_n?;
                let e = f.max_actuator_force_n.finalized().value;
                v(e <= limit, limit - e)
            }),
            CheckKind::ActuatorSpeedLimit => m.forces.and_then(|f| {
                let limit = f.speed_limit_mps?;
                let e = f.max_actuator_speed_mps.finalized().value;
                v(e <= limit, limit - e)
            }),
        }
    }

    /// The full check (numbers, detail text, worst instant) from `m`; `None` when it does
    /// not apply.
    pub fn check(self, m: &Measurements<'_>) -> Option<Check> {
        let value = self.value(m)?;
        let s = m.statics.unwrap_or(&NO_STATICS);
        let phase = |mode: Mode| match mode {
            Mode::PhaseOne => "Phase I",
            Mode::PhaseTwo => "Phase II",
        };
        let loc = |w: Option<(Mode, u32, u32)>| match w {
            Some((mode, c, j)) => format!("contact {j} in {} of cycle {c}", phase(mode)),
            None => "no contact".to_string(),
        };
        let (detail, worst_time_s) = match self {
            CheckKind::Theta0Range => (
                format!(
                    "theta0 = {} deg must lie in ({}, {}] for N = {}",
                    s.theta0_deg, s.theta0_lo_deg, s.theta0_hi_deg, s.legs
                ),
                None,
            ),
            CheckKind::InitialExtension => (
                format!(
                    "r10 = {} m must be >= least protrusion {} m",
                    s.r10_m, s.min_protrusion_m
                ),
                None,
            ),
            CheckKind::CoreGroundClearance => (
                format!(
                    "lowest centre height h = {:.6} m must exceed core radius r = {} m",
                    s.transition_height_m, s.core_radius_m
                ),
                None,
            ),
            CheckKind::LegTravel => (
                format!(
                    "largest extension {:.6} m (2R sin theta0 - r) must be <= L - 2r - least protrusion = {:.6} m",
                    s.max_extension_m, s.max_protrusion_m
                ),
                None,
            ),
            CheckKind::Phase2Energy if s.simulated_apex.is_some() => {
                let a = s.simulated_apex.expect("matched");
                (
                    format!(
                        "simulated Phase II with leg mass ({} impacts): {} in cycle {} at beta = {:.4} deg, t = {:.6} s, a beta-dot^2 surplus of {:.6e} rad^2/s^2, {:.6} m/s as a speed of C before braking; must be > 0{}",
                        s.impact_model.name(),
                        if a.stalled {
                            "stalls at its apex"
                        } else {
                            "passes its least beta-dot"
                        },
                        a.cycle,
                        a.beta_deg,
                        a.time_s,
                        a.surplus_rad2ps2,
                        a.margin_mps,
                        if a.consistent {
                            ""
                        } else {
                            " and the leg plans consistent with the events (the schedule fixed point did not converge: outcome not determined)"
                        }
                    ),
                    Some(a.time_s),
                )
            }
            CheckKind::Phase2Energy => (
                format!(
                    "speed before braking {:.6} m/s must exceed {:.6} m/s for Phase II to pass its apex (Eq. 5 corrected, {} impacts)",
                    s.speed_before_braking_mps,
                    s.speed_needed_mps,
                    s.impact_model.name()
                ),
                None,
            ),
            CheckKind::FreeEndClearance => {
                let (h, t, e) = m.clearance?.free?;
                (
                    format!(
                        "lowest free leg end (end {}) is {h:.6} m above the ground at t = {t:.6} s; must be > 0",
                        e + 1
                    ),
                    Some(t),
                )
            }
            CheckKind::SwingEndClearance => {
                let (q, t, e) = m.clearance?.swing?;
                (
                    format!(
                        "the lifting or landing end {} in Phase II keeps {q:.4} of the clearance a locked leg would have at t = {t:.6} s; must be > 0",
                        e + 1
                    ),
                    Some(t),
                )
            }
            CheckKind::BrakingImpulse
            | CheckKind::BrakingImpulseFriction
            | CheckKind::TouchdownImpulse
            | CheckKind::TouchdownImpulseFriction => {
                let im = m.impulses?;
                let (_, at) = impulse_of(self, im)?;
                let mu = im.mu_available;
                let detail = match self {
                    CheckKind::BrakingImpulse => IMP::braking_normal_detail(&at),
                    CheckKind::BrakingImpulseFriction => IMP::braking_friction_detail(&at, mu),
                    CheckKind::TouchdownImpulse => IMP::touchdown_normal_detail(&at),
                    _ => IMP::touchdown_friction_detail(&at, mu),
                };
                (detail, Some(at.time_s))
            }
            CheckKind::NormalForce => {
                let f = m.forces?;
                let e = f.min_normal_force_n.finalized();
                (
                    format!(
                        "least normal force {:.6} N at {} at t = {:.6} s ({} model); must be >= 0, else the leg lifts off (Phase I) or the robot hops (Phase II)",
                        e.value,
                        loc(f.min_normal_at),
                        e.time_s.unwrap_or(0.0),
                        f.model
                    ),
                    e.time_s,
                )
            }
            CheckKind::Friction => {
                let f = m.forces?;
                let mu = f.max_mu_required.finalized();
                let extra = if f.nonpositive_normal_instants > 0 {
                    format!(
                        "; {} evaluated contact instants with normal force <= 0 are excluded (see normal_force)",
                        f.nonpositive_normal_instants
                    )
                } else {
                    String::new()
                };
                (
                    format!(
                        "largest required friction ratio {:.6} at {} at t = {:.6} s ({} model) must be <= available {}{extra}",
                        mu.value,
                        loc(f.max_mu_at),
                        mu.time_s.unwrap_or(0.0),
                        f.model,
                        f.mu_available
                    ),
                    mu.time_s,
                )
            }
            CheckKind::ActuatorForceLimit => {
                let f = m.forces?;
                let e = f.max_actuator_force_n.finalized();
                (
                    format!(
                        "largest actuator force |F_m| = {:.6} N (leg {}) at t = {:.6} s ({} model) must be <= {} N",
                        e.value,
                        e.index.unwrap_or(0),
                        e.time_s.unwrap_or(0.0),
                        f.model,
                        f.force_limit_n?
                    ),
                    e.time_s,
                )
            }
            CheckKind::ActuatorSpeedLimit => {
                let f = m.forces?;
                let e = f.max_actuator_speed_mps.finalized();
                (
                    format!(
                        "largest actuator speed |p-dot| = {:.6} m/s (leg {}) at t = {:.6} s must be <= {} m/s",
                        e.value,
                        e.index.unwrap_or(0),
                        e.time_s.unwrap_or(0.0),
                        f.speed_limit_mps?
                    ),
                    e.time_s,
                )
            }
        };
        Some(Check {
            kind: self,
            ok: value.ok,
            margin: value.margin,
            detail,
            worst_time_s,
        })
    }
}

impl fmt::Display for CheckKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for CheckKind {
    type Err = ParamError;
    /// Accepts a check's name ([`CheckKind::name`]); `-` may stand for `_`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let want = s.trim().to_ascii_lowercase().replace('-', "_");
        CheckKind::ALL
            .into_iter()
            .find(|k| k.name() == want)
            .ok_or_else(|| {
                let names: Vec<_> = CheckKind::ALL.iter().map(|k| k.name()).collect();
                ParamError::new("check", s, format!("must be one of {}", names.join(", ")))
            })
    }
}

impl Serialize for CheckKind {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl<'de> Deserialize<'de> for CheckKind {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        s.parse().map_err(serde::de::Error::custom)
    }
}

/// The numbers of one check, without its detail text: what a design evaluation needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CheckValue {
    /// Which check.
    pub kind: CheckKind,
    /// Whether it passes.
    pub ok: bool,
    /// Signed margin in the check's unit: >= 0 passes (> 0 where the boundary itself
    /// fails).
    pub margin: f64,
}

/// The verdict of one check, with its detail (serialised as `name`, `ok`, `margin`, `unit`,
/// `detail`, `worst_time_s`).
#[derive(Debug, Clone, PartialEq)]
pub struct Check {
    /// Which check.
    pub kind: CheckKind,
    /// Whether it passes.
    pub ok: bool,
    /// Signed margin in `kind.unit()`: >= 0 passes (> 0 where the boundary itself fails).
    pub margin: f64,
    /// One line: what was required and what the design has.
    pub detail: String,
    /// Time of the worst instant [s], for checks that vary in time.
    pub worst_time_s: Option<f64>,
}

impl Check {
    /// Stable snake-case name.
    pub fn name(&self) -> &'static str {
        self.kind.name()
    }

    /// Unit of the margin.
    pub fn unit(&self) -> &'static str {
        self.kind.unit()
    }
}

#[derive(Serialize, Deserialize)]
struct CheckRecord {
    name: CheckKind,
    ok: bool,
    margin: f64,
    unit: String,
    detail: String,
    worst_time_s: Option<f64>,
}

impl Serialize for Check {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        CheckRecord {
            name: self.kind,
            ok: self.ok,
            margin: self.margin,
            unit: self.unit().to_string(),
            detail: self.detail.clone(),
            worst_time_s: self.worst_time_s,
        }
        .serialize(s)
    }
}

impl<'de> Deserialize<'de> for Check {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let r = CheckRecord::deserialize(d)?;
        Ok(Check {
            kind: r.name,
            ok: r.ok,
            margin: r.margin,
            detail: r.detail,
            worst_time_s: r.worst_time_s,
        })
    }
}

/// What the static checks read: the design's numbers (no motion).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StaticMeasure {
    /// Number of legs N.
    pub legs: u32,
    /// theta0 and its allowed interval (lo, hi] [deg].
    pub theta0_deg: f64,
    /// Lower end of the theta0 interval [deg].
    pub theta0_lo_deg: f64,
    /// Upper end of the theta0 interval [deg].
    pub theta0_hi_deg: f64,
    /// r_{1,0} [m].
    pub r10_m: f64,
    /// Least protrusion [m].
    pub min_protrusion_m: f64,
    /// Lowest centre height h [m].
    pub transition_height_m: f64,
    /// Core radius r [m].
    pub core_radius_m: f64,
    /// Largest extension 2R sin theta0 - r [m].
    pub max_extension_m: f64,
    /// Most a leg end can protrude, L - 2r - least protrusion [m].
    pub max_protrusion_m: f64,
    /// Speed of C just before braking [m/s].
    pub speed_before_braking_mps: f64,
    /// Least speed before braking that carries Phase II over its apex [m/s].
    pub speed_needed_mps: f64,
    /// The impact model (named in the energy check's detail).
    pub impact_model: ImpactModel,
    /// With leg mass, once the motion is solved: the Phase II energy margin from the
    /// simulated Phase II, which the `phase2_energy` check then reads instead of Eq. (5)
    /// (see [`crate::analysis::apex`]).
    pub simulated_apex: Option<crate::analysis::apex::SimulatedApex>,
}

/// Stands for absent static numbers (never read: the static checks are then skipped).
const NO_STATICS: StaticMeasure = StaticMeasure {
    legs: 0,
    theta0_deg: 0.0,
    theta0_lo_deg: 0.0,
    theta0_hi_deg: 0.0,
    r10_m: 0.0,
    min_protrusion_m: 0.0,
    transition_height_m: 0.0,
    core_radius_m: 0.0,
    max_extension_m: 0.0,
    max_protrusion_m: 0.0,
    speed_before_braking_mps: 0.0,
    speed_needed_mps: 0.0,
    impact_model: ImpactModel::Paper,
    simulated_apex: None,
};

impl StaticMeasure {
    fn r10_margin_m(&self) -> f64 {
        self.r10_m - self.min_protrusion_m
    }
}

/// What the clearance checks read: `(value, time [s], end index from 0)` of the lowest free
/// end (height [m]) and of the least swing-end ratio over the check instants; `None` when
/// the run has no such end (or did not start).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DynamicExtrema {
    /// Lowest free leg end: height above the ground [m], time, end.
    pub free: Option<(f64, f64, usize)>,
    /// Least ratio of a lifting or landing end's clearance to a locked leg's, time, end.
    pub swing: Option<(f64, f64, usize)>,
}

/// What the force checks read: the deciding model's extremes over the check instants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ForceMeasure {
    /// The deciding force model.
    pub model: ForceModel,
    /// Least normal force [N] (index: contact).
    pub min_normal_force_n: Extreme,
    /// Where it is: mode, cycle and contact (1 rear, 2 front / pivot).
    pub min_normal_at: Option<(Mode, u32, u32)>,
    /// Largest required friction ratio over instants with n > 0 (index: contact).
    pub max_mu_required: Extreme,
    /// Where it is.
    pub max_mu_at: Option<(Mode, u32, u32)>,
    /// Evaluated contact instants with n <= 0.
    pub nonpositive_normal_instants: u32,
    /// Available friction coefficient.
    pub mu_available: f64,
    /// Largest |F_m| [N] (index: leg).
    pub max_actuator_force_n: Extreme,
    /// Largest |p-dot| [m/s] (index: leg).
    pub max_actuator_speed_mps: Extreme,
    /// `forces.max_actuator_force_n`.
    pub force_limit_n: Option<f64>,
    /// `forces.max_actuator_speed_mps`.
    pub speed_limit_mps: Option<f64>,
}

/// Everything the checks read; the stages not measured are `None`.
#[derive(Debug, Clone, Copy)]
pub struct Measurements<'a> {
    /// The static numbers (always there in a verdict).
    pub statics: Option<&'a StaticMeasure>,
    /// The clearance extremes (when the motion was solved).
    pub clearance: Option<&'a DynamicExtrema>,
    /// The force extremes (when the forces were analysed).
    pub forces: Option<&'a ForceMeasure>,
    /// The transitions' contact impulses (when the motion was solved).
    pub impulses: Option<&'a IMP::ImpulseMeasure>,
}

/// The worst value and transition of an impulse check.
fn impulse_of(kind: CheckKind, m: &IMP::ImpulseMeasure) -> Option<(f64, IMP::TransitionImpulses)> {
    match kind {
        CheckKind::BrakingImpulse => m.braking_normal,
        CheckKind::BrakingImpulseFriction => m.braking_friction,
        CheckKind::TouchdownImpulse => m.touchdown_normal,
        CheckKind::TouchdownImpulseFriction => m.touchdown_friction,
        _ => None,
    }
}

impl Measurements<'_> {
    /// The numbers of every applicable check, in output order.
    pub fn values(&self) -> impl Iterator<Item = CheckValue> + '_ {
        CheckKind::ALL.into_iter().filter_map(|k| k.value(self))
    }

    /// Every applicable check with its detail, in output order.
    pub fn checks(&self) -> Vec<Check> {
        CheckKind::ALL
            .into_iter()
            .filter_map(|k| k.check(self))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_are_unique() {
        let mut names: Vec<_> = CheckKind::ALL.iter().map(|k| k.name()).collect();
        for k in CheckKind::ALL {
            assert_eq!(k.name().parse::<CheckKind>().unwrap(), k);
            let json = serde_json::to_string(&k).unwrap();
            assert_eq!(serde_json::from_str::<CheckKind>(&json).unwrap(), k);
        }
        names.sort();
        names.dedup();
        assert_eq!(names.len(), CheckKind::ALL.len());
        assert!("no_such_check".parse::<CheckKind>().is_err());
    }
}
