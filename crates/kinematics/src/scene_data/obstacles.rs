//! Loaded meshes and clouds as [`Obstacle`]s: one triangle mesh, a convex decomposition, or
//! balls on occupied voxels.

use super::{PointCloud, TriangleMesh};
use crate::error::KinematicsError;
use crate::scene::{Obstacle, ObstacleShape};
use glam::DVec3;
use modex_lie::Se3;
use parry3d_f64::transformation::vhacd::{VHACD, VHACDParameters};
use serde::{Deserialize, Serialize};
use std::collections::BTreeSet;

/// Parameters of parry's V-HACD approximate convex decomposition.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DecompositionParams {
    /// Voxels along the mesh's longest side (8..=256): finer follows concavities closer.
    pub resolution: u32,
    /// Allowed concavity of a part, relative to the mesh size (0..=1); lower gives more parts.
    pub concavity: f64,
    /// The most convex parts (1..=1024).
    pub max_hulls: u32,
}

impl Default for DecompositionParams {
    fn default() -> Self {
        // parry's defaults, except at most 256 parts: more would cost more than the TriMesh.
        Self {
            resolution: 64,
            concavity: 0.01,
            max_hulls: 256,
        }
    }
}

/// How a triangle mesh becomes obstacles.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(
    tag = "representation",
    rename_all = "snake_case",
    from = "RepresentationKeys"
)]
pub enum MeshRepresentation {
    /// One [`ObstacleShape::TriMesh`] obstacle: exact; signed distances if the mesh is closed.
    TriMesh,
    /// Several [`ObstacleShape::ConvexHull`] obstacles from V-HACD (`name[k]`).
    ConvexDecomposition(DecompositionParams),
}

/// What a file may write for a [`MeshRepresentation`]: serde ignores unknown keys beside the tag
/// of a unit variant even with `deny_unknown_fields`, so `tri_mesh` is read as an empty struct.
#[derive(Deserialize)]
#[serde(tag = "representation", rename_all = "snake_case", deny_unknown_fields)]
enum RepresentationKeys {
    TriMesh {},
    ConvexDecomposition(DecompositionParams),
}

impl From<RepresentationKeys> for MeshRepresentation {
    fn from(k: RepresentationKeys) -> Self {
        match k {
            RepresentationKeys::TriMesh {} => Self::TriMesh,
            RepresentationKeys::ConvexDecomposition(p) => Self::ConvexDecomposition(p),
        }
    }
}

/// Obstacles for a mesh placed at `world_from_data`: one named `name` for
/// [`MeshRepresentation::TriMesh`], or `name[0]`, `name[1]`, … for a decomposition (in V-HACD's
/// part order, which is deterministic).
pub fn mesh_obstacles(
    name: &str,
    mesh: &TriangleMesh,
    world_from_data: Se3,
    representation: &MeshRepresentation,
) -> Result<Vec<Obstacle>, KinematicsError> {
    let bad = |problem: String| KinematicsError::InvalidObstacle {
        name: name.to_string(),
        problem,
    };
    match representation {
        MeshRepresentation::TriMesh => Ok(vec![Obstacle::new(
            name,
            ObstacleShape::TriMesh {
                vertices: mesh.vertices().iter().map(|v| v.to_array()).collect(),
                indices: mesh.indices().to_vec(),
            },
            world_from_data,
        )?]),
        MeshRepresentation::ConvexDecomposition(p) => {
            if !(8..=256).contains(&p.resolution) {
                return Err(bad(format!(
                    "decomposition resolution {} is outside 8..=256",
                    p.resolution
                )));
            }
            if !(p.concavity.is_finite() && (0.0..=1.0).contains(&p.concavity)) {
                return Err(bad(format!(
                    "decomposition concavity {:?} is outside 0..=1",
                    p.concavity
                )));
            }
            if !(1..=1024).contains(&p.max_hulls) {
                return Err(bad(format!(
                    "decomposition max_hulls {} is outside 1..=1024",
                    p.max_hulls
                )));
            }
            let params = VHACDParameters {
                resolution: p.resolution,
                concavity: p.concavity,
                max_convex_hulls: p.max_hulls,
                ..VHACDParameters::default()
            };
            let decomposition = VHACD::decompose(&params, mesh.vertices(), mesh.indices(), true);
            let mut out = Vec::new();
            for (points, _) in
                decomposition.compute_exact_convex_hulls(mesh.vertices(), mesh.indices())
            {
                let points: Vec<[f64; 3]> = points.iter().map(|v| v.to_array()).collect();
                // A part that spans no volume (a sliver on one face) adds nothing to a solid.
                if let Ok(o) = Obstacle::new(
                    format!("{name}[{}]", out.len()),
                    ObstacleShape::ConvexHull { points },
                    world_from_data,
                ) {
                    out.push(o);
                }
            }
            if out.is_empty() {
                return Err(bad(
                    "the convex decomposition produced no part with volume".into()
                ));
            }
            Ok(out)
        }
    }
}

/// Centres (m, data frame) of the voxels of edge `voxel` (m) that hold at least one point, in
/// lexicographic (x, y, z) voxel-index order; voxels are aligned with the data frame's axes and
/// its origin.
pub fn voxel_ball_centres(cloud: &PointCloud, voxel: f64) -> Result<Vec<DVec3>, KinematicsError> {
    if !(voxel.is_finite() && voxel > 0.0) {
        return Err(KinematicsError::InvalidObstacle {
            name: "voxel balls".into(),
            problem: format!("the voxel size must be finite and > 0 m, got {voxel:?}"),
        });
    }
    // Indices beyond 2^52 lose integer exactness (and the cells' meaning) in f64.
    const LIMIT: f64 = 4_503_599_627_370_496.0;
    let mut keys = BTreeSet::new();
    for p in cloud.points() {
        let k = (*p / voxel).floor();
        if k.abs().max_element() >= LIMIT {
            return Err(KinematicsError::InvalidObstacle {
                name: "voxel balls".into(),
                problem: format!(
                    "point {p} is more than 2^52 voxels of {voxel} m from the origin; use a larger voxel"
                ),
            });
        }
        keys.insert([k.x as i64, k.y as i64, k.z as i64]);
    }
    Ok(keys
        .into_iter()
        .map(|[i, j, k]| (DVec3::new(i as f64, j as f64, k as f64) + 0.5) * voxel)
        .collect())
}

/// One ball per occupied voxel of edge `voxel` (m), named `name[k]` in [`voxel_ball_centres`]
/// order, with radius half the voxel diagonal (√3/2 · voxel): the ball circumscribes its voxel,
/// so every point of the cloud is covered and each ball reaches at most one voxel diagonal
/// beyond the points.
pub fn cloud_obstacles(
    name: &str,
    cloud: &PointCloud,
    world_from_data: Se3,
    voxel: f64,
) -> Result<Vec<Obstacle>, KinematicsError> {
    let radius = 0.5 * 3f64.sqrt() * voxel;
    if !world_from_data.is_finite() {
        return Err(KinematicsError::InvalidObstacle {
            name: name.to_string(),
            problem: "the pose must be finite".into(),
        });
    }
    voxel_ball_centres(cloud, voxel)
        .map_err(|e| match e {
            KinematicsError::InvalidObstacle { problem, .. } => KinematicsError::InvalidObstacle {
                name: name.to_string(),
                problem,
            },
            other => other,
        })?
        .into_iter()
        .enumerate()
        .map(|(k, c)| {
            Obstacle::ball(
                format!("{name}[{k}]"),
                world_from_data.transform_point(c),
                radius,
            )
        })
        .collect()
}
