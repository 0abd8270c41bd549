//! Human-readable text for stdout: the short run summary of `simulate`, the geometry and
//! static checks of `check`, and the preset list. (Machine-readable results are the files.)

use std::fmt::Write as _;
use std::path::Path;

use diametral::design::suggest::{Change, Side, smallest_changes};
use diametral::forces::ForceAnalysis;
use diametral::simulation::Status;
use diametral::{Check, Model, Simulation};

use crate::config::{Config, Source};
use crate::presets::PRESETS;

/// `x` with 6 significant digits, trailing zeros trimmed (`50`, `-0.00235696`, `1.2e-9`).
pub fn num(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x == 0.0 {
        return "0".to_string();
    }
    let mag = x.abs().log10().floor();
    if !(-4.0..9.0).contains(&mag) {
        return format!("{x:.5e}");
    }
    let decimals = (5.0 - mag).clamp(0.0, 12.0) as usize;
    let s = format!("{x:.decimals$}");
    let s = if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    };
    if s == "-0" { "0".to_string() } else { s }
}

/// `x` to 6 significant digits rounded up (`up`) or down, so that a printed bound of a
/// suggested change still passes (`L >= 0.609627 m`).
pub fn num_toward(x: f64, up: bool) -> String {
    if !x.is_finite() || x == 0.0 {
        return num(x);
    }
    let unit = 10f64.powf(x.abs().log10().floor() - 5.0);
    let q = x / unit;
    // Round to 1e-9 of a unit first, so that an exact 6-digit value is not pushed a unit out.
    let q = (q * 1e9).round() / 1e9;
    num(if up { q.ceil() } else { q.floor() } * unit)
}

/// One suggested change as text: `robot.leg_length_m >= 0.609627 m (now 0.6 m)`.
pub fn change_text(c: &Change) -> String {
    let up = c.side == Side::AtLeast;
    let unit = if c.unit == "-" { "" } else { c.unit };
    format!(
        "{} {} {} {unit} (now {} {unit}){}",
        c.key,
        if up { ">=" } else { "<=" },
        num_toward(c.value, up),
        num(c.current),
        if c.passes_all_static {
            "; every static check then passes"
        } else {
            "; other static checks still fail"
        }
    )
    .replace("  ", " ")
    .replace(" )", ")")
}

/// The suggestions block: one line per failed static check and key.
fn suggestion_lines(out: &mut String, changes: &[Change]) {
    if changes.is_empty() {
        return;
    }
    let _ = writeln!(
        out,
        "smallest single change passing each failed static check (other keys unchanged):"
    );
    for c in changes {
        let _ = writeln!(out, "  {}: {}", c.check, change_text(c));
    }
}

/// `num` with an explicit sign (for margins).
pub fn signed(x: f64) -> String {
    let s = num(x);
    if x >= 0.0 && !s.starts_with('-') {
        format!("+{s}")
    } else {
        s
    }
}

/// One line describing the robot and gait of `config`.
fn describe(config: &Config, model: &Model) -> String {
    let r = &config.robot;
    format!(
        "N = {} legs, r = {} m, L = {} m, M_d = {} kg, I_c = {} kg m^2, theta0 = {} deg, r10 = {} m, {} impacts",
        r.legs,
        num(r.core_radius_m),
        num(r.leg_length_m),
        num(r.core_mass_kg),
        num(model.mass.inertia_kgm2),
        num(config.gait.theta0_deg),
        num(config.gait.r10_m),
        config.gait.impact_model.name(),
    )
}

fn check_line(out: &mut String, c: &Check) {
    let _ = writeln!(
        out,
        "  {:<4}  {:<22} {:>12} {:<6} {}",
        if c.ok { "ok" } else { "FAIL" },
        c.name(),
        signed(c.margin),
        c.unit(),
        c.detail
    );
}

