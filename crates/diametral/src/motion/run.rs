//! The hybrid simulation: Phase I and Phase II modes, braking and touchdown reset maps, over
//! K cycles, with samples at a fixed rate plus every event at its exact time.
//!
//! After each touchdown the roles rotate: the pivot becomes the rear contact and the end
//! that landed becomes the front contact, so cycle c has rear end c and front end c + 1
//! (0-based, modulo 2N). The prescribed profile drives every Phase I from the same start
//! rate, so the speed the touchdown impact leaves and the speed the profile starts with
//! generally differ: that jump, and the impulse it takes, is reported for every cycle.

use serde::{Deserialize, Serialize};

use crate::error::{ParamError, non_negative};
use crate::math::vec2::Vec2;
use crate::model::Model;
pub use crate::motion::body::Mode;
use crate::motion::phase_two::{PhaseTwo, PhaseTwoEnd, PhaseTwoState};
use crate::motion::phase_two_legs::LegCycle;
use crate::motion::schedule::{LegSchedule, Segment, quintic_blend};
use crate::motion::transition::{Impact, braking, touchdown};

/// Run parameters.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulationParams {
    /// Number of gait cycles K (Phase I + Phase II each), 1..=10000. Default 3.
    pub cycles: u32,
    /// Output sample rate [Hz]; 0 gives only the event instants. Default 1000.
    pub sample_rate_hz: f64,
    /// Interior points per mode at which the clearance checks are evaluated (independent of
    /// the output rate), 8..=100000. Default 64.
    pub check_points_per_mode: u32,
}

impl Default for SimulationParams {
    fn default() -> Self {
        Self {
            cycles: 3,
            sample_rate_hz: 1000.0,
            check_points_per_mode: 64,
        }
    }
}

impl SimulationParams {
    /// Validates the fields.
    pub fn validate(&self) -> Result<(), ParamError> {
        if !(1..=10_000).contains(&self.cycles) {
            return Err(ParamError::new(
                "simulation.cycles",
                self.cycles,
                "must be in 1..=10000",
            ));
        }
        non_negative("simulation.sample_rate_hz", self.sample_rate_hz)?;
        if self.sample_rate_hz > 1.0e6 {
            return Err(ParamError::new(
                "simulation.sample_rate_hz",
                self.sample_rate_hz,
                "must be <= 1e6",
            ));
        }
        if !(8..=100_000).contains(&self.check_points_per_mode) {
            return Err(ParamError::new(
                "simulation.check_points_per_mode",
                self.check_points_per_mode,
                "must be in 8..=100000",
            ));
        }
        Ok(())
    }
}

/// How the run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// Every requested cycle completed.
    Completed,
    /// A Phase II stalled before touchdown and the robot fell back.
    Stalled,
    /// A static check failed: the robot cannot take the start pose or perform Phase I.
    NotStarted,
}

impl Status {
    /// Snake-case name, as serialised (`completed`, `stalled`, `not_started`).
    pub fn name(self) -> &'static str {
        match self {
            Status::Completed => "completed",
            Status::Stalled => "stalled",
            Status::NotStarted => "not_started",
        }
    }
}

/// Outcome of a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// Completed, stalled or not started.
    pub status: Status,
    /// One line saying why.
    pub reason: String,
    /// Cycles that reached their touchdown.
    pub cycles_completed: u32,
}

/// An event of the hybrid run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EventKind {
    /// Start of the run.
    Start,
    /// Phase I to Phase II.
    Braking,
    /// Phase II to Phase I.
    Touchdown,
    /// beta-dot reached zero before touchdown.
    StallApex,
    /// The stalled robot fell back onto its rear end (beta = theta0); the run ends.
    FallBack,
    /// End of the last requested cycle.
    End,
}

impl EventKind {
    /// Snake-case name.
    pub fn name(self) -> &'static str {
        match self {
            EventKind::Start => "start",
            EventKind::Braking => "braking",
            EventKind::Touchdown => "touchdown",
            EventKind::StallApex => "stall_apex",
            EventKind::FallBack => "fall_back",
            EventKind::End => "end",
        }
    }
}

