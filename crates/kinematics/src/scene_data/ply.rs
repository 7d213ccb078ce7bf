//! PLY point clouds through `ply-rs-bw`: its header parser (with line numbers) and its element
//! decoders; the element loop is ours so every error names the line (ascii) or the element
//! index and byte offset (binary).

use super::{LengthUnit, MAX_CLOUD_POINTS, PointCloud, SceneFileError};
use glam::DVec3;
use ply_rs_bw::parser::{Parser, Reader};
use ply_rs_bw::ply::{ElementDef, Encoding, PropertyAccess, PropertyType, ScalarType};
use std::path::Path;

/// One vertex's coordinates; NaN until set, so a missing value cannot pass as 0.
struct PlyPoint([f64; 3]);

impl PropertyAccess for PlyPoint {
    fn new() -> Self {
        Self([f64::NAN; 3])
    }
    fn set_float(&mut self, name: &str, value: f32) -> ply_rs_bw::ply::PropertyAccessResult {
        self.set_double(name, f64::from(value))
    }
    fn set_double(&mut self, name: &str, value: f64) -> ply_rs_bw::ply::PropertyAccessResult {
        let slot = match name {
            "x" => 0,
            "y" => 1,
            "z" => 2,
            _ => return ply_rs_bw::ply::PropertyAccessResult::Ignored,
        };
        self.0[slot] = value;
        ply_rs_bw::ply::PropertyAccessResult::Set
    }
}

/// An element whose values are not needed (faces, colours of other elements).
struct Skip;

impl PropertyAccess for Skip {
    fn new() -> Self {
        Self
    }
}

/// The 1-based line of the header line starting with `prefix`, or of `end_header`.
fn header_line(header: &str, prefix: &str) -> usize {
    header
        .lines()
        .position(|l| l.trim_start().starts_with(prefix))
        .map_or(1, |i| i + 1)
}

/// Parses a PLY file: the `vertex` element's `x`, `y`, `z` (float or double) in any encoding.
pub(super) fn parse(
    file: &Path,
    bytes: &[u8],
    unit: LengthUnit,
) -> Result<PointCloud, SceneFileError> {
    if bytes.is_empty() {
        return Err(SceneFileError::at(file, 1, "the file is empty"));
    }
    let mut reader = Reader::new(bytes);
    let header = Parser::<Skip>::new()
        .read_header(&mut reader)
        .map_err(|e| {
            let line = e.line().unwrap_or(reader_line_guess(bytes)).max(1);
            SceneFileError::at(
                file,
                line,
                format!("PLY header: {}", first_line(&e.to_string())),
            )
        })?;
    let body = *reader.get_ref();
    let header_len = bytes.len() - body.len();
    let header_text = String::from_utf8_lossy(&bytes[..header_len]);
    let header_lines = header_text.lines().count();
    let vertex_line = header_line(&header_text, "element vertex");
    let Some(vertex) = header.elements.get("vertex") else {
        return Err(SceneFileError::at(
            file,
            header_lines,
            "the header declares no `element vertex`",
        ));
    };
    for axis in ["x", "y", "z"] {
        match vertex.properties.get(axis).map(|p| &p.data_type) {
            Some(PropertyType::Scalar(ScalarType::Float | ScalarType::Double)) => {}
            Some(t) => {
                return Err(SceneFileError::at(
                    file,
                    property_line(&header_text, axis),
                    format!("vertex property `{axis}` is {t:?}; float or double is required"),
                ));
            }
            None => {
                return Err(SceneFileError::at(
                    file,
                    vertex_line,
                    format!("the vertex element has no `{axis}` property"),
                ));
            }
        }
    }
    if vertex.count > MAX_CLOUD_POINTS {
        return Err(SceneFileError::at(
            file,
            vertex_line,
            format!(
                "{} vertices is more than the limit of {MAX_CLOUD_POINTS}",
                vertex.count
            ),
        ));
    }
    if vertex.count == 0 {
        return Err(SceneFileError::at(
            file,
            vertex_line,
            "the vertex element is empty",
        ));
    }
    let mut body_reader = Body {
        file,
        body,
        pos: 0,
        header_len,
        line: header_lines,
        encoding: header.encoding,
    };
    let skip = Parser::<Skip>::new();
    let points_parser = Parser::<PlyPoint>::new();
    let mut points = Vec::with_capacity(vertex.count.min(1 << 16));
    for (name, def) in &header.elements {
        if name == "vertex" {
            for i in 0..def.count {
                let PlyPoint(p) = body_reader.element(&points_parser, def, i)?;
                if let Some(c) = p.iter().position(|x| !x.is_finite()) {
                    return Err(body_reader.error(
                        i,
                        format!(
                            "vertex {i}: coordinate `{}` = {} is not finite",
                            ["x", "y", "z"][c],
                            p[c]
                        ),
                    ));
                }
                points.push(DVec3::from_array(p.map(|x| unit.to_metres(x))));
            }
            break;
        }
        if def.count > MAX_CLOUD_POINTS {
            return Err(SceneFileError::at(
                file,
                header_line(&header_text, &format!("element {name}")),
                format!(
                    "element `{name}` has {} items, more than the limit of {MAX_CLOUD_POINTS}",
                    def.count
                ),
            ));
        }
        for i in 0..def.count {
            body_reader.element(&skip, def, i)?;
        }
    }
    PointCloud::new(points).map_err(|p| SceneFileError::at(file, vertex_line, p))
}

