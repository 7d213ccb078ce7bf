//! The sharding contract of DESIGN §9, for any sweep whose task results are serde values.
//!
//! - A sweep is a config (hashed: FNV-1a 64 of its canonical JSON, [`config_hash`]) and a
//!   deterministic task list `0..task_count` derived from it ([`Sweep`]).
//! - A [`Shard`] `I/N` (from the command line or the scheduler's variables, [`Shard::from_env`])
//!   runs the tasks with `t mod N == I` and writes one file, `shard-IIII-of-NNNN.json`,
//!   atomically (a temporary file in the same folder, then a rename) ([`run_shard`]). A re-run
//!   finds the finished file with the same config hash and skips the shard. A shard killed
//!   part-way leaves at most a hidden temporary file (`.shard-….json.tmp-…`), never a
//!   `shard-*.json`; merging ignores such files ([`temporary_files`] lists them).
//! - Shard files and the manifest record the sweep's [`Sweep::KIND`], so a merge knows which
//!   table to write without the config (files written before the kind was recorded have none).
//! - [`merge_dir`] checks that every task id appears exactly once, under one config hash, and
//!   returns the results in task order with a [`Manifest`] (the caller adds the git revision).
//!
//! A command line over this is a thin layer: parse the config, build the sweep, call
//! `run_shard(&sweep, shard, dir)`; to merge, `merge_dir::<serde_json::Value>(dir, Some(hash))`
//! works for any sweep.
//!
//! ```
//! use modex_sweep::{Merged, Shard, Sweep, merge_dir, run_all, run_shard};
//!
//! /// Task t's result is t²; the config is the number of tasks.
//! struct Squares(u64);
//!
//! impl Sweep for Squares {
//!     const KIND: &'static str = "squares";
//!     type Config = u64;
//!     type Output = u64;
//!     type Error = std::convert::Infallible;
//!     fn config(&self) -> &u64 { &self.0 }
//!     fn seed(&self) -> u64 { 0 }
//!     fn task_count(&self) -> u64 { self.0 }
//!     fn run_task(&self, task: u64) -> Result<u64, Self::Error> { Ok(task * task) }
//! }
//!
//! # fn main() -> Result<(), modex_sweep::SweepError> {
//! let sweep = Squares(5);
//! assert_eq!(run_all(&sweep)?, [0, 1, 4, 9, 16]);
//! // The same sweep as three shards (three jobs of a scheduler array), then merged.
//! let dir = std::env::temp_dir().join(format!("modex-sweep-doc-{}", std::process::id()));
//! # let _ = std::fs::remove_dir_all(&dir);
//! std::fs::create_dir_all(&dir).expect("a folder");
//! for i in 0..3 {
//!     run_shard(&sweep, Shard::new(i, 3)?, &dir)?;
//! }
//! let merged: Merged<u64> = merge_dir(&dir, None)?;
//! assert_eq!(merged.results, [0, 1, 4, 9, 16]);
//! assert_eq!(merged.manifest.shard_count, 3);
//! # std::fs::remove_dir_all(&dir).ok();
//! # Ok(())
//! # }
//! ```

mod error;
pub mod float_json;

pub use error::SweepError;
use rayon::prelude::*;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The `format` field of shard files this version writes and reads.
pub const SHARD_FORMAT: &str = "modex-shard/1";

/// Ids listed in error messages (the count is always given in full).
const LISTED_IDS: usize = 20;

/// A sweep: a config, its seed and a deterministic task list.
pub trait Sweep: Sync {
    /// The sweep's kind (e.g. `design`), recorded in shard files and the manifest so that a
    /// merge can tell what the results are.
    const KIND: &'static str;
    /// The configuration the task list derives from (hashed to tie results to it).
    type Config: Serialize;
    /// One task's result.
    type Output: Serialize + DeserializeOwned + Send;
    /// The configuration.
    fn config(&self) -> &Self::Config;
    /// The run seed (recorded in shard files and the manifest).
    fn seed(&self) -> u64;
    /// Number of tasks; task ids are `0..task_count()`.
    fn task_count(&self) -> u64;
    /// Why a task can fail (reported as the source of [`SweepError::TaskFailed`]).
    type Error: std::error::Error + Send + Sync + 'static;
    /// Runs task `task`. Must depend only on the config and the id.
    fn run_task(&self, task: u64) -> Result<Self::Output, Self::Error>;
}

