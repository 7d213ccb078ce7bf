//! States shared by the unit tests that compare two builds or two code paths.

use modex_kinematics::Model;
use modex_kinematics::module::defaults;

/// The robots of the build comparisons: the dissertation's 7-DOF arm and a 31-joint chain.
pub(crate) fn robots() -> Vec<Model> {
    [defaults::dissertation_7dof(), defaults::hyper_chain(10)]
        .iter()
        .map(|d| Model::from_description(d).expect("a default robot"))
        .collect()
}

/// A deterministic n-vector for state `k`: sin(c·(i + 7k)), so every joint and state differs.
pub(crate) fn wave(n: usize, c: f64, k: usize) -> Vec<f64> {
    (0..n).map(|i| (c * (i + 7 * k) as f64).sin()).collect()
}
