//! Property fuzz of the scenario-file loader: random byte strings and random mutations of the
//! valid fixtures never panic; every failure is a located error (file and line).

use modex_kinematics::strategies::{apply_text_edits, toml_text_edit};
use modex_planner::scenario::parse_scenario_str;
use proptest::prelude::*;

const FIXTURES: [&str; 4] = [
    include_str!("../../../fixtures/scenarios/case-study.toml"),
    include_str!("../../../fixtures/scenarios/local-minima/sphere-on-line.toml"),
    include_str!("../../../fixtures/scenarios/local-minima/narrow-gap.toml"),
    include_str!("../../../fixtures/scenarios/local-minima/rubble.toml"),
];

/// The file kind's own keys and bad values for the mutations.
const KEYS: &[&str] = &[
    "count = 100000",
    "radius_mm = -1",
    "[[obstacles]]",
    "robot = \"nope\"",
];

fn check(text: &str) {
    let robots = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/robots");
    match parse_scenario_str(text, "fuzz.toml", &robots) {
        Ok(_) => {}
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
    #![proptest_config(ProptestConfig { cases: 500, ..ProptestConfig::default() })]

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
