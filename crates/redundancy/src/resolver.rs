//! One velocity-level step of redundancy resolution with obstacle avoidance (SPEC §2.6):
//! main task + active obstacle rows → eq. 19 → joint-limit clamping → velocity scaling.

use crate::error::RedundancyError;
use crate::oca::{Activation, OcaOptions, oca_task_value, push_oca_row};
use crate::proximity::Proximity;
use crate::task::{ClikGains, MainTask, PoseError, push_main_task};
use crate::task_reference::TaskSample;
use crate::wdls::{JointLimits, LimitOutcome, LimitPolicy, MAX_SYSTEM, Wdls};
use crate::weights::{SiWeights, WdlsWeights, joint_metrics_into};
use modex_kinematics::scene::{LinkDistance, Scene};
use modex_kinematics::{Data, Model, jacobian_tip};
use modex_lie::Twist;
use serde::{Deserialize, Serialize};

/// Options of the velocity-level resolver (SPEC §2.6 and Appendix A `ik` defaults).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ResolverOptions {
    /// Pose (6 rows) or position only (3 rows).
    pub main_task: MainTask,
    /// CLIK gains K_p, K_o.
    pub gains: ClikGains,
    /// Weights of eq. 19 (mm/rad units).
    pub weights: WdlsWeights,
    /// Obstacle rows.
    pub oca: OcaOptions,
    /// Joint limits: position clamping and velocity scaling (both on by default).
    pub limits: LimitSwitches,
}

/// Which joint limits the resolver enforces.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LimitSwitches {
    /// Joint-position limits by iterative clamping.
    pub joint_limit_clamping: bool,
    /// Joint-velocity limits by uniform scaling.
    pub velocity_scaling: bool,
}

impl Default for LimitSwitches {
    fn default() -> Self {
        Self {
            joint_limit_clamping: true,
            velocity_scaling: true,
        }
    }
}

impl From<LimitSwitches> for LimitPolicy {
    fn from(s: LimitSwitches) -> Self {
        Self {
            clamp_positions: s.joint_limit_clamping,
            scale_velocities: s.velocity_scaling,
        }
    }
}

/// What one [`Resolver::step`] found and did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepOutcome {
    /// Main-task error before the step (p_d − p_t, log(R_d Rᵀ)^∨).
    pub error: PoseError,
    /// ‖p_d − p_t‖ (m).
    pub position_error: f64,
    /// ‖log(R_d Rᵀ)‖ (rad).
    pub orientation_error: f64,
    /// Obstacle rows in the system this step.
    pub active_constraints: usize,
    /// Active pairs left out because the system was full (the farthest are dropped).
    pub dropped_constraints: usize,
    /// Smallest critical distance d_c over every (capsule, obstacle) pair (m; +∞ without
    /// obstacles).
    pub min_clearance: f64,
    /// What the limit handling did.
    pub limits: LimitOutcome,
}

/// The velocity-level resolver: options, the kinematics `Data`, the least-squares workspace
/// and the Table 1 activation state, all sized at creation so that [`Resolver::step`]
/// allocates nothing.
#[derive(Clone, Debug)]
pub struct Resolver {
    options: ResolverOptions,
    weights: SiWeights,
    bounds: JointLimits,
    wdls: Wdls,
    data: Data,
    activation: Activation,
    obstacles: usize,
    proximity: Proximity,
    candidates: Vec<(f64, usize)>,
    max_rows: usize,
    outcome: StepOutcome,
}

