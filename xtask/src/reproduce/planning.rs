//! Experiment `planning` (SPEC E9 planner and IK parts; §2.6, §2.8; checks 21, 36, 37): the
//! potential-field plan of the case study with the tangential escape term against plain APF
//! (Fig. 22), the O1 influence window and region against the dissertation's 0.2–0.5 s and
//! (5–15, 5–20, 410–420) mm, the velocity-level OCA-IK on the planner's timed reference with
//! and without O2 and OCA (and driven by the range sensors and re-planning), and the baseline
//! table on the local-minima scenes (tangential APF, plain APF, RRT-Connect).

use crate::figures::{Panel, Series, line_plot, panels};
use crate::output::{workspace_root, write_atomic};
use crate::reproduce::{Claim, Config, Erratum, Error, ExperimentView, Outcome, verdict};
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
    JointTrajectory, OcaOptions, ResolverOptions, SampledTaskReference, StepRecord, TaskSample,
    resolve,
};
use modex_sim::mission::{EventKind, Mission, StepRecorder};
use modex_sim::{load_mission_file, run_mission};
use serde::Serialize;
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
/// The scenario file the experiment reads (relative to the workspace root).
pub const SCENARIO: &str = "fixtures/scenarios/case-study.toml";
/// What the dissertation reports for the O1 window (s); the case-study file's `[paper]`
/// section overrides it when present.
const PAPER_WINDOW: [f64; 2] = [0.2, 0.5];
/// SPEC check 37: bounds of the window's start and end (s).
const CHECK37_START: [f64; 2] = [0.12, 0.25];
const CHECK37_END: [f64; 2] = [0.45, 0.70];
/// SPEC check 37: the planner path is within the goal sphere by this time (s).
const CHECK37_GOAL_BY: f64 = 3.5;
/// The segment region is reproduced when the measured box covers more than this fraction of
/// each of the paper's ranges.
const REGION_COVERAGE: f64 = 0.5;
/// An oscillation reverses the lateral velocity at least this often (one detour reverses once).
const OSCILLATION_REVERSALS: usize = 2;
/// The start is singular when the rates are first velocity-limited before this time (s).
const SINGULAR_WITHIN: f64 = 0.1;

/// The labels of the IK runs the claims and figures pick.
const TIMED_FREE: &str = "timed, no obstacle";
const TIMED_OCA: &str = "timed, O2, OCA";
const TIMED_NO_OCA: &str = "timed, O2, no OCA";
const NATIVE_FREE: &str = "native, no obstacle";
const NATIVE_OCA: &str = "native, O2, OCA";
const NATIVE_NO_OCA: &str = "native, O2, no OCA";
const SENSING: &str = "sensing + re-planning, O2, OCA";

// ---------------------------------------------------------------------------------------
// The typed result: its serialisation is `summary.json`.

/// E9's planning result: the two potential-field plans, O1's influence on them, SPEC check
/// 36, the OCA-IK runs and the baseline table, with the claims and errata they decide.
#[derive(Clone, Debug, Serialize)]
pub struct PlanningStudy {
    /// The seed of the RRT-Connect baseline.
    pub seed: u64,
    /// The scenario file (relative to the workspace root).
    pub scenario: &'static str,
    /// The case study's plans with and without the tangential term.
    pub planner: Planners,
    /// Where and when O1's repulsion shapes the tangential plan.
    pub o1_influence: O1Influence,
    /// The tangential plan's smallest tool-point clearance to O1 (mm; SPEC check 37).
    pub min_o1_clearance_mm: f64,
    /// When the tangential plan first comes within the goal sphere (s; SPEC check 37).
    pub within_goal_sphere_s: Option<f64>,
    /// SPEC check 36: a 5 mm ball on the start–goal midpoint.
    pub check36: Check36,
    /// The OCA-IK on the plan's references.
    pub ik: IkStudy,
    /// The baseline table on the local-minima scenes, one row per scene and planner.
    pub baselines: Vec<BaselineRow>,
    /// The RRT-Connect baseline's seed and trial count.
    pub rrt: RrtSettings,
    /// The claims these numbers decide.
    pub claims: Vec<Claim>,
    /// The errata these numbers show.
    pub errata: Vec<Erratum>,
    /// The scene the figures draw (not in the summary).
    #[serde(skip)]
    pub geometry: Geometry,
    /// Every RRT-Connect trial, for `rrt_trials.csv` (not in the summary).
    #[serde(skip)]
    pub rrt_trials: Vec<RrtTrial>,
    /// The 3-D view of the sensing, re-planning OCA-IK run (not in the summary).
    #[serde(skip)]
    pub views: Vec<ExperimentView>,
}

/// The planner settings and the two plans.
#[derive(Clone, Debug, Serialize)]
pub struct Planners {
    /// The scenario's planner settings (SPEC §2.8).
    pub options: PlannerSettings,
    /// The plan with the corrected tangential term (D2.23).
    pub tangential: TangentialPlan,
    /// The plan without it (plain APF).
    pub plain: PlainPlan,
    /// Repetitions whose median wall time is reported.
    pub timing_repetitions: usize,
}

/// The potential field's settings, in the summary's units.
#[derive(Clone, Debug, Serialize)]
pub struct PlannerSettings {
    /// Attractive gain (1/s).
    pub k_att: f64,
    /// Repulsive gain η (mm⁴/s).
    pub eta_mm4_per_s: f64,
    /// Distance of influence ρ₀ (mm).
    pub rho0_mm: f64,
    /// Speed limit (mm/s).
    pub v_max_mm_s: f64,
    /// Planner step (s).
    pub dt_s: f64,
    /// Convergence distance ε_goal (mm).
    pub eps_goal_mm: f64,
    /// Radius of the goal sphere (mm).
    pub goal_reached_mm: f64,
}

/// What one potential-field plan of the case study shows.
#[derive(Clone, Debug, Serialize)]
pub struct PlanRun {
    /// How the plan ended.
    pub status: PlanStatus,
    /// Planner steps.
    pub iterations: usize,
    /// Length of the tool path (mm).
    pub path_length_mm: f64,
    /// Distance to the goal at the end (mm).
    pub final_goal_distance_mm: f64,
    /// Median wall time over [`TIMING_REPETITIONS`] plans (ms).
    pub median_time_ms: f64,
    /// Smallest tool-point clearance to O1 (mm).
    pub o1_clearance_mm: f64,
    /// When the path first comes within the goal sphere (s).
    pub within_goal_sphere_s: Option<f64>,
    /// The planner's samples (for the figures and `path.csv`; not in the summary).
    #[serde(skip)]
    pub path: Vec<PathSample>,
}

/// The tangential plan: a [`PlanRun`] and its distance to the goal at the scenario's end.
#[derive(Clone, Debug, Serialize)]
pub struct TangentialPlan {
    /// The plan's numbers.
    #[serde(flatten)]
    pub run: PlanRun,
    /// Distance to the goal at the scenario's duration (mm).
    pub goal_distance_at_duration_mm: f64,
}

/// The plain-APF plan: a [`PlanRun`] and its O1 influence window.
#[derive(Clone, Debug, Serialize)]
pub struct PlainPlan {
    /// The plan's numbers.
    #[serde(flatten)]
    pub run: PlanRun,
    /// The envelope of its O1 influence windows (`None`: never within ρ₀).
    pub o1_window: Option<Window>,
}

