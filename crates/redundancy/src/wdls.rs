//! Weighted damped least squares, eq. 19 (SPEC §2.6): the unique minimiser
//!
//! θ̇ = argmin ‖A θ̇ − b‖² + λ² Σ_j N_j θ̇_j²,
//!
//! of a stack of rows A = [√W_x J_x; √W_z J_z], b = [√W_x Ẋ_cmd; √W_z Ż_d], with joint-position
//! limits by iterative clamping and joint-velocity limits by uniform scaling (SPEC §2.6,
//! "mandatory additions" 1 and 2).
//!
//! With B = A N^{-1/2} (N the joint metric) and u = N^{1/2} θ̇, the minimiser is found by a
//! Householder QR of whichever stacked matrix is smaller, never by forming normal equations:
//! they square the condition number, and on SPEC check 15's near-singular systems a Cholesky
//! solve of them (a fixed-size Cholesky, even with refinement) was up to 5e-9 off a 60-digit
//! solution where this QR stays within 1e-11:
//!
//! - m rows ≤ free joints (always for the 6-row pose task on a redundant arm, whatever n is):
//!   the minimum-norm solution of [B, λI_m] w = b from the QR of its (n + m) × m transpose,
//!   u = w[..n] (the "dual" form θ̇ = N⁻¹Aᵀ(AN⁻¹Aᵀ + λ²I)⁻¹b, without forming AN⁻¹Aᵀ);
//! - otherwise the least-squares solution of [B; λI_n] u = [b; 0] from its (m + n) × n QR.
//!
//! With λ² = 0 the first form is the N-weighted minimum-norm solution (Table 1's limit
//! W_v → 0). The QR is at most (n + [`MAX_SYSTEM`]) × [`MAX_SYSTEM`], its buffers are sized
//! when the solver is created, and solving allocates nothing.

use crate::error::RedundancyError;
use modex_kinematics::Model;

/// Most rows one least-squares system holds (main task plus obstacle rows); the work buffers
/// are (n + rows) × rows, so the dual form always fits whatever the number of joints.
pub const MAX_SYSTEM: usize = 32;

/// A diagonal entry of R below this fraction of the largest one marks a rank-deficient
/// system (possible only with λ² = 0 at a singular configuration); it is then re-solved with
/// λ = [`RANK_FLOOR`] × max |R_ii|.
const RANK_FLOOR: f64 = 1e-10;

/// Position and velocity limits of every joint (SI), as the solver applies them.
#[derive(Clone, Debug, PartialEq)]
pub struct JointLimits {
    /// Lower position limits (m or rad; −∞ for continuous joints).
    pub lower: Vec<f64>,
    /// Upper position limits (m or rad; +∞ for continuous joints).
    pub upper: Vec<f64>,
    /// Velocity limits q̇_max (m/s or rad/s), > 0.
    pub rate: Vec<f64>,
}

impl JointLimits {
    /// The model's position and velocity limits.
    #[must_use]
    pub fn from_model(model: &Model) -> Self {
        Self {
            lower: model.joints.iter().map(|j| j.limits.lower).collect(),
            upper: model.joints.iter().map(|j| j.limits.upper).collect(),
            rate: model.joints.iter().map(|j| j.limits.velocity).collect(),
        }
    }

    /// Number of joints.
    #[must_use]
    pub fn len(&self) -> usize {
        self.lower.len()
    }

    /// Whether there are no joints.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.lower.is_empty()
    }

    /// Whether every q_j lies within [lower_j, upper_j] (exactly, no tolerance).
    #[must_use]
    pub fn contains(&self, q: &[f64]) -> bool {
        q.len() == self.len()
            && q.iter()
                .zip(self.lower.iter().zip(&self.upper))
                .all(|(q, (lo, hi))| *q >= *lo && *q <= *hi)
    }

    /// Explicit Euler step q_next = q + q̇ dt, projected onto the limits so that rounding in
    /// a velocity that exactly reaches a limit cannot carry q past it.
    pub fn integrate(
        &self,
        q: &[f64],
        qdot: &[f64],
        dt: f64,
        q_next: &mut [f64],
    ) -> Result<(), RedundancyError> {
        for (what, len) in [
            ("q", q.len()),
            ("qdot", qdot.len()),
            ("q_next", q_next.len()),
        ] {
            if len != self.len() {
                return Err(RedundancyError::DimensionMismatch {
                    what,
                    expected: self.len(),
                    got: len,
                });
            }
        }
        for j in 0..self.len() {
            q_next[j] = (q[j] + qdot[j] * dt).clamp(self.lower[j], self.upper[j]);
        }
        Ok(())
    }
}

