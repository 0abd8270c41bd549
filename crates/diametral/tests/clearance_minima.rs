//! The clearance checks' lowest values against a dense brute-force scan: every mode of every
//! cycle of the run sampled at 20,000 instants uniform in *time* plus its exact ends (the
//! check grid is uniform in beta in Phase II and has few points here), every end that is
//! not in contact, then the lowest dense sample of each kind refined by a plain
//! golden-section search between its neighbours (the dense optimum). The checks' values
//! must be within 1e-9 of the dense optimum and never above a dense sample.
//!
//! The checks refine every local minimum of the grid that can reach the lowest value (not
//! only the worst grid instant: another end, mode or stretch can dip lower between check
//! points), and across a stall's apex they search in time.

use diametral::checks::{dynamic_extrema, grid_extrema};
use diametral::simulation::{EventKind, Mode, Motion, Sample, core_state, leg_protrusion, solve};
use diametral::*;

mod common;
use common::{Lcg, golden_max};

const DENSE: usize = 20_000;

/// Whether end `e` is a swing end (`Some(true)`), a free end (`Some(false)`) or in contact
/// (`None`) in `mode` of cycle `c`.
fn kind(m: &Motion, mode: Mode, c: usize, e: usize) -> Option<bool> {
    let n_ends = 2 * m.model.robot.legs as usize;
    let j = (e + n_ends - c % n_ends) % n_ends;
    match mode {
        Mode::PhaseOne if j <= 1 => None,
        Mode::PhaseOne => Some(false),
        Mode::PhaseTwo if j == 1 => None,
        Mode::PhaseTwo => Some(j == 0 || (m.spans[c].completed && j == 2 % n_ends)),
    }
}

/// The state of `mode` of cycle `c` at local time `tau` (the mode's last instant when
/// `at_end`: a lifting or landing leg is still in its old segment then).
fn state(m: &Motion, mode: Mode, c: usize, tau: f64, at_end: bool) -> Sample {
    let mut s = core_state(m, mode, c as u32, tau);
    if at_end {
        s.event = Some(match mode {
            Mode::PhaseOne => EventKind::Braking,
            Mode::PhaseTwo if m.spans[c].completed => EventKind::Touchdown,
            Mode::PhaseTwo => EventKind::FallBack,
        });
    }
    s
}

/// End `e`'s height (free) or its ratio to a locked leg's end (swing) at `s`, straight from
/// the definitions: y_C + (r + p) sin(core angle + e phi).
fn value(m: &Motion, s: &Sample, e: usize, swing: bool) -> f64 {
    let model = &m.model;
    let n = model.robot.legs as usize;
    let r = model.robot.core_radius_m;
    let p_ref = leg_protrusion(m, e % n, s).0;
    let p = if e < n {
        p_ref
    } else {
        model.leg_travel_m() - p_ref
    };
    let sin_a = (s.core_angle_rad + e as f64 * model.geometry.phi_rad).sin();
    let h = s.center.y + (r + p) * sin_a;
    let locked = s.center.y + (r + model.geometry.max_extension_m) * sin_a;
    match swing {
        true if locked > 0.0 => h / locked,
        _ => h,
    }
}

/// The height of end `e` at `s` with its leg locked at the largest extension.
fn locked_height(m: &Motion, s: &Sample, e: usize) -> f64 {
    let model = &m.model;
    let sin_a = (s.core_angle_rad + e as f64 * model.geometry.phi_rad).sin();
    s.center.y + (model.robot.core_radius_m + model.geometry.max_extension_m) * sin_a
}

/// The lowest dense sample of one kind: value, cycle, mode, local time, end, step.
type Best = (f64, usize, Mode, f64, usize, f64);

/// The dense scan of a motion.
struct Dense {
    /// Per kind (free, swing): the lowest dense sample and the dense optimum.
    best: [Option<(Best, f64)>; 2],
}

