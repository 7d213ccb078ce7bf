//! Spatial inertia of a rigid body: mass, centre of mass and rotational inertia about it.

use crate::{Mat6, Se3, Twist, Wrench, hat};
use glam::{DMat3, DVec3};
use serde::{Deserialize, Serialize};

/// Why a set of inertial parameters is not physical.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum InertiaError {
    /// The mass is not a finite positive number.
    #[error("mass must be > 0 kg, got {mass:e}")]
    NonPositiveMass {
        /// The offending mass (kg).
        mass: f64,
    },
    /// A parameter is NaN or infinite.
    #[error("{what} must be finite")]
    NotFinite {
        /// Which parameter.
        what: &'static str,
    },
    /// The rotational inertia is not symmetric.
    #[error("rotational inertia must be symmetric (largest |I - I^T| = {asymmetry:e} kg m^2)")]
    NotSymmetric {
        /// Largest |I − Iᵀ| entry (kg·m²).
        asymmetry: f64,
    },
    /// The rotational inertia is not positive definite.
    #[error(
        "rotational inertia must be positive definite; its eigenvalues are {eigenvalues:?} kg m^2"
    )]
    NotPositiveDefinite {
        /// Its eigenvalues, ascending (kg·m²).
        eigenvalues: [f64; 3],
    },
    /// The principal moments violate the triangle inequality I_a + I_b ≥ I_c.
    #[error(
        "principal moments {principal_moments:?} kg m^2 violate the triangle inequality I1 + I2 >= I3"
    )]
    TriangleInequality {
        /// The principal moments, ascending (kg·m²).
        principal_moments: [f64; 3],
    },
}

/// Spatial inertia of a rigid body in some frame {i}: mass m, centre of mass c (in {i}) and
/// rotational inertia I_c about c (in {i}'s axes).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SpatialInertia {
    /// Mass m (kg).
    pub mass: f64,
    /// Centre of mass c in the body frame (m).
    pub com: DVec3,
    /// Rotational inertia I_c about the centre of mass, body-frame axes (kg·m²).
    pub inertia: DMat3,
}

impl SpatialInertia {
    /// The inertia of nothing (mass 0): the neutral element of [`SpatialInertia::add`].
    pub const ZERO: Self = Self {
        mass: 0.0,
        com: DVec3::ZERO,
        inertia: DMat3::ZERO,
    };

    /// Validated constructor: mass > 0, finite, I_c symmetric positive definite, triangle inequality.
    pub fn new(mass: f64, com: DVec3, inertia: DMat3) -> Result<Self, InertiaError> {
        let s = Self { mass, com, inertia };
        s.validate()?;
        Ok(s)
    }

    /// Uniform cuboid of side lengths `size` (x, y, z) whose centre is at `com`.
    #[must_use]
    pub fn cuboid(mass: f64, com: DVec3, size: DVec3) -> Self {
        let s2 = size * size;
        let k = mass / 12.0;
        Self {
            mass,
            com,
            inertia: DMat3::from_diagonal(DVec3::new(
                k * (s2.y + s2.z),
                k * (s2.x + s2.z),
                k * (s2.x + s2.y),
            )),
        }
    }

    /// Checks the physical-consistency conditions of [`SpatialInertia::new`].
    pub fn validate(&self) -> Result<(), InertiaError> {
        if !self.mass.is_finite() {
            return Err(InertiaError::NotFinite { what: "mass" });
        }
        if !(self.mass > 0.0) {
            return Err(InertiaError::NonPositiveMass { mass: self.mass });
        }
        if !self.com.is_finite() {
            return Err(InertiaError::NotFinite {
                what: "centre of mass",
            });
        }
        if !self.inertia.is_finite() {
            return Err(InertiaError::NotFinite {
                what: "rotational inertia",
            });
        }
        let i = self.inertia;
        let asym = (i - i.transpose())
            .to_cols_array()
            .iter()
            .fold(0.0_f64, |m, x| m.max(x.abs()));
        let scale = i
            .to_cols_array()
            .iter()
            .fold(0.0_f64, |m, x| m.max(x.abs()));
        if asym > 1e-12 * scale.max(f64::MIN_POSITIVE) {
            return Err(InertiaError::NotSymmetric { asymmetry: asym });
        }
        let ev = symmetric_eigenvalues(i);
        if !(ev[0] > 0.0) {
            return Err(InertiaError::NotPositiveDefinite { eigenvalues: ev });
        }
        if ev[0] + ev[1] < ev[2] * (1.0 - 1e-12) {
            return Err(InertiaError::TriangleInequality {
                principal_moments: ev,
            });
        }
        Ok(())
    }

