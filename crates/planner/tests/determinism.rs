//! Same inputs, same seed ⇒ bit-identical results (potential field, RRT-Connect, rubble).

use modex_planner::{PlannerOptions, RrtOptions, load_scenario, plan, rrt_connect};
use std::path::PathBuf;

fn dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/scenarios/local-minima")
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn potential_field_paths_are_bit_identical() {
    let s = load_scenario(&dir().join("rubble.toml")).unwrap();
    let field = s.potential_field(&PlannerOptions::dissertation()).unwrap();
    let a = plan(&field, &s.start.pose, &s.goal.pose).unwrap();
    let b = plan(&field, &s.start.pose, &s.goal.pose).unwrap();
    assert_eq!(a.path.len(), b.path.len());
    for (x, y) in a.path.iter().zip(&b.path) {
        assert_eq!(bits(&x.position.to_array()), bits(&y.position.to_array()));
        assert_eq!(
            bits(&x.rotation.to_cols_array()),
            bits(&y.rotation.to_cols_array())
        );
    }
}

#[test]
fn rrt_connect_is_bit_identical_for_a_seed_and_differs_across_streams() {
    let s = load_scenario(&dir().join("narrow-gap.toml")).unwrap();
    let obstacles = s.world.capsule_scene();
    let (q0, q1) = (s.start.q.clone().unwrap(), s.goal.q.clone().unwrap());
    let run = |stream| {
        rrt_connect(
            &s.model,
            &obstacles,
            &q0,
            &q1,
            &RrtOptions {
                seed: 3,
                stream,
                ..RrtOptions::default()
            },
        )
        .unwrap()
    };
    let (a, b, c) = (run(0), run(0), run(1));
    assert_eq!(a.path.len(), b.path.len());
    for (x, y) in a.path.iter().zip(&b.path) {
        assert_eq!(bits(x), bits(y));
    }
    assert_eq!(
        (a.iterations, a.nodes, a.collision_checks),
        (b.iterations, b.nodes, b.collision_checks)
    );
    assert_ne!(a.path, c.path, "another stream must give another path");
}

#[test]
fn rubble_is_regenerated_identically() {
    let a = load_scenario(&dir().join("rubble.toml")).unwrap();
    let b = load_scenario(&dir().join("rubble.toml")).unwrap();
    assert_eq!(a.world.scene.obstacles.len(), b.world.scene.obstacles.len());
    for (x, y) in a.world.scene.obstacles.iter().zip(&b.world.scene.obstacles) {
        assert_eq!(x.name, y.name);
        assert_eq!(x.shape, y.shape);
        assert_eq!(x.world_from_obstacle, y.world_from_obstacle);
    }
}
