//! A planned path as a timed reference (t, p, R, ṗ, ω, p̈) for the redundancy resolver.
//!
//! The planner's polyline (one point per 1 ms step, chattering near obstacles) is resampled at
//! uniform arc length, smoothed by binomial passes, and approximated by a uniform cubic
//! B-spline p(u) whose end control points are reflected (Q₀ = 2P₀ − P₁), so the curve starts at
//! P₀ and ends at P_N exactly. The parameter u(t) follows a bang–coast–bang profile per knot
//! span (constant ü in each span, the trapezoid of a point mass along the path) computed by one
//! forward and one backward pass, like time-optimal path parametrisation for a point mass. The
//! limits hold exactly, not just at samples: on each span the B-spline derivatives lie in the
//! convex hull of their control points, so ‖p′‖ ≤ V_j and ‖p″‖ ≤ A_j, and with u̇² linear in u
//! the span's end nodes bound everything in between; requiring A_j u̇² ≤ a_max/2 and
//! V_j |ü| ≤ a_max/2 gives ‖p̈‖ = ‖p″u̇² + p′ü‖ ≤ a_max.
//!
//! The orientation is the geodesic R(u) = R₀ exp(λ(u) log(R₀ᵀR_g)), λ the SPEC §2.8 progress
//! evaluated at the resampled points and splined like the position (monotone control points
//! give a monotone λ), so ω = R₀ log(R₀ᵀR_g)^∨ λ′ u̇.

use crate::apf::{Plan, PlanStatus};
use crate::error::PlannerError;
use glam::{DMat3, DVec3};
use modex_kinematics::task_reference::{TaskReference, TaskSample};
use modex_lie::so3;
use modex_lie::{Se3, Twist};
use serde::{Deserialize, Serialize};

/// Limits and smoothing of the time parametrisation, SI units.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TimingOptions {
    /// Speed bound ‖ṗ‖ ≤ v_max (m/s).
    pub v_max: f64,
    /// Acceleration bound ‖p̈‖ ≤ a_max (m/s²).
    pub a_max: f64,
    /// Angular-rate bound ‖ω‖ ≤ ω_max (rad/s).
    pub omega_max: f64,
    /// Arc-length spacing of the resampled path, one B-spline span each (m).
    pub spacing: f64,
    /// Binomial smoothing passes (p_i ← (p_{i−1} + 2p_i + p_{i+1})/4, ends fixed).
    pub smoothing_passes: usize,
}

impl Default for TimingOptions {
    /// 50 mm/s, 0.2 m/s², 0.5 rad/s, 0.5 mm spacing, 4 passes: slow enough for the 7-DOF
    /// defaults' 30 mm/s prismatic and π/2 rad/s revolute limits (SPEC §1.4), an assumption.
    fn default() -> Self {
        Self {
            v_max: 0.05,
            a_max: 0.2,
            omega_max: 0.5,
            spacing: 0.5e-3,
            smoothing_passes: 4,
        }
    }
}

impl TimingOptions {
    /// Checks every value; the error names the field, its value and the allowed range.
    pub fn validate(&self) -> Result<(), PlannerError> {
        for (name, value, allowed) in [
            ("TimingOptions::v_max", self.v_max, "finite and > 0 m/s"),
            ("TimingOptions::a_max", self.a_max, "finite and > 0 m/s²"),
            (
                "TimingOptions::omega_max",
                self.omega_max,
                "finite and > 0 rad/s",
            ),
            ("TimingOptions::spacing", self.spacing, "finite and > 0 m"),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(PlannerError::InvalidParameter {
                    name,
                    value,
                    allowed,
                });
            }
        }
        Ok(())
    }
}

/// One sample of the reference, what the redundancy resolver consumes. World frame, SI.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReferenceSample {
    /// Time t (s).
    pub time: f64,
    /// Desired tool position p_d (m).
    pub position: DVec3,
    /// Desired tool orientation R_d (world from tool).
    pub rotation: DMat3,
    /// Desired tool velocity ṗ_d (m/s).
    pub velocity: DVec3,
    /// Desired angular velocity ω_d (rad/s, world axes): Ṙ_d R_dᵀ = ω̂_d.
    pub angular_velocity: DVec3,
    /// Desired tool acceleration p̈_d (m/s²).
    pub acceleration: DVec3,
}

impl ReferenceSample {
    /// What the redundancy resolver tracks: the pose (p_d, R_d) and the velocity (ṗ_d, ω_d).
    /// The one conversion from a planner sample to a resolver target.
    #[must_use]
    pub fn task_sample(&self) -> TaskSample {
        TaskSample {
            pose: Se3::from_rotation_translation(self.rotation, self.position),
            velocity: Twist::new(self.velocity, self.angular_velocity),
        }
    }
}

