//! Obstacles and link–obstacle distances (critical points and normals, SPEC §2.6), via parry.

use crate::error::KinematicsError;
use crate::fk::body_point;
use crate::model::{Data, LinkCapsule, Model};
use glam::{DQuat, DVec3};
use modex_lie::Se3;
use parry3d_f64::math::Pose;
use parry3d_f64::query::{self, ClosestPoints};
use parry3d_f64::shape::{Ball, Capsule, ConvexPolyhedron, Cuboid, Segment, Shape, SharedShape};
use serde::{Deserialize, Serialize};

/// The geometry of a convex obstacle, in its own frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "snake_case", deny_unknown_fields)]
pub enum ObstacleShape {
    /// A ball of `radius` (m) about the origin.
    Ball {
        /// Radius (m).
        radius: f64,
    },
    /// A box with the given half extents (m), centred at the origin.
    Cuboid {
        /// Half side lengths (m).
        half_extents: [f64; 3],
    },
    /// A capsule: the segment a–b inflated by `radius`.
    Capsule {
        /// First end (m).
        a: [f64; 3],
        /// Second end (m).
        b: [f64; 3],
        /// Radius (m).
        radius: f64,
    },
    /// The convex hull of a point cloud (m).
    ConvexHull {
        /// The points.
        points: Vec<[f64; 3]>,
    },
}

/// A static convex obstacle placed in the world.
#[derive(Clone)]
pub struct Obstacle {
    /// Name (for reports).
    pub name: String,
    /// Its geometry.
    pub shape: ObstacleShape,
    /// Its pose in the world.
    pub world_from_obstacle: Se3,
    collider: SharedShape,
    pose: Pose,
}

impl std::fmt::Debug for Obstacle {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Obstacle")
            .field("name", &self.name)
            .field("shape", &self.shape)
            .field("world_from_obstacle", &self.world_from_obstacle)
            .finish()
    }
}

fn to_pose(g: &Se3) -> Pose {
    Pose::from_parts(g.translation, DQuat::from_mat3(&g.rotation))
}

impl Obstacle {
    /// Checks the geometry and builds the collider.
    pub fn new(
        name: impl Into<String>,
        shape: ObstacleShape,
        world_from_obstacle: Se3,
    ) -> Result<Self, KinematicsError> {
        let name = name.into();
        let bad = |problem: String| KinematicsError::InvalidObstacle {
            name: name.clone(),
            problem,
        };
        let pos = |x: f64, what: &str| {
            if x.is_finite() && x > 0.0 {
                Ok(())
            } else {
                Err(bad(format!("{what} must be finite and > 0 m, got {x:?}")))
            }
        };
        let collider = match &shape {
            ObstacleShape::Ball { radius } => {
                pos(*radius, "radius")?;
                SharedShape::new(Ball::new(*radius))
            }
            ObstacleShape::Cuboid { half_extents } => {
                for h in half_extents {
                    pos(*h, "each half extent")?;
                }
                SharedShape::new(Cuboid::new(DVec3::from_array(*half_extents)))
            }
            ObstacleShape::Capsule { a, b, radius } => {
                pos(*radius, "radius")?;
                if !a.iter().chain(b).all(|x| x.is_finite()) {
                    return Err(bad("capsule end points must be finite".into()));
                }
                SharedShape::new(Capsule::new(
                    DVec3::from_array(*a),
                    DVec3::from_array(*b),
                    *radius,
                ))
            }
            ObstacleShape::ConvexHull { points } => {
                if points.len() < 4 || !points.iter().flatten().all(|x| x.is_finite()) {
                    return Err(bad(format!(
                        "a convex hull needs at least 4 finite points, got {}",
                        points.len()
                    )));
                }
                let pts: Vec<DVec3> = points.iter().map(|p| DVec3::from_array(*p)).collect();
                if !spans_volume(&pts) {
                    return Err(bad("the points span no volume (all coplanar)".into()));
                }
                let hull = ConvexPolyhedron::from_convex_hull(&pts)
                    .ok_or_else(|| bad("the points span no volume (degenerate hull)".into()))?;
                SharedShape::new(hull)
            }
        };
        if !world_from_obstacle.is_finite() {
            return Err(bad("the pose must be finite".into()));
        }
        let pose = to_pose(&world_from_obstacle);
        Ok(Self {
            name,
            shape,
            world_from_obstacle,
            collider,
            pose,
        })
    }

    /// A ball obstacle centred at `centre`.
    pub fn ball(
        name: impl Into<String>,
        centre: DVec3,
        radius: f64,
    ) -> Result<Self, KinematicsError> {
        Self::new(
            name,
            ObstacleShape::Ball { radius },
            Se3::from_translation(centre),
        )
    }

