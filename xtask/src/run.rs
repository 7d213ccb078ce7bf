//! `cargo xtask run SCENARIO.toml`: the mission loop of `modex-sim` on any robot and scene,
//! with its outputs — `summary.json` (verdicts, events, clearances, errors, timings, seeds,
//! config hash), per mission `steps.csv` (streamed, one row per tick), figures and a
//! `report.md`.

use crate::figures::{Panel, Series, line_plot, panels};
use crate::output::{CommandError, write_atomic, write_json};
use modex_kinematics::ObstacleShape;
use modex_sim::mission::{
    Mission, MissionEvent, MissionFile, MissionObserver, MissionRun, MissionStep, RecordedStep,
    StepRecorder, Uncertainty,
};
use rayon::prelude::*;
use serde_json::{Value, json};
use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// The length of a `--quick` mission (s): enough to see the first re-plans.
pub const QUICK_SECONDS: f64 = 0.5;
/// Ticks between the rows the figures draw.
const FIGURE_EVERY: u64 = 10;

/// The default output folder of a scenario file: `target/run/<file stem>`.
pub fn default_out(scenario: &Path, quick: bool) -> PathBuf {
    let stem = scenario
        .file_stem()
        .map_or_else(|| "run".into(), |s| s.to_string_lossy().into_owned());
    crate::output::workspace_root()
        .join(if quick {
            "target/run-quick"
        } else {
            "target/run"
        })
        .join(stem)
}

/// The configuration hash: the scenario text, its robot file's text when it names one, and
/// the budget.
pub fn config_hash(file: &MissionFile, text: &str, quick: bool) -> String {
    let mut all = String::from(text);
    all.push_str(&modex_kinematics::to_robot_toml(
        &file.scenario.robot_description,
    ));
    if quick {
        all.push_str("\nquick\n");
    }
    format!("{:016x}", modex_sweep::fnv1a64(all.as_bytes()))
}

/// Refuses a folder holding another configuration's results (or anything else) unless `force`.
fn check_out(out: &Path, hash: &str, force: bool) -> Result<(), CommandError> {
    let nonempty = std::fs::read_dir(out).is_ok_and(|mut d| d.next().is_some());
    if !nonempty || force {
        return Ok(());
    }
    let previous = std::fs::read_to_string(out.join("summary.json"))
        .ok()
        .and_then(|t| serde_json::from_str::<Value>(&t).ok())
        .and_then(|v| v["config_hash"].as_str().map(str::to_string));
    match previous {
        Some(p) if p == hash => Ok(()),
        Some(p) => Err(CommandError::Input(format!(
            "{} holds the run of another configuration (config hash {p}, now {hash}); pass --force to replace it or --out to write elsewhere",
            out.display()
        ))),
        None => Err(CommandError::Input(format!(
            "{} is not empty and holds no modex run (no summary.json with a config hash); pass --force to write into it or --out to write elsewhere",
            out.display()
        ))),
    }
}

/// A mission's folder name: its index, controller and plant.
fn run_folder(k: usize, m: &Mission) -> String {
    let slug = |s: &str| {
        s.chars()
            .map(|c| {
                if c.is_ascii_alphanumeric() {
                    c.to_ascii_lowercase()
                } else {
                    '-'
                }
            })
            .collect::<String>()
            .split('-')
            .filter(|p| !p.is_empty())
            .collect::<Vec<_>>()
            .join("-")
    };
    match &m.control {
        None => format!("{k}-kinematic"),
        Some(c) => format!("{k}-{}-{}", slug(&c.label), slug(&c.plant.label)),
    }
}

/// Streams ticks to `steps.csv`, keeps every tenth for the figures, advances the progress bar.
struct Recorder {
    csv: std::io::BufWriter<std::fs::File>,
    error: Option<String>,
    figures: StepRecorder,
    bar: indicatif::ProgressBar,
}

