//! Experiment `planning` (SPEC E9 planner and IK parts; §2.6, §2.8; checks 21, 36, 37): the
//! potential-field plan of the case study with the tangential escape term against plain APF
//! (Fig. 22), the O1 influence window and region against the dissertation's 0.2–0.5 s and
//! (5–15, 5–20, 410–420) mm, the velocity-level OCA-IK on the planner's timed reference with
//! and without O2 and OCA (and driven by the range sensors and re-planning), and the baseline
//! table on the local-minima scenes (tangential APF, plain APF, RRT-Connect).

use crate::figures::{Panel, Series, line_plot, panels};
use crate::output::{workspace_root, write_atomic, write_json};
use crate::reproduce::{Budget, Claim, Experiment, verdict};
use glam::DVec3;
use modex_kinematics::{Model, Obstacle, Scene, tool_pose};
use modex_lie::{Se3, Twist, so3};
use modex_planner::metrics::{
    InfluenceWindow, influence_windows, oscillation, point_clearance, polyline_length, turning,
};
use modex_planner::rrt::{CapsuleChecker, tip_positions};
use modex_planner::{
    FieldEvaluation, PathSample, Plan, PlanStatus, PlannerOptions, PotentialField, Reference,
    RrtOptions, Scenario, TimingOptions, load_scenario, plan, reference_of, rrt_connect,
};
use modex_redundancy::{
    JointTrajectory, OcaOptions, ResolverOptions, SampledReference, StepRecord, TaskSample, resolve,
};
use modex_sim::mission::{EventKind, Mission, StepRecorder};
use modex_sim::{load_mission_file, run_mission};
use serde_json::{Value, json};
use std::fmt::Write as _;
use std::path::Path;
use std::time::Instant;

/// Seed of the RRT-Connect baseline (stream k = trial k).
pub const SEED: u64 = 0;
/// RRT-Connect trials per scene (streams 0..RRT_TRIALS of [`SEED`]).
pub const RRT_TRIALS: u64 = 20;
/// Repetitions of each potential-field plan whose wall time is the median.
pub const TIMING_REPETITIONS: usize = 21;
/// The IK sample period (s): 1 kHz, SPEC E9.
pub const IK_DT: f64 = 1e-3;
/// The local-minima scenes of the baseline table, in `fixtures/scenarios/local-minima/`.
pub const BASELINE_SCENES: [&str; 4] = ["sphere-on-line", "u-trap", "narrow-gap", "rubble"];
/// What the dissertation reports for the O1 window (s); the case-study file's `[paper]`
/// section overrides it when present.
const PAPER_WINDOW: [f64; 2] = [0.2, 0.5];
/// SPEC check 37: bounds of the window's start and end (s).
const CHECK37_START: [f64; 2] = [0.12, 0.25];
const CHECK37_END: [f64; 2] = [0.45, 0.70];

fn err(e: impl std::fmt::Display) -> String {
    e.to_string()
}

fn mm(v: DVec3) -> [f64; 3] {
    (v * 1e3).to_array()
}

fn median(v: &[f64]) -> f64 {
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    match s.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => s[n / 2],
        n => 0.5 * (s[n / 2 - 1] + s[n / 2]),
    }
}

/// A potential-field plan repeated [`TIMING_REPETITIONS`] times: the last plan and the median
/// wall time (ms).
fn timed_plan(field: &PotentialField, start: &Se3, goal: &Se3) -> Result<(Plan, f64), String> {
    let mut times = Vec::with_capacity(TIMING_REPETITIONS);
    let mut last = None;
    for _ in 0..TIMING_REPETITIONS {
        let t = Instant::now();
        let p = plan(field, start, goal).map_err(err)?;
        times.push(t.elapsed().as_secs_f64() * 1e3);
        last = Some(p);
    }
    Ok((last.ok_or("no plan")?, median(&times)))
}

/// The envelope of an obstacle's influence windows: first start, last end, union box,
/// smallest ρ.
fn envelope(windows: &[InfluenceWindow]) -> Option<InfluenceWindow> {
    let first = *windows.first()?;
    Some(windows.iter().skip(1).fold(first, |a, w| InfluenceWindow {
        start: a.start.min(w.start),
        end: a.end.max(w.end),
        min: a.min.min(w.min),
        max: a.max.max(w.max),
        clearance: a.clearance.min(w.clearance),
    }))
}

/// Overlap of two intervals divided by the length of `b`.
fn overlap(a: [f64; 2], b: [f64; 2]) -> f64 {
    ((a[1].min(b[1]) - a[0].max(b[0])).max(0.0)) / (b[1] - b[0]).max(f64::MIN_POSITIVE)
}

/// ∮ part(F)·dl around the closed polyline `points` (midpoint rule, closing segment included).
fn circulation(
    field: &PotentialField,
    goal: DVec3,
    points: &[DVec3],
    part: fn(&FieldEvaluation) -> DVec3,
) -> f64 {
    (0..points.len())
        .map(|k| {
            let (a, b) = (points[k], points[(k + 1) % points.len()]);
            part(&field.evaluate(0.5 * (a + b), goal)).dot(b - a)
        })
        .sum()
}

// ---------------------------------------------------------------------------------------
// IK runs

/// What one resolved motion shows.
struct IkRun {
    label: String,
    reference: &'static str,
    obstacles: bool,
    oca: bool,
    records: Vec<StepRecord>,
    /// Tool positions p_t(q_k) (m).
    tool: Vec<DVec3>,
    /// ‖p_t(q(T)) − P_g‖ (m) and ∠(R(q(T)), R_g) (rad).
    to_goal: (f64, f64),
    /// Per joint, max_k |q̇_j| / q̇_max,j.
    peak_rate_ratio: Vec<f64>,
    /// Largest |q̇_j| − q̇_max,j over the run.
    worst_rate_excess: f64,
    /// Whether every q_k is within the joint limits.
    within_limits: bool,
    /// Sensing run only: (obstacle, time first read).
    revealed: Vec<(String, Option<f64>)>,
    /// Sensing run only: times of the re-plans.
    replans: Vec<f64>,
    /// Sensing run only: smallest capsule–O1 reading (m), the Q45 simplification.
    capsule_o1: Option<f64>,
}

impl IkRun {
    fn last(&self) -> &StepRecord {
        &self.records[self.records.len() - 1]
    }

    fn min_clearance(&self) -> f64 {
        self.records
            .iter()
            .map(|r| r.min_clearance)
            .fold(f64::INFINITY, f64::min)
    }

    /// Contiguous stretches with at least one active obstacle row: (start, end, most rows).
    fn activation_intervals(&self) -> Vec<(f64, f64, usize)> {
        let mut out: Vec<(f64, f64, usize)> = Vec::new();
        let mut open = false;
        for r in &self.records {
            if r.active_constraints > 0 {
                match out.last_mut() {
                    Some(w) if open => {
                        w.1 = r.t;
                        w.2 = w.2.max(r.active_constraints);
                    }
                    _ => out.push((r.t, r.t, r.active_constraints)),
                }
                open = true;
            } else {
                open = false;
            }
        }
        out
    }

    fn max_position_error(&self) -> f64 {
        self.records
            .iter()
            .map(|r| r.position_error)
            .fold(0.0, f64::max)
    }

    /// Velocity-limited steps (scale > 1): (count, first time, last time).
    fn limited(&self) -> (usize, Option<f64>, Option<f64>) {
        let l: Vec<f64> = self
            .records
            .iter()
            .filter(|r| r.velocity_scale > 1.0)
            .map(|r| r.t)
            .collect();
        (l.len(), l.first().copied(), l.last().copied())
    }

    fn to_json(&self, o1: &Obstacle) -> Value {
        let last = self.last();
        let (limited, first_limited, last_limited) = self.limited();
        json!({
            "label": self.label, "reference": self.reference, "o2": self.obstacles, "oca": self.oca,
            "min_link_clearance_mm": finite_or_null(self.min_clearance() * 1e3),
            "final_main_task_error_mm": last.position_error * 1e3,
            "final_main_task_error_rad": last.orientation_error,
            "max_main_task_error_mm": self.max_position_error() * 1e3,
            "error_to_goal_mm": self.to_goal.0 * 1e3, "error_to_goal_rad": self.to_goal.1,
            "tool_o1_clearance_mm": point_clearance(&self.tool, [o1]) * 1e3,
            "activation_intervals_s": self.activation_intervals().iter().map(|w| json!({"start": w.0, "end": w.1, "max_rows": w.2})).collect::<Vec<_>>(),
            "active_steps": self.records.iter().filter(|r| r.active_constraints > 0).count(),
            "peak_rate_over_limit": self.peak_rate_ratio,
            "worst_rate_excess": self.worst_rate_excess,
            "velocity_limited_steps": limited, "first_velocity_limited_s": first_limited, "last_velocity_limited_s": last_limited,
            "clamped_steps": self.records.iter().filter(|r| r.clamped_joints > 0).count(),
            "within_joint_limits": self.within_limits,
            "revealed_s": self.revealed.iter().map(|(n, t)| json!({"obstacle": n, "time": t})).collect::<Vec<_>>(),
            "replans_s": self.replans,
            "capsule_o1_min_reading_mm": self.capsule_o1.map(|d| d * 1e3),
        })
    }
}