    /// Rotational inertia about the frame origin: I_o = I_c − m ĉ².
    #[must_use]
    pub fn inertia_about_origin(&self) -> DMat3 {
        let c = hat(self.com);
        self.inertia - (c * c) * self.mass
    }

    /// The 6×6 matrix in (v, ω) ordering: [[m I, −m ĉ], [m ĉ, I_c − m ĉ²]] (dissertation eq. 34,
    /// reordered linear first).
    #[must_use]
    pub fn matrix(&self) -> Mat6 {
        let c = hat(self.com) * self.mass;
        Mat6::from_blocks(
            DMat3::IDENTITY * self.mass,
            -c,
            c,
            self.inertia_about_origin(),
        )
    }

    /// Momentum I ξ of the body moving with twist ξ (body frame): (m(v − c × ω), I_c ω + c × h_lin).
    #[inline]
    #[must_use]
    pub fn apply(&self, xi: &Twist) -> Wrench {
        let lin = (xi.v - self.com.cross(xi.w)) * self.mass;
        Wrench {
            f: lin,
            t: self.inertia * xi.w + self.com.cross(lin),
        }
    }

    /// Kinetic energy ½ ξᵀ I ξ.
    #[inline]
    #[must_use]
    pub fn kinetic_energy(&self, xi: &Twist) -> f64 {
        0.5 * self.apply(xi).dot(xi)
    }

    /// The same body expressed in frame `a`, given `a_from_b` with this inertia in `b`.
    #[must_use]
    pub fn transformed(&self, a_from_b: &Se3) -> Self {
        let r = a_from_b.rotation;
        Self {
            mass: self.mass,
            com: a_from_b.transform_point(self.com),
            inertia: r * self.inertia * r.transpose(),
        }
    }

    /// The composite inertia of two bodies expressed in the same frame.
    #[must_use]
    pub fn add(&self, o: &Self) -> Self {
        let m = self.mass + o.mass;
        if m == 0.0 {
            return Self::ZERO;
        }
        let com = (self.com * self.mass + o.com * o.mass) / m;
        let shift = |b: &Self| {
            let d = hat(b.com - com);
            b.inertia - (d * d) * b.mass
        };
        Self {
            mass: m,
            com,
            inertia: shift(self) + shift(o),
        }
    }
}

/// Eigenvalues of a symmetric 3×3 matrix, ascending (closed-form trigonometric method).
#[must_use]
pub fn symmetric_eigenvalues(a: DMat3) -> [f64; 3] {
    let (a11, a22, a33) = (a.x_axis.x, a.y_axis.y, a.z_axis.z);
    let (a12, a13, a23) = (a.y_axis.x, a.z_axis.x, a.z_axis.y);
    let p1 = a12 * a12 + a13 * a13 + a23 * a23;
    let q = (a11 + a22 + a33) / 3.0;
    if p1 <= 1e-30 * (a11 * a11 + a22 * a22 + a33 * a33) {
        let mut d = [a11, a22, a33];
        d.sort_by(f64::total_cmp);
        return d;
    }
    let p2 = (a11 - q).powi(2) + (a22 - q).powi(2) + (a33 - q).powi(2) + 2.0 * p1;
    let p = (p2 / 6.0).sqrt();
    let b = (a - DMat3::IDENTITY * q) * (1.0 / p);
    let r = (b.determinant() / 2.0).clamp(-1.0, 1.0);
    let phi = r.acos() / 3.0;
    let e1 = q + 2.0 * p * phi.cos();
    let e3 = q + 2.0 * p * (phi + 2.0 * std::f64::consts::PI / 3.0).cos();
    let e2 = 3.0 * q - e1 - e3;
    let mut e = [e1, e2, e3];
    e.sort_by(f64::total_cmp);
    e
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::so3;

    fn body() -> SpatialInertia {
        SpatialInertia::cuboid(
            0.3,
            DVec3::new(0.01, -0.02, 0.045),
            DVec3::new(0.04, 0.04, 0.09),
        )
    }

    #[test]
    fn matrix_agrees_with_apply() {
        let b = body();
        let xi = Twist::new(DVec3::new(0.1, 0.2, -0.3), DVec3::new(1.0, -2.0, 0.5));
        assert!((b.matrix() * xi.to_vec6() - b.apply(&xi).to_vec6()).norm() < 1e-15);
    }

    #[test]
    fn validation_names_the_fault() {
        assert!(body().validate().is_ok());
        let mut b = body();
        b.mass = -1.0;
        assert!(matches!(
            b.validate(),
            Err(InertiaError::NonPositiveMass { .. })
        ));
        let mut b = body();
        b.inertia = DMat3::from_diagonal(DVec3::new(1.0, 1.0, 3.0));
        assert!(matches!(
            b.validate(),
            Err(InertiaError::TriangleInequality { .. })
        ));
        let mut b = body();
        b.inertia = DMat3::from_diagonal(DVec3::new(1.0, -1.0, 1.0));
        assert!(matches!(
            b.validate(),
            Err(InertiaError::NotPositiveDefinite { .. })
        ));
    }

    #[test]
    fn eigenvalues_of_rotated_diagonal() {
        let r = so3::exp(DVec3::new(0.4, 1.0, -0.3));
        let m = r * DMat3::from_diagonal(DVec3::new(3.0, 1.0, 2.0)) * r.transpose();
        let e = symmetric_eigenvalues(m);
        for (a, b) in e.iter().zip([1.0, 2.0, 3.0]) {
            assert!((a - b).abs() < 1e-13);
        }
    }

    #[test]
    fn composite_inertia_is_additive_in_matrix_form() {
        let a = body();
        let b = SpatialInertia::cuboid(
            0.2,
            DVec3::new(0.0, 0.03, 0.1),
            DVec3::new(0.02, 0.05, 0.04),
        );
        let s = a.add(&b);
        assert!((s.matrix() - (a.matrix() + b.matrix())).max_abs() < 1e-15);
    }
}

