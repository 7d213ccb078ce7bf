//! `xtask reproduce planning` (SPEC E9 planner and IK parts): the experiment finds the O1
//! influence window within SPEC check 37's bounds, shows OCA improving the link clearance to
//! O2 (check 21), lets the tangential term escape check 36's local minimum, fills the baseline
//! table, and gives every claim a verdict; the command line writes Fig. 22 and its files.

use std::path::PathBuf;
use std::process::Command;
use xtask::reproduce::planning::{self, BASELINE_SCENES, PlanningStudy, RRT_TRIALS};
use xtask::reproduce::{Budget, Config, Verdict};

fn full_run() -> PlanningStudy {
    planning::run(&Config::new(Budget::Full).expect("the embedded robot")).expect("E9 runs")
}

fn claim_verdict(r: &PlanningStudy, id: &str) -> Verdict {
    r.claims
        .iter()
        .find(|c| c.id == id)
        .unwrap_or_else(|| panic!("claim {id} missing"))
        .verdict
}

#[test]
fn planning_meets_checks_21_36_and_37() {
    let r = full_run();

    // SPEC check 37: the window starts in [0.12, 0.25] s and ends in [0.45, 0.70] s; the
    // clearance to O1 is at least 2.5 mm; the tool is within 4 mm of the goal by 3.5 s.
    let o1 = &r.o1_influence;
    let (start, end) = (
        o1.start_s.expect("the path enters O1's influence"),
        o1.end_s.expect("and leaves it"),
    );
    assert!((0.12..=0.25).contains(&start), "window starts at {start} s");
    assert!((0.45..=0.70).contains(&end), "window ends at {end} s");
    assert!(o1.check37_window_met);
    assert!(
        r.min_o1_clearance_mm >= 2.5,
        "clearance to O1 {} mm",
        r.min_o1_clearance_mm
    );
    let t4 = r
        .within_goal_sphere_s
        .expect("the plan reaches the goal sphere");
    assert!(t4 <= 3.5, "within 4 mm of the goal only at {t4} s");
    // The claims these numbers decide agree with them.
    assert_eq!(
        claim_verdict(&r, "E9-recalculation-window"),
        Verdict::UnderAssumptions
    );
    assert_eq!(
        claim_verdict(&r, "E9-goal-sphere"),
        Verdict::UnderAssumptions
    );

    // SPEC check 21 on the timed reference: OCA improves the link clearance to O2, and O2
    // enters the 10 mm surface of influence without it; no run exceeds a rate or joint limit.
    let ik = &r.ik;
    let (with, without) = (ik.with_oca_clearance_mm, ik.without_oca_clearance_mm);
    assert!(
        with > without,
        "OCA does not help: {with} mm with, {without} mm without"
    );
    assert!(with >= 5.0, "clearance with OCA {with} mm");
    assert!(
        without < 10.0,
        "O2 must enter the 10 mm SOI without OCA: {without} mm"
    );
    assert!(ik.check21_timed_met && ik.check21_native_met);
    assert_eq!(claim_verdict(&r, "E9-oca"), Verdict::UnderAssumptions);
    assert_eq!(
        ik.runs.len(),
        7,
        "3 settings × 2 references + the sensing run"
    );
    for run in &ik.runs {
        assert!(
            run.worst_rate_excess <= 1e-9,
            "{}: rate limit exceeded by {}",
            run.label,
            run.worst_rate_excess
        );
        assert!(run.within_joint_limits, "{}", run.label);
        assert_eq!(run.peak_rate_over_limit.len(), 7, "{}", run.label);
        assert!(
            run.peak_rate_over_limit.iter().all(|p| *p <= 1.0 + 1e-9),
            "{}: {:?}",
            run.label,
            run.peak_rate_over_limit
        );
        // A run with O2 reports a clearance; the obstacle-free ones have none.
        assert_eq!(run.min_link_clearance_mm.is_some(), run.o2, "{}", run.label);
    }
    let free = ik
        .runs
        .iter()
        .find(|run| run.label == "timed, no obstacle")
        .expect("the obstacle-free timed run");
    assert!(free.error_to_goal_mm <= 2.0 && free.error_to_goal_rad <= 0.015);
    let sensing = ik
        .runs
        .iter()
        .find(|run| run.reference == "re-planned")
        .expect("the sensing run");
    assert!(
        !sensing.replans_s.is_empty(),
        "the sensing run never re-planned"
    );
    assert!(sensing.revealed_s.iter().all(|o| o.time.is_some()));

    // SPEC check 36: plain APF stalls at the midpoint ball, the tangential term escapes it.
    assert_eq!(
        r.check36.tangential.status,
        modex_planner::PlanStatus::Converged
    );
    assert_ne!(r.check36.plain.status, modex_planner::PlanStatus::Converged);
    assert!(r.check36.plain.final_goal_distance_mm > r.planner.options.goal_reached_mm);
    assert_eq!(
        claim_verdict(&r, "tangential-escape"),
        Verdict::UnderAssumptions
    );

    // The baseline table: every scene × 3 planners, RRT with RRT_TRIALS trials, times
    // measured, clearances of what each planner checks.
    assert_eq!(r.baselines.len(), 3 * BASELINE_SCENES.len());
    assert_eq!(r.rrt.trials, RRT_TRIALS);
    assert_eq!(
        r.rrt_trials.len() as u64,
        RRT_TRIALS * BASELINE_SCENES.len() as u64
    );
    for row in &r.baselines {
        assert!(row.median_time_ms > 0.0, "{row:?}");
        assert!((0.0..=1.0).contains(&row.success_rate), "{row:?}");
        assert_eq!(
            row.success_rate,
            row.successes as f64 / row.trials as f64,
            "{row:?}"
        );
        if row.planner.starts_with("RRT") {
            assert_eq!(row.trials, RRT_TRIALS);
            assert_eq!(row.clearance_of, "link capsules");
            assert!(row.final_goal_distance_mm.is_none());
        } else {
            assert_eq!(row.trials, 1);
            assert_eq!(row.clearance_of, "tool point");
            assert!(row.final_goal_distance_mm.is_some_and(f64::is_finite));
        }
    }

    // The claims and errata this experiment reports.
    for id in [
        "E9-recalculation-window",
        "E9-segment-region",
        "E9-oscillating-segment",
    ] {
        claim_verdict(&r, id);
    }
    // The path is one smooth detour: the oscillation claim follows its reversal count.
    assert_eq!(
        claim_verdict(&r, "E9-oscillating-segment"),
        if o1.oscillating {
            Verdict::UnderAssumptions
        } else {
            Verdict::NotReproduced
        }
    );
    assert_eq!(o1.oscillating, o1.lateral_velocity_reversals >= 2);
    let ids: Vec<&str> = r.errata.iter().map(|e| e.id.as_str()).collect();
    assert_eq!(ids, ["D3.2", "D2.22", "D2.24", "D2.23"]);
    assert!(r.errata.iter().all(|e| !e.evidence.is_empty()));
}

