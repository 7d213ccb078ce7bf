//! The error type of modex-control.

/// Everything that can go wrong in modex-control. Every variant names what was wrong, the value
/// and what is allowed. Non-convergence of a closed loop is not an error: a diverging run shows
/// up in the logged outputs (and, for non-finite torques, as [`ControlError::NotFinite`]).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ControlError {
    /// A controller or monitor parameter is out of its allowed range.
    #[error("parameter `{field}` = {value:?}: must be {allowed}")]
    InvalidParameter {
        /// Path of the parameter, e.g. `sliding_slope[2]` or `belbic.amygdala_rate`.
        field: String,
        /// The offending value (full precision).
        value: f64,
        /// The allowed range.
        allowed: &'static str,
    },
    /// A per-joint parameter vector has the wrong length.
    #[error("parameter `{field}` has {got} entries, expected one per joint ({expected})")]
    ParameterLength {
        /// Which parameter.
        field: &'static str,
        /// The number of joints.
        expected: usize,
        /// The given length.
        got: usize,
    },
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
    /// An input or computed value is NaN or infinite.
    #[error("{what}[{index}] = {value:?} is not finite")]
    NotFinite {
        /// Which quantity (`q`, `qd_desired`, `tau`, …).
        what: &'static str,
        /// Joint index.
        index: usize,
        /// The value.
        value: f64,
    },
    /// The sample time is not a positive finite number.
    #[error("sample_time = {value:?}: must be a finite number > 0 s")]
    InvalidSampleTime {
        /// The value.
        value: f64,
    },
    /// Parameters or a saved state of one control law were given to a controller of another.
    #[error("{what} of `{got}` given to a `{expected}` controller")]
    LawMismatch {
        /// `"parameters"` or `"state"`.
        what: &'static str,
        /// The controller's law.
        expected: &'static str,
        /// The law the parameters or state belong to.
        got: &'static str,
    },
    /// A saved state does not fit the controller (vector lengths, value ranges).
    #[error("saved state `{field}`: {problem}")]
    InvalidState {
        /// Which state field.
        field: &'static str,
        /// What is wrong.
        problem: String,
    },
    /// The Riccati equation of an LQR gain has no stabilising solution, or its solver failed.
    #[error("the LQR Riccati equation could not be solved after {iterations} iterations: {reason}")]
    RiccatiFailed {
        /// Why.
        reason: &'static str,
        /// Iterations of the sign-function solver taken.
        iterations: usize,
    },
    /// A parameter name that the law does not have (see [`crate::ControllerParams::parameter_names`]).
    #[error("law `{law}` has no parameter `{name}` (its parameters: {})", known.join(", "))]
    UnknownParameter {
        /// The law (`smc`, `belbic_smc_law_b`, …).
        law: &'static str,
        /// The name given.
        name: String,
        /// The law's parameters.
        known: Vec<&'static str>,
    },
    /// A joint index past the last joint of a per-joint parameter.
    #[error("parameter `{field}`: joint {joint} does not exist (the law has {dof} joints)")]
    JointOutOfRange {
        /// Which parameter.
        field: String,
        /// The index given.
        joint: usize,
        /// Number of joints.
        dof: usize,
    },
    /// A dense factorisation refused its buffers.
    #[error(transparent)]
    Dense(#[from] modex_lie::dense::DenseError),
    /// The nominal model terms could not be evaluated.
    #[error(transparent)]
    Dynamics(#[from] modex_dynamics::DynamicsError),
}
