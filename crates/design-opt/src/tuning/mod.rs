//! Controller tuning (the dissertation's future work, "parameter tuning techniques"): for a
//! robot, a joint reference, an uncertainty distribution and a disturbance, search a
//! controller's parameters with NSGA-II for the error–chattering trade-off over seeded
//! Monte-Carlo draws of the plant.
//!
//! - **Objectives** (both minimised). Tracking error: per draw, the worst joint's RMS error
//!   over the last complete cycle (the whole run without cycles), each joint divided by its
//!   `error_scale` so that metres and radians compare; chattering: per draw, the total
//!   variation per second of the robust input, summed over the joints. Each is aggregated
//!   over the draws (worst draw, or mean).
//! - **Constraints** (constrained domination, see [`crate::nsga2`]): no draw may diverge (a
//!   diverged draw adds 1 + the share of the run it did not reach), and no joint's |u| may
//!   exceed its torque limit (each adds its excess ratio max(0, |u|max/limit − 1)).
//! - **Draws.** Draw d's plant has lengths and masses × (1 + δ), δ ~ U[−Δ, Δ] from
//!   `ChaCha8Rng::seed_from_u64(seed)` with `set_stream(d)`; its eq. 79 disturbance seed is
//!   the stream's next draw. Every candidate meets the same plants (common random numbers),
//!   so candidates differ by their gains only, and a result depends on (config, candidate,
//!   draw) alone — never on the thread or the shard.
//! - **Sharding.** One generation's evaluations are a [`TuningSweep`] of candidates × draws
//!   tasks, run in-process by [`tune`] or as shards on many machines and merged.

pub mod file;

use crate::error::DesignError;
use crate::nsga2::{Candidate, CandidateId, Nsga2, Nsga2Options, Variable};
use crate::pareto::Sense;
use modex_control::{ControllerParams, GainConditionTerms, diagonal_switching_gain};
use modex_dynamics::perturb::{ParameterFactors, perturbed_model};
use modex_kinematics::{Model, RobotDescription};
use modex_sim::{
    CaseStudyDisturbance, CosineReference, Disturbance, JointMetrics, JointReference, LoopOptions,
    NoDisturbance, Plant, RunReport, RunStatus, SampledJointReference, SingleLinkDisturbance,
    run_closed_loop,
};
use modex_sweep::Sweep;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The objectives' senses: tracking error and chattering, both minimised.
pub const SENSES: [Sense; 2] = [Sense::Minimise, Sense::Minimise];

/// Names of the objectives, in the order of [`Assessment::objectives`].
pub const OBJECTIVES: [&str; 2] = ["tracking_error", "chattering"];

/// The joint reference the controller tracks.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TrackingReference {
    /// q_d,j(t) = a_j (1 − cos(2πt/T_p)) (SPEC E8's form).
    Cosine(CosineReference),
    /// A sampled reference (a mission's IK output, a file), interpolated linearly.
    Sampled(SampledJointReference),
}

impl TrackingReference {
    /// The reference as the closed loop reads it.
    #[must_use]
    pub fn as_reference(&self) -> &dyn JointReference {
        match self {
            Self::Cosine(c) => c,
            Self::Sampled(s) => s,
        }
    }
}

/// The disturbance torque of every draw.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TuningDisturbance {
    /// None.
    None,
    /// Eq. 78 (SPEC E8, three joints).
    Eq78,
    /// Eq. 79 (SPEC E9, seven joints), its random factors held for `hold` s and seeded per
    /// draw.
    Eq79 {
        /// Hold period of the random factors (s).
        hold: f64,
    },
}

/// What a controller is tuned on: the robot, the reference, the loop and the draws.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrackingTask {
    /// The nominal robot (the controller's model; draws perturb it into plants).
    pub robot: RobotDescription,
    /// The reference; the plant starts at its value and rate at t = 0.
    pub reference: TrackingReference,
    /// The disturbance.
    pub disturbance: TuningDisturbance,
    /// Plant step, control rate, duration, cycle, integrator and divergence guard.
    pub options: LoopOptions,
    /// Largest relative change Δ of every length and mass, in [0, 1).
    pub uncertainty: f64,
    /// Monte-Carlo draws per evaluation (≥ 1).
    pub draws: u64,
    /// Seed of the draws.
    pub seed: u64,
}

/// How a gene maps to a parameter's value.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Scale {
    /// The gene is the value.
    Linear,
    /// The gene is log₁₀ of the value (for gains that span decades; bounds > 0).
    Log,
}

/// One searched parameter of the controller.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TunedParameter {
    /// The law's parameter, as scenario files name it (`sliding_slope`, `switching_gain`, …).
    pub parameter: String,
    /// One joint; `None`: every joint of a per-joint parameter (or the law's scalar).
    pub joint: Option<usize>,
    /// The value multiplies the base controller's value(s) instead of replacing them (keeps
    /// the ratios between joints, e.g. K_r = k·(4 N, 2 N·m, 1.5 N·m)).
    pub relative: bool,
    /// Smallest value (or factor).
    pub lower: f64,
    /// Largest value (or factor).
    pub upper: f64,
    /// Linear or logarithmic search.
    pub scale: Scale,
}

impl TunedParameter {
    /// The name of its decision variable, e.g. `switching_gain[2]` or `×sliding_slope`.
    #[must_use]
    pub fn name(&self) -> String {
        let base = match self.joint {
            Some(j) => format!("{}[{j}]", self.parameter),
            None => self.parameter.clone(),
        };
        if self.relative {
            format!("{base} (factor)")
        } else {
            base
        }
    }

    fn variable(&self) -> Variable {
        match self.scale {
            Scale::Linear => Variable::continuous(&self.name(), self.lower, self.upper),
            Scale::Log => {
                Variable::continuous(&self.name(), self.lower.log10(), self.upper.log10())
            }
        }
    }

    /// The parameter's value (or factor) of a decoded gene.
    #[must_use]
    pub fn value(&self, gene: f64) -> f64 {
        match self.scale {
            Scale::Linear => gene,
            // Clamped so that 10^log10(upper) cannot land one ulp above the bound.
            Scale::Log => 10f64.powf(gene).clamp(self.lower, self.upper),
        }
    }
}

