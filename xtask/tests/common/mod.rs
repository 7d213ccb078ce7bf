//! Shared helpers of the xtask command-line tests: run the binary, temporary paths, and a
//! sweep's shards as concurrent processes.

// Each test file compiles its own copy and uses only some of these.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output};

/// The xtask binary this test run built.
pub fn xtask() -> Command {
    Command::new(env!("CARGO_BIN_EXE_xtask"))
}

/// `name` in this test process's temporary folder (created if needed).
pub fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("modex-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("a temporary directory");
    dir.join(name)
}

/// `tmp(name)` as a fresh, empty folder.
pub fn fresh_dir(name: &str) -> PathBuf {
    let dir = tmp(name);
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("a fresh folder");
    dir
}

/// `xtask sweep CONFIG [--shard I/N] --out OUT`, not yet started; standard error is piped so
/// that callers can see whether the shard ran or was skipped.
pub fn sweep_command(config: &Path, shard: Option<(u64, u64)>, out: &Path) -> Command {
    let mut c = xtask();
    c.arg("sweep").arg(config);
    if let Some((i, n)) = shard {
        c.args(["--shard", &format!("{i}/{n}")]);
    }
    c.arg("--out").arg(out);
    c.stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped());
    c
}

/// Starts shards `0/n … n-1/n` as concurrent processes.
pub fn spawn_shards(config: &Path, n: u64, out: &Path) -> Vec<Child> {
    (0..n)
        .map(|i| {
            sweep_command(config, Some((i, n)), out)
                .spawn()
                .expect("xtask starts")
        })
        .collect()
}

/// Waits for a sweep process, asserts it succeeded and returns its standard error.
pub fn finish(child: Child) -> String {
    let out = child.wait_with_output().expect("xtask finishes");
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(out.status.success(), "the sweep failed: {err}");
    err
}

/// Runs the sweep as one shard (no `--shard`: the whole sweep) into `out`.
pub fn run_single_shard(config: &Path, out: &Path) {
    let child = sweep_command(config, None, out)
        .spawn()
        .expect("xtask starts");
    finish(child);
}

/// Runs the sweep as `n` concurrent shard processes into `out`; their standard errors, by shard.
pub fn run_parallel_shards(config: &Path, n: u64, out: &Path) -> Vec<String> {
    spawn_shards(config, n, out)
        .into_iter()
        .map(finish)
        .collect()
}

/// `xtask merge DIR [--config CONFIG]`, run to completion.
pub fn merge(dir: &Path, config: Option<&Path>) -> Output {
    let mut c = xtask();
    c.arg("merge").arg(dir);
    if let Some(config) = config {
        c.arg("--config").arg(config);
    }
    c.output().expect("xtask runs")
}

/// [`merge`], asserting success; returns its standard error.
pub fn merge_ok(dir: &Path, config: Option<&Path>) -> String {
    let out = merge(dir, config);
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(
        out.status.success(),
        "merge of {} failed: {err}",
        dir.display()
    );
    err
}

/// A file of a merged sweep folder (`merged.json`, `table.csv`, `manifest.json`).
pub fn read(dir: &Path, name: &str) -> Vec<u8> {
    std::fs::read(dir.join(name)).unwrap_or_else(|e| panic!("{}/{name}: {e}", dir.display()))
}
