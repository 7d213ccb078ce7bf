//! The E8 Monte Carlo as a `cargo xtask sweep` (DESIGN §9): its TOML maps onto
//! `SingleLinkMonteCarloConfig`, 1 shard and 4 concurrent shards merge to identical tables, and
//! shards SIGKILLed part-way resume without losing or duplicating a task: a re-run skips the
//! finished shards, reruns the killed ones, and the merge equals the uninterrupted one.

mod common;

use common::{
    fresh_dir, merge, merge_ok, read, run_parallel_shards, run_single_shard, spawn_shards, tmp,
    xtask,
};
use modex_control::{ControllerParams, SmcParams};
use modex_sim::monte_carlo::SingleLinkMonteCarloConfig;
use modex_sweep::{config_hash, read_shard_file, shard_files, temporary_files};
use serde_json::Value;
use std::path::Path;
use std::time::{Duration, Instant};

fn write_config(name: &str, text: &str) -> std::path::PathBuf {
    let path = tmp(name);
    std::fs::write(&path, text).expect("write the config");
    path
}

fn json(bytes: &[u8]) -> Value {
    serde_json::from_slice(bytes).expect("JSON")
}

#[test]
fn a_monte_carlo_sweep_in_four_parallel_shards_merges_to_the_single_shard_tables() {
    // An E8 label, law A (diverges within a second: a diverged row with null metrics) and a
    // custom controller; one 2.5 s cycle so the last-cycle error exists.
    let config = write_config(
        "monte-carlo.toml",
        r#"kind = "single-link-monte-carlo"
[monte-carlo]
controllers = [
    "smc-sign",
    "belbic-smc-law-a",
    { label = "smc-wide-layer", params = { smc = { sliding_slope = [5.0, 5.0, 5.0], switching_gain = [4.0, 2.0, 1.5], switching = { saturation = { boundary_layer = [0.05, 0.05, 0.05] } } } } },
]
draws = 3
seed = 1000
duration = 2.6
"#,
    );
    let (one, four) = (fresh_dir("mc-1"), fresh_dir("mc-4"));
    run_single_shard(&config, &one);
    run_parallel_shards(&config, 4, &four);
    // Without --config: the kind comes from the shard files.
    merge_ok(&one, None);
    merge_ok(&four, Some(&config));
    for name in ["table.csv", "merged.json"] {
        assert_eq!(read(&one, name), read(&four, name), "{name}");
    }
    // The TOML is exactly this SingleLinkMonteCarloConfig (defaults: ±10 %, as E8).
    let mut expected = SingleLinkMonteCarloConfig::e8(&["smc-sign", "belbic-smc-law-a"], 3, 1000)
        .expect("E8 labels");
    expected.duration = 2.6;
    expected.controllers.push((
        "smc-wide-layer".into(),
        ControllerParams::Smc(SmcParams::e8().with_boundary_layer(vec![0.05; 3])),
    ));
    let manifest = json(&read(&four, "manifest.json"));
    assert_eq!(
        manifest["config_hash"],
        config_hash(&expected).expect("hashable").to_string()
    );
    assert_eq!(manifest["kind"], "single-link-monte-carlo");
    assert_eq!(manifest["task_count"], 9);
    assert_eq!(manifest["seed"], 1000);
    // Task t is controller t mod 3 on draw t / 3, one row each, in task order.
    let table = String::from_utf8(read(&four, "table.csv")).expect("UTF-8");
    let rows: Vec<Vec<&str>> = table
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 9, "{table}");
    let labels = ["smc-sign", "belbic-smc-law-a", "smc-wide-layer"];
    for (t, r) in rows.iter().enumerate() {
        assert_eq!(r[0], t.to_string(), "{table}");
        assert_eq!(r[1], labels[t % 3], "{table}");
        assert_eq!(r[2], (t / 3).to_string(), "{table}");
        assert_eq!(r[3], (1000 + t / 3).to_string(), "{table}");
        let completed = r[4] == "true";
        assert_eq!(completed, labels[t % 3] != "belbic-smc-law-a", "{table}");
        // A completed run has its last-cycle error; a diverged one its divergence time.
        assert_eq!(r[6].parse::<f64>().expect("a number").is_nan(), !completed);
        assert_eq!(r[5].parse::<f64>().expect("a number").is_nan(), completed);
    }
}