/// Per-cycle record (the `cycles` array of `summary.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CycleRecord {
    /// Cycle index, from 0.
    pub index: u32,
    /// Rear contact end (1-based) of this cycle's Phase I.
    pub rear_end: u32,
    /// Front contact end (1-based), the Phase II pivot.
    pub front_end: u32,
    /// Start of Phase I [s].
    pub phase1_start_s: f64,
    /// End of Phase I, the braking instant [s].
    pub phase1_end_s: f64,
    /// Speed of C just before braking, v_C1- [m/s].
    pub speed_before_braking_mps: f64,
    /// Speed of C just after braking, v_C1+ [m/s].
    pub speed_after_braking_mps: f64,
    /// Kinetic energy lost at braking [J].
    pub braking_loss_j: f64,
    /// Touchdown time [s], `None` if Phase II stalled.
    pub phase2_end_s: Option<f64>,
    /// Highest beta reached in Phase II [deg]: 90 when it passes over the top.
    pub phase2_apex_deg: f64,
    /// Time of that apex [s] (the stall time when stalled).
    pub phase2_apex_s: Option<f64>,
    /// Speed of C just before touchdown, v_C2- [m/s].
    pub speed_before_touchdown_mps: Option<f64>,
    /// Speed of C the touchdown impact leaves, v_C2+ [m/s].
    pub speed_after_touchdown_mps: Option<f64>,
    /// Kinetic energy lost at touchdown [J].
    pub touchdown_loss_j: Option<f64>,
    /// Speed of C the next Phase I profile starts with [m/s].
    pub profile_start_speed_mps: Option<f64>,
    /// Profile start speed minus impact-left speed [m/s] (positive: the actuators must
    /// speed the robot up instantly).
    pub touchdown_speed_jump_mps: Option<f64>,
    /// Magnitude of the linear impulse on the core that jump needs, M_d |dv_C| [N s].
    pub speed_jump_impulse_ns: Option<f64>,
    /// Angular impulse on the core it needs, I_c |d omega| [N m s].
    pub speed_jump_angular_impulse_nms: Option<f64>,
    /// Kinetic energy the jump adds (negative: removes) [J].
    pub speed_jump_energy_j: Option<f64>,
    /// Forward position of C at the start of the cycle [m].
    pub start_z_m: f64,
    /// Forward position of C at touchdown [m].
    pub end_z_m: Option<f64>,
}

/// Full kinematic state of the core at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// Time [s].
    pub t_s: f64,
    /// Phase 1 or 2.
    pub mode: Mode,
    /// Cycle index.
    pub cycle: u32,
    /// The event at this instant, if any.
    pub event: Option<EventKind>,
    /// Centre C (z forward, y height) [m].
    pub center: Vec2,
    /// Velocity of C [m/s].
    pub velocity: Vec2,
    /// Acceleration of C [m/s^2].
    pub acceleration: Vec2,
    /// Direction of end 1 from C, counter-clockwise from +z, unwrapped [rad].
    pub core_angle_rad: f64,
    /// Core spin, counter-clockwise positive [rad/s].
    pub core_spin: f64,
    /// Angle of the rear leg with the ground [rad] (in Phase II: 180 - phi - beta).
    pub theta: f64,
    /// theta-dot [rad/s].
    pub theta_rate: f64,
    /// Angle of the front leg (the pivot in Phase II) with the ground [rad].
    pub beta: f64,
    /// beta-dot [rad/s].
    pub beta_rate: f64,
    /// Rear contact protrusion r1 [m] (Phase II: the lifted rear end's schedule).
    pub r1: f64,
    /// Front contact protrusion r2 [m] (Phase II: the pivot, r_{1,0}).
    pub r2: f64,
    /// Kinetic energy of the core [J].
    pub kinetic_j: f64,
    /// Potential energy M_d g y_C [J].
    pub potential_j: f64,
}

/// Timing and solution of one cycle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CycleSpan {
    /// Start of Phase I [s].
    pub t1s: f64,
    /// Braking [s].
    pub t1e: f64,
    /// End of Phase II (touchdown, or fall back after a stall) [s].
    pub t2e: f64,
    /// Whether the touchdown happened.
    pub completed: bool,
    /// The Phase II solution.
    pub phase_two: PhaseTwo,
}

