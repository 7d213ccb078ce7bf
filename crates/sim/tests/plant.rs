//! The plant and its integrators: energy conservation in free motion, RK4 vs adaptive
//! Dormand–Prince, bit-identical restore, the divergence guard, the pre-flight check, the
//! disturbances of eqs. 78–79, and no allocation per step.

use modex_dynamics::{kinetic_energy, potential_energy};
use modex_kinematics::module::defaults;
use modex_kinematics::{Model, RobotDescription};
use modex_lie::testing::{CountingAllocator, count_allocations};
use modex_sim::disturbance::{CaseStudyDisturbance, Disturbance, SingleLinkDisturbance};
use modex_sim::guard::preflight_step_check;
use modex_sim::{
    AdaptiveOptions, AdaptiveStatus, DivergenceGuard, Integrator, Plant, integrate_adaptive,
};

#[global_allocator]
static ALLOC: CountingAllocator = CountingAllocator;

fn seven_dof() -> Model {
    modex_kinematics::dissertation_7dof()
}

/// The single 3-DOF module of SPEC E8 (§1.4): l = (90, 90, 100) mm, m = (0.35, 0.30, 0.30) kg.
fn single_link() -> Model {
    Model::from_description(&RobotDescription {
        name: "single-link".into(),
        base_translation: [0.0; 3],
        base_rpy: [0.0; 3],
        gravity: [0.0, 0.0, -9.81],
        modules: vec![defaults::extendable3(
            [0.09, 0.09, 0.10],
            [0.35, 0.30, 0.30],
        )],
    })
    .expect("the E8 module is valid")
}

fn energy(plant: &mut Plant<'_>) -> f64 {
    let model = plant.model();
    let (q, qd) = (plant.q().to_vec(), plant.qd().to_vec());
    let data = plant.data_mut();
    kinetic_energy(model, data, &q, &qd).expect("valid state")
        + potential_energy(model, data, &q).expect("valid state")
}

const Q0: [f64; 7] = [0.01, 0.3, 0.35, 0.02, -0.5, 0.4, 0.2];
const QD0: [f64; 7] = [0.01, 0.5, -0.4, -0.02, 0.7, 0.3, -0.6];

#[test]
fn free_motion_conserves_energy() {
    let model = seven_dof();
    let zero = [0.0; 7];
    // RK4 at 1e-4 s over 0.5 s: SPEC check 28 asks ≤ 1e-8 relative drift.
    let mut rk4 = Plant::new(&model, &Q0, &QD0).unwrap();
    let e0 = energy(&mut rk4);
    for _ in 0..5000 {
        rk4.step(Integrator::Rk4, 1e-4, &zero).unwrap();
    }
    let drift_rk4 = ((energy(&mut rk4) - e0) / e0).abs();
    assert!(drift_rk4 <= 1e-8, "RK4 drift {drift_rk4:e}");
    // Semi-implicit Euler is symplectic: bounded, first-order energy error.
    let mut euler = Plant::new(&model, &Q0, &QD0).unwrap();
    let mut worst: f64 = 0.0;
    for _ in 0..50_000 {
        euler
            .step(Integrator::SemiImplicitEuler, 1e-5, &zero)
            .unwrap();
        if euler.steps().is_multiple_of(1000) {
            worst = worst.max(((energy(&mut euler) - e0) / e0).abs());
        }
    }
    assert!(worst < 1e-3, "semi-implicit Euler drift {worst:e}");
    // The adaptive integrator at tight tolerance agrees with RK4 to its error level.
    let mut dp = Plant::new(&model, &Q0, &QD0).unwrap();
    let report = integrate_adaptive(&mut dp, 0.5, &AdaptiveOptions::default(), |_, _, _, tau| {
        tau.fill(0.0)
    })
    .unwrap();
    assert_eq!(report.status, AdaptiveStatus::Reached);
    assert!((dp.time() - 0.5).abs() < 1e-15);
    let diff = dp
        .q()
        .iter()
        .zip(rk4.q())
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(diff < 1e-7, "Dormand–Prince vs RK4: {diff:e}");
    let drift_dp = ((energy(&mut dp) - e0) / e0).abs();
    assert!(drift_dp < 1e-7, "Dormand–Prince drift {drift_dp:e}");
    println!(
        "energy drift over 0.5 s: RK4 {drift_rk4:.1e}, semi-implicit Euler {worst:.1e}, DP5(4) {drift_dp:.1e} ({} steps, {} rejected)",
        report.accepted, report.rejected
    );
}

