//! Potentials of the tool point among convex obstacles (SPEC §2.8, dissertation eqs. 40–51 as
//! corrected): attractive, repulsive FIRAS with distance of influence ρ₀, and the tangential
//! escape term, plus the field that sums them over the known obstacles.
//!
//! All quantities are SI: positions in m, the "forces" are commanded tool velocities in m/s
//! (SPEC Q18), so k_att is in s⁻¹ and η in m⁴/s.

use crate::error::PlannerError;
use crate::options::PlannerOptions;
use glam::{DMat3, DVec3};
use modex_kinematics::Obstacle;

/// Attractive potential U_att = ½ k_att d_g², d_g = ‖P_g − P_c‖ (eq. 44, Khatib 1986).
#[must_use]
pub fn attractive_potential(k_att: f64, point: DVec3, goal: DVec3) -> f64 {
    0.5 * k_att * (goal - point).length_squared()
}

/// Attractive force F_att = −∇U_att = k_att (P_g − P_c) (eq. 45 corrected, D2.21: the gradient
/// is taken with respect to the tool point, not q).
#[must_use]
pub fn attractive_force(k_att: f64, point: DVec3, goal: DVec3) -> DVec3 {
    k_att * (goal - point)
}

/// FIRAS repulsive potential U_rep = ½ η (1/ρ − 1/ρ₀)² for 0 < ρ ≤ ρ₀, else 0 (eq. 46
/// corrected, D2.22). ρ is the distance from the tool point to the obstacle surface.
#[must_use]
pub fn repulsive_potential(eta: f64, rho0: f64, rho: f64) -> f64 {
    if rho > rho0 {
        0.0
    } else {
        let b = 1.0 / rho - 1.0 / rho0;
        0.5 * eta * b * b
    }
}

/// Magnitude of the FIRAS force ‖F_rep‖ = η (1/ρ − 1/ρ₀)/ρ² for 0 < ρ ≤ ρ₀, else 0 (eq. 47
/// corrected: the bracket to the first power). Continuous at ρ₀, unbounded as ρ → 0.
#[must_use]
pub fn repulsive_magnitude(eta: f64, rho0: f64, rho: f64) -> f64 {
    if rho > rho0 {
        0.0
    } else {
        eta * (1.0 / rho - 1.0 / rho0) / (rho * rho)
    }
}

/// Repulsive force F_rep = ‖F_rep‖ n̂, with n̂ the unit vector from the obstacle's closest
/// point towards the tool point (eq. 47 corrected).
#[must_use]
pub fn repulsive_force(eta: f64, rho0: f64, rho: f64, away: DVec3) -> DVec3 {
    repulsive_magnitude(eta, rho0, rho) * away
}

/// Below this norm the goal direction counts as parallel to the obstacle normal (SPEC §2.8).
pub const TANGENT_PROJECTION_FLOOR: f64 = 1e-9;

/// The direction of the tangential term, and which rule produced it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TangentDirection {
    /// Unit vector t̂ in the obstacle's tangent plane (t̂ · n̂ = 0).
    pub direction: DVec3,
    /// True when the goal direction was parallel to n̂ (‖ĝ − (ĝ·n̂)n̂‖ < 10⁻⁹) and the
    /// fallback t̂ = normalize(n̂ × a) was used.
    pub fallback: bool,
}

/// Tangent direction t̂ = normalize(ĝ − (ĝ·n̂) n̂): the goal direction projected on the tangent
/// plane of the obstacle (eqs. 48–49 corrected, D2.23). When the projection vanishes (the goal
/// straight behind the obstacle) t̂ = normalize(n̂ × a) with a = e_z, or e_x if n̂ ∥ e_z.
#[must_use]
pub fn tangential_direction(goal_direction: DVec3, away: DVec3) -> TangentDirection {
    let projected = goal_direction - goal_direction.dot(away) * away;
    let norm = projected.length();
    if norm >= TANGENT_PROJECTION_FLOOR {
        // A short projection keeps the rounding of the subtraction (~1e-16 absolute); a second
        // Gram–Schmidt pass makes t̂ orthogonal to n̂ to working precision.
        let t = projected / norm;
        let t = t - t.dot(away) * away;
        return TangentDirection {
            direction: t.normalize(),
            fallback: false,
        };
    }
    let mut cross = away.cross(DVec3::Z);
    // n̂ ∥ e_z leaves a zero (or denormal-sized) cross product; e_x is then orthogonal enough.
    if cross.length() < 1e-6 {
        cross = away.cross(DVec3::X);
    }
    TangentDirection {
        direction: cross.normalize(),
        fallback: true,
    }
}