/// FNV-1a, 64 bit (offset basis 0xcbf29ce484222325, prime 0x100000001b3).
#[must_use]
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// A config hash, written as 16 lowercase hex digits.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ConfigHash(pub u64);

impl fmt::Display for ConfigHash {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:016x}", self.0)
    }
}

impl Serialize for ConfigHash {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(&self.to_string())
    }
}

impl<'de> Deserialize<'de> for ConfigHash {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let s = String::deserialize(d)?;
        if s.len() != 16 {
            return Err(serde::de::Error::custom(format!(
                "config hash `{s}` must be 16 hex digits"
            )));
        }
        u64::from_str_radix(&s, 16)
            .map(ConfigHash)
            .map_err(|e| serde::de::Error::custom(format!("config hash `{s}`: {e}")))
    }
}

fn json_error(path: impl Into<PathBuf>, e: &serde_json::Error) -> SweepError {
    SweepError::Json {
        path: path.into(),
        message: e.to_string(),
    }
}

/// The canonical JSON of a value: no whitespace, object keys sorted (by their UTF-8 bytes) at
/// every level, numbers as serde_json writes them (shortest round-trip form). Independent of
/// field order and of serde_json's `preserve_order` feature.
pub fn canonical_json<C: Serialize + ?Sized>(config: &C) -> Result<String, SweepError> {
    let value = serde_json::to_value(config).map_err(|e| json_error("<config>", &e))?;
    let mut out = String::new();
    write_canonical(&value, &mut out).map_err(|e| json_error("<config>", &e))?;
    Ok(out)
}

fn write_canonical(v: &serde_json::Value, out: &mut String) -> Result<(), serde_json::Error> {
    use serde_json::Value;
    match v {
        Value::Object(map) => {
            let mut entries: Vec<(&String, &Value)> = map.iter().collect();
            entries.sort_unstable_by(|a, b| a.0.as_bytes().cmp(b.0.as_bytes()));
            out.push('{');
            for (k, (key, value)) in entries.into_iter().enumerate() {
                if k > 0 {
                    out.push(',');
                }
                out.push_str(&serde_json::to_string(key)?);
                out.push(':');
                write_canonical(value, out)?;
            }
            out.push('}');
        }
        Value::Array(items) => {
            out.push('[');
            for (k, item) in items.iter().enumerate() {
                if k > 0 {
                    out.push(',');
                }
                write_canonical(item, out)?;
            }
            out.push(']');
        }
        scalar => out.push_str(&serde_json::to_string(scalar)?),
    }
    Ok(())
}

/// FNV-1a 64 of the canonical JSON of `config`.
pub fn config_hash<C: Serialize + ?Sized>(config: &C) -> Result<ConfigHash, SweepError> {
    Ok(ConfigHash(fnv1a64(canonical_json(config)?.as_bytes())))
}

/// One shard of a sweep: it runs the tasks t with t mod count == index.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Shard {
    /// I, in 0..count.
    pub index: u64,
    /// N ≥ 1.
    pub count: u64,
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

fn shard_error(text: &str, problem: impl Into<String>) -> SweepError {
    SweepError::InvalidShard {
        text: text.into(),
        problem: problem.into(),
    }
}

fn parse_u64(text: &str, part: &str, value: &str) -> Result<u64, SweepError> {
    value.trim().parse::<u64>().map_err(|_| {
        shard_error(
            text,
            format!("{part} `{value}` is not a non-negative integer"),
        )
    })
}

impl std::str::FromStr for Shard {
    type Err = SweepError;

    /// Parses "I/N" (0 ≤ I < N).
    fn from_str(text: &str) -> Result<Self, SweepError> {
        let (i, n) = text
            .split_once('/')
            .ok_or_else(|| shard_error(text, "expected I/N, e.g. 0/4"))?;
        let index = parse_u64(text, "the index I", i)?;
        let count = parse_u64(text, "the count N", n)?;
        Self::checked(text, index, count)
    }
}

impl Shard {
    /// The whole sweep as one shard.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Shard `index` of `count`; errors when count = 0 or index ≥ count.
    pub fn new(index: u64, count: u64) -> Result<Self, SweepError> {
        Self::checked(&format!("{index}/{count}"), index, count)
    }

