//! The WDLS-OCA step, the bare least-squares solve and the integration allocate nothing once
//! the workspace exists (a counting global allocator, in its own test binary).

// Test helpers abort on a setup error; there is no caller to hand it to.
#![allow(clippy::unwrap_used)]

mod common;

use common::*;
use glam::DVec3;
use modex_kinematics::module::defaults;
use modex_kinematics::scene::{Obstacle, Scene};
use modex_kinematics::{Model, tool_pose};
use modex_lie::testing::{CountingAllocator, count_allocations as count};
use modex_redundancy::{LimitPolicy, Resolver, ResolverOptions, TaskSample, Wdls};

#[global_allocator]
static GLOBAL: CountingAllocator = CountingAllocator;

#[test]
fn wdls_oca_step_does_not_allocate() {
    // The counter works: a Vec allocates.
    assert!(count(|| drop(std::hint::black_box(vec![1u8; 16]))) > 0);
    for desc in [
        defaults::dissertation_7dof(),
        defaults::hyper_chain(10),
        defaults::hyper_chain(33),
    ] {
        let model = Model::from_description(&desc).unwrap();
        let n = model.nq();
        let q: Vec<f64> = (0..n).map(|i| 0.01 + 0.004 * i as f64).collect();
        // Balls 4 mm off the first two capsules (inside the surface of influence) and three
        // farther ones.
        let mut data = model.create_data();
        modex_kinematics::forward_kinematics(&model, &mut data, &q).unwrap();
        let mut obstacles = Vec::new();
        for k in 0..2 {
            let (a, b) = modex_kinematics::scene::capsule_segment(&model, &data, k).unwrap();
            let side = (b - a).normalize().any_orthonormal_vector();
            let c = (a + b) * 0.5 + side * (model.capsules[k].radius + 0.005 + 0.004);
            obstacles.push(Obstacle::ball(format!("near{k}"), c, 0.005).unwrap());
        }
        for i in 0..3 {
            obstacles.push(
                Obstacle::ball(
                    format!("far{i}"),
                    DVec3::new(0.3, 0.1 * i as f64, 0.2),
                    0.01,
                )
                .unwrap(),
            );
        }
        let scene = Scene { obstacles };
        let mut resolver = Resolver::new(&model, &scene, ResolverOptions::default()).unwrap();
        let target = TaskSample::hold(tool_pose(&model, &random_q(&model, 30, 0)).unwrap());
        let mut next = q.clone();
        let mut active = 0;
        let allocations = count(|| {
            for _ in 0..10 {
                active += resolver
                    .step(&model, &scene, &q, &target, 1e-3)
                    .unwrap()
                    .active_constraints;
                resolver
                    .bounds()
                    .integrate(&q, resolver.joint_velocity(), 1e-3, &mut next)
                    .unwrap();
            }
        });
        assert!(
            active >= 10,
            "{}: the obstacle rows were exercised ({active})",
            model.name
        );
        assert_eq!(allocations, 0, "{}: {allocations} allocations", model.name);
    }
}

#[test]
fn least_squares_solve_does_not_allocate() {
    let model = Model::from_description(&defaults::hyper_chain(10)).unwrap();
    let n = model.nq();
    let bounds = modex_redundancy::JointLimits::from_model(&model);
    let mut wdls = Wdls::new(n, 32).unwrap();
    wdls.set_damping(1e-3).unwrap();
    let rows: Vec<Vec<f64>> = (0..32)
        .map(|r| {
            (0..n)
                .map(|j| ((r * 7 + j * 3) % 11) as f64 - 5.0)
                .collect()
        })
        .collect();
    let q = vec![0.0; n];
    let allocations = count(|| {
        for m in [6, 20, 32] {
            wdls.clear();
            for (r, row) in rows.iter().enumerate().take(m) {
                wdls.push_row(row, r as f64, 1.0).unwrap();
            }
            std::hint::black_box(wdls.solve()[0]);
            wdls.solve_bounded(&bounds, &q, 1e-3, LimitPolicy::default())
                .unwrap();
        }
    });
    assert_eq!(allocations, 0);
}
