//! BELBIC-SMC: the equivalent control of SMC plus an emotional term u_p learned by one
//! BELBIC unit per joint, in the dissertation's literal form ("Law A", eqs. 65–69) and in the
//! sign-consistent variant of SPEC §2.12 ("Law B", a deviation).
//!
//! **Law A** (reproduction): SI_i(k) = μ_i(s_i(k) − s_i(k−1)) with s(−1) = s(0);
//! EC_i = γ_i SI_i + δ_i u_p,i(k−1) with γ_i = |e_i|; I_i ← clamp(I_i + T_s SI_i MO_i, −1, 1);
//! u_p,i = K_m,i I_i. It diverged in every setting SPEC §2.12 tried: with one channel
//! SI·MO = (G_A − G_OC) SI², so the integral's direction does not follow sign(s_i), and the
//! loop M₀ṡ = D − K_m I has no damping of s.
//!
//! **Law B** (working variant): SI_i = μ_i s_i; EC_i = |e_i| SI_i + δ_i u_p,i(k−1);
//! I_i ← clamp(I_i + T_s |SI_i MO_i|, 0, 1); u_p,i = K_m,i I_i tanh(s_i/Φ_i). BELBIC then
//! schedules a bounded switching gain (warm-up from 0 to K_m) on a smooth sign: close to
//! adaptive-gain boundary-layer SMC.
//!
//! In both, u_p(k) uses the integral after this sample's increment, I(k+1), so the current
//! sample acts without a one-sample delay; the weights learn after MO(k) is formed.

use crate::belbic::{BelbicParams, BelbicUnit};
use crate::error::ControlError;
use crate::law::{ControlInput, ControlOutput, Controller, Law};
use crate::nominal::NominalModel;
use crate::validate::{
    NON_NEGATIVE, POSITIVE, is_non_negative, is_positive, per_joint, state_vector,
};
use modex_kinematics::Model;
use serde::{Deserialize, Serialize};

/// The reading of γ_i in the emotional cue EC_i = γ_i SI_i + δ_i u_p,i (eq. 67).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum CueErrorWeight {
    /// γ_i = |e_i|, the magnitude of joint i's tracking error (SPEC decision, default).
    AbsoluteError,
    /// γ_i = ‖x(k) − x(k−1)‖₂ with x = (q, q̇), the norm of the state increment (the paper's
    /// printed "√Σ(x_i − x_{i−1})²"), the same for every joint; 0 at the first sample.
    StateIncrement,
}

/// Parameters of BELBIC-SMC Law A (eqs. 65–69 literally).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BelbicSmcLawAParams {
    /// Sliding slopes Λ = diag(α_i) > 0 (eq. 55), 1/s.
    pub sliding_slope: Vec<f64>,
    /// Emotional gains K_m,i ≥ 0 (eq. 68), N or N·m; |u_p,i| ≤ K_m,i.
    pub emotional_gain: Vec<f64>,
    /// SI and EC weights and the learning rates.
    pub belbic: BelbicParams,
    /// The reading of γ_i (eq. 67).
    pub cue_error_weight: CueErrorWeight,
}

impl BelbicSmcLawAParams {
    /// SPEC E8 with the §2.12 defaults: α = 5, K_m = K_r = (4 N, 2, 1.5 N·m), μ = 1,
    /// α_B = 0.1, β_B = 0.2, δ = 0.1, γ = |e|, normalised learning.
    #[must_use]
    pub fn e8() -> Self {
        Self::defaults(vec![5.0; 3], vec![4.0, 2.0, 1.5])
    }

    /// SPEC E9 with the §2.12 defaults: α = 10, K_m = K_r = (10 N, 5, 5, 10 N, 5, 2.5, 2.5).
    #[must_use]
    pub fn e9() -> Self {
        Self::defaults(vec![10.0; 7], vec![10.0, 5.0, 5.0, 10.0, 5.0, 2.5, 2.5])
    }

    fn defaults(sliding_slope: Vec<f64>, emotional_gain: Vec<f64>) -> Self {
        let n = sliding_slope.len();
        Self {
            sliding_slope,
            emotional_gain,
            belbic: BelbicParams {
                sensory_weight: vec![1.0; n],
                cue_control_weight: vec![0.1; n],
                learning: crate::belbic::BelbicLearning {
                    amygdala_rate: 0.1,
                    orbitofrontal_rate: 0.2,
                    normalised: true,
                },
            },
            cue_error_weight: CueErrorWeight::AbsoluteError,
        }
    }

