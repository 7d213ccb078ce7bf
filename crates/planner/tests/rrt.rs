//! RRT-Connect: paths are collision-free when re-checked finely by an independent distance
//! routine, the culled collision checker is exact, and bad end points are errors.

use glam::DVec3;
use modex_kinematics::fk::body_point;
use modex_kinematics::scene::link_obstacle_distances;
use modex_kinematics::{Model, Scene, forward_kinematics};
use modex_planner::rrt::CapsuleChecker;
use modex_planner::{PlanStatus, PlannerError, RrtOptions, Scenario, load_scenario, rrt_connect};
use parry3d_f64::math::Pose;
use parry3d_f64::query;
use parry3d_f64::shape::Capsule;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::PathBuf;

fn scene(name: &str) -> Scenario {
    let dir =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/scenarios/local-minima");
    load_scenario(&dir.join(format!("{name}.toml"))).expect("a valid scenario")
}

/// Smallest capsule–obstacle distance at q from parry's generic shape–shape distance on
/// freshly built capsules: independent of `link_obstacle_distance`'s closed forms and of the
/// planner's culling.
fn independent_clearance(model: &Model, scene: &Scene, q: &[f64]) -> f64 {
    let mut data = model.create_data();
    forward_kinematics(model, &mut data, q).expect("forward kinematics");
    let mut best = f64::INFINITY;
    for c in &model.capsules {
        let a = body_point(model, &data, c.start.0, c.start.1).expect("capsule start");
        let b = body_point(model, &data, c.end.0, c.end.1).expect("capsule end");
        let capsule = Capsule::new(a, b, c.radius);
        for o in &scene.obstacles {
            let g = &o.world_from_obstacle;
            let pose = Pose::from_parts(g.translation, glam::DQuat::from_mat3(&g.rotation));
            let d = query::distance(&Pose::IDENTITY, &capsule, &pose, o.collider())
                .expect("parry distance");
            best = best.min(d.distance);
        }
    }
    best
}

#[test]
fn paths_are_collision_free_at_fine_resolution() {
    for name in ["sphere-on-line", "u-trap", "narrow-gap", "rubble"] {
        let s = scene(name);
        let obstacles = s.world.capsule_scene();
        let (start, goal) = (s.start.q.clone().unwrap(), s.goal.q.clone().unwrap());
        let r = rrt_connect(&s.model, &obstacles, &start, &goal, &RrtOptions::default()).unwrap();
        assert_eq!(r.status, PlanStatus::Converged, "{name}");
        assert_eq!(r.path.first(), Some(&start));
        assert_eq!(r.path.last(), Some(&goal));
        let mut worst = f64::INFINITY;
        let mut checked = 0;
        for w in r.path.windows(2) {
            // Steps of at most 1e-3 rad (or 1e-3 m of extension) per joint.
            let span = w[0]
                .iter()
                .zip(&w[1])
                .map(|(a, b)| (b - a).abs())
                .fold(0.0, f64::max);
            let steps = (span / 1e-3).ceil().max(1.0) as usize;
            for k in 0..=steps {
                let t = k as f64 / steps as f64;
                let q: Vec<f64> = w[0]
                    .iter()
                    .zip(&w[1])
                    .map(|(a, b)| a + t * (b - a))
                    .collect();
                for (j, x) in s.model.joints.iter().zip(&q) {
                    assert!(j.limits.contains(*x));
                }
                worst = worst.min(independent_clearance(&s.model, &obstacles, &q));
                checked += 1;
            }
        }
        println!(
            "{name}: {} waypoints, {checked} configurations re-checked, min clearance {:.3} mm",
            r.path.len(),
            worst * 1e3
        );
        assert!(worst > 0.0, "{name}: the path collides ({worst:e} m)");
    }
}

#[test]
fn culled_clearance_equals_the_brute_force_minimum() {
    let s = scene("rubble");
    let obstacles = s.world.capsule_scene();
    let mut checker = CapsuleChecker::new(&s.model, &obstacles, 1e-3).unwrap();
    let mut data = s.model.create_data();
    let mut all = Vec::new();
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    rng.set_stream(1);
    for _ in 0..200 {
        let u: Vec<f64> = (0..s.model.nq()).map(|_| rng.random()).collect();
        let q = s.model.configuration_from_unit(&u);
        forward_kinematics(&s.model, &mut data, &q).unwrap();
        link_obstacle_distances(&s.model, &data, &obstacles, &mut all).unwrap();
        let brute = all.iter().map(|d| d.distance).fold(f64::INFINITY, f64::min);
        assert_eq!(checker.clearance(&q).unwrap(), brute);
    }
}

#[test]
fn invalid_end_points_are_errors() {
    let s = scene("sphere-on-line");
    let obstacles = s.world.capsule_scene();
    let start = s.start.q.clone().unwrap();
    let mut outside = start.clone();
    outside[2] = 1.0; // pitch 1 beyond π/4
    let e = rrt_connect(
        &s.model,
        &obstacles,
        &outside,
        &start,
        &RrtOptions::default(),
    )
    .unwrap_err();
    assert!(
        matches!(
            e,
            PlannerError::OutsideJointLimits {
                which: "start",
                joint: 2,
                ..
            }
        ),
        "{e}"
    );
    // A ball on the tool capsule at the goal.
    let tip = modex_kinematics::tool_pose(&s.model, &start)
        .unwrap()
        .translation;
    let blocked = Scene {
        obstacles: vec![
            modex_kinematics::Obstacle::ball("on-tip", tip + DVec3::Z * 0.01, 0.005).unwrap(),
        ],
    };
    let e = rrt_connect(
        &s.model,
        &blocked,
        &s.goal.q.clone().unwrap(),
        &start,
        &RrtOptions::default(),
    )
    .unwrap_err();
    assert!(
        matches!(
            e,
            PlannerError::ConfigurationInCollision { which: "goal", .. }
        ),
        "{e}"
    );
    assert!(e.to_string().contains("on-tip"), "{e}");
    let e = rrt_connect(
        &s.model,
        &obstacles,
        &start,
        &start,
        &RrtOptions {
            step: 0.0,
            ..RrtOptions::default()
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("RrtOptions::step"), "{e}");
}

#[test]
fn a_budget_too_small_is_a_status_not_an_error() {
    let s = scene("narrow-gap");
    let obstacles = s.world.capsule_scene();
    let r = rrt_connect(
        &s.model,
        &obstacles,
        &s.start.q.clone().unwrap(),
        &s.goal.q.clone().unwrap(),
        &RrtOptions {
            max_iterations: 3,
            ..RrtOptions::default()
        },
    )
    .unwrap();
    assert_eq!(r.status, PlanStatus::MaxIterations);
    assert!(r.path.is_empty());
    assert_eq!(r.iterations, 3);
}
