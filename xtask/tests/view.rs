//! `cargo xtask view` without a browser: the data a page carries are the exact poses of the
//! run's rows (checked against the mission loop's own record of the tool and an independent
//! FK), and broken inputs are clear errors that write nothing. Rendering is checked in
//! Chromium by `tests/browser.rs`. three.js is replaced here by a stub package
//! (`MODEX_THREE_DIR`), so these tests need neither npm nor the network.

// Helpers outside #[test] functions unwrap too: a failure there is the test's failure.
#![allow(clippy::unwrap_used)]

mod common;

use base64::Engine as _;
use common::{fresh_dir, xtask};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Output;

fn case_study() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures/scenarios/case-study.toml")
}

/// A folder that looks like the three package to the viewer, with stub scripts.
fn stub_three(dir: &Path) -> PathBuf {
    let three = dir.join("three");
    std::fs::create_dir_all(three.join("build")).unwrap();
    std::fs::create_dir_all(three.join("examples/jsm/controls")).unwrap();
    std::fs::write(
        three.join("package.json"),
        r#"{"name":"three","version":"0.170.0"}"#,
    )
    .unwrap();
    std::fs::write(
        three.join("build/three.module.min.js"),
        "export const REVISION = 'stub-three';",
    )
    .unwrap();
    std::fs::write(
        three.join("examples/jsm/controls/OrbitControls.js"),
        "import { EventDispatcher } from 'three'; export class OrbitControls {}",
    )
    .unwrap();
    three
}