/// The short summary `simulate` prints after writing its files.
pub fn simulation(
    sim: &Simulation,
    forces: Option<&ForceAnalysis>,
    config: &Config,
    source: &Source,
    dir: &Path,
    files: &[String],
) -> String {
    let mut out = String::new();
    let model = &sim.model;
    let g = &model.geometry;
    let _ = writeln!(out, "diametral {}: {source}", env!("CARGO_PKG_VERSION"));
    let _ = writeln!(out, "  {}", describe(config, model));
    let _ = writeln!(
        out,
        "verdict: {}",
        if sim.feasible() {
            "feasible"
        } else {
            "infeasible"
        }
    );
    let o = &sim.outcome;
    let _ = writeln!(
        out,
        "outcome: {} ({} of {} cycles completed): {}",
        o.status.name(),
        o.cycles_completed,
        sim.params.cycles,
        o.reason
    );
    let failed: Vec<_> = sim.checks.iter().filter(|c| !c.ok).collect();
    if failed.is_empty() {
        let _ = writeln!(out, "checks: all {} passed", sim.checks.len());
    } else {
        let _ = writeln!(
            out,
            "failed checks ({} of {}):",
            failed.len(),
            sim.checks.len()
        );
        for c in failed {
            let _ = writeln!(
                out,
                "  {}: margin {} {}{}: {}",
                c.name(),
                signed(c.margin),
                c.unit(),
                if sim.verdict.allowed.contains(&c.kind) {
                    " (allowed: the motion was simulated anyway)"
                } else {
                    ""
                },
                c.detail
            );
        }
    }
    suggestion_lines(&mut out, &smallest_changes(config));
    let _ = writeln!(out, "key numbers:");
    let mut kv = |k: &str, v: String| {
        let _ = writeln!(out, "  {k:<34} {v}");
    };
    kv(
        "R (Phase I circle radius)",
        format!("{} m", num(g.circle_radius_m)),
    );
    kv("step length a", format!("{} m", num(g.step_length_m)));
    kv(
        "transition height h",
        format!("{} m", num(g.transition_height_m)),
    );
    kv("beta0", format!("{} deg", num(g.beta0_deg())));
    kv("max extension", format!("{} m", num(g.max_extension_m)));
    kv(
        "Phase I duration",
        format!("{} s", num(model.phase_one.duration_s())),
    );
    match sim.cycles.first() {
        Some(c) => {
            kv(
                "speed before braking",
                format!("{} m/s", num(c.speed_before_braking_mps)),
            );
            kv(
                "speed after braking",
                format!("{} m/s", num(c.speed_after_braking_mps)),
            );
            kv(
                "touchdown speed jump",
                match c.touchdown_speed_jump_mps {
                    Some(j) => format!("{} m/s", signed(j)),
                    None => "n/a (no touchdown: Phase II stalled)".to_string(),
                },
            );
        }
        None => {
            for k in [
                "speed before braking",
                "speed after braking",
                "touchdown speed jump",
            ] {
                kv(k, "n/a (the run did not start)".to_string());
            }
        }
    }
    if let Some(f) = forces {
        let _ = writeln!(
            out,
            "forces ({} model decides the force checks):",
            f.config.model
        );
        for m in &f.models {
            let _ = writeln!(
                out,
                "  {:<13} max |F_m| {} N, least normal force {} N, max friction ratio {}{}",
                m.model.name(),
                num(m.max_actuator_force_n.value),
                num(m.min_normal_force_n.value),
                num(m.max_mu_required.value),
                if m.chosen { "  (chosen)" } else { "" }
            );
        }
    }
    let _ = writeln!(
        out,
        "wrote {} ({} samples): {}",
        dir.display(),
        sim.samples.len(),
        files.join(", ")
    );
    out
}

