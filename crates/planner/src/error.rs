//! The error type of modex-planner.

use modex_kinematics::KinematicsError;

/// A scenario (or mission) file that could not be read, parsed or validated: the located error
/// of every modex input file (`modex_kinematics::error::LocatedError`).
pub type ScenarioFileError = modex_kinematics::error::LocatedError;

/// Everything that can go wrong in modex-planner. Every variant names what was wrong, the value
/// and what is allowed. Not reaching the goal is not an error: planners return a report with a
/// status.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PlannerError {
    /// A kinematic input was invalid (sizes, finiteness, indices, obstacle geometry).
    #[error(transparent)]
    Kinematics(#[from] KinematicsError),
    /// A numeric option or input is outside its allowed range.
    #[error("`{name}` = {value:?}: must be {allowed}")]
    InvalidParameter {
        /// The option or input, e.g. `PlannerOptions::dt`.
        name: &'static str,
        /// The offending value (full precision).
        value: f64,
        /// The allowed range, e.g. "finite and > 0 s".
        allowed: &'static str,
    },
    /// A joint-space configuration handed to a planner violates the model's limits.
    #[error("{which} configuration: q[{joint}] = {value:?} is outside [{lower:?}, {upper:?}]")]
    OutsideJointLimits {
        /// `start` or `goal`.
        which: &'static str,
        /// The joint index.
        joint: usize,
        /// The value.
        value: f64,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
    /// A start or goal configuration of a joint-space planner is in collision.
    #[error(
        "{which} configuration collides: capsule `{capsule}` is {clearance:?} m from obstacle `{obstacle}`, at least {required:?} m required"
    )]
    ConfigurationInCollision {
        /// `start` or `goal`.
        which: &'static str,
        /// The capsule's name.
        capsule: String,
        /// The obstacle's name.
        obstacle: String,
        /// The capsule–obstacle distance (m; negative when overlapping).
        clearance: f64,
        /// The required clearance (m).
        required: f64,
    },
    /// A scenario file could not be read, parsed or validated.
    #[error(transparent)]
    ScenarioFile(#[from] Box<ScenarioFileError>),
}