/// Which limits [`Wdls::solve_bounded`] enforces.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LimitPolicy {
    /// Joint-position limits by iterative clamping.
    pub clamp_positions: bool,
    /// Joint-velocity limits by uniform scaling.
    pub scale_velocities: bool,
}

impl Default for LimitPolicy {
    fn default() -> Self {
        Self {
            clamp_positions: true,
            scale_velocities: true,
        }
    }
}

/// What the limit handling of one [`Wdls::solve_bounded`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LimitOutcome {
    /// Joints whose velocity was fixed to reach a position limit this step.
    pub clamped: usize,
    /// The factor the free velocities were divided by (≥ 1; 1 when no rate limit was hit).
    pub velocity_scale: f64,
    /// Least-squares solves performed (1 + clamping rounds).
    pub solves: usize,
    /// Whether the system was rank-deficient and got a minimal ridge (only with λ² = 0 at a
    /// singular configuration).
    pub regularised: bool,
}

/// A weighted damped least-squares system with its work buffers (sized at creation).
#[derive(Clone, Debug)]
pub struct Wdls {
    n: usize,
    capacity: usize,
    m: usize,
    /// Rows already multiplied by √w, row-major (capacity × n).
    rows: Vec<f64>,
    /// Targets already multiplied by √w.
    rhs: Vec<f64>,
    metric: Vec<f64>,
    /// N_j^{-1/2}.
    inv_metric: Vec<f64>,
    damping: f64,
    clamped: Vec<bool>,
    free: Vec<usize>,
    solution: Vec<f64>,
    residual: Vec<f64>,
    /// The stacked matrix being factored, column-major ((n + capacity) × capacity).
    qr: Vec<f64>,
    /// Householder scalars β_k.
    beta: Vec<f64>,
    /// Right-hand side / solution of the stacked system (n + capacity).
    work: Vec<f64>,
    regularised: bool,
}

impl Wdls {
    /// A solver for `n` joints and at most `capacity` rows (≤ [`MAX_SYSTEM`]), with the joint
    /// metric N = 1 and λ² = 0 until set.
    pub fn new(n: usize, capacity: usize) -> Result<Self, RedundancyError> {
        if capacity > MAX_SYSTEM {
            return Err(RedundancyError::InvalidOption {
                field: "capacity",
                value: capacity as f64,
                allowed: "at most MAX_SYSTEM = 32 rows",
            });
        }
        Ok(Self {
            n,
            capacity,
            m: 0,
            rows: vec![0.0; capacity * n],
            rhs: vec![0.0; capacity],
            metric: vec![1.0; n],
            inv_metric: vec![1.0; n],
            damping: 0.0,
            clamped: vec![false; n],
            free: Vec::with_capacity(n),
            solution: vec![0.0; n],
            residual: vec![0.0; capacity],
            qr: vec![0.0; (n + capacity) * capacity],
            beta: vec![0.0; capacity],
            work: vec![0.0; n + capacity],
            regularised: false,
        })
    }

    /// Number of joints n.
    #[must_use]
    pub fn joints(&self) -> usize {
        self.n
    }

    /// Rows pushed since the last [`Wdls::clear`].
    #[must_use]
    pub fn rows(&self) -> usize {
        self.m
    }

    /// Row capacity.
    #[must_use]
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Sets the joint metric N (one positive entry per joint; see [`crate::weights`]).
    pub fn set_metric(&mut self, metric: &[f64]) -> Result<(), RedundancyError> {
        if metric.len() != self.n {
            return Err(RedundancyError::DimensionMismatch {
                what: "metric",
                expected: self.n,
                got: metric.len(),
            });
        }
        if let Some(&value) = metric.iter().find(|v| !(v.is_finite() && **v > 0.0)) {
            return Err(RedundancyError::InvalidOption {
                field: "metric",
                value,
                allowed: "finite and > 0 for every joint",
            });
        }
        self.metric.copy_from_slice(metric);
        for (i, m) in self.inv_metric.iter_mut().zip(metric) {
            *i = 1.0 / m.sqrt();
        }
        Ok(())
    }

