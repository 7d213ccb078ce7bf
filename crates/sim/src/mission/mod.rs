//! The mission loop: the toolkit's central workflow for any robot and scene, as one library
//! call. Every reference tick (1 kHz by default) the range sensors read the link capsules, the
//! potential-field planner re-plans when they reveal an obstacle (and heads for the next
//! waypoint when one is reached), the weighted-DLS + OCA resolver turns the planner's timed tool
//! reference into a joint reference, and — when the mission has a controller — the controller
//! tracks that reference on the (uncertain, disturbed) plant between ticks.
//!
//! What the loop reports:
//! - per tick a [`MissionStep`] (to a [`MissionObserver`], so a long run need not be held in
//!   memory): planner status, the reference tool pose, q / q̇ / q̈ references, the plant's q,
//!   active OCA rows, the smallest link–obstacle clearance against the **true** scene,
//!   velocity limiting and the controller output;
//! - [`MissionEvent`]s with their times: obstacle discovered, re-plan, planner stuck, waypoint
//!   reached, goal sphere entered, goal reached, collision, joint limit, divergence;
//! - a [`Verdict`]: reached, or not reached and why. It is never "reached" when any link (or
//!   the tool point, for obstacles acting on it) penetrated an obstacle.
//!
//! How the stages are timed (SPEC E9): the joint reference at tick k is the resolver's q_k and
//! q̇_k, with q̈_k the central difference of q̇ (one-sided at both ends, see
//! [`modex_redundancy::trajectory::acceleration_stencil`]); between ticks the controller sees
//! it linearly interpolated, exactly as [`crate::SampledJointReference`] would. So the resolver runs
//! two ticks ahead of the plant (q̈ at the end of an interval needs q̇ one tick later). The
//! sensors read either the resolved configuration (`SenseAt::Reference`, SPEC E9's kinematic
//! pipeline) or the plant's measured one (`SenseAt::Plant`: what a real arm's sensors see; it
//! acts on the reference two ticks later).
//!
//! Clearances: an obstacle that acts on the link capsules is measured against every capsule;
//! one that acts on the tool point only (SPEC Q45) against the tool point. The executed
//! geometry is the plant's true model at the plant's q when a controller runs, else the
//! nominal model at the reference q. Clearances are sampled at the ticks.

mod file;
mod run;
mod window;

pub use file::{
    ControllerTable, MissionFile, controller_table, load_mission_file, parse_mission_file,
};
pub use run::{run_mission, run_mission_with};

use crate::guard::{Divergence, DivergenceGuard};
use crate::plant::Integrator;
use crate::{JointMetrics, RunReport};
use modex_control::ControllerParams;
use modex_kinematics::{Model, RobotDescription, TaskSample};
use modex_lie::Se3;
use modex_planner::{ActsOn, PlanStatus, PlannerOptions, RangeSensors, TimingOptions, World};
use modex_redundancy::ResolverOptions;
use serde::{Deserialize, Serialize};

/// Which configuration the range sensors read.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SenseAt {
    /// The resolved reference configuration (SPEC E9: sensing in the kinematic pipeline).
    #[default]
    Reference,
    /// The plant's measured configuration (what the real arm's sensors see); without a
    /// controller the same as `Reference`.
    Plant,
}

/// How the true plant's lengths and masses differ from the nominal model (SPEC Q23).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "draw", rename_all = "snake_case")]
pub enum Uncertainty {
    /// The plant is the nominal model.
    Nominal,
    /// Each factor drawn from U[1 − δ, 1 + δ] (seeded).
    Seeded {
        /// δ, relative (0.05 for ±5 %).
        fraction: f64,
        /// Seed of the draw.
        seed: u64,
    },
    /// Every length and mass at 1 + δ (the worst case of SPEC E9).
    WorstCase {
        /// δ, relative.
        fraction: f64,
    },
}

