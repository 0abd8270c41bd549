//! Actuation limits against the closed-form Phase II bound and bracketing simulations.
mod common;

use common::*;
use diametral::limits::{Verdict, actuation_limits, with_parameter};
use diametral::*;

fn verdict(g: &Gait) -> Verdict {
    let m = Model::new(&paper_robot(), g).map_err(|e| e.field)?;
    let sim = simulate(
        &m,
        &SimulationParams {
            cycles: 2,
            sample_rate_hz: 0.0,
            ..SimulationParams::default()
        },
    )
    .map_err(|e| e.field)?;
    match sim.checks.iter().find(|c| !c.ok) {
        Some(c) => Err(c.name().to_string()),
        None if sim.feasible() => Ok(()),
        None => Err(format!("{:?}", sim.outcome.status)),
    }
}

#[test]
fn lower_rate_bound_is_the_corrected_eq5() {
    let g = gait(70.0, 0.25);
    let lim = actuation_limits(&g, 0.01, 20.0, 64, 1e-9, verdict).unwrap();
    // closed form: v_C1- is proportional to the rate; Eq. (5) corrected gives the least rate
    let m = Model::new(&paper_robot(), &g).unwrap();
    let end = m.phase_one.state(m.phase_one.duration_s());
    let speed_per_rate = end.velocity.norm() / 0.25;
    let rho: f64 = 0.3;
    let j = 0.0562 + 5.0 * rho * rho;
    let v_need = (2.0 * 5.0 * 9.81 * rho.powi(3) * (1.0 - 70f64.to_radians().sin()) / j).sqrt()
        / m.geometry.velocity_factor;
    let closed = v_need / speed_per_rate;
    assert_eq!(lim.lower.check, "phase2_energy");
    assert!(
        (lim.lower.value - closed).abs() < 1e-6 * closed,
        "{} vs {closed}",
        lim.lower.value
    );
    // bracketing simulations just inside and just outside
    assert!(verdict(&with_parameter(&g, closed * (1.0 + 1e-6))).is_ok());
    assert_eq!(
        verdict(&with_parameter(&g, closed * (1.0 - 1e-6))),
        Err("phase2_energy".to_string())
    );
    eprintln!("{lim:?}");
}
