//! Experiment `case-study` (SPEC E9): the 7-DOF case study end to end — the potential-field
//! planner with range sensing and re-planning, the OCA-IK resolver at 1 kHz turning the tool
//! reference into joint references, and SMC / BELBIC-SMC tracking them on a ±5 % plant under
//! the eq. 79 disturbances at h = 10⁻⁵ s (Figs. 22–24). It also writes the torque input of the
//! MuJoCo cross-check (`fixtures/reference/generate_mujoco_replay.py`).

use crate::figures::{Panel, Series, panels};
use crate::output::{workspace_root, write_atomic, write_json};
use crate::reproduce::{Claim, Config, Error, ExperimentView, Outcome, verdict};
use modex_sim::mission::{Mission, MissionRun, RecordedStep, StepRecorder};
use modex_sim::{RunReport, RunStatus, load_mission_file, run_mission};
use rayon::prelude::*;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;

/// The dissertation's "re-calculates quickly" window (s).
pub const COLLISION_WINDOW: (f64, f64) = (0.2, 0.5);
/// Replay length of the MuJoCo cross-check (s).
pub const REPLAY_SECONDS: f64 = 1.0;
/// The scenario file the experiment runs (relative to the workspace root).
pub const SCENARIO: &str = "fixtures/scenarios/case-study.toml";
/// The plant the claims compare the controllers on.
const SEEDED_PLANT: &str = "seeded ±5 %";
/// Frames per simulated second of the 3-D view.
const VIEW_FPS: f64 = 60.0;
/// "Similar tracking error": the final errors differ by less than this (m, rad).
const SIMILAR_WITHIN: (f64, f64) = (2e-3, 0.02);
/// A final tracking error at least this large (m) has not converged to zero.
const NOT_CONVERGED_ABOVE: f64 = 1e-4;

/// E9's closed-loop result: the kinematic pipeline (re-plans, clearances) and each controller
/// on each plant, with the claims they decide.
#[derive(Clone, Debug, Serialize)]
pub struct CaseStudy {
    /// The seeds of the seeded plant's draw and of the eq. 79 disturbances.
    pub seed: Seeds,
    /// The scenario file (relative to the workspace root).
    pub scenario: &'static str,
    /// Step, rates, durations and uncertainty.
    pub settings: Settings,
    /// The kinematic mission alone (planner, sensing, OCA-IK).
    pub kinematic: KinematicPipeline,
    /// Each controller on each plant.
    pub runs: Vec<TrackedRun>,
    /// The claims these numbers decide.
    pub claims: Vec<Claim>,
    /// What Fig. 22 draws (not in the summary).
    #[serde(skip)]
    pub tool_path: ToolPath,
    /// The MuJoCo cross-check's input, `mujoco_replay_input.json` (not in the summary).
    #[serde(skip)]
    pub replay: MujocoReplay,
    /// The 3-D view: the kinematic pipeline and each controller's executed motion on the
    /// seeded plant (not in the summary).
    #[serde(skip)]
    pub views: Vec<ExperimentView>,
}

/// The case study's seeds.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Seeds {
    /// The seeded plant's draw of lengths and masses.
    pub uncertainty: u64,
    /// The eq. 79 disturbance factors.
    pub disturbance: u64,
}

/// The simulation's settings.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Settings {
    /// Plant step h (s).
    pub h: f64,
    /// IK / reference rate (Hz).
    pub ik_rate_hz: f64,
    /// The mission's duration (s).
    pub duration_s: f64,
    /// How long the closed loop is tracked (s; the quick budget tracks less).
    pub tracked_s: f64,
    /// The seeded plant's relative uncertainty δ.
    pub uncertainty: f64,
    /// The dissertation's collision window (s).
    pub collision_window_s: (f64, f64),
}

/// What the kinematic mission shows.
#[derive(Clone, Debug, Serialize)]
pub struct KinematicPipeline {
    /// When the known scene changed and the planner re-planned (s).
    pub replans_s: Vec<f64>,
    /// Smallest reference clearance of the links to the capsule obstacles (m).
    pub min_link_clearance_m: f64,
    /// Most OCA rows active at once.
    pub max_active_oca_rows: usize,
    /// The IK's main-task error at the end.
    pub final_main_task_error: TaskError,
    /// The mission's verdict.
    pub verdict: String,
}

/// A tool error: position and orientation.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct TaskError {
    /// Position error (m).
    pub position_m: f64,
    /// Orientation error (rad).
    pub orientation_rad: f64,
}