/// Tangential force F_tan = ‖F_rep‖ t̂: the repulsive magnitude turned into the obstacle's
/// tangent plane (SPEC §2.8; non-conservative, so it has no potential, D2.24).
#[must_use]
pub fn tangential_force(repulsive_magnitude: f64, tangent: &TangentDirection) -> DVec3 {
    repulsive_magnitude * tangent.direction
}

/// Direction angles of the goal seen from the tool point (eqs. 41–43 corrected, D2.20):
/// (θ_x, θ_y, θ_z) = (atan2(Δz, Δy), atan2(Δx, Δz), atan2(Δy, Δx)), Δ = P_g − P_c.
/// Diagnostics only: the forces do not use them.
#[must_use]
pub fn direction_angles(point: DVec3, goal: DVec3) -> [f64; 3] {
    let d = goal - point;
    [d.z.atan2(d.y), d.x.atan2(d.z), d.y.atan2(d.x)]
}

/// The field at one tool point: its terms and what produced them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FieldEvaluation {
    /// F_att (m/s).
    pub attractive: DVec3,
    /// Σ_j F_rep,j (m/s).
    pub repulsive: DVec3,
    /// Σ_j F_tan,j (m/s); zero when the tangential term is off.
    pub tangential: DVec3,
    /// F_total = F_att + Σ_j (F_rep,j + F_tan,j) (eq. 50).
    pub total: DVec3,
    /// d_g = ‖P_g − P_c‖ (m).
    pub goal_distance: f64,
    /// Smallest distance ρ_j from the point to a known obstacle surface (m; +∞ without
    /// obstacles; ≤ 0 inside one). Exact when ≤ ρ₀; above ρ₀ it may be a lower bound from the
    /// bounding volumes of culled obstacles.
    pub clearance: f64,
    /// Number of obstacles with ρ_j ≤ ρ₀ (the active repulsive terms).
    pub active: u32,
    /// Number of active tangential terms that used the fallback direction.
    pub fallbacks: u32,
    /// Number of exact point–obstacle distance queries made (the rest were culled by their
    /// bounding volumes).
    pub distance_queries: u32,
}

/// The tool-point potential field over a set of known convex obstacles. Holds the obstacles
/// and their bounding volumes, so one evaluation only queries obstacles that may be within ρ₀.
#[derive(Clone, Debug)]
pub struct PotentialField {
    options: PlannerOptions,
    obstacles: Vec<Obstacle>,
    /// Cheap lower bounds on each obstacle's distance.
    bounds: Vec<Bounds>,
}

/// Bounding volumes of one obstacle: a world bounding sphere and a local box.
#[derive(Clone, Copy, Debug)]
struct Bounds {
    centre: DVec3,
    radius: f64,
    obstacle_from_world: DMat3,
    origin: DVec3,
    mins: DVec3,
    maxs: DVec3,
}

impl Bounds {
    fn of(o: &Obstacle) -> Self {
        let sphere = o.collider().compute_local_bounding_sphere();
        let aabb = o.collider().compute_local_aabb();
        let g = &o.world_from_obstacle;
        Self {
            centre: g.transform_point(sphere.center()),
            radius: sphere.radius(),
            obstacle_from_world: g.rotation.transpose(),
            origin: g.translation,
            mins: aabb.mins,
            maxs: aabb.maxs,
        }
    }

    /// A lower bound on the distance from `p` to the obstacle: the larger of the distances to
    /// the bounding sphere (tight for balls) and to the local bounding box (tight for boxes).
    /// The box is only consulted when the sphere alone cannot cull at `cull`.
    #[inline]
    fn lower_bound(&self, p: DVec3, cull: f64) -> f64 {
        let sphere = (p - self.centre).length() - self.radius;
        if sphere > cull {
            return sphere;
        }
        let local = self.obstacle_from_world * (p - self.origin);
        let outside = (self.mins - local).max(local - self.maxs).max(DVec3::ZERO);
        sphere.max(outside.length())
    }
}

