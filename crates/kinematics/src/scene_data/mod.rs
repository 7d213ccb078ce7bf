//! Scenes from perceived data: triangle meshes (STL, OBJ) and point clouds (PLY, XYZ) loaded
//! from files, turned into [`Obstacle`](crate::Obstacle)s, and a seeded rubble generator for
//! example data.
//!
//! Loading converts to metres once (the file's [`LengthUnit`] is given by the caller: mesh
//! formats carry none) and stays in the data's own frame; the pose `world_from_data` is applied
//! when obstacles are built, so one loaded mesh can be placed several times. Every malformed
//! file gives a [`SceneFileError`] naming the file and where (line for text, byte offset or
//! element index for binary data); loaders never panic and never return non-finite coordinates.
//!
//! Formats: STL is parsed here (ASCII and binary) and so is OBJ (`v` and `f` statements), because
//! the crates for them (`stl_io`, `tobj`) report errors without a line or byte position, and
//! `stl_io` trusts a binary header's triangle count; PLY goes through `ply-rs-bw`, whose errors
//! carry the line; XYZ is one `x y z` per line.

mod obj;
mod obstacles;
mod ply;
pub mod rubble;
mod stl;
mod xyz;

pub use obstacles::{
    DecompositionParams, MeshRepresentation, cloud_obstacles, mesh_obstacles, voxel_ball_centres,
};

pub use crate::error::SceneFileError;
use crate::scene::{MAX_MESH_TRIANGLES, triangle_has_area};
use glam::DVec3;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The most points a cloud may have (and triangles a mesh, [`MAX_MESH_TRIANGLES`]).
pub const MAX_CLOUD_POINTS: usize = 10_000_000;

/// Largest file the loaders read (bytes): 10 million binary STL triangles are 500 MB.
pub const MAX_FILE_BYTES: u64 = 1 << 30;

/// The length unit of a data file's coordinates (mesh and cloud formats do not record one).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum LengthUnit {
    /// Metres.
    #[serde(rename = "m")]
    Metre,
    /// Millimetres (what CAD exports and most scanners write).
    #[serde(rename = "mm")]
    Millimetre,
}

impl LengthUnit {
    /// A coordinate in this unit, in metres.
    #[must_use]
    pub fn to_metres(self, x: f64) -> f64 {
        match self {
            Self::Metre => x,
            // Division, not × 0.001: exact for the millimetre values a file prints.
            Self::Millimetre => x / 1000.0,
        }
    }

    /// A length in metres, in this unit (for the writers).
    #[must_use]
    pub fn from_metres(self, x: f64) -> f64 {
        match self {
            Self::Metre => x,
            Self::Millimetre => x * 1000.0,
        }
    }
}

/// An indexed triangle mesh in metres, in its data frame; finite, with at least one triangle of
/// non-zero area, every index in range.
#[derive(Clone, Debug, PartialEq)]
pub struct TriangleMesh {
    vertices: Vec<DVec3>,
    indices: Vec<[u32; 3]>,
}

impl TriangleMesh {
    /// Checks and wraps vertices (m) and triangles; the problem text says what is wrong.
    pub fn new(vertices: Vec<DVec3>, indices: Vec<[u32; 3]>) -> Result<Self, String> {
        if indices.is_empty() {
            return Err("the mesh has no triangles".into());
        }
        if indices.len() > MAX_MESH_TRIANGLES {
            return Err(format!(
                "{} triangles is more than the limit of {MAX_MESH_TRIANGLES}",
                indices.len()
            ));
        }
        if let Some(i) = vertices.iter().position(|v| !v.is_finite()) {
            return Err(format!("vertex {i} = {} is not finite", vertices[i]));
        }
        for (t, tri) in indices.iter().enumerate() {
            if let Some(i) = tri.iter().find(|&&i| i as usize >= vertices.len()) {
                return Err(format!(
                    "triangle {t} refers to vertex {i}, but the mesh has {} vertices",
                    vertices.len()
                ));
            }
        }
        if !indices.iter().any(|t| triangle_has_area(&vertices, *t)) {
            return Err(format!(
                "all {} triangles have zero area (a degenerate mesh)",
                indices.len()
            ));
        }
        Ok(Self { vertices, indices })
    }

