//! One potential-field step among 20 obstacles, the full E9 plan, its timed reference, and
//! RRT-Connect on the narrow gap (seeded; fixtures from `fixtures/scenarios`).

// A benchmark may abort on a setup error; there is no caller to hand it to.
#![allow(clippy::unwrap_used)]

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use modex_planner::{
    PlannerOptions, PlannerState, PotentialField, RrtOptions, Scenario, TimingOptions,
    load_scenario, plan_into, reference_of, rrt_connect, step,
};
use std::hint::black_box;
use std::path::PathBuf;

fn scenario(name: &str) -> Scenario {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/scenarios")
        .join(name);
    load_scenario(&path).unwrap()
}

fn bench(c: &mut Criterion) {
    // One step with 20 obstacles: from the path point where the most of them act, and from
    // the median point of the path by the number of exact distance queries.
    let rubble = scenario("local-minima/rubble.toml");
    let twenty: Vec<_> = rubble.world.point_obstacles().take(20).cloned().collect();
    let field = PotentialField::new(&PlannerOptions::dissertation(), twenty).unwrap();
    let goal = rubble.goal.pose;
    let mut path = modex_planner::plan(&field, &rubble.start.pose, &goal)
        .unwrap()
        .path;
    path.sort_by_key(|s| {
        field
            .evaluate(s.position, goal.translation)
            .distance_queries
    });
    for (name, sample) in [
        ("busiest", path[path.len() - 1]),
        ("median", path[path.len() / 2]),
    ] {
        let from = modex_lie::Se3::from_rotation_translation(sample.rotation, sample.position);
        let state = PlannerState::new(&from, &goal, 0.0).unwrap();
        let eval = field.evaluate(sample.position, goal.translation);
        println!(
            "apf_step/20_obstacles_{name}: {} active, {} exact distance queries",
            eval.active, eval.distance_queries
        );
        c.bench_function(&format!("apf_step/20_obstacles_{name}"), |b| {
            b.iter_batched_ref(
                || state.clone(),
                |s| black_box(step(&field, s)),
                BatchSize::SmallInput,
            )
        });
    }

    let case = scenario("case-study.toml");
    let case_field = case.potential_field(&case.planner).unwrap();
    let mut buffer = Vec::new();
    c.bench_function("apf_plan/case_study", |b| {
        b.iter(|| {
            black_box(
                plan_into(
                    &case_field,
                    &case.start.pose,
                    &case.goal.pose,
                    0.0,
                    &mut buffer,
                )
                .unwrap(),
            )
        })
    });
    let planned = case.plan().unwrap();
    let timing = TimingOptions::default();
    c.bench_function("reference/case_study", |b| {
        b.iter(|| {
            black_box(
                reference_of(
                    &planned,
                    &case.start.pose,
                    &case.goal.pose,
                    0.0,
                    0.0,
                    &timing,
                )
                .unwrap(),
            )
        })
    });
    let reference = reference_of(
        &planned,
        &case.start.pose,
        &case.goal.pose,
        0.0,
        0.0,
        &timing,
    )
    .unwrap();
    let mut t = 0.0;
    c.bench_function("reference/sample", |b| {
        b.iter(|| {
            t = (t + 1.37e-3) % reference.duration();
            black_box(reference.sample(black_box(t)))
        })
    });

    let gap = scenario("local-minima/narrow-gap.toml");
    let obstacles = gap.world.capsule_scene();
    let (q0, q1) = (gap.start.q.clone().unwrap(), gap.goal.q.clone().unwrap());
    let mut stream = 0;
    c.bench_function("rrt_connect/narrow_gap", |b| {
        b.iter(|| {
            stream += 1;
            let options = RrtOptions {
                stream,
                ..RrtOptions::default()
            };
            black_box(rrt_connect(&gap.model, &obstacles, &q0, &q1, &options).unwrap())
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
