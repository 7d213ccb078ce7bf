//! The step linearisation against central differences of the step itself, for both
//! integrators, on the dissertation's arm, a 16-joint chain and a random robot; and the
//! computation allocates nothing once its buffers exist.

// Test helpers abort on a setup error; there is no caller to hand it to.
#![allow(clippy::unwrap_used)]

use modex_kinematics::Model;
use modex_kinematics::module::defaults;
use modex_lie::testing::{CountingAllocator, count_allocations};
use modex_sim::{Integrator, Plant, PlantState, StepLinearisation};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

/// x⁺ = (q⁺, q̇⁺) of one step from (q, q̇) under τ.
fn step(plant: &mut Plant<'_>, integrator: Integrator, h: f64, x: &[f64], tau: &[f64]) -> Vec<f64> {
    let n = tau.len();
    plant
        .restore(&PlantState {
            time: 0.0,
            steps: 0,
            q: x[..n].to_vec(),
            qd: x[n..].to_vec(),
        })
        .unwrap();
    plant.step(integrator, h, tau).unwrap();
    [plant.q(), plant.qd()].concat()
}

fn robots() -> Vec<(String, Model)> {
    let mut out = vec![
        (
            "dissertation-7dof".to_string(),
            Model::from_description(&defaults::dissertation_7dof()).unwrap(),
        ),
        (
            "hyper-5".to_string(),
            Model::from_description(&defaults::hyper_chain(5)).unwrap(),
        ),
    ];
    // A random robot of the property strategies (proptest's deterministic runner: seeded).
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    for k in 0..2 {
        let model = proptest::strategy::Strategy::new_tree(
            &modex_kinematics::strategies::model(3),
            &mut runner,
        )
        .unwrap();
        out.push((
            format!("random-{k}"),
            proptest::strategy::ValueTree::current(&model),
        ));
    }
    out
}

#[test]
fn a_and_b_match_central_differences_of_the_step() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut worst: f64 = 0.0;
    for (name, model) in robots() {
        let n = model.nq();
        let mut plant = Plant::new(&model, &vec![0.0; n], &vec![0.0; n]).unwrap();
        let mut lin = StepLinearisation::new(&model);
        for (integrator, h) in [
            (Integrator::SemiImplicitEuler, 1e-3),
            (Integrator::Rk4, 2e-3),
        ] {
            for _ in 0..4 {
                let u: Vec<f64> = (0..n).map(|_| rng.random::<f64>()).collect();
                let q = model.configuration_from_unit(&u);
                let qd: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
                let tau: Vec<f64> = (0..n).map(|_| rng.random_range(-0.5..0.5)).collect();
                let x = [q.clone(), qd.clone()].concat();
                plant
                    .restore(&PlantState {
                        time: 0.0,
                        steps: 0,
                        q: q.clone(),
                        qd: qd.clone(),
                    })
                    .unwrap();
                plant.linearise_step(integrator, h, &tau, &mut lin).unwrap();
                let (a, b) = (lin.a().to_vec(), lin.b().to_vec());
                let eps = 1e-6;
                // Column j of A (j < 2n) or of B (j ≥ 2n) by central differences.
                for j in 0..3 * n {
                    let (mut xp, mut xm, mut tp, mut tm) =
                        (x.clone(), x.clone(), tau.clone(), tau.clone());
                    if j < 2 * n {
                        xp[j] += eps;
                        xm[j] -= eps;
                    } else {
                        tp[j - 2 * n] += eps;
                        tm[j - 2 * n] -= eps;
                    }
                    let fp = step(&mut plant, integrator, h, &xp, &tp);
                    let fm = step(&mut plant, integrator, h, &xm, &tm);
                    for r in 0..2 * n {
                        let fd = (fp[r] - fm[r]) / (2.0 * eps);
                        let exact = if j < 2 * n {
                            a[r * 2 * n + j]
                        } else {
                            b[r * n + j - 2 * n]
                        };
                        let err = (fd - exact).abs() / exact.abs().max(1.0);
                        worst = worst.max(err);
                        assert!(
                            err <= 1e-6,
                            "{name} {integrator:?} entry ({r}, {j}): exact {exact} vs FD {fd}"
                        );
                    }
                }
            }
        }
    }
    println!("step linearisation vs central differences: worst relative error {worst:e}");
    // Not a vacuous comparison: the worst difference is rounding of the differences, not zero.
    assert!(worst > 0.0);
}

#[test]
fn linearising_allocates_nothing_once_the_buffers_exist() {
    let model = Model::from_description(&defaults::dissertation_7dof()).unwrap();
    let n = model.nq();
    let mut plant = Plant::new(&model, &vec![0.1; n], &vec![0.2; n]).unwrap();
    let mut lin = StepLinearisation::new(&model);
    let tau = vec![0.05; n];
    for integrator in [Integrator::SemiImplicitEuler, Integrator::Rk4] {
        plant
            .linearise_step(integrator, 1e-3, &tau, &mut lin)
            .unwrap();
        let made = count_allocations(|| {
            plant
                .linearise_step(integrator, 1e-3, &tau, &mut lin)
                .unwrap();
        });
        assert_eq!(made, 0, "{integrator:?}");
    }
}

#[test]
fn bad_inputs_are_errors_naming_the_field() {
    let model = Model::from_description(&defaults::dissertation_7dof()).unwrap();
    let other = Model::from_description(&defaults::hyper_chain(3)).unwrap();
    let n = model.nq();
    let mut data = modex_dynamics::Data::new(&model);
    let mut lin = StepLinearisation::new(&model);
    let ok = vec![0.0; n];
    let mut bad = ok.clone();
    bad[3] = f64::NAN;
    let e = lin
        .compute(&model, &mut data, Integrator::Rk4, 1e-3, &ok, &bad, &ok)
        .unwrap_err();
    assert!(e.to_string().contains("qd[3]"), "{e}");
    let e = lin
        .compute(&model, &mut data, Integrator::Rk4, 0.0, &ok, &ok, &ok)
        .unwrap_err();
    assert!(e.to_string().contains('h'), "{e}");
    let e = lin
        .compute(
            &model,
            &mut data,
            Integrator::Rk4,
            1e-3,
            &ok,
            &ok,
            &ok[..n - 1],
        )
        .unwrap_err();
    assert!(e.to_string().contains("tau"), "{e}");
    let mut other_data = modex_dynamics::Data::new(&other);
    let z = vec![0.0; other.nq()];
    let e = lin
        .compute(&other, &mut other_data, Integrator::Rk4, 1e-3, &z, &z, &z)
        .unwrap_err();
    assert!(e.to_string().contains("another model"), "{e}");
}
