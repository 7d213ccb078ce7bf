//! Which (capsule, obstacle) distances a step needs, computed exactly and no more.
//!
//! Every pair gets a cheap lower bound first: the distance from the capsule's axis segment to
//! the centre of a ball that contains the obstacle, minus both radii. A pair whose bound is
//! above the activation range cannot be active (nor in the hysteresis band), so its exact
//! distance is only computed when it might still be the smallest one; the exact distances
//! come from `modex_kinematics::scene::link_obstacle_distance_from_segment`. The reported minimum is
//! exact: pairs are taken in order of their bound until the bound exceeds the smallest exact
//! distance found.

use crate::error::RedundancyError;
use glam::DVec3;
use modex_kinematics::scene::{
    LinkDistance, ObstacleShape, Scene, capsule_segment, link_obstacle_distance_from_segment,
};
use modex_kinematics::{Data, Model};

/// Slack on the bound comparisons (m), far above rounding and far below any tolerance, so a
/// bound computed in a different order of operations than the exact distance never excludes
/// a pair that the exact distance would include.
const SLACK: f64 = 1e-9;

/// Radius of a ball about the obstacle frame's origin that contains the obstacle.
fn bounding_radius(shape: &ObstacleShape) -> f64 {
    let norm = |p: &[f64; 3]| DVec3::from_array(*p).length();
    match shape {
        ObstacleShape::Ball { radius } => *radius,
        ObstacleShape::Cuboid { half_extents } => norm(half_extents),
        ObstacleShape::Capsule { a, b, radius } => norm(a).max(norm(b)) + radius,
        ObstacleShape::ConvexHull { points } => points.iter().map(norm).fold(0.0, f64::max),
        ObstacleShape::TriMesh { vertices, .. } => vertices.iter().map(norm).fold(0.0, f64::max),
    }
}

/// Distance from `x` to the segment a–b.
fn segment_point_distance(a: DVec3, b: DVec3, x: DVec3) -> f64 {
    let d = b - a;
    let dd = d.length_squared();
    let t = if dd > 0.0 {
        ((x - a).dot(d) / dd).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + d * t - x).length()
}

/// Buffers of the pair selection, sized for a number of capsules and obstacles: the resolver's
/// distance queries, and the exact smallest clearance of a configuration to a scene for anyone
/// who needs it (the mission loop's collision checks) without computing every pair.
#[derive(Clone, Debug)]
pub struct Proximity {
    obstacles: usize,
    segments: Vec<(DVec3, DVec3)>,
    lower: Vec<f64>,
    exact: Vec<Option<usize>>,
    distances: Vec<LinkDistance>,
}

impl Proximity {
    /// Buffers for `capsules` × `obstacles` pairs.
    #[must_use]
    pub fn new(capsules: usize, obstacles: usize) -> Self {
        let pairs = capsules * obstacles;
        Self {
            obstacles,
            segments: vec![(DVec3::ZERO, DVec3::ZERO); capsules],
            lower: vec![0.0; pairs],
            exact: vec![None; pairs],
            distances: Vec::with_capacity(pairs),
        }
    }

    /// Exact distances of every pair whose bound is within `range`, and of the pairs needed
    /// for the exact minimum, at the frames of the last FK in `data`. Returns the minimum
    /// (+∞ without pairs).
    pub fn update(
        &mut self,
        model: &Model,
        data: &Data,
        scene: &Scene,
        range: f64,
    ) -> Result<f64, RedundancyError> {
        for (k, s) in self.segments.iter_mut().enumerate() {
            *s = capsule_segment(model, data, k)?;
        }
        let m = self.obstacles;
        for (o, obstacle) in scene.obstacles.iter().enumerate() {
            let centre = obstacle.world_from_obstacle.translation;
            let rho = bounding_radius(&obstacle.shape);
            for (k, &(a, b)) in self.segments.iter().enumerate() {
                let r = model.capsules[k].radius;
                self.lower[k * m + o] = segment_point_distance(a, b, centre) - r - rho;
            }
        }
        self.exact.fill(None);
        self.distances.clear();
        let mut best = f64::INFINITY;
        for pair in 0..self.lower.len() {
            if self.lower[pair] <= range + SLACK {
                best = best.min(self.compute(model, scene, pair)?);
            }
        }
        loop {
            let next = (0..self.lower.len())
                .filter(|&p| self.exact[p].is_none())
                .min_by(|&a, &b| self.lower[a].total_cmp(&self.lower[b]));
            match next {
                Some(p) if self.lower[p] < best + SLACK => {
                    best = best.min(self.compute(model, scene, p)?);
                }
                _ => return Ok(best),
            }
        }
    }

