#![doc = include_str!("../README.md")]

pub mod error;
pub mod ik;
pub mod oca;
pub mod proximity;
pub mod resolver;
pub mod task;
pub mod task_reference;
pub mod trajectory;
pub mod wdls;
pub mod weights;

pub use error::RedundancyError;
pub use ik::{IkOptions, IkReport, IkStatus, PoseIk};
pub use oca::{Activation, OcaOptions, oca_row, oca_task_value};
pub use proximity::Proximity;
pub use resolver::{LimitSwitches, Resolver, ResolverOptions, StepOutcome};
pub use task::{ClikGains, MainTask, PoseError};
pub use task_reference::{SampledTaskReference, TaskReference, TaskSample};
pub use trajectory::{JointTrajectory, StepRecord, resolve};
pub use wdls::{JointLimits, LimitOutcome, LimitPolicy, MAX_SYSTEM, Wdls};
pub use weights::{SiWeights, WdlsWeights, joint_metric};
