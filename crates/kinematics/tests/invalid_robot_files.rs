//! The malformed-robot-file corpus (`fixtures/invalid/*.toml`): every file must be rejected,
//! without a panic, by an error that names the file, points at the expected line and key and
//! says what is wrong. The valid fixtures (`fixtures/robots/*.toml`) must all load.
//!
//! Each corpus file starts with header comments:
//!
//! ```toml
//! # expect: <a substring the Display of the error must contain>
//! # expect-key: <the exact RobotFileError.key; empty (or the line left out) for syntax errors>
//! # expect-line: <the 1-based line the error must point at>
//! # why: <what is wrong>
//! ```

use modex_kinematics::parse_robot_str;
use std::fmt::Write as _;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};

/// The corpus must not shrink below this many files.
const MIN_CORPUS: usize = 30;

fn fixtures(dir: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures")
        .join(dir)
}

/// The `*.toml` files of `dir`, sorted by name.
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

/// What a corpus file's header promises about its error.
#[derive(Debug, Default)]
struct Expectation {
    substring: Option<String>,
    key: Option<String>,
    line: Option<usize>,
    why: bool,
}

/// How one corpus file fared.
enum Outcome {
    /// Rejected as its header says.
    Rejected,
    /// Everything that is wrong.
    Failed(Vec<String>),
}

/// Reads the header from the file's leading comment lines.
fn expectation(text: &str) -> Result<Expectation, String> {
    let mut exp = Expectation::default();
    for line in text
        .lines()
        .map(str::trim)
        .take_while(|l| l.starts_with('#'))
    {
        let body = line.trim_start_matches('#').trim();
        if let Some(v) = body.strip_prefix("expect:") {
            exp.substring = Some(v.trim().to_string());
        } else if let Some(v) = body.strip_prefix("expect-key:") {
            exp.key = Some(v.trim().to_string());
        } else if let Some(v) = body.strip_prefix("expect-line:") {
            let n = v
                .trim()
                .parse::<usize>()
                .map_err(|e| format!("bad `# expect-line:` {:?}: {e}", v.trim()))?;
            exp.line = Some(n);
        } else if body.starts_with("why:") {
            exp.why = true;
        }
    }
    match (&exp.substring, exp.line) {
        (None, _) => Err("the header has no `# expect:` line".into()),
        (Some(s), _) if s.is_empty() => Err("the `# expect:` substring is empty".into()),
        (_, None) => Err("the header has no `# expect-line:` line".into()),
        _ if !exp.why => Err("the header has no `# why:` line".into()),
        _ => Ok(exp),
    }
}

/// Checks one corpus file.
fn check_invalid(path: &Path) -> Outcome {
    let name = file_name(path);
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) => return Outcome::Failed(vec![format!("cannot read: {e}")]),
    };
    let exp = match expectation(&text) {
        Ok(exp) => exp,
        Err(e) => return Outcome::Failed(vec![e]),
    };
    let result = match catch_unwind(AssertUnwindSafe(|| parse_robot_str(&text, &name))) {
        Ok(r) => r,
        Err(payload) => {
            return Outcome::Failed(vec![format!("PANICKED: {}", panic_message(&*payload))]);
        }
    };
    let err = match result {
        Ok(loaded) => {
            return Outcome::Failed(vec![format!(
                "was ACCEPTED (a loader gap): {} modules, {} warnings {:?}",
                loaded.description.modules.len(),
                loaded.warnings.len(),
                loaded
                    .warnings
                    .iter()
                    .map(ToString::to_string)
                    .collect::<Vec<_>>()
            )]);
        }
        Err(e) => e,
    };
    let shown = err.to_string();
    let mut problems = Vec::new();
    let substring = exp.substring.unwrap_or_default();
    if !shown.contains(&substring) {
        problems.push(format!("the error does not contain {substring:?}"));
    }
    let key = exp.key.unwrap_or_default();
    if err.key != key {
        problems.push(format!("key {:?}, expected {key:?}", err.key));
    }
    if Some(err.line) != exp.line {
        problems.push(format!(
            "line {}, expected {}",
            err.line,
            exp.line.unwrap_or_default()
        ));
    }
    if err.file != name || !shown.contains(&name) {
        problems.push(format!("the error does not name the file {name:?}"));
    }
    if problems.is_empty() {
        return Outcome::Rejected;
    }
    problems.push(format!("the error was: {shown}"));
    Outcome::Failed(problems)
}

#[test]
fn every_invalid_robot_file_is_rejected_with_a_located_error() {
    let dir = fixtures("invalid");
    let files = toml_files(&dir);
    let mut report = String::new();
    let mut failing = 0;
    for path in &files {
        match check_invalid(path) {
            Outcome::Rejected => {}
            Outcome::Failed(problems) => {
                failing += 1;
                let _ = writeln!(report, "{}:", file_name(path));
                for p in problems {
                    let _ = writeln!(report, "    {p}");
                }
            }
        }
    }
    assert!(
        failing == 0,
        "{failing} of {} invalid robot files failed:\n{report}",
        files.len()
    );
    assert!(
        files.len() >= MIN_CORPUS,
        "the invalid corpus {} has {} files, expected at least {MIN_CORPUS}",
        dir.display(),
        files.len()
    );
}

#[test]
fn every_valid_robot_file_loads() {
    let dir = fixtures("robots");
    let files = toml_files(&dir);
    assert!(!files.is_empty(), "no robot files in {}", dir.display());
    let mut report = String::new();
    for path in &files {
        let name = file_name(path);
        let text = std::fs::read_to_string(path).expect("readable fixture");
        match catch_unwind(AssertUnwindSafe(|| parse_robot_str(&text, &name))) {
            Ok(Ok(_)) => {}
            Ok(Err(e)) => {
                let _ = writeln!(report, "{name}: rejected: {e}");
            }
            Err(payload) => {
                let _ = writeln!(report, "{name}: PANICKED: {}", panic_message(&*payload));
            }
        }
    }
    assert!(report.is_empty(), "valid robot files failed:\n{report}");
}

/// The grams hint only where the value in grams is a plausible mass.
#[test]
fn a_mass_is_called_grams_only_when_it_could_be() {
    let path = fixtures("invalid").join("87-mass-absurd-not-grams.toml");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{e}"));
    let absurd = parse_robot_str(&text, "87.toml")
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(
        absurd.contains("must be <= 1000 kg") && !absurd.contains("grams"),
        "{absurd}"
    );
    let grams = parse_robot_str(&text.replace("mass = 1e308", "mass = 5000.0"), "g.toml")
        .err()
        .map(|e| e.to_string())
        .unwrap_or_default();
    assert!(
        grams.contains("this looks like grams (did you mean 5.0 kg?)"),
        "{grams}"
    );
}
