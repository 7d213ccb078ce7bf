#![doc = include_str!("../README.md")]

pub mod apf;
pub mod error;
pub mod metrics;
pub mod options;
pub mod potential;
pub mod reference;
pub mod replan;
pub mod rrt;
pub mod scenario;
pub mod sensing;
pub mod world;

pub use apf::{PathSample, Plan, PlanReport, PlanStatus, PlannerState, plan, plan_into, step};
pub use error::PlannerError;
pub use options::PlannerOptions;
pub use potential::{FieldEvaluation, PotentialField};
pub use reference::{Reference, ReferenceSample, TimingOptions, reference_of};
pub use replan::{Replanner, SenseOutcome};
pub use rrt::{CapsuleChecker, RrtOptions, RrtReport, rrt_connect};
pub use scenario::{
    Endpoint, MissionSections, Scenario, ScenarioFileError, ScenarioSource, load_scenario,
    parse_mission_str, parse_scenario_str, read_scenario_source,
};
pub use sensing::{KnownObstacles, RangeSensors};
pub use world::{ActsOn, World};