/// A spatial inertia in origin form: mass m, first moment h = m c and rotational inertia
/// Ī = I_c − m ĉ² about the frame origin. The form the recursive algorithms add and move
/// between frames (no division by the mass, so composites of any bodies stay exact).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct OriginInertia {
    /// Mass m (kg).
    pub mass: f64,
    /// First moment of mass h = m c (kg·m).
    pub first_moment: DVec3,
    /// Rotational inertia about the frame origin Ī (kg·m²).
    pub inertia: DMat3,
}

impl From<&SpatialInertia> for OriginInertia {
    fn from(s: &SpatialInertia) -> Self {
        Self {
            mass: s.mass,
            first_moment: s.com * s.mass,
            inertia: s.inertia_about_origin(),
        }
    }
}

impl OriginInertia {
    /// Momentum I ξ = (m v − h × ω, Ī ω + h × v).
    #[inline]
    #[must_use]
    pub fn apply(&self, xi: &Twist) -> Wrench {
        Wrench {
            f: xi.v * self.mass - self.first_moment.cross(xi.w),
            t: self.inertia * xi.w + self.first_moment.cross(xi.v),
        }
    }

    /// The same inertia expressed in frame `a`, given `a_from_b` with this inertia in `b`:
    /// h' = R h + m p, Ī' = R Ī Rᵀ − (ĥ_r p̂ + p̂ ĥ_r) − m p̂², h_r = R h.
    #[inline]
    #[must_use]
    pub fn transformed(&self, a_from_b: &Se3) -> Self {
        let r = a_from_b.rotation;
        let p = a_from_b.translation;
        let hr = r * self.first_moment;
        // ĥp̂ + p̂ĥ = p hᵀ + h pᵀ − 2(h·p) I and p̂² = p pᵀ − |p|² I, so everything but R Ī Rᵀ
        // is a symmetric rank-2 update plus a multiple of the identity.
        let m = self.mass;
        let diag = 2.0 * hr.dot(p) + m * p.length_squared();
        let w = hr + p * (0.5 * m); // p hᵀ + h pᵀ + m p pᵀ = p wᵀ + w pᵀ
        let ri = r * self.inertia;
        let rot = DMat3::from_cols(ri * r.row(0), ri * r.row(1), ri * r.row(2));
        let col = |c: DVec3, pc: f64, wc: f64, e: DVec3| c - p * wc - w * pc + e * diag;
        Self {
            mass: m,
            first_moment: hr + p * m,
            inertia: DMat3::from_cols(
                col(rot.x_axis, p.x, w.x, DVec3::X),
                col(rot.y_axis, p.y, w.y, DVec3::Y),
                col(rot.z_axis, p.z, w.z, DVec3::Z),
            ),
        }
    }

    /// Sum of two inertias expressed in the same frame.
    #[inline]
    #[must_use]
    pub fn add(&self, o: &Self) -> Self {
        Self {
            mass: self.mass + o.mass,
            first_moment: self.first_moment + o.first_moment,
            inertia: self.inertia + o.inertia,
        }
    }

    /// The 6×6 matrix [[m I, −ĥ], [ĥ, Ī]] in (v, ω) ordering.
    #[must_use]
    pub fn matrix(&self) -> Mat6 {
        let h = hat(self.first_moment);
        Mat6::from_blocks(DMat3::IDENTITY * self.mass, -h, h, self.inertia)
    }
}