    /// Vertex positions (m, data frame).
    #[must_use]
    pub fn vertices(&self) -> &[DVec3] {
        &self.vertices
    }

    /// Vertex indices of each triangle (counter-clockwise seen from outside, for a solid).
    #[must_use]
    pub fn indices(&self) -> &[[u32; 3]] {
        &self.indices
    }

    /// Whether the mesh is closed and consistently oriented (signed distances as an obstacle).
    #[must_use]
    pub fn is_closed_oriented(&self) -> bool {
        crate::scene::is_closed_oriented(&self.indices)
    }

    /// The corners (min, max) of the axis-aligned bounding box (m).
    #[must_use]
    pub fn bounds(&self) -> (DVec3, DVec3) {
        bounds(&self.vertices)
    }

    /// Signed volume (m³): positive for a closed mesh whose triangles face outwards.
    #[must_use]
    pub fn signed_volume(&self) -> f64 {
        self.indices
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| self.vertices[i as usize]);
                a.dot(b.cross(c)) / 6.0
            })
            .sum()
    }
}

/// A point cloud in metres, in its data frame; non-empty and finite.
#[derive(Clone, Debug, PartialEq)]
pub struct PointCloud {
    points: Vec<DVec3>,
}

impl PointCloud {
    /// Checks and wraps points (m); the problem text says what is wrong.
    pub fn new(points: Vec<DVec3>) -> Result<Self, String> {
        if points.is_empty() {
            return Err("the point cloud has no points".into());
        }
        if points.len() > MAX_CLOUD_POINTS {
            return Err(format!(
                "{} points is more than the limit of {MAX_CLOUD_POINTS}",
                points.len()
            ));
        }
        if let Some(i) = points.iter().position(|p| !p.is_finite()) {
            return Err(format!("point {i} = {} is not finite", points[i]));
        }
        Ok(Self { points })
    }

    /// The points (m, data frame).
    #[must_use]
    pub fn points(&self) -> &[DVec3] {
        &self.points
    }

    /// The corners (min, max) of the axis-aligned bounding box (m).
    #[must_use]
    pub fn bounds(&self) -> (DVec3, DVec3) {
        bounds(&self.points)
    }
}

fn bounds(points: &[DVec3]) -> (DVec3, DVec3) {
    points.iter().fold(
        (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    )
}

/// The mesh file formats, chosen by extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeshFormat {
    /// STL, ASCII or binary (told apart by the binary size rule, not by the `solid` prefix that
    /// many binary exporters also write).
    Stl,
    /// Wavefront OBJ (`v` and `f`; polygons are fan-triangulated).
    Obj,
}

/// The point cloud file formats, chosen by extension.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CloudFormat {
    /// PLY with a `vertex` element of float/double `x`, `y`, `z` (ascii or binary).
    Ply,
    /// One `x y z` per line; `#` starts a comment; further columns are ignored.
    Xyz,
}

fn extension(path: &Path) -> String {
    path.extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase()
}

fn read_file(path: &Path) -> Result<Vec<u8>, SceneFileError> {
    let meta = std::fs::metadata(path)
        .map_err(|e| SceneFileError::at(path, 0, format!("cannot read the file: {e}")))?;
    if meta.len() > MAX_FILE_BYTES {
        return Err(SceneFileError::at(
            path,
            0,
            format!(
                "the file has {} bytes, more than the limit of {MAX_FILE_BYTES}",
                meta.len()
            ),
        ));
    }
    std::fs::read(path)
        .map_err(|e| SceneFileError::at(path, 0, format!("cannot read the file: {e}")))
}

