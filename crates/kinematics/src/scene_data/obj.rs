//! Wavefront OBJ: the geometry statements `v` and `f`; everything else (normals, texture
//! coordinates, groups, materials, lines) does not bear on collision and is skipped.

use super::{LengthUnit, SceneFileError, TriangleMesh, finish_mesh, parse_coordinate, text_lines};
use crate::scene::MAX_MESH_TRIANGLES;
use glam::DVec3;
use std::path::Path;

/// Parses an OBJ file. Faces with more than three corners are fan-triangulated (exact for the
/// planar convex polygons exporters write); indices are 1-based, negative ones count back from
/// the last vertex read, and a face may only use vertices defined above it.
pub(super) fn parse(
    file: &Path,
    bytes: &[u8],
    unit: LengthUnit,
) -> Result<TriangleMesh, SceneFileError> {
    let mut vertices: Vec<DVec3> = Vec::new();
    let mut indices: Vec<[u32; 3]> = Vec::new();
    let mut first_face = 0;
    let mut last = 1;
    for (n, line) in text_lines(file, bytes)? {
        let line = line.split('#').next().unwrap_or("");
        let mut tokens = line.split_whitespace();
        let Some(word) = tokens.next() else { continue };
        last = n;
        match word {
            "v" => {
                let rest: Vec<&str> = tokens.collect();
                // x y z, optionally w or an r g b colour.
                if !matches!(rest.len(), 3 | 4 | 6 | 7) {
                    return Err(SceneFileError::at(
                        file,
                        n,
                        format!(
                            "`v` needs x y z (optionally w or r g b), found {} values",
                            rest.len()
                        ),
                    ));
                }
                if vertices.len() >= 3 * MAX_MESH_TRIANGLES {
                    return Err(SceneFileError::at(
                        file,
                        n,
                        format!("more than the limit of {} vertices", 3 * MAX_MESH_TRIANGLES),
                    ));
                }
                let mut p = [0.0; 3];
                for (c, x) in p.iter_mut().enumerate() {
                    *x = parse_coordinate(file, n, rest[c], &format!("coordinate {c}"), unit)?;
                }
                for t in &rest[3..] {
                    if !t.parse::<f64>().is_ok_and(f64::is_finite) {
                        return Err(SceneFileError::at(
                            file,
                            n,
                            format!("vertex attribute `{t}` is not a finite number"),
                        ));
                    }
                }
                vertices.push(DVec3::from_array(p));
            }
            "f" => {
                let corners = tokens
                    .map(|t| corner(file, n, t, vertices.len()))
                    .collect::<Result<Vec<u32>, _>>()?;
                if corners.len() < 3 {
                    return Err(SceneFileError::at(
                        file,
                        n,
                        format!("a face needs at least 3 vertices, found {}", corners.len()),
                    ));
                }
                if indices.len() + corners.len() - 2 > MAX_MESH_TRIANGLES {
                    return Err(SceneFileError::at(
                        file,
                        n,
                        format!("more than the limit of {MAX_MESH_TRIANGLES} triangles"),
                    ));
                }
                if first_face == 0 {
                    first_face = n;
                }
                for k in 1..corners.len() - 1 {
                    indices.push([corners[0], corners[k], corners[k + 1]]);
                }
            }
            _ => {}
        }
    }
    if indices.is_empty() {
        return Err(SceneFileError::at(
            file,
            last,
            format!(
                "no faces (`f` statements) in the file ({} vertices)",
                vertices.len()
            ),
        ));
    }
    finish_mesh(file, first_face, vertices, indices)
}

/// The 0-based vertex index of one face corner `v`, `v/vt`, `v//vn` or `v/vt/vn`.
fn corner(file: &Path, line: usize, token: &str, defined: usize) -> Result<u32, SceneFileError> {
    let v = token.split('/').next().unwrap_or("");
    let bad = |p: String| SceneFileError::at(file, line, p);
    let i: i64 = v.parse().map_err(|_| {
        bad(format!(
            "face corner `{token}`: `{v}` is not an integer index"
        ))
    })?;
    let resolved = if i > 0 {
        i - 1
    } else if i < 0 {
        defined as i64 + i
    } else {
        return Err(bad(format!(
            "face corner `{token}`: OBJ indices start at 1, found 0"
        )));
    };
    if resolved < 0 || resolved >= defined as i64 {
        return Err(bad(format!(
            "face corner `{token}`: vertex {i} is out of range ({defined} vertices defined so far)"
        )));
    }
    Ok(resolved as u32)
}
