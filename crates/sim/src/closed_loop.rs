//! The closed loop: reference → controller (nominal model, sample-and-hold at its own rate)
//! → plant (true model, sub-stepped) with disturbances, the divergence guard after every plant
//! step, streaming tracking/chattering metrics and a decimated log.

use crate::disturbance::Disturbance;
use crate::error::{SimError, check_step};
use crate::guard::{Divergence, DivergenceGuard};
use crate::joint_reference::JointReference;
use crate::metrics;
use crate::plant::{Integrator, Plant};
use modex_control::{ControlInput, Controller};
use serde::{Deserialize, Serialize};

/// Rates, duration and what to record.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LoopOptions {
    /// Plant integration step h (s).
    pub step: f64,
    /// Plant steps per control sample (T_s = `substeps`·h); 1 = "continuous-time" control.
    pub substeps: usize,
    /// Simulated duration (s).
    pub duration: f64,
    /// The plant integrator.
    pub integrator: Integrator,
    /// Divergence limits.
    pub guard: DivergenceGuard,
    /// Log every this many control samples (0 = no log).
    pub log_every: usize,
    /// Cycle length for the per-cycle metrics (s), e.g. the reference period.
    pub cycle: Option<f64>,
    /// Keep the robust input at every control sample (for the power spectrum).
    pub keep_robust_series: bool,
}

impl LoopOptions {
    /// SPEC E8/E9 defaults: h = 10⁻⁵ s, controller every step, semi-implicit Euler.
    #[must_use]
    pub fn continuous(duration: f64) -> Self {
        Self {
            step: 1e-5,
            substeps: 1,
            duration,
            integrator: Integrator::SemiImplicitEuler,
            guard: DivergenceGuard::default(),
            log_every: 100,
            cycle: None,
            keep_robust_series: false,
        }
    }

    /// The control period T_s (s).
    #[must_use]
    pub fn control_period(&self) -> f64 {
        self.step * self.substeps as f64
    }
}

/// One logged control sample.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LogRow {
    /// Time (s).
    pub time: f64,
    /// Measured q.
    pub q: Vec<f64>,
    /// Reference q_d.
    pub q_desired: Vec<f64>,
    /// Sliding variable s.
    pub sliding: Vec<f64>,
    /// Control input u.
    pub tau: Vec<f64>,
    /// Robust part (u_r for SMC, u_p for BELBIC-SMC).
    pub robust: Vec<f64>,
    /// Disturbance τ_d.
    pub disturbance: Vec<f64>,
}

/// Per-joint metrics of a run (SPEC E8 "Measured").
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct JointMetrics {
    /// RMS tracking error over the run.
    pub rms_error: f64,
    /// Largest |e|.
    pub max_error: f64,
    /// RMS error per cycle (complete cycles only).
    pub cycle_rms_error: Vec<f64>,
    /// Largest |e| per cycle.
    pub cycle_max_error: Vec<f64>,
    /// Largest |s| per cycle.
    pub cycle_max_sliding: Vec<f64>,
    /// Total variation of the robust input per second.
    pub robust_tv_rate: f64,
    /// Sign changes of the robust input per second.
    pub robust_sign_changes_rate: f64,
    /// Fraction of the robust input's power above 50 Hz (when the series was kept).
    pub robust_power_above_50hz: Option<f64>,
    /// RMS of the control input.
    pub effort_rms: f64,
    /// Largest |u| of the control input (N or N·m), for actuator limits. Absent in results
    /// written before it was recorded.
    #[serde(default)]
    pub effort_max: f64,
}

/// How a run ended.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum RunStatus {
    /// The duration was simulated.
    Completed,
    /// The guard stopped the run.
    Diverged(Divergence),
}

/// The outcome of [`run_closed_loop`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunReport {
    /// Completed or diverged (never both).
    pub status: RunStatus,
    /// Plant steps taken.
    pub steps: u64,
    /// Control samples taken.
    pub samples: u64,
    /// Simulated time reached (s).
    pub time: f64,
    /// Per-joint metrics over the simulated time.
    pub joints: Vec<JointMetrics>,
    /// The decimated log.
    pub log: Vec<LogRow>,
    /// The robust input at every control sample, per joint (when kept).
    pub robust_series: Vec<Vec<f64>>,
}

