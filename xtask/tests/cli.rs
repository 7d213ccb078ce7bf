//! The command line: eval prints the documented JSON; bad input is a clear error with a
//! non-zero exit code; export never overwrites without --force.

mod common;

use common::{merge, merge_ok, read, run_parallel_shards, run_single_shard, tmp, xtask};

#[test]
fn eval_prints_poses_and_jacobians() {
    let states = tmp("states.json");
    std::fs::write(&states, r#"[{"q": [0, 0, 0, 0, 0, 0, 0]}, {"q": [0.01, 0.3, 0.2, 0.02, -1.0, 0.5, 0.1], "qd": [0,0,0,0,0,0,0]}]"#).unwrap();
    let out = xtask()
        .args(["eval", "--robot", "dissertation-7dof", "--states"])
        .arg(&states)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let first = &v[0];
    assert_eq!(first["tool_pose"][2][3].as_f64(), Some(0.4));
    assert_eq!(first["link_poses"].as_array().map(Vec::len), Some(7));
    assert_eq!(first["jacobian_space"].as_array().map(Vec::len), Some(6));
    assert_eq!(first["jacobian_space"][0].as_array().map(Vec::len), Some(7));
    assert_eq!(v.as_array().map(Vec::len), Some(2));
    for key in [
        "mass_matrix",
        "coriolis_matrix",
        "rnea_dq",
        "rnea_dqd",
        "gravity_dq",
        "aba_dq",
        "aba_dqd",
        "minverse",
    ] {
        assert_eq!(first[key].as_array().map(Vec::len), Some(7), "{key}");
        assert_eq!(first[key][6].as_array().map(Vec::len), Some(7), "{key}");
    }
    for key in ["rnea", "aba", "nonlinear_effects", "gravity"] {
        assert_eq!(v[1][key].as_array().map(Vec::len), Some(7), "{key}");
    }
    // At rest with zero torque, ABA is pure gravity: the extension joints fall (q̈ < 0).
    assert!(first["aba"][0].as_f64().unwrap() < 0.0);
}

#[test]
fn eval_rejects_bad_states_with_a_message() {
    for (text, needle) in [
        (r#"[{"q": [0, 0, 0]}]"#, "q has 3 entries, expected 7"),
        (r#"[{"q": [0, 0, 0, 0, 0, 0, "x"]}]"#, "states.json:1:"),
        (
            r#"[{"q": [0, 0, 0, 0, 0, 0, 0], "qdot": []}]"#,
            "unknown field `qdot`",
        ),
        (
            r#"[{"q": [0, 0, 0, 0, 0, 0, 0], "qd": [1]}]"#,
            "qd has 1 entries",
        ),
        (r#"[{"q": [0, 0, 0, 0, 0, 0, 1e999]}]"#, "states.json:1:"),
        // Finite inputs whose results overflow: named, not printed as null.
        (
            r#"[{"q": [0, 0, 0, 0, 0, 0, 0], "qd": [1e308, 1e308, 1e308, 1e308, 1e308, 1e308, 1e308]}]"#,
            "is not finite: the state overflows f64",
        ),
    ] {
        let states = tmp("bad-states.json");
        std::fs::write(&states, text).unwrap();
        let out = xtask()
            .args(["eval", "--states"])
            .arg(&states)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{text} was accepted");
        assert!(
            err.contains(needle),
            "{text}: stderr does not mention `{needle}`: {err}"
        );
    }
}

#[test]
fn export_does_not_overwrite_without_force() {
    let path = tmp("robot.urdf");
    std::fs::write(&path, "mine").unwrap();
    let out = xtask()
        .args(["export", "urdf", "dissertation-7dof", "-o"])
        .arg(&path)
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert_eq!(std::fs::read_to_string(&path).unwrap(), "mine");
    let out = xtask()
        .args(["export", "urdf", "hyper-3", "--force", "-o"])
        .arg(&path)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(std::fs::read_to_string(&path).unwrap().contains("m3_pitch"));
    let out = xtask()
        .args(["export", "mjcf", "no-such-robot"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("neither a file nor a known robot"));
}

fn summary(dir: &std::path::Path, experiment: &str) -> serde_json::Value {
    let text = std::fs::read_to_string(dir.join(experiment).join("summary.json"))
        .expect("the experiment wrote its summary");
    serde_json::from_str(&text).expect("summary.json is JSON")
}

#[test]
fn reproduce_analysis_experiments_state_their_claims() {
    let out = tmp("reproduce-analysis");
    let status = xtask()
        .args([
            "reproduce",
            "singularity",
            "manipulability",
            "workspace",
            "--no-views",
            "--out",
        ])
        .arg(&out)
        .status()
        .expect("xtask runs");
    assert!(status.success());
    // Every figure exists.
    for f in [
        "workspace/fig18_module_workspace.svg",
        "workspace/fig19_module_vs_jpl_link.svg",
        "workspace/fig20_projections.svg",
        "singularity/fig_singular_s1.svg",
        "manipulability/fig_manipulability_ellipsoids.svg",
    ] {
        let text = std::fs::read_to_string(out.join(f)).expect("figure exists");
        assert!(text.starts_with("<svg") && text.contains("</svg>"), "{f}");
    }
    // The numbers are asserted on the typed results (the experiments' unit tests); here, that
    // the command serialises them: every claim's verdict is one of the three words.
    for experiment in ["singularity", "manipulability", "workspace"] {
        let s = summary(&out, experiment);
        assert_eq!(s["experiment"], experiment);
        let claims = s["claims"].as_array().expect("claims");
        assert!(!claims.is_empty(), "{experiment}");
        for claim in claims {
            assert!(
                [
                    "reproduced",
                    "reproduced under stated assumptions",
                    "not reproduced"
                ]
                .contains(&claim["verdict"].as_str().expect("verdict")),
                "{claim}"
            );
        }
    }
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn a_sweep_in_four_parallel_shards_merges_to_the_single_shard_result() {
    let config = tmp("sweep.toml");
    std::fs::write(
        &config,
        "kind = \"design\"\n[candidates]\npopulation = 8\nseed = 3\n[problem]\nworkspace_samples = 2000\nmanipulability_samples = 50\n",
    )
    .expect("write the config");
    let (one, four) = (tmp("sweep-1"), tmp("sweep-4"));
    run_single_shard(&config, &one);
    // Four shards as four concurrent processes.
    run_parallel_shards(&config, 4, &four);
    for dir in [&one, &four] {
        merge_ok(dir, Some(&config));
    }
    assert_eq!(read(&one, "merged.json"), read(&four, "merged.json"));
    let manifest: serde_json::Value =
        serde_json::from_slice(&read(&four, "manifest.json")).expect("JSON");
    assert_eq!(manifest["task_count"], 8);
    assert_eq!(manifest["shard_count"], 4);
    assert_eq!(manifest["kind"], "design");
    // Shard files from before the kind was recorded still merge (as a design sweep).
    let shard = one.join("shard-0000-of-0001.json");
    let mut file: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&shard).expect("the shard file")).expect("JSON");
    assert_eq!(file["kind"], "design");
    file.as_object_mut().expect("an object").remove("kind");
    std::fs::write(&shard, serde_json::to_vec_pretty(&file).expect("JSON")).expect("written");
    let table = read(&one, "table.csv");
    merge_ok(&one, None);
    assert_eq!(read(&one, "table.csv"), table);
    // A missing shard is an error naming the missing tasks.
    std::fs::remove_file(four.join("shard-0001-of-0004.json")).expect("remove a shard");
    let out = merge(&four, None);
    assert!(!out.status.success());
    let msg = String::from_utf8_lossy(&out.stderr);
    assert!(msg.contains("missing task ids [1, 5]"), "{msg}");
    // A bad shard argument is a clear error.
    let out = xtask()
        .arg("sweep")
        .arg(&config)
        .args(["--shard", "4/4", "--out"])
        .arg(&four)
        .output()
        .expect("xtask runs");
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("4/4"));
}

#[test]
fn reproduce_never_overwrites_a_foreign_folder_silently() {
    let out = tmp("foreign");
    std::fs::create_dir_all(&out).expect("a folder");
    std::fs::write(out.join("notes.txt"), "mine").expect("a user file");
    let run = |force: bool| {
        let mut c = xtask();
        c.args(["reproduce", "manipulability", "--out"]).arg(&out);
        if force {
            c.arg("--force");
        }
        c.output().expect("xtask runs")
    };
    let refused = run(false);
    assert!(!refused.status.success());
    assert!(String::from_utf8_lossy(&refused.stderr).contains("--force"));
    assert!(!out.join("manipulability").exists());
    assert!(run(true).status.success());
    // Now it is a modex folder of this configuration: a re-run needs no --force, and the
    // user's file is still there.
    assert!(run(false).status.success());
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).expect("kept"),
        "mine"
    );
    assert!(out.join("index.html").exists());
}

#[test]
fn reproduce_case_study_runs_the_whole_pipeline() {
    use xtask::reproduce::{Budget, Config, case_study, write};
    let study = case_study::run(&Config::new(Budget::Full).expect("config")).expect("case study");
    // The sensors revealed obstacles and the planner re-planned; OCA kept the links clear.
    assert!(!study.kinematic.replans_s.is_empty());
    assert!(study.kinematic.min_link_clearance_m > 0.0);
    // SMC and law B complete; law A diverges and is reported as such, never as a success.
    for r in &study.runs {
        match r.controller.as_str() {
            "belbic-smc-law-a" => assert!(!r.completed && !r.reached, "{r:?}"),
            _ => {
                assert!(r.completed, "{} on {}", r.controller, r.plant);
                assert!(
                    r.final_position_error_m < 0.02,
                    "{} on {}",
                    r.controller,
                    r.plant
                );
            }
        }
    }
    let out = tmp("case-study");
    let dir = out.join("case-study");
    write(&study, &dir, Budget::Full).expect("written");
    for f in [
        "fig22_tool_path.svg",
        "fig23_task_errors.svg",
        "fig24_joint_errors.svg",
        "summary.json",
        "report.md",
    ] {
        assert!(dir.join(f).exists(), "{f}");
    }
    let replay: serde_json::Value =
        serde_json::from_str(&text(&dir.join("mujoco_replay_input.json"))).expect("JSON");
    assert_eq!(replay["tau"].as_array().expect("rows").len(), 1000);
}

/// A file's text.
fn text(path: &std::path::Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn example_mission() -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures/missions/rubble-arm.toml")
}

#[test]
fn run_writes_a_mission_and_keeps_other_configurations() {
    let out = common::fresh_dir("run-rubble");
    let run = |scenario: &std::path::Path, out: &std::path::Path| {
        xtask()
            .arg("run")
            .arg(scenario)
            .args(["--quick", "--out"])
            .arg(out)
            .output()
            .unwrap()
    };
    let o = run(&example_mission(), &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary: serde_json::Value =
        serde_json::from_str(&text(&out.join("summary.json"))).unwrap();
    assert_eq!(summary["budget"], "quick");
    assert_eq!(summary["robot"], "arms/three-module-arm.toml");
    let hash = summary["config_hash"].as_str().unwrap().to_string();
    let runs = summary["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 1);
    let r = &runs[0];
    assert!(r["verdict"]["verdict"].is_string(), "{r}");
    assert!(!r["verdict_text"].as_str().unwrap().is_empty());
    let folder = out.join(r["folder"].as_str().unwrap());
    let csv = text(&folder.join("steps.csv"));
    let ticks = r["ticks"].as_u64().unwrap();
    assert_eq!(
        csv.lines().count() as u64,
        ticks + 1,
        "a header and one row per tick"
    );
    assert!(
        !csv.contains("NaN") && !csv.contains(",nan"),
        "no NaN passed off as data"
    );
    for f in [
        "tool_path.svg",
        "clearance.svg",
        "errors.svg",
        "joint_rates.svg",
    ] {
        assert!(folder.join(f).is_file(), "{f}");
    }
    assert!(out.join("report.md").is_file());
    // The same configuration again: allowed, same hash.
    let again = run(&example_mission(), &out);
    assert!(
        again.status.success(),
        "{}",
        String::from_utf8_lossy(&again.stderr)
    );
    // Another configuration into the same folder: refused with exit code 2, nothing touched.
    let other = tmp("other-mission.toml");
    std::fs::write(
        &other,
        text(&example_mission()).replace("seed = 5\n", "seed = 6\n"),
    )
    .unwrap();
    std::fs::create_dir_all(other.parent().unwrap().join("arms")).unwrap();
    std::fs::copy(
        example_mission()
            .parent()
            .unwrap()
            .join("arms/three-module-arm.toml"),
        other.parent().unwrap().join("arms/three-module-arm.toml"),
    )
    .unwrap();
    let before = text(&out.join("summary.json"));
    let refused = run(&other, &out);
    assert_eq!(refused.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&refused.stderr).contains("another configuration"));
    assert_eq!(text(&out.join("summary.json")), before);
    assert!(before.contains(&hash));
}

#[test]
fn run_refuses_a_bad_scenario_with_its_location_and_writes_nothing() {
    let bad = tmp("bad-mission.toml");
    std::fs::write(
        &bad,
        text(&example_mission()).replace("switching_gain = [", "switching_gain = [-"),
    )
    .unwrap();
    std::fs::create_dir_all(bad.parent().unwrap().join("arms")).unwrap();
    std::fs::copy(
        example_mission()
            .parent()
            .unwrap()
            .join("arms/three-module-arm.toml"),
        bad.parent().unwrap().join("arms/three-module-arm.toml"),
    )
    .unwrap();
    let out = tmp("bad-mission-out");
    let _ = std::fs::remove_dir_all(&out);
    let o = xtask()
        .arg("run")
        .arg(&bad)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("bad-mission.toml:"), "{err}");
    assert!(err.contains("controller[0].switching_gain[0]"), "{err}");
    assert!(!out.exists(), "nothing is written for a bad scenario");
}

/// `tune --quick` writes the front, its figure and tuned tables; running it again continues
/// from the checkpoint to the same report; a bad file is a located input error (exit 2).
#[test]
fn tune_quick_writes_a_front_and_resumes_from_its_checkpoint() {
    let out = common::fresh_dir("tune-e8-smc");
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let config = root.join("fixtures/tuning/e8-smc.toml");
    let tune = || {
        let o = xtask()
            .arg("tune")
            .arg(&config)
            .args(["--quick", "--out"])
            .arg(&out)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_slice::<serde_json::Value>(&read(&out, "report.json")).unwrap()
    };
    let first = tune();
    let front = first["front"].as_array().unwrap();
    assert!(!front.is_empty(), "a feasible front");
    let csv = String::from_utf8(read(&out, "front.csv")).unwrap();
    assert_eq!(csv.lines().count(), front.len() + 1);
    assert!(
        String::from_utf8(read(&out, "front.svg"))
            .unwrap()
            .contains("<svg")
    );
    let knee = String::from_utf8(read(&out, "smc-boundary-layer-knee.toml")).unwrap();
    assert!(knee.contains("[[controller]]") && knee.contains("law = \"smc\""));
    let again = tune();
    for key in ["config_hash", "front", "population", "baseline"] {
        assert_eq!(first[key], again[key], "{key}");
    }

    // A folder of something else is not written into without --force.
    let other = common::fresh_dir("tune-not-a-run");
    std::fs::write(other.join("notes.txt"), "mine").unwrap();
    let o = xtask()
        .arg("tune")
        .arg(&config)
        .args(["--quick", "--out"])
        .arg(&other)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--force"));
    assert_eq!(
        std::fs::read_dir(&other).unwrap().count(),
        1,
        "nothing written"
    );

    let bad = tmp("bad-tuning.toml");
    std::fs::write(
        &bad,
        std::fs::read_to_string(&config)
            .unwrap()
            .replace("name = \"boundary_layer\"", "name = \"boundary_width\""),
    )
    .unwrap();
    let o = xtask()
        .arg("tune")
        .arg(&bad)
        .arg("--quick")
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("bad-tuning.toml:") && err.contains("boundary_width"),
        "{err}"
    );
}

