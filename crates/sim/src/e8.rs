//! SPEC E8, the single 3-DOF module study, as reusable pieces: the module, the controllers
//! compared, the loop settings, and one run.

use crate::closed_loop::{LoopOptions, RunReport, run_closed_loop};
use crate::disturbance::SingleLinkDisturbance;
use crate::error::SimError;
use crate::joint_reference::CosineReference;
use crate::plant::Plant;
use modex_control::{
    BelbicSmcLawAParams, BelbicSmcLawBParams, ControllerParams, LqrParams, SmcParams,
};
use modex_kinematics::module::defaults;
use modex_kinematics::{Model, RobotDescription};

/// Duration: three 2.5 s cycles (s).
pub const DURATION: f64 = 7.5;
/// Reference period T_p (s).
pub const PERIOD: f64 = 2.5;
/// The controllers of the study, by label.
pub const CONTROLLERS: [&str; 5] = [
    "smc-sign",
    "smc-boundary-layer",
    "belbic-smc-law-a",
    "belbic-smc-law-b",
    "lqr",
];

/// The E8 module (SPEC §1.4): l = (90, 90, 100) mm, m = (0.35, 0.30, 0.30) kg, gravity −z.
#[must_use]
pub fn description() -> RobotDescription {
    RobotDescription {
        name: "single-link".into(),
        base_translation: [0.0; 3],
        base_rpy: [0.0; 3],
        gravity: [0.0, 0.0, -9.81],
        modules: vec![defaults::extendable3(
            [0.09, 0.09, 0.10],
            [0.35, 0.30, 0.30],
        )],
    }
}

/// The E8 parameters of a controller label (see [`CONTROLLERS`]); the boundary-layer SMC
/// uses law B's Φ, so the two are compared at the same width.
pub fn controller_params(label: &str) -> Result<ControllerParams, SimError> {
    Ok(match label {
        "smc-sign" => ControllerParams::Smc(SmcParams::e8()),
        "smc-boundary-layer" => ControllerParams::Smc(
            SmcParams::e8().with_boundary_layer(BelbicSmcLawBParams::e8().boundary_layer),
        ),
        "belbic-smc-law-a" => ControllerParams::BelbicSmcLawA(BelbicSmcLawAParams::e8()),
        "belbic-smc-law-b" => ControllerParams::BelbicSmcLawB(BelbicSmcLawBParams::e8()),
        "lqr" => ControllerParams::Lqr(LqrParams::e8()),
        other => {
            return Err(SimError::UnknownController {
                label: other.to_string(),
                known: CONTROLLERS.iter().map(|c| (*c).to_string()).collect(),
            });
        }
    })
}

/// SPEC E8 loop settings: h = 10⁻⁵ s, control every step, cycles of 2.5 s, and the E8
/// divergence flag |q| > 50.
#[must_use]
pub fn options(keep_robust_series: bool, log_every: usize) -> LoopOptions {
    let mut o = LoopOptions::continuous(DURATION);
    o.cycle = Some(PERIOD);
    o.keep_robust_series = keep_robust_series;
    o.log_every = log_every;
    o.guard.max_position = Some(50.0);
    o
}

/// One E8 run from rest at q = 0 of `params` (built on `nominal`) against the plant `truth`.
pub fn simulate(
    params: &ControllerParams,
    truth: &Model,
    nominal: &Model,
    options: &LoopOptions,
) -> Result<RunReport, SimError> {
    let n = truth.nq();
    let mut plant = Plant::new(truth, &vec![0.0; n], &vec![0.0; n])?;
    let mut controller = params.build(nominal)?;
    run_closed_loop(
        &mut plant,
        controller.as_mut(),
        &CosineReference::e8(),
        &mut SingleLinkDisturbance,
        options,
    )
}
