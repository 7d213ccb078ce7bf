//! The divergence guard and the pre-flight step check: a diverged run stops with a report
//! (when, where, what value, a step to try), never as a success.

use crate::error::{SimError, check_step, check_vector};
use modex_dynamics::{Data, crba};
use modex_kinematics::Model;
use serde::{Deserialize, Serialize};

/// Limits whose violation stops a run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct DivergenceGuard {
    /// Largest |value| of any state or torque entry (default 1e10).
    pub max_abs: f64,
    /// Largest |q_i| (SPEC E8 uses 50); `None` for no position bound.
    pub max_position: Option<f64>,
    /// Largest total mechanical energy (J) a run may reach; `None` for no energy bound.
    pub max_energy: Option<f64>,
}

impl Default for DivergenceGuard {
    fn default() -> Self {
        Self {
            max_abs: 1e10,
            max_position: None,
            max_energy: None,
        }
    }
}

/// Why and where a run diverged.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Divergence {
    /// Simulated time of the first bad value (s).
    pub time: f64,
    /// Step index of the first bad value.
    pub step: u64,
    /// The quantity: "q", "qd", "tau" or "energy".
    pub quantity: String,
    /// The joint, when the quantity is per joint.
    pub joint: Option<usize>,
    /// The offending value (NaN when there is none, e.g. a controller that failed); JSON
    /// keeps NaN and ±∞ as strings.
    #[serde(with = "modex_sweep::float_json")]
    pub value: f64,
    /// A step size to try instead (s).
    pub suggested_step: f64,
}

impl std::fmt::Display for Divergence {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let at = self
            .joint
            .map_or(String::new(), |j| format!(" of joint {}", j + 1));
        write!(
            f,
            "diverged at t = {} s (step {}): {}{at} = {:e}; try a step of {:e} s or smaller gains",
            self.time, self.step, self.quantity, self.value, self.suggested_step
        )
    }
}

impl DivergenceGuard {
    /// The first bad entry of (q, q̇, τ) after a step of `h` at `time`, or `None`.
    #[must_use]
    pub fn check(
        &self,
        time: f64,
        step: u64,
        h: f64,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
    ) -> Option<Divergence> {
        let bad = |x: f64, bound: f64| !x.is_finite() || x.abs() > bound;
        let position_bound = self.max_position.unwrap_or(self.max_abs).min(self.max_abs);
        let found = q
            .iter()
            .enumerate()
            .find(|(_, x)| bad(**x, position_bound))
            .map(|(i, x)| ("q", i, *x))
            .or_else(|| {
                qd.iter()
                    .enumerate()
                    .find(|(_, x)| bad(**x, self.max_abs))
                    .map(|(i, x)| ("qd", i, *x))
            })
            .or_else(|| {
                tau.iter()
                    .enumerate()
                    .find(|(_, x)| bad(**x, self.max_abs))
                    .map(|(i, x)| ("tau", i, *x))
            });
        found.map(|(quantity, joint, value)| Divergence {
            time,
            step,
            quantity: quantity.into(),
            joint: Some(joint),
            value,
            suggested_step: 0.1 * h,
        })
    }

    /// A divergence when `energy` (J) is non-finite or above `max_energy`.
    #[must_use]
    pub fn check_energy(&self, time: f64, step: u64, h: f64, energy: f64) -> Option<Divergence> {
        let over = self.max_energy.is_some_and(|m| energy > m);
        (!energy.is_finite() || over).then(|| Divergence {
            time,
            step,
            quantity: "energy".into(),
            joint: None,
            value: energy,
            suggested_step: 0.1 * h,
        })
    }
}

/// A warning of [`preflight_step_check`]: with switching gain k_i on a joint of inertia m_ii,
/// one sample of length h moves the sliding variable by about k_i h / m_ii (SPEC §2.10), the
/// width of the discrete chattering band.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StepWarning {
    /// The joint.
    pub joint: usize,
    /// Its diagonal inertia m_ii at the checked configuration (kg or kg·m²).
    pub inertia: f64,
    /// The band k_i h / m_ii (m/s or rad/s).
    pub band: f64,
    /// The step that brings the band down to `max_band` (s).
    pub suggested_step: f64,
}

/// Pre-flight check of a control period `h` against switching gains and the inertias at
/// `q`: one warning per joint whose chattering band k_i h / m_ii exceeds `max_band`. At the
/// SPEC defaults the roll joint (m ≈ 1.6·10⁻⁴ kg·m², k = 2 N·m) warns at 1 ms (band 12 rad/s)
/// and not at 10⁻⁵ s.
pub fn preflight_step_check(
    model: &Model,
    q: &[f64],
    switching_gains: &[f64],
    h: f64,
    max_band: f64,
) -> Result<Vec<StepWarning>, SimError> {
    let n = model.nq();
    check_vector("q", q, n)?;
    check_vector("switching_gains", switching_gains, n)?;
    check_step("h", h)?;
    check_step("max_band", max_band)?;
    let mut data = Data::new(model);
    let m = crba(model, &mut data, q)?;
    Ok((0..n)
        .filter_map(|i| {
            let inertia = m[i * n + i];
            let band = switching_gains[i].abs() * h / inertia;
            (band > max_band).then(|| StepWarning {
                joint: i,
                inertia,
                band,
                suggested_step: max_band * inertia / switching_gains[i].abs(),
            })
        })
        .collect())
}
