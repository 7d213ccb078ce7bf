//! The rotation group SO(3): exponential (Rodrigues) and logarithm maps, accurate at θ = 0 and θ = π.
//!
//! The logarithm is computed from `atan2` of the skew and symmetric parts, never from `acos` of
//! the trace alone (which loses half the digits near 0 and near π) and never through glam's
//! quaternion axis-angle, which returns 0 below ~1e-8 rad.

use crate::{hat, vee};
use glam::{DMat3, DVec3};

/// Rotation about the unit axis `axis` by `angle` (Rodrigues: I + sin θ ω̂ + (1 − cos θ) ω̂²).
#[inline]
#[must_use]
pub fn exp_axis_angle(axis: DVec3, angle: f64) -> DMat3 {
    let (s, c) = angle.sin_cos();
    let k = hat(axis);
    DMat3::IDENTITY + k * s + (k * k) * (1.0 - c)
}

/// exp(ŵ): rotation by the angle ‖w‖ about w/‖w‖ (exact series near ‖w‖ = 0).
#[must_use]
pub fn exp(w: DVec3) -> DMat3 {
    let t2 = w.length_squared();
    let t = t2.sqrt();
    // a = sin t / t, b = (1 − cos t)/t²; Taylor series below 1e-4 where cancellation starts.
    let (a, b) = if t < 1e-4 {
        (
            1.0 - t2 / 6.0 + t2 * t2 / 120.0,
            0.5 - t2 / 24.0 + t2 * t2 / 720.0,
        )
    } else {
        let h = (0.5 * t).sin();
        (t.sin() / t, 2.0 * h * h / t2)
    };
    let k = hat(w);
    DMat3::IDENTITY + k * a + (k * k) * b
}

/// log(R)^∨: the rotation vector w with exp(ŵ) = R and ‖w‖ ∈ [0, π].
///
/// At exactly θ = π both ±w are logarithms; the one returned has its largest component
/// positive. The input should be a rotation matrix; it is not re-orthonormalised.
#[must_use]
pub fn log(r: DMat3) -> DVec3 {
    let sin_axis = vee(r); // = sin θ · ω
    let s = sin_axis.length();
    let c = 0.5 * (r.x_axis.x + r.y_axis.y + r.z_axis.z - 1.0);
    let theta = s.atan2(c);
    if theta < 1e-4 {
        // θ/sin θ = 1 + θ²/6 + 7θ⁴/360 …; s ≈ θ here so use s in the series.
        let s2 = s * s;
        return sin_axis * (1.0 + s2 / 6.0 + 7.0 * s2 * s2 / 360.0);
    }
    if c > -0.5 {
        // Away from π the skew part determines the axis to full precision.
        return sin_axis * (theta / s);
    }
    // Near π: ωωᵀ = ((R + Rᵀ)/2 − cos θ I)/(1 − cos θ); take the best-conditioned column.
    let sym = (r + r.transpose()) * 0.5;
    let one_minus_c = 1.0 - c;
    let d = DVec3::new(sym.x_axis.x, sym.y_axis.y, sym.z_axis.z);
    let (col, idx) = if d.x >= d.y && d.x >= d.z {
        (sym.x_axis, 0)
    } else if d.y >= d.z {
        (sym.y_axis, 1)
    } else {
        (sym.z_axis, 2)
    };
    let mut col = col;
    match idx {
        0 => col.x -= c,
        1 => col.y -= c,
        _ => col.z -= c,
    }
    // col = (1 − cos θ) ω ω_idx; normalise to get ±ω.
    let mut axis = col / one_minus_c;
    let norm = axis.length();
    axis /= norm;
    // Fix the sign with the skew part when it carries information (θ < π).
    let dot = axis.dot(sin_axis);
    if dot < 0.0 || (dot == 0.0 && axis.to_array()[axis.abs().max_position()] < 0.0) {
        axis = -axis;
    }
    axis * theta
}