    fn checked(text: &str, index: u64, count: u64) -> Result<Self, SweepError> {
        if count == 0 {
            return Err(shard_error(text, "the shard count N must be >= 1"));
        }
        if index >= count {
            return Err(shard_error(
                text,
                format!("the shard index I = {index} must be < N = {count} (indices are 0-based)"),
            ));
        }
        Ok(Self { index, count })
    }

    /// The shard a scheduler assigned, from the process environment; see
    /// [`Shard::from_vars`].
    pub fn from_env(count: Option<u64>) -> Result<Option<Self>, SweepError> {
        Self::from_vars(|name| std::env::var(name).ok(), count)
    }

    /// The shard a scheduler assigned, from variables looked up by `get`:
    /// - Slurm job arrays: `SLURM_ARRAY_TASK_ID` minus `SLURM_ARRAY_TASK_MIN` (0 when unset,
    ///   so `--array=1-8` works) of `SLURM_ARRAY_TASK_COUNT` (or `count` when that is unset);
    /// - Kubernetes Indexed Jobs: `JOB_COMPLETION_INDEX` of `count` (the Job's `completions`,
    ///   which Kubernetes does not export).
    ///
    /// `Ok(None)` when neither index variable is set.
    pub fn from_vars<F: Fn(&str) -> Option<String>>(
        get: F,
        count: Option<u64>,
    ) -> Result<Option<Self>, SweepError> {
        let var = |name: &str| -> Result<Option<u64>, SweepError> {
            get(name)
                .map(|v| {
                    v.trim().parse::<u64>().map_err(|_| {
                        shard_error(&format!("{name}={v}"), "not a non-negative integer")
                    })
                })
                .transpose()
        };
        if let Some(id) = var("SLURM_ARRAY_TASK_ID")? {
            let min = var("SLURM_ARRAY_TASK_MIN")?.unwrap_or(0);
            let index = id.checked_sub(min).ok_or_else(|| {
                shard_error(
                    &format!("SLURM_ARRAY_TASK_ID={id}"),
                    format!("below SLURM_ARRAY_TASK_MIN={min}"),
                )
            })?;
            let n = var("SLURM_ARRAY_TASK_COUNT")?.or(count).ok_or_else(|| {
                shard_error(
                    &format!("SLURM_ARRAY_TASK_ID={id}"),
                    "the shard count is unknown: SLURM_ARRAY_TASK_COUNT is unset and no count was given",
                )
            })?;
            return Self::checked(
                &format!("SLURM_ARRAY_TASK_ID={id} (index {index}) of {n}"),
                index,
                n,
            )
            .map(Some);
        }
        if let Some(index) = var("JOB_COMPLETION_INDEX")? {
            let n = count.ok_or_else(|| {
                shard_error(
                    &format!("JOB_COMPLETION_INDEX={index}"),
                    "the shard count (the Job's completions) must be given",
                )
            })?;
            return Self::checked(&format!("JOB_COMPLETION_INDEX={index} of {n}"), index, n)
                .map(Some);
        }
        Ok(None)
    }

    /// Whether task `task` belongs to this shard (task mod N == I).
    #[must_use]
    pub fn selects(&self, task: u64) -> bool {
        task % self.count == self.index
    }

    /// This shard's task ids among `0..task_count`, ascending.
    pub fn tasks(&self, task_count: u64) -> impl Iterator<Item = u64> + use<> {
        (self.index..task_count).step_by(usize::try_from(self.count).unwrap_or(usize::MAX))
    }

    /// The shard's file name, `shard-IIII-of-NNNN.json` (zero-padded to 4 digits).
    #[must_use]
    pub fn file_name(&self) -> String {
        format!("shard-{:04}-of-{:04}.json", self.index, self.count)
    }
}

/// One task's result in a shard file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TaskResult<R> {
    /// The task id.
    pub task: u64,
    /// Its result.
    pub result: R,
}

/// The content of one shard file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShardFile<R> {
    /// [`SHARD_FORMAT`].
    pub format: String,
    /// The sweep's [`Sweep::KIND`]; `None` in files written before the kind was recorded.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kind: Option<String>,
    /// Hash of the sweep's config.
    pub config_hash: ConfigHash,
    /// The sweep's seed.
    pub seed: u64,
    /// The sweep's number of tasks.
    pub task_count: u64,
    /// Which shard this is.
    pub shard: Shard,
    /// The shard's results, by ascending task id.
    pub results: Vec<TaskResult<R>>,
}

