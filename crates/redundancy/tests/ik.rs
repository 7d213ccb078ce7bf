//! Pose IK on seeded targets: reachable ones (the tool pose of a random in-limit,
//! collision-free configuration) on the 7-DOF robot and the 10-module chain, unreachable
//! ones, singular and limit-touching ones; determinism; invalid input. Every `Converged`
//! report is re-verified here, independently of the solver.

// Test helpers abort on a setup error; there is no caller to hand it to.
#![allow(clippy::unwrap_used)]

mod common;

use common::*;
use glam::DVec3;
use modex_kinematics::module::defaults;
use modex_kinematics::scene::{Obstacle, Scene, link_obstacle_distances};
use modex_kinematics::{Model, dissertation_7dof, forward_kinematics, tool_pose};
use modex_lie::{Se3, so3};
use modex_redundancy::{IkOptions, IkReport, IkStatus, PoseIk, RedundancyError};
use std::collections::BTreeMap;

/// Smallest link–obstacle clearance at q (+∞ without obstacles).
fn clearance(model: &Model, scene: &Scene, q: &[f64]) -> f64 {
    let mut data = model.create_data();
    forward_kinematics(model, &mut data, q).unwrap();
    let mut d = Vec::new();
    link_obstacle_distances(model, &data, scene, &mut d).unwrap();
    d.iter().map(|d| d.distance).fold(f64::INFINITY, f64::min)
}

/// The test's own check of a `Converged` report: a fresh FK residual within the tolerances,
/// every joint within its limits, the clearance at least the required one, and the report's
/// residuals equal to what it claims.
fn verified(model: &Model, scene: &Scene, target: &Se3, r: &IkReport, o: &IkOptions) -> bool {
    let pose = tool_pose(model, &r.q).unwrap();
    let p = (pose.translation - target.translation).length();
    let a = so3::log(pose.rotation.transpose() * target.rotation).length();
    let in_limits =
        r.q.iter()
            .zip(&model.joints)
            .all(|(q, j)| j.limits.contains(*q));
    p <= o.position_tolerance
        && a <= o.orientation_tolerance + 1e-15
        && in_limits
        && clearance(model, scene, &r.q) >= o.min_clearance
        && (r.position_error - p).abs() <= 1e-15
}

fn all_finite(r: &IkReport) -> bool {
    r.q.iter().all(|x| x.is_finite())
        && r.position_error.is_finite()
        && r.orientation_error.is_finite()
        && !r.min_clearance.is_nan()
}

/// A random in-limit configuration of stream `item` that keeps `margin` clearance in `scene`.
fn collision_free_q(model: &Model, scene: &Scene, seed: u64, item: u64, margin: f64) -> Vec<f64> {
    for attempt in 0..1000 {
        let q = random_q(model, seed, item * 1000 + attempt);
        if scene.obstacles.is_empty() || clearance(model, scene, &q) > margin {
            return q;
        }
    }
    panic!("no collision-free configuration for item {item}");
}

#[derive(Default)]
struct Stats {
    count: usize,
    converged: usize,
    unverified: usize,
    statuses: BTreeMap<String, usize>,
    position: Vec<f64>,
    orientation: Vec<f64>,
    iterations: Vec<f64>,
}

impl Stats {
    fn print(&self, what: &str, elapsed: std::time::Duration) {
        println!(
            "{what}: {}/{} converged ({:.2} %), {:?}; converged residuals max {:.2e} m / {:.2e} rad; iterations median {} p99 {} max {}; {:.1} µs per solve (test profile)",
            self.converged,
            self.count,
            100.0 * self.converged as f64 / self.count as f64,
            self.statuses,
            percentile(&self.position, 1.0),
            percentile(&self.orientation, 1.0),
            percentile(&self.iterations, 0.5),
            percentile(&self.iterations, 0.99),
            percentile(&self.iterations, 1.0),
            elapsed.as_secs_f64() * 1e6 / self.count as f64
        );
    }
}

