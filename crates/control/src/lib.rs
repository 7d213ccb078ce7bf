#![doc = include_str!("../README.md")]

pub mod belbic;
pub mod belbic_smc;
pub mod computed_torque;
pub mod controller;
pub mod error;
pub mod lqr;
pub mod lyapunov;
pub mod nominal;
pub mod riccati;
pub mod smc;
mod validate;

pub use belbic::{BelbicLearning, BelbicParams, BelbicUnit, BelbicUpdate};
pub use belbic_smc::{
    BelbicSignals, BelbicSmcLawA, BelbicSmcLawAParams, BelbicSmcLawB, BelbicSmcLawBParams,
    BelbicSmcState, CueErrorWeight,
};
pub use computed_torque::{ComputedTorque, ComputedTorqueParams};
pub use controller::{
    ControlInput, ControlLaw, ControlOutput, Controller, ControllerParams, ControllerState,
};
pub use error::ControlError;
pub use lqr::{Lqr, LqrParams, LqrState};
pub use lyapunov::{
    JointBounds, MonitorParams, ReachingMonitor, ReachingReport, ReachingSample, ReachingViolation,
    SwitchingGainBound, diagonal_switching_gain, minimal_switching_gains, switching_gain_bound,
};
pub use nominal::NominalModel;
pub use riccati::Care;
pub use smc::{Smc, SmcParams, SwitchingFunction, saturation, sign};
