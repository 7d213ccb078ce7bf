//! The continuous-time algebraic Riccati equation (CARE) of LQR,
//!
//! ```text
//! Aᵀ P + P A − P B R⁻¹ Bᵀ P + Q = 0,      K = R⁻¹ Bᵀ P,
//! ```
//!
//! solved for its stabilising solution (A − B K Hurwitz) by the matrix sign function of the
//! Hamiltonian H = [A, −B R⁻¹ Bᵀ; −Q, −Aᵀ] with determinant scaling (Roberts 1971; Byers 1987):
//! Z ← (c Z + (c Z)⁻¹)/2 converges quadratically to W = sign(H), and the stable invariant
//! subspace [I; P] of H satisfies (W + I)[I; P] = 0, solved for P in the least-squares sense.
//! The sign function's accuracy falls with the conditioning of P, so P is then refined by
//! Newton's method on the Riccati residual (Kleinman 1968), each step a Lyapunov equation
//! solved by the same scaled sign iteration (Roberts 1971), until the residual stops falling.
//! Dense, for the small systems of a manipulator (2n states, n inputs); every buffer is made
//! once by [`Care::new`], so [`Care::solve`] does not allocate.

use crate::error::ControlError;
use modex_lie::dense::{DenseError, cholesky, cholesky_solve_strided, lu, lu_inverse};

/// Iterations after which the sign iteration is declared not convergent (quadratic
/// convergence needs 10–20 from a scaled start).
const MAX_ITERATIONS: usize = 100;
/// Relative change of an iterate below which the iteration has converged: convergence is
/// quadratic, so the iterate is then within ~1e-20 (rounding) of its limit.
const TOLERANCE: f64 = 1e-10;
/// Relative change below which determinant scaling is switched off (it would only slow the
/// final quadratic steps).
const SCALING_OFF: f64 = 1e-2;
/// The relative residual at which Newton refinement stops: rounding level of its terms.
const RESIDUAL_FLOOR: f64 = 64.0 * f64::EPSILON;
/// Newton refinements at most (from the sign function's P one or two suffice).
const NEWTON_STEPS: usize = 4;

/// A reusable CARE solver for `states` states and `inputs` inputs.
#[derive(Clone, Debug)]
pub struct Care {
    m: usize,
    p: usize,
    /// The sign iterate Z (2m × 2m), then W = sign(H).
    z: Vec<f64>,
    /// Z⁻¹ and the LU factor it is formed from (2m × 2m each).
    z_inv: Vec<f64>,
    lu: Vec<f64>,
    pivots: Vec<usize>,
    /// R⁻¹ Bᵀ (p × m) and the Cholesky factor of R (p × p).
    r_inv_bt: Vec<f64>,
    r_factor: Vec<f64>,
    /// The normal equations of the least-squares solve (m × m), their factor, and their right
    /// side (m × m).
    normal: Vec<f64>,
    normal_factor: Vec<f64>,
    rhs: Vec<f64>,
    /// The solution P (m × m, symmetric) and the gain K = R⁻¹ Bᵀ P (p × m).
    solution: Vec<f64>,
    gain: Vec<f64>,
    /// G = B R⁻¹ Bᵀ, the Riccati residual, and the Lyapunov iteration's A_j, C_j, A_j⁻¹, its
    /// LU factor and a product (m × m each).
    g: Vec<f64>,
    residual: Vec<f64>,
    lyap_a: Vec<f64>,
    lyap_c: Vec<f64>,
    lyap_inv: Vec<f64>,
    lyap_lu: Vec<f64>,
    product: Vec<f64>,
    previous: Vec<f64>,
    lyap_pivots: Vec<usize>,
    iterations: usize,
    relative_residual: f64,
}

