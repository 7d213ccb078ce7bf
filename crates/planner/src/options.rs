//! The potential-field planner's options: the field's gains and the integrator's settings,
//! shared by `potential` (the field reads the gains) and `apf` (the planner integrates with the
//! rest), so that neither module imports the other for them.

use crate::error::PlannerError;
use serde::{Deserialize, Serialize};

/// Gains and integration settings of the potential-field planner, SI units. `Default` is the
/// SPEC §2.8 set: k_att = 1 s⁻¹, η = 2000 mm⁴/s, ρ₀ = 10 mm, v_max = 100 mm/s, dt = 1 ms,
/// ε_goal = 0.5 mm, local-minimum floor 10⁻³ mm/s.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PlannerOptions {
    /// Attractive gain k_att (s⁻¹), the paper's ξ.
    pub k_att: f64,
    /// Repulsive gain η (m⁴/s).
    pub eta: f64,
    /// Distance of influence ρ₀ (m), the paper's r.
    pub rho0: f64,
    /// Whether the tangential escape term F_tan is added (false: plain APF, the baseline).
    pub tangential: bool,
    /// Step bound: the commanded speed is saturated at v_max (m/s).
    pub v_max: f64,
    /// Integration step dt_plan (s).
    pub dt: f64,
    /// The planner stops (converged) once d_g ≤ ε_goal (m).
    pub eps_goal: f64,
    /// A local minimum is reported when ‖F_total‖ falls below this (m/s) away from the goal.
    pub force_floor: f64,
    /// Step budget; reaching it ends the plan with `MaxIterations`.
    pub max_iterations: usize,
    /// Window (steps) over which the best goal distance must improve by `stall_progress`,
    /// else the plan ends with `Stalled` (the point circles or chatters without progress).
    pub stall_window: usize,
    /// Progress (m) required within `stall_window` steps.
    pub stall_progress: f64,
}

impl Default for PlannerOptions {
    fn default() -> Self {
        Self {
            k_att: 1.0,
            eta: 2000.0e-12,
            rho0: 0.010,
            tangential: true,
            v_max: 0.100,
            dt: 1e-3,
            eps_goal: 0.5e-3,
            force_floor: 1e-6,
            max_iterations: 20_000,
            stall_window: 2_000,
            stall_progress: 0.1e-3,
        }
    }
}

impl PlannerOptions {
    /// The SPEC §2.8 defaults (attractive, repulsive and tangential terms).
    #[must_use]
    pub fn dissertation() -> Self {
        Self::default()
    }

    /// The plain-APF baseline: the same gains without the tangential term.
    #[must_use]
    pub fn without_tangential() -> Self {
        Self {
            tangential: false,
            ..Self::default()
        }
    }

    /// Checks every value; the error names the field, its value and the allowed range.
    pub fn validate(&self) -> Result<(), PlannerError> {
        let positive = |name, value: f64, allowed| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(PlannerError::InvalidParameter {
                    name,
                    value,
                    allowed,
                })
            }
        };
        positive("PlannerOptions::k_att", self.k_att, "finite and > 0 s⁻¹")?;
        positive("PlannerOptions::rho0", self.rho0, "finite and > 0 m")?;
        positive("PlannerOptions::v_max", self.v_max, "finite and > 0 m/s")?;
        positive("PlannerOptions::dt", self.dt, "finite and > 0 s")?;
        positive(
            "PlannerOptions::eps_goal",
            self.eps_goal,
            "finite and > 0 m",
        )?;
        let non_negative = |name, value: f64, allowed| {
            if value.is_finite() && value >= 0.0 {
                Ok(())
            } else {
                Err(PlannerError::InvalidParameter {
                    name,
                    value,
                    allowed,
                })
            }
        };
        non_negative("PlannerOptions::eta", self.eta, "finite and ≥ 0 m⁴/s")?;
        non_negative(
            "PlannerOptions::force_floor",
            self.force_floor,
            "finite and ≥ 0 m/s",
        )?;
        non_negative(
            "PlannerOptions::stall_progress",
            self.stall_progress,
            "finite and ≥ 0 m",
        )?;
        for (name, value) in [
            ("PlannerOptions::max_iterations", self.max_iterations),
            ("PlannerOptions::stall_window", self.stall_window),
        ] {
            if value == 0 {
                return Err(PlannerError::InvalidParameter {
                    name,
                    value: 0.0,
                    allowed: "at least 1 step",
                });
            }
        }
        Ok(())
    }
}
