//! LQR tracking (not in the dissertation): computed-torque feed-forward on the reference plus
//! linear-quadratic feedback on the nominal model linearised about the reference,
//!
//! ```text
//! τ = τ_ff + K(t) [e; ė],   τ_ff = f₀(q_d, q̇_d) + M₀(q_d) q̈_d,   K(t) = R⁻¹ Bᵀ P(t),
//! ```
//!
//! where P(t) is the stabilising solution of the continuous-time Riccati equation of
//! δẋ = A δx + B δτ, x = (q, q̇), with A = [0 I; ∂q̈/∂q ∂q̈/∂q̇] and B = [0; M₀⁻¹] taken at
//! (q_d, q̇_d, τ_ff) from the analytical ABA derivatives (`modex_dynamics::aba_derivatives`),
//! and cost ∫ δxᵀ Q δx + δτᵀ R δτ with Q = diag(Q_p, Q_v), R = diag(R_τ).
//!
//! The gain is time-varying in the frozen-time sense: the mission loop re-plans, so the
//! reference is known only at the current sample, not over the horizon a backward Riccati
//! sweep would need. The gain is re-solved at the current reference point every
//! `gain_period` seconds (every sample when 0) and held in between.

use crate::error::ControlError;
use crate::law::{ControlInput, ControlOutput, Controller, Law};
use crate::nominal::NominalModel;
use crate::riccati::Care;
use crate::validate::{
    NON_NEGATIVE, POSITIVE, is_non_negative, is_positive, per_joint, scalar, state_vector,
};
use modex_dynamics::aba_derivatives;
use modex_kinematics::Model;
use serde::{Deserialize, Serialize};

/// Parameters of LQR tracking.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LqrParams {
    /// Position-error weights Q_p > 0 per joint (1/m² or 1/rad²; > 0 so every joint's
    /// position is regulated and the Riccati equation has a stabilising solution).
    pub position_weight: Vec<f64>,
    /// Velocity-error weights Q_v ≥ 0 per joint (s²/m² or s²/rad²).
    pub velocity_weight: Vec<f64>,
    /// Feedback-effort weights R_τ > 0 per joint (1/N² or 1/(N·m)²).
    pub torque_weight: Vec<f64>,
    /// Time between two re-solutions of the gain at the current reference point (s, ≥ 0;
    /// 0 re-solves at every sample).
    pub gain_period: f64,
}

impl LqrParams {
    /// Bryson's rule: Q_p = 1/e_max², Q_v = 0, R_τ = 1/τ_max² per joint. On a decoupled
    /// double integrator this places the poles at ω = √(τ_max/(e_max m)) with damping 1/√2,
    /// and a constant disturbance d leaves an error d e_max/τ_max.
    pub fn bryson(
        position_tolerance: &[f64],
        torque_tolerance: &[f64],
        gain_period: f64,
    ) -> Result<Self, ControlError> {
        let dof = position_tolerance.len();
        per_joint(
            "",
            "position_tolerance",
            position_tolerance,
            dof,
            is_positive,
            POSITIVE,
        )?;
        per_joint(
            "",
            "torque_tolerance",
            torque_tolerance,
            dof,
            is_positive,
            POSITIVE,
        )?;
        let params = Self {
            position_weight: position_tolerance.iter().map(|e| 1.0 / (e * e)).collect(),
            velocity_weight: vec![0.0; dof],
            torque_weight: torque_tolerance.iter().map(|t| 1.0 / (t * t)).collect(),
            gain_period,
        };
        params.validate(dof)?;
        Ok(params)
    }

    /// SPEC E8's module: Bryson's rule with e_max = (1 mm, 0.01 rad, 0.01 rad) and
    /// τ_max = SMC's switching gains (4 N, 2 N·m, 1.5 N·m), the gain re-solved every 1 ms.
    #[must_use]
    pub fn e8() -> Self {
        Self {
            position_weight: vec![1e6, 1e4, 1e4],
            velocity_weight: vec![0.0; 3],
            torque_weight: vec![1.0 / 16.0, 1.0 / 4.0, 1.0 / 2.25],
            gain_period: 1e-3,
        }
    }

