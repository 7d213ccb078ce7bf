//! The immutable robot description (`Model`) built from modules, and its work buffers (`Data`).

use crate::error::KinematicsError;
use crate::module::{Axis, JointKind, Module, RobotDescription};
use glam::{DMat3, DVec3};
use modex_lie::{Se3, SpatialInertia, Twist};
use serde::{Deserialize, Serialize};

/// Position, velocity and effort limits of one joint.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct JointLimits {
    /// Lower position limit (m or rad); −∞ for a continuous joint.
    pub lower: f64,
    /// Upper position limit (m or rad); +∞ for a continuous joint.
    pub upper: f64,
    /// Velocity limit (m/s or rad/s).
    pub velocity: f64,
    /// Effort limit (N or N·m); `None` when not modelled.
    pub effort: Option<f64>,
}

impl JointLimits {
    /// Whether the joint is unbounded (a continuous revolute joint).
    #[must_use]
    pub fn is_continuous(&self) -> bool {
        self.lower == f64::NEG_INFINITY && self.upper == f64::INFINITY
    }

    /// Whether `q` lies within [lower, upper].
    #[must_use]
    pub fn contains(&self, q: f64) -> bool {
        q >= self.lower && q <= self.upper
    }
}

/// The motion a joint imposes, specialised on its axis (the chain's joints are axis-aligned).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum JointMotion {
    /// Rotation about x.
    RevoluteX,
    /// Rotation about y.
    RevoluteY,
    /// Rotation about z.
    RevoluteZ,
    /// Translation along x.
    PrismaticX,
    /// Translation along y.
    PrismaticY,
    /// Translation along z.
    PrismaticZ,
}

impl JointMotion {
    /// From kind and axis.
    #[must_use]
    pub fn new(kind: JointKind, axis: Axis) -> Self {
        match (kind, axis) {
            (JointKind::Revolute, Axis::X) => Self::RevoluteX,
            (JointKind::Revolute, Axis::Y) => Self::RevoluteY,
            (JointKind::Revolute, Axis::Z) => Self::RevoluteZ,
            (JointKind::Prismatic, Axis::X) => Self::PrismaticX,
            (JointKind::Prismatic, Axis::Y) => Self::PrismaticY,
            (JointKind::Prismatic, Axis::Z) => Self::PrismaticZ,
        }
    }

    /// The joint's motion subspace S (unit twist in its own frame), linear first.
    #[must_use]
    pub fn local_screw(self) -> Twist {
        match self {
            Self::RevoluteX => Twist::new(DVec3::ZERO, DVec3::X),
            Self::RevoluteY => Twist::new(DVec3::ZERO, DVec3::Y),
            Self::RevoluteZ => Twist::new(DVec3::ZERO, DVec3::Z),
            Self::PrismaticX => Twist::new(DVec3::X, DVec3::ZERO),
            Self::PrismaticY => Twist::new(DVec3::Y, DVec3::ZERO),
            Self::PrismaticZ => Twist::new(DVec3::Z, DVec3::ZERO),
        }
    }

    /// The joint transform e^{[S] q} in the joint's own frame.
    #[must_use]
    pub fn transform(self, q: f64) -> Se3 {
        match self {
            Self::RevoluteX => Se3::from_rotation(DMat3::from_rotation_x(q)),
            Self::RevoluteY => Se3::from_rotation(DMat3::from_rotation_y(q)),
            Self::RevoluteZ => Se3::from_rotation(DMat3::from_rotation_z(q)),
            Self::PrismaticX => Se3::from_translation(DVec3::X * q),
            Self::PrismaticY => Se3::from_translation(DVec3::Y * q),
            Self::PrismaticZ => Se3::from_translation(DVec3::Z * q),
        }
    }

    /// Revolute or prismatic.
    #[must_use]
    pub fn kind(self) -> JointKind {
        match self {
            Self::RevoluteX | Self::RevoluteY | Self::RevoluteZ => JointKind::Revolute,
            _ => JointKind::Prismatic,
        }
    }

