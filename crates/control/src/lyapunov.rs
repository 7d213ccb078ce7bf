//! The Lyapunov gain condition of SMC (dissertation eqs. 70–76 as corrected in SPEC §2.13) and
//! a runtime monitor of the reaching condition in sampled runs (SPEC check 43).
//!
//! With V_i = ½s_i² and the row-i dynamics of eq. 72, s_iṡ_i ≤ −η_i|s_i| holds whenever
//! sign(s_i)·u_i ≥ Ψ_i, where
//! Ψ_i = m_ii|q̈_d,i + α_iė_i| + |f₀,i| + |D_i| + Σ_{j≠i}|m_ij||q̈_j| + m_iiη_i.
//! With u_i = u_n,i + k_i sign(s_i) this asks k_i ≥ Ψ_i − u_n,i when s_i > 0 (case 1) and
//! k_i ≥ Ψ_i + u_n,i when s_i < 0 (case 2): k_i ≥ Ψ_i + |u_n,i| covers both. The bound is
//! conservative (u_n already cancels f₀ and M₀q̈_r); it is a monitor, not a guarantee.

use crate::error::ControlError;
use crate::law::ControlOutput;
use crate::nominal::NominalModel;
use crate::validate::{NON_NEGATIVE, POSITIVE, is_non_negative, is_positive, per_joint, scalar};
use modex_dynamics::{crba, nonlinear_effects, rnea};
use modex_kinematics::Model;
use serde::{Deserialize, Serialize};

/// Bounds (or instantaneous magnitudes) of the terms of Ψ_i for one joint, SI units.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GainConditionTerms {
    /// Nominal diagonal inertia m_ii > 0 (kg or kg·m²).
    pub inertia: f64,
    /// |q̈_d,i + α_iė_i|: the reference acceleration the equivalent control realises.
    pub reference_acceleration: f64,
    /// |f₀,i| = |(C₀q̇ + g₀)_i|, the nominal bias.
    pub nominal_bias: f64,
    /// |D_i| with D = ΔMq̈ + ΔCq̇ + Δg + τ_d: model error and disturbance (SPEC §2.9).
    pub lumped_uncertainty: f64,
    /// Σ_{j≠i}|m_ij||q̈_j|, the inertial coupling to the other joints.
    pub coupling: f64,
    /// Reaching rate η_i ≥ 0 of s_iṡ_i ≤ −η_i|s_i| (η > 0 for finite-time reaching).
    pub reaching_rate: f64,
    /// |u_n,i|, the magnitude of the equivalent control.
    pub equivalent_control: f64,
}

/// The gains the corrected eq. 76 asks for, given Ψ_i and u_n,i.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SwitchingGainBound {
    /// Case 1 (s_i > 0): k_i ≥ Ψ_i − u_n,i.
    pub positive_sliding: f64,
    /// Case 2 (s_i < 0): k_i ≥ Ψ_i + u_n,i (the paper prints this with the bracket negated).
    pub negative_sliding: f64,
    /// Both cases: k_i ≥ Ψ_i + |u_n,i|.
    pub sufficient: f64,
}

impl GainConditionTerms {
    /// Checks every entry is finite and ≥ 0 and the inertia is > 0; `joint` names the row.
    pub fn validate(&self, joint: usize) -> Result<(), ControlError> {
        scalar(
            &format!("bounds[{joint}].inertia"),
            self.inertia,
            is_positive,
            POSITIVE,
        )?;
        for (name, v) in [
            ("reference_acceleration", self.reference_acceleration),
            ("nominal_bias", self.nominal_bias),
            ("lumped_uncertainty", self.lumped_uncertainty),
            ("coupling", self.coupling),
            ("reaching_rate", self.reaching_rate),
            ("equivalent_control", self.equivalent_control),
        ] {
            scalar(
                &format!("bounds[{joint}].{name}"),
                v,
                is_non_negative,
                NON_NEGATIVE,
            )?;
        }
        Ok(())
    }

    /// Ψ_i = m_ii|q̈_d,i + α_iė_i| + |f₀,i| + |D_i| + Σ_{j≠i}|m_ij||q̈_j| + m_iiη_i (SPEC §2.13).
    #[must_use]
    pub fn psi(&self) -> f64 {
        self.inertia * self.reference_acceleration
            + self.nominal_bias
            + self.lumped_uncertainty
            + self.coupling
            + self.inertia * self.reaching_rate
    }

    /// The minimal switching gain for either sign of s_i: Ψ_i + |u_n,i| (corrected eq. 76).
    #[must_use]
    pub fn minimal_switching_gain(&self) -> f64 {
        self.psi() + self.equivalent_control
    }
}

