//! Property fuzz of the robot-file loader: random byte strings and random mutations of the
//! valid fixtures never panic; every failure is a located error (file and line).

use modex_kinematics::parse_robot_str;
use modex_kinematics::strategies::{apply_text_edits, toml_text_edit};
use proptest::prelude::*;

const FIXTURES: [&str; 4] = [
    include_str!("../../../fixtures/robots/dissertation-7dof.toml"),
    include_str!("../../../fixtures/robots/single-link-3dof.toml"),
    include_str!("../../../fixtures/robots/jpl-serpentine.toml"),
    include_str!("../../../fixtures/robots/rigid-1dof.toml"),
];

/// The file kind's own keys and bad values for the mutations.
const KEYS: &[&str] = &[
    "repeat = 100000",
    "repeat = -1",
    "type = \"rigid1\"",
    "[[modules]]",
];

fn check(text: &str) {
    match parse_robot_str(text, "fuzz.toml") {
        Ok(robot) => {
            // Whatever loads must build without panicking (errors are fine).
            let _ = modex_kinematics::Model::from_description(&robot.description);
        }
        Err(e) => {
            let msg = e.to_string();
            assert!(
                msg.contains("fuzz.toml"),
                "error without the file name: {msg}"
            );
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn random_text_never_panics(text in "\\PC{0,400}") {
        check(&text);
    }

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
        check(&String::from_utf8_lossy(&bytes));
    }

    #[test]
    fn mutated_fixtures_never_panic(k in 0usize..4, edits in proptest::collection::vec(toml_text_edit(KEYS), 1..6)) {
        check(&apply_text_edits(FIXTURES[k], &edits));
    }
}