impl RunReport {
    /// Whether the run completed.
    #[must_use]
    pub fn completed(&self) -> bool {
        matches!(self.status, RunStatus::Completed)
    }
}

#[derive(Clone, Debug, Default)]
struct Accumulator {
    sum_sq: f64,
    max: f64,
    cycle_sum_sq: f64,
    cycle_max: f64,
    cycle_max_s: f64,
    cycle_rms: Vec<f64>,
    cycle_maxes: Vec<f64>,
    cycle_max_sliding: Vec<f64>,
    tv: f64,
    last_robust: Option<f64>,
    last_sign: f64,
    sign_changes: u64,
    effort_sq: f64,
    effort_max: f64,
}

/// The closed loop advanced in pieces: the same run as [`run_closed_loop`], stopped and
/// continued at any control sample (the mission loop advances it one reference tick at a
/// time, as the resolver produces the joint reference). Every buffer is sized at creation;
/// [`ClosedLoop::advance`] allocates only for the log rows it keeps.
#[derive(Clone, Debug)]
pub struct ClosedLoop {
    options: LoopOptions,
    n: usize,
    ts: f64,
    total_samples: u64,
    per_cycle: Option<u64>,
    step0: u64,
    next_sample: u64,
    samples: u64,
    q_ref: Vec<f64>,
    qd_ref: Vec<f64>,
    qdd_ref: Vec<f64>,
    tau_d: Vec<f64>,
    tau_net: Vec<f64>,
    q_meas: Vec<f64>,
    qd_meas: Vec<f64>,
    acc: Vec<Accumulator>,
    log: Vec<LogRow>,
    robust_series: Vec<Vec<f64>>,
    status: RunStatus,
}

impl ClosedLoop {
    /// A loop for `plant` and a controller and reference of `controller_dof` and
    /// `reference_dof` joints, starting at the plant's current step; checks the options.
    pub fn new(
        plant: &Plant<'_>,
        controller_dof: usize,
        reference_dof: usize,
        options: &LoopOptions,
    ) -> Result<Self, SimError> {
        let n = plant.model().nq();
        check_step("options.step", options.step)?;
        check_step("options.duration", options.duration)?;
        for (what, got) in [("controller", controller_dof), ("reference", reference_dof)] {
            if got != n {
                return Err(SimError::DimensionMismatch {
                    what,
                    expected: n,
                    got,
                });
            }
        }
        if options.substeps == 0 {
            return Err(SimError::InvalidParameter {
                field: "options.substeps".into(),
                value: 0.0,
                allowed: "at least 1 plant step per control sample",
            });
        }
        let ts = options.control_period();
        let total_samples = (options.duration / ts).round() as u64;
        // Times come from the integer step count (t = steps·h), not from an accumulated sum,
        // so a run resumed from a saved state sees bit-identical reference and disturbance
        // times. That needs a plant advanced only by steps of this h: refuse one whose clock
        // disagrees.
        let step0 = plant.steps();
        if (plant.time() - step0 as f64 * options.step).abs() > 0.5 * options.step {
            return Err(SimError::InvalidParameter {
                field: "plant time".into(),
                value: plant.time(),
                allowed: "steps × options.step: a closed loop continues a plant advanced only by fixed steps of its h",
            });
        }
        Ok(Self {
            options: options.clone(),
            n,
            ts,
            total_samples,
            per_cycle: options.cycle.map(|c| ((c / ts).round() as u64).max(1)),
            step0,
            next_sample: 0,
            samples: 0,
            q_ref: vec![0.0; n],
            qd_ref: vec![0.0; n],
            qdd_ref: vec![0.0; n],
            tau_d: vec![0.0; n],
            tau_net: vec![0.0; n],
            q_meas: vec![0.0; n],
            qd_meas: vec![0.0; n],
            acc: vec![Accumulator::default(); n],
            log: Vec::new(),
            robust_series: if options.keep_robust_series {
                vec![Vec::with_capacity(total_samples as usize); n]
            } else {
                Vec::new()
            },
            status: RunStatus::Completed,
        })
    }