fn finite_or_null(x: f64) -> Value {
    if x.is_finite() { json!(x) } else { Value::Null }
}

/// Which run a motion is: its label, reference kind and obstacle settings.
struct RunKind {
    label: String,
    reference: &'static str,
    obstacles: bool,
    oca: bool,
}

/// The metrics of a motion given as records and joint rows.
fn ik_run(
    model: &Model,
    goal: &Se3,
    kind: RunKind,
    records: Vec<StepRecord>,
    q: &[f64],
    qd: &[f64],
) -> Result<IkRun, String> {
    let n = model.nq();
    let mut peak = vec![0.0_f64; n];
    let mut excess = f64::NEG_INFINITY;
    for row in qd.chunks(n) {
        for ((p, v), j) in peak.iter_mut().zip(row).zip(&model.joints) {
            *p = p.max(v.abs() / j.limits.velocity);
            excess = excess.max(v.abs() - j.limits.velocity);
        }
    }
    let within_limits = q.chunks(n).all(|row| {
        row.iter()
            .zip(&model.joints)
            .all(|(x, j)| j.limits.contains(*x))
    });
    let tool = q
        .chunks(n)
        .map(|row| tool_pose(model, row).map(|g| g.translation))
        .collect::<Result<Vec<_>, _>>()
        .map_err(err)?;
    let end = tool_pose(model, &q[q.len() - n..]).map_err(err)?;
    Ok(IkRun {
        label: kind.label,
        reference: kind.reference,
        obstacles: kind.obstacles,
        oca: kind.oca,
        records,
        tool,
        to_goal: (
            (end.translation - goal.translation).length(),
            so3::angle_between(end.rotation, goal.rotation),
        ),
        peak_rate_ratio: peak,
        worst_rate_excess: excess,
        within_limits,
        revealed: Vec::new(),
        replans: Vec::new(),
        capsule_o1: None,
    })
}

fn resolver_options(s: &Scenario, oca: bool) -> ResolverOptions {
    ResolverOptions {
        oca: OcaOptions {
            enabled: oca,
            surface_of_influence: s.surface_of_influence,
            ..OcaOptions::default()
        },
        ..ResolverOptions::default()
    }
}

fn trajectory_run(
    s: &Scenario,
    scene: &Scene,
    reference: &SampledReference,
    kind: &'static str,
    oca: bool,
) -> Result<IkRun, String> {
    let q0 = s.start.q.clone().ok_or("the case study needs start.q")?;
    let traj: JointTrajectory = resolve(
        &s.model,
        scene,
        reference,
        &q0,
        IK_DT,
        resolver_options(s, oca),
    )
    .map_err(err)?;
    let obstacles = !scene.obstacles.is_empty();
    let label = match (obstacles, oca) {
        (false, _) => format!("{kind}, no obstacle"),
        (true, true) => format!("{kind}, O2, OCA"),
        (true, false) => format!("{kind}, O2, no OCA"),
    };
    ik_run(
        &s.model,
        &s.goal.pose,
        RunKind {
            label,
            reference: kind,
            obstacles,
            oca,
        },
        traj.records,
        &traj.q,
        &traj.qd,
    )
}

/// The smoothed timed reference sampled at [`IK_DT`] over [0, duration], at rest at the goal
/// after its end.
fn timed_reference(reference: &Reference, duration: f64) -> Result<SampledReference, String> {
    SampledReference::from_fn(duration, IK_DT, |t| {
        let r = reference.sample(t);
        TaskSample {
            pose: Se3::from_rotation_translation(r.rotation, r.position),
            velocity: Twist::new(r.velocity, r.angular_velocity),
        }
    })
    .map_err(err)
}

/// The planner's own 1 ms path (p_d, R_d, ṗ_d, ω_d), as the SPEC prototype fed it to the IK;
/// held at its last sample once it ends.
fn native_reference(path: &[PathSample], duration: f64) -> Result<SampledReference, String> {
    let dt = path
        .get(1)
        .map_or(IK_DT, |s| s.time - path[0].time)
        .max(1e-9);
    SampledReference::from_fn(duration, IK_DT, |t| {
        let k = ((t / dt).round() as usize).min(path.len() - 1);
        let p = &path[k];
        let velocity = if k + 1 == path.len() {
            Twist::ZERO
        } else {
            Twist::new(p.velocity, p.angular_velocity)
        };
        TaskSample {
            pose: Se3::from_rotation_translation(p.rotation, p.position),
            velocity,
        }
    })
    .map_err(err)
}

/// The kinematic mission of the case study (the mission loop of `modex-sim`, as `cargo xtask
/// run` runs it): every 1 ms the range sensors read the link capsules at the current q, the
/// re-planner re-plans when an obstacle is read for the first time, and the resolver (OCA on
/// the capsule obstacles known so far) follows its current reference.
fn mission_ik_run(s: &Scenario, mission: &Mission) -> Result<IkRun, String> {
    let model = &s.model;
    let mut rec = StepRecorder::every(1);
    let run = run_mission(mission, &mut rec).map_err(err)?;
    let steps = rec.finish();
    // Link clearance: to the obstacles the capsules avoid (O1 acts on the tool point, Q45).
    let capsule_obstacles: Vec<usize> = (0..s.world.scene.obstacles.len())
        .filter(|&i| s.world.acts_on[i].on_capsules())
        .collect();
    let records: Vec<StepRecord> = steps
        .iter()
        .map(|x| StepRecord {
            t: x.time,
            position_error: x.main_task_error.0,
            orientation_error: x.main_task_error.1,
            active_constraints: x.active_constraints,
            min_clearance: capsule_obstacles
                .iter()
                .map(|&i| x.obstacle_clearance[i])
                .fold(f64::INFINITY, f64::min),
            clamped_joints: x.clamped_joints,
            velocity_scale: x.velocity_scale,
        })
        .collect();
    let qs: Vec<f64> = steps.iter().flat_map(|x| x.q_reference.clone()).collect();
    let qds: Vec<f64> = steps.iter().flat_map(|x| x.qd_reference.clone()).collect();
    let mut ik = ik_run(
        model,
        &s.goal.pose,
        RunKind {
            label: "sensing + re-planning, O2, OCA".into(),
            reference: "re-planned",
            obstacles: true,
            oca: true,
        },
        records,
        &qs,
        &qds,
    )?;
    ik.revealed = run
        .metrics
        .obstacles
        .iter()
        .map(|o| (o.name.clone(), o.discovered_at))
        .collect();
    ik.replans = run
        .events
        .iter()
        .filter(|e| matches!(e.kind, EventKind::ObstacleDiscovered { .. }))
        .map(|e| e.time)
        .fold(Vec::new(), |mut v: Vec<f64>, t| {
            if v.last() != Some(&t) {
                v.push(t);
            }
            v
        });
    // What the capsule sensors read of O1 (within their range), the Q45 simplification.
    if let Some(o1) = s.world.scene.obstacles.iter().position(|o| o.name == "O1") {
        let scene = modex_kinematics::Scene {
            obstacles: vec![s.world.scene.obstacles[o1].clone()],
        };
        let mut data = model.create_data();
        let mut closest: Option<f64> = None;
        for x in &steps {
            modex_kinematics::forward_kinematics(model, &mut data, &x.q_reference).map_err(err)?;
            for c in 0..model.capsules.len() {
                let d = modex_kinematics::scene::link_obstacle_distance(model, &data, &scene, c, 0)
                    .map_err(err)?
                    .distance;
                if d <= s.sensors.range() {
                    closest = Some(closest.map_or(d, |m: f64| m.min(d)));
                }
            }
        }
        ik.capsule_o1 = closest;
    }
    Ok(ik)
}

// ---------------------------------------------------------------------------------------
// Baselines

/// One row of the baseline table.
struct BaselineRow {
    scene: String,
    planner: String,
    trials: u64,
    successes: u64,
    status: String,
    final_goal_distance_mm: Option<f64>,
    path_length_mm: f64,
    /// Clearance and what it is measured on.
    clearance_mm: f64,
    clearance_of: &'static str,
    /// RRT only: the tool point's clearance to the tool-point obstacles.
    tool_clearance_mm: Option<f64>,
    iterations: f64,
    evaluations: f64,
    evaluations_of: &'static str,
    time_ms: f64,
}