/// The solved hybrid run of a model (no checks): its cycles, their timing and solution, the
/// leg schedule and, when asked for, the output samples.
#[derive(Debug, Clone)]
pub struct Motion {
    /// The model it ran.
    pub model: Model,
    /// Run parameters.
    pub params: SimulationParams,
    /// How it ended.
    pub outcome: Outcome,
    /// One record per started cycle.
    pub cycles: Vec<CycleRecord>,
    /// Timing of every started cycle.
    pub spans: Vec<CycleSpan>,
    /// Trajectory samples, in time order; an event instant appears twice (end of the old
    /// mode, start of the new).
    pub samples: Vec<Sample>,
    /// The actuator schedule.
    pub schedule: LegSchedule,
    /// Protrusion of the reference end of each leg at each sample, `samples.len() * N`
    /// values, row-major [m].
    pub leg_protrusion_m: Vec<f64>,
    /// Rate of the same [m/s].
    pub leg_rate_mps: Vec<f64>,
    /// End of the run [s].
    pub end_time_s: f64,
    /// How the solved cycles stand for the run's cycles.
    pub repetition: Repetition,
    /// With leg mass (`robot.leg_mass_kg > 0`, solved by
    /// [`crate::motion::run_legs::solve_with_legs`]): every started cycle's braking, Phase II
    /// and touchdown with the whole robot, which is then the run's motion (the spans'
    /// closed-form `phase_two` is kept for reference only). Empty for massless legs.
    pub legs: Vec<LegCycle>,
    /// With leg mass: whether the leg plans the cycles were integrated with are the ones
    /// their own events give (the fixed point converged; see
    /// [`crate::motion::run_legs`]). Always true for massless legs.
    pub legs_consistent: bool,
}

/// How the solved cycles of a [`Motion`] stand for the `cycles` cycles of the run (see
/// docs/model.md, "Which cycles are distinct").
///
/// With massless legs every Phase I starts from the same prescribed state, so the core's
/// motion relative to its contacts is the same in every cycle, with the roles of the ends
/// rotated by one per cycle. What differs between cycles is only the leg schedule at the
/// start of the run: before its first touchdown a leg holds still (cycles 0..N-3). A free
/// leg whose next touchdown lies after the run moves toward it as in a longer run (the run
/// is the prefix of the gait going on), so every cycle from N-2 on is the steady one, and a
/// run of K > N-1 cycles is represented by its first `solved` = max(N-1, 1): each stands
/// for itself, the last (the steady one) also for every left-out cycle, one period
/// `period_s` after the other. `solved == cycles` when nothing is left out.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Repetition {
    /// K: cycles of the run.
    pub cycles: u32,
    /// Cycles solved.
    pub solved: u32,
    /// Cycle period [s] (0 when nothing is left out).
    pub period_s: f64,
}

impl Repetition {
    /// Nothing left out: every cycle of the run is solved.
    pub fn all(cycles: u32) -> Self {
        Self {
            cycles,
            solved: cycles,
            period_s: 0.0,
        }
    }

    /// How many cycles of the run each solved cycle stands for: 1, and for the steady one
    /// (the last solved) also every left-out cycle.
    pub fn multiplicity(&self, c: u32) -> u32 {
        if self.solved < self.cycles && c + 1 == self.solved {
            1 + self.cycles - self.solved
        } else {
            1
        }
    }
}

impl Motion {
    /// A run of `model` that has not started: no cycles or samples yet (status `NotStarted`,
    /// empty reason).
    pub fn empty(model: &Model, params: &SimulationParams) -> Self {
        Self {
            model: model.clone(),
            params: params.clone(),
            outcome: Outcome {
                status: Status::NotStarted,
                reason: String::new(),
                cycles_completed: 0,
            },
            cycles: Vec::with_capacity(params.cycles as usize),
            spans: Vec::with_capacity(params.cycles as usize),
            samples: Vec::new(),
            schedule: LegSchedule::default(),
            leg_protrusion_m: Vec::new(),
            leg_rate_mps: Vec::new(),
            end_time_s: 0.0,
            repetition: Repetition::all(params.cycles),
            legs: Vec::new(),
            legs_consistent: true,
        }
    }

    /// Whether the ends of later solved cycles repeat earlier ones'
    /// ([`crate::motion::schedule::repeats_an_earlier_cycle`]): massless legs and every
    /// solved cycle completed.
    pub(crate) fn ends_repeat(&self) -> bool {
        self.model.robot.leg_mass_kg == 0.0 && self.spans.iter().all(|s| s.completed)
    }