impl Care {
    /// Buffers for a system of `states` states and `inputs` inputs.
    #[must_use]
    pub fn new(states: usize, inputs: usize) -> Self {
        let (m, p) = (states, inputs);
        let big = 4 * m * m;
        Self {
            m,
            p,
            z: vec![0.0; big],
            z_inv: vec![0.0; big],
            lu: vec![0.0; big],
            pivots: vec![0; 2 * m],
            r_inv_bt: vec![0.0; p * m],
            r_factor: vec![0.0; p * p],
            normal: vec![0.0; m * m],
            normal_factor: vec![0.0; m * m],
            rhs: vec![0.0; m * m],
            solution: vec![0.0; m * m],
            gain: vec![0.0; p * m],
            g: vec![0.0; m * m],
            residual: vec![0.0; m * m],
            lyap_a: vec![0.0; m * m],
            lyap_c: vec![0.0; m * m],
            lyap_inv: vec![0.0; m * m],
            lyap_lu: vec![0.0; m * m],
            product: vec![0.0; m * m],
            previous: vec![0.0; m * m],
            lyap_pivots: vec![0; m],
            iterations: 0,
            relative_residual: f64::NAN,
        }
    }

    /// Number of states m.
    #[must_use]
    pub fn states(&self) -> usize {
        self.m
    }

    /// Number of inputs p.
    #[must_use]
    pub fn inputs(&self) -> usize {
        self.p
    }

    /// P of the last successful [`solve`](Self::solve), m × m row-major (symmetric).
    #[must_use]
    pub fn solution(&self) -> &[f64] {
        &self.solution
    }

    /// K = R⁻¹ Bᵀ P of the last successful solve, p × m row-major: u = −K x is the LQR law.
    #[must_use]
    pub fn gain(&self) -> &[f64] {
        &self.gain
    }

    /// Sign iterations the last solve took (of the Hamiltonian, then of every Lyapunov
    /// equation of the Newton refinement).
    #[must_use]
    pub fn iterations(&self) -> usize {
        self.iterations
    }

    /// ‖Aᵀ P + P A − P G P + Q‖_F over the sum of its terms' norms, for the returned P.
    #[must_use]
    pub fn relative_residual(&self) -> f64 {
        self.relative_residual
    }

    /// Solves the CARE for A (m × m), B (m × p), Q (m × m, symmetric ≥ 0) and R (p × p,
    /// symmetric > 0), all row-major. Errors on sizes, non-finite entries, an R that is not
    /// positive definite, and a Hamiltonian with eigenvalues on the imaginary axis (no
    /// stabilising solution: (A, B) not stabilisable or (Q, A) not detectable).
    pub fn solve(
        &mut self,
        a: &[f64],
        b: &[f64],
        q: &[f64],
        r: &[f64],
    ) -> Result<(), ControlError> {
        let (m, p) = (self.m, self.p);
        for (what, x, len) in [
            ("care.a", a, m * m),
            ("care.b", b, m * p),
            ("care.q", q, m * m),
            ("care.r", r, p * p),
        ] {
            crate::validate::input_vector(what, x, len)?;
        }
        self.r_inv_bt_from(b, r)?;
        self.hamiltonian(a, b, q);
        self.sign_iteration()?;
        self.stable_subspace()?;
        self.refine(a, q)?;
        // K = (R⁻¹ Bᵀ) P.
        for i in 0..p {
            for j in 0..m {
                self.gain[i * m + j] = (0..m)
                    .map(|k| self.r_inv_bt[i * m + k] * self.solution[k * m + j])
                    .sum();
            }
        }
        Ok(())
    }

    /// R⁻¹ Bᵀ by a Cholesky factor of R.
    fn r_inv_bt_from(&mut self, b: &[f64], r: &[f64]) -> Result<(), ControlError> {
        let (m, p) = (self.m, self.p);
        cholesky(r, &mut self.r_factor, p).map_err(|e| match e {
            DenseError::NotPositiveDefinite { .. } => ControlError::RiccatiFailed {
                reason: "R is not symmetric positive definite",
                iterations: 0,
            },
            other => other.into(),
        })?;
        for j in 0..m {
            // Column j of Bᵀ is row j of B.
            for i in 0..p {
                self.r_inv_bt[i * m + j] = b[j * p + i];
            }
            cholesky_solve_strided(&self.r_factor, p, &mut self.r_inv_bt[j..], m)?;
        }
        Ok(())
    }

    /// Z = H = [A, −G; −Q, −Aᵀ] with G = B R⁻¹ Bᵀ.
    fn hamiltonian(&mut self, a: &[f64], b: &[f64], q: &[f64]) {
        let (m, p) = (self.m, self.p);
        let w = 2 * m;
        for i in 0..m {
            for j in 0..m {
                let g: f64 = (0..p)
                    .map(|k| b[i * p + k] * self.r_inv_bt[k * m + j])
                    .sum();
                self.g[i * m + j] = g;
                self.z[i * w + j] = a[i * m + j];
                self.z[i * w + m + j] = -g;
                self.z[(m + i) * w + j] = -q[i * m + j];
                self.z[(m + i) * w + m + j] = -a[j * m + i];
            }
        }
    }

