//! The smallest single change that passes a failed static check: for every failing check of
//! the static stage (theta0 range, initial extension, core clearance, leg travel, the Phase II
//! energy condition) and every config key that can move it, the value of that key nearest
//! to the configured one at which the check passes, all other keys unchanged.
//!
//! The search needs no closed form, so it holds for every check and key alike: from the
//! configured value it steps outwards in both directions with doubling steps (clamped to the
//! key's own range) until the check passes, then bisects between the last failing and the
//! first passing value to 1e-12 relative and returns the passing end. A point where the
//! model cannot be built (for example theta0 below 90 - 90/N) counts as failing. The nearer
//! of the two directions wins. For the leg travel and the leg length the answer has a closed
//! form, L_min = 2r + largest extension + least protrusion (`max_extension_m` of
//! [`crate::motion::geometry::Geometry`]), which the tests compare with.

use serde::Serialize;

use crate::analysis::check_kind::{CheckKind, CheckStage, Measurements};
use crate::analysis::checks::static_measure;
use crate::design::keys::{Config, ValueKind, get_key, key, numeric_keys, set_key};
use crate::model::Model;

/// The geometric keys tried for every failed static check, in output order.
pub const GEOMETRY_KEYS: &[&str] = &["robot.leg_length_m", "gait.r10_m", "gait.theta0_deg"];

/// Which side of the found value passes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    /// The key must be at least `value` (the configured value is below it).
    AtLeast,
    /// The key must be at most `value` (the configured value is above it).
    AtMost,
}

/// One smallest single change.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Change {
    /// The failed check it passes.
    pub check: CheckKind,
    /// The config key changed.
    pub key: &'static str,
    /// The key's unit.
    pub unit: &'static str,
    /// The configured value.
    pub current: f64,
    /// The nearest value at which the check passes (on its passing side, to 1e-12 relative).
    pub value: f64,
    /// Whether the key must be at least or at most `value`.
    pub side: Side,
    /// Whether every static check passes at `value` (not only `check`).
    pub passes_all_static: bool,
}

/// The static checks of `config` as (check, passes) pairs; `None` when the model cannot be
/// built.
fn static_results(config: &Config) -> Option<Vec<(CheckKind, bool)>> {
    let model = Model::new(&config.robot, &config.gait).ok()?;
    let s = static_measure(&model);
    let m = Measurements {
        statics: Some(&s),
        clearance: None,
        forces: None,
        impulses: None,
    };
    Some(
        CheckKind::ALL
            .into_iter()
            .filter(|k| k.stage() == CheckStage::Static)
            .filter_map(|k| k.value(&m).map(|v| (k, v.ok)))
            .collect(),
    )
}

fn passes(config: &Config, path: &str, v: f64, check: CheckKind) -> Option<bool> {
    let mut c = config.clone();
    if set_key(&mut c, path, v).is_err() {
        return Some(false);
    }
    let r = static_results(&c)?;
    Some(r.iter().any(|&(k, ok)| k == check && ok))
}

/// Nearest passing value of `path` from `v0` in direction `dir` (+1 or -1) within `[lo, hi]`.
fn search(
    config: &Config,
    path: &str,
    check: CheckKind,
    v0: f64,
    dir: f64,
    lo: f64,
    hi: f64,
) -> Option<f64> {
    let ok = |v: f64| passes(config, path, v, check).unwrap_or(false);
    let limit = if dir > 0.0 { hi } else { lo };
    if (limit - v0) * dir <= 0.0 {
        return None;
    }
    let mut step = 1e-4 * v0.abs().max(1e-3);
    let mut prev = v0;
    for _ in 0..200 {
        let mut v = v0 + dir * step;
        if (v - limit) * dir >= 0.0 {
            v = limit;
        }
        if ok(v) {
            // Bisect between `prev` (fails) and `v` (passes).
            let (mut fail, mut pass) = (prev, v);
            for _ in 0..200 {
                let mid = 0.5 * (fail + pass);
                if mid == fail
                    || mid == pass
                    || (pass - fail).abs() <= 1e-12 * pass.abs().max(1e-12)
                {
                    break;
                }
                if ok(mid) {
                    pass = mid;
                } else {
                    fail = mid;
                }
            }
            return Some(pass);
        }
        if v == limit {
            return None;
        }
        prev = v;
        step *= 2.0;
    }
    None
}

