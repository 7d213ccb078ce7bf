//! The loop itself: [`run_mission`].

use super::window::ReferenceWindow;
use super::{
    ControlSetup, DisturbanceModel, EventKind, Extremum, Mission, MissionEvent, MissionMetrics,
    MissionObserver, MissionRun, MissionStep, NotReached, ObstacleClearance, PlantSnapshot,
    SenseAt, TrackingMetrics, Uncertainty, Verdict,
};
use crate::closed_loop::{ClosedLoop, LoopOptions};
use crate::disturbance::{CaseStudyDisturbance, Disturbance, NoDisturbance, SingleLinkDisturbance};
use crate::error::SimError;
use crate::plant::Plant;
use glam::DVec3;
use modex_control::Controller;
use modex_dynamics::perturb::{ParameterFactors, perturbed_model};
use modex_kinematics::scene::{capsule_segment, link_obstacle_distance_from_segment};
use modex_kinematics::{Data, Model, Scene, TaskSample, forward_kinematics};
use modex_lie::{Se3, so3};
use modex_planner::{PlanStatus, Replanner};
use modex_redundancy::Resolver;

/// The true scene's clearance queries: obstacles acting on the capsules against every
/// capsule, those acting on the tool point only against the tool point; per obstacle (world
/// order) and overall. Every pair is computed exactly (the per-obstacle minima need them); the
/// capsule axes are found once per reading.
struct Clearance {
    world: Scene,
    on_capsules: Vec<bool>,
    capsule_names: Vec<String>,
    segments: Vec<(DVec3, DVec3)>,
    per_obstacle: Vec<f64>,
}

/// The smallest clearance and, when it is a penetration, what penetrates what.
struct ClearanceReading {
    value: f64,
    penetration: Option<(String, String, f64)>,
}

impl Clearance {
    fn new(mission: &Mission, model: &Model) -> Self {
        Self {
            world: mission.world.scene.clone(),
            on_capsules: mission
                .world
                .acts_on
                .iter()
                .map(|a| a.on_capsules())
                .collect(),
            capsule_names: model.capsules.iter().map(|c| c.name.clone()).collect(),
            segments: vec![(DVec3::ZERO, DVec3::ZERO); model.capsules.len()],
            per_obstacle: vec![f64::INFINITY; mission.world.scene.obstacles.len()],
        }
    }

    /// At the frames of the last FK of `data` (with `tool` its tool pose).
    fn read(
        &mut self,
        model: &Model,
        data: &Data,
        tool: &Se3,
    ) -> Result<ClearanceReading, SimError> {
        for (c, s) in self.segments.iter_mut().enumerate() {
            *s = capsule_segment(model, data, c)?;
        }
        let mut value = f64::INFINITY;
        let mut worst: Option<(usize, Option<usize>)> = None;
        for (o, obstacle) in self.world.obstacles.iter().enumerate() {
            let mut d_min = f64::INFINITY;
            let mut link = None;
            if self.on_capsules[o] {
                for (c, seg) in self.segments.iter().enumerate() {
                    let d = link_obstacle_distance_from_segment(model, &self.world, c, *seg, o)?;
                    if d.distance < d_min {
                        d_min = d.distance;
                        link = Some(c);
                    }
                }
            } else {
                d_min = obstacle.distance_to_point(tool.translation).0;
            }
            self.per_obstacle[o] = d_min;
            if d_min < value {
                value = d_min;
                worst = Some((o, link));
            }
        }
        let penetration = match worst {
            Some((o, link)) if value < 0.0 => Some((
                self.world.obstacles[o].name.clone(),
                link.map_or_else(
                    || "tool point".to_string(),
                    |c| self.capsule_names[c].clone(),
                ),
                -value,
            )),
            _ => None,
        };
        Ok(ClearanceReading { value, penetration })
    }
}

/// Per-tick results of the kinematic stage, kept until the tick is reported.
#[derive(Clone, Copy)]
struct TickRecord {
    reference: TaskSample,
    reference_tool: Se3,
    main_task_error: (f64, f64),
    active: usize,
    velocity_scale: f64,
    clamped: usize,
    reference_clearance: f64,
    waypoint: usize,
    status: PlanStatus,
    known: usize,
}

