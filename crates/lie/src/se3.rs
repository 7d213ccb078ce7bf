//! The special Euclidean group SE(3): rigid transforms g = [R p; 0 1], their composition,
//! adjoint action on twists and wrenches, and the exponential and logarithm maps.

use crate::{Mat6, Twist, Wrench, hat, so3};
use glam::{DMat3, DVec3};
use serde::{Deserialize, Serialize};
use std::ops::Mul;

/// A rigid transform g = [R p; 0 1]. Name values by both frames: `world_from_link`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Se3 {
    /// Rotation R.
    pub rotation: DMat3,
    /// Translation p.
    pub translation: DVec3,
}

impl Default for Se3 {
    fn default() -> Self {
        Self::IDENTITY
    }
}

impl Se3 {
    /// The identity transform.
    pub const IDENTITY: Self = Self {
        rotation: DMat3::IDENTITY,
        translation: DVec3::ZERO,
    };

    /// A transform from its rotation and translation.
    #[inline]
    #[must_use]
    pub const fn from_rotation_translation(rotation: DMat3, translation: DVec3) -> Self {
        Self {
            rotation,
            translation,
        }
    }

    /// A pure translation.
    #[inline]
    #[must_use]
    pub const fn from_translation(translation: DVec3) -> Self {
        Self {
            rotation: DMat3::IDENTITY,
            translation,
        }
    }

    /// A pure rotation.
    #[inline]
    #[must_use]
    pub const fn from_rotation(rotation: DMat3) -> Self {
        Self {
            rotation,
            translation: DVec3::ZERO,
        }
    }

    /// g⁻¹ = [Rᵀ, −Rᵀp; 0, 1].
    #[inline]
    #[must_use]
    pub fn inverse(&self) -> Self {
        let rt = self.rotation.transpose();
        Self {
            rotation: rt,
            translation: -(rt * self.translation),
        }
    }

    /// g x = R x + p for a point x.
    #[inline]
    #[must_use]
    pub fn transform_point(&self, x: DVec3) -> DVec3 {
        self.rotation * x + self.translation
    }

    /// R x for a free vector x.
    #[inline]
    #[must_use]
    pub fn transform_vector(&self, x: DVec3) -> DVec3 {
        self.rotation * x
    }

    /// g⁻¹ x = Rᵀ(x − p) for a point x.
    #[inline]
    #[must_use]
    pub fn inverse_transform_point(&self, x: DVec3) -> DVec3 {
        self.rotation.transpose() * (x - self.translation)
    }

    /// Ad_g ξ = (R v + p × R ω, R ω): a twist given in the frame `b` of g = a_from_b, expressed in `a`.
    #[inline]
    #[must_use]
    pub fn adjoint_act(&self, xi: &Twist) -> Twist {
        let w = self.rotation * xi.w;
        Twist {
            v: self.rotation * xi.v + self.translation.cross(w),
            w,
        }
    }

    /// Ad_{g⁻¹} ξ = (Rᵀ(v − p × ω), Rᵀ ω): the inverse of [`Se3::adjoint_act`].
    #[inline]
    #[must_use]
    pub fn adjoint_inverse_act(&self, xi: &Twist) -> Twist {
        let rt = self.rotation.transpose();
        Twist {
            v: rt * (xi.v - self.translation.cross(xi.w)),
            w: rt * xi.w,
        }
    }

    /// Frame change of a wrench, Ad_{g⁻¹}ᵀ F = (R f, p × R f + R τ): a wrench given in `b`
    /// (g = a_from_b) expressed in `a`, so that ⟨g·F, Ad_g ξ⟩ = ⟨F, ξ⟩.
    #[inline]
    #[must_use]
    pub fn act_wrench(&self, f: &Wrench) -> Wrench {
        let force = self.rotation * f.f;
        Wrench {
            f: force,
            t: self.rotation * f.t + self.translation.cross(force),
        }
    }

    /// Coadjoint Ad*_g F = Ad_gᵀ F = (Rᵀ f, Rᵀ(τ − p × f)); the inverse of [`Se3::act_wrench`].
    #[inline]
    #[must_use]
    pub fn coadjoint(&self, f: &Wrench) -> Wrench {
        let rt = self.rotation.transpose();
        Wrench {
            f: rt * f.f,
            t: rt * (f.t - self.translation.cross(f.f)),
        }
    }

    /// The 6×6 adjoint matrix Ad_g = [[R, p̂R], [0, R]] (twists linear first).
    #[must_use]
    pub fn adjoint_matrix(&self) -> Mat6 {
        let r = self.rotation;
        Mat6::from_blocks(r, hat(self.translation) * r, DMat3::ZERO, r)
    }

    /// The 6×6 matrix Ad_{g⁻¹} = [[Rᵀ, −Rᵀp̂], [0, Rᵀ]].
    #[must_use]
    pub fn adjoint_inverse_matrix(&self) -> Mat6 {
        let rt = self.rotation.transpose();
        Mat6::from_blocks(rt, -(rt * hat(self.translation)), DMat3::ZERO, rt)
    }

