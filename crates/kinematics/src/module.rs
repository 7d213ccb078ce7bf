//! Modules: the building blocks a modular robot is described with.
//!
//! Every module is a short chain of one-degree-of-freedom joints, each carrying one rigid body.
//! At the home configuration every joint frame is parallel to the base frame and the chain runs
//! straight along +z; a body's length is the distance from its joint to the next joint (or to
//! the tool tip for the last body).

use serde::{Deserialize, Serialize};

/// A joint axis aligned with the axes of its joint frame (all module joints are).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    /// The frame's x axis (the end-effector joint, the serpentine yaw).
    X,
    /// The frame's y axis (pitch).
    Y,
    /// The frame's z axis, along the link (extension, roll).
    Z,
}

impl Axis {
    /// The unit vector of this axis.
    #[must_use]
    pub fn unit(self) -> glam::DVec3 {
        match self {
            Axis::X => glam::DVec3::X,
            Axis::Y => glam::DVec3::Y,
            Axis::Z => glam::DVec3::Z,
        }
    }

    /// The lowercase name used in robot files (`"x"`, `"y"`, `"z"`).
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            Axis::X => "x",
            Axis::Y => "y",
            Axis::Z => "z",
        }
    }
}

/// Rotational inertia about the body's centre of mass, in its joint frame's axes (kg·m²).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct InertiaTensor {
    /// I_xx.
    pub ixx: f64,
    /// I_yy.
    pub iyy: f64,
    /// I_zz.
    pub izz: f64,
    /// I_xy.
    pub ixy: f64,
    /// I_xz.
    pub ixz: f64,
    /// I_yz.
    pub iyz: f64,
}

/// One joint of a module and the rigid body it moves.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct JointBody {
    /// Distance from this joint's frame origin to the next joint (or the tool tip), along z (m).
    pub length: f64,
    /// Mass of the body (kg).
    pub mass: f64,
    /// Lower position limit (m or rad); `None` with `upper = None` means a continuous joint.
    pub lower: Option<f64>,
    /// Upper position limit (m or rad).
    pub upper: Option<f64>,
    /// Velocity limit (m/s or rad/s), > 0.
    pub velocity: f64,
    /// Effort limit (N or N·m); `None`: not modelled (the dissertation gives none).
    pub effort: Option<f64>,
    /// Rotational inertia about the CoM; `None`: a uniform cuboid of the module's cross-section.
    pub inertia: Option<InertiaTensor>,
    /// Centre of mass in the joint frame (m); `None`: (0, 0, length/2).
    pub com: Option<[f64; 3]>,
}

/// The dissertation's 3-DOF module: extension (prismatic along z), roll (revolute about z,
/// continuous), pitch (revolute about y at the module's distal end).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Extendable3 {
    /// Side of the square cross-section (m); also sets the collision capsule radius (w/2).
    pub cross_section: f64,
    /// Extension joint and the carriage it moves.
    pub extension: JointBody,
    /// Roll joint and the roll section up to the pitch axis.
    pub roll: JointBody,
    /// Pitch joint and the distal body (bevel output) it moves.
    pub pitch: JointBody,
}

/// A JPL-serpentine-type 2-DOF link: a universal joint (pitch about y, then yaw about x at the
/// same point) followed by a rigid link.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Serpentine2 {
    /// Side of the square cross-section (m).
    pub cross_section: f64,
    /// Pitch joint and the universal-joint cross (usually of length 0).
    pub pitch: JointBody,
    /// Yaw joint and the rigid link it carries.
    pub yaw: JointBody,
}

/// A classic 1-DOF link: one revolute joint about `axis` and a rigid link.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Rigid1 {
    /// Side of the square cross-section (m).
    pub cross_section: f64,
    /// The joint axis in the joint frame.
    pub axis: Axis,
    /// The joint and the link.
    pub joint: JointBody,
}

/// The 1-DOF end effector: revolute about x (SPEC §1.5), then the tool up to the tip.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EndEffector {
    /// Side of the square cross-section (m).
    pub cross_section: f64,
    /// The joint and the tool body.
    pub joint: JointBody,
}

