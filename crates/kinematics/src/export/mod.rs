//! Writers for the robot formats of the established libraries: URDF (Pinocchio, ROS) and MJCF
//! (MuJoCo). Both keep every parameter at full float precision.

mod mjcf;
mod urdf;

pub use mjcf::to_mjcf;
pub use urdf::to_urdf;

/// Shortest decimal text that parses back to exactly `x` (Rust's `{:?}` for f64).
pub(crate) fn num(x: f64) -> String {
    let s = format!("{x:?}");
    if s == "-0.0" { "0.0".into() } else { s }
}

pub(crate) fn v3(v: glam::DVec3) -> String {
    format!("{} {} {}", num(v.x), num(v.y), num(v.z))
}