impl TaskReference for Reference {
    /// The end time: the reference is defined on [0, T] (the start sample before its start,
    /// at rest at its end point after T).
    fn duration(&self) -> f64 {
        self.end_time()
    }

    fn sample(&self, t: f64) -> TaskSample {
        Reference::sample(self, t).task_sample()
    }
}

/// A smoothed, velocity- and acceleration-bounded reference along a path. Sampling does not
/// allocate.
#[derive(Clone, Debug, PartialEq)]
pub struct Reference {
    /// B-spline control points Q_0 … Q_{N+2} (m).
    control: Vec<DVec3>,
    /// Progress control points (same indexing).
    progress: Vec<f64>,
    /// u̇² at the span boundaries u = 0 … N.
    rate_squared: Vec<f64>,
    /// Time at the span boundaries (s), starting at the start time.
    node_time: Vec<f64>,
    start_rotation: DMat3,
    rotation_to_goal: DVec3,
    max_deviation: f64,
}

/// Points at uniform arc length along a polyline (ends kept), at most `spacing` apart.
fn resample(points: &[DVec3], spacing: f64) -> Vec<DVec3> {
    let length: f64 = points.windows(2).map(|w| (w[1] - w[0]).length()).sum();
    // At least two spans: a rest-to-rest profile over one span would have zero speed at
    // both of its ends and never finish.
    let n = ((length / spacing).ceil() as usize).max(2);
    let step = length / n as f64;
    let mut out = Vec::with_capacity(n + 1);
    out.push(points[0]);
    let mut seg = 0;
    let mut walked = 0.0; // arc length at the start of segment `seg`
    for i in 1..n {
        let target = step * i as f64;
        while seg + 1 < points.len() - 1
            && walked + (points[seg + 1] - points[seg]).length() < target
        {
            walked += (points[seg + 1] - points[seg]).length();
            seg += 1;
        }
        let d = points[seg + 1] - points[seg];
        let l = d.length();
        let f = if l > 0.0 {
            ((target - walked) / l).clamp(0.0, 1.0)
        } else {
            0.0
        };
        out.push(points[seg] + d * f);
    }
    out.push(points[points.len() - 1]);
    out
}

/// Cubic B-spline basis on a span at local parameter s ∈ [0, 1]: values, first and second
/// derivatives.
fn basis(s: f64) -> ([f64; 4], [f64; 4], [f64; 4]) {
    let (s2, s3, m) = (s * s, s * s * s, 1.0 - s);
    (
        [
            m * m * m / 6.0,
            (3.0 * s3 - 6.0 * s2 + 4.0) / 6.0,
            (-3.0 * s3 + 3.0 * s2 + 3.0 * s + 1.0) / 6.0,
            s3 / 6.0,
        ],
        [
            -0.5 * m * m,
            0.5 * (3.0 * s2 - 4.0 * s),
            0.5 * (-3.0 * s2 + 2.0 * s + 1.0),
            0.5 * s2,
        ],
        [m, 3.0 * s - 2.0, 1.0 - 3.0 * s, s],
    )
}

/// Control points with reflected ends, so the cubic B-spline interpolates both end points.
fn reflected<T>(points: &[T]) -> Vec<T>
where
    T: Copy + std::ops::Mul<f64, Output = T> + std::ops::Sub<Output = T>,
{
    let n = points.len() - 1;
    let mut q = Vec::with_capacity(n + 3);
    q.push(points[0] * 2.0 - points[1]);
    q.extend_from_slice(points);
    q.push(points[n] * 2.0 - points[n - 1]);
    q
}