    /// exp(ξ̂) for a twist ξ = (v, ω) of any magnitude (exact series near ω = 0).
    #[must_use]
    pub fn exp(xi: &Twist) -> Self {
        Self {
            rotation: so3::exp(xi.w),
            translation: so3::left_jacobian(xi.w) * xi.v,
        }
    }

    /// log(g)^∨: the twist ξ with exp(ξ̂) = g and ‖ω‖ ∈ [0, π].
    #[must_use]
    pub fn log(&self) -> Twist {
        let w = so3::log(self.rotation);
        Twist {
            v: so3::left_jacobian_inverse(w) * self.translation,
            w,
        }
    }

    /// The 4×4 homogeneous matrix, row-major.
    #[must_use]
    pub fn to_homogeneous(&self) -> [[f64; 4]; 4] {
        let r = self.rotation;
        let p = self.translation;
        [
            [r.x_axis.x, r.y_axis.x, r.z_axis.x, p.x],
            [r.x_axis.y, r.y_axis.y, r.z_axis.y, p.y],
            [r.x_axis.z, r.y_axis.z, r.z_axis.z, p.z],
            [0.0, 0.0, 0.0, 1.0],
        ]
    }

    /// From a row-major homogeneous matrix (its last row is not checked).
    #[must_use]
    pub fn from_homogeneous(m: &[[f64; 4]; 4]) -> Self {
        Self {
            rotation: DMat3::from_cols(
                DVec3::new(m[0][0], m[1][0], m[2][0]),
                DVec3::new(m[0][1], m[1][1], m[2][1]),
                DVec3::new(m[0][2], m[1][2], m[2][2]),
            ),
            translation: DVec3::new(m[0][3], m[1][3], m[2][3]),
        }
    }

    /// Largest absolute difference between the entries of two transforms (tests, tolerances).
    #[must_use]
    pub fn max_abs_diff(&self, o: &Se3) -> f64 {
        let dr = (self.rotation - o.rotation).to_cols_array();
        let dp = (self.translation - o.translation).to_array();
        dr.iter().chain(dp.iter()).fold(0.0, |m, x| m.max(x.abs()))
    }

    /// Whether every entry is finite.
    #[must_use]
    pub fn is_finite(&self) -> bool {
        self.rotation.is_finite() && self.translation.is_finite()
    }
}

impl Mul for Se3 {
    type Output = Se3;
    /// Composition `a * b`: first `b`, then `a` (a_from_b * b_from_c = a_from_c).
    #[inline]
    fn mul(self, o: Se3) -> Se3 {
        Se3 {
            rotation: self.rotation * o.rotation,
            translation: self.rotation * o.translation + self.translation,
        }
    }
}

impl Mul<&Se3> for &Se3 {
    type Output = Se3;
    #[inline]
    fn mul(self, o: &Se3) -> Se3 {
        *self * *o
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn g() -> Se3 {
        Se3::from_rotation_translation(
            so3::exp(DVec3::new(0.3, -0.7, 1.1)),
            DVec3::new(0.5, -0.25, 2.0),
        )
    }

    #[test]
    fn inverse_composes_to_identity() {
        let g = g();
        assert!((g * g.inverse()).max_abs_diff(&Se3::IDENTITY) < 1e-15);
    }

    #[test]
    fn adjoint_matrix_agrees_with_action() {
        let g = g();
        let xi = Twist::new(DVec3::new(1.0, 2.0, -0.5), DVec3::new(-0.3, 0.4, 0.9));
        assert!((g.adjoint_matrix() * xi.to_vec6() - g.adjoint_act(&xi).to_vec6()).norm() < 1e-14);
        let back = g.adjoint_inverse_act(&g.adjoint_act(&xi));
        assert!((back - xi).norm() < 1e-14);
        let m = g.adjoint_matrix() * g.adjoint_inverse_matrix();
        assert!((m - Mat6::identity()).max_abs() < 1e-14);
        let f = Wrench::new(DVec3::new(0.2, -1.0, 3.0), DVec3::new(1.0, 0.5, -0.5));
        assert!(
            (g.adjoint_matrix().transpose() * f.to_vec6() - g.coadjoint(&f).to_vec6()).norm()
                < 1e-14
        );
        assert!((g.coadjoint(&g.act_wrench(&f)) - f).norm() < 1e-14);
    }

    #[test]
    fn exp_of_revolute_twist_rotates_about_its_axis() {
        let q = DVec3::new(0.0, 0.0, 0.18);
        let xi = Twist::revolute(DVec3::Y, q);
        let th = 0.7;
        let e = Se3::exp(&(xi * th));
        let x = DVec3::new(0.1, 0.2, 0.5);
        let expect = q + so3::exp_axis_angle(DVec3::Y, th) * (x - q);
        assert!((e.transform_point(x) - expect).length() < 1e-15);
    }

    #[test]
    fn homogeneous_round_trip() {
        let g = g();
        assert_eq!(Se3::from_homogeneous(&g.to_homogeneous()), g);
    }
}