#[test]
fn monte_carlo_config_errors_name_the_key_and_the_known_kinds() {
    for (text, needles) in [
        (
            "kind = \"monte-carlo\"\n",
            &[
                "\"monte-carlo\"",
                "\"design\"",
                "\"single-link-monte-carlo\"",
            ][..],
        ),
        (
            "kind = \"single-link-monte-carlo\"\n[monte-carlo]\ncontrollers = [\"smc-sign\"]\ndrawz = 2\nseed = 1\n",
            &["unknown field `drawz`", "line 4"][..],
        ),
        (
            "kind = \"single-link-monte-carlo\"\n[monte-carlo]\ncontrollers = [\"smc\"]\ndraws = 2\nseed = 1\n",
            &["controllers[0] = \"smc\"", "smc-sign"][..],
        ),
        (
            "kind = \"single-link-monte-carlo\"\n[monte-carlo]\ncontrollers = [\"smc-sign\"]\ndraws = 2\nseed = 1\nmax_uncertainty = 1.5\n",
            &["max_uncertainty", "1.5"][..],
        ),
        (
            "kind = \"single-link-monte-carlo\"\n[monte-carlo]\ncontrollers = [\"smc-sign\"]\ndraws = 2\nseed = 1\nduration = -1.0\n",
            &["duration", "-1"][..],
        ),
    ] {
        let config = write_config("bad-monte-carlo.toml", text);
        let out = xtask()
            .arg("sweep")
            .arg(&config)
            .arg("--out")
            .arg(tmp("bad-monte-carlo-out"))
            .output()
            .expect("xtask runs");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{text} was accepted");
        for needle in needles {
            assert!(err.contains(needle), "{text}: `{needle}` not in: {err}");
        }
    }
}

#[test]
fn the_example_config_at_100_draws_is_the_robustness_experiments_task_list() {
    // docs/cluster/monte-carlo-sweep.toml says so; check it (running one task only).
    let example =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/cluster/monte-carlo-sweep.toml");
    let text = std::fs::read_to_string(&example).expect("the example config");
    assert!(text.contains("\ndraws = 4\n"), "{text}");
    let config = write_config(
        "example-100.toml",
        &text.replace("\ndraws = 4\n", "\ndraws = 100\n"),
    );
    let out = xtask()
        .arg("sweep")
        .arg(&config)
        .args(["--shard", "0/300", "--out"])
        .arg(fresh_dir("example-100"))
        .output()
        .expect("xtask runs");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    // `reproduce robustness`: these labels, 100 draws, seed 1000, E8's ±10 % and 7.5 s.
    let robustness = SingleLinkMonteCarloConfig::e8(
        &["smc-sign", "belbic-smc-law-b", "belbic-smc-law-a"],
        100,
        1000,
    )
    .expect("E8 labels");
    let hash = config_hash(&robustness).expect("hashable").to_string();
    assert!(
        err.contains(&format!("sweep {hash} ")),
        "{hash} not in: {err}"
    );
}

/// (inode, mtime) of a file: unchanged when a re-run skipped the shard.
fn identity(path: &Path) -> (u64, std::time::SystemTime) {
    use std::os::unix::fs::MetadataExt;
    let m = std::fs::metadata(path).expect("the shard file");
    (m.ino(), m.modified().expect("an mtime"))
}