impl Reference {
    /// The reference along `points` (the planner's positions, first = start), starting at
    /// `start_time` with speed `start_speed` along the path (clamped to what the limits and
    /// the path length allow), ending at rest at the last point. The orientation goes from
    /// `start_rotation` towards `goal_rotation` with progress measured towards `goal`;
    /// pass the goal itself as the last point to end exactly at the goal pose.
    pub fn along(
        points: &[DVec3],
        start_rotation: DMat3,
        goal: DVec3,
        goal_rotation: DMat3,
        start_time: f64,
        start_speed: f64,
        timing: &TimingOptions,
    ) -> Result<Self, PlannerError> {
        timing.validate()?;
        if !(start_speed.is_finite() && start_speed >= 0.0) {
            return Err(PlannerError::InvalidParameter {
                name: "start_speed",
                value: start_speed,
                allowed: "finite and ≥ 0 m/s",
            });
        }
        if !start_time.is_finite() {
            return Err(PlannerError::InvalidParameter {
                name: "start_time",
                value: start_time,
                allowed: "finite (s)",
            });
        }
        if let Some(&value) = points
            .iter()
            .flat_map(|p| p.to_array())
            .find(|x| !x.is_finite())
            .as_ref()
        {
            return Err(PlannerError::InvalidParameter {
                name: "path point coordinate",
                value,
                allowed: "finite (m)",
            });
        }
        let Some(&first) = points.first() else {
            return Err(PlannerError::InvalidParameter {
                name: "path length (points)",
                value: 0.0,
                allowed: "at least 1 point",
            });
        };
        let rotation_to_goal = so3::log(start_rotation.transpose() * goal_rotation);
        let length: f64 = points.windows(2).map(|w| (w[1] - w[0]).length()).sum();
        if length < 1e-12 {
            // Nothing to move along: a constant reference at the start pose.
            return Ok(Self {
                control: vec![first; 4],
                progress: vec![0.0; 4],
                rate_squared: vec![0.0, 0.0],
                node_time: vec![start_time, start_time],
                start_rotation,
                rotation_to_goal,
                max_deviation: 0.0,
            });
        }
        let raw = resample(points, timing.spacing);
        let mut smooth = raw.clone();
        let mut next = smooth.clone();
        for _ in 0..timing.smoothing_passes {
            for i in 1..smooth.len() - 1 {
                next[i] = (smooth[i - 1] + smooth[i] * 2.0 + smooth[i + 1]) * 0.25;
            }
            std::mem::swap(&mut smooth, &mut next);
        }
        let d0 = (goal - first).length();
        let mut lambda = Vec::with_capacity(smooth.len());
        let mut best: f64 = 0.0;
        for p in &smooth {
            let l = if d0 > 0.0 {
                (1.0 - (goal - *p).length() / d0).clamp(0.0, 1.0)
            } else {
                1.0
            };
            best = best.max(l);
            lambda.push(best);
        }
        let control = reflected(&smooth);
        let progress = reflected(&lambda);
        let n = smooth.len() - 1;
        // Per-span bounds from the convex-hull property of the derivative splines.
        let d: Vec<DVec3> = control.windows(2).map(|w| w[1] - w[0]).collect();
        let e: Vec<DVec3> = d.windows(2).map(|w| w[1] - w[0]).collect();
        let dl: Vec<f64> = progress.windows(2).map(|w| (w[1] - w[0]).abs()).collect();
        let angle = rotation_to_goal.length();
        let mut span_v = Vec::with_capacity(n);
        let mut span_cap = Vec::with_capacity(n);
        for j in 0..n {
            let v = d[j].length().max(d[j + 1].length()).max(d[j + 2].length());
            let a = e[j].length().max(e[j + 1].length());
            let l = dl[j].max(dl[j + 1]).max(dl[j + 2]);
            let mut cap = (timing.v_max / v).powi(2);
            if a > 0.0 {
                cap = cap.min(0.5 * timing.a_max / a);
            }
            if angle * l > 0.0 {
                cap = cap.min((timing.omega_max / (angle * l)).powi(2));
            }
            span_v.push(v);
            span_cap.push(cap);
        }
        let mut x = vec![0.0; n + 1];
        let node_cap = |i: usize| -> f64 {
            let left = if i > 0 {
                span_cap[i - 1]
            } else {
                f64::INFINITY
            };
            let right = if i < n { span_cap[i] } else { f64::INFINITY };
            left.min(right)
        };
        let start_tangent = (control[2] - control[0]).length() * 0.5;
        x[0] = node_cap(0).min((start_speed / start_tangent).powi(2));
        for j in 0..n {
            x[j + 1] = node_cap(j + 1).min(x[j] + timing.a_max / span_v[j]);
        }
        x[n] = 0.0;
        for j in (0..n).rev() {
            x[j] = x[j].min(x[j + 1] + timing.a_max / span_v[j]);
        }
        let mut node_time = Vec::with_capacity(n + 1);
        node_time.push(start_time);
        for j in 0..n {
            let dt = 2.0 / (x[j].sqrt() + x[j + 1].sqrt());
            node_time.push(node_time[j] + dt);
        }
        let mut reference = Self {
            control,
            progress,
            rate_squared: x,
            node_time,
            start_rotation,
            rotation_to_goal,
            max_deviation: 0.0,
        };
        reference.max_deviation = raw
            .iter()
            .enumerate()
            .map(|(j, p)| {
                (reference
                    .curve(j.min(n - 1), if j == n { 1.0 } else { 0.0 })
                    .0
                    - *p)
                    .length()
            })
            .fold(0.0, f64::max);
        Ok(reference)
    }

    /// Number of B-spline spans N.
    fn spans(&self) -> usize {
        self.control.len() - 3
    }

    /// p, p′, p″, λ, λ′ on span j at local parameter s.
    fn curve(&self, j: usize, s: f64) -> (DVec3, DVec3, DVec3, f64, f64) {
        let (b, db, ddb) = basis(s);
        let q = &self.control[j..j + 4];
        let l = &self.progress[j..j + 4];
        let mut out = (DVec3::ZERO, DVec3::ZERO, DVec3::ZERO, 0.0, 0.0);
        for k in 0..4 {
            out.0 += q[k] * b[k];
            out.1 += q[k] * db[k];
            out.2 += q[k] * ddb[k];
            out.3 += l[k] * b[k];
            out.4 += l[k] * db[k];
        }
        out
    }