#[test]
fn a_restored_run_continues_bit_identically() {
    let model = seven_dof();
    let tau = [0.1, 0.0, -0.05, 0.2, 0.01, 0.0, 0.003];
    let mut a = Plant::new(&model, &Q0, &QD0).unwrap();
    for _ in 0..500 {
        a.step(Integrator::Rk4, 1e-4, &tau).unwrap();
    }
    let saved = a.state();
    let mut b = Plant::new(&model, &[0.0; 7], &[0.0; 7]).unwrap();
    b.restore(&saved).unwrap();
    for _ in 0..500 {
        a.step(Integrator::Rk4, 1e-4, &tau).unwrap();
        b.step(Integrator::Rk4, 1e-4, &tau).unwrap();
    }
    assert_eq!(a.state(), b.state());
    assert!(
        b.restore(&modex_sim::PlantState {
            q: vec![0.0; 3],
            ..saved
        })
        .is_err()
    );
}

#[test]
fn the_guard_stops_an_unstable_run_at_the_first_bad_step() {
    // A PD law far too stiff for the step: semi-implicit Euler is unstable for h·ω > 2.
    let model = seven_dof();
    let mut plant = Plant::new(&model, &Q0, &[0.0; 7]).unwrap();
    let guard = DivergenceGuard::default();
    let (kp, kd, h) = (1e4, 10.0, 1e-3);
    let mut tau = [0.0; 7];
    let mut caught = None;
    let mut first_bad = None;
    for step in 1..=100_000u64 {
        for i in 0..7 {
            tau[i] = -kp * plant.q()[i] - kd * plant.qd()[i];
        }
        plant.step(Integrator::SemiImplicitEuler, h, &tau).unwrap();
        // Independent detection: the first step with any non-finite or huge entry.
        let state_bad = plant
            .q()
            .iter()
            .chain(plant.qd())
            .chain(&tau)
            .any(|x| !x.is_finite() || x.abs() > 1e10);
        if state_bad && first_bad.is_none() {
            first_bad = Some(step);
        }
        if let Some(d) = guard.check(plant.time(), step, h, plant.q(), plant.qd(), &tau) {
            caught = Some(d);
            break;
        }
    }
    let d = caught.expect("the run diverges");
    // τ is computed from the state before the step: the guard may see a bad τ one step
    // after the state, never later.
    assert!(d.step <= first_bad.expect("a bad value exists") + 1, "{d}");
    assert!(d.step >= first_bad.expect("a bad value exists"));
    assert!(d.suggested_step < h);
    println!("{d}");
    // A stable step does not trigger it.
    let mut plant = Plant::new(&model, &Q0, &[0.0; 7]).unwrap();
    for step in 1..=2000u64 {
        for i in 0..7 {
            tau[i] = -0.5 * plant.q()[i] - 0.05 * plant.qd()[i];
        }
        plant
            .step(Integrator::SemiImplicitEuler, 1e-5, &tau)
            .unwrap();
        assert!(
            guard
                .check(plant.time(), step, 1e-5, plant.q(), plant.qd(), &tau)
                .is_none()
        );
    }
    assert!(guard.check_energy(0.0, 0, 1e-3, f64::NAN).is_some());
}

#[test]
fn preflight_warns_for_the_roll_joint_at_one_millisecond() {
    // SPEC §2.10: k = 2 N·m on the roll joint (m ≈ 1.6e-4 kg·m²) gives a band of ~12 rad/s
    // at T_s = 1 ms and ~0.12 rad/s at 1e-5 s.
    let model = single_link();
    let gains = [4.0, 2.0, 1.5];
    let q = [0.0; 3];
    let coarse = preflight_step_check(&model, &q, &gains, 1e-3, 1.0).unwrap();
    assert!(
        coarse.iter().any(|w| w.joint == 1 && w.band > 5.0),
        "{coarse:?}"
    );
    let roll = coarse.iter().find(|w| w.joint == 1).expect("roll warns");
    assert!(
        (roll.inertia - 1.6e-4).abs() < 0.3e-4,
        "roll inertia {}",
        roll.inertia
    );
    let fine = preflight_step_check(&model, &q, &gains, 1e-5, 1.0).unwrap();
    assert!(fine.is_empty(), "{fine:?}");
    assert!(preflight_step_check(&model, &q, &gains, -1.0, 1.0).is_err());
    assert!(preflight_step_check(&model, &q, &gains[..2], 1e-3, 1.0).is_err());
}