    /// The axis in the joint frame.
    #[must_use]
    pub fn axis(self) -> Axis {
        match self {
            Self::RevoluteX | Self::PrismaticX => Axis::X,
            Self::RevoluteY | Self::PrismaticY => Axis::Y,
            Self::RevoluteZ | Self::PrismaticZ => Axis::Z,
        }
    }
}

/// One joint of the model and the body it moves (body i is moved by joint i).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Joint {
    /// Unique name, `m{module}_{role}` (e.g. `m1_pitch`).
    pub name: String,
    /// Index of the module this joint belongs to (0-based).
    pub module: usize,
    /// Role inside the module (`extension`, `roll`, `pitch`, `yaw`, `joint`).
    pub role: String,
    /// Kind and axis.
    pub motion: JointMotion,
    /// Home placement of this joint's frame in its parent's frame (the base frame for joint 0);
    /// SPEC §2.7's M_i.
    pub parent_from_joint: Se3,
    /// Limits.
    pub limits: JointLimits,
    /// Spatial inertia of the body, in this joint's frame.
    pub inertia: SpatialInertia,
    /// Body length along z (m): distance to the next joint or the tool tip.
    pub length: f64,
    /// Side of the body's square cross-section (m).
    pub cross_section: f64,
}

/// A collision capsule: the segment between two consecutive bending points of the chain,
/// inflated by a radius (SPEC §2.6). Its points move with `body` (the segment's distal body)
/// for point Jacobians.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LinkCapsule {
    /// Name, `link{k}`.
    pub name: String,
    /// Proximal end: the frame it is fixed in (`None` = base) and its position there.
    pub start: (Option<usize>, DVec3),
    /// Distal end: the frame it is fixed in and its position there.
    pub end: (Option<usize>, DVec3),
    /// Body whose motion the capsule's points follow (columns after it are zero in J_p).
    pub body: usize,
    /// Radius (m).
    pub radius: f64,
}

/// The immutable description of a serial modular robot.
///
/// Serialisable (for reports) but deliberately not `Deserialize`: a model is only ever built
/// by [`Model::from_description`], which validates the description and derives the caches
/// (home frames, screws, capsules) from it; read a `RobotDescription` or a robot file instead.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Model {
    /// Robot name.
    pub name: String,
    /// Pose of the base (space) frame in the world.
    pub world_from_base: Se3,
    /// Gravity acceleration in the world frame (m/s²).
    pub gravity: DVec3,
    /// The joints, base to tip.
    pub joints: Vec<Joint>,
    /// Tool frame in the last joint's frame (M_{n+1}).
    pub last_from_tool: Se3,
    /// The modules the robot was built from.
    pub modules: Vec<Module>,
    /// Joint twists ξ_i in the world frame at home (PoE, space form).
    pub screws_space: Vec<Twist>,
    /// Home pose of every joint frame in the world.
    pub world_from_joint_home: Vec<Se3>,
    /// Home pose of the tool g_st(0).
    pub world_from_tool_home: Se3,
    /// Collision capsules, base to tip.
    pub capsules: Vec<LinkCapsule>,
    /// Whether every placement is a pure translation (fast path of the recursive algorithms).
    pub translation_placements: bool,
}

fn rpy_matrix(rpy: [f64; 3]) -> DMat3 {
    DMat3::from_rotation_z(rpy[2]) * DMat3::from_rotation_y(rpy[1]) * DMat3::from_rotation_x(rpy[0])
}

impl Model {
    /// A strict upper bound on the distance from the base origin to the tool tip: every
    /// placement and the tool offset at full length, every prismatic joint at its largest |q|.
    /// A target farther than this from the base is outside the workspace.
    #[must_use]
    pub fn reach_bound(&self) -> f64 {
        let mut r = self.last_from_tool.translation.length();
        for j in &self.joints {
            r += j.parent_from_joint.translation.length();
            if j.motion.kind() == JointKind::Prismatic {
                r += j.limits.lower.abs().max(j.limits.upper.abs());
            }
        }
        r
    }

    /// Number of joints (degrees of freedom) n.
    #[must_use]
    pub fn nq(&self) -> usize {
        self.joints.len()
    }

