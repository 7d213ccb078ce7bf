//! libFuzzer target for the scenario-file loader (`modex_planner::parse_scenario_str`), with
//! the robots of `fixtures/robots/` available by name (and `hyper-N`, built in code).
//!
//! Any input must come back as `Ok` or as a located `ScenarioFileError`; a panic (including a
//! failed assertion below) is the only failure.

#![no_main]

use libfuzzer_sys::fuzz_target;
use modex_planner::parse_scenario_str;
use std::path::Path;

const FILE: &str = "fuzz.toml";
const ROBOTS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../fixtures/robots");

fuzz_target!(|data: &[u8]| {
    // Lossy, not skipped: see robot_file.rs.
    let text = String::from_utf8_lossy(data);
    if let Err(e) = parse_scenario_str(&text, FILE, Path::new(ROBOTS)) {
        // Errors from text always point into it (line 0 is only for unreadable files).
        assert!(e.line >= 1 && e.column >= 1, "unlocated error: {e:?}");
        assert!(
            e.line <= text.matches('\n').count() + 1,
            "line beyond the text: {e:?}"
        );
        assert_eq!(e.file, FILE);
        let shown = e.to_string();
        let prefix = format!("{FILE}:{}:{}: ", e.line, e.column);
        assert!(
            shown.starts_with(&prefix),
            "{shown:?} does not start with {prefix:?}"
        );
        assert!(
            !e.problem.trim().is_empty(),
            "an error that says nothing: {e:?}"
        );
    }
});
