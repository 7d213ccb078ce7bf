//! The obstacles a scenario holds and what each one acts on (SPEC E9, Q45: O1 acts on the tool
//! point through the potential field, O2 on the link capsules through OCA).

use crate::error::PlannerError;
use modex_kinematics::{Obstacle, Scene};
use serde::{Deserialize, Serialize};

/// Which part of the robot an obstacle is modelled against.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ActsOn {
    /// The tool point only: the potential-field planner avoids it.
    EePoint,
    /// The link capsules only: the redundancy resolver's OCA (and RRT-Connect) avoid it.
    LinkCapsules,
    /// Both.
    Both,
}

impl ActsOn {
    /// Whether the tool-point planner must avoid it.
    #[must_use]
    pub fn on_point(self) -> bool {
        matches!(self, Self::EePoint | Self::Both)
    }

    /// Whether the link capsules must avoid it.
    #[must_use]
    pub fn on_capsules(self) -> bool {
        matches!(self, Self::LinkCapsules | Self::Both)
    }
}

/// The true obstacles of a scenario with their roles (what the sensors can reveal).
#[derive(Clone, Debug, Default)]
pub struct World {
    /// The obstacles, in file order.
    pub scene: Scene,
    /// What each obstacle acts on (same indexing as `scene.obstacles`).
    pub acts_on: Vec<ActsOn>,
}

impl World {
    /// A world from obstacles and their roles (one role per obstacle).
    pub fn new(scene: Scene, acts_on: Vec<ActsOn>) -> Result<Self, PlannerError> {
        if acts_on.len() != scene.obstacles.len() {
            return Err(PlannerError::InvalidParameter {
                name: "World::acts_on (entries)",
                value: acts_on.len() as f64,
                allowed: "one entry per obstacle",
            });
        }
        Ok(Self { scene, acts_on })
    }

    /// A world where every obstacle acts on both the tool point and the capsules.
    #[must_use]
    pub fn acting_on_both(scene: Scene) -> Self {
        let acts_on = vec![ActsOn::Both; scene.obstacles.len()];
        Self { scene, acts_on }
    }

    /// The obstacles the tool-point planner avoids.
    pub fn point_obstacles(&self) -> impl Iterator<Item = &Obstacle> {
        self.scene
            .obstacles
            .iter()
            .zip(&self.acts_on)
            .filter(|(_, a)| a.on_point())
            .map(|(o, _)| o)
    }

    /// The obstacles the link capsules avoid, as a scene.
    #[must_use]
    pub fn capsule_scene(&self) -> Scene {
        Scene {
            obstacles: self
                .scene
                .obstacles
                .iter()
                .zip(&self.acts_on)
                .filter(|(_, a)| a.on_capsules())
                .map(|(o, _)| o.clone())
                .collect(),
        }
    }
}
