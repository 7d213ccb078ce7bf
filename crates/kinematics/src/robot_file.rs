//! Robot files: TOML descriptions of modular robots, parsed strictly (unknown keys are errors)
//! and validated physically, with errors that name the file, line, key, value and allowed range.
//!
//! ```toml
//! name = "dissertation-7dof"
//! gravity = [0.0, 0.0, -9.81]          # m/s², world frame (optional, this default)
//!
//! [base]                               # optional: pose of the base frame in the world
//! translation = [0.0, 0.0, 0.0]        # m
//! rpy = [0.0, 0.0, 0.0]                # rad, R = Rz(yaw) Ry(pitch) Rx(roll)
//!
//! [[modules]]
//! type = "extendable3"                 # extendable3 | serpentine2 | rigid1 | end_effector
//! cross_section = 0.04                 # m (square); capsule radius = cross_section / 2
//! repeat = 1                           # optional: this module N times in a row
//! extension = { length = 0.09, mass = 0.35, lower = 0.0, upper = 0.03, velocity = 0.03 }
//! roll = { length = 0.09, mass = 0.30, velocity = 1.5707963267948966 }   # no limits: continuous
//! pitch = { length = 0.03, mass = 0.15, lower = -0.7853981633974483, upper = 0.7853981633974483, velocity = 1.5707963267948966 }
//! ```
//!
//! Each joint table takes `length` (m, to the next joint), `mass` (kg), `lower`/`upper` (m or
//! rad), `velocity` (m/s or rad/s), and optionally `effort`, `com = [x, y, z]` (m, joint frame;
//! default (0, 0, length/2)) and `inertia = { ixx, iyy, izz, ixy, ixz, iyz }` (kg·m² about the
//! CoM; default a uniform cuboid of the cross-section). `serpentine2` has `pitch` and `yaw`,
//! `rigid1` has `axis` ("x" | "y" | "z") and `joint`, `end_effector` has `joint`.

pub use crate::error::RobotFileError;
use crate::error::{KinematicsError, line_column};
use crate::module::{
    Axis, EndEffector, Extendable3, InertiaTensor, JointBody, Module, Rigid1, RobotDescription,
    Serpentine2,
};
use crate::validate::validate_description;
use serde::Deserialize;
use std::collections::HashMap;
use std::fmt::Write as _;
use std::ops::Range;
use std::path::Path;
use toml::Spanned;

/// A warning about a plausible-but-suspicious value, located in the file.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotFileWarning {
    /// The file.
    pub file: String,
    /// 1-based line.
    pub line: usize,
    /// Dotted key path.
    pub key: String,
    /// The value.
    pub value: String,
    /// Why it looks wrong.
    pub message: String,
}

impl std::fmt::Display for RobotFileWarning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "warning: {}:{}: `{}` = {}: {}",
            self.file, self.line, self.key, self.value, self.message
        )
    }
}

