//! Conventional sliding-mode control (dissertation eqs. 55–59, SPEC §2.10): s = ė + Λe,
//! u = u_n + u_r with u_n = f₀ + M₀(q̈_d + Λė) and u_r = K_r sign(s), or the boundary-layer
//! switch K_r sat(s/Φ) of \[SL91\].

use crate::error::ControlError;
use crate::law::{ControlInput, ControlOutput, Controller, Law, SampleCount};
use crate::nominal::NominalModel;
use crate::validate::{NON_NEGATIVE, POSITIVE, is_non_negative, is_positive, per_joint};
use modex_kinematics::Model;
use serde::{Deserialize, Serialize};

/// sign(x) with sign(0) = 0: on the surface the switch rests, so an exact start s(0) = 0 is
/// not kicked off it (f64::signum would return ±1 at ±0).
#[inline]
#[must_use]
pub fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// The saturation sat(x) = clamp(x, −1, 1) of the boundary-layer switch.
#[inline]
#[must_use]
pub fn saturation(x: f64) -> f64 {
    x.clamp(-1.0, 1.0)
}

/// The switching function of u_r.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum SwitchingFunction {
    /// K_r sign(s) (eq. 58): the paper's discontinuous switch.
    Sign,
    /// K_r sat(s/Φ) (\[SL91\]): continuous inside the boundary layer |s| ≤ Φ.
    Saturation {
        /// Boundary-layer widths Φ_i > 0, per joint (units of s: m/s or rad/s).
        boundary_layer: Vec<f64>,
    },
}

/// Parameters of conventional SMC (eqs. 55–59).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SmcParams {
    /// Sliding slopes Λ = diag(α_i) > 0 (eq. 55), 1/s.
    pub sliding_slope: Vec<f64>,
    /// Switching gains K_r = diag(k_i) ≥ 0 (eq. 58), N or N·m; zero leaves the equivalent
    /// control alone (SPEC check 38).
    pub switching_gain: Vec<f64>,
    /// Sign or boundary-layer switch.
    pub switching: SwitchingFunction,
}

impl SmcParams {
    /// SPEC E8 (single 3-DOF module): α = 5, K_r = (4 N, 2 N·m, 1.5 N·m), sign switch.
    #[must_use]
    pub fn e8() -> Self {
        Self {
            sliding_slope: vec![5.0; 3],
            switching_gain: vec![4.0, 2.0, 1.5],
            switching: SwitchingFunction::Sign,
        }
    }

    /// SPEC E9 (7-DOF robot): α = 10, K_r = (10 N, 5, 5, 10 N, 5, 2.5, 2.5 N·m), sign switch.
    #[must_use]
    pub fn e9() -> Self {
        Self {
            sliding_slope: vec![10.0; 7],
            switching_gain: vec![10.0, 5.0, 5.0, 10.0, 5.0, 2.5, 2.5],
            switching: SwitchingFunction::Sign,
        }
    }

    /// The same parameters with the boundary-layer switch K_r sat(s/Φ).
    #[must_use]
    pub fn with_boundary_layer(mut self, boundary_layer: Vec<f64>) -> Self {
        self.switching = SwitchingFunction::Saturation { boundary_layer };
        self
    }

    /// Checks every vector has `dof` entries in range.
    pub fn validate(&self, dof: usize) -> Result<(), ControlError> {
        per_joint(
            "",
            "sliding_slope",
            &self.sliding_slope,
            dof,
            is_positive,
            POSITIVE,
        )?;
        per_joint(
            "",
            "switching_gain",
            &self.switching_gain,
            dof,
            is_non_negative,
            NON_NEGATIVE,
        )?;
        if let SwitchingFunction::Saturation { boundary_layer } = &self.switching {
            per_joint(
                "switching.",
                "boundary_layer",
                boundary_layer,
                dof,
                is_positive,
                POSITIVE,
            )?;
        }
        Ok(())
    }
}

/// Conventional SMC: u = f₀ + M₀(q̈_d + Λė) + K_r sign(s) (eq. 59), or with sat(s/Φ).
#[derive(Clone, Debug)]
pub struct Smc {
    params: SmcParams,
    samples: u64,
    nominal: NominalModel,
    output: ControlOutput,
}

impl Smc {
    /// The nominal model, for the registry's gravity setter.
    pub(crate) fn nominal_mut(&mut self) -> &mut NominalModel {
        &mut self.nominal
    }

    /// SMC on the nominal model with validated parameters.
    pub fn new(nominal: &Model, params: SmcParams) -> Result<Self, ControlError> {
        params.validate(nominal.nq())?;
        Ok(Self {
            params,
            samples: 0,
            nominal: NominalModel::new(nominal),
            output: ControlOutput::new(nominal.nq()),
        })
    }

    /// Control samples taken since the last reset.
    #[must_use]
    pub fn samples(&self) -> u64 {
        self.samples
    }
}

impl Law for Smc {
    type Params = SmcParams;
    type State = SampleCount;

    fn params(&self) -> &SmcParams {
        &self.params
    }

    fn set_params(&mut self, params: &SmcParams) -> Result<(), ControlError> {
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

impl Controller for Smc {
    fn dof(&self) -> usize {
        self.nominal.dof()
    }

    fn reset(&mut self) {
        self.samples = 0;
    }

    fn step(&mut self, input: &ControlInput<'_>) -> Result<&ControlOutput, ControlError> {
        input.check(self.dof())?;
        let out = &mut self.output;
        out.track_sliding(input, &self.params.sliding_slope);
        self.nominal.inverse_dynamics(
            input.q,
            input.qd,
            &out.reference_acceleration,
            &mut out.equivalent,
        )?;
        let k = &self.params.switching_gain;
        match &self.params.switching {
            SwitchingFunction::Sign => {
                for i in 0..out.dof() {
                    out.robust[i] = k[i] * sign(out.sliding[i]);
                }
            }
            SwitchingFunction::Saturation { boundary_layer } => {
                for i in 0..out.dof() {
                    out.robust[i] = k[i] * saturation(out.sliding[i] / boundary_layer[i]);
                }
            }
        }
        out.emotional.fill(0.0);
        out.sum_parts()?;
        self.samples += 1;
        Ok(&self.output)
    }

    fn output(&self) -> &ControlOutput {
        &self.output
    }
}
