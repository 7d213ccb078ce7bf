//! The check both loader targets make on an error: it is located in the text it came from.

use std::fmt::{Debug, Display};

/// The fields of a located loader error (`RobotFileError`, `ScenarioFileError`).
pub struct Located<'a> {
    /// The file name the error names.
    pub file: &'a str,
    /// 1-based line.
    pub line: usize,
    /// 1-based column.
    pub column: usize,
    /// What is wrong.
    pub problem: &'a str,
}

/// Panics unless `error`, returned for `text` parsed as `file`, points into the text (1-based
/// line and column, line within the text; 0 is reserved for "cannot read the file", which the
/// string entry points never return), names `file`, displays as `file:line:column: …`, and
/// says what is wrong.
pub fn assert_located(text: &str, file: &str, at: Located<'_>, error: &(impl Display + Debug)) {
    assert!(at.line >= 1 && at.column >= 1, "unlocated error: {error:?}");
    assert!(
        at.line <= text.matches('\n').count() + 1,
        "line beyond the text: {error:?}"
    );
    assert_eq!(at.file, file);
    let shown = error.to_string();
    let prefix = format!("{file}:{}:{}: ", at.line, at.column);
    assert!(
        shown.starts_with(&prefix),
        "{shown:?} does not start with {prefix:?}"
    );
    assert!(
        !at.problem.trim().is_empty(),
        "an error that says nothing: {error:?}"
    );
}
