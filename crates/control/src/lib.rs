#![doc = include_str!("../README.md")]

pub mod belbic;
pub mod belbic_smc;
pub mod computed_torque;
pub mod error;
pub mod law;
pub mod lqr;
pub mod lyapunov;
pub mod nominal;
pub mod registry;
pub mod riccati;
pub mod smc;
mod validate;

pub use belbic::{BelbicLearning, BelbicParams, BelbicUnit, BelbicUpdate};
pub use belbic_smc::{
    BelbicSignals, BelbicSmcLawA, BelbicSmcLawAParams, BelbicSmcLawB, BelbicSmcLawBParams,
    BelbicSmcState, CueErrorWeight,
};
pub use computed_torque::{ComputedTorque, ComputedTorqueParams};
pub use error::ControlError;
pub use law::{ControlInput, ControlOutput, Controller, Law, SampleCount};
pub use lqr::{Lqr, LqrParams, LqrState};
pub use lyapunov::{
    GainConditionTerms, MonitorParams, ReachingMonitor, ReachingReport, ReachingSample,
    ReachingViolation, SwitchingGainBound, diagonal_switching_gain, minimal_switching_gains,
    switching_gain_bound,
};
pub use nominal::NominalModel;
pub use registry::Decentralised;
pub use registry::{ControlLaw, ControllerParams, ControllerState, Registered, TunableController};
pub use riccati::Care;
pub use smc::{Smc, SmcParams, SwitchingFunction, saturation, sign};