impl Recorder {
    fn header(n: usize, controlled: bool) -> String {
        let mut h = String::from(
            "t_s,waypoint,planner_status,ref_x_m,ref_y_m,ref_z_m,tool_x_m,tool_y_m,tool_z_m,main_task_error_m,main_task_error_rad,active_oca_rows,velocity_scale,clamped_joints,reference_clearance_m,clearance_m,goal_distance_m",
        );
        for j in 0..n {
            let _ = write!(h, ",q_ref_{j}");
        }
        for j in 0..n {
            let _ = write!(h, ",qd_ref_{j}");
        }
        if controlled {
            for j in 0..n {
                let _ = write!(h, ",q_{j}");
            }
            for j in 0..n {
                let _ = write!(h, ",tau_{j}");
            }
        }
        h.push('\n');
        h
    }
}

/// A number for CSV: full precision, `inf` spelled out (never a NaN passed off as data).
fn num(x: f64) -> String {
    if x.is_finite() {
        format!("{x:e}")
    } else if x.is_nan() {
        "nan".into()
    } else if x > 0.0 {
        "inf".into()
    } else {
        "-inf".into()
    }
}

impl MissionObserver for Recorder {
    fn step(&mut self, s: &MissionStep<'_>) {
        self.figures.step(s);
        if s.tick.is_multiple_of(100) {
            self.bar.inc(100);
        }
        if self.error.is_some() {
            return;
        }
        let tool = s.plant.map_or(s.reference_tool, |p| p.tool).translation;
        let r = s.reference.pose.translation;
        let mut line = format!(
            "{},{},{:?},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            num(s.time),
            s.waypoint,
            s.planner_status,
            num(r.x),
            num(r.y),
            num(r.z),
            num(tool.x),
            num(tool.y),
            num(tool.z),
            num(s.main_task_error.0),
            num(s.main_task_error.1),
            s.active_constraints,
            num(s.velocity_scale),
            s.clamped_joints,
            num(s.reference_clearance),
            num(s.clearance),
            num(s.goal_distance)
        );
        for v in s.q_reference.iter().chain(s.qd_reference) {
            line.push(',');
            line.push_str(&num(*v));
        }
        if let Some(p) = s.plant {
            for v in p.q.iter().chain(p.tau) {
                line.push(',');
                line.push_str(&num(*v));
            }
        }
        line.push('\n');
        if let Err(e) = self.csv.write_all(line.as_bytes()) {
            self.error = Some(e.to_string());
        }
    }

    fn event(&mut self, e: &MissionEvent) {
        self.figures.event(e);
    }
}

/// One finished mission: the run, the kept ticks, the wall time.
struct Finished {
    folder: String,
    run: MissionRun,
    steps: Vec<RecordedStep>,
    seconds: f64,
    mission: Mission,
}