    /// Sets λ² ≥ 0 (the damping term is λ² Σ N_j θ̇_j²).
    pub fn set_damping(&mut self, damping: f64) -> Result<(), RedundancyError> {
        if !(damping.is_finite() && damping >= 0.0) {
            return Err(RedundancyError::InvalidOption {
                field: "damping",
                value: damping,
                allowed: "finite and ≥ 0",
            });
        }
        self.damping = damping;
        Ok(())
    }

    /// λ².
    #[must_use]
    pub fn damping(&self) -> f64 {
        self.damping
    }

    /// Removes every row.
    pub fn clear(&mut self) {
        self.m = 0;
    }

    /// Appends the row `√weight · row · θ̇ = √weight · target`.
    pub fn push_row(
        &mut self,
        row: &[f64],
        target: f64,
        weight: f64,
    ) -> Result<(), RedundancyError> {
        if row.len() != self.n {
            return Err(RedundancyError::DimensionMismatch {
                what: "row",
                expected: self.n,
                got: row.len(),
            });
        }
        if let Some(index) = modex_lie::finite::first_non_finite(row) {
            return Err(RedundancyError::NotFinite {
                what: "row",
                index,
                value: row[index],
            });
        }
        if !target.is_finite() {
            return Err(RedundancyError::NotFinite {
                what: "target",
                index: 0,
                value: target,
            });
        }
        self.push_row_with(target, weight, |r| r.copy_from_slice(row))
    }

    /// Appends a row written by `fill` (unweighted; finite by the caller's construction).
    pub(crate) fn push_row_with(
        &mut self,
        target: f64,
        weight: f64,
        fill: impl FnOnce(&mut [f64]),
    ) -> Result<(), RedundancyError> {
        if !(weight.is_finite() && weight >= 0.0) {
            return Err(RedundancyError::InvalidOption {
                field: "weight",
                value: weight,
                allowed: "finite and ≥ 0",
            });
        }
        if self.m == self.capacity {
            return Err(RedundancyError::TooManyRows {
                capacity: self.capacity,
                row: self.m,
            });
        }
        let s = weight.sqrt();
        let row = &mut self.rows[self.m * self.n..(self.m + 1) * self.n];
        fill(row);
        for x in row.iter_mut() {
            *x *= s;
        }
        self.rhs[self.m] = s * target;
        self.m += 1;
        Ok(())
    }

    /// Appends `K` rows at once: `fill` writes them unweighted into a K × n row-major block;
    /// row k is then scaled by √weights[k] together with targets[k].
    pub(crate) fn push_rows_with<const K: usize>(
        &mut self,
        targets: [f64; K],
        weights: [f64; K],
        fill: impl FnOnce(&mut [f64]),
    ) -> Result<(), RedundancyError> {
        if let Some(&w) = weights.iter().find(|w| !(w.is_finite() && **w >= 0.0)) {
            return Err(RedundancyError::InvalidOption {
                field: "weight",
                value: w,
                allowed: "finite and ≥ 0",
            });
        }
        if self.m + K > self.capacity {
            return Err(RedundancyError::TooManyRows {
                capacity: self.capacity,
                row: self.capacity,
            });
        }
        let n = self.n;
        let block = &mut self.rows[self.m * n..(self.m + K) * n];
        fill(block);
        for k in 0..K {
            let row = &mut block[k * n..(k + 1) * n];
            let s = weights[k].sqrt();
            for x in row.iter_mut() {
                *x *= s;
            }
            self.rhs[self.m + k] = s * targets[k];
        }
        self.m += K;
        Ok(())
    }

    /// The last solution θ̇.
    #[must_use]
    pub fn solution(&self) -> &[f64] {
        &self.solution
    }

    /// Which joints the last [`Wdls::solve_bounded`] clamped at a position limit.
    #[must_use]
    pub fn clamped(&self) -> &[bool] {
        &self.clamped
    }

    /// The minimiser without any limits.
    #[must_use = "the solution is also kept in solution()"]
    pub fn solve(&mut self) -> &[f64] {
        self.clamped.fill(false);
        self.regularised = false;
        self.solve_free();
        &self.solution
    }

    /// Whether the last solve met a rank-deficient system and added a minimal ridge.
    #[must_use]
    pub fn was_regularised(&self) -> bool {
        self.regularised
    }

