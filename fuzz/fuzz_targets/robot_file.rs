//! libFuzzer target for the robot-file loader (`modex_kinematics::parse_robot_str`).
//!
//! Any input must come back as `Ok` or as a located `RobotFileError`; a panic (including a
//! failed assertion below) is the only failure.

#![no_main]

#[path = "located.rs"]
mod located;

use libfuzzer_sys::fuzz_target;
use modex_kinematics::parse_robot_str;

const FILE: &str = "fuzz.toml";

fuzz_target!(|data: &[u8]| {
    // Lossy, not skipped: invalid bytes become U+FFFD, so the multi-byte paths of the
    // byte-offset → (line, column) mapping get exercised too.
    let text = String::from_utf8_lossy(data);
    if let Err(e) = parse_robot_str(&text, FILE) {
        let at = located::Located {
            file: &e.file,
            line: e.line,
            column: e.column,
            problem: &e.problem,
        };
        located::assert_located(&text, FILE, at, &e);
    }
});
