//! Multi-attribute utility (dissertation eqs. 4–5, SPEC §2.14): AU(i) = K₁U₁(W(i)) + K₂U₂(T(i)),
//! its argmax, and the sensitivity of the argmax to the weights and to the utilities' shape.
//!
//! The paper's utilities (its Fig. 7) are not published; the defaults are SPEC's \[ASSUMED\]
//! saturating forms U₁(W) = min(1, W/W_req) and U₂(T) = max(0, 1 − T/T_cap). The linear
//! min–max normalised utilities are the sensitivity case that moves the argmax (SPEC Q38).

use crate::closed_form::Alternative;
use crate::error::DesignError;
use crate::units::{Torque, Volume, cubic_centimetres};
use serde::{Deserialize, Serialize};

/// Two aggregate utilities closer than this (absolute) are a tie (AU lies in [0, 1]).
pub const TIE_TOLERANCE: f64 = 1e-12;

/// The default utilities and weights (SPEC §2.14, Appendix A `design`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UtilityConfig {
    /// W_req: the workspace volume that saturates U₁ (written in cm³ as `w_req_cm3`).
    #[serde(rename = "w_req_cm3", with = "cubic_centimetres")]
    pub w_req: Volume,
    /// T_cap: the joint-3 actuator capacity at which U₂ reaches 0 (N·m).
    pub t_cap: Torque,
    /// K₁: weight of the workspace utility.
    pub k1: f64,
    /// K₂: weight of the torque utility.
    pub k2: f64,
}

impl Default for UtilityConfig {
    /// W_req = 1500 cm³, T_cap = 4 N·m, K₁ = 0.65, K₂ = 0.35.
    fn default() -> Self {
        Self {
            w_req: Volume::from_cubic_centimetres(1500.0),
            t_cap: Torque::from_newton_metres(4.0),
            k1: 0.65,
            k2: 0.35,
        }
    }
}

impl UtilityConfig {
    /// Checks W_req, T_cap > 0 and finite, and K₁, K₂ ≥ 0 and finite.
    pub fn validate(&self) -> Result<(), DesignError> {
        crate::error::check_positive("w_req_cm3", self.w_req.cubic_centimetres())?;
        crate::error::check_positive("t_cap", self.t_cap.newton_metres())?;
        check_weights(self.k1, self.k2)
    }
}

fn check_weights(k1: f64, k2: f64) -> Result<(), DesignError> {
    for (field, k) in [("k1", k1), ("k2", k2)] {
        if !(k >= 0.0) || !k.is_finite() {
            return Err(DesignError::invalid(field, k, ">= 0 and finite"));
        }
    }
    Ok(())
}

/// Workspace utility U₁(W) = min(1, W/W_req) (SPEC §2.14 default; increasing, into [0, 1] for
/// W ≥ 0).
#[must_use]
pub fn workspace_utility(volume: Volume, w_req: Volume) -> f64 {
    volume.ratio(w_req).min(1.0)
}

/// Torque utility U₂(T) = max(0, 1 − T/T_cap) (SPEC §2.14 default; decreasing, into [0, 1] for
/// T ≥ 0).
#[must_use]
pub fn torque_utility(torque: Torque, t_cap: Torque) -> f64 {
    (1.0 - torque.ratio(t_cap)).max(0.0)
}

/// Aggregate utility AU = K₁U₁ + K₂U₂ (dissertation eq. 5).
#[must_use]
pub fn aggregate_utility(u1: f64, u2: f64, k1: f64, k2: f64) -> f64 {
    k1 * u1 + k2 * u2
}

/// AU(i) of each alternative with the default (saturating) utilities of `config`.
pub fn aggregate_utilities(
    alternatives: &[Alternative],
    config: &UtilityConfig,
) -> Result<Vec<f64>, DesignError> {
    config.validate()?;
    check_alternatives(alternatives)?;
    Ok(alternatives
        .iter()
        .map(|a| {
            aggregate_utility(
                workspace_utility(a.volume, config.w_req),
                torque_utility(a.torque, config.t_cap),
                config.k1,
                config.k2,
            )
        })
        .collect())
}