fn baselines(root: &Path, rrt_trials: u64) -> Result<(Vec<BaselineRow>, String), String> {
    let dir = root.join("fixtures/scenarios/local-minima");
    let mut rows = Vec::new();
    let mut trials_csv = String::from(
        "scene,stream,status,iterations,nodes,collision_checks,time_ms,tool_path_length_mm,capsule_clearance_mm,tool_clearance_mm\n",
    );
    for name in BASELINE_SCENES {
        let s = load_scenario(&dir.join(format!("{name}.toml"))).map_err(err)?;
        let point: Vec<&Obstacle> = s.world.point_obstacles().collect();
        for (label, options) in [
            ("APF + tangential", PlannerOptions::dissertation()),
            ("plain APF", PlannerOptions::without_tangential()),
        ] {
            let field = s.potential_field(&options).map_err(err)?;
            let (p, time_ms) = timed_plan(&field, &s.start.pose, &s.goal.pose)?;
            let positions: Vec<DVec3> = p.path.iter().map(|x| x.position).collect();
            let ok = p.report.status == PlanStatus::Converged;
            rows.push(BaselineRow {
                scene: name.into(),
                planner: label.into(),
                trials: 1,
                successes: u64::from(ok),
                status: format!("{:?}", p.report.status),
                final_goal_distance_mm: Some(p.report.final_goal_distance * 1e3),
                path_length_mm: p.report.path_length * 1e3,
                clearance_mm: point_clearance(&positions, point.iter().copied()) * 1e3,
                clearance_of: "tool point",
                tool_clearance_mm: None,
                iterations: p.report.iterations as f64,
                evaluations: p.report.distance_queries as f64,
                evaluations_of: "point-obstacle distance queries",
                time_ms,
            });
        }
        let obstacles = s.world.capsule_scene();
        let q0 = s
            .start
            .q
            .clone()
            .ok_or(format!("{name}: start.q missing"))?;
        let q1 = s.goal.q.clone().ok_or(format!("{name}: goal.q missing"))?;
        let (mut ok, mut lengths, mut capsule, mut tip) =
            (0, Vec::new(), f64::INFINITY, f64::INFINITY);
        let (mut iterations, mut checks, mut times) = (Vec::new(), Vec::new(), Vec::new());
        for stream in 0..rrt_trials {
            let options = RrtOptions {
                seed: SEED,
                stream,
                ..RrtOptions::default()
            };
            let t = Instant::now();
            let r = rrt_connect(&s.model, &obstacles, &q0, &q1, &options).map_err(err)?;
            let ms = t.elapsed().as_secs_f64() * 1e3;
            times.push(ms);
            iterations.push(r.iterations as f64);
            checks.push(r.collision_checks as f64);
            let (mut length, mut cap, mut tool) = (f64::NAN, f64::NAN, f64::NAN);
            if r.status == PlanStatus::Converged {
                ok += 1;
                let tips = tip_positions(&s.model, &r.path, 50).map_err(err)?;
                length = polyline_length(&tips) * 1e3;
                lengths.push(length);
                tool = point_clearance(&tips, point.iter().copied()) * 1e3;
                tip = tip.min(tool);
                let mut checker = CapsuleChecker::new(&s.model, &obstacles, options.min_clearance)
                    .map_err(err)?;
                if let Some(c) = checker.path_clearance(&r.path).map_err(err)? {
                    cap = c * 1e3;
                    capsule = capsule.min(cap);
                }
            }
            let _ = writeln!(
                trials_csv,
                "{name},{stream},{:?},{},{},{},{ms:.3},{length:.3},{cap:.4},{tool:.4}",
                r.status, r.iterations, r.nodes, r.collision_checks
            );
        }
        rows.push(BaselineRow {
            scene: name.into(),
            planner: format!("RRT-Connect ({rrt_trials} seeds)"),
            trials: rrt_trials,
            successes: ok,
            status: format!("{ok}/{rrt_trials} Converged"),
            final_goal_distance_mm: None,
            path_length_mm: median(&lengths),
            clearance_mm: capsule,
            clearance_of: "link capsules",
            tool_clearance_mm: Some(tip),
            iterations: median(&iterations),
            evaluations: median(&checks),
            evaluations_of: "capsule clearance evaluations",
            time_ms: median(&times),
        });
    }
    Ok((rows, trials_csv))
}

// ---------------------------------------------------------------------------------------
// Figures

/// (a, b) coordinates (mm) of `p` in projection `plane` (0: x–y, 1: x–z, 2: y–z).
fn project(p: DVec3, plane: usize) -> (f64, f64) {
    let v = p * 1e3;
    match plane {
        0 => (v.x, v.y),
        1 => (v.x, v.z),
        _ => (v.y, v.z),
    }
}

fn circle(centre: (f64, f64), radius: f64) -> Vec<(f64, f64)> {
    (0..=72)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / 72.0;
            (centre.0 + radius * a.cos(), centre.1 + radius * a.sin())
        })
        .collect()
}

fn rectangle(x: [f64; 2], y: [f64; 2]) -> Vec<(f64, f64)> {
    vec![
        (x[0], y[0]),
        (x[1], y[0]),
        (x[1], y[1]),
        (x[0], y[1]),
        (x[0], y[0]),
    ]
}

/// Every point at least `step` (m) from the last kept one, and the last point.
fn decimate(points: &[DVec3], step: f64) -> Vec<DVec3> {
    let mut out: Vec<DVec3> = Vec::new();
    for p in points {
        if out.last().is_none_or(|l| (*p - *l).length() >= step) {
            out.push(*p);
        }
    }
    if let (Some(l), Some(p)) = (out.last(), points.last())
        && l != p
    {
        out.push(*p);
    }
    out
}

struct Fig22<'a> {
    tangential: &'a [PathSample],
    plain: &'a [PathSample],
    o1: (DVec3, f64),
    rho0: f64,
    start: DVec3,
    goal: DVec3,
    goal_reached: f64,
    window: Option<InfluenceWindow>,
    paper_region: [[f64; 2]; 3],
}

fn fig22(path: &Path, f: &Fig22) -> Result<(), String> {
    let names = ["x–y", "x–z", "y–z"];
    let axes = [
        ("x (mm)", "y (mm)"),
        ("x (mm)", "z (mm)"),
        ("y (mm)", "z (mm)"),
    ];
    let pos = |p: &[PathSample]| p.iter().map(|s| s.position).collect::<Vec<_>>();
    let (tan, plain) = (pos(f.tangential), pos(f.plain));
    let (tan_d, plain_d) = (decimate(&tan, 0.2e-3), decimate(&plain, 0.2e-3));
    let mut list = Vec::new();
    for (k, name) in names.iter().enumerate() {
        let pr = |v: &[DVec3]| v.iter().map(|p| project(*p, k)).collect::<Vec<_>>();
        list.push(Panel {
            title: format!("({}) tool path, {name}", ["a", "b", "c"][k]),
            x_label: axes[k].0.into(),
            y_label: axes[k].1.into(),
            series: vec![
                Series {
                    label: "APF + tangential".into(),
                    points: pr(&tan_d),
                },
                Series {
                    label: "plain APF".into(),
                    points: pr(&plain_d),
                },
                Series {
                    label: format!("O1 (r = {:.0} mm)", f.o1.1 * 1e3),
                    points: circle(project(f.o1.0, k), f.o1.1 * 1e3),
                },
                Series {
                    label: "start".into(),
                    points: circle(project(f.start, k), 1.0),
                },
                Series {
                    label: format!("goal ({:.0} mm sphere)", f.goal_reached * 1e3),
                    points: circle(project(f.goal, k), f.goal_reached * 1e3),
                },
            ],
            equal_axes: true,
            lines: true,
        });
    }
    // Zoom on O1: the paths while within 2ρ₀ of its centre, the ρ₀ shell, the measured
    // influence box and the dissertation's region.
    let near = |v: &[DVec3]| {
        v.iter()
            .copied()
            .filter(|p| (*p - f.o1.0).length() <= f.o1.1 + 1.6 * f.rho0)
            .collect::<Vec<_>>()
    };
    let (tan_n, plain_n) = (near(&tan), near(&plain));
    let pairs = [(0, 1), (0, 2), (1, 2)];
    for (k, name) in names.iter().enumerate() {
        let pr = |v: &[DVec3]| v.iter().map(|p| project(*p, k)).collect::<Vec<_>>();
        let (a, b) = pairs[k];
        let mut series = vec![
            Series {
                label: "APF + tangential".into(),
                points: pr(&tan_n),
            },
            Series {
                label: "plain APF".into(),
                points: pr(&plain_n),
            },
            Series {
                label: "O1".into(),
                points: circle(project(f.o1.0, k), f.o1.1 * 1e3),
            },
            Series {
                label: format!("ρ₀ = {:.0} mm shell", f.rho0 * 1e3),
                points: circle(project(f.o1.0, k), (f.o1.1 + f.rho0) * 1e3),
            },
            Series {
                label: "paper region".into(),
                points: rectangle(f.paper_region[a], f.paper_region[b]),
            },
        ];
        if let Some(w) = f.window {
            let (lo, hi) = (mm(w.min), mm(w.max));
            series.push(Series {
                label: "measured influence box".into(),
                points: rectangle([lo[a], hi[a]], [lo[b], hi[b]]),
            });
        }
        list.push(Panel {
            title: format!("({}) near O1, {name}", ["d", "e", "f"][k]),
            x_label: axes[k].0.into(),
            y_label: axes[k].1.into(),
            series,
            equal_axes: true,
            lines: true,
        });
    }
    panels(
        path,
        "Fig. 22: planned tool path, SPEC E9 (O1 on the tool point, SPEC §2.8 defaults)",
        &list,
        3,
    )
}

