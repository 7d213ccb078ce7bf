//! Writing results: atomically (temp file in the same folder, then rename), never over inputs.

use std::path::{Path, PathBuf};

/// What a command failed on: its input (exit code 2, nothing written) or the work itself
/// (exit code 1).
pub enum CommandError {
    /// A file or argument could not be read or is invalid.
    Input(String),
    /// Running or writing failed.
    Failed(String),
}

impl From<String> for CommandError {
    fn from(e: String) -> Self {
        Self::Failed(e)
    }
}

impl CommandError {
    /// The message and the process exit code.
    #[must_use]
    pub fn report(self) -> (String, u8) {
        match self {
            Self::Input(e) => (e, 2),
            Self::Failed(e) => (e, 1),
        }
    }
}

/// The workspace root (the parent of this crate).
pub fn workspace_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .canonicalize()
        .unwrap_or_else(|_| PathBuf::from(".."))
}

/// `target/reproduce/<experiment>` under `out` (default: the workspace's `target/reproduce`).
pub fn experiment_dir(out: &Path, experiment: &str) -> Result<PathBuf, String> {
    let dir = out.join(experiment);
    std::fs::create_dir_all(&dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    Ok(dir)
}

/// Writes `bytes` to `path` atomically (`modex_sweep::write_atomic`: a fresh temporary file in
/// the same folder, then a rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), String> {
    modex_sweep::write_atomic(path, bytes).map_err(|e| format!("cannot write: {e}"))
}

/// Writes pretty JSON atomically.
pub fn write_json(path: &Path, value: &serde_json::Value) -> Result<(), String> {
    let mut text = serde_json::to_string_pretty(value).map_err(|e| e.to_string())?;
    text.push('\n');
    write_atomic(path, text.as_bytes())
}

/// `git describe --always --dirty` of the workspace, or "unknown" outside a git checkout.
pub fn git_revision() -> String {
    std::process::Command::new("git")
        .args(["describe", "--always", "--dirty"])
        .current_dir(workspace_root())
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .filter(|s| !s.is_empty())
        .unwrap_or_else(|| "unknown".to_string())
}

/// A sweep whose finished tasks advance a progress bar: the same config, seed, tasks and
/// results as the sweep it wraps (so the same config hash and shard files).
pub struct WithProgress<'a, S> {
    /// The sweep run.
    pub sweep: &'a S,
    /// Advanced by one per finished task.
    pub bar: indicatif::ProgressBar,
}

impl<S: modex_sweep::Sweep> modex_sweep::Sweep for WithProgress<'_, S> {
    const KIND: &'static str = S::KIND;
    type Config = S::Config;
    type Output = S::Output;
    type Error = S::Error;

    fn config(&self) -> &S::Config {
        self.sweep.config()
    }

    fn seed(&self) -> u64 {
        self.sweep.seed()
    }

    fn task_count(&self) -> u64 {
        self.sweep.task_count()
    }

    fn run_task(&self, task: u64) -> Result<S::Output, S::Error> {
        let out = self.sweep.run_task(task);
        self.bar.inc(1);
        out
    }
}

/// `sweep`'s tasks in task order (`run_all`), with a progress bar labelled `what`.
pub fn run_all_with_progress<S: modex_sweep::Sweep>(
    sweep: &S,
    what: &str,
) -> Result<Vec<S::Output>, String> {
    let bar = progress_bar(sweep.task_count());
    bar.set_message(what.to_string());
    let runs = modex_sweep::run_all(&WithProgress {
        sweep,
        bar: bar.clone(),
    })
    .map_err(|e| e.to_string());
    bar.finish_and_clear();
    runs
}

/// A progress bar on standard error with a ticking elapsed time, hidden under `CI` or when
/// standard error is not a terminal (so logs and pipes stay clean).
pub fn progress_bar(len: u64) -> indicatif::ProgressBar {
    use std::io::IsTerminal;
    if std::env::var_os("CI").is_some() || !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    // One MultiProgress for the process: an experiment's bar and the bar of a sweep inside it
    // draw as two lines instead of overwriting each other.
    static BARS: std::sync::OnceLock<indicatif::MultiProgress> = std::sync::OnceLock::new();
    let bar = BARS
        .get_or_init(indicatif::MultiProgress::new)
        .add(indicatif::ProgressBar::new(len));
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{spinner} [{elapsed_precise}] {bar:30} {pos}/{len} {msg}",
    ) {
        bar.set_style(style);
    }
    bar.enable_steady_tick(std::time::Duration::from_millis(200));
    bar
}
