#![doc = include_str!("../README.md")]

pub mod closed_form;
pub mod design_problem;
pub mod error;
pub mod nsga2;
pub mod numeric;
pub mod pareto;
pub mod tuning;
pub mod units;
pub mod utility;
pub mod zdt;

pub use closed_form::{
    Alternative, DesignParameters, closed_form_alternatives, max_static_torque_joint3,
    reachable_workspace_volume,
};
pub use design_problem::{
    DesignEvaluation, DesignProblem, DesignProblemConfig, DesignSweep, DesignSweepConfig,
    ModuleDesign, evaluate_design,
};
pub use error::DesignError;
pub use nsga2::{Candidate, CandidateId, Nsga2, Nsga2Options, Nsga2Report, Problem, Variable};
pub use numeric::{NumericAlternative, NumericConfig, numeric_alternatives};
pub use pareto::{Sense, hypervolume_2d, non_dominated};
pub use tuning::file::{load_tuning_file, parse_tuning_str};
pub use tuning::{
    Assessment, TaskEvaluator, TunedController, TunedParameter, TuningConfig, TuningProblem,
    TuningReport, TuningRun, TuningSweep, TuningSweepConfig, tune,
};
pub use units::{Torque, Volume};
pub use utility::{Decision, UtilityConfig, argmax, decide_default, decide_linear};
