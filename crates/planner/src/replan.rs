//! Sensing-driven re-planning for a closed loop: at each control tick the simulator calls
//! [`Replanner::sense_and_replan`] with the current q; when the range sensors reveal an
//! obstacle, the tool-point plan and its timed reference are recomputed from the reference
//! state at that time, with everything known so far.

use crate::apf::{Plan, plan_into};
use crate::error::PlannerError;
use crate::options::PlannerOptions;
use crate::potential::PotentialField;
use crate::reference::{Reference, TimingOptions, reference_of};
use crate::sensing::{KnownObstacles, RangeSensors};
use crate::world::World;
use modex_kinematics::{Data, LinkDistance, Model, Obstacle, Scene, forward_kinematics};
use modex_lie::Se3;

/// What one call to [`Replanner::sense_and_replan`] did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SenseOutcome {
    /// Sensor readings within range this tick.
    pub readings: usize,
    /// Obstacles read for the first time this tick.
    pub revealed: usize,
    /// Whether the plan and reference were recomputed (exactly when `revealed > 0`).
    pub replanned: bool,
}

/// A planner that knows only what its sensors have read, and re-plans when that changes.
#[derive(Clone, Debug)]
pub struct Replanner {
    world: World,
    sensors: RangeSensors,
    known: KnownObstacles,
    readings: Vec<LinkDistance>,
    field: PotentialField,
    goal: Se3,
    timing: TimingOptions,
    plan: Plan,
    reference: Reference,
    replans: usize,
}

impl Replanner {
    /// A re-planner in `world` that starts knowing nothing, with the initial plan from `start`
    /// to `goal` at time 0. Call [`Self::sense_and_replan`] at t = 0 before using the reference.
    pub fn new(
        world: World,
        sensors: RangeSensors,
        options: &PlannerOptions,
        timing: &TimingOptions,
        start: &Se3,
        goal: &Se3,
    ) -> Result<Self, PlannerError> {
        timing.validate()?;
        let field = PotentialField::new(options, [])?;
        let known = KnownObstacles::none(world.scene.obstacles.len());
        let mut path = Vec::new();
        let report = plan_into(&field, start, goal, 0.0, &mut path)?;
        let plan = Plan { report, path };
        let reference = reference_of(&plan, start, goal, 0.0, 0.0, timing)?;
        Ok(Self {
            world,
            sensors,
            known,
            readings: Vec::new(),
            field,
            goal: *goal,
            timing: timing.clone(),
            plan,
            reference,
            replans: 0,
        })
    }

    /// Runs FK at `q`, reads the sensors, and re-plans from the reference state at `time` if
    /// an obstacle was read for the first time.
    pub fn sense_and_replan(
        &mut self,
        model: &Model,
        data: &mut Data,
        q: &[f64],
        time: f64,
    ) -> Result<SenseOutcome, PlannerError> {
        forward_kinematics(model, data, q)?;
        self.sensors
            .read(model, data, &self.world.scene, &mut self.readings)?;
        let revealed = self.known.reveal(&self.readings, time);
        if revealed > 0 {
            self.replan(time)?;
        }
        Ok(SenseOutcome {
            readings: self.readings.len(),
            revealed,
            replanned: revealed > 0,
        })
    }

    /// Re-plans from the reference state at `time` with the obstacles known now.
    pub fn replan(&mut self, time: f64) -> Result<(), PlannerError> {
        let now = self.reference.sample(time);
        let start = Se3::from_rotation_translation(now.rotation, now.position);
        let known: Vec<Obstacle> = self
            .world
            .scene
            .obstacles
            .iter()
            .zip(&self.world.acts_on)
            .enumerate()
            .filter(|(i, (_, a))| a.on_point() && self.known.is_known(*i))
            .map(|(_, (o, _))| o.clone())
            .collect();
        self.field.set_obstacles(known);
        self.plan.report = plan_into(&self.field, &start, &self.goal, time, &mut self.plan.path)?;
        self.reference = reference_of(
            &self.plan,
            &start,
            &self.goal,
            time,
            now.velocity.length(),
            &self.timing,
        )?;
        self.replans += 1;
        Ok(())
    }

    /// Heads for a new goal (the next waypoint of a mission): re-plans from the reference
    /// state at `time` with the obstacles known now.
    pub fn set_goal(&mut self, goal: &Se3, time: f64) -> Result<(), PlannerError> {
        if !goal.is_finite() {
            return Err(PlannerError::InvalidParameter {
                name: "goal",
                value: f64::NAN,
                allowed: "a finite pose",
            });
        }
        self.goal = *goal;
        self.replan(time)
    }

    /// The goal the current plan heads for.
    #[must_use]
    pub fn goal(&self) -> &Se3 {
        &self.goal
    }

    /// The current timed reference.
    #[must_use]
    pub fn reference(&self) -> &Reference {
        &self.reference
    }

    /// The current tool-point plan (native planner timing).
    #[must_use]
    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// Number of re-plans so far.
    #[must_use]
    pub fn replans(&self) -> usize {
        self.replans
    }

    /// The readings of the last call.
    #[must_use]
    pub fn readings(&self) -> &[LinkDistance] {
        &self.readings
    }

    /// What is known of the world.
    #[must_use]
    pub fn known(&self) -> &KnownObstacles {
        &self.known
    }

    /// The world (ground truth of the sensors).
    #[must_use]
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The known obstacles that act on the link capsules, as a scene for the OCA of the
    /// redundancy resolver. Allocates; call it after a re-plan, not every tick.
    #[must_use]
    pub fn known_capsule_scene(&self) -> Scene {
        Scene {
            obstacles: self
                .world
                .scene
                .obstacles
                .iter()
                .zip(&self.world.acts_on)
                .enumerate()
                .filter(|(i, (_, a))| a.on_capsules() && self.known.is_known(*i))
                .map(|(_, (o, _))| o.clone())
                .collect(),
        }
    }
}