fn reachable(model: &Model, scene: &Scene, count: u64, options: IkOptions, margin: f64) -> Stats {
    let mut ik = PoseIk::new(model, options).unwrap();
    let home = vec![0.0; model.nq()];
    let mut s = Stats::default();
    let start = std::time::Instant::now();
    for item in 0..count {
        let q = collision_free_q(model, scene, 21, item, margin);
        let target = tool_pose(model, &q).unwrap();
        let r = ik.solve(model, scene, &target, &home).unwrap();
        assert!(all_finite(&r), "item {item}: {r:?}");
        assert!(r.iterations <= (1 + options.restarts) * options.max_iterations);
        s.count += 1;
        *s.statuses.entry(format!("{:?}", r.status)).or_default() += 1;
        s.iterations.push(r.iterations as f64);
        if r.status == IkStatus::Converged {
            s.converged += 1;
            s.position.push(r.position_error);
            s.orientation.push(r.orientation_error);
            if !verified(model, scene, &target, &r, &options) {
                s.unverified += 1;
            }
        }
    }
    s.print(&model.name, start.elapsed());
    s
}

fn check_reachable(desc: modex_kinematics::RobotDescription, count: u64) {
    let model = Model::from_description(&desc).unwrap();
    let s = reachable(&model, &Scene::default(), count, IkOptions::default(), 0.0);
    assert_eq!(
        s.unverified, 0,
        "Converged reports that fail re-verification"
    );
    assert!(
        s.converged as f64 >= 0.995 * s.count as f64,
        "success {}/{}",
        s.converged,
        s.count
    );
}

#[test]
fn reachable_targets_7dof_1000() {
    check_reachable(defaults::dissertation_7dof(), 1000);
}

#[test]
fn reachable_targets_hyper10_1000() {
    check_reachable(defaults::hyper_chain(10), 1000);
}

#[test]
#[ignore = "10 000 targets: run with --ignored (about 10 s in the test profile)"]
fn reachable_targets_7dof_10000() {
    check_reachable(defaults::dissertation_7dof(), 10_000);
}

#[test]
#[ignore = "10 000 targets: run with --ignored (about 10 s in the test profile)"]
fn reachable_targets_hyper10_10000() {
    check_reachable(defaults::hyper_chain(10), 10_000);
}

#[test]
fn reachable_targets_among_obstacles_keep_their_clearance() {
    let model = dissertation_7dof();
    let scene = Scene {
        obstacles: vec![
            Obstacle::ball("O2", E9_O2_CENTRE, E9_O2_RADIUS).unwrap(),
            Obstacle::ball("a", DVec3::new(0.06, -0.02, 0.25), 0.02).unwrap(),
            Obstacle::ball("b", DVec3::new(-0.05, 0.05, 0.35), 0.015).unwrap(),
        ],
    };
    let options = IkOptions::default();
    // Configurations that keep more than R_o + h = 11 mm from every obstacle: a solution
    // outside every surface of influence exists (the configuration itself).
    let s = reachable(&model, &scene, 300, options, 0.011);
    assert_eq!(s.unverified, 0);
    assert!(s.converged >= 285, "{}", s.converged);
    // Closer ones (clearance > 0 only): the obstacle rows are a weighted penalty inside R_o,
    // so a target that needs a link there is a compromise and may not converge.
    let close = reachable(&model, &scene, 300, options, 0.0);
    assert_eq!(close.unverified, 0);
}

#[test]
fn unreachable_targets_are_all_failures_without_nan() {
    let model = dissertation_7dof();
    let scene = Scene::default();
    let options = IkOptions::default();
    let mut ik = PoseIk::new(&model, options).unwrap();
    let home = [0.0; 7];
    // The straight arm at full extension reaches 460 mm; no tip point is farther.
    let reach = 0.460;
    let mut statuses: BTreeMap<String, usize> = BTreeMap::new();
    for item in 0..1000u64 {
        let (dir, s) = random_direction(22, item);
        let (axis, angle) = random_direction(23, item);
        let target = if item < 900 {
            // Beyond the reach sphere.
            Se3::from_rotation_translation(
                so3::exp(axis * (3.0 * angle)),
                dir * (reach + 0.001 + 0.2 * s),
            )
        } else {
            // At the straight full-reach point, tilted: reaching that far needs a straight
            // arm, whose tool can only turn about z.
            Se3::from_rotation_translation(
                so3::exp(DVec3::new(axis.x, axis.y, 0.0).normalize() * (0.3 + angle)),
                DVec3::new(0.0, 0.0, reach),
            )
        };
        let r = ik.solve(&model, &scene, &target, &home).unwrap();
        assert!(all_finite(&r), "item {item}: {r:?}");
        assert_ne!(r.status, IkStatus::Converged, "item {item}: {r:?}");
        if item < 900 {
            assert_eq!(r.status, IkStatus::Unreachable);
            assert!(r.position_error > 0.0009);
        }
        *statuses.entry(format!("{:?}", r.status)).or_default() += 1;
    }
    println!("unreachable targets: {statuses:?}");
}