fn dense(m: &Motion) -> Dense {
    let n_ends = 2 * m.model.robot.legs as usize;
    let mut best: [Option<Best>; 2] = [None, None];
    for (c, span) in m.spans.iter().enumerate() {
        for (mode, dur) in [
            (Mode::PhaseOne, span.t1e - span.t1s),
            (Mode::PhaseTwo, span.t2e - span.t1e),
        ] {
            if dur <= 0.0 {
                continue;
            }
            let h = dur / DENSE as f64;
            for i in 0..=DENSE {
                let at_end = i == DENSE;
                let tau = if at_end { dur } else { i as f64 * h };
                let s = state(m, mode, c, tau, at_end);
                for e in 0..n_ends {
                    let Some(swing) = kind(m, mode, c, e) else {
                        continue;
                    };
                    let j = (e + n_ends - c % n_ends) % n_ends;
                    // On the ground by definition: the lifting end at lift-off and when a
                    // stalled robot falls back onto it, the landing end at touchdown.
                    if mode == Mode::PhaseTwo
                        && ((j == 0 && (i == 0 || (at_end && !span.completed)))
                            || (j == 2 % n_ends && at_end && span.completed))
                    {
                        continue;
                    }
                    let v = value(m, &s, e, swing);
                    // A swing end's ratio is 0/0 where it meets the ground (at lift-off and
                    // touchdown, excluded above); within 0.1 mm of a locked end's touching
                    // it is rounding, not clearance.
                    if swing && locked_height(m, &s, e) < 1e-4 {
                        continue;
                    }
                    let k = usize::from(swing);
                    if best[k].is_none_or(|b| v < b.0) {
                        best[k] = Some((v, c, mode, tau, e, h));
                    }
                }
            }
        }
    }
    let best = best.map(|b| {
        b.map(|b @ (v, c, mode, tau, e, h)| {
            let span = m.spans[c];
            let dur = match mode {
                Mode::PhaseOne => span.t1e - span.t1s,
                Mode::PhaseTwo => span.t2e - span.t1e,
            };
            let swing = kind(m, mode, c, e).unwrap();
            let f = |x: f64| value(m, &state(m, mode, c, x, false), e, swing);
            // Golden section strictly inside the neighbouring dense samples, not nearer than
            // one step to a mode end where this end is on the ground by definition (its
            // clearance ratio is 0/0 there).
            let j = (e + 2 * n_ends - c % n_ends) % n_ends;
            let (mut lo, mut hi) = (0.0, dur);
            if mode == Mode::PhaseTwo && swing {
                if j == 0 {
                    lo = h;
                }
                if (j == 0 && !span.completed) || (j == 2 % n_ends && span.completed) {
                    hi = dur - h;
                }
            }
            let (a, b_) = ((tau - h).max(lo), (tau + h).min(hi));
            // The least value: the largest of its negative.
            let least = -golden_max(|x| -f(x), a, b_);
            (b, v.min(least))
        })
    });
    Dense { best }
}

/// Checks the clearance extremes of `m` against its dense scan.
fn check(m: &Motion, label: &str) {
    let got = dynamic_extrema(m);
    let grid = grid_extrema(m);
    let dense = dense(m);
    for (k, (got, grid)) in [(got.free, grid.free), (got.swing, grid.swing)]
        .into_iter()
        .enumerate()
    {
        let d = dense.best[k];
        let (Some(got), Some(((sample, ..), optimum))) = (got, d) else {
            assert_eq!(got.is_some(), d.is_some(), "kind {k}: {label}");
            continue;
        };
        assert!(
            got.0 <= sample + 1e-12,
            "kind {k}: {got:?} above a dense sample {sample}: {label}"
        );
        assert!(
            (got.0 - optimum).abs() <= 1e-9,
            "kind {k}: {got:?} vs dense optimum {optimum} ({:e}): {label}",
            got.0 - optimum
        );
        assert!(grid.is_some(), "kind {k}: {label}");
    }
}

/// A stalled run whose lowest free end is at the apex of the stall (inside the mode, where
/// time goes as the square root of the angle the grid is uniform in): a search in the angle
/// stops 1.2e-10 m above the true minimum; in time it finds it.
#[test]
fn the_lowest_free_end_at_a_stalls_apex_is_found() {
    let robot = Robot {
        legs: 2,
        leg_length_m: 1.0122496123591467,
        ..Robot::default()
    };
    let gait = Gait {
        theta0_deg: 66.42775373272414,
        profile: Profile::Smooth {
            start_rate_mps: 0.18002565411778243,
            end_rate_mps: 0.19395216894122408,
            duration_s: None,
        },
        ..Gait::default()
    };
    let model = Model::new(&robot, &gait).unwrap();
    let params = SimulationParams {
        cycles: 3,
        sample_rate_hz: 0.0,
        check_points_per_mode: 8,
    };
    let m = solve(&model, &params);
    assert!(matches!(
        m.spans[0].phase_two.end,
        PhaseTwoEnd::Stall { .. }
    ));
    check(&m, "stall apex");
}