    /// Checks every vector has `dof` entries in range.
    pub fn validate(&self, dof: usize) -> Result<(), ControlError> {
        check_common(&self.sliding_slope, &self.emotional_gain, &self.belbic, dof)
    }
}

/// Parameters of BELBIC-SMC Law B (the sign-consistent variant of SPEC §2.12).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BelbicSmcLawBParams {
    /// Sliding slopes Λ = diag(α_i) > 0 (eq. 55), 1/s.
    pub sliding_slope: Vec<f64>,
    /// Emotional gains K_m,i ≥ 0, N or N·m; |u_p,i| ≤ K_m,i.
    pub emotional_gain: Vec<f64>,
    /// SI and EC weights and the learning rates.
    pub belbic: BelbicParams,
    /// Widths Φ_i > 0 of the smooth sign tanh(s_i/Φ_i) (units of s: m/s or rad/s).
    pub boundary_layer: Vec<f64>,
}

impl BelbicSmcLawBParams {
    /// SPEC E8, Law B as verified in §2.12: α = 5, K_m = (4 N, 2, 1.5 N·m), μ = 10, α_B = 1,
    /// β_B = 0.5, δ = 0, Φ = (0.05 m/s, 0.5 rad/s, 0.5 rad/s), normalised learning.
    #[must_use]
    pub fn e8() -> Self {
        Self::defaults(vec![5.0; 3], vec![4.0, 2.0, 1.5], vec![0.05, 0.5, 0.5])
    }

    /// SPEC E9 gains (α = 10, K_m = K_r) with the E8 Law B learning settings. The SPEC gives
    /// no E9 boundary layer: Φ = 0.05 m/s for the prismatic and 0.5 rad/s for the revolute
    /// joints follows E8 and is an assumption of this crate.
    #[must_use]
    pub fn e9() -> Self {
        Self::defaults(
            vec![10.0; 7],
            vec![10.0, 5.0, 5.0, 10.0, 5.0, 2.5, 2.5],
            vec![0.05, 0.5, 0.5, 0.05, 0.5, 0.5, 0.5],
        )
    }

    fn defaults(
        sliding_slope: Vec<f64>,
        emotional_gain: Vec<f64>,
        boundary_layer: Vec<f64>,
    ) -> Self {
        let n = sliding_slope.len();
        Self {
            sliding_slope,
            emotional_gain,
            belbic: BelbicParams {
                sensory_weight: vec![10.0; n],
                cue_control_weight: vec![0.0; n],
                learning: crate::belbic::BelbicLearning {
                    amygdala_rate: 1.0,
                    orbitofrontal_rate: 0.5,
                    normalised: true,
                },
            },
            boundary_layer,
        }
    }

    /// Checks every vector has `dof` entries in range.
    pub fn validate(&self, dof: usize) -> Result<(), ControlError> {
        check_common(&self.sliding_slope, &self.emotional_gain, &self.belbic, dof)?;
        per_joint(
            "",
            "boundary_layer",
            &self.boundary_layer,
            dof,
            is_positive,
            POSITIVE,
        )
    }
}

fn check_common(
    sliding_slope: &[f64],
    emotional_gain: &[f64],
    belbic: &BelbicParams,
    dof: usize,
) -> Result<(), ControlError> {
    per_joint(
        "",
        "sliding_slope",
        sliding_slope,
        dof,
        is_positive,
        POSITIVE,
    )?;
    per_joint(
        "",
        "emotional_gain",
        emotional_gain,
        dof,
        is_non_negative,
        NON_NEGATIVE,
    )?;
    belbic.validate(dof)
}

/// The memory of a BELBIC-SMC controller: weights, integrals and the previous sample's signals.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BelbicSmcState {
    /// Control samples taken since the last reset, k.
    pub samples: u64,
    /// The amygdala and OFC weights of each joint's unit (G_A, G_OC), initially 0.
    pub units: Vec<BelbicUnit>,
    /// The clamped integral I_i: of SI·MO in [−1, 1] (Law A), of |SI·MO| in [0, 1] (Law B).
    pub integral: Vec<f64>,
    /// s(k−1), for Law A's backward difference.
    pub previous_sliding: Vec<f64>,
    /// u_p(k−1), the δ_i u_p,i term of the emotional cue (eq. 66).
    pub previous_emotional: Vec<f64>,
    /// q(k−1), for the state-increment reading of γ.
    pub previous_q: Vec<f64>,
    /// q̇(k−1), for the state-increment reading of γ.
    pub previous_qd: Vec<f64>,
}

