//! The dissertation's closed-form design objectives W(i) and T(i) (eq. 3's table, verbatim in
//! SPEC §2.14) under Reading P, and the ordering thresholds they imply.
//!
//! With k = 2 − √2 and Γ_T = g(π + √2), for i modules plus the end effector:
//!
//! | i | W(i) | T(i) |
//! |---|---|---|
//! | 1 | 0.5πL₃²L₀ | 0.125 L₃M₃ Γ_T |
//! | 2 | 2.5πL₃²L₀ − 0.66πL₃³k | 0.5[L₃M₃ + (M₁+M₂)(0.5L₁ + 0.5L₂ + L₃)] Γ_T |
//! | 3 | 9.5πL₃²L₀ − 3.5πL₃³k | 0.5[1.5L₃M₃ + (M₁+M₂)(2L₁ + 2L₂ + 3L₃)] Γ_T |
//! | 4 | 11.5πL₃²L₀ − 19.5πL₃³k | 0.5[2L₃M₃ + (M₁+M₂)(4.5L₁ + 4.5L₂ + 6L₃)] Γ_T |
//!
//! The formulas are the paper's; they are not derived from a physical model (SPEC D2.31), and
//! the `numeric` module computes the physical counterparts.

use crate::error::{DesignError, check_positive};
use crate::units::{Torque, Volume};
use serde::{Deserialize, Serialize};
use std::f64::consts::{PI, SQRT_2};

/// Largest module count the closed forms cover.
pub const MAX_MODULES: usize = 4;

/// k = 2 − √2, the constant of the W(i) correction terms.
pub const K: f64 = 2.0 - SQRT_2;

/// The symbols of W(i), T(i) under Reading P (SPEC §2.14, defaults §1.4), SI units.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, try_from = "RawParameters")]
pub struct DesignParameters {
    /// L₀: nominal module length (m).
    pub l0: f64,
    /// L₁: length of the prismatic (length-adjustment) subsystem (m).
    pub l1: f64,
    /// L₂: length of the roll subsystem (m).
    pub l2: f64,
    /// L₃: length of the pitch subsystem (m).
    pub l3: f64,
    /// M₁: mass of the prismatic subsystem (kg).
    pub m1: f64,
    /// M₂: mass of the roll subsystem (kg).
    pub m2: f64,
    /// M₃: mass of the pitch subsystem (kg).
    pub m3: f64,
    /// g: gravitational acceleration (m/s²).
    pub g: f64,
}

/// The unchecked serde form of [`DesignParameters`]; deserialising validates it.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawParameters {
    l0: f64,
    l1: f64,
    l2: f64,
    l3: f64,
    m1: f64,
    m2: f64,
    m3: f64,
    g: f64,
}

impl TryFrom<RawParameters> for DesignParameters {
    type Error = DesignError;
    fn try_from(r: RawParameters) -> Result<Self, DesignError> {
        Self::new([r.l0, r.l1, r.l2, r.l3], [r.m1, r.m2, r.m3], r.g)
    }
}

impl Default for DesignParameters {
    /// SPEC §1.4: L₀ = 180 mm, (L₁, L₂, L₃) = (80, 70, 30) mm, (M₁, M₂, M₃) = (0.30, 0.30, 0.15) kg,
    /// g = 9.81 m/s².
    fn default() -> Self {
        Self {
            l0: 0.180,
            l1: 0.080,
            l2: 0.070,
            l3: 0.030,
            m1: 0.30,
            m2: 0.30,
            m3: 0.15,
            g: 9.81,
        }
    }
}

impl DesignParameters {
    /// Validated constructor: `lengths` = [L₀, L₁, L₂, L₃] (m), `masses` = [M₁, M₂, M₃] (kg),
    /// `g` (m/s²); every value must be positive and finite.
    pub fn new(lengths: [f64; 4], masses: [f64; 3], g: f64) -> Result<Self, DesignError> {
        let p = Self {
            l0: lengths[0],
            l1: lengths[1],
            l2: lengths[2],
            l3: lengths[3],
            m1: masses[0],
            m2: masses[1],
            m3: masses[2],
            g,
        };
        p.validate()?;
        Ok(p)
    }

    /// Checks that every field is positive and finite; the error names the first that is not.
    pub fn validate(&self) -> Result<(), DesignError> {
        for (field, value) in [
            ("l0", self.l0),
            ("l1", self.l1),
            ("l2", self.l2),
            ("l3", self.l3),
            ("m1", self.m1),
            ("m2", self.m2),
            ("m3", self.m3),
            ("g", self.g),
        ] {
            check_positive(field, value)?;
        }
        Ok(())
    }

    /// L₀/L₃, the ratio every W ordering depends on.
    #[must_use]
    pub fn length_ratio(&self) -> f64 {
        self.l0 / self.l3
    }
}

