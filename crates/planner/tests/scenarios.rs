//! The scenario fixtures hold what SPEC E9 and the local-minima study say they hold.

use glam::DVec3;
use modex_kinematics::ObstacleShape;
use modex_kinematics::scene::link_obstacle_distance;
use modex_kinematics::{Scene, forward_kinematics, tool_pose};
use modex_lie::so3;
use modex_planner::{ActsOn, load_scenario};
use std::path::PathBuf;

fn dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/scenarios")
}

#[test]
fn case_study_is_spec_e9() {
    let s = load_scenario(&dir().join("case-study.toml")).unwrap();
    assert_eq!(s.robot, "dissertation-7dof");
    assert_eq!(s.start.q.as_deref(), Some(&[0.0; 7][..]));
    assert!((s.start.pose.translation - DVec3::new(0.0, 0.0, 0.4)).length() < 1e-15);
    assert!((s.goal.pose.translation - DVec3::new(0.04, 0.05, 0.45)).length() < 1e-15);
    let rg = so3::rot_z(0.25) * so3::rot_y(0.4) * so3::rot_x(0.2);
    assert!(so3::angle_between(s.goal.pose.rotation, rg) < 1e-15);
    // The joint-space goal reaches the goal position (position only).
    let q = s.goal.q.as_ref().unwrap();
    assert!(
        (tool_pose(&s.model, q).unwrap().translation - s.goal.pose.translation).length() < 1e-5
    );
    let o = &s.world.scene.obstacles;
    assert_eq!((o[0].name.as_str(), o[1].name.as_str()), ("O1", "O2"));
    assert_eq!(s.world.acts_on, [ActsOn::EePoint, ActsOn::LinkCapsules]);
    assert_eq!(o[0].shape, ObstacleShape::Ball { radius: 0.003 });
    assert!(
        (o[0].world_from_obstacle.translation - DVec3::new(0.012, 0.014, 0.418)).length() < 1e-15
    );
    assert_eq!(o[1].shape, ObstacleShape::Ball { radius: 0.008 });
    assert!(
        (o[1].world_from_obstacle.translation - DVec3::new(0.0328, 0.0478, 0.3056)).length()
            < 1e-15
    );
    assert_eq!(s.sensors.range(), 0.010);
    assert_eq!(s.surface_of_influence, 0.010);
    assert_eq!(s.duration, Some(4.0));
    assert_eq!(s.goal_reached, 4e-3);
    assert_eq!(s.planner, modex_planner::PlannerOptions::dissertation());
    assert_eq!(s.paper.influence_window, Some([0.2, 0.5]));
    let r = s.paper.influence_region.unwrap();
    assert!((r[0][0] - 0.005).abs() < 1e-15 && (r[2][1] - 0.420).abs() < 1e-15);
}

#[test]
fn local_minima_scenes_have_free_ends_and_a_blocked_line() {
    for name in ["sphere-on-line", "u-trap", "narrow-gap", "rubble"] {
        let s = load_scenario(&dir().join(format!("local-minima/{name}.toml"))).unwrap();
        let (a, b) = (s.start.pose.translation, s.goal.pose.translation);
        let mut data = s.model.create_data();
        // Every obstacle is clear of every link capsule at the start and the goal.
        for q in [s.start.q.as_ref().unwrap(), s.goal.q.as_ref().unwrap()] {
            forward_kinematics(&s.model, &mut data, q).unwrap();
            for k in 0..s.model.capsules.len() {
                for o in 0..s.world.scene.obstacles.len() {
                    let d = link_obstacle_distance(&s.model, &data, &s.world.scene, k, o).unwrap();
                    assert!(d.distance > 0.0, "{name}: capsule {k} hits obstacle {o}");
                }
            }
        }
        // Something lies within ρ₀ of the straight start–goal line (the scene is a trap, not
        // open space).
        let near_line = (0..=1000)
            .map(|i| a + (b - a) * (i as f64 / 1000.0))
            .any(|p| {
                s.world
                    .point_obstacles()
                    .any(|o| o.distance_to_point(p).0 < s.planner.rho0)
            });
        assert!(near_line, "{name}");
    }
}

#[test]
fn rubble_has_at_least_20_convex_obstacles_keeping_out() {
    let s = load_scenario(&dir().join("local-minima/rubble.toml")).unwrap();
    let spec = s.rubble.clone().unwrap();
    assert_eq!((spec.seed, spec.count), (7, 24));
    let o = &s.world.scene.obstacles;
    assert!(o.len() >= 20);
    let kinds = |f: fn(&ObstacleShape) -> bool| o.iter().filter(|x| f(&x.shape)).count();
    assert_eq!(kinds(|s| matches!(s, ObstacleShape::Ball { .. })), 8);
    assert_eq!(kinds(|s| matches!(s, ObstacleShape::Cuboid { .. })), 8);
    assert_eq!(kinds(|s| matches!(s, ObstacleShape::ConvexHull { .. })), 8);
    let mut data = s.model.create_data();
    for (i, x) in o.iter().enumerate() {
        let c = x.world_from_obstacle.translation;
        assert!(
            c.cmpge(spec.region_min).all() && c.cmple(spec.region_max).all(),
            "{}",
            x.name
        );
        for p in [s.start.pose.translation, s.goal.pose.translation] {
            assert!(x.distance_to_point(p).0 > spec.keep_out);
        }
        let one = Scene {
            obstacles: vec![x.clone()],
        };
        for q in [s.start.q.as_ref().unwrap(), s.goal.q.as_ref().unwrap()] {
            forward_kinematics(&s.model, &mut data, q).unwrap();
            for k in 0..s.model.capsules.len() {
                assert!(
                    link_obstacle_distance(&s.model, &data, &one, k, 0)
                        .unwrap()
                        .distance
                        > spec.keep_out,
                    "rubble {i}"
                );
            }
        }
    }
}
