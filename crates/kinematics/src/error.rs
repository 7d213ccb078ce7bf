//! The error type of modex-kinematics, and the located error of every text file modex reads
//! (robot files here, scenario and mission files in the crates above).

use std::ops::Range;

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
    RobotFile(#[from] Box<RobotFileError>),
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

/// An input file that could not be read, parsed or validated, located to the line and column
/// of the offending key or value: robot files ([`RobotFileError`]), scenario and mission files
/// (`modex_planner::ScenarioFileError`) alike.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{file}:{line}:{column}: {}", self.detail())]
pub struct LocatedError {
    /// The file (as given).
    pub file: String,
    /// 1-based line of the offending key or value (0 when unknown).
    pub line: usize,
    /// 1-based column.
    pub column: usize,
    /// Dotted path of the offending key, e.g. `modules[1].pitch.mass` (empty for syntax
    /// errors).
    pub key: String,
    /// The offending value as written, when there is one.
    pub value: String,
    /// What is wrong and what is allowed.
    pub problem: String,
}

/// A robot file that could not be read, parsed or validated.
pub type RobotFileError = LocatedError;

impl LocatedError {
    /// An error at byte range `span` of `text` (the file named `file`).
    #[must_use]
    pub fn at(
        file: &str,
        text: &str,
        span: &Range<usize>,
        key: impl Into<String>,
        value: impl Into<String>,
        problem: impl Into<String>,
    ) -> Box<Self> {
        let (line, column) = line_column(text, span.start);
        Box::new(Self {
            file: file.into(),
            line,
            column,
            key: key.into(),
            value: value.into(),
            problem: problem.into(),
        })
    }

    fn detail(&self) -> String {
        match (self.key.is_empty(), self.value.is_empty()) {
            (true, _) => self.problem.clone(),
            (false, true) => format!("`{}`: {}", self.key, self.problem),
            (false, false) => format!("`{}` = {}: {}", self.key, self.value, self.problem),
        }
    }
}

/// The 1-based (line, column) of byte `offset` in `text` (columns count characters; an offset
/// past the end is the end).
#[must_use]
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before
        .rfind('\n')
        .map_or(before.chars().count(), |i| before[i + 1..].chars().count())
        + 1;
    (line, column)
}