/// Case-wise gain bounds of the corrected eq. 76 for Ψ_i and a signed u_n,i.
#[must_use]
pub fn switching_gain_bound(psi: f64, equivalent_control: f64) -> SwitchingGainBound {
    SwitchingGainBound {
        positive_sliding: psi - equivalent_control,
        negative_sliding: psi + equivalent_control,
        sufficient: psi + equivalent_control.abs(),
    }
}

/// The minimal switching gain k_i ≥ Ψ_i + |u_n,i| of every joint, for bounds valid over the
/// motion considered.
pub fn minimal_switching_gains(bounds: &[GainConditionTerms]) -> Result<Vec<f64>, ControlError> {
    bounds
        .iter()
        .enumerate()
        .map(|(i, b)| {
            b.validate(i)?;
            Ok(b.minimal_switching_gain())
        })
        .collect()
}

/// The tighter gain for a diagonal M₀, where M₀ṡ = D − u_r decouples: k_i ≥ |D_i| + m_iiη_i
/// gives s_iṡ_i ≤ −η_i|s_i| exactly (with off-diagonal inertia it needs a dominance margin).
#[must_use]
pub fn diagonal_switching_gain(lumped_uncertainty: f64, inertia: f64, reaching_rate: f64) -> f64 {
    lumped_uncertainty.abs() + inertia * reaching_rate
}

/// Parameters of the reaching monitor.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MonitorParams {
    /// Reaching rates η_i ≥ 0 used in Ψ_i.
    pub reaching_rate: Vec<f64>,
    /// At most this many violations are kept in detail (all are counted); the buffer is
    /// reserved up front so that observing never allocates.
    pub max_recorded: usize,
}

/// One sample at which the reaching condition was expected and failed.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReachingViolation {
    /// Index of the sample k at which the condition was armed (0 = first observed sample).
    pub sample: u64,
    /// Joint i.
    pub joint: usize,
    /// s_i(k).
    pub sliding: f64,
    /// Δs_i = s_i(k+1) − s_i(k); the condition asks s_i·Δs_i < 0.
    pub sliding_increment: f64,
    /// k_i at sample k.
    pub switching_gain: f64,
    /// Ψ_i + |u_n,i| at sample k (≤ k_i, which armed the check).
    pub gain_bound: f64,
    /// The discrete band (k_i/m_ii)T_s that |s_i(k)| exceeded.
    pub band: f64,
}

/// What the monitor found so far.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ReachingReport {
    /// Samples observed.
    pub samples: u64,
    /// Per joint: samples at which the condition applied and was checked.
    pub checked: Vec<u64>,
    /// Per joint: how many of those failed.
    pub violations: Vec<u64>,
    /// The first `max_recorded` violations in detail.
    pub recorded: Vec<ReachingViolation>,
}

impl ReachingReport {
    /// Whether no check failed.
    #[must_use]
    pub fn holds(&self) -> bool {
        self.violations.iter().all(|&v| v == 0)
    }
}

/// A condition armed at one sample, resolved at the next.
#[derive(Clone, Copy, Debug)]
struct Armed {
    sliding: f64,
    switching_gain: f64,
    gain_bound: f64,
    band: f64,
}

/// One sample of a logged SMC run, as the monitor needs it.
#[derive(Clone, Copy, Debug)]
pub struct ReachingSample<'a> {
    /// Measured q(k).
    pub q: &'a [f64],
    /// Measured q̇(k).
    pub qd: &'a [f64],
    /// The plant's acceleration q̈(k) under the applied τ(k) (true model and disturbance).
    pub qdd: &'a [f64],
    /// The controller's output at sample k (s, u_n, q̈_r, τ).
    pub output: &'a ControlOutput,
    /// The switching gains k_i in force at sample k.
    pub switching_gain: &'a [f64],
    /// Sample time T_s (s).
    pub sample_time: f64,
}

/// Runtime monitor of the reaching condition (SPEC check 43): at a sample k where
/// k_i ≥ Ψ_i + |u_n,i| (Ψ_i with the true D_i) and |s_i| > (k_i/m_ii)T_s, s_i·Δs_i < 0 must
/// hold, Δs_i = s_i(k+1) − s_i(k). Violations are recorded, never raised.
///
/// D = M₀q̈ + f₀ − u is computed here from the plant's q̈, as SPEC §2.9 logs it: the
/// controller never sees it.
#[derive(Clone, Debug)]
pub struct ReachingMonitor {
    params: MonitorParams,
    nominal: NominalModel,
    armed: Vec<Option<Armed>>,
    psi: Vec<f64>,
    lumped: Vec<f64>,
    report: ReachingReport,
}

