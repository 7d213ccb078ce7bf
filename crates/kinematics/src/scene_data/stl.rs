//! STL, ASCII and binary.

use super::{LengthUnit, SceneFileError, TriangleMesh, finish_mesh, parse_coordinate, text_lines};
use crate::scene::{MAX_MESH_TRIANGLES, weld};
use glam::DVec3;
use std::path::Path;

const HEADER: usize = 84;
const RECORD: usize = 50;

/// Parses an STL file. A file is binary when its size is exactly 84 + 50·(its triangle count):
/// many binary exporters start the 80-byte header with `solid`, so that word alone decides nothing.
pub(super) fn parse(
    file: &Path,
    bytes: &[u8],
    unit: LengthUnit,
) -> Result<TriangleMesh, SceneFileError> {
    if bytes.is_empty() {
        return Err(SceneFileError::at(file, 1, "the file is empty"));
    }
    if bytes.len() >= HEADER {
        let count = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as u64;
        if HEADER as u64 + RECORD as u64 * count == bytes.len() as u64 {
            return parse_binary(file, bytes, unit);
        }
    }
    let start = bytes
        .iter()
        .position(|b| !b.is_ascii_whitespace())
        .unwrap_or(0);
    if bytes[start..].len() >= 5 && bytes[start..start + 5].eq_ignore_ascii_case(b"solid") {
        parse_ascii(file, bytes, unit)
    } else {
        parse_binary(file, bytes, unit)
    }
}

fn parse_binary(
    file: &Path,
    bytes: &[u8],
    unit: LengthUnit,
) -> Result<TriangleMesh, SceneFileError> {
    let err = |offset: usize, p: String| SceneFileError::at(file, 0, p).byte(offset as u64);
    if bytes.len() < HEADER {
        return Err(err(
            bytes.len(),
            format!(
                "binary STL needs an 84-byte header (80 bytes + triangle count), the file has {} bytes",
                bytes.len()
            ),
        ));
    }
    let count = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
    if count > MAX_MESH_TRIANGLES {
        return Err(err(
            80,
            format!(
                "the header declares {count} triangles, more than the limit of {MAX_MESH_TRIANGLES}"
            ),
        ));
    }
    let expected = HEADER + RECORD * count;
    if bytes.len() < expected {
        let whole = (bytes.len() - HEADER) / RECORD;
        return Err(err(
            bytes.len(),
            format!(
                "truncated: {count} triangles need {expected} bytes, the file has {} (triangle {whole} is cut off)",
                bytes.len()
            ),
        )
        .item(whole));
    }
    if bytes.len() > expected {
        return Err(err(
            expected,
            format!(
                "{} bytes after the {count} declared triangles (the size should be {expected})",
                bytes.len() - expected
            ),
        ));
    }
    let mut corners = Vec::with_capacity(3 * count);
    for t in 0..count {
        let rec = HEADER + RECORD * t;
        for v in 0..3 {
            let mut p = [0.0; 3];
            for (c, x) in p.iter_mut().enumerate() {
                let o = rec + 12 + 12 * v + 4 * c;
                let f = f32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]);
                if !f.is_finite() {
                    return Err(err(
                        o,
                        format!("vertex {v} of triangle {t} has a non-finite coordinate {f}"),
                    )
                    .item(t));
                }
                *x = unit.to_metres(f64::from(f));
            }
            corners.push(p);
        }
    }
    let (vertices, indices) = indexed(&corners);
    TriangleMesh::new(vertices, indices).map_err(|p| err(HEADER, p))
}

/// Welds a triangle soup (three corners per triangle) into an indexed mesh.
fn indexed(corners: &[[f64; 3]]) -> (Vec<DVec3>, Vec<[u32; 3]>) {
    let (unique, map) = weld(corners);
    let vertices = unique.iter().map(|p| DVec3::from_array(*p)).collect();
    let indices = map.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    (vertices, indices)
}