/// One module of a modular robot.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Module {
    /// Extension · roll · pitch (the dissertation's link).
    Extendable3(Extendable3),
    /// Pitch · yaw universal joint and a rigid link (the comparison robot).
    Serpentine2(Serpentine2),
    /// One revolute joint and a rigid link.
    Rigid1(Rigid1),
    /// The end-effector joint and the tool.
    EndEffector(EndEffector),
}

/// What kind of joint moves a body.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum JointKind {
    /// Rotation about the axis (q in rad).
    Revolute,
    /// Translation along the axis (q in m).
    Prismatic,
}

/// One joint of a module as the builder sees it: kind, axis, role name and its body.
#[derive(Clone, Copy, Debug)]
pub struct ModuleJoint<'a> {
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Axis in the joint frame.
    pub axis: Axis,
    /// Role of the joint inside the module (`"extension"`, `"roll"`, `"pitch"`, `"yaw"`, `"joint"`).
    pub role: &'static str,
    /// The joint's limits and body.
    pub body: &'a JointBody,
}

impl Module {
    /// The module's type name as written in robot files.
    #[must_use]
    pub fn type_name(&self) -> &'static str {
        match self {
            Module::Extendable3(_) => "extendable3",
            Module::Serpentine2(_) => "serpentine2",
            Module::Rigid1(_) => "rigid1",
            Module::EndEffector(_) => "end_effector",
        }
    }

    /// Side of the square cross-section (m).
    #[must_use]
    pub fn cross_section(&self) -> f64 {
        match self {
            Module::Extendable3(m) => m.cross_section,
            Module::Serpentine2(m) => m.cross_section,
            Module::Rigid1(m) => m.cross_section,
            Module::EndEffector(m) => m.cross_section,
        }
    }

    /// The module's joints, proximal to distal.
    #[must_use]
    pub fn joints(&self) -> Vec<ModuleJoint<'_>> {
        use JointKind::{Prismatic, Revolute};
        let j = |kind, axis, role, body| ModuleJoint {
            kind,
            axis,
            role,
            body,
        };
        match self {
            Module::Extendable3(m) => vec![
                j(Prismatic, Axis::Z, "extension", &m.extension),
                j(Revolute, Axis::Z, "roll", &m.roll),
                j(Revolute, Axis::Y, "pitch", &m.pitch),
            ],
            Module::Serpentine2(m) => {
                vec![
                    j(Revolute, Axis::Y, "pitch", &m.pitch),
                    j(Revolute, Axis::X, "yaw", &m.yaw),
                ]
            }
            Module::Rigid1(m) => vec![j(Revolute, m.axis, "joint", &m.joint)],
            Module::EndEffector(m) => vec![j(Revolute, Axis::X, "joint", &m.joint)],
        }
    }
}

/// A whole robot as described in a robot file, before it is built into a [`crate::Model`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RobotDescription {
    /// The robot's name (used for exported files).
    pub name: String,
    /// Pose of the base (space) frame in the world: translation (m).
    pub base_translation: [f64; 3],
    /// Pose of the base frame in the world: fixed-axis roll, pitch, yaw (rad), R = Rz Ry Rx.
    pub base_rpy: [f64; 3],
    /// Gravity acceleration in the world frame (m/s²).
    pub gravity: [f64; 3],
    /// The modules, base to tip.
    pub modules: Vec<Module>,
}

/// Defaults of SPEC §1.4: the dissertation's link parameters.
pub mod defaults {
    use super::*;
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

    /// Square cross-section of every default module (m).
    pub const CROSS_SECTION: f64 = 0.04;
    /// Extension stroke (m): 180 → 210 mm links.
    pub const STROKE: f64 = 0.030;
    /// Joint-velocity limit of the prismatic joints (m/s).
    pub const EXTENSION_VELOCITY: f64 = 0.030;
    /// Joint-velocity limit of the revolute joints (rad/s).
    pub const REVOLUTE_VELOCITY: f64 = FRAC_PI_2;