/// The kinematic stage: sensing, planning and resolving, tick by tick.
struct Kinematic<'m> {
    mission: &'m Mission,
    replanner: Replanner,
    resolver: Resolver,
    /// World indices of the obstacles in the resolver's scene.
    in_resolver: Vec<usize>,
    scene: Scene,
    sense_data: Data,
    ref_data: Data,
    q: Vec<f64>,
    q_next: Vec<f64>,
    waypoint: usize,
    clamped_before: Vec<bool>,
    clearance: Clearance,
    records: [Option<TickRecord>; super::window::ROWS],
    /// Per obstacle, the reference configuration's smallest clearance so far.
    reference_min: Vec<Option<Extremum>>,
    /// Per tick of the ring, the reference configuration's clearance to each obstacle.
    reference_obstacles: Vec<f64>,
    next_tick: usize,
    last_tick: usize,
}

/// Events found at a tick, emitted to the run's list and the observer.
struct Events<'o> {
    list: Vec<MissionEvent>,
    observer: &'o mut dyn MissionObserver,
}

impl Events<'_> {
    fn push(&mut self, time: f64, kind: EventKind) {
        let e = MissionEvent { time, kind };
        self.observer.event(&e);
        self.list.push(e);
    }
}

fn plan_events(events: &mut Events<'_>, replanner: &Replanner, time: f64) {
    let report = &replanner.plan().report;
    events.push(
        time,
        EventKind::Replanned {
            status: report.status,
            final_goal_distance: report.final_goal_distance,
        },
    );
    if report.status != PlanStatus::Converged {
        events.push(
            time,
            EventKind::PlannerStuck {
                status: report.status,
                final_goal_distance: report.final_goal_distance,
            },
        );
    }
}

impl<'m> Kinematic<'m> {
    fn new(mission: &'m Mission, last_tick: usize) -> Result<Self, SimError> {
        let model = &mission.model;
        let start = modex_kinematics::tool_pose(model, &mission.start_q)?;
        let replanner = Replanner::new(
            mission.world.clone(),
            mission.sensors,
            &mission.planner,
            &mission.timing,
            &start,
            &mission.waypoints[0],
        )?;
        let scene = Scene::default();
        let resolver = Resolver::new(model, &scene, mission.resolver)?;
        Ok(Self {
            mission,
            replanner,
            resolver,
            in_resolver: Vec::new(),
            scene,
            sense_data: model.create_data(),
            ref_data: model.create_data(),
            q: mission.start_q.clone(),
            q_next: vec![0.0; model.nq()],
            waypoint: 0,
            clamped_before: vec![false; model.nq()],
            clearance: Clearance::new(mission, model),
            records: [None; super::window::ROWS],
            reference_min: vec![None; mission.world.scene.obstacles.len()],
            reference_obstacles: vec![
                f64::INFINITY;
                super::window::ROWS * mission.world.scene.obstacles.len()
            ],
            next_tick: 0,
            last_tick,
        })
    }

