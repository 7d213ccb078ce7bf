//! The built-in laws as one family: their labels ([`ControlLaw`]), their parameters and
//! states as serde enums ([`ControllerParams`], [`ControllerState`], the file format of
//! scenarios and saved runs), [`ControllerParams::build`], and [`TunableController`], the
//! object-safe face of any [`Law`] of the family, implemented once for all of them.

use crate::belbic_smc::{
    BelbicSmcLawA, BelbicSmcLawAParams, BelbicSmcLawB, BelbicSmcLawBParams, BelbicSmcState,
};
use crate::computed_torque::{ComputedTorque, ComputedTorqueParams};
use crate::error::ControlError;
use crate::law::{Controller, Law, SampleCount};
use crate::lqr::{Lqr, LqrParams, LqrState};
use crate::smc::{Smc, SmcParams, SwitchingFunction};
use modex_kinematics::Model;
use serde::{Deserialize, Serialize};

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
    pub fn build(&self, nominal: &Model) -> Result<Box<dyn TunableController>, ControlError> {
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
    ComputedTorque(SampleCount),
    /// SMC has no memory beyond its sample count.
    Smc(SampleCount),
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
            Self::ComputedTorque(_) => "computed_torque",
            Self::Smc(_) => "smc",
            Self::BelbicSmcLawA(_) => "belbic_smc_law_a",
            Self::BelbicSmcLawB(_) => "belbic_smc_law_b",
            Self::Lqr(_) => "lqr",
        }
    }
}

/// The error for parameters or a state of another law.
fn mismatch(what: &'static str, expected: &'static str, got: &'static str) -> ControlError {
    ControlError::LawMismatch {
        what,
        expected,
        got,
    }
}

/// The object-safe face of a built-in [`Law`]: its label, and its parameters and state as the
/// family's serde enums (what files hold, what a tuner sets). Implemented once, for every
/// [`Registered`] law; [`ControllerParams::build`] returns it.
pub trait TunableController: Controller {
    /// The law this controller runs.
    fn law(&self) -> ControlLaw;

    /// A copy of the parameters.
    fn parameters(&self) -> ControllerParams;

    /// Replaces the parameters (validated first; on error, or for another law's parameters,
    /// nothing changes). The state is kept.
    fn set_parameters(&mut self, params: &ControllerParams) -> Result<(), ControlError>;

    /// A copy of the state, to save a run.
    fn save_state(&self) -> ControllerState;

    /// Continues from a saved state (checked first; on error nothing changes).
    fn restore_state(&mut self, state: &ControllerState) -> Result<(), ControlError>;
}

/// A [`Law`] of the built-in family: how its typed parameters and state sit in the enums.
pub trait Registered: Law {
    /// The name of its variants in files (`smc`, `lqr`, …).
    const KIND: &'static str;

    /// Its label (SMC's depends on the switching function).
    fn label(&self) -> ControlLaw;

    /// The parameters as the family's enum.
    fn wrap_params(params: &Self::Params) -> ControllerParams;

    /// This law's parameters, if `params` are of this law.
    fn unwrap_params(params: &ControllerParams) -> Option<&Self::Params>;

    /// The state as the family's enum.
    fn wrap_state(state: Self::State) -> ControllerState;

    /// This law's state, if `state` is of this law.
    fn unwrap_state(state: &ControllerState) -> Option<&Self::State>;
}

impl<L: Registered> TunableController for L {
    fn law(&self) -> ControlLaw {
        self.label()
    }

    fn parameters(&self) -> ControllerParams {
        L::wrap_params(self.params())
    }

    fn set_parameters(&mut self, params: &ControllerParams) -> Result<(), ControlError> {
        let p = L::unwrap_params(params)
            .ok_or_else(|| mismatch("parameters", L::KIND, params.kind()))?;
        self.set_params(p)
    }

    fn save_state(&self) -> ControllerState {
        L::wrap_state(self.state())
    }

    fn restore_state(&mut self, state: &ControllerState) -> Result<(), ControlError> {
        let s = L::unwrap_state(state).ok_or_else(|| mismatch("state", L::KIND, state.kind()))?;
        self.restore(s)
    }
}

/// One `Registered` impl per built-in law: the variant names of its parameters and state.
macro_rules! registered {
    ($law:ty, $kind:literal, $params:ident, $state:ident, $label:expr) => {
        impl Registered for $law {
            const KIND: &'static str = $kind;

            fn label(&self) -> ControlLaw {
                let label: fn(&Self) -> ControlLaw = $label;
                label(self)
            }

            fn wrap_params(params: &Self::Params) -> ControllerParams {
                ControllerParams::$params(params.clone())
            }

            fn unwrap_params(params: &ControllerParams) -> Option<&Self::Params> {
                match params {
                    ControllerParams::$params(p) => Some(p),
                    _ => None,
                }
            }

            fn wrap_state(state: Self::State) -> ControllerState {
                ControllerState::$state(state)
            }

            fn unwrap_state(state: &ControllerState) -> Option<&Self::State> {
                match state {
                    ControllerState::$state(s) => Some(s),
                    _ => None,
                }
            }
        }
    };
}

registered!(
    ComputedTorque,
    "computed_torque",
    ComputedTorque,
    ComputedTorque,
    |_| { ControlLaw::ComputedTorquePd }
);
registered!(Smc, "smc", Smc, Smc, |smc| match smc.params().switching {
    SwitchingFunction::Sign => ControlLaw::SmcSign,
    SwitchingFunction::Saturation { .. } => ControlLaw::SmcBoundaryLayer,
});
registered!(
    BelbicSmcLawA,
    "belbic_smc_law_a",
    BelbicSmcLawA,
    BelbicSmcLawA,
    |_| { ControlLaw::BelbicSmcLawA }
);
registered!(
    BelbicSmcLawB,
    "belbic_smc_law_b",
    BelbicSmcLawB,
    BelbicSmcLawB,
    |_| { ControlLaw::BelbicSmcLawB }
);
registered!(Lqr, "lqr", Lqr, Lqr, |_| ControlLaw::Lqr);