/// How the draws' values combine into an objective.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Aggregate {
    /// The worst draw (robust tuning).
    Worst,
    /// The mean over the draws.
    Mean,
}

/// How runs are scored.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scoring {
    /// Worst or mean over the draws.
    pub aggregate: Aggregate,
    /// Per joint, the error that counts as 1 (m or rad): the tracking error is
    /// max_j RMS_j / scale_j.
    pub error_scale: Vec<f64>,
    /// Per joint, the largest |u| allowed (N or N·m); `None`: unconstrained.
    pub torque_limit: Option<Vec<f64>>,
    /// The Lyapunov gain condition the switching gains must meet (none by default).
    #[serde(default, skip_serializing_if = "GainCondition::is_none")]
    pub gain_condition: GainCondition,
}

/// The Lyapunov gain condition (SPEC §2.13) as a tuning constraint, for the laws with a
/// switching term (SMC: K_r; BELBIC-SMC: K_m, for which it is necessary, not sufficient).
///
/// The lumped uncertainty a draw's controller must reject is evaluated along the reference
/// on that draw's plant: D(t) = τ_plant(q_d, q̇_d, q̈_d) + τ_d(t) − u_n(t), with u_n the
/// controller's own equivalent control at the reference state (its nominal model: the whole
/// chain, or a module's alone when decentralised). The required gain of joint i is the
/// largest bound over [`GAIN_CHECK_POINTS`] evenly spaced control samples (every sample of a
/// shorter run); each joint whose gain falls short adds required/k_i − 1 to the violation.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "form", deny_unknown_fields)]
pub enum GainCondition {
    /// No condition.
    #[default]
    None,
    /// k_i ≥ |D_i| + m_ii η_i: exact when M₀ is diagonal (SPEC's tighter form; with
    /// off-diagonal inertia it needs a dominance margin).
    Diagonal {
        /// Reaching rate η_i ≥ 0 per joint (m/s² or rad/s²).
        reaching_rate: Vec<f64>,
    },
    /// k_i ≥ Ψ_i + |u_n,i| (the corrected eq. 76): sufficient for either sign of s_i, and
    /// conservative. M₀ and f₀ are the whole nominal chain's.
    Sufficient {
        /// Reaching rate η_i ≥ 0 per joint (m/s² or rad/s²).
        reaching_rate: Vec<f64>,
    },
}

impl GainCondition {
    /// Whether no condition is asked for.
    #[must_use]
    pub fn is_none(&self) -> bool {
        matches!(self, Self::None)
    }

    /// The reaching rates η, when a condition is asked for.
    #[must_use]
    pub fn reaching_rate(&self) -> Option<&[f64]> {
        match self {
            Self::None => None,
            Self::Diagonal { reaching_rate } | Self::Sufficient { reaching_rate } => {
                Some(reaching_rate)
            }
        }
    }
}

/// The bound [`TaskEvaluator`] evaluates along the reference.
enum BoundForm<'a> {
    /// |D_i| + m_ii η_i.
    Diagonal(&'a [f64]),
    /// Ψ_i + |u_n,i|.
    Sufficient(&'a [f64]),
    /// |D_i| + Δ|τ_i| on the nominal chain.
    Nominal(f64),
}

/// Samples of the reference at which the gain condition is evaluated, at most.
pub const GAIN_CHECK_POINTS: u64 = 10_000;

/// Everything a tuning run depends on.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TuningConfig {
    /// Name of the run (output folder, reports).
    pub name: String,
    /// The task.
    pub task: TrackingTask,
    /// Label of the tuned controller (its files are named after it).
    pub label: String,
    /// The base controller: its law, and every parameter not searched.
    pub controller: ControllerParams,
    /// The searched parameters (the decision variables, in order).
    pub parameters: Vec<TunedParameter>,
    /// Scoring.
    pub scoring: Scoring,
    /// NSGA-II settings (population, generations, seed, operators).
    pub search: Nsga2Options,
}

/// What one draw of one candidate did.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DrawOutcome {
    /// The draw.
    pub draw: u64,
    /// Completed, or where it diverged.
    pub status: RunStatus,
    /// Simulated time reached (s).
    pub time: f64,
    /// Per joint: RMS error of the last complete cycle (of the run without cycles).
    pub last_cycle_rms_error: Vec<f64>,
    /// Per joint: total variation per second of the robust input.
    pub robust_tv_rate: Vec<f64>,
    /// Per joint: largest |u|.
    pub effort_max: Vec<f64>,
    /// Per joint: the switching gain the gain condition asks for on this draw's plant (the
    /// largest bound along the reference); empty without a condition.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub required_gain: Vec<f64>,
    /// Per joint: required gain / the candidate's gain (> 1: the condition fails); empty
    /// without a condition.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub gain_ratio: Vec<f64>,
}

impl DrawOutcome {
    fn of(draw: u64, status: RunStatus, time: f64, joints: &[JointMetrics]) -> Self {
        Self {
            draw,
            status,
            time,
            last_cycle_rms_error: joints
                .iter()
                .map(|j| j.cycle_rms_error.last().copied().unwrap_or(j.rms_error))
                .collect(),
            robust_tv_rate: joints.iter().map(|j| j.robust_tv_rate).collect(),
            effort_max: joints.iter().map(|j| j.effort_max).collect(),
            required_gain: Vec::new(),
            gain_ratio: Vec::new(),
        }
    }
}

/// A candidate's score over its draws.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Assessment {
    /// [tracking error, chattering] (see [`OBJECTIVES`]); the largest finite f64 where a
    /// diverged run left no finite value (the candidate is then infeasible).
    pub objectives: [f64; 2],
    /// Total constraint violation (0 = feasible).
    pub violation: f64,
    /// Draws that diverged.
    pub diverged_draws: u64,
    /// Largest |u|/limit over joints and draws (`None` without limits).
    pub torque_utilisation: Option<f64>,
    /// Largest required/actual switching gain over joints and draws (`None` without a gain
    /// condition; > 1: the condition fails).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gain_ratio: Option<f64>,
}