    /// Cycle `c`'s solution with leg mass, if the run was solved with it.
    pub fn leg_cycle(&self, c: u32) -> Option<&LegCycle> {
        self.legs.get(c as usize)
    }

    /// The Phase II state of cycle `c` at local time `tau`: the motion with leg mass when
    /// the run has it, else the closed form (Eq. 19).
    pub fn phase_two_state(&self, c: u32, tau: f64) -> PhaseTwoState {
        match self.leg_cycle(c) {
            Some(lc) => lc.phase_two.state(tau),
            None => self.spans[c as usize].phase_two.state(tau),
        }
    }

    /// How cycle `c`'s Phase II ends (with leg mass when the run has it).
    pub fn phase_two_end(&self, c: u32) -> PhaseTwoEnd {
        match self.leg_cycle(c) {
            Some(lc) => lc.phase_two.end,
            None => self.spans[c as usize].phase_two.end,
        }
    }

    /// Protrusions of all legs at sample `i` [m].
    pub fn legs_at(&self, i: usize) -> &[f64] {
        let n = self.model.robot.legs as usize;
        &self.leg_protrusion_m[i * n..(i + 1) * n]
    }
}

/// Solves the motion of `model` for `params.cycles` cycles (no samples): the cycles, their
/// outcome and the leg schedule. The caller has checked that the robot can start.
pub fn solve(model: &Model, params: &SimulationParams) -> Motion {
    let mut m = Motion::empty(model, params);
    run_cycles(&mut m);
    m.schedule = build_schedule(&m);
    m
}

/// [`solve`] with the output samples (at `params.sample_rate_hz` and every event).
pub fn solve_with_samples(model: &Model, params: &SimulationParams) -> Motion {
    let mut m = solve(model, params);
    fill_samples(&mut m);
    m
}

/// Solves only the distinct cycles of the run (see [`Repetition`]): the first max(N-1, 1)
/// of a completed run of more cycles, which stand for all K. The verdict of a run is
/// evaluated on this motion, so its cost does not grow with K.
pub fn solve_distinct(model: &Model, params: &SimulationParams) -> Motion {
    let solved = model.robot.legs.saturating_sub(1).max(1);
    if params.cycles <= solved {
        return solve(model, params);
    }
    let short = SimulationParams {
        cycles: solved,
        ..params.clone()
    };
    let mut m = solve(model, &short);
    if m.outcome.status != Status::Completed {
        // Every cycle is the same motion: a stall happens in the first, in any run.
        m.params = params.clone();
        m.repetition = Repetition::all(params.cycles);
        return m;
    }
    let span = m.spans[0];
    m.params = params.clone();
    m.repetition = Repetition {
        cycles: params.cycles,
        solved,
        period_s: span.t2e - span.t1s,
    };
    m.outcome.cycles_completed = params.cycles;
    m.outcome.reason = format!("all {} cycles completed", params.cycles);
    m
}

