//! Obstacle-collision-avoidance rows (SPEC §2.6, eqs. 20–22 corrected, Table 1).
//!
//! One scalar task per (link capsule, obstacle) pair whose critical distance d_c is inside the
//! surface of influence R_o: Z = R_o − d_c, J_c = −uᵀ J_p(X_c) with X_c moving with the
//! capsule's distal body (columns of more distal joints zero), and the desired rate
//! Ż_d = −K_z Z. Activation follows Table 1 with a hysteresis band h: a pair becomes active
//! at d_c ≤ R_o and is released only at d_c > R_o + h; the state is kept between steps.

use crate::error::RedundancyError;
use crate::wdls::Wdls;
use modex_kinematics::jacobian_point;
use modex_kinematics::scene::LinkDistance;
use modex_kinematics::{Data, Model};
use serde::{Deserialize, Serialize};

/// Options of the obstacle rows (SPEC §2.6 and E9 defaults).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OcaOptions {
    /// Whether obstacle rows are added at all (distances are still measured and reported).
    pub enabled: bool,
    /// R_o (m): the surface (radius) of influence, at most the 10 mm IR range. Default 0.010.
    pub surface_of_influence: f64,
    /// h (m): a pair is released only at d_c > R_o + h. Default 0.001.
    pub hysteresis: f64,
    /// K_z (s⁻¹): Ż_d = −K_z Z. Default 20. (The pose IK always uses a full correction.)
    pub gain: f64,
    /// Most obstacle rows in one step; when more pairs are active the nearest are kept.
    /// The solver also caps it at `MAX_SYSTEM` minus the main-task rows. Default 26.
    pub max_rows: usize,
}

impl Default for OcaOptions {
    fn default() -> Self {
        Self {
            enabled: true,
            surface_of_influence: 0.010,
            hysteresis: 0.001,
            gain: 20.0,
            max_rows: 26,
        }
    }
}

impl OcaOptions {
    pub(crate) fn validate(&self) -> Result<(), RedundancyError> {
        let checks = [
            (
                "oca.surface_of_influence",
                self.surface_of_influence,
                "finite and ≥ 0 m",
            ),
            ("oca.hysteresis", self.hysteresis, "finite and ≥ 0 m"),
            ("oca.gain", self.gain, "finite and ≥ 0 s⁻¹"),
        ];
        for (field, value, allowed) in checks {
            if !(value.is_finite() && value >= 0.0) {
                return Err(RedundancyError::InvalidOption {
                    field,
                    value,
                    allowed,
                });
            }
        }
        Ok(())
    }
}

/// Table 1 activation state of every (capsule, obstacle) pair, capsule-major (pair index
/// `capsule · obstacles + obstacle`, the order of `link_obstacle_distances`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Activation {
    active: Vec<bool>,
}

impl Activation {
    /// All pairs inactive.
    #[must_use]
    pub fn new(pairs: usize) -> Self {
        Self {
            active: vec![false; pairs],
        }
    }

    /// Releases every pair.
    pub fn reset(&mut self) {
        self.active.fill(false);
    }

    /// Updates pair `pair` for the critical distance `distance` (Table 1 with hysteresis) and
    /// returns whether it is active now.
    pub fn update(&mut self, pair: usize, distance: f64, options: &OcaOptions) -> bool {
        let a = &mut self.active[pair];
        if distance <= options.surface_of_influence {
            *a = true;
        } else if distance > options.surface_of_influence + options.hysteresis {
            *a = false;
        }
        *a
    }

    /// Sets pair `pair`'s state (e.g. carried over from another scene's pairs).
    pub fn set(&mut self, pair: usize, active: bool) {
        self.active[pair] = active;
    }

    /// Whether pair `pair` is active.
    #[must_use]
    pub fn is_active(&self, pair: usize) -> bool {
        self.active[pair]
    }

    /// Number of active pairs.
    #[must_use]
    pub fn count(&self) -> usize {
        self.active.iter().filter(|a| **a).count()
    }

    /// The state of every pair.
    #[must_use]
    pub fn as_slice(&self) -> &[bool] {
        &self.active
    }
}

/// Z = R_o − d_c (eq. 20): positive inside the surface of influence.
#[must_use]
pub fn oca_task_value(distance: &LinkDistance, options: &OcaOptions) -> f64 {
    options.surface_of_influence - distance.distance
}

/// Writes J_c = −uᵀ J_p(X_c) (eq. 22 corrected) for the pair `distance` into `row`, using the
/// frames of the last forward kinematics in `data` (overwrites `data.jacobian_point`).
pub fn oca_row(
    model: &Model,
    data: &mut Data,
    distance: &LinkDistance,
    row: &mut [f64],
) -> Result<(), RedundancyError> {
    if row.len() != model.nq() {
        return Err(RedundancyError::DimensionMismatch {
            what: "row",
            expected: model.nq(),
            got: row.len(),
        });
    }
    let body = capsule_body(model, distance.capsule)?;
    let columns = jacobian_point(model, data, body, distance.point_link)?;
    for (x, c) in row.iter_mut().zip(columns) {
        *x = -distance.normal.dot(*c);
    }
    Ok(())
}

fn capsule_body(model: &Model, capsule: usize) -> Result<usize, RedundancyError> {
    model.capsules.get(capsule).map(|c| c.body).ok_or(
        modex_kinematics::KinematicsError::IndexOutOfRange {
            what: "capsule",
            index: capsule,
            len: model.capsules.len(),
        }
        .into(),
    )
}

/// Pushes the row √w_z J_c θ̇ = √w_z `target` for one pair.
pub(crate) fn push_oca_row(
    wdls: &mut Wdls,
    model: &Model,
    data: &mut Data,
    distance: &LinkDistance,
    target: f64,
    weight: f64,
) -> Result<(), RedundancyError> {
    let body = capsule_body(model, distance.capsule)?;
    let columns = jacobian_point(model, data, body, distance.point_link)?;
    let u = distance.normal;
    wdls.push_row_with(target, weight, |row| {
        for (x, c) in row.iter_mut().zip(columns) {
            *x = -u.dot(*c);
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hysteresis_band_keeps_the_state() {
        let o = OcaOptions::default();
        let mut a = Activation::new(1);
        assert!(!a.update(0, 0.0105, &o));
        assert!(a.update(0, 0.0100, &o));
        assert!(a.update(0, 0.0105, &o));
        assert!(a.update(0, 0.0110, &o));
        assert!(!a.update(0, 0.01101, &o));
        assert!(!a.update(0, 0.0105, &o));
        assert_eq!(a.count(), 0);
    }
}
