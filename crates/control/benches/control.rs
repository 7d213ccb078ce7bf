//! One control step on the dissertation's 7-DOF robot, nominal-model terms included: SMC with
//! the sign switch, BELBIC-SMC Law B (E9 gains) and LQR tracking (its gain held, and re-solved
//! at every sample: ABA derivatives + a 14-state Riccati equation), next to the bare RNEA pass
//! they all contain.
//! States are seeded (`ChaCha8Rng::seed_from_u64(0)`, one stream per state).

// A benchmark may abort on a setup error; there is no caller to hand it to.
#![allow(clippy::unwrap_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use modex_control::{BelbicSmcLawBParams, ControlInput, ControllerParams, LqrParams, SmcParams};
use modex_dynamics::{Data, rnea};
use modex_kinematics::dissertation_7dof;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;

const COUNT: usize = 64;

/// Measured state and reference per sample: q, q̇, q_d, q̇_d, q̈_d.
struct Samples {
    n: usize,
    rows: Vec<[Vec<f64>; 5]>,
}

fn samples(model: &modex_kinematics::Model) -> Samples {
    let n = model.nq();
    let rows = (0..COUNT)
        .map(|item| {
            let mut rng = ChaCha8Rng::seed_from_u64(0);
            rng.set_stream(item as u64);
            let u: Vec<f64> = (0..n).map(|_| rng.random::<f64>()).collect();
            let q = model.configuration_from_unit(&u);
            let q_d: Vec<f64> = q
                .iter()
                .map(|x| x + rng.random_range(-0.01..0.01))
                .collect();
            let mut vel = || {
                (0..n)
                    .map(|_| rng.random_range(-1.0..1.0))
                    .collect::<Vec<f64>>()
            };
            let (qd, qd_d, qdd_d) = (vel(), vel(), vel());
            [q, qd, q_d, qd_d, qdd_d]
        })
        .collect();
    Samples { n, rows }
}

fn bench(c: &mut Criterion) {
    let model = dissertation_7dof();
    let s = samples(&model);
    let mut g = c.benchmark_group("control_step_7dof");
    for (name, params) in [
        ("smc-sign", ControllerParams::Smc(SmcParams::e9())),
        (
            "belbic-smc-law-b",
            ControllerParams::BelbicSmcLawB(BelbicSmcLawBParams::e9()),
        ),
        (
            "lqr-gain-held",
            ControllerParams::Lqr(LqrParams {
                gain_period: f64::MAX,
                ..LqrParams::e9()
            }),
        ),
        (
            "lqr-gain-solved",
            ControllerParams::Lqr(LqrParams {
                gain_period: 0.0,
                ..LqrParams::e9()
            }),
        ),
    ] {
        let mut controller = params.build(&model).unwrap();
        let mut k = 0;
        g.bench_function(name, |b| {
            b.iter(|| {
                k = (k + 1) % COUNT;
                let [q, qd, q_d, qd_d, qdd_d] = &s.rows[k];
                let out = controller
                    .step(&ControlInput {
                        q: black_box(q),
                        qd: black_box(qd),
                        q_desired: black_box(q_d),
                        qd_desired: black_box(qd_d),
                        qdd_desired: black_box(qdd_d),
                        sample_time: 1e-5,
                    })
                    .unwrap();
                black_box(out.tau[s.n - 1]);
            });
        });
    }
    let mut data = Data::new(&model);
    let mut k = 0;
    g.bench_function("rnea-only", |b| {
        b.iter(|| {
            k = (k + 1) % COUNT;
            let [q, qd, _, _, qdd_d] = &s.rows[k];
            black_box(
                rnea(
                    &model,
                    &mut data,
                    black_box(q),
                    black_box(qd),
                    black_box(qdd_d),
                )
                .unwrap()[0],
            );
        });
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