    /// The parry collider.
    #[must_use]
    pub fn collider(&self) -> &dyn Shape {
        self.collider.as_ref()
    }

    /// Distance from a world point to the obstacle's surface (negative inside), with the
    /// closest surface point.
    #[must_use]
    pub fn distance_to_point(&self, x: DVec3) -> (f64, DVec3) {
        let proj = self.collider.project_point(&self.pose, x, false);
        let d = (proj.point - x).length();
        (if proj.is_inside { -d } else { d }, proj.point)
    }
}

/// Whether the points are not all coplanar (relative tolerance 1e-9 of their extent).
fn spans_volume(pts: &[DVec3]) -> bool {
    let p0 = pts[0];
    let extent = pts.iter().map(|p| (*p - p0).length()).fold(0.0, f64::max);
    if extent == 0.0 {
        return false;
    }
    let tol = 1e-9 * extent;
    let Some(p1) = pts
        .iter()
        .copied()
        .max_by(|a, b| (*a - p0).length().total_cmp(&(*b - p0).length()))
    else {
        return false;
    };
    let e1 = (p1 - p0).normalize();
    let Some(p2) = pts.iter().copied().max_by(|a, b| {
        (*a - p0)
            .reject_from_normalized(e1)
            .length()
            .total_cmp(&(*b - p0).reject_from_normalized(e1).length())
    }) else {
        return false;
    };
    let n = e1.cross(p2 - p0);
    if n.length() <= tol {
        return false;
    }
    let n = n.normalize();
    pts.iter().any(|p| (*p - p0).dot(n).abs() > tol)
}

/// Closest point of the segment a–b to x, as the parameter t ∈ [0, 1].
fn segment_point_parameter(a: DVec3, b: DVec3, x: DVec3) -> f64 {
    let d = b - a;
    let dd = d.length_squared();
    if dd == 0.0 {
        0.0
    } else {
        ((x - a).dot(d) / dd).clamp(0.0, 1.0)
    }
}

/// Closest points of two segments p1–q1 and p2–q2 (Ericson, Real-Time Collision Detection §5.1.9).
fn segment_segment(p1: DVec3, q1: DVec3, p2: DVec3, q2: DVec3) -> (DVec3, DVec3) {
    let d1 = q1 - p1;
    let d2 = q2 - p2;
    let r = p1 - p2;
    let a = d1.length_squared();
    let e = d2.length_squared();
    let f = d2.dot(r);
    let (s, t);
    if a <= f64::EPSILON * f64::EPSILON && e <= f64::EPSILON * f64::EPSILON {
        return (p1, p2);
    }
    if a <= f64::EPSILON * f64::EPSILON {
        s = 0.0;
        t = (f / e).clamp(0.0, 1.0);
    } else {
        let c = d1.dot(r);
        if e <= f64::EPSILON * f64::EPSILON {
            t = 0.0;
            s = (-c / a).clamp(0.0, 1.0);
        } else {
            let b = d1.dot(d2);
            let denom = a * e - b * b;
            let s0 = if denom > 0.0 {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let t0 = (b * s0 + f) / e;
            if t0 < 0.0 {
                t = 0.0;
                s = (-c / a).clamp(0.0, 1.0);
            } else if t0 > 1.0 {
                t = 1.0;
                s = ((b - c) / a).clamp(0.0, 1.0);
            } else {
                t = t0;
                s = s0;
            }
        }
    }
    (p1 + d1 * s, p2 + d2 * t)
}

/// The obstacles the robot works among.
#[derive(Clone, Debug, Default)]
pub struct Scene {
    /// The obstacles.
    pub obstacles: Vec<Obstacle>,
}

/// Distance between one link capsule and one obstacle (SPEC §2.6).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkDistance {
    /// Capsule index in `model.capsules`.
    pub capsule: usize,
    /// Obstacle index in `scene.obstacles`.
    pub obstacle: usize,
    /// Critical distance d_c = ‖X_c − X_o‖ − r_link from the capsule surface to the obstacle
    /// (negative when they overlap).
    pub distance: f64,
    /// X_c: closest point on the capsule's axis segment (world).
    pub point_link: DVec3,
    /// X_o: closest point of the obstacle (world).
    pub point_obstacle: DVec3,
    /// u: unit vector from the obstacle towards the link.
    pub normal: DVec3,
}

/// Capsule `k` of the model, or an index error naming it.
fn capsule(model: &Model, k: usize) -> Result<&LinkCapsule, KinematicsError> {
    model
        .capsules
        .get(k)
        .ok_or(KinematicsError::IndexOutOfRange {
            what: "capsule",
            index: k,
            len: model.capsules.len(),
        })
}

