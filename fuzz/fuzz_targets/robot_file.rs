//! libFuzzer target for the robot-file loader (`modex_kinematics::parse_robot_str`).
//!
//! Any input must come back as `Ok` or as a located `RobotFileError`; a panic (including a
//! failed assertion below) is the only failure.

#![no_main]

use libfuzzer_sys::fuzz_target;
use modex_kinematics::parse_robot_str;

const FILE: &str = "fuzz.toml";

fuzz_target!(|data: &[u8]| {
    // Lossy, not skipped: invalid bytes become U+FFFD, so the multi-byte paths of the
    // byte-offset → (line, column) mapping get exercised too.
    let text = String::from_utf8_lossy(data);
    if let Err(e) = parse_robot_str(&text, FILE) {
        // Errors from text always point into it: 1-based line and column (0 is reserved for
        // "cannot read the file", which this entry point never returns).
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
