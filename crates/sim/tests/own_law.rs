//! A control law written outside `modex-control` runs in the mission loop: the test defines
//! its own computed-torque PD against the public `Controller` trait and `NominalModel`, and the
//! mission it drives ends exactly as the built-in computed torque with the same gains does.

// Test helpers abort on a setup error; there is no caller to hand it to.
#![allow(clippy::unwrap_used)]

use modex_control::{
    ComputedTorqueParams, ControlError, ControlInput, ControlOutput, Controller, ControllerParams,
    NominalModel,
};
use modex_kinematics::Model;
use modex_sim::mission::parse_mission_file;
use modex_sim::{NoObserver, run_mission, run_mission_with};
use std::path::Path;

/// τ = f₀(q, q̇) + M₀(q)(q̈_d + K_d ė + K_p e), with scalar gains: the user's own law.
#[derive(Debug)]
struct PdOnNominal {
    kp: f64,
    kd: f64,
    nominal: NominalModel,
    output: ControlOutput,
}

impl PdOnNominal {
    fn new(model: &Model, natural_frequency: f64) -> Self {
        Self {
            kp: natural_frequency * natural_frequency,
            kd: 2.0 * natural_frequency,
            nominal: NominalModel::new(model),
            output: ControlOutput::new(model.nq()),
        }
    }
}

impl Controller for PdOnNominal {
    fn dof(&self) -> usize {
        self.nominal.dof()
    }

    fn step(&mut self, input: &ControlInput<'_>) -> Result<&ControlOutput, ControlError> {
        input.check(self.dof())?;
        let out = &mut self.output;
        for i in 0..out.dof() {
            out.error[i] = input.q_desired[i] - input.q[i];
            out.error_rate[i] = input.qd_desired[i] - input.qd[i];
            out.reference_acceleration[i] =
                input.qdd_desired[i] + self.kd * out.error_rate[i] + self.kp * out.error[i];
        }
        self.nominal.inverse_dynamics(
            input.q,
            input.qd,
            &out.reference_acceleration,
            &mut out.equivalent,
        )?;
        out.tau.copy_from_slice(&out.equivalent);
        Ok(&self.output)
    }

    fn output(&self) -> &ControlOutput {
        &self.output
    }

    fn reset(&mut self) {}
}

#[test]
fn a_law_defined_here_runs_the_mission_as_the_built_in_one_does() {
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures");
    let text = std::fs::read_to_string(fixtures.join("scenarios/case-study.toml")).unwrap();
    let file = parse_mission_file(&text, "case-study.toml", &fixtures.join("robots")).unwrap();
    // The first controlled mission (the seeded ±5 % plant, eq. 79), shortened.
    let mut mission = file
        .missions
        .into_iter()
        .find(|m| m.control.is_some())
        .unwrap();
    mission.duration = 0.3;
    let own = PdOnNominal::new(&mission.model, 30.0);
    let mine = run_mission_with(&mission, Box::new(own), &mut NoObserver).unwrap();

    let n = mission.model.nq();
    if let Some(control) = mission.control.as_mut() {
        control.params = ControllerParams::ComputedTorque(
            ComputedTorqueParams::critically_damped(n, 30.0).unwrap(),
        );
    }
    let built_in = run_mission(&mission, &mut NoObserver).unwrap();

    let (a, b) = (mine.closed_loop.unwrap(), built_in.closed_loop.unwrap());
    assert!(a.completed(), "{:?}", a.status);
    assert_eq!(a.joints.len(), n);
    for (j, (x, y)) in a.joints.iter().zip(&b.joints).enumerate() {
        assert_eq!(x.rms_error, y.rms_error, "joint {j}");
        assert_eq!(x.max_error, y.max_error, "joint {j}");
        assert_eq!(x.effort_rms, y.effort_rms, "joint {j}");
    }
    assert_eq!(mine.ticks, built_in.ticks);
    // It tracked (the extensions, which carry the arm, within 5 mm under eq. 79's
    // disturbances): the law did work, not just agree with another that did nothing.
    assert!(
        a.joints[0].max_error < 5e-3 && a.joints[3].max_error < 5e-3,
        "{:?}",
        a.joints
    );
    assert!(a.joints.iter().any(|m| m.effort_rms > 0.1));
}

#[test]
fn a_controller_for_another_robot_or_a_mission_without_a_plant_is_an_error() {
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures");
    let text = std::fs::read_to_string(fixtures.join("scenarios/case-study.toml")).unwrap();
    let file = parse_mission_file(&text, "case-study.toml", &fixtures.join("robots")).unwrap();
    let controlled = file.missions.iter().find(|m| m.control.is_some()).unwrap();
    let three = Model::from_description(&modex_sim::e8::description()).unwrap();
    let err = run_mission_with(
        controlled,
        Box::new(PdOnNominal::new(&three, 30.0)),
        &mut NoObserver,
    )
    .unwrap_err();
    assert!(err.to_string().contains("controller joints"), "{err}");
    let mut kinematic = controlled.clone();
    kinematic.control = None;
    let err = run_mission_with(
        &kinematic,
        Box::new(PdOnNominal::new(&kinematic.model, 30.0)),
        &mut NoObserver,
    )
    .unwrap_err();
    assert!(err.to_string().contains("no control setup"), "{err}");
}