/// One controller on one plant.
#[derive(Clone, Debug, Serialize)]
pub struct TrackedRun {
    /// The controller's label.
    pub controller: String,
    /// The plant's label.
    pub plant: String,
    /// "completed" or why it diverged.
    pub status: String,
    /// Whether the closed loop completed.
    pub completed: bool,
    /// The real tool against the reference tool at the last tick (m; NaN, null in JSON,
    /// without one).
    pub final_position_error_m: f64,
    /// The orientation error at the last tick (rad).
    pub final_orientation_error_rad: f64,
    /// Largest position error over the run (m).
    pub max_position_error_m: f64,
    /// The mission's verdict.
    pub verdict: String,
    /// Whether the mission reached its goal.
    pub reached: bool,
    /// Per-joint tracking and chattering metrics.
    pub joints: Vec<JointSummary>,
    /// Per joint, TV of the robust input per second inside and outside the collision window.
    pub tv_inside_outside_window: Vec<(f64, f64)>,
    /// The real tool (true model at the plant's final q) to the goal (m; not in the summary,
    /// the no-convergence claim's evidence states it).
    #[serde(skip)]
    pub final_goal_error_m: f64,
    /// (t, ‖p_ref − p‖, ∠(R_ref, R)) at every tick: the real tool (true model at q) against
    /// the reference tool (nominal model at q_ref); for Fig. 23 and `task_errors.csv`.
    #[serde(skip)]
    pub task_error: Vec<(f64, f64, f64)>,
    /// (t, q_d − q per joint) at every logged row, for Fig. 24.
    #[serde(skip)]
    pub joint_error: Vec<(f64, Vec<f64>)>,
    /// The executed motion (the plant's q on the plant's model), for the 3-D view.
    #[serde(skip)]
    pub track: Option<crate::view::Track>,
}

impl TrackedRun {
    /// TV of the robust input per second, summed over the joints.
    fn tv_total(&self) -> f64 {
        self.joints.iter().map(|m| m.robust_tv_rate).sum()
    }

    /// Per joint, TV inside the collision window over TV outside it.
    fn tv_ratio(&self) -> Vec<f64> {
        self.tv_inside_outside_window
            .iter()
            .map(|(i, o)| if *o > 0.0 { i / o } else { f64::NAN })
            .collect()
    }
}

/// One joint's metrics over a tracked run.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct JointSummary {
    /// RMS tracking error.
    pub rms_error: f64,
    /// Largest |e|.
    pub max_error: f64,
    /// TV of the robust input per second.
    pub robust_tv_rate: f64,
    /// Sign changes of the robust input per second.
    pub robust_sign_changes_rate: f64,
    /// Fraction of the robust input's power above 50 Hz.
    pub robust_power_above_50hz: Option<f64>,
    /// RMS of the control input.
    pub effort_rms: f64,
}

/// The kinematic mission's tool path and the tool-point obstacles, for Fig. 22.
#[derive(Clone, Debug, Default)]
pub struct ToolPath {
    /// The reference tool position at every tick (m).
    pub positions: Vec<[f64; 3]>,
    /// Each ball obstacle acting on the tool point: centre (m) and radius (m).
    pub balls: Vec<([f64; 3], f64)>,
}

/// The MuJoCo cross-check input: law B's net torques u − τ_d at 1 kHz, replayed open loop.
#[derive(Clone, Debug, Default, Serialize)]
pub struct MujocoReplay {
    /// The robot's name.
    pub robot: String,
    /// How long each torque row is held (s).
    pub hold_s: f64,
    /// MuJoCo's step (s).
    pub step_s: f64,
    /// MuJoCo's integrator.
    pub integrator: &'static str,
    /// Initial q.
    pub q0: Vec<f64>,
    /// Initial q̇.
    pub qd0: Vec<f64>,
    /// The torque rows.
    pub tau: Vec<Vec<f64>>,
    /// What the torques are.
    pub note: &'static str,
}

fn status_text(r: &RunReport) -> String {
    match &r.status {
        RunStatus::Completed => "completed".into(),
        RunStatus::Diverged(d) => d.to_string(),
    }
}

/// A mission with every tick recorded.
fn recorded(m: &Mission) -> Result<(MissionRun, Vec<RecordedStep>), Error> {
    let mut rec = StepRecorder::every(1);
    let run = run_mission(m, &mut rec)?;
    Ok((run, rec.finish()))
}

