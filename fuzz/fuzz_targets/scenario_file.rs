//! libFuzzer target for the scenario-file loader (`modex_planner::parse_scenario_str`), with
//! the robots of `fixtures/robots/` available by name (and `hyper-N`, built in code).
//!
//! Any input must come back as `Ok` or as a located `ScenarioFileError`; a panic (including a
//! failed assertion below) is the only failure.

#![no_main]

#[path = "located.rs"]
mod located;

use libfuzzer_sys::fuzz_target;
use modex_planner::parse_scenario_str;
use std::path::Path;

const FILE: &str = "fuzz.toml";
const ROBOTS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../fixtures/robots");

fuzz_target!(|data: &[u8]| {
    // Lossy, not skipped: see robot_file.rs.
    let text = String::from_utf8_lossy(data);
    if let Err(e) = parse_scenario_str(&text, FILE, Path::new(ROBOTS)) {
        let at = located::Located {
            file: &e.file,
            line: e.line,
            column: e.column,
            problem: &e.problem,
        };
        located::assert_located(&text, FILE, at, &e);
    }
});
