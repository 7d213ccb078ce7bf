//! One WDLS-OCA step on the 7-DOF robot among 5 obstacles, and pose IK on seeded reachable
//! targets (no obstacles) for the 7-DOF robot and the 10-module chain.

// A benchmark may abort on a setup error; there is no caller to hand it to.
#![allow(clippy::unwrap_used, clippy::print_stdout)]

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use glam::DVec3;
use modex_kinematics::module::defaults;
use modex_kinematics::scene::{Obstacle, Scene};
use modex_kinematics::{Model, tool_pose};
use modex_lie::Se3;
use modex_redundancy::{IkOptions, IkStatus, PoseIk, Resolver, ResolverOptions, TaskSample};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;

const COUNT: usize = 256;

fn random_q(model: &Model, item: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    rng.set_stream(item);
    let u: Vec<f64> = (0..model.nq()).map(|_| rng.random::<f64>()).collect();
    model.configuration_from_unit(&u)
}

/// Five balls around the arm's working region, two of them inside the surface of influence
/// of link 2 at the sampled configurations often enough to exercise the obstacle rows.
fn five_obstacles() -> Scene {
    let balls = [
        (DVec3::new(0.0328, 0.0478, 0.3056), 0.008),
        (DVec3::new(0.035, 0.0, 0.25), 0.01),
        (DVec3::new(-0.04, 0.02, 0.30), 0.01),
        (DVec3::new(0.0, -0.045, 0.12), 0.01),
        (DVec3::new(0.06, 0.06, 0.40), 0.015),
    ];
    Scene {
        obstacles: balls
            .iter()
            .enumerate()
            .map(|(i, (c, r))| Obstacle::ball(format!("o{i}"), *c, *r).unwrap())
            .collect(),
    }
}

fn bench_step(c: &mut Criterion) {
    let model = Model::from_description(&defaults::dissertation_7dof()).unwrap();
    let scene = five_obstacles();
    let mut resolver = Resolver::new(&model, &scene, ResolverOptions::default()).unwrap();
    let states: Vec<(Vec<f64>, TaskSample)> = (0..COUNT as u64)
        .map(|i| {
            let q = random_q(&model, i);
            let mut goal = random_q(&model, 10_000 + i);
            for (g, x) in goal.iter_mut().zip(&q) {
                *g = x + 0.05 * (*g - x);
            }
            (q, TaskSample::hold(tool_pose(&model, &goal).unwrap()))
        })
        .collect();
    let mut active = 0;
    for (q, s) in &states {
        active += resolver
            .step(&model, &scene, q, s, 1e-3)
            .unwrap()
            .active_constraints;
    }
    println!(
        "wdls_oca_step: {:.2} active obstacle rows per step on average",
        active as f64 / COUNT as f64
    );
    let mut k = 0;
    c.bench_function("wdls_oca_step/7dof-5-obstacles", |b| {
        b.iter(|| {
            k = (k + 1) % COUNT;
            let (q, s) = &states[k];
            let out = resolver
                .step(&model, &scene, black_box(q), black_box(s), 1e-3)
                .unwrap();
            black_box(out.position_error);
        })
    });
}

fn bench_ik(c: &mut Criterion) {
    let mut g = c.benchmark_group("pose_ik");
    for (name, desc) in [
        ("7dof", defaults::dissertation_7dof()),
        ("hyper-10", defaults::hyper_chain(10)),
    ] {
        let model = Model::from_description(&desc).unwrap();
        let scene = Scene::default();
        let mut ik = PoseIk::new(&model, IkOptions::default()).unwrap();
        let targets: Vec<Se3> = (0..COUNT as u64)
            .map(|i| tool_pose(&model, &random_q(&model, i)).unwrap())
            .collect();
        let home = vec![0.0; model.nq()];
        let mut times = Vec::with_capacity(COUNT);
        let mut converged = 0;
        for t in &targets {
            let start = std::time::Instant::now();
            let r = ik.solve(&model, &scene, t, &home).unwrap();
            times.push(start.elapsed().as_secs_f64());
            converged += usize::from(r.status == IkStatus::Converged);
        }
        times.sort_by(f64::total_cmp);
        println!(
            "pose_ik/{name}: success {converged}/{COUNT}; single-pass median {:.2} µs, p99 {:.2} µs",
            times[COUNT / 2] * 1e6,
            times[COUNT * 99 / 100] * 1e6
        );
        let mut k = 0;
        g.bench_function(BenchmarkId::from_parameter(name), |b| {
            b.iter(|| {
                k = (k + 1) % COUNT;
                let r = ik
                    .solve(&model, &scene, black_box(&targets[k]), &home)
                    .unwrap();
                black_box(r.position_error);
            })
        });
    }
    g.finish();
}

criterion_group!(benches, bench_step, bench_ik);
criterion_main!(benches, parts);

fn bench_parts(c: &mut Criterion) {
    use modex_kinematics::scene::link_obstacle_distances;
    let model = Model::from_description(&defaults::dissertation_7dof()).unwrap();
    let scene = five_obstacles();
    let mut data = model.create_data();
    let q = random_q(&model, 3);
    let mut out = Vec::with_capacity(64);
    modex_kinematics::forward_kinematics(&model, &mut data, &q).unwrap();
    c.bench_function("parts/distances", |b| {
        b.iter(|| {
            link_obstacle_distances(&model, &data, &scene, &mut out).unwrap();
            black_box(out[0].distance);
        })
    });
    c.bench_function("parts/jacobian_tip", |b| {
        b.iter(|| {
            black_box(modex_kinematics::jacobian_tip(&model, &mut data, black_box(&q)).unwrap()[0]);
        })
    });
    let empty = Scene::default();
    let mut resolver = Resolver::new(&model, &empty, ResolverOptions::default()).unwrap();
    let s = TaskSample::hold(tool_pose(&model, &random_q(&model, 4)).unwrap());
    c.bench_function("parts/step_no_obstacles", |b| {
        b.iter(|| {
            black_box(
                resolver
                    .step(&model, &empty, black_box(&q), &s, 1e-3)
                    .unwrap()
                    .position_error,
            );
        })
    });
}
criterion_group!(parts, bench_parts);
