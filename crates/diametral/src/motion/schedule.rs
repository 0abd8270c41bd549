//! The actuator schedule: the protrusion of every leg at every instant.
//!
//! Leg l (0-based) carries ends l and l+N. Counting ends without wrapping, end E is the
//! front contact of cycle E-1 and the rear contact of cycle E, so leg l is in contact
//! through ends E = l, l+N, l+2N, ... Between the lift-off of end E (braking of cycle E)
//! and the touchdown of end E+N (end of cycle E+N-2) the leg is free and moves by a
//! rest-to-rest quintic, p0 + (p1 - p0)(10 s^3 - 15 s^4 + 6 s^5), from its lift-off
//! protrusion to the one its next touchdown needs. Before its first contact a leg holds its
//! first touchdown protrusion. With massless legs a next touchdown after the run's end is
//! the one the later cycles give (each the same motion), so the run is the prefix of a
//! longer one; with leg mass, or after a stall, a leg aimed at a touchdown after the run
//! holds after its lift-off.

use serde::{Deserialize, Serialize};

/// Which contact role an end plays in one segment.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ContactRole {
    /// Front contact Q of Phase I of `cycle`, then pivot of its Phase II.
    Front,
    /// Rear contact P of Phase I of `cycle`.
    Rear,
}

/// One piece of a leg's timeline.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Segment {
    /// The leg's end `end` (unwrapped index) is on the ground.
    Contact {
        /// Start time [s].
        t0: f64,
        /// End time [s].
        t1: f64,
        /// Unwrapped end index E.
        end: u32,
        /// Whether the leg's reference end (its lower-numbered one) is the contact end.
        reference_end: bool,
    },
    /// Free: rest-to-rest quintic from `p0` to `p1` (protrusion of the reference end).
    Move {
        /// Start time [s].
        t0: f64,
        /// End time [s].
        t1: f64,
        /// Protrusion at `t0` [m].
        p0: f64,
        /// Protrusion at `t1` [m].
        p1: f64,
    },
    /// Free and still at protrusion `p` [m].
    Hold {
        /// Start time [s].
        t0: f64,
        /// End time [s].
        t1: f64,
        /// Protrusion [m].
        p: f64,
    },
}

impl Segment {
    /// Time span [s].
    pub fn span(&self) -> (f64, f64) {
        match *self {
            Segment::Contact { t0, t1, .. }
            | Segment::Move { t0, t1, .. }
            | Segment::Hold { t0, t1, .. } => (t0, t1),
        }
    }
}

/// The cycle at whose end leg `leg` (0-based) first touches down, if it does: end `leg` is
/// the front contact of cycle `leg - 1`, so it lands at the end of cycle `leg - 2`; legs 0
/// and 1 start in contact (`None`). Until then the leg holds its first touchdown
/// protrusion; after it, the leg follows the periodic schedule.
pub fn first_touchdown_cycle(leg: usize) -> Option<usize> {
    leg.checked_sub(2)
}

/// Whether the end at offset `j` from the rear end of solved cycle `c` moves, relative to its
/// cycle, as the end at offset `j` of an earlier solved cycle of a run of massless legs
/// with `n` legs whose every solved cycle completed ([`crate::Motion::ends_repeat`]). The
/// core's motion is the same in every cycle; the end's leg follows the periodic schedule once
/// it is past its first touchdown (leg l >= 2 holds its first touchdown protrusion through
/// cycle l - 2, then lands; legs 0 and 1 start in contact), and every such leg's contact and
/// free motions are the same relative to the cycle with the roles rotated (docs/model.md,
/// "Which cycles are distinct"). So both ends are past their legs' first touchdowns: the
/// same height at every instant of the mode, its exact ends included.
pub(crate) fn repeats_an_earlier_cycle(n: usize, c: usize, j: usize) -> bool {
    let periodic_in =
        |c: usize| first_touchdown_cycle(((c + j) % (2 * n)) % n).is_none_or(|t| t < c);
    periodic_in(c) && (0..c).any(periodic_in)
}

/// Rest-to-rest quintic blend: value, first and second derivative of s -> 10s^3-15s^4+6s^5.
pub fn quintic_blend(s: f64) -> (f64, f64, f64) {
    let s2 = s * s;
    (
        s2 * s * (10.0 - 15.0 * s + 6.0 * s2),
        30.0 * s2 * (1.0 - 2.0 * s + s2),
        60.0 * s * (1.0 - 3.0 * s + 2.0 * s2),
    )
}

/// The timeline of every leg.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct LegSchedule {
    /// `legs[l]` lists leg l's segments in time order, covering [0, end of run] (a move
    /// aimed at a touchdown after the run ends after it).
    pub legs: Vec<Vec<Segment>>,
}

impl LegSchedule {
    /// The segment of leg `leg` active at time `t` (the later one at a shared boundary).
    pub fn segment(&self, leg: usize, t: f64) -> &Segment {
        let segs = &self.legs[leg];
        let i = segs.partition_point(|s| s.span().0 <= t);
        &segs[i.saturating_sub(1)]
    }

    /// The segment of leg `leg` active just before `t` (the earlier one at a shared
    /// boundary): what an instant that ends a mode sees.
    pub fn segment_before(&self, leg: usize, t: f64) -> &Segment {
        let segs = &self.legs[leg];
        let i = segs.partition_point(|s| s.span().0 < t);
        &segs[i.saturating_sub(1)]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Gait, Model, Profile, Robot, SimulationParams};

    /// The rule against the schedule the run builds: a leg with a first touchdown holds
    /// from the start until exactly the end of that cycle, then has its contact; legs 0 and
    /// 1 start with a contact.
    #[test]
    fn first_touchdown_cycle_is_the_schedule_s() {
        for legs in 2u32..=9 {
            let (lo, hi) = crate::theta0_range_deg(legs);
            let robot = Robot {
                legs,
                leg_length_m: 1.5,
                ..Robot::default()
            };
            let gait = Gait {
                theta0_deg: 0.5 * (lo + hi),
                profile: Profile::ConstantRate { rate_mps: 1.0 },
                ..Gait::default()
            };
            let model = Model::new(&robot, &gait).unwrap();
            let params = SimulationParams {
                cycles: legs + 1,
                sample_rate_hz: 0.0,
                ..SimulationParams::default()
            };
            let sim = crate::motion::run::solve(&model, &params);
            assert_eq!(sim.spans.len(), legs as usize + 1, "N {legs} completes");
            for (leg, segs) in sim.schedule.legs.iter().enumerate() {
                match first_touchdown_cycle(leg) {
                    None => assert!(
                        matches!(segs[0], Segment::Contact { .. }),
                        "N {legs} leg {leg}: {:?}",
                        segs[0]
                    ),
                    Some(c) => {
                        let Segment::Hold { t0, t1, .. } = segs[0] else {
                            panic!("N {legs} leg {leg}: {:?}", segs[0]);
                        };
                        assert_eq!(t0, 0.0);
                        assert_eq!(t1, sim.spans[c].t2e, "N {legs} leg {leg}");
                        assert!(matches!(segs[1], Segment::Contact { .. }));
                    }
                }
            }
        }
    }
}
