//! The discrete-time linearisation of one plant step: x⁺ ≈ A x + B τ about (q, q̇, τ), with
//! x = (q, q̇), for the step exactly as [`Plant::step`](crate::Plant::step) takes it
//! (semi-implicit Euler or RK4 under a held torque). Built from the analytical derivatives of
//! forward dynamics (`modex_dynamics::aba_derivatives`: ∂q̈/∂q, ∂q̈/∂q̇ and M⁻¹ = ∂q̈/∂τ), so
//! it is exact up to rounding, not a finite-difference estimate; the tests compare it with
//! central differences of the step.
//!
//! Semi-implicit Euler (q̇⁺ = q̇ + h f, q⁺ = q + h q̇⁺), with F_q, F_v, M⁻¹ the derivatives of
//! f = q̈(q, q̇, τ):
//!
//! ```text
//! A = [ I + h² F_q   h I + h² F_v ]     B = [ h² M⁻¹ ]
//!     [ h F_q        I + h F_v    ]         [ h M⁻¹  ]
//! ```
//!
//! RK4 carries the derivative of every stage with respect to z = (q, q̇, τ) through the chain
//! rule (stage s at (q_s, v_s) = (q, q̇) + c_s (k_q, k_v)_{s−1}: ∂k_q,s = ∂v_s and
//! ∂k_v,s = F_q,s ∂q_s + F_v,s ∂v_s + [0 0 M⁻¹_s]), four `aba_derivatives` calls per step.

use crate::error::{SimError, check_step, check_vector};
use crate::plant::Integrator;
use modex_dynamics::{Data, aba_derivatives};
use modex_kinematics::Model;

/// A and B of one plant step, with the buffers to compute them again without allocating.
#[derive(Clone, Debug)]
pub struct StepLinearisation {
    n: usize,
    /// ∂x⁺/∂x, 2n × 2n row-major, x = (q, q̇).
    a: Vec<f64>,
    /// ∂x⁺/∂τ, 2n × n row-major.
    b: Vec<f64>,
    // RK4: ∂q_s/∂z and ∂v_s/∂z (n × 3n each, z = (q, q̇, τ)), the running weighted sum of
    // ∂k_v,s/∂z, the previous stage's ∂k_v/∂z, and the trial state.
    dq: Vec<f64>,
    dv: Vec<f64>,
    dkv: Vec<f64>,
    sum_dkq: Vec<f64>,
    sum_dkv: Vec<f64>,
    trial_q: Vec<f64>,
    trial_v: Vec<f64>,
    k_q: Vec<f64>,
    k_v: Vec<f64>,
}

impl StepLinearisation {
    /// Buffers for a model of n joints (A and B start at zero).
    #[must_use]
    pub fn new(model: &Model) -> Self {
        let n = model.nq();
        let z = |len: usize| vec![0.0; len];
        Self {
            n,
            a: z(4 * n * n),
            b: z(2 * n * n),
            dq: z(3 * n * n),
            dv: z(3 * n * n),
            dkv: z(3 * n * n),
            sum_dkq: z(3 * n * n),
            sum_dkv: z(3 * n * n),
            trial_q: z(n),
            trial_v: z(n),
            k_q: z(n),
            k_v: z(n),
        }
    }

    /// ∂x⁺/∂x of the last [`compute`](Self::compute), 2n × 2n row-major with x = (q, q̇): entry
    /// (r, c) at `r * 2n + c`.
    #[must_use]
    pub fn a(&self) -> &[f64] {
        &self.a
    }

    /// ∂x⁺/∂τ of the last [`compute`](Self::compute), 2n × n row-major.
    #[must_use]
    pub fn b(&self) -> &[f64] {
        &self.b
    }

    /// Linearises one step of `h` seconds of `integrator` from (q, q̇) under the held torque
    /// τ, for the model `model` evaluated in `data` (a `Data` of that model). Errors on sizes,
    /// non-finite inputs, a step that is not positive and finite, or a model this `Self` was
    /// not made for.
    #[allow(clippy::too_many_arguments)]
    pub fn compute(
        &mut self,
        model: &Model,
        data: &mut Data,
        integrator: Integrator,
        h: f64,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
    ) -> Result<(), SimError> {
        let n = self.n;
        if model.nq() != n {
            return Err(SimError::DimensionMismatch {
                what: "model joints (StepLinearisation::new was given another model)",
                expected: n,
                got: model.nq(),
            });
        }
        check_step("h", h)?;
        check_vector("q", q, n)?;
        check_vector("qd", qd, n)?;
        check_vector("tau", tau, n)?;
        match integrator {
            Integrator::SemiImplicitEuler => self.semi_implicit_euler(model, data, h, q, qd, tau),
            Integrator::Rk4 => self.rk4(model, data, h, q, qd, tau),
        }
    }

