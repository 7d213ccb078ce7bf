//! The error type of modex-design-opt.

use std::path::PathBuf;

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
    /// A shard specification ("I/N" or the scheduler's variables) is invalid.
    #[error("shard `{text}`: {problem}")]
    InvalidShard {
        /// The text as given (with the variable name when it came from the environment).
        text: String,
        /// What is wrong and what is allowed.
        problem: String,
    },
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The operating-system error.
        #[source]
        source: std::io::Error,
    },
    /// A JSON file or value could not be read or written.
    #[error("{path}: {message}")]
    Json {
        /// The file (or `<config>` for in-memory values).
        path: PathBuf,
        /// serde_json's message, with line and column.
        message: String,
    },
    /// A shard file belongs to another configuration than the one expected.
    #[error(
        "{file}: config hash {found} differs from {expected}; it was written for another configuration (use a fresh output folder)"
    )]
    ConfigHashMismatch {
        /// The shard file.
        file: PathBuf,
        /// The hash of the configuration in use (or of the first shard file).
        expected: String,
        /// The hash recorded in the file.
        found: String,
    },
    /// Shard files disagree on a property every shard of one sweep shares.
    #[error("{file}: {what} is {found}, but {reference} has {expected}")]
    InconsistentShards {
        /// The disagreeing file.
        file: PathBuf,
        /// The reference file.
        reference: PathBuf,
        /// Which property (`task_count`, `seed`, `shard count`).
        what: &'static str,
        /// The reference value.
        expected: String,
        /// The value in `file`.
        found: String,
    },
    /// A shard file holds a task that is not one of its shard's tasks.
    #[error("{file}: task {task} does not belong to shard {shard} of {task_count} tasks")]
    TaskNotInShard {
        /// The shard file.
        file: PathBuf,
        /// The task id.
        task: u64,
        /// The file's shard, "I/N".
        shard: String,
        /// The sweep's number of tasks.
        task_count: u64,
    },
    /// Some task ids appear in more than one shard file (or twice in one).
    #[error("duplicate task ids {tasks:?} (in {files:?})")]
    DuplicateTasks {
        /// The duplicated ids (the first 20 when there are more).
        tasks: Vec<u64>,
        /// Every file holding one of them.
        files: Vec<PathBuf>,
    },
    /// Some task ids appear in no shard file.
    #[error("{count} missing task ids {tasks:?}; expected in {files:?}")]
    MissingTasks {
        /// How many ids are missing.
        count: u64,
        /// The missing ids (the first 20 when there are more).
        tasks: Vec<u64>,
        /// The shard files that should have held them.
        files: Vec<String>,
    },
    /// A task of a sweep defined outside this crate failed (its error as text).
    #[error("task {task}: {message}")]
    External {
        /// The task id.
        task: u64,
        /// What went wrong.
        message: String,
    },
    /// One task of a sweep failed.
    #[error("task {task}: {source}")]
    TaskFailed {
        /// The task id.
        task: u64,
        /// Why it failed.
        #[source]
        source: Box<DesignError>,
    },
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
