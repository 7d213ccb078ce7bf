//! Sensing and re-planning: obstacles become known exactly when a link first reads them, and
//! the planner re-plans exactly then, continuing from the reference state.

use glam::DVec3;
use modex_kinematics::scene::link_obstacle_distances;
use modex_kinematics::{Obstacle, Scene, dissertation_7dof, forward_kinematics};
use modex_lie::Se3;
use modex_planner::{
    ActsOn, PlannerOptions, RangeSensors, Replanner, TimingOptions, World, load_scenario,
};
use std::path::PathBuf;

#[test]
fn replans_exactly_when_a_sensor_reveals_an_obstacle() {
    let model = dissertation_7dof();
    let mut data = model.create_data();
    // The arm sweeps from straight up to bent (pitches to 0.6 rad) while rolling by π/2; balls
    // sit beside the sweep at different heights, so the links reach them at different ticks.
    let q_of = |s: f64| [0.0, 1.5 * s, 0.6 * s, 0.0, 0.0, 0.6 * s, 0.0];
    let obstacles = vec![
        Obstacle::ball("a", DVec3::new(0.0, 0.0, 0.432), 0.005).unwrap(), // 7 mm above the tool capsule: read at once
        Obstacle::ball("b", DVec3::new(0.03, 0.07, 0.33), 0.006).unwrap(),
        Obstacle::ball("c", DVec3::new(0.02, 0.14, 0.33), 0.006).unwrap(),
        Obstacle::ball("far", DVec3::new(-0.3, -0.3, 0.1), 0.01).unwrap(), // never read
    ];
    let world = World::new(
        Scene {
            obstacles: obstacles.clone(),
        },
        vec![
            ActsOn::EePoint,
            ActsOn::Both,
            ActsOn::LinkCapsules,
            ActsOn::Both,
        ],
    )
    .unwrap();
    let sensors = RangeSensors::dissertation();
    let start = Se3::from_translation(DVec3::new(0.0, 0.0, 0.4));
    let goal = Se3::from_translation(DVec3::new(0.05, 0.1, 0.37));
    let mut replanner = Replanner::new(
        world,
        sensors,
        &PlannerOptions::default(),
        &TimingOptions::default(),
        &start,
        &goal,
    )
    .unwrap();
    let truth = Scene { obstacles };
    let mut seen = [false; 4];
    let mut all = Vec::new();
    let (mut expected_replans, mut ticks_with_readings_and_nothing_new) = (0, 0);
    let ticks = 400;
    for k in 0..=ticks {
        let t = k as f64 * 0.005;
        let q = q_of(k as f64 / ticks as f64);
        let outcome = replanner
            .sense_and_replan(&model, &mut data, &q, t)
            .unwrap();
        // Independently: which obstacles are within 10 mm of a capsule now, and which are new.
        forward_kinematics(&model, &mut data, &q).unwrap();
        link_obstacle_distances(&model, &data, &truth, &mut all).unwrap();
        let mut new = 0;
        let mut readings = 0;
        for d in &all {
            if d.distance <= sensors.range() {
                readings += 1;
                if !seen[d.obstacle] {
                    seen[d.obstacle] = true;
                    new += 1;
                }
            }
        }
        assert_eq!(outcome.readings, readings, "tick {k}");
        assert_eq!(outcome.revealed, new, "tick {k}");
        assert_eq!(outcome.replanned, new > 0, "tick {k}");
        if new > 0 {
            expected_replans += 1;
            assert_eq!(replanner.plan().path[0].time, t);
            assert_eq!(replanner.reference().start_time(), t);
        } else if readings > 0 {
            ticks_with_readings_and_nothing_new += 1;
        }
        assert_eq!(replanner.replans(), expected_replans);
    }
    println!(
        "re-plans {expected_replans}; ticks with readings but nothing new {ticks_with_readings_and_nothing_new}; revealed at {:?}",
        (0..4)
            .map(|i| replanner.known().revealed_at(i))
            .collect::<Vec<_>>()
    );
    // The scene is built so that three obstacles are read, at three different ticks.
    assert_eq!(seen, [true, true, true, false]);
    assert_eq!(expected_replans, 3);
    assert!(ticks_with_readings_and_nothing_new > 0);
    // Only the obstacles acting on the capsules go to OCA.
    let oca: Vec<String> = replanner
        .known_capsule_scene()
        .obstacles
        .into_iter()
        .map(|o| o.name)
        .collect();
    assert_eq!(oca, ["b", "c"]);
}

#[test]
fn a_replan_continues_from_the_reference_state() {
    let model = dissertation_7dof();
    let mut data = model.create_data();
    let start = Se3::from_translation(DVec3::new(0.0, 0.0, 0.4));
    let goal = Se3::from_translation(DVec3::new(0.04, 0.05, 0.45));
    // An obstacle that no link reads at home but that the planner must learn of later.
    let o = Obstacle::ball("late", DVec3::new(0.03, 0.03, 0.44), 0.004).unwrap();
    let world = World::new(Scene { obstacles: vec![o] }, vec![ActsOn::EePoint]).unwrap();
    let mut r = Replanner::new(
        world,
        RangeSensors::dissertation(),
        &PlannerOptions::default(),
        &TimingOptions::default(),
        &start,
        &goal,
    )
    .unwrap();
    let home = [0.0; 7];
    assert!(
        !r.sense_and_replan(&model, &mut data, &home, 0.0)
            .unwrap()
            .replanned
    );
    let t = 0.8;
    let before = r.reference().sample(t);
    r.replan(t).unwrap();
    let after = r.reference().sample(t);
    assert!((after.position - before.position).length() < 1e-15);
    assert!(so3_angle(after.rotation, before.rotation) < 1e-12);
    assert!(after.velocity.length() <= before.velocity.length() + 1e-12);
    assert!(
        after.velocity.length() > 0.5 * before.velocity.length(),
        "the speed is carried over"
    );
    assert_eq!(r.replans(), 1);
}

fn so3_angle(a: glam::DMat3, b: glam::DMat3) -> f64 {
    modex_lie::so3::angle_between(a, b)
}

#[test]
fn e9_at_home_reveals_o1_not_o2() {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/scenarios/case-study.toml");
    let case = load_scenario(&path).unwrap();
    let mut data = case.model.create_data();
    let mut r = Replanner::new(
        case.world.clone(),
        case.sensors,
        &case.planner,
        &TimingOptions::default(),
        &case.start.pose,
        &case.goal.pose,
    )
    .unwrap();
    let out = r
        .sense_and_replan(&case.model, &mut data, case.start.q.as_ref().unwrap(), 0.0)
        .unwrap();
    // O1 is 2.8 mm from the tool capsule at home; O2 is 30 mm from link 2.
    assert_eq!((out.revealed, out.replanned), (1, true));
    assert!(r.known().is_known(0) && !r.known().is_known(1));
    let windows = modex_planner::metrics::influence_windows(
        &r.plan().path,
        &case.world.scene.obstacles[0],
        case.planner.rho0,
    );
    assert_eq!(windows.len(), 1);
}
