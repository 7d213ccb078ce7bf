//! Closed-loop cost: one step on the 7-DOF robot (SMC with the nominal-model terms, then one
//! semi-implicit Euler plant step) — compare with MuJoCo's `mj_step` through
//! `cargo xtask bench --vs mujoco` — a whole E8 run (750 000 steps; target ≤ 1 s), and the
//! mission loop: the 4 s case study kinematic (4001 ticks of sense + field + resolver; target
//! ≤ 20 ms), the same with 5 obstacles, and with SMC on the ±5 % plant (400 000 plant steps;
//! target ≤ 1 s). Per-tick costs are the totals over 4001.
#![allow(clippy::unwrap_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use modex_control::{ControlInput, Controller, Smc, SmcParams};
use modex_dynamics::perturb::{ParameterFactors, perturbed_model};
use modex_kinematics::Model;
use modex_sim::{Integrator, Plant, e8};
use std::hint::black_box;

fn bench_step(c: &mut Criterion) {
    let model = modex_kinematics::dissertation_7dof();
    let mut smc = Smc::new(&model, SmcParams::e9()).unwrap();
    let q0 = [0.01, 0.3, 0.35, 0.02, -0.5, 0.4, 0.2];
    let mut plant = Plant::new(&model, &q0, &[0.0; 7]).unwrap();
    let q_desired = q0.map(|q| q + 0.01);
    let zero = [0.0; 7];
    c.bench_function("closed_loop_step/7dof_smc_semi_implicit_euler", |b| {
        b.iter(|| {
            let input = ControlInput {
                q: plant.q(),
                qd: plant.qd(),
                q_desired: &q_desired,
                qd_desired: &zero,
                qdd_desired: &zero,
                sample_time: 1e-5,
            };
            let tau = &smc.step(black_box(&input)).unwrap().tau;
            plant
                .step(Integrator::SemiImplicitEuler, 1e-5, tau)
                .unwrap();
        })
    });
}

fn bench_e8(c: &mut Criterion) {
    let desc = e8::description();
    let nominal = Model::from_description(&desc).unwrap();
    let truth = perturbed_model(&desc, &ParameterFactors::uniform(3, 0.10)).unwrap();
    let params = e8::controller_params("smc-sign").unwrap();
    let options = e8::options(false, 0);
    let mut g = c.benchmark_group("e8");
    g.sample_size(10);
    g.bench_function("smc_sign_7.5s_h1e-5", |b| {
        b.iter(|| e8::simulate(&params, &truth, &nominal, black_box(&options)).unwrap())
    });
    g.finish();
}

fn case_study() -> modex_sim::MissionFile {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/scenarios/case-study.toml");
    modex_sim::load_mission_file(&path).unwrap()
}

fn bench_mission(c: &mut Criterion) {
    let file = case_study();
    let controlled = file.missions[0].clone();
    let kinematic = modex_sim::Mission {
        control: None,
        ..controlled.clone()
    };
    // Three more balls acting on the capsules beside the path (5 obstacles in all).
    let mut five = kinematic.clone();
    for (k, centre) in [
        [60.0, -40.0, 300.0],
        [-50.0, 40.0, 250.0],
        [-30.0, -60.0, 380.0],
    ]
    .iter()
    .enumerate()
    {
        let o = modex_kinematics::Obstacle::ball(
            format!("extra-{k}"),
            glam::DVec3::from_array(*centre) * 1e-3,
            8e-3,
        )
        .unwrap();
        five.world.scene.obstacles.push(o);
        five.world.acts_on.push(modex_planner::ActsOn::LinkCapsules);
    }
    let mut group = c.benchmark_group("mission");
    group.sample_size(20);
    group.bench_function("case_study_kinematic_4s_7dof", |b| {
        b.iter(|| {
            modex_sim::run_mission(black_box(&kinematic), &mut modex_sim::NoObserver).unwrap()
        })
    });
    group.bench_function("kinematic_4s_7dof_5_obstacles", |b| {
        b.iter(|| modex_sim::run_mission(black_box(&five), &mut modex_sim::NoObserver).unwrap())
    });
    group.sample_size(10);
    group.bench_function("case_study_smc_plant_4s_400k_steps", |b| {
        b.iter(|| {
            modex_sim::run_mission(black_box(&controlled), &mut modex_sim::NoObserver).unwrap()
        })
    });
    group.finish();
}

criterion_group!(benches, bench_step, bench_e8, bench_mission);
criterion_main!(benches);
