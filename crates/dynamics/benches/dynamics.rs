//! RNEA, CRBA, ABA, nonlinear effects, gravity and the Coriolis matrix on the 7-DOF robot and
//! on 5-, 10-, 33- and 100-module chains (seeded states); the analytical derivatives and M⁻¹ on
//! the 7-DOF robot, hyper-10 and hyper-100.

// A benchmark may abort on a setup error; there is no caller to hand it to.
#![allow(clippy::unwrap_used)]

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use modex_dynamics::{
    Data, aba, aba_derivatives, coriolis_matrix, crba, generalized_gravity, gravity_derivative,
    minverse, nonlinear_effects, rnea, rnea_derivatives,
};
use modex_kinematics::Model;
use modex_kinematics::module::defaults;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;

fn robots() -> Vec<(String, Model)> {
    defaults::benchmark_robots()
        .into_iter()
        .map(|(name, d)| (name, Model::from_description(&d).unwrap()))
        .collect()
}

struct States {
    n: usize,
    q: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
}

const COUNT: usize = 64;

fn states(model: &Model) -> States {
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let n = model.nq();
    let mut s = States {
        n,
        q: Vec::new(),
        v: Vec::new(),
        a: Vec::new(),
    };
    for _ in 0..COUNT {
        let u: Vec<f64> = (0..n).map(|_| rng.random::<f64>()).collect();
        s.q.extend(model.configuration_from_unit(&u));
        s.v.extend((0..n).map(|_| rng.random_range(-1.5..1.5)));
        s.a.extend((0..n).map(|_| rng.random_range(-3.0..3.0)));
    }
    s
}

fn bench(c: &mut Criterion) {
    let algorithms = [
        "rnea",
        "crba",
        "aba",
        "nonlinear_effects",
        "gravity",
        "coriolis_matrix",
    ];
    for name in algorithms {
        let mut g = c.benchmark_group(name);
        for (robot, model) in robots() {
            let s = states(&model);
            let mut data = Data::new(&model);
            let n = s.n;
            let mut k = 0;
            g.bench_function(BenchmarkId::from_parameter(&robot), |b| {
                b.iter(|| {
                    k = (k + 1) % COUNT;
                    let (q, v, a) = (
                        black_box(&s.q[k * n..(k + 1) * n]),
                        black_box(&s.v[k * n..(k + 1) * n]),
                        black_box(&s.a[k * n..(k + 1) * n]),
                    );
                    let out = match name {
                        "rnea" => rnea(&model, &mut data, q, v, a).unwrap(),
                        "crba" => crba(&model, &mut data, q).unwrap(),
                        "aba" => aba(&model, &mut data, q, v, a).unwrap(),
                        "nonlinear_effects" => nonlinear_effects(&model, &mut data, q, v).unwrap(),
                        "gravity" => generalized_gravity(&model, &mut data, q).unwrap(),
                        _ => coriolis_matrix(&model, &mut data, q, v).unwrap(),
                    };
                    black_box(out[0]);
                })
            });
        }
        g.finish();
    }
}

/// The derivatives cost O(n²) (and a 301-DOF call milliseconds): three robots suffice.
fn bench_derivatives(c: &mut Criterion) {
    let algorithms = [
        "rnea_derivatives",
        "aba_derivatives",
        "minverse",
        "gravity_derivative",
    ];
    for name in algorithms {
        let mut g = c.benchmark_group(name);
        for (robot, model) in robots()
            .into_iter()
            .filter(|(r, _)| ["7dof", "hyper-10", "hyper-100"].contains(&r.as_str()))
        {
            let s = states(&model);
            let mut data = Data::new(&model);
            let n = s.n;
            let mut k = 0;
            g.bench_function(BenchmarkId::from_parameter(&robot), |b| {
                b.iter(|| {
                    k = (k + 1) % COUNT;
                    let (q, v, a) = (
                        black_box(&s.q[k * n..(k + 1) * n]),
                        black_box(&s.v[k * n..(k + 1) * n]),
                        black_box(&s.a[k * n..(k + 1) * n]),
                    );
                    let out = match name {
                        "rnea_derivatives" => {
                            rnea_derivatives(&model, &mut data, q, v, a).unwrap().0
                        }
                        "aba_derivatives" => aba_derivatives(&model, &mut data, q, v, a).unwrap().0,
                        "minverse" => minverse(&model, &mut data, q).unwrap(),
                        _ => gravity_derivative(&model, &mut data, q).unwrap(),
                    };
                    black_box(out[0]);
                })
            });
        }
        g.finish();
    }
}

criterion_group!(benches, bench, bench_derivatives);
criterion_main!(benches);