/// The payload after the header, read one element at a time with its location.
struct Body<'a> {
    file: &'a Path,
    body: &'a [u8],
    pos: usize,
    header_len: usize,
    /// Lines consumed so far (ascii).
    line: usize,
    encoding: Encoding,
}

impl Body<'_> {
    fn error(&self, item: usize, problem: String) -> SceneFileError {
        match self.encoding {
            Encoding::Ascii => SceneFileError::at(self.file, self.line, problem).item(item),
            _ => SceneFileError::at(self.file, 0, problem)
                .item(item)
                .byte((self.header_len + self.pos) as u64),
        }
    }

    fn element<E: PropertyAccess>(
        &mut self,
        parser: &Parser<E>,
        def: &ElementDef,
        i: usize,
    ) -> Result<E, SceneFileError> {
        let what = |e: &dyn std::fmt::Display| {
            format!("element `{}` {i}: {}", def.name, first_line(&e.to_string()))
        };
        match self.encoding {
            Encoding::Ascii => {
                let rest = &self.body[self.pos..];
                if rest.is_empty() {
                    self.line += 1;
                    return Err(self.error(
                        i,
                        format!(
                            "the file ends before element `{}` {i} (of {})",
                            def.name, def.count
                        ),
                    ));
                }
                let end = rest
                    .iter()
                    .position(|&b| b == b'\n')
                    .map_or(rest.len(), |k| k + 1);
                self.line += 1;
                let text = std::str::from_utf8(&rest[..end])
                    .map_err(|_| self.error(i, "the line is not UTF-8 text".into()))?;
                let text = text.trim_end_matches(['\n', '\r']);
                let element = parser
                    .read_ascii_element(text, def)
                    .map_err(|e| self.error(i, what(&e)))?;
                self.pos += end;
                Ok(element)
            }
            Encoding::BinaryLittleEndian | Encoding::BinaryBigEndian => {
                let mut cursor = &self.body[self.pos..];
                let before = cursor.len();
                let element = if self.encoding == Encoding::BinaryLittleEndian {
                    parser.read_little_endian_element(&mut cursor, def)
                } else {
                    parser.read_big_endian_element(&mut cursor, def)
                }
                .map_err(|e| self.error(i, what(&e)))?;
                self.pos += before - cursor.len();
                Ok(element)
            }
        }
    }
}

/// The 1-based line of the first `property … name` after `element vertex`.
fn property_line(header: &str, name: &str) -> usize {
    let start = header_line(header, "element vertex");
    header
        .lines()
        .enumerate()
        .skip(start)
        .find(|(_, l)| {
            l.trim_start().starts_with("property") && l.split_whitespace().last() == Some(name)
        })
        .map_or(start, |(i, _)| i + 1)
}

/// The crate's message on one line, without its own `Line N:` prefix (the error has the line).
fn first_line(s: &str) -> String {
    let joined = s
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join("; ");
    match joined.split_once(": ") {
        Some((head, rest)) if head.starts_with("Line ") => rest.to_string(),
        _ => joined,
    }
}

/// Where a header without a line number failed: its last line.
fn reader_line_guess(bytes: &[u8]) -> usize {
    let head = &bytes[..bytes.len().min(64 * 1024)];
    head.split(|&b| b == b'\n').count()
}
