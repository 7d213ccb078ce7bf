//! Controller state (save, restore, reset: bit-identical continuation) and parameters
//! (serde, validation errors that name the field, the value and the range).

mod common;

use common::*;
use modex_control::{
    BelbicSmcLawAParams, BelbicSmcLawBParams, BelbicSmcState, ComputedTorqueParams, ControlError,
    ControlInput, ControlLaw, ControllerParams, ControllerState, LqrParams, MonitorParams,
    ReachingMonitor, SmcParams, TunableController,
};

const H: f64 = 1e-5;

/// Every law, with the E8 parameters (and a boundary-layer SMC, and computed torque).
fn all_laws() -> Vec<ControllerParams> {
    vec![
        ControllerParams::ComputedTorque(
            ComputedTorqueParams::critically_damped(3, 30.0).expect("a positive natural frequency"),
        ),
        ControllerParams::Smc(SmcParams::e8()),
        ControllerParams::Smc(SmcParams::e8().with_boundary_layer(vec![0.05, 0.5, 0.5])),
        ControllerParams::BelbicSmcLawA(BelbicSmcLawAParams::e8()),
        ControllerParams::BelbicSmcLawB(BelbicSmcLawBParams::e8()),
        ControllerParams::Lqr(LqrParams {
            gain_period: 2e-4,
            ..LqrParams::e8()
        }),
    ]
}

/// The bits of τ over `steps` samples of the E8 closed loop (+10 % plant, eq. 78), from the
/// given plant state.
fn continue_run(c: &mut dyn TunableController, state: &mut PlantState, steps: usize) -> Vec<u64> {
    let mut bits = Vec::with_capacity(3 * steps);
    let mut reference = e8_reference_fn(H);
    run_loop(
        c,
        &e8_plant(),
        H,
        steps,
        state,
        &mut reference,
        Some(e8_disturbance),
        |s| bits.extend(s.output.tau.iter().map(|x| x.to_bits())),
    )
    .expect("the E8 loop runs");
    bits
}

/// A run saved after 20 000 samples (state through JSON, parameters through TOML) and
/// restored into a fresh controller continues with exactly the same τ bits as the original.
#[test]
fn saved_state_continues_bit_identically() {
    let model = e8_model();
    for params in all_laws() {
        let mut original = params.build(&model).unwrap();
        let mut plant = PlantState {
            q: vec![0.0; 3],
            qd: vec![0.0; 3],
            k: 0,
        };
        continue_run(original.as_mut(), &mut plant, 20_000);
        let saved_state = serde_json::to_string(&original.save_state()).unwrap();
        let saved_params = toml::to_string(&original.parameters()).unwrap();
        let saved_plant = plant.clone();
        let expected = continue_run(original.as_mut(), &mut plant, 2_000);

        let params_back: ControllerParams = toml::from_str(&saved_params).unwrap();
        assert_eq!(params_back, params);
        let mut restored = params_back.build(&model).unwrap();
        let state_back: ControllerState = serde_json::from_str(&saved_state).unwrap();
        restored.restore_state(&state_back).unwrap();
        assert_eq!(
            serde_json::to_string(&restored.save_state()).unwrap(),
            saved_state
        );
        let mut plant = saved_plant;
        let got = continue_run(restored.as_mut(), &mut plant, 2_000);
        assert!(
            got == expected,
            "{:?}: restored run differs",
            original.law()
        );

        // The saved state is not trivially empty for the learning laws.
        if let ControllerState::BelbicSmcLawB(s) | ControllerState::BelbicSmcLawA(s) = &state_back {
            assert_eq!(s.samples, 20_000);
            assert!(s.integral.iter().any(|&x| x != 0.0));
            assert!(s.units.iter().any(|u| u.amygdala_gain != 0.0));
        }
        if let ControllerState::Lqr(s) = &state_back {
            assert_eq!(s.samples, 20_000);
            assert_eq!(s.gain.len(), 18);
        }
    }
}

/// reset() returns to the initial state: the run after a reset equals a fresh controller's.
#[test]
fn reset_equals_a_fresh_controller() {
    let model = e8_model();
    for params in all_laws() {
        let mut used = params.build(&model).unwrap();
        let mut plant = PlantState {
            q: vec![0.0; 3],
            qd: vec![0.0; 3],
            k: 0,
        };
        continue_run(used.as_mut(), &mut plant, 5_000);
        used.reset();
        let mut fresh = params.build(&model).unwrap();
        assert_eq!(used.save_state(), fresh.save_state());
        let start = PlantState {
            q: vec![0.0; 3],
            qd: vec![0.0; 3],
            k: 0,
        };
        let a = continue_run(used.as_mut(), &mut start.clone(), 1_000);
        let b = continue_run(fresh.as_mut(), &mut start.clone(), 1_000);
        assert!(a == b, "{:?}", used.law());
    }
}