    /// SPEC E9's 7-DOF arm: Bryson's rule with e_max = 1 mm on the extensions (joints 1, 4)
    /// and 0.01 rad on the rotations, τ_max = SMC's switching gains (10, 5, 5, 10, 5, 2.5,
    /// 2.5), the gain re-solved every 10 ms.
    #[must_use]
    pub fn e9() -> Self {
        Self {
            position_weight: vec![1e6, 1e4, 1e4, 1e6, 1e4, 1e4, 1e4],
            velocity_weight: vec![0.0; 7],
            torque_weight: vec![0.01, 0.04, 0.04, 0.01, 0.04, 0.16, 0.16],
            gain_period: 1e-2,
        }
    }

    /// Checks the vectors have `dof` entries in range and the period is ≥ 0 and finite.
    pub fn validate(&self, dof: usize) -> Result<(), ControlError> {
        per_joint(
            "",
            "position_weight",
            &self.position_weight,
            dof,
            is_positive,
            POSITIVE,
        )?;
        per_joint(
            "",
            "velocity_weight",
            &self.velocity_weight,
            dof,
            is_non_negative,
            NON_NEGATIVE,
        )?;
        per_joint(
            "",
            "torque_weight",
            &self.torque_weight,
            dof,
            is_positive,
            POSITIVE,
        )?;
        scalar(
            "gain_period",
            self.gain_period,
            is_non_negative,
            NON_NEGATIVE,
        )
    }
}

/// The saved state of LQR tracking: the gain in use and how long it has been held.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LqrState {
    /// Control samples taken since the last reset.
    pub samples: u64,
    /// Time since the gain was last solved (s).
    pub gain_age: f64,
    /// The gain K in use, n × 2n row-major (empty before the first sample).
    pub gain: Vec<f64>,
}

/// LQR tracking on the nominal model.
#[derive(Clone, Debug)]
pub struct Lqr {
    params: LqrParams,
    state: LqrState,
    nominal: NominalModel,
    care: Care,
    /// A (2n × 2n), B (2n × n), Q (2n × 2n), R (n × n) of the last linearisation.
    a: Vec<f64>,
    b: Vec<f64>,
    q: Vec<f64>,
    r: Vec<f64>,
    output: ControlOutput,
}

impl Lqr {
    /// The nominal model, for the registry's gravity setter.
    pub(crate) fn nominal_mut(&mut self) -> &mut NominalModel {
        &mut self.nominal
    }

    /// LQR tracking on the nominal model with validated parameters.
    pub fn new(nominal: &Model, params: LqrParams) -> Result<Self, ControlError> {
        let n = nominal.nq();
        params.validate(n)?;
        let mut lqr = Self {
            params,
            state: LqrState {
                samples: 0,
                gain_age: 0.0,
                gain: Vec::with_capacity(2 * n * n),
            },
            nominal: NominalModel::new(nominal),
            care: Care::new(2 * n, n),
            a: vec![0.0; 4 * n * n],
            b: vec![0.0; 2 * n * n],
            q: vec![0.0; 4 * n * n],
            r: vec![0.0; n * n],
            output: ControlOutput::new(n),
        };
        lqr.weights();
        Ok(lqr)
    }

    /// The gain in use, n × 2n row-major (empty before the first sample): τ_fb = K [e; ė].
    #[must_use]
    pub fn gain(&self) -> &[f64] {
        &self.state.gain
    }

    /// Q = diag(Q_p, Q_v) and R = diag(R_τ) from the parameters.
    fn weights(&mut self) {
        let n = self.dof();
        let w = 2 * n;
        self.q.fill(0.0);
        self.r.fill(0.0);
        for i in 0..n {
            self.q[i * w + i] = self.params.position_weight[i];
            self.q[(n + i) * w + n + i] = self.params.velocity_weight[i];
            self.r[i * n + i] = self.params.torque_weight[i];
        }
    }