/// The disturbance torques τ_d of the plant.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "snake_case")]
pub enum DisturbanceModel {
    /// No disturbance.
    None,
    /// Eq. 78 (the single 3-DOF module of SPEC E8): needs a 3-joint robot.
    Eq78,
    /// Eq. 79 (the 7-DOF case study): needs a 7-joint robot; its random factors are drawn from
    /// `seed` and held for `hold` s.
    Eq79 {
        /// Seed of the random factors.
        seed: u64,
        /// Zero-order hold of the factors (s).
        hold: f64,
    },
}

/// The simulated plant of a controlled mission.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlantSpec {
    /// A label for reports (e.g. `seeded ±5 %`).
    pub label: String,
    /// True plant against the nominal model.
    pub uncertainty: Uncertainty,
    /// Disturbance torques.
    pub disturbance: DisturbanceModel,
    /// Plant integrator.
    pub integrator: Integrator,
    /// Plant step h (s).
    pub step: f64,
    /// Plant steps per control sample (T_s = substeps·h).
    pub substeps: usize,
    /// Divergence limits.
    pub guard: DivergenceGuard,
}

impl PlantSpec {
    /// The nominal model, no disturbance, semi-implicit Euler at h = 10⁻⁵ s with control every
    /// step: the default plant of a controlled mission.
    #[must_use]
    pub fn nominal() -> Self {
        Self {
            label: "nominal".into(),
            uncertainty: Uncertainty::Nominal,
            disturbance: DisturbanceModel::None,
            integrator: Integrator::SemiImplicitEuler,
            step: 1e-5,
            substeps: 1,
            guard: DivergenceGuard::default(),
        }
    }
}

/// A controller and the plant it runs on.
#[derive(Clone, Debug, PartialEq)]
pub struct ControlSetup {
    /// A label for reports (e.g. `smc-sign`).
    pub label: String,
    /// The law and its parameters.
    pub params: ControllerParams,
    /// The plant.
    pub plant: PlantSpec,
    /// Keep the robust input at every control sample (for spectra and windowed TV).
    pub keep_robust_series: bool,
    /// Keep a closed-loop log row every this many control samples (0: none).
    pub log_every: usize,
}

/// One mission: a robot in a world, where to go, and how each stage is set up. Build one from
/// a scenario file with [`load_mission_file`], or fill it in.
#[derive(Clone, Debug)]
pub struct Mission {
    /// Name for reports.
    pub name: String,
    /// The robot as named in the scenario.
    pub robot: String,
    /// The nominal model (the planner's, resolver's and controller's).
    pub model: Model,
    /// The robot's description (the plant is built from it).
    pub robot_description: RobotDescription,
    /// The true obstacles and what each acts on.
    pub world: World,
    /// The link range sensors.
    pub sensors: RangeSensors,
    /// Potential-field settings.
    pub planner: PlannerOptions,
    /// Limits of the timed tool reference.
    pub timing: TimingOptions,
    /// Resolver settings (OCA with the scenario's surface of influence).
    pub resolver: ResolverOptions,
    /// Start configuration (within limits).
    pub start_q: Vec<f64>,
    /// Goals visited in order; the last is the mission's goal.
    pub waypoints: Vec<Se3>,
    /// Radius of the goal sphere (m; SPEC E9's 4 mm).
    pub goal_reached: f64,
    /// Simulated duration (s).
    pub duration: f64,
    /// Reference (sensing, planning, resolver) period (s).
    pub dt: f64,
    /// Which configuration the sensors read.
    pub sense_at: SenseAt,
    /// The controller and plant, or `None` for a kinematic mission.
    pub control: Option<ControlSetup>,
}

/// The plant's state at a tick, for a controlled mission.
#[derive(Clone, Copy, Debug)]
pub struct PlantSnapshot<'a> {
    /// Measured q.
    pub q: &'a [f64],
    /// Measured q̇.
    pub qd: &'a [f64],
    /// Tool pose of the true model at q.
    pub tool: Se3,
    /// Controller output τ at the tick's first control sample.
    pub tau: &'a [f64],
    /// Its robust part (u_r of SMC, u_p of BELBIC-SMC).
    pub robust: &'a [f64],
    /// Disturbance τ_d at that sample.
    pub disturbance: &'a [f64],
}