    fn compute(
        &mut self,
        model: &Model,
        scene: &Scene,
        pair: usize,
    ) -> Result<f64, RedundancyError> {
        let k = pair / self.obstacles;
        // The segments of this update, not recomputed per pair.
        let d = link_obstacle_distance_from_segment(
            model,
            scene,
            k,
            self.segments[k],
            pair % self.obstacles,
        )?;
        self.exact[pair] = Some(self.distances.len());
        self.distances.push(d);
        Ok(d.distance)
    }

    /// The exact distance of `pair` if it was computed, else its lower bound.
    #[must_use]
    pub fn distance_or_bound(&self, pair: usize) -> f64 {
        match self.exact[pair] {
            Some(i) => self.distances[i].distance,
            None => self.lower[pair],
        }
    }

    /// The exact distance record of `pair`, if computed.
    #[must_use]
    pub fn exact(&self, pair: usize) -> Option<&LinkDistance> {
        self.exact[pair].map(|i| &self.distances[i])
    }

    /// Every exact distance computed by the last update, in the order computed.
    #[must_use]
    pub fn distances(&self) -> &[LinkDistance] {
        &self.distances
    }

    /// Number of pairs.
    #[must_use]
    pub fn pairs(&self) -> usize {
        self.lower.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use modex_kinematics::scene::{Obstacle, link_obstacle_distances};
    use modex_kinematics::{dissertation_7dof, forward_kinematics};
    use modex_lie::Se3;

    #[test]
    fn minimum_and_in_range_pairs_match_the_exhaustive_distances() {
        let model = dissertation_7dof();
        let mut data = model.create_data();
        let shapes = [
            ObstacleShape::Ball { radius: 0.01 },
            ObstacleShape::Cuboid {
                half_extents: [0.02, 0.01, 0.03],
            },
            ObstacleShape::Capsule {
                a: [0.0, 0.0, -0.02],
                b: [0.0, 0.0, 0.02],
                radius: 0.005,
            },
        ];
        let mut all = Vec::new();
        for (i, q) in [[0.0; 7], [0.01, 0.5, 0.4, 0.02, -0.7, 0.3, 0.2]]
            .iter()
            .enumerate()
        {
            for step in 0..20 {
                let c = DVec3::new(
                    0.03 + 0.004 * step as f64,
                    -0.01 * i as f64,
                    0.1 + 0.015 * step as f64,
                );
                let scene = Scene {
                    obstacles: shapes
                        .iter()
                        .enumerate()
                        .map(|(k, s)| {
                            Obstacle::new(
                                format!("o{k}"),
                                s.clone(),
                                Se3::from_translation(c + DVec3::new(0.0, 0.05 * k as f64, 0.0)),
                            )
                            .unwrap()
                        })
                        .collect(),
                };
                forward_kinematics(&model, &mut data, q).unwrap();
                link_obstacle_distances(&model, &data, &scene, &mut all).unwrap();
                let mut p = Proximity::new(model.capsules.len(), scene.obstacles.len());
                let range = 0.011;
                let min = p.update(&model, &data, &scene, range).unwrap();
                let exhaustive = all.iter().map(|d| d.distance).fold(f64::INFINITY, f64::min);
                assert_eq!(min, exhaustive);
                for (pair, d) in all.iter().enumerate() {
                    assert!(p.distance_or_bound(pair) <= d.distance + 1e-12);
                    if d.distance <= range {
                        assert_eq!(p.exact(pair).map(|e| e.distance), Some(d.distance));
                    }
                }
            }
        }
    }
}
