//! Timed task-space references: what the velocity-level resolver tracks.
//!
//! A reference is anything that answers "desired tool pose and tool velocity at time t" on
//! [0, T]: implement [`TaskReference`] (the planner's timed path can do so directly), or
//! sample it into a [`SampledTaskReference`] at a fixed period. Velocities are (ṗ_d, ω_d): the
//! tool-tip linear velocity and the angular velocity, both in world axes — the quantities J_t
//! maps q̇ to. The resolver adds the CLIK correction itself, so ω_d need not be exact for the
//! resolved motion to converge, but a consistent one removes the lag.

use crate::error::RedundancyError;
pub use modex_kinematics::task_reference::{TaskReference, TaskSample};
use modex_lie::{Se3, so3};

/// A reference sampled at a fixed period: sample k is the state at t = k·dt. Between samples,
/// positions and velocities are interpolated linearly and orientations along the geodesic
/// R_k exp(s log(R_kᵀ R_{k+1})).
#[derive(Clone, Debug, PartialEq)]
pub struct SampledTaskReference {
    dt: f64,
    samples: Vec<TaskSample>,
}

impl SampledTaskReference {
    /// Checks the period (> 0), that there is at least one sample, and every sample.
    pub fn new(dt: f64, samples: Vec<TaskSample>) -> Result<Self, RedundancyError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(RedundancyError::InvalidOption {
                field: "dt",
                value: dt,
                allowed: "finite and > 0 s",
            });
        }
        if samples.is_empty() {
            return Err(RedundancyError::InvalidReference {
                problem: "no samples (at least one is needed)".into(),
            });
        }
        for s in &samples {
            s.validate()?;
        }
        Ok(Self { dt, samples })
    }

    /// Samples `f` at t = 0, dt, …, up to the last multiple of dt not beyond `duration`
    /// (with a 1e-9·dt allowance for rounding).
    pub fn from_fn(
        duration: f64,
        dt: f64,
        mut f: impl FnMut(f64) -> TaskSample,
    ) -> Result<Self, RedundancyError> {
        if !(duration.is_finite() && duration >= 0.0) {
            return Err(RedundancyError::InvalidOption {
                field: "duration",
                value: duration,
                allowed: "finite and ≥ 0 s",
            });
        }
        if !(dt.is_finite() && dt > 0.0) {
            return Err(RedundancyError::InvalidOption {
                field: "dt",
                value: dt,
                allowed: "finite and > 0 s",
            });
        }
        let steps = (duration / dt + 1e-9).floor() as usize;
        Self::new(dt, (0..=steps).map(|k| f(k as f64 * dt)).collect())
    }

    /// The sampling period (s).
    #[must_use]
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The samples.
    #[must_use]
    pub fn samples(&self) -> &[TaskSample] {
        &self.samples
    }
}

impl TaskReference for SampledTaskReference {
    fn duration(&self) -> f64 {
        self.dt * (self.samples.len() - 1) as f64
    }

    fn sample(&self, t: f64) -> TaskSample {
        let last = self.samples.len() - 1;
        let x = (t / self.dt).clamp(0.0, last as f64);
        let k = (x.floor() as usize).min(last);
        if k == last {
            return self.samples[last];
        }
        let s = x - k as f64;
        let (a, b) = (&self.samples[k], &self.samples[k + 1]);
        let r =
            a.pose.rotation * so3::exp(so3::log(a.pose.rotation.transpose() * b.pose.rotation) * s);
        TaskSample {
            pose: Se3::from_rotation_translation(r, a.pose.translation.lerp(b.pose.translation, s)),
            velocity: a.velocity * (1.0 - s) + b.velocity * s,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;
    use modex_lie::Twist;

    #[test]
    fn interpolates_between_samples_and_clamps_outside() {
        let a = TaskSample::hold(Se3::IDENTITY);
        let b = TaskSample {
            pose: Se3::from_rotation_translation(so3::rot_z(0.2), DVec3::new(0.1, 0.0, 0.0)),
            velocity: Twist::new(DVec3::X, DVec3::ZERO),
        };
        let r = SampledTaskReference::new(0.5, vec![a, b]).unwrap();
        assert_eq!(r.duration(), 0.5);
        let m = r.sample(0.25);
        assert!((m.pose.translation.x - 0.05).abs() < 1e-15);
        assert!((so3::log(m.pose.rotation).z - 0.1).abs() < 1e-15);
        assert!((m.velocity.v.x - 0.5).abs() < 1e-15);
        assert_eq!(r.sample(3.0), b);
        assert_eq!(r.sample(-1.0), a);
    }

    #[test]
    fn rejects_bad_samples() {
        assert!(SampledTaskReference::new(0.0, vec![TaskSample::hold(Se3::IDENTITY)]).is_err());
        assert!(SampledTaskReference::new(0.1, vec![]).is_err());
        let mut s = TaskSample::hold(Se3::IDENTITY);
        s.pose.translation.x = f64::NAN;
        assert!(SampledTaskReference::new(0.1, vec![s]).is_err());
        let mut s = TaskSample::hold(Se3::IDENTITY);
        s.pose.rotation.x_axis.x = 2.0;
        assert!(SampledTaskReference::new(0.1, vec![s]).is_err());
    }
}
