//! Gradient-following integration of the potential field (SPEC §2.8): the tool point moves with
//! the saturated field velocity ṗ_d = F_total · min(1, v_max/‖F_total‖), Euler steps of dt,
//! and the orientation follows the SO(3) geodesic to the goal orientation driven by progress.

use crate::error::PlannerError;
use crate::potential::{FieldEvaluation, PotentialField};
use glam::{DMat3, DVec3};
use modex_lie::{Se3, so3};
use serde::{Deserialize, Serialize};

/// How a potential-field plan ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[non_exhaustive]
pub enum PlanStatus {
    /// d_g ≤ ε_goal.
    Converged,
    /// ‖F_total‖ < force_floor while d_g > ε_goal: an equilibrium of the field.
    LocalMinimum,
    /// The best d_g did not improve by `stall_progress` within `stall_window` steps.
    Stalled,
    /// The step budget ran out while still making progress.
    MaxIterations,
    /// The tool point is on or inside a known obstacle (ρ ≤ 0); FIRAS is undefined there.
    Collision,
}

/// One step of the planned path: the state at `time` and the commanded rates from it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathSample {
    /// Planner time t_k = k·dt (s).
    pub time: f64,
    /// Desired tool position p_d (m, world).
    pub position: DVec3,
    /// Desired tool orientation R_d = R₀ exp(λ log(R₀ᵀR_g)) (world from tool).
    pub rotation: DMat3,
    /// Progress λ ∈ [0, 1] driving the orientation (non-decreasing).
    pub progress: f64,
    /// Commanded velocity ṗ_d, the saturated F_total (m/s); zero on the final sample.
    pub velocity: DVec3,
    /// Commanded angular velocity ω_d = R₀ log(R₀ᵀR_g)^∨ (λ_{k+1} − λ_k)/dt (rad/s, world).
    pub angular_velocity: DVec3,
    /// d_g at this sample (m).
    pub goal_distance: f64,
    /// Clearance to the known obstacles (see [`FieldEvaluation::clearance`]).
    pub clearance: f64,
    /// Number of obstacles whose repulsion acts here.
    pub active: u32,
}

/// The integrator's state between steps. Create with [`PlannerState::new`]; advance with
/// [`step`].
#[derive(Clone, Debug, PartialEq)]
pub struct PlannerState {
    /// Steps taken.
    pub iteration: usize,
    /// Planner time (s).
    pub time: f64,
    /// Current tool position (m).
    pub position: DVec3,
    /// Current progress λ.
    pub progress: f64,
    /// The goal pose.
    pub goal: Se3,
    /// Set once the plan has ended.
    pub status: Option<PlanStatus>,
    start_time: f64,
    start_rotation: DMat3,
    /// log(R₀ᵀ R_g)^∨, the geodesic to the goal orientation in the start frame.
    rotation_to_goal: DVec3,
    initial_goal_distance: f64,
    best_goal_distance: f64,
    best_iteration: usize,
    distance_queries: u64,
}

impl PlannerState {
    /// The state at the start pose `start`, heading for `goal`, at time `time`.
    pub fn new(start: &Se3, goal: &Se3, time: f64) -> Result<Self, PlannerError> {
        for (name, ok) in [
            ("start pose", start.is_finite()),
            ("goal pose", goal.is_finite()),
        ] {
            if !ok {
                return Err(PlannerError::InvalidParameter {
                    name,
                    value: f64::NAN,
                    allowed: "finite",
                });
            }
        }
        if !time.is_finite() {
            return Err(PlannerError::InvalidParameter {
                name: "start time",
                value: time,
                allowed: "finite (s)",
            });
        }
        let d0 = (goal.translation - start.translation).length();
        Ok(Self {
            iteration: 0,
            time,
            position: start.translation,
            progress: 0.0,
            goal: *goal,
            status: None,
            start_time: time,
            start_rotation: start.rotation,
            rotation_to_goal: so3::log(start.rotation.transpose() * goal.rotation),
            initial_goal_distance: d0,
            best_goal_distance: d0,
            best_iteration: 0,
            distance_queries: 0,
        })
    }

    /// R_d at progress λ.
    #[must_use]
    pub fn rotation_at(&self, progress: f64) -> DMat3 {
        self.start_rotation * so3::exp(self.rotation_to_goal * progress)
    }

    /// Progress λ at goal distance d_g (before the max with the previous value).
    fn progress_at(&self, goal_distance: f64) -> f64 {
        if self.initial_goal_distance > 0.0 {
            (1.0 - goal_distance / self.initial_goal_distance).clamp(0.0, 1.0)
        } else {
            1.0
        }
    }

    /// Exact point–obstacle distance queries made so far.
    #[must_use]
    pub fn distance_queries(&self) -> u64 {
        self.distance_queries
    }
}