#[test]
fn singular_and_limit_touching_targets_terminate_with_bounded_work() {
    let model = dissertation_7dof();
    let scene = Scene::default();
    let options = IkOptions::default();
    let mut ik = PoseIk::new(&model, options).unwrap();
    let (lower, upper) = model.position_limits();
    let mut converged = 0;
    let mut statuses: BTreeMap<String, usize> = BTreeMap::new();
    for item in 0..400u64 {
        let mut q = random_q(&model, 24, item);
        if item % 2 == 0 {
            q[2] = 0.0; // S1: the first pitch straight (rank 5)
        } else {
            // Every bounded joint at a limit, chosen by the item's bits.
            for j in 0..7 {
                if lower[j].is_finite() && (item >> j) & 1 == 1 {
                    q[j] = if (item >> (j + 1)) & 1 == 1 {
                        upper[j]
                    } else {
                        lower[j]
                    };
                }
            }
        }
        let target = tool_pose(&model, &q).unwrap();
        for start in [vec![0.0; 7], q.clone()] {
            let r = ik.solve(&model, &scene, &target, &start).unwrap();
            assert!(all_finite(&r), "{r:?}");
            assert!(r.iterations <= (1 + options.restarts) * options.max_iterations);
            if r.status == IkStatus::Converged {
                assert!(verified(&model, &scene, &target, &r, &options));
                converged += 1;
            }
            *statuses.entry(format!("{:?}", r.status)).or_default() += 1;
        }
    }
    println!("singular / limit targets: {converged}/800 converged, {statuses:?}");
    assert!(converged >= 760, "{converged}");
}

#[test]
fn one_iteration_moves_each_joint_at_most_its_step_bound() {
    let model = dissertation_7dof();
    let options = IkOptions {
        max_iterations: 1,
        restarts: 0,
        ..IkOptions::default()
    };
    let mut ik = PoseIk::new(&model, options).unwrap();
    for item in 0..200u64 {
        let start = random_q(&model, 25, item);
        let target = tool_pose(&model, &random_q(&model, 26, item)).unwrap();
        let r = ik
            .solve(&model, &Scene::default(), &target, &start)
            .unwrap();
        for (j, joint) in model.joints.iter().enumerate() {
            let mut d = r.q[j] - start[j];
            if joint.limits.is_continuous() {
                d = (d + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                    - std::f64::consts::PI;
            }
            let bound = match joint.motion.kind() {
                modex_kinematics::JointKind::Revolute => options.max_step_revolute,
                modex_kinematics::JointKind::Prismatic => options.max_step_prismatic,
            };
            assert!(
                d.abs() <= bound * (1.0 + 1e-12) + 1e-15,
                "joint {j}: step {d}"
            );
        }
    }
}

#[test]
fn same_inputs_give_bit_identical_reports() {
    let model = Model::from_description(&defaults::hyper_chain(10)).unwrap();
    let run = || {
        let mut ik = PoseIk::new(&model, IkOptions::default()).unwrap();
        (0..100u64)
            .map(|item| {
                let target = tool_pose(&model, &random_q(&model, 27, item)).unwrap();
                ik.solve(&model, &Scene::default(), &target, &vec![0.0; model.nq()])
                    .unwrap()
            })
            .collect::<Vec<_>>()
    };
    let (a, b) = (run(), run());
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x.status, y.status);
        assert_eq!(x.iterations, y.iterations);
        assert!(
            x.q.iter()
                .zip(&y.q)
                .all(|(u, v)| u.to_bits() == v.to_bits())
        );
        assert_eq!(x.position_error.to_bits(), y.position_error.to_bits());
    }
    // The seeded targets are the same too: stream `item` depends on the item only.
    assert_eq!(random_q(&model, 27, 5), random_q(&model, 27, 5));
    assert_ne!(random_q(&model, 27, 5), random_q(&model, 27, 6));
}

