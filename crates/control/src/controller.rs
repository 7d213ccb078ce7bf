//! The `Controller` trait and what flows through it: the sampled input, the decomposed output,
//! the law labels, and the serialisable parameters and states of every law.

use crate::belbic_smc::{
    BelbicSmcLawA, BelbicSmcLawAParams, BelbicSmcLawB, BelbicSmcLawBParams, BelbicSmcState,
};
use crate::computed_torque::{ComputedTorque, ComputedTorqueParams};
use crate::error::ControlError;
use crate::lqr::{Lqr, LqrParams, LqrState};
use crate::smc::{Smc, SmcParams};
use modex_kinematics::Model;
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
            if x.len() != dof {
                return Err(ControlError::DimensionMismatch {
                    what,
                    expected: dof,
                    got: x.len(),
                });
            }
            if let Some(index) = modex_lie::finite::first_non_finite(x) {
                return Err(ControlError::NotFinite {
                    what,
                    index,
                    value: x[index],
                });
            }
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

/// Which control law a controller runs (the label for logs, plots and reports).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ControlLaw {
    /// Computed-torque PD baseline: τ = f₀ + M₀(q̈_d + K_d ė + K_p e).
    ComputedTorquePd,
    /// Conventional SMC with the discontinuous switch K_r sign(s) (eqs. 55–59).
    SmcSign,
    /// SMC with a boundary layer, K_r sat(s/Φ) (\[SL91\]; the fair chattering baseline).
    SmcBoundaryLayer,
    /// BELBIC-SMC "Law A": eqs. 65–69 taken literally (diverges in SPEC §2.12's tests).
    BelbicSmcLawA,
    /// BELBIC-SMC "Law B": the sign-consistent variant of SPEC §2.12 (a deviation).
    BelbicSmcLawB,
    /// LQR tracking: computed-torque feed-forward + LQR feedback on the model linearised
    /// about the reference.
    Lqr,
}

impl ControlLaw {
    /// A short identifier for file names and tables (`smc-sign`, `belbic-smc-law-b`, …).
    #[must_use]
    pub fn id(self) -> &'static str {
        match self {
            Self::ComputedTorquePd => "computed-torque-pd",
            Self::SmcSign => "smc-sign",
            Self::SmcBoundaryLayer => "smc-boundary-layer",
            Self::BelbicSmcLawA => "belbic-smc-law-a",
            Self::BelbicSmcLawB => "belbic-smc-law-b",
            Self::Lqr => "lqr",
        }
    }

    /// A one-line human description for reports, saying which laws deviate from the paper.
    #[must_use]
    pub fn description(self) -> &'static str {
        match self {
            Self::ComputedTorquePd => "computed-torque PD (baseline, not in the dissertation)",
            Self::SmcSign => "conventional SMC, u = u_n + K_r sign(s) (eqs. 55-59)",
            Self::SmcBoundaryLayer => {
                "SMC with boundary layer, u = u_n + K_r sat(s/Phi) ([SL91], not in the dissertation)"
            }
            Self::BelbicSmcLawA => "BELBIC-SMC Law A: eqs. 65-69 literally (paper reproduction)",
            Self::BelbicSmcLawB => {
                "BELBIC-SMC Law B: sign-consistent variant, SI = mu s, u_p = K_m I tanh(s/Phi) (SPEC 2.12, deviation)"
            }
            Self::Lqr => {
                "LQR tracking, u = tau_ff + K [e; de] with K from the Riccati equation of the model linearised about the reference (not in the dissertation)"
            }
        }
    }
}

/// The parameters of any law (serde: `{ smc = { … } }` in TOML, `{"smc": {…}}` in JSON).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ControllerParams {
    /// Computed-torque PD.
    ComputedTorque(ComputedTorqueParams),
    /// Conventional or boundary-layer SMC.
    Smc(SmcParams),
    /// BELBIC-SMC Law A (literal).
    BelbicSmcLawA(BelbicSmcLawAParams),
    /// BELBIC-SMC Law B (sign-consistent).
    BelbicSmcLawB(BelbicSmcLawBParams),
    /// LQR tracking.
    Lqr(LqrParams),
}