/// `cargo xtask run case-study --quick --out DIR`.
fn quick_run(dir: &Path) -> PathBuf {
    let out = dir.join("run");
    let o = xtask()
        .arg("run")
        .arg(case_study())
        .args(["--quick", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    out
}

fn view(dir: &Path, args: &[&str]) -> Output {
    xtask()
        .env("MODEX_THREE_DIR", dir.join("three"))
        .arg("view")
        .args(args)
        .arg("--no-screenshot")
        .output()
        .unwrap()
}

fn decode(v: &Value) -> Vec<u8> {
    base64::engine::general_purpose::STANDARD
        .decode(v.as_str().expect("a base64 string"))
        .unwrap()
}
fn f64s(v: &Value) -> Vec<f64> {
    decode(v)
        .chunks_exact(8)
        .map(|c| f64::from_le_bytes(c.try_into().unwrap()))
        .collect()
}

/// The JSON a page carries.
fn page_data(html: &str) -> Value {
    let start = html
        .find(r#"<script type="application/json" id="view-data">"#)
        .expect("the data element")
        + r#"<script type="application/json" id="view-data">"#.len();
    let end = start + html[start..].find("</script>").unwrap();
    serde_json::from_str(&html[start..end]).unwrap()
}

/// steps.csv rows: the header's column indices and the rows' numbers.
fn csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines
        .next()
        .unwrap()
        .split(',')
        .map(str::to_string)
        .collect();
    let rows = lines
        .map(|l| {
            l.split(',')
                .map(|f| f.parse::<f64>().unwrap_or(f64::NAN))
                .collect()
        })
        .collect();
    (header, rows)
}

#[test]
fn a_view_carries_the_exact_poses_of_the_runs_rows() {
    let dir = fresh_dir("view-poses");
    stub_three(&dir);
    let run = quick_run(&dir);
    let html_path = dir.join("case-study.html");
    let o = view(
        &dir,
        &[
            "dissertation-7dof",
            "--run",
            run.to_str().unwrap(),
            "-o",
            html_path.to_str().unwrap(),
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let html = std::fs::read_to_string(&html_path).unwrap();
    assert!(html.contains("stub-three"), "three.js is inlined");
    assert!(!html.contains("{{"), "every placeholder is filled");
    let data = page_data(&html);
    let file = modex_sim::load_mission_file(&case_study()).unwrap();
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("summary.json")).unwrap()).unwrap();
    let tracks = data["tracks"].as_array().unwrap();
    assert_eq!(tracks.len(), file.missions.len());
    assert_eq!(data["obstacles"].as_array().unwrap().len(), 2);
    for (k, (track, mission)) in tracks.iter().zip(&file.missions).enumerate() {
        let entry = &summary["runs"][k];
        let (header, rows) = csv(&run
            .join(entry["folder"].as_str().unwrap())
            .join("steps.csv"));
        let col = |name: &str| header.iter().position(|h| h == name).unwrap();
        let n = mission.model.nq();
        let q_cols: Vec<usize> = (0..n).map(|j| col(&format!("q_{j}"))).collect();
        let tool_cols = [col("tool_x_m"), col("tool_y_m"), col("tool_z_m")];
        let times = f64s(&track["times"]);
        let q = f64s(&track["q"]);
        let tool = f64s(&track["tool"]);
        let executed = mission.executed_model().unwrap();
        // 60 frames per simulated second over the run's rows, the last row included.
        let end = rows.last().unwrap()[0];
        assert_eq!(
            times.len(),
            (end * 60.0 - 1e-9).ceil() as usize + 1,
            "track {k}: frames"
        );
        assert_eq!(*times.last().unwrap(), end);
        for (f, t) in times.iter().enumerate() {
            let row = rows
                .iter()
                .find(|r| r[0] == *t)
                .unwrap_or_else(|| panic!("track {k}: frame time {t} is no row's"));
            let q_row: Vec<f64> = q_cols.iter().map(|c| row[*c]).collect();
            assert_eq!(&q[f * n..(f + 1) * n], &q_row[..], "track {k} frame {f}: q");
            let fk = modex_kinematics::tool_pose(&executed, &q_row)
                .unwrap()
                .translation;
            for i in 0..3 {
                // The page's tool is FK of the executed (plant) model at the row's q; the
                // mission loop wrote the plant's tool into the row itself.
                assert!(
                    (tool[3 * f + i] - fk[i]).abs() <= 1e-12,
                    "track {k} frame {f}"
                );
                assert!(
                    (tool[3 * f + i] - row[tool_cols[i]]).abs() <= 1e-12,
                    "track {k} frame {f}: the page's tool {} vs the run's {}",
                    tool[3 * f + i],
                    row[tool_cols[i]]
                );
            }
        }
        let events = entry["events"].as_array().unwrap();
        assert_eq!(track["events"].as_array().unwrap().len(), events.len());
    }
    // Replacing its own view needs no --force; the stdout names the file.
    let again = view(
        &dir,
        &[
            "dissertation-7dof",
            "--run",
            run.to_str().unwrap(),
            "--mission",
            "6",
            "-o",
            html_path.to_str().unwrap(),
        ],
    );
    assert!(
        again.status.success(),
        "{}",
        String::from_utf8_lossy(&again.stderr)
    );
    assert!(String::from_utf8_lossy(&again.stdout).contains("case-study.html"));
    let one = page_data(&std::fs::read_to_string(&html_path).unwrap());
    assert_eq!(one["tracks"].as_array().unwrap().len(), 1);
    assert!(
        one["tracks"][0]["label"]
            .as_str()
            .unwrap()
            .starts_with("6: lqr")
    );
}

#[test]
fn a_robot_alone_and_in_its_scene() {
    let dir = fresh_dir("view-robot");
    stub_three(&dir);
    for (args, obstacles) in [
        (vec!["hyper-10"], 0),
        (
            vec![
                "dissertation-7dof",
                "--scenario",
                case_study().to_str().unwrap(),
            ],
            2,
        ),
    ] {
        let out = dir.join("robot.html");
        let mut a = args.clone();
        a.extend(["-o", out.to_str().unwrap()]);
        let o = view(&dir, &a);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let data = page_data(&std::fs::read_to_string(&out).unwrap());
        assert_eq!(data["obstacles"].as_array().unwrap().len(), obstacles);
        assert_eq!(data["tracks"][0]["frames"], 1);
    }
}

#[test]
fn broken_runs_and_inputs_are_errors_that_name_the_file() {
    let dir = fresh_dir("view-errors");
    stub_three(&dir);
    let run = quick_run(&dir);
    let out = dir.join("out.html");
    let args = |run: &Path| {
        vec![
            "dissertation-7dof".to_string(),
            "--run".into(),
            run.display().to_string(),
            "-o".into(),
            out.display().to_string(),
        ]
    };
    let fails = |args: &[String], needle: &str| {
        let a: Vec<&str> = args.iter().map(String::as_str).collect();
        let o = view(&dir, &a);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{needle}: {err}");
        assert!(err.contains(needle), "expected `{needle}` in: {err}");
        assert!(!out.exists(), "nothing is written for bad input ({needle})");
    };
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(run.join("summary.json")).unwrap()).unwrap();
    let steps = run
        .join(summary["runs"][1]["folder"].as_str().unwrap())
        .join("steps.csv");
    let original = std::fs::read_to_string(&steps).unwrap();

    // A run file cut mid-row (a killed writer, a full disk).
    let cut = &original[..original.len() - 40];
    std::fs::write(&steps, cut).unwrap();
    let lines = cut.lines().count();
    fails(&args(&run), &format!("steps.csv: line {lines} has"));
    // A number that is not one.
    let mut bad = original.clone();
    let at = bad.find('\n').unwrap() + 1;
    bad.insert(at, 'x');
    std::fs::write(&steps, &bad).unwrap();
    fails(
        &args(&run),
        "steps.csv: line 2: column 1: `x0e0` is not a number",
    );
    // A deleted one.
    std::fs::remove_file(&steps).unwrap();
    fails(&args(&run), "steps.csv: cannot read");
    std::fs::write(&steps, &original).unwrap();
    // The robot is not the run's.
    let mut other = args(&run);
    other[0] = "jpl-serpentine".into();
    fails(&other, "not of `jpl-serpentine`");
    // A mission index the run does not have.
    let mut missing = args(&run);
    missing.extend(["--mission".into(), "8".into()]);
    fails(&missing, "--mission 8");
    // The scenario changed since the run.
    let edited = dir.join("edited.toml");
    let text = std::fs::read_to_string(case_study()).unwrap();
    let robot =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../fixtures/robots/dissertation-7dof.toml");
    let text = text.replace("radius_mm = 8.0", "radius_mm = 9.0").replace(
        "robot = \"dissertation-7dof\"",
        &format!("robot = {:?}", robot.display().to_string()),
    );
    std::fs::write(&edited, text).unwrap();
    let mut changed = args(&run);
    changed.extend(["--scenario".into(), edited.display().to_string()]);
    fails(&changed, "another configuration");
    // A corrupt summary.
    std::fs::write(run.join("summary.json"), "{\"runs\": [").unwrap();
    fails(&args(&run), "summary.json: not valid JSON");
    // Not a run folder at all.
    fails(
        &args(&dir.join("nowhere")),
        "the output folder of `cargo xtask run`",
    );
    // A file of the user's is not replaced without --force.
    std::fs::write(&out, "my notes").unwrap();
    let o = view(&dir, &["dissertation-7dof", "-o", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("is not a modex view"));
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "my notes");
}

#[test]
fn a_joint_trajectory_file_is_animated_with_exact_poses() {
    let dir = fresh_dir("view-trajectory");
    stub_three(&dir);
    let model = modex_kinematics::dissertation_7dof();
    // Joint names for some columns, q_j for the others, an extra column, 100 rows at 100 Hz.
    let mut csv = String::from("t_s,m1_extension,q_1,m1_pitch,q_3,q_4,q_5,m3_joint,note\n");
    let q_at = |k: usize| -> Vec<f64> {
        let s = k as f64 / 99.0;
        vec![
            0.02 * s,
            0.5 * s,
            0.4 * s,
            0.01 * s,
            -0.3 * s,
            0.6 * s,
            0.2 * s,
        ]
    };
    for k in 0..100 {
        let q = q_at(k);
        let cells: Vec<String> = q.iter().map(|x| format!("{x:e}")).collect();
        csv.push_str(&format!("{:e},{},x\n", k as f64 * 0.01, cells.join(",")));
    }
    let file = dir.join("reach.csv");
    std::fs::write(&file, &csv).unwrap();
    let out = dir.join("reach.html");
    let o = view(
        &dir,
        &[
            "dissertation-7dof",
            "--trajectory",
            file.to_str().unwrap(),
            "--fps",
            "20",
            "-o",
            out.to_str().unwrap(),
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let data = page_data(&std::fs::read_to_string(&out).unwrap());
    let track = &data["tracks"][0];
    let times = f64s(&track["times"]);
    let tool = f64s(&track["tool"]);
    // 20 frames per simulated second over 0.99 s: t = 0, 0.05, …, 0.95 and the last row.
    assert_eq!(times.len(), 21);
    assert_eq!(*times.last().unwrap(), 99.0 * 0.01);
    for (f, t) in times.iter().enumerate() {
        let k = (t / 0.01).round() as usize;
        let p = modex_kinematics::tool_pose(&model, &q_at(k))
            .unwrap()
            .translation;
        for i in 0..3 {
            assert!((tool[3 * f + i] - p[i]).abs() <= 1e-12, "frame {f}");
        }
    }
    assert!(track["planned"].is_null(), "a bare trajectory has no plan");
    // A missing joint column is named.
    std::fs::write(&file, csv.replace("m3_joint", "wrist")).unwrap();
    let o = view(
        &dir,
        &[
            "dissertation-7dof",
            "--trajectory",
            file.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
        ],
    );
    assert_eq!(o.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("no column for joint 6 (`q_6` or `m3_joint`)"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}