    /// Z ← (c Z + (c Z)⁻¹)/2 until Z stops changing; Z is then sign(H).
    fn sign_iteration(&mut self) -> Result<(), ControlError> {
        let w = 2 * self.m;
        let mut scaling = true;
        for iteration in 1..=MAX_ITERATIONS {
            self.iterations = iteration;
            self.lu.copy_from_slice(&self.z);
            let log_det = lu(&mut self.lu, w, &mut self.pivots).map_err(|e| match e {
                DenseError::Singular { .. } => ControlError::RiccatiFailed {
                    reason: "the Hamiltonian has eigenvalues on the imaginary axis (a singular sign iterate): (A, B) is not stabilisable or (Q, A) not detectable",
                    iterations: iteration,
                },
                other => other.into(),
            })?;
            lu_inverse(&self.lu, w, &self.pivots, &mut self.z_inv)?;
            // |det(c Z)| = 1 balances the eigenvalues' distances from ±1.
            let c = if scaling {
                (-log_det / w as f64).exp()
            } else {
                1.0
            };
            let (mut change, mut size) = (0.0_f64, 0.0_f64);
            for (z, zi) in self.z.iter_mut().zip(&self.z_inv) {
                let next = 0.5 * (c * *z + *zi / c);
                change = change.max((next - *z).abs());
                size = size.max(next.abs());
                *z = next;
            }
            if !(change.is_finite() && size.is_finite()) {
                return Err(ControlError::RiccatiFailed {
                    reason: "the sign iteration overflowed",
                    iterations: iteration,
                });
            }
            let relative = change / size.max(f64::MIN_POSITIVE);
            if relative < SCALING_OFF {
                scaling = false;
            }
            if relative <= TOLERANCE {
                return Ok(());
            }
        }
        Err(ControlError::RiccatiFailed {
            reason: "the sign iteration did not converge (eigenvalues of the Hamiltonian close to the imaginary axis)",
            iterations: MAX_ITERATIONS,
        })
    }

    /// P from [W₁₂; W₂₂ + I] P = −[W₁₁ + I; W₂₁] by its normal equations, symmetrised.
    fn stable_subspace(&mut self) -> Result<(), ControlError> {
        let m = self.m;
        let w = 2 * m;
        let z = &self.z;
        // Column blocks of W + I: left (x = I part) and right (P part).
        let left = |r: usize, c: usize| z[r * w + c] + if r == c { 1.0 } else { 0.0 };
        let right = |r: usize, c: usize| z[r * w + m + c] + if r == m + c { 1.0 } else { 0.0 };
        for i in 0..m {
            for j in 0..m {
                let (mut n, mut h) = (0.0, 0.0);
                for r in 0..w {
                    n += right(r, i) * right(r, j);
                    h -= right(r, i) * left(r, j);
                }
                self.normal[i * m + j] = n;
                self.rhs[i * m + j] = h;
            }
        }
        cholesky(&self.normal, &mut self.normal_factor, m).map_err(|e| match e {
            DenseError::NotPositiveDefinite { .. } => ControlError::RiccatiFailed {
                reason: "the stable invariant subspace is not of the form [I; P]",
                iterations: self.iterations,
            },
            other => other.into(),
        })?;
        for j in 0..m {
            cholesky_solve_strided(&self.normal_factor, m, &mut self.rhs[j..], m)?;
        }
        for i in 0..m {
            for j in 0..m {
                self.solution[i * m + j] = 0.5 * (self.rhs[i * m + j] + self.rhs[j * m + i]);
            }
        }
        if let Some(index) = modex_lie::finite::first_non_finite(&self.solution) {
            return Err(ControlError::NotFinite {
                what: "care.solution",
                index,
                value: self.solution[index],
            });
        }
        Ok(())
    }

