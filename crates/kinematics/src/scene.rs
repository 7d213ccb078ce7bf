//! Obstacles and link–obstacle distances (critical points and normals, SPEC §2.6), via parry.
//!
//! Triangle meshes ([`ObstacleShape::TriMesh`]) are the one non-convex shape. A mesh that is
//! closed and consistently oriented (every edge shared by exactly two triangles that traverse it
//! in opposite directions) is a solid: parry's pseudo-normals tell inside from outside, and
//! distances are signed. An open mesh (a terrain scan, a single wall) has no inside: its
//! distances are unsigned, and a link crossing it is at axis distance 0. Loaders and obstacle
//! builders for meshes and point clouds are in the `scene_data` module.

use crate::error::KinematicsError;
use crate::fk::body_point;
use crate::model::{Data, LinkCapsule, Model};
use glam::{DQuat, DVec3};
use modex_lie::Se3;
use parry3d_f64::math::Pose;
use parry3d_f64::query::Ray;
use parry3d_f64::query::{self, ClosestPoints};
use parry3d_f64::shape::{
    Ball, Capsule, ConvexPolyhedron, Cuboid, Segment, Shape, SharedShape, TriMesh, TriMeshFlags,
};
use serde::{Deserialize, Serialize};
use std::collections::HashMap;

/// The most triangles a mesh obstacle may have (the file loaders apply the same cap), so a
/// corrupt size field fails with a message instead of exhausting memory.
pub const MAX_MESH_TRIANGLES: usize = 10_000_000;

/// The geometry of an obstacle, in its own frame.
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
    /// A triangle mesh (m); solid with signed distances when closed and consistently oriented
    /// (counter-clockwise seen from outside), an unsigned surface otherwise (see the module
    /// documentation). Zero-area triangles are left out of the collider.
    TriMesh {
        /// Vertex positions (m).
        vertices: Vec<[f64; 3]>,
        /// Vertex indices of each triangle.
        indices: Vec<[u32; 3]>,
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
    /// Whether the collider is a closed oriented mesh (signed distances through pseudo-normals).
    solid_mesh: bool,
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
        let mut solid_mesh = false;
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
            ObstacleShape::TriMesh { vertices, indices } => {
                let (mesh, solid) = build_trimesh(vertices, indices).map_err(bad)?;
                solid_mesh = solid;
                SharedShape::new(mesh)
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
            solid_mesh,
        })
    }

    /// Whether this is a closed, consistently oriented triangle mesh, whose distances are signed
    /// (an open mesh's are unsigned; every other shape is a convex solid).
    #[must_use]
    pub fn is_solid_mesh(&self) -> bool {
        self.solid_mesh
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
        // A ball in closed form: the projection of its centre has no direction (parry's is
        // not a number there), and the segment distances use the same formula.
        if let ObstacleShape::Ball { radius } = self.shape {
            let c = self.world_from_obstacle.translation;
            let d = x - c;
            let dir = d.try_normalize().unwrap_or(DVec3::Z);
            return (d.length() - radius, c + dir * radius);
        }
        if matches!(self.shape, ObstacleShape::TriMesh { .. }) {
            return mesh_point_distance(self, x);
        }
        let proj = self.collider.project_point(&self.pose, x, false);
        let d = (proj.point - x).length();
        (if proj.is_inside { -d } else { d }, proj.point)
    }

    /// A triangle mesh of the obstacle's surface in the world frame (for viewers and exports):
    /// exact for cuboids, hulls and meshes, a 32 × 16 tessellation for balls and capsules.
    #[must_use]
    pub fn surface_mesh(&self) -> SurfaceMesh {
        let (vertices, indices) = match &self.shape {
            ObstacleShape::Ball { radius } => Ball::new(*radius).to_trimesh(32, 16),
            ObstacleShape::Cuboid { half_extents } => {
                Cuboid::new(DVec3::from_array(*half_extents)).to_trimesh()
            }
            ObstacleShape::Capsule { a, b, radius } => {
                Capsule::new(DVec3::from_array(*a), DVec3::from_array(*b), *radius)
                    .to_trimesh(32, 8)
            }
            ObstacleShape::ConvexHull { .. } | ObstacleShape::TriMesh { .. } => {
                if let Some(hull) = self.collider.as_convex_polyhedron() {
                    hull.to_trimesh()
                } else if let Some(mesh) = self.collider.as_trimesh() {
                    (mesh.vertices().to_vec(), mesh.indices().to_vec())
                } else {
                    (Vec::new(), Vec::new())
                }
            }
        };
        SurfaceMesh {
            vertices: vertices
                .into_iter()
                .map(|v| self.world_from_obstacle.transform_point(v))
                .collect(),
            indices,
        }
    }

    /// A triangle mesh of the surface at distance `offset` (m, finite, ≥ 0) outside the obstacle,
    /// in the world frame: the shell of a surface of influence R_o. For the convex shapes it is
    /// the hull of support points pushed out along 384 directions and the surface's face
    /// normals (every vertex lies on the offset surface, flat faces are exact); for a triangle
    /// mesh each vertex moves by `offset` along its area-weighted normal (an approximation near
    /// sharp edges).
    pub fn offset_surface_mesh(&self, offset: f64) -> Result<SurfaceMesh, KinematicsError> {
        if !(offset.is_finite() && offset >= 0.0) {
            return Err(KinematicsError::InvalidObstacle {
                name: self.name.clone(),
                problem: format!("the offset of a shell must be finite and >= 0 m, got {offset:?}"),
            });
        }
        let surface = self.surface_mesh();
        let Some(support) = self
            .collider
            .as_support_map()
            .filter(|_| !matches!(self.shape, ObstacleShape::TriMesh { .. }))
        else {
            let mut normals = vec![DVec3::ZERO; surface.vertices.len()];
            for t in &surface.indices {
                let [a, b, c] = t.map(|i| surface.vertices[i as usize]);
                let n = (b - a).cross(c - a);
                for i in t {
                    normals[*i as usize] += n;
                }
            }
            let vertices = surface
                .vertices
                .iter()
                .zip(&normals)
                .map(|(v, n)| *v + n.normalize_or_zero() * offset)
                .collect();
            return Ok(SurfaceMesh {
                vertices,
                indices: surface.indices,
            });
        };
        const DIRECTIONS: usize = 384;
        let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
        let rotation = self.world_from_obstacle.rotation;
        let mut directions: Vec<DVec3> = (0..DIRECTIONS)
            .map(|i| {
                let z = 1.0 - 2.0 * (i as f64 + 0.5) / DIRECTIONS as f64;
                let r = (1.0 - z * z).sqrt();
                let phi = golden * i as f64;
                DVec3::new(r * phi.cos(), r * phi.sin(), z)
            })
            .collect();
        // Face normals in the obstacle's own frame, so flat faces stay flat at the offset.
        for t in &surface.indices {
            let [a, b, c] = t.map(|i| surface.vertices[i as usize]);
            if let Some(n) = (b - a).cross(c - a).try_normalize() {
                directions.push(rotation.transpose() * n);
            }
        }
        let points: Vec<DVec3> = directions
            .iter()
            .map(|d| {
                self.world_from_obstacle
                    .transform_point(support.local_support_point(*d) + *d * offset)
            })
            .collect();
        let (vertices, indices) = parry3d_f64::transformation::convex_hull(&points);
        Ok(SurfaceMesh { vertices, indices })
    }
}

