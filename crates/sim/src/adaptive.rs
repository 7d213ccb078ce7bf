//! Adaptive Dormand–Prince 5(4) integration of the plant for smooth runs (reference
//! trajectories, free motion, cross-checks), with per-step error control.

use crate::error::{SimError, check_step};
use crate::plant::Plant;
use modex_dynamics::aba;
use serde::{Deserialize, Serialize};

/// Tolerances and step bounds of [`integrate_adaptive`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct AdaptiveOptions {
    /// Relative tolerance per component.
    pub rel_tol: f64,
    /// Absolute tolerance per component.
    pub abs_tol: f64,
    /// First trial step (s).
    pub initial_step: f64,
    /// Smallest step before giving up (s).
    pub min_step: f64,
    /// Largest step (s).
    pub max_step: f64,
    /// Most accepted + rejected steps.
    pub max_steps: usize,
}

impl Default for AdaptiveOptions {
    fn default() -> Self {
        Self {
            rel_tol: 1e-9,
            abs_tol: 1e-12,
            initial_step: 1e-4,
            min_step: 1e-12,
            max_step: 1e-2,
            max_steps: 10_000_000,
        }
    }
}

/// How an adaptive run ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum AdaptiveStatus {
    /// The end time was reached.
    Reached,
    /// The step fell below `min_step` (stiffness or a singularity of the dynamics).
    StepTooSmall,
    /// `max_steps` were used up.
    MaxSteps,
    /// The state or its derivative became non-finite.
    NonFinite,
}

/// The outcome of [`integrate_adaptive`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct AdaptiveReport {
    /// How it ended.
    pub status: AdaptiveStatus,
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected steps.
    pub rejected: usize,
    /// Time reached (s).
    pub time: f64,
    /// Last step size tried (s).
    pub last_step: f64,
}

// Dormand–Prince 5(4) tableau (Hairer, Nørsett & Wanner, Table II.5.2).
const C: [f64; 7] = [0.0, 1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [
        19372.0 / 6561.0,
        -25360.0 / 2187.0,
        64448.0 / 6561.0,
        -212.0 / 729.0,
        0.0,
        0.0,
    ],
    [
        9017.0 / 3168.0,
        -355.0 / 33.0,
        46732.0 / 5247.0,
        49.0 / 176.0,
        -5103.0 / 18656.0,
        0.0,
    ],
    [
        35.0 / 384.0,
        0.0,
        500.0 / 1113.0,
        125.0 / 192.0,
        -2187.0 / 6784.0,
        11.0 / 84.0,
    ],
];
/// 5th-order weights (= the last row of A: first same as last).
const B5: [f64; 7] = [
    35.0 / 384.0,
    0.0,
    500.0 / 1113.0,
    125.0 / 192.0,
    -2187.0 / 6784.0,
    11.0 / 84.0,
    0.0,
];
/// 4th-order embedded weights.
const B4: [f64; 7] = [
    5179.0 / 57600.0,
    0.0,
    7571.0 / 16695.0,
    393.0 / 640.0,
    -92097.0 / 339200.0,
    187.0 / 2100.0,
    1.0 / 40.0,
];