/// A parsed and validated robot file.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadedRobot {
    /// The description (modules with `repeat` expanded).
    pub description: RobotDescription,
    /// Warnings about suspicious values.
    pub warnings: Vec<RobotFileWarning>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileRobot {
    name: Spanned<String>,
    gravity: Option<Spanned<[f64; 3]>>,
    base: Option<Spanned<FileBase>>,
    modules: Spanned<Vec<Spanned<FileModule>>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileBase {
    translation: Option<Spanned<[f64; 3]>>,
    rpy: Option<Spanned<[f64; 3]>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileModule {
    #[serde(rename = "type")]
    kind: Spanned<String>,
    cross_section: Option<Spanned<f64>>,
    repeat: Option<Spanned<i64>>,
    axis: Option<Spanned<String>>,
    extension: Option<Spanned<FileJoint>>,
    roll: Option<Spanned<FileJoint>>,
    pitch: Option<Spanned<FileJoint>>,
    yaw: Option<Spanned<FileJoint>>,
    joint: Option<Spanned<FileJoint>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileJoint {
    length: Spanned<f64>,
    mass: Spanned<f64>,
    lower: Option<Spanned<f64>>,
    upper: Option<Spanned<f64>>,
    velocity: Spanned<f64>,
    effort: Option<Spanned<f64>>,
    com: Option<Spanned<[f64; 3]>>,
    inertia: Option<Spanned<FileInertia>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileInertia {
    ixx: f64,
    iyy: f64,
    izz: f64,
    #[serde(default)]
    ixy: f64,
    #[serde(default)]
    ixz: f64,
    #[serde(default)]
    iyz: f64,
}

struct Ctx<'a> {
    file: &'a str,
    text: &'a str,
    spans: HashMap<String, Range<usize>>,
}

impl Ctx<'_> {
    fn error(
        &self,
        span: Range<usize>,
        key: impl Into<String>,
        value: impl Into<String>,
        problem: impl Into<String>,
    ) -> Box<RobotFileError> {
        RobotFileError::at(self.file, self.text, &span, key, value, problem)
    }

    /// The span recorded for `key`, or for its longest recorded prefix.
    fn span_of(&self, key: &str) -> Range<usize> {
        let mut k = key;
        loop {
            if let Some(s) = self.spans.get(k) {
                return s.clone();
            }
            match k.rfind(['.', '[']) {
                Some(i) => k = &k[..i],
                None => return 0..0,
            }
        }
    }

    fn record<T>(&mut self, key: &str, s: &Spanned<T>) {
        self.spans.insert(key.to_string(), s.span());
    }
}

fn joint_body(ctx: &mut Ctx, key: &str, j: &Spanned<FileJoint>) -> JointBody {
    ctx.record(key, j);
    let f = j.get_ref();
    ctx.record(&format!("{key}.length"), &f.length);
    ctx.record(&format!("{key}.mass"), &f.mass);
    ctx.record(&format!("{key}.velocity"), &f.velocity);
    for (name, v) in [
        ("lower", &f.lower),
        ("upper", &f.upper),
        ("effort", &f.effort),
    ] {
        if let Some(v) = v {
            ctx.record(&format!("{key}.{name}"), v);
        }
    }
    if let Some(c) = &f.com {
        ctx.record(&format!("{key}.com"), c);
    }
    if let Some(i) = &f.inertia {
        ctx.record(&format!("{key}.inertia"), i);
    }
    JointBody {
        length: *f.length.get_ref(),
        mass: *f.mass.get_ref(),
        lower: f.lower.as_ref().map(|v| *v.get_ref()),
        upper: f.upper.as_ref().map(|v| *v.get_ref()),
        velocity: *f.velocity.get_ref(),
        effort: f.effort.as_ref().map(|v| *v.get_ref()),
        com: f.com.as_ref().map(|v| *v.get_ref()),
        inertia: f.inertia.as_ref().map(|i| {
            let i = i.get_ref();
            InertiaTensor {
                ixx: i.ixx,
                iyy: i.iyy,
                izz: i.izz,
                ixy: i.ixy,
                ixz: i.ixz,
                iyz: i.iyz,
            }
        }),
    }
}

const TYPES: &str = "extendable3, serpentine2, rigid1, end_effector";

fn module(
    ctx: &mut Ctx,
    mi: usize,
    sm: &Spanned<FileModule>,
) -> Result<Module, Box<RobotFileError>> {
    let m = sm.get_ref();
    let key = format!("modules[{mi}]");
    ctx.record(&key, sm);
    let kind = m.kind.get_ref().as_str();
    let allowed: &[&str] = match kind {
        "extendable3" => &["extension", "roll", "pitch"],
        "serpentine2" => &["pitch", "yaw"],
        "rigid1" => &["axis", "joint"],
        "end_effector" => &["joint"],
        _ => {
            return Err(ctx.error(
                m.kind.span(),
                format!("{key}.type"),
                format!("{kind:?}"),
                format!("unknown module type; allowed: {TYPES}"),
            ));
        }
    };
    let present: [(&str, Option<Range<usize>>); 6] = [
        ("axis", m.axis.as_ref().map(Spanned::span)),
        ("extension", m.extension.as_ref().map(Spanned::span)),
        ("roll", m.roll.as_ref().map(Spanned::span)),
        ("pitch", m.pitch.as_ref().map(Spanned::span)),
        ("yaw", m.yaw.as_ref().map(Spanned::span)),
        ("joint", m.joint.as_ref().map(Spanned::span)),
    ];
    for (name, span) in &present {
        if let Some(span) = span
            && !allowed.contains(name)
        {
            {
                return Err(ctx.error(
                    span.clone(),
                    format!("{key}.{name}"),
                    "",
                    format!("`{name}` is not a key of a {kind} module; its keys are type, cross_section, repeat, {}", allowed.join(", ")),
                ));
            }
        }
    }
    for name in allowed {
        if present.iter().any(|(n, s)| n == name && s.is_none()) {
            return Err(ctx.error(
                sm.span(),
                format!("{key}.{name}"),
                "",
                format!("a {kind} module needs `{name}`"),
            ));
        }
    }
    let cross_section = match &m.cross_section {
        Some(c) => {
            ctx.record(&format!("{key}.cross_section"), c);
            *c.get_ref()
        }
        None => {
            return Err(ctx.error(
                sm.span(),
                format!("{key}.cross_section"),
                "",
                format!("a {kind} module needs `cross_section` (m)"),
            ));
        }
    };
    let jb = |ctx: &mut Ctx, name: &str, j: &Option<Spanned<FileJoint>>| {
        let j = j.as_ref().expect("presence checked above");
        joint_body(ctx, &format!("{key}.{name}"), j)
    };
    Ok(match kind {
        "extendable3" => Module::Extendable3(Extendable3 {
            cross_section,
            extension: jb(ctx, "extension", &m.extension),
            roll: jb(ctx, "roll", &m.roll),
            pitch: jb(ctx, "pitch", &m.pitch),
        }),
        "serpentine2" => Module::Serpentine2(Serpentine2 {
            cross_section,
            pitch: jb(ctx, "pitch", &m.pitch),
            yaw: jb(ctx, "yaw", &m.yaw),
        }),
        "rigid1" => {
            let a = m.axis.as_ref().expect("presence checked above");
            let axis = match a.get_ref().as_str() {
                "x" => Axis::X,
                "y" => Axis::Y,
                "z" => Axis::Z,
                other => {
                    return Err(ctx.error(
                        a.span(),
                        format!("{key}.axis"),
                        format!("{other:?}"),
                        "the axis must be \"x\", \"y\" or \"z\"",
                    ));
                }
            };
            Module::Rigid1(Rigid1 {
                cross_section,
                axis,
                joint: jb(ctx, "joint", &m.joint),
            })
        }
        _ => Module::EndEffector(EndEffector {
            cross_section,
            joint: jb(ctx, "joint", &m.joint),
        }),
    })
}

/// Parses and validates robot-file text; `file` names it in messages.
pub fn parse_robot_str(text: &str, file: &str) -> Result<LoadedRobot, Box<RobotFileError>> {
    let mut ctx = Ctx {
        file,
        text,
        spans: HashMap::new(),
    };
    let raw: FileRobot = crate::error::SourceText { file, text }.parse_toml()?;
    ctx.record("name", &raw.name);
    let gravity = match &raw.gravity {
        Some(g) => {
            ctx.record("gravity", g);
            *g.get_ref()
        }
        None => [0.0, 0.0, -9.81],
    };
    let (mut base_translation, mut base_rpy) = ([0.0; 3], [0.0; 3]);
    if let Some(b) = &raw.base {
        ctx.record("base", b);
        if let Some(t) = &b.get_ref().translation {
            ctx.record("base.translation", t);
            base_translation = *t.get_ref();
        }
        if let Some(r) = &b.get_ref().rpy {
            ctx.record("base.rpy", r);
            base_rpy = *r.get_ref();
        }
    }
    ctx.record("modules", &raw.modules);
    let mut modules = Vec::new();
    let mut repeats = Vec::new();
    for (mi, m) in raw.modules.get_ref().iter().enumerate() {
        modules.push(module(&mut ctx, mi, m)?);
        let r = match &m.get_ref().repeat {
            Some(r) => {
                let v = *r.get_ref();
                if !(1..=10_000).contains(&v) {
                    return Err(ctx.error(
                        r.span(),
                        format!("modules[{mi}].repeat"),
                        v.to_string(),
                        "repeat must be an integer in [1, 10000]",
                    ));
                }
                v as usize
            }
            None => 1,
        };
        repeats.push(r);
    }
    let mut description = RobotDescription {
        name: raw.name.get_ref().clone(),
        base_translation,
        base_rpy,
        gravity,
        modules,
    };
    let warnings = validate_description(&description).map_err(|e| match e {
        KinematicsError::InvalidDescription {
            key,
            value,
            problem,
        } => {
            let span = ctx.span_of(&key);
            ctx.error(span, key, value, problem)
        }
        other => ctx.error(0..0, "", "", other.to_string()),
    })?;
    let warnings = warnings
        .into_iter()
        .map(|w| {
            let (line, _) = line_column(ctx.text, ctx.span_of(&w.key).start);
            RobotFileWarning {
                file: file.into(),
                line,
                key: w.key,
                value: w.value,
                message: w.message,
            }
        })
        .collect();
    description.modules = description
        .modules
        .into_iter()
        .zip(repeats)
        .flat_map(|(m, r)| std::iter::repeat_n(m, r))
        .collect();
    Ok(LoadedRobot {
        description,
        warnings,
    })
}

/// Reads, parses and validates a robot file.
pub fn load_robot_file(path: &Path) -> Result<LoadedRobot, KinematicsError> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| {
        Box::new(RobotFileError {
            file: name.clone(),
            line: 0,
            column: 0,
            key: String::new(),
            value: String::new(),
            problem: format!("cannot read the file: {e}"),
        })
    })?;
    Ok(parse_robot_str(&text, &name)?)
}

