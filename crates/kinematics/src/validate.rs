//! Physical and plausibility checks of a robot description (DESIGN §5).

use crate::error::KinematicsError;
use crate::module::{JointBody, JointKind, Module, RobotDescription};
use glam::{DMat3, DVec3};
use modex_lie::SpatialInertia;

/// Something that looks wrong but may be intended (e.g. a 3 m link).
#[derive(Clone, Debug, PartialEq)]
pub struct Warning {
    /// Dotted path of the key.
    pub key: String,
    /// The value as written.
    pub value: String,
    /// Why it looks wrong.
    pub message: String,
}

/// Longest plausible body length (m); anything longer is most likely millimetres.
pub const MAX_LENGTH: f64 = 10.0;
/// Body lengths above this draw a warning (m).
pub const WARN_LENGTH: f64 = 2.0;
/// Densest plausible body (kg/m³); anything denser is most likely a mass in grams.
pub const MAX_DENSITY: f64 = 1e5;
/// Heaviest plausible body (kg); anything heavier is most likely grams.
pub const MAX_MASS: f64 = 1000.0;

fn invalid(key: String, value: f64, problem: impl Into<String>) -> KinematicsError {
    KinematicsError::InvalidDescription {
        key,
        value: format!("{value:?}"),
        problem: problem.into(),
    }
}

fn finite(key: &str, value: f64) -> Result<(), KinematicsError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(invalid(key.to_string(), value, "must be a finite number"))
    }
}

fn length_check(
    key: String,
    value: f64,
    warnings: &mut Vec<Warning>,
) -> Result<(), KinematicsError> {
    finite(&key, value)?;
    if value < 0.0 {
        return Err(invalid(key, value, "a length must be >= 0 m"));
    }
    if value > MAX_LENGTH {
        return Err(invalid(
            key,
            value,
            format!(
                "lengths are in metres and must be <= {MAX_LENGTH} m; this looks like millimetres (did you mean {:?} m?)",
                value / 1000.0
            ),
        ));
    }
    if value > WARN_LENGTH {
        warnings.push(Warning {
            key,
            value: format!("{value:?}"),
            message: format!("a body longer than {WARN_LENGTH} m is unusual for a module"),
        });
    }
    Ok(())
}

/// Validates a description; returns the warnings it drew, or the first error.
pub fn validate_description(desc: &RobotDescription) -> Result<Vec<Warning>, KinematicsError> {
    let mut warnings = Vec::new();
    if desc.name.trim().is_empty() {
        return Err(KinematicsError::InvalidDescription {
            key: "name".into(),
            value: format!("{:?}", desc.name),
            problem: "the robot needs a non-empty name".into(),
        });
    }
    // The name becomes an XML attribute in the URDF and MJCF exports, and XML 1.0 has no
    // escape for control characters or the noncharacters U+FFFE/U+FFFF.
    if let Some(c) = desc
        .name
        .chars()
        .find(|c| c.is_control() || matches!(c, '\u{fffe}' | '\u{ffff}'))
    {
        return Err(KinematicsError::InvalidDescription {
            key: "name".into(),
            value: format!("{:?}", desc.name),
            problem: format!(
                "a name is printable text; {:?} (U+{:04X}) is a control character no URDF or MJCF file can hold",
                c, c as u32
            ),
        });
    }
    for (i, &g) in desc.gravity.iter().enumerate() {
        finite(&format!("gravity[{i}]"), g)?;
        if g.abs() > 1000.0 {
            return Err(invalid(
                format!("gravity[{i}]"),
                g,
                "gravity is in m/s^2 and must be within [-1000, 1000]",
            ));
        }
    }
    for (i, &x) in desc.base_translation.iter().enumerate() {
        finite(&format!("base.translation[{i}]"), x)?;
    }
    for (i, &x) in desc.base_rpy.iter().enumerate() {
        let key = format!("base.rpy[{i}]");
        finite(&key, x)?;
        if x.abs() > 2.0 * std::f64::consts::PI {
            return Err(invalid(
                key,
                x,
                format!(
                    "angles are in radians and must be within [-2pi, 2pi]; this looks like degrees (did you mean {:?} rad?)",
                    x.to_radians()
                ),
            ));
        }
    }
    if desc.modules.is_empty() {
        return Err(KinematicsError::InvalidDescription {
            key: "modules".into(),
            value: "[]".into(),
            problem: "a robot needs at least one module".into(),
        });
    }
    for (mi, m) in desc.modules.iter().enumerate() {
        let w = m.cross_section();
        let key = format!("modules[{mi}].cross_section");
        finite(&key, w)?;
        if !(w > 0.0) {
            return Err(invalid(key, w, "the cross-section must be > 0 m"));
        }
        if w > 1.0 {
            return Err(invalid(
                key,
                w,
                format!(
                    "the cross-section is in metres and must be <= 1 m; this looks like millimetres (did you mean {:?} m?)",
                    w / 1000.0
                ),
            ));
        }
        for mj in m.joints() {
            validate_joint(
                &format!("modules[{mi}].{}", mj.role),
                mj.role,
                mj.kind,
                mj.body,
                w,
                m,
                &mut warnings,
            )?;
        }
    }
    Ok(warnings)
}

