//! Hot paths do not allocate: one planner step among 20 obstacles, one field evaluation and one
//! reference sample.

use modex_lie::testing::{CountingAllocator, count_allocations};
use modex_planner::{
    PlannerOptions, PlannerState, PotentialField, TimingOptions, load_scenario, reference_of, step,
};
use std::hint::black_box;
use std::path::PathBuf;

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

#[test]
fn a_step_a_field_evaluation_and_a_reference_sample_do_not_allocate() {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../fixtures/scenarios/local-minima/rubble.toml");
    let s = load_scenario(&path).unwrap();
    let obstacles: Vec<_> = s.world.point_obstacles().take(20).cloned().collect();
    assert_eq!(obstacles.len(), 20);
    let field = PotentialField::new(&PlannerOptions::dissertation(), obstacles).unwrap();
    let mut state = PlannerState::new(&s.start.pose, &s.goal.pose, 0.0).unwrap();
    let mut active = 0;
    let n = count_allocations(|| {
        for _ in 0..3000 {
            let (sample, _) = step(&field, &mut state);
            active += sample.active;
            black_box(sample);
        }
    });
    assert_eq!(n, 0, "{n} allocations in 3000 steps");
    assert!(
        active > 0,
        "the steps must pass near obstacles to exercise the repulsive terms"
    );
    let p = s.goal.pose.translation;
    let n = count_allocations(|| {
        black_box(field.evaluate(black_box(p), p));
    });
    assert_eq!(n, 0);
    let planned = s.plan().unwrap();
    let r = reference_of(
        &planned,
        &s.start.pose,
        &s.goal.pose,
        0.0,
        0.0,
        &TimingOptions::default(),
    )
    .unwrap();
    let n = count_allocations(|| {
        for k in 0..1000 {
            black_box(r.sample(k as f64 * 1e-3));
        }
    });
    assert_eq!(n, 0);
}
