//! Per-link IR range sensors (SPEC §1.6): for each link capsule and obstacle the sensor reads the
//! critical distance d_c between the capsule surface and the obstacle surface when
//! d_c ≤ range (10 mm on the dissertation's arm), and nothing otherwise. An obstacle becomes
//! known the first time any link reads it.

use crate::error::PlannerError;
use modex_kinematics::scene::{capsule_segment, link_obstacle_distance_from_segment};
use modex_kinematics::{Data, LinkDistance, Model, Scene};

/// The range sensors on every link capsule.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RangeSensors {
    range: f64,
}

impl RangeSensors {
    /// The dissertation's IR range: 10 mm.
    pub const DISSERTATION_RANGE: f64 = 0.010;

    /// Sensors of the given range (m, finite and ≥ 0).
    pub fn new(range: f64) -> Result<Self, PlannerError> {
        if !(range.is_finite() && range >= 0.0) {
            return Err(PlannerError::InvalidParameter {
                name: "RangeSensors::range",
                value: range,
                allowed: "finite and ≥ 0 m",
            });
        }
        Ok(Self { range })
    }

    /// Sensors with the dissertation's 10 mm range.
    #[must_use]
    pub fn dissertation() -> Self {
        Self {
            range: Self::DISSERTATION_RANGE,
        }
    }

    /// The sensing range (m).
    #[must_use]
    pub fn range(&self) -> f64 {
        self.range
    }

    /// Reads every (capsule, obstacle) pair at the frames of the last `forward_kinematics`
    /// into `readings` (cleared first; capsule-major), keeping only pairs with d_c ≤ range.
    /// Allocates only if `readings` must grow.
    pub fn read(
        &self,
        model: &Model,
        data: &Data,
        scene: &Scene,
        readings: &mut Vec<LinkDistance>,
    ) -> Result<(), PlannerError> {
        readings.clear();
        for k in 0..model.capsules.len() {
            // The capsule's axis once, not once per obstacle.
            let segment = capsule_segment(model, data, k)?;
            for o in 0..scene.obstacles.len() {
                let d = link_obstacle_distance_from_segment(model, scene, k, segment, o)?;
                if d.distance <= self.range {
                    readings.push(d);
                }
            }
        }
        Ok(())
    }
}

/// Which obstacles of a world are known, and when each was first read.
#[derive(Clone, Debug, PartialEq)]
pub struct KnownObstacles {
    revealed_at: Vec<Option<f64>>,
}

impl KnownObstacles {
    /// Nothing known among `count` obstacles.
    #[must_use]
    pub fn none(count: usize) -> Self {
        Self {
            revealed_at: vec![None; count],
        }
    }

    /// Marks every obstacle in `readings` known at `time`; returns how many were new.
    pub fn reveal(&mut self, readings: &[LinkDistance], time: f64) -> usize {
        let mut new = 0;
        for r in readings {
            if let Some(slot) = self.revealed_at.get_mut(r.obstacle)
                && slot.is_none()
            {
                *slot = Some(time);
                new += 1;
            }
        }
        new
    }

    /// Whether obstacle `i` is known.
    #[must_use]
    pub fn is_known(&self, i: usize) -> bool {
        self.revealed_at.get(i).is_some_and(Option::is_some)
    }

    /// When obstacle `i` was first read (`None` if never).
    #[must_use]
    pub fn revealed_at(&self, i: usize) -> Option<f64> {
        self.revealed_at.get(i).copied().flatten()
    }

    /// Number of known obstacles.
    #[must_use]
    pub fn count(&self) -> usize {
        self.revealed_at.iter().filter(|r| r.is_some()).count()
    }
}
