//! Pose inverse kinematics: damped Gauss–Newton (Levenberg–Marquardt) iterations of the same
//! weighted least squares as eq. 19, with joint-limit clamping, a per-joint step bound, the
//! obstacle rows as a soft penalty inside the surface of influence, and deterministic restarts.
//!
//! Each iteration solves the eq. 19 system with Ẋ_cmd replaced by the whole pose error
//! (a full Newton step) and Ż_d by −Z for every pair inside R_o, with λ² adapted: a step that
//! lowers the merit ½‖e‖²_{W_x} + ½w_z Σ max(0, R_o − d_c)² is taken and λ² relaxed towards
//! its configured value (or raised, if the step had to be cut to its bound); one that does not
//! is refused and λ² raised. The damping is measured in units of each joint's step bound, so
//! heavily damped steps still move the prismatic joints. The joint-position limits clamp each
//! step (dt = 1); the step bound plays the part of the velocity limit. Restarts
//! begin at the points of a Roberts R_n low-discrepancy sequence mapped into the joint
//! ranges, so the solver is deterministic and needs no random numbers.
//!
//! A result is reported `Converged` only after an independent check: a fresh
//! `tool_pose` residual within both tolerances, every joint within its limits exactly, and
//! the clearance recomputed from the scene at least `min_clearance`.

use crate::error::RedundancyError;
use crate::oca::{OcaOptions, push_oca_row};
use crate::task::{MainTask, PoseError, push_main_task};
use crate::wdls::{JointLimits, LimitPolicy, MAX_SYSTEM, Wdls};
use crate::weights::{REVOLUTE_METRIC, SiWeights, WdlsWeights};
use modex_kinematics::scene::{LinkDistance, Scene, link_obstacle_distances};
use modex_kinematics::{Data, JointKind, Model, forward_kinematics, jacobian_tip, tool_pose};
use modex_lie::{Se3, Twist, so3};
use serde::{Deserialize, Serialize};

/// How a pose IK ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum IkStatus {
    /// Both residuals within tolerance, re-verified independently.
    Converged,
    /// The iteration budget of every attempt ran out while the residual was still falling.
    MaxIterations,
    /// The residual stopped falling with no joint at a position limit (a local minimum of
    /// the residual, or a singular direction).
    Stalled,
    /// The target position is farther from the base than the chain can reach.
    Unreachable,
    /// The residual stopped falling with at least one joint at a position limit.
    JointLimit,
}

/// Options of [`PoseIk`] (SPEC §2.6 weights; `Default` gives them).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct IkOptions {
    /// Pose (6 residuals) or position only (3).
    pub main_task: MainTask,
    /// Tip-position tolerance (m). Default 1e-6.
    pub position_tolerance: f64,
    /// Orientation tolerance (rad), ignored for `MainTask::Position`. Default 1e-6.
    pub orientation_tolerance: f64,
    /// Iterations per attempt. Default 100.
    pub max_iterations: usize,
    /// Attempts after the first, from deterministic spread-out configurations. Default 8.
    pub restarts: usize,
    /// Weights of eq. 19 (mm/rad); `damping_mm2` is the smallest λ² the iteration uses,
    /// applied in the step-bound metric (equal to the resolver's for revolute joints at the
    /// default 0.5 rad bound).
    pub weights: WdlsWeights,
    /// Largest change of a revolute joint in one iteration (rad). Default 0.5.
    pub max_step_revolute: f64,
    /// Largest change of a prismatic joint in one iteration (m). Default 0.01.
    pub max_step_prismatic: f64,
    /// Obstacle rows (R_o; `gain` is not used: the IK corrects Z fully each iteration).
    pub oca: OcaOptions,
    /// Smallest link–obstacle clearance (m) a converged solution must keep. Default 0.
    pub min_clearance: f64,
}

impl Default for IkOptions {
    fn default() -> Self {
        Self {
            main_task: MainTask::Pose,
            position_tolerance: 1e-6,
            orientation_tolerance: 1e-6,
            max_iterations: 100,
            restarts: 8,
            weights: WdlsWeights::default(),
            max_step_revolute: 0.5,
            max_step_prismatic: 0.01,
            oca: OcaOptions::default(),
            min_clearance: 0.0,
        }
    }
}