fn out_dir() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("modex-planning-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

#[test]
fn reproduce_planning_writes_its_files() {
    let out = out_dir();
    // The files are the same at either budget; the quick one writes them sooner.
    let run = Command::new(env!("CARGO_BIN_EXE_xtask"))
        .args(["reproduce", "planning", "--quick", "--no-views", "--out"])
        .arg(&out)
        .output()
        .expect("xtask runs");
    assert!(
        run.status.success(),
        "reproduce planning failed:\n{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let dir = out.join("planning");
    for file in [
        "fig22_tool_path.svg",
        "fig_o1_clearance.svg",
        "fig_ik.svg",
        "report.md",
        "baselines.csv",
        "path.csv",
        "rrt_trials.csv",
        "summary.json",
    ] {
        let path = dir.join(file);
        let len = std::fs::metadata(&path)
            .unwrap_or_else(|e| panic!("{} missing: {e}", path.display()))
            .len();
        assert!(len > 0, "{} is empty", path.display());
    }
    let fig = std::fs::read_to_string(dir.join("fig22_tool_path.svg")).unwrap();
    assert!(fig.contains("<svg"), "not an SVG");
    for projection in ["x–y", "x–z", "y–z"] {
        assert!(
            fig.contains(projection),
            "Fig. 22 lacks the {projection} panel"
        );
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["experiment"], "planning");
    assert_eq!(summary["budget"], "quick");
    let report = std::fs::read_to_string(dir.join("report.md")).unwrap();
    for section in ["## Claims", "## Errata", "## Baselines"] {
        assert!(report.contains(section), "report.md lacks {section}");
    }
    let _ = std::fs::remove_dir_all(&out);
}