/// The keys tried for `check`: the geometric keys, and for the energy check also the
/// profile's numeric (float) keys the config sets.
fn candidate_keys(config: &Config, check: CheckKind) -> Vec<&'static str> {
    let mut keys: Vec<&'static str> = GEOMETRY_KEYS.to_vec();
    if check == CheckKind::Phase2Energy {
        keys.extend(
            numeric_keys(config.profile_kind())
                .filter(|k| k.path.starts_with("gait.profile.") && k.kind == ValueKind::Float)
                .filter(|k| k.get(config).is_some())
                .map(|k| k.path),
        );
    }
    keys
}

/// The smallest single changes that pass each failed static check of `config`, in check
/// order and then key order; a key that cannot pass a check within its range gives no entry.
/// Empty when every static check passes or the model cannot be built.
pub fn smallest_changes(config: &Config) -> Vec<Change> {
    let Some(results) = static_results(config) else {
        return Vec::new();
    };
    let mut out = Vec::new();
    for &(check, ok) in &results {
        if ok {
            continue;
        }
        for path in candidate_keys(config, check) {
            let (Some(spec), Some(v0)) = (key(path), get_key(config, path)) else {
                continue;
            };
            let (lo, hi) = match spec.bounds {
                Some(b) => {
                    // Stay inside an open end by a relative hair.
                    let inset = |x: f64, inclusive: bool, towards: f64| {
                        if inclusive {
                            x
                        } else {
                            x + towards * 1e-9 * x.abs().max(1.0)
                        }
                    };
                    (
                        inset(b.min, b.min_inclusive, 1.0),
                        inset(b.max, b.max_inclusive, -1.0),
                    )
                }
                None => (f64::MIN, f64::MAX),
            };
            let up = search(config, path, check, v0, 1.0, lo, hi);
            let down = search(config, path, check, v0, -1.0, lo, hi);
            let best = match (up, down) {
                (Some(u), Some(d)) => Some(if u - v0 <= v0 - d { u } else { d }),
                (u, d) => u.or(d),
            };
            let Some(value) = best else { continue };
            let mut changed = config.clone();
            let passes_all_static = set_key(&mut changed, path, value).is_ok()
                && static_results(&changed).is_some_and(|r| r.iter().all(|&(_, ok)| ok));
            out.push(Change {
                check,
                key: path,
                unit: spec.unit,
                current: v0,
                value,
                side: if value > v0 {
                    Side::AtLeast
                } else {
                    Side::AtMost
                },
                passes_all_static,
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::gait::Gait;
    use crate::model::profile::Profile;
    use crate::model::robot::Robot;
    use crate::motion::geometry::Geometry;

    /// The paper's Simulation 2: N = 3, r = 0.15 m, L = 0.6 m, theta0 = 80 deg, r10 = 0.15 m.
    fn sim2() -> Config {
        Config {
            robot: Robot {
                core_radius_m: 0.15,
                legs: 3,
                leg_length_m: 0.6,
                core_mass_kg: 5.0,
                core_inertia_kgm2: Some(0.0562),
                ..Robot::default()
            },
            gait: Gait {
                theta0_deg: 80.0,
                r10_m: 0.15,
                profile: Profile::ConstantRate { rate_mps: 0.25 },
                ..Gait::default()
            },
            ..Config::default()
        }
    }

    fn find(ch: &[Change], check: CheckKind, key: &str) -> Change {
        ch.iter()
            .find(|c| c.check == check && c.key == key)
            .unwrap_or_else(|| panic!("no {check} change of {key}: {ch:#?}"))
            .clone()
    }

    #[test]
    fn least_leg_length_is_2r_plus_the_largest_extension() {
        let config = sim2();
        let ch = smallest_changes(&config);
        let l = find(&ch, CheckKind::LegTravel, "robot.leg_length_m");
        // Closed form: L - 2r - least protrusion >= 2R sin theta0 - r.
        let g = Geometry::from_parts(3, 0.15, 80f64.to_radians(), 0.15);
        let want = 2.0 * 0.15 + g.max_extension_m + config.robot.min_protrusion_m;
        assert!((l.value - want).abs() <= 1e-9, "{} vs {want}", l.value);
        assert!(l.value >= want - 1e-15, "the returned value must pass");
        assert!((want - 0.609627).abs() < 5e-7, "{want}");
        assert_eq!(l.side, Side::AtLeast);
        assert!(l.passes_all_static, "{l:?}");
        assert_eq!(l.current, 0.6);
    }

    #[test]
    fn largest_r10_and_theta0_that_fit_match_the_closed_form() {
        let config = sim2();
        let ch = smallest_changes(&config);
        // r10: (r + r10) sin theta0 / sin(theta0 + 60 deg) - r = L - 2r.
        let t = 80f64.to_radians();
        let phi = std::f64::consts::PI / 3.0;
        let want_r10 = (0.6 - 0.15) * (t + phi).sin() / t.sin() - 0.15;
        let r10 = find(&ch, CheckKind::LegTravel, "gait.r10_m");
        assert!(
            (r10.value - want_r10).abs() <= 1e-9,
            "{} vs {want_r10}",
            r10.value
        );
        assert_eq!(r10.side, Side::AtMost);
        // theta0: the root of 0.3 sin t / sin(t + phi) = 0.45, found by a dense scan here.
        let f = |t: f64| 0.3 * t.sin() / (t + phi).sin() - 0.15 - 0.3;
        let mut root = f64::NAN;
        let n = 200_000;
        for i in 0..n {
            let a = (60.0 + 20.0 * i as f64 / n as f64).to_radians();
            let b = (60.0 + 20.0 * (i + 1) as f64 / n as f64).to_radians();
            if f(a) <= 0.0 && f(b) > 0.0 {
                root = a - f(a) * (b - a) / (f(b) - f(a));
            }
        }
        let th = find(&ch, CheckKind::LegTravel, "gait.theta0_deg");
        assert!(
            (th.value - root.to_degrees()).abs() < 1e-6,
            "{} vs {}",
            th.value,
            root.to_degrees()
        );
        assert_eq!(th.side, Side::AtMost);
        // Applying each change passes the check; a hair beyond the other side fails.
        for c in [&r10, &th] {
            let mut cfg = config.clone();
            set_key(&mut cfg, c.key, c.value).unwrap();
            assert!(passes(&cfg, c.key, c.value, CheckKind::LegTravel).unwrap());
            let back = c.value + (c.current - c.value).signum() * 1e-6 * c.value.abs();
            assert!(!passes(&config, c.key, back, CheckKind::LegTravel).unwrap());
        }
    }

    #[test]
    fn a_passing_design_needs_no_change_and_a_stalling_one_gets_a_rate() {
        let mut config = sim2();
        set_key(&mut config, "robot.leg_length_m", 0.7).unwrap();
        set_key(&mut config, "gait.theta0_deg", 72.0).unwrap();
        set_key(&mut config, "gait.profile.rate_mps", 0.3).unwrap();
        let none = smallest_changes(&config);
        assert!(none.is_empty(), "{none:#?}");
        // The paper's Simulation 1 (theta0 = 70 deg, 0.25 m/s) fails the energy check.
        let mut sim1 = sim2();
        set_key(&mut sim1, "gait.theta0_deg", 70.0).unwrap();
        let ch = smallest_changes(&sim1);
        let rate = find(&ch, CheckKind::Phase2Energy, "gait.profile.rate_mps");
        assert_eq!(rate.side, Side::AtLeast);
        // At the found rate the margin is ~0: just above passes, just below fails.
        assert!(passes(&sim1, rate.key, rate.value, CheckKind::Phase2Energy).unwrap());
        assert!(
            !passes(
                &sim1,
                rate.key,
                rate.value * (1.0 - 1e-7),
                CheckKind::Phase2Energy
            )
            .unwrap()
        );
        // The speed before braking is proportional to the rate (Eq. 3), so the least rate
        // is the configured one times needed / actual speed.
        let model = Model::new(&sim1.robot, &sim1.gait).unwrap();
        let s = static_measure(&model);
        let want = 0.25 * s.speed_needed_mps / s.speed_before_braking_mps;
        assert!(
            (rate.value - want).abs() <= 1e-9 * want,
            "{} vs {want}",
            rate.value
        );
    }
}