#[test]
fn clearance_minima_equal_the_dense_optimum() {
    let mut rng = Lcg(0xc1ea_7a9c);
    let (mut cases, mut attempts) = (0, 0);
    while cases < 30 && attempts < 300 {
        attempts += 1;
        let legs = 2 + (rng.next() * 5.0) as u32;
        let (lo, hi) = theta0_range_deg(legs);
        let rate = rng.range(0.05, 1.2);
        let profile = match (rng.next() * 4.0) as u32 {
            0 => Profile::ConstantRate { rate_mps: rate },
            1 => Profile::Smooth {
                start_rate_mps: rng.range(0.0, 1.0) * rate,
                end_rate_mps: rate,
                duration_s: None,
            },
            2 => Profile::ConstantAcceleration {
                start_rate_mps: rate,
                acceleration_mps2: rng.range(-0.3, 2.0) * rate,
            },
            _ => Profile::Spline {
                rates_mps: (0..4).map(|_| rng.range(0.5, 1.5) * rate).collect(),
            },
        };
        let robot = Robot {
            legs,
            leg_length_m: rng.range(0.9, 1.4),
            leg_mass_kg: if rng.next() < 0.2 {
                rng.range(0.05, 0.3)
            } else {
                0.0
            },
            ..Robot::default()
        };
        let gait = Gait {
            theta0_deg: rng.range(lo + 0.05 * (hi - lo), hi - 0.05 * (hi - lo)),
            profile,
            ..Gait::default()
        };
        let Ok(model) = Model::new(&robot, &gait) else {
            continue;
        };
        // Few check points: the grid alone is coarse.
        let params = SimulationParams {
            cycles: 2 + (rng.next() * 2.0) as u32,
            sample_rate_hz: 0.0,
            check_points_per_mode: 8 + (rng.next() * 5.0) as u32,
        };
        let m = if robot.leg_mass_kg > 0.0 {
            diametral::motion::run_legs::solve_with_legs(&model, &params).motion
        } else {
            solve(&model, &params)
        };
        if m.spans.is_empty() {
            continue;
        }
        check(&m, &format!("{robot:?} {gait:?} {params:?}"));
        cases += 1;
    }
    assert_eq!(cases, 30, "only {cases} runs in {attempts} attempts");
    // The designs exercise the defect of refining only the worst grid instant.
}

/// The motion of the four-legs robot (the `four-legs` preset: paper-sim1 with N = 4) at
/// `theta0_deg` and a constant rate, 3 cycles, 64 check points per mode.
fn four_legs(theta0_deg: f64, rate_mps: f64) -> Motion {
    let robot = Robot {
        core_radius_m: 0.15,
        legs: 4,
        leg_length_m: 0.6,
        core_mass_kg: 5.0,
        core_inertia_kgm2: Some(0.0562),
        ..Robot::default()
    };
    let gait = Gait {
        theta0_deg,
        r10_m: 0.15,
        profile: Profile::ConstantRate { rate_mps },
        ..Gait::default()
    };
    let model = Model::new(&robot, &gait).unwrap();
    let params = SimulationParams {
        cycles: 3,
        sample_rate_hz: 0.0,
        check_points_per_mode: 64,
    };
    solve(&model, &params)
}

/// The four-legs robot (paper-sim1 with N = 4) over its sweep's range: the landing end,
/// held at the locked extension through the start of Phase II, has a ratio of exactly 1
/// there (dense samples), a flat run from the mode's start that the refinement no longer
/// searches (it only crawled along the plateau); the checks' minima still equal the dense
/// optimum.
#[test]
fn a_swing_end_held_locked_is_flat_and_the_minima_stay_the_dense_ones() {
    let mut flat = 0;
    for (theta0_deg, rate_mps) in [(72.0, 0.1), (75.0, 0.25), (77.6, 0.61), (79.96, 1.09)] {
        let m = four_legs(theta0_deg, rate_mps);
        for (c, span) in m.spans.iter().enumerate() {
            if !span.completed {
                continue;
            }
            // The landing end, j = 2 from the rear end c: over the first 1/32 of Phase II
            // (the first check point's bracket is 1.5/64 of the grid's parameter).
            let e = (c + 2) % 8;
            let dur = span.t2e - span.t1e;
            let held = (0..=200).all(|i| {
                let s = state(&m, Mode::PhaseTwo, c, dur * i as f64 / 6400.0, false);
                locked_height(&m, &s, e) > 1e-4 && value(&m, &s, e, true) == 1.0
            });
            flat += usize::from(held);
        }
        check(
            &m,
            &format!("four legs, theta0 {theta0_deg}, {rate_mps} m/s"),
        );
    }
    assert!(flat >= 4, "only {flat} flat landing-end runs");
}

