//! The malformed-scenario corpus (`fixtures/scenarios/invalid/*.toml`, written by
//! `make_corpus.py` there): every file must be rejected, without a panic, by an error that
//! names the file, points at the expected line and key and says what is wrong. The valid
//! scenarios (`fixtures/scenarios/*.toml`, `fixtures/scenarios/local-minima/*.toml`) must load.
//!
//! Each corpus file starts with header comments:
//!
//! ```toml
//! # expect: <a substring the Display of the error must contain>
//! # expect-key: <the exact ScenarioFileError.key; empty for syntax and serde errors>
//! # expect-line: <the 1-based line the error must point at>
//! # why: <what is wrong>
//! ```

use modex_planner::{load_scenario, parse_scenario_str};
use std::fmt::Write as _;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

/// The corpus must not shrink below this many files.
const MIN_CORPUS: usize = 40;

fn fixtures(dir: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(dir)
}

fn toml_files(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("cannot list {}: {e}", dir.display()))
        .map(|entry| entry.expect("directory entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    files
}

fn file_name(path: &Path) -> String {
    path.file_name()
        .expect("a file name")
        .to_string_lossy()
        .into_owned()
}

fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| (*s).to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "(a non-string panic payload)".into())
}

struct Expectation {
    substring: String,
    key: String,
    line: usize,
}

fn expectation(text: &str) -> Result<Expectation, String> {
    let (mut substring, mut key, mut line, mut why) = (None, None, None, false);
    for l in text
        .lines()
        .map(str::trim)
        .take_while(|l| l.starts_with('#'))
    {
        let body = l.trim_start_matches('#').trim();
        if let Some(v) = body.strip_prefix("expect:") {
            substring = Some(v.trim().to_string());
        } else if let Some(v) = body.strip_prefix("expect-key:") {
            key = Some(v.trim().to_string());
        } else if let Some(v) = body.strip_prefix("expect-line:") {
            line = Some(
                v.trim()
                    .parse::<usize>()
                    .map_err(|e| format!("bad `# expect-line:`: {e}"))?,
            );
        } else if body.starts_with("why:") {
            why = true;
        }
    }
    match (substring, line) {
        (Some(s), Some(line)) if !s.is_empty() && why => Ok(Expectation {
            substring: s,
            key: key.unwrap_or_default(),
            line,
        }),
        _ => Err("the header needs `# expect:`, `# expect-line:` and `# why:` lines".into()),
    }
}

fn check_invalid(path: &Path, robots: &Path) -> Vec<String> {
    let name = file_name(path);
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) => return vec![format!("cannot read: {e}")],
    };
    let exp = match expectation(&text) {
        Ok(e) => e,
        Err(e) => return vec![e],
    };
    let err = match catch_unwind(AssertUnwindSafe(|| {
        parse_scenario_str(&text, &name, robots)
    })) {
        Ok(Ok(s)) => {
            return vec![format!(
                "was ACCEPTED (a loader gap): scenario `{}`",
                s.name
            )];
        }
        Ok(Err(e)) => e,
        Err(payload) => return vec![format!("PANICKED: {}", panic_message(&*payload))],
    };
    let shown = err.to_string();
    let mut problems = Vec::new();
    if !shown.contains(&exp.substring) {
        problems.push(format!("the error does not contain {:?}", exp.substring));
    }
    if err.key != exp.key {
        problems.push(format!("key {:?}, expected {:?}", err.key, exp.key));
    }
    if err.line != exp.line {
        problems.push(format!("line {}, expected {}", err.line, exp.line));
    }
    if err.file != name || !shown.contains(&name) {
        problems.push(format!("the error does not name the file {name:?}"));
    }
    if !problems.is_empty() {
        problems.push(format!("the error was: {shown}"));
    }
    problems
}

#[test]
fn every_invalid_scenario_file_is_rejected_with_a_located_error() {
    let dir = fixtures("scenarios/invalid");
    let robots = fixtures("robots");
    let files = toml_files(&dir);
    let mut report = String::new();
    let mut failing = 0;
    for path in &files {
        let problems = check_invalid(path, &robots);
        if !problems.is_empty() {
            failing += 1;
            let _ = writeln!(report, "{}:", file_name(path));
            for p in problems {
                let _ = writeln!(report, "    {p}");
            }
        }
    }
    assert!(
        failing == 0,
        "{failing} of {} invalid scenario files failed:\n{report}",
        files.len()
    );
    assert!(
        files.len() >= MIN_CORPUS,
        "the corpus has {} files, expected at least {MIN_CORPUS}",
        files.len()
    );
}

#[test]
fn every_valid_scenario_file_loads() {
    let mut files = toml_files(&fixtures("scenarios"));
    files.extend(toml_files(&fixtures("scenarios/local-minima")));
    assert!(files.len() >= 5, "{files:?}");
    let mut report = String::new();
    for path in &files {
        match catch_unwind(AssertUnwindSafe(|| load_scenario(path))) {
            Ok(Ok(_)) => {}
            Ok(Err(e)) => {
                let _ = writeln!(report, "{}: rejected: {e}", file_name(path));
            }
            Err(payload) => {
                let _ = writeln!(
                    report,
                    "{}: PANICKED: {}",
                    file_name(path),
                    panic_message(&*payload)
                );
            }
        }
    }
    assert!(report.is_empty(), "valid scenario files failed:\n{report}");
}