/// A stretch of a path within ρ₀ of O1.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Window {
    /// First time inside (s).
    pub start_s: f64,
    /// Last time inside (s).
    pub end_s: f64,
    /// The tool positions' bounding box, lower corner (mm).
    pub min_mm: [f64; 3],
    /// Upper corner (mm).
    pub max_mm: [f64; 3],
    /// Smallest clearance to O1 inside (mm).
    pub clearance_mm: f64,
}

impl Window {
    fn of(w: &InfluenceWindow) -> Self {
        Self {
            start_s: w.start,
            end_s: w.end,
            min_mm: mm(w.min),
            max_mm: mm(w.max),
            clearance_mm: w.clearance * 1e3,
        }
    }
}

/// O1's influence on the tangential plan against the dissertation's window and region.
#[derive(Clone, Debug, Serialize)]
pub struct O1Influence {
    /// Each stretch within ρ₀ of O1.
    pub windows: Vec<Window>,
    /// The first window's start (s; `None`: never within ρ₀).
    pub start_s: Option<f64>,
    /// The last window's end (s).
    pub end_s: Option<f64>,
    /// Lower corner of the box around every window (mm; NaN, null in JSON, without one).
    pub box_min_mm: [f64; 3],
    /// Upper corner (mm).
    pub box_max_mm: [f64; 3],
    /// The dissertation's window (s).
    pub paper_window_s: [f64; 2],
    /// The dissertation's region, x, y, z ranges (mm).
    pub paper_region_mm: [[f64; 2]; 3],
    /// Per axis, the fraction of the paper's range the measured box covers.
    pub region_overlap: [f64; 3],
    /// SPEC check 37: the bounds of the window's start (s).
    pub check37_start_bounds_s: [f64; 2],
    /// SPEC check 37: the bounds of its end (s).
    pub check37_end_bounds_s: [f64; 2],
    /// Whether the window meets both.
    pub check37_window_met: bool,
    /// How much the commanded direction turns per step.
    pub turning_deg: Turning,
    /// Sign reversals of the velocity off the start–goal line, whole path.
    pub lateral_velocity_reversals: usize,
    /// The largest offset from the start–goal line (mm).
    pub lateral_offset_mm: f64,
    /// Sign reversals of any Cartesian velocity component.
    pub component_reversals: usize,
    /// Plain APF's lateral velocity reversals.
    pub plain_lateral_velocity_reversals: usize,
    /// Plain APF's largest lateral offset (mm).
    pub plain_lateral_offset_mm: f64,
    /// Plain APF's component reversals.
    pub plain_component_reversals: usize,
    /// Whether the lateral velocity reverses at least twice (out, back, out again).
    pub oscillating: bool,
    /// Path length inside the window (mm).
    pub window_path_length_mm: f64,
    /// Chord between the window's ends (mm).
    pub window_chord_mm: f64,
    /// Planner steps with an active repulsion.
    pub repulsion_active_steps: usize,
}

/// The turn of the commanded direction per planner step (deg).
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Turning {
    /// Largest inside the window.
    pub inside_max: f64,
    /// Mean inside the window.
    pub inside_mean: f64,
    /// Steps inside the window.
    pub inside_steps: usize,
    /// Largest outside.
    pub outside_max: f64,
    /// Mean outside.
    pub outside_mean: f64,
    /// Plain APF's largest inside its own window.
    pub plain_inside_max: f64,
}

/// SPEC check 36: the plans around a ball on the start–goal midpoint.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Check36 {
    /// With the tangential term.
    pub tangential: MidpointEscape,
    /// Plain APF.
    pub plain: MidpointPlan,
}

/// A plan of check 36: how it ended and how far from the goal.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct MidpointPlan {
    /// How the plan ended.
    pub status: PlanStatus,
    /// Distance to the goal at the end (mm).
    pub final_goal_distance_mm: f64,
}

/// The tangential plan of check 36: a [`MidpointPlan`] and its clearance to the ball.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct MidpointEscape {
    /// How the plan ended.
    pub status: PlanStatus,
    /// Distance to the goal at the end (mm).
    pub final_goal_distance_mm: f64,
    /// Smallest clearance to the ball (mm).
    pub min_clearance_mm: f64,
}

/// The OCA-IK runs on the tangential plan.
#[derive(Clone, Debug, Serialize)]
pub struct IkStudy {
    /// The IK sample period (s).
    pub dt_s: f64,
    /// How long each run lasts (s).
    pub duration_s: f64,
    /// The smoothed timed reference of `reference_of`.
    pub timed_reference: TimedReference,
    /// Every run: timed and native references without obstacle, with O2 and OCA, with O2
    /// without OCA, and the sensing and re-planning run.
    pub runs: Vec<IkRun>,
    /// Timed reference, O2 with OCA: smallest link–O2 clearance (mm).
    pub with_oca_clearance_mm: f64,
    /// Timed reference, O2 without OCA (mm).
    pub without_oca_clearance_mm: f64,
    /// Whether SPEC check 21 holds on the timed reference.
    pub check21_timed_met: bool,
    /// Whether it holds on the planner's own timing.
    pub check21_native_met: bool,
}

/// The timed reference's limits and timing.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct TimedReference {
    /// Speed limit (mm/s).
    pub v_max_mm_s: f64,
    /// Acceleration limit (m/s²).
    pub a_max_m_s2: f64,
    /// Angular speed limit (rad/s).
    pub omega_max_rad_s: f64,
    /// When it comes to rest at the goal (s).
    pub end_s: f64,
    /// Largest distance of the smoothed path from the planned one (mm).
    pub max_smoothing_deviation_mm: f64,
    /// When it first comes within the goal sphere (s).
    pub within_goal_sphere_s: Option<f64>,
}

/// What one resolved motion shows.
#[derive(Clone, Debug, Serialize)]
pub struct IkRun {
    /// Which run (reference, obstacle, OCA).
    pub label: String,
    /// The reference it follows: "timed", "native" or "re-planned".
    pub reference: &'static str,
    /// Whether O2 is in the scene.
    pub o2: bool,
    /// Whether OCA is on.
    pub oca: bool,
    /// Smallest link-capsule clearance to the capsule obstacles (mm; `None` without any).
    pub min_link_clearance_mm: Option<f64>,
    /// Main-task position error at the end (mm).
    pub final_main_task_error_mm: f64,
    /// Main-task orientation error at the end (rad).
    pub final_main_task_error_rad: f64,
    /// Largest main-task position error (mm).
    pub max_main_task_error_mm: f64,
    /// Tool to goal at the end (mm).
    pub error_to_goal_mm: f64,
    /// Tool orientation to the goal's at the end (rad).
    pub error_to_goal_rad: f64,
    /// Smallest tool-point clearance to O1 along the motion (mm).
    pub tool_o1_clearance_mm: f64,
    /// Stretches with at least one OCA row active.
    pub activation_intervals_s: Vec<Activation>,
    /// Steps with at least one OCA row active.
    pub active_steps: usize,
    /// Per joint, max |q̇_j| / q̇_max,j.
    pub peak_rate_over_limit: Vec<f64>,
    /// Largest |q̇_j| − q̇_max,j over the run (rad/s or m/s).
    pub worst_rate_excess: f64,
    /// Steps whose rates were scaled down to the limits.
    pub velocity_limited_steps: usize,
    /// The first of them (s).
    pub first_velocity_limited_s: Option<f64>,
    /// The last of them (s).
    pub last_velocity_limited_s: Option<f64>,
    /// Steps with a joint clamped at its limit.
    pub clamped_steps: usize,
    /// Whether every q_k is within the joint limits.
    pub within_joint_limits: bool,
    /// Sensing run only: when each obstacle was first read.
    pub revealed_s: Vec<Revealed>,
    /// Sensing run only: when it re-planned (s).
    pub replans_s: Vec<f64>,
    /// Sensing run only: smallest capsule–O1 reading (mm), the Q45 simplification.
    pub capsule_o1_min_reading_mm: Option<f64>,
    /// Every step's record, for `fig_ik.svg` (not in the summary).
    #[serde(skip)]
    pub records: Vec<StepRecord>,
}

