//! Singularities (dissertation eq. 23 and Table 2, corrected in SPEC §2.4): the rank of a
//! Jacobian by SVD with a stated tolerance, and the complete singular set of the 7-DOF robot.

use crate::error::KinematicsError;
use faer::Mat;
use modex_lie::Twist;

/// Relative tolerance of [`rank`]: singular values below `RANK_TOLERANCE · σ_max` count as zero
/// (SPEC E4).
pub const RANK_TOLERANCE: f64 = 1e-9;

/// Singular values of a 6×n Jacobian, descending.
pub fn singular_values(jacobian: &[Twist]) -> Result<Vec<f64>, KinematicsError> {
    let m = Mat::<f64>::from_fn(6, jacobian.len(), |r, c| jacobian[c].to_vec6()[r]);
    m.singular_values()
        .map_err(|_| KinematicsError::InvalidDescription {
            key: "jacobian".into(),
            value: "(not finite)".into(),
            problem: "the SVD did not converge".into(),
        })
}

/// Rank of a 6×n Jacobian: the number of singular values above `rel_tol · σ_max`.
pub fn rank(jacobian: &[Twist], rel_tol: f64) -> Result<usize, KinematicsError> {
    let sv = singular_values(jacobian)?;
    let smax = sv.first().copied().unwrap_or(0.0);
    Ok(sv.iter().filter(|s| **s > rel_tol * smax).count())
}

/// Which branch of the 7-DOF singular set a configuration is on (SPEC §2.4).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum SingularBranch {
    /// S1: sin θ₃ = 0 — the first pitch is straight; ξ′₁ ≡ ξ′₄ and ξ′₂ ≡ ξ′₅ (rank 5).
    FirstPitchStraight,
    /// S2: sin θ₅ = 0 and cos θ₆ = −l₆/B — outside the ±45° pitch limits.
    WristAligned,
}

/// The branch of S1 ∪ S2 that the configuration `q` of the 7-DOF robot with segment lengths
/// `l` lies on, within `tol` (on sin θ₃, sin θ₅ and cos θ₆ + l₆/B), or `None`. Rank is
/// independent of q₁, θ₂ and θ₇.
#[must_use]
pub fn seven_dof_singular_branch(l: &[f64; 7], q: &[f64; 7], tol: f64) -> Option<SingularBranch> {
    let b = l[2] + l[3] + l[4] + q[3];
    if q[2].sin().abs() <= tol {
        Some(SingularBranch::FirstPitchStraight)
    } else if q[4].sin().abs() <= tol && (q[5].cos() + l[5] / b).abs() <= tol {
        Some(SingularBranch::WristAligned)
    } else {
        None
    }
}