/// What one reference tick of a mission did and found. Borrowed from the loop's buffers:
/// copy what you keep.
#[derive(Clone, Copy, Debug)]
pub struct MissionStep<'a> {
    /// Tick index k.
    pub tick: u64,
    /// t_k = k·dt (s).
    pub time: f64,
    /// Index of the waypoint headed for.
    pub waypoint: usize,
    /// Status of the current plan.
    pub planner_status: PlanStatus,
    /// Obstacles known (read by the sensors) so far.
    pub known_obstacles: usize,
    /// The planner's desired tool pose and velocity at t_k.
    pub reference: &'a TaskSample,
    /// Tool pose of the nominal model at the reference q.
    pub reference_tool: Se3,
    /// Resolver main-task error ‖p_d − p‖ (m) and ‖log(R_d Rᵀ)‖ (rad) at the reference q.
    pub main_task_error: (f64, f64),
    /// q reference.
    pub q_reference: &'a [f64],
    /// q̇ reference.
    pub qd_reference: &'a [f64],
    /// q̈ reference.
    pub qdd_reference: &'a [f64],
    /// OCA rows in the resolver's system.
    pub active_constraints: usize,
    /// Factor the joint rates were divided by to respect q̇_max (≥ 1).
    pub velocity_scale: f64,
    /// Joints clamped at a position limit.
    pub clamped_joints: usize,
    /// Smallest clearance of the reference configuration to the true scene (m; +∞ without
    /// obstacles).
    pub reference_clearance: f64,
    /// The reference configuration's clearance to each obstacle of the world (file order; the
    /// capsules' for obstacles acting on them, the tool point's otherwise).
    pub reference_obstacle_clearance: &'a [f64],
    /// The executed configuration's clearance to each obstacle of the world.
    pub obstacle_clearance: &'a [f64],
    /// The plant, when a controller runs.
    pub plant: Option<PlantSnapshot<'a>>,
    /// Smallest clearance of the executed configuration to the true scene (m).
    pub clearance: f64,
    /// Distance of the executed tool to the mission's goal (m).
    pub goal_distance: f64,
}

/// Something that happened during a mission.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "event", rename_all = "snake_case")]
pub enum EventKind {
    /// The sensors read an obstacle for the first time.
    ObstacleDiscovered {
        /// Index in the world.
        obstacle: usize,
        /// Its name.
        name: String,
    },
    /// The planner re-planned (obstacle revealed or next waypoint).
    Replanned {
        /// Status of the new plan.
        status: PlanStatus,
        /// Goal distance at the new plan's end (m).
        final_goal_distance: f64,
    },
    /// A (re-)plan ended short of its goal (local minimum, stall, collision, budget).
    PlannerStuck {
        /// Its status.
        status: PlanStatus,
        /// Goal distance at its end (m).
        final_goal_distance: f64,
    },
    /// An intermediate waypoint was reached: the planner heads for the next one.
    WaypointReached {
        /// Its index.
        waypoint: usize,
    },
    /// The executed tool entered the goal sphere.
    GoalSphereEntered {
        /// Tool–goal distance (m).
        distance: f64,
    },
    /// The executed tool left the goal sphere.
    GoalSphereLeft {
        /// Tool–goal distance (m).
        distance: f64,
    },
    /// The executed tool is in the goal sphere and the reference has come to rest at the goal.
    GoalReached {
        /// Tool–goal distance (m).
        distance: f64,
    },
    /// A link (or the tool point) penetrated an obstacle of the true scene.
    Collision {
        /// The obstacle.
        obstacle: String,
        /// The link capsule, or `tool point`.
        link: String,
        /// Penetration depth (m, > 0).
        depth: f64,
    },
    /// The resolver clamped a joint at a position limit (first tick of each stretch).
    JointLimit {
        /// Joint index.
        joint: usize,
        /// Joint name.
        name: String,
        /// The limit value (m or rad).
        value: f64,
    },
    /// The divergence guard stopped the plant.
    Diverged {
        /// What diverged.
        divergence: Divergence,
    },
}

/// An event and its time.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MissionEvent {
    /// When (s): the tick at which it was found.
    pub time: f64,
    /// What.
    #[serde(flatten)]
    pub kind: EventKind,
}

