//! The error type of modex-redundancy.

/// Everything that can go wrong in modex-redundancy. Invalid input is an error; an iteration
/// that does not converge is a status in its report, never an error.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RedundancyError {
    /// A kinematic input was invalid (sizes, finiteness, indices, obstacles).
    #[error(transparent)]
    Kinematics(modex_kinematics::KinematicsError),
    /// An input vector or matrix has the wrong size.
    #[error("{what} has {got} entries, expected {expected}")]
    DimensionMismatch {
        /// Which input.
        what: &'static str,
        /// The required size.
        expected: usize,
        /// The given size.
        got: usize,
    },
    /// An input value is NaN or infinite.
    #[error("{what}[{index}] = {value} is not finite")]
    NotFinite {
        /// Which input.
        what: &'static str,
        /// Position in the input (0 for scalars).
        index: usize,
        /// The value.
        value: f64,
    },
    /// A start configuration lies outside the joint limits.
    #[error("{what}[{index}] = {value} lies outside the joint limits [{lower}, {upper}]")]
    OutOfLimits {
        /// Which input.
        what: &'static str,
        /// Joint index.
        index: usize,
        /// The value.
        value: f64,
        /// Lower limit.
        lower: f64,
        /// Upper limit.
        upper: f64,
    },
    /// An IK target is invalid.
    #[error("IK target: {problem}")]
    InvalidTarget {
        /// What is wrong and what is allowed.
        problem: String,
    },
    /// An option or weight is outside its allowed range.
    #[error("option `{field}` = {value:?} is invalid: allowed {allowed}")]
    InvalidOption {
        /// Dotted name of the field, e.g. `weights.orientation_length_mm`.
        field: &'static str,
        /// The value given (full precision).
        value: f64,
        /// The allowed range.
        allowed: &'static str,
    },
    /// More rows were pushed into a least-squares system than it was created for.
    #[error("the least-squares system holds at most {capacity} rows; row {row} does not fit")]
    TooManyRows {
        /// Rows the system was sized for.
        capacity: usize,
        /// Index of the rejected row.
        row: usize,
    },
    /// A workspace was created for a scene with a different number of obstacles.
    #[error("the workspace was created for {expected} obstacles, the scene has {got}")]
    SceneMismatch {
        /// Obstacles at creation.
        expected: usize,
        /// Obstacles in the scene passed now.
        got: usize,
    },
    /// A task-space reference is invalid.
    #[error("task reference: {problem}")]
    InvalidReference {
        /// What is wrong and what is allowed.
        problem: String,
    },
}

impl From<modex_kinematics::KinematicsError> for RedundancyError {
    /// A bad task reference stays a reference error (the sample type lives in kinematics, the
    /// concept is the resolver's input); everything else is a kinematics error.
    fn from(e: modex_kinematics::KinematicsError) -> Self {
        match e {
            modex_kinematics::KinematicsError::InvalidReference { problem } => {
                Self::InvalidReference { problem }
            }
            e => Self::Kinematics(e),
        }
    }
}