/// The axis segment of capsule `k` in the world, from the frames of the last FK.
pub fn capsule_segment(
    model: &Model,
    data: &Data,
    k: usize,
) -> Result<(DVec3, DVec3), KinematicsError> {
    let c = capsule(model, k)?;
    Ok((
        body_point(model, data, c.start.0, c.start.1)?,
        body_point(model, data, c.end.0, c.end.1)?,
    ))
}

/// Distance between capsule `k` (at the frames of the last FK) and obstacle `o`.
pub fn link_obstacle_distance(
    model: &Model,
    data: &Data,
    scene: &Scene,
    k: usize,
    o: usize,
) -> Result<LinkDistance, KinematicsError> {
    let segment = capsule_segment(model, data, k)?;
    link_obstacle_distance_from_segment(model, scene, k, segment, o)
}

/// [`link_obstacle_distance`] for capsule `k` whose axis segment `(a, b)` the caller already has
/// from [`capsule_segment`] (callers querying many obstacles compute it once per capsule).
pub fn link_obstacle_distance_from_segment(
    model: &Model,
    scene: &Scene,
    k: usize,
    (a, b): (DVec3, DVec3),
    o: usize,
) -> Result<LinkDistance, KinematicsError> {
    let capsule = capsule(model, k)?;
    let obstacle = scene
        .obstacles
        .get(o)
        .ok_or(KinematicsError::IndexOutOfRange {
            what: "obstacle",
            index: o,
            len: scene.obstacles.len(),
        })?;
    let radius = capsule.radius;
    // Balls and capsules have exact closed forms (SPEC §2.6); other shapes go through parry.
    let core = match &obstacle.shape {
        ObstacleShape::Ball { radius: rho } => {
            let c = obstacle.world_from_obstacle.translation;
            let xc = a + (b - a) * segment_point_parameter(a, b, c);
            Some((xc, c, *rho))
        }
        ObstacleShape::Capsule {
            a: oa,
            b: ob,
            radius: rho,
        } => {
            let g = &obstacle.world_from_obstacle;
            let (xc, xo) = segment_segment(
                a,
                b,
                g.transform_point(DVec3::from_array(*oa)),
                g.transform_point(DVec3::from_array(*ob)),
            );
            Some((xc, xo, *rho))
        }
        _ => None,
    };
    if let Some((xc, core_point, rho)) = core {
        let diff = xc - core_point;
        let len = diff.length();
        let normal = if len > 0.0 {
            diff / len
        } else {
            (xc - obstacle.world_from_obstacle.translation)
                .try_normalize()
                .unwrap_or(DVec3::Z)
        };
        return Ok(LinkDistance {
            capsule: k,
            obstacle: o,
            distance: len - rho - radius,
            point_link: xc,
            point_obstacle: core_point + normal * rho,
            normal,
        });
    }
    let seg = Segment::new(a, b);
    let unsupported = |_| KinematicsError::InvalidObstacle {
        name: obstacle.name.clone(),
        problem: "parry does not support this shape pair".into(),
    };
    let cp = query::closest_points(
        &Pose::IDENTITY,
        &seg,
        &obstacle.pose,
        obstacle.collider(),
        f64::MAX,
    )
    .map_err(unsupported)?;
    let (xc, xo, axis_distance) = match cp {
        ClosestPoints::WithinMargin(p1, p2) => (p1, p2, (p1 - p2).length()),
        _ => {
            // The axis itself is inside the obstacle: use the penetration contact (signed).
            let c = query::contact(
                &Pose::IDENTITY,
                &seg,
                &obstacle.pose,
                obstacle.collider(),
                0.0,
            )
            .map_err(unsupported)?;
            match c {
                Some(c) => (c.point1, c.point2, c.dist),
                None => (a, a, 0.0),
            }
        }
    };
    let diff = xc - xo;
    let len = diff.length();
    let normal = if len > 1e-12 {
        if axis_distance >= 0.0 {
            diff / len
        } else {
            -diff / len
        }
    } else {
        // Touching axis: fall back to the direction from the obstacle centre.
        (xc - obstacle.world_from_obstacle.translation)
            .try_normalize()
            .unwrap_or(DVec3::Z)
    };
    Ok(LinkDistance {
        capsule: k,
        obstacle: o,
        distance: axis_distance - radius,
        point_link: xc,
        point_obstacle: xo,
        normal,
    })
}

/// Every (capsule, obstacle) distance, capsule-major, into `out` (cleared first; reuse it to
/// avoid allocation).
pub fn link_obstacle_distances(
    model: &Model,
    data: &Data,
    scene: &Scene,
    out: &mut Vec<LinkDistance>,
) -> Result<(), KinematicsError> {
    out.clear();
    for k in 0..model.capsules.len() {
        for o in 0..scene.obstacles.len() {
            out.push(link_obstacle_distance(model, data, scene, k, o)?);
        }
    }
    Ok(())
}