/// A robot by name: `hyper-N` (N Extendable3 modules and the end effector, built in code) or
/// the robot file `<robots_dir>/<name>.toml`.
pub fn named_robot(name: &str, robots_dir: &Path) -> Result<RobotDescription, KinematicsError> {
    if let Some(n) = name.strip_prefix("hyper-") {
        return match n.parse::<usize>() {
            Ok(n) if (1..=10_000).contains(&n) => Ok(crate::module::defaults::hyper_chain(n)),
            _ => Err(KinematicsError::InvalidDescription {
                key: "robot".into(),
                value: format!("{name:?}"),
                problem: "hyper-N needs a whole number of modules N in [1, 10000], e.g. hyper-10"
                    .into(),
            }),
        };
    }
    Ok(load_robot_file(&robots_dir.join(format!("{name}.toml")))?.description)
}

fn write_joint(out: &mut String, name: &str, b: &JointBody) {
    let _ = write!(
        out,
        "{name} = {{ length = {:?}, mass = {:?}",
        b.length, b.mass
    );
    if let (Some(lo), Some(hi)) = (b.lower, b.upper) {
        let _ = write!(out, ", lower = {lo:?}, upper = {hi:?}");
    }
    let _ = write!(out, ", velocity = {:?}", b.velocity);
    if let Some(e) = b.effort {
        let _ = write!(out, ", effort = {e:?}");
    }
    if let Some(c) = b.com {
        let _ = write!(out, ", com = [{:?}, {:?}, {:?}]", c[0], c[1], c[2]);
    }
    if let Some(i) = b.inertia {
        let _ = write!(
            out,
            ", inertia = {{ ixx = {:?}, iyy = {:?}, izz = {:?}, ixy = {:?}, ixz = {:?}, iyz = {:?} }}",
            i.ixx, i.iyy, i.izz, i.ixy, i.ixz, i.iyz
        );
    }
    out.push_str(" }\n");
}

