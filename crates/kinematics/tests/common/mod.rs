//! Helpers shared by the integration tests.
#![allow(dead_code)]

use modex_kinematics::Model;
use modex_kinematics::strategies::state_from_unit;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::PathBuf;

/// The workspace's fixtures folder.
pub fn fixtures() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures")
}

/// `count` seeded random in-limit states of `model`.
pub fn random_states(model: &Model, seed: u64, count: usize) -> Vec<Vec<f64>> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..count)
        .map(|_| {
            let u: Vec<f64> = (0..model.nq()).map(|_| rng.random::<f64>()).collect();
            state_from_unit(model, &u)
        })
        .collect()
}

/// Asserts |a − b| ≤ tol entrywise and explains the first failure with both values.
#[track_caller]
pub fn assert_close(what: &str, a: &[f64], b: &[f64], tol: f64) {
    assert_eq!(a.len(), b.len(), "{what}: lengths differ");
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        assert!(
            (x - y).abs() <= tol && x.is_finite() == y.is_finite(),
            "{what}[{i}]: {x:e} vs {y:e} (|diff| = {:e} > {tol:e})\n a = {a:?}\n b = {b:?}",
            (x - y).abs()
        );
    }
}
