//! Braking and touchdown reset maps against momentum balances computed here.
mod common;

use common::*;
use diametral::transition::MassProperties;
use diametral::*;
use proptest::prelude::*;

fn arb() -> impl Strategy<Value = (Model, f64)> {
    (
        2u32..=8,
        0.02f64..0.98,
        0.05f64..0.4,
        0.0f64..1.0,
        0.05f64..2.0,
        0.0f64..3.0,
    )
        .prop_map(|(n, frac, r, r10f, rate, inertia_scale)| {
            let (lo, hi) = theta0_range_deg(n);
            let robot = Robot {
                legs: n,
                core_radius_m: r,
                leg_length_m: 20.0,
                core_inertia_kgm2: Some(inertia_scale * 5.0 * r * r),
                ..Robot::default()
            };
            let gait = Gait {
                theta0_deg: lo + (hi - lo) * frac,
                r10_m: r * r10f,
                profile: Profile::ConstantRate { rate_mps: rate },
                impact_model: ImpactModel::RigidBody,
            };
            (Model::new(&robot, &gait).unwrap(), rate)
        })
}

proptest! {
    /// Braking conserves angular momentum about the pivot Q (the only impulse acts at Q),
    /// computed here from the Phase I state.
    #[test]
    fn braking_conserves_angular_momentum_about_pivot((m, _) in arb()) {
        let p1 = &m.phase_one;
        let end = p1.state(p1.duration_s());
        let q = Vec2::new(m.geometry.step_length_m, 0.0);
        let ic = m.mass.inertia_kgm2;
        let h_before = ic * end.theta_rate + m.mass.mass_kg * (end.center - q).cross(end.velocity);
        let imp = braking(ImpactModel::RigidBody, p1, &end, m.mass);
        let rho = (end.center - q).norm();
        // after: rigid rotation about Q with spin -beta-dot
        let h_after = -(ic + m.mass.mass_kg * rho * rho) * imp.rate_after;
        prop_assert!((h_before - h_after).abs() <= 1e-12 * h_before.abs().max(1e-9));
        prop_assert!(imp.loss_j() >= -1e-12 * imp.kinetic_before_j);
    }

    /// With I_c = 0 the rigid-body model is Eq. (4) at both transitions.
    #[test]
    fn rigid_body_reduces_to_eq4_without_inertia((m, _) in arb(), w in 0.1f64..5.0) {
        let mass = MassProperties { mass_kg: m.mass.mass_kg, inertia_kgm2: 0.0 };
        let p1 = &m.phase_one;
        let end = p1.state(p1.duration_s());
        let a = braking(ImpactModel::RigidBody, p1, &end, mass);
        let b = braking(ImpactModel::Paper, p1, &end, mass);
        // The impulse solutions are exact to rounding of the state before the impact: near
        // theta0 = 90 deg the factor cos(theta0) leaves only ~2% of the rate (the saved
        // proptest case: f = 0.0178), so compare on the scale of the rate before.
        let before = a.speed_before_mps / m.geometry.pivot_radius_m;
        prop_assert!((a.rate_after - b.rate_after).abs() <= 1e-12 * (b.rate_after.abs() + before));
        let f = m.geometry.velocity_factor;
        prop_assert!((a.speed_after_mps - f * a.speed_before_mps).abs() <= 1e-12 * a.speed_before_mps);
        let c = touchdown(ImpactModel::RigidBody, p1, w, mass);
        let d = touchdown(ImpactModel::Paper, p1, w, mass);
        prop_assert!((c.rate_after - d.rate_after).abs() <= 1e-12 * (d.rate_after.abs() + w));
        prop_assert!((c.speed_after_mps - f * c.speed_before_mps).abs() <= 1e-12 * c.speed_before_mps);
    }

    /// Touchdown: the post-impact motion is the two-contact Phase I motion, and the change
    /// of generalised momentum is kinetic-energy orthogonal to it (no work on the allowed
    /// motion); energy is lost, never gained.
    #[test]
    fn touchdown_is_the_energy_metric_projection((m, _) in arb(), w in 0.1f64..5.0) {
        let p1 = &m.phase_one;
        let theta0 = m.geometry.theta0_rad;
        let rho = m.geometry.pivot_radius_m;
        let imp = touchdown(ImpactModel::RigidBody, p1, w, m.mass);
        // before: rotation about the landing pivot's predecessor, C - P = rho (cos, sin)(theta0)
        let r_pc = Vec2::polar(theta0) * rho;
        let omega_b = -w;
        let v_b = Vec2::new(-r_pc.y, r_pc.z) * omega_b;
        // after: Phase I velocity at theta0 from a finite difference of the closed form
        let eps = 1e-6;
        let c_of = |th: f64| Vec2::polar(th) * m.geometry.rear_distance(th);
        let tangent = (c_of(theta0 + eps) - c_of(theta0 - eps)) * (0.5 / eps);
        let v_a = tangent * imp.rate_after;
        let dp = (v_a - v_b) * m.mass.mass_kg;
        let dl = m.mass.inertia_kgm2 * (imp.rate_after - omega_b);
        let work = dp.dot(tangent) + dl;
        let scale = m.mass.mass_kg * tangent.norm() * v_b.norm() + m.mass.inertia_kgm2 * w;
        prop_assert!(work.abs() <= 1e-7 * scale, "{work} vs {scale}");
        prop_assert!(imp.kinetic_after_j <= imp.kinetic_before_j * (1.0 + 1e-12));
    }
}

#[test]
fn paper_model_spin_is_continuous_at_braking() {
    // The pivot leg's direction is fixed in the core and its end fixed on the ground, so the
    // core spin in Phase I already equals the Phase II rate: braking keeps it, and both
    // impact models agree there even with I_c > 0.
    let m = Model::new(&paper_robot(), &gait(70.0, 0.25)).unwrap();
    let p1 = &m.phase_one;
    let end = p1.state(p1.duration_s());
    let a = braking(ImpactModel::Paper, p1, &end, m.mass);
    let b = braking(ImpactModel::RigidBody, p1, &end, m.mass);
    assert!((a.rate_after + end.theta_rate).abs() < 1e-12);
    assert!((a.rate_after - b.rate_after).abs() < 1e-12);
}