impl Assessment {
    /// Whether every draw completed within the torque limits.
    #[must_use]
    pub fn feasible(&self) -> bool {
        self.violation == 0.0
    }
}

/// A tracking task and its scoring, validated, with the nominal model: runs any controller on
/// the task's draws and scores it (what a tuning run, or a comparison of laws, evaluates).
#[derive(Clone, Debug)]
pub struct TaskEvaluator {
    task: TrackingTask,
    scoring: Scoring,
    nominal: Model,
}

impl TaskEvaluator {
    /// Checks the task and the scoring: the robot builds, the reference, scales and limits
    /// have one entry per joint, the disturbance fits the robot, the loop settings are valid.
    pub fn new(task: TrackingTask, scoring: Scoring) -> Result<Self, DesignError> {
        let nominal = Model::from_description(&task.robot)?;
        let n = nominal.nq();
        if task.reference.as_reference().dof() != n {
            return Err(DesignError::DimensionMismatch {
                what: "task.reference (joints)".into(),
                expected: n,
                got: task.reference.as_reference().dof(),
            });
        }
        if !(0.0..1.0).contains(&task.uncertainty) {
            return Err(DesignError::invalid(
                "task.uncertainty",
                task.uncertainty,
                "in [0, 1)",
            ));
        }
        if task.draws == 0 || task.draws > u64::from(u32::MAX) {
            return Err(DesignError::invalid(
                "task.draws",
                task.draws as f64,
                "in 1..=2^32 - 1",
            ));
        }
        crate::error::check_positive("task.options.duration", task.options.duration)?;
        crate::error::check_positive("task.options.step", task.options.step)?;
        if let TuningDisturbance::Eq79 { hold } = task.disturbance {
            crate::error::check_positive("task.disturbance.hold", hold)?;
        }
        let wants = match task.disturbance {
            TuningDisturbance::None => None,
            TuningDisturbance::Eq78 => Some(3),
            TuningDisturbance::Eq79 { .. } => Some(7),
        };
        if let Some(w) = wants
            && w != n
        {
            return Err(DesignError::DimensionMismatch {
                what: "task.disturbance (eq. 78 is for 3 joints, eq. 79 for 7)".into(),
                expected: n,
                got: w,
            });
        }
        per_joint_positive("scoring.error_scale", &scoring.error_scale, n)?;
        if let Some(l) = &scoring.torque_limit {
            per_joint_positive("scoring.torque_limit", l, n)?;
        }
        if let Some(rates) = scoring.gain_condition.reaching_rate() {
            if rates.len() != n {
                return Err(DesignError::DimensionMismatch {
                    what: "scoring.gain_condition.reaching_rate".into(),
                    expected: n,
                    got: rates.len(),
                });
            }
            if let Some((i, r)) = rates
                .iter()
                .enumerate()
                .find(|(_, r)| !(r.is_finite() && **r >= 0.0))
            {
                return Err(DesignError::invalid(
                    format!("scoring.gain_condition.reaching_rate[{i}]"),
                    *r,
                    "finite and ≥ 0",
                ));
            }
        }
        Ok(Self {
            task,
            scoring,
            nominal,
        })
    }

    /// The task.
    #[must_use]
    pub fn task(&self) -> &TrackingTask {
        &self.task
    }

    /// The scoring.
    #[must_use]
    pub fn scoring(&self) -> &Scoring {
        &self.scoring
    }

    /// The controller's (nominal) model.
    #[must_use]
    pub fn nominal(&self) -> &Model {
        &self.nominal
    }

    /// The plant of draw `draw` and its eq. 79 disturbance seed (see the module docs).
    pub fn plant_of(&self, draw: u64) -> Result<(Model, u64), DesignError> {
        let task = &self.task;
        let mut rng = ChaCha8Rng::seed_from_u64(task.seed);
        rng.set_stream(draw);
        let factors = ParameterFactors::drawn(self.nominal.nq(), task.uncertainty, &mut rng);
        let disturbance_seed = rng.random::<u64>();
        Ok((perturbed_model(&task.robot, &factors)?, disturbance_seed))
    }

    /// Runs `params` on draw `draw`'s plant from the reference's state at t = 0 and scores
    /// the draw (with the gain condition, when the scoring asks for it).
    pub fn run_draw(
        &self,
        params: &ControllerParams,
        draw: u64,
    ) -> Result<DrawOutcome, DesignError> {
        let (truth, disturbance_seed) = self.plant_of(draw)?;
        let report = self.run_on(params, &truth, disturbance_seed)?;
        let mut outcome = DrawOutcome::of(draw, report.status, report.time, &report.joints);
        if !self.scoring.gain_condition.is_none() {
            let caps = params
                .switching_gain_cap()
                .ok_or_else(|| no_switching_gain(params))?;
            outcome.required_gain = self.required_gain(params, &truth, disturbance_seed)?;
            outcome.gain_ratio = outcome
                .required_gain
                .iter()
                .zip(caps)
                .map(|(r, k)| r / k)
                .collect();
        }
        Ok(outcome)
    }

    /// The whole closed-loop report of `params` on draw `draw` (per-cycle metrics included):
    /// what [`TaskEvaluator::run_draw`] scores.
    pub fn run_report(
        &self,
        params: &ControllerParams,
        draw: u64,
    ) -> Result<RunReport, DesignError> {
        let (truth, disturbance_seed) = self.plant_of(draw)?;
        self.run_on(params, &truth, disturbance_seed)
    }

    fn run_on(
        &self,
        params: &ControllerParams,
        truth: &Model,
        disturbance_seed: u64,
    ) -> Result<RunReport, DesignError> {
        let n = truth.nq();
        let task = &self.task;
        let reference = task.reference.as_reference();
        let (mut q0, mut qd0, mut qdd0) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        reference.sample(0.0, &mut q0, &mut qd0, &mut qdd0);
        let mut plant = Plant::new(truth, &q0, &qd0)?;
        let mut controller = params.build(&self.nominal)?;
        let mut disturbance = self.disturbance(disturbance_seed);
        let mut options = task.options.clone();
        options.log_every = 0;
        options.keep_robust_series = false;
        let report = run_closed_loop(
            &mut plant,
            controller.as_mut(),
            reference,
            disturbance.as_mut(),
            &options,
        )?;
        Ok(report)
    }