    /// Newton steps P ← P + X, (A − G P)ᵀ X + X (A − G P) = −Res(P), kept while the
    /// residual falls; P is left at the smallest residual found.
    fn refine(&mut self, a: &[f64], q: &[f64]) -> Result<(), ControlError> {
        let m = self.m;
        let mut best = self.riccati_residual(a, q);
        for _ in 0..NEWTON_STEPS {
            if best <= RESIDUAL_FLOOR {
                break;
            }
            // A_k = A − G P.
            for i in 0..m {
                for j in 0..m {
                    let gp: f64 = (0..m)
                        .map(|k| self.g[i * m + k] * self.solution[k * m + j])
                        .sum();
                    self.lyap_a[i * m + j] = a[i * m + j] - gp;
                }
            }
            self.lyap_c.copy_from_slice(&self.residual);
            if self.lyapunov().is_err() {
                break;
            }
            // X = C_∞ / 2, symmetrised; try P + X and keep it only if it is better.
            self.previous.copy_from_slice(&self.solution);
            for i in 0..m {
                for j in 0..m {
                    let x = 0.25 * (self.lyap_c[i * m + j] + self.lyap_c[j * m + i]);
                    self.solution[i * m + j] += x;
                }
            }
            let next = self.riccati_residual(a, q);
            if !(next < best) {
                self.solution.copy_from_slice(&self.previous);
                self.riccati_residual(a, q);
                break;
            }
            best = next;
        }
        self.relative_residual = best;
        Ok(())
    }

    /// Res(P) = Aᵀ P + P A − P G P + Q into `residual`; returns its relative size.
    fn riccati_residual(&mut self, a: &[f64], q: &[f64]) -> f64 {
        let m = self.m;
        let p = &self.solution;
        // product = G P.
        for i in 0..m {
            for j in 0..m {
                self.product[i * m + j] = (0..m).map(|k| self.g[i * m + k] * p[k * m + j]).sum();
            }
        }
        let (mut res, mut size) = (0.0, 0.0);
        let (mut n_ap, mut n_pgp, mut n_q) = (0.0, 0.0, 0.0);
        for i in 0..m {
            for j in 0..m {
                // (Aᵀ P)_ij = Σ_k A_ki P_kj; (P A)_ij = Σ_k P_ik A_kj; (P G P)_ij.
                let (mut atp, mut pa, mut pgp) = (0.0, 0.0, 0.0);
                for k in 0..m {
                    atp += a[k * m + i] * p[k * m + j];
                    pa += p[i * m + k] * a[k * m + j];
                    pgp += p[i * m + k] * self.product[k * m + j];
                }
                let r = atp + pa - pgp + q[i * m + j];
                self.residual[i * m + j] = r;
                res += r * r;
                n_ap += atp * atp + pa * pa;
                n_pgp += pgp * pgp;
                n_q += q[i * m + j] * q[i * m + j];
            }
        }
        size += n_ap.sqrt() + n_pgp.sqrt() + n_q.sqrt();
        res.sqrt() / size.max(f64::MIN_POSITIVE)
    }