// ---------------------------------------------------------------------------------------

/// Runs the experiment into `dir`.
pub fn run(dir: &Path, budget: Budget) -> Result<Experiment, String> {
    let rrt_trials = budget.pick(RRT_TRIALS, 2);
    let root = workspace_root();
    let file = load_mission_file(&root.join("fixtures/scenarios/case-study.toml")).map_err(err)?;
    let mission = file
        .missions
        .first()
        .map(|m| Mission {
            control: None,
            ..m.clone()
        })
        .ok_or("case-study.toml describes no mission")?;
    let s = &file.scenario;
    let duration = s.duration.unwrap_or(4.0);
    let o1 = s
        .world
        .point_obstacles()
        .find(|o| o.name == "O1")
        .ok_or("case-study.toml has no tool-point obstacle O1")?
        .clone();
    let o1_centre = o1.world_from_obstacle.translation;
    let o1_radius = match o1.shape {
        modex_kinematics::ObstacleShape::Ball { radius } => radius,
        _ => return Err("O1 is expected to be a ball (SPEC E9)".into()),
    };
    let (start, goal) = (s.start.pose, s.goal.pose);

    // 1. The plans: with the tangential term (the scenario's SPEC §2.8 settings) and without.
    let tangential_options = s.planner.clone();
    let plain_options = PlannerOptions {
        tangential: false,
        ..s.planner.clone()
    };
    let field = s.potential_field(&tangential_options).map_err(err)?;
    let plain_field = s.potential_field(&plain_options).map_err(err)?;
    let (tan_plan, tan_ms) = timed_plan(&field, &start, &goal)?;
    let (plain_plan, plain_ms) = timed_plan(&plain_field, &start, &goal)?;
    let rho0 = tangential_options.rho0;

    // 2. The O1 window, region, clearance and the 4 mm time.
    let windows = influence_windows(&tan_plan.path, &o1, rho0);
    let window = envelope(&windows);
    let plain_window = envelope(&influence_windows(&plain_plan.path, &o1, rho0));
    let positions: Vec<DVec3> = tan_plan.path.iter().map(|p| p.position).collect();
    let plain_positions: Vec<DVec3> = plain_plan.path.iter().map(|p| p.position).collect();
    let clearance = point_clearance(&positions, [&o1]);
    let plain_clearance = point_clearance(&plain_positions, [&o1]);
    let within = |path: &[PathSample]| {
        path.iter()
            .find(|p| p.goal_distance <= s.goal_reached)
            .map(|p| p.time)
    };
    let (t4, plain_t4) = (within(&tan_plan.path), within(&plain_plan.path));
    let at_duration = |path: &[PathSample]| {
        path.iter()
            .find(|p| p.time >= duration - 1e-9)
            .or(path.last())
            .map_or(f64::NAN, |p| p.goal_distance)
    };
    let paper_window = s.paper.influence_window.unwrap_or(PAPER_WINDOW);
    let paper_region = s
        .paper
        .influence_region
        .unwrap_or([[5e-3, 15e-3], [5e-3, 20e-3], [410e-3, 420e-3]])
        .map(|r| r.map(|x| x * 1e3));
    let (w_start, w_end) = window.map_or((f64::NAN, f64::NAN), |w| (w.start, w.end));
    let (box_lo, box_hi) =
        window.map_or(([f64::NAN; 3], [f64::NAN; 3]), |w| (mm(w.min), mm(w.max)));
    let region_overlap: Vec<f64> = (0..3)
        .map(|a| overlap([box_lo[a], box_hi[a]], paper_region[a]))
        .collect();
    let (turn_in_max, turn_in_mean, turn_in_n) = turning(&tan_plan.path, w_start, w_end, true);
    let (turn_out_max, turn_out_mean, _) = turning(&tan_plan.path, w_start, w_end, false);
    let (plain_turn_max, _, _) = plain_window.map_or((0.0, 0.0, 0), |w| {
        turning(&plain_plan.path, w.start, w.end, true)
    });
    let window_length = window.map_or(0.0, |w| {
        polyline_length(
            &tan_plan
                .path
                .iter()
                .filter(|p| (w.start..=w.end).contains(&p.time))
                .map(|p| p.position)
                .collect::<Vec<_>>(),
        )
    });
    let window_chord = window.map_or(0.0, |w| {
        let at = |t: f64| {
            tan_plan
                .path
                .iter()
                .find(|p| p.time >= t - 1e-12)
                .map_or(DVec3::ZERO, |p| p.position)
        };
        (at(w.end) - at(w.start)).length()
    });
    let rep_active = tan_plan.path.iter().filter(|p| p.active > 0).count();
    let (lat_rev, lat_offset, comp_rev) = oscillation(
        &tan_plan.path,
        start.translation,
        goal.translation,
        0.0,
        f64::INFINITY,
    );
    let (plain_lat_rev, plain_lat_offset, plain_comp_rev) = oscillation(
        &plain_plan.path,
        start.translation,
        goal.translation,
        0.0,
        f64::INFINITY,
    );

    // The straight line the printed activation condition (eq. 46, d(P_g − P_c) ≤ r) leaves:
    // the goal is farther than ρ₀ from every point near O1, so no repulsion acts there.
    let line: Vec<DVec3> = (0..=10_000)
        .map(|k| {
            start
                .translation
                .lerp(goal.translation, k as f64 / 10_000.0)
        })
        .collect();
    let line_clearance = point_clearance(&line, [&o1]);
    let goal_from_o1 = o1.distance_to_point(goal.translation).0;
    // Circulation of the field around a half-annulus about O1 in the plane of the start–goal
    // direction (inner radius r + 1 mm, outer r + 8 mm): zero for any gradient field.
    let g_hat = (goal.translation - o1_centre).normalize();
    let side = g_hat.cross(DVec3::Z).normalize();
    let arc = |radius: f64, from: f64, to: f64| {
        (0..=2000)
            .map(|k| {
                let phi = from + (to - from) * k as f64 / 2000.0;
                o1_centre + (g_hat * phi.cos() + side * phi.sin()) * radius
            })
            .collect::<Vec<_>>()
    };
    let mut annulus = arc(o1_radius + 1e-3, std::f64::consts::PI, 0.0);
    annulus.extend(arc(o1_radius + 8e-3, 0.0, std::f64::consts::PI));
    let circ_total = circulation(&field, goal.translation, &annulus, |e| e.total);
    let circ_tan = circulation(&field, goal.translation, &annulus, |e| e.tangential);
    let circ_rep = circulation(&field, goal.translation, &annulus, |e| e.repulsive);
    let circ_att = circulation(&field, goal.translation, &annulus, |e| e.attractive);

    // SPEC check 36: a 5 mm ball on the midpoint of the case study's start–goal line.
    let mid = Obstacle::ball(
        "midpoint",
        0.5 * (start.translation + goal.translation),
        5e-3,
    )
    .map_err(err)?;
    let check36_tan = plan(
        &PotentialField::new(&tangential_options, [mid.clone()]).map_err(err)?,
        &start,
        &goal,
    )
    .map_err(err)?;
    let check36_plain = plan(
        &PotentialField::new(&plain_options, [mid]).map_err(err)?,
        &start,
        &goal,
    )
    .map_err(err)?;

    // 3. The IK: on the smoothed timed reference (primary) and on the planner's own 1 ms
    // timing (the SPEC prototype's), without obstacles and with O2 with and without OCA.
    let timing = TimingOptions::default();
    let timed = reference_of(&tan_plan, &start, &goal, 0.0, 0.0, &timing).map_err(err)?;
    let timed_ref = timed_reference(&timed, duration)?;
    let native_ref = native_reference(&tan_plan.path, duration)?;
    let timed_t4 = (0..=(duration / IK_DT).round() as usize)
        .map(|k| k as f64 * IK_DT)
        .find(|&t| (timed.sample(t).position - goal.translation).length() <= s.goal_reached);
    let o2_scene = s.world.capsule_scene();
    let free = Scene::default();
    let mut ik = Vec::new();
    for (kind, reference) in [("timed", &timed_ref), ("native", &native_ref)] {
        ik.push(trajectory_run(s, &free, reference, kind, true)?);
        ik.push(trajectory_run(s, &o2_scene, reference, kind, true)?);
        ik.push(trajectory_run(s, &o2_scene, reference, kind, false)?);
    }
    ik.push(mission_ik_run(s, &mission)?);

    // 4. The baselines.
    let (rows, trials_csv) = baselines(&root, rrt_trials)?;

    // ---- outputs
    fig22(
        &dir.join("fig22_tool_path.svg"),
        &Fig22 {
            tangential: &tan_plan.path,
            plain: &plain_plan.path,
            o1: (o1_centre, o1_radius),
            rho0,
            start: start.translation,
            goal: goal.translation,
            goal_reached: s.goal_reached,
            window,
            paper_region,
        },
    )?;
    let series_over_time = |path: &[PathSample], f: &dyn Fn(&PathSample) -> f64| {
        path.iter()
            .filter(|p| p.time <= 1.5)
            .map(|p| (p.time, f(p)))
            .collect::<Vec<_>>()
    };
    let rho = |p: &PathSample| o1.distance_to_point(p.position).0 * 1e3;
    line_plot(
        &dir.join("fig_o1_clearance.svg"),
        "Tool-point clearance to O1 over time (influence while ≤ ρ₀)",
        "t (s)",
        "ρ (mm)",
        &[
            Series {
                label: "APF + tangential".into(),
                points: series_over_time(&tan_plan.path, &rho),
            },
            Series {
                label: "plain APF".into(),
                points: series_over_time(&plain_plan.path, &rho),
            },
            Series {
                label: "ρ₀".into(),
                points: vec![(0.0, rho0 * 1e3), (1.5, rho0 * 1e3)],
            },
            Series {
                label: format!(
                    "paper window {:.1}–{:.1} s",
                    paper_window[0], paper_window[1]
                ),
                points: vec![
                    (paper_window[0], 0.0),
                    (paper_window[0], rho0 * 1e3),
                    (paper_window[1], rho0 * 1e3),
                    (paper_window[1], 0.0),
                ],
            },
        ],
    )?;
    let by_label = |label: &str| ik.iter().find(|r| r.label == label);
    let ik_series = |run: Option<&IkRun>, f: &dyn Fn(&StepRecord) -> f64| Series {
        label: run.map_or(String::new(), |r| r.label.clone()),
        points: run.map_or(Vec::new(), |r| {
            r.records
                .iter()
                .step_by(5)
                .map(|x| (x.t, f(x)))
                .filter(|p| p.1.is_finite())
                .collect()
        }),
    };
    let clearance_mm = |r: &StepRecord| r.min_clearance * 1e3;
    let error_mm = |r: &StepRecord| r.position_error * 1e3;
    let scale = |r: &StepRecord| r.velocity_scale.log10();
    let mut clearance_series = vec![
        ik_series(by_label("timed, O2, OCA"), &clearance_mm),
        ik_series(by_label("timed, O2, no OCA"), &clearance_mm),
        ik_series(by_label("sensing + re-planning, O2, OCA"), &clearance_mm),
    ];
    clearance_series.push(Series {
        label: "R_o".into(),
        points: vec![
            (0.0, s.surface_of_influence * 1e3),
            (duration, s.surface_of_influence * 1e3),
        ],
    });
    panels(
        &dir.join("fig_ik.svg"),
        "E9 OCA-IK on the timed reference (1 kHz, 4 s)",
        &[
            Panel {
                title: "(a) min link–O2 clearance (coinciding runs overlap)".into(),
                x_label: "t (s)".into(),
                y_label: "d_c (mm)".into(),
                series: clearance_series,
                equal_axes: false,
                lines: true,
            },
            Panel {
                title: "(b) main-task position error".into(),
                x_label: "t (s)".into(),
                y_label: "‖p_d − p_t‖ (mm)".into(),
                series: vec![
                    ik_series(by_label("timed, no obstacle"), &error_mm),
                    ik_series(by_label("timed, O2, OCA"), &error_mm),
                    ik_series(by_label("timed, O2, no OCA"), &error_mm),
                ],
                equal_axes: false,
                lines: true,
            },
            Panel {
                title: "(c) velocity scaling factor".into(),
                x_label: "t (s)".into(),
                y_label: "log10 scale (0: within q̇_max)".into(),
                series: vec![
                    ik_series(by_label("timed, O2, OCA"), &scale),
                    ik_series(by_label("native, O2, OCA"), &scale),
                ],
                equal_axes: false,
                lines: true,
            },
        ],
        3,
    )?;
    let mut path_csv =
        String::from("t_s,x_mm,y_mm,z_mm,goal_distance_mm,o1_clearance_mm,active,speed_mm_s\n");
    for p in &tan_plan.path {
        let v = mm(p.position);
        let _ = writeln!(
            path_csv,
            "{:.3},{:.4},{:.4},{:.4},{:.4},{:.4},{},{:.3}",
            p.time,
            v[0],
            v[1],
            v[2],
            p.goal_distance * 1e3,
            rho(p),
            p.active,
            p.velocity.length() * 1e3
        );
    }
    write_atomic(&dir.join("path.csv"), path_csv.as_bytes())?;
    let mut baseline_csv = String::from(
        "scene,planner,trials,successes,success_rate,status,final_goal_distance_mm,path_length_mm,min_clearance_mm,clearance_of,tool_clearance_mm,iterations,evaluations,evaluations_of,time_ms\n",
    );
    for r in &rows {
        let _ = writeln!(
            baseline_csv,
            "{},{},{},{},{:.3},{},{},{:.3},{:.4},{},{},{},{},{},{:.4}",
            r.scene,
            r.planner,
            r.trials,
            r.successes,
            r.successes as f64 / r.trials as f64,
            r.status,
            r.final_goal_distance_mm
                .map_or(String::new(), |d| format!("{d:.3}")),
            r.path_length_mm,
            r.clearance_mm,
            r.clearance_of,
            r.tool_clearance_mm
                .map_or(String::new(), |d| format!("{d:.4}")),
            r.iterations,
            r.evaluations,
            r.evaluations_of,
            r.time_ms
        );
    }
    write_atomic(&dir.join("baselines.csv"), baseline_csv.as_bytes())?;
    write_atomic(&dir.join("rrt_trials.csv"), trials_csv.as_bytes())?;

    // ---- claims
    let find = |label: &str| {
        ik.iter()
            .find(|r| r.label == label)
            .ok_or(format!("IK run `{label}` missing"))
    };
    let (t_free, t_oca, t_no) = (
        find("timed, no obstacle")?,
        find("timed, O2, OCA")?,
        find("timed, O2, no OCA")?,
    );
    let (n_free, n_oca, n_no) = (
        find("native, no obstacle")?,
        find("native, O2, OCA")?,
        find("native, O2, no OCA")?,
    );
    let sensing = find("sensing + re-planning, O2, OCA")?;
    let in_check37 = (CHECK37_START[0]..=CHECK37_START[1]).contains(&w_start)
        && (CHECK37_END[0]..=CHECK37_END[1]).contains(&w_end);
    let o1_revealed = sensing
        .revealed
        .iter()
        .find(|(n, _)| n == "O1")
        .and_then(|(_, t)| *t);
    let o2_revealed = sensing
        .revealed
        .iter()
        .find(|(n, _)| n == "O2")
        .and_then(|(_, t)| *t);
    let fmt_t = |t: Option<f64>| t.map_or("never".to_string(), |t| format!("{t:.3} s"));
    // Oscillating: the lateral velocity reverses at least twice (out, back, out again).
    let oscillates = lat_rev >= 2;
    let stays = t4.is_some_and(|t| {
        tan_plan
            .path
            .iter()
            .filter(|p| p.time >= t)
            .all(|p| p.goal_distance <= s.goal_reached)
    });
    let region_ok = region_overlap.iter().all(|&o| o > 0.5);
    let check21 = |free: &IkRun, with: &IkRun, without: &IkRun| {
        free.to_goal.0 <= 2e-3
            && free.to_goal.1 <= 0.015
            && with.min_clearance() > without.min_clearance()
            && with.min_clearance() >= 5e-3
            && with.to_goal.0 <= 4e-3
            && [free, with, without]
                .iter()
                .all(|r| r.worst_rate_excess <= 1e-9)
    };
    let (check21_timed, check21_native) =
        (check21(t_free, t_oca, t_no), check21(n_free, n_oca, n_no));
    let tan_escape = check36_tan.report.status == PlanStatus::Converged
        && check36_plain.report.status != PlanStatus::Converged;
    let converged = |label: &str| {
        rows.iter()
            .filter(|r| r.planner == label && r.successes > 0)
            .count()
    };
    let defeated: Vec<&str> = BASELINE_SCENES
        .iter()
        .copied()
        .filter(|scene| {
            rows.iter()
                .filter(|r| r.scene == *scene && !r.planner.starts_with("RRT"))
                .all(|r| r.successes == 0)
        })
        .collect();
    let baseline_note = rows
        .iter()
        .filter(|r| !r.planner.starts_with("RRT"))
        .map(|r| format!("{} {}: {}", r.scene, r.planner, r.status))
        .collect::<Vec<_>>()
        .join("; ");
    let claims = vec![
        Claim::new(
            "E9-recalculation-window",
            "the planner re-calculates quickly during 0.2–0.5 s",
            verdict::under_assumptions_if(in_check37),
            format!(
                "with the assumed O1 (r = {:.0} mm at {:?} mm) the repulsion acts on the tool point (ρ ≤ ρ₀ = {:.0} mm) during {w_start:.3}–{w_end:.3} s ({} window(s), {rep_active} of {} planner steps) vs the paper's {:.1}–{:.1} s (SPEC check 37 bounds: start in [{}, {}], end in [{}, {}] s; SPEC reference 0.17–0.57 s); the field is re-evaluated every {:.0} ms step, and in the sensing run O1 is read at {} (the tool capsule is within the 10 mm range of O1 at the start) and O2 at {}: {} re-plan(s)",
                o1_radius * 1e3,
                mm(o1_centre),
                rho0 * 1e3,
                windows.len(),
                tan_plan.path.len(),
                paper_window[0],
                paper_window[1],
                CHECK37_START[0],
                CHECK37_START[1],
                CHECK37_END[0],
                CHECK37_END[1],
                tangential_options.dt * 1e3,
                fmt_t(o1_revealed),
                fmt_t(o2_revealed),
                sensing.replans.len()
            ),
        ),
        Claim::new(
            "E9-segment-region",
            "the path segment shaped by the obstacle lies at (x, y, z) = (5–15, 5–20, 410–420) mm (printed \"(x, y, x)\", D3.2)",
            verdict::under_assumptions_if(region_ok),
            format!(
                "tool path while ρ ≤ ρ₀: x {:.1}–{:.1}, y {:.1}–{:.1}, z {:.1}–{:.1} mm (SPEC reference x 6.4–18.9, y 8.0–24.9, z 408–420); the box covers {:.0} / {:.0} / {:.0} % of the paper's x / y / z ranges; the agreement rests on the spec's assumed O1 (the obstacle map of Fig. 21 is missing)",
                box_lo[0],
                box_hi[0],
                box_lo[1],
                box_hi[1],
                box_lo[2],
                box_hi[2],
                100.0 * region_overlap[0],
                100.0 * region_overlap[1],
                100.0 * region_overlap[2],
            ),
        ),
        Claim::new(
            "E9-oscillating-segment",
            "that segment is oscillating and non-smooth",
            verdict::under_assumptions_if(oscillates),
            format!(
                "the lateral velocity (off the start–goal line) reverses {lat_rev} time(s) along the whole path (a single detour of {:.2} mm out and back reverses once; plain APF: {plain_lat_rev}, {:.2} mm), Cartesian velocity components reverse {comp_rev} time(s) (plain APF {plain_comp_rev}){}, and the commanded direction turns by at most {turn_in_max:.2}° per 1 ms step inside the window (mean {turn_in_mean:.3}°, against ≤ {turn_out_max:.3}° outside); the path is {:.2} mm long for a {:.2} mm chord inside the window. With the corrected FIRAS and tangential terms at 1 ms steps the detour is smooth{}",
                lat_offset * 1e3,
                plain_lat_offset * 1e3,
                if comp_rev == 0 {
                    ": the path is monotone in x, y and z"
                } else {
                    ""
                },
                window_length * 1e3,
                window_chord * 1e3,
                if oscillates {
                    ""
                } else {
                    "; the dissertation's wiggle is not seen (its cause, e.g. the ADAMS co-simulation's sensing and re-planning or a coarser step, is not described)"
                }
            ),
        ),
        Claim::new(
            "E9-goal-sphere",
            "the end effector reaches the 4 mm sphere around the goal and stays there (SPEC reference t ≈ 3.0 s)",
            verdict::under_assumptions_if(stays && t4.is_some_and(|t| t <= 3.5)),
            format!(
                "planner path within {:.0} mm of the goal at {} and {} from then on (plain APF {}), {:.2} mm away at t = {duration} s (it converges to ε_goal = {:.1} mm at {:.2} s); clearance to O1 {:.2} mm (SPEC check 37: ≥ 2.5 mm, reference 3.3 mm; plain APF {:.2} mm); the smoothed timed reference ({:.0} mm/s, {:.1} m/s²) is within 4 mm at {} and at rest at the goal from {:.2} s",
                s.goal_reached * 1e3,
                fmt_t(t4),
                if stays { "inside" } else { "not always inside" },
                fmt_t(plain_t4),
                at_duration(&tan_plan.path) * 1e3,
                tangential_options.eps_goal * 1e3,
                tan_plan.path.last().map_or(f64::NAN, |p| p.time),
                clearance * 1e3,
                plain_clearance * 1e3,
                timing.v_max * 1e3,
                timing.a_max,
                fmt_t(timed_t4),
                timed.end_time()
            ),
        ),
        Claim::new(
            "E9-ik-free",
            "without obstacles the OCA-IK brings the tool to the goal (SPEC E9 reference: 1.44 mm / 0.0087 rad at t = 4 s; check 21: ≤ 2 mm, ≤ 0.015 rad)",
            verdict::under_assumptions_if(t_free.to_goal.0 <= 2e-3 && t_free.to_goal.1 <= 0.015),
            format!(
                "timed reference: {:.3} mm / {:.5} rad to the goal at t = {duration} s (main-task error {:.4} mm / {:.6} rad); planner's own timing: {:.3} mm / {:.5} rad (its path is {:.2} mm short of the goal at 4 s)",
                t_free.to_goal.0 * 1e3,
                t_free.to_goal.1,
                t_free.last().position_error * 1e3,
                t_free.last().orientation_error,
                n_free.to_goal.0 * 1e3,
                n_free.to_goal.1,
                at_duration(&tan_plan.path) * 1e3
            ),
        ),
        Claim::new(
            "E9-oca",
            "the OCA additional tasks keep the links away from O2 while the main task continues (SPEC E9 reference: 5.86 mm with OCA, 4.64 mm without, final error 3.10 mm; check 21: with > without, with ≥ 5 mm, final ≤ 4 mm)",
            verdict::under_assumptions_if(check21_timed),
            format!(
                "timed reference: min link–O2 clearance {:.2} mm with OCA vs {:.2} mm without, final error to the goal {:.3} mm / {:.4} rad (main task {:.3} mm), OCA rows active {}; planner's own timing: {:.2} vs {:.2} mm, {:.3} mm to the goal (check 21 {}); sensing + re-planning: {:.2} mm, {:.3} mm to the goal; joint rates within q̇_max (worst excess {:.1e}), q within limits: {}",
                t_oca.min_clearance() * 1e3,
                t_no.min_clearance() * 1e3,
                t_oca.to_goal.0 * 1e3,
                t_oca.to_goal.1,
                t_oca.last().position_error * 1e3,
                intervals_text(&t_oca.activation_intervals()),
                n_oca.min_clearance() * 1e3,
                n_no.min_clearance() * 1e3,
                n_oca.to_goal.0 * 1e3,
                if check21_native { "met" } else { "not met" },
                sensing.min_clearance() * 1e3,
                sensing.to_goal.0 * 1e3,
                ik.iter()
                    .map(|r| r.worst_rate_excess)
                    .fold(f64::NEG_INFINITY, f64::max),
                ik.iter().all(|r| r.within_limits)
            ),
        ),
        Claim::new(
            "E9-singular-start",
            "the start pose (0, 0, 400 mm, 0, 0, 0) is singular: the joint rates hit their limits at the start (SPEC E9 reference)",
            verdict::under_assumptions_if(t_oca.limited().1.is_some_and(|t| t < 0.1)),
            format!(
                "timed reference: {} velocity-limited steps, first at {}, last at {}; native timing: first at {}; peak rate as a fraction of its limit, per joint (with OCA, timed) {}",
                t_oca.limited().0,
                fmt_t(t_oca.limited().1),
                fmt_t(t_oca.limited().2),
                fmt_t(n_oca.limited().1),
                t_oca
                    .peak_rate_ratio
                    .iter()
                    .map(|r| format!("{r:.2}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        ),
        Claim::new(
            "tangential-escape",
            "the tangential potential (eqs. 48–49) lets the field escape the local minima where the plain potential field stalls",
            verdict::under_assumptions_if(tan_escape),
            format!(
                "SPEC check 36 (5 mm ball on the case study's start–goal midpoint): plain APF {:?} {:.1} mm from the goal (reference 48.7 mm), with F_tan (corrected, D2.23) {:?} at {:.2} mm with clearance {:.2} mm (reference 3.1 mm); on the {} local-minima scenes APF + tangential converges on {}, plain APF on {} ({baseline_note}); neither potential field reaches the goal on: {}",
                check36_plain.report.status,
                check36_plain.report.final_goal_distance * 1e3,
                check36_tan.report.status,
                check36_tan.report.final_goal_distance * 1e3,
                check36_tan.report.min_clearance * 1e3,
                BASELINE_SCENES.len(),
                converged("APF + tangential"),
                converged("plain APF"),
                if defeated.is_empty() {
                    "none".to_string()
                } else {
                    defeated.join(", ")
                }
            ),
        ),
    ];

    // ---- errata
    let errata = vec![
        json!({
            "id": "D3.2", "equation": "Ch. V, text on Fig. 22",
            "printed": "oscillating segment at (x, y, x) = (5–15, 5–20, 410–420) mm",
            "corrected": "(x, y, z) = (5–15, 5–20, 410–420) mm",
            "evidence": format!("the path inside O1's influence spans z {:.1}–{:.1} mm and x {:.1}–{:.1} mm: the third range is z (x cannot be both 5–15 and 410–420 mm)", box_lo[2], box_hi[2], box_lo[0], box_hi[0]),
        }),
        json!({
            "id": "D2.22", "equation": "eqs. 46–47 (repulsive potential and force)",
            "printed": "U_rep with d(P_g − P_o), 1/d² and 1/P_o inside the bracket, active when d(P_g − P_c) ≤ r; force with the bracket squared",
            "corrected": "FIRAS: U_rep = ½η(1/ρ − 1/ρ₀)² for ρ ≤ ρ₀, F_rep = η(1/ρ − 1/ρ₀)(1/ρ²) n̂, ρ the tool–obstacle surface distance",
            "evidence": format!("with the printed activation (goal–tool distance ≤ ρ₀ = {:.0} mm) no repulsion can act near O1, whose surface is {:.1} mm from the goal: the tool would follow the straight start–goal line, whose clearance to O1 is {:.2} mm (it passes through O1); the corrected field keeps {:.2} mm", rho0 * 1e3, goal_from_o1 * 1e3, line_clearance * 1e3, clearance * 1e3),
        }),
        json!({
            "id": "D2.24", "equation": "eq. 51",
            "printed": "F_total = −∇(U_att + U_rep + U_tan)",
            "corrected": "F_total = F_att + Σ_j (F_rep,j + F_tan,j), F_tan = ‖F_rep‖ t̂ a non-conservative field (no potential)",
            "evidence": format!("circulation ∮F·dl around a half-annulus about O1 (radii r + 1 and r + 8 mm, in the plane of the goal direction): total {:.4e} m²/s, tangential part {:.4e}, repulsive part {:.1e}, attractive part {:.1e}; a gradient field has zero circulation", circ_total, circ_tan, circ_rep, circ_att),
        }),
        json!({
            "id": "D2.23", "equation": "eqs. 48–49 (tangential potential)",
            "printed": "U_tan = ‖U_rep‖·[cos(θ_x + π/2), cos(θ_y + π/2), cos(θ_z + π/2)]ᵀ, F_tan = −∇U_tan",
            "corrected": "F_tan,j = ‖F_rep,j‖ t̂_j, t̂_j the goal direction projected on the obstacle's tangent plane (fallback n̂ × e_z)",
            "evidence": format!("with the corrected term the check-36 local minimum is escaped ({:?}, {:.2} mm from the goal) where plain APF stops at {:.1} mm ({:?})", check36_tan.report.status, check36_tan.report.final_goal_distance * 1e3, check36_plain.report.final_goal_distance * 1e3, check36_plain.report.status),
        }),
    ];

    // ---- summary
    let window_json = |w: &InfluenceWindow| json!({"start_s": w.start, "end_s": w.end, "min_mm": mm(w.min), "max_mm": mm(w.max), "clearance_mm": w.clearance * 1e3});
    let summary = json!({
        "experiment": "planning",
        "seed": SEED,
        "scenario": "fixtures/scenarios/case-study.toml",
        "planner": {
            "options": {"k_att": tangential_options.k_att, "eta_mm4_per_s": tangential_options.eta * 1e12, "rho0_mm": rho0 * 1e3, "v_max_mm_s": tangential_options.v_max * 1e3, "dt_s": tangential_options.dt, "eps_goal_mm": tangential_options.eps_goal * 1e3, "goal_reached_mm": s.goal_reached * 1e3},
            "tangential": {"status": format!("{:?}", tan_plan.report.status), "iterations": tan_plan.report.iterations, "path_length_mm": tan_plan.report.path_length * 1e3, "final_goal_distance_mm": tan_plan.report.final_goal_distance * 1e3, "median_time_ms": tan_ms, "o1_clearance_mm": clearance * 1e3, "within_goal_sphere_s": t4, "goal_distance_at_duration_mm": at_duration(&tan_plan.path) * 1e3},
            "plain": {"status": format!("{:?}", plain_plan.report.status), "iterations": plain_plan.report.iterations, "path_length_mm": plain_plan.report.path_length * 1e3, "final_goal_distance_mm": plain_plan.report.final_goal_distance * 1e3, "median_time_ms": plain_ms, "o1_clearance_mm": plain_clearance * 1e3, "within_goal_sphere_s": plain_t4, "o1_window": plain_window.as_ref().map(window_json)},
            "timing_repetitions": TIMING_REPETITIONS,
        },
        "o1_influence": {
            "windows": windows.iter().map(window_json).collect::<Vec<_>>(),
            "start_s": finite_or_null(w_start), "end_s": finite_or_null(w_end),
            "box_min_mm": box_lo, "box_max_mm": box_hi,
            "paper_window_s": paper_window, "paper_region_mm": paper_region,
            "region_overlap": region_overlap,
            "check37_start_bounds_s": CHECK37_START, "check37_end_bounds_s": CHECK37_END, "check37_window_met": in_check37,
            "turning_deg": {"inside_max": turn_in_max, "inside_mean": turn_in_mean, "inside_steps": turn_in_n, "outside_max": turn_out_max, "outside_mean": turn_out_mean, "plain_inside_max": plain_turn_max},
            "lateral_velocity_reversals": lat_rev, "lateral_offset_mm": lat_offset * 1e3, "component_reversals": comp_rev,
            "plain_lateral_velocity_reversals": plain_lat_rev, "plain_lateral_offset_mm": plain_lat_offset * 1e3, "plain_component_reversals": plain_comp_rev,
            "oscillating": oscillates,
            "window_path_length_mm": window_length * 1e3, "window_chord_mm": window_chord * 1e3,
            "repulsion_active_steps": rep_active,
        },
        "min_o1_clearance_mm": clearance * 1e3,
        "within_goal_sphere_s": t4,
        "check36": {
            "tangential": {"status": format!("{:?}", check36_tan.report.status), "final_goal_distance_mm": check36_tan.report.final_goal_distance * 1e3, "min_clearance_mm": check36_tan.report.min_clearance * 1e3},
            "plain": {"status": format!("{:?}", check36_plain.report.status), "final_goal_distance_mm": check36_plain.report.final_goal_distance * 1e3},
        },
        "ik": {
            "dt_s": IK_DT, "duration_s": duration,
            "timed_reference": {"v_max_mm_s": timing.v_max * 1e3, "a_max_m_s2": timing.a_max, "omega_max_rad_s": timing.omega_max, "end_s": timed.end_time(), "max_smoothing_deviation_mm": timed.max_deviation() * 1e3, "within_goal_sphere_s": timed_t4},
            "runs": ik.iter().map(|r| r.to_json(&o1)).collect::<Vec<_>>(),
            "with_oca_clearance_mm": t_oca.min_clearance() * 1e3,
            "without_oca_clearance_mm": t_no.min_clearance() * 1e3,
            "check21_timed_met": check21_timed, "check21_native_met": check21_native,
        },
        "baselines": rows.iter().map(|r| json!({
            "scene": r.scene, "planner": r.planner, "trials": r.trials, "successes": r.successes,
            "success_rate": r.successes as f64 / r.trials as f64, "status": r.status,
            "final_goal_distance_mm": r.final_goal_distance_mm, "path_length_mm": finite_or_null(r.path_length_mm),
            "min_clearance_mm": finite_or_null(r.clearance_mm), "clearance_of": r.clearance_of,
            "tool_clearance_mm": r.tool_clearance_mm.and_then(|d| d.is_finite().then_some(d)),
            "iterations": r.iterations, "evaluations": r.evaluations, "evaluations_of": r.evaluations_of,
            "median_time_ms": r.time_ms,
        })).collect::<Vec<_>>(),
        "rrt": {"seed": SEED, "trials": rrt_trials},
        "claims": claims,
        "errata": errata,
    });
    write_json(&dir.join("summary.json"), &summary)?;

    // ---- report
    let mut report = String::from("# E9 — planning and OCA-IK (Fig. 22)\n\n");
    let _ = writeln!(
        report,
        "Scenario `fixtures/scenarios/case-study.toml` (O1 and O2 are SPEC E9's assumptions; SPEC §2.8 planner defaults).\n\n## Potential-field plan\n\n| planner | status | steps | path (mm) | clearance to O1 (mm) | O1 window (s) | within 4 mm of the goal | median time (ms) |\n|---|---|---|---|---|---|---|---|"
    );
    for (label, p, c, w, t, ms) in [
        ("APF + tangential", &tan_plan, clearance, window, t4, tan_ms),
        (
            "plain APF",
            &plain_plan,
            plain_clearance,
            plain_window,
            plain_t4,
            plain_ms,
        ),
    ] {
        let _ = writeln!(
            report,
            "| {label} | {:?} | {} | {:.2} | {:.2} | {} | {} | {ms:.3} |",
            p.report.status,
            p.report.iterations,
            p.report.path_length * 1e3,
            c * 1e3,
            w.map_or("—".to_string(), |w| format!(
                "{:.3}–{:.3}",
                w.start, w.end
            )),
            fmt_t(t),
        );
    }
    let _ = writeln!(
        report,
        "\n| O1 influence | measured | dissertation | SPEC reference |\n|---|---|---|---|\n| window (s) | {w_start:.3}–{w_end:.3} | {:.1}–{:.1} | 0.17–0.57 (check 37: start {}–{}, end {}–{}) |\n| x (mm) | {:.1}–{:.1} | {:.0}–{:.0} | 6.4–18.9 |\n| y (mm) | {:.1}–{:.1} | {:.0}–{:.0} | 8.0–24.9 |\n| z (mm) | {:.1}–{:.1} | {:.0}–{:.0} (printed as x, D3.2) | 408–420 |\n| min clearance (mm) | {:.2} | — | 3.3 (check 37: ≥ 2.5) |\n| direction change per step (°) | max {turn_in_max:.2}, mean {turn_in_mean:.3} (outside: max {turn_out_max:.3}) | \"oscillating, non-smooth\" | — |\n| lateral velocity reversals | {lat_rev} (detour {:.2} mm; velocity components reversing: {comp_rev}) | \"oscillating\" | — |",
        paper_window[0],
        paper_window[1],
        CHECK37_START[0],
        CHECK37_START[1],
        CHECK37_END[0],
        CHECK37_END[1],
        box_lo[0],
        box_hi[0],
        paper_region[0][0],
        paper_region[0][1],
        box_lo[1],
        box_hi[1],
        paper_region[1][0],
        paper_region[1][1],
        box_lo[2],
        box_hi[2],
        paper_region[2][0],
        paper_region[2][1],
        clearance * 1e3,
        lat_offset * 1e3,
    );
    let _ = writeln!(
        report,
        "\n## OCA-IK (velocity level, {:.0} Hz, {duration} s)\n\n`timed`: the smoothed reference of `reference_of` ({:.0} mm/s, {:.1} m/s², at rest at the goal from {:.2} s); `native`: the planner's own 1 ms samples, as the SPEC prototype used them; `re-planned`: the range sensors and the re-planner in the loop. Clearances are of the link capsules (r = 20 mm) to O2; O1 acts on the tool point only (SPEC Q45).\n\n| run | min link clearance (mm) | final main-task error (mm / rad) | largest main-task error (mm) | to the goal at {duration} s (mm / rad) | OCA rows active (s) | velocity-limited steps (first) | peak q̇/q̇_max | tool–O1 clearance (mm) |\n|---|---|---|---|---|---|---|---|---|",
        1.0 / IK_DT,
        timing.v_max * 1e3,
        timing.a_max,
        timed.end_time()
    );
    for r in &ik {
        let (n, first, _) = r.limited();
        let _ = writeln!(
            report,
            "| {} | {} | {:.3} / {:.5} | {:.2} | {:.3} / {:.5} | {} | {n} ({}) | {:.2} | {:.2} |",
            r.label,
            if r.min_clearance().is_finite() {
                format!("{:.2}", r.min_clearance() * 1e3)
            } else {
                "—".into()
            },
            r.last().position_error * 1e3,
            r.last().orientation_error,
            r.max_position_error() * 1e3,
            r.to_goal.0 * 1e3,
            r.to_goal.1,
            intervals_text(&r.activation_intervals()),
            fmt_t(first),
            r.peak_rate_ratio.iter().copied().fold(0.0, f64::max),
            point_clearance(&r.tool, [&o1]) * 1e3,
        );
    }
    let _ = writeln!(
        report,
        "\nSPEC E9 reference: without obstacles 1.44 mm / 0.0087 rad at 4 s; with O2 4.64 mm without OCA and 5.86 mm with OCA, final error 3.10 mm. The singular start (θ₃ = 0) saturates the roll rates during the first second, so the tool lags the reference (largest main-task error above) and passes O1 at the tool–O1 clearance in the last column, not at the planned one. Sensing run: O1 read at {}, O2 at {}; re-plans at {} s; smallest capsule–O1 reading {} (O1 is handled on the tool point only, so the 20 mm tool capsule may overlap it: SPEC Q45).",
        fmt_t(o1_revealed),
        fmt_t(o2_revealed),
        sensing
            .replans
            .iter()
            .map(|t| format!("{t:.3}"))
            .collect::<Vec<_>>()
            .join(", "),
        sensing
            .capsule_o1
            .map_or("none".into(), |d| format!("{:.2} mm", d * 1e3)),
    );
    let _ = writeln!(
        report,
        "\n## Baselines (`fixtures/scenarios/local-minima/`)\n\nAPF clearances are of the **tool point** to the obstacles; RRT-Connect's are of the **link capsules** (the tool point's in brackets). RRT-Connect: {rrt_trials} trials, seed {SEED}, streams 0–{}; its path length is the tool-tip path, median over the successful trials, its clearance the smallest over them. Times: wall time, median over {TIMING_REPETITIONS} repetitions (APF) or over the trials (RRT).\n\n| scene | planner | success | status | path length (mm) | min clearance (mm) | iterations | evaluations | time (ms) |\n|---|---|---|---|---|---|---|---|---|",
        rrt_trials - 1
    );
    for r in &rows {
        let _ = writeln!(
            report,
            "| {} | {} | {}/{} | {}{} | {:.1} | {:.2} ({}){} | {:.0} | {:.0} {} | {:.3} |",
            r.scene,
            r.planner,
            r.successes,
            r.trials,
            r.status,
            r.final_goal_distance_mm
                .map_or(String::new(), |d| format!(", d_g = {d:.1} mm")),
            r.path_length_mm,
            r.clearance_mm,
            r.clearance_of,
            r.tool_clearance_mm
                .map_or(String::new(), |d| format!(" [{d:.2} tool point]")),
            r.iterations,
            r.evaluations,
            r.evaluations_of,
            r.time_ms
        );
    }
    report.push_str("\n## Claims\n\n| id | claim | verdict | evidence |\n|---|---|---|---|\n");
    for c in &claims {
        let _ = writeln!(
            report,
            "| {} | {} | {} | {} |",
            c.id,
            cell(&c.statement),
            c.verdict,
            cell(&c.evidence)
        );
    }
    report.push_str("\n## Errata\n\n| id | equation | printed | corrected | evidence |\n|---|---|---|---|---|\n");
    for e in summary["errata"].as_array().into_iter().flatten() {
        let _ = writeln!(
            report,
            "| {} | {} | {} | {} | {} |",
            cell(e["id"].as_str().unwrap_or("")),
            cell(e["equation"].as_str().unwrap_or("")),
            cell(e["printed"].as_str().unwrap_or("")),
            cell(e["corrected"].as_str().unwrap_or("")),
            cell(e["evidence"].as_str().unwrap_or(""))
        );
    }
    report.push_str("\nFigures: `fig22_tool_path.svg`, `fig_o1_clearance.svg`, `fig_ik.svg`. Data: `path.csv`, `baselines.csv`, `rrt_trials.csv`, `summary.json`.\n");
    write_atomic(&dir.join("report.md"), report.as_bytes())?;
    Ok(Experiment {
        name: "planning".into(),
        claims,
        summary,
    })
}

/// Text for one Markdown table cell: `|` escaped.
fn cell(text: &str) -> String {
    text.replace('|', "\\|")
}

fn intervals_text(intervals: &[(f64, f64, usize)]) -> String {
    if intervals.is_empty() {
        return "never".into();
    }
    intervals
        .iter()
        .map(|(a, b, n)| format!("{a:.3}–{b:.3} s (≤ {n} rows)"))
        .collect::<Vec<_>>()
        .join(", ")
}