/// A triangle mesh in the world frame (m): an obstacle's surface or the shell at an offset.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SurfaceMesh {
    /// Vertex positions (m).
    pub vertices: Vec<DVec3>,
    /// Vertex indices of each triangle, counter-clockwise seen from outside.
    pub indices: Vec<[u32; 3]>,
}

/// The parry mesh of an obstacle, and whether it is closed and consistently oriented.
///
/// Exactly equal vertices are welded first, so a triangle soup (as STL stores it) is recognised as
/// closed; zero-area triangles are dropped because their normals (and so the pseudo-normals of
/// their neighbours) are undefined.
fn build_trimesh(vertices: &[[f64; 3]], indices: &[[u32; 3]]) -> Result<(TriMesh, bool), String> {
    if indices.is_empty() {
        return Err("a triangle mesh needs at least one triangle, got none".into());
    }
    if indices.len() > MAX_MESH_TRIANGLES {
        return Err(format!(
            "{} triangles is more than the limit of {MAX_MESH_TRIANGLES}",
            indices.len()
        ));
    }
    if vertices.len() > 3 * MAX_MESH_TRIANGLES {
        return Err(format!(
            "{} vertices is more than the limit of {}",
            vertices.len(),
            3 * MAX_MESH_TRIANGLES
        ));
    }
    if let Some(i) = vertices
        .iter()
        .position(|v| !v.iter().all(|x| x.is_finite()))
    {
        return Err(format!("vertex {i} = {:?} is not finite", vertices[i]));
    }
    for (t, tri) in indices.iter().enumerate() {
        if let Some(&i) = tri.iter().find(|&&i| i as usize >= vertices.len()) {
            return Err(format!(
                "triangle {t} refers to vertex {i}, but there are {} vertices",
                vertices.len()
            ));
        }
    }
    let (welded, map) = weld(vertices);
    let pts: Vec<DVec3> = welded.iter().map(|p| DVec3::from_array(*p)).collect();
    let kept: Vec<[u32; 3]> = indices
        .iter()
        .map(|t| t.map(|i| map[i as usize]))
        .filter(|t| triangle_has_area(&pts, *t))
        .collect();
    if kept.is_empty() {
        return Err(format!(
            "all {} triangles have zero area (degenerate mesh)",
            indices.len()
        ));
    }
    let solid = is_closed_oriented(&kept);
    let flags = if solid {
        TriMeshFlags::ORIENTED
    } else {
        TriMeshFlags::empty()
    };
    let mesh = TriMesh::with_flags(pts, kept, flags)
        .map_err(|e| format!("parry rejected the mesh: {e}"))?;
    Ok((mesh, solid))
}