    /// Solves A_jᵀ X + X A_j + C = 0 for a Hurwitz A_j = `lyap_a`, C = `lyap_c`, by the scaled
    /// sign iteration A ← (γA + (γA)⁻¹)/2, C ← (γC + A⁻ᵀ C A⁻¹/γ)/2; leaves 2X in `lyap_c`.
    fn lyapunov(&mut self) -> Result<(), ()> {
        let m = self.m;
        let mut scaling = true;
        for _ in 0..MAX_ITERATIONS {
            self.iterations += 1;
            self.lyap_lu.copy_from_slice(&self.lyap_a);
            let log_det = lu(&mut self.lyap_lu, m, &mut self.lyap_pivots).map_err(drop)?;
            lu_inverse(&self.lyap_lu, m, &self.lyap_pivots, &mut self.lyap_inv).map_err(drop)?;
            let c = if scaling {
                (-log_det / m as f64).exp()
            } else {
                1.0
            };
            // product = C A⁻¹, then C ← (γ C + A⁻ᵀ (C A⁻¹) / γ) / 2.
            for i in 0..m {
                for j in 0..m {
                    self.product[i * m + j] = (0..m)
                        .map(|k| self.lyap_c[i * m + k] * self.lyap_inv[k * m + j])
                        .sum();
                }
            }
            for i in 0..m {
                for j in 0..m {
                    let t: f64 = (0..m)
                        .map(|k| self.lyap_inv[k * m + i] * self.product[k * m + j])
                        .sum();
                    self.lyap_c[i * m + j] = 0.5 * (c * self.lyap_c[i * m + j] + t / c);
                }
            }
            let (mut change, mut size) = (0.0_f64, 0.0_f64);
            for (x, xi) in self.lyap_a.iter_mut().zip(&self.lyap_inv) {
                let next = 0.5 * (c * *x + *xi / c);
                change = change.max((next - *x).abs());
                size = size.max(next.abs());
                *x = next;
            }
            if !(change.is_finite() && size.is_finite()) {
                return Err(());
            }
            let relative = change / size.max(f64::MIN_POSITIVE);
            if relative < SCALING_OFF {
                scaling = false;
            }
            if relative <= TOLERANCE {
                return Ok(());
            }
        }
        Err(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn matmul(a: &[f64], b: &[f64], n: usize, k: usize, m: usize) -> Vec<f64> {
        let mut c = vec![0.0; n * m];
        for i in 0..n {
            for j in 0..m {
                c[i * m + j] = (0..k).map(|l| a[i * k + l] * b[l * m + j]).sum();
            }
        }
        c
    }

    fn transpose(a: &[f64], n: usize, m: usize) -> Vec<f64> {
        let mut t = vec![0.0; n * m];
        for i in 0..n {
            for j in 0..m {
                t[j * n + i] = a[i * m + j];
            }
        }
        t
    }

    fn norm(a: &[f64]) -> f64 {
        a.iter().map(|x| x * x).sum::<f64>().sqrt()
    }

    /// ‖Aᵀ P + P A − P B R⁻¹ Bᵀ P + Q‖ over the size of its terms.
    fn relative_residual(care: &Care, a: &[f64], b: &[f64], q: &[f64]) -> f64 {
        let (m, p) = (care.states(), care.inputs());
        let pm = care.solution();
        let at_p = matmul(&transpose(a, m, m), pm, m, m, m);
        let p_a = matmul(pm, a, m, m, m);
        // P B R⁻¹ Bᵀ P = (P B) K.
        let pbk = matmul(&matmul(pm, b, m, m, p), care.gain(), m, p, m);
        let residual: Vec<f64> = (0..m * m)
            .map(|i| at_p[i] + p_a[i] - pbk[i] + q[i])
            .collect();
        norm(&residual) / (norm(&at_p) + norm(&p_a) + norm(&pbk) + norm(q))
    }

    /// True when P is positive definite (its Cholesky exists).
    fn positive_definite(p: &[f64], m: usize) -> bool {
        let mut f = vec![0.0; m * m];
        cholesky(p, &mut f, m).is_ok()
    }

    #[test]
    fn double_integrator_matches_the_closed_form() {
        // ẍ = u, Q = I, R = 1: P = [√3 1; 1 √3], K = [1 √3] (closed form).
        let mut care = Care::new(2, 1);
        care.solve(
            &[0.0, 1.0, 0.0, 0.0],
            &[0.0, 1.0],
            &[1.0, 0.0, 0.0, 1.0],
            &[1.0],
        )
        .unwrap();
        let s3 = 3.0_f64.sqrt();
        for (got, want) in care.solution().iter().zip([s3, 1.0, 1.0, s3]) {
            assert!((got - want).abs() < 1e-14, "{got} vs {want}");
        }
        for (got, want) in care.gain().iter().zip([1.0, s3]) {
            assert!((got - want).abs() < 1e-14, "{got} vs {want}");
        }
    }

    #[test]
    fn scalar_system_matches_the_closed_form() {
        // ẋ = a x + b u: p = r (a + √(a² + b² q / r)) / b² for unstable and stable a.
        for (a, b, q, r) in [
            (2.0, 0.5, 3.0, 0.1),
            (-1.0, 4.0, 0.5, 2.0),
            (0.0, 1e3, 1e4, 1e-2),
        ] {
            let mut care = Care::new(1, 1);
            care.solve(&[a], &[b], &[q], &[r]).unwrap();
            let want = r * (a + (a * a + b * b * q / r).sqrt()) / (b * b);
            let got = care.solution()[0];
            assert!((got - want).abs() <= 1e-14 * want.abs(), "{got} vs {want}");
        }
    }

    #[test]
    fn random_systems_satisfy_the_equation_with_a_stabilising_solution() {
        // The stabilising solution is unique: a residual at rounding level, P > 0 and
        // (A − BK)ᵀP + P(A − BK) = −(Q + KᵀRK) < 0 (so A − BK is Hurwitz) identify it.
        let mut rng = ChaCha8Rng::seed_from_u64(17);
        let mut solved = 0;
        for draw in 0..200 {
            let m = 1 + draw % 8;
            let p = 1 + draw % m.max(1);
            let a: Vec<f64> = (0..m * m).map(|_| rng.random_range(-3.0..3.0)).collect();
            let b: Vec<f64> = (0..m * p).map(|_| rng.random_range(-2.0..2.0)).collect();
            // Q = CᵀC + εI > 0 and R diagonal > 0.
            let c: Vec<f64> = (0..m * m).map(|_| rng.random_range(-1.0..1.0)).collect();
            let mut q = matmul(&transpose(&c, m, m), &c, m, m, m);
            for i in 0..m {
                q[i * m + i] += 0.1;
            }
            let mut r = vec![0.0; p * p];
            for i in 0..p {
                r[i * p + i] = rng.random_range(0.1..10.0);
            }
            let mut care = Care::new(m, p);
            if care.solve(&a, &b, &q, &r).is_err() {
                // A random B may leave (A, B) unstabilisable; such draws are rare and are
                // exactly the ones without a solution.
                continue;
            }
            let res = relative_residual(&care, &a, &b, &q);
            assert!(res < 1e-11, "draw {draw} (m {m}, p {p}): residual {res:e}");
            assert!(
                (care.relative_residual() - res).abs() < 1e-11,
                "draw {draw}: the solver's own residual {:e} vs {res:e}",
                care.relative_residual()
            );
            solved += 1;
            assert!(
                positive_definite(care.solution(), m),
                "draw {draw}: P not > 0"
            );
            // −((A − BK)ᵀP + P(A − BK)) = Q + KᵀRK must be > 0.
            let bk = matmul(&b, care.gain(), m, p, m);
            let acl: Vec<f64> = a.iter().zip(&bk).map(|(x, y)| x - y).collect();
            let lyap_t = matmul(&transpose(&acl, m, m), care.solution(), m, m, m);
            let lyap = matmul(care.solution(), &acl, m, m, m);
            let neg: Vec<f64> = lyap_t.iter().zip(&lyap).map(|(x, y)| -(x + y)).collect();
            assert!(
                positive_definite(&neg, m),
                "draw {draw}: A − BK not Hurwitz"
            );
        }
        assert!(solved >= 190, "only {solved} of 200 draws solved");
    }

    #[test]
    fn unstabilisable_and_bad_inputs_are_errors() {
        // ẋ = x (unstable) with B = 0: no stabilising feedback exists.
        let mut care = Care::new(1, 1);
        let err = care.solve(&[1.0], &[0.0], &[1.0], &[1.0]).unwrap_err();
        assert!(matches!(err, ControlError::RiccatiFailed { .. }), "{err}");
        // The undamped oscillator with no state weight: eigenvalues on the imaginary axis.
        let mut care = Care::new(2, 1);
        let err = care
            .solve(&[0.0, 1.0, -1.0, 0.0], &[0.0, 1.0], &[0.0; 4], &[1.0])
            .unwrap_err();
        assert!(matches!(err, ControlError::RiccatiFailed { .. }), "{err}");
        let err = care
            .solve(
                &[0.0, 1.0, 0.0, 0.0],
                &[0.0, 1.0],
                &[1.0, 0.0, 0.0, 1.0],
                &[-1.0],
            )
            .unwrap_err();
        assert!(err.to_string().contains("positive definite"), "{err}");
        let err = care
            .solve(&[0.0, 1.0, 0.0, f64::NAN], &[0.0, 1.0], &[1.0; 4], &[1.0])
            .unwrap_err();
        assert!(err.to_string().contains("care.a[3]"), "{err}");
        let err = care
            .solve(&[0.0; 3], &[0.0, 1.0], &[1.0; 4], &[1.0])
            .unwrap_err();
        assert!(err.to_string().contains("care.a"), "{err}");
    }
}
