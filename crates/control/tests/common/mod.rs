//! Shared fixtures of the control tests: the E8 single module, its reference and disturbance,
//! and a few-line closed loop (plant by `modex_dynamics::aba`, semi-implicit Euler). The
//! simulator proper (`modex-sim`) lives elsewhere; this is only what the tests need.

#![allow(dead_code)]

use modex_control::{ControlInput, ControlOutput, Controller};
use modex_dynamics::{Data, ParameterFactors, aba, perturbed_model};
use modex_kinematics::module::RobotDescription;
use modex_kinematics::{Model, load_robot_file};
use std::f64::consts::PI;
use std::path::Path;

/// The single 3-DOF module of E8 (`fixtures/robots/single-link-3dof.toml`).
pub fn e8_description() -> RobotDescription {
    let path =
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/robots/single-link-3dof.toml");
    load_robot_file(&path)
        .expect("the E8 fixture robot file loads")
        .description
}

/// The nominal E8 model.
pub fn e8_model() -> Model {
    Model::from_description(&e8_description()).expect("the E8 module is valid")
}

/// The E8 plant: every length and mass × 1.10 (SPEC E8 worst case).
pub fn e8_plant() -> Model {
    perturbed_model(&e8_description(), &ParameterFactors::uniform(3, 0.10))
        .expect("the +10 % plant is valid")
}

/// E8 reference period T_p (s).
pub const PERIOD: f64 = 2.5;
/// E8 reference amplitudes a = (15 mm, π/4, π/8).
pub const AMPLITUDE: [f64; 3] = [0.015, PI / 4.0, PI / 8.0];

/// q_d, q̇_d, q̈_d of E8 at time t: a_j(1 − cos(2πt/T_p)).
pub fn e8_reference(t: f64) -> ([f64; 3], [f64; 3], [f64; 3]) {
    let w = 2.0 * PI / PERIOD;
    let (s, c) = (w * t).sin_cos();
    (
        AMPLITUDE.map(|a| a * (1.0 - c)),
        AMPLITUDE.map(|a| a * w * s),
        AMPLITUDE.map(|a| a * w * w * c),
    )
}

/// The E8 disturbance τ_d(t) of eq. 78 (opposes u).
pub fn e8_disturbance(t: f64) -> [f64; 3] {
    let s = t.sin();
    [2.0 * s + 0.2, s + 0.1, 0.5 * s + 0.1]
}

/// One sample of a closed-loop run, handed to the observer.
pub struct Sample<'a> {
    pub k: usize,
    pub t: f64,
    pub q: &'a [f64],
    pub qd: &'a [f64],
    /// The plant's acceleration under τ(k) (and the disturbance).
    pub qdd: &'a [f64],
    pub output: &'a ControlOutput,
}

/// A reference: (q_d, q̇_d, q̈_d) at sample k, time t.
pub type Reference<'r> = dyn FnMut(usize, f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) + 'r;

/// The plant state of a closed loop.
#[derive(Clone, Debug, PartialEq)]
pub struct PlantState {
    pub q: Vec<f64>,
    pub qd: Vec<f64>,
    pub k: usize,
}

/// How a closed loop is sampled: control period T_s = `substeps`·h, plant step h (ZOH).
#[derive(Clone, Copy, Debug)]
pub struct Timing {
    pub h: f64,
    pub substeps: usize,
}

impl Timing {
    /// Controller and plant both at step h (the SPEC's "continuous" reference).
    pub fn continuous(h: f64) -> Self {
        Self { h, substeps: 1 }
    }
}

/// Runs `steps` control samples with controller and plant both at step h: τ(k) from the
/// controller, q̈ = ABA(q, q̇, τ − τ_d), q̇ += h q̈, q += h q̇. Returns early (with the error)
/// when the controller fails; `observe` sees every sample.
#[allow(clippy::too_many_arguments)]
pub fn run_loop(
    controller: &mut dyn Controller,
    plant: &Model,
    h: f64,
    steps: usize,
    state: &mut PlantState,
    reference: &mut Reference<'_>,
    disturbance: Option<fn(f64) -> [f64; 3]>,
    observe: impl FnMut(&Sample<'_>),
) -> Result<(), modex_control::ControlError> {
    run_sampled(
        controller,
        plant,
        Timing::continuous(h),
        steps,
        state,
        reference,
        disturbance,
        observe,
    )
}

/// [`run_loop`] with a control period of `timing.substeps` plant steps (τ held between
/// samples; the disturbance follows the plant's time). `state.k` counts plant steps.
#[allow(clippy::too_many_arguments)]
pub fn run_sampled(
    controller: &mut dyn Controller,
    plant: &Model,
    timing: Timing,
    steps: usize,
    state: &mut PlantState,
    reference: &mut Reference<'_>,
    disturbance: Option<fn(f64) -> [f64; 3]>,
    mut observe: impl FnMut(&Sample<'_>),
) -> Result<(), modex_control::ControlError> {
    let h = timing.h;
    let n = plant.nq();
    let mut data = Data::new(plant);
    let mut u = vec![0.0; n];
    for _ in 0..steps {
        let k = state.k;
        let t = k as f64 * h;
        let (q_ref, qd_ref, qdd_ref) = reference(k, t);
        let out = controller.step(&ControlInput {
            q: &state.q,
            qd: &state.qd,
            q_desired: &q_ref,
            qd_desired: &qd_ref,
            qdd_desired: &qdd_ref,
            sample_time: h * timing.substeps as f64,
        })?;
        let tau = out.tau.clone();
        for sub in 0..timing.substeps {
            let t = (state.k) as f64 * h;
            u.copy_from_slice(&tau);
            if let Some(d) = disturbance {
                let d = d(t);
                for i in 0..n {
                    u[i] -= d[i];
                }
            }
            let qdd = aba(plant, &mut data, &state.q, &state.qd, &u)
                .expect("the plant state stays finite")
                .to_vec();
            if sub == 0 {
                observe(&Sample {
                    k,
                    t,
                    q: &state.q,
                    qd: &state.qd,
                    qdd: &qdd,
                    output: controller.output(),
                });
            }
            for i in 0..n {
                state.qd[i] += h * qdd[i];
                state.q[i] += h * state.qd[i];
            }
            state.k += 1;
        }
    }
    Ok(())
}

/// The E8 reference as a [`Reference`].
pub fn e8_reference_fn(h: f64) -> impl FnMut(usize, f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    move |k, _| {
        let (a, b, c) = e8_reference(k as f64 * h);
        (a.to_vec(), b.to_vec(), c.to_vec())
    }
}