    /// Control samples of the whole run, round(duration / T_s).
    #[must_use]
    pub fn total_samples(&self) -> u64 {
        self.total_samples
    }

    /// Index of the next control sample (0 before the first).
    #[must_use]
    pub fn next_sample(&self) -> u64 {
        self.next_sample
    }

    /// Whether the run is over: every sample taken, or the guard stopped it.
    #[must_use]
    pub fn is_finished(&self) -> bool {
        self.next_sample >= self.total_samples || !matches!(self.status, RunStatus::Completed)
    }

    /// The status so far (`Completed` while running).
    #[must_use]
    pub fn status(&self) -> &RunStatus {
        &self.status
    }

    /// Time of control sample `k` (s): (step₀ + k·substeps)·h.
    #[must_use]
    pub fn sample_time(&self, k: u64) -> f64 {
        (self.step0 + k * self.options.substeps as u64) as f64 * self.options.step
    }

    /// Runs up to `count` more control samples (fewer at the end of the run or when the guard
    /// stops it). The controller sees the measured state and the reference at each control
    /// sample and its torque is held for `substeps` plant steps; the disturbance enters every
    /// plant step as τ_net = u − τ_d.
    pub fn advance(
        &mut self,
        plant: &mut Plant<'_>,
        controller: &mut dyn Controller,
        reference: &dyn JointReference,
        disturbance: &mut dyn Disturbance,
        count: u64,
    ) -> Result<(), SimError> {
        let n = self.n;
        let ts = self.ts;
        let h = self.options.step;
        let end = (self.next_sample + count).min(self.total_samples);
        while self.next_sample < end && matches!(self.status, RunStatus::Completed) {
            let k = self.next_sample;
            self.next_sample += 1;
            let t = self.sample_time(k);
            reference.sample(t, &mut self.q_ref, &mut self.qd_ref, &mut self.qdd_ref);
            self.q_meas.copy_from_slice(plant.q());
            self.qd_meas.copy_from_slice(plant.qd());
            let input = ControlInput {
                q: &self.q_meas,
                qd: &self.qd_meas,
                q_desired: &self.q_ref,
                qd_desired: &self.qd_ref,
                qdd_desired: &self.qdd_ref,
                sample_time: ts,
            };
            let out = match controller.step(&input) {
                Ok(out) => out,
                Err(e) => {
                    // Sizes were checked at creation: what fails now is a non-finite torque.
                    self.status = RunStatus::Diverged(Divergence {
                        time: t,
                        step: plant.steps(),
                        quantity: format!("controller output ({e})"),
                        joint: None,
                        value: f64::NAN,
                        suggested_step: 0.1 * h,
                    });
                    break;
                }
            };
            self.samples += 1;
            for i in 0..n {
                let a = &mut self.acc[i];
                let e = out.error[i];
                let r = out.robust[i] + out.emotional[i];
                a.sum_sq += e * e;
                a.max = a.max.max(e.abs());
                a.cycle_sum_sq += e * e;
                a.cycle_max = a.cycle_max.max(e.abs());
                a.cycle_max_s = a.cycle_max_s.max(out.sliding[i].abs());
                a.effort_sq += out.tau[i] * out.tau[i];
                a.effort_max = a.effort_max.max(out.tau[i].abs());
                if let Some(last) = a.last_robust {
                    a.tv += (r - last).abs();
                }
                a.last_robust = Some(r);
                if r != 0.0 {
                    if a.last_sign != 0.0 && r.signum() != a.last_sign {
                        a.sign_changes += 1;
                    }
                    a.last_sign = r.signum();
                }
                if self.options.keep_robust_series {
                    self.robust_series[i].push(r);
                }
            }
            if let Some(pc) = self.per_cycle
                && self.samples.is_multiple_of(pc)
            {
                for a in &mut self.acc {
                    a.cycle_rms.push((a.cycle_sum_sq / pc as f64).sqrt());
                    a.cycle_maxes.push(a.cycle_max);
                    a.cycle_max_sliding.push(a.cycle_max_s);
                    a.cycle_sum_sq = 0.0;
                    a.cycle_max = 0.0;
                    a.cycle_max_s = 0.0;
                }
            }
            let log_now =
                self.options.log_every > 0 && k.is_multiple_of(self.options.log_every as u64);
            // τ_d at the sample instant, once: the first plant sub-step uses it and the log
            // records it (a stateful source is never asked twice for one instant).
            disturbance.torque(t, &mut self.tau_d);
            if log_now {
                self.log.push(LogRow {
                    time: t,
                    q: self.q_meas.clone(),
                    q_desired: self.q_ref.clone(),
                    sliding: out.sliding.clone(),
                    tau: out.tau.clone(),
                    robust: (0..n).map(|i| out.robust[i] + out.emotional[i]).collect(),
                    disturbance: self.tau_d.clone(),
                });
            }
            let u = &out.tau;
            for sub in 0..self.options.substeps {
                if sub > 0 {
                    disturbance.torque(plant.steps() as f64 * h, &mut self.tau_d);
                }
                for i in 0..n {
                    self.tau_net[i] = u[i] - self.tau_d[i];
                }
                plant.step(self.options.integrator, h, &self.tau_net)?;
                if let Some(d) = self.options.guard.check(
                    plant.time(),
                    plant.steps(),
                    h,
                    plant.q(),
                    plant.qd(),
                    &self.tau_net,
                ) {
                    self.status = RunStatus::Diverged(d);
                    break;
                }
            }
        }
        Ok(())
    }

