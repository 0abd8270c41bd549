//! The full kinematic state of core and legs at one instant (the inverse dynamics' input),
//! from the closed-form motion and the leg schedule.

use crate::math::vec2::Vec2;
use crate::motion::body::reference;
pub use crate::motion::body::{
    ContactPoint, Kinematics, LegMotion, fill_phase_one_contacts, fill_phase_one_with,
    free_leg_motion,
};
use crate::motion::phase_one::PhaseOneState;
use crate::motion::phase_two::{PhaseTwo, PhaseTwoState};
use crate::motion::run::{Mode, Motion};

/// Fills `out` with the Phase I state `s` of cycle `cycle`, which started at `t1s`, at local
/// time `tau`. `s` may be any Phase I state (e.g. the one a touchdown impact leaves).
pub fn fill_phase_one(
    sim: &Motion,
    cycle: u32,
    t1s: f64,
    tau: f64,
    s: &PhaseOneState,
    out: &mut Kinematics,
) {
    fill_phase_one_with(&sim.model, &sim.schedule, cycle, t1s, tau, s, out);
}

/// Fills `out` with the Phase II state of cycle `cycle` (solution `p2`, started at `t1e`)
/// at local time `tau` (Eqs. 19, 21).
pub fn fill_phase_two(
    sim: &Motion,
    cycle: u32,
    t1e: f64,
    p2: &PhaseTwo,
    tau: f64,
    out: &mut Kinematics,
) {
    fill_phase_two_state(sim, cycle, t1e, tau, &p2.state(tau), out);
}

/// [`fill_phase_two`] for a pendulum state `st` already known at local time `tau`.
pub fn fill_phase_two_state(
    sim: &Motion,
    cycle: u32,
    t1e: f64,
    tau: f64,
    st: &PhaseTwoState,
    out: &mut Kinematics,
) {
    fill_phase_two_inner(sim, cycle, t1e, tau, st, st.beta.sin_cos(), out, true);
}

/// [`fill_phase_two_state`] without the free legs (their entries of `out.legs` are left as
/// they were): all the inverse dynamics of massless legs needs. `tau` may be NaN (the time
/// is then unknown: `out.t_s` is NaN).
pub fn fill_phase_two_contacts(
    sim: &Motion,
    cycle: u32,
    t1e: f64,
    tau: f64,
    st: &PhaseTwoState,
    out: &mut Kinematics,
) {
    fill_phase_two_inner(sim, cycle, t1e, tau, st, st.beta.sin_cos(), out, false);
}

/// [`fill_phase_two_contacts`] with `st.beta.sin_cos()` already known (`sin_cos_beta`).
pub(crate) fn fill_phase_two_contacts_with(
    sim: &Motion,
    cycle: u32,
    t1e: f64,
    tau: f64,
    st: &PhaseTwoState,
    sin_cos_beta: (f64, f64),
    out: &mut Kinematics,
) {
    fill_phase_two_inner(sim, cycle, t1e, tau, st, sin_cos_beta, out, false);
}

#[allow(clippy::too_many_arguments)]
fn fill_phase_two_inner(
    sim: &Motion,
    cycle: u32,
    t1e: f64,
    tau: f64,
    st: &PhaseTwoState,
    (sb, cb): (f64, f64),
    out: &mut Kinematics,
    free_legs: bool,
) {
    let model = &sim.model;
    let g = &model.geometry;
    let n = model.robot.legs as usize;
    let travel = model.leg_travel_m();
    let rho = g.pivot_radius_m;
    let cf = f64::from(cycle);
    let q = Vec2::new((cf + 1.0) * g.step_length_m, 0.0);
    let t = t1e + tau;
    out.t_s = t;
    out.mode = Mode::PhaseTwo;
    out.cycle = cycle;
    out.center = q + Vec2::new(-cb, sb) * rho;
    out.velocity = Vec2::new(sb, cb) * (rho * st.beta_rate);
    out.acceleration = Vec2::new(sb, cb) * (rho * st.beta_accel)
        + Vec2::new(cb, -sb) * (rho * st.beta_rate * st.beta_rate);
    out.angle_rad = 2.0 * std::f64::consts::PI - st.beta - (cf + 1.0) * g.phi_rad;
    out.spin = -st.beta_rate;
    out.spin_accel = -st.beta_accel;
    let pivot = (cycle as usize + 1) % (2 * n);
    out.contacts = [
        None,
        Some(ContactPoint {
            end: pivot,
            leg: pivot % n,
            reference_end: pivot < n,
            lever: Vec2::new(cb, -sb) * rho,
        }),
    ];
    let e = LegMotion {
        protrusion_m: g.min_extension_m,
        rate_mps: 0.0,
        accel_mps2: 0.0,
    };
    out.legs[pivot % n] = reference(e, pivot < n, travel);
    if free_legs {
        for (leg, lm) in out.legs.iter_mut().enumerate() {
            if leg != pivot % n {
                *lm = free_leg_motion(&sim.schedule.legs[leg], t, travel, g.max_extension_m);
            }
        }
    }
}

/// Fills `out` with the state at local time `tau` into `mode` of cycle `cycle` (which must
/// be a started cycle of `sim`).
pub fn kinematics_at(sim: &Motion, mode: Mode, cycle: u32, tau: f64, out: &mut Kinematics) {
    let span = &sim.spans[cycle as usize];
    match mode {
        Mode::PhaseOne => {
            let s = sim.model.phase_one.state(tau);
            fill_phase_one(sim, cycle, span.t1s, tau, &s, out);
        }
        Mode::PhaseTwo if sim.leg_cycle(cycle).is_some() => {
            let st = sim.phase_two_state(cycle, tau);
            fill_phase_two_state(sim, cycle, span.t1e, tau, &st, out);
        }
        Mode::PhaseTwo => fill_phase_two(sim, cycle, span.t1e, &span.phase_two, tau, out),
    }
}

/// Local time of sample `i` of `sim` within its mode [s].
pub fn sample_local_time(sim: &Motion, i: usize) -> f64 {
    let s = &sim.samples[i];
    let span = &sim.spans[s.cycle as usize];
    match s.mode {
        Mode::PhaseOne => s.t_s - span.t1s,
        Mode::PhaseTwo => s.t_s - span.t1e,
    }
}

#[cfg(test)]
mod tests {
    use std::hint::black_box;

    /// The lean Phase II instant takes cos(beta) for beta-ddot from the pose's sin_cos:
    /// that is the same number as cos (and sin the same as sin), bit for bit, over the
    /// angles of a Phase II and beyond.
    #[test]
    fn sin_cos_is_sin_and_cos_bit_for_bit() {
        let mut x = 0x2545_f491_4f6c_dd1du64;
        for i in 0..200_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let u = (x >> 11) as f64 / (1u64 << 53) as f64;
            let a = if i % 2 == 0 {
                u * std::f64::consts::PI
            } else {
                (u - 0.5) * 40.0
            };
            // black_box: separate calls of sin and cos (not fused into one sincos).
            let (s, c) = a.sin_cos();
            let (s1, c1) = (black_box(a).sin(), black_box(a).cos());
            assert_eq!(s.to_bits(), s1.to_bits(), "sin {a}");
            assert_eq!(c.to_bits(), c1.to_bits(), "cos {a}");
        }
    }
}