/// The four-legs robot over its sweep's range: the lifting end just after lift-off and the
/// landing end just before touchdown have a ratio h / locked of at least 1 (dense samples
/// over the first and last twentieth of Phase II in time, where the locked end is above
/// the ratio's floor: the end is below the core's centre, so a shortfall from the locked
/// extension raises it), tending to 1 at the contact (0/0 there); the refinement no longer
/// searches those brackets once 1 is known earlier (it only crawled to the contact, and
/// stopped on the plateau of exactly 1 next to the floor). The checks' swing minimum is 1,
/// at the first Phase II's start, and the minima still equal the dense optimum.
#[test]
fn a_swing_end_next_to_its_contact_is_no_lower_than_one() {
    let mut near_one = 0;
    for (theta0_deg, rate_mps) in [(72.0, 0.1), (74.4, 0.5), (76.0, 0.9), (79.96, 1.09)] {
        let m = four_legs(theta0_deg, rate_mps);
        for (c, span) in m.spans.iter().enumerate() {
            let dur = span.t2e - span.t1e;
            for i in 1..=2_000 {
                let f = 0.05 * i as f64 / 2_000.0;
                // The lifting end after lift-off (and before a stalled robot falls back onto
                // it), the landing end before touchdown.
                let mut ends = vec![(c % 8, dur * f), (c % 8, dur * (1.0 - f))];
                if span.completed {
                    ends[1].0 = (c + 2) % 8;
                }
                for (e, tau) in ends {
                    let s = state(&m, Mode::PhaseTwo, c, tau, false);
                    if locked_height(&m, &s, e) < 1e-6 {
                        continue;
                    }
                    let v = value(&m, &s, e, true);
                    assert!(
                        v >= 1.0 - 1e-15,
                        "theta0 {theta0_deg}, {rate_mps} m/s, cycle {c}, end {e}, tau {tau}: {v}"
                    );
                    near_one += usize::from(v < 1.0 + 1e-9);
                }
            }
        }
        // With a completed first cycle, 1 at its Phase II's start: the landing end held at
        // the locked extension (exactly 1) from the event instants. A stalled robot has no
        // swing end held locked: its least ratio is the lifting end's, 1 on the plateau the
        // shortfall's rounding gives after lift-off (see the report: its instant is where
        // the search stopped on that plateau, not a minimum of the motion).
        let got = dynamic_extrema(&m).swing.unwrap();
        assert_eq!(got.0, 1.0, "{got:?}");
        if m.spans[0].completed {
            assert!((got.1 - m.spans[0].t1e).abs() <= 1e-12, "{got:?}");
        }
        check(
            &m,
            &format!("four legs, theta0 {theta0_deg}, {rate_mps} m/s"),
        );
    }
    assert!(near_one > 100, "{near_one}");
}

/// The instant reported for a smooth clearance minimum is the true arg-min, to far better than
/// a value search can locate it (~1e-8 of the mode): paper-sim1's lowest free end (in its
/// stalled Phase II), against Richardson's extrapolation (h -> 0) of the vertices of
/// parabolas through the end's height (from the definition) at t - h, t, t + h.
#[test]
fn a_clearance_minimum_is_reported_at_its_true_instant() {
    let (robot, gait) = (common::paper_robot(), common::gait(70.0, 0.25));
    let model = Model::new(&robot, &gait).unwrap();
    let params = SimulationParams {
        cycles: 3,
        sample_rate_hz: 0.0,
        check_points_per_mode: 64,
    };
    let m = solve(&model, &params);
    let (v, t_min, e) = dynamic_extrema(&m).free.expect("a free end");
    let c = m.spans.iter().position(|s| t_min <= s.t2e).unwrap();
    let span = m.spans[c];
    let (mode, t0) = if t_min < span.t1e {
        (Mode::PhaseOne, span.t1s)
    } else {
        (Mode::PhaseTwo, span.t1e)
    };
    let height = |t: f64| value(&m, &core_state(&m, mode, c as u32, t - t0), e, false);
    let vertex = |t: f64, h: f64| {
        let (l, mid, r) = (height(t - h), height(t), height(t + h));
        t + 0.5 * h * (l - r) / (l + r - 2.0 * mid)
    };
    let mut t = t_min;
    for _ in 0..2 {
        let (v1, v2) = (vertex(t, 4e-4), vertex(t, 2e-4));
        t = (4.0 * v2 - v1) / 3.0;
    }
    let t1 = if mode == Mode::PhaseOne {
        span.t1e
    } else {
        span.t2e
    };
    assert!(
        t > t0 + 1e-3 && t < t1 - 1e-3,
        "an interior minimum: {t} in [{t0}, {t1}]"
    );
    assert!(
        (t_min - t).abs() <= 1e-10,
        "reported {t_min} vs {t}: {:e} s",
        t_min - t
    );
    assert!((v - height(t)).abs() <= 1e-12, "{v} vs {}", height(t));
}
