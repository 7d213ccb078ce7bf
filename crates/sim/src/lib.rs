#![doc = include_str!("../README.md")]

pub mod adaptive;
pub mod closed_loop;
pub mod disturbance;
pub mod e8;
pub mod error;
pub mod guard;
pub mod joint_reference;
pub mod linearisation;
pub mod metrics;
pub mod mission;
pub mod monte_carlo;
pub mod plant;
pub mod trajectory_file;

pub use adaptive::{AdaptiveOptions, AdaptiveReport, AdaptiveStatus, integrate_adaptive};
pub use closed_loop::{
    ClosedLoop, JointMetrics, LogRow, LoopOptions, RunReport, RunStatus, run_closed_loop,
};
pub use disturbance::{CaseStudyDisturbance, Disturbance, NoDisturbance, SingleLinkDisturbance};
pub use error::SimError;
pub use guard::{Divergence, DivergenceGuard, preflight_step_check};
pub use joint_reference::{CosineReference, JointReference, SampledJointReference};
pub use linearisation::StepLinearisation;
pub use mission::{
    ControllerTable, Mission, MissionEvent, MissionFile, MissionObserver, MissionRun, MissionStep,
    NoObserver, StepRecorder, Verdict, controller_table, load_mission_file, run_mission,
    run_mission_with,
};
pub use plant::{Integrator, Plant, PlantState};