    /// Linearises the nominal model at (q_d, q̇_d, τ_ff) (τ_ff already in `output.equivalent`)
    /// and solves for the gain.
    fn solve_gain(&mut self, input: &ControlInput<'_>) -> Result<(), ControlError> {
        let n = self.dof();
        let w = 2 * n;
        let (model, data) = self.nominal.parts_mut();
        let (fq, fv, minv) = aba_derivatives(
            model,
            data,
            input.q_desired,
            input.qd_desired,
            &self.output.equivalent,
        )?;
        self.a.fill(0.0);
        self.b.fill(0.0);
        for i in 0..n {
            self.a[i * w + n + i] = 1.0;
            for j in 0..n {
                self.a[(n + i) * w + j] = fq[i * n + j];
                self.a[(n + i) * w + n + j] = fv[i * n + j];
                self.b[(n + i) * n + j] = minv[i * n + j];
            }
        }
        self.care.solve(&self.a, &self.b, &self.q, &self.r)?;
        self.state.gain.clear();
        self.state.gain.extend_from_slice(self.care.gain());
        self.state.gain_age = 0.0;
        Ok(())
    }
}

impl Law for Lqr {
    type Params = LqrParams;
    type State = LqrState;

    fn params(&self) -> &LqrParams {
        &self.params
    }

    fn set_params(&mut self, params: &LqrParams) -> Result<(), ControlError> {
        params.validate(self.dof())?;
        self.params = params.clone();
        self.weights();
        // New weights mean a new gain: solve at the next sample.
        self.state.gain.clear();
        Ok(())
    }

    fn state(&self) -> LqrState {
        self.state.clone()
    }

    fn restore(&mut self, s: &LqrState) -> Result<(), ControlError> {
        let n = self.dof();
        if !s.gain.is_empty() {
            state_vector("gain", &s.gain, 2 * n * n)?;
        }
        if !(s.gain_age.is_finite() && s.gain_age >= 0.0) {
            return Err(ControlError::InvalidState {
                field: "gain_age",
                problem: format!("{:?} is not a finite number >= 0", s.gain_age),
            });
        }
        self.state.clone_from(s);
        Ok(())
    }
}

impl Controller for Lqr {
    fn dof(&self) -> usize {
        self.nominal.dof()
    }

    fn reset(&mut self) {
        self.state.samples = 0;
        self.state.gain_age = 0.0;
        self.state.gain.clear();
    }

    fn step(&mut self, input: &ControlInput<'_>) -> Result<&ControlOutput, ControlError> {
        input.check(self.dof())?;
        let n = self.dof();
        self.nominal.inverse_dynamics(
            input.q_desired,
            input.qd_desired,
            input.qdd_desired,
            &mut self.output.equivalent,
        )?;
        // Half a sample of slack: an accumulated age of 0.000999… s is due at a 1 ms period.
        let age = self.state.gain_age + input.sample_time;
        if self.state.gain.is_empty() || age + 0.5 * input.sample_time > self.params.gain_period {
            self.solve_gain(input)?;
        } else {
            self.state.gain_age = age;
        }
        let (out, k) = (&mut self.output, &self.state.gain);
        for i in 0..n {
            out.error[i] = input.q_desired[i] - input.q[i];
            out.error_rate[i] = input.qd_desired[i] - input.qd[i];
            out.sliding[i] = 0.0;
            out.reference_acceleration[i] = input.qdd_desired[i];
        }
        for i in 0..n {
            let row = &k[i * 2 * n..(i + 1) * 2 * n];
            out.robust[i] = (0..n)
                .map(|j| row[j] * out.error[j] + row[n + j] * out.error_rate[j])
                .sum();
        }
        out.emotional.fill(0.0);
        out.sum_parts()?;
        self.state.samples += 1;
        Ok(&self.output)
    }

