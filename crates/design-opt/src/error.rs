//! The error type of modex-design-opt.

/// Everything that can go wrong in modex-design-opt. Every variant names what was wrong, the
/// value and what is allowed; file errors name the file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum DesignError {
    /// A scalar input (parameter, weight, bound, option) is outside its allowed range.
    #[error("`{field}` = {value:?}: must be {allowed}")]
    InvalidParameter {
        /// The field, as named in configs (`l0`, `k1`, `options.population`, …).
        field: String,
        /// The offending value (full precision).
        value: f64,
        /// The allowed range, in words.
        allowed: String,
    },
    /// A setting that does not fit the rest of the config (no single number is at fault).
    #[error("`{field}`: {problem}")]
    Inconsistent {
        /// The field, as named in configs.
        field: String,
        /// What does not fit, in words.
        problem: String,
    },
    /// A number of modules outside the range a formula or a search covers.
    #[error("{what}: {value} modules is outside {min}..={max}")]
    ModuleCountOutOfRange {
        /// Which formula or setting.
        what: &'static str,
        /// The module count given.
        value: usize,
        /// Smallest allowed count.
        min: usize,
        /// Largest allowed count.
        max: usize,
    },
    /// An input has the wrong length.
    #[error("{what} has {got} entries, expected {expected}")]
    DimensionMismatch {
        /// Which input.
        what: String,
        /// The required length.
        expected: usize,
        /// The given length.
        got: usize,
    },
    /// An input or a computed objective is NaN or infinite.
    #[error("{what}[{index}] = {value:?} is not finite")]
    NotFinite {
        /// Which input or objective.
        what: String,
        /// Position in it.
        index: usize,
        /// The value.
        value: f64,
    },
    /// An operation that needs at least one item got none.
    #[error("{what} is empty; at least one entry is needed")]
    Empty {
        /// Which input.
        what: &'static str,
    },
    /// The robot builder rejected a design (a decision vector outside what a robot can be).
    #[error("design {item} is not a valid robot: {source}")]
    InvalidDesign {
        /// The design's item id (see `nsga2::CandidateId::item`).
        item: u64,
        /// Why the builder rejected it.
        #[source]
        source: modex_kinematics::KinematicsError,
    },
    /// A kinematic computation failed.
    #[error(transparent)]
    Kinematics(#[from] modex_kinematics::KinematicsError),
    /// A dynamic computation failed.
    #[error(transparent)]
    Dynamics(#[from] modex_dynamics::DynamicsError),
    /// A config file could not be read, parsed or validated (located to its line and key).
    #[error(transparent)]
    File(Box<modex_kinematics::error::LocatedError>),
    /// A tuning checkpoint could not be used.
    #[error("checkpoint {}: {problem}", path.display())]
    Checkpoint {
        /// The file.
        path: std::path::PathBuf,
        /// What is wrong.
        problem: String,
    },
    /// A controller's parameters were refused.
    #[error(transparent)]
    Control(#[from] modex_control::ControlError),
    /// A closed-loop or mission run failed.
    #[error(transparent)]
    Sim(#[from] modex_sim::SimError),
    /// Running or merging a sweep failed (files, shards, config hashes).
    #[error(transparent)]
    Sweep(#[from] modex_sweep::SweepError),
}

impl DesignError {
    /// `InvalidParameter` from its parts.
    pub(crate) fn invalid(
        field: impl Into<String>,
        value: f64,
        allowed: impl Into<String>,
    ) -> Self {
        Self::InvalidParameter {
            field: field.into(),
            value,
            allowed: allowed.into(),
        }
    }
}

/// Ok when `value` is finite and > 0, else `InvalidParameter` naming `field`.
pub(crate) fn check_positive(field: &str, value: f64) -> Result<(), DesignError> {
    if value > 0.0 && value.is_finite() {
        Ok(())
    } else {
        Err(DesignError::invalid(field, value, "positive and finite"))
    }
}
