//! A seeded rubble pile (mesh and surface point cloud) and writers, for example scenes and the
//! committed fixtures `fixtures/scenes/rubble.stl` and `rubble.xyz`
//! (`cargo run -p modex-kinematics --example generate_rubble` rewrites them).
//!
//! The pile is a set of disjoint convex blocks, each the hull of random points on a random
//! ellipsoid. Disjoint blocks make the plain concatenation of their closed, outward-oriented
//! hulls a valid solid (signed distances through pseudo-normals are right), with no mesh boolean
//! operations. Only `+ − × ÷ √` are used (no `sin`/`cos`, whose last bits vary between libms), so
//! the files are the same bits on every platform.

use super::{LengthUnit, PointCloud, TriangleMesh};
use crate::error::KinematicsError;
use glam::{DMat3, DQuat, DVec3};
use parry3d_f64::transformation::try_convex_hull;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::fmt::Write as _;

/// Where and how big the pile is (all lengths in metres).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RubbleParams {
    /// Centre of the box the block centres are drawn from.
    pub centre: DVec3,
    /// Half sides of that box.
    pub half_extents: DVec3,
    /// Number of blocks.
    pub blocks: usize,
    /// Smallest and largest block radius (the ellipsoid's largest semi-axis).
    pub radius: (f64, f64),
    /// Smallest gap between two blocks' bounding spheres.
    pub gap: f64,
    /// Hull points drawn per block (at least 4).
    pub points_per_block: usize,
}

impl RubbleParams {
    /// A pile beside the dissertation 7-DOF arm's tool (which starts at (0, 0, 0.4) m and reaches
    /// about 0.06 m around it): centres in x 0.12–0.18, y ±0.07, z 0.35–0.45 m, blocks of
    /// 12–26 mm radius, so the nearest block is ≥ 0.094 m from the z axis.
    #[must_use]
    pub fn dissertation_7dof() -> Self {
        Self {
            centre: DVec3::new(0.15, 0.0, 0.40),
            half_extents: DVec3::new(0.03, 0.07, 0.05),
            blocks: 12,
            radius: (0.012, 0.026),
            gap: 0.004,
            points_per_block: 12,
        }
    }
}

/// Stream of the surface sampler, apart from the blocks' streams 0..blocks.
const CLOUD_STREAM: u64 = 1 << 32;

/// A unit vector uniform on the sphere in `D` dimensions (rejection from the cube).
fn unit<const D: usize>(rng: &mut ChaCha8Rng) -> [f64; D] {
    loop {
        let v: [f64; D] = std::array::from_fn(|_| 2.0 * rng.random::<f64>() - 1.0);
        let n2: f64 = v.iter().map(|x| x * x).sum();
        if n2 > 1e-4 && n2 <= 1.0 {
            let n = n2.sqrt();
            return v.map(|x| x / n);
        }
    }
}

fn uniform(rng: &mut ChaCha8Rng, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * rng.random::<f64>()
}

/// A closed, outward-oriented rubble mesh (m) from `seed`; block `k` draws from ChaCha8 stream k.
pub fn rubble_mesh(seed: u64, params: &RubbleParams) -> Result<TriangleMesh, KinematicsError> {
    let invalid = |problem: String| KinematicsError::InvalidObstacle {
        name: "rubble".into(),
        problem,
    };
    let (rmin, rmax) = params.radius;
    if !(rmin.is_finite() && rmax.is_finite() && rmin > 0.0 && rmin <= rmax) {
        return Err(invalid(format!(
            "block radii must be finite with 0 < min ≤ max, got {:?}",
            params.radius
        )));
    }
    if !(params.centre.is_finite()
        && params.half_extents.is_finite()
        && params.half_extents.min_element() >= 0.0
        && params.gap.is_finite()
        && params.gap >= 0.0)
    {
        return Err(invalid(
            "centre, half extents and gap must be finite and ≥ 0".into(),
        ));
    }
    if params.blocks == 0
        || params.blocks > 10_000
        || !(4..=1000).contains(&params.points_per_block)
    {
        return Err(invalid(format!(
            "need 1..=10000 blocks of 4..=1000 points, got {} of {}",
            params.blocks, params.points_per_block
        )));
    }
    let mut placed: Vec<(DVec3, f64)> = Vec::new();
    let mut vertices = Vec::new();
    let mut indices = Vec::new();
    for k in 0..params.blocks {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(k as u64);
        let r = uniform(&mut rng, rmin, rmax);
        let axes = DVec3::new(
            r,
            r * uniform(&mut rng, 0.55, 1.0),
            r * uniform(&mut rng, 0.4, 1.0),
        );
        let [x, y, z, w] = unit::<4>(&mut rng);
        let rotation = DMat3::from_quat(DQuat::from_xyzw(x, y, z, w));
        let local: Vec<DVec3> = (0..params.points_per_block)
            .map(|_| rotation * (DVec3::from_array(unit::<3>(&mut rng)) * axes))
            .collect();
        let Some(centre) = (0..10_000).find_map(|_| {
            let u = DVec3::from_array(std::array::from_fn(|_| 2.0 * rng.random::<f64>() - 1.0));
            let c = params.centre + u * params.half_extents;
            placed
                .iter()
                .all(|(q, rq)| (c - *q).length() >= r + rq + params.gap)
                .then_some(c)
        }) else {
            return Err(invalid(format!(
                "no room for block {k} after 10000 tries: fewer or smaller blocks, or a larger box"
            )));
        };
        placed.push((centre, r));
        let points: Vec<DVec3> = local.iter().map(|p| centre + *p).collect();
        let (hull, tris) = try_convex_hull(&points)
            .map_err(|e| invalid(format!("block {k}: hull failed: {e:?}")))?;
        let base = vertices.len() as u32;
        for t in tris {
            let [a, b, c] = t.map(|i| hull[i as usize]);
            // Outward: the normal points away from the block's centre (it is inside the hull).
            let outward = (b - a).cross(c - a).dot((a + b + c) / 3.0 - centre) > 0.0;
            let t = if outward { t } else { [t[0], t[2], t[1]] };
            indices.push(t.map(|i| base + i));
        }
        vertices.extend(hull);
    }
    TriangleMesh::new(vertices, indices).map_err(invalid)
}