/// One controlled mission tracked for `tracked` seconds, and its net joint torques u − τ_d
/// at the logged rows of the first [`REPLAY_SECONDS`] (the MuJoCo replay's input).
fn tracked_run(m: &Mission, tracked: f64, h: f64) -> Result<(TrackedRun, Vec<Vec<f64>>), Error> {
    let mut m = m.clone();
    m.duration = tracked;
    let (run, steps) = recorded(&m)?;
    let c = m.control.as_ref().ok_or("a controlled mission")?;
    let label = format!("{} on {}", c.label, c.plant.label);
    let track = crate::view::track_from_steps(
        &label,
        &label,
        &m.executed_model()?,
        &m.world,
        &steps,
        &run.events,
        VIEW_FPS,
    )?;
    let report = run
        .closed_loop
        .clone()
        .ok_or("a controlled mission reports its closed loop")?;
    let task_error: Vec<(f64, f64, f64)> = steps
        .iter()
        .filter_map(|s| s.tracking_error.map(|e| (s.time, e.0, e.1)))
        .filter(|e| e.1.is_finite())
        .collect();
    let (final_position, final_orientation) = task_error
        .last()
        .map_or((f64::NAN, f64::NAN), |e| (e.1, e.2));
    let net_torque = report
        .log
        .iter()
        .take_while(|row| row.time < REPLAY_SECONDS - 1e-12)
        .map(|row| {
            row.tau
                .iter()
                .zip(&row.disturbance)
                .map(|(u, d)| u - d)
                .collect()
        })
        .collect();
    let run = TrackedRun {
        controller: c.label.clone(),
        plant: c.plant.label.clone(),
        status: status_text(&report),
        completed: report.completed(),
        final_position_error_m: final_position,
        final_orientation_error_rad: final_orientation,
        max_position_error_m: task_error.iter().map(|e| e.1).fold(0.0, f64::max),
        verdict: run.verdict.to_string(),
        reached: run.verdict.reached(),
        joints: report
            .joints
            .iter()
            .map(|m| JointSummary {
                rms_error: m.rms_error,
                max_error: m.max_error,
                robust_tv_rate: m.robust_tv_rate,
                robust_sign_changes_rate: m.robust_sign_changes_rate,
                robust_power_above_50hz: m.robust_power_above_50hz,
                effort_rms: m.effort_rms,
            })
            .collect(),
        tv_inside_outside_window: report
            .robust_series
            .iter()
            .map(|u| modex_sim::metrics::windowed_total_variation_rate(u, h, COLLISION_WINDOW))
            .collect(),
        final_goal_error_m: run.metrics.final_goal_error.0,
        track: Some(track),
        task_error,
        joint_error: report
            .log
            .iter()
            .map(|row| {
                let e = row
                    .q_desired
                    .iter()
                    .zip(&row.q)
                    .map(|(d, q)| d - q)
                    .collect();
                (row.time, e)
            })
            .collect(),
    };
    Ok((run, net_torque))
}

