//! LQR tracking in closed loop: on the exact model it stays on the reference, and the plant
//! step linearised about the reference (`StepLinearisation`, independent of the controller's
//! continuous-time design) is contracted by the feedback, A − B K, where the open loop is not.

// Test helpers abort on a setup error; there is no caller to hand it to.
#![allow(clippy::unwrap_used)]

use modex_control::{ControlInput, Controller, Lqr, LqrParams};
use modex_dynamics::Data;
use modex_kinematics::Model;
use modex_kinematics::module::defaults;
use modex_sim::{
    CosineReference, Integrator, LoopOptions, NoDisturbance, Plant, StepLinearisation,
    run_closed_loop,
};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn matmul(a: &[f64], b: &[f64], n: usize, k: usize, m: usize) -> Vec<f64> {
    let mut c = vec![0.0; n * m];
    for i in 0..n {
        for j in 0..m {
            c[i * m + j] = (0..k).map(|l| a[i * k + l] * b[l * m + j]).sum();
        }
    }
    c
}

/// ‖M^(2^squarings)‖_F of the square `m` (w × w).
fn power_norm(m: &[f64], w: usize, squarings: usize) -> f64 {
    let mut p = m.to_vec();
    for _ in 0..squarings {
        p = matmul(&p, &p, w, w, w);
    }
    p.iter().map(|x| x * x).sum::<f64>().sqrt()
}

#[test]
fn on_the_exact_model_lqr_stays_on_the_reference() {
    // E8's module and reference, the plant equal to the nominal model, no disturbance: the
    // feed-forward alone would track up to the integrator's error, and the feedback holds it.
    let model = Model::from_description(&modex_sim::e8::description()).unwrap();
    let mut plant = Plant::new(&model, &[0.0; 3], &[0.0; 3]).unwrap();
    let mut lqr = Lqr::new(&model, LqrParams::e8()).unwrap();
    let options = LoopOptions::continuous(2.5);
    let report = run_closed_loop(
        &mut plant,
        &mut lqr,
        &CosineReference::e8(),
        &mut NoDisturbance,
        &options,
    )
    .unwrap();
    assert!(report.completed(), "{:?}", report.status);
    for (j, m) in report.joints.iter().enumerate() {
        assert!(m.max_error < 1e-6, "joint {j}: max |e| = {:e}", m.max_error);
    }
}

#[test]
fn the_feedback_contracts_the_linearised_plant_step() {
    let model = Model::from_description(&defaults::dissertation_7dof()).unwrap();
    let n = model.nq();
    let w = 2 * n;
    let mut data = Data::new(&model);
    let mut lin = StepLinearisation::new(&model);
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for draw in 0..6 {
        let q_d: Vec<f64> = (0..n).map(|_| rng.random_range(-0.4..0.4)).collect();
        let qd_d: Vec<f64> = (0..n).map(|_| rng.random_range(-0.3..0.3)).collect();
        let qdd_d: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
        let mut lqr = Lqr::new(&model, LqrParams::e9()).unwrap();
        let out = lqr
            .step(&ControlInput {
                q: &q_d,
                qd: &qd_d,
                q_desired: &q_d,
                qd_desired: &qd_d,
                qdd_desired: &qdd_d,
                sample_time: 1e-4,
            })
            .unwrap();
        let tau_ff = out.equivalent.clone();
        let gain = lqr.gain().to_vec();
        for integrator in [Integrator::SemiImplicitEuler, Integrator::Rk4] {
            let h = 1e-4;
            lin.compute(&model, &mut data, integrator, h, &q_d, &qd_d, &tau_ff)
                .unwrap();
            // δx⁺ = (A − B K) δx under τ = τ_ff − K δx.
            let bk = matmul(lin.b(), &gain, w, n, w);
            let closed: Vec<f64> = lin.a().iter().zip(&bk).map(|(a, b)| a - b).collect();
            // 2^12 steps = 0.41 s: the open loop (a double integrator under gravity) grows, the
            // closed loop (poles ≥ 30 rad/s deep) decays by orders of magnitude.
            let open = power_norm(lin.a(), w, 12);
            let contracted = power_norm(&closed, w, 12);
            assert!(open > 1.0, "draw {draw} {integrator:?}: open loop {open:e}");
            assert!(
                contracted < 1e-3,
                "draw {draw} {integrator:?}: closed loop ‖(A − BK)^4096‖ = {contracted:e}"
            );
        }
    }
}
