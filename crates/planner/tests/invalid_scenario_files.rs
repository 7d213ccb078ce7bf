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

mod corpus;

use corpus::*;
use modex_planner::{load_scenario, parse_scenario_str};
use std::fmt::Write as _;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;

/// The corpus must not shrink below this many files.
const MIN_CORPUS: usize = 40;

#[test]
fn every_invalid_scenario_file_is_rejected_with_a_located_error() {
    let dir = fixtures("scenarios/invalid");
    let robots = fixtures("robots");
    let files = toml_files(&dir);
    let mut report = String::new();
    let mut failing = 0;
    let load = |text: &str, name: &str, robots: &Path| {
        parse_scenario_str(text, name, robots)
            .map(|s| s.name)
            .map_err(|e| *e)
    };
    for path in &files {
        // The mission sections are the mission loader's (crates/sim/tests/invalid_mission_files.rs).
        if std::fs::read_to_string(path).is_ok_and(|t| is_mission_case(&t)) {
            continue;
        }
        let problems = check_invalid(path, &robots, &load);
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
