//! proptest strategies for the types of this crate (enabled by the `proptest-support` feature).

use crate::{Se3, SpatialInertia, Twist, Wrench, so3};
use glam::{DMat3, DVec3};
use proptest::prelude::*;

/// A vector with coordinates in [−r, r].
pub fn vec3(r: f64) -> impl Strategy<Value = DVec3> {
    (-r..=r, -r..=r, -r..=r).prop_map(|(x, y, z)| DVec3::new(x, y, z))
}

/// A unit vector (rejection-free: normalised Gaussian-like cube sample away from 0).
pub fn unit_vec3() -> impl Strategy<Value = DVec3> {
    vec3(1.0)
        .prop_filter("non-degenerate", |v| v.length() > 1e-3)
        .prop_map(|v| v.normalize())
}

/// A rotation: axis × angle with the angle in [0, π], including the edge cases 0, 1e-8,
/// π − 1e-8 and π.
pub fn rotation() -> impl Strategy<Value = DMat3> {
    let angle = prop_oneof![
        4 => 0.0..=std::f64::consts::PI,
        1 => Just(0.0),
        1 => Just(1e-8),
        1 => Just(std::f64::consts::PI - 1e-8),
        1 => Just(std::f64::consts::PI),
    ];
    let axis = prop_oneof![
        4 => unit_vec3(),
        1 => Just(DVec3::X),
        1 => Just(DVec3::Y),
        1 => Just(DVec3::Z),
        1 => Just(-DVec3::Z),
    ];
    (axis, angle).prop_map(|(a, t)| so3::exp_axis_angle(a, t))
}

/// A rigid transform with translation in [−2, 2]³ m.
pub fn se3() -> impl Strategy<Value = Se3> {
    (rotation(), vec3(2.0)).prop_map(|(r, p)| Se3::from_rotation_translation(r, p))
}

/// A twist with coordinates in [−3, 3].
pub fn twist() -> impl Strategy<Value = Twist> {
    (vec3(3.0), vec3(3.0)).prop_map(|(v, w)| Twist::new(v, w))
}

/// A wrench with coordinates in [−10, 10].
pub fn wrench() -> impl Strategy<Value = Wrench> {
    (vec3(10.0), vec3(10.0)).prop_map(|(f, t)| Wrench::new(f, t))
}

/// A physically valid spatial inertia: positive mass, principal moments satisfying the
/// triangle inequality, arbitrary principal axes, CoM within 0.2 m of the origin.
pub fn spatial_inertia() -> impl Strategy<Value = SpatialInertia> {
    (
        0.01..5.0_f64,
        vec3(0.2),
        rotation(),
        0.05..1.0_f64,
        0.05..1.0_f64,
        0.05..1.0_f64,
        1e-4..1e-1_f64,
    )
        .prop_map(|(m, c, r, a, b, d, scale)| {
            // Second moments Σ = diag(a, b, d) ≥ 0 give principal inertias Jx = b + d etc.,
            // which always satisfy the triangle inequality.
            let j = DVec3::new(b + d, a + d, a + b) * scale;
            SpatialInertia {
                mass: m,
                com: c,
                inertia: r * DMat3::from_diagonal(j) * r.transpose(),
            }
        })
}