    /// Resolves tick `self.next_tick`: sense (at the reference q, or at `plant_q`), re-plan
    /// on news, switch waypoints, one resolver step, store the row in `window`.
    fn tick(
        &mut self,
        window: &mut ReferenceWindow,
        plant_q: Option<&[f64]>,
        events: &mut Events<'_>,
    ) -> Result<(), SimError> {
        let m = self.mission;
        let model = &m.model;
        let k = self.next_tick;
        let t = k as f64 * m.dt;
        let sense_q = match (m.sense_at, plant_q) {
            (SenseAt::Plant, Some(q)) => q,
            _ => &self.q[..],
        };
        let sensed = self
            .replanner
            .sense_and_replan(model, &mut self.sense_data, sense_q, t)?;
        if k == 0 {
            plan_events(events, &self.replanner, t);
        }
        if sensed.revealed > 0 {
            let known = self.replanner.known();
            for (i, o) in m.world.scene.obstacles.iter().enumerate() {
                if known.revealed_at(i) == Some(t) {
                    events.push(
                        t,
                        EventKind::ObstacleDiscovered {
                            obstacle: i,
                            name: o.name.clone(),
                        },
                    );
                }
            }
            plan_events(events, &self.replanner, t);
            // The resolver keeps the Table 1 state of the obstacles it already had.
            let now: Vec<usize> = (0..m.world.scene.obstacles.len())
                .filter(|&i| known.is_known(i) && m.world.acts_on[i].on_capsules())
                .collect();
            if now != self.in_resolver {
                let previous: Vec<Option<usize>> = now
                    .iter()
                    .map(|i| self.in_resolver.iter().position(|j| j == i))
                    .collect();
                self.scene = Scene {
                    obstacles: now
                        .iter()
                        .map(|&i| m.world.scene.obstacles[i].clone())
                        .collect(),
                };
                self.resolver.set_scene(model, &self.scene, &previous)?;
                self.in_resolver = now;
            }
        }
        // The next waypoint once the arm is inside this one's sphere.
        if self.waypoint + 1 < m.waypoints.len() {
            let at = if std::ptr::eq(sense_q, &self.q[..]) {
                self.sense_data.world_from_tool
            } else {
                modex_kinematics::tool_pose(model, &self.q)?
            };
            if (at.translation - m.waypoints[self.waypoint].translation).length() <= m.goal_reached
            {
                events.push(
                    t,
                    EventKind::WaypointReached {
                        waypoint: self.waypoint,
                    },
                );
                self.waypoint += 1;
                self.replanner.set_goal(&m.waypoints[self.waypoint], t)?;
                plan_events(events, &self.replanner, t);
            }
        }
        let target = self.replanner.reference().sample(t).task_sample();
        let outcome = *self
            .resolver
            .step(model, &self.scene, &self.q, &target, m.dt)?;
        for (j, (&now, before)) in self
            .resolver
            .clamped()
            .iter()
            .zip(self.clamped_before.iter_mut())
            .enumerate()
        {
            if now && !*before {
                let joint = &model.joints[j];
                let v = self.resolver.joint_velocity()[j];
                events.push(
                    t,
                    EventKind::JointLimit {
                        joint: j,
                        name: joint.name.clone(),
                        value: if v < 0.0 {
                            joint.limits.lower
                        } else {
                            joint.limits.upper
                        },
                    },
                );
            }
            *before = now;
        }
        // The reference configuration against the true scene.
        let data = if std::ptr::eq(sense_q, &self.q[..]) {
            &self.sense_data
        } else {
            forward_kinematics(model, &mut self.ref_data, &self.q)?;
            &self.ref_data
        };
        let reference_tool = data.world_from_tool;
        let reading = self.clearance.read(model, data, &reference_tool)?;
        for (slot, &d) in self
            .reference_min
            .iter_mut()
            .zip(&self.clearance.per_obstacle)
        {
            lower(slot, d, t);
        }
        let count = self.clearance.per_obstacle.len();
        let r = (k % super::window::ROWS) * count;
        self.reference_obstacles[r..r + count].copy_from_slice(&self.clearance.per_obstacle);
        window.set(k, &self.q, self.resolver.joint_velocity());
        self.records[k % super::window::ROWS] = Some(TickRecord {
            reference: target,
            reference_tool,
            main_task_error: (outcome.position_error, outcome.orientation_error),
            active: outcome.active_constraints,
            velocity_scale: outcome.limits.velocity_scale,
            clamped: outcome.limits.clamped,
            reference_clearance: reading.value,
            waypoint: self.waypoint,
            status: self.replanner.plan().report.status,
            known: self.replanner.known().count(),
        });
        if k < self.last_tick {
            self.resolver.bounds().integrate(
                &self.q,
                self.resolver.joint_velocity(),
                m.dt,
                &mut self.q_next,
            )?;
            std::mem::swap(&mut self.q, &mut self.q_next);
        }
        self.next_tick += 1;
        Ok(())
    }

    /// Resolves up to tick `k` (capped at the last), and the accelerations up to `k − 1`.
    fn resolve_to(
        &mut self,
        k: usize,
        window: &mut ReferenceWindow,
        plant_q: Option<&[f64]>,
        events: &mut Events<'_>,
    ) -> Result<(), SimError> {
        let k = k.min(self.last_tick);
        while self.next_tick <= k {
            self.tick(window, plant_q, events)?;
            let done = self.next_tick - 1;
            if done >= 1 {
                window.set_acceleration(done - 1);
            }
            if done == self.last_tick {
                window.set_acceleration(done);
            }
        }
        Ok(())
    }

    /// The reference configuration's clearance to each obstacle at tick `k` (in the ring).
    fn obstacle_clearance(&self, k: usize) -> &[f64] {
        let count = self.clearance.per_obstacle.len();
        let r = (k % super::window::ROWS) * count;
        &self.reference_obstacles[r..r + count]
    }

    fn record(&self, k: usize) -> Result<TickRecord, SimError> {
        self.records[k % super::window::ROWS].ok_or_else(|| SimError::InvalidMission {
            field: "tick".into(),
            problem: format!("tick {k} was not resolved (an internal ordering error)"),
        })
    }
}

/// The plant side of a controlled mission.
struct Controlled<'p> {
    plant: Plant<'p>,
    controller: Box<dyn Controller>,
    disturbance: Box<dyn Disturbance>,
    closed_loop: ClosedLoop,
    per_tick: u64,
    data: Data,
    q: Vec<f64>,
    qd: Vec<f64>,
    tau: Vec<f64>,
    robust: Vec<f64>,
    tau_d: Vec<f64>,
}