fn check_modules(what: &'static str, modules: usize) -> Result<(), DesignError> {
    if (1..=MAX_MODULES).contains(&modules) {
        Ok(())
    } else {
        Err(DesignError::ModuleCountOutOfRange {
            what,
            value: modules,
            min: 1,
            max: MAX_MODULES,
        })
    }
}

/// (a, b) of W(i) = π L₃² (a L₀ − b k L₃).
fn volume_coefficients(modules: usize) -> (f64, f64) {
    match modules {
        1 => (0.5, 0.0),
        2 => (2.5, 0.66),
        3 => (9.5, 3.5),
        _ => (11.5, 19.5),
    }
}

/// Reachable-workspace volume W(i) of i modules plus the end effector (dissertation eq. 3
/// table, SPEC §2.14), for i in 1..=4.
pub fn reachable_workspace_volume(
    p: &DesignParameters,
    modules: usize,
) -> Result<Volume, DesignError> {
    check_modules("W(i)", modules)?;
    p.validate()?;
    let (a, b) = volume_coefficients(modules);
    Ok(Volume::from_cubic_metres(
        PI * p.l3 * p.l3 * (a * p.l0 - b * K * p.l3),
    ))
}

/// Maximum static torque at joint 3, T(i), of i modules plus the end effector (dissertation
/// eq. 3 table, SPEC §2.14), for i in 1..=4.
pub fn max_static_torque_joint3(
    p: &DesignParameters,
    modules: usize,
) -> Result<Torque, DesignError> {
    check_modules("T(i)", modules)?;
    p.validate()?;
    let gamma = p.g * (PI + SQRT_2);
    let m12 = p.m1 + p.m2;
    let bracket = match modules {
        1 => 0.25 * p.l3 * p.m3,
        2 => p.l3 * p.m3 + m12 * (0.5 * p.l1 + 0.5 * p.l2 + p.l3),
        3 => 1.5 * p.l3 * p.m3 + m12 * (2.0 * p.l1 + 2.0 * p.l2 + 3.0 * p.l3),
        _ => 2.0 * p.l3 * p.m3 + m12 * (4.5 * p.l1 + 4.5 * p.l2 + 6.0 * p.l3),
    };
    // 0.125 = 0.5 · 0.25 keeps one form for all four rows.
    Ok(Torque::from_newton_metres(0.5 * bracket * gamma))
}

/// One design alternative: a module count and its two objectives.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Alternative {
    /// Number of modules i (plus the end effector).
    pub modules: usize,
    /// Reachable-workspace volume W(i) (maximised).
    pub volume: Volume,
    /// Maximum static torque at joint 3, T(i) (minimised).
    pub torque: Torque,
}

/// The four closed-form alternatives i = 1..4 (the points of the dissertation's Fig. 6).
pub fn closed_form_alternatives(p: &DesignParameters) -> Result<[Alternative; 4], DesignError> {
    let mut out = [Alternative {
        modules: 0,
        volume: Volume::default(),
        torque: Torque::default(),
    }; MAX_MODULES];
    for (i, a) in out.iter_mut().enumerate() {
        *a = Alternative {
            modules: i + 1,
            volume: reachable_workspace_volume(p, i + 1)?,
            torque: max_static_torque_joint3(p, i + 1)?,
        };
    }
    Ok(out)
}

/// The ratio L₀/L₃ above which W(i + 1) > W(i), for i in 1..=3 (exact, from the table):
/// 0.33k, (2.84/7)k and 8k (SPEC §2.14 rounds the second to 0.406k).
pub fn workspace_increase_threshold(modules: usize) -> Result<f64, DesignError> {
    if !(1..MAX_MODULES).contains(&modules) {
        return Err(DesignError::ModuleCountOutOfRange {
            what: "W(i + 1) > W(i) threshold",
            value: modules,
            min: 1,
            max: MAX_MODULES - 1,
        });
    }
    let (a0, b0) = volume_coefficients(modules);
    let (a1, b1) = volume_coefficients(modules + 1);
    // W(i+1) − W(i) = π L₃² ((a₁ − a₀) L₀ − (b₁ − b₀) k L₃) > 0.
    Ok((b1 - b0) * K / (a1 - a0))
}

/// The ratio L₀/L₃ above which W(i) > 0, for i in 1..=4 (0 for i = 1: always positive).
pub fn workspace_positive_threshold(modules: usize) -> Result<f64, DesignError> {
    check_modules("W(i) > 0 threshold", modules)?;
    let (a, b) = volume_coefficients(modules);
    Ok(b * K / a)
}

/// The ratio L₀/L₃ above which W is strictly increasing over i = 1..4, so that the four
/// alternatives are mutually non-dominated (the paper's Fig. 6 claim): 8(2 − √2) ≈ 4.686.
pub fn workspace_increasing_threshold() -> f64 {
    (1..MAX_MODULES)
        .filter_map(|i| workspace_increase_threshold(i).ok())
        .fold(0.0, f64::max)
}
