//! Decentralised per-module control: on one module it is the centralised law bit for bit;
//! on a chain each module's equivalent control is its own module's dynamics with gravity
//! turned into its base frame (checked against a module built with that base orientation);
//! its state saves and restores, and bad parameters are refused.

// Test helpers abort on a setup error; there is no caller to hand it to.
#![allow(clippy::unwrap_used)]

mod common;

use common::*;
use modex_control::{
    BelbicSmcLawBParams, ComputedTorqueParams, ControlInput, ControlLaw, ControllerParams,
    LqrParams, SmcParams, TunableController,
};
use modex_kinematics::module::RobotDescription;
use modex_kinematics::{Model, forward_kinematics, named_robot};

const H: f64 = 1e-5;

fn decentralised(p: &ControllerParams) -> ControllerParams {
    ControllerParams::Decentralised(Box::new(p.clone()))
}

fn tau_bits(c: &mut dyn TunableController, steps: usize) -> Vec<u64> {
    let mut bits = Vec::new();
    let mut state = PlantState {
        q: vec![0.0; 3],
        qd: vec![0.0; 3],
        k: 0,
    };
    let mut reference = e8_reference_fn(H);
    run_loop(
        c,
        &e8_plant(),
        H,
        steps,
        &mut state,
        &mut reference,
        Some(e8_disturbance),
        |s| bits.extend(s.output.tau.iter().map(|x| x.to_bits())),
    )
    .unwrap();
    bits
}

#[test]
fn on_one_module_it_is_the_centralised_law_bit_for_bit() {
    let model = e8_model();
    for params in [
        ControllerParams::Smc(SmcParams::e8()),
        ControllerParams::Smc(SmcParams::e8().with_boundary_layer(vec![0.05, 0.5, 0.5])),
        ControllerParams::BelbicSmcLawB(BelbicSmcLawBParams::e8()),
        ControllerParams::ComputedTorque(ComputedTorqueParams::critically_damped(3, 30.0).unwrap()),
        ControllerParams::Lqr(LqrParams {
            gain_period: 2e-4,
            ..LqrParams::e8()
        }),
    ] {
        let mut central = params.build(&model).unwrap();
        let mut local = decentralised(&params).build(&model).unwrap();
        assert_eq!(local.law(), ControlLaw::Decentralised);
        assert_eq!(
            tau_bits(central.as_mut(), 3000),
            tau_bits(local.as_mut(), 3000),
            "{}",
            params.kind()
        );
        // Its state continues exactly too.
        let saved = local.save_state();
        let mut fresh = decentralised(&params).build(&model).unwrap();
        fresh.restore_state(&saved).unwrap();
        assert_eq!(fresh.save_state(), saved);
    }
}

/// The 7-DOF robot with its first pitch at 0.7 rad: module 2's base is tilted, so its
/// gravity torques are those of module 2 mounted with that tilt.
#[test]
fn each_module_sees_its_own_dynamics_and_its_own_down() {
    let robots = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/robots");
    let desc = named_robot("dissertation-7dof", &robots).unwrap();
    let model = Model::from_description(&desc).unwrap();
    let n = model.nq();
    // Computed torque with zero gains at rest on the reference: τ = u_n = g₀ of each module.
    let ct = ControllerParams::ComputedTorque(ComputedTorqueParams {
        proportional_gain: vec![0.0; n],
        derivative_gain: vec![0.0; n],
    });
    let mut c = decentralised(&ct).build(&model).unwrap();
    let q = [0.01, 0.4, 0.7, 0.02, -0.3, 0.5, 0.2];
    let zero = vec![0.0; n];
    let out = c
        .step(&ControlInput {
            q: &q,
            qd: &zero,
            q_desired: &q,
            qd_desired: &zero,
            qdd_desired: &zero,
            sample_time: H,
        })
        .unwrap()
        .clone();
    let mut data = model.create_data();
    forward_kinematics(&model, &mut data, &q).unwrap();
    let mut first = 0;
    for (m, module) in desc.modules.iter().enumerate() {
        let count = module.joints().len();
        let joints = first..first + count;
        // The module alone, its base turned as the chain turns it (rpy of that rotation).
        let r = if first == 0 {
            model.world_from_base.rotation
        } else {
            data.world_from_joint[first - 1].rotation
        };
        let (yaw, pitch, roll) = glam::DQuat::from_mat3(&r).to_euler(glam::EulerRot::ZYX);
        let alone = Model::from_description(&RobotDescription {
            name: format!("module {m}"),
            base_translation: [0.0; 3],
            base_rpy: [roll, pitch, yaw],
            gravity: desc.gravity,
            modules: vec![module.clone()],
        })
        .unwrap();
        let mut d = modex_dynamics::Data::new(&alone);
        let g = modex_dynamics::rnea(
            &alone,
            &mut d,
            &q[joints.clone()],
            &zero[..count],
            &zero[..count],
        )
        .unwrap()
        .to_vec();
        for (k, j) in joints.clone().enumerate() {
            assert!(
                (out.equivalent[j] - g[k]).abs() <= 1e-12 * (1.0 + g[k].abs()),
                "module {m} joint {j}: {} vs {}",
                out.equivalent[j],
                g[k]
            );
        }
        first += count;
    }
    // And it is not the centralised law: the distal modules' weight is not compensated.
    let mut central = ct.build(&model).unwrap();
    let whole = central
        .step(&ControlInput {
            q: &q,
            qd: &zero,
            q_desired: &q,
            qd_desired: &zero,
            qdd_desired: &zero,
            sample_time: H,
        })
        .unwrap();
    assert!((whole.equivalent[2] - out.equivalent[2]).abs() > 1e-3);
}

#[test]
fn bad_decentralised_parameters_are_refused() {
    let model = e8_model();
    let nested = decentralised(&decentralised(&ControllerParams::Smc(SmcParams::e8())));
    assert!(nested.build(&model).is_err());
    let short = decentralised(&ControllerParams::Smc(SmcParams::e9()));
    assert!(short.build(&model).is_err(), "7 gains for 3 joints");
    let mut c = decentralised(&ControllerParams::Smc(SmcParams::e8()))
        .build(&model)
        .unwrap();
    assert!(c.set_gravity([0.0, f64::NAN, -9.81]).is_err());
    let other = decentralised(&ControllerParams::BelbicSmcLawB(BelbicSmcLawBParams::e8()));
    assert!(
        c.set_parameters(&other).is_err(),
        "another law's parameters"
    );
}
