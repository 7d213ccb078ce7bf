//! The ZDT1 and ZDT2 test problems (Zitzler, Deb, Thiele 2000) with their analytic Pareto
//! fronts and the fronts' exact hypervolumes: the yardstick of the NSGA-II implementation.
//!
//! Both have n variables in [0, 1], f₁ = x₁, g = 1 + 9/(n − 1) Σ_{i≥2} x_i and
//! f₂ = g·h(f₁/g), with h(r) = 1 − √r (ZDT1, convex front) or 1 − r² (ZDT2, concave front).
//! The Pareto front is g = 1: f₂ = h(f₁), f₁ ∈ [0, 1].

use crate::error::DesignError;
use crate::nsga2::{Candidate, Problem, Variable};
use crate::pareto::Sense;

/// Which ZDT problem.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ZdtKind {
    /// h(r) = 1 − √r.
    Zdt1,
    /// h(r) = 1 − r².
    Zdt2,
}

impl ZdtKind {
    fn h(self, r: f64) -> f64 {
        match self {
            ZdtKind::Zdt1 => 1.0 - r.sqrt(),
            ZdtKind::Zdt2 => 1.0 - r * r,
        }
    }

    /// The analytic Pareto front f₂ = h(f₁), for f₁ ∈ [0, 1].
    #[must_use]
    pub fn front(self, f1: f64) -> f64 {
        self.h(f1)
    }

    /// ∫ (r₂ − h(x)) dx, an antiderivative of the area between the front and f₂ = r₂.
    fn area_antiderivative(self, x: f64, r2: f64) -> f64 {
        match self {
            ZdtKind::Zdt1 => (r2 - 1.0) * x + 2.0 / 3.0 * x * x.sqrt(),
            ZdtKind::Zdt2 => (r2 - 1.0) * x + x * x * x / 3.0,
        }
    }

    /// The f₁ at which the front crosses f₂ = r₂ (0 when r₂ ≥ 1).
    fn front_crossing(self, r2: f64) -> f64 {
        if r2 >= 1.0 {
            0.0
        } else {
            match self {
                ZdtKind::Zdt1 => (1.0 - r2) * (1.0 - r2),
                ZdtKind::Zdt2 => (1.0 - r2).sqrt(),
            }
        }
    }

    /// Exact hypervolume of the whole analytic front with respect to `reference` (both
    /// objectives minimised; the reference must be positive): the closed-form integral
    /// ∫_a^b (r₂ − h(f₁)) df₁ over the part of the front inside the reference box, plus the
    /// strip (r₁ − 1)·r₂ beyond f₁ = 1 when r₁ > 1.
    pub fn front_hypervolume(self, reference: [f64; 2]) -> Result<f64, DesignError> {
        for (k, r) in reference.into_iter().enumerate() {
            if !(r > 0.0) || !r.is_finite() {
                return Err(DesignError::invalid(
                    format!("reference[{k}]"),
                    r,
                    "positive and finite",
                ));
            }
        }
        let [r1, r2] = reference;
        let a = self.front_crossing(r2);
        let b = r1.min(1.0);
        let inner = if b > a {
            self.area_antiderivative(b, r2) - self.area_antiderivative(a, r2)
        } else {
            0.0
        };
        Ok(inner + (r1 - 1.0).max(0.0) * r2)
    }
}

/// A ZDT problem with n variables.
#[derive(Clone, Debug)]
pub struct Zdt {
    kind: ZdtKind,
    variables: Vec<Variable>,
}

/// Both objectives are minimised.
const SENSES: [Sense; 2] = [Sense::Minimise, Sense::Minimise];

impl Zdt {
    /// ZDT `kind` with `n` ≥ 2 variables (the literature uses n = 30).
    pub fn new(kind: ZdtKind, n: usize) -> Result<Self, DesignError> {
        if n < 2 {
            return Err(DesignError::invalid("n", n as f64, ">= 2"));
        }
        Ok(Self {
            kind,
            variables: (0..n)
                .map(|i| Variable::continuous(&format!("x{}", i + 1), 0.0, 1.0))
                .collect(),
        })
    }

    /// The problem's kind.
    #[must_use]
    pub fn kind(&self) -> ZdtKind {
        self.kind
    }

    /// (f₁, f₂) of a decision vector.
    #[must_use]
    pub fn objectives(&self, x: &[f64]) -> [f64; 2] {
        let n = x.len();
        let f1 = x[0];
        let g = 1.0 + 9.0 / (n - 1) as f64 * x[1..].iter().sum::<f64>();
        [f1, g * self.kind.h(f1 / g)]
    }
}

impl Problem for Zdt {
    fn variables(&self) -> &[Variable] {
        &self.variables
    }

    fn senses(&self) -> &[Sense] {
        &SENSES
    }

    fn evaluate(&self, candidate: &Candidate, objectives: &mut [f64]) -> Result<(), DesignError> {
        let x = &candidate.variables;
        if x.len() != self.variables.len() || objectives.len() != 2 {
            return Err(DesignError::DimensionMismatch {
                what: "ZDT decision vector / objectives".into(),
                expected: self.variables.len(),
                got: x.len(),
            });
        }
        objectives.copy_from_slice(&self.objectives(x));
        Ok(())
    }
}