/// Why a mission did not reach its goal.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "reason", rename_all = "snake_case")]
pub enum NotReached {
    /// The start configuration already penetrates an obstacle; nothing was run.
    StartInCollision {
        /// The obstacle.
        obstacle: String,
        /// The link capsule or `tool point`.
        link: String,
        /// Penetration depth (m).
        depth: f64,
    },
    /// A link or the tool point penetrated an obstacle (the first penetration).
    Collision {
        /// When (s).
        time: f64,
        /// The obstacle.
        obstacle: String,
        /// The link capsule or `tool point`.
        link: String,
        /// Penetration depth (m).
        depth: f64,
    },
    /// The plant diverged.
    Diverged {
        /// What the guard saw.
        divergence: Divergence,
    },
    /// The goal is farther from the base than the arm can reach.
    OutsideWorkspace {
        /// Goal distance from the base (m).
        distance_from_base: f64,
        /// The arm's reach bound (m).
        reach: f64,
    },
    /// The planner's last plan ended short of its goal.
    PlannerStuck {
        /// The plan's status.
        status: PlanStatus,
        /// Its goal distance at the end (m).
        final_goal_distance: f64,
        /// The waypoint it headed for.
        waypoint: usize,
    },
    /// The duration ran out before the tool was in the goal sphere.
    OutOfTime {
        /// The waypoint headed for at the end.
        waypoint: usize,
        /// Executed tool–goal distance at the end (m).
        final_distance: f64,
        /// Smallest tool–goal distance over the run (m).
        closest_distance: f64,
    },
}

/// How a mission ended.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "verdict", rename_all = "snake_case")]
pub enum Verdict {
    /// Every waypoint visited, the executed tool inside the goal sphere at the end, no
    /// penetration, no divergence.
    Reached {
        /// When the tool last entered the goal sphere (s).
        time: f64,
        /// Tool–goal distance at the end (m).
        final_distance: f64,
    },
    /// Not reached, and why.
    NotReached(NotReached),
}

impl Verdict {
    /// Whether the goal was reached.
    #[must_use]
    pub fn reached(&self) -> bool {
        matches!(self, Self::Reached { .. })
    }
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mm = |x: f64| x * 1e3;
        match self {
            Self::Reached {
                time,
                final_distance,
            } => write!(
                f,
                "reached: in the goal sphere from t = {time:.3} s, {:.3} mm from the goal at the end",
                mm(*final_distance)
            ),
            Self::NotReached(r) => match r {
                NotReached::StartInCollision {
                    obstacle,
                    link,
                    depth,
                } => write!(
                    f,
                    "not reached: the start is in collision ({link} {:.3} mm inside `{obstacle}`); nothing was run",
                    mm(*depth)
                ),
                NotReached::Collision {
                    time,
                    obstacle,
                    link,
                    depth,
                } => write!(
                    f,
                    "not reached: collision at t = {time:.3} s ({link} {:.3} mm inside `{obstacle}`)",
                    mm(*depth)
                ),
                NotReached::Diverged { divergence } => {
                    write!(f, "not reached: the plant diverged ({divergence})")
                }
                NotReached::OutsideWorkspace {
                    distance_from_base,
                    reach,
                } => write!(
                    f,
                    "not reached: the goal is outside the workspace ({:.1} mm from the base, the arm reaches at most {:.1} mm)",
                    mm(*distance_from_base),
                    mm(*reach)
                ),
                NotReached::PlannerStuck {
                    status,
                    final_goal_distance,
                    waypoint,
                } => write!(
                    f,
                    "not reached: the planner ended {status:?} {:.2} mm short of waypoint {waypoint}",
                    mm(*final_goal_distance)
                ),
                NotReached::OutOfTime {
                    waypoint,
                    final_distance,
                    closest_distance,
                } => write!(
                    f,
                    "not reached within the duration: heading for waypoint {waypoint}, {:.2} mm from the goal at the end (closest {:.2} mm)",
                    mm(*final_distance),
                    mm(*closest_distance)
                ),
            },
        }
    }
}