fn check_mission(m: &Mission) -> Result<(), SimError> {
    let bad = |field: &str, problem: String| SimError::InvalidMission {
        field: field.into(),
        problem,
    };
    m.model.check_joint_vector("start_q", &m.start_q)?;
    for (j, (joint, &x)) in m.model.joints.iter().zip(&m.start_q).enumerate() {
        if !joint.limits.contains(x) {
            return Err(bad(
                "start_q",
                format!(
                    "joint {j} (`{}`) = {x:?} is outside [{:?}, {:?}]",
                    joint.name, joint.limits.lower, joint.limits.upper
                ),
            ));
        }
    }
    if m.waypoints.is_empty() {
        return Err(bad("waypoints", "a mission needs at least its goal".into()));
    }
    if let Some(i) = m.waypoints.iter().position(|w| !w.is_finite()) {
        return Err(bad("waypoints", format!("waypoint {i} is not finite")));
    }
    for (field, v) in [
        ("dt", m.dt),
        ("duration", m.duration),
        ("goal_reached", m.goal_reached),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(bad(field, format!("{v:?} must be finite and > 0")));
        }
    }
    if m.duration / m.dt > 1e9 {
        return Err(bad(
            "duration",
            format!(
                "{:?} s at dt = {:?} s is more than 10⁹ ticks",
                m.duration, m.dt
            ),
        ));
    }
    Ok(())
}

impl Mission {
    /// The model of the arm whose motion the mission executes: for a controlled mission the
    /// plant's (the robot description with the plant's uncertainty drawn, as the run builds
    /// it), for a kinematic one the nominal model. Viewers and post-processing draw the
    /// recorded joint positions on this model, not on the nominal one.
    pub fn executed_model(&self) -> Result<Model, SimError> {
        let Some(c) = &self.control else {
            return Ok(self.model.clone());
        };
        let n = self.model.nq();
        let factors = match c.plant.uncertainty {
            Uncertainty::Nominal => return Ok(self.model.clone()),
            Uncertainty::Seeded { fraction, seed } => ParameterFactors::seeded(n, fraction, seed),
            Uncertainty::WorstCase { fraction } => ParameterFactors::uniform(n, fraction),
        };
        Ok(perturbed_model(&self.robot_description, &factors)?)
    }
}

fn disturbance(m: &Mission, c: &ControlSetup) -> Result<Box<dyn Disturbance>, SimError> {
    let n = m.model.nq();
    let needs = |dofs: usize, name: &str| {
        if n == dofs {
            Ok(())
        } else {
            Err(SimError::InvalidMission {
                field: "plant.disturbance".into(),
                problem: format!(
                    "{name} is written for a {dofs}-joint robot; `{}` has {n} joints",
                    m.robot
                ),
            })
        }
    };
    Ok(match c.plant.disturbance {
        DisturbanceModel::None => Box::new(NoDisturbance),
        DisturbanceModel::Eq78 => {
            needs(3, "eq. 78")?;
            Box::new(SingleLinkDisturbance)
        }
        DisturbanceModel::Eq79 { seed, hold } => {
            needs(7, "eq. 79")?;
            if !(hold.is_finite() && hold > 0.0) {
                return Err(SimError::InvalidMission {
                    field: "plant.disturbance_hold_s".into(),
                    problem: format!("{hold:?} must be finite and > 0 s"),
                });
            }
            Box::new(CaseStudyDisturbance::new(seed, hold))
        }
    })
}

/// Runs a mission, reporting each tick and event to `observer` as it happens; returns the
/// verdict, the events and the metrics. Invalid settings are errors; not reaching the goal,
/// collisions, a stuck planner or a diverging plant are results.
pub fn run_mission(
    mission: &Mission,
    observer: &mut dyn MissionObserver,
) -> Result<MissionRun, SimError> {
    run(mission, None, observer)
}

/// [`run_mission`] with a controller of the caller's own in place of the one
/// `mission.control.params` would build: any [`Controller`], a law written outside
/// `modex-control` included, runs the same loop. The mission must have a control setup (its
/// plant, disturbance and rates; its `params` are not used) and the controller one joint per
/// joint of the robot.
pub fn run_mission_with(
    mission: &Mission,
    controller: Box<dyn Controller>,
    observer: &mut dyn MissionObserver,
) -> Result<MissionRun, SimError> {
    if mission.control.is_none() {
        return Err(SimError::InvalidMission {
            field: "control".into(),
            problem: "a controller was given, but the mission has no control setup (no plant to run it on)".into(),
        });
    }
    if controller.dof() != mission.model.nq() {
        return Err(SimError::DimensionMismatch {
            what: "controller joints",
            expected: mission.model.nq(),
            got: controller.dof(),
        });
    }
    run(mission, Some(controller), observer)
}