impl IkOptions {
    fn validate(&self) -> Result<(), RedundancyError> {
        let checks = [
            ("position_tolerance", self.position_tolerance),
            ("orientation_tolerance", self.orientation_tolerance),
            ("max_step_revolute", self.max_step_revolute),
            ("max_step_prismatic", self.max_step_prismatic),
        ];
        for (field, value) in checks {
            if !(value.is_finite() && value > 0.0) {
                return Err(RedundancyError::InvalidOption {
                    field,
                    value,
                    allowed: "finite and > 0",
                });
            }
        }
        if !self.min_clearance.is_finite() {
            return Err(RedundancyError::InvalidOption {
                field: "min_clearance",
                value: self.min_clearance,
                allowed: "finite (m)",
            });
        }
        if self.max_iterations == 0 {
            return Err(RedundancyError::InvalidOption {
                field: "max_iterations",
                value: 0.0,
                allowed: "≥ 1",
            });
        }
        self.oca.validate()
    }
}

/// The result of one pose IK.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct IkReport {
    /// The best configuration found (continuous joints wrapped into [−π, π)).
    pub q: Vec<f64>,
    /// How it ended.
    pub status: IkStatus,
    /// Iterations over all attempts.
    pub iterations: usize,
    /// Attempts made (1 + restarts used).
    pub attempts: usize,
    /// ‖p_target − p_t(q)‖ from a fresh `tool_pose` (m).
    pub position_error: f64,
    /// Geodesic angle between the target and the reached orientation (rad).
    pub orientation_error: f64,
    /// Smallest link–obstacle clearance at q (m; +∞ without obstacles).
    pub min_clearance: f64,
    /// (capsule, obstacle) pairs inside the surface of influence at q.
    pub active_constraints: usize,
}

/// Residuals and merit of one configuration.
#[derive(Clone, Copy, Debug)]
struct Evaluation {
    error: PoseError,
    merit: f64,
}

/// The pose IK solver: options and every buffer, sized at creation.
#[derive(Clone, Debug)]
pub struct PoseIk {
    options: IkOptions,
    weights: SiWeights,
    limits: JointLimits,
    step_bounds: JointLimits,
    wdls: Wdls,
    data: Data,
    verify_data: Data,
    distances: Vec<LinkDistance>,
    distances_try: Vec<LinkDistance>,
    q: Vec<f64>,
    q_try: Vec<f64>,
    q_best: Vec<f64>,
    starts: Vec<f64>,
    reach: f64,
    max_rows: usize,
}

/// Points k = 1, 2, … of the Roberts R_n sequence u_k = frac(½ + k α), α_i = φ_n^{−(i+1)}
/// with φ_n the positive root of x^{n+1} = x + 1, mapped into the joint ranges as
/// `Model::configuration_from_unit` does (continuous joints onto [−π, π)).
fn restart_configurations(model: &Model, count: usize) -> Vec<f64> {
    let n = model.nq();
    let mut phi: f64 = 2.0;
    for _ in 0..64 {
        phi = (1.0 + phi).powf(1.0 / (n as f64 + 1.0));
    }
    let alpha: Vec<f64> = (0..n).map(|i| phi.powi(-(i as i32 + 1))).collect();
    let mut out = Vec::with_capacity(count * n);
    for k in 1..=count {
        let u: Vec<f64> = alpha.iter().map(|a| (0.5 + k as f64 * a).fract()).collect();
        out.extend(model.configuration_from_unit(&u));
    }
    out
}

fn wrap_continuous(model: &Model, q: &mut [f64]) {
    use std::f64::consts::{PI, TAU};
    for (x, j) in q.iter_mut().zip(&model.joints) {
        if j.limits.is_continuous() {
            *x = (*x + PI).rem_euclid(TAU) - PI;
        }
    }
}

/// λ² grows by this factor after an accepted step that had to be cut to its bound.
const TRUNCATED_FACTOR: f64 = 2.0;