/// Loads, runs and writes. `quick` caps every mission at [`QUICK_SECONDS`].
pub fn run(
    scenario: &Path,
    out: Option<&Path>,
    quick: bool,
    force: bool,
) -> Result<(), CommandError> {
    let text = std::fs::read_to_string(scenario)
        .map_err(|e| CommandError::Input(format!("{}: cannot read: {e}", scenario.display())))?;
    let mut file =
        modex_sim::load_mission_file(scenario).map_err(|e| CommandError::Input(e.to_string()))?;
    for w in &file.scenario.robot_warnings {
        eprintln!("warning: {w}");
    }
    if quick {
        for m in &mut file.missions {
            m.duration = m.duration.min(QUICK_SECONDS);
        }
    }
    let hash = config_hash(&file, &text, quick);
    let out = out.map_or_else(|| default_out(scenario, quick), Path::to_path_buf);
    check_out(&out, &hash, force)?;
    std::fs::create_dir_all(&out).map_err(|e| format!("cannot create {}: {e}", out.display()))?;
    let total: u64 = file
        .missions
        .iter()
        .map(|m| (m.duration / m.dt).round() as u64 + 1)
        .sum();
    let bar = crate::output::progress_bar(total);
    bar.set_message(file.scenario.name.clone());
    let started = std::time::Instant::now();
    let finished: Vec<Finished> = file
        .missions
        .par_iter()
        .enumerate()
        .map(|(k, m)| -> Result<Finished, String> {
            let folder = run_folder(k, m);
            let dir = out.join(&folder);
            std::fs::create_dir_all(&dir)
                .map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
            let csv_path = dir.join("steps.csv");
            let tmp = dir.join(format!(".steps.csv.tmp{}-{k}", std::process::id()));
            let f = std::fs::File::create(&tmp)
                .map_err(|e| format!("cannot write {}: {e}", tmp.display()))?;
            let mut rec = Recorder {
                csv: std::io::BufWriter::new(f),
                error: None,
                figures: StepRecorder::every(FIGURE_EVERY),
                bar: bar.clone(),
            };
            rec.csv
                .write_all(Recorder::header(m.model.nq(), m.control.is_some()).as_bytes())
                .map_err(|e| e.to_string())?;
            let t0 = std::time::Instant::now();
            let run = modex_sim::run_mission(m, &mut rec).map_err(|e| e.to_string())?;
            let seconds = t0.elapsed().as_secs_f64();
            if let Some(e) = rec.error.take() {
                return Err(format!("cannot write {}: {e}", csv_path.display()));
            }
            rec.csv
                .flush()
                .map_err(|e| format!("cannot write {}: {e}", csv_path.display()))?;
            drop(rec.csv);
            std::fs::rename(&tmp, &csv_path)
                .map_err(|e| format!("cannot write {}: {e}", csv_path.display()))?;
            Ok(Finished {
                folder,
                run,
                steps: rec.figures.finish(),
                seconds,
                mission: m.clone(),
            })
        })
        .collect::<Result<_, _>>()?;
    bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    for f in &finished {
        write_figures(&out.join(&f.folder), &file, f)?;
    }
    let summary = summary_json(&file, scenario, &hash, quick, wall, &finished);
    write_json(&out.join("summary.json"), &summary)?;
    write_atomic(
        &out.join("report.md"),
        report_md(&file, &finished).as_bytes(),
    )?;
    for f in &finished {
        eprintln!(
            "{} [{}]: {} ({:.2} s)",
            f.folder,
            f.run.controller.as_deref().unwrap_or("kinematic"),
            f.run.verdict,
            f.seconds
        );
    }
    eprintln!(
        "run: {} ({} missions, {wall:.2} s)",
        out.display(),
        finished.len()
    );
    Ok(())
}

fn seeds(m: &Mission) -> Value {
    match &m.control {
        None => json!({}),
        Some(c) => json!({
            "uncertainty": match c.plant.uncertainty { Uncertainty::Seeded { seed, .. } => Some(seed), _ => None },
            "disturbance": match c.plant.disturbance { modex_sim::mission::DisturbanceModel::Eq79 { seed, .. } => Some(seed), _ => None },
        }),
    }
}

fn summary_json(
    file: &MissionFile,
    scenario: &Path,
    hash: &str,
    quick: bool,
    wall: f64,
    finished: &[Finished],
) -> Value {
    let s = &file.scenario;
    json!({
        "scenario": scenario.display().to_string(),
        "name": s.name,
        "robot": s.robot,
        "config_hash": hash,
        "revision": crate::output::git_revision(),
        "budget": if quick { "quick" } else { "full" },
        "duration_defaulted": file.duration_defaulted,
        "wall_time_s": wall,
        "note": "null stands for +inf (no obstacle in range) or an undefined value",
        "runs": finished.iter().map(|f| json!({
            "folder": f.folder,
            "controller": f.run.controller,
            "plant": f.run.plant,
            "seed": seeds(&f.mission),
            "duration_s": f.mission.duration,
            "dt_s": f.mission.dt,
            "verdict": f.run.verdict,
            "verdict_text": f.run.verdict.to_string(),
            "reached": f.run.verdict.reached(),
            "ticks": f.run.ticks,
            "time_s": f.run.time,
            "wall_time_s": f.seconds,
            "events": f.run.events,
            "metrics": f.run.metrics,
        })).collect::<Vec<_>>(),
    })
}