/// A value and when it occurred.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Extremum {
    /// The value.
    pub value: f64,
    /// Its time (s).
    pub time: f64,
}

/// Metrics of a whole mission (SI units).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MissionMetrics {
    /// Smallest clearance of the executed configuration to the true scene (`None` without
    /// obstacles).
    pub min_clearance: Option<Extremum>,
    /// Smallest clearance of the reference configuration to the true scene.
    pub min_reference_clearance: Option<Extremum>,
    /// Most OCA rows at once.
    pub max_active_constraints: usize,
    /// Ticks with at least one OCA row.
    pub active_ticks: u64,
    /// Resolver main-task error at the last tick (m, rad).
    pub final_main_task_error: (f64, f64),
    /// Largest resolver main-task position error (m).
    pub max_main_task_error: Extremum,
    /// Executed tool to the goal at the end (m) and the angle to the goal orientation (rad).
    pub final_goal_error: (f64, f64),
    /// Smallest executed tool–goal distance.
    pub closest_goal_distance: Extremum,
    /// Per joint, max |q̇_ref| / q̇_max.
    pub peak_rate_ratio: Vec<f64>,
    /// Largest |q̇_ref,j| − q̇_max,j over the run (≤ 0 when the limits held).
    pub worst_rate_excess: f64,
    /// Ticks whose rates were scaled down to respect q̇_max.
    pub velocity_limited_ticks: u64,
    /// Ticks with a joint clamped at a position limit.
    pub clamped_ticks: u64,
    /// Whether every reference q stayed within the joint limits.
    pub within_joint_limits: bool,
    /// Re-plans (obstacles revealed and waypoints).
    pub replans: usize,
    /// Per obstacle of the world (file order): its clearances and when it was discovered.
    pub obstacles: Vec<ObstacleClearance>,
    /// Controlled missions: executed tool against the reference tool (true model at q against
    /// the nominal at q_ref): at the end and the largest (m, rad).
    pub tracking: Option<TrackingMetrics>,
}

/// One obstacle's clearances over a mission: of the link capsules for an obstacle acting on
/// them, of the tool point for one acting on the tool point only.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ObstacleClearance {
    /// The obstacle's name.
    pub name: String,
    /// What it acts on.
    pub acts_on: ActsOn,
    /// Smallest clearance of the executed configuration.
    pub min_clearance: Option<Extremum>,
    /// Smallest clearance of the reference configuration.
    pub min_reference_clearance: Option<Extremum>,
    /// When the sensors first read it (`None`: never).
    pub discovered_at: Option<f64>,
}

/// Task-space tracking of a controlled mission.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrackingMetrics {
    /// ‖p_ref − p‖ at the end (m).
    pub final_position_error: f64,
    /// Angle between the reference and the executed tool orientation at the end (rad).
    pub final_orientation_error: f64,
    /// Largest ‖p_ref − p‖.
    pub max_position_error: Extremum,
    /// Per joint metrics of the closed loop (RMS error, TV of the robust input, …).
    pub joints: Vec<JointMetrics>,
}

/// The outcome of [`run_mission`].
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MissionRun {
    /// The mission's name.
    pub name: String,
    /// Controller label (`None`: kinematic mission).
    pub controller: Option<String>,
    /// Plant label.
    pub plant: Option<String>,
    /// How it ended.
    pub verdict: Verdict,
    /// Everything that happened, in time order.
    pub events: Vec<MissionEvent>,
    /// Ticks run (N + 1 for a completed run).
    pub ticks: u64,
    /// Simulated time reached (s).
    pub time: f64,
    /// Metrics.
    pub metrics: MissionMetrics,
    /// The closed loop's report (log and robust series as requested), when a controller ran.
    #[serde(skip)]
    pub closed_loop: Option<RunReport>,
}