    fn output(&self) -> &ControlOutput {
        &self.output
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The E8 module, from the fixture robot file the integration tests read too.
    fn e8_module() -> Model {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../fixtures/robots/single-link-3dof.toml");
        let file = modex_kinematics::load_robot_file(&path).unwrap();
        Model::from_description(&file.description).unwrap()
    }

    #[test]
    fn on_the_reference_the_torque_is_the_feed_forward() {
        let model = e8_module();
        let mut lqr = Lqr::new(&model, LqrParams::e8()).unwrap();
        let (q, qd, qdd) = ([0.01, 0.3, -0.2], [0.02, -0.1, 0.4], [0.5, 1.0, -2.0]);
        let out = lqr
            .step(&ControlInput {
                q: &q,
                qd: &qd,
                q_desired: &q,
                qd_desired: &qd,
                qdd_desired: &qdd,
                sample_time: 1e-3,
            })
            .unwrap()
            .clone();
        let mut nominal = NominalModel::new(&model);
        let mut tau = [0.0; 3];
        nominal.inverse_dynamics(&q, &qd, &qdd, &mut tau).unwrap();
        assert_eq!(out.tau, tau.to_vec());
        assert!(out.robust.iter().all(|x| *x == 0.0));
    }

    #[test]
    fn the_gain_is_held_for_its_period_then_re_solved() {
        let model = e8_module();
        let mut params = LqrParams::e8();
        params.gain_period = 0.01;
        let mut lqr = Lqr::new(&model, params).unwrap();
        let zero = [0.0; 3];
        let input = |t: f64, lqr: &mut Lqr| {
            let qd = [0.01 * t, 0.5 * t, -0.3 * t];
            lqr.step(&ControlInput {
                q: &zero,
                qd: &zero,
                q_desired: &qd,
                qd_desired: &zero,
                qdd_desired: &zero,
                sample_time: 1e-3,
            })
            .unwrap();
            lqr.gain().to_vec()
        };
        let first = input(0.0, &mut lqr);
        // Nine more samples of 1 ms keep it (age 9 ms); the tenth (age 10 ms) re-solves at
        // the moved reference.
        for k in 1..10 {
            assert_eq!(input(k as f64 * 1e-3, &mut lqr), first, "sample {k}");
        }
        assert_ne!(input(0.01, &mut lqr), first);
    }

    #[test]
    fn bryson_rule_and_bad_parameters() {
        // E8's weights are Bryson's for e_max = (1 mm, 0.01 rad, 0.01 rad) and SMC's K_r.
        let p = LqrParams::bryson(&[1e-3, 0.01, 0.01], &[4.0, 2.0, 1.5], 1e-3).unwrap();
        let e8 = LqrParams::e8();
        let close = |a: &[f64], b: &[f64]| {
            a.iter()
                .zip(b)
                .all(|(x, y)| (x - y).abs() <= 1e-15 * y.abs())
        };
        assert!(close(&p.position_weight, &e8.position_weight), "{p:?}");
        assert!(close(&p.torque_weight, &e8.torque_weight), "{p:?}");
        assert_eq!(
            (&p.velocity_weight, p.gain_period),
            (&e8.velocity_weight, e8.gain_period)
        );
        let err = LqrParams::bryson(&[1e-3, 0.0, 0.01], &[4.0, 2.0, 1.5], 1e-3).unwrap_err();
        assert!(err.to_string().contains("position_tolerance[1]"), "{err}");
        let mut p = LqrParams::e8();
        p.gain_period = f64::NAN;
        assert!(
            p.validate(3)
                .unwrap_err()
                .to_string()
                .contains("gain_period")
        );
        let mut p = LqrParams::e8();
        p.position_weight[2] = 0.0;
        let err = p.validate(3).unwrap_err();
        assert!(err.to_string().contains("position_weight[2]"), "{err}");
    }
}
