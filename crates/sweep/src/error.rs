//! The error type of modex-sweep.

use std::path::PathBuf;

/// Everything that can go wrong running or merging a sweep. File errors name the file; shard
/// and merge errors name the files, the ids and the values that disagree.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SweepError {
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
    /// A merge was given no shard files.
    #[error("{what} is empty; at least one entry is needed")]
    Empty {
        /// Which input.
        what: &'static str,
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
    /// One task failed; its own error (the sweep's `Sweep::Error`) is the source, for
    /// `downcast_ref`.
    #[error("task {task}: {source}")]
    TaskFailed {
        /// The task id.
        task: u64,
        /// Why it failed.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync + 'static>,
    },
}