/// Runs E9: the missions of `fixtures/scenarios/case-study.toml` (the kinematic pipeline, then
/// each controller on each plant), i.e. what `cargo xtask run` on that file runs (the
/// scenario names its robot; `config.robot` is not used).
pub fn run(config: &Config) -> Result<CaseStudy, Error> {
    let path = workspace_root().join(SCENARIO);
    let file = load_mission_file(&path).map_err(|e| Error::Input(format!("{SCENARIO}: {e}")))?;
    let scenario = &file.scenario;
    let first = file
        .missions
        .first()
        .ok_or_else(|| Error::Input("case-study.toml describes no mission".into()))?;
    let duration = first.duration;
    let h = first
        .control
        .as_ref()
        .map_or(1e-5, |c| c.plant.step * c.plant.substeps as f64);
    let dt = first.dt;
    // The kinematic pipeline alone (Fig. 22, re-plans, the IK's own errors).
    let kinematic = Mission {
        control: None,
        ..first.clone()
    };
    let (kin, kin_steps) = recorded(&kinematic)?;
    // The closed loop at h = 10 µs dominates the cost: a quick run tracks the first 0.6 s
    // (the collision window included).
    let tracked = config.budget.pick(duration, 0.6);
    let (runs, mut net_torques): (Vec<TrackedRun>, Vec<Vec<Vec<f64>>>) = file
        .missions
        .par_iter()
        .filter(|m| m.control.is_some())
        .map(|m| tracked_run(m, tracked, h))
        .collect::<Result<Vec<_>, _>>()?
        .into_iter()
        .unzip();
    let find = |label: &str, plant: &str| {
        runs.iter()
            .find(|r| r.controller == label && r.plant == plant)
            .ok_or_else(|| Error::Input(format!("no run {label} / {plant}")))
    };
    let smc = find("smc-sign", SEEDED_PLANT)?;
    let law_b = find("belbic-smc-law-b", SEEDED_PLANT)?;
    let law_a = find("belbic-smc-law-a", SEEDED_PLANT)?;
    let replans: Vec<f64> = kin
        .events
        .iter()
        .filter(|e| {
            matches!(
                e.kind,
                modex_sim::mission::EventKind::ObstacleDiscovered { .. }
            )
        })
        .map(|e| e.time)
        .fold(Vec::new(), |mut v: Vec<f64>, t| {
            if v.last() != Some(&t) {
                v.push(t);
            }
            v
        });
    let kin_min_clearance = kin
        .metrics
        .obstacles
        .iter()
        .filter(|o| o.acts_on.on_capsules())
        .filter_map(|o| o.min_reference_clearance.map(|c| c.value))
        .fold(f64::INFINITY, f64::min);
    let kin_final_error = kin.metrics.final_main_task_error;
    let seeded_plant = file
        .missions
        .iter()
        .filter_map(|m| m.control.as_ref())
        .find(|c| c.plant.label == SEEDED_PLANT)
        .ok_or_else(|| Error::Input(format!("case-study.toml has no plant `{SEEDED_PLANT}`")))?;
    let (uncertainty, uncertainty_seed) = match seeded_plant.plant.uncertainty {
        modex_sim::mission::Uncertainty::Seeded { fraction, seed } => (fraction, seed),
        _ => {
            return Err(Error::Input(format!(
                "the `{SEEDED_PLANT}` plant is not a seeded draw"
            )));
        }
    };
    let disturbance_seed = match seeded_plant.plant.disturbance {
        modex_sim::mission::DisturbanceModel::Eq79 { seed, .. } => seed,
        _ => {
            return Err(Error::Input(format!(
                "the `{SEEDED_PLANT}` plant has no eq. 79 disturbance"
            )));
        }
    };
    let kin_max_active = kin.metrics.max_active_constraints;

    // Claims.
    let (smc_p, smc_r) = (smc.final_position_error_m, smc.final_orientation_error_rad);
    let (lb_p, lb_r) = (
        law_b.final_position_error_m,
        law_b.final_orientation_error_rad,
    );
    let similar = smc.completed
        && law_b.completed
        && (smc_p - lb_p).abs() < SIMILAR_WITHIN.0
        && (smc_r - lb_r).abs() < SIMILAR_WITHIN.1;
    let fmt = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:.2}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    // The claim holds when both runs complete, neither error goes to zero, and the tool sits
    // inside the 4 mm sphere about the goal with that error remaining.
    let both_completed = smc.completed && law_b.completed;
    // The real tool (true model at the plant's final q) to the goal.
    let (smc_goal, lb_goal) = (smc.final_goal_error_m, law_b.final_goal_error_m);
    let no_convergence = both_completed
        && smc_p >= NOT_CONVERGED_ABOVE
        && lb_p >= NOT_CONVERGED_ABOVE
        && smc_goal <= scenario.goal_reached
        && lb_goal <= scenario.goal_reached;
    let claims = vec![
        Claim::new(
            "E9-similar",
            "both controllers give similar tracking error",
            verdict::reproduced_if(similar),
            format!(
                "final tool error (true model vs reference) SMC {:.3} mm / {:.4} rad, BELBIC-SMC law B {:.3} mm / {:.4} rad (seeded ±5 % plant, eq. 79 disturbances, seed {}): they differ by {:.3} mm / {:.4} rad (similar: both complete and differ by less than {:.0} mm / {} rad); law A: {}",
                1000.0 * smc_p,
                smc_r,
                1000.0 * lb_p,
                lb_r,
                disturbance_seed,
                1000.0 * (smc_p - lb_p).abs(),
                (smc_r - lb_r).abs(),
                1000.0 * SIMILAR_WITHIN.0,
                SIMILAR_WITHIN.1,
                law_a.status
            ),
        ),
        Claim::new(
            "E9-chatter",
            "SMC chatters at high frequency near the collision area while BELBIC-SMC chatters less and strongly adjusts its inputs during 0.2-0.5 s",
            verdict::under_assumptions_if(law_b.tv_total() < smc.tv_total()),
            format!(
                "TV of the robust input summed over joints: SMC {:.3e}/s, law B {:.3e}/s; inside/outside the 0.2-0.5 s window per joint: SMC ({}), law B ({})",
                smc.tv_total(),
                law_b.tv_total(),
                fmt(&smc.tv_ratio()),
                fmt(&law_b.tv_ratio())
            ),
        ),
        Claim::new(
            "E9-no-convergence",
            "neither controller converges to zero error; a constant error remains once the EE is within 4 mm of the goal",
            verdict::reproduced_if(no_convergence),
            format!(
                "final tracking errors {:.3} mm (SMC) and {:.3} mm (law B) (not converged: at least {} mm); the tools end {:.2} mm (SMC) and {:.2} mm (law B) from the goal, within the {:.0} mm sphere: {} (the goal lies on the workspace boundary: the IK's own final main-task error is {:.2} mm / {:.4} rad)",
                1000.0 * smc_p,
                1000.0 * lb_p,
                1000.0 * NOT_CONVERGED_ABOVE,
                1000.0 * smc_goal,
                1000.0 * lb_goal,
                1000.0 * scenario.goal_reached,
                smc_goal <= scenario.goal_reached && lb_goal <= scenario.goal_reached,
                1000.0 * kin_final_error.0,
                kin_final_error.1
            ),
        ),
        Claim::new(
            "E9-replan",
            "the robot re-plans when its sensors reveal obstacles",
            verdict::reproduced_if(!replans.is_empty()),
            format!(
                "the known scene changed at t = {} s ({:.0} mm link sensors); OCA rows active at most {} at a time; smallest link clearance {:.2} mm",
                fmt(&replans),
                1000.0 * scenario.sensors.range(),
                kin_max_active,
                1000.0 * kin_min_clearance
            ),
        ),
    ];

    // Fig. 22's obstacles: the balls acting on the tool point.
    let balls: Vec<([f64; 3], f64)> = scenario
        .world
        .point_obstacles()
        .filter_map(|o| match o.shape {
            modex_kinematics::ObstacleShape::Ball { radius } => {
                Some((o.world_from_obstacle.translation.to_array(), radius))
            }
            _ => None,
        })
        .collect();
    // The MuJoCo cross-check input: law B's net torque u − τ_d at 1 kHz for 1 s (law B's input
    // is smooth; SMC's, sampled at 1 kHz, is ±K noise that spins the open-loop arm).
    let law_b_index = runs
        .iter()
        .position(|r| r.controller == "belbic-smc-law-b" && r.plant == SEEDED_PLANT)
        .ok_or("law B's run")?;
    let replay = MujocoReplay {
        robot: scenario.robot.clone(),
        hold_s: dt,
        step_s: 1e-4,
        integrator: "rk4",
        q0: first.start_q.clone(),
        qd0: vec![0.0; scenario.model.nq()],
        tau: net_torques.swap_remove(law_b_index),
        note: "net joint torques u - tau_d of the case-study BELBIC-SMC law B run (seeded plant), held for 1 ms each; replayed open loop on the nominal model",
    };
    Ok(CaseStudy {
        seed: Seeds {
            uncertainty: uncertainty_seed,
            disturbance: disturbance_seed,
        },
        scenario: SCENARIO,
        settings: Settings {
            h,
            ik_rate_hz: 1.0 / dt,
            duration_s: duration,
            tracked_s: tracked,
            uncertainty,
            collision_window_s: COLLISION_WINDOW,
        },
        kinematic: KinematicPipeline {
            replans_s: replans,
            min_link_clearance_m: kin_min_clearance,
            max_active_oca_rows: kin_max_active,
            final_main_task_error: TaskError {
                position_m: kin_final_error.0,
                orientation_rad: kin_final_error.1,
            },
            verdict: kin.verdict.to_string(),
        },
        claims,
        tool_path: ToolPath {
            positions: kin_steps.iter().map(|s| s.reference_position).collect(),
            balls,
        },
        replay,
        views: vec![closed_loop_view(
            scenario, &kinematic, &kin, &kin_steps, &runs,
        )?],
        runs,
    })
}