    /// The minimiser with the joint limits of `bounds` for a step of `dt` from `q`:
    ///
    /// 1. solve for the free joints (initially all);
    /// 2. with velocity scaling on, divide the free velocities by max(1, max_j |θ̇_j|/q̇_max,j);
    /// 3. with clamping on, every free joint whose q_j + θ̇_j dt would leave [lower, upper] gets
    ///    exactly the velocity (limit − q_j)/dt, is removed from the free set, and the rest is
    ///    solved again with its contribution moved to the right-hand side; at most n rounds.
    ///
    /// Clamped velocities are not rescaled: they already satisfy the rate limit, because a
    /// scaled free velocity that crosses a limit covers more than the distance to it.
    pub fn solve_bounded(
        &mut self,
        bounds: &JointLimits,
        q: &[f64],
        dt: f64,
        policy: LimitPolicy,
    ) -> Result<LimitOutcome, RedundancyError> {
        if bounds.len() != self.n {
            return Err(RedundancyError::DimensionMismatch {
                what: "bounds",
                expected: self.n,
                got: bounds.len(),
            });
        }
        if q.len() != self.n {
            return Err(RedundancyError::DimensionMismatch {
                what: "q",
                expected: self.n,
                got: q.len(),
            });
        }
        if let Some(index) = modex_lie::finite::first_non_finite(q) {
            return Err(RedundancyError::NotFinite {
                what: "q",
                index,
                value: q[index],
            });
        }
        if !(dt.is_finite() && dt > 0.0) {
            return Err(RedundancyError::InvalidOption {
                field: "dt",
                value: dt,
                allowed: "finite and > 0 s",
            });
        }
        self.clamped.fill(false);
        self.regularised = false;
        let mut outcome = LimitOutcome {
            velocity_scale: 1.0,
            ..LimitOutcome::default()
        };
        for _ in 0..=self.n {
            self.solve_free();
            outcome.solves += 1;
            if policy.scale_velocities {
                let mut s: f64 = 1.0;
                for j in 0..self.n {
                    if !self.clamped[j] {
                        s = s.max(self.solution[j].abs() / bounds.rate[j]);
                    }
                }
                if s > 1.0 {
                    for j in 0..self.n {
                        if !self.clamped[j] {
                            self.solution[j] /= s;
                        }
                    }
                }
                outcome.velocity_scale = s;
            }
            if !policy.clamp_positions {
                break;
            }
            let mut newly = 0;
            for j in 0..self.n {
                if self.clamped[j] {
                    continue;
                }
                let next = q[j] + self.solution[j] * dt;
                let limit = if next > bounds.upper[j] {
                    bounds.upper[j]
                } else if next < bounds.lower[j] {
                    bounds.lower[j]
                } else {
                    continue;
                };
                let mut v = (limit - q[j]) / dt;
                if policy.scale_velocities {
                    // Only a q already outside its limits can ask for more than q̇_max here.
                    v = v.clamp(-bounds.rate[j], bounds.rate[j]);
                }
                self.solution[j] = v;
                self.clamped[j] = true;
                newly += 1;
            }
            outcome.clamped += newly;
            if newly == 0 {
                break;
            }
        }
        outcome.regularised = self.regularised;
        Ok(outcome)
    }

    /// Solves for the free joints with the clamped ones fixed at their current `solution`.
    fn solve_free(&mut self) {
        let (n, m) = (self.n, self.m);
        self.free.clear();
        let mut any_clamped = false;
        for j in 0..n {
            if self.clamped[j] {
                any_clamped = true;
            } else {
                self.free.push(j);
                self.solution[j] = 0.0;
            }
        }
        let nf = self.free.len();
        if nf == 0 || m == 0 {
            return;
        }
        let rows = &self.rows[..m * n];
        let residual = &mut self.residual[..m];
        residual.copy_from_slice(&self.rhs[..m]);
        if any_clamped {
            // r = b − A_c θ̇_c: the clamped joints' motion moved to the right-hand side.
            for (r, row) in residual.iter_mut().zip(rows.chunks_exact(n)) {
                for ((a, x), c) in row.iter().zip(&self.solution).zip(&self.clamped) {
                    if *c {
                        *r -= a * x;
                    }
                }
            }
        }
        let mut lambda = self.damping.sqrt();
        for attempt in 0..2 {
            let max_r = if m <= nf {
                self.solve_dual(lambda)
            } else {
                self.solve_primal(lambda)
            };
            let min_r = self.r_diagonal_min(m.min(nf));
            if attempt == 0 && !(min_r > RANK_FLOOR * max_r) {
                // Rank-deficient (λ = 0 at a singular configuration): a minimal ridge.
                lambda = lambda.max(RANK_FLOOR * max_r).max(f64::MIN_POSITIVE);
                self.regularised = true;
                continue;
            }
            break;
        }
    }

