//! The hybrid run with leg mass: every cycle's braking, Phase II and touchdown solved with
//! the whole robot (core and legs), on the library's leg schedule.
//!
//! Phase I is prescribed (the profile drives the rear leg, the geometry the front one), so
//! every Phase I is the same motion; it is the free legs' plans that make cycles differ.
//! A free leg moves by its rest-to-rest quintic from its lift-off (a braking) to its next
//! touchdown (the end of a later Phase II), so the plan that drives a Phase II depends on
//! when that and later Phase IIs end, which with leg mass depends on the plans. The run is
//! therefore solved as a fixed point: the Phase II durations T2(c) of all cycles are
//! iterated (Gauss-Seidel sweeps, first guess the massless closed form), each sweep
//! rebuilding the schedule from the current durations before solving each cycle, until no
//! duration changes by more than [`FIXED_POINT_TOL_S`]. The converged run is consistent:
//! its schedule is exactly the one [`crate::motion::run::build_schedule`] builds from its own
//! events, and every cycle was integrated with it (tested). Cycles differ: the first (legs
//! that have not yet touched down hold), the last ones (legs whose next touchdown is outside
//! the run hold) and, by a decaying amount, their neighbours; each is solved.
//!
//! A stall ends the run; the legs aimed at touchdowns that do not happen hold from their
//! lift-off (the library's schedule). When that makes the outcome flip (the Phase II
//! stalls with the legs moving toward its touchdown and completes with them holding), no
//! plan is consistent; the iteration stops at [`MAX_SWEEPS`], the run is reported stalled
//! and `consistent` is false.

use crate::model::Model;
use crate::motion::body::{Kinematics, fill_phase_one_with};
use crate::motion::impact_legs::{
    LegImpact, braking_with_legs, kinetic_inner, phase_one_unit, touchdown_with_legs,
};
use crate::motion::phase_two::PhaseTwoEnd;
use crate::motion::phase_two_legs::{LegPhaseTwo, LegPhaseTwoSetup};
use crate::motion::run::{
    CycleRecord, CycleSpan, Motion, Outcome, SimulationParams, Status, build_schedule, solve,
};
use crate::motion::schedule::LegSchedule;

/// The fixed point is reached when no Phase II duration changes by more than this [s].
pub const FIXED_POINT_TOL_S: f64 = 1e-11;
/// Most Gauss-Seidel sweeps over the cycles.
pub const MAX_SWEEPS: usize = 60;

/// One cycle solved with leg mass.
#[derive(Debug, Clone)]
pub struct LegCycle {
    /// The braking impact.
    pub braking: LegImpact,
    /// Phase II.
    pub phase_two: LegPhaseTwo,
    /// The touchdown impact (`None` after a stall).
    pub touchdown: Option<LegImpact>,
}

/// A run with leg mass: the motion (timing, records, schedule) and each cycle's solution.
#[derive(Debug, Clone)]
pub struct LegRun {
    /// The run. Its spans' closed-form `phase_two` is the massless Eq. (19) from the same
    /// post-braking rate (kept for reference); the motion is `cycles[c].phase_two`.
    pub motion: Motion,
    /// One entry per started cycle.
    pub cycles: Vec<LegCycle>,
    /// Gauss-Seidel sweeps used.
    pub sweeps: usize,
    /// Largest change of a Phase II duration in the last sweep [s].
    pub fixed_point_change_s: f64,
    /// Whether the schedule the cycles were integrated with is the one their events give.
    pub consistent: bool,
}

/// One cycle of the run from the durations of the Phase IIs.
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
    let p1 = &model.phase_one;
    let t1 = p1.duration_s();
    let n = model.robot.legs as usize;
    let im = model.gait.impact_model;
    let mut before = Kinematics::new(n);
    fill_phase_one_with(model, schedule, c, t1s, t1, &p1.state(t1), &mut before);
    // At the braking instant the lifted leg's plan starts; the other free legs are mid-move.
    let braking = braking_with_legs(model, im, &before);
    let setup = LegPhaseTwoSetup::for_cycle(model, schedule, c, t1s + t1, braking.rate_after);
    let phase_two = LegPhaseTwo::solve(setup);
    let touchdown = phase_two.completes().then(|| {
        let mut at = Kinematics::new(n);
        phase_two
            .system()
            .fill_kinematics(phase_two.duration_s, &phase_two.end_state, &mut at);
        let unit = phase_one_unit(model, &at, c);
        touchdown_with_legs(model, im, &at, &unit)
    });
    LegCycle {
        braking,
        phase_two,
        touchdown,
    }
}

