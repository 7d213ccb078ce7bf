//! Plain XYZ text: one point `x y z` per line (spaces, tabs or commas between), `#` comments,
//! blank lines allowed. Columns after the third (intensity, colour, normals, as scanners append)
//! are ignored.

use super::{
    LengthUnit, MAX_CLOUD_POINTS, PointCloud, SceneFileError, parse_coordinate, text_lines,
};
use glam::DVec3;
use std::path::Path;

/// Parses an XYZ file.
pub(super) fn parse(
    file: &Path,
    bytes: &[u8],
    unit: LengthUnit,
) -> Result<PointCloud, SceneFileError> {
    let mut points = Vec::new();
    let mut last = 1;
    for (n, line) in text_lines(file, bytes)? {
        let line = line.split('#').next().unwrap_or("");
        let tokens: Vec<&str> = line
            .split(|c: char| c.is_whitespace() || c == ',')
            .filter(|t| !t.is_empty())
            .collect();
        if tokens.is_empty() {
            continue;
        }
        last = n;
        if tokens.len() < 3 {
            return Err(SceneFileError::at(
                file,
                n,
                format!("a point needs 3 columns `x y z`, found {}", tokens.len()),
            )
            .item(points.len()));
        }
        if points.len() >= MAX_CLOUD_POINTS {
            return Err(SceneFileError::at(
                file,
                n,
                format!("more than the limit of {MAX_CLOUD_POINTS} points"),
            ));
        }
        let mut p = [0.0; 3];
        for (c, x) in p.iter_mut().enumerate() {
            *x = parse_coordinate(file, n, tokens[c], &format!("column {}", c + 1), unit)
                .map_err(|e| e.item(points.len()))?;
        }
        points.push(DVec3::from_array(p));
    }
    PointCloud::new(points).map_err(|p| SceneFileError::at(file, last, p))
}