/// What [`run_shard`] did.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ShardOutcome {
    /// The shard ran and its file was written.
    Written {
        /// The shard file.
        path: PathBuf,
        /// Tasks run.
        tasks: u64,
    },
    /// A finished file with the same config hash was already there; nothing ran.
    Skipped {
        /// The shard file.
        path: PathBuf,
    },
}

/// Writes `value` as pretty JSON to `path` atomically: a fresh temporary file in the same
/// folder, flushed to disk, then renamed over `path` (the folder is created if needed). A
/// writer killed part-way leaves the temporary file, never a partial `path`.
pub fn write_json_atomic<T: Serialize + ?Sized>(path: &Path, value: &T) -> Result<(), SweepError> {
    let mut bytes = serde_json::to_vec_pretty(value).map_err(|e| json_error(path, &e))?;
    bytes.push(b'\n');
    write_atomic(path, &bytes)
}

/// Writes `bytes` to `path` atomically: into a fresh hidden temporary file in the same folder
/// (named by pid, clock and a counter, created with `create_new`, so two writers never share
/// one), synced, then renamed over `path`. Readers see the old file or the whole new one; a
/// writer killed part-way leaves only its temporary file. Creates the folder if needed.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), SweepError> {
    let io = |p: &Path| {
        let p = p.to_path_buf();
        move |source| SweepError::Io { path: p, source }
    };
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(io(dir))?;
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let (tmp, mut f) = create_temporary(dir, &name)?;
    let result = (|| {
        f.write_all(bytes).map_err(io(&tmp))?;
        f.sync_all().map_err(io(&tmp))?;
        // Closed before the rename (Windows cannot rename an open file).
        drop(f);
        std::fs::rename(&tmp, path).map_err(io(path))
    })();
    if result.is_err() {
        // Best effort: a failed write must not leave its temporary file behind.
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Process-wide counter making temporary names unique among this process's writes.
static TEMPORARY_COUNTER: std::sync::atomic::AtomicU64 = std::sync::atomic::AtomicU64::new(0);

/// The temporary name for writing `name`: `.{name}.tmp-{pid}-{nonce}`.
/// Hidden (leading dot) and not ending in `.json`, so [`shard_files`] never lists it.
fn temporary_name(name: &str, nonce: u64) -> String {
    format!(".{name}.tmp-{}-{nonce:x}", std::process::id())
}

/// Creates a fresh temporary file next to the target. Fresh (`create_new`) and not named by
/// the process id alone because two writers of the same shard can share a pid (containers all
/// start at pid 1; a re-queued task may run on another host while the first still writes):
/// sharing one temporary file would let one writer truncate the file the other renames into
/// place, exposing a partial shard file.
fn create_temporary(dir: &Path, name: &str) -> Result<(PathBuf, std::fs::File), SweepError> {
    let clock = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos() as u64);
    // A clash needs another writer with our pid and clock; a few retries are plenty.
    let mut attempts = 0;
    loop {
        let count = TEMPORARY_COUNTER.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let tmp = dir.join(temporary_name(name, clock ^ count.rotate_left(48)));
        match std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)
        {
            Ok(f) => return Ok((tmp, f)),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists && attempts < 16 => {
                attempts += 1;
            }
            Err(source) => return Err(SweepError::Io { path: tmp, source }),
        }
    }
}

/// Leftover temporary files of interrupted shard writes in `dir` (`.shard-*.json.tmp-*`),
/// sorted: [`merge_dir`] ignores them; they are safe to delete once no shard is running.
pub fn temporary_files(dir: &Path) -> Result<Vec<PathBuf>, SweepError> {
    let mut files = Vec::new();
    for e in std::fs::read_dir(dir).map_err(|source| SweepError::Io {
        path: dir.to_path_buf(),
        source,
    })? {
        let e = e.map_err(|source| SweepError::Io {
            path: dir.to_path_buf(),
            source,
        })?;
        let name = e.file_name().to_string_lossy().into_owned();
        if name.starts_with(".shard-") && name.contains(".json.tmp-") {
            files.push(e.path());
        }
    }
    files.sort();
    Ok(files)
}