impl IkRun {
    /// When the sensing run first read `obstacle`.
    fn revealed_at(&self, obstacle: &str) -> Option<f64> {
        self.revealed_s
            .iter()
            .find(|r| r.obstacle == obstacle)
            .and_then(|r| r.time)
    }
}

/// A stretch with OCA rows active.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Activation {
    /// First step (s).
    pub start: f64,
    /// Last step (s).
    pub end: f64,
    /// Most rows active at once.
    pub max_rows: usize,
}

/// When the range sensors first read an obstacle.
#[derive(Clone, Debug, Serialize)]
pub struct Revealed {
    /// Its name.
    pub obstacle: String,
    /// When (s; `None`: never).
    pub time: Option<f64>,
}

/// One row of the baseline table.
#[derive(Clone, Debug, Serialize)]
pub struct BaselineRow {
    /// The local-minima scene.
    pub scene: String,
    /// The planner.
    pub planner: String,
    /// Runs (1 for a potential field, the seeds for RRT-Connect).
    pub trials: u64,
    /// Runs that converged.
    pub successes: u64,
    /// successes / trials.
    pub success_rate: f64,
    /// How it ended ("k/n Converged" for RRT-Connect).
    pub status: String,
    /// Potential fields only: distance to the goal at the end (mm).
    pub final_goal_distance_mm: Option<f64>,
    /// Tool path length (mm; RRT: median over the successes, NaN, null in JSON, without any).
    pub path_length_mm: f64,
    /// Smallest clearance (mm) of what `clearance_of` names (+∞, null in JSON, without one).
    pub min_clearance_mm: f64,
    /// What the clearance is of: "tool point" or "link capsules".
    pub clearance_of: &'static str,
    /// RRT only: the tool point's clearance to the tool-point obstacles (mm; +∞ without a
    /// success, null in JSON).
    pub tool_clearance_mm: Option<f64>,
    /// Iterations (RRT: median over the trials).
    pub iterations: f64,
    /// Evaluations of what `evaluations_of` names (RRT: median).
    pub evaluations: f64,
    /// What `evaluations` counts.
    pub evaluations_of: &'static str,
    /// Wall time (ms): median over the repetitions or the trials.
    pub median_time_ms: f64,
}

/// The RRT-Connect baseline's settings.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct RrtSettings {
    /// Its seed.
    pub seed: u64,
    /// Trials per scene (streams 0..trials).
    pub trials: u64,
}

/// One RRT-Connect trial (a row of `rrt_trials.csv`).
#[derive(Clone, Debug)]
pub struct RrtTrial {
    /// The scene.
    pub scene: String,
    /// The stream of [`SEED`].
    pub stream: u64,
    /// How it ended.
    pub status: PlanStatus,
    /// Iterations.
    pub iterations: usize,
    /// Tree nodes.
    pub nodes: usize,
    /// Capsule clearance evaluations.
    pub collision_checks: u64,
    /// Wall time (ms).
    pub time_ms: f64,
    /// Tool-tip path length (mm; NaN unless converged).
    pub tool_path_length_mm: f64,
    /// Smallest link-capsule clearance along the path (mm; NaN unless converged).
    pub capsule_clearance_mm: f64,
    /// Smallest tool-point clearance to the tool-point obstacles (mm; NaN unless converged).
    pub tool_clearance_mm: f64,
}

/// The case study's scene as the figures draw it (SI units).
#[derive(Clone, Debug)]
pub struct Geometry {
    /// The start tool position (m).
    pub start: DVec3,
    /// The goal tool position (m).
    pub goal: DVec3,
    /// O1, the tool-point obstacle.
    pub o1: Obstacle,
    /// O1's centre (m).
    pub o1_centre: DVec3,
    /// O1's radius (m).
    pub o1_radius: f64,
    /// Distance of influence ρ₀ (m).
    pub rho0: f64,
    /// Radius of the goal sphere (m).
    pub goal_reached: f64,
    /// The OCA surface of influence R_o (m).
    pub surface_of_influence: f64,
}

// ---------------------------------------------------------------------------------------
// Helpers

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

/// One resolved motion in SI units, as the claims test it; [`Motion::summary`] turns it into
/// the summary's [`IkRun`].
struct Motion {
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

impl Motion {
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