impl Resolver {
    /// A resolver for `model` among the obstacles of `scene` (their number is fixed from now on).
    pub fn new(
        model: &Model,
        scene: &Scene,
        options: ResolverOptions,
    ) -> Result<Self, RedundancyError> {
        let weights = options.weights.to_si()?;
        options.gains.validate()?;
        options.oca.validate()?;
        let n = model.nq();
        let task_rows = options.main_task.rows();
        let max_rows = options.oca.max_rows.min(MAX_SYSTEM - task_rows);
        let mut wdls = Wdls::new(n, task_rows + max_rows)?;
        let mut metric = vec![0.0; n];
        joint_metrics_into(model, &mut metric);
        wdls.set_metric(&metric)?;
        wdls.set_damping(weights.damping)?;
        let pairs = model.capsules.len() * scene.obstacles.len();
        Ok(Self {
            options,
            weights,
            bounds: JointLimits::from_model(model),
            wdls,
            data: model.create_data(),
            activation: Activation::new(pairs),
            obstacles: scene.obstacles.len(),
            proximity: Proximity::new(model.capsules.len(), scene.obstacles.len()),
            candidates: Vec::with_capacity(pairs),
            max_rows,
            outcome: StepOutcome {
                error: PoseError {
                    position: glam::DVec3::ZERO,
                    orientation: glam::DVec3::ZERO,
                },
                position_error: 0.0,
                orientation_error: 0.0,
                active_constraints: 0,
                dropped_constraints: 0,
                min_clearance: f64::INFINITY,
                limits: LimitOutcome::default(),
            },
        })
    }

    /// The options.
    #[must_use]
    pub fn options(&self) -> &ResolverOptions {
        &self.options
    }

    /// The joint limits applied (from the model).
    #[must_use]
    pub fn bounds(&self) -> &JointLimits {
        &self.bounds
    }

    /// Releases every obstacle pair (Table 1 state back to "all d_c > R_o").
    pub fn reset(&mut self) {
        self.activation.reset();
    }

    /// Changes the obstacles the resolver works among (e.g. when the range sensors reveal
    /// one), keeping the Table 1 state of every pair whose obstacle was already there:
    /// `previous[j]` is the index, in the scene used so far, of the new scene's obstacle `j`,
    /// or `None` for an obstacle new to the resolver (its pairs start released). Rebuilding
    /// the resolver instead would release every pair, so an active row would drop out for a
    /// step and its hysteresis would restart. Allocates: call it when the scene changes.
    pub fn set_scene(
        &mut self,
        model: &Model,
        scene: &Scene,
        previous: &[Option<usize>],
    ) -> Result<(), RedundancyError> {
        if previous.len() != scene.obstacles.len() {
            return Err(RedundancyError::DimensionMismatch {
                what: "previous (one entry per obstacle of the new scene)",
                expected: scene.obstacles.len(),
                got: previous.len(),
            });
        }
        if let Some(&bad) = previous.iter().flatten().find(|&&i| i >= self.obstacles) {
            return Err(RedundancyError::SceneMismatch {
                expected: self.obstacles,
                got: bad + 1,
            });
        }
        let capsules = model.capsules.len();
        if capsules * self.obstacles != self.proximity.pairs() {
            return Err(RedundancyError::DimensionMismatch {
                what: "model capsules (the resolver was built for another model)",
                expected: self.proximity.pairs() / self.obstacles.max(1),
                got: capsules,
            });
        }
        let old = std::mem::replace(
            &mut self.activation,
            Activation::new(capsules * scene.obstacles.len()),
        );
        let (old_count, new_count) = (self.obstacles, scene.obstacles.len());
        for c in 0..capsules {
            for (j, i) in previous.iter().enumerate() {
                if let Some(i) = *i
                    && old.is_active(c * old_count + i)
                {
                    self.activation.set(c * new_count + j, true);
                }
            }
        }
        self.obstacles = new_count;
        self.proximity = Proximity::new(capsules, new_count);
        self.candidates = Vec::with_capacity(capsules * new_count);
        Ok(())
    }

    /// [`Resolver::set_scene`] with the correspondence found by identity: an obstacle of
    /// `scene` keeps the state of the first unused obstacle of `previous` with the same name,
    /// shape and pose.
    pub fn set_scene_from(
        &mut self,
        model: &Model,
        previous: &Scene,
        scene: &Scene,
    ) -> Result<(), RedundancyError> {
        let mut used = vec![false; previous.obstacles.len()];
        let map: Vec<Option<usize>> = scene
            .obstacles
            .iter()
            .map(|o| {
                let i = previous.obstacles.iter().enumerate().position(|(i, p)| {
                    !used[i]
                        && p.name == o.name
                        && p.shape == o.shape
                        && p.world_from_obstacle == o.world_from_obstacle
                })?;
                used[i] = true;
                Some(i)
            })
            .collect();
        self.set_scene(model, scene, &map)
    }

    /// The Table 1 activation state, capsule-major.
    #[must_use]
    pub fn activation(&self) -> &Activation {
        &self.activation
    }