/// Merges bit-identical vertices (−0 and +0 count as equal); returns the unique vertices and the
/// new index of every input vertex.
pub(crate) fn weld(vertices: &[[f64; 3]]) -> (Vec<[f64; 3]>, Vec<u32>) {
    let mut seen: HashMap<[u64; 3], u32> = HashMap::with_capacity(vertices.len());
    let mut unique = Vec::with_capacity(vertices.len());
    let map = vertices
        .iter()
        .map(|v| {
            let v = v.map(|x| x + 0.0);
            *seen.entry(v.map(f64::to_bits)).or_insert_with(|| {
                unique.push(v);
                // Callers cap the vertex count far below u32::MAX.
                (unique.len() - 1) as u32
            })
        })
        .collect();
    (unique, map)
}

/// Whether a triangle has a non-zero area relative to its size (relative tolerance 1e-12).
pub(crate) fn triangle_has_area(pts: &[DVec3], [i, j, k]: [u32; 3]) -> bool {
    if i == j || j == k || i == k {
        return false;
    }
    let (a, b, c) = (pts[i as usize], pts[j as usize], pts[k as usize]);
    let (e1, e2) = (b - a, c - a);
    let scale = e1.length_squared().max(e2.length_squared());
    let area2 = e1.cross(e2).length();
    area2 > 1e-12 * scale && area2.is_finite()
}

/// Whether every directed edge occurs exactly once and its reverse exactly once: the mesh is
/// closed, edge-manifold and consistently oriented, the condition for pseudo-normals to separate
/// inside from outside.
pub(crate) fn is_closed_oriented(indices: &[[u32; 3]]) -> bool {
    let mut edges: HashMap<(u32, u32), u32> = HashMap::with_capacity(3 * indices.len());
    for t in indices {
        for e in [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])] {
            let n = edges.entry(e).or_insert(0);
            *n += 1;
            if *n > 1 {
                return false;
            }
        }
    }
    edges.keys().all(|&(u, v)| edges.get(&(v, u)) == Some(&1))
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
    if let ObstacleShape::TriMesh { .. } = obstacle.shape {
        return Ok(mesh_distance(obstacle, k, o, (a, b), radius));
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
    // Touching axis: fall back to the direction from the obstacle centre.
    let fallback = (xc - obstacle.world_from_obstacle.translation)
        .try_normalize()
        .unwrap_or(DVec3::Z);
    Ok(axis_distance_record(
        k,
        o,
        xc,
        xo,
        axis_distance,
        radius,
        fallback,
    ))
}

/// The link distance of capsule `k` to obstacle `o` from the closest (or deepest) axis point
/// `xc`, its surface point `xo` and the signed axis distance: the normal points from the
/// obstacle to the link (flipped inside), `fallback` where the two points coincide.
fn axis_distance_record(
    k: usize,
    o: usize,
    xc: DVec3,
    xo: DVec3,
    axis_distance: f64,
    radius: f64,
    fallback: DVec3,
) -> LinkDistance {
    let diff = xc - xo;
    let len = diff.length();
    let normal = if len > 1e-12 {
        if axis_distance >= 0.0 {
            diff / len
        } else {
            -diff / len
        }
    } else {
        fallback
    };
    LinkDistance {
        capsule: k,
        obstacle: o,
        distance: axis_distance - radius,
        point_link: xc,
        point_obstacle: xo,
        normal,
    }
}

/// Signed distance from a world point to a mesh obstacle's surface, with the surface point: an
/// open mesh has no inside, whatever side of a triangle the point is on.
fn mesh_point_distance(obstacle: &Obstacle, x: DVec3) -> (f64, DVec3) {
    let proj = obstacle.collider.project_point(&obstacle.pose, x, false);
    let d = (proj.point - x).length();
    let inside = obstacle.solid_mesh && proj.is_inside;
    (if inside { -d } else { d }, proj.point)
}