/// `count` points uniform (by area) on the surface of `mesh`, from `seed` (ChaCha8 stream 2³²).
pub fn rubble_point_cloud(
    seed: u64,
    mesh: &TriangleMesh,
    count: usize,
) -> Result<PointCloud, KinematicsError> {
    let v = mesh.vertices();
    let mut cumulative = Vec::with_capacity(mesh.indices().len());
    let mut total = 0.0;
    for t in mesh.indices() {
        let [a, b, c] = t.map(|i| v[i as usize]);
        total += 0.5 * (b - a).cross(c - a).length();
        cumulative.push(total);
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(CLOUD_STREAM);
    let points = (0..count)
        .map(|_| {
            let target = rng.random::<f64>() * total;
            let t = cumulative
                .partition_point(|&s| s <= target)
                .min(cumulative.len() - 1);
            let [a, b, c] = mesh.indices()[t].map(|i| v[i as usize]);
            let (mut s, mut u) = (rng.random::<f64>(), rng.random::<f64>());
            if s + u > 1.0 {
                (s, u) = (1.0 - s, 1.0 - u);
            }
            a + (b - a) * s + (c - a) * u
        })
        .collect();
    PointCloud::new(points).map_err(|problem| KinematicsError::InvalidObstacle {
        name: "rubble cloud".into(),
        problem,
    })
}

/// Binary STL bytes of `mesh` in `unit` (coordinates rounded to f32, as the format stores them),
/// with `header` (cut to 80 bytes; not starting with `solid`, which readers take for ASCII).
#[must_use]
pub fn write_stl_binary(mesh: &TriangleMesh, unit: LengthUnit, header: &str) -> Vec<u8> {
    let mut out = Vec::with_capacity(84 + 50 * mesh.indices().len());
    let mut h = [b' '; 80];
    let text = header.as_bytes();
    h[..text.len().min(80)].copy_from_slice(&text[..text.len().min(80)]);
    out.extend_from_slice(&h);
    out.extend_from_slice(&(mesh.indices().len() as u32).to_le_bytes());
    for t in mesh.indices() {
        let [a, b, c] = t.map(|i| mesh.vertices()[i as usize]);
        let n = (b - a).cross(c - a).normalize_or_zero();
        for p in [
            n,
            a.map(|x| unit.from_metres(x)),
            b.map(|x| unit.from_metres(x)),
            c.map(|x| unit.from_metres(x)),
        ] {
            for x in p.to_array() {
                out.extend_from_slice(&(x as f32).to_le_bytes());
            }
        }
        out.extend_from_slice(&[0, 0]);
    }
    out
}

/// XYZ text of `cloud` in `unit`, `decimals` digits after the point, after `# ` comment lines.
#[must_use]
pub fn write_xyz(cloud: &PointCloud, unit: LengthUnit, decimals: usize, comment: &str) -> String {
    let mut s = String::new();
    for line in comment.lines() {
        let _ = writeln!(s, "# {line}");
    }
    for p in cloud.points() {
        let [x, y, z] = p.to_array().map(|c| unit.from_metres(c));
        let _ = writeln!(s, "{x:.decimals$} {y:.decimals$} {z:.decimals$}");
    }
    s
}

/// ASCII PLY text of `cloud` in `unit` (double x, y, z), `decimals` digits after the point.
#[must_use]
pub fn write_ply_ascii(cloud: &PointCloud, unit: LengthUnit, decimals: usize) -> String {
    let mut s = format!(
        "ply\nformat ascii 1.0\nelement vertex {}\nproperty double x\nproperty double y\nproperty double z\nend_header\n",
        cloud.points().len()
    );
    for p in cloud.points() {
        let [x, y, z] = p.to_array().map(|c| unit.from_metres(c));
        let _ = writeln!(s, "{x:.decimals$} {y:.decimals$} {z:.decimals$}");
    }
    s
}

/// Seed of the committed rubble fixtures.
pub const FIXTURE_SEED: u64 = 2024;
/// Surface points in the committed cloud.
pub const FIXTURE_POINTS: usize = 5000;

/// The committed fixture files (`fixtures/scenes/…`, millimetres) as (file name, bytes): the
/// example that writes them and the test that they are reproduced bit for bit both call this.
pub fn fixture_files() -> Result<Vec<(&'static str, Vec<u8>)>, KinematicsError> {
    let mesh = rubble_mesh(FIXTURE_SEED, &RubbleParams::dissertation_7dof())?;
    let cloud = rubble_point_cloud(FIXTURE_SEED, &mesh, FIXTURE_POINTS)?;
    let header = format!(
        "modex rubble seed {FIXTURE_SEED}, mm; regenerate: cargo run --example generate_rubble"
    );
    let comment = format!(
        "modex rubble surface, seed {FIXTURE_SEED}, {FIXTURE_POINTS} points, x y z in mm\n\
         regenerate: cargo run -p modex-kinematics --example generate_rubble"
    );
    Ok(vec![
        (
            "rubble.stl",
            write_stl_binary(&mesh, LengthUnit::Millimetre, &header),
        ),
        (
            "rubble.xyz",
            write_xyz(&cloud, LengthUnit::Millimetre, 3, &comment).into_bytes(),
        ),
    ])
}