fn report_md(file: &MissionFile, finished: &[Finished]) -> String {
    let s = &file.scenario;
    let mut md = format!(
        "# Mission `{}`\n\nRobot `{}` ({} joints), {} obstacles, {} waypoint(s) before the goal.\n\n| run | controller | plant | verdict | min clearance (mm) | final goal error (mm, rad) | max main-task error (mm) | re-plans | wall time (s) |\n|---|---|---|---|---|---|---|---|---|\n",
        s.name,
        s.robot,
        s.model.nq(),
        s.world.scene.obstacles.len(),
        s.waypoints.len()
    );
    for f in finished {
        let m = &f.run.metrics;
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {} | {:.3}, {:.4} | {:.2} | {} | {:.2} |",
            f.folder,
            f.run.controller.as_deref().unwrap_or("—"),
            f.run.plant.as_deref().unwrap_or("—"),
            f.run.verdict.to_string().replace('|', "\\|"),
            m.min_clearance.map_or("—".into(), |c| format!(
                "{:.2} at {:.3} s",
                c.value * 1e3,
                c.time
            )),
            m.final_goal_error.0 * 1e3,
            m.final_goal_error.1,
            m.max_main_task_error.value * 1e3,
            m.replans,
            f.seconds
        );
    }
    md.push_str("\n## Events\n\n");
    for f in finished {
        let _ = writeln!(md, "### {}\n", f.folder);
        for e in &f.run.events {
            let _ = writeln!(
                md,
                "- t = {:.3} s: {}",
                e.time,
                serde_json::to_string(&e.kind).unwrap_or_default()
            );
        }
        md.push('\n');
        let _ = writeln!(
            md,
            "Figures: `{0}/tool_path.svg`, `{0}/clearance.svg`, `{0}/errors.svg`, `{0}/joint_rates.svg`; data `{0}/steps.csv`.\n",
            f.folder
        );
    }
    md
}

/// (a, b) of a point in projection `plane` (0: x–y, 1: x–z, 2: y–z), in mm.
fn project(p: [f64; 3], plane: usize) -> (f64, f64) {
    let (a, b) = [(0, 1), (0, 2), (1, 2)][plane];
    (p[a] * 1e3, p[b] * 1e3)
}