    /// The disturbance of a draw.
    fn disturbance(&self, seed: u64) -> Box<dyn Disturbance> {
        match self.task.disturbance {
            TuningDisturbance::None => Box::new(NoDisturbance),
            TuningDisturbance::Eq78 => Box::new(SingleLinkDisturbance),
            TuningDisturbance::Eq79 { hold } => Box::new(CaseStudyDisturbance::new(seed, hold)),
        }
    }

    /// Per joint, the switching gain the scoring's gain condition asks for along the
    /// reference on plant `truth` (see [`GainCondition`]).
    pub fn required_gain(
        &self,
        params: &ControllerParams,
        truth: &Model,
        disturbance_seed: u64,
    ) -> Result<Vec<f64>, DesignError> {
        let form = match &self.scoring.gain_condition {
            GainCondition::None => return Ok(Vec::new()),
            GainCondition::Diagonal { reaching_rate } => BoundForm::Diagonal(reaching_rate),
            GainCondition::Sufficient { reaching_rate } => BoundForm::Sufficient(reaching_rate),
        };
        self.gain_bound(params, truth, disturbance_seed, &form)
    }

    /// Switching gains sized from the nominal model alone, as a designer who knows the
    /// uncertainty Δ but not the plant would: per joint, the largest over the reference of
    /// |τ⁰ + τ_d − u_n| + Δ|τ⁰|, with τ⁰ the nominal chain's inverse dynamics at the reference
    /// and τ_d draw 0's disturbance. The first term is what the controller's own model misses
    /// on the nominal chain (nothing for a centralised law; the neighbours' coupling for a
    /// decentralised one), the second the model error Δ makes of the torque. A base for
    /// tuning a common factor on the gains (what `reproduce control-scaling` does); not a
    /// guarantee — the gain condition on the draws checks that.
    pub fn nominal_gain_bound(&self, params: &ControllerParams) -> Result<Vec<f64>, DesignError> {
        let (_, disturbance_seed) = self.plant_of(0)?;
        let form = BoundForm::Nominal(self.task.uncertainty);
        self.gain_bound(params, &self.nominal, disturbance_seed, &form)
    }

    fn gain_bound(
        &self,
        params: &ControllerParams,
        truth: &Model,
        disturbance_seed: u64,
        form: &BoundForm<'_>,
    ) -> Result<Vec<f64>, DesignError> {
        let n = self.nominal.nq();
        let options = &self.task.options;
        let reference = self.task.reference.as_reference();
        // A controller of its own: stepping it at the reference mutates only this copy.
        let mut probe = params.build(&self.nominal)?;
        let mut disturbance = self.disturbance(disturbance_seed);
        let mut truth_data = modex_dynamics::Data::new(truth);
        let mut nominal_data = modex_dynamics::Data::new(&self.nominal);
        let (mut q, mut qd, mut qdd) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let (mut tau_plant, mut tau_d, mut bias) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let mut required = vec![0.0_f64; n];
        let ts = options.control_period();
        let samples = (options.duration / ts).round() as u64;
        let stride = samples.div_ceil(GAIN_CHECK_POINTS).max(1);
        let mut k = 0;
        while k <= samples {
            let t = k as f64 * ts;
            k += stride;
            reference.sample(t, &mut q, &mut qd, &mut qdd);
            let out = probe.step(&modex_control::ControlInput {
                q: &q,
                qd: &qd,
                q_desired: &q,
                qd_desired: &qd,
                qdd_desired: &qdd,
                sample_time: ts,
            })?;
            tau_plant.copy_from_slice(modex_dynamics::rnea(truth, &mut truth_data, &q, &qd, &qdd)?);
            disturbance.torque(t, &mut tau_d);
            if matches!(form, BoundForm::Sufficient(_)) {
                bias.copy_from_slice(modex_dynamics::nonlinear_effects(
                    &self.nominal,
                    &mut nominal_data,
                    &q,
                    &qd,
                )?);
            }
            // M₀ only where the bound reads it (the nominal form needs no inertia).
            let m: &[f64] = if matches!(form, BoundForm::Nominal(_)) {
                &[]
            } else {
                modex_dynamics::crba(&self.nominal, &mut nominal_data, &q)?
            };
            for i in 0..n {
                // The plant is M q̈ + h = u − τ_d: exact tracking needs u = τ_plant + τ_d.
                let lumped = tau_plant[i] + tau_d[i] - out.equivalent[i];
                let inertia = m.get(i * n + i).copied().unwrap_or(0.0);
                let bound = match *form {
                    BoundForm::Sufficient(rates) => GainConditionTerms {
                        inertia,
                        reference_acceleration: out.reference_acceleration[i].abs(),
                        nominal_bias: bias[i].abs(),
                        lumped_uncertainty: lumped.abs(),
                        coupling: (0..n)
                            .filter(|&j| j != i)
                            .map(|j| m[i * n + j].abs() * qdd[j].abs())
                            .sum(),
                        reaching_rate: rates[i],
                        equivalent_control: out.equivalent[i].abs(),
                    }
                    .minimal_switching_gain(),
                    BoundForm::Diagonal(rates) => {
                        diagonal_switching_gain(lumped, inertia, rates[i])
                    }
                    BoundForm::Nominal(delta) => lumped.abs() + delta * tau_plant[i].abs(),
                };
                required[i] = required[i].max(bound);
            }
        }
        Ok(required)
    }

