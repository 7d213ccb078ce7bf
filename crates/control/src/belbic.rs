//! The Morén–Balkenius amygdala/orbitofrontal-cortex model (\[MB00\], \[Luc04\]; dissertation
//! eqs. 60–64, SPEC §2.11) with one sensory channel per unit: one decoupled unit per joint.

use crate::error::ControlError;
use crate::validate::{NON_NEGATIVE, POSITIVE, is_non_negative, is_positive, per_joint, scalar};
use serde::{Deserialize, Serialize};

/// Learning rates of the amygdala and OFC weights (eqs. 63–64).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BelbicLearning {
    /// Amygdala learning rate α_B ≥ 0 (eq. 63; the paper's α, renamed: α is the sliding slope).
    /// 0 switches learning off; un-normalised updates diverge once α_B·SI² exceeds about 2.
    pub amygdala_rate: f64,
    /// Orbitofrontal learning rate β_B ≥ 0 (eq. 64; the paper's β).
    pub orbitofrontal_rate: f64,
    /// Normalised updates ΔG ← ΔG/(1 + SI²) (SPEC §2.11: a deviation, on by default), which
    /// keep the LMS-like updates bounded whatever the scale of SI.
    pub normalised: bool,
}

impl BelbicLearning {
    /// Checks both rates are finite and ≥ 0; `prefix` names the enclosing group.
    pub fn validate(&self, prefix: &str) -> Result<(), ControlError> {
        scalar(
            &format!("{prefix}amygdala_rate"),
            self.amygdala_rate,
            is_non_negative,
            NON_NEGATIVE,
        )?;
        scalar(
            &format!("{prefix}orbitofrontal_rate"),
            self.orbitofrontal_rate,
            is_non_negative,
            NON_NEGATIVE,
        )
    }
}

/// One amygdala/OFC unit with a single sensory channel: its two learned weights. With one
/// channel the sums of eqs. 60–64 collapse and MO = (G_A − G_OC)·SI.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BelbicUnit {
    /// Amygdala weight G_A (eq. 61); starts at 0.
    pub amygdala_gain: f64,
    /// Orbitofrontal weight G_OC (eq. 62); starts at 0.
    pub orbitofrontal_gain: f64,
}

/// The signals and weight increments of one BELBIC sample, all computed with the weights
/// before the update.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct BelbicUpdate {
    /// Amygdala output A = G_A·SI (eq. 61).
    pub amygdala_output: f64,
    /// Orbitofrontal output OC = G_OC·SI (eq. 62).
    pub orbitofrontal_output: f64,
    /// Model output MO = A − OC (eq. 60).
    pub model_output: f64,
    /// ΔG_A = α_B·SI·max(0, EC − A) (eq. 63), normalised if asked: the amygdala only learns
    /// upward toward the cue.
    pub amygdala_increment: f64,
    /// ΔG_OC = β_B·SI·(MO − EC) (eq. 64), normalised if asked.
    pub orbitofrontal_increment: f64,
}

impl BelbicUnit {
    /// Outputs and increments for sensory input SI and emotional cue EC (eqs. 60–64), without
    /// changing the weights.
    #[must_use = "did you mean learn()?"]
    pub fn update(
        &self,
        sensory_input: f64,
        emotional_cue: f64,
        learning: &BelbicLearning,
    ) -> BelbicUpdate {
        let si = sensory_input;
        let a = self.amygdala_gain * si;
        let oc = self.orbitofrontal_gain * si;
        let mo = a - oc;
        let mut da = learning.amygdala_rate * si * (emotional_cue - a).max(0.0);
        let mut doc = learning.orbitofrontal_rate * si * (mo - emotional_cue);
        if learning.normalised {
            let norm = 1.0 + si * si;
            da /= norm;
            doc /= norm;
        }
        BelbicUpdate {
            amygdala_output: a,
            orbitofrontal_output: oc,
            model_output: mo,
            amygdala_increment: da,
            orbitofrontal_increment: doc,
        }
    }

    /// The weights after the increments of `update`: G(k+1) = G(k) + ΔG(k).
    #[must_use]
    pub fn updated(&self, update: &BelbicUpdate) -> Self {
        Self {
            amygdala_gain: self.amygdala_gain + update.amygdala_increment,
            orbitofrontal_gain: self.orbitofrontal_gain + update.orbitofrontal_increment,
        }
    }

    /// One learning sample: computes [`BelbicUnit::update`] and applies it.
    pub fn learn(
        &mut self,
        sensory_input: f64,
        emotional_cue: f64,
        learning: &BelbicLearning,
    ) -> BelbicUpdate {
        let u = self.update(sensory_input, emotional_cue, learning);
        *self = self.updated(&u);
        u
    }
}

/// The BELBIC part of the BELBIC-SMC parameters: how SI and EC are weighted, and learning.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BelbicParams {
    /// Sensory weights μ_i > 0 (eq. 65).
    pub sensory_weight: Vec<f64>,
    /// Weights δ_i ≥ 0 of the previous emotional input in the cue (eq. 66).
    pub cue_control_weight: Vec<f64>,
    /// Learning rates and normalisation.
    pub learning: BelbicLearning,
}

impl BelbicParams {
    /// Checks the vectors have `dof` entries in range (fields reported as `belbic.…`).
    pub fn validate(&self, dof: usize) -> Result<(), ControlError> {
        per_joint(
            "belbic.",
            "sensory_weight",
            &self.sensory_weight,
            dof,
            is_positive,
            POSITIVE,
        )?;
        per_joint(
            "belbic.",
            "cue_control_weight",
            &self.cue_control_weight,
            dof,
            is_non_negative,
            NON_NEGATIVE,
        )?;
        self.learning.validate("belbic.learning.")
    }
}