/// AU(i) with linear min–max normalised utilities, U₁ = (W − W_min)/(W_max − W_min) and
/// U₂ = (T_max − T)/(T_max − T_min) over the alternatives given (a utility with no spread is 1
/// for all). Units cancel, so only the weights are needed.
pub fn linear_aggregate_utilities(
    alternatives: &[Alternative],
    k1: f64,
    k2: f64,
) -> Result<Vec<f64>, DesignError> {
    check_weights(k1, k2)?;
    check_alternatives(alternatives)?;
    let w: Vec<f64> = alternatives
        .iter()
        .map(|a| a.volume.cubic_metres())
        .collect();
    let t: Vec<f64> = alternatives
        .iter()
        .map(|a| a.torque.newton_metres())
        .collect();
    let range = |v: &[f64]| {
        v.iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| {
                (lo.min(x), hi.max(x))
            })
    };
    let ((w_lo, w_hi), (t_lo, t_hi)) = (range(&w), range(&t));
    // Distance from the worst value over the spread; no spread: every alternative is best.
    let normalise = |from_worst: f64, spread: f64| {
        if spread > 0.0 {
            from_worst / spread
        } else {
            1.0
        }
    };
    Ok(w.iter()
        .zip(&t)
        .map(|(&wi, &ti)| {
            aggregate_utility(
                normalise(wi - w_lo, w_hi - w_lo),
                normalise(t_hi - ti, t_hi - t_lo),
                k1,
                k2,
            )
        })
        .collect())
}

fn check_alternatives(alternatives: &[Alternative]) -> Result<(), DesignError> {
    if alternatives.is_empty() {
        return Err(DesignError::Empty {
            what: "alternatives",
        });
    }
    for (i, a) in alternatives.iter().enumerate() {
        for (k, v) in [a.volume.cubic_metres(), a.torque.newton_metres()]
            .into_iter()
            .enumerate()
        {
            if !v.is_finite() {
                return Err(DesignError::NotFinite {
                    what: format!("alternatives[{i}] (volume, torque)"),
                    index: k,
                    value: v,
                });
            }
        }
    }
    Ok(())
}

/// The maximiser of a list of utilities.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Argmax {
    /// Index of the chosen entry: the smallest of `tied` (the fewest modules when the entries
    /// are alternatives by module count: the cheaper design wins a tie).
    pub best: usize,
    /// Every index within [`TIE_TOLERANCE`] of the maximum, ascending.
    pub tied: Vec<usize>,
    /// The maximum value.
    pub value: f64,
}

/// Argmax of `values` with the stated tie rule (see [`Argmax`]); errors when empty or NaN.
pub fn argmax(values: &[f64]) -> Result<Argmax, DesignError> {
    if values.is_empty() {
        return Err(DesignError::Empty { what: "values" });
    }
    if let Some((index, &value)) = values.iter().enumerate().find(|(_, v)| v.is_nan()) {
        return Err(DesignError::NotFinite {
            what: "values".into(),
            index,
            value,
        });
    }
    let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let tied: Vec<usize> = (0..values.len())
        .filter(|&i| values[i] >= max - TIE_TOLERANCE)
        .collect();
    Ok(Argmax {
        best: tied[0],
        tied,
        value: max,
    })
}

/// The decision of one utility model over alternatives: AU per alternative and the chosen
/// module count(s).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Decision {
    /// AU(i), in the order of the alternatives.
    pub utilities: Vec<f64>,
    /// Module count of the chosen alternative (ties: the fewest modules).
    pub best_modules: usize,
    /// Module counts of every tied maximiser, ascending by position.
    pub tied_modules: Vec<usize>,
}

fn decide(alternatives: &[Alternative], utilities: Vec<f64>) -> Result<Decision, DesignError> {
    let a = argmax(&utilities)?;
    Ok(Decision {
        best_modules: alternatives[a.best].modules,
        tied_modules: a.tied.iter().map(|&i| alternatives[i].modules).collect(),
        utilities,
    })
}

/// The decision with the default utilities of `config` (dissertation eq. 4).
pub fn decide_default(
    alternatives: &[Alternative],
    config: &UtilityConfig,
) -> Result<Decision, DesignError> {
    decide(alternatives, aggregate_utilities(alternatives, config)?)
}

/// The decision with linear min–max normalised utilities and weights K₁, K₂.
pub fn decide_linear(
    alternatives: &[Alternative],
    k1: f64,
    k2: f64,
) -> Result<Decision, DesignError> {
    decide(
        alternatives,
        linear_aggregate_utilities(alternatives, k1, k2)?,
    )
}

/// Which utility shape a sensitivity run uses.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum UtilityShape {
    /// U₁ = min(1, W/W_req), U₂ = max(0, 1 − T/T_cap) with the config's W_req, T_cap.
    Saturating,
    /// Linear min–max normalised over the alternatives.
    Linear,
}

/// One point of the K₁ sweep (K₂ = 1 − K₁).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WeightPoint {
    /// K₁.
    pub k1: f64,
    /// K₂ = 1 − K₁.
    pub k2: f64,
    /// The decision at these weights.
    pub decision: Decision,
}