#[test]
fn invalid_input_is_an_error() {
    let model = dissertation_7dof();
    let scene = Scene::default();
    let mut ik = PoseIk::new(&model, IkOptions::default()).unwrap();
    let good = tool_pose(&model, &[0.01; 7]).unwrap();
    assert!(matches!(
        ik.solve(&model, &scene, &good, &[0.0; 6]),
        Err(RedundancyError::Kinematics(_))
    ));
    assert!(ik.solve(&model, &scene, &good, &[f64::NAN; 7]).is_err());
    let mut nan = good;
    nan.translation.y = f64::NAN;
    assert!(matches!(
        ik.solve(&model, &scene, &nan, &[0.0; 7]),
        Err(RedundancyError::InvalidTarget { .. })
    ));
    let mut skew = good;
    skew.rotation.x_axis *= 1.01;
    assert!(matches!(
        ik.solve(&model, &scene, &skew, &[0.0; 7]),
        Err(RedundancyError::InvalidTarget { .. })
    ));
    for bad in [
        IkOptions {
            max_iterations: 0,
            ..IkOptions::default()
        },
        IkOptions {
            position_tolerance: -1.0,
            ..IkOptions::default()
        },
        IkOptions {
            max_step_prismatic: f64::NAN,
            ..IkOptions::default()
        },
    ] {
        assert!(matches!(
            PoseIk::new(&model, bad),
            Err(RedundancyError::InvalidOption { .. })
        ));
    }
    // A solver built for another robot refuses this one's configurations.
    let other = Model::from_description(&defaults::hyper_chain(3)).unwrap();
    assert!(matches!(
        ik.solve(&other, &scene, &good, &[0.0; 10]),
        Err(RedundancyError::DimensionMismatch { .. })
    ));
}

#[test]
fn e9_goal_is_on_the_workspace_boundary() {
    // SPEC E9: the best IK residual for the goal is 0.55 mm / 6.5e-4 rad with q₁ = q₄ = 30 mm.
    let model = dissertation_7dof();
    let mut ik = PoseIk::new(&model, IkOptions::default()).unwrap();
    let r = ik
        .solve(&model, &Scene::default(), &e9_goal(), &[0.0; 7])
        .unwrap();
    println!(
        "E9 goal: {:?}, {:.4} mm / {:.2e} rad, q = {:?}",
        r.status,
        r.position_error * 1e3,
        r.orientation_error,
        r.q
    );
    assert_ne!(r.status, IkStatus::Converged);
    assert!(r.position_error < 0.001, "{r:?}");
    assert!(r.q[0] > 0.0299 && r.q[3] > 0.0299, "{r:?}");
}

#[test]
fn position_only_ik_ignores_the_target_orientation() {
    let model = dissertation_7dof();
    let options = IkOptions {
        main_task: modex_redundancy::MainTask::Position,
        ..IkOptions::default()
    };
    let mut ik = PoseIk::new(&model, options).unwrap();
    let mut converged = 0;
    for item in 0..200u64 {
        let p = tool_pose(&model, &random_q(&model, 28, item))
            .unwrap()
            .translation;
        let (axis, angle) = random_direction(29, item);
        // Any orientation: the position task must not care.
        let target = Se3::from_rotation_translation(so3::exp(axis * 3.0 * angle), p);
        let r = ik
            .solve(&model, &Scene::default(), &target, &[0.0; 7])
            .unwrap();
        if r.status == IkStatus::Converged {
            converged += 1;
            let reached = tool_pose(&model, &r.q).unwrap().translation;
            assert!((reached - p).length() <= options.position_tolerance);
        }
    }
    println!("position-only IK: {converged}/200 converged");
    assert!(converged >= 199, "{converged}");
}