fn run(
    mission: &Mission,
    mut own_controller: Option<Box<dyn Controller>>,
    observer: &mut dyn MissionObserver,
) -> Result<MissionRun, SimError> {
    check_mission(mission)?;
    let m = mission;
    let model = &m.model;
    let n = model.nq();
    let last = (m.duration / m.dt).round().max(1.0) as usize;
    let truth = match &m.control {
        Some(_) => Some(m.executed_model()?),
        None => None,
    };
    let executed_model = truth.as_ref().unwrap_or(model);
    let mut executed_clearance = Clearance::new(m, executed_model);
    let mut executed_data = executed_model.create_data();
    let mut events = Events {
        list: Vec::new(),
        observer,
    };
    let goal = *m.waypoints.last().unwrap_or(&Se3::IDENTITY);
    let reach = model.reach_bound();
    let goal_from_base = (goal.translation - model.world_from_base.translation).length();

    // A start in collision is reported, not run.
    forward_kinematics(executed_model, &mut executed_data, &m.start_q)?;
    let tool0 = executed_data.world_from_tool;
    let start = executed_clearance.read(executed_model, &executed_data, &tool0)?;
    if let Some((obstacle, link, depth)) = start.penetration {
        let metrics = empty_metrics(
            n,
            start.value,
            (tool0.translation - goal.translation).length(),
        );
        return Ok(MissionRun {
            name: m.name.clone(),
            controller: m.control.as_ref().map(|c| c.label.clone()),
            plant: m.control.as_ref().map(|c| c.plant.label.clone()),
            verdict: Verdict::NotReached(NotReached::StartInCollision {
                obstacle,
                link,
                depth,
            }),
            events: events.list,
            ticks: 0,
            time: 0.0,
            metrics,
            closed_loop: None,
        });
    }

    let mut window = ReferenceWindow::new(n, m.dt, last);
    let mut kin = Kinematic::new(m, last)?;
    let mut controlled = match (&m.control, &truth) {
        (Some(c), Some(truth)) => {
            let mut options = LoopOptions::continuous(last as f64 * m.dt);
            options.step = c.plant.step;
            options.substeps = c.plant.substeps;
            options.integrator = c.plant.integrator;
            options.guard = c.plant.guard;
            options.keep_robust_series = c.keep_robust_series;
            options.log_every = c.log_every;
            let ratio = m.dt / options.control_period();
            let per_tick = ratio.round();
            if !(per_tick >= 1.0 && (ratio - per_tick).abs() <= 1e-9 * per_tick) {
                return Err(SimError::InvalidMission {
                    field: "plant.step_s".into(),
                    problem: format!(
                        "the reference period {:?} s must be a whole number of control periods (step × substeps = {:?} s)",
                        m.dt,
                        options.control_period()
                    ),
                });
            }
            // SPEC E9: the plant starts at q_d(0) with zero velocity.
            let plant = Plant::new(truth, &m.start_q, &vec![0.0; n])?;
            let controller: Box<dyn Controller> = match own_controller.take() {
                Some(own) => own,
                None => c.params.build(model)?,
            };
            let closed_loop = ClosedLoop::new(&plant, controller.dof(), n, &options)?;
            Some(Controlled {
                plant,
                controller,
                disturbance: disturbance(m, c)?,
                closed_loop,
                per_tick: per_tick as u64,
                data: truth.create_data(),
                q: vec![0.0; n],
                qd: vec![0.0; n],
                tau: vec![0.0; n],
                robust: vec![0.0; n],
                tau_d: vec![0.0; n],
            })
        }
        _ => None,
    };

    let mut acc = Accumulated::new(model);
    acc.per_obstacle = vec![None; m.world.scene.obstacles.len()];
    let mut in_sphere = false;
    let mut penetrating = false;
    let mut goal_reached_reported = false;
    let mut ticks = 0u64;
    let mut time = 0.0;
    for k in 0..=last {
        let t = k as f64 * m.dt;
        let mut snapshot = false;
        if let Some(c) = controlled.as_mut() {
            c.q.copy_from_slice(c.plant.q());
            c.qd.copy_from_slice(c.plant.qd());
            kin.resolve_to(k + 2, &mut window, Some(&c.q), &mut events)?;
            forward_kinematics(c.plant.model(), &mut c.data, &c.q)?;
            if k < last && !c.closed_loop.is_finished() {
                c.closed_loop.advance(
                    &mut c.plant,
                    c.controller.as_mut(),
                    &window,
                    c.disturbance.as_mut(),
                    1,
                )?;
                let out = c.controller.output();
                c.tau.copy_from_slice(&out.tau);
                for i in 0..n {
                    c.robust[i] = out.robust[i] + out.emotional[i];
                }
                c.tau_d.copy_from_slice(c.closed_loop.disturbance());
                c.closed_loop.advance(
                    &mut c.plant,
                    c.controller.as_mut(),
                    &window,
                    c.disturbance.as_mut(),
                    c.per_tick - 1,
                )?;
            }
            snapshot = true;
        } else {
            kin.resolve_to(k + 1, &mut window, None, &mut events)?;
        }
        let rec = kin.record(k)?;
        let (tool, reading) = match controlled.as_mut() {
            Some(c) => {
                let tool = c.data.world_from_tool;
                (
                    tool,
                    executed_clearance.read(c.plant.model(), &c.data, &tool)?,
                )
            }
            None => (
                rec.reference_tool,
                ClearanceReading {
                    value: rec.reference_clearance,
                    penetration: None,
                },
            ),
        };
        let reading = if controlled.is_none() && reading.value < 0.0 {
            // Kinematic mission: name the penetration from the reference configuration.
            forward_kinematics(model, &mut executed_data, window.q(k))?;
            executed_clearance.read(model, &executed_data, &tool)?
        } else {
            reading
        };
        let goal_distance = (tool.translation - goal.translation).length();
        // Events of the executed motion.
        match (&reading.penetration, penetrating) {
            (Some((obstacle, link, depth)), false) => {
                events.push(
                    t,
                    EventKind::Collision {
                        obstacle: obstacle.clone(),
                        link: link.clone(),
                        depth: *depth,
                    },
                );
                if acc.first_collision.is_none() {
                    acc.first_collision = Some((t, obstacle.clone(), link.clone(), *depth));
                }
                penetrating = true;
            }
            (None, true) => penetrating = false,
            _ => {}
        }
        let final_leg = rec.waypoint + 1 == m.waypoints.len();
        let inside = final_leg && goal_distance <= m.goal_reached;
        if inside != in_sphere {
            events.push(
                t,
                if inside {
                    EventKind::GoalSphereEntered {
                        distance: goal_distance,
                    }
                } else {
                    EventKind::GoalSphereLeft {
                        distance: goal_distance,
                    }
                },
            );
            if inside {
                acc.entered = Some(t);
            }
            in_sphere = inside;
        }
        if inside
            && !goal_reached_reported
            && rec.status == PlanStatus::Converged
            && t >= kin.replanner.reference().end_time()
        {
            events.push(
                t,
                EventKind::GoalReached {
                    distance: goal_distance,
                },
            );
            goal_reached_reported = true;
        }
        acc.add(k, t, &rec, &window, &reading, goal_distance, &tool, &goal);
        if controlled.is_some() {
            for (slot, &d) in acc
                .per_obstacle
                .iter_mut()
                .zip(&executed_clearance.per_obstacle)
            {
                lower(slot, d, t);
            }
        }
        let plant_view = match (snapshot, controlled.as_ref()) {
            (true, Some(c)) => {
                let (p, a) = (
                    (tool.translation - rec.reference_tool.translation).length(),
                    so3::angle_between(tool.rotation, rec.reference_tool.rotation),
                );
                acc.track(t, p, a);
                Some(PlantSnapshot {
                    q: &c.q,
                    qd: &c.qd,
                    tool,
                    tau: &c.tau,
                    robust: &c.robust,
                    disturbance: &c.tau_d,
                })
            }
            _ => None,
        };
        let step = MissionStep {
            tick: k as u64,
            time: t,
            waypoint: rec.waypoint,
            planner_status: rec.status,
            known_obstacles: rec.known,
            reference: &rec.reference,
            reference_tool: rec.reference_tool,
            main_task_error: rec.main_task_error,
            q_reference: window.q(k),
            qd_reference: window.qd(k),
            qdd_reference: window.qdd(k),
            active_constraints: rec.active,
            velocity_scale: rec.velocity_scale,
            clamped_joints: rec.clamped,
            reference_clearance: rec.reference_clearance,
            reference_obstacle_clearance: kin.obstacle_clearance(k),
            obstacle_clearance: match controlled.as_ref() {
                Some(_) => &executed_clearance.per_obstacle,
                None => kin.obstacle_clearance(k),
            },
            plant: plant_view,
            clearance: reading.value,
            goal_distance,
        };
        events.observer.step(&step);
        ticks += 1;
        time = t;
        if let Some(c) = controlled.as_ref()
            && let crate::RunStatus::Diverged(d) = c.closed_loop.status()
        {
            events.push(
                d.time,
                EventKind::Diverged {
                    divergence: d.clone(),
                },
            );
            break;
        }
    }

    let closed_loop = controlled.map(|c| c.closed_loop.finish(&c.plant));
    let divergence = closed_loop.as_ref().and_then(|r| match &r.status {
        crate::RunStatus::Diverged(d) => Some(d.clone()),
        crate::RunStatus::Completed => None,
    });
    let plan = &kin.replanner.plan().report;
    let final_leg = kin.waypoint + 1 == m.waypoints.len();
    let verdict = if let Some((time, obstacle, link, depth)) = acc.first_collision.clone() {
        Verdict::NotReached(NotReached::Collision {
            time,
            obstacle,
            link,
            depth,
        })
    } else if let Some(divergence) = divergence {
        Verdict::NotReached(NotReached::Diverged { divergence })
    } else if in_sphere && final_leg {
        Verdict::Reached {
            time: acc.entered.unwrap_or(time),
            final_distance: acc.final_goal_error.0,
        }
    } else if goal_from_base > reach {
        Verdict::NotReached(NotReached::OutsideWorkspace {
            distance_from_base: goal_from_base,
            reach,
        })
    } else if plan.status != PlanStatus::Converged {
        Verdict::NotReached(NotReached::PlannerStuck {
            status: plan.status,
            final_goal_distance: plan.final_goal_distance,
            waypoint: kin.waypoint,
        })
    } else {
        Verdict::NotReached(NotReached::OutOfTime {
            waypoint: kin.waypoint,
            final_distance: acc.final_goal_error.0,
            closest_distance: acc.closest.value,
        })
    };
    let mut events_list = events.list;
    events_list.sort_by(|a, b| a.time.total_cmp(&b.time));
    let tracking = closed_loop.as_ref().map(|r| TrackingMetrics {
        final_position_error: acc.tracking_final.0,
        final_orientation_error: acc.tracking_final.1,
        max_position_error: acc.tracking_max,
        joints: r.joints.clone(),
    });
    Ok(MissionRun {
        name: m.name.clone(),
        controller: m.control.as_ref().map(|c| c.label.clone()),
        plant: m.control.as_ref().map(|c| c.plant.label.clone()),
        verdict,
        events: events_list,
        ticks,
        time,
        metrics: MissionMetrics {
            min_clearance: acc.min_clearance,
            min_reference_clearance: acc.min_reference_clearance,
            max_active_constraints: acc.max_active,
            active_ticks: acc.active_ticks,
            final_main_task_error: acc.final_main_task_error,
            max_main_task_error: acc.max_main_task_error,
            final_goal_error: acc.final_goal_error,
            closest_goal_distance: acc.closest,
            peak_rate_ratio: acc.peak_rate_ratio,
            worst_rate_excess: acc.worst_rate_excess,
            velocity_limited_ticks: acc.velocity_limited,
            clamped_ticks: acc.clamped,
            within_joint_limits: acc.within_limits,
            replans: kin.replanner.replans(),
            obstacles: m
                .world
                .scene
                .obstacles
                .iter()
                .enumerate()
                .map(|(i, o)| ObstacleClearance {
                    name: o.name.clone(),
                    acts_on: m.world.acts_on[i],
                    // Kinematic missions execute the reference configuration.
                    min_clearance: if m.control.is_some() {
                        acc.per_obstacle[i]
                    } else {
                        kin.reference_min[i]
                    },
                    min_reference_clearance: kin.reference_min[i],
                    discovered_at: kin.replanner.known().revealed_at(i),
                })
                .collect(),
            tracking,
        },
        closed_loop,
    })
}