/// Reads a shard file (any result type; `serde_json::Value` reads every sweep's).
pub fn read_shard_file<R: DeserializeOwned>(path: &Path) -> Result<ShardFile<R>, SweepError> {
    let text = std::fs::read_to_string(path).map_err(|source| SweepError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    let file: ShardFile<R> = serde_json::from_str(&text).map_err(|e| json_error(path, &e))?;
    if file.format != SHARD_FORMAT {
        return Err(SweepError::Json {
            path: path.to_path_buf(),
            message: format!(
                "format `{}` is not `{SHARD_FORMAT}`",
                file.format.escape_debug()
            ),
        });
    }
    Ok(file)
}

/// Runs every task of `sweep` in this process (in parallel, collected in task order): the
/// results a 1/1 shard would write.
pub fn run_all<S: Sweep>(sweep: &S) -> Result<Vec<S::Output>, SweepError> {
    run_tasks(sweep, &(0..sweep.task_count()).collect::<Vec<_>>())
}

fn run_tasks<S: Sweep>(sweep: &S, tasks: &[u64]) -> Result<Vec<S::Output>, SweepError> {
    let results: Vec<Result<S::Output, SweepError>> = tasks
        .par_iter()
        .map(|&t| {
            sweep.run_task(t).map_err(|e| SweepError::TaskFailed {
                task: t,
                source: Box::new(e),
            })
        })
        .collect();
    // In task order: the reported failure is the lowest failing id, whatever the threads did.
    results.into_iter().collect()
}

/// Runs shard `shard` of `sweep` and writes `dir/shard-IIII-of-NNNN.json` atomically. A file
/// already there with the same config hash, shard and task count is a finished shard: skipped.
/// A file there from another configuration is an error (nothing is overwritten).
pub fn run_shard<S: Sweep>(
    sweep: &S,
    shard: Shard,
    dir: &Path,
) -> Result<ShardOutcome, SweepError> {
    let hash = config_hash(sweep.config())?;
    let path = dir.join(shard.file_name());
    let task_count = sweep.task_count();
    if path.exists() {
        let existing: ShardFile<serde_json::Value> = read_shard_file(&path)?;
        if existing.config_hash != hash {
            return Err(SweepError::ConfigHashMismatch {
                file: path,
                expected: hash.to_string(),
                found: existing.config_hash.to_string(),
            });
        }
        let expected: Vec<u64> = shard.tasks(task_count).collect();
        let found: Vec<u64> = existing.results.iter().map(|r| r.task).collect();
        // A file without a kind predates the field; the equal config hash already ties it to
        // this sweep.
        let kind_matches = existing.kind.as_deref().is_none_or(|k| k == S::KIND);
        if existing.shard == shard
            && existing.task_count == task_count
            && found == expected
            && kind_matches
        {
            return Ok(ShardOutcome::Skipped { path });
        }
        return Err(SweepError::InconsistentShards {
            file: path.clone(),
            reference: PathBuf::from("<the running sweep>"),
            what: "kind / shard / task list",
            expected: format!(
                "kind {}, shard {shard}, {} tasks of {task_count}",
                S::KIND,
                expected.len()
            ),
            found: format!(
                "kind {}, shard {}, {} tasks of {}",
                existing.kind.as_deref().unwrap_or("(unrecorded)"),
                existing.shard,
                found.len(),
                existing.task_count
            ),
        });
    }
    let tasks: Vec<u64> = shard.tasks(task_count).collect();
    let outputs = run_tasks(sweep, &tasks)?;
    let file = ShardFile {
        format: SHARD_FORMAT.into(),
        kind: Some(S::KIND.into()),
        config_hash: hash,
        seed: sweep.seed(),
        task_count,
        shard,
        results: tasks
            .iter()
            .zip(outputs)
            .map(|(&task, result)| TaskResult { task, result })
            .collect(),
    };
    // serde_json writes a non-finite f64 as null, which the merge cannot read back: refuse
    // such a file here, where the run that made it is known, not at the merge.
    let text = serde_json::to_string(&file).map_err(|e| SweepError::Json {
        path: path.clone(),
        message: e.to_string(),
    })?;
    if let Err(e) = serde_json::from_str::<ShardFile<S::Output>>(&text) {
        return Err(SweepError::Json {
            path,
            message: format!(
                "the results do not read back from JSON ({e}): a non-finite number written as null? \
                 (give such a field #[serde(with = \"modex_sweep::float_json\")])"
            ),
        });
    }
    write_json_atomic(&path, &file)?;
    Ok(ShardOutcome::Written {
        path,
        tasks: tasks.len() as u64,
    })
}

/// What a merged table came from (DESIGN §9); the caller sets `git_revision`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// The sweep's kind, when the shard files record it (see [`ShardFile::kind`]).
    #[serde(default)]
    pub kind: Option<String>,
    /// The config hash every shard carried.
    pub config_hash: ConfigHash,
    /// The sweep's seed.
    pub seed: u64,
    /// Number of tasks.
    pub task_count: u64,
    /// Number of shards N.
    pub shard_count: u64,
    /// The shard files merged, in shard order.
    pub shard_files: Vec<PathBuf>,
    /// The source revision (`git rev-parse HEAD`), filled in by the caller.
    pub git_revision: Option<String>,
}