/// Tolerance (m) of the penetration depth of a link axis inside a solid mesh.
const MESH_DEPTH_TOLERANCE: f64 = 1e-5;
/// Cap on signed-distance evaluations in one penetration search.
const MESH_DEPTH_MAX_EVALUATIONS: usize = 4096;

/// Link–mesh distance: the minimum over the axis segment of the mesh's signed distance, as the
/// closed forms of balls and capsules define it. Outside, that is parry's segment–mesh closest
/// pair (exact). An axis inside a solid mesh (crossing it or wholly within) has no closest pair,
/// so the deepest axis point is found by Lipschitz branch and bound (the signed distance changes
/// at most 1 m per m along the axis), to [`MESH_DEPTH_TOLERANCE`].
fn mesh_distance(
    obstacle: &Obstacle,
    k: usize,
    o: usize,
    (a, b): (DVec3, DVec3),
    radius: f64,
) -> LinkDistance {
    let seg = Segment::new(a, b);
    let result = |xc: DVec3, xo: DVec3, axis_distance: f64, fallback: DVec3| {
        axis_distance_record(k, o, xc, xo, axis_distance, radius, fallback)
    };
    let cp = query::closest_points(
        &Pose::IDENTITY,
        &seg,
        &obstacle.pose,
        obstacle.collider(),
        f64::MAX,
    );
    if let Ok(ClosestPoints::WithinMargin(p1, p2)) = cp {
        let (s, _) = mesh_point_distance(obstacle, p1);
        if s >= 0.0 {
            let fallback = (p1 - obstacle.world_from_obstacle.translation)
                .try_normalize()
                .unwrap_or(DVec3::Z);
            return result(p1, p2, (p1 - p2).length(), fallback);
        }
    }
    if !obstacle.solid_mesh {
        // An open surface crossed by the axis: distance 0 at the crossing.
        let dir = b - a;
        let hit = obstacle.collider.cast_ray_and_get_normal(
            &obstacle.pose,
            &Ray::new(a, dir),
            1.0,
            false,
        );
        let (x, n) = match hit {
            Some(h) => {
                let n = if h.normal.dot(dir) > 0.0 {
                    -h.normal
                } else {
                    h.normal
                };
                (a + dir * h.time_of_impact, n)
            }
            None => (a, DVec3::Z),
        };
        let n = n.try_normalize().unwrap_or(DVec3::Z);
        return result(x, x, 0.0, n);
    }
    let (t, s, xo) = deepest_axis_point(obstacle, a, b);
    let xc = a + (b - a) * t;
    let fallback = (xc - obstacle.world_from_obstacle.translation)
        .try_normalize()
        .unwrap_or(DVec3::Z);
    result(xc, xo, s, fallback)
}

/// The parameter t ∈ [0, 1] minimising the signed distance along a–b, its value and surface point.
fn deepest_axis_point(obstacle: &Obstacle, a: DVec3, b: DVec3) -> (f64, f64, DVec3) {
    let length = (b - a).length();
    let eval = |t: f64| mesh_point_distance(obstacle, a + (b - a) * t);
    let (s0, x0) = eval(0.0);
    let (s1, x1) = eval(1.0);
    let mut best = if s1 < s0 {
        (1.0, s1, x1)
    } else {
        (0.0, s0, x0)
    };
    if length == 0.0 {
        return best;
    }
    let mut evaluations = 2;
    // Intervals (t0, s0, t1, s1); a lower bound on s over one is (s0 + s1 − L·(t1 − t0)) / 2.
    let mut stack = vec![(0.0, s0, 1.0, s1)];
    while let Some((t0, s0, t1, s1)) = stack.pop() {
        let bound = 0.5 * (s0 + s1 - length * (t1 - t0));
        if bound >= best.1 - MESH_DEPTH_TOLERANCE || evaluations >= MESH_DEPTH_MAX_EVALUATIONS {
            continue;
        }
        let tm = 0.5 * (t0 + t1);
        let (sm, xm) = eval(tm);
        evaluations += 1;
        if sm < best.1 {
            best = (tm, sm, xm);
        }
        // Depth first into the half with the lower end, so `best` tightens early.
        if s0 < s1 {
            stack.push((tm, sm, t1, s1));
            stack.push((t0, s0, tm, sm));
        } else {
            stack.push((t0, s0, tm, sm));
            stack.push((tm, sm, t1, s1));
        }
    }
    best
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