    /// The score of a controller's draws (in draw order).
    #[must_use]
    pub fn assess(&self, draws: &[DrawOutcome]) -> Assessment {
        let scoring = &self.scoring;
        let duration = self.task.options.duration;
        let mut errors = Vec::with_capacity(draws.len());
        let mut chattering = Vec::with_capacity(draws.len());
        let (mut violation, mut diverged) = (0.0, 0);
        let mut utilisation: Option<f64> = None;
        let mut gain_ratio: Option<f64> = None;
        for d in draws {
            let e = d
                .last_cycle_rms_error
                .iter()
                .zip(&scoring.error_scale)
                .map(|(e, s)| e / s)
                .fold(0.0, f64::max);
            errors.push(e);
            chattering.push(d.robust_tv_rate.iter().sum::<f64>());
            if let RunStatus::Diverged(_) = d.status {
                diverged += 1;
                violation += 1.0 + (1.0 - d.time / duration).clamp(0.0, 1.0);
            }
            for r in &d.gain_ratio {
                if !r.is_finite() {
                    // A bound that is not a number is no evidence the condition holds.
                    violation += 1.0;
                    continue;
                }
                gain_ratio = Some(gain_ratio.map_or(*r, |x: f64| x.max(*r)));
                if *r > 1.0 {
                    violation += r - 1.0;
                }
            }
            if let Some(limits) = &scoring.torque_limit {
                for (u, l) in d.effort_max.iter().zip(limits) {
                    let r = u / l;
                    utilisation = Some(utilisation.map_or(r, |x: f64| x.max(r)));
                    if r > 1.0 {
                        violation += r - 1.0;
                    }
                }
            }
        }
        let combine = |v: &[f64]| {
            let x = match scoring.aggregate {
                Aggregate::Worst => v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
                Aggregate::Mean => v.iter().sum::<f64>() / v.len().max(1) as f64,
            };
            if x.is_finite() { x } else { f64::MAX }
        };
        // A NaN utilisation (a run that diverged to NaN torques) is a violation, not a
        // number to report.
        if utilisation.is_some_and(|u| !u.is_finite()) {
            utilisation = None;
            if diverged == 0 {
                violation += 1.0;
            }
        }
        Assessment {
            objectives: [combine(&errors), combine(&chattering)],
            violation: if violation.is_finite() {
                violation
            } else {
                f64::MAX
            },
            diverged_draws: diverged,
            torque_utilisation: utilisation,
            gain_ratio,
        }
    }

    /// Runs every draw of `params` (in parallel) and scores them: one evaluation.
    pub fn evaluate(
        &self,
        params: &ControllerParams,
    ) -> Result<(Vec<DrawOutcome>, Assessment), DesignError> {
        use rayon::prelude::*;
        let draws: Vec<DrawOutcome> = (0..self.task.draws)
            .into_par_iter()
            .map(|d| self.run_draw(params, d))
            .collect::<Result<_, _>>()?;
        let a = self.assess(&draws);
        Ok((draws, a))
    }
}

/// A validated [`TuningConfig`]: its task evaluator and decision variables.
#[derive(Clone, Debug)]
pub struct TuningProblem {
    config: TuningConfig,
    evaluator: TaskEvaluator,
    variables: Vec<Variable>,
}

impl TuningProblem {
    /// Checks the config: the task and scoring (see [`TaskEvaluator::new`]), the base
    /// controller builds on the robot, every searched parameter is one of the law's with a
    /// valid joint and bounds, and the search settings are valid.
    pub fn new(config: TuningConfig) -> Result<Self, DesignError> {
        let evaluator = TaskEvaluator::new(config.task.clone(), config.scoring.clone())?;
        let n = evaluator.nominal().nq();
        config.controller.validate(n)?;
        if !config.scoring.gain_condition.is_none()
            && config.controller.switching_gain_cap().is_none()
        {
            return Err(no_switching_gain(&config.controller));
        }
        if config.parameters.is_empty() {
            return Err(DesignError::Empty {
                what: "parameters (the searched controller parameters)",
            });
        }
        for (i, p) in config.parameters.iter().enumerate() {
            let field = |what: &str| format!("parameters[{i}] ({}).{what}", p.parameter);
            let per_joint = config.controller.is_per_joint(&p.parameter)?;
            if let Some(j) = p.joint
                && (!per_joint || j >= n)
            {
                return Err(DesignError::invalid(
                    field("joint"),
                    j as f64,
                    if per_joint {
                        format!("a joint index below {n}")
                    } else {
                        "absent: the parameter is one number for the law".into()
                    },
                ));
            }
            for (what, v) in [("lower", p.lower), ("upper", p.upper)] {
                let ok = v.is_finite() && (p.scale == Scale::Linear || v > 0.0);
                if !ok {
                    return Err(DesignError::invalid(
                        field(what),
                        v,
                        match p.scale {
                            Scale::Linear => "finite",
                            Scale::Log => "finite and > 0 (scale = \"log\")",
                        },
                    ));
                }
            }
            if !(p.upper > p.lower) {
                return Err(DesignError::invalid(
                    field("upper"),
                    p.upper,
                    format!("> lower = {:?}", p.lower),
                ));
            }
        }
        let variables: Vec<Variable> = config.parameters.iter().map(|p| p.variable()).collect();
        // The corners of the box must be controllers the law accepts (e.g. a slope range
        // reaching 0 is caught here, not in generation 7).
        for corner in [false, true] {
            let genes: Vec<f64> = variables
                .iter()
                .map(|v| if corner { v.upper } else { v.lower })
                .collect();
            let params = apply(&config, &genes)?;
            params.validate(n).map_err(|e| DesignError::Inconsistent {
                field: format!(
                    "parameters ({} bounds)",
                    if corner { "upper" } else { "lower" }
                ),
                problem: format!("must give a controller the law accepts: {e}"),
            })?;
        }
        Nsga2::new(variables.clone(), SENSES.to_vec(), config.search.clone())?;
        Ok(Self {
            config,
            evaluator,
            variables,
        })
    }

    /// The config.
    #[must_use]
    pub fn config(&self) -> &TuningConfig {
        &self.config
    }

    /// The controller's (nominal) model.
    #[must_use]
    pub fn nominal(&self) -> &Model {
        self.evaluator.nominal()
    }

    /// The decision variables (one per searched parameter; log-scaled ones in log₁₀).
    #[must_use]
    pub fn variables(&self) -> &[Variable] {
        &self.variables
    }

    /// The controller of a decoded decision vector: the base with the searched parameters
    /// set (validated).
    pub fn params_of(&self, variables: &[f64]) -> Result<ControllerParams, DesignError> {
        let p = apply(&self.config, variables)?;
        p.validate(self.nominal().nq())?;
        Ok(p)
    }

    /// The task evaluator (run and score any controller on the task's draws).
    #[must_use]
    pub fn evaluator(&self) -> &TaskEvaluator {
        &self.evaluator
    }

