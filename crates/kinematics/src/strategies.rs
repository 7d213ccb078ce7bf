//! proptest strategies: random modular robots of mixed module types and random in-limit
//! states (enabled by the `proptest-support` feature).

use crate::model::Model;
use crate::module::{
    Axis, EndEffector, Extendable3, JointBody, Module, Rigid1, RobotDescription, Serpentine2,
};
use proptest::prelude::*;
use std::f64::consts::FRAC_PI_2;

fn joint_body(
    length: std::ops::Range<f64>,
    bounded: bool,
    prismatic: bool,
) -> impl Strategy<Value = JointBody> {
    (length, 0.02..1.0_f64, 0.1..1.5_f64, 0.005..0.05_f64).prop_map(
        move |(length, mass, lim, stroke)| {
            let (lower, upper) = match (bounded, prismatic) {
                (false, _) => (None, None),
                (true, true) => (Some(0.0), Some(stroke)),
                (true, false) => (Some(-lim), Some(lim)),
            };
            JointBody {
                length,
                mass,
                lower,
                upper,
                velocity: 1.0,
                effort: None,
                inertia: None,
                com: None,
            }
        },
    )
}

/// One module of a random type with plausible random parameters.
pub fn module() -> impl Strategy<Value = Module> {
    let w = 0.03..0.06_f64;
    prop_oneof![
        (
            w.clone(),
            joint_body(0.02..0.12, true, true),
            joint_body(0.02..0.12, false, false),
            joint_body(0.0..0.05, true, false)
        )
            .prop_map(
                |(cross_section, extension, roll, pitch)| Module::Extendable3(Extendable3 {
                    cross_section,
                    extension,
                    roll,
                    pitch
                })
            ),
        (
            w.clone(),
            joint_body(0.0..0.01, true, false),
            joint_body(0.05..0.2, true, false)
        )
            .prop_map(
                |(cross_section, pitch, yaw)| Module::Serpentine2(Serpentine2 {
                    cross_section,
                    pitch,
                    yaw
                })
            ),
        (
            w.clone(),
            prop_oneof![Just(Axis::X), Just(Axis::Y), Just(Axis::Z)],
            joint_body(0.03..0.2, true, false)
        )
            .prop_map(|(cross_section, axis, joint)| Module::Rigid1(Rigid1 {
                cross_section,
                axis,
                joint
            })),
        (w, joint_body(0.01..0.05, true, false)).prop_map(|(cross_section, joint)| {
            Module::EndEffector(EndEffector {
                cross_section,
                joint,
            })
        }),
    ]
}

/// A random robot of 1..=`max_modules` modules of mixed types.
pub fn robot(max_modules: usize) -> impl Strategy<Value = RobotDescription> {
    prop::collection::vec(module(), 1..=max_modules).prop_map(|modules| RobotDescription {
        name: format!("random-{}", modules.len()),
        base_translation: [0.0; 3],
        base_rpy: [0.0; 3],
        gravity: [0.0, 0.0, -9.81],
        modules,
    })
}

/// A random robot built into a model.
pub fn model(max_modules: usize) -> impl Strategy<Value = Model> {
    robot(max_modules).prop_map(|d| Model::from_description(&d).expect("random robots are valid"))
}

/// A configuration within the model's limits; see [`Model::configuration_from_unit`].
#[must_use]
pub fn state_from_unit(model: &Model, u: &[f64]) -> Vec<f64> {
    model.configuration_from_unit(u)
}

/// A model together with one random in-limit configuration and a random velocity.
pub fn model_and_state(max_modules: usize) -> impl Strategy<Value = (Model, Vec<f64>, Vec<f64>)> {
    model(max_modules).prop_flat_map(|m| {
        let n = m.nq();
        (
            Just(m),
            prop::collection::vec(0.0..1.0_f64, n),
            prop::collection::vec(-FRAC_PI_2..FRAC_PI_2, n),
        )
            .prop_map(|(m, u, v)| {
                let q = state_from_unit(&m, &u);
                (m, q, v)
            })
    })
}