/// One planner step: evaluates the field at the current point, decides whether the plan has
/// ended, and otherwise moves the point by dt·ṗ_d. Returns the sample of the current point
/// (with the rates that leave it) and the status if the plan ended. Does not allocate.
pub fn step(field: &PotentialField, state: &mut PlannerState) -> (PathSample, Option<PlanStatus>) {
    let o = field.options();
    let goal = state.goal.translation;
    let eval: FieldEvaluation = field.evaluate(state.position, goal);
    state.distance_queries += u64::from(eval.distance_queries);
    let mut sample = PathSample {
        time: state.time,
        position: state.position,
        rotation: state.rotation_at(state.progress),
        progress: state.progress,
        velocity: DVec3::ZERO,
        angular_velocity: DVec3::ZERO,
        goal_distance: eval.goal_distance,
        clearance: eval.clearance,
        active: eval.active,
    };
    let force = eval.total.length();
    let status = if state.status.is_some() {
        state.status
    } else if eval.clearance <= 0.0 {
        Some(PlanStatus::Collision)
    } else if eval.goal_distance <= o.eps_goal {
        Some(PlanStatus::Converged)
    } else if !(force >= o.force_floor) {
        // `!(≥)` also catches a NaN field.
        Some(PlanStatus::LocalMinimum)
    } else if state.iteration - state.best_iteration >= o.stall_window {
        Some(PlanStatus::Stalled)
    } else if state.iteration >= o.max_iterations {
        Some(PlanStatus::MaxIterations)
    } else {
        None
    };
    if status.is_some() {
        state.status = status;
        return (sample, status);
    }
    let velocity = eval.total * (o.v_max / force).min(1.0);
    let next = state.position + velocity * o.dt;
    let d_next = (goal - next).length();
    let progress = state.progress.max(state.progress_at(d_next));
    sample.velocity = velocity;
    sample.angular_velocity =
        state.start_rotation * (state.rotation_to_goal * ((progress - state.progress) / o.dt));
    state.position = next;
    state.progress = progress;
    state.iteration += 1;
    // t₀ + k·dt, not a running sum, so times stay exact multiples of dt.
    state.time = state.start_time + state.iteration as f64 * o.dt;
    if d_next < state.best_goal_distance - o.stall_progress {
        state.best_goal_distance = d_next;
        state.best_iteration = state.iteration;
    }
    (sample, None)
}

/// The summary of a potential-field plan.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlanReport {
    /// How it ended.
    pub status: PlanStatus,
    /// Steps taken (field evaluations = iterations + 1).
    pub iterations: usize,
    /// Exact point–obstacle distance queries (the others were culled).
    pub distance_queries: u64,
    /// d_g at the last sample (m).
    pub final_goal_distance: f64,
    /// Smallest clearance along the path (m; exact when ≤ ρ₀, +∞ without obstacles).
    pub min_clearance: f64,
    /// Length of the path polyline (m).
    pub path_length: f64,
}

/// A planned path and its report.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// The summary.
    pub report: PlanReport,
    /// One sample per step, from the start to the final point.
    pub path: Vec<PathSample>,
}

/// Plans from `start` to `goal` in `field`, starting the clock at `start_time`, writing the
/// samples into `path` (cleared first; reuse it across plans to keep its capacity).
pub fn plan_into(
    field: &PotentialField,
    start: &Se3,
    goal: &Se3,
    start_time: f64,
    path: &mut Vec<PathSample>,
) -> Result<PlanReport, PlannerError> {
    let mut state = PlannerState::new(start, goal, start_time)?;
    path.clear();
    let mut min_clearance = f64::INFINITY;
    let mut length = 0.0;
    loop {
        let (sample, status) = step(field, &mut state);
        min_clearance = min_clearance.min(sample.clearance);
        if let Some(last) = path.last() {
            length += (sample.position - last.position).length();
        }
        path.push(sample);
        if let Some(status) = status {
            return Ok(PlanReport {
                status,
                iterations: state.iteration,
                distance_queries: state.distance_queries,
                final_goal_distance: sample.goal_distance,
                min_clearance,
                path_length: length,
            });
        }
    }
}

/// Plans from `start` to `goal` in `field` (clock starting at 0).
pub fn plan(field: &PotentialField, start: &Se3, goal: &Se3) -> Result<Plan, PlannerError> {
    let mut path = Vec::new();
    let report = plan_into(field, start, goal, 0.0, &mut path)?;
    Ok(Plan { report, path })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::options::PlannerOptions;

    #[test]
    fn invalid_options_name_the_field() {
        let o = PlannerOptions {
            dt: -1.0,
            ..PlannerOptions::default()
        };
        let e = o.validate().unwrap_err();
        assert!(e.to_string().contains("PlannerOptions::dt"), "{e}");
        assert!(e.to_string().contains("-1.0"), "{e}");
    }

    #[test]
    fn orientation_reaches_the_goal_orientation() {
        let field = PotentialField::new(&PlannerOptions::default(), []).unwrap();
        let goal = Se3::from_rotation_translation(
            so3::exp(DVec3::new(0.2, 0.4, 0.25)),
            DVec3::new(0.04, 0.05, 0.45),
        );
        let start = Se3::from_translation(DVec3::new(0.0, 0.0, 0.4));
        let p = plan(&field, &start, &goal).unwrap();
        assert_eq!(p.report.status, PlanStatus::Converged);
        let last = p.path.last().unwrap();
        // λ = 1 − ε_goal/d_g(0) at the end, so the angle left is (1 − λ)·‖log(R₀ᵀR_g)‖.
        let left = so3::angle_between(last.rotation, goal.rotation);
        let expected = (1.0 - last.progress) * DVec3::new(0.2, 0.4, 0.25).length();
        assert!((left - expected).abs() < 1e-12, "{left} vs {expected}");
        // ω integrates to the rotation: R_{k+1} = exp(ω dt) R_k holds exactly along a geodesic.
        for w in p.path.windows(2) {
            let predicted = so3::exp(w[0].angular_velocity * 1e-3) * w[0].rotation;
            assert!(so3::angle_between(predicted, w[1].rotation) < 1e-12);
        }
    }
}
