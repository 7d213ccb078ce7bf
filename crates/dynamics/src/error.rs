//! The error type of modex-dynamics.

/// Everything that can go wrong in modex-dynamics.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DynamicsError {
    /// A kinematic input was invalid (sizes, finiteness, indices).
    #[error(transparent)]
    Kinematics(#[from] modex_kinematics::KinematicsError),
    /// The mass matrix is not positive definite (a body without mass or inertia on some axis).
    #[error(
        "the mass matrix is not positive definite (pivot {pivot} = {value:e}); check that every joint moves a body with mass and inertia about its axis"
    )]
    NotPositiveDefinite {
        /// Index of the failing pivot.
        pivot: usize,
        /// Its value.
        value: f64,
    },
    /// A dense factorisation refused its buffers (a `Data` of another model).
    #[error("dense linear algebra: {0}")]
    Dense(modex_lie::dense::DenseError),
    /// A perturbation factor is invalid.
    #[error("perturbation `{what}`[{index}] = {value}: {problem}")]
    InvalidPerturbation {
        /// Which factor list.
        what: &'static str,
        /// Index in it.
        index: usize,
        /// The value.
        value: f64,
        /// What is allowed.
        problem: String,
    },
}

impl From<modex_lie::dense::DenseError> for DynamicsError {
    /// A non-positive Cholesky pivot is the mass matrix's own error; the rest are buffer sizes.
    fn from(e: modex_lie::dense::DenseError) -> Self {
        match e {
            modex_lie::dense::DenseError::NotPositiveDefinite { pivot, value } => {
                Self::NotPositiveDefinite { pivot, value }
            }
            other => Self::Dense(other),
        }
    }
}
