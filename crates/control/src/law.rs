//! What flows through a control law and the traits the loops and the registry see: the sampled
//! input, the decomposed output, [`Controller`] (what a loop steps; implement it for a law of
//! your own) and [`Law`] (a controller with typed, serialisable parameters and state).

use crate::error::ControlError;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

/// One control sample: measured state, reference and sample time T_s (SI units).
#[derive(Clone, Copy, Debug)]
pub struct ControlInput<'a> {
    /// Measured joint positions q (m or rad).
    pub q: &'a [f64],
    /// Measured joint velocities q̇.
    pub qd: &'a [f64],
    /// Reference positions q_d.
    pub q_desired: &'a [f64],
    /// Reference velocities q̇_d.
    pub qd_desired: &'a [f64],
    /// Reference accelerations q̈_d.
    pub qdd_desired: &'a [f64],
    /// Time since the previous sample, T_s (s); the BELBIC integrals advance by it.
    pub sample_time: f64,
}

impl ControlInput<'_> {
    /// Checks every vector has `dof` finite entries and T_s is a finite number > 0.
    pub fn check(&self, dof: usize) -> Result<(), ControlError> {
        for (what, x) in [
            ("q", self.q),
            ("qd", self.qd),
            ("q_desired", self.q_desired),
            ("qd_desired", self.qd_desired),
            ("qdd_desired", self.qdd_desired),
        ] {
            crate::validate::input_vector(what, x, dof)?;
        }
        if !(self.sample_time > 0.0) || !self.sample_time.is_finite() {
            return Err(ControlError::InvalidSampleTime {
                value: self.sample_time,
            });
        }
        Ok(())
    }
}

/// The output of one control step: τ and its parts, plus the tracking signals, for logging.
///
/// τ = `equivalent` + `robust` + `emotional` (each law leaves the parts it lacks at zero). The
/// "robust input" whose chattering SPEC E8 measures is `robust` for SMC and `emotional` for
/// BELBIC-SMC.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ControlOutput {
    /// Joint torques and forces τ = u (N·m or N).
    pub tau: Vec<f64>,
    /// Equivalent control u_n = f₀ + M₀ q̈_r (eq. 57); computed-torque PD puts all of τ here,
    /// LQR its feed-forward f₀(q_d, q̇_d) + M₀(q_d) q̈_d.
    pub equivalent: Vec<f64>,
    /// Switching term u_r = K_r sign(s) or K_r sat(s/Φ) (eq. 58), or LQR's feedback K [e; ė];
    /// zero for the other laws.
    pub robust: Vec<f64>,
    /// Emotional term u_p of BELBIC-SMC (eq. 68, Law A; §2.12, Law B); zero for the other laws.
    pub emotional: Vec<f64>,
    /// Tracking error e = q_d − q.
    pub error: Vec<f64>,
    /// Error rate ė = q̇_d − q̇.
    pub error_rate: Vec<f64>,
    /// Sliding variable s = ė + Λe (eq. 55); zero for computed-torque PD, which has no surface.
    pub sliding: Vec<f64>,
    /// The acceleration the equivalent control realises through M₀: q̈_r = q̈_d + Λė for the
    /// sliding-mode laws, q̈_d + K_d ė + K_p e for computed torque.
    pub reference_acceleration: Vec<f64>,
}

impl ControlOutput {
    /// Zeroed buffers for `dof` joints.
    #[must_use]
    pub fn new(dof: usize) -> Self {
        Self {
            tau: vec![0.0; dof],
            equivalent: vec![0.0; dof],
            robust: vec![0.0; dof],
            emotional: vec![0.0; dof],
            error: vec![0.0; dof],
            error_rate: vec![0.0; dof],
            sliding: vec![0.0; dof],
            reference_acceleration: vec![0.0; dof],
        }
    }

    /// Number of joints.
    #[must_use]
    pub fn dof(&self) -> usize {
        self.tau.len()
    }

    /// e, ė, s = ė + Λe and q̈_r = q̈_d + Λė from a checked input.
    pub(crate) fn track_sliding(&mut self, input: &ControlInput<'_>, sliding_slope: &[f64]) {
        for i in 0..self.dof() {
            let e = input.q_desired[i] - input.q[i];
            let ed = input.qd_desired[i] - input.qd[i];
            self.error[i] = e;
            self.error_rate[i] = ed;
            self.sliding[i] = ed + sliding_slope[i] * e;
            self.reference_acceleration[i] = input.qdd_desired[i] + sliding_slope[i] * ed;
        }
    }

    /// τ = u_n + u_r + u_p, failing (not returning NaN silently) if a joint's τ is not finite.
    pub(crate) fn sum_parts(&mut self) -> Result<(), ControlError> {
        for i in 0..self.dof() {
            let tau = self.equivalent[i] + self.robust[i] + self.emotional[i];
            if !tau.is_finite() {
                return Err(ControlError::NotFinite {
                    what: "tau",
                    index: i,
                    value: tau,
                });
            }
            self.tau[i] = tau;
        }
        Ok(())
    }
}

/// A joint-space control law sampled at the control rate: all a closed loop or the mission
/// loop needs of it. Object-safe.
///
/// A controller owns its nominal model and the buffers it evaluates it in, so
/// [`Controller::step`] allocates nothing; it knows nothing about how the plant is integrated.
pub trait Controller: Send + std::fmt::Debug {
    /// Number of joints n.
    fn dof(&self) -> usize;

    /// One control sample: τ and its decomposition, written into the controller's output buffer.
    /// Sizes and finiteness are checked first; on error the state is unchanged.
    fn step(&mut self, input: &ControlInput<'_>) -> Result<&ControlOutput, ControlError>;

    /// The output of the last step (zeros before the first).
    fn output(&self) -> &ControlOutput;

    /// Back to the initial state (weights, integrals, memories and sample count zero).
    fn reset(&mut self);
}

/// A controller whose parameters (serde, tunable, validated) are kept apart from its state
/// (resettable, saved and restored exactly), both typed.
pub trait Law: Controller {
    /// The parameters.
    type Params: Clone + std::fmt::Debug + PartialEq + Serialize + DeserializeOwned;
    /// Everything a run needs to continue bit-identically.
    type State: Clone + std::fmt::Debug + PartialEq + Serialize + DeserializeOwned;

    /// The parameters in use.
    fn params(&self) -> &Self::Params;

    /// Replaces the parameters (validated first; on error nothing changes). The state is kept,
    /// so gains can be retuned during a run.
    fn set_params(&mut self, params: &Self::Params) -> Result<(), ControlError>;

    /// A copy of the state, to save a run.
    fn state(&self) -> Self::State;

    /// Continues from a saved state (checked first; on error nothing changes).
    fn restore(&mut self, state: &Self::State) -> Result<(), ControlError>;
}

/// A law's sample count, the whole state of the laws without memory (SMC, computed torque).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SampleCount {
    /// Control samples taken since the last reset.
    pub samples: u64,
}