/// The report of `check`: geometry, static checks, then every check of the run `sim` (the
/// summary evaluation) and the verdict.
pub fn check(
    model: &Model,
    config: &Config,
    source: &Source,
    checks: &[Check],
    sim: &Simulation,
) -> String {
    let mut out = String::new();
    let g = &model.geometry;
    let _ = writeln!(
        out,
        "diametral {}: {source}: valid",
        env!("CARGO_PKG_VERSION")
    );
    let _ = writeln!(out, "  {}", describe(config, model));
    let _ = writeln!(out, "geometry:");
    let (lo, hi) = g.theta0_range_deg;
    let rows = [
        ("R (Phase I circle radius)", num(g.circle_radius_m), "m"),
        ("step length a", num(g.step_length_m), "m"),
        ("transition height h", num(g.transition_height_m), "m"),
        ("beta0", num(g.beta0_deg()), "deg"),
        ("phi = 180/N", num(g.phi_rad.to_degrees()), "deg"),
        ("theta0 range", format!("({}, {})", num(lo), num(hi)), "deg"),
        ("max extension", num(g.max_extension_m), "m"),
        ("min extension (r10)", num(g.min_extension_m), "m"),
        ("leg travel L - 2r", num(model.leg_travel_m()), "m"),
        ("pivot radius r + r10", num(g.pivot_radius_m), "m"),
        (
            "Phase I rotation",
            num(g.phase1_rotation_rad.to_degrees()),
            "deg",
        ),
        (
            "Phase II rotation",
            num(g.phase2_rotation_rad.to_degrees()),
            "deg",
        ),
        ("Phase I apex height", num(g.phase1_apex_height_m), "m"),
        ("Phase II apex height", num(g.phase2_apex_height_m), "m"),
        ("velocity factor", num(g.velocity_factor), ""),
        ("Phase I duration", num(model.phase_one.duration_s()), "s"),
        (
            "required beta-dot after braking",
            num(model.required_beta_rate()),
            "rad/s",
        ),
    ];
    for (k, v, u) in rows {
        let line = format!("  {k:<34} {v} {u}");
        let _ = writeln!(out, "{}", line.trim_end());
    }
    let _ = writeln!(out, "static checks (closed form, before any run):");
    for c in checks {
        check_line(&mut out, c);
    }
    let failed: Vec<_> = checks.iter().filter(|c| !c.ok).map(|c| c.name()).collect();
    if failed.is_empty() {
        let _ = writeln!(out, "result: all {} static checks pass", checks.len());
    } else {
        let _ = writeln!(
            out,
            "result: {} of {} static checks fail: {}",
            failed.len(),
            checks.len(),
            failed.join(", ")
        );
    }
    suggestion_lines(&mut out, &smallest_changes(config));
    let o = &sim.outcome;
    let run_checks: Vec<&Check> = sim
        .checks
        .iter()
        .filter(|c| !checks.iter().any(|s| s.kind == c.kind))
        .collect();
    if o.status == Status::NotStarted {
        let _ = writeln!(
            out,
            "checks of the run: none, the run does not start ({})",
            o.reason
        );
    } else {
        let _ = writeln!(
            out,
            "checks of the run ({} cycles, the evaluation `simulate` makes; force checks by the {} model):",
            sim.params.cycles, config.forces.model
        );
        for c in &run_checks {
            check_line(&mut out, c);
        }
    }
    let _ = writeln!(
        out,
        "outcome: {} ({} of {} cycles completed): {}",
        o.status.name(),
        o.cycles_completed,
        sim.params.cycles,
        o.reason
    );
    let all_failed: Vec<&str> = sim
        .checks
        .iter()
        .filter(|c| !c.ok)
        .map(|c| c.name())
        .collect();
    let _ = writeln!(
        out,
        "verdict: {}{}",
        if sim.feasible() {
            "feasible"
        } else {
            "infeasible"
        },
        if all_failed.is_empty() {
            format!(" (all {} checks pass)", sim.checks.len())
        } else {
            format!(
                " ({} of {} checks fail: {})",
                all_failed.len(),
                sim.checks.len(),
                all_failed.join(", ")
            )
        }
    );
    out
}

/// The list `presets` prints, one line per preset.
pub fn presets() -> String {
    let width = PRESETS.iter().map(|p| p.name.len()).max().unwrap_or(0);
    PRESETS
        .iter()
        .map(|p| format!("{:<width$}  {}\n", p.name, p.description))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_short_and_signed() {
        assert_eq!(num(50.00000000000002), "50");
        assert_eq!(num(-0.0023569627), "-0.00235696");
        assert_eq!(num(0.2819077862357725), "0.281908");
        assert_eq!(num(1.0e-9), "1.00000e-9");
        assert_eq!(num(-1e-12 * 0.0), "0");
        assert_eq!(signed(10.0), "+10");
        assert_eq!(signed(-0.5), "-0.5");
        assert_eq!(num(f64::NAN), "NaN");
        assert_eq!(num_toward(0.6096268, true), "0.609627");
        assert_eq!(num_toward(0.6096268, false), "0.609626");
        assert_eq!(num_toward(0.609627, true), "0.609627");
        assert_eq!(num_toward(-1.23456789, true), "-1.23456");
    }

    #[test]
    fn one_line_per_preset() {
        let text = presets();
        assert_eq!(text.lines().count(), PRESETS.len());
        for p in PRESETS {
            assert!(text.lines().any(|l| l.starts_with(p.name)), "{}", p.name);
        }
    }
}