/// A tuning run advanced generation by generation from shards (`--shard I/N`, `--merge`)
/// writes the same front and population as one `tune`; a merge with a shard missing is
/// refused and changes nothing.
#[test]
fn tune_in_shards_and_merges_equals_one_process() {
    let dir = common::fresh_dir("tune-sharded");
    let config = dir.join("small.toml");
    std::fs::write(
        &config,
        "name = \"small\"\n[task]\nrobot = \"e8\"\nreference = \"e8\"\nduration_s = 2.5\n\
         step_s = 1e-4\ndisturbance = \"eq78\"\nuncertainty = 0.1\ndraws = 2\nseed = 3\n\
         [controller]\nlaw = \"smc\"\nsliding_slope = 5.0\nswitching_gain = [4.0, 2.0, 1.5]\n\
         boundary_layer = [0.05, 0.5, 0.5]\n\
         [[parameter]]\nname = \"boundary_layer\"\nrelative = true\nlower = 0.01\nupper = 10.0\nscale = \"log\"\n\
         [[parameter]]\nname = \"switching_gain\"\nrelative = true\nlower = 0.1\nupper = 10.0\nscale = \"log\"\n\
         [scoring]\nerror_scale = [0.001, 0.01, 0.01]\ngain_condition = \"diagonal\"\n\
         [search]\npopulation = 4\ngenerations = 1\nseed = 2\n",
    )
    .unwrap();
    let tune = |out: &std::path::Path, extra: &[&str]| {
        xtask()
            .arg("tune")
            .arg(&config)
            .arg("--out")
            .arg(out)
            .args(extra)
            .output()
            .unwrap()
    };
    let whole = dir.join("whole");
    let o = tune(&whole, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let sharded = dir.join("sharded");
    // Generation 0's merge without shard 1 is refused.
    assert!(tune(&sharded, &["--shard", "0/2"]).status.success());
    let o = tune(&sharded, &["--merge"]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        !sharded.join("checkpoint.json").exists(),
        "nothing advanced"
    );
    for g in 0..2 {
        for shard in ["1/2", "0/2"] {
            let o = tune(&sharded, &["--shard", shard]);
            assert!(
                o.status.success(),
                "g{g} {shard}: {}",
                String::from_utf8_lossy(&o.stderr)
            );
        }
        let o = tune(&sharded, &["--merge"]);
        assert!(
            o.status.success(),
            "g{g}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(
            sharded
                .join(format!("generation-{g}/manifest.json"))
                .exists()
        );
    }
    let json = |d: &std::path::Path| {
        serde_json::from_slice::<serde_json::Value>(&read(d, "report.json")).unwrap()
    };
    let (a, b) = (json(&whole), json(&sharded));
    for key in [
        "config_hash",
        "front",
        "population",
        "baseline",
        "evaluations",
    ] {
        assert_eq!(a[key], b[key], "{key}");
    }
    assert_eq!(read(&whole, "front.csv"), read(&sharded, "front.csv"));
    // A finished run has nothing left to shard.
    let o = tune(&sharded, &["--shard", "0/2"]);
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("nothing to run"));
}