/// A merged sweep: every task's result in task-id order, and the manifest.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Merged<R> {
    /// `results[t]` is task t's result.
    pub results: Vec<R>,
    /// Where they came from.
    pub manifest: Manifest,
}

/// The shard files (`shard-*.json`) of a folder, sorted by name.
pub fn shard_files(dir: &Path) -> Result<Vec<PathBuf>, SweepError> {
    let entries = std::fs::read_dir(dir).map_err(|source| SweepError::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut files = Vec::new();
    for e in entries {
        let e = e.map_err(|source| SweepError::Io {
            path: dir.to_path_buf(),
            source,
        })?;
        let name = e.file_name().to_string_lossy().into_owned();
        if name.starts_with("shard-") && name.ends_with(".json") {
            files.push(e.path());
        }
    }
    files.sort();
    Ok(files)
}

/// [`merge`] of every shard file in `dir`.
pub fn merge_dir<R: DeserializeOwned>(
    dir: &Path,
    expected_hash: Option<ConfigHash>,
) -> Result<Merged<R>, SweepError> {
    merge(&shard_files(dir)?, expected_hash)
}

fn listed(ids: &[u64]) -> Vec<u64> {
    ids.iter().copied().take(LISTED_IDS).collect()
}

/// Merges shard files: all must carry the same config hash (`expected_hash` when given, else
/// the first file's), seed, task count and shard count; each holds only its shard's tasks;
/// every task id in `0..task_count` must appear exactly once. Errors name the files and ids.
pub fn merge<R: DeserializeOwned>(
    files: &[PathBuf],
    expected_hash: Option<ConfigHash>,
) -> Result<Merged<R>, SweepError> {
    let Some(first_path) = files.first() else {
        return Err(SweepError::Empty {
            what: "shard files",
        });
    };
    let mut shards: Vec<(PathBuf, ShardFile<R>)> = Vec::with_capacity(files.len());
    for path in files {
        shards.push((path.clone(), read_shard_file(path)?));
    }
    let reference = &shards[0].1;
    let hash = expected_hash.unwrap_or(reference.config_hash);
    let (seed, task_count, shard_count) =
        (reference.seed, reference.task_count, reference.shard.count);
    // The first recorded kind; files without one predate the field and are checked by hash.
    let kind = shards
        .iter()
        .find_map(|(p, f)| f.kind.clone().map(|k| (p.clone(), k)));
    for (path, f) in &shards {
        if let (Some((kind_path, kind)), Some(found)) = (&kind, &f.kind)
            && found != kind
        {
            return Err(SweepError::InconsistentShards {
                file: path.clone(),
                reference: kind_path.clone(),
                what: "kind",
                expected: kind.clone(),
                found: found.clone(),
            });
        }
        if f.config_hash != hash {
            return Err(SweepError::ConfigHashMismatch {
                file: path.clone(),
                expected: hash.to_string(),
                found: f.config_hash.to_string(),
            });
        }
        for (what, expected, found) in [
            ("task_count", task_count, f.task_count),
            ("seed", seed, f.seed),
            ("shard count", shard_count, f.shard.count),
        ] {
            if expected != found {
                return Err(SweepError::InconsistentShards {
                    file: path.clone(),
                    reference: first_path.clone(),
                    what,
                    expected: expected.to_string(),
                    found: found.to_string(),
                });
            }
        }
        if let Some(r) = f
            .results
            .iter()
            .find(|r| r.task >= task_count || !f.shard.selects(r.task))
        {
            return Err(SweepError::TaskNotInShard {
                file: path.clone(),
                task: r.task,
                shard: f.shard.to_string(),
                task_count,
            });
        }
    }
    // task id → the files holding it.
    let mut owners: BTreeMap<u64, Vec<usize>> = BTreeMap::new();
    for (k, (_, f)) in shards.iter().enumerate() {
        for r in &f.results {
            owners.entry(r.task).or_default().push(k);
        }
    }
    let duplicates: Vec<u64> = owners
        .iter()
        .filter(|(_, o)| o.len() > 1)
        .map(|(&t, _)| t)
        .collect();
    if !duplicates.is_empty() {
        let mut involved: Vec<usize> = duplicates
            .iter()
            .flat_map(|t| owners[t].iter().copied())
            .collect();
        involved.sort_unstable();
        involved.dedup();
        return Err(SweepError::DuplicateTasks {
            tasks: listed(&duplicates),
            files: involved.into_iter().map(|k| shards[k].0.clone()).collect(),
        });
    }
    let missing: Vec<u64> = (0..task_count)
        .filter(|t| !owners.contains_key(t))
        .collect();
    if !missing.is_empty() {
        let mut expected_files: Vec<String> = missing
            .iter()
            .map(|&t| {
                let s = Shard {
                    index: t % shard_count,
                    count: shard_count,
                };
                let present = shards.iter().any(|(_, f)| f.shard == s);
                format!(
                    "{}{}",
                    s.file_name(),
                    if present {
                        " (incomplete)"
                    } else {
                        " (absent)"
                    }
                )
            })
            .collect();
        expected_files.sort();
        expected_files.dedup();
        return Err(SweepError::MissingTasks {
            count: missing.len() as u64,
            tasks: listed(&missing),
            files: expected_files,
        });
    }
    let mut order: Vec<usize> = (0..shards.len()).collect();
    order.sort_by_key(|&k| shards[k].1.shard.index);
    let shard_files = order.iter().map(|&k| shards[k].0.clone()).collect();
    let mut slots: Vec<Option<R>> = (0..task_count).map(|_| None).collect();
    for (_, f) in shards {
        for r in f.results {
            slots[r.task as usize] = Some(r.result);
        }
    }
    Ok(Merged {
        results: slots.into_iter().flatten().collect(),
        manifest: Manifest {
            kind: kind.map(|(_, k)| k),
            config_hash: hash,
            seed,
            task_count,
            shard_count,
            shard_files,
            git_revision: None,
        },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Task t's result is t².
    struct Squares(u64);

    impl Sweep for Squares {
        const KIND: &'static str = "squares";
        type Config = u64;
        type Output = u64;
        type Error = std::convert::Infallible;
        fn config(&self) -> &u64 {
            &self.0
        }
        fn seed(&self) -> u64 {
            0
        }
        fn task_count(&self) -> u64 {
            self.0
        }
        fn run_task(&self, task: u64) -> Result<u64, Self::Error> {
            Ok(task * task)
        }
    }

    fn fresh_dir(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("modex-sweep-unit-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).expect("a temporary folder");
        dir
    }

    /// Task t's result is 1/t (task 0's is +∞), as output type `O`.
    struct Reciprocals<O>(std::marker::PhantomData<O>);

    #[derive(Serialize, serde::Deserialize)]
    struct Plain(f64);

    #[derive(Serialize, serde::Deserialize)]
    struct Encoded(#[serde(with = "crate::float_json")] f64);

    impl From<f64> for Plain {
        fn from(x: f64) -> Self {
            Self(x)
        }
    }

    impl From<f64> for Encoded {
        fn from(x: f64) -> Self {
            Self(x)
        }
    }

    impl<O: Serialize + DeserializeOwned + Send + Sync + From<f64>> Sweep for Reciprocals<O> {
        const KIND: &'static str = "reciprocals";
        type Config = u64;
        type Output = O;
        type Error = std::convert::Infallible;
        fn config(&self) -> &u64 {
            &3
        }
        fn seed(&self) -> u64 {
            0
        }
        fn task_count(&self) -> u64 {
            3
        }
        fn run_task(&self, task: u64) -> Result<O, Self::Error> {
            Ok(O::from(1.0 / task as f64))
        }
    }

    #[test]
    fn a_shard_that_would_not_read_back_is_refused_when_written() {
        let dir = fresh_dir("non-finite");
        let shard = Shard { index: 0, count: 1 };
        let e =
            run_shard(&Reciprocals::<Plain>(std::marker::PhantomData), shard, &dir).unwrap_err();
        assert!(e.to_string().contains("non-finite"), "{e}");
        assert!(shard_files(&dir).unwrap().is_empty(), "nothing written");
        // Encoded, the same results write, merge and read back as they were.
        run_shard(
            &Reciprocals::<Encoded>(std::marker::PhantomData),
            shard,
            &dir,
        )
        .unwrap();
        let merged: Merged<Encoded> = merge_dir(&dir, None).unwrap();
        assert_eq!(merged.results[0].0, f64::INFINITY);
        assert_eq!(merged.results[2].0, 0.5);
    }

    #[test]
    fn a_stale_temporary_file_of_the_same_pid_is_never_written_through() {
        // A killed writer with our pid (containers all run as pid 1) left its temporary file;
        // writing through it could let a partial file be renamed into place.
        let dir = fresh_dir("stale");
        let stale = dir.join(format!(
            ".shard-0000-of-0001.json.tmp-{}",
            std::process::id()
        ));
        std::fs::write(&stale, b"{\"format\": \"modex-sh").expect("a stale temporary file");
        let sweep = Squares(3);
        assert!(matches!(
            run_shard(&sweep, Shard::ALL, &dir),
            Ok(ShardOutcome::Written { tasks: 3, .. })
        ));
        assert_eq!(
            std::fs::read(&stale).expect("left alone"),
            b"{\"format\": \"modex-sh"
        );
        let merged: Merged<u64> = merge_dir(&dir, None).expect("the temporary file is ignored");
        assert_eq!(merged.results, [0, 1, 4]);
        assert_eq!(merged.manifest.kind.as_deref(), Some("squares"));
        assert_eq!(temporary_files(&dir).expect("listed"), [stale]);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn temporary_names_are_hidden_unique_and_not_shard_files() {
        let dir = fresh_dir("names");
        let (a, _fa) = create_temporary(&dir, "shard-0000-of-0002.json").expect("created");
        let (b, _fb) = create_temporary(&dir, "shard-0000-of-0002.json").expect("created");
        assert_ne!(a, b);
        assert!(shard_files(&dir).expect("listed").is_empty());
        assert_eq!(temporary_files(&dir).expect("listed").len(), 2);
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn files_without_a_kind_still_skip_and_merge_but_kinds_must_agree() {
        let dir = fresh_dir("kind");
        let sweep = Squares(4);
        for i in 0..2 {
            run_shard(&sweep, Shard::new(i, 2).expect("i < 2"), &dir).expect("runs");
        }
        // Shard 0 as an older version wrote it: no kind.
        let path = dir.join(Shard::new(0, 2).expect("0 < 2").file_name());
        let mut legacy: serde_json::Value =
            serde_json::from_slice(&std::fs::read(&path).expect("read")).expect("JSON");
        legacy
            .as_object_mut()
            .expect("an object")
            .remove("kind")
            .expect("a kind was written");
        write_json_atomic(&path, &legacy).expect("written");
        assert!(matches!(
            run_shard(&sweep, Shard::new(0, 2).expect("0 < 2"), &dir),
            Ok(ShardOutcome::Skipped { .. })
        ));
        let merged: Merged<u64> = merge_dir(&dir, None).expect("merges");
        assert_eq!(merged.results, [0, 1, 4, 9]);
        assert_eq!(merged.manifest.kind.as_deref(), Some("squares"));
        // Two recorded kinds that differ are an error naming both.
        legacy["kind"] = "cubes".into();
        write_json_atomic(&path, &legacy).expect("written");
        let err = merge_dir::<u64>(&dir, None)
            .expect_err("kinds differ")
            .to_string();
        assert!(err.contains("cubes") && err.contains("squares"), "{err}");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
