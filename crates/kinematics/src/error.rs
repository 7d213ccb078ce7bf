//! The error type of modex-kinematics.

/// Everything that can go wrong in modex-kinematics. Every variant names what was wrong, the
/// value and what is allowed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum KinematicsError {
    /// An input vector has the wrong length.
    #[error("{what} has {got} entries, expected {expected}")]
    DimensionMismatch {
        /// Which input.
        what: &'static str,
        /// The required length.
        expected: usize,
        /// The given length.
        got: usize,
    },
    /// An input value is NaN or infinite.
    #[error("{what}[{index}] = {value} is not finite")]
    NotFinite {
        /// Which input.
        what: &'static str,
        /// Position in the input.
        index: usize,
        /// The value.
        value: f64,
    },
    /// An index (body, joint, capsule) is out of range.
    #[error("{what} index {index} is out of range (the model has {len})")]
    IndexOutOfRange {
        /// Which kind of index.
        what: &'static str,
        /// The index given.
        index: usize,
        /// The number of items.
        len: usize,
    },
    /// A robot description is not physical or not plausible.
    #[error("`{key}` = {value}: {problem}")]
    InvalidDescription {
        /// Dotted path of the offending key, e.g. `modules[1].pitch.mass`.
        key: String,
        /// The offending value as written (full precision).
        value: String,
        /// What is wrong and what is allowed.
        problem: String,
    },
    /// A robot file could not be read or is invalid.
    #[error(transparent)]
    RobotFile(#[from] Box<crate::robot_file::RobotFileError>),
    /// A mesh or point cloud file could not be read or is malformed.
    #[error(transparent)]
    SceneFile(#[from] Box<crate::scene_data::SceneFileError>),
    /// A scene description is invalid.
    #[error("obstacle `{name}`: {problem}")]
    InvalidObstacle {
        /// The obstacle's name.
        name: String,
        /// What is wrong.
        problem: String,
    },
    /// A timed tool reference is not finite or not a pose.
    #[error("invalid tool reference: {problem}")]
    InvalidReference {
        /// What is wrong.
        problem: String,
    },
}