impl BelbicSmcState {
    /// The initial state for `dof` joints: every weight, integral and memory zero.
    #[must_use]
    pub fn new(dof: usize) -> Self {
        Self {
            samples: 0,
            units: vec![BelbicUnit::default(); dof],
            integral: vec![0.0; dof],
            previous_sliding: vec![0.0; dof],
            previous_emotional: vec![0.0; dof],
            previous_q: vec![0.0; dof],
            previous_qd: vec![0.0; dof],
        }
    }

    /// Checks sizes, finiteness and that the integral lies in `[low, high]`.
    fn check(&self, dof: usize, (low, high): (f64, f64)) -> Result<(), ControlError> {
        if self.units.len() != dof {
            return Err(ControlError::InvalidState {
                field: "units",
                problem: format!("has {} entries, expected {dof}", self.units.len()),
            });
        }
        if let Some(i) = self
            .units
            .iter()
            .position(|u| !u.amygdala_gain.is_finite() || !u.orbitofrontal_gain.is_finite())
        {
            return Err(ControlError::InvalidState {
                field: "units",
                problem: format!("unit {i} has a non-finite weight: {:?}", self.units[i]),
            });
        }
        for (field, v) in [
            ("integral", &self.integral),
            ("previous_sliding", &self.previous_sliding),
            ("previous_emotional", &self.previous_emotional),
            ("previous_q", &self.previous_q),
            ("previous_qd", &self.previous_qd),
        ] {
            state_vector(field, v, dof)?;
        }
        if let Some(i) = self
            .integral
            .iter()
            .position(|&x| !(low..=high).contains(&x))
        {
            return Err(ControlError::InvalidState {
                field: "integral",
                problem: format!(
                    "entry {i} = {:?} is outside the clamp range [{low}, {high}]",
                    self.integral[i]
                ),
            });
        }
        Ok(())
    }
}

/// The BELBIC signals of the last sample, per joint, for logging.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BelbicSignals {
    /// Sensory input SI_i (eq. 65 for Law A, μ_i s_i for Law B).
    pub sensory_input: Vec<f64>,
    /// Emotional cue EC_i (eq. 66).
    pub emotional_cue: Vec<f64>,
    /// Amygdala output A_i = G_A,i SI_i.
    pub amygdala_output: Vec<f64>,
    /// Orbitofrontal output OC_i = G_OC,i SI_i.
    pub orbitofrontal_output: Vec<f64>,
    /// Model output MO_i = A_i − OC_i (eq. 60).
    pub model_output: Vec<f64>,
}

impl BelbicSignals {
    fn new(dof: usize) -> Self {
        Self {
            sensory_input: vec![0.0; dof],
            emotional_cue: vec![0.0; dof],
            amygdala_output: vec![0.0; dof],
            orbitofrontal_output: vec![0.0; dof],
            model_output: vec![0.0; dof],
        }
    }
}

/// What differs between the two laws inside one sample.
#[derive(Clone, Copy)]
enum Variant<'a> {
    A(CueErrorWeight),
    B { boundary_layer: &'a [f64] },
}

const LAW_A_CLAMP: (f64, f64) = (-1.0, 1.0);
const LAW_B_CLAMP: (f64, f64) = (0.0, 1.0);

/// The machinery both laws share: nominal model, state (and a spare to write the next one
/// into, so a failing sample leaves the state untouched), output and signals.
#[derive(Clone, Debug)]
struct Core {
    nominal: NominalModel,
    state: BelbicSmcState,
    next: BelbicSmcState,
    output: ControlOutput,
    signals: BelbicSignals,
}

impl Core {
    fn new(nominal: &Model) -> Self {
        let n = nominal.nq();
        Self {
            nominal: NominalModel::new(nominal),
            state: BelbicSmcState::new(n),
            next: BelbicSmcState::new(n),
            output: ControlOutput::new(n),
            signals: BelbicSignals::new(n),
        }
    }

    fn dof(&self) -> usize {
        self.nominal.dof()
    }