    fn semi_implicit_euler(
        &mut self,
        model: &Model,
        data: &mut Data,
        h: f64,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
    ) -> Result<(), SimError> {
        let n = self.n;
        let (fq, fv, minv) = aba_derivatives(model, data, q, qd, tau)?;
        let w = 2 * n;
        for i in 0..n {
            for j in 0..n {
                let eye = if i == j { 1.0 } else { 0.0 };
                let (dq, dv, m) = (fq[i * n + j], fv[i * n + j], minv[i * n + j]);
                // Rows 0..n: q⁺ = q + h q̇⁺; rows n..2n: q̇⁺ = q̇ + h f.
                self.a[i * w + j] = eye + h * h * dq;
                self.a[i * w + n + j] = h * eye + h * h * dv;
                self.a[(n + i) * w + j] = h * dq;
                self.a[(n + i) * w + n + j] = eye + h * dv;
                self.b[i * n + j] = h * h * m;
                self.b[(n + i) * n + j] = h * m;
            }
        }
        Ok(())
    }

    fn rk4(
        &mut self,
        model: &Model,
        data: &mut Data,
        h: f64,
        q: &[f64],
        qd: &[f64],
        tau: &[f64],
    ) -> Result<(), SimError> {
        let n = self.n;
        let cols = 3 * n;
        let offsets = [0.0, 0.5 * h, 0.5 * h, h];
        let weights = [1.0, 2.0, 2.0, 1.0];
        self.sum_dkq.fill(0.0);
        self.sum_dkv.fill(0.0);
        for stage in 0..4 {
            let c = offsets[stage];
            // The trial state and its derivative with respect to z = (q, q̇, τ); at stage 0
            // ∂q_0 = [I 0 0], ∂v_0 = [0 I 0]. `dv` still holds ∂v_{s−1} = ∂k_q,{s−1} here.
            if stage == 0 {
                self.trial_q.copy_from_slice(q);
                self.trial_v.copy_from_slice(qd);
            } else {
                for i in 0..n {
                    self.trial_q[i] = q[i] + c * self.k_q[i];
                    self.trial_v[i] = qd[i] + c * self.k_v[i];
                }
            }
            for i in 0..n {
                for j in 0..cols {
                    let eye_q = if j == i { 1.0 } else { 0.0 };
                    let eye_v = if j == n + i { 1.0 } else { 0.0 };
                    let (prev_dkq, prev_dkv) = if stage > 0 {
                        (self.dv[i * cols + j], self.dkv[i * cols + j])
                    } else {
                        (0.0, 0.0)
                    };
                    self.dq[i * cols + j] = eye_q + c * prev_dkq;
                    // Written after its old value (∂k_q of the last stage) was read above.
                    self.dv[i * cols + j] = eye_v + c * prev_dkv;
                }
            }
            let (fq, fv, minv) = aba_derivatives(model, data, &self.trial_q, &self.trial_v, tau)?;
            // ∂k_v,s = F_q ∂q_s + F_v ∂v_s + [0 0 M⁻¹].
            for i in 0..n {
                for j in 0..cols {
                    let mut x = if j >= 2 * n {
                        minv[i * n + (j - 2 * n)]
                    } else {
                        0.0
                    };
                    for k in 0..n {
                        x += fq[i * n + k] * self.dq[k * cols + j]
                            + fv[i * n + k] * self.dv[k * cols + j];
                    }
                    self.dkv[i * cols + j] = x;
                }
            }
            // k_q,s = v_s and k_v,s = q̈(q_s, v_s, τ), for the next stage's trial state.
            self.k_q.copy_from_slice(&self.trial_v);
            self.k_v.copy_from_slice(&data.qdd);
            let w = weights[stage];
            for (s, d) in self.sum_dkq.iter_mut().zip(&self.dv) {
                *s += w * d;
            }
            for (s, d) in self.sum_dkv.iter_mut().zip(&self.dkv) {
                *s += w * d;
            }
        }
        // x⁺ = x + (h/6) Σ w_s k_s: A = [I 0; 0 I] + (h/6) Σ w_s ∂k_s/∂x, B the τ columns.
        let (hw, w2) = (h / 6.0, 2 * n);
        for i in 0..n {
            for j in 0..w2 {
                let eye = if j == i { 1.0 } else { 0.0 };
                let eye_v = if j == n + i { 1.0 } else { 0.0 };
                self.a[i * w2 + j] = eye + hw * self.sum_dkq[i * cols + j];
                self.a[(n + i) * w2 + j] = eye_v + hw * self.sum_dkv[i * cols + j];
            }
            for j in 0..n {
                self.b[i * n + j] = hw * self.sum_dkq[i * cols + 2 * n + j];
                self.b[(n + i) * n + j] = hw * self.sum_dkv[i * cols + 2 * n + j];
            }
        }
        Ok(())
    }
}