/// Receives a mission's ticks and events as they happen.
pub trait MissionObserver {
    /// One tick.
    fn step(&mut self, _step: &MissionStep<'_>) {}
    /// One event (also kept in [`MissionRun::events`]).
    fn event(&mut self, _event: &MissionEvent) {}
}

/// An observer that ignores everything.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoObserver;

impl MissionObserver for NoObserver {}

/// One tick, owned (what [`StepRecorder`] keeps).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RecordedStep {
    /// t_k (s).
    pub time: f64,
    /// Waypoint headed for.
    pub waypoint: usize,
    /// Planner status.
    pub planner_status: PlanStatus,
    /// Desired tool position (m).
    pub reference_position: [f64; 3],
    /// Tool position of the reference q (m).
    pub reference_tool: [f64; 3],
    /// Executed tool position (m).
    pub tool: [f64; 3],
    /// Resolver main-task error (m, rad).
    pub main_task_error: (f64, f64),
    /// q reference.
    pub q_reference: Vec<f64>,
    /// q̇ reference.
    pub qd_reference: Vec<f64>,
    /// Plant q (controlled missions).
    pub q: Option<Vec<f64>>,
    /// Controller output τ (controlled missions).
    pub tau: Option<Vec<f64>>,
    /// OCA rows.
    pub active_constraints: usize,
    /// Velocity scale (≥ 1).
    pub velocity_scale: f64,
    /// Joints clamped at a position limit.
    pub clamped_joints: usize,
    /// Executed clearance to the true scene (m).
    pub clearance: f64,
    /// Executed clearance to each obstacle of the world (m).
    pub obstacle_clearance: Vec<f64>,
    /// Executed tool–goal distance (m).
    pub goal_distance: f64,
    /// Executed tool against the reference tool, controlled missions (m, rad).
    pub tracking_error: Option<(f64, f64)>,
}

impl RecordedStep {
    /// An owned copy of a tick.
    #[must_use]
    pub fn of(step: &MissionStep<'_>) -> Self {
        let executed = step.plant.map_or(step.reference_tool, |p| p.tool);
        Self {
            time: step.time,
            waypoint: step.waypoint,
            planner_status: step.planner_status,
            reference_position: step.reference.pose.translation.to_array(),
            reference_tool: step.reference_tool.translation.to_array(),
            tool: executed.translation.to_array(),
            main_task_error: step.main_task_error,
            q_reference: step.q_reference.to_vec(),
            qd_reference: step.qd_reference.to_vec(),
            q: step.plant.map(|p| p.q.to_vec()),
            tau: step.plant.map(|p| p.tau.to_vec()),
            active_constraints: step.active_constraints,
            velocity_scale: step.velocity_scale,
            clamped_joints: step.clamped_joints,
            clearance: step.clearance,
            obstacle_clearance: step.obstacle_clearance.to_vec(),
            goal_distance: step.goal_distance,
            tracking_error: step.plant.map(|p| {
                (
                    (p.tool.translation - step.reference_tool.translation).length(),
                    modex_lie::so3::angle_between(p.tool.rotation, step.reference_tool.rotation),
                )
            }),
        }
    }
}

/// Keeps every `every`-th tick (and the last one it saw) as a [`RecordedStep`].
#[derive(Clone, Debug, Default)]
pub struct StepRecorder {
    every: u64,
    /// The kept ticks.
    pub steps: Vec<RecordedStep>,
    last: Option<RecordedStep>,
}

impl StepRecorder {
    /// Keeps ticks 0, every, 2·every, … (every ≥ 1).
    #[must_use]
    pub fn every(every: u64) -> Self {
        Self {
            every: every.max(1),
            steps: Vec::new(),
            last: None,
        }
    }

    /// The kept ticks, with the last tick seen appended when it was not kept.
    #[must_use]
    pub fn finish(mut self) -> Vec<RecordedStep> {
        if let Some(l) = self.last.take()
            && self.steps.last().is_none_or(|s| s.time != l.time)
        {
            self.steps.push(l);
        }
        self.steps
    }
}

impl MissionObserver for StepRecorder {
    fn step(&mut self, step: &MissionStep<'_>) {
        let r = RecordedStep::of(step);
        if step.tick.is_multiple_of(self.every) {
            self.steps.push(r);
            self.last = None;
        } else {
            self.last = Some(r);
        }
    }
}