    fn body(
        length: f64,
        mass: f64,
        lower: Option<f64>,
        upper: Option<f64>,
        velocity: f64,
    ) -> JointBody {
        JointBody {
            length,
            mass,
            lower,
            upper,
            velocity,
            effort: None,
            inertia: None,
            com: None,
        }
    }

    /// An Extendable3 module with the given body lengths (m) and masses (kg).
    #[must_use]
    pub fn extendable3(lengths: [f64; 3], masses: [f64; 3]) -> Module {
        Module::Extendable3(Extendable3 {
            cross_section: CROSS_SECTION,
            extension: body(
                lengths[0],
                masses[0],
                Some(0.0),
                Some(STROKE),
                EXTENSION_VELOCITY,
            ),
            roll: body(lengths[1], masses[1], None, None, REVOLUTE_VELOCITY),
            pitch: body(
                lengths[2],
                masses[2],
                Some(-FRAC_PI_4),
                Some(FRAC_PI_4),
                REVOLUTE_VELOCITY,
            ),
        })
    }

    /// The end effector of SPEC §1.5: ±90°, a 20 mm tool of 0.1 kg.
    #[must_use]
    pub fn end_effector() -> Module {
        Module::EndEffector(EndEffector {
            cross_section: CROSS_SECTION,
            joint: body(
                0.02,
                0.10,
                Some(-FRAC_PI_2),
                Some(FRAC_PI_2),
                REVOLUTE_VELOCITY,
            ),
        })
    }

    /// A JPL-type serpentine link (SPEC §1.7): ±45° pitch and yaw, a 180 mm rigid link.
    #[must_use]
    pub fn serpentine2(link_mass: f64) -> Module {
        Module::Serpentine2(Serpentine2 {
            cross_section: CROSS_SECTION,
            pitch: body(
                0.0,
                0.05,
                Some(-FRAC_PI_4),
                Some(FRAC_PI_4),
                REVOLUTE_VELOCITY,
            ),
            yaw: body(
                0.18,
                link_mass,
                Some(-FRAC_PI_4),
                Some(FRAC_PI_4),
                REVOLUTE_VELOCITY,
            ),
        })
    }

    /// The dissertation's 7-DOF robot (SPEC §1.4): two Extendable3 modules and the end effector.
    #[must_use]
    pub fn dissertation_7dof() -> RobotDescription {
        RobotDescription {
            name: "dissertation-7dof".into(),
            base_translation: [0.0; 3],
            base_rpy: [0.0; 3],
            gravity: [0.0, 0.0, -9.81],
            modules: vec![
                extendable3([0.09, 0.09, 0.03], [0.35, 0.30, 0.15]),
                extendable3([0.08, 0.07, 0.02], [0.30, 0.30, 0.10]),
                end_effector(),
            ],
        }
    }

    /// The robots every benchmark measures: the 7-DOF robot and 5-, 10-, 33- and 100-module
    /// chains, with short names (`7dof`, `hyper-5`, …).
    #[must_use]
    pub fn benchmark_robots() -> Vec<(String, RobotDescription)> {
        let mut v = vec![("7dof".to_string(), dissertation_7dof())];
        v.extend([5, 10, 33, 100].map(|n| (format!("hyper-{n}"), hyper_chain(n))));
        v
    }

    /// A chain of `n` modules ("hyper-N"): n Extendable3 modules with the module-2 parameters
    /// of the 7-DOF robot, then the end effector; 3n + 1 joints.
    #[must_use]
    pub fn hyper_chain(n: usize) -> RobotDescription {
        let mut modules: Vec<Module> = (0..n)
            .map(|_| extendable3([0.08, 0.07, 0.03], [0.30, 0.30, 0.15]))
            .collect();
        modules.push(end_effector());
        RobotDescription {
            name: format!("hyper-{n}"),
            base_translation: [0.0; 3],
            base_rpy: [0.0; 3],
            gravity: [0.0, 0.0, -9.81],
            modules,
        }
    }
}
