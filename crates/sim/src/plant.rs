//! The plant: the "true" (perturbed) robot, integrated with the articulated-body algorithm
//! under a torque held constant over each step (zero-order hold).

use crate::error::{SimError, check_step, check_vector};
use modex_dynamics::{Data, aba};
use modex_kinematics::Model;
use serde::{Deserialize, Serialize};

/// Fixed-step integrators of the plant state (q, q̇) under a held torque.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Integrator {
    /// q̇ ← q̇ + h q̈(q, q̇); q ← q + h q̇ (the new velocity): symplectic for conservative
    /// systems, one dynamics evaluation per step; the SPEC E8/E9 default.
    SemiImplicitEuler,
    /// Classical 4th-order Runge–Kutta on (q, q̇), four dynamics evaluations per step.
    Rk4,
}

/// The plant's full state: everything a run needs to continue bit-identically.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlantState {
    /// Simulated time (s).
    pub time: f64,
    /// Steps taken.
    pub steps: u64,
    /// Joint positions.
    pub q: Vec<f64>,
    /// Joint velocities.
    pub qd: Vec<f64>,
}

/// The simulated robot: a model (the perturbed "true" parameters) and its state. All
/// buffers are created once; [`Plant::step`] does not allocate.
pub struct Plant<'m> {
    model: &'m Model,
    data: Data,
    state: PlantState,
    /// Acceleration of the last evaluation (written by `step`).
    qdd: Vec<f64>,
    // RK4 stages: k_q (velocities) and k_v (accelerations), and a trial state.
    k_q: [Vec<f64>; 4],
    k_v: [Vec<f64>; 4],
    trial_q: Vec<f64>,
    trial_qd: Vec<f64>,
}

impl<'m> Plant<'m> {
    /// A plant at (q0, q̇0), t = 0. Errors on wrong sizes or non-finite values.
    pub fn new(model: &'m Model, q0: &[f64], qd0: &[f64]) -> Result<Self, SimError> {
        let n = model.nq();
        check_vector("q0", q0, n)?;
        check_vector("qd0", qd0, n)?;
        let z = || vec![0.0; n];
        Ok(Self {
            model,
            data: Data::new(model),
            state: PlantState {
                time: 0.0,
                steps: 0,
                q: q0.to_vec(),
                qd: qd0.to_vec(),
            },
            qdd: z(),
            k_q: [z(), z(), z(), z()],
            k_v: [z(), z(), z(), z()],
            trial_q: z(),
            trial_qd: z(),
        })
    }

    /// The model being simulated.
    #[must_use]
    pub fn model(&self) -> &'m Model {
        self.model
    }

    /// Joint positions.
    #[must_use]
    pub fn q(&self) -> &[f64] {
        &self.state.q
    }

    /// Joint velocities.
    #[must_use]
    pub fn qd(&self) -> &[f64] {
        &self.state.qd
    }

    /// Joint accelerations of the last step's first dynamics evaluation.
    #[must_use]
    pub fn qdd(&self) -> &[f64] {
        &self.qdd
    }

    /// Simulated time (s).
    #[must_use]
    pub fn time(&self) -> f64 {
        self.state.time
    }

    /// Steps taken.
    #[must_use]
    pub fn steps(&self) -> u64 {
        self.state.steps
    }

    /// A copy of the full state, to save a run.
    #[must_use]
    pub fn state(&self) -> PlantState {
        self.state.clone()
    }

    /// Restores a saved state; errors when it does not fit this model.
    pub fn restore(&mut self, state: &PlantState) -> Result<(), SimError> {
        let n = self.model.nq();
        check_vector("state.q", &state.q, n)?;
        check_vector("state.qd", &state.qd, n)?;
        self.state.clone_from(state);
        Ok(())
    }

    /// The dynamics buffer, for callers that evaluate energies or frames of the plant.
    pub fn data_mut(&mut self) -> &mut Data {
        &mut self.data
    }

    /// Advances one step of `h` seconds under the net joint torque `tau` (the control input
    /// minus the disturbance, τ = u − τ_d: SPEC §2.9), held constant over the step.
    pub fn step(&mut self, integrator: Integrator, h: f64, tau: &[f64]) -> Result<(), SimError> {
        check_step("h", h)?;
        let n = self.model.nq();
        check_vector("tau", tau, n)?;
        match integrator {
            Integrator::SemiImplicitEuler => {
                let qdd = aba(
                    self.model,
                    &mut self.data,
                    &self.state.q,
                    &self.state.qd,
                    tau,
                )?;
                self.qdd.copy_from_slice(qdd);
                for i in 0..n {
                    self.state.qd[i] += h * self.qdd[i];
                    self.state.q[i] += h * self.state.qd[i];
                }
            }
            Integrator::Rk4 => self.rk4(h, tau)?,
        }
        self.state.steps += 1;
        // Time as steps·h would drift from a caller's own clock after restores with a
        // different h; accumulate instead, as every fixed-step engine does.
        self.state.time += h;
        Ok(())
    }

    /// The linearisation x⁺ ≈ A x + B τ of the step [`Plant::step`] would take now (same
    /// integrator, h and held τ), about the current state, into `out` (see
    /// [`StepLinearisation`](crate::StepLinearisation)). The state is left as it is.
    pub fn linearise_step(
        &mut self,
        integrator: Integrator,
        h: f64,
        tau: &[f64],
        out: &mut crate::StepLinearisation,
    ) -> Result<(), SimError> {
        out.compute(
            self.model,
            &mut self.data,
            integrator,
            h,
            &self.state.q,
            &self.state.qd,
            tau,
        )
    }

    fn rk4(&mut self, h: f64, tau: &[f64]) -> Result<(), SimError> {
        let n = self.model.nq();
        let offsets = [0.0, 0.5 * h, 0.5 * h, h];
        for stage in 0..4 {
            if stage == 0 {
                self.trial_q.copy_from_slice(&self.state.q);
                self.trial_qd.copy_from_slice(&self.state.qd);
            } else {
                let c = offsets[stage];
                for i in 0..n {
                    self.trial_q[i] = self.state.q[i] + c * self.k_q[stage - 1][i];
                    self.trial_qd[i] = self.state.qd[i] + c * self.k_v[stage - 1][i];
                }
            }
            let qdd = aba(
                self.model,
                &mut self.data,
                &self.trial_q,
                &self.trial_qd,
                tau,
            )?;
            self.k_v[stage].copy_from_slice(qdd);
            self.k_q[stage].copy_from_slice(&self.trial_qd);
        }
        self.qdd.copy_from_slice(&self.k_v[0]);
        let w = h / 6.0;
        for i in 0..n {
            self.state.q[i] +=
                w * (self.k_q[0][i] + 2.0 * self.k_q[1][i] + 2.0 * self.k_q[2][i] + self.k_q[3][i]);
            self.state.qd[i] +=
                w * (self.k_v[0][i] + 2.0 * self.k_v[1][i] + 2.0 * self.k_v[2][i] + self.k_v[3][i]);
        }
        Ok(())
    }
}
