//! The weights of eq. 19 (SPEC §2.6), given in the dissertation's mm/rad units and converted
//! once to the SI form the solver uses.
//!
//! In mm/rad units the cost is ‖J_xθ̇ − Ẋ‖²_{W_x} + ‖J_zθ̇ − Ż‖²_{W_z} + λ²‖θ̇‖², with
//! W_x = diag(1, 1, 1, L_c², L_c², L_c²), W_z = w_z I and W_v = λ² I, where positions are in mm,
//! angles in rad and prismatic rates in mm/s. Writing every mm quantity as 1000 × its SI value
//! and dividing the whole cost by 10⁶ (which does not move the minimiser) gives the SI cost
//!
//! ‖e_p‖² + (L_c/1000)²‖e_ω‖² + w_z‖e_z‖² + λ² Σ_j N_j θ̇_j²,
//!
//! with the joint metric N_j = 1 for prismatic joints and N_j = 10⁻⁶ m² for revolute joints
//! ([`joint_metric`]): the mm/rad identity W_v = λ² I becomes the SI diagonal λ² N.

use crate::error::RedundancyError;
use modex_kinematics::{JointKind, Model};
use serde::{Deserialize, Serialize};

/// N_j of a revolute joint (m²/rad²): 1 rad/s costs what 1 mm/s of tip motion costs.
pub const REVOLUTE_METRIC: f64 = 1e-6;
/// N_j of a prismatic joint (dimensionless).
pub const PRISMATIC_METRIC: f64 = 1.0;

/// The joint metric N_j of the SI damping term λ² Σ N_j θ̇_j² (see the module doc).
#[must_use]
pub fn joint_metric(kind: JointKind) -> f64 {
    match kind {
        JointKind::Revolute => REVOLUTE_METRIC,
        JointKind::Prismatic => PRISMATIC_METRIC,
    }
}

/// The joint metric of every joint of `model`, into `out` (one entry per joint).
pub fn joint_metrics_into(model: &Model, out: &mut [f64]) {
    for (o, j) in out.iter_mut().zip(&model.joints) {
        *o = joint_metric(j.motion.kind());
    }
}

/// Weights of the weighted damped least squares of eq. 19, in mm/rad units (SPEC §2.6
/// defaults; `Default` gives them).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct WdlsWeights {
    /// Weight of each tool-position row of W_x (per mm²). Default 1.
    pub position: f64,
    /// L_c (mm): W_x's orientation entries are L_c², so 1 rad of orientation error weighs like
    /// L_c mm of position error. Default 100 mm.
    pub orientation_length_mm: f64,
    /// w_z: W_z = w_z I_k for the k active obstacle rows. Default 1.
    pub constraint: f64,
    /// λ² (mm²): the damping W_v = λ² I_n in mm/rad units. Default 10⁻³ mm².
    pub damping_mm2: f64,
}

impl Default for WdlsWeights {
    fn default() -> Self {
        Self {
            position: 1.0,
            orientation_length_mm: 100.0,
            constraint: 1.0,
            damping_mm2: 1e-3,
        }
    }
}

/// The weights in SI form (see the module doc): what the solver multiplies rows by.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SiWeights {
    /// Weight of each tool-position row (m⁻² relative units).
    pub position: f64,
    /// Weight of each orientation row: (L_c in m)².
    pub orientation: f64,
    /// Weight of each obstacle row.
    pub constraint: f64,
    /// λ², multiplying the joint metric N ([`joint_metric`]).
    pub damping: f64,
}

impl WdlsWeights {
    /// Checks the ranges and converts to SI, once.
    pub fn to_si(&self) -> Result<SiWeights, RedundancyError> {
        let check = |field: &'static str, value: f64, positive: bool| {
            let ok = value.is_finite() && if positive { value > 0.0 } else { value >= 0.0 };
            if ok {
                Ok(())
            } else {
                Err(RedundancyError::InvalidOption {
                    field,
                    value,
                    allowed: if positive {
                        "finite and > 0"
                    } else {
                        "finite and ≥ 0"
                    },
                })
            }
        };
        check("weights.position", self.position, true)?;
        check(
            "weights.orientation_length_mm",
            self.orientation_length_mm,
            false,
        )?;
        check("weights.constraint", self.constraint, false)?;
        check("weights.damping_mm2", self.damping_mm2, false)?;
        let lc = self.orientation_length_mm * 1e-3;
        Ok(SiWeights {
            position: self.position,
            orientation: lc * lc,
            constraint: self.constraint,
            damping: self.damping_mm2,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_convert_to_the_documented_si_values() {
        let si = WdlsWeights::default().to_si().unwrap();
        assert_eq!(si.position, 1.0);
        assert!((si.orientation - 0.01).abs() < 1e-17);
        assert_eq!(si.constraint, 1.0);
        assert_eq!(si.damping, 1e-3);
    }

    #[test]
    fn invalid_weights_name_the_field() {
        let w = WdlsWeights {
            damping_mm2: -1.0,
            ..WdlsWeights::default()
        };
        match w.to_si() {
            Err(RedundancyError::InvalidOption { field, value, .. }) => {
                assert_eq!(field, "weights.damping_mm2");
                assert_eq!(value, -1.0);
            }
            other => panic!("{other:?}"),
        }
        let w = WdlsWeights {
            position: f64::NAN,
            ..WdlsWeights::default()
        };
        assert!(w.to_si().is_err());
    }
}