/// The 3-D view: the kinematic pipeline's reference motion among O1 and O2, then each
/// controller's executed motion on the seeded plant, one at a time.
fn closed_loop_view(
    scenario: &modex_planner::Scenario,
    kinematic: &Mission,
    kin: &MissionRun,
    kin_steps: &[RecordedStep],
    runs: &[TrackedRun],
) -> Result<ExperimentView, Error> {
    let mut view =
        crate::view::View::new("E9 case study: planning, OCA-IK and tracking among O1 and O2");
    view.add_world(&scenario.world, scenario.surface_of_influence)?;
    let label = "kinematic pipeline (sensing, re-planning, OCA-IK)";
    view.add_track(crate::view::track_from_steps(
        label,
        label,
        &kinematic.model,
        &scenario.world,
        kin_steps,
        &kin.events,
        VIEW_FPS,
    )?)?;
    for r in runs.iter().filter(|r| r.plant == SEEDED_PLANT) {
        if let Some(t) = &r.track {
            view.add_track(t.clone())?;
        }
    }
    view.note("the executed arm is the seeded ±5 % plant (its own link lengths) at its own q");
    Ok(ExperimentView {
        name: "closed-loop",
        caption: "the reference motion of the planner and OCA-IK, then the SMC, BELBIC-SMC (laws B and A) and LQR executed motions on the seeded ±5 % plant, with the events and the tool paths".into(),
        view,
    })
}

