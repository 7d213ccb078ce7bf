//! Joint-space reference trajectories (q_d, q̇_d, q̈_d)(t) for the controllers.

use crate::error::{SimError, check_vector};
use serde::{Deserialize, Serialize};

/// A joint reference: writes q_d(t), q̇_d(t), q̈_d(t).
pub trait JointReference {
    /// Number of joints.
    fn dof(&self) -> usize;
    /// The reference at time `t` (s).
    fn sample(&self, t: f64, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]);
}

/// SPEC E8's reference q_d,j(t) = a_j (1 − cos(2πt/T_p)), with exact derivatives.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CosineReference {
    /// Amplitudes a_j (m or rad).
    pub amplitude: Vec<f64>,
    /// Period T_p (s).
    pub period: f64,
}

impl CosineReference {
    /// SPEC E8: a = (15 mm, π/4, π/8), T_p = 2.5 s.
    #[must_use]
    pub fn e8() -> Self {
        Self {
            amplitude: vec![
                0.015,
                std::f64::consts::FRAC_PI_4,
                std::f64::consts::PI / 8.0,
            ],
            period: 2.5,
        }
    }
}

impl JointReference for CosineReference {
    fn dof(&self) -> usize {
        self.amplitude.len()
    }
    fn sample(&self, t: f64, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]) {
        let w = 2.0 * std::f64::consts::PI / self.period;
        let (s, c) = (w * t).sin_cos();
        for (j, a) in self.amplitude.iter().enumerate() {
            q[j] = a * (1.0 - c);
            qd[j] = a * w * s;
            qdd[j] = a * w * w * c;
        }
    }
}

/// A reference sampled at a fixed period (e.g. the IK output at 1 kHz), linearly
/// interpolated in between and held at its ends (SPEC E9).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SampledJointReference {
    /// Sample period (s).
    pub period: f64,
    /// Row k: q_d at t = k·period.
    pub q: Vec<Vec<f64>>,
    /// Row k: q̇_d.
    pub qd: Vec<Vec<f64>>,
    /// Row k: q̈_d.
    pub qdd: Vec<Vec<f64>>,
}

impl SampledJointReference {
    /// Checks sizes and finiteness: at least one row, equal row lengths, positive period.
    pub fn new(
        period: f64,
        q: Vec<Vec<f64>>,
        qd: Vec<Vec<f64>>,
        qdd: Vec<Vec<f64>>,
    ) -> Result<Self, SimError> {
        crate::error::check_step("period", period)?;
        let n = q.first().map_or(0, Vec::len);
        if q.is_empty() || qd.len() != q.len() || qdd.len() != q.len() {
            return Err(SimError::DimensionMismatch {
                what: "reference rows",
                expected: q.len().max(1),
                got: qd.len().min(qdd.len()),
            });
        }
        for rows in [&q, &qd, &qdd] {
            for r in rows.iter() {
                check_vector("reference row", r, n)?;
            }
        }
        Ok(Self { period, q, qd, qdd })
    }

    /// Duration covered by the samples (s).
    #[must_use]
    pub fn duration(&self) -> f64 {
        (self.q.len().saturating_sub(1)) as f64 * self.period
    }
}

impl JointReference for SampledJointReference {
    fn dof(&self) -> usize {
        self.q.first().map_or(0, Vec::len)
    }
    fn sample(&self, t: f64, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]) {
        let last = self.q.len() - 1;
        let x = (t / self.period).clamp(0.0, last as f64);
        let k = (x.floor() as usize).min(last);
        let k1 = (k + 1).min(last);
        let f = x - k as f64;
        for (out, rows) in [(q, &self.q), (qd, &self.qd), (qdd, &self.qdd)] {
            for j in 0..out.len() {
                out[j] = rows[k][j] + f * (rows[k1][j] - rows[k][j]);
            }
        }
    }
}