/// The argmax over K₁ ∈ [0, 1] on `steps` evenly spaced points (K₂ = 1 − K₁), with the
/// saturating utilities of `config` (its weights are ignored) or the linear ones.
pub fn weight_sensitivity(
    alternatives: &[Alternative],
    config: &UtilityConfig,
    shape: UtilityShape,
    steps: usize,
) -> Result<Vec<WeightPoint>, DesignError> {
    if steps < 2 {
        return Err(DesignError::invalid("steps", steps as f64, ">= 2"));
    }
    (0..steps)
        .map(|s| {
            let k1 = s as f64 / (steps - 1) as f64;
            let k2 = 1.0 - k1;
            let decision = match shape {
                UtilityShape::Saturating => {
                    decide_default(alternatives, &UtilityConfig { k1, k2, ..*config })?
                }
                UtilityShape::Linear => decide_linear(alternatives, k1, k2)?,
            };
            Ok(WeightPoint { k1, k2, decision })
        })
        .collect()
}

/// The W_req × T_cap grid of E1: evenly spaced values, both ends included.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RequirementGrid {
    /// Smallest W_req (cm³).
    pub w_req_min_cm3: f64,
    /// Largest W_req (cm³).
    pub w_req_max_cm3: f64,
    /// Number of W_req values (≥ 2).
    pub w_req_steps: usize,
    /// Smallest T_cap (N·m).
    pub t_cap_min: f64,
    /// Largest T_cap (N·m).
    pub t_cap_max: f64,
    /// Number of T_cap values (≥ 2).
    pub t_cap_steps: usize,
}

impl Default for RequirementGrid {
    /// E1: W_req ∈ [500, 3000] cm³ in steps of 50, T_cap ∈ [0.5, 30] N·m in steps of 0.25.
    fn default() -> Self {
        Self {
            w_req_min_cm3: 500.0,
            w_req_max_cm3: 3000.0,
            w_req_steps: 51,
            t_cap_min: 0.5,
            t_cap_max: 30.0,
            t_cap_steps: 119,
        }
    }
}

fn linspace(field: &str, lo: f64, hi: f64, steps: usize) -> Result<Vec<f64>, DesignError> {
    crate::error::check_positive(field, lo)?;
    if !(hi > lo) || !hi.is_finite() {
        return Err(DesignError::invalid(
            format!("{field} max"),
            hi,
            format!("finite and > the minimum {lo:?}"),
        ));
    }
    if steps < 2 {
        return Err(DesignError::invalid(
            format!("{field} steps"),
            steps as f64,
            ">= 2",
        ));
    }
    Ok((0..steps)
        .map(|s| lo + (hi - lo) * s as f64 / (steps - 1) as f64)
        .collect())
}

/// The argmax over the W_req × T_cap grid, as data a heat map can draw.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RequirementMap {
    /// The W_req values, rows of the map (cm³).
    pub w_req_cm3: Vec<f64>,
    /// The T_cap values, columns of the map (N·m).
    pub t_cap: Vec<f64>,
    /// `best_modules[row][col]`: the chosen module count at (`w_req_cm3[row]`, `t_cap[col]`).
    pub best_modules: Vec<Vec<usize>>,
    /// `tied[row][col]`: whether more than one alternative attains the maximum there.
    pub tied: Vec<Vec<bool>>,
}

impl RequirementMap {
    /// The T_cap values at which the argmax is `modules`, for W_req row `row`.
    #[must_use]
    pub fn t_cap_where(&self, row: usize, modules: usize) -> Vec<f64> {
        self.best_modules[row]
            .iter()
            .zip(&self.t_cap)
            .filter(|(b, _)| **b == modules)
            .map(|(_, &t)| t)
            .collect()
    }
}

/// The argmax of the saturating utilities with weights K₁, K₂ over the W_req × T_cap grid.
pub fn requirement_sensitivity(
    alternatives: &[Alternative],
    k1: f64,
    k2: f64,
    grid: &RequirementGrid,
) -> Result<RequirementMap, DesignError> {
    let w_req_cm3 = linspace(
        "w_req_cm3",
        grid.w_req_min_cm3,
        grid.w_req_max_cm3,
        grid.w_req_steps,
    )?;
    let t_cap = linspace("t_cap", grid.t_cap_min, grid.t_cap_max, grid.t_cap_steps)?;
    let mut best_modules = Vec::with_capacity(w_req_cm3.len());
    let mut tied = Vec::with_capacity(w_req_cm3.len());
    for &w in &w_req_cm3 {
        let mut best_row = Vec::with_capacity(t_cap.len());
        let mut tied_row = Vec::with_capacity(t_cap.len());
        for &t in &t_cap {
            let config = UtilityConfig {
                w_req: Volume::from_cubic_centimetres(w),
                t_cap: Torque::from_newton_metres(t),
                k1,
                k2,
            };
            let d = decide_default(alternatives, &config)?;
            best_row.push(d.best_modules);
            tied_row.push(d.tied_modules.len() > 1);
        }
        best_modules.push(best_row);
        tied.push(tied_row);
    }
    Ok(RequirementMap {
        w_req_cm3,
        t_cap,
        best_modules,
        tied,
    })
}