/// Laws are labelled, and a state or parameter set of one law is refused by another.
#[test]
fn laws_are_labelled_and_not_mixed() {
    let model = e8_model();
    let laws: Vec<ControlLaw> = all_laws()
        .iter()
        .map(|p| p.build(&model).unwrap().law())
        .collect();
    assert_eq!(
        laws,
        [
            ControlLaw::ComputedTorquePd,
            ControlLaw::SmcSign,
            ControlLaw::SmcBoundaryLayer,
            ControlLaw::BelbicSmcLawA,
            ControlLaw::BelbicSmcLawB,
            ControlLaw::Lqr
        ]
    );
    assert!(ControlLaw::BelbicSmcLawA.description().contains("Law A"));
    assert!(
        ControlLaw::BelbicSmcLawB
            .description()
            .contains("deviation")
    );

    let mut a = ControllerParams::BelbicSmcLawA(BelbicSmcLawAParams::e8())
        .build(&model)
        .unwrap();
    let b_state = ControllerState::BelbicSmcLawB(BelbicSmcState::new(3));
    let err = a.restore_state(&b_state).unwrap_err();
    assert_eq!(
        err,
        ControlError::LawMismatch {
            what: "state",
            expected: "belbic_smc_law_a",
            got: "belbic_smc_law_b"
        }
    );
    let err = a
        .set_parameters(&ControllerParams::Smc(SmcParams::e8()))
        .unwrap_err();
    assert!(matches!(
        err,
        ControlError::LawMismatch {
            what: "parameters",
            ..
        }
    ));
}

/// A restored state is checked: sizes, finiteness, and the law's clamp range.
#[test]
fn invalid_saved_states_are_refused() {
    let model = e8_model();
    let mut b = ControllerParams::BelbicSmcLawB(BelbicSmcLawBParams::e8())
        .build(&model)
        .unwrap();
    let before = b.save_state();
    let mut s = BelbicSmcState::new(3);
    s.integral[1] = -0.5; // fine for Law A, outside Law B's [0, 1]
    let err = b
        .restore_state(&ControllerState::BelbicSmcLawB(s.clone()))
        .unwrap_err();
    let msg = err.to_string();
    assert!(msg.contains("integral") && msg.contains("-0.5"), "{msg}");
    assert_eq!(b.save_state(), before);
    let mut a = ControllerParams::BelbicSmcLawA(BelbicSmcLawAParams::e8())
        .build(&model)
        .unwrap();
    a.restore_state(&ControllerState::BelbicSmcLawA(s.clone()))
        .unwrap();
    s.previous_q.pop();
    let err = a
        .restore_state(&ControllerState::BelbicSmcLawA(s))
        .unwrap_err();
    assert!(err.to_string().contains("previous_q"), "{err}");
}

fn field_of(err: &ControlError) -> (String, f64) {
    match err {
        ControlError::InvalidParameter { field, value, .. } => (field.clone(), *value),
        other => panic!("expected InvalidParameter, got {other:?}"),
    }
}

/// Validation names the field (with its index), the value and the allowed range.
#[test]
fn parameter_errors_name_field_value_and_range() {
    let model = e8_model();
    let mut p = SmcParams::e8();
    p.sliding_slope[1] = -2.5;
    let err = ControllerParams::Smc(p).build(&model).unwrap_err();
    assert_eq!(field_of(&err), ("sliding_slope[1]".into(), -2.5));
    assert_eq!(
        err.to_string(),
        "parameter `sliding_slope[1]` = -2.5: must be a finite number > 0"
    );

    let p = SmcParams::e8().with_boundary_layer(vec![0.05, 0.5, 0.0]);
    let err = ControllerParams::Smc(p).build(&model).unwrap_err();
    assert_eq!(field_of(&err), ("switching.boundary_layer[2]".into(), 0.0));

    let mut p = SmcParams::e8();
    p.switching_gain[0] = f64::NAN;
    let err = ControllerParams::Smc(p).build(&model).unwrap_err();
    assert!(
        err.to_string().contains("switching_gain[0]` = NaN"),
        "{err}"
    );

    let mut p = SmcParams::e8();
    p.switching_gain.push(1.0);
    let err = ControllerParams::Smc(p).build(&model).unwrap_err();
    assert_eq!(
        err,
        ControlError::ParameterLength {
            field: "switching_gain",
            expected: 3,
            got: 4
        }
    );

    let mut p = BelbicSmcLawAParams::e8();
    p.belbic.learning.amygdala_rate = -0.1;
    let err = ControllerParams::BelbicSmcLawA(p)
        .build(&model)
        .unwrap_err();
    assert_eq!(
        field_of(&err),
        ("belbic.learning.amygdala_rate".into(), -0.1)
    );

    let mut p = BelbicSmcLawBParams::e8();
    p.belbic.sensory_weight[2] = 0.0;
    let err = ControllerParams::BelbicSmcLawB(p)
        .build(&model)
        .unwrap_err();
    assert_eq!(field_of(&err), ("belbic.sensory_weight[2]".into(), 0.0));

    let mut p = BelbicSmcLawBParams::e8();
    p.boundary_layer[0] = f64::INFINITY;
    let err = ControllerParams::BelbicSmcLawB(p)
        .build(&model)
        .unwrap_err();
    assert_eq!(field_of(&err), ("boundary_layer[0]".into(), f64::INFINITY));

    let mut p = BelbicSmcLawAParams::e8();
    p.emotional_gain[1] = -1.0;
    let err = ControllerParams::BelbicSmcLawA(p)
        .build(&model)
        .unwrap_err();
    assert_eq!(field_of(&err), ("emotional_gain[1]".into(), -1.0));

    let err = ComputedTorqueParams::critically_damped(3, 0.0).unwrap_err();
    assert_eq!(field_of(&err), ("natural_frequency".into(), 0.0));

    let err = ReachingMonitor::new(
        &model,
        MonitorParams {
            reaching_rate: vec![0.0, -1.0, 0.0],
            max_recorded: 0,
        },
    )
    .unwrap_err();
    assert_eq!(field_of(&err), ("reaching_rate[1]".into(), -1.0));
}