    /// Builds the model of a robot description, checking it physically.
    pub fn from_description(desc: &RobotDescription) -> Result<Self, KinematicsError> {
        crate::validate::validate_description(desc)?;
        let world_from_base = Se3::from_rotation_translation(
            rpy_matrix(desc.base_rpy),
            DVec3::from_array(desc.base_translation),
        );
        let mut joints = Vec::new();
        let mut prev_length = 0.0;
        for (mi, module) in desc.modules.iter().enumerate() {
            for mj in module.joints() {
                let b = mj.body;
                let com = b
                    .com
                    .map_or(DVec3::new(0.0, 0.0, 0.5 * b.length), DVec3::from_array);
                let w = module.cross_section();
                let inertia = match b.inertia {
                    Some(t) => SpatialInertia {
                        mass: b.mass,
                        com,
                        inertia: DMat3::from_cols(
                            DVec3::new(t.ixx, t.ixy, t.ixz),
                            DVec3::new(t.ixy, t.iyy, t.iyz),
                            DVec3::new(t.ixz, t.iyz, t.izz),
                        ),
                    },
                    None => SpatialInertia::cuboid(b.mass, com, DVec3::new(w, w, b.length)),
                };
                joints.push(Joint {
                    name: format!("m{}_{}", mi + 1, mj.role),
                    module: mi,
                    role: mj.role.to_string(),
                    motion: JointMotion::new(mj.kind, mj.axis),
                    parent_from_joint: Se3::from_translation(DVec3::new(0.0, 0.0, prev_length)),
                    limits: JointLimits {
                        lower: b.lower.unwrap_or(f64::NEG_INFINITY),
                        upper: b.upper.unwrap_or(f64::INFINITY),
                        velocity: b.velocity,
                        effort: b.effort,
                    },
                    inertia,
                    length: b.length,
                    cross_section: w,
                });
                prev_length = b.length;
            }
        }
        let last_from_tool = Se3::from_translation(DVec3::new(0.0, 0.0, prev_length));
        Ok(Self::assemble(
            desc.name.clone(),
            world_from_base,
            DVec3::from_array(desc.gravity),
            joints,
            last_from_tool,
            desc.modules.clone(),
        ))
    }

    /// Completes a model from its joints: home frames, space screws and capsules.
    fn assemble(
        name: String,
        world_from_base: Se3,
        gravity: DVec3,
        joints: Vec<Joint>,
        last_from_tool: Se3,
        modules: Vec<Module>,
    ) -> Self {
        let mut world_from_joint_home = Vec::with_capacity(joints.len());
        let mut screws_space = Vec::with_capacity(joints.len());
        let mut g = world_from_base;
        for j in &joints {
            g = g * j.parent_from_joint;
            world_from_joint_home.push(g);
            screws_space.push(g.adjoint_act(&j.motion.local_screw()));
        }
        let world_from_tool_home = g * last_from_tool;
        let translation_placements = joints
            .iter()
            .all(|j| j.parent_from_joint.rotation == DMat3::IDENTITY);
        let capsules = build_capsules(&joints, &last_from_tool);
        Self {
            name,
            world_from_base,
            gravity,
            joints,
            last_from_tool,
            modules,
            screws_space,
            world_from_joint_home,
            world_from_tool_home,
            capsules,
            translation_placements,
        }
    }

    /// Allocates the work buffers of every algorithm for this model.
    #[must_use]
    pub fn create_data(&self) -> Data {
        Data::new(self)
    }

    /// Lower and upper position limits as vectors.
    #[must_use]
    pub fn position_limits(&self) -> (Vec<f64>, Vec<f64>) {
        (
            self.joints.iter().map(|j| j.limits.lower).collect(),
            self.joints.iter().map(|j| j.limits.upper).collect(),
        )
    }

