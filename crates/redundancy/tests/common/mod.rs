//! Helpers shared by the integration tests.

// Test helpers abort on a setup error; there is no caller to hand it to.
#![allow(clippy::unwrap_used)]
#![allow(dead_code)]

use glam::{DMat3, DVec3};
use modex_kinematics::Model;
use modex_lie::Se3;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Configuration `item` of the seeded stream: uniform in the joint ranges (continuous joints
/// in [−π, π)), drawn from `ChaCha8Rng::seed_from_u64(seed)` on stream `item`, so it depends
/// on the item only.
pub fn random_q(model: &Model, seed: u64, item: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(item);
    let u: Vec<f64> = (0..model.nq()).map(|_| rng.random::<f64>()).collect();
    model.configuration_from_unit(&u)
}

/// A unit vector and a scalar in [0, 1) from the seeded stream `item`.
pub fn random_direction(seed: u64, item: u64) -> (DVec3, f64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(item);
    loop {
        let v = DVec3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        let l = v.length();
        if l > 1e-3 && l <= 1.0 {
            return (v / l, rng.random::<f64>());
        }
    }
}

/// Fixed-axis roll–pitch–yaw, R = R_z(yaw) R_y(pitch) R_x(roll) (SPEC Q20).
pub fn rpy(roll: f64, pitch: f64, yaw: f64) -> DMat3 {
    DMat3::from_rotation_z(yaw) * DMat3::from_rotation_y(pitch) * DMat3::from_rotation_x(roll)
}

/// SPEC E9 start pose (0, 0, 400 mm, 0, 0, 0): the home tool pose, q₀ = 0.
pub fn e9_start() -> Se3 {
    Se3::from_translation(DVec3::new(0.0, 0.0, 0.400))
}

/// SPEC E9 goal pose (40 mm, 50 mm, 450 mm, 0.2, 0.4, 0.25 rad), fixed-axis RPY.
pub fn e9_goal() -> Se3 {
    Se3::from_rotation_translation(rpy(0.2, 0.4, 0.25), DVec3::new(0.040, 0.050, 0.450))
}

/// SPEC E9 obstacle O2: sphere, centre (32.8, 47.8, 305.6) mm, radius 8 mm.
pub const E9_O2_CENTRE: DVec3 = DVec3::new(0.0328, 0.0478, 0.3056);
/// Radius of O2 (m).
pub const E9_O2_RADIUS: f64 = 0.008;

/// Asserts |a − b| ≤ tol entrywise and explains the first failure with both values.
#[track_caller]
pub fn assert_close(what: &str, a: &[f64], b: &[f64], tol: f64) {
    assert_eq!(a.len(), b.len(), "{what}: lengths differ");
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= tol && x.is_finite() && y.is_finite(),
            "{what}[{i}]: {x:e} vs {y:e} (|diff| = {:e} > {tol:e})\n a = {a:?}\n b = {b:?}",
            (x - y).abs()
        );
    }
}

/// Percentile p ∈ [0, 1] of `v` (sorted copy, nearest rank).
pub fn percentile(v: &[f64], p: f64) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    if s.is_empty() {
        return f64::NAN;
    }
    s[((s.len() - 1) as f64 * p).round() as usize]
}