impl PoseIk {
    /// A solver for `model`.
    pub fn new(model: &Model, options: IkOptions) -> Result<Self, RedundancyError> {
        options.validate()?;
        let weights = options.weights.to_si()?;
        let n = model.nq();
        let task_rows = options.main_task.rows();
        let max_rows = options.oca.max_rows.min(MAX_SYSTEM - task_rows);
        let mut wdls = Wdls::new(n, task_rows + max_rows)?;
        let limits = JointLimits::from_model(model);
        let mut step_bounds = limits.clone();
        for (r, j) in step_bounds.rate.iter_mut().zip(&model.joints) {
            *r = match j.motion.kind() {
                JointKind::Revolute => options.max_step_revolute,
                JointKind::Prismatic => options.max_step_prismatic,
            };
        }
        // The damping is measured in units of each joint's step bound, N_j ∝ 1/Δq_max,j²
        // (scaled so that revolute joints keep the resolver's N = 10⁻⁶ m² at the default
        // 0.5 rad bound): a damped, gradient-like step then moves every joint in proportion
        // to its bound, where the mm/rad metric would all but freeze the prismatic joints.
        let reference = REVOLUTE_METRIC.sqrt() * 0.5;
        let metric: Vec<f64> = step_bounds
            .rate
            .iter()
            .map(|r| (reference / r).powi(2))
            .collect();
        wdls.set_metric(&metric)?;
        Ok(Self {
            options,
            weights,
            limits,
            step_bounds,
            wdls,
            data: model.create_data(),
            verify_data: model.create_data(),
            distances: Vec::new(),
            distances_try: Vec::new(),
            q: vec![0.0; n],
            q_try: vec![0.0; n],
            q_best: vec![0.0; n],
            starts: restart_configurations(model, options.restarts),
            reach: model.reach_bound(),
            max_rows,
        })
    }

    /// The options.
    #[must_use]
    pub fn options(&self) -> &IkOptions {
        &self.options
    }

    /// Solves for a configuration whose tool pose is `target` (world_from_tool), starting at
    /// `q_init` (projected into the joint limits), among the obstacles of `scene`.
    pub fn solve(
        &mut self,
        model: &Model,
        scene: &Scene,
        target: &Se3,
        q_init: &[f64],
    ) -> Result<IkReport, RedundancyError> {
        model.check_joint_vector("q_init", q_init)?;
        if q_init.len() != self.q.len() {
            return Err(RedundancyError::DimensionMismatch {
                what: "q_init (model differs from the one the solver was built for)",
                expected: self.q.len(),
                got: q_init.len(),
            });
        }
        check_target(target)?;
        let unreachable =
            (target.translation - model.world_from_base.translation).length() > self.reach;
        let attempts = if unreachable {
            1
        } else {
            1 + self.options.restarts
        };
        let mut best_merit = f64::INFINITY;
        let mut best_status = IkStatus::MaxIterations;
        let mut iterations = 0;
        let mut used = 0;
        for attempt in 0..attempts {
            used += 1;
            let n = self.q.len();
            if attempt == 0 {
                self.q.copy_from_slice(q_init);
            } else {
                self.q
                    .copy_from_slice(&self.starts[(attempt - 1) * n..attempt * n]);
            }
            for (j, x) in self.q.iter_mut().enumerate() {
                *x = x.clamp(self.limits.lower[j], self.limits.upper[j]);
            }
            let (status, merit, its) = self.attempt(model, scene, target)?;
            iterations += its;
            if status == IkStatus::Converged {
                return self.report(model, scene, target, status, iterations, used);
            }
            if merit < best_merit {
                best_merit = merit;
                best_status = status;
                self.q_best.copy_from_slice(&self.q);
            }
        }
        self.q.copy_from_slice(&self.q_best);
        let status = if unreachable {
            IkStatus::Unreachable
        } else {
            best_status
        };
        self.report(model, scene, target, status, iterations, used)
    }