impl Outcome for CaseStudy {
    const NAME: &'static str = "case-study";

    fn claims(&self) -> &[Claim] {
        &self.claims
    }

    fn views(&self) -> &[ExperimentView] {
        &self.views
    }

    fn write_files(&self, dir: &Path) -> Result<(), String> {
        self.fig22(&dir.join("fig22_tool_path.svg"))?;
        let smc = self.seeded_run("smc-sign")?;
        let law_b = self.seeded_run("belbic-smc-law-b")?;
        fig23(&dir.join("fig23_task_errors.svg"), smc, law_b)?;
        fig24(&dir.join("fig24_joint_errors.svg"), smc, law_b)?;
        let replay = serde_json::to_value(&self.replay).map_err(|e| e.to_string())?;
        write_json(&dir.join("mujoco_replay_input.json"), &replay)?;
        write_atomic(
            &dir.join("task_errors.csv"),
            self.task_errors_csv().as_bytes(),
        )?;
        write_atomic(&dir.join("report.md"), self.report().as_bytes())
    }
}

impl CaseStudy {
    /// The run of `controller` on the seeded plant.
    fn seeded_run(&self, controller: &str) -> Result<&TrackedRun, String> {
        self.runs
            .iter()
            .find(|r| r.controller == controller && r.plant == SEEDED_PLANT)
            .ok_or_else(|| format!("no run {controller} / {SEEDED_PLANT}"))
    }

    /// Fig. 22: the planned tool path (the reference the IK followed) in three projections.
    fn fig22(&self, path: &Path) -> Result<(), String> {
        let mm = |p: &[f64; 3], a: usize, b: usize| (1000.0 * p[a], 1000.0 * p[b]);
        // Each ball's outline in the projection plane (a, b).
        let outline = |a: usize, b: usize| -> Vec<(f64, f64)> {
            self.tool_path
                .balls
                .iter()
                .flat_map(|(c, r)| {
                    (0..=72).map(move |k| {
                        let t = f64::from(k) * std::f64::consts::TAU / 72.0;
                        (1000.0 * (c[a] + r * t.cos()), 1000.0 * (c[b] + r * t.sin()))
                    })
                })
                .collect()
        };
        let planes = [("x-y", 0, 1), ("x-z", 0, 2), ("y-z", 1, 2)];
        let axis = ["x (mm)", "y (mm)", "z (mm)"];
        let list: Vec<Panel> = planes
            .iter()
            .map(|&(name, a, b)| Panel {
                title: format!("tool path, {name}"),
                x_label: axis[a].into(),
                y_label: axis[b].into(),
                series: vec![
                    Series {
                        label: "planned tool path".into(),
                        points: self
                            .tool_path
                            .positions
                            .iter()
                            .map(|p| mm(p, a, b))
                            .collect(),
                    },
                    Series {
                        label: "O1 (EE obstacle)".into(),
                        points: outline(a, b),
                    },
                ],
                equal_axes: true,
                lines: true,
            })
            .collect();
        panels(
            path,
            "Fig. 22: case-study tool path (potential field + tangential escape, sensing)",
            &list,
            3,
        )
    }

    /// `task_errors.csv`: every run's tool errors at every tick.
    fn task_errors_csv(&self) -> String {
        let mut csv = String::from("controller,plant,t,position_error_m,orientation_error_rad\n");
        for r in &self.runs {
            for e in &r.task_error {
                let _ = writeln!(
                    csv,
                    "{},{},{},{:.6e},{:.6e}",
                    r.controller, r.plant, e.0, e.1, e.2
                );
            }
        }
        csv
    }