#[derive(Clone, Copy, PartialEq, Debug)]
enum Expect {
    Solid,
    FacetOrEnd,
    OuterLoop,
    Vertex(usize),
    EndLoop,
    EndFacet,
    AfterEnd,
}

fn describe(s: Expect) -> &'static str {
    match s {
        Expect::Solid => "`solid [name]`",
        Expect::FacetOrEnd => "`facet normal` or `endsolid`",
        Expect::OuterLoop => "`outer loop`",
        Expect::Vertex(_) => "`vertex x y z` (a facet has three)",
        Expect::EndLoop => "`endloop` after three vertices",
        Expect::EndFacet => "`endfacet`",
        Expect::AfterEnd => "`solid` or the end of the file",
    }
}

fn parse_ascii(
    file: &Path,
    bytes: &[u8],
    unit: LengthUnit,
) -> Result<TriangleMesh, SceneFileError> {
    let lines = text_lines(file, bytes)?;
    let mut state = Expect::Solid;
    let mut corners: Vec<[f64; 3]> = Vec::new();
    let mut first_facet = 0;
    let mut last = 1;
    for (n, line) in lines {
        let mut tokens = line.split_whitespace();
        let Some(word) = tokens.next() else { continue };
        last = n;
        let word = word.to_ascii_lowercase();
        let bad = |expected: &str| {
            SceneFileError::at(
                file,
                n,
                format!("expected {expected}, found `{}`", line.trim()),
            )
        };
        state = match (state, word.as_str()) {
            (Expect::Solid | Expect::AfterEnd, "solid") => Expect::FacetOrEnd,
            (Expect::FacetOrEnd, "facet") => {
                if tokens.next().map(str::to_ascii_lowercase).as_deref() != Some("normal") {
                    return Err(bad("`facet normal nx ny nz`"));
                }
                if corners.len() / 3 >= MAX_MESH_TRIANGLES {
                    return Err(SceneFileError::at(
                        file,
                        n,
                        format!("more than the limit of {MAX_MESH_TRIANGLES} triangles"),
                    ));
                }
                if first_facet == 0 {
                    first_facet = n;
                }
                // The stored normal is not used (it is often wrong); its syntax still is checked.
                for c in 0..3 {
                    let t = tokens
                        .next()
                        .ok_or_else(|| bad("three normal components"))?;
                    if t.parse::<f64>().is_err() {
                        return Err(SceneFileError::at(
                            file,
                            n,
                            format!("normal component {c} `{t}` is not a number"),
                        ));
                    }
                }
                Expect::OuterLoop
            }
            (Expect::FacetOrEnd, "endsolid") => Expect::AfterEnd,
            (Expect::OuterLoop, "outer") => {
                if tokens.next().map(str::to_ascii_lowercase).as_deref() != Some("loop") {
                    return Err(bad("`outer loop`"));
                }
                Expect::Vertex(0)
            }
            (Expect::Vertex(v), "vertex") => {
                let mut p = [0.0; 3];
                for (c, x) in p.iter_mut().enumerate() {
                    let t = tokens
                        .next()
                        .ok_or_else(|| bad("`vertex x y z` with three coordinates"))?;
                    *x = parse_coordinate(file, n, t, &format!("coordinate {c}"), unit)?;
                }
                if tokens.next().is_some() {
                    return Err(bad("`vertex x y z` with three coordinates"));
                }
                corners.push(p);
                if v == 2 {
                    Expect::EndLoop
                } else {
                    Expect::Vertex(v + 1)
                }
            }
            (Expect::EndLoop, "endloop") => Expect::EndFacet,
            (Expect::EndFacet, "endfacet") => Expect::FacetOrEnd,
            (s, _) => return Err(bad(describe(s))),
        };
    }
    if state != Expect::AfterEnd {
        return Err(SceneFileError::at(
            file,
            last,
            format!(
                "the file ends early: expected {} (a solid ends with `endsolid`)",
                describe(state)
            ),
        ));
    }
    let (vertices, indices) = indexed(&corners);
    finish_mesh(file, first_facet.max(1), vertices, indices)
}
