#![doc = include_str!("../README.md")]

pub mod dense;
pub mod finite;
pub mod inertia;
pub mod mat6;
pub mod se3;
pub mod so3;
#[cfg(feature = "proptest-support")]
pub mod strategies;
#[cfg(feature = "proptest-support")]
pub mod testing;
pub mod trig;
pub mod twist;

pub use inertia::{InertiaError, SpatialInertia};
pub use mat6::{Mat6, Vec6};
pub use se3::Se3;
pub use twist::{Twist, Wrench};

/// The skew-symmetric 3×3 matrix ŵ with ŵ x = w × x.
#[inline]
#[must_use]
pub fn hat(w: glam::DVec3) -> glam::DMat3 {
    glam::DMat3::from_cols(
        glam::DVec3::new(0.0, w.z, -w.y),
        glam::DVec3::new(-w.z, 0.0, w.x),
        glam::DVec3::new(w.y, -w.x, 0.0),
    )
}

/// The vee operator ∨, inverse of [`hat`]: reads w from the skew part of `m` (averaging both halves).
#[inline]
#[must_use]
pub fn vee(m: glam::DMat3) -> glam::DVec3 {
    glam::DVec3::new(
        0.5 * (m.y_axis.z - m.z_axis.y),
        0.5 * (m.z_axis.x - m.x_axis.z),
        0.5 * (m.x_axis.y - m.y_axis.x),
    )
}
