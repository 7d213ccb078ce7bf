//! The malformed-scenario corpus (`fixtures/scenarios/invalid/`) through the mission loader:
//! every file is rejected with the located error its header expects — the scenario-level cases
//! (read through `modex-planner`) and the mission sections' own (`# loader: mission`).

#[path = "../../planner/tests/corpus/mod.rs"]
mod corpus;

use corpus::*;
use modex_planner::PlannerError;
use modex_sim::SimError;
use std::fmt::Write as _;
use std::path::Path;

#[test]
fn every_invalid_file_is_rejected_by_the_mission_loader_with_a_located_error() {
    let dir = fixtures("scenarios/invalid");
    let robots = fixtures("robots");
    let files = toml_files(&dir);
    let load = |text: &str, name: &str, robots: &Path| match modex_sim::mission::parse_mission_file(
        text, name, robots,
    ) {
        Ok(f) => Ok(f.scenario.name),
        Err(SimError::Planner(PlannerError::ScenarioFile(e))) => Err(*e),
        Err(other) => Ok(format!("(not a located file error: {other})")),
    };
    let (mut report, mut failing, mut mission_cases) = (String::new(), 0, 0);
    for path in &files {
        let text = std::fs::read_to_string(path).unwrap_or_default();
        mission_cases += usize::from(is_mission_case(&text));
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
        "{failing} of {} files failed:\n{report}",
        files.len()
    );
    assert!(mission_cases >= 20, "only {mission_cases} mission cases");
}
