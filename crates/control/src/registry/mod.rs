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
use crate::nominal::NominalModel;
use crate::smc::{Smc, SmcParams, SwitchingFunction};
use modex_kinematics::Model;
use serde::{Deserialize, Serialize};
use std::ops::Range;

pub mod decentralised;

pub use decentralised::Decentralised;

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
    /// A law run per module on each module's own model (`decentralised`).
    Decentralised,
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
            Self::Decentralised => "decentralised",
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
            Self::Decentralised => {
                "decentralised: one controller per module on its own module's model, the coupling left to its robust part (the dissertation's future work)"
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
    /// A law of the family run per module (its per-joint values sliced by module).
    Decentralised(Box<ControllerParams>),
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
            Self::Decentralised(_) => "decentralised",
        }
    }

    /// Checks the parameters for a robot with `dof` joints.
    pub fn validate(&self, dof: usize) -> Result<(), ControlError> {
        match self {
            Self::Decentralised(inner) => {
                if matches!(**inner, Self::Decentralised(_)) {
                    return Err(ControlError::InvalidParameter {
                        field: "decentralised".into(),
                        value: f64::NAN,
                        allowed: "a law of the family, not another decentralised controller",
                    });
                }
                inner.validate(dof)
            }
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
            Self::Decentralised(p) => Box::new(Decentralised::new(nominal, (**p).clone())?),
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
    /// Decentralised: every module's state, base to tip.
    Decentralised(Vec<ControllerState>),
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
            Self::Decentralised(_) => "decentralised",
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

    /// Sets the nominal model's gravity (m/s², world frame of the model): for a controller
    /// whose base turns, such as one module of a [`Decentralised`] arm.
    fn set_gravity(&mut self, gravity: [f64; 3]) -> Result<(), ControlError>;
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

    /// See [`TunableController::set_gravity`].
    fn set_gravity(&mut self, gravity: [f64; 3]) -> Result<(), ControlError>;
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

    fn set_gravity(&mut self, gravity: [f64; 3]) -> Result<(), ControlError> {
        Registered::set_gravity(self, gravity)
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

            fn set_gravity(&mut self, gravity: [f64; 3]) -> Result<(), ControlError> {
                let nominal: &mut NominalModel = self.nominal_mut();
                nominal.set_gravity(gravity)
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

/// A named number (or per-joint vector) inside a law's parameters.
enum Slot<'a> {
    PerJoint(&'a mut Vec<f64>),
    Scalar(&'a mut f64),
}

impl ControllerParams {
    /// The per-joint bound on the robust input that the Lyapunov gain condition (SPEC §2.13)
    /// compares with the lumped uncertainty: SMC's switching gain K_r (|u_r| ≤ K_r), and
    /// BELBIC-SMC's emotional gain K_m (|u_p| ≤ K_m, so K_m ≥ the bound is necessary);
    /// `None` for the laws without a switching term (computed torque, LQR), where the
    /// condition does not apply. A decentralised law answers for its inner law.
    #[must_use]
    pub fn switching_gain_cap(&self) -> Option<&[f64]> {
        match self {
            Self::Smc(p) => Some(&p.switching_gain),
            Self::BelbicSmcLawA(p) => Some(&p.emotional_gain),
            Self::BelbicSmcLawB(p) => Some(&p.emotional_gain),
            Self::ComputedTorque(_) | Self::Lqr(_) => None,
            Self::Decentralised(inner) => inner.switching_gain_cap(),
        }
    }

    /// The names of this law's numeric parameters, as the scenario files' `[[controller]]`
    /// tables spell them (what a tuner may set with [`ControllerParams::set_parameter`]).
    /// SMC has `boundary_layer` only with the saturation switch.
    #[must_use]
    pub fn parameter_names(&self) -> Vec<&'static str> {
        match self {
            Self::ComputedTorque(_) => vec!["proportional_gain", "derivative_gain"],
            Self::Smc(p) => match p.switching {
                SwitchingFunction::Sign => vec!["sliding_slope", "switching_gain"],
                SwitchingFunction::Saturation { .. } => {
                    vec!["sliding_slope", "switching_gain", "boundary_layer"]
                }
            },
            Self::BelbicSmcLawA(_) => vec![
                "sliding_slope",
                "emotional_gain",
                "sensory_weight",
                "cue_control_weight",
                "amygdala_rate",
                "orbitofrontal_rate",
            ],
            Self::BelbicSmcLawB(_) => vec![
                "sliding_slope",
                "emotional_gain",
                "sensory_weight",
                "cue_control_weight",
                "amygdala_rate",
                "orbitofrontal_rate",
                "boundary_layer",
            ],
            Self::Lqr(_) => vec![
                "position_weight",
                "velocity_weight",
                "torque_weight",
                "gain_period_s",
            ],
            Self::Decentralised(inner) => inner.parameter_names(),
        }
    }

    /// The parameters of joints `joints` alone, every per-joint vector sliced: the law of one
    /// module of a decentralised arm.
    pub fn restricted(&self, joints: Range<usize>) -> Result<ControllerParams, ControlError> {
        let mut p = self.clone();
        for name in self.parameter_names() {
            if let Slot::PerJoint(v) = p.slot(name)? {
                let n = v.len();
                let slice = v
                    .get(joints.clone())
                    .ok_or_else(|| joint_out_of_range(name, joints.end.saturating_sub(1), n))?
                    .to_vec();
                *v = slice;
            }
        }
        Ok(p)
    }

    /// Whether the named parameter has one value per joint (`false`: one for the law).
    pub fn is_per_joint(&self, name: &str) -> Result<bool, ControlError> {
        let mut copy = self.clone();
        Ok(matches!(copy.slot(name)?, Slot::PerJoint(_)))
    }

    /// The value of a parameter: at `joint` for a per-joint one (`None` is an error there),
    /// the law's value for a scalar (`joint` must then be `None`).
    pub fn parameter(&self, name: &str, joint: Option<usize>) -> Result<f64, ControlError> {
        let mut copy = self.clone();
        match (copy.slot(name)?, joint) {
            (Slot::PerJoint(v), Some(j)) => {
                v.get(j)
                    .copied()
                    .ok_or(joint_out_of_range(name, j, v.len()))
            }
            (Slot::Scalar(x), None) => Ok(*x),
            (Slot::PerJoint(_), None) => Err(ControlError::InvalidParameter {
                field: name.into(),
                value: f64::NAN,
                allowed: "read one joint at a time (it has one value per joint)",
            }),
            (Slot::Scalar(_), Some(j)) => Err(joint_out_of_range(name, j, 0)),
        }
    }

    /// Sets a parameter: at `joint`, or at every joint when `joint` is `None`, for a
    /// per-joint one; the law's value for a scalar (`joint` must be `None`). The value is
    /// checked for finiteness here and for its range by [`ControllerParams::validate`].
    pub fn set_parameter(
        &mut self,
        name: &str,
        joint: Option<usize>,
        value: f64,
    ) -> Result<(), ControlError> {
        if !value.is_finite() {
            return Err(ControlError::InvalidParameter {
                field: match joint {
                    Some(j) => format!("{name}[{j}]"),
                    None => name.into(),
                },
                value,
                allowed: "finite",
            });
        }
        match (self.slot(name)?, joint) {
            (Slot::PerJoint(v), Some(j)) => {
                let n = v.len();
                *v.get_mut(j).ok_or(joint_out_of_range(name, j, n))? = value;
            }
            (Slot::PerJoint(v), None) => v.fill(value),
            (Slot::Scalar(x), None) => *x = value,
            (Slot::Scalar(_), Some(j)) => return Err(joint_out_of_range(name, j, 0)),
        }
        Ok(())
    }

    fn slot(&mut self, name: &str) -> Result<Slot<'_>, ControlError> {
        let known = self.parameter_names();
        let law = self.kind();
        let slot = match (self, name) {
            (Self::Decentralised(inner), name) => return inner.slot(name),
            (Self::ComputedTorque(p), "proportional_gain") => {
                Slot::PerJoint(&mut p.proportional_gain)
            }
            (Self::ComputedTorque(p), "derivative_gain") => Slot::PerJoint(&mut p.derivative_gain),
            (Self::Smc(p), "sliding_slope") => Slot::PerJoint(&mut p.sliding_slope),
            (Self::Smc(p), "switching_gain") => Slot::PerJoint(&mut p.switching_gain),
            (
                Self::Smc(SmcParams {
                    switching: SwitchingFunction::Saturation { boundary_layer },
                    ..
                }),
                "boundary_layer",
            ) => Slot::PerJoint(boundary_layer),
            (Self::BelbicSmcLawA(p), name) => match name {
                "sliding_slope" => Slot::PerJoint(&mut p.sliding_slope),
                "emotional_gain" => Slot::PerJoint(&mut p.emotional_gain),
                other => {
                    belbic_slot(&mut p.belbic, other).ok_or_else(|| unknown(law, name, known))?
                }
            },
            (Self::BelbicSmcLawB(p), name) => match name {
                "sliding_slope" => Slot::PerJoint(&mut p.sliding_slope),
                "emotional_gain" => Slot::PerJoint(&mut p.emotional_gain),
                "boundary_layer" => Slot::PerJoint(&mut p.boundary_layer),
                other => {
                    belbic_slot(&mut p.belbic, other).ok_or_else(|| unknown(law, name, known))?
                }
            },
            (Self::Lqr(p), "position_weight") => Slot::PerJoint(&mut p.position_weight),
            (Self::Lqr(p), "velocity_weight") => Slot::PerJoint(&mut p.velocity_weight),
            (Self::Lqr(p), "torque_weight") => Slot::PerJoint(&mut p.torque_weight),
            (Self::Lqr(p), "gain_period_s") => Slot::Scalar(&mut p.gain_period),
            _ => return Err(unknown(law, name, known)),
        };
        Ok(slot)
    }
}

fn belbic_slot<'a>(b: &'a mut crate::belbic::BelbicParams, name: &str) -> Option<Slot<'a>> {
    Some(match name {
        "sensory_weight" => Slot::PerJoint(&mut b.sensory_weight),
        "cue_control_weight" => Slot::PerJoint(&mut b.cue_control_weight),
        "amygdala_rate" => Slot::Scalar(&mut b.learning.amygdala_rate),
        "orbitofrontal_rate" => Slot::Scalar(&mut b.learning.orbitofrontal_rate),
        _ => return None,
    })
}

fn unknown(law: &'static str, name: &str, known: Vec<&'static str>) -> ControlError {
    ControlError::UnknownParameter {
        law,
        name: name.into(),
        known,
    }
}

fn joint_out_of_range(name: &str, joint: usize, dof: usize) -> ControlError {
    ControlError::JointOutOfRange {
        field: name.into(),
        joint,
        dof,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_named_parameter_reads_back_what_was_set() {
        let all = [
            ControllerParams::Smc(SmcParams::e8().with_boundary_layer(vec![0.1; 3])),
            ControllerParams::BelbicSmcLawA(BelbicSmcLawAParams::e8()),
            ControllerParams::BelbicSmcLawB(BelbicSmcLawBParams::e8()),
            ControllerParams::ComputedTorque(
                ComputedTorqueParams::critically_damped(3, 10.0).unwrap(),
            ),
        ];
        for base in all {
            for name in base.parameter_names() {
                let mut p = base.clone();
                if p.is_per_joint(name).unwrap() {
                    p.set_parameter(name, Some(1), 0.25).unwrap();
                    assert_eq!(p.parameter(name, Some(1)).unwrap(), 0.25, "{name}");
                    assert_eq!(
                        p.parameter(name, Some(0)).unwrap(),
                        base.parameter(name, Some(0)).unwrap(),
                        "{name}: joint 0 untouched"
                    );
                    p.set_parameter(name, None, 0.5).unwrap();
                    assert!((0..3).all(|j| p.parameter(name, Some(j)).unwrap() == 0.5));
                } else {
                    p.set_parameter(name, None, 0.25).unwrap();
                    assert_eq!(p.parameter(name, None).unwrap(), 0.25, "{name}");
                }
                p.validate(3).unwrap();
            }
        }
    }

    #[test]
    fn bad_names_joints_and_values_are_named_errors() {
        let mut smc = ControllerParams::Smc(SmcParams::e8());
        let e = smc.set_parameter("boundary_layer", None, 0.1).unwrap_err();
        assert!(
            matches!(&e, ControlError::UnknownParameter { law: "smc", name, known } if name == "boundary_layer" && known.len() == 2),
            "{e}"
        );
        let e = smc
            .set_parameter("switching_gain", Some(3), 1.0)
            .unwrap_err();
        assert!(
            matches!(
                e,
                ControlError::JointOutOfRange {
                    joint: 3,
                    dof: 3,
                    ..
                }
            ),
            "{e}"
        );
        let e = smc
            .set_parameter("sliding_slope", None, f64::NAN)
            .unwrap_err();
        assert!(e.to_string().contains("sliding_slope"), "{e}");
        let mut b = ControllerParams::BelbicSmcLawB(BelbicSmcLawBParams::e8());
        let e = b.set_parameter("amygdala_rate", Some(0), 1.0).unwrap_err();
        assert!(matches!(e, ControlError::JointOutOfRange { .. }), "{e}");
        assert!(b.parameter("emotional_gain", None).is_err());
    }
}