/// Right Jacobian-like "V" matrix of SE(3): V(w) = I + (1 − cos t)/t² ŵ + (t − sin t)/t³ ŵ², t = ‖w‖.
#[must_use]
pub fn left_jacobian(w: DVec3) -> DMat3 {
    let t2 = w.length_squared();
    let t = t2.sqrt();
    let (b, c) = if t < 1e-4 {
        (
            0.5 - t2 / 24.0 + t2 * t2 / 720.0,
            1.0 / 6.0 - t2 / 120.0 + t2 * t2 / 5040.0,
        )
    } else {
        // 1 − cos t = 2 sin²(t/2) avoids cancellation for small t.
        let h = (0.5 * t).sin();
        (2.0 * h * h / t2, (t - t.sin()) / (t2 * t))
    };
    let k = hat(w);
    DMat3::IDENTITY + k * b + (k * k) * c
}

/// Inverse of [`left_jacobian`]: V⁻¹(w) = I − ½ŵ + (1/t²)(1 − t sin t / (2(1 − cos t))) ŵ².
#[must_use]
pub fn left_jacobian_inverse(w: DVec3) -> DMat3 {
    let t2 = w.length_squared();
    let t = t2.sqrt();
    let e = if t < 1e-4 {
        1.0 / 12.0 + t2 / 720.0 + t2 * t2 / 30240.0
    } else {
        // t sin t / (2(1 − cos t)) = (t/2) cot(t/2), free of the cancellation in 1 − cos t.
        let x = 0.5 * t;
        (1.0 - x * x.cos() / x.sin()) / t2
    };
    let k = hat(w);
    DMat3::IDENTITY - k * 0.5 + (k * k) * e
}

/// Rotation about x by `angle`.
#[inline]
#[must_use]
pub fn rot_x(angle: f64) -> DMat3 {
    DMat3::from_rotation_x(angle)
}

/// Rotation about y by `angle`.
#[inline]
#[must_use]
pub fn rot_y(angle: f64) -> DMat3 {
    DMat3::from_rotation_y(angle)
}

/// Rotation about z by `angle`.
#[inline]
#[must_use]
pub fn rot_z(angle: f64) -> DMat3 {
    DMat3::from_rotation_z(angle)
}

/// Geodesic distance between two rotations: ‖log(Aᵀ B)‖ (radians).
#[must_use]
pub fn angle_between(a: DMat3, b: DMat3) -> f64 {
    log(a.transpose() * b).length()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    fn close(a: DMat3, b: DMat3) -> f64 {
        (a - b)
            .to_cols_array()
            .iter()
            .map(|x| x.abs())
            .fold(0.0, f64::max)
    }

    #[test]
    fn log_at_small_angles_is_not_zero() {
        for &t in &[1e-12, 1e-9, 1e-8, 1e-7, 1e-5, 1e-3] {
            let w = DVec3::new(0.3, -0.5, 0.8).normalize() * t;
            let back = log(exp(w));
            assert!(
                (back - w).length() / t < 1e-14,
                "t = {t}: {back:?} vs {w:?}"
            );
        }
    }

    #[test]
    fn log_near_pi_recovers_axis() {
        for &d in &[0.0, 1e-12, 1e-8, 1e-4, 0.1] {
            for axis in [
                DVec3::X,
                DVec3::Y,
                DVec3::Z,
                DVec3::new(1.0, 2.0, -3.0).normalize(),
                DVec3::new(-1.0, 0.2, 0.1).normalize(),
            ] {
                let w = axis * (PI - d);
                let r = exp(w);
                let l = log(r);
                assert!(close(exp(l), r) < 1e-14, "d = {d}, axis = {axis:?}");
                if d > 0.0 {
                    assert!((l - w).length() < 1e-13, "d = {d}: {l:?} vs {w:?}");
                }
            }
        }
    }

    #[test]
    fn exp_matches_axis_angle() {
        let axis = DVec3::new(0.2, 0.4, -0.9).normalize();
        assert!(close(exp(axis * 1.3), exp_axis_angle(axis, 1.3)) < 1e-15);
        assert!(close(exp(axis * 1.3), DMat3::from_axis_angle(axis, 1.3)) < 1e-15);
    }

    #[test]
    fn left_jacobian_inverse_is_inverse() {
        for &t in &[0.0, 1e-6, 0.5, 2.0, PI - 1e-6] {
            let w = DVec3::new(0.6, -0.3, 0.2).normalize() * t;
            let p = left_jacobian(w) * left_jacobian_inverse(w);
            assert!(close(p, DMat3::IDENTITY) < 1e-9, "t = {t}");
        }
    }
}