#[test]
fn shards_killed_part_way_resume_to_the_uninterrupted_result() {
    use std::os::unix::process::ExitStatusExt;
    // 8 runs of 5 s simulated (≈ 0.5–1 s each in the test profile): each of 4 concurrent
    // shards takes a few seconds on 2 cores, so a kill after a fraction of a second lands
    // while they are still running.
    let config = write_config(
        "monte-carlo-resume.toml",
        "kind = \"single-link-monte-carlo\"\n[monte-carlo]\ncontrollers = [\"smc-sign\", \"belbic-smc-law-b\"]\ndraws = 4\nseed = 7\nduration = 5.0\n",
    );
    let reference = fresh_dir("mc-resume-reference");
    let dir = fresh_dir("mc-resume");
    let killed = [1_u64, 2];
    let started = Instant::now();
    // Kill shards 1 and 2 part-way; if either had already finished (a fast machine), the
    // kill proved nothing: start over with an earlier kill.
    let mut delay = Duration::from_millis(400);
    let mut killed_pids = Vec::new();
    for attempt in 0.. {
        assert!(attempt < 6, "every shard finished before its kill");
        let _ = std::fs::remove_dir_all(&dir);
        let mut children = spawn_shards(&config, 4, &dir);
        std::thread::sleep(delay);
        killed_pids.clear();
        let mut meaningful = true;
        for &i in &killed {
            let child = &mut children[i as usize];
            killed_pids.push(child.id());
            child.kill().expect("SIGKILL"); // Child::kill sends SIGKILL on Unix.
            let status = child.wait().expect("reaped");
            let file = dir.join(format!("shard-{i:04}-of-0004.json"));
            meaningful &= status.signal() == Some(9) && !file.exists();
        }
        for child in children {
            child.wait_with_output().expect("the others finish");
        }
        if meaningful {
            eprintln!("killed shards {killed:?} after {delay:?} (attempt {attempt})");
            break;
        }
        delay /= 2;
    }
    // What merge would read now: only whole shard files (the others'), each parsing; the
    // killed shards' files are absent, never partial.
    let files = shard_files(&dir).expect("listed");
    let names: Vec<String> = files
        .iter()
        .map(|f| {
            f.file_name()
                .expect("a name")
                .to_string_lossy()
                .into_owned()
        })
        .collect();
    assert_eq!(
        names,
        ["shard-0000-of-0004.json", "shard-0003-of-0004.json"]
    );
    for f in &files {
        read_shard_file::<Value>(f).expect("a whole shard file");
    }
    // A kill during the write itself leaves a temporary file (hidden, `.tmp-`): plant one,
    // truncated, as the killed shard 1 would have, and check it is no shard file.
    let whole = std::fs::read(&files[0]).expect("a shard file");
    let leftover = dir.join(format!(".shard-0001-of-0004.json.tmp-{}-0", killed_pids[0]));
    std::fs::write(&leftover, &whole[..whole.len() / 2]).expect("a truncated temporary file");
    assert_eq!(temporary_files(&dir).expect("listed"), [leftover]);
    assert_eq!(shard_files(&dir).expect("listed"), files);
    // Merging now is a clear error naming the killed shards' tasks, not a parse error.
    let out = merge(&dir, Some(&config));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        err.contains("missing task ids [1, 2, 5, 6]")
            && err.contains("shard-0001-of-0004.json (absent)")
            && err.contains("shard-0002-of-0004.json (absent)"),
        "{err}"
    );
    // Resume: re-run all four; the finished ones are skipped (file untouched), the killed
    // ones run.
    let before: Vec<_> = files.iter().map(|f| identity(f)).collect();
    let logs = run_parallel_shards(&config, 4, &dir);
    for (i, log) in logs.iter().enumerate() {
        let skipped = log.contains("already finished");
        assert_eq!(skipped, !killed.contains(&(i as u64)), "shard {i}: {log}");
    }
    let after: Vec<_> = files.iter().map(|f| identity(f)).collect();
    assert_eq!(before, after, "a finished shard was rewritten");
    let note = merge_ok(&dir, Some(&config));
    assert!(
        note.contains("ignored 1 temporary file") && note.contains(".shard-0001-of-0004.json.tmp-"),
        "{note}"
    );
    // Nothing lost, nothing duplicated: the same table as one uninterrupted shard.
    run_single_shard(&config, &reference);
    merge_ok(&reference, None);
    for name in ["table.csv", "merged.json"] {
        assert_eq!(read(&reference, name), read(&dir, name), "{name}");
    }
    let manifest = json(&read(&dir, "manifest.json"));
    assert_eq!(manifest["task_count"], 8);
    assert_eq!(manifest["shard_count"], 4);
    eprintln!(
        "kill-and-resume took {:.1} s",
        started.elapsed().as_secs_f64()
    );
}
