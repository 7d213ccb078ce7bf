//! The last few rows of a joint reference produced tick by tick: what the closed loop between
//! two ticks reads, interpolated exactly as [`crate::SampledJointReference`] interpolates a whole
//! trajectory, so a mission's controller sees the same reference bit for bit.

use crate::joint_reference::JointReference;

/// Rows kept: the interval [t_k, t_{k+1}) reads rows k and k+1, and row k − 1 when t/dt
/// rounds just below k; row k + 2 holds the q̇ that q̈_{k+1} needs.
pub(super) const ROWS: usize = 4;

/// A ring of joint reference rows (q, q̇, q̈) at t = k·period, k = 0..=last.
#[derive(Clone, Debug)]
pub(super) struct ReferenceWindow {
    period: f64,
    last: usize,
    n: usize,
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
}

impl ReferenceWindow {
    pub(super) fn new(n: usize, period: f64, last: usize) -> Self {
        Self {
            period,
            last,
            n,
            q: vec![0.0; ROWS * n],
            qd: vec![0.0; ROWS * n],
            qdd: vec![0.0; ROWS * n],
        }
    }

    fn at(&self, k: usize) -> std::ops::Range<usize> {
        let r = k % ROWS;
        r * self.n..(r + 1) * self.n
    }

    /// Stores q_k and q̇_k (q̈_k comes later, with q̇_{k+1}).
    pub(super) fn set(&mut self, k: usize, q: &[f64], qd: &[f64]) {
        let r = self.at(k);
        self.q[r.clone()].copy_from_slice(q);
        self.qd[r].copy_from_slice(qd);
    }

    /// Writes q̈_k from the rates its stencil names (`rows[a]`, `rows[b]`, span in s).
    pub(super) fn set_acceleration(&mut self, k: usize) {
        let r = self.at(k);
        match modex_redundancy::trajectory::acceleration_stencil(k, self.last) {
            Some((a, b, steps)) => {
                let (ra, rb) = (self.at(a), self.at(b));
                let h = steps as f64 * self.period;
                for j in 0..self.n {
                    self.qdd[r.start + j] = (self.qd[rb.start + j] - self.qd[ra.start + j]) / h;
                }
            }
            None => self.qdd[r].fill(0.0),
        }
    }

    pub(super) fn q(&self, k: usize) -> &[f64] {
        &self.q[self.at(k)]
    }

    pub(super) fn qd(&self, k: usize) -> &[f64] {
        &self.qd[self.at(k)]
    }

    pub(super) fn qdd(&self, k: usize) -> &[f64] {
        &self.qdd[self.at(k)]
    }
}

impl JointReference for ReferenceWindow {
    fn dof(&self) -> usize {
        self.n
    }

    fn sample(&self, t: f64, q: &mut [f64], qd: &mut [f64], qdd: &mut [f64]) {
        let x = (t / self.period).clamp(0.0, self.last as f64);
        let k = (x.floor() as usize).min(self.last);
        let k1 = (k + 1).min(self.last);
        let f = x - k as f64;
        let (a, b) = (self.at(k), self.at(k1));
        for (out, rows) in [(q, &self.q), (qd, &self.qd), (qdd, &self.qdd)] {
            for j in 0..out.len() {
                out[j] = rows[a.start + j] + f * (rows[b.start + j] - rows[a.start + j]);
            }
        }
    }
}