/// One Gauss-Seidel sweep from durations `t2` (updated in place; truncated at a stall).
fn sweep(motion: &mut Motion, t2: &mut Vec<f64>, stalled: bool, k: usize) -> Pass {
    let model = motion.model.clone();
    let t1 = model.phase_one.duration_s();
    let mut cycles = Vec::with_capacity(k);
    let mut was_stalled = stalled;
    let mut c = 0;
    let mut t = 0.0;
    while c < k {
        if c >= t2.len() {
            // The run now reaches a cycle it did not before: guess its duration.
            let guess = *t2.last().unwrap_or(&0.5);
            t2.push(guess);
            was_stalled = false;
        }
        let spans = spans_of(motion, t2, was_stalled && t2.len() == c + 1);
        let schedule = schedule_of(motion, spans);
        let cyc = solve_cycle(&model, &schedule, c as u32, t);
        t2[c] = cyc.phase_two.duration_s;
        t += t1 + t2[c];
        let done = !cyc.phase_two.completes();
        cycles.push(cyc);
        c += 1;
        if done {
            t2.truncate(c);
            let spans = spans_of(motion, t2, true);
            return Pass {
                spans,
                cycles,
                stalled: true,
            };
        }
        was_stalled = false;
    }
    t2.truncate(k);
    Pass {
        spans: spans_of(motion, t2, false),
        cycles,
        stalled: false,
    }
}

/// Solves the run of `model` with leg mass for `params.cycles` cycles (no samples). The
/// caller has checked that the robot can start.
pub fn solve_with_legs(model: &Model, params: &SimulationParams) -> LegRun {
    // First guess: the massless motion's timing.
    let mut motion = solve(model, params);
    let k = params.cycles as usize;
    let mut t2: Vec<f64> = motion.spans.iter().map(|s| s.t2e - s.t1e).collect();
    let mut stalled = motion.outcome.status == Status::Stalled;
    let mut sweeps = 0;
    let mut change: f64;
    let mut pass;
    let mut flips = 0;
    // Anderson acceleration (depth 1) of the sweep map while the outcome is stable.
    let mut prev: Option<(Vec<f64>, Vec<f64>)> = None;
    loop {
        let x = t2.clone();
        let old_stalled = stalled;
        pass = sweep(&mut motion, &mut t2, stalled, k);
        sweeps += 1;
        stalled = pass.stalled;
        let same = t2.len() == x.len() && stalled == old_stalled;
        change = if same {
            t2.iter()
                .zip(&x)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max)
        } else {
            flips += 1;
            f64::INFINITY
        };
        if change <= FIXED_POINT_TOL_S || sweeps >= MAX_SWEEPS || flips > 8 {
            break;
        }
        let fx = t2.clone();
        let r: Vec<f64> = fx.iter().zip(&x).map(|(f, x)| f - x).collect();
        if same {
            if let Some((f_old, r_old)) = prev.as_ref().filter(|(f, _)| f.len() == fx.len()) {
                let dr: Vec<f64> = r.iter().zip(r_old).map(|(a, b)| a - b).collect();
                let den: f64 = dr.iter().map(|d| d * d).sum();
                if den > 0.0 {
                    let gamma = r.iter().zip(&dr).map(|(a, d)| a * d).sum::<f64>() / den;
                    for ((t, f), fo) in t2.iter_mut().zip(&fx).zip(f_old) {
                        *t = f - gamma * (f - fo);
                    }
                }
            }
            prev = Some((fx, r));
        } else {
            prev = None;
        }
    }
    let consistent = change <= FIXED_POINT_TOL_S;
    let cycles = finish(model, &mut motion, pass, consistent);
    LegRun {
        motion,
        cycles,
        sweeps,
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