    /// One damped Gauss–Newton descent from `self.q`; leaves its end point in `self.q`.
    fn attempt(
        &mut self,
        model: &Model,
        scene: &Scene,
        target: &Se3,
    ) -> Result<(IkStatus, f64, usize), RedundancyError> {
        let o = self.options;
        let base_damping = self.weights.damping.max(1e-9);
        let mut damping = base_damping;
        let mut current = self.evaluate(model, scene, target, false)?;
        let max_damping = 1e12 * base_damping;
        let (mut stalls, mut refusals) = (0, 0);
        for it in 0..o.max_iterations {
            if self.within_tolerance(&current) {
                wrap_continuous(model, &mut self.q);
                let verified = self.verify(model, scene, target)?;
                return Ok((
                    if verified {
                        IkStatus::Converged
                    } else {
                        IkStatus::Stalled
                    },
                    current.merit,
                    it,
                ));
            }
            let jt = jacobian_tip(model, &mut self.data, &self.q)?;
            self.wdls.clear();
            let e = current.error;
            push_main_task(
                &mut self.wdls,
                o.main_task,
                jt,
                &Twist::new(e.position, e.orientation),
                &self.weights,
            )?;
            if o.oca.enabled {
                let mut rows = 0;
                for d in &self.distances {
                    let z = o.oca.surface_of_influence - d.distance;
                    if z > 0.0 && rows < self.max_rows {
                        push_oca_row(
                            &mut self.wdls,
                            model,
                            &mut self.data,
                            d,
                            -z,
                            self.weights.constraint,
                        )?;
                        rows += 1;
                    }
                }
            }
            self.wdls.set_damping(damping)?;
            let limits =
                self.wdls
                    .solve_bounded(&self.step_bounds, &self.q, 1.0, LimitPolicy::default())?;
            self.step_bounds
                .integrate(&self.q, self.wdls.solution(), 1.0, &mut self.q_try)?;
            let trial = self.evaluate(model, scene, target, true)?;
            if trial.merit < current.merit {
                let gain = current.merit - trial.merit;
                std::mem::swap(&mut self.q, &mut self.q_try);
                std::mem::swap(&mut self.distances, &mut self.distances_try);
                stalls = if gain <= 1e-10 * current.merit {
                    stalls + 1
                } else {
                    0
                };
                current = trial;
                refusals = 0;
                damping = if limits.velocity_scale > 1.0 {
                    // The step was cut to its bound: the linear model is not trusted that
                    // far, so damp more (a trust-region-like shortening of the raw step).
                    (damping * TRUNCATED_FACTOR).min(max_damping)
                } else {
                    (damping * 0.25).max(base_damping)
                };
            } else {
                // Refused: a shorter, more gradient-like step next.
                damping = (damping * 8.0).min(max_damping);
                refusals += 1;
            }
            // No progress: six accepted steps in a row that barely lower the merit, or
            // fourteen refusals in a row (λ² grown by 8¹⁴ ≈ 4·10¹²).
            if stalls >= 6 || refusals >= 14 {
                return Ok((self.stopped_status(), current.merit, it + 1));
            }
        }
        if self.within_tolerance(&current) {
            wrap_continuous(model, &mut self.q);
            if self.verify(model, scene, target)? {
                return Ok((IkStatus::Converged, current.merit, o.max_iterations));
            }
        }
        Ok((IkStatus::MaxIterations, current.merit, o.max_iterations))
    }

    fn stopped_status(&self) -> IkStatus {
        let at_limit = self.q.iter().enumerate().any(|(j, &x)| {
            let (lo, hi) = (self.limits.lower[j], self.limits.upper[j]);
            (lo.is_finite() && x - lo <= 1e-9) || (hi.is_finite() && hi - x <= 1e-9)
        });
        if at_limit {
            IkStatus::JointLimit
        } else {
            IkStatus::Stalled
        }
    }

    fn within_tolerance(&self, e: &Evaluation) -> bool {
        e.error.position.length() <= self.options.position_tolerance
            && (self.options.main_task == MainTask::Position
                || e.error.orientation.length() <= self.options.orientation_tolerance)
    }

