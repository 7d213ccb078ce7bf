//! Pareto dominance: the non-dominated set of n objectives with senses, the fast non-dominated
//! sort and crowding distance of NSGA-II (Deb et al. 2002), and the exact 2-D hypervolume.

use crate::error::DesignError;
use serde::{Deserialize, Serialize};

/// Whether an objective is to be maximised or minimised.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Sense {
    /// Smaller is better.
    Minimise,
    /// Larger is better.
    Maximise,
}

impl Sense {
    /// The value in minimisation form: itself, or its negation for `Maximise`.
    #[inline]
    #[must_use]
    pub fn to_minimised(self, value: f64) -> f64 {
        match self {
            Sense::Minimise => value,
            Sense::Maximise => -value,
        }
    }
}

/// Whether `a` Pareto-dominates `b`: no worse in every objective and better in at least one.
/// The slices must have the same length as `senses` (not checked here; see [`non_dominated`]).
#[must_use]
pub fn dominates(a: &[f64], b: &[f64], senses: &[Sense]) -> bool {
    let mut better = false;
    for ((&x, &y), &s) in a.iter().zip(b).zip(senses) {
        let (x, y) = (s.to_minimised(x), s.to_minimised(y));
        if x > y {
            return false;
        }
        better |= x < y;
    }
    better
}

fn check_points<P: AsRef<[f64]>>(points: &[P], senses: &[Sense]) -> Result<(), DesignError> {
    for (i, p) in points.iter().enumerate() {
        let p = p.as_ref();
        if p.len() != senses.len() {
            return Err(DesignError::DimensionMismatch {
                what: format!("points[{i}]"),
                expected: senses.len(),
                got: p.len(),
            });
        }
        if let Some((k, &v)) = p.iter().enumerate().find(|(_, v)| v.is_nan()) {
            return Err(DesignError::NotFinite {
                what: format!("points[{i}]"),
                index: k,
                value: v,
            });
        }
    }
    Ok(())
}

/// Indices (ascending) of the points no other point dominates, for any number of objectives,
/// each with its sense. Equal points do not dominate each other, so duplicates are all kept.
/// Errors on a point of the wrong length or with a NaN.
pub fn non_dominated<P: AsRef<[f64]>>(
    points: &[P],
    senses: &[Sense],
) -> Result<Vec<usize>, DesignError> {
    check_points(points, senses)?;
    Ok((0..points.len())
        .filter(|&i| {
            !points
                .iter()
                .any(|q| dominates(q.as_ref(), points[i].as_ref(), senses))
        })
        .collect())
}

/// Buffers of the fast non-dominated sort and crowding distance, reused across generations so
/// that ranking a population allocates nothing once the workspace has grown to its size.
#[derive(Clone, Debug, Default)]
pub struct ParetoWorkspace {
    /// Written by [`ParetoWorkspace::sort`]: the front (0 = non-dominated) of each point.
    pub rank: Vec<usize>,
    /// Written by [`ParetoWorkspace::sort`]: crowding distance of each point within its front
    /// (∞ at a front's extremes).
    pub crowding: Vec<f64>,
    /// Written by [`ParetoWorkspace::sort`]: point indices ordered front by front, each front
    /// in ascending index order.
    pub order: Vec<usize>,
    /// Written by [`ParetoWorkspace::sort`]: `order[front_start[f]..front_start[f + 1]]` is
    /// front f; one entry more than there are fronts.
    pub front_start: Vec<usize>,
    /// dominates[p·n + q]: p dominates q.
    dominance: Vec<bool>,
    /// Number of points dominating each point, counted down while peeling fronts.
    dominated_by: Vec<usize>,
    /// Scratch permutation for the crowding sort.
    scratch: Vec<usize>,
}

impl ParetoWorkspace {
    /// A workspace for populations of up to `capacity` points.
    #[must_use]
    pub fn with_capacity(capacity: usize) -> Self {
        Self {
            rank: Vec::with_capacity(capacity),
            crowding: Vec::with_capacity(capacity),
            order: Vec::with_capacity(capacity),
            front_start: Vec::with_capacity(capacity + 1),
            dominance: Vec::with_capacity(capacity * capacity),
            dominated_by: Vec::with_capacity(capacity),
            scratch: Vec::with_capacity(capacity),
        }
    }

    /// Number of fronts of the last sort.
    #[must_use]
    pub fn fronts(&self) -> usize {
        self.front_start.len().saturating_sub(1)
    }

    /// Point indices of front `f` of the last sort.
    #[must_use]
    pub fn front(&self, f: usize) -> &[usize] {
        &self.order[self.front_start[f]..self.front_start[f + 1]]
    }