    /// `report.md`.
    fn report(&self) -> String {
        let mut md = format!(
            "# E9 — the 7-DOF case study\n\nPlanner + sensing + OCA-IK at {} kHz ({} re-plans, smallest link clearance {:.2} mm), then tracking at h = {:.0e} s on ±5 % plants with the eq. 79 disturbances. The robust input is K sign(s) for SMC, u_p for BELBIC-SMC and the feedback K [e; de] for LQR tracking (not in the dissertation); joint errors are in m for the extensions (joints 1, 4) and rad for the rotations.\n\n| controller | plant | status | final error (mm, rad) | RMS(e) per joint | TV(u_robust)/s (sum) | RMS(tau) (sum) |\n|---|---|---|---|---|---|---|\n",
            self.settings.ik_rate_hz / 1000.0,
            self.kinematic.replans_s.len(),
            1000.0 * self.kinematic.min_link_clearance_m,
            self.settings.h
        );
        for r in &self.runs {
            let _ = writeln!(
                md,
                "| {} | {} | {} | {:.3}, {:.4} | ({}) | {:.3e} | {:.3e} |",
                r.controller,
                r.plant,
                if r.completed { "completed" } else { "diverged" },
                1000.0 * r.final_position_error_m,
                r.final_orientation_error_rad,
                r.joints
                    .iter()
                    .map(|j| format!("{:.1e}", j.rms_error))
                    .collect::<Vec<_>>()
                    .join(", "),
                r.tv_total(),
                r.joints.iter().map(|j| j.effort_rms).sum::<f64>()
            );
        }
        md
    }
}

/// Fig. 23: the seeded plant's tool position and orientation errors, SMC and law B.
fn fig23(path: &Path, smc: &TrackedRun, law_b: &TrackedRun) -> Result<(), String> {
    let err_series = |r: &TrackedRun, which: usize, scale: f64| Series {
        label: format!("{} ({})", r.controller, r.plant),
        points: r
            .task_error
            .iter()
            .map(|e| (e.0, scale * if which == 0 { e.1 } else { e.2 }))
            .collect(),
    };
    panels(
        path,
        "Fig. 23: tool position and orientation error (eq. 79 disturbances, ±5 % plant)",
        &[
            Panel {
                title: "position error".into(),
                x_label: "t (s)".into(),
                y_label: "|p_d - p| (mm)".into(),
                series: vec![err_series(smc, 0, 1000.0), err_series(law_b, 0, 1000.0)],
                equal_axes: false,
                lines: true,
            },
            Panel {
                title: "orientation error".into(),
                x_label: "t (s)".into(),
                y_label: "|log(R_d R^T)| (rad)".into(),
                series: vec![err_series(smc, 1, 1.0), err_series(law_b, 1, 1.0)],
                equal_axes: false,
                lines: true,
            },
        ],
        2,
    )
}