    /// See [`TaskEvaluator::run_draw`].
    pub fn run_draw(
        &self,
        params: &ControllerParams,
        draw: u64,
    ) -> Result<DrawOutcome, DesignError> {
        self.evaluator.run_draw(params, draw)
    }

    /// See [`TaskEvaluator::assess`].
    #[must_use]
    pub fn assess(&self, draws: &[DrawOutcome]) -> Assessment {
        self.evaluator.assess(draws)
    }

    /// See [`TaskEvaluator::evaluate`].
    pub fn evaluate(
        &self,
        params: &ControllerParams,
    ) -> Result<(Vec<DrawOutcome>, Assessment), DesignError> {
        self.evaluator.evaluate(params)
    }
}

/// A gain condition asked of a law without a switching gain.
fn no_switching_gain(params: &ControllerParams) -> DesignError {
    DesignError::Inconsistent {
        field: "scoring.gain_condition".into(),
        problem: format!(
            "{} has no switching gain to bound: the condition applies to smc and belbic_smc_law_a/b",
            params.kind()
        ),
    }
}

fn per_joint_positive(field: &str, v: &[f64], n: usize) -> Result<(), DesignError> {
    if v.len() != n {
        return Err(DesignError::DimensionMismatch {
            what: format!("{field} (one per joint)"),
            expected: n,
            got: v.len(),
        });
    }
    for (i, &x) in v.iter().enumerate() {
        crate::error::check_positive(&format!("{field}[{i}]"), x)?;
    }
    Ok(())
}

/// The base controller with the searched parameters set from genes.
fn apply(config: &TuningConfig, genes: &[f64]) -> Result<ControllerParams, DesignError> {
    if genes.len() != config.parameters.len() {
        return Err(DesignError::DimensionMismatch {
            what: "decision vector (one value per searched parameter)".into(),
            expected: config.parameters.len(),
            got: genes.len(),
        });
    }
    let mut p = config.controller.clone();
    let n = config.task.reference.as_reference().dof();
    for (t, &g) in config.parameters.iter().zip(genes) {
        let v = t.value(g);
        if !t.relative {
            p.set_parameter(&t.parameter, t.joint, v)?;
        } else if !p.is_per_joint(&t.parameter)? {
            let base = config.controller.parameter(&t.parameter, None)?;
            p.set_parameter(&t.parameter, None, base * v)?;
        } else {
            let joints: Vec<usize> = t.joint.map_or_else(|| (0..n).collect(), |j| vec![j]);
            for j in joints {
                let base = config.controller.parameter(&t.parameter, Some(j))?;
                p.set_parameter(&t.parameter, Some(j), base * v)?;
            }
        }
    }
    Ok(p)
}

/// One generation's evaluations as a sweep: task t runs candidate t / D on draw t mod D
/// (D = `task.draws`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TuningSweepConfig {
    /// The tuning run.
    pub tuning: TuningConfig,
    /// The candidates to evaluate.
    pub candidates: Vec<Candidate>,
}

/// One task's result: a candidate's draw.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TuningTaskOutput {
    /// The candidate.
    pub candidate: CandidateId,
    /// Its draw.
    pub outcome: DrawOutcome,
}

/// [`TuningSweepConfig`] ready to run shard by shard.
#[derive(Clone, Debug)]
pub struct TuningSweep {
    config: TuningSweepConfig,
    problem: TuningProblem,
    params: Vec<ControllerParams>,
}

impl TuningSweep {
    /// Validates the tuning config and builds every candidate's controller parameters.
    pub fn new(config: TuningSweepConfig) -> Result<Self, DesignError> {
        let problem = TuningProblem::new(config.tuning.clone())?;
        let params = config
            .candidates
            .iter()
            .map(|c| problem.params_of(&c.variables))
            .collect::<Result<_, _>>()?;
        Ok(Self {
            config,
            problem,
            params,
        })
    }

    /// The problem.
    #[must_use]
    pub fn problem(&self) -> &TuningProblem {
        &self.problem
    }

    /// Groups task outputs (in task order) by candidate and scores each: the objectives and
    /// violations to tell NSGA-II, in candidate order.
    pub fn assess(
        &self,
        outputs: &[TuningTaskOutput],
    ) -> Result<Vec<(Vec<DrawOutcome>, Assessment)>, DesignError> {
        let d = self.config.tuning.task.draws as usize;
        if outputs.len() != self.config.candidates.len() * d {
            return Err(DesignError::DimensionMismatch {
                what: "tuning task outputs (candidates × draws)".into(),
                expected: self.config.candidates.len() * d,
                got: outputs.len(),
            });
        }
        Ok(outputs
            .chunks(d)
            .map(|c| {
                let draws: Vec<DrawOutcome> = c.iter().map(|o| o.outcome.clone()).collect();
                let a = self.problem.assess(&draws);
                (draws, a)
            })
            .collect())
    }
}

impl Sweep for TuningSweep {
    const KIND: &'static str = "tuning";
    type Config = TuningSweepConfig;
    type Output = TuningTaskOutput;
    type Error = DesignError;

    fn config(&self) -> &TuningSweepConfig {
        &self.config
    }

    fn seed(&self) -> u64 {
        self.config.tuning.search.seed
    }

    fn task_count(&self) -> u64 {
        self.config.candidates.len() as u64 * self.config.tuning.task.draws
    }

    fn run_task(&self, task: u64) -> Result<TuningTaskOutput, DesignError> {
        let d = self.config.tuning.task.draws;
        let c = usize::try_from(task / d).unwrap_or(usize::MAX);
        let candidate = self
            .config
            .candidates
            .get(c)
            .ok_or(DesignError::DimensionMismatch {
                what: "task id (candidates × draws)".into(),
                expected: self.config.candidates.len() * d as usize,
                got: usize::try_from(task).unwrap_or(usize::MAX),
            })?;
        Ok(TuningTaskOutput {
            candidate: candidate.id,
            outcome: self.problem.run_draw(&self.params[c], task % d)?,
        })
    }
}