    /// Fast non-dominated sort and crowding distance (Deb et al. 2002, §III-A and §III-B) of
    /// `n = objectives.len() / m` points given row-major, `m` objectives each, **all
    /// minimised**. Deterministic: fronts list points by index, ties in the crowding sort are
    /// broken by index. Objectives must not be NaN (the caller checks).
    pub fn sort(&mut self, objectives: &[f64], m: usize) {
        let n = objectives.len().checked_div(m).unwrap_or(0);
        let row = |i: usize| &objectives[i * m..(i + 1) * m];
        self.dominance.clear();
        self.dominance.resize(n * n, false);
        self.dominated_by.clear();
        self.dominated_by.resize(n, 0);
        for p in 0..n {
            for q in (p + 1)..n {
                let (a, b) = (row(p), row(q));
                let (mut a_better, mut b_better) = (false, false);
                for (&x, &y) in a.iter().zip(b) {
                    a_better |= x < y;
                    b_better |= y < x;
                }
                if a_better && !b_better {
                    self.dominance[p * n + q] = true;
                    self.dominated_by[q] += 1;
                } else if b_better && !a_better {
                    self.dominance[q * n + p] = true;
                    self.dominated_by[p] += 1;
                }
            }
        }
        self.rank.clear();
        self.rank.resize(n, usize::MAX);
        self.order.clear();
        self.front_start.clear();
        self.front_start.push(0);
        self.order
            .extend((0..n).filter(|&i| self.dominated_by[i] == 0));
        let mut start = 0;
        let mut front = 0;
        while start < self.order.len() {
            let end = self.order.len();
            self.front_start.push(end);
            for k in start..end {
                let p = self.order[k];
                self.rank[p] = front;
                for q in 0..n {
                    if self.dominance[p * n + q] {
                        self.dominated_by[q] -= 1;
                        if self.dominated_by[q] == 0 {
                            self.order.push(q);
                        }
                    }
                }
            }
            // Points of the next front were pushed in the order their last dominator was met;
            // list each front by index so the result does not depend on that order.
            self.order[end..].sort_unstable();
            start = end;
            front += 1;
        }
        self.crowding.clear();
        self.crowding.resize(n, 0.0);
        for f in 0..self.fronts() {
            let (s, e) = (self.front_start[f], self.front_start[f + 1]);
            self.scratch.clear();
            self.scratch.extend_from_slice(&self.order[s..e]);
            crowding_distance(objectives, m, &mut self.scratch, &mut self.crowding);
        }
    }
}

/// Crowding distance of the points `front` (indices into the row-major `objectives`), written
/// into `crowding[i]`; `front` is reordered. Extremes of each objective get ∞; an objective
/// with no spread on the front adds nothing.
fn crowding_distance(objectives: &[f64], m: usize, front: &mut [usize], crowding: &mut [f64]) {
    let len = front.len();
    for &i in front.iter() {
        crowding[i] = 0.0;
    }
    if len <= 2 {
        for &i in front.iter() {
            crowding[i] = f64::INFINITY;
        }
        return;
    }
    for k in 0..m {
        let f = |i: usize| objectives[i * m + k];
        front.sort_unstable_by(|&a, &b| f(a).total_cmp(&f(b)).then(a.cmp(&b)));
        let (lo, hi) = (f(front[0]), f(front[len - 1]));
        crowding[front[0]] = f64::INFINITY;
        crowding[front[len - 1]] = f64::INFINITY;
        let spread = hi - lo;
        if !(spread > 0.0) || !spread.is_finite() {
            continue;
        }
        for w in 1..len - 1 {
            crowding[front[w]] += (f(front[w + 1]) - f(front[w - 1])) / spread;
        }
    }
}

/// Exact hypervolume of 2-D points, both objectives **minimised**, with respect to the
/// reference point `reference`: the area of the union of the boxes [p, reference]. Points not
/// strictly better than the reference in both objectives add nothing. Sorts `points` in place
/// (by the first objective); allocates nothing.
pub fn hypervolume_2d(points: &mut [[f64; 2]], reference: [f64; 2]) -> Result<f64, DesignError> {
    for (i, p) in points.iter().enumerate() {
        if let Some(k) = (0..2).find(|&k| !p[k].is_finite()) {
            return Err(DesignError::NotFinite {
                what: format!("points[{i}]"),
                index: k,
                value: p[k],
            });
        }
    }
    if let Some(k) = (0..2).find(|&k| !reference[k].is_finite()) {
        return Err(DesignError::NotFinite {
            what: "reference".into(),
            index: k,
            value: reference[k],
        });
    }
    points.sort_unstable_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    // Sweep along f₁: each point that lowers the best f₂ so far adds the strip between its f₂
    // and the previous best, from its f₁ to the reference.
    let mut best = reference[1];
    let mut area = 0.0;
    for p in points.iter() {
        if p[0] < reference[0] && p[1] < best {
            area += (reference[0] - p[0]) * (best - p[1]);
            best = p[1];
        }
    }
    Ok(area)
}
