//! A minimal planar vector in the paper's frame: `z` forward, `y` up.

use serde::{Deserialize, Serialize};
use std::ops::{Add, Mul, Neg, Sub};

/// A 2-vector (z forward, y up) [m, m/s or m/s^2 by context].
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Vec2 {
    /// Forward component.
    pub z: f64,
    /// Upward component.
    pub y: f64,
}

impl Vec2 {
    /// Builds a vector from its forward and upward components.
    pub const fn new(z: f64, y: f64) -> Self {
        Self { z, y }
    }
    /// Dot product.
    pub fn dot(self, o: Self) -> f64 {
        self.z * o.z + self.y * o.y
    }
    /// Planar cross product z-component (positive = counter-clockwise, from +z towards +y).
    pub fn cross(self, o: Self) -> f64 {
        self.z * o.y - self.y * o.z
    }
    /// Euclidean norm.
    pub fn norm(self) -> f64 {
        self.z.hypot(self.y)
    }
    /// Squared norm.
    pub fn norm2(self) -> f64 {
        self.dot(self)
    }
    /// Unit vector at angle `a` [rad] from +z towards +y.
    pub fn polar(a: f64) -> Self {
        let (s, c) = a.sin_cos();
        Self::new(c, s)
    }
    /// Rotated by the angle whose unit vector is `r` = (cos a, sin a) (a complex product:
    /// `polar(x).rotated(polar(a))` is `polar(x + a)` to a few ulps, without trigonometry).
    pub fn rotated(self, r: Self) -> Self {
        Self::new(self.z * r.z - self.y * r.y, self.z * r.y + self.y * r.z)
    }
    /// Rotated by +90 degrees.
    pub fn perp(self) -> Self {
        Self::new(-self.y, self.z)
    }
}

impl Add for Vec2 {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self::new(self.z + o.z, self.y + o.y)
    }
}
impl Sub for Vec2 {
    type Output = Self;
    fn sub(self, o: Self) -> Self {
        Self::new(self.z - o.z, self.y - o.y)
    }
}
impl Mul<f64> for Vec2 {
    type Output = Self;
    fn mul(self, k: f64) -> Self {
        Self::new(self.z * k, self.y * k)
    }
}
impl Neg for Vec2 {
    type Output = Self;
    fn neg(self) -> Self {
        Self::new(-self.z, -self.y)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A unit vector turned by `rotated` is the unit vector of the summed angle (the sine
    /// and cosine of the sum) to a few ulps, over angles of every quadrant; a general
    /// vector keeps its length.
    #[test]
    fn rotated_adds_the_angles() {
        let mut worst: f64 = 0.0;
        for i in 0..200 {
            let x = -7.0 + 0.0713 * f64::from(i);
            for k in 0..13 {
                let a = f64::from(k) * std::f64::consts::PI / 6.5;
                let d = Vec2::polar(x).rotated(Vec2::polar(a)) - Vec2::polar(x + a);
                worst = worst.max(d.norm());
            }
        }
        assert!(worst < 1e-15 * (1.0 + 14.0), "{worst}");
        let v = Vec2::new(3.0, -4.0).rotated(Vec2::polar(1.1));
        assert!((v.norm() - 5.0).abs() < 1e-14);
        assert_eq!(
            Vec2::new(2.0, 1.0).rotated(Vec2::new(0.0, 1.0)),
            Vec2::new(-1.0, 2.0)
        );
    }
}
