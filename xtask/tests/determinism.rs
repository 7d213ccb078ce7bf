//! Same seed ⇒ the same outputs with 1 and 2 threads, for every experiment: `reproduce
//! --quick` (every experiment's code paths at small sizes) run under `RAYON_NUM_THREADS=1`
//! and `=2`, every output file compared. Wall-clock measurements are the only exception: JSON
//! keys and CSV columns that hold a time are removed before comparing, and the pages rendered
//! from the summaries (report.md, index.html) are left out.

mod common;

use common::{fresh_dir, xtask};
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::Path;

/// A key or column that holds a wall-clock measurement.
fn is_timing(name: &str) -> bool {
    name.contains("time_ms") || name.contains("wall_time") || name.ends_with("seconds")
}

fn strip_timings(v: &mut Value) {
    match v {
        Value::Object(map) => {
            map.retain(|k, _| !is_timing(k));
            map.values_mut().for_each(strip_timings);
        }
        Value::Array(items) => items.iter_mut().for_each(strip_timings),
        _ => {}
    }
}

/// The comparable content of every output file under `dir`, by relative path.
fn outputs(dir: &Path) -> BTreeMap<String, String> {
    let mut files = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).expect("an output folder") {
            let path = e.expect("an entry").path();
            if path.is_dir() {
                stack.push(path);
                continue;
            }
            let rel = path
                .strip_prefix(dir)
                .expect("under the folder")
                .display()
                .to_string();
            let name = path
                .file_name()
                .expect("a file name")
                .to_string_lossy()
                .into_owned();
            if name == "report.md" || name == "index.html" {
                continue;
            }
            let text = std::fs::read_to_string(&path).expect("a text output");
            let content = if name.ends_with(".json") {
                let mut v: Value = serde_json::from_str(&text).expect("valid JSON");
                strip_timings(&mut v);
                v.to_string()
            } else if name.ends_with(".csv") {
                let mut lines = text.lines();
                let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
                let keep: Vec<bool> = header.iter().map(|h| !is_timing(h)).collect();
                std::iter::once(header.join(","))
                    .chain(lines.map(|l| {
                        l.split(',')
                            .zip(keep.iter().chain(std::iter::repeat(&true)))
                            .filter(|(_, k)| **k)
                            .map(|(c, _)| c)
                            .collect::<Vec<_>>()
                            .join(",")
                    }))
                    .collect::<Vec<_>>()
                    .join("\n")
            } else {
                text
            };
            files.insert(rel, content);
        }
    }
    files
}

#[test]
fn every_experiment_gives_the_same_outputs_with_one_and_two_threads() {
    let run = |threads: &str| {
        let out = fresh_dir(&format!("determinism-{threads}"));
        let status = xtask()
            .args(["reproduce", "--quick", "--no-views", "--force", "--out"])
            .arg(&out)
            .env("RAYON_NUM_THREADS", threads)
            .env("CI", "1")
            .output()
            .expect("xtask runs");
        assert!(
            status.status.success(),
            "reproduce --quick with {threads} thread(s) failed:\n{}",
            String::from_utf8_lossy(&status.stderr)
        );
        outputs(&out)
    };
    let (one, two) = (run("1"), run("2"));
    for (name, _) in modex_experiments() {
        assert!(
            one.contains_key(&format!("{name}/summary.json")),
            "{name} wrote no summary"
        );
    }
    assert_eq!(
        one.keys().collect::<Vec<_>>(),
        two.keys().collect::<Vec<_>>(),
        "the same files"
    );
    let differing: Vec<&String> = one.keys().filter(|k| one[*k] != two[*k]).collect();
    assert!(
        differing.is_empty(),
        "outputs differ between 1 and 2 threads: {differing:?}"
    );
    // The runs were quick runs and say so.
    let summary: Value = serde_json::from_str(&one["kinematics/summary.json"]).unwrap();
    assert_eq!(summary["budget"], "quick");
}

/// The experiments `cargo xtask reproduce --help` lists (parsed from its output, so the test
/// follows the list).
fn modex_experiments() -> Vec<(String, String)> {
    let help = xtask()
        .args(["reproduce", "--help"])
        .output()
        .expect("xtask runs");
    let text = String::from_utf8_lossy(&help.stdout).into_owned();
    let list: Vec<(String, String)> = text
        .lines()
        .skip_while(|l| !l.starts_with("Experiments:"))
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| {
            let l = l.trim();
            l.split_once(' ')
                .map(|(n, d)| (n.to_string(), d.trim().to_string()))
        })
        .collect();
    assert_eq!(list.len(), 12, "the twelve experiments in --help:\n{text}");
    list
}