    fn r_diagonal_min(&self, c: usize) -> f64 {
        let p = self.stacked_rows();
        (0..c)
            .map(|k| self.qr[k * p + k].abs())
            .fold(f64::INFINITY, f64::min)
    }

    /// Rows of the stacked matrix of the current form.
    fn stacked_rows(&self) -> usize {
        self.free.len() + self.m
    }

    /// Minimum-norm solution of [B, λI] w = r via the QR of its transpose; writes θ̇_free.
    /// Returns max |R_kk|.
    fn solve_dual(&mut self, lambda: f64) -> f64 {
        let (n, m, nf) = (self.n, self.m, self.free.len());
        let p = nf + m;
        // Column a of Cᵀ is row a of [B, λI]: (B_a,free…, λ e_a).
        for a in 0..m {
            let col = &mut self.qr[a * p..(a + 1) * p];
            let row = &self.rows[a * n..(a + 1) * n];
            for (c, &j) in col.iter_mut().zip(&self.free) {
                *c = row[j] * self.inv_metric[j];
            }
            col[nf..].fill(0.0);
            col[nf + a] = lambda;
        }
        let max_r = householder(&mut self.qr[..p * m], p, m, &mut self.beta[..m]);
        // Rᵀ t = r, then w = Q [t; 0].
        let w = &mut self.work[..p];
        for k in 0..m {
            let mut s = self.residual[k];
            for i in 0..k {
                s -= self.qr[k * p + i] * w[i];
            }
            let d = self.qr[k * p + k];
            w[k] = if d != 0.0 { s / d } else { 0.0 };
        }
        w[m..].fill(0.0);
        for k in (0..m).rev() {
            apply_reflection(&self.qr[k * p..(k + 1) * p], p, m, k, self.beta[k], w);
        }
        for (i, &j) in self.free.iter().enumerate() {
            self.solution[j] = w[i] * self.inv_metric[j];
        }
        max_r
    }

    /// Least-squares solution of [B; λI] u = [r; 0] via its QR; writes θ̇_free. Returns
    /// max |R_kk|.
    fn solve_primal(&mut self, lambda: f64) -> f64 {
        let (n, m, nf) = (self.n, self.m, self.free.len());
        let p = m + nf;
        for (c, &j) in self.free.iter().enumerate() {
            let col = &mut self.qr[c * p..(c + 1) * p];
            for a in 0..m {
                col[a] = self.rows[a * n + j] * self.inv_metric[j];
            }
            col[m..].fill(0.0);
            col[m + c] = lambda;
        }
        let max_r = householder(&mut self.qr[..p * nf], p, nf, &mut self.beta[..nf]);
        let w = &mut self.work[..p];
        w[..m].copy_from_slice(&self.residual[..m]);
        w[m..].fill(0.0);
        for k in 0..nf {
            apply_reflection(&self.qr[k * p..(k + 1) * p], p, nf, k, self.beta[k], w);
        }
        for k in (0..nf).rev() {
            let mut s = w[k];
            for c in k + 1..nf {
                s -= self.qr[c * p + k] * w[c];
            }
            let d = self.qr[k * p + k];
            w[k] = if d != 0.0 { s / d } else { 0.0 };
        }
        for (c, &j) in self.free.iter().enumerate() {
            self.solution[j] = w[c] * self.inv_metric[j];
        }
        max_r
    }
}

