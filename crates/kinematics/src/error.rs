//! The error type of modex-kinematics, and the located error of every text file modex reads
//! (robot files here, scenario and mission files in the crates above).

use std::ops::Range;
use std::path::{Path, PathBuf};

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
    SceneFile(#[from] Box<SceneFileError>),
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

/// The key whose value begins at `span`: `velocity` in `joint = { velocity = 1e400 }`, read
/// from the text before the span on its line (`None` when the span is not a value).
#[must_use]
pub fn key_at(text: &str, span: &Range<usize>) -> Option<String> {
    let before = text.get(..span.start)?;
    let line = &before[before.rfind('\n').map_or(0, |i| i + 1)..];
    let lhs = line.trim_end().strip_suffix('=')?.trim_end();
    // The key is the run of key characters ending the left-hand side (a byte index after a
    // character, so multi-byte text before it cannot split one).
    let start = lhs
        .char_indices()
        .rev()
        .find(|&(_, c)| !(c.is_alphanumeric() || matches!(c, '_' | '-' | '.' | '"')))
        .map_or(0, |(i, c)| i + c.len_utf8());
    let key = lhs[start..].trim_matches('"');
    (!key.is_empty()).then(|| key.to_string())
}

/// A config file's name and text, for errors located at a key's span and the range checks
/// every file format makes (mission sections, tuning files).
#[derive(Clone, Copy, Debug)]
pub struct SourceText<'a> {
    /// The file (as given).
    pub file: &'a str,
    /// Its whole text (spans index into it).
    pub text: &'a str,
}

impl SourceText<'_> {
    /// An error at `span`.
    #[must_use]
    pub fn error(
        &self,
        span: &Range<usize>,
        key: impl Into<String>,
        value: impl Into<String>,
        problem: impl Into<String>,
    ) -> Box<LocatedError> {
        LocatedError::at(self.file, self.text, span, key, value, problem)
    }

    /// The text parsed as TOML into `T`. A syntax or schema error is located; when it sits in
    /// a value (a number that overflows, an integer out of range, a wrong type), the error
    /// also names the key and the value as written, which the TOML parser's message does not.
    pub fn parse_toml<T: serde::de::DeserializeOwned>(&self) -> Result<T, Box<LocatedError>> {
        toml::from_str(self.text).map_err(|e| {
            let span = e.span().unwrap_or(0..0);
            let message = e.message().trim().to_string();
            match key_at(self.text, &span) {
                Some(key) => {
                    // The value as written, when short enough to read in one line (not a
                    // whole table a missing field was reported on).
                    let value = self.text.get(span.clone()).unwrap_or("").trim();
                    let value = if value.len() <= 40 && !value.contains('\n') {
                        value
                    } else {
                        ""
                    };
                    self.error(&span, key, value, message)
                }
                // serde names unknown and missing fields in its message: keep it whole.
                None => self.error(&span, "", "", message),
            }
        })
    }

    /// The value when finite and > 0, else an error naming `key`, the value and the `unit`
    /// (may be empty).
    pub fn positive(
        &self,
        v: &toml::Spanned<f64>,
        key: &str,
        unit: &str,
    ) -> Result<f64, Box<LocatedError>> {
        let x = *v.get_ref();
        if x.is_finite() && x > 0.0 {
            Ok(x)
        } else {
            let problem = if unit.is_empty() {
                "must be finite and > 0".to_string()
            } else {
                format!("must be finite and > 0 {unit}")
            };
            Err(self.error(&v.span(), key, format!("{x:?}"), problem))
        }
    }

    /// The value when in [lo, hi], else an error naming `key`, the value and the range.
    pub fn integer(
        &self,
        v: &toml::Spanned<i64>,
        key: &str,
        lo: i64,
        hi: i64,
    ) -> Result<i64, Box<LocatedError>> {
        let x = *v.get_ref();
        if (lo..=hi).contains(&x) {
            Ok(x)
        } else {
            Err(self.error(
                &v.span(),
                key,
                x.to_string(),
                format!("must be an integer in [{lo}, {hi}]"),
            ))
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

/// A malformed or unreadable scene data file, with where in it the problem is.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{}", self.located())]
pub struct SceneFileError {
    /// The file.
    pub file: PathBuf,
    /// 1-based line of a text file; 0 for binary data or a problem of the whole file.
    pub line: usize,
    /// Byte offset of the problem in binary data, when known.
    pub byte_offset: Option<u64>,
    /// 0-based index of the offending triangle, face, vertex or point, when known.
    pub item: Option<usize>,
    /// What is wrong and what is allowed.
    pub problem: String,
}

impl SceneFileError {
    /// An error at `line` (0: no line) of `file`.
    pub(crate) fn at(file: &Path, line: usize, problem: impl Into<String>) -> Self {
        Self {
            file: file.to_path_buf(),
            line,
            byte_offset: None,
            item: None,
            problem: problem.into(),
        }
    }

    /// The same error with a byte offset.
    pub(crate) fn byte(mut self, offset: u64) -> Self {
        self.byte_offset = Some(offset);
        self
    }

    /// The same error with an item index.
    pub(crate) fn item(mut self, index: usize) -> Self {
        self.item = Some(index);
        self
    }

    fn located(&self) -> String {
        let mut s = self.file.display().to_string();
        if self.line > 0 {
            s += &format!(":{}", self.line);
        }
        if let Some(b) = self.byte_offset {
            s += &format!(": byte {b}");
        }
        if let Some(i) = self.item {
            s += &format!(": item {i}");
        }
        s + ": " + &self.problem
    }
}