/// A candidate of the tuning run with its controller and score.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TunedController {
    /// Where in the search it came from.
    pub id: CandidateId,
    /// The searched parameters' values (decoded: log-scaled ones as values, not logs).
    pub values: Vec<f64>,
    /// The whole controller.
    pub params: ControllerParams,
    /// Its score.
    pub assessment: Assessment,
}

/// The result of [`tune`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TuningReport {
    /// The config hash the run is tied to.
    pub config_hash: String,
    /// Generations run after the initial population.
    pub generations: usize,
    /// Candidate evaluations (each over every draw).
    pub evaluations: usize,
    /// The base controller (e.g. the printed gains) scored on the same draws.
    pub baseline: Assessment,
    /// The feasible non-dominated controllers, by increasing tracking error.
    pub front: Vec<TunedController>,
    /// The final population (feasible or not), in survival order.
    pub population: Vec<TunedController>,
}

/// The saved state of a tuning run between generations.
#[derive(Clone, Debug, Serialize, Deserialize)]
struct Checkpoint {
    format: String,
    config_hash: String,
    nsga2: Nsga2,
    /// Every candidate told so far, with its score, by id.
    scored: Vec<Scored>,
}

const CHECKPOINT_FORMAT: &str = "modex-tuning-checkpoint/1";

/// A scored candidate: its id, its genes (decision variables as searched) and its score.
pub type Scored = (CandidateId, Vec<f64>, Assessment);

/// A tuning search between two generations: the NSGA-II state and every score so far.
/// [`tune`] loops over it in one process; a cluster advances it one generation at a time —
/// every shard builds the same [`TuningRun::pending`] sweep from the same checkpoint, runs
/// its tasks, and one merge step [`TuningRun::advance`]s and saves (`cargo xtask tune
/// --shard`, `--merge`).
#[derive(Clone, Debug)]
pub struct TuningRun<'p> {
    problem: &'p TuningProblem,
    hash: String,
    nsga: Nsga2,
    scored: Vec<Scored>,
}

impl<'p> TuningRun<'p> {
    /// The search from its initial population, or from `checkpoint` when that file exists —
    /// refused when it belongs to another config (nothing is overwritten).
    pub fn open(
        problem: &'p TuningProblem,
        checkpoint: Option<&Path>,
    ) -> Result<Self, DesignError> {
        let config = problem.config();
        let hash = modex_sweep::config_hash(config)?.to_string();
        let (nsga, scored) = match checkpoint.filter(|p| p.exists()) {
            Some(path) => {
                let c = read_checkpoint(path)?;
                if c.config_hash != hash {
                    return Err(DesignError::Checkpoint {
                        path: path.to_path_buf(),
                        problem: format!(
                            "it belongs to another tuning config (hash {}, this one {hash}); \
                             remove it or choose another output folder",
                            c.config_hash
                        ),
                    });
                }
                (c.nsga2, c.scored)
            }
            None => (
                Nsga2::new(
                    problem.variables().to_vec(),
                    SENSES.to_vec(),
                    config.search.clone(),
                )?,
                Vec::new(),
            ),
        };
        Ok(Self {
            problem,
            hash,
            nsga,
            scored,
        })
    }

    /// The config hash the run is tied to.
    #[must_use]
    pub fn config_hash(&self) -> &str {
        &self.hash
    }

    /// The generation evaluated next (0: the initial population).
    #[must_use]
    pub fn generation(&self) -> u32 {
        self.nsga.generation()
    }

    /// Whether every generation (`search.generations` after the initial one) is scored.
    #[must_use]
    pub fn is_finished(&self) -> bool {
        self.nsga.generation() as usize > self.problem.config().search.generations
    }

    /// Every candidate scored so far, by id.
    #[must_use]
    pub fn scored(&self) -> &[Scored] {
        &self.scored
    }

    /// The next generation's evaluations: its candidates × draws, as a sweep (the same on
    /// every machine holding the same checkpoint).
    pub fn pending(&self) -> Result<TuningSweep, DesignError> {
        let mut nsga = self.nsga.clone();
        TuningSweep::new(TuningSweepConfig {
            tuning: self.problem.config().clone(),
            candidates: nsga.ask().to_vec(),
        })
    }

    /// Scores the pending generation from its sweep's outputs (in task order) and runs the
    /// survival; returns the candidates just scored.
    pub fn advance(
        &mut self,
        sweep: &TuningSweep,
        outputs: &[TuningTaskOutput],
    ) -> Result<&[Scored], DesignError> {
        let candidates = self.nsga.ask().to_vec();
        if sweep.config().candidates != candidates
            || sweep.config().tuning != *self.problem.config()
        {
            return Err(DesignError::Inconsistent {
                field: "tuning sweep".into(),
                problem: format!(
                    "it is not generation {}'s of this run: build it with TuningRun::pending",
                    self.generation()
                ),
            });
        }
        let assessed = sweep.assess(outputs)?;
        let (objectives, violations): (Vec<Vec<f64>>, Vec<f64>) = assessed
            .iter()
            .map(|(_, a)| (a.objectives.to_vec(), a.violation))
            .unzip();
        self.nsga.tell_constrained(objectives, violations)?;
        let start = self.scored.len();
        self.scored.extend(
            candidates
                .iter()
                .zip(&assessed)
                .map(|(c, (_, a))| (c.id, c.variables.clone(), a.clone())),
        );
        Ok(&self.scored[start..])
    }

    /// Writes the state to `path` atomically (what [`TuningRun::open`] resumes from).
    pub fn save(&self, path: &Path) -> Result<(), DesignError> {
        modex_sweep::write_json_atomic(
            path,
            &Checkpoint {
                format: CHECKPOINT_FORMAT.into(),
                config_hash: self.hash.clone(),
                nsga2: self.nsga.clone(),
                scored: self.scored.clone(),
            },
        )?;
        Ok(())
    }

