//! The malformed-scenario corpus checks shared by the planner's loader test and the mission
//! loader's (`crates/sim/tests/invalid_mission_files.rs` includes this file).

#![allow(dead_code)]

use modex_planner::ScenarioFileError;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

pub fn fixtures(dir: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(dir)
}

pub fn toml_files(dir: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("cannot list {}: {e}", dir.display()))
        .map(|entry| entry.expect("directory entry").path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    files
}

pub fn file_name(path: &Path) -> String {
    path.file_name()
        .expect("a file name")
        .to_string_lossy()
        .into_owned()
}

pub fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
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

/// Whether a corpus file is for the mission loader only (`# loader: mission`).
pub fn is_mission_case(text: &str) -> bool {
    text.lines()
        .take_while(|l| l.trim_start().starts_with('#'))
        .any(|l| l.trim_start_matches('#').trim() == "loader: mission")
}

/// Checks one corpus file against its header with `load` (which parses text named `name`
/// with robots from `robots`).
pub fn check_invalid(
    path: &Path,
    robots: &Path,
    load: &dyn Fn(&str, &str, &Path) -> Result<String, ScenarioFileError>,
) -> Vec<String> {
    // The path as the file name: data files (meshes, clouds) are found beside the scenario.
    let name = path.display().to_string();
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) => return vec![format!("cannot read: {e}")],
    };
    let exp = match expectation(&text) {
        Ok(e) => e,
        Err(e) => return vec![e],
    };
    let err = match catch_unwind(AssertUnwindSafe(|| load(&text, &name, robots))) {
        Ok(Ok(s)) => {
            return vec![format!("was ACCEPTED (a loader gap): scenario `{s}`")];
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
