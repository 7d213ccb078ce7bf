//! The velocity-level entry point: a timed task-space reference resolved into joint
//! references q(t), q̇(t), q̈(t) at a fixed rate, with a per-step record.

use crate::error::RedundancyError;
use crate::resolver::{Resolver, ResolverOptions};
use crate::task_reference::TaskReference;
use modex_kinematics::Model;
use modex_kinematics::scene::Scene;
use serde::Serialize;

/// What happened at one sample of a resolved trajectory.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct StepRecord {
    /// t_k = k·dt (s).
    pub t: f64,
    /// Main-task position error ‖p_d(t_k) − p_t(q_k)‖ (m).
    pub position_error: f64,
    /// Main-task orientation error ‖log(R_d(t_k) R(q_k)ᵀ)‖ (rad).
    pub orientation_error: f64,
    /// Obstacle rows active in this step's system.
    pub active_constraints: usize,
    /// Smallest link–obstacle critical distance at q_k (m; +∞ without obstacles).
    pub min_clearance: f64,
    /// Joints clamped at a position limit this step.
    pub clamped_joints: usize,
    /// Factor the joint velocities were divided by to respect q̇_max (≥ 1).
    pub velocity_scale: f64,
}

/// Joint references sampled at t_k = k·dt, k = 0..=N (row k of each array holds the n joint
/// values at t_k).
///
/// q̇_k is the resolved rate at (q_k, t_k) and q_{k+1} = q_k + q̇_k dt (explicit Euler,
/// projected onto the joint limits), so q is exactly the integral of the piecewise-constant
/// q̇. q̈_k is the central difference (q̇_{k+1} − q̇_{k−1})/(2 dt), one-sided at both ends
/// (zero for a single sample).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct JointTrajectory {
    /// The sample period dt (s).
    pub dt: f64,
    /// Joints per row n.
    pub joints: usize,
    /// q_k, row-major ((N + 1) × n).
    pub q: Vec<f64>,
    /// q̇_k, row-major.
    pub qd: Vec<f64>,
    /// q̈_k, row-major.
    pub qdd: Vec<f64>,
    /// One record per sample.
    pub records: Vec<StepRecord>,
}

impl JointTrajectory {
    /// Number of samples N + 1.
    #[must_use]
    pub fn len(&self) -> usize {
        self.records.len()
    }

    /// Whether there are no samples (never, for a trajectory from [`resolve`]).
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.records.is_empty()
    }

    /// q at sample k.
    #[must_use]
    pub fn q_at(&self, k: usize) -> &[f64] {
        &self.q[k * self.joints..(k + 1) * self.joints]
    }

    /// q̇ at sample k.
    #[must_use]
    pub fn qd_at(&self, k: usize) -> &[f64] {
        &self.qd[k * self.joints..(k + 1) * self.joints]
    }

    /// q̈ at sample k.
    #[must_use]
    pub fn qdd_at(&self, k: usize) -> &[f64] {
        &self.qdd[k * self.joints..(k + 1) * self.joints]
    }

    /// The smallest link–obstacle clearance over the whole motion (m).
    #[must_use]
    pub fn min_clearance(&self) -> f64 {
        self.records
            .iter()
            .map(|r| r.min_clearance)
            .fold(f64::INFINITY, f64::min)
    }
}

/// Resolves `reference` on [0, T] at the period `dt` from the start configuration `q0`
/// (within the joint limits): N = round(T/dt) steps of [`Resolver::step`], the Table 1 state
/// carried from step to step.
pub fn resolve(
    model: &Model,
    scene: &Scene,
    reference: &dyn TaskReference,
    q0: &[f64],
    dt: f64,
    options: ResolverOptions,
) -> Result<JointTrajectory, RedundancyError> {
    model.check_joint_vector("q0", q0)?;
    for (index, (j, &value)) in model.joints.iter().zip(q0).enumerate() {
        if !j.limits.contains(value) {
            return Err(RedundancyError::OutOfLimits {
                what: "q0",
                index,
                value,
                lower: j.limits.lower,
                upper: j.limits.upper,
            });
        }
    }
    if !(dt.is_finite() && dt > 0.0) {
        return Err(RedundancyError::InvalidOption {
            field: "dt",
            value: dt,
            allowed: "finite and > 0 s",
        });
    }
    let duration = reference.duration();
    if !(duration.is_finite() && duration >= 0.0) {
        return Err(RedundancyError::InvalidReference {
            problem: format!("duration {duration} s is not finite and ≥ 0"),
        });
    }
    let steps = (duration / dt).round() as usize;
    let n = model.nq();
    let mut resolver = Resolver::new(model, scene, options)?;
    let mut out = JointTrajectory {
        dt,
        joints: n,
        q: Vec::with_capacity((steps + 1) * n),
        qd: Vec::with_capacity((steps + 1) * n),
        qdd: vec![0.0; (steps + 1) * n],
        records: Vec::with_capacity(steps + 1),
    };
    let mut q = q0.to_vec();
    let mut q_next = vec![0.0; n];
    for k in 0..=steps {
        let t = k as f64 * dt;
        let sample = reference.sample(t);
        sample.validate()?;
        let s = *resolver.step(model, scene, &q, &sample, dt)?;
        out.records.push(StepRecord {
            t,
            position_error: s.position_error,
            orientation_error: s.orientation_error,
            active_constraints: s.active_constraints,
            min_clearance: s.min_clearance,
            clamped_joints: s.limits.clamped,
            velocity_scale: s.limits.velocity_scale,
        });
        out.q.extend_from_slice(&q);
        out.qd.extend_from_slice(resolver.joint_velocity());
        if k < steps {
            resolver
                .bounds()
                .integrate(&q, resolver.joint_velocity(), dt, &mut q_next)?;
            std::mem::swap(&mut q, &mut q_next);
        }
    }
    for k in 0..=steps {
        if let Some((a, b, span)) = acceleration_stencil(k, steps) {
            let h = span as f64 * dt;
            for j in 0..n {
                out.qdd[k * n + j] = (out.qd[b * n + j] - out.qd[a * n + j]) / h;
            }
        }
    }
    Ok(out)
}

/// Which rate samples q̈_k differences, for samples 0..=last (SPEC E9: central differences,
/// one-sided at both ends): `(a, b, span)` with q̈_k = (q̇_b − q̇_a)/(span·dt), or `None` for
/// a single sample (q̈ = 0). The one home of this rule: [`resolve`] and the mission loop of
/// `modex-sim` both use it.
#[must_use]
pub fn acceleration_stencil(k: usize, last: usize) -> Option<(usize, usize, u32)> {
    match (k, last) {
        (_, 0) => None,
        (0, _) => Some((0, 1, 1)),
        (k, last) if k >= last => Some((last - 1, last, 1)),
        (k, _) => Some((k - 1, k + 1, 2)),
    }
}