    /// The report of the run so far; `baseline` is the base controller's score on the same
    /// draws (`TuningProblem::evaluate` of the config's controller).
    pub fn report(&self, baseline: Assessment) -> Result<TuningReport, DesignError> {
        let config = self.problem.config();
        let report = self.nsga.report();
        let tuned = |ind: &crate::nsga2::Individual| -> Result<TunedController, DesignError> {
            let assessment = self
                .scored
                .iter()
                .find(|(id, _, _)| *id == ind.candidate.id)
                .map(|(_, _, a)| a.clone())
                .ok_or(DesignError::Empty {
                    what: "the score of a surviving candidate (checkpoint incomplete)",
                })?;
            Ok(TunedController {
                id: ind.candidate.id,
                values: config
                    .parameters
                    .iter()
                    .zip(&ind.candidate.variables)
                    .map(|(p, &g)| p.value(g))
                    .collect(),
                params: self.problem.params_of(&ind.candidate.variables)?,
                assessment,
            })
        };
        let population = report
            .population
            .iter()
            .map(tuned)
            .collect::<Result<Vec<_>, _>>()?;
        let mut front: Vec<TunedController> = report
            .pareto_front()
            .into_iter()
            .map(tuned)
            .collect::<Result<_, _>>()?;
        front.sort_by(|a, b| {
            a.assessment.objectives[0]
                .total_cmp(&b.assessment.objectives[0])
                .then(a.id.cmp(&b.id))
        });
        Ok(TuningReport {
            config_hash: self.hash.clone(),
            generations: report.generations,
            evaluations: report.evaluations,
            baseline,
            front,
            population,
        })
    }
}

/// Runs the tuning search: the base controller first, then `search.generations + 1`
/// generations, each a [`TuningSweep`] run in-process. With `checkpoint`, the state is
/// written there (atomically) after every generation, and a run finding a checkpoint of the
/// same config continues from it — bit-identically to an uninterrupted run; a checkpoint of
/// another config is refused. `progress` gets each generation and its candidates' scores.
pub fn tune(
    problem: &TuningProblem,
    checkpoint: Option<&Path>,
    mut progress: impl FnMut(u32, &[Scored]),
) -> Result<TuningReport, DesignError> {
    let mut run = TuningRun::open(problem, checkpoint)?;
    let (_, baseline) = problem.evaluate(&problem.config().controller)?;
    while !run.is_finished() {
        let generation = run.generation();
        let sweep = run.pending()?;
        let outputs = modex_sweep::run_all(&sweep)?;
        run.advance(&sweep, &outputs)?;
        if let Some(path) = checkpoint {
            run.save(path)?;
        }
        let scored = run.scored();
        let start = scored.len() - sweep.config().candidates.len();
        progress(generation, &scored[start..]);
    }
    run.report(baseline)
}

fn read_checkpoint(path: &Path) -> Result<Checkpoint, DesignError> {
    let err = |problem: String| DesignError::Checkpoint {
        path: path.to_path_buf(),
        problem,
    };
    let text = std::fs::read_to_string(path).map_err(|e| err(e.to_string()))?;
    let c: Checkpoint = serde_json::from_str(&text).map_err(|e| err(e.to_string()))?;
    if c.format != CHECKPOINT_FORMAT {
        return Err(err(format!(
            "format {:?}, this version reads {CHECKPOINT_FORMAT:?}",
            c.format
        )));
    }
    Ok(c)
}

/// The front's knee: the member closest to the utopia point (each objective's best over the
/// front) after normalising both objectives to [0, 1] over the front; `None` for an empty
/// front.
#[must_use]
pub fn knee(front: &[TunedController]) -> Option<&TunedController> {
    let range = |k: usize| {
        let v = front.iter().map(|t| t.assessment.objectives[k]);
        let lo = v.clone().fold(f64::INFINITY, f64::min);
        let hi = v.fold(f64::NEG_INFINITY, f64::max);
        (lo, (hi - lo).max(f64::MIN_POSITIVE))
    };
    let (r0, r1) = (range(0), range(1));
    front.iter().min_by(|a, b| {
        let d = |t: &TunedController| {
            let x = (t.assessment.objectives[0] - r0.0) / r0.1;
            let y = (t.assessment.objectives[1] - r1.0) / r1.1;
            x * x + y * y
        };
        d(a).total_cmp(&d(b)).then(a.id.cmp(&b.id))
    })
}

/// Two fronts compared at equal chattering: at every chattering level both fronts span, the
/// smallest tracking error each reaches without chattering more.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EqualChattering {
    /// The levels: every front member's chattering inside the overlap of the two fronts'
    /// chattering ranges, ascending.
    pub levels: Vec<f64>,
    /// The first front's best error at each level.
    pub first_error: Vec<f64>,
    /// The second front's best error at each level.
    pub second_error: Vec<f64>,
}

impl EqualChattering {
    /// Levels at which the first front has the strictly smaller error.
    #[must_use]
    pub fn first_better(&self) -> usize {
        self.first_error
            .iter()
            .zip(&self.second_error)
            .filter(|(a, b)| a < b)
            .count()
    }
}

/// Compares two fronts at equal chattering (see [`EqualChattering`]); empty when the fronts'
/// chattering ranges do not overlap or a front is empty.
#[must_use]
pub fn at_equal_chattering(
    first: &[TunedController],
    second: &[TunedController],
) -> EqualChattering {
    let chattering = |f: &[TunedController]| -> Vec<f64> {
        f.iter().map(|t| t.assessment.objectives[1]).collect()
    };
    let (ca, cb) = (chattering(first), chattering(second));
    let span = |c: &[f64]| {
        (
            c.iter().copied().fold(f64::INFINITY, f64::min),
            c.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        )
    };
    let ((a0, a1), (b0, b1)) = (span(&ca), span(&cb));
    let (lo, hi) = (a0.max(b0), a1.min(b1));
    let mut levels: Vec<f64> = ca
        .iter()
        .chain(&cb)
        .copied()
        .filter(|&c| c >= lo && c <= hi)
        .collect();
    levels.sort_by(f64::total_cmp);
    levels.dedup();
    let best = |f: &[TunedController], c: f64| {
        f.iter()
            .filter(|t| t.assessment.objectives[1] <= c)
            .map(|t| t.assessment.objectives[0])
            .fold(f64::INFINITY, f64::min)
    };
    EqualChattering {
        first_error: levels.iter().map(|&c| best(first, c)).collect(),
        second_error: levels.iter().map(|&c| best(second, c)).collect(),
        levels,
    }
}