/// In-place Householder QR of the column-major p × c matrix `a` whose last c rows are
/// λ I (p ≥ c): R on and above the diagonal, the reflection vectors v_k (v_k[k] = 1
/// implicit) below it, β_k in `beta`. Returns max |R_kk|.
///
/// Because the bottom block is diagonal, column k has no entry below row p − c + k when its
/// reflection is formed, so reflection k acts on rows k..=p − c + k only ([`support`]).
fn householder(a: &mut [f64], p: usize, c: usize, beta: &mut [f64]) -> f64 {
    let mut max_r: f64 = 0.0;
    for k in 0..c {
        let end = support(p, c, k);
        let (done, rest) = a.split_at_mut((k + 1) * p);
        let col = &mut done[k * p..(k + 1) * p];
        let (head, tail) = col[k..end].split_at_mut(1);
        let x0 = head[0];
        let sigma: f64 = tail.iter().map(|x| x * x).sum();
        if sigma == 0.0 {
            beta[k] = 0.0;
            max_r = max_r.max(x0.abs());
            continue;
        }
        let norm = (x0 * x0 + sigma).sqrt();
        // v = x − α e_k with α = −sign(x0)‖x‖ avoids cancellation; scaled so v_k = 1.
        let alpha = if x0 > 0.0 { -norm } else { norm };
        let v0 = x0 - alpha;
        let inv = 1.0 / v0;
        for x in tail.iter_mut() {
            *x *= inv;
        }
        let b = -v0 / alpha;
        beta[k] = b;
        head[0] = alpha;
        max_r = max_r.max(norm);
        let v: &[f64] = tail;
        let len = v.len();
        for other in rest.chunks_exact_mut(p) {
            let (o0, orest) = other[k..end].split_at_mut(1);
            let orest = &mut orest[..len];
            let mut s = o0[0];
            for i in 0..len {
                s += orest[i] * v[i];
            }
            s *= b;
            o0[0] -= s;
            for i in 0..len {
                orest[i] -= s * v[i];
            }
        }
    }
    max_r
}

/// One past the last row reflection k of [`householder`] touches.
fn support(p: usize, c: usize, k: usize) -> usize {
    (p - c + k + 1).min(p)
}

/// w ← (I − β v vᵀ) w for reflection k of [`householder`], stored in `col`.
fn apply_reflection(col: &[f64], p: usize, c: usize, k: usize, beta: f64, w: &mut [f64]) {
    if beta == 0.0 {
        return;
    }
    let end = support(p, c, k);
    let v = &col[k + 1..end];
    let (w0, wrest) = w[k..end].split_at_mut(1);
    let mut s = w0[0];
    for (x, v) in wrest.iter().zip(v) {
        s += x * v;
    }
    s *= beta;
    w0[0] -= s;
    for (x, v) in wrest.iter_mut().zip(v) {
        *x -= s * v;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn identity_rows_with_damping_shrink_by_one_over_one_plus_lambda() {
        let mut w = Wdls::new(3, 3).unwrap();
        w.set_damping(0.5).unwrap();
        for i in 0..3 {
            let mut row = [0.0; 3];
            row[i] = 1.0;
            w.push_row(&row, 1.0 + i as f64, 1.0).unwrap();
        }
        let x = w.solve().to_vec();
        for i in 0..3 {
            assert!((x[i] - (1.0 + i as f64) / 1.5).abs() < 1e-15, "{x:?}");
        }
    }

    #[test]
    fn rejects_bad_rows_and_overflow() {
        let mut w = Wdls::new(2, 1).unwrap();
        assert!(matches!(
            w.push_row(&[1.0], 0.0, 1.0),
            Err(RedundancyError::DimensionMismatch { .. })
        ));
        assert!(matches!(
            w.push_row(&[1.0, f64::NAN], 0.0, 1.0),
            Err(RedundancyError::NotFinite { index: 1, .. })
        ));
        w.push_row(&[1.0, 0.0], 0.0, 1.0).unwrap();
        assert!(matches!(
            w.push_row(&[1.0, 0.0], 0.0, 1.0),
            Err(RedundancyError::TooManyRows {
                capacity: 1,
                row: 1
            })
        ));
        assert!(Wdls::new(2, MAX_SYSTEM + 1).is_err());
        assert!(w.set_metric(&[1.0, 0.0]).is_err());
        assert!(w.set_damping(-1.0).is_err());
    }

    #[test]
    fn singular_undamped_system_is_regularised_not_nan() {
        let mut w = Wdls::new(2, 2).unwrap();
        w.push_row(&[1.0, 1.0], 1.0, 1.0).unwrap();
        w.push_row(&[1.0, 1.0], 1.0, 1.0).unwrap();
        let x = w.solve().to_vec();
        assert!(w.was_regularised());
        assert!(x.iter().all(|v| v.is_finite()));
        // The minimum-norm solution of x₀ + x₁ = 1 is (½, ½).
        assert!(
            (x[0] - 0.5).abs() < 1e-6 && (x[1] - 0.5).abs() < 1e-6,
            "{x:?}"
        );
    }
}