/// Loads a triangle mesh from an `.stl` or `.obj` file whose coordinates are in `unit`.
pub fn load_mesh(path: &Path, unit: LengthUnit) -> Result<TriangleMesh, SceneFileError> {
    let format = match extension(path).as_str() {
        "stl" => MeshFormat::Stl,
        "obj" => MeshFormat::Obj,
        other => {
            return Err(SceneFileError::at(
                path,
                0,
                format!("unknown mesh extension `.{other}`: expected .stl or .obj"),
            ));
        }
    };
    let bytes = read_file(path)?;
    parse_mesh(path, &bytes, format, unit)
}

/// Parses mesh file contents; `file` only names the source in errors.
pub fn parse_mesh(
    file: &Path,
    bytes: &[u8],
    format: MeshFormat,
    unit: LengthUnit,
) -> Result<TriangleMesh, SceneFileError> {
    match format {
        MeshFormat::Stl => stl::parse(file, bytes, unit),
        MeshFormat::Obj => obj::parse(file, bytes, unit),
    }
}

/// Loads a point cloud from a `.ply` or `.xyz` file whose coordinates are in `unit`.
pub fn load_point_cloud(path: &Path, unit: LengthUnit) -> Result<PointCloud, SceneFileError> {
    let format = match extension(path).as_str() {
        "ply" => CloudFormat::Ply,
        "xyz" | "txt" => CloudFormat::Xyz,
        other => {
            return Err(SceneFileError::at(
                path,
                0,
                format!("unknown point cloud extension `.{other}`: expected .ply or .xyz"),
            ));
        }
    };
    let bytes = read_file(path)?;
    parse_point_cloud(path, &bytes, format, unit)
}

/// Parses point cloud file contents; `file` only names the source in errors.
pub fn parse_point_cloud(
    file: &Path,
    bytes: &[u8],
    format: CloudFormat,
    unit: LengthUnit,
) -> Result<PointCloud, SceneFileError> {
    match format {
        CloudFormat::Ply => ply::parse(file, bytes, unit),
        CloudFormat::Xyz => xyz::parse(file, bytes, unit),
    }
}

/// The lines of a text file with their 1-based numbers, or the line that is not UTF-8.
pub(crate) fn text_lines<'a>(
    file: &Path,
    bytes: &'a [u8],
) -> Result<Vec<(usize, &'a str)>, SceneFileError> {
    bytes
        .split(|&b| b == b'\n')
        .enumerate()
        .map(|(i, line)| {
            let line = line.strip_suffix(b"\r").unwrap_or(line);
            std::str::from_utf8(line).map(|s| (i + 1, s)).map_err(|e| {
                SceneFileError::at(
                    file,
                    i + 1,
                    format!("not UTF-8 text (byte {} of the line)", e.valid_up_to() + 1),
                )
            })
        })
        .collect()
}

/// A finite coordinate from a text token, in metres.
pub(crate) fn parse_coordinate(
    file: &Path,
    line: usize,
    token: &str,
    what: &str,
    unit: LengthUnit,
) -> Result<f64, SceneFileError> {
    match token.parse::<f64>() {
        Ok(x) if x.is_finite() => Ok(unit.to_metres(x)),
        Ok(_) => Err(SceneFileError::at(
            file,
            line,
            format!("{what} `{token}` is not finite"),
        )),
        Err(_) => Err(SceneFileError::at(
            file,
            line,
            format!("{what} `{token}` is not a number"),
        )),
    }
}

/// Wraps vertices/triangles from a loader, locating a whole-mesh problem at `line`.
pub(crate) fn finish_mesh(
    file: &Path,
    line: usize,
    vertices: Vec<DVec3>,
    indices: Vec<[u32; 3]>,
) -> Result<TriangleMesh, SceneFileError> {
    TriangleMesh::new(vertices, indices).map_err(|p| SceneFileError::at(file, line, p))
}