/// Retuning validates first and keeps the state; on error nothing changes.
#[test]
fn set_parameters_validates_and_keeps_state() {
    let model = e8_model();
    let mut c = ControllerParams::BelbicSmcLawB(BelbicSmcLawBParams::e8())
        .build(&model)
        .unwrap();
    let mut plant = PlantState {
        q: vec![0.0; 3],
        qd: vec![0.0; 3],
        k: 0,
    };
    continue_run(c.as_mut(), &mut plant, 1_000);
    let state = c.save_state();
    let mut bad = BelbicSmcLawBParams::e8();
    bad.sliding_slope[0] = 0.0;
    assert!(
        c.set_parameters(&ControllerParams::BelbicSmcLawB(bad))
            .is_err()
    );
    assert_eq!(
        c.parameters(),
        ControllerParams::BelbicSmcLawB(BelbicSmcLawBParams::e8())
    );
    let mut retuned = BelbicSmcLawBParams::e8();
    retuned.emotional_gain = vec![8.0, 4.0, 3.0];
    c.set_parameters(&ControllerParams::BelbicSmcLawB(retuned.clone()))
        .unwrap();
    assert_eq!(c.parameters(), ControllerParams::BelbicSmcLawB(retuned));
    assert_eq!(c.save_state(), state);
}

/// Parameter files are strict: an unknown key is an error naming it.
#[test]
fn parameter_files_reject_unknown_keys() {
    let good = "[smc]\nsliding_slope = [5.0, 5.0, 5.0]\nswitching_gain = [4.0, 2.0, 1.5]\nswitching = \"sign\"\n";
    let p: ControllerParams = toml::from_str(good).unwrap();
    assert_eq!(p, ControllerParams::Smc(SmcParams::e8()));
    let typo = good.replace("switching_gain", "switching_gains");
    let err = toml::from_str::<ControllerParams>(&typo).unwrap_err();
    assert!(err.to_string().contains("switching_gains"), "{err}");
    let layer = "[smc]\nsliding_slope = [5.0]\nswitching_gain = [1.0]\n[smc.switching.saturation]\nboundary_layer = [0.1]\n";
    let p: ControllerParams = toml::from_str(layer).unwrap();
    assert_eq!(
        p,
        ControllerParams::Smc(SmcParams {
            sliding_slope: vec![5.0],
            switching_gain: vec![1.0],
            switching: modex_control::SwitchingFunction::Saturation {
                boundary_layer: vec![0.1]
            },
        })
    );
}

fn at_rest<'a>(q: &'a [f64], zero: &'a [f64], sample_time: f64) -> ControlInput<'a> {
    ControlInput {
        q,
        qd: zero,
        q_desired: zero,
        qd_desired: zero,
        qdd_desired: zero,
        sample_time,
    }
}

/// Inputs are checked once at the top: sizes, finiteness, T_s > 0; the state is untouched.
#[test]
fn invalid_inputs_are_errors_and_leave_the_state() {
    let model = e8_model();
    let mut c = ControllerParams::BelbicSmcLawB(BelbicSmcLawBParams::e8())
        .build(&model)
        .unwrap();
    let zero = [0.0; 3];
    let before = c.save_state();
    assert_eq!(
        c.step(&at_rest(&[0.1, 0.2], &zero, H)).unwrap_err(),
        ControlError::DimensionMismatch {
            what: "q",
            expected: 3,
            got: 2
        }
    );
    let err = c
        .step(&at_rest(&[0.1, f64::NAN, 0.3], &zero, H))
        .unwrap_err();
    assert!(matches!(
        err,
        ControlError::NotFinite {
            what: "q",
            index: 1,
            ..
        }
    ));
    assert_eq!(
        c.step(&at_rest(&[0.1, 0.2, 0.3], &zero, 0.0)).unwrap_err(),
        ControlError::InvalidSampleTime { value: 0.0 }
    );
    assert_eq!(c.save_state(), before);
    c.step(&at_rest(&[0.1, 0.2, 0.3], &zero, H)).unwrap();
    assert_ne!(c.save_state(), before);
}