/// Writes a description as robot-file TOML (full float precision; parses back identically).
#[must_use]
pub fn to_robot_toml(desc: &RobotDescription) -> String {
    let mut out = String::new();
    let f3 = |a: [f64; 3]| format!("[{:?}, {:?}, {:?}]", a[0], a[1], a[2]);
    let _ = writeln!(out, "name = {:?}", desc.name);
    let _ = writeln!(out, "gravity = {}", f3(desc.gravity));
    let _ = writeln!(
        out,
        "\n[base]\ntranslation = {}\nrpy = {}",
        f3(desc.base_translation),
        f3(desc.base_rpy)
    );
    for m in &desc.modules {
        let _ = writeln!(
            out,
            "\n[[modules]]\ntype = \"{}\"\ncross_section = {:?}",
            m.type_name(),
            m.cross_section()
        );
        if let Module::Rigid1(r) = m {
            let _ = writeln!(out, "axis = \"{}\"", r.axis.name());
        }
        for j in m.joints() {
            write_joint(&mut out, j.role, j.body);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::module::defaults;

    #[test]
    fn written_files_parse_back_identically() {
        let d = defaults::dissertation_7dof();
        let text = to_robot_toml(&d);
        let back = parse_robot_str(&text, "mem").expect("valid");
        assert_eq!(back.description, d);
        assert!(back.warnings.is_empty());
    }

    #[test]
    fn errors_point_at_the_line() {
        let d = defaults::dissertation_7dof();
        let text = to_robot_toml(&d).replace("mass = 0.15", "mass = -0.15");
        let e = parse_robot_str(&text, "x.toml").unwrap_err();
        assert_eq!(e.key, "modules[0].pitch.mass");
        assert_eq!(
            text.lines().nth(e.line - 1).map(|l| l.starts_with("pitch")),
            Some(true),
            "{e}"
        );
        assert!(e.to_string().contains("-0.15"), "{e}");
    }
}