    /// Residual and merit at `self.q` (or `self.q_try`), with the distances into the matching
    /// buffer.
    fn evaluate(
        &mut self,
        model: &Model,
        scene: &Scene,
        target: &Se3,
        trial: bool,
    ) -> Result<Evaluation, RedundancyError> {
        let (q, dist) = if trial {
            (&self.q_try, &mut self.distances_try)
        } else {
            (&self.q, &mut self.distances)
        };
        let tool = *forward_kinematics(model, &mut self.data, q)?;
        let error = PoseError::between(target, &tool);
        let w = &self.weights;
        let mut merit = w.position * error.position.length_squared();
        if self.options.main_task == MainTask::Pose {
            merit += w.orientation * error.orientation.length_squared();
        }
        dist.clear();
        if !scene.obstacles.is_empty() {
            link_obstacle_distances(model, &self.data, scene, dist)?;
            if self.options.oca.enabled {
                for d in dist.iter() {
                    let z = self.options.oca.surface_of_influence - d.distance;
                    if z > 0.0 {
                        merit += w.constraint * z * z;
                    }
                }
            }
        }
        Ok(Evaluation {
            error,
            merit: 0.5 * merit,
        })
    }

    /// The independent check of a candidate `self.q`: a fresh `tool_pose` residual, strict
    /// limits, and the clearance recomputed from the scene.
    fn verify(
        &mut self,
        model: &Model,
        scene: &Scene,
        target: &Se3,
    ) -> Result<bool, RedundancyError> {
        let (p, r, clearance, _) = self.measure(model, scene, target)?;
        let o = &self.options;
        Ok(self.q.iter().all(|x| x.is_finite())
            && self.limits.contains(&self.q)
            && p <= o.position_tolerance
            && (o.main_task == MainTask::Position || r <= o.orientation_tolerance)
            && clearance >= o.min_clearance)
    }

    /// (position error, orientation error, min clearance, pairs inside R_o) at `self.q`, from
    /// fresh buffers.
    fn measure(
        &mut self,
        model: &Model,
        scene: &Scene,
        target: &Se3,
    ) -> Result<(f64, f64, f64, usize), RedundancyError> {
        let pose = tool_pose(model, &self.q)?;
        let p = (pose.translation - target.translation).length();
        let r = so3::angle_between(pose.rotation, target.rotation);
        let mut clearance = f64::INFINITY;
        let mut inside = 0;
        if !scene.obstacles.is_empty() {
            forward_kinematics(model, &mut self.verify_data, &self.q)?;
            link_obstacle_distances(model, &self.verify_data, scene, &mut self.distances_try)?;
            for d in &self.distances_try {
                clearance = clearance.min(d.distance);
                inside += usize::from(d.distance < self.options.oca.surface_of_influence);
            }
        }
        Ok((p, r, clearance, inside))
    }

    fn report(
        &mut self,
        model: &Model,
        scene: &Scene,
        target: &Se3,
        status: IkStatus,
        iterations: usize,
        attempts: usize,
    ) -> Result<IkReport, RedundancyError> {
        wrap_continuous(model, &mut self.q);
        let (position_error, orientation_error, min_clearance, active_constraints) =
            self.measure(model, scene, target)?;
        Ok(IkReport {
            q: self.q.clone(),
            status,
            iterations,
            attempts,
            position_error,
            orientation_error,
            min_clearance,
            active_constraints,
        })
    }
}

fn check_target(target: &Se3) -> Result<(), RedundancyError> {
    if !target.is_finite() {
        return Err(RedundancyError::InvalidTarget {
            problem: format!("the target pose is not finite: {target:?}"),
        });
    }
    let r = target.rotation;
    let e = (r.transpose() * r - glam::DMat3::IDENTITY)
        .to_cols_array()
        .iter()
        .fold(0.0_f64, |m, x| m.max(x.abs()));
    if e > 1e-9 || r.determinant() <= 0.0 {
        return Err(RedundancyError::InvalidTarget {
            problem: format!(
                "the target rotation is not orthonormal (max |RᵀR − I| = {e:e}, allowed 1e-9)"
            ),
        });
    }
    Ok(())
}