impl PotentialField {
    /// A field with the given gains over `obstacles` (the tool point's known obstacles).
    pub fn new(
        options: &PlannerOptions,
        obstacles: impl IntoIterator<Item = Obstacle>,
    ) -> Result<Self, PlannerError> {
        options.validate()?;
        let mut field = Self {
            options: options.clone(),
            obstacles: Vec::new(),
            bounds: Vec::new(),
        };
        field.set_obstacles(obstacles);
        Ok(field)
    }

    /// Replaces the known obstacles (after sensing revealed new ones).
    pub fn set_obstacles(&mut self, obstacles: impl IntoIterator<Item = Obstacle>) {
        self.obstacles.clear();
        self.bounds.clear();
        for o in obstacles {
            self.bounds.push(Bounds::of(&o));
            self.obstacles.push(o);
        }
    }

    /// The known obstacles.
    #[must_use]
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }

    /// The gains and integration options.
    #[must_use]
    pub fn options(&self) -> &PlannerOptions {
        &self.options
    }

    /// Evaluates F_total and its terms at `point` for the goal position `goal`. Does not
    /// allocate.
    #[must_use]
    pub fn evaluate(&self, point: DVec3, goal: DVec3) -> FieldEvaluation {
        let o = &self.options;
        let attractive = attractive_force(o.k_att, point, goal);
        let goal_distance = (goal - point).length();
        let goal_direction = if goal_distance > 0.0 {
            (goal - point) / goal_distance
        } else {
            DVec3::ZERO
        };
        let mut eval = FieldEvaluation {
            attractive,
            repulsive: DVec3::ZERO,
            tangential: DVec3::ZERO,
            total: attractive,
            goal_distance,
            clearance: f64::INFINITY,
            active: 0,
            fallbacks: 0,
            distance_queries: 0,
        };
        for (obstacle, bounds) in self.obstacles.iter().zip(&self.bounds) {
            let lower_bound = bounds.lower_bound(point, o.rho0);
            // Beyond ρ₀ an obstacle exerts nothing; its bounding volumes prove that cheaply.
            if lower_bound > o.rho0 {
                eval.clearance = eval.clearance.min(lower_bound);
                continue;
            }
            eval.distance_queries += 1;
            let (rho, closest) = obstacle.distance_to_point(point);
            eval.clearance = eval.clearance.min(rho);
            if rho > o.rho0 || rho <= 0.0 {
                continue;
            }
            let away = (point - closest) / rho;
            let magnitude = repulsive_magnitude(o.eta, o.rho0, rho);
            eval.active += 1;
            eval.repulsive += magnitude * away;
            if o.tangential {
                let t = tangential_direction(goal_direction, away);
                eval.fallbacks += u32::from(t.fallback);
                eval.tangential += tangential_force(magnitude, &t);
            }
        }
        eval.total = eval.attractive + eval.repulsive + eval.tangential;
        eval
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fallback_is_orthogonal_for_every_normal_axis() {
        for away in [DVec3::X, DVec3::Y, DVec3::Z, -DVec3::Z] {
            let t = tangential_direction(-away, away);
            assert!(t.fallback);
            assert!(t.direction.dot(away).abs() < 1e-15, "{away:?}");
            assert!((t.direction.length() - 1.0).abs() < 1e-15);
        }
    }

    #[test]
    fn repulsion_vanishes_at_the_influence_distance() {
        assert_eq!(repulsive_magnitude(2e-9, 0.01, 0.01), 0.0);
        assert_eq!(repulsive_potential(2e-9, 0.01, 0.02), 0.0);
        assert!(repulsive_magnitude(2e-9, 0.01, 0.005) > 0.0);
    }

    #[test]
    fn direction_angles_are_cyclic() {
        let a = direction_angles(DVec3::ZERO, DVec3::new(1.0, 2.0, 3.0));
        assert!((a[0] - 3.0f64.atan2(2.0)).abs() < 1e-15);
        assert!((a[1] - 1.0f64.atan2(3.0)).abs() < 1e-15);
        assert!((a[2] - 2.0f64.atan2(1.0)).abs() < 1e-15);
    }
}
