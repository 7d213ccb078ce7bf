#![doc = include_str!("../README.md")]

pub mod analysis;
pub mod closed_form;
pub mod error;
pub mod export;
pub mod fk;
pub mod jacobian;
pub mod model;
pub mod module;
pub mod robot_file;
pub mod scene;
pub mod scene_data;
mod simd;
#[cfg(feature = "proptest-support")]
pub mod strategies;
pub mod task_reference;
pub mod validate;

pub use error::KinematicsError;
pub use fk::{forward_kinematics, tool_pose, tool_positions};
pub use jacobian::{jacobian_body, jacobian_point, jacobian_space, jacobian_tip};
pub use model::{Data, Joint, JointLimits, JointMotion, LinkCapsule, Model};
pub use module::{Axis, JointKind, Module, RobotDescription};
pub use robot_file::{
    LoadedRobot, RobotFileWarning, load_robot_file, named_robot, parse_robot_str, to_robot_toml,
};
pub use scene::{LinkDistance, Obstacle, ObstacleShape, Scene, SurfaceMesh};
pub use scene_data::{
    LengthUnit, MeshRepresentation, PointCloud, SceneFileError, TriangleMesh, cloud_obstacles,
    load_mesh, load_point_cloud, mesh_obstacles,
};
pub use task_reference::{TaskReference, TaskSample};

/// The dissertation's 7-DOF robot (SPEC §1.4 defaults), built.
#[must_use]
pub fn dissertation_7dof() -> Model {
    Model::from_description(&module::defaults::dissertation_7dof())
        .expect("the default robot is valid")
}