    /// The disturbance τ_d at the last control sample.
    #[must_use]
    pub fn disturbance(&self) -> &[f64] {
        &self.tau_d
    }

    /// Per-joint metrics of the samples taken so far.
    fn joint_metrics(&self) -> Vec<JointMetrics> {
        let duration = self.samples as f64 * self.ts;
        let m = self.samples.max(1) as f64;
        let mut spectrum = metrics::PowerSpectrum::default();
        self.acc
            .iter()
            .enumerate()
            .map(|(i, a)| JointMetrics {
                rms_error: (a.sum_sq / m).sqrt(),
                max_error: a.max,
                cycle_rms_error: a.cycle_rms.clone(),
                cycle_max_error: a.cycle_maxes.clone(),
                cycle_max_sliding: a.cycle_max_sliding.clone(),
                robust_tv_rate: if duration > 0.0 { a.tv / duration } else { 0.0 },
                robust_sign_changes_rate: if duration > 0.0 {
                    a.sign_changes as f64 / duration
                } else {
                    0.0
                },
                robust_power_above_50hz: self
                    .options
                    .keep_robust_series
                    .then(|| spectrum.fraction_above(&self.robust_series[i], self.ts, 50.0)),
                effort_rms: (a.effort_sq / m).sqrt(),
                effort_max: a.effort_max,
            })
            .collect()
    }

    /// The report, consuming the loop (the log and the series move into it).
    #[must_use]
    pub fn finish(self, plant: &Plant<'_>) -> RunReport {
        RunReport {
            status: self.status.clone(),
            steps: plant.steps(),
            samples: self.samples,
            time: plant.time(),
            joints: self.joint_metrics(),
            log: self.log,
            robust_series: self.robust_series,
        }
    }
}

/// Runs the closed loop from the plant's current state for `options.duration`; the time of
/// plant step k is k·h (the plant's step count carries over saved states). The controller
/// sees the measured state and the reference at each control sample and its torque is held for
/// `substeps` plant steps; the disturbance enters every plant step as τ_net = u − τ_d.
pub fn run_closed_loop(
    plant: &mut Plant<'_>,
    controller: &mut dyn Controller,
    reference: &dyn JointReference,
    disturbance: &mut dyn Disturbance,
    options: &LoopOptions,
) -> Result<RunReport, SimError> {
    let mut run = ClosedLoop::new(plant, controller.dof(), reference.dof(), options)?;
    let total = run.total_samples();
    run.advance(plant, controller, reference, disturbance, total)?;
    Ok(run.finish(plant))
}
