//! Twists ξ = (v, ω) and wrenches F = (f, τ), linear part first, with the Lie bracket ad_ξ and
//! its dual.

use crate::Vec6;
use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::ops::{Add, AddAssign, Mul, Neg, Sub, SubAssign};

/// A twist (spatial velocity or screw) ξ = (v, ω): linear part first.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Twist {
    /// Linear part v.
    pub v: DVec3,
    /// Angular part ω.
    pub w: DVec3,
}

/// A wrench F = (f, τ): force first, then moment (about the frame origin).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Wrench {
    /// Force f.
    pub f: DVec3,
    /// Moment τ about the origin of the frame the wrench is expressed in.
    pub t: DVec3,
}

impl Twist {
    /// The zero twist.
    pub const ZERO: Self = Self {
        v: DVec3::ZERO,
        w: DVec3::ZERO,
    };

    /// A twist from its linear and angular parts.
    #[inline]
    #[must_use]
    pub const fn new(v: DVec3, w: DVec3) -> Self {
        Self { v, w }
    }

    /// Unit twist of a revolute joint about the unit axis `axis` through the point `point`:
    /// ξ = (−ω × q, ω) (Murray–Li–Sastry eq. 2.29).
    #[inline]
    #[must_use]
    pub fn revolute(axis: DVec3, point: DVec3) -> Self {
        Self {
            v: -axis.cross(point),
            w: axis,
        }
    }

    /// Unit twist of a prismatic joint along the unit direction `axis`: ξ = (v, 0).
    #[inline]
    #[must_use]
    pub fn prismatic(axis: DVec3) -> Self {
        Self {
            v: axis,
            w: DVec3::ZERO,
        }
    }

    /// The six coordinates (v, ω).
    #[inline]
    #[must_use]
    pub fn to_vec6(&self) -> Vec6 {
        Vec6([self.v.x, self.v.y, self.v.z, self.w.x, self.w.y, self.w.z])
    }

    /// A twist from six coordinates (v, ω).
    #[inline]
    #[must_use]
    pub fn from_vec6(x: &Vec6) -> Self {
        let a = &x.0;
        Self {
            v: DVec3::new(a[0], a[1], a[2]),
            w: DVec3::new(a[3], a[4], a[5]),
        }
    }

    /// Lie bracket ad_ξ η = [ξ, η] = (ω × v_η + v × ω_η, ω × ω_η).
    #[inline]
    #[must_use]
    pub fn ad(&self, eta: &Twist) -> Twist {
        Twist {
            v: self.w.cross(eta.v) + self.v.cross(eta.w),
            w: self.w.cross(eta.w),
        }
    }

    /// Dual bracket ad*_ξ F = ad_ξᵀ F = (−ω × f, −v × f − ω × τ).
    ///
    /// The dynamics' "cross-star" term is its negative: ξ ×* F = −ad*_ξ F.
    #[inline]
    #[must_use]
    pub fn ad_dual(&self, f: &Wrench) -> Wrench {
        Wrench {
            f: -self.w.cross(f.f),
            t: -self.v.cross(f.f) - self.w.cross(f.t),
        }
    }

    /// Euclidean norm of the six coordinates (mixes units: use for tests and tolerances only).
    #[inline]
    #[must_use]
    pub fn norm(&self) -> f64 {
        (self.v.length_squared() + self.w.length_squared()).sqrt()
    }

    /// Whether every coordinate is finite.
    #[inline]
    #[must_use]
    pub fn is_finite(&self) -> bool {
        self.v.is_finite() && self.w.is_finite()
    }
}

impl Wrench {
    /// The zero wrench.
    pub const ZERO: Self = Self {
        f: DVec3::ZERO,
        t: DVec3::ZERO,
    };

    /// A wrench from its force and moment.
    #[inline]
    #[must_use]
    pub const fn new(f: DVec3, t: DVec3) -> Self {
        Self { f, t }
    }

    /// The six coordinates (f, τ).
    #[inline]
    #[must_use]
    pub fn to_vec6(&self) -> Vec6 {
        Vec6([self.f.x, self.f.y, self.f.z, self.t.x, self.t.y, self.t.z])
    }

    /// A wrench from six coordinates (f, τ).
    #[inline]
    #[must_use]
    pub fn from_vec6(x: &Vec6) -> Self {
        let a = &x.0;
        Self {
            f: DVec3::new(a[0], a[1], a[2]),
            t: DVec3::new(a[3], a[4], a[5]),
        }
    }

    /// Power pairing ⟨F, ξ⟩ = f·v + τ·ω.
    #[inline]
    #[must_use]
    pub fn dot(&self, xi: &Twist) -> f64 {
        self.f.dot(xi.v) + self.t.dot(xi.w)
    }

    /// Euclidean norm of the six coordinates (tests and tolerances only).
    #[inline]
    #[must_use]
    pub fn norm(&self) -> f64 {
        (self.f.length_squared() + self.t.length_squared()).sqrt()
    }
}

macro_rules! vector_ops {
    ($t:ident, $a:ident, $b:ident) => {
        impl Add for $t {
            type Output = $t;
            #[inline]
            fn add(self, o: $t) -> $t {
                $t {
                    $a: self.$a + o.$a,
                    $b: self.$b + o.$b,
                }
            }
        }
        impl Sub for $t {
            type Output = $t;
            #[inline]
            fn sub(self, o: $t) -> $t {
                $t {
                    $a: self.$a - o.$a,
                    $b: self.$b - o.$b,
                }
            }
        }
        impl Neg for $t {
            type Output = $t;
            #[inline]
            fn neg(self) -> $t {
                $t {
                    $a: -self.$a,
                    $b: -self.$b,
                }
            }
        }
        impl Mul<f64> for $t {
            type Output = $t;
            #[inline]
            fn mul(self, s: f64) -> $t {
                $t {
                    $a: self.$a * s,
                    $b: self.$b * s,
                }
            }
        }
        impl AddAssign for $t {
            #[inline]
            fn add_assign(&mut self, o: $t) {
                self.$a += o.$a;
                self.$b += o.$b;
            }
        }
        impl SubAssign for $t {
            #[inline]
            fn sub_assign(&mut self, o: $t) {
                self.$a -= o.$a;
                self.$b -= o.$b;
            }
        }
    };
}
vector_ops!(Twist, v, w);
vector_ops!(Wrench, f, t);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ad_matches_its_matrix() {
        let xi = Twist::new(DVec3::new(0.1, -0.2, 0.3), DVec3::new(0.5, 0.7, -1.1));
        let eta = Twist::new(DVec3::new(-0.4, 0.9, 0.2), DVec3::new(0.3, -0.6, 0.8));
        let m = crate::Mat6::ad_matrix(&xi);
        assert!((m * eta.to_vec6() - xi.ad(&eta).to_vec6()).norm() < 1e-15);
        let f = Wrench::new(DVec3::new(1.0, 2.0, 3.0), DVec3::new(-0.5, 0.25, 4.0));
        assert!((m.transpose() * f.to_vec6() - xi.ad_dual(&f).to_vec6()).norm() < 1e-14);
    }

    #[test]
    fn revolute_twist_fixes_its_axis_points() {
        let q = DVec3::new(0.3, -1.0, 2.0);
        let xi = Twist::revolute(DVec3::Y, q);
        // velocity of the point q under ξ is v + ω × q = 0
        assert!((xi.v + xi.w.cross(q)).length() < 1e-15);
    }
}