    fn step(
        &mut self,
        input: &ControlInput<'_>,
        sliding_slope: &[f64],
        emotional_gain: &[f64],
        belbic: &BelbicParams,
        variant: Variant<'_>,
    ) -> Result<(), ControlError> {
        input.check(self.dof())?;
        let out = &mut self.output;
        out.track_sliding(input, sliding_slope);
        self.nominal.inverse_dynamics(
            input.q,
            input.qd,
            &out.reference_acceleration,
            &mut out.equivalent,
        )?;
        let (state, next, sig) = (&self.state, &mut self.next, &mut self.signals);
        let first = state.samples == 0;
        let state_increment = if first {
            0.0
        } else {
            let mut sum = 0.0;
            for i in 0..out.dof() {
                let dq = input.q[i] - state.previous_q[i];
                let dqd = input.qd[i] - state.previous_qd[i];
                sum += dq * dq + dqd * dqd;
            }
            sum.sqrt()
        };
        let ts = input.sample_time;
        for i in 0..out.dof() {
            let s = out.sliding[i];
            let abs_e = out.error[i].abs();
            let mu = belbic.sensory_weight[i];
            let (si, gamma) = match variant {
                Variant::A(weight) => {
                    // s(−1) = s(0): the first backward difference is zero.
                    let s_prev = if first { s } else { state.previous_sliding[i] };
                    let gamma = match weight {
                        CueErrorWeight::AbsoluteError => abs_e,
                        CueErrorWeight::StateIncrement => state_increment,
                    };
                    (mu * (s - s_prev), gamma)
                }
                Variant::B { .. } => (mu * s, abs_e),
            };
            let ec = gamma * si + belbic.cue_control_weight[i] * state.previous_emotional[i];
            let unit = &state.units[i];
            let upd = unit.update(si, ec, &belbic.learning);
            let mo = upd.model_output;
            let (integral, up) = match variant {
                Variant::A(_) => {
                    let (lo, hi) = LAW_A_CLAMP;
                    let integral = (state.integral[i] + ts * si * mo).clamp(lo, hi);
                    (integral, emotional_gain[i] * integral)
                }
                Variant::B { boundary_layer } => {
                    let (lo, hi) = LAW_B_CLAMP;
                    let integral = (state.integral[i] + ts * (si * mo).abs()).clamp(lo, hi);
                    (
                        integral,
                        emotional_gain[i] * integral * (s / boundary_layer[i]).tanh(),
                    )
                }
            };
            let unit = unit.updated(&upd);
            for (what, value) in [
                ("amygdala_gain", unit.amygdala_gain),
                ("orbitofrontal_gain", unit.orbitofrontal_gain),
                ("emotional_integral", integral),
            ] {
                if !value.is_finite() {
                    return Err(ControlError::NotFinite {
                        what,
                        index: i,
                        value,
                    });
                }
            }
            next.units[i] = unit;
            next.integral[i] = integral;
            next.previous_sliding[i] = s;
            next.previous_emotional[i] = up;
            next.previous_q[i] = input.q[i];
            next.previous_qd[i] = input.qd[i];
            sig.sensory_input[i] = si;
            sig.emotional_cue[i] = ec;
            sig.amygdala_output[i] = upd.amygdala_output;
            sig.orbitofrontal_output[i] = upd.orbitofrontal_output;
            sig.model_output[i] = mo;
            out.robust[i] = 0.0;
            out.emotional[i] = up;
        }
        out.sum_parts()?;
        next.samples = state.samples + 1;
        std::mem::swap(&mut self.state, &mut self.next);
        Ok(())
    }

    fn restore(&mut self, state: &BelbicSmcState, clamp: (f64, f64)) -> Result<(), ControlError> {
        state.check(self.dof(), clamp)?;
        self.state.clone_from(state);
        Ok(())
    }

    fn reset(&mut self) {
        self.state = BelbicSmcState::new(self.dof());
    }
}

/// BELBIC-SMC **Law A**: the dissertation's eqs. 65–69 taken literally, for reproduction.
/// Expect divergence (SPEC §2.12); the sign-consistent variant is [`BelbicSmcLawB`].
#[derive(Clone, Debug)]
pub struct BelbicSmcLawA {
    params: BelbicSmcLawAParams,
    core: Core,
}

impl BelbicSmcLawA {
    /// The nominal model, for the registry's gravity setter.
    pub(crate) fn nominal_mut(&mut self) -> &mut NominalModel {
        &mut self.core.nominal
    }

