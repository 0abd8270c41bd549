// Shared helpers for the integration tests (included with `mod common;`).
#![allow(dead_code)]

use diametral::*;

/// The paper's simulation constants (Simulation 1) at a given theta0 and rate.
pub fn paper_robot() -> Robot {
    Robot {
        core_radius_m: 0.15,
        legs: 3,
        leg_length_m: 0.6,
        core_mass_kg: 5.0,
        core_inertia_kgm2: Some(0.0562),
        gravity_mps2: 9.81,
        ..Robot::default()
    }
}

pub fn gait(theta0_deg: f64, rate: f64) -> Gait {
    Gait {
        theta0_deg,
        r10_m: 0.15,
        profile: Profile::ConstantRate { rate_mps: rate },
        impact_model: ImpactModel::Paper,
    }
}

/// Angle at vertex `b` of the triangle a-b-c [rad], from coordinates alone.
pub fn angle_at(a: Vec2, b: Vec2, c: Vec2) -> f64 {
    let u = a - b;
    let v = c - b;
    (u.cross(v).abs()).atan2(u.dot(v))
}

/// A small deterministic generator (64-bit LCG, top 53 bits): the random designs of the
/// tests, the same on every run.
pub struct Lcg(pub u64);
impl Lcg {
    /// Uniform in [0, 1) (not an `Iterator`: the generator never ends).
    #[allow(clippy::should_implement_trait)]
    pub fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [lo, hi).
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// Golden-section search for the largest `f` on (a, b), started from the whole interval:
/// the largest value seen.
pub fn golden_max(mut f: impl FnMut(f64) -> f64, a: f64, b: f64) -> f64 {
    let (mut a, mut b) = (a, b);
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let mut x1 = b - g * (b - a);
    let mut x2 = a + g * (b - a);
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..80 {
        if f1 >= f2 {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - g * (b - a);
            f1 = f(x1);
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + g * (b - a);
            f2 = f(x2);
        }
    }
    f1.max(f2)
}
