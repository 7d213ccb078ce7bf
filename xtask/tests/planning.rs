//! `xtask reproduce planning` (SPEC E9 planner and IK parts): the experiment runs, draws Fig. 22,
//! finds the O1 influence window within SPEC check 37's bounds, shows OCA improving the link
//! clearance to O2 (check 21), writes the baseline table, and gives every claim a verdict.

use std::path::PathBuf;
use std::process::Command;

fn out_dir() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("modex-planning-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

fn number(v: &serde_json::Value, what: &str) -> f64 {
    v.as_f64()
        .unwrap_or_else(|| panic!("{what} is not a number: {v}"))
}

#[test]
fn reproduce_planning_meets_checks_21_and_37() {
    let out = out_dir();
    let run = Command::new(env!("CARGO_BIN_EXE_xtask"))
        .args(["reproduce", "planning", "--out"])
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
    ] {
        let path = dir.join(file);
        let len = std::fs::metadata(&path)
            .unwrap_or_else(|e| panic!("{} missing: {e}", path.display()))
            .len();
        assert!(len > 0, "{} is empty", path.display());
    }
    let fig = std::fs::read_to_string(dir.join("fig22_tool_path.svg")).unwrap();
    assert!(
        fig.starts_with("<svg") || fig.contains("<svg"),
        "not an SVG"
    );
    for projection in ["x–y", "x–z", "y–z"] {
        assert!(
            fig.contains(projection),
            "Fig. 22 lacks the {projection} panel"
        );
    }

    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["experiment"], "planning");
    assert!(summary["seed"].is_u64());

    // SPEC check 37: the window starts in [0.12, 0.25] s and ends in [0.45, 0.70] s; the
    // clearance to O1 is at least 2.5 mm; the tool is within 4 mm of the goal by 3.5 s.
    let o1 = &summary["o1_influence"];
    let (start, end) = (
        number(&o1["start_s"], "window start"),
        number(&o1["end_s"], "window end"),
    );
    assert!((0.12..=0.25).contains(&start), "window starts at {start} s");
    assert!((0.45..=0.70).contains(&end), "window ends at {end} s");
    let clearance = number(&summary["min_o1_clearance_mm"], "O1 clearance");
    assert!(clearance >= 2.5, "clearance to O1 {clearance} mm");
    let t4 = number(&summary["within_goal_sphere_s"], "4 mm time");
    assert!(t4 <= 3.5, "within 4 mm of the goal only at {t4} s");

    // SPEC check 21 on the timed reference: OCA improves the link clearance to O2.
    let ik = &summary["ik"];
    let with = number(&ik["with_oca_clearance_mm"], "clearance with OCA");
    let without = number(&ik["without_oca_clearance_mm"], "clearance without OCA");
    assert!(
        with > without,
        "OCA does not help: {with} mm with, {without} mm without"
    );
    assert!(
        without < 10.0,
        "O2 must enter the 10 mm SOI without OCA: {without} mm"
    );
    for r in ik["runs"].as_array().expect("IK runs") {
        let excess = number(&r["worst_rate_excess"], "rate excess");
        assert!(
            excess <= 1e-9,
            "{}: rate limit exceeded by {excess}",
            r["label"]
        );
        assert_eq!(r["within_joint_limits"], true, "{}", r["label"]);
    }

    // The baseline table: 4 scenes × 3 planners, RRT with 20 trials, times measured.
    let rows = summary["baselines"].as_array().expect("baseline rows");
    assert_eq!(rows.len(), 12);
    for r in rows {
        assert!(number(&r["median_time_ms"], "time") > 0.0, "{r}");
        let rate = number(&r["success_rate"], "success rate");
        assert!((0.0..=1.0).contains(&rate), "{r}");
        if r["planner"].as_str().unwrap_or("").starts_with("RRT") {
            assert_eq!(r["trials"], 20);
            assert_eq!(r["clearance_of"], "link capsules");
        } else {
            assert_eq!(r["clearance_of"], "tool point");
        }
    }

    // Every claim has one of the three verdicts; the errata carry their fields.
    let claims = summary["claims"].as_array().expect("claims");
    assert!(claims.len() >= 2);
    for c in claims {
        let verdict = c["verdict"].as_str().unwrap_or("");
        assert!(
            [
                "reproduced",
                "reproduced under stated assumptions",
                "not reproduced"
            ]
            .contains(&verdict),
            "claim {} has verdict `{verdict}`",
            c["id"]
        );
    }
    for id in [
        "E9-recalculation-window",
        "E9-segment-region",
        "E9-oscillating-segment",
    ] {
        assert!(claims.iter().any(|c| c["id"] == id), "claim {id} missing");
    }
    for e in summary["errata"].as_array().expect("errata") {
        for key in ["id", "equation", "printed", "corrected", "evidence"] {
            assert!(e[key].is_string(), "erratum without {key}: {e}");
        }
    }
    let _ = std::fs::remove_dir_all(&out);
}