    /// Law A on the nominal model with validated parameters, in the initial state.
    pub fn new(nominal: &Model, params: BelbicSmcLawAParams) -> Result<Self, ControlError> {
        params.validate(nominal.nq())?;
        Ok(Self {
            params,
            core: Core::new(nominal),
        })
    }

    /// The current state (weights, integrals, memories), without copying it.
    #[must_use]
    pub fn current_state(&self) -> &BelbicSmcState {
        &self.core.state
    }

    /// The BELBIC signals of the last sample.
    #[must_use]
    pub fn signals(&self) -> &BelbicSignals {
        &self.core.signals
    }
}

impl Law for BelbicSmcLawA {
    type Params = BelbicSmcLawAParams;
    type State = BelbicSmcState;

    fn params(&self) -> &BelbicSmcLawAParams {
        &self.params
    }

    fn set_params(&mut self, params: &BelbicSmcLawAParams) -> Result<(), ControlError> {
        params.validate(self.dof())?;
        self.params = params.clone();
        Ok(())
    }

    fn state(&self) -> BelbicSmcState {
        self.core.state.clone()
    }

    fn restore(&mut self, state: &BelbicSmcState) -> Result<(), ControlError> {
        self.core.restore(state, LAW_A_CLAMP)
    }
}

impl Controller for BelbicSmcLawA {
    fn dof(&self) -> usize {
        self.core.dof()
    }

    fn reset(&mut self) {
        self.core.reset();
    }

    fn step(&mut self, input: &ControlInput<'_>) -> Result<&ControlOutput, ControlError> {
        let p = &self.params;
        self.core.step(
            input,
            &p.sliding_slope,
            &p.emotional_gain,
            &p.belbic,
            Variant::A(p.cue_error_weight),
        )?;
        Ok(&self.core.output)
    }

    fn output(&self) -> &ControlOutput {
        &self.core.output
    }
}

/// BELBIC-SMC **Law B**: the sign-consistent variant of SPEC §2.12 (a deviation from the
/// dissertation): u_p,i = K_m,i I_i tanh(s_i/Φ_i) with I_i the clamped integral of |SI_i MO_i|.
#[derive(Clone, Debug)]
pub struct BelbicSmcLawB {
    params: BelbicSmcLawBParams,
    core: Core,
}

impl BelbicSmcLawB {
    /// The nominal model, for the registry's gravity setter.
    pub(crate) fn nominal_mut(&mut self) -> &mut NominalModel {
        &mut self.core.nominal
    }

    /// Law B on the nominal model with validated parameters, in the initial state.
    pub fn new(nominal: &Model, params: BelbicSmcLawBParams) -> Result<Self, ControlError> {
        params.validate(nominal.nq())?;
        Ok(Self {
            params,
            core: Core::new(nominal),
        })
    }

    /// The current state (weights, integrals, memories), without copying it.
    #[must_use]
    pub fn current_state(&self) -> &BelbicSmcState {
        &self.core.state
    }

    /// The BELBIC signals of the last sample.
    #[must_use]
    pub fn signals(&self) -> &BelbicSignals {
        &self.core.signals
    }
}

impl Law for BelbicSmcLawB {
    type Params = BelbicSmcLawBParams;
    type State = BelbicSmcState;

    fn params(&self) -> &BelbicSmcLawBParams {
        &self.params
    }

    fn set_params(&mut self, params: &BelbicSmcLawBParams) -> Result<(), ControlError> {
        params.validate(self.dof())?;
        self.params = params.clone();
        Ok(())
    }

    fn state(&self) -> BelbicSmcState {
        self.core.state.clone()
    }

    fn restore(&mut self, state: &BelbicSmcState) -> Result<(), ControlError> {
        self.core.restore(state, LAW_B_CLAMP)
    }
}

impl Controller for BelbicSmcLawB {
    fn dof(&self) -> usize {
        self.core.dof()
    }

    fn reset(&mut self) {
        self.core.reset();
    }

    fn step(&mut self, input: &ControlInput<'_>) -> Result<&ControlOutput, ControlError> {
        let p = &self.params;
        self.core.step(
            input,
            &p.sliding_slope,
            &p.emotional_gain,
            &p.belbic,
            Variant::B {
                boundary_layer: &p.boundary_layer,
            },
        )?;
        Ok(&self.core.output)
    }

    fn output(&self) -> &ControlOutput {
        &self.core.output
    }
}
