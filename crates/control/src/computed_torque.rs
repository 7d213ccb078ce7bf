//! Computed-torque PD, the model-based baseline: τ = f₀ + M₀(q̈_d + K_d ė + K_p e). With an
//! exact model the error obeys ë + K_d ė + K_p e = 0; with model error it has no robust term.

use crate::error::ControlError;
use crate::law::{ControlInput, ControlOutput, Controller, Law, SampleCount};
use crate::nominal::NominalModel;
use crate::validate::{NON_NEGATIVE, POSITIVE, is_non_negative, is_positive, per_joint, scalar};
use modex_kinematics::Model;
use serde::{Deserialize, Serialize};

/// Parameters of computed-torque PD.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ComputedTorqueParams {
    /// Position gains K_p ≥ 0 per joint (1/s²).
    pub proportional_gain: Vec<f64>,
    /// Velocity gains K_d ≥ 0 per joint (1/s).
    pub derivative_gain: Vec<f64>,
}

impl ComputedTorqueParams {
    /// Critically damped error dynamics of natural frequency ω (rad/s) on every joint:
    /// K_p = ω², K_d = 2ω.
    pub fn critically_damped(dof: usize, natural_frequency: f64) -> Result<Self, ControlError> {
        scalar(
            "natural_frequency",
            natural_frequency,
            is_positive,
            POSITIVE,
        )?;
        Ok(Self {
            proportional_gain: vec![natural_frequency * natural_frequency; dof],
            derivative_gain: vec![2.0 * natural_frequency; dof],
        })
    }

    /// Checks both vectors have `dof` entries ≥ 0.
    pub fn validate(&self, dof: usize) -> Result<(), ControlError> {
        for (field, v) in [
            ("proportional_gain", &self.proportional_gain),
            ("derivative_gain", &self.derivative_gain),
        ] {
            per_joint("", field, v, dof, is_non_negative, NON_NEGATIVE)?;
        }
        Ok(())
    }
}

/// Computed-torque PD on the nominal model.
#[derive(Clone, Debug)]
pub struct ComputedTorque {
    params: ComputedTorqueParams,
    samples: u64,
    nominal: NominalModel,
    output: ControlOutput,
}

impl ComputedTorque {
    /// The nominal model, for the registry's gravity setter.
    pub(crate) fn nominal_mut(&mut self) -> &mut NominalModel {
        &mut self.nominal
    }

    /// Computed torque on the nominal model with validated parameters.
    pub fn new(nominal: &Model, params: ComputedTorqueParams) -> Result<Self, ControlError> {
        params.validate(nominal.nq())?;
        Ok(Self {
            params,
            samples: 0,
            nominal: NominalModel::new(nominal),
            output: ControlOutput::new(nominal.nq()),
        })
    }
}

impl Law for ComputedTorque {
    type Params = ComputedTorqueParams;
    type State = SampleCount;

    fn params(&self) -> &ComputedTorqueParams {
        &self.params
    }

    fn set_params(&mut self, params: &ComputedTorqueParams) -> Result<(), ControlError> {
        params.validate(self.dof())?;
        self.params = params.clone();
        Ok(())
    }

    fn state(&self) -> SampleCount {
        SampleCount {
            samples: self.samples,
        }
    }

    fn restore(&mut self, state: &SampleCount) -> Result<(), ControlError> {
        self.samples = state.samples;
        Ok(())
    }
}

impl Controller for ComputedTorque {
    fn dof(&self) -> usize {
        self.nominal.dof()
    }

    fn reset(&mut self) {
        self.samples = 0;
    }

    fn step(&mut self, input: &ControlInput<'_>) -> Result<&ControlOutput, ControlError> {
        input.check(self.dof())?;
        let out = &mut self.output;
        let (kp, kd) = (&self.params.proportional_gain, &self.params.derivative_gain);
        for i in 0..out.dof() {
            let e = input.q_desired[i] - input.q[i];
            let ed = input.qd_desired[i] - input.qd[i];
            out.error[i] = e;
            out.error_rate[i] = ed;
            out.sliding[i] = 0.0;
            out.reference_acceleration[i] = input.qdd_desired[i] + kd[i] * ed + kp[i] * e;
        }
        self.nominal.inverse_dynamics(
            input.q,
            input.qd,
            &out.reference_acceleration,
            &mut out.equivalent,
        )?;
        out.robust.fill(0.0);
        out.emotional.fill(0.0);
        out.sum_parts()?;
        self.samples += 1;
        Ok(&self.output)
    }

    fn output(&self) -> &ControlOutput {
        &self.output
    }
}
