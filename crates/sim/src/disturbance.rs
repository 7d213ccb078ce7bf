//! External joint disturbances τ_d(t) (SPEC §2.9: they enter against the control input).

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// A joint-disturbance source τ_d(t). Time must not run backwards between calls, except
/// through [`Disturbance::reset`].
pub trait Disturbance {
    /// Writes τ_d(t) (N for prismatic joints, N·m for revolute ones) into `out`.
    fn torque(&mut self, t: f64, out: &mut [f64]);
    /// Back to the state at t = 0.
    fn reset(&mut self);
}

/// No disturbance.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoDisturbance;

impl Disturbance for NoDisturbance {
    fn torque(&mut self, _t: f64, out: &mut [f64]) {
        out.fill(0.0);
    }
    fn reset(&mut self) {}
}

/// Dissertation eq. 78 (single 3-DOF module, SPEC E8): T_d1 = 2 sin t + 0.2 N,
/// T_d2 = sin t + 0.1 N·m, T_d3 = 0.5 sin t + 0.1 N·m. Joints beyond the third get 0.
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize)]
pub struct SingleLinkDisturbance;

impl SingleLinkDisturbance {
    /// Amplitudes and offsets of eq. 78.
    pub const TERMS: [(f64, f64); 3] = [(2.0, 0.2), (1.0, 0.1), (0.5, 0.1)];
}

impl Disturbance for SingleLinkDisturbance {
    fn torque(&mut self, t: f64, out: &mut [f64]) {
        let s = t.sin();
        for (i, o) in out.iter_mut().enumerate() {
            *o = Self::TERMS.get(i).map_or(0.0, |(a, b)| a * s + b);
        }
    }
    fn reset(&mut self) {}
}

/// Dissertation eq. 79 (7-DOF case study, SPEC E9):
/// T_d1 = T_d4 = 2t sin 5t + 0.01; T_d2 = t sin t · r₂; T_d3 = t sin 5t · r₃ + 0.01;
/// T_d5 = t sin t · r₅ + 0.01; T_d6,7 = 0.5t sin 5t · r + 0.01, where each r ~ U[0, 1) is
/// redrawn every `hold` seconds (zero-order hold, SPEC Q35) from a seeded stream: interval k
/// uses the k-th block of seven draws of `ChaCha8Rng::seed_from_u64(seed)`, so the values
/// depend on (seed, t) only, not on the integration step.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct CaseStudyDisturbance {
    /// Seed of the random factors.
    pub seed: u64,
    /// Hold period of the random factors (s).
    pub hold: f64,
    #[serde(skip)]
    state: Option<(ChaCha8Rng, u64, [f64; 7])>,
}

impl CaseStudyDisturbance {
    /// Eq. 79 with the SPEC E9 defaults when `hold` = 1e-3 and `seed` = 1.
    #[must_use]
    pub fn new(seed: u64, hold: f64) -> Self {
        Self {
            seed,
            hold,
            state: None,
        }
    }

    /// The random factors r₁..r₇ of hold interval `k` (r₁ and r₄ are drawn but unused).
    fn factors(&mut self, k: u64) -> [f64; 7] {
        let seed = self.seed;
        let (rng, current, values) = self.state.get_or_insert_with(|| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let first: [f64; 7] = std::array::from_fn(|_| rng.random::<f64>());
            (rng, 0, first)
        });
        if k < *current {
            // Time went backwards without a reset: replay from the start (rare, exact).
            *rng = ChaCha8Rng::seed_from_u64(seed);
            *values = std::array::from_fn(|_| rng.random::<f64>());
            *current = 0;
        }
        while *current < k {
            *values = std::array::from_fn(|_| rng.random::<f64>());
            *current += 1;
        }
        *values
    }
}

impl Disturbance for CaseStudyDisturbance {
    fn torque(&mut self, t: f64, out: &mut [f64]) {
        let k = if self.hold > 0.0 && t > 0.0 {
            (t / self.hold).floor() as u64
        } else {
            0
        };
        let r = self.factors(k);
        let (s1, s5) = (t.sin(), (5.0 * t).sin());
        let terms = [
            2.0 * t * s5 + 0.01,
            t * s1 * r[1],
            t * s5 * r[2] + 0.01,
            2.0 * t * s5 + 0.01,
            t * s1 * r[4] + 0.01,
            0.5 * t * s5 * r[5] + 0.01,
            0.5 * t * s5 * r[6] + 0.01,
        ];
        for (i, o) in out.iter_mut().enumerate() {
            *o = terms.get(i).copied().unwrap_or(0.0);
        }
    }
    fn reset(&mut self) {
        self.state = None;
    }
}