/// Runs the cycles of `sim` (its model and params set): fills `spans`, `cycles`, `outcome`
/// and `end_time_s`.
pub fn run_cycles(sim: &mut Motion) {
    let model = &sim.model;
    let p1 = &model.phase_one;
    let g = &model.geometry;
    let n_ends = model.robot.ends() as u32;
    let t_phase1 = p1.duration_s();
    let start = p1.state(0.0);
    let end1 = p1.state(t_phase1);
    let mut t = 0.0;
    let mut completed = 0;
    // Every Phase I starts from the same prescribed state, so every braking, Phase II and
    // touchdown is the same: solved once.
    let brake = braking(model.gait.impact_model, p1, &end1, model.mass);
    let p2 = model.phase_two(brake.rate_after);
    let td_of = |beta_rate| touchdown(model.gait.impact_model, p1, beta_rate, model.mass);
    let td_same = match p2.end {
        PhaseTwoEnd::Touchdown { beta_rate, .. } => Some(td_of(beta_rate)),
        PhaseTwoEnd::Stall { .. } => None,
    };
    for c in 0..sim.params.cycles {
        let t1s = t;
        let t1e = t1s + t_phase1;
        let start_z = f64::from(c) * g.step_length_m + start.center.z;
        let mut rec = CycleRecord {
            index: c,
            rear_end: c % n_ends + 1,
            front_end: (c + 1) % n_ends + 1,
            phase1_start_s: t1s,
            phase1_end_s: t1e,
            speed_before_braking_mps: brake.speed_before_mps,
            speed_after_braking_mps: brake.speed_after_mps,
            braking_loss_j: brake.loss_j(),
            phase2_end_s: None,
            phase2_apex_deg: 90.0,
            phase2_apex_s: None,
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
        match p2.end {
            PhaseTwoEnd::Touchdown {
                duration_s,
                beta_rate,
            } => {
                let t2e = t1e + duration_s;
                let td = td_same.unwrap_or_else(|| td_of(beta_rate));
                record_jump(&mut rec, model, &td, &start);
                rec.phase2_end_s = Some(t2e);
                rec.phase2_apex_s = Some(t1e + apex_time_over_top(&p2));
                rec.end_z_m = Some(start_z + g.step_length_m);
                sim.cycles.push(rec);
                sim.spans.push(CycleSpan {
                    t1s,
                    t1e,
                    t2e,
                    completed: true,
                    phase_two: p2,
                });
                completed += 1;
                t = t2e;
            }
            PhaseTwoEnd::Stall {
                apex_beta,
                apex_time_s,
            } => {
                rec.phase2_apex_deg = apex_beta.to_degrees();
                rec.phase2_apex_s = apex_time_s.is_finite().then_some(t1e + apex_time_s);
                sim.cycles.push(rec);
                let t2e = if apex_time_s.is_finite() {
                    t1e + 2.0 * apex_time_s
                } else {
                    t1e
                };
                sim.spans.push(CycleSpan {
                    t1s,
                    t1e,
                    t2e,
                    completed: false,
                    phase_two: p2,
                });
                t = t2e;
                let need = model.required_beta_rate();
                sim.outcome = Outcome {
                    status: Status::Stalled,
                    reason: format!(
                        "cycle {c}: Phase II stalled at beta = {:.4} deg (needs 90) at t = {}; \
                         beta-dot after braking {:.6} rad/s, needs > {:.6} rad/s",
                        apex_beta.to_degrees(),
                        rec_time(t1e, apex_time_s),
                        p2.beta_rate_start,
                        need
                    ),
                    cycles_completed: completed,
                };
                sim.end_time_s = t;
                return;
            }
        }
    }
    sim.end_time_s = t;
    sim.outcome = Outcome {
        status: Status::Completed,
        reason: format!("all {completed} cycles completed"),
        cycles_completed: completed,
    };
}

fn rec_time(t1e: f64, apex: f64) -> String {
    if apex.is_finite() {
        format!("{:.6} s", t1e + apex)
    } else {
        "infinity (exactly the upright energy)".to_string()
    }
}

/// Time from the start of Phase II to beta = 90 deg when passing over the top.
fn apex_time_over_top(p2: &PhaseTwo) -> f64 {
    // By symmetry of the pendulum about the upright the top is reached at half the phase.
    p2.end_time_s() * 0.5
}

fn record_jump(
    rec: &mut CycleRecord,
    model: &Model,
    td: &Impact,
    start: &crate::motion::phase_one::PhaseOneState,
) {
    let p1 = &model.phase_one;
    let j = p1.center_tangent(model.geometry.theta0_rad);
    let v_impact = j * td.rate_after;
    let dv = start.velocity - v_impact;
    let forward = if start.velocity.norm() > 0.0 {
        start.velocity
    } else {
        v_impact
    };
    let sign = if dv.dot(forward) >= 0.0 { 1.0 } else { -1.0 };
    let ke_profile = model.mass.kinetic_energy(start.velocity, start.theta_rate);
    rec.speed_before_touchdown_mps = Some(td.speed_before_mps);
    rec.speed_after_touchdown_mps = Some(td.speed_after_mps);
    rec.touchdown_loss_j = Some(td.loss_j());
    rec.profile_start_speed_mps = Some(start.velocity.norm());
    rec.touchdown_speed_jump_mps = Some(sign * dv.norm());
    rec.speed_jump_impulse_ns = Some(model.mass.mass_kg * dv.norm());
    rec.speed_jump_angular_impulse_nms =
        Some(model.mass.inertia_kgm2 * (start.theta_rate - td.rate_after).abs());
    rec.speed_jump_energy_j = Some(ke_profile - td.kinetic_after_j);
}

/// Kinematic state of the core at local time `tau` into `mode` of cycle `c`.
pub fn core_state(sim: &Motion, mode: Mode, c: u32, tau: f64) -> Sample {
    let model = &sim.model;
    let g = &model.geometry;
    let phi = g.phi_rad;
    let span = &sim.spans[c as usize];
    let cf = f64::from(c);
    let pi = std::f64::consts::PI;
    let weight = model.mass.mass_kg * model.robot.gravity_mps2;
    match mode {
        Mode::PhaseOne => {
            let s = model.phase_one.state(tau);
            let center = Vec2::new(cf * g.step_length_m, 0.0) + s.center;
            Sample {
                t_s: span.t1s + tau,
                mode,
                cycle: c,
                event: None,
                center,
                velocity: s.velocity,
                acceleration: s.acceleration,
                core_angle_rad: pi + s.theta - cf * phi,
                core_spin: s.theta_rate,
                theta: s.theta,
                theta_rate: s.theta_rate,
                beta: pi - phi - s.theta,
                beta_rate: -s.theta_rate,
                r1: s.r1,
                r2: s.r2,
                kinetic_j: model.mass.kinetic_energy(s.velocity, s.theta_rate),
                potential_j: weight * center.y,
            }
        }
        Mode::PhaseTwo => phase_two_sample(sim, c, tau, &sim.phase_two_state(c, tau)),
    }
}

/// Core state in Phase II of cycle `c` at local time `tau`, given the pendulum state `s`.
pub fn phase_two_sample(sim: &Motion, c: u32, tau: f64, s: &PhaseTwoState) -> Sample {
    let model = &sim.model;
    let g = &model.geometry;
    let phi = g.phi_rad;
    let span = &sim.spans[c as usize];
    let cf = f64::from(c);
    let pi = std::f64::consts::PI;
    let rho = g.pivot_radius_m;
    let (sb, cb) = s.beta.sin_cos();
    let q = Vec2::new((cf + 1.0) * g.step_length_m, 0.0);
    let center = q + Vec2::new(-cb, sb) * rho;
    let velocity = Vec2::new(sb, cb) * (rho * s.beta_rate);
    let acceleration = Vec2::new(sb, cb) * (rho * s.beta_accel)
        + Vec2::new(cb, -sb) * (rho * s.beta_rate * s.beta_rate);
    Sample {
        t_s: span.t1e + tau,
        mode: Mode::PhaseTwo,
        cycle: c,
        event: None,
        center,
        velocity,
        acceleration,
        core_angle_rad: 2.0 * pi - s.beta - (cf + 1.0) * phi,
        core_spin: -s.beta_rate,
        theta: pi - phi - s.beta,
        theta_rate: -s.beta_rate,
        beta: s.beta,
        beta_rate: s.beta_rate,
        r1: g.max_extension_m,
        r2: g.min_extension_m,
        kinetic_j: span.phase_two.kinetic_energy(s.beta_rate),
        potential_j: model.mass.mass_kg * model.robot.gravity_mps2 * center.y,
    }
}

/// Unwrapped end index E's touchdown time (the end of cycle E - 2), if it is known.
///
/// With massless legs a run of K cycles is the first K cycles of the gait going on: every
/// cycle is the same motion, so a touchdown after the run's last cycle is where the later
/// cycles put it, one period (a Phase I + Phase II duration) each, and the run is exactly the
/// prefix of a longer one (`continues`). With leg mass the later cycles are not solved and
/// a leg aimed at a touchdown after the run holds (see docs/model.md, "The actuator
/// schedule"). After a stall no later touchdown happens.
fn touchdown_time(spans: &[CycleSpan], e: u32, continues: bool) -> Option<f64> {
    if e <= 1 {
        return Some(0.0);
    }
    let c = e as usize - 2;
    if let Some(s) = spans.get(c) {
        return s.completed.then_some(s.t2e);
    }
    let last = spans.last().filter(|s| continues && s.completed)?;
    let later = (c + 1 - spans.len()) as f64;
    Some(last.t2e + later * (last.t2e - last.t1s))
}

fn liftoff_time(spans: &[CycleSpan], e: u32) -> Option<f64> {
    spans.get(e as usize).map(|s| s.t1e)
}

/// The leg schedule of a run whose cycles have been run.
pub fn build_schedule(sim: &Motion) -> LegSchedule {
    let model = &sim.model;
    let n = model.robot.legs;
    let travel = model.leg_travel_m();
    let g = &model.geometry;
    let t_end = sim.end_time_s;
    let spans = &sim.spans;
    // Massless legs: every cycle is the same motion, so the touchdowns after the run are known.
    let continues = model.robot.leg_mass_kg == 0.0;
    let touchdown_at = |e| touchdown_time(spans, e, continues);
    let reference = |leg: u32, e: u32, ext: f64| {
        if e % (2 * n) == leg {
            ext
        } else {
            travel - ext
        }
    };
    let touchdown_ext = |e: u32| {
        if e == 0 {
            g.min_extension_m
        } else {
            g.max_extension_m
        }
    };
    let mut legs = Vec::with_capacity(n as usize);
    for leg in 0..n {
        let mut segs = Vec::new();
        let mut e = leg;
        match touchdown_at(e) {
            None => {
                segs.push(Segment::Hold {
                    t0: 0.0,
                    t1: t_end,
                    p: reference(leg, e, touchdown_ext(e)),
                });
            }
            Some(td0) => {
                if td0 > 0.0 {
                    segs.push(Segment::Hold {
                        t0: 0.0,
                        t1: td0,
                        p: reference(leg, e, touchdown_ext(e)),
                    });
                }
                let mut td = td0;
                loop {
                    let lo = liftoff_time(spans, e);
                    segs.push(Segment::Contact {
                        t0: td,
                        t1: lo.unwrap_or(t_end),
                        end: e,
                        reference_end: e % (2 * n) == leg,
                    });
                    let Some(lo) = lo else { break };
                    let next = e + n;
                    let p_lo = reference(leg, e, g.max_extension_m);
                    match touchdown_at(next) {
                        Some(tn) => {
                            segs.push(Segment::Move {
                                t0: lo,
                                t1: tn,
                                p0: p_lo,
                                p1: reference(leg, next, touchdown_ext(next)),
                            });
                            td = tn;
                            e = next;
                        }
                        None => {
                            segs.push(Segment::Hold {
                                t0: lo,
                                t1: t_end,
                                p: p_lo,
                            });
                            break;
                        }
                    }
                }
            }
        }
        legs.push(segs);
    }
    LegSchedule { legs }
}

/// Protrusion and rate of leg `leg`'s reference end at the instant of `state`.
pub fn leg_protrusion(sim: &Motion, leg: usize, state: &Sample) -> (f64, f64) {
    let model = &sim.model;
    let travel = model.leg_travel_m();
    let t = state.t_s;
    // The last row of a mode belongs to the mode that ends there: a leg that lifts off or
    // lands at that instant is still in its old segment.
    let ends_mode = matches!(
        (state.mode, state.event),
        (Mode::PhaseOne, Some(EventKind::Braking))
            | (
                Mode::PhaseTwo,
                Some(EventKind::Touchdown | EventKind::End | EventKind::FallBack)
            )
    );
    let segment = if ends_mode {
        sim.schedule.segment_before(leg, t)
    } else {
        sim.schedule.segment(leg, t)
    };
    match *segment {
        Segment::Hold { p, .. } => (p, 0.0),
        Segment::Move { t0, t1, p0, p1 } => {
            let dt = t1 - t0;
            if dt <= 0.0 {
                return (p1, 0.0);
            }
            let s = ((t - t0) / dt).clamp(0.0, 1.0);
            let (b, db, _) = quintic_blend(s);
            (p0 + (p1 - p0) * b, (p1 - p0) * db / dt)
        }
        Segment::Contact {
            end, reference_end, ..
        } => {
            let (ext, rate) = contact_extension(sim, end, state);
            if reference_end {
                (ext, rate)
            } else {
                (travel - ext, -rate)
            }
        }
    }
}

/// Protrusion and rate of contact end `end` (unwrapped) at `state`.
fn contact_extension(sim: &Motion, end: u32, state: &Sample) -> (f64, f64) {
    let g = &sim.model.geometry;
    let c = state.cycle;
    match state.mode {
        Mode::PhaseOne if end == c => {
            let s = sim
                .model
                .phase_one
                .state(state.t_s - sim.spans[c as usize].t1s);
            (s.r1, s.r1_rate)
        }
        Mode::PhaseOne if end == c + 1 => {
            let s = sim
                .model
                .phase_one
                .state(state.t_s - sim.spans[c as usize].t1s);
            (s.r2, s.r2_rate)
        }
        Mode::PhaseTwo if end == c + 1 => (g.min_extension_m, 0.0),
        // The instant an end lands it has its touchdown protrusion.
        _ => (g.max_extension_m, 0.0),
    }
}

/// Fills the output samples of `sim` (at `params.sample_rate_hz` plus every event at its
/// exact time) and the protrusion and rate of every leg at each.
pub fn fill_samples(sim: &mut Motion) {
    let rate = sim.params.sample_rate_hz;
    let mut samples = Vec::new();
    let n_spans = sim.spans.len();
    for ci in 0..n_spans {
        let span = sim.spans[ci];
        let c = ci as u32;
        let first_event = if ci == 0 {
            EventKind::Start
        } else {
            EventKind::Touchdown
        };
        push_mode(
            sim,
            &mut samples,
            Mode::PhaseOne,
            c,
            span.t1s,
            span.t1e,
            rate,
            first_event,
            EventKind::Braking,
            None,
        );
        let last = ci + 1 == n_spans;
        let (end_event, apex) = if span.completed {
            (
                if last {
                    EventKind::End
                } else {
                    EventKind::Touchdown
                },
                None,
            )
        } else {
            let apex = match sim.phase_two_end(c) {
                PhaseTwoEnd::Stall { apex_time_s, .. }
                    if apex_time_s.is_finite() && apex_time_s > 0.0 =>
                {
                    Some(apex_time_s)
                }
                _ => None,
            };
            (EventKind::FallBack, apex)
        };
        push_mode(
            sim,
            &mut samples,
            Mode::PhaseTwo,
            c,
            span.t1e,
            span.t2e,
            rate,
            EventKind::Braking,
            end_event,
            apex,
        );
    }
    let n = sim.model.robot.legs as usize;
    let mut prot = Vec::with_capacity(samples.len() * n);
    let mut rates = Vec::with_capacity(samples.len() * n);
    for s in &samples {
        for leg in 0..n {
            let (p, r) = leg_protrusion(sim, leg, s);
            prot.push(p);
            rates.push(r);
        }
    }
    for s in samples.iter_mut() {
        if s.mode == Mode::PhaseTwo {
            // r1 in Phase II: the lifted rear end's scheduled protrusion.
            let rear = s.cycle % (2 * n as u32);
            let leg = (rear % n as u32) as usize;
            let (p, _) = leg_protrusion(sim, leg, s);
            s.r1 = if (rear as usize) < n {
                p
            } else {
                sim.model.leg_travel_m() - p
            };
        }
    }
    sim.samples = samples;
    sim.leg_protrusion_m = prot;
    sim.leg_rate_mps = rates;
}

#[allow(clippy::too_many_arguments)]
fn push_mode(
    sim: &Motion,
    out: &mut Vec<Sample>,
    mode: Mode,
    c: u32,
    t0: f64,
    t1: f64,
    rate: f64,
    start_event: EventKind,
    end_event: EventKind,
    apex: Option<f64>,
) {
    let mut first = core_state(sim, mode, c, 0.0);
    first.t_s = t0;
    first.event = Some(start_event);
    out.push(first);
    // The stall apex is an event inside the mode: insert it in time order.
    let mut apex = apex.map(|ta| t0 + ta);
    if rate > 0.0 {
        let mut k = (t0 * rate).floor() as u64;
        loop {
            let t = k as f64 / rate;
            k += 1;
            if t <= t0 {
                continue;
            }
            if t >= t1 {
                break;
            }
            if let Some(ta) = apex.filter(|&ta| ta <= t) {
                push_apex(sim, out, mode, c, ta - t0);
                apex = None;
                if ta == t {
                    continue;
                }
            }
            out.push(core_state(sim, mode, c, t - t0));
        }
    }
    if let Some(ta) = apex {
        push_apex(sim, out, mode, c, ta - t0);
    }
    let mut last = core_state(sim, mode, c, t1 - t0);
    last.t_s = t1;
    last.event = Some(end_event);
    out.push(last);
}

fn push_apex(sim: &Motion, out: &mut Vec<Sample>, mode: Mode, c: u32, tau: f64) {
    let mut s = core_state(sim, mode, c, tau);
    s.event = Some(EventKind::StallApex);
    out.push(s);
}