/// Integrates `plant` from its current time to `t_end` under the smooth torque law
/// `torque(t, q, q̇, τ_out)`, with Dormand–Prince 5(4) and error control on (q, q̇). The
/// plant's step counter counts accepted steps.
pub fn integrate_adaptive(
    plant: &mut Plant<'_>,
    t_end: f64,
    options: &AdaptiveOptions,
    mut torque: impl FnMut(f64, &[f64], &[f64], &mut [f64]),
) -> Result<AdaptiveReport, SimError> {
    for (field, v) in [
        ("options.rel_tol", options.rel_tol),
        ("options.abs_tol", options.abs_tol),
        ("options.initial_step", options.initial_step),
        ("options.min_step", options.min_step),
        ("options.max_step", options.max_step),
    ] {
        check_step(field, v)?;
    }
    if !t_end.is_finite() || t_end < plant.time() {
        return Err(SimError::InvalidParameter {
            field: "t_end".into(),
            value: t_end,
            allowed: "finite and not before the plant's current time",
        });
    }
    let model = plant.model();
    let n = model.nq();
    let mut y = vec![0.0; 2 * n];
    let mut k = vec![vec![0.0; 2 * n]; 7];
    let mut trial = vec![0.0; 2 * n];
    let mut tau = vec![0.0; n];
    let mut data = modex_dynamics::Data::new(model);
    let mut state = plant.state();
    y[..n].copy_from_slice(&state.q);
    y[n..].copy_from_slice(&state.qd);
    // Ok(false): the state or torque was not finite (a status, not an error).
    let mut deriv = |t: f64, y: &[f64], out: &mut [f64]| -> Result<bool, SimError> {
        let (q, qd) = y.split_at(n);
        torque(t, q, qd, &mut tau);
        if y.iter().chain(&tau).any(|v| !v.is_finite()) {
            return Ok(false);
        }
        let qdd = aba(model, &mut data, q, qd, &tau)?;
        out[..n].copy_from_slice(qd);
        out[n..].copy_from_slice(qdd);
        Ok(out.iter().all(|v| v.is_finite()))
    };
    let mut t = state.time;
    let mut h = options.initial_step.min(options.max_step);
    let (mut accepted, mut rejected) = (0usize, 0usize);
    let mut status = AdaptiveStatus::Reached;
    if !deriv(t, &y, &mut k[0])? {
        status = AdaptiveStatus::NonFinite;
    }
    let mut last_nonfinite = false;
    while status == AdaptiveStatus::Reached && t < t_end {
        if accepted + rejected >= options.max_steps {
            status = AdaptiveStatus::MaxSteps;
            break;
        }
        if h < options.min_step {
            status = if last_nonfinite {
                AdaptiveStatus::NonFinite
            } else {
                AdaptiveStatus::StepTooSmall
            };
            break;
        }
        let h_try = h.min(t_end - t);
        let mut finite = true;
        for s in 1..7 {
            for i in 0..2 * n {
                let mut acc = y[i];
                for (j, kj) in k.iter().enumerate().take(s) {
                    acc += h_try * A[s][j] * kj[i];
                }
                trial[i] = acc;
            }
            if !deriv(t + C[s] * h_try, &trial, &mut k[s])? {
                finite = false;
                break;
            }
        }
        last_nonfinite = !finite;
        if !finite {
            // A stage left the finite numbers: retry smaller, as for a large error estimate.
            rejected += 1;
            h = 0.2 * h_try;
            continue;
        }
        // trial holds the 5th-order solution (stage 7 is evaluated at it: FSAL).
        let mut err = 0.0_f64;
        for i in 0..2 * n {
            let e: f64 = (0..7).map(|s| (B5[s] - B4[s]) * k[s][i]).sum::<f64>() * h_try;
            let scale = options.abs_tol + options.rel_tol * y[i].abs().max(trial[i].abs());
            err = err.max((e / scale).abs());
        }
        if !err.is_finite() || trial.iter().any(|v| !v.is_finite()) {
            status = AdaptiveStatus::NonFinite;
            break;
        }
        if err <= 1.0 {
            t += h_try;
            y.copy_from_slice(&trial);
            let (first, last) = k.split_at_mut(6);
            first[0].copy_from_slice(&last[0]);
            accepted += 1;
        } else {
            rejected += 1;
        }
        // Standard controller: safety 0.9, growth in [0.2, 5].
        let factor = if err == 0.0 {
            5.0
        } else {
            (0.9 * err.powf(-0.2)).clamp(0.2, 5.0)
        };
        h = (h_try * factor).min(options.max_step);
    }
    state.time = t;
    state.steps += accepted as u64;
    state.q.copy_from_slice(&y[..n]);
    state.qd.copy_from_slice(&y[n..]);
    plant.restore(&state)?;
    Ok(AdaptiveReport {
        status,
        accepted,
        rejected,
        time: t,
        last_step: h,
    })
}
