//! Timed task-space (tool) references: the desired tool pose and velocity at time t, what a
//! planner produces and the velocity-level redundancy resolver tracks. It lives here, below
//! both `modex-planner` and `modex-redundancy`, so that a planner's reference is handed to the
//! resolver as it is, with one conversion.
//!
//! Velocities are (ṗ_d, ω_d): the tool-tip linear velocity and the angular velocity, both in
//! world axes — the quantities the tip Jacobian maps q̇ to.

use crate::error::KinematicsError;
use modex_lie::{Se3, Twist};

/// The desired tool state at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskSample {
    /// Desired world_from_tool (p_d, R_d).
    pub pose: Se3,
    /// Desired (ṗ_d, ω_d) in world axes (m/s, rad/s).
    pub velocity: Twist,
}

impl TaskSample {
    /// A pose held still.
    #[must_use]
    pub fn hold(pose: Se3) -> Self {
        Self {
            pose,
            velocity: Twist::ZERO,
        }
    }

    /// Whether every entry is finite.
    #[must_use]
    pub fn is_finite(&self) -> bool {
        self.pose.is_finite() && self.velocity.is_finite()
    }

    /// Checks finiteness and that the rotation is orthonormal (to 1e-9 per entry).
    pub fn validate(&self) -> Result<(), KinematicsError> {
        if !self.is_finite() {
            return Err(KinematicsError::InvalidReference {
                problem: format!("a sample is not finite: {self:?}"),
            });
        }
        let r = self.pose.rotation;
        let e = (r.transpose() * r - glam::DMat3::IDENTITY)
            .to_cols_array()
            .iter()
            .fold(0.0_f64, |m, x| m.max(x.abs()));
        if e > 1e-9 || r.determinant() <= 0.0 {
            return Err(KinematicsError::InvalidReference {
                problem: format!(
                    "a sample's rotation is not orthonormal (max |RᵀR − I| = {e:e}, det = {})",
                    r.determinant()
                ),
            });
        }
        Ok(())
    }
}

/// A timed task-space reference on [0, duration()].
pub trait TaskReference {
    /// T (s): the reference is defined on [0, T].
    fn duration(&self) -> f64;
    /// The desired tool state at `t` ∈ [0, T].
    fn sample(&self, t: f64) -> TaskSample;
}