fn empty_metrics(n: usize, clearance: f64, goal_distance: f64) -> MissionMetrics {
    MissionMetrics {
        min_clearance: clearance.is_finite().then_some(Extremum {
            value: clearance,
            time: 0.0,
        }),
        min_reference_clearance: None,
        max_active_constraints: 0,
        active_ticks: 0,
        final_main_task_error: (0.0, 0.0),
        max_main_task_error: Extremum {
            value: 0.0,
            time: 0.0,
        },
        final_goal_error: (goal_distance, f64::NAN),
        closest_goal_distance: Extremum {
            value: goal_distance,
            time: 0.0,
        },
        peak_rate_ratio: vec![0.0; n],
        worst_rate_excess: f64::NEG_INFINITY,
        velocity_limited_ticks: 0,
        clamped_ticks: 0,
        within_joint_limits: true,
        replans: 0,
        obstacles: Vec::new(),
        tracking: None,
    }
}

/// Running metrics of the executed and reference motions.
struct Accumulated {
    min_clearance: Option<Extremum>,
    min_reference_clearance: Option<Extremum>,
    max_active: usize,
    active_ticks: u64,
    final_main_task_error: (f64, f64),
    max_main_task_error: Extremum,
    final_goal_error: (f64, f64),
    closest: Extremum,
    peak_rate_ratio: Vec<f64>,
    velocity_limits: Vec<f64>,
    worst_rate_excess: f64,
    velocity_limited: u64,
    clamped: u64,
    within_limits: bool,
    limits: Vec<(f64, f64)>,
    entered: Option<f64>,
    first_collision: Option<(f64, String, String, f64)>,
    tracking_final: (f64, f64),
    tracking_max: Extremum,
    per_obstacle: Vec<Option<Extremum>>,
}

