//! The main task of SPEC §2.6: the 6-D tool pose X = (p_t, R) with J_x = J_t, or the tool
//! position alone (3 rows), with the closed-loop (CLIK) correction
//! Ẋ_cmd = [ṗ_d + K_p(p_d − p_t); ω_d + K_o log(R_d Rᵀ)^∨].

use crate::error::RedundancyError;
use crate::wdls::Wdls;
use crate::weights::SiWeights;
use glam::DVec3;
use modex_lie::{Se3, Twist, so3};
use serde::{Deserialize, Serialize};

/// Which main task the resolver tracks.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MainTask {
    /// Tool-tip position and orientation: 6 rows of J_t (m = 6).
    #[default]
    Pose,
    /// Tool-tip position only: the 3 linear rows of J_t.
    Position,
}

impl MainTask {
    /// Rows this task adds to the least-squares system.
    #[must_use]
    pub fn rows(self) -> usize {
        match self {
            MainTask::Pose => 6,
            MainTask::Position => 3,
        }
    }
}

/// CLIK gains (SPEC §2.6 defaults K_p = K_o = 20 s⁻¹).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ClikGains {
    /// K_p (s⁻¹): position-error feedback.
    pub position: f64,
    /// K_o (s⁻¹): orientation-error feedback.
    pub orientation: f64,
}

impl Default for ClikGains {
    fn default() -> Self {
        Self {
            position: 20.0,
            orientation: 20.0,
        }
    }
}

impl ClikGains {
    pub(crate) fn validate(&self) -> Result<(), RedundancyError> {
        for (field, value) in [
            ("gains.position", self.position),
            ("gains.orientation", self.orientation),
        ] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(RedundancyError::InvalidOption {
                    field,
                    value,
                    allowed: "finite and ≥ 0 s⁻¹",
                });
            }
        }
        Ok(())
    }
}

/// Main-task error e = (p_d − p_t, log(R_d Rᵀ)^∨), both in world axes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PoseError {
    /// p_d − p_t (m).
    pub position: DVec3,
    /// log(R_d Rᵀ)^∨ (rad): the rotation vector taking the actual orientation to the desired one.
    pub orientation: DVec3,
}

impl PoseError {
    /// The error of `actual` with respect to `desired` (both world_from_tool).
    #[must_use]
    pub fn between(desired: &Se3, actual: &Se3) -> Self {
        Self {
            position: desired.translation - actual.translation,
            orientation: so3::log(desired.rotation * actual.rotation.transpose()),
        }
    }
}

/// Pushes the main-task rows √W_x J_t θ̇ = √W_x Ẋ_cmd, taking J_t's columns and the
/// commanded task velocity `command` = (ṗ, ω).
pub(crate) fn push_main_task(
    wdls: &mut Wdls,
    task: MainTask,
    jacobian_tip: &[Twist],
    command: &Twist,
    weights: &SiWeights,
) -> Result<(), RedundancyError> {
    let n = jacobian_tip.len();
    let (v, w) = (command.v, command.w);
    let (wp, wo) = (weights.position, weights.orientation);
    match task {
        MainTask::Pose => wdls.push_rows_with(
            [v.x, v.y, v.z, w.x, w.y, w.z],
            [wp, wp, wp, wo, wo, wo],
            |block| {
                for (j, c) in jacobian_tip.iter().enumerate() {
                    block[j] = c.v.x;
                    block[n + j] = c.v.y;
                    block[2 * n + j] = c.v.z;
                    block[3 * n + j] = c.w.x;
                    block[4 * n + j] = c.w.y;
                    block[5 * n + j] = c.w.z;
                }
            },
        ),
        MainTask::Position => wdls.push_rows_with([v.x, v.y, v.z], [wp, wp, wp], |block| {
            for (j, c) in jacobian_tip.iter().enumerate() {
                block[j] = c.v.x;
                block[n + j] = c.v.y;
                block[2 * n + j] = c.v.z;
            }
        }),
    }
}