/// The outline of an obstacle in a projection (mm): a circle for a ball, the projected
/// bounding box of its points otherwise.
fn outline(o: &modex_kinematics::Obstacle, plane: usize) -> Vec<(f64, f64)> {
    let g = &o.world_from_obstacle;
    let c = g.translation.to_array();
    let corners: Vec<[f64; 3]> = match &o.shape {
        ObstacleShape::Ball { radius } => {
            let (x, y) = project(c, plane);
            return (0..=48)
                .map(|k| {
                    let t = f64::from(k) * std::f64::consts::TAU / 48.0;
                    (x + radius * 1e3 * t.cos(), y + radius * 1e3 * t.sin())
                })
                .collect();
        }
        ObstacleShape::Cuboid { half_extents: h } => (0..8)
            .map(|k| {
                let s = |bit: usize| if k & bit == 0 { -1.0 } else { 1.0 };
                [s(1) * h[0], s(2) * h[1], s(4) * h[2]]
            })
            .collect(),
        ObstacleShape::Capsule { a, b, radius } => {
            let mut v = Vec::new();
            for p in [a, b] {
                for k in 0..8 {
                    let s = |bit: usize| if k & bit == 0 { -radius } else { *radius };
                    v.push([p[0] + s(1), p[1] + s(2), p[2] + s(4)]);
                }
            }
            v
        }
        ObstacleShape::ConvexHull { points } => points.clone(),
        ObstacleShape::TriMesh { vertices, .. } => vertices.clone(),
    };
    let pts: Vec<(f64, f64)> = corners
        .iter()
        .map(|p| {
            project(
                g.transform_point(glam::DVec3::from_array(*p)).to_array(),
                plane,
            )
        })
        .collect();
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for (x, y) in pts {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    vec![(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)]
}

fn write_figures(dir: &Path, file: &MissionFile, f: &Finished) -> Result<(), String> {
    let s = &file.scenario;
    let steps = &f.steps;
    let names = ["x–y", "x–z", "y–z"];
    let axes = [
        ("x (mm)", "y (mm)"),
        ("x (mm)", "z (mm)"),
        ("y (mm)", "z (mm)"),
    ];
    let mut list = Vec::new();
    for plane in 0..3 {
        let mut series = vec![
            Series {
                label: "planned tool path".into(),
                points: steps
                    .iter()
                    .map(|r| project(r.reference_position, plane))
                    .collect(),
            },
            Series {
                label: if f.mission.control.is_some() {
                    "executed tool path (plant)".into()
                } else {
                    "resolved tool path".into()
                },
                points: steps.iter().map(|r| project(r.tool, plane)).collect(),
            },
        ];
        let many = s.world.scene.obstacles.len() > 6;
        for (i, o) in s.world.scene.obstacles.iter().enumerate() {
            series.push(Series {
                label: match (many, i) {
                    (false, _) => o.name.clone(),
                    (true, 0) => format!("obstacles ({})", s.world.scene.obstacles.len()),
                    (true, _) => String::new(),
                },
                points: outline(o, plane),
            });
        }
        let goal = s.goal.pose.translation.to_array();
        let (gx, gy) = project(goal, plane);
        series.push(Series {
            label: format!("goal ({:.0} mm sphere)", s.goal_reached * 1e3),
            points: (0..=48)
                .map(|k| {
                    let t = f64::from(k) * std::f64::consts::TAU / 48.0;
                    (
                        gx + s.goal_reached * 1e3 * t.cos(),
                        gy + s.goal_reached * 1e3 * t.sin(),
                    )
                })
                .collect(),
        });
        list.push(Panel {
            title: format!("tool path, {}", names[plane]),
            x_label: axes[plane].0.into(),
            y_label: axes[plane].1.into(),
            series,
            equal_axes: true,
            lines: true,
        });
    }
    panels(
        &dir.join("tool_path.svg"),
        &format!("{}: tool path among the obstacles", s.name),
        &list,
        3,
    )?;
    let finite = |v: f64| v.is_finite();
    line_plot(
        &dir.join("clearance.svg"),
        "Smallest link–obstacle clearance (true scene)",
        "t (s)",
        "clearance (mm)",
        &[
            Series {
                label: "executed".into(),
                points: steps
                    .iter()
                    .filter(|r| finite(r.clearance))
                    .map(|r| (r.time, r.clearance * 1e3))
                    .collect(),
            },
            Series {
                label: "R_o (surface of influence)".into(),
                points: vec![
                    (0.0, s.surface_of_influence * 1e3),
                    (f.run.time, s.surface_of_influence * 1e3),
                ],
            },
            Series {
                label: "0 (contact)".into(),
                points: vec![(0.0, 0.0), (f.run.time, 0.0)],
            },
        ],
    )?;
    let mut error_series = vec![
        Series {
            label: "resolver main-task error".into(),
            points: steps
                .iter()
                .map(|r| (r.time, r.main_task_error.0 * 1e3))
                .collect(),
        },
        Series {
            label: "tool to goal".into(),
            points: steps
                .iter()
                .map(|r| (r.time, r.goal_distance * 1e3))
                .collect(),
        },
    ];
    if f.mission.control.is_some() {
        error_series.push(Series {
            label: "tracking (plant tool vs reference tool)".into(),
            points: steps
                .iter()
                .filter_map(|r| r.tracking_error.map(|e| (r.time, e.0 * 1e3)))
                .filter(|p| p.1.is_finite())
                .collect(),
        });
    }
    line_plot(
        &dir.join("errors.svg"),
        "Tracking errors",
        "t (s)",
        "error (mm)",
        &error_series,
    )?;
    let limits: Vec<f64> = s.model.joints.iter().map(|j| j.limits.velocity).collect();
    let mut rate_series: Vec<Series> = s
        .model
        .joints
        .iter()
        .enumerate()
        .map(|(j, joint)| Series {
            label: joint.name.clone(),
            points: steps
                .iter()
                .map(|r| (r.time, r.qd_reference[j].abs() / limits[j]))
                .collect(),
        })
        .collect();
    rate_series.push(Series {
        label: "limit".into(),
        points: vec![(0.0, 1.0), (f.run.time, 1.0)],
    });
    line_plot(
        &dir.join("joint_rates.svg"),
        "Joint rates against their limits",
        "t (s)",
        "|q̇_j| / q̇_max,j",
        &rate_series,
    )
}