fn validate_joint(
    prefix: &str,
    role: &str,
    kind: JointKind,
    b: &JointBody,
    cross_section: f64,
    module: &Module,
    warnings: &mut Vec<Warning>,
) -> Result<(), KinematicsError> {
    length_check(format!("{prefix}.length"), b.length, warnings)?;
    let key = format!("{prefix}.mass");
    finite(&key, b.mass)?;
    if !(b.mass > 0.0) {
        return Err(invalid(key, b.mass, "a mass must be > 0 kg"));
    }
    if b.mass > MAX_MASS {
        // Grams only when the value in grams would be a plausible mass.
        let hint = if b.mass / 1000.0 <= MAX_MASS {
            format!(
                "; this looks like grams (did you mean {:?} kg?)",
                b.mass / 1000.0
            )
        } else {
            String::new()
        };
        return Err(invalid(
            key,
            b.mass,
            format!("masses are in kg and must be <= {MAX_MASS} kg{hint}"),
        ));
    }
    // A body denser than 1e5 kg/m³ (five times tungsten) was almost surely given in grams;
    // zero-length bodies are taken as a cube of the cross-section.
    let volume = cross_section * cross_section * b.length.max(cross_section);
    let density = b.mass / volume;
    if density > MAX_DENSITY {
        return Err(invalid(
            key,
            b.mass,
            format!(
                "masses are in kg; {:?} kg in a {cross_section:?} m x {cross_section:?} m x {:?} m body is a density of {density:.3e} kg/m^3 (> {MAX_DENSITY:e}): this looks like grams (did you mean {:?} kg?)",
                b.mass,
                b.length,
                b.mass / 1000.0
            ),
        ));
    }
    let key = format!("{prefix}.velocity");
    finite(&key, b.velocity)?;
    if !(b.velocity > 0.0) {
        return Err(invalid(key, b.velocity, "a velocity limit must be > 0"));
    }
    if let Some(e) = b.effort {
        let key = format!("{prefix}.effort");
        finite(&key, e)?;
        if !(e > 0.0) {
            return Err(invalid(
                key,
                e,
                "an effort limit must be > 0 (omit it when not modelled)",
            ));
        }
    }
    match (b.lower, b.upper) {
        (None, None) => {
            if kind == JointKind::Prismatic {
                return Err(KinematicsError::InvalidDescription {
                    key: format!("{prefix}.lower"),
                    value: "(missing)".into(),
                    problem: "a prismatic joint needs lower and upper limits".into(),
                });
            }
            if !(matches!(module, Module::Extendable3(_)) && role == "roll") {
                return Err(KinematicsError::InvalidDescription {
                    key: format!("{prefix}.lower"),
                    value: "(missing)".into(),
                    problem: format!(
                        "only the roll joint of an extendable3 module may be continuous; give lower and upper for this {} joint",
                        module.type_name()
                    ),
                });
            }
        }
        (Some(_), None) | (None, Some(_)) => {
            return Err(KinematicsError::InvalidDescription {
                key: format!(
                    "{prefix}.{}",
                    if b.lower.is_none() { "lower" } else { "upper" }
                ),
                value: "(missing)".into(),
                problem: "give both lower and upper limits, or neither for a continuous roll"
                    .into(),
            });
        }
        (Some(lo), Some(hi)) => {
            finite(&format!("{prefix}.lower"), lo)?;
            finite(&format!("{prefix}.upper"), hi)?;
            if !(lo < hi) {
                return Err(invalid(
                    format!("{prefix}.lower"),
                    lo,
                    format!("the lower limit must be < the upper limit {hi:?}"),
                ));
            }
            if kind == JointKind::Revolute {
                let bound = 2.0 * std::f64::consts::PI;
                for (name, v) in [("lower", lo), ("upper", hi)] {
                    if v.abs() > bound {
                        return Err(invalid(
                            format!("{prefix}.{name}"),
                            v,
                            format!(
                                "revolute limits are in radians and must be within [-2pi, 2pi]; this looks like degrees (did you mean {:?} rad?)",
                                v.to_radians()
                            ),
                        ));
                    }
                }
            } else if hi - lo > MAX_LENGTH {
                return Err(invalid(
                    format!("{prefix}.upper"),
                    hi,
                    "prismatic limits are in metres; a stroke over 10 m looks like millimetres",
                ));
            }
        }
    }
    if let Some(c) = b.com {
        for (i, &x) in c.iter().enumerate() {
            finite(&format!("{prefix}.com[{i}]"), x)?;
        }
        let reach = b.length + cross_section;
        if DVec3::from_array(c).length() > reach {
            warnings.push(Warning {
                key: format!("{prefix}.com"),
                value: format!("{c:?}"),
                message: format!("the centre of mass lies farther than {reach:?} m from the joint, outside the body"),
            });
        }
    }
    if let Some(t) = b.inertia {
        let inertia = DMat3::from_cols(
            DVec3::new(t.ixx, t.ixy, t.ixz),
            DVec3::new(t.ixy, t.iyy, t.iyz),
            DVec3::new(t.ixz, t.iyz, t.izz),
        );
        for (name, v) in [
            ("ixx", t.ixx),
            ("iyy", t.iyy),
            ("izz", t.izz),
            ("ixy", t.ixy),
            ("ixz", t.ixz),
            ("iyz", t.iyz),
        ] {
            finite(&format!("{prefix}.inertia.{name}"), v)?;
        }
        SpatialInertia::new(b.mass, DVec3::ZERO, inertia).map_err(|e| {
            KinematicsError::InvalidDescription {
                key: format!("{prefix}.inertia"),
                value: format!(
                    "[ixx, iyy, izz, ixy, ixz, iyz] = [{:?}, {:?}, {:?}, {:?}, {:?}, {:?}]",
                    t.ixx, t.iyy, t.izz, t.ixy, t.ixz, t.iyz
                ),
                problem: e.to_string(),
            }
        })?;
    }
    Ok(())
}