impl ReachingMonitor {
    /// A monitor on the controller's nominal model.
    pub fn new(nominal: &Model, params: MonitorParams) -> Result<Self, ControlError> {
        let n = nominal.nq();
        per_joint(
            "",
            "reaching_rate",
            &params.reaching_rate,
            n,
            is_non_negative,
            NON_NEGATIVE,
        )?;
        let report = ReachingReport {
            samples: 0,
            checked: vec![0; n],
            violations: vec![0; n],
            recorded: Vec::with_capacity(params.max_recorded),
        };
        Ok(Self {
            params,
            nominal: NominalModel::new(nominal),
            armed: vec![None; n],
            psi: vec![0.0; n],
            lumped: vec![0.0; n],
            report,
        })
    }

    /// The findings so far.
    #[must_use]
    pub fn report(&self) -> &ReachingReport {
        &self.report
    }

    /// Ψ_i at the last observed sample.
    #[must_use]
    pub fn psi(&self) -> &[f64] {
        &self.psi
    }

    /// D = M₀q̈ + f₀ − u at the last observed sample (SPEC §2.9's logged lumped uncertainty).
    #[must_use]
    pub fn lumped_uncertainty(&self) -> &[f64] {
        &self.lumped
    }

    /// Forgets every armed check and count.
    pub fn reset(&mut self) {
        self.armed.fill(None);
        self.report.samples = 0;
        self.report.checked.fill(0);
        self.report.violations.fill(0);
        self.report.recorded.clear();
    }

    /// Resolves the checks armed at the previous sample with this sample's s, then evaluates
    /// Ψ and arms the checks of this sample. Call once per control sample, in order.
    pub fn observe(&mut self, sample: &ReachingSample<'_>) -> Result<(), ControlError> {
        let n = self.nominal.dof();
        let out = sample.output;
        for (what, len) in [
            ("qdd", sample.qdd.len()),
            ("output", out.dof()),
            ("switching_gain", sample.switching_gain.len()),
        ] {
            if len != n {
                return Err(ControlError::DimensionMismatch {
                    what,
                    expected: n,
                    got: len,
                });
            }
        }
        if !(sample.sample_time > 0.0) || !sample.sample_time.is_finite() {
            return Err(ControlError::InvalidSampleTime {
                value: sample.sample_time,
            });
        }
        let k = self.report.samples;
        for i in 0..n {
            if let Some(a) = self.armed[i].take() {
                let ds = out.sliding[i] - a.sliding;
                self.report.checked[i] += 1;
                if !(a.sliding * ds < 0.0) {
                    self.report.violations[i] += 1;
                    if self.report.recorded.len() < self.params.max_recorded {
                        self.report.recorded.push(ReachingViolation {
                            sample: k - 1,
                            joint: i,
                            sliding: a.sliding,
                            sliding_increment: ds,
                            switching_gain: a.switching_gain,
                            gain_bound: a.gain_bound,
                            band: a.band,
                        });
                    }
                }
            }
        }
        let (model, data) = self.nominal.parts_mut();
        // D = M₀q̈ + f₀ − u: what the nominal model cannot explain of the plant's motion.
        let m0_qdd_f0 = rnea(model, data, sample.q, sample.qd, sample.qdd)?;
        for i in 0..n {
            self.lumped[i] = m0_qdd_f0[i] - out.tau[i];
        }
        crba(model, data, sample.q)?;
        nonlinear_effects(model, data, sample.q, sample.qd)?;
        let f0 = &data.tau;
        for i in 0..n {
            let m = &data.mass_matrix[i * n..(i + 1) * n];
            let coupling: f64 = (0..n)
                .filter(|&j| j != i)
                .map(|j| m[j].abs() * sample.qdd[j].abs())
                .sum();
            let b = GainConditionTerms {
                inertia: m[i],
                reference_acceleration: out.reference_acceleration[i].abs(),
                nominal_bias: f0[i].abs(),
                lumped_uncertainty: self.lumped[i].abs(),
                coupling,
                reaching_rate: self.params.reaching_rate[i],
                equivalent_control: out.equivalent[i].abs(),
            };
            self.psi[i] = b.psi();
            let gain = sample.switching_gain[i];
            let bound = b.minimal_switching_gain();
            let band = gain / m[i] * sample.sample_time;
            if gain >= bound && out.sliding[i].abs() > band {
                self.armed[i] = Some(Armed {
                    sliding: out.sliding[i],
                    switching_gain: gain,
                    gain_bound: bound,
                    band,
                });
            }
        }
        self.report.samples += 1;
        Ok(())
    }
}