    /// Maps unit fractions `u ∈ [0, 1)` (one per joint) onto the joint ranges; continuous
    /// joints map onto [−π, π). Used to draw uniform in-limit configurations.
    #[must_use]
    pub fn configuration_from_unit(&self, u: &[f64]) -> Vec<f64> {
        self.joints
            .iter()
            .zip(u)
            .map(|(j, &u)| {
                if j.limits.is_continuous() {
                    -std::f64::consts::PI + 2.0 * std::f64::consts::PI * u
                } else {
                    j.limits.lower + (j.limits.upper - j.limits.lower) * u
                }
            })
            .collect()
    }

    /// Total mass (kg).
    #[must_use]
    pub fn total_mass(&self) -> f64 {
        self.joints.iter().map(|j| j.inertia.mass).sum()
    }

    /// Checks that a vector has one entry per joint and only finite values.
    pub fn check_joint_vector(&self, what: &'static str, x: &[f64]) -> Result<(), KinematicsError> {
        if x.len() != self.nq() {
            return Err(KinematicsError::DimensionMismatch {
                what,
                expected: self.nq(),
                got: x.len(),
            });
        }
        if let Some(index) = modex_lie::finite::first_non_finite(x) {
            return Err(KinematicsError::NotFinite {
                what,
                index,
                value: x[index],
            });
        }
        Ok(())
    }
}

/// A joint bends the chain when it is revolute about an axis across the link (x or y).
fn bends(j: &Joint) -> bool {
    matches!(j.motion, JointMotion::RevoluteX | JointMotion::RevoluteY)
}

fn build_capsules(joints: &[Joint], last_from_tool: &Se3) -> Vec<LinkCapsule> {
    let mut capsules = Vec::new();
    let mut start: (Option<usize>, DVec3) = (None, DVec3::ZERO);
    let mut seg_len = 0.0;
    for (i, j) in joints.iter().enumerate() {
        if bends(j) && i > 0 {
            // The segment ends at this joint's origin, which is fixed in body i − 1.
            let end = (Some(i - 1), joints[i].parent_from_joint.translation);
            if seg_len > 0.0 {
                capsules.push(LinkCapsule {
                    name: format!("link{}", capsules.len() + 1),
                    start,
                    end,
                    body: i - 1,
                    radius: 0.5 * joints[i - 1].cross_section,
                });
            }
            start = (Some(i), DVec3::ZERO);
            seg_len = 0.0;
        }
        seg_len += j.length;
    }
    if let Some(last) = joints.len().checked_sub(1)
        && seg_len > 0.0
    {
        {
            capsules.push(LinkCapsule {
                name: format!("link{}", capsules.len() + 1),
                start,
                end: (Some(last), last_from_tool.translation),
                body: last,
                radius: 0.5 * joints[last].cross_section,
            });
        }
    }
    capsules
}

/// Work buffers of the kinematic algorithms (one per thread; `model.create_data()`).
#[derive(Clone, Debug)]
pub struct Data {
    /// Written by `forward_kinematics`: pose of joint frame i (body i) in the world.
    pub world_from_joint: Vec<Se3>,
    /// Written by `forward_kinematics`: pose of the tool frame in the world.
    pub world_from_tool: Se3,
    /// Written by `jacobian_space`: column i is ξ'_i (world frame, (v, ω)).
    pub jacobian_space: Vec<Twist>,
    /// Written by `jacobian_body`: columns in the tool frame.
    pub jacobian_body: Vec<Twist>,
    /// Written by `jacobian_tip`: columns map q̇ to (ṗ_tip, ω) in world axes.
    pub jacobian_tip: Vec<Twist>,
    /// Written by `jacobian_point`: linear velocity of the point per unit q̇_i (zero after its body).
    pub jacobian_point: Vec<DVec3>,
}

impl Data {
    /// Buffers sized for `model`.
    #[must_use]
    pub fn new(model: &Model) -> Self {
        let n = model.nq();
        Self {
            world_from_joint: model.world_from_joint_home.clone(),
            world_from_tool: model.world_from_tool_home,
            jacobian_space: vec![Twist::ZERO; n],
            jacobian_body: vec![Twist::ZERO; n],
            jacobian_tip: vec![Twist::ZERO; n],
            jacobian_point: vec![DVec3::ZERO; n],
        }
    }
}