fn lower(slot: &mut Option<Extremum>, value: f64, time: f64) {
    if value.is_finite() && slot.is_none_or(|e| value < e.value) {
        *slot = Some(Extremum { value, time });
    }
}

impl Accumulated {
    fn new(model: &Model) -> Self {
        let zero = Extremum {
            value: 0.0,
            time: 0.0,
        };
        Self {
            min_clearance: None,
            min_reference_clearance: None,
            max_active: 0,
            active_ticks: 0,
            final_main_task_error: (0.0, 0.0),
            max_main_task_error: zero,
            final_goal_error: (f64::INFINITY, f64::NAN),
            closest: Extremum {
                value: f64::INFINITY,
                time: 0.0,
            },
            peak_rate_ratio: vec![0.0; model.nq()],
            velocity_limits: model.joints.iter().map(|j| j.limits.velocity).collect(),
            worst_rate_excess: f64::NEG_INFINITY,
            velocity_limited: 0,
            clamped: 0,
            within_limits: true,
            limits: model
                .joints
                .iter()
                .map(|j| (j.limits.lower, j.limits.upper))
                .collect(),
            entered: None,
            first_collision: None,
            tracking_final: (0.0, 0.0),
            tracking_max: zero,
            per_obstacle: Vec::new(),
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn add(
        &mut self,
        k: usize,
        t: f64,
        rec: &TickRecord,
        window: &ReferenceWindow,
        reading: &ClearanceReading,
        goal_distance: f64,
        tool: &Se3,
        goal: &Se3,
    ) {
        lower(&mut self.min_clearance, reading.value, t);
        lower(
            &mut self.min_reference_clearance,
            rec.reference_clearance,
            t,
        );
        self.max_active = self.max_active.max(rec.active);
        self.active_ticks += u64::from(rec.active > 0);
        self.final_main_task_error = rec.main_task_error;
        if rec.main_task_error.0 > self.max_main_task_error.value {
            self.max_main_task_error = Extremum {
                value: rec.main_task_error.0,
                time: t,
            };
        }
        self.final_goal_error = (
            goal_distance,
            so3::angle_between(tool.rotation, goal.rotation),
        );
        if goal_distance < self.closest.value {
            self.closest = Extremum {
                value: goal_distance,
                time: t,
            };
        }
        for (j, (&v, &q)) in window.qd(k).iter().zip(window.q(k)).enumerate() {
            let limit = self.velocity_limits[j];
            self.peak_rate_ratio[j] = self.peak_rate_ratio[j].max(v.abs() / limit);
            self.worst_rate_excess = self.worst_rate_excess.max(v.abs() - limit);
            let (lo, hi) = self.limits[j];
            self.within_limits &= lo <= q && q <= hi;
        }
        self.velocity_limited += u64::from(rec.velocity_scale > 1.0);
        self.clamped += u64::from(rec.clamped > 0);
    }

    fn track(&mut self, t: f64, position: f64, angle: f64) {
        self.tracking_final = (position, angle);
        if position > self.tracking_max.value {
            self.tracking_max = Extremum {
                value: position,
                time: t,
            };
        }
    }
}