impl ControllerParams {
    /// The variant name as written in files.
    #[must_use]
    pub fn kind(&self) -> &'static str {
        match self {
            Self::ComputedTorque(_) => "computed_torque",
            Self::Smc(_) => "smc",
            Self::BelbicSmcLawA(_) => "belbic_smc_law_a",
            Self::BelbicSmcLawB(_) => "belbic_smc_law_b",
            Self::Lqr(_) => "lqr",
        }
    }

    /// Checks the parameters for a robot with `dof` joints.
    pub fn validate(&self, dof: usize) -> Result<(), ControlError> {
        match self {
            Self::ComputedTorque(p) => p.validate(dof),
            Self::Smc(p) => p.validate(dof),
            Self::BelbicSmcLawA(p) => p.validate(dof),
            Self::BelbicSmcLawB(p) => p.validate(dof),
            Self::Lqr(p) => p.validate(dof),
        }
    }

    /// A controller of this law on the nominal model (validated, in its initial state).
    pub fn build(&self, nominal: &Model) -> Result<Box<dyn Controller>, ControlError> {
        Ok(match self {
            Self::ComputedTorque(p) => Box::new(ComputedTorque::new(nominal, p.clone())?),
            Self::Smc(p) => Box::new(Smc::new(nominal, p.clone())?),
            Self::BelbicSmcLawA(p) => Box::new(BelbicSmcLawA::new(nominal, p.clone())?),
            Self::BelbicSmcLawB(p) => Box::new(BelbicSmcLawB::new(nominal, p.clone())?),
            Self::Lqr(p) => Box::new(Lqr::new(nominal, p.clone())?),
        })
    }
}

/// The saved state of any law: everything a run needs to continue bit-identically.
///
/// Through `serde_json` the round trip is exact only with its `float_roundtrip` feature (the
/// default parser may miss the last bit); binary formats are exact as they are.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ControllerState {
    /// Computed-torque PD has no memory beyond its sample count.
    ComputedTorque {
        /// Control samples taken since the last reset.
        samples: u64,
    },
    /// SMC has no memory beyond its sample count.
    Smc {
        /// Control samples taken since the last reset.
        samples: u64,
    },
    /// BELBIC-SMC Law A: weights, integral and the previous sample's signals.
    BelbicSmcLawA(BelbicSmcState),
    /// BELBIC-SMC Law B: weights, integral and the previous sample's signals.
    BelbicSmcLawB(BelbicSmcState),
    /// LQR tracking: the gain in use and its age.
    Lqr(LqrState),
}

impl ControllerState {
    /// The variant name as written in files.
    #[must_use]
    pub fn kind(&self) -> &'static str {
        match self {
            Self::ComputedTorque { .. } => "computed_torque",
            Self::Smc { .. } => "smc",
            Self::BelbicSmcLawA(_) => "belbic_smc_law_a",
            Self::BelbicSmcLawB(_) => "belbic_smc_law_b",
            Self::Lqr(_) => "lqr",
        }
    }
}

/// A joint-space control law sampled at the control rate.
///
/// Parameters (serde, tunable, validated) are kept apart from state (resettable, saved and
/// restored exactly). The controller owns its nominal model and the buffers it evaluates it in,
/// so [`Controller::step`] allocates nothing; it knows nothing about how the plant is
/// integrated.
pub trait Controller: Send + std::fmt::Debug {
    /// The law this controller runs.
    fn law(&self) -> ControlLaw;

    /// Number of joints n.
    fn dof(&self) -> usize;

    /// A copy of the parameters.
    fn parameters(&self) -> ControllerParams;

    /// Replaces the parameters (validated first; on error nothing changes). The state is kept,
    /// so gains can be retuned during a run.
    fn set_parameters(&mut self, params: &ControllerParams) -> Result<(), ControlError>;

    /// A copy of the state, to save a run.
    fn save_state(&self) -> ControllerState;

    /// Continues from a saved state (checked first; on error nothing changes).
    fn restore_state(&mut self, state: &ControllerState) -> Result<(), ControlError>;

    /// Back to the initial state (weights, integrals, memories and sample count zero).
    fn reset(&mut self);

    /// One control sample: τ and its decomposition, written into the controller's output buffer.
    /// Sizes and finiteness are checked first; on error the state is unchanged.
    fn step(&mut self, input: &ControlInput<'_>) -> Result<&ControlOutput, ControlError>;

    /// The output of the last step (zeros before the first).
    fn output(&self) -> &ControlOutput;
}

/// The error for parameters or a state of another law.
pub(crate) fn mismatch(
    what: &'static str,
    expected: &'static str,
    got: &'static str,
) -> ControlError {
    ControlError::LawMismatch {
        what,
        expected,
        got,
    }
}