/// Fig. 24: the joint errors q_d − q, law B on top, SMC below.
fn fig24(path: &Path, smc: &TrackedRun, law_b: &TrackedRun) -> Result<(), String> {
    let joint_panels = |r: &TrackedRun| -> Vec<Panel> {
        let n = r.joints.len();
        (0..n)
            .map(|j| Panel {
                title: format!("{} joint {}", r.controller, j + 1),
                x_label: "t (s)".into(),
                // Joints 1 and 4 are the extension (prismatic) joints of the 7-DOF arm.
                y_label: format!(
                    "e{} ({})",
                    j + 1,
                    if j == 0 || j == 3 { "m" } else { "rad" }
                ),
                series: vec![Series {
                    label: "q_d - q".into(),
                    points: r
                        .joint_error
                        .iter()
                        .map(|(t, e)| (*t, e[j]))
                        // A diverged run's last rows would flatten the axis.
                        .filter(|p| p.1.is_finite() && p.1.abs() < 10.0)
                        .collect(),
                }],
                equal_axes: false,
                lines: true,
            })
            .collect()
    };
    let mut list = joint_panels(law_b);
    list.extend(joint_panels(smc));
    panels(
        path,
        "Fig. 24: joint errors, (a) BELBIC-SMC law B (top), (b) SMC (bottom)",
        &list,
        7,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reproduce::{Budget, Verdict};
    use modex_sim::mission::{DisturbanceModel, Uncertainty};

    fn claim<'a>(r: &'a CaseStudy, id: &str) -> &'a Claim {
        r.claims
            .iter()
            .find(|c| c.id == id)
            .unwrap_or_else(|| panic!("claim {id} missing"))
    }

    /// The quick case study records the scenario's seeds and settings, reports finite
    /// numbers for every run that completed, reports law A's divergence as such, and every
    /// verdict follows from the numbers it reports.
    #[test]
    fn quick_case_study_reports_what_decides_its_verdicts() {
        let r = run(&Config::new(Budget::Quick).unwrap()).unwrap();
        let file = load_mission_file(&workspace_root().join(SCENARIO)).unwrap();

        // The seeds are the scenario's, not defaults.
        let plant = file
            .missions
            .iter()
            .filter_map(|m| m.control.as_ref())
            .find(|c| c.plant.label == SEEDED_PLANT)
            .unwrap();
        let Uncertainty::Seeded { seed, .. } = plant.plant.uncertainty else {
            panic!("the seeded plant is not seeded");
        };
        let DisturbanceModel::Eq79 {
            seed: disturbance, ..
        } = plant.plant.disturbance
        else {
            panic!("no eq. 79 disturbance");
        };
        assert_eq!(
            (r.seed.uncertainty, r.seed.disturbance),
            (seed, disturbance)
        );

        // The quick budget tracks 0.6 s of the 4 s mission: every log ends there.
        assert_eq!(r.settings.duration_s, file.missions[0].duration);
        assert!(r.settings.tracked_s < r.settings.duration_s);
        let controlled = file.missions.iter().filter(|m| m.control.is_some()).count();
        assert_eq!(r.runs.len(), controlled);

        // The kinematic pipeline: re-planned, kept its links clear, ended near the goal.
        assert!(!r.kinematic.replans_s.is_empty());
        assert!(r.kinematic.replans_s.iter().all(|t| t.is_finite()));
        assert!(
            r.kinematic.min_link_clearance_m > 0.0 && r.kinematic.min_link_clearance_m.is_finite(),
            "{}",
            r.kinematic.min_link_clearance_m
        );
        assert!(r.kinematic.max_active_oca_rows >= 1);
        let e = r.kinematic.final_main_task_error;
        assert!(e.position_m.is_finite() && e.orientation_rad.is_finite());

        // Completed runs report finite errors and metrics up to the tracked time; law A
        // (eqs. 65–69 literally) diverges and says so.
        for run in &r.runs {
            let last = run.task_error.last().unwrap();
            if run.completed {
                assert_eq!(run.status, "completed");
                assert!((last.0 - r.settings.tracked_s).abs() < 1e-9, "{}", last.0);
                assert!(run.final_position_error_m.is_finite(), "{}", run.controller);
                assert!(run.final_orientation_error_rad.is_finite());
                assert!(run.max_position_error_m >= run.final_position_error_m);
                assert!(run.joints.iter().all(|j| j.rms_error.is_finite()
                    && j.robust_tv_rate.is_finite()
                    && j.effort_rms.is_finite()));
                assert_eq!(run.tv_inside_outside_window.len(), run.joints.len());
            } else {
                assert_ne!(run.status, "completed");
                assert!(!run.reached, "{} diverged but reached", run.controller);
            }
            if run.controller == "belbic-smc-law-a" {
                assert!(!run.completed, "law A completed on {}", run.plant);
            } else {
                assert!(
                    run.completed,
                    "{} / {}: {}",
                    run.controller, run.plant, run.status
                );
            }
        }

        // Every verdict is the one its numbers give.
        let smc = r.seeded_run("smc-sign").unwrap();
        let law_b = r.seeded_run("belbic-smc-law-b").unwrap();
        let similar = (smc.final_position_error_m - law_b.final_position_error_m).abs()
            < SIMILAR_WITHIN.0
            && (smc.final_orientation_error_rad - law_b.final_orientation_error_rad).abs()
                < SIMILAR_WITHIN.1;
        assert_eq!(
            claim(&r, "E9-similar").verdict,
            verdict::reproduced_if(similar)
        );
        assert_eq!(
            claim(&r, "E9-chatter").verdict,
            verdict::under_assumptions_if(law_b.tv_total() < smc.tv_total())
        );
        let goal = file.scenario.goal_reached;
        let no_convergence = [smc, law_b].iter().all(|x| {
            x.final_position_error_m >= NOT_CONVERGED_ABOVE && x.final_goal_error_m <= goal
        });
        assert_eq!(
            claim(&r, "E9-no-convergence").verdict,
            verdict::reproduced_if(no_convergence)
        );
        assert_eq!(claim(&r, "E9-replan").verdict, Verdict::Reproduced);
        // The evidence states the numbers that decided it.
        assert!(
            claim(&r, "E9-similar")
                .evidence
                .contains(&format!("{:.3} mm", 1000.0 * smc.final_position_error_m))
        );

        // The replay input is law B's first second at 1 kHz (or all of a shorter run).
        let rows = (REPLAY_SECONDS.min(r.settings.tracked_s) / r.replay.hold_s).round() as usize;
        assert_eq!(r.replay.tau.len(), rows);
        assert!(r.replay.tau.iter().flatten().all(|u| u.is_finite()));
        assert_eq!(r.replay.q0.len(), r.replay.qd0.len());
    }
}