    /// Start time (s).
    #[must_use]
    pub fn start_time(&self) -> f64 {
        self.node_time[0]
    }

    /// End time (s): the reference is at rest at its last point from then on.
    #[must_use]
    pub fn end_time(&self) -> f64 {
        self.node_time[self.node_time.len() - 1]
    }

    /// Duration (s).
    #[must_use]
    pub fn duration(&self) -> f64 {
        self.end_time() - self.start_time()
    }

    /// Times of the knot-span boundaries (s): inside each span ü is constant, so p̈ may jump
    /// only at these times.
    #[must_use]
    pub fn knot_times(&self) -> &[f64] {
        &self.node_time
    }

    /// Largest distance between the resampled planner path and the smoothed curve at the
    /// resampled points (m): how much smoothing moved the path.
    #[must_use]
    pub fn max_deviation(&self) -> f64 {
        self.max_deviation
    }

    /// The reference at time `t`. Before the start it is the start sample; from the end on it
    /// rests at the last point (zero velocity and acceleration).
    #[must_use]
    pub fn sample(&self, t: f64) -> ReferenceSample {
        let n = self.spans();
        let (j, s, rate, accel) = if t >= self.end_time() {
            (n - 1, 1.0, 0.0, 0.0)
        } else {
            let tc = t.max(self.start_time());
            // Span j has node_time[j] ≤ t < node_time[j + 1].
            let j = self
                .node_time
                .partition_point(|&tn| tn <= tc)
                .saturating_sub(1)
                .min(n - 1);
            let (x0, x1) = (self.rate_squared[j], self.rate_squared[j + 1]);
            let rate0 = x0.sqrt();
            let accel = 0.5 * (x1 - x0);
            let tau = tc - self.node_time[j];
            (
                j,
                (rate0 * tau + 0.5 * accel * tau * tau).clamp(0.0, 1.0),
                (rate0 + accel * tau).max(0.0),
                accel,
            )
        };
        let (p, dp, ddp, lambda, dlambda) = self.curve(j, s);
        ReferenceSample {
            time: t,
            position: p,
            rotation: self.start_rotation * so3::exp(self.rotation_to_goal * lambda),
            velocity: dp * rate,
            angular_velocity: self.start_rotation * (self.rotation_to_goal * (dlambda * rate)),
            acceleration: ddp * (rate * rate) + dp * accel,
        }
    }

    /// Samples every `dt` from the start to the end (both included).
    pub fn samples(&self, dt: f64) -> Result<Vec<ReferenceSample>, PlannerError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(PlannerError::InvalidParameter {
                name: "dt",
                value: dt,
                allowed: "finite and > 0 s",
            });
        }
        let count = (self.duration() / dt).ceil() as usize;
        Ok((0..=count)
            .map(|k| self.sample((self.start_time() + k as f64 * dt).min(self.end_time())))
            .collect())
    }
}

/// The timed reference of a plan: along its points, ending exactly at the goal when the plan
/// converged.
pub fn reference_of(
    plan: &Plan,
    start: &Se3,
    goal: &Se3,
    start_time: f64,
    start_speed: f64,
    timing: &TimingOptions,
) -> Result<Reference, PlannerError> {
    let mut points: Vec<_> = plan.path.iter().map(|s| s.position).collect();
    if plan.report.status == PlanStatus::Converged {
        points.push(goal.translation);
    }
    Reference::along(
        &points,
        start.rotation,
        goal.translation,
        goal.rotation,
        start_time,
        start_speed,
        timing,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn resampling_keeps_the_ends_and_the_spacing() {
        let pts = [DVec3::ZERO, DVec3::X * 1.0, DVec3::new(1.0, 1.0, 0.0)];
        let r = resample(&pts, 0.3);
        assert_eq!(r[0], pts[0]);
        assert_eq!(*r.last().unwrap(), pts[2]);
        assert_eq!(r.len(), 8);
        for w in r.windows(2) {
            assert!((w[1] - w[0]).length() <= 2.0 / 7.0 + 1e-12);
        }
    }

    #[test]
    fn basis_is_a_partition_of_unity() {
        for s in [0.0, 0.25, 0.5, 1.0] {
            let (b, db, ddb) = basis(s);
            assert!((b.iter().sum::<f64>() - 1.0).abs() < 1e-15);
            assert!(db.iter().sum::<f64>().abs() < 1e-15);
            assert!(ddb.iter().sum::<f64>().abs() < 1e-15);
        }
    }
}