    /// The summary's record of this motion (mm where the summary has mm).
    fn summary(self, o1: &Obstacle) -> IkRun {
        let last = *self.last();
        let (limited, first_limited, last_limited) = self.limited();
        let min_clearance = self.min_clearance() * 1e3;
        IkRun {
            label: self.label.clone(),
            reference: self.reference,
            o2: self.obstacles,
            oca: self.oca,
            min_link_clearance_mm: min_clearance.is_finite().then_some(min_clearance),
            final_main_task_error_mm: last.position_error * 1e3,
            final_main_task_error_rad: last.orientation_error,
            max_main_task_error_mm: self.max_position_error() * 1e3,
            error_to_goal_mm: self.to_goal.0 * 1e3,
            error_to_goal_rad: self.to_goal.1,
            tool_o1_clearance_mm: point_clearance(&self.tool, [o1]) * 1e3,
            activation_intervals_s: self
                .activation_intervals()
                .iter()
                .map(|w| Activation {
                    start: w.0,
                    end: w.1,
                    max_rows: w.2,
                })
                .collect(),
            active_steps: self
                .records
                .iter()
                .filter(|r| r.active_constraints > 0)
                .count(),
            worst_rate_excess: self.worst_rate_excess,
            velocity_limited_steps: limited,
            first_velocity_limited_s: first_limited,
            last_velocity_limited_s: last_limited,
            clamped_steps: self.records.iter().filter(|r| r.clamped_joints > 0).count(),
            within_joint_limits: self.within_limits,
            revealed_s: self
                .revealed
                .iter()
                .map(|(n, t)| Revealed {
                    obstacle: n.clone(),
                    time: *t,
                })
                .collect(),
            capsule_o1_min_reading_mm: self.capsule_o1.map(|d| d * 1e3),
            peak_rate_over_limit: self.peak_rate_ratio,
            replans_s: self.replans,
            records: self.records,
        }
    }
}

/// Which run a motion is: its label, reference kind and obstacle settings.
struct RunKind {
    label: String,
    reference: &'static str,
    obstacles: bool,
    oca: bool,
}

/// The metrics of a motion given as records and joint rows.
fn motion(
    model: &Model,
    goal: &Se3,
    kind: RunKind,
    records: Vec<StepRecord>,
    q: &[f64],
    qd: &[f64],
) -> Result<Motion, String> {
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
    Ok(Motion {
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
    reference: &SampledTaskReference,
    kind: &'static str,
    oca: bool,
) -> Result<Motion, String> {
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
    motion(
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
fn timed_reference(reference: &Reference, duration: f64) -> Result<SampledTaskReference, String> {
    SampledTaskReference::from_fn(duration, IK_DT, |t| {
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
fn native_reference(path: &[PathSample], duration: f64) -> Result<SampledTaskReference, String> {
    let dt = path
        .get(1)
        .map_or(IK_DT, |s| s.time - path[0].time)
        .max(1e-9);
    SampledTaskReference::from_fn(duration, IK_DT, |t| {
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
fn mission_ik_run(s: &Scenario, mission: &Mission) -> Result<(Motion, ExperimentView), String> {
    let model = &s.model;
    let mut rec = StepRecorder::every(1);
    let run = run_mission(mission, &mut rec).map_err(err)?;
    let steps = rec.finish();
    let mut view =
        crate::view::View::new("E9 planning: the potential field and OCA-IK among O1 and O2");
    view.add_world(&s.world, s.surface_of_influence)?;
    view.add_track(crate::view::track_from_steps(
        SENSING,
        SENSING,
        model,
        &s.world,
        &steps,
        &run.events,
        60.0,
    )?)?;
    view.note(
        "O1 acts on the tool point (the potential field avoids it), O2 on the link capsules (OCA)",
    );
    let view = ExperimentView {
        name: "o1-o2",
        caption: "the sensing, re-planning potential field with OCA-IK: the planned tool path, the resolved arm and each obstacle's surface of influence".into(),
        view,
    };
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
    let mut ik = motion(
        model,
        &s.goal.pose,
        RunKind {
            label: SENSING.into(),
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
    Ok((ik, view))
}

// ---------------------------------------------------------------------------------------
// Baselines

fn baselines(root: &Path, rrt_trials: u64) -> Result<(Vec<BaselineRow>, Vec<RrtTrial>), Error> {
    let dir = root.join("fixtures/scenarios/local-minima");
    let mut rows = Vec::new();
    let mut trials = Vec::new();
    for name in BASELINE_SCENES {
        let s = load_scenario(&dir.join(format!("{name}.toml")))
            .map_err(|e| Error::Input(format!("local-minima scene {name}: {e}")))?;
        let point: Vec<&Obstacle> = s.world.point_obstacles().collect();
        for (label, options) in [
            ("APF + tangential", PlannerOptions::dissertation()),
            ("plain APF", PlannerOptions::without_tangential()),
        ] {
            let field = s.potential_field(&options)?;
            let (p, time_ms) = timed_plan(&field, &s.start.pose, &s.goal.pose)?;
            let positions: Vec<DVec3> = p.path.iter().map(|x| x.position).collect();
            let ok = p.report.status == PlanStatus::Converged;
            let successes = u64::from(ok);
            rows.push(BaselineRow {
                scene: name.into(),
                planner: label.into(),
                trials: 1,
                successes,
                // One trial: the rate is the success itself.
                success_rate: successes as f64,
                status: format!("{:?}", p.report.status),
                final_goal_distance_mm: Some(p.report.final_goal_distance * 1e3),
                path_length_mm: p.report.path_length * 1e3,
                min_clearance_mm: point_clearance(&positions, point.iter().copied()) * 1e3,
                clearance_of: "tool point",
                tool_clearance_mm: None,
                iterations: p.report.iterations as f64,
                evaluations: p.report.distance_queries as f64,
                evaluations_of: "point-obstacle distance queries",
                median_time_ms: time_ms,
            });
        }
        let obstacles = s.world.capsule_scene();
        let q0 = s
            .start
            .q
            .clone()
            .ok_or_else(|| Error::Input(format!("{name}: start.q missing")))?;
        let q1 = s
            .goal
            .q
            .clone()
            .ok_or_else(|| Error::Input(format!("{name}: goal.q missing")))?;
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
            let r = rrt_connect(&s.model, &obstacles, &q0, &q1, &options)?;
            let ms = t.elapsed().as_secs_f64() * 1e3;
            times.push(ms);
            iterations.push(r.iterations as f64);
            checks.push(r.collision_checks as f64);
            let (mut length, mut cap, mut tool) = (f64::NAN, f64::NAN, f64::NAN);
            if r.status == PlanStatus::Converged {
                ok += 1;
                let tips = tip_positions(&s.model, &r.path, 50)?;
                length = polyline_length(&tips) * 1e3;
                lengths.push(length);
                tool = point_clearance(&tips, point.iter().copied()) * 1e3;
                tip = tip.min(tool);
                let mut checker = CapsuleChecker::new(&s.model, &obstacles, options.min_clearance)?;
                if let Some(c) = checker.path_clearance(&r.path)? {
                    cap = c * 1e3;
                    capsule = capsule.min(cap);
                }
            }
            trials.push(RrtTrial {
                scene: name.into(),
                stream,
                status: r.status,
                iterations: r.iterations,
                nodes: r.nodes,
                collision_checks: r.collision_checks,
                time_ms: ms,
                tool_path_length_mm: length,
                capsule_clearance_mm: cap,
                tool_clearance_mm: tool,
            });
        }
        rows.push(BaselineRow {
            scene: name.into(),
            planner: format!("RRT-Connect ({rrt_trials} seeds)"),
            trials: rrt_trials,
            successes: ok,
            success_rate: ok as f64 / rrt_trials as f64,
            status: format!("{ok}/{rrt_trials} Converged"),
            final_goal_distance_mm: None,
            path_length_mm: median(&lengths),
            min_clearance_mm: capsule,
            clearance_of: "link capsules",
            tool_clearance_mm: Some(tip),
            iterations: median(&iterations),
            evaluations: median(&checks),
            evaluations_of: "capsule clearance evaluations",
            median_time_ms: median(&times),
        });
    }
    Ok((rows, trials))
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

/// What Fig. 22 draws.
struct Fig22<'a> {
    tangential: &'a [PathSample],
    plain: &'a [PathSample],
    o1: (DVec3, f64),
    rho0: f64,
    start: DVec3,
    goal: DVec3,
    goal_reached: f64,
    /// The measured influence box (mm): lower and upper corners.
    influence_box: Option<([f64; 3], [f64; 3])>,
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
        if let Some((lo, hi)) = f.influence_box {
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
// The experiment: computes everything, writes nothing.

fn fmt_t(t: Option<f64>) -> String {
    t.map_or("never".to_string(), |t| format!("{t:.3} s"))
}

/// Runs E9's planning and IK parts on `fixtures/scenarios/case-study.toml` and the
/// local-minima scenes (the scenario names its robot; `config.robot` is not used).
pub fn run(config: &Config) -> Result<PlanningStudy, Error> {
    let rrt_trials = config.budget.pick(RRT_TRIALS, 2);
    let root = workspace_root();
    let file = load_mission_file(&root.join(SCENARIO))
        .map_err(|e| Error::Input(format!("{SCENARIO}: {e}")))?;
    let mission = file
        .missions
        .first()
        .map(|m| Mission {
            control: None,
            ..m.clone()
        })
        .ok_or_else(|| Error::Input("case-study.toml describes no mission".into()))?;
    let s = &file.scenario;
    let duration = s.duration.unwrap_or(4.0);
    let o1 = s
        .world
        .point_obstacles()
        .find(|o| o.name == "O1")
        .ok_or_else(|| Error::Input("case-study.toml has no tool-point obstacle O1".into()))?
        .clone();
    let o1_centre = o1.world_from_obstacle.translation;
    let o1_radius = match o1.shape {
        modex_kinematics::ObstacleShape::Ball { radius } => radius,
        _ => return Err(Error::Input("O1 is expected to be a ball (SPEC E9)".into())),
    };
    let (start, goal) = (s.start.pose, s.goal.pose);

    // 1. The plans: with the tangential term (the scenario's SPEC §2.8 settings) and without.
    let tangential_options = s.planner.clone();
    let plain_options = PlannerOptions {
        tangential: false,
        ..s.planner.clone()
    };
    let field = s.potential_field(&tangential_options)?;
    let plain_field = s.potential_field(&plain_options)?;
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
    let region_overlap: [f64; 3] =
        std::array::from_fn(|a| overlap([box_lo[a], box_hi[a]], paper_region[a]));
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
    )?;
    let check36_tan = plan(
        &PotentialField::new(&tangential_options, [mid.clone()])?,
        &start,
        &goal,
    )?;
    let check36_plain = plan(&PotentialField::new(&plain_options, [mid])?, &start, &goal)?;

    // 3. The IK: on the smoothed timed reference (primary) and on the planner's own 1 ms
    // timing (the SPEC prototype's), without obstacles and with O2 with and without OCA.
    let timing = TimingOptions::default();
    let timed = reference_of(&tan_plan, &start, &goal, 0.0, 0.0, &timing)?;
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
    let (sensing, sensing_view) = mission_ik_run(s, &mission)?;
    ik.push(sensing);

    // 4. The baselines.
    let (rows, rrt_trial_rows) = baselines(&root, rrt_trials)?;

    // ---- claims
    let find = |label: &str| {
        ik.iter()
            .find(|r| r.label == label)
            .ok_or(format!("IK run `{label}` missing"))
    };
    let (t_free, t_oca, t_no) = (find(TIMED_FREE)?, find(TIMED_OCA)?, find(TIMED_NO_OCA)?);
    let (n_free, n_oca, n_no) = (find(NATIVE_FREE)?, find(NATIVE_OCA)?, find(NATIVE_NO_OCA)?);
    let sensing = find(SENSING)?;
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
    let sensor_range_mm = s.sensors.range() * 1e3;
    // Oscillating: the lateral velocity reverses at least twice (out, back, out again).
    let oscillates = lat_rev >= OSCILLATION_REVERSALS;
    let stays = t4.is_some_and(|t| {
        tan_plan
            .path
            .iter()
            .filter(|p| p.time >= t)
            .all(|p| p.goal_distance <= s.goal_reached)
    });
    let region_ok = region_overlap.iter().all(|&o| o > REGION_COVERAGE);
    let check21 = |free: &Motion, with: &Motion, without: &Motion| {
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
                "with the assumed O1 (r = {:.0} mm at {:?} mm) the repulsion acts on the tool point (ρ ≤ ρ₀ = {:.0} mm) during {w_start:.3}–{w_end:.3} s ({} window(s), {rep_active} of {} planner steps) vs the paper's {:.1}–{:.1} s (SPEC check 37 bounds: start in [{}, {}], end in [{}, {}] s; SPEC reference 0.17–0.57 s); the field is re-evaluated every {:.0} ms step, and in the sensing run O1 is read at {}{} and O2 at {}: {} re-plan(s)",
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
                // Read on the first tick: the tool capsule starts within sensing range of O1.
                if o1_revealed.is_some_and(|t| t <= 0.0) {
                    format!(
                        " (the tool capsule is within the {sensor_range_mm:.0} mm range of O1 at the start)"
                    )
                } else {
                    String::new()
                },
                fmt_t(o2_revealed),
                sensing.replans.len()
            ),
        ),
        Claim::new(
            "E9-segment-region",
            "the path segment shaped by the obstacle lies at (x, y, z) = (5–15, 5–20, 410–420) mm (printed \"(x, y, x)\", D3.2)",
            verdict::under_assumptions_if(region_ok),
            format!(
                "tool path while ρ ≤ ρ₀: x {:.1}–{:.1}, y {:.1}–{:.1}, z {:.1}–{:.1} mm (SPEC reference x 6.4–18.9, y 8.0–24.9, z 408–420); the box covers {:.0} / {:.0} / {:.0} % of the paper's x / y / z ranges (reproduced when each is above {:.0} %); the agreement rests on the spec's assumed O1 (the obstacle map of Fig. 21 is missing)",
                box_lo[0],
                box_hi[0],
                box_lo[1],
                box_hi[1],
                box_lo[2],
                box_hi[2],
                100.0 * region_overlap[0],
                100.0 * region_overlap[1],
                100.0 * region_overlap[2],
                100.0 * REGION_COVERAGE,
            ),
        ),
        Claim::new(
            "E9-oscillating-segment",
            "that segment is oscillating and non-smooth",
            verdict::under_assumptions_if(oscillates),
            format!(
                "the lateral velocity (off the start–goal line) reverses {lat_rev} time(s) along the whole path (a single detour of {:.2} mm out and back reverses once, an oscillation at least {OSCILLATION_REVERSALS} times; plain APF: {plain_lat_rev}, {:.2} mm), Cartesian velocity components reverse {comp_rev} time(s) (plain APF {plain_comp_rev}){}, and the commanded direction turns by at most {turn_in_max:.2}° per 1 ms step inside the window (mean {turn_in_mean:.3}°, against ≤ {turn_out_max:.3}° outside); the path is {:.2} mm long for a {:.2} mm chord inside the window. With the corrected FIRAS and tangential terms at 1 ms steps the detour is smooth{}",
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
            verdict::under_assumptions_if(stays && t4.is_some_and(|t| t <= CHECK37_GOAL_BY)),
            format!(
                "planner path within {:.0} mm of the goal at {} (SPEC check 37: by {CHECK37_GOAL_BY} s) and {} from then on (plain APF {}), {:.2} mm away at t = {duration} s (it converges to ε_goal = {:.1} mm at {:.2} s); clearance to O1 {:.2} mm (SPEC check 37: ≥ 2.5 mm, reference 3.3 mm; plain APF {:.2} mm); the smoothed timed reference ({:.0} mm/s, {:.1} m/s²) is within 4 mm at {} and at rest at the goal from {:.2} s",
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
            verdict::under_assumptions_if(t_oca.limited().1.is_some_and(|t| t < SINGULAR_WITHIN)),
            format!(
                "timed reference: {} velocity-limited steps, first at {} (at the start: before {SINGULAR_WITHIN} s), last at {}; native timing: first at {}; peak rate as a fraction of its limit, per joint (with OCA, timed) {}",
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
        Erratum {
            id: "D3.2".into(),
            equation: "Ch. V, text on Fig. 22".into(),
            printed: "oscillating segment at (x, y, x) = (5–15, 5–20, 410–420) mm".into(),
            corrected: "(x, y, z) = (5–15, 5–20, 410–420) mm".into(),
            evidence: format!(
                "the path inside O1's influence spans z {:.1}–{:.1} mm and x {:.1}–{:.1} mm: the third range is z (x cannot be both 5–15 and 410–420 mm)",
                box_lo[2], box_hi[2], box_lo[0], box_hi[0]
            ),
        },
        Erratum {
            id: "D2.22".into(),
            equation: "eqs. 46–47 (repulsive potential and force)".into(),
            printed: "U_rep with d(P_g − P_o), 1/d² and 1/P_o inside the bracket, active when d(P_g − P_c) ≤ r; force with the bracket squared".into(),
            corrected: "FIRAS: U_rep = ½η(1/ρ − 1/ρ₀)² for ρ ≤ ρ₀, F_rep = η(1/ρ − 1/ρ₀)(1/ρ²) n̂, ρ the tool–obstacle surface distance".into(),
            evidence: format!(
                "with the printed activation (goal–tool distance ≤ ρ₀ = {:.0} mm) no repulsion can act near O1, whose surface is {:.1} mm from the goal: the tool would follow the straight start–goal line, whose clearance to O1 is {:.2} mm (it passes through O1); the corrected field keeps {:.2} mm",
                rho0 * 1e3,
                goal_from_o1 * 1e3,
                line_clearance * 1e3,
                clearance * 1e3
            ),
        },
        Erratum {
            id: "D2.24".into(),
            equation: "eq. 51".into(),
            printed: "F_total = −∇(U_att + U_rep + U_tan)".into(),
            corrected: "F_total = F_att + Σ_j (F_rep,j + F_tan,j), F_tan = ‖F_rep‖ t̂ a non-conservative field (no potential)".into(),
            evidence: format!(
                "circulation ∮F·dl around a half-annulus about O1 (radii r + 1 and r + 8 mm, in the plane of the goal direction): total {:.4e} m²/s, tangential part {:.4e}, repulsive part {:.1e}, attractive part {:.1e}; a gradient field has zero circulation",
                circ_total, circ_tan, circ_rep, circ_att
            ),
        },
        Erratum {
            id: "D2.23".into(),
            equation: "eqs. 48–49 (tangential potential)".into(),
            printed: "U_tan = ‖U_rep‖·[cos(θ_x + π/2), cos(θ_y + π/2), cos(θ_z + π/2)]ᵀ, F_tan = −∇U_tan".into(),
            corrected: "F_tan,j = ‖F_rep,j‖ t̂_j, t̂_j the goal direction projected on the obstacle's tangent plane (fallback n̂ × e_z)".into(),
            evidence: format!(
                "with the corrected term the check-36 local minimum is escaped ({:?}, {:.2} mm from the goal) where plain APF stops at {:.1} mm ({:?})",
                check36_tan.report.status,
                check36_tan.report.final_goal_distance * 1e3,
                check36_plain.report.final_goal_distance * 1e3,
                check36_plain.report.status
            ),
        },
    ];

    // ---- the result
    let (with_oca_clearance_mm, without_oca_clearance_mm) =
        (t_oca.min_clearance() * 1e3, t_no.min_clearance() * 1e3);
    let timed_reference = TimedReference {
        v_max_mm_s: timing.v_max * 1e3,
        a_max_m_s2: timing.a_max,
        omega_max_rad_s: timing.omega_max,
        end_s: timed.end_time(),
        max_smoothing_deviation_mm: timed.max_deviation() * 1e3,
        within_goal_sphere_s: timed_t4,
    };
    let plan_run = |p: Plan, median_time_ms: f64, o1_clearance: f64, within: Option<f64>| PlanRun {
        status: p.report.status,
        iterations: p.report.iterations,
        path_length_mm: p.report.path_length * 1e3,
        final_goal_distance_mm: p.report.final_goal_distance * 1e3,
        median_time_ms,
        o1_clearance_mm: o1_clearance * 1e3,
        within_goal_sphere_s: within,
        path: p.path,
    };
    let goal_distance_at_duration_mm = at_duration(&tan_plan.path) * 1e3;
    let planner = Planners {
        options: PlannerSettings {
            k_att: tangential_options.k_att,
            eta_mm4_per_s: tangential_options.eta * 1e12,
            rho0_mm: rho0 * 1e3,
            v_max_mm_s: tangential_options.v_max * 1e3,
            dt_s: tangential_options.dt,
            eps_goal_mm: tangential_options.eps_goal * 1e3,
            goal_reached_mm: s.goal_reached * 1e3,
        },
        tangential: TangentialPlan {
            run: plan_run(tan_plan, tan_ms, clearance, t4),
            goal_distance_at_duration_mm,
        },
        plain: PlainPlan {
            run: plan_run(plain_plan, plain_ms, plain_clearance, plain_t4),
            o1_window: plain_window.as_ref().map(Window::of),
        },
        timing_repetitions: TIMING_REPETITIONS,
    };
    Ok(PlanningStudy {
        seed: SEED,
        scenario: SCENARIO,
        planner,
        o1_influence: O1Influence {
            windows: windows.iter().map(Window::of).collect(),
            start_s: window.map(|w| w.start),
            end_s: window.map(|w| w.end),
            box_min_mm: box_lo,
            box_max_mm: box_hi,
            paper_window_s: paper_window,
            paper_region_mm: paper_region,
            region_overlap,
            check37_start_bounds_s: CHECK37_START,
            check37_end_bounds_s: CHECK37_END,
            check37_window_met: in_check37,
            turning_deg: Turning {
                inside_max: turn_in_max,
                inside_mean: turn_in_mean,
                inside_steps: turn_in_n,
                outside_max: turn_out_max,
                outside_mean: turn_out_mean,
                plain_inside_max: plain_turn_max,
            },
            lateral_velocity_reversals: lat_rev,
            lateral_offset_mm: lat_offset * 1e3,
            component_reversals: comp_rev,
            plain_lateral_velocity_reversals: plain_lat_rev,
            plain_lateral_offset_mm: plain_lat_offset * 1e3,
            plain_component_reversals: plain_comp_rev,
            oscillating: oscillates,
            window_path_length_mm: window_length * 1e3,
            window_chord_mm: window_chord * 1e3,
            repulsion_active_steps: rep_active,
        },
        min_o1_clearance_mm: clearance * 1e3,
        within_goal_sphere_s: t4,
        check36: Check36 {
            tangential: MidpointEscape {
                status: check36_tan.report.status,
                final_goal_distance_mm: check36_tan.report.final_goal_distance * 1e3,
                min_clearance_mm: check36_tan.report.min_clearance * 1e3,
            },
            plain: MidpointPlan {
                status: check36_plain.report.status,
                final_goal_distance_mm: check36_plain.report.final_goal_distance * 1e3,
            },
        },
        ik: IkStudy {
            dt_s: IK_DT,
            duration_s: duration,
            timed_reference,
            runs: ik.into_iter().map(|m| m.summary(&o1)).collect(),
            with_oca_clearance_mm,
            without_oca_clearance_mm,
            check21_timed_met: check21_timed,
            check21_native_met: check21_native,
        },
        baselines: rows,
        rrt: RrtSettings {
            seed: SEED,
            trials: rrt_trials,
        },
        claims,
        errata,
        geometry: Geometry {
            start: start.translation,
            goal: goal.translation,
            o1,
            o1_centre,
            o1_radius,
            rho0,
            goal_reached: s.goal_reached,
            surface_of_influence: s.surface_of_influence,
        },
        rrt_trials: rrt_trial_rows,
        views: vec![sensing_view],
    })
}

// ---------------------------------------------------------------------------------------
// Outputs: everything below draws and writes from the typed result only.

impl Outcome for PlanningStudy {
    const NAME: &'static str = "planning";

    fn claims(&self) -> &[Claim] {
        &self.claims
    }

    fn views(&self) -> &[ExperimentView] {
        &self.views
    }

    fn write_files(&self, dir: &Path) -> Result<(), String> {
        let g = &self.geometry;
        let (tangential, plain) = (
            &self.planner.tangential.run.path,
            &self.planner.plain.run.path,
        );
        let o1 = &self.o1_influence;
        fig22(
            &dir.join("fig22_tool_path.svg"),
            &Fig22 {
                tangential,
                plain,
                o1: (g.o1_centre, g.o1_radius),
                rho0: g.rho0,
                start: g.start,
                goal: g.goal,
                goal_reached: g.goal_reached,
                influence_box: o1.start_s.map(|_| (o1.box_min_mm, o1.box_max_mm)),
                paper_region: o1.paper_region_mm,
            },
        )?;
        self.fig_o1_clearance(&dir.join("fig_o1_clearance.svg"))?;
        self.fig_ik(&dir.join("fig_ik.svg"))?;
        write_atomic(&dir.join("path.csv"), self.path_csv().as_bytes())?;
        write_atomic(&dir.join("baselines.csv"), self.baselines_csv().as_bytes())?;
        write_atomic(
            &dir.join("rrt_trials.csv"),
            self.rrt_trials_csv().as_bytes(),
        )?;
        write_atomic(&dir.join("report.md"), self.report()?.as_bytes())
    }
}

impl PlanningStudy {
    /// The IK run labelled `label`.
    fn ik_run(&self, label: &str) -> Option<&IkRun> {
        self.ik.runs.iter().find(|r| r.label == label)
    }

    /// ρ, the tool point's clearance to O1 (mm).
    fn rho_mm(&self, p: &PathSample) -> f64 {
        self.geometry.o1.distance_to_point(p.position).0 * 1e3
    }

    /// `fig_o1_clearance.svg`: ρ(t) of both plans against ρ₀ and the paper's window.
    fn fig_o1_clearance(&self, path: &Path) -> Result<(), String> {
        let rho0 = self.geometry.rho0;
        let paper_window = self.o1_influence.paper_window_s;
        let series_over_time = |path: &[PathSample]| {
            path.iter()
                .filter(|p| p.time <= 1.5)
                .map(|p| (p.time, self.rho_mm(p)))
                .collect::<Vec<_>>()
        };
        line_plot(
            path,
            "Tool-point clearance to O1 over time (influence while ≤ ρ₀)",
            "t (s)",
            "ρ (mm)",
            &[
                Series {
                    label: "APF + tangential".into(),
                    points: series_over_time(&self.planner.tangential.run.path),
                },
                Series {
                    label: "plain APF".into(),
                    points: series_over_time(&self.planner.plain.run.path),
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
        )
    }

    /// `fig_ik.svg`: link–O2 clearance, main-task error and velocity scaling over time.
    fn fig_ik(&self, path: &Path) -> Result<(), String> {
        let ik_series = |label: &str, f: &dyn Fn(&StepRecord) -> f64| {
            let run = self.ik_run(label);
            Series {
                label: run.map_or(String::new(), |r| r.label.clone()),
                points: run.map_or(Vec::new(), |r| {
                    r.records
                        .iter()
                        .step_by(5)
                        .map(|x| (x.t, f(x)))
                        .filter(|p| p.1.is_finite())
                        .collect()
                }),
            }
        };
        let clearance_mm = |r: &StepRecord| r.min_clearance * 1e3;
        let error_mm = |r: &StepRecord| r.position_error * 1e3;
        let scale = |r: &StepRecord| r.velocity_scale.log10();
        let soi = self.geometry.surface_of_influence;
        let mut clearance_series = vec![
            ik_series(TIMED_OCA, &clearance_mm),
            ik_series(TIMED_NO_OCA, &clearance_mm),
            ik_series(SENSING, &clearance_mm),
        ];
        clearance_series.push(Series {
            label: "R_o".into(),
            points: vec![(0.0, soi * 1e3), (self.ik.duration_s, soi * 1e3)],
        });
        panels(
            path,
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
                        ik_series(TIMED_FREE, &error_mm),
                        ik_series(TIMED_OCA, &error_mm),
                        ik_series(TIMED_NO_OCA, &error_mm),
                    ],
                    equal_axes: false,
                    lines: true,
                },
                Panel {
                    title: "(c) velocity scaling factor".into(),
                    x_label: "t (s)".into(),
                    y_label: "log10 scale (0: within q̇_max)".into(),
                    series: vec![ik_series(TIMED_OCA, &scale), ik_series(NATIVE_OCA, &scale)],
                    equal_axes: false,
                    lines: true,
                },
            ],
            3,
        )
    }

    /// `path.csv`: the tangential plan's samples.
    fn path_csv(&self) -> String {
        let mut csv =
            String::from("t_s,x_mm,y_mm,z_mm,goal_distance_mm,o1_clearance_mm,active,speed_mm_s\n");
        for p in &self.planner.tangential.run.path {
            let v = mm(p.position);
            let _ = writeln!(
                csv,
                "{:.3},{:.4},{:.4},{:.4},{:.4},{:.4},{},{:.3}",
                p.time,
                v[0],
                v[1],
                v[2],
                p.goal_distance * 1e3,
                self.rho_mm(p),
                p.active,
                p.velocity.length() * 1e3
            );
        }
        csv
    }

    /// `baselines.csv`: the baseline table.
    fn baselines_csv(&self) -> String {
        let mut csv = String::from(
            "scene,planner,trials,successes,success_rate,status,final_goal_distance_mm,path_length_mm,min_clearance_mm,clearance_of,tool_clearance_mm,iterations,evaluations,evaluations_of,time_ms\n",
        );
        for r in &self.baselines {
            let _ = writeln!(
                csv,
                "{},{},{},{},{:.3},{},{},{:.3},{:.4},{},{},{},{},{},{:.4}",
                r.scene,
                r.planner,
                r.trials,
                r.successes,
                r.success_rate,
                r.status,
                r.final_goal_distance_mm
                    .map_or(String::new(), |d| format!("{d:.3}")),
                r.path_length_mm,
                r.min_clearance_mm,
                r.clearance_of,
                r.tool_clearance_mm
                    .map_or(String::new(), |d| format!("{d:.4}")),
                r.iterations,
                r.evaluations,
                r.evaluations_of,
                r.median_time_ms
            );
        }
        csv
    }

    /// `rrt_trials.csv`: one row per RRT-Connect trial.
    fn rrt_trials_csv(&self) -> String {
        let mut csv = String::from(
            "scene,stream,status,iterations,nodes,collision_checks,time_ms,tool_path_length_mm,capsule_clearance_mm,tool_clearance_mm\n",
        );
        for t in &self.rrt_trials {
            let _ = writeln!(
                csv,
                "{},{},{:?},{},{},{},{:.3},{:.3},{:.4},{:.4}",
                t.scene,
                t.stream,
                t.status,
                t.iterations,
                t.nodes,
                t.collision_checks,
                t.time_ms,
                t.tool_path_length_mm,
                t.capsule_clearance_mm,
                t.tool_clearance_mm
            );
        }
        csv
    }

    /// `report.md`.
    fn report(&self) -> Result<String, String> {
        let o1 = &self.o1_influence;
        let (paper_window, paper_region) = (o1.paper_window_s, o1.paper_region_mm);
        let (box_lo, box_hi) = (o1.box_min_mm, o1.box_max_mm);
        let t = &o1.turning_deg;
        let (w_start, w_end) = (o1.start_s.unwrap_or(f64::NAN), o1.end_s.unwrap_or(f64::NAN));
        let mut report = String::from("# E9 — planning and OCA-IK (Fig. 22)\n\n");
        let _ = writeln!(
            report,
            "Scenario `{}` (O1 and O2 are SPEC E9's assumptions; SPEC §2.8 planner defaults).\n\n## Potential-field plan\n\n| planner | status | steps | path (mm) | clearance to O1 (mm) | O1 window (s) | within 4 mm of the goal | median time (ms) |\n|---|---|---|---|---|---|---|---|",
            self.scenario
        );
        let tangential_window = o1.start_s.zip(o1.end_s);
        let plain_window = self.planner.plain.o1_window.map(|w| (w.start_s, w.end_s));
        for (label, p, w) in [
            (
                "APF + tangential",
                &self.planner.tangential.run,
                tangential_window,
            ),
            ("plain APF", &self.planner.plain.run, plain_window),
        ] {
            let _ = writeln!(
                report,
                "| {label} | {:?} | {} | {:.2} | {:.2} | {} | {} | {:.3} |",
                p.status,
                p.iterations,
                p.path_length_mm,
                p.o1_clearance_mm,
                w.map_or("—".to_string(), |(a, b)| format!("{a:.3}–{b:.3}")),
                fmt_t(p.within_goal_sphere_s),
                p.median_time_ms,
            );
        }
        let _ = writeln!(
            report,
            "\n| O1 influence | measured | dissertation | SPEC reference |\n|---|---|---|---|\n| window (s) | {w_start:.3}–{w_end:.3} | {:.1}–{:.1} | 0.17–0.57 (check 37: start {}–{}, end {}–{}) |\n| x (mm) | {:.1}–{:.1} | {:.0}–{:.0} | 6.4–18.9 |\n| y (mm) | {:.1}–{:.1} | {:.0}–{:.0} | 8.0–24.9 |\n| z (mm) | {:.1}–{:.1} | {:.0}–{:.0} (printed as x, D3.2) | 408–420 |\n| min clearance (mm) | {:.2} | — | 3.3 (check 37: ≥ 2.5) |\n| direction change per step (°) | max {:.2}, mean {:.3} (outside: max {:.3}) | \"oscillating, non-smooth\" | — |\n| lateral velocity reversals | {} (detour {:.2} mm; velocity components reversing: {}) | \"oscillating\" | — |",
            paper_window[0],
            paper_window[1],
            o1.check37_start_bounds_s[0],
            o1.check37_start_bounds_s[1],
            o1.check37_end_bounds_s[0],
            o1.check37_end_bounds_s[1],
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
            self.min_o1_clearance_mm,
            t.inside_max,
            t.inside_mean,
            t.outside_max,
            o1.lateral_velocity_reversals,
            o1.lateral_offset_mm,
            o1.component_reversals,
        );
        let (ik, timed) = (&self.ik, &self.ik.timed_reference);
        let duration = ik.duration_s;
        let _ = writeln!(
            report,
            "\n## OCA-IK (velocity level, {:.0} Hz, {duration} s)\n\n`timed`: the smoothed reference of `reference_of` ({:.0} mm/s, {:.1} m/s², at rest at the goal from {:.2} s); `native`: the planner's own 1 ms samples, as the SPEC prototype used them; `re-planned`: the range sensors and the re-planner in the loop. Clearances are of the link capsules (r = 20 mm) to O2; O1 acts on the tool point only (SPEC Q45).\n\n| run | min link clearance (mm) | final main-task error (mm / rad) | largest main-task error (mm) | to the goal at {duration} s (mm / rad) | OCA rows active (s) | velocity-limited steps (first) | peak q̇/q̇_max | tool–O1 clearance (mm) |\n|---|---|---|---|---|---|---|---|---|",
            1.0 / ik.dt_s,
            timed.v_max_mm_s,
            timed.a_max_m_s2,
            timed.end_s
        );
        for r in &ik.runs {
            let intervals: Vec<(f64, f64, usize)> = r
                .activation_intervals_s
                .iter()
                .map(|a| (a.start, a.end, a.max_rows))
                .collect();
            let _ = writeln!(
                report,
                "| {} | {} | {:.3} / {:.5} | {:.2} | {:.3} / {:.5} | {} | {} ({}) | {:.2} | {:.2} |",
                r.label,
                r.min_link_clearance_mm
                    .map_or("—".into(), |d| format!("{d:.2}")),
                r.final_main_task_error_mm,
                r.final_main_task_error_rad,
                r.max_main_task_error_mm,
                r.error_to_goal_mm,
                r.error_to_goal_rad,
                intervals_text(&intervals),
                r.velocity_limited_steps,
                fmt_t(r.first_velocity_limited_s),
                r.peak_rate_over_limit.iter().copied().fold(0.0, f64::max),
                r.tool_o1_clearance_mm,
            );
        }
        let sensing = self
            .ik_run(SENSING)
            .ok_or(format!("IK run `{SENSING}` missing"))?;
        let _ = writeln!(
            report,
            "\nSPEC E9 reference: without obstacles 1.44 mm / 0.0087 rad at 4 s; with O2 4.64 mm without OCA and 5.86 mm with OCA, final error 3.10 mm. The singular start (θ₃ = 0) saturates the roll rates during the first second, so the tool lags the reference (largest main-task error above) and passes O1 at the tool–O1 clearance in the last column, not at the planned one. Sensing run: O1 read at {}, O2 at {}; re-plans at {} s; smallest capsule–O1 reading {} (O1 is handled on the tool point only, so the 20 mm tool capsule may overlap it: SPEC Q45).",
            fmt_t(sensing.revealed_at("O1")),
            fmt_t(sensing.revealed_at("O2")),
            sensing
                .replans_s
                .iter()
                .map(|t| format!("{t:.3}"))
                .collect::<Vec<_>>()
                .join(", "),
            sensing
                .capsule_o1_min_reading_mm
                .map_or("none".into(), |d| format!("{d:.2} mm")),
        );
        let rrt_trials = self.rrt.trials;
        let _ = writeln!(
            report,
            "\n## Baselines (`fixtures/scenarios/local-minima/`)\n\nAPF clearances are of the **tool point** to the obstacles; RRT-Connect's are of the **link capsules** (the tool point's in brackets). RRT-Connect: {rrt_trials} trials, seed {}, streams 0–{}; its path length is the tool-tip path, median over the successful trials, its clearance the smallest over them. Times: wall time, median over {} repetitions (APF) or over the trials (RRT).\n\n| scene | planner | success | status | path length (mm) | min clearance (mm) | iterations | evaluations | time (ms) |\n|---|---|---|---|---|---|---|---|---|",
            self.rrt.seed,
            rrt_trials.saturating_sub(1),
            self.planner.timing_repetitions,
        );
        for r in &self.baselines {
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
                r.min_clearance_mm,
                r.clearance_of,
                r.tool_clearance_mm
                    .map_or(String::new(), |d| format!(" [{d:.2} tool point]")),
                r.iterations,
                r.evaluations,
                r.evaluations_of,
                r.median_time_ms
            );
        }
        report.push_str("\n## Claims\n\n| id | claim | verdict | evidence |\n|---|---|---|---|\n");
        for c in &self.claims {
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
        for e in &self.errata {
            let _ = writeln!(
                report,
                "| {} | {} | {} | {} | {} |",
                cell(&e.id),
                cell(&e.equation),
                cell(&e.printed),
                cell(&e.corrected),
                cell(&e.evidence)
            );
        }
        report.push_str("\nFigures: `fig22_tool_path.svg`, `fig_o1_clearance.svg`, `fig_ik.svg`. Data: `path.csv`, `baselines.csv`, `rrt_trials.csv`, `summary.json`.\n");
        Ok(report)
    }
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
