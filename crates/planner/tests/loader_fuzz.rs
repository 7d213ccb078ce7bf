//! Property fuzz of the scenario-file loader: random byte strings and random mutations of the
//! valid fixtures never panic; every failure is a located error (file and line).

use modex_planner::scenario::parse_scenario_str;
use proptest::prelude::*;

const FIXTURES: [&str; 4] = [
    include_str!("../../../fixtures/scenarios/case-study.toml"),
    include_str!("../../../fixtures/scenarios/local-minima/sphere-on-line.toml"),
    include_str!("../../../fixtures/scenarios/local-minima/narrow-gap.toml"),
    include_str!("../../../fixtures/scenarios/local-minima/rubble.toml"),
];

/// One edit of a text: delete, insert or replace a byte-range with characters that matter to
/// TOML and to our numbers.
#[derive(Clone, Debug)]
enum Edit {
    Delete(usize, usize),
    Insert(usize, String),
    Replace(usize, usize, String),
}

fn token() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("=".to_string()),
        Just("[".to_string()),
        Just("]]".to_string()),
        Just("\"".to_string()),
        Just("\n".to_string()),
        Just("-1e309".to_string()),
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("0".to_string()),
        Just("1e-300".to_string()),
        Just("count = 100000".to_string()),
        Just("radius_mm = -1".to_string()),
        Just("[[obstacles]]".to_string()),
        Just("robot = \"nope\"".to_string()),
        "[ -~]{0,12}",
        "\\PC{0,4}",
    ]
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<usize>(), 0usize..40).prop_map(|(a, n)| Edit::Delete(a, n)),
        (any::<usize>(), token()).prop_map(|(a, t)| Edit::Insert(a, t)),
        (any::<usize>(), 0usize..20, token()).prop_map(|(a, n, t)| Edit::Replace(a, n, t)),
    ]
}

/// Applies edits at char boundaries (positions are taken modulo the length).
fn apply(text: &str, edits: &[Edit]) -> String {
    let mut s = text.to_string();
    let boundary = |s: &str, at: usize| -> usize {
        let mut i = if s.is_empty() { 0 } else { at % (s.len() + 1) };
        while !s.is_char_boundary(i) {
            i -= 1;
        }
        i
    };
    for e in edits {
        match e {
            Edit::Delete(a, n) => {
                let i = boundary(&s, *a);
                let j = boundary(&s, i + n);
                s.replace_range(i..j.max(i), "");
            }
            Edit::Insert(a, t) => {
                let i = boundary(&s, *a);
                s.insert_str(i, t);
            }
            Edit::Replace(a, n, t) => {
                let i = boundary(&s, *a);
                let j = boundary(&s, i + n);
                s.replace_range(i..j.max(i), t);
            }
        }
    }
    s
}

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
    fn mutated_fixtures_never_panic(k in 0usize..4, edits in proptest::collection::vec(edit(), 1..6)) {
        check(&apply(FIXTURES[k], &edits));
    }
}