#[test]
fn disturbances_follow_eqs_78_and_79() {
    let mut d = SingleLinkDisturbance;
    let mut out = [0.0; 3];
    d.torque(1.0, &mut out);
    let s = 1.0_f64.sin();
    assert_eq!(out, [2.0 * s + 0.2, s + 0.1, 0.5 * s + 0.1]);
    // Eq. 79: the random factors hold for 1 ms and depend on (seed, t) only.
    let mut fine = CaseStudyDisturbance::new(1, 1e-3);
    let mut coarse = CaseStudyDisturbance::new(1, 1e-3);
    let (mut a, mut b) = ([0.0; 7], [0.0; 7]);
    for k in 0..4000 {
        let t = k as f64 * 1e-5;
        fine.torque(t, &mut a);
        if k % 10 == 0 {
            coarse.torque(t, &mut b);
            assert_eq!(a, b, "t = {t}");
        }
    }
    // Deterministic columns (1 and 4) and the bound |T_d2| ≤ t.
    let t = 0.0345;
    fine.torque(t, &mut a);
    assert_eq!(a[0], 2.0 * t * (5.0 * t).sin() + 0.01);
    assert_eq!(a[0], a[3]);
    assert!(a[1].abs() <= t);
    // Held within an interval, redrawn across it; reset replays.
    let (mut x, mut y) = ([0.0; 7], [0.0; 7]);
    fine.torque(0.0101, &mut x);
    fine.torque(0.0109, &mut y);
    assert_eq!(
        x[1] / (0.0101 * 0.0101_f64.sin()),
        y[1] / (0.0109 * 0.0109_f64.sin())
    );
    fine.reset();
    let mut z = [0.0; 7];
    fine.torque(0.0101, &mut z);
    assert_eq!(x, z);
    let mut other = CaseStudyDisturbance::new(2, 1e-3);
    other.torque(0.0101, &mut z);
    assert_ne!(x, z);
}

#[test]
fn a_step_does_not_allocate() {
    let model = seven_dof();
    let tau = [0.0; 7];
    let mut plant = Plant::new(&model, &Q0, &QD0).unwrap();
    plant.step(Integrator::Rk4, 1e-4, &tau).unwrap();
    let n = count_allocations(|| {
        for _ in 0..100 {
            plant
                .step(Integrator::SemiImplicitEuler, 1e-5, &tau)
                .unwrap();
            plant.step(Integrator::Rk4, 1e-4, &tau).unwrap();
        }
    });
    assert_eq!(n, 0);
}

#[test]
fn adaptive_integration_reports_a_blow_up_as_a_status_and_keeps_its_progress() {
    let model = seven_dof();
    let mut plant = Plant::new(&model, &Q0, &QD0).unwrap();
    // A torque that turns NaN after 0.1 s.
    let report = integrate_adaptive(
        &mut plant,
        1.0,
        &AdaptiveOptions::default(),
        |t, _, _, tau| tau.fill(if t > 0.1 { f64::NAN } else { 0.0 }),
    )
    .unwrap();
    assert_eq!(report.status, AdaptiveStatus::NonFinite, "{report:?}");
    // The accepted progress up to the blow-up is kept in the plant, finite.
    assert!(
        plant.time() > 0.09 && plant.time() <= 0.1 + 1e-12,
        "t = {}",
        plant.time()
    );
    assert!(plant.q().iter().all(|v| v.is_finite()));
}

#[test]
fn a_closed_loop_refuses_a_plant_with_a_foreign_clock() {
    use modex_sim::{CosineReference, LoopOptions, NoDisturbance, run_closed_loop};
    let desc = modex_kinematics::module::defaults::hyper_chain(1);
    let model = Model::from_description(&desc).unwrap();
    let mut plant = Plant::new(&model, &[0.0; 4], &[0.0; 4]).unwrap();
    // Advanced at another step: steps·h no longer equals the plant's time.
    plant
        .step(Integrator::SemiImplicitEuler, 1e-3, &[0.0; 4])
        .unwrap();
    let mut smc = modex_control::Smc::new(
        &model,
        modex_control::SmcParams {
            sliding_slope: vec![5.0; 4],
            switching_gain: vec![1.0; 4],
            switching: modex_control::SwitchingFunction::Sign,
        },
    )
    .unwrap();
    let reference = CosineReference {
        amplitude: vec![0.0; 4],
        period: 1.0,
    };
    let err = run_closed_loop(
        &mut plant,
        &mut smc,
        &reference,
        &mut NoDisturbance,
        &LoopOptions::continuous(0.01),
    )
    .unwrap_err();
    assert!(err.to_string().contains("plant time"), "{err}");
}