    /// The exact (capsule, obstacle) distances the last step computed: every pair that could
    /// be within R_o + h, and those needed for the exact minimum (the others are farther than
    /// both; see the `proximity` notes in the crate README).
    #[must_use]
    pub fn distances(&self) -> &[LinkDistance] {
        self.proximity.distances()
    }

    /// The joint velocity θ̇ of the last step.
    #[must_use]
    pub fn joint_velocity(&self) -> &[f64] {
        self.wdls.solution()
    }

    /// Which joints the last step clamped at a position limit.
    #[must_use]
    pub fn clamped(&self) -> &[bool] {
        self.wdls.clamped()
    }

    /// The outcome of the last step.
    #[must_use]
    pub fn outcome(&self) -> &StepOutcome {
        &self.outcome
    }

    /// One step of length `dt` from `q` towards `target`: θ̇ of eq. 19 with the CLIK command,
    /// the active obstacle rows, joint-limit clamping and velocity scaling. Read θ̇ from
    /// [`Resolver::joint_velocity`]; integrate it with [`JointLimits::integrate`].
    pub fn step(
        &mut self,
        model: &Model,
        scene: &Scene,
        q: &[f64],
        target: &TaskSample,
        dt: f64,
    ) -> Result<&StepOutcome, RedundancyError> {
        if model.nq() != self.bounds.len()
            || model.capsules.len() * self.obstacles != self.proximity.pairs()
        {
            return Err(RedundancyError::DimensionMismatch {
                what: "model joints (the resolver was built for another model)",
                expected: self.bounds.len(),
                got: model.nq(),
            });
        }
        if scene.obstacles.len() != self.obstacles {
            return Err(RedundancyError::SceneMismatch {
                expected: self.obstacles,
                got: scene.obstacles.len(),
            });
        }
        if !target.is_finite() {
            return Err(RedundancyError::InvalidReference {
                problem: "the target sample is not finite".into(),
            });
        }
        let o = self.options;
        jacobian_tip(model, &mut self.data, q)?;
        let error = PoseError::between(&target.pose, &self.data.world_from_tool);
        let jt = &self.data.jacobian_tip;
        let command = Twist::new(
            target.velocity.v + error.position * o.gains.position,
            target.velocity.w + error.orientation * o.gains.orientation,
        );
        self.wdls.clear();
        push_main_task(&mut self.wdls, o.main_task, jt, &command, &self.weights)?;
        let mut min_clearance = f64::INFINITY;
        let (mut active, mut dropped) = (0, 0);
        if self.obstacles > 0 {
            let range = if o.oca.enabled {
                o.oca.surface_of_influence + o.oca.hysteresis
            } else {
                f64::NEG_INFINITY
            };
            min_clearance = self.proximity.update(model, &self.data, scene, range)?;
            self.candidates.clear();
            if o.oca.enabled {
                for pair in 0..self.proximity.pairs() {
                    // An uncomputed pair's bound exceeds R_o + h, so it is released.
                    let d = self.proximity.distance_or_bound(pair);
                    if self.activation.update(pair, d, &o.oca) {
                        self.candidates.push((d, pair));
                    }
                }
            }
            if self.candidates.len() > self.max_rows {
                // Keep the nearest pairs; ties by pair index, so the choice is deterministic.
                self.candidates
                    .sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                dropped = self.candidates.len() - self.max_rows;
                self.candidates.truncate(self.max_rows);
            }
            for &(_, pair) in &self.candidates {
                let Some(&d) = self.proximity.exact(pair) else {
                    continue;
                };
                let target_rate = -o.oca.gain * oca_task_value(&d, &o.oca);
                push_oca_row(
                    &mut self.wdls,
                    model,
                    &mut self.data,
                    &d,
                    target_rate,
                    self.weights.constraint,
                )?;
                active += 1;
            }
        }
        let limits = self
            .wdls
            .solve_bounded(&self.bounds, q, dt, o.limits.into())?;
        self.outcome = StepOutcome {
            error,
            position_error: error.position.length(),
            orientation_error: error.orientation.length(),
            active_constraints: active,
            dropped_constraints: dropped,
            min_clearance,
            limits,
        };
        Ok(&self.outcome)
    }
}
