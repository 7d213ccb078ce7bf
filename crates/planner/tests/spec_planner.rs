//! SPEC §4 checks 33–37 (potential field), worded as the spec words them.

use glam::{DMat3, DVec3};
use modex_kinematics::{Obstacle, ObstacleShape};
use modex_lie::{Se3, so3};
use modex_planner::metrics::{influence_windows, point_clearance};
use modex_planner::potential::{
    attractive_force, attractive_potential, repulsive_force, repulsive_magnitude,
    repulsive_potential, tangential_direction,
};
use modex_planner::{PlanStatus, PlannerOptions, PotentialField, load_scenario, plan};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::path::PathBuf;

fn scenarios() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/scenarios")
}

/// A ball, a rotated box and a hull: the convex shapes the planner meets.
fn obstacles() -> Vec<Obstacle> {
    let at = DVec3::new(0.02, 0.03, 0.42);
    let tilt = so3::exp(DVec3::new(0.3, -0.5, 0.8));
    vec![
        Obstacle::ball("ball", at, 0.004).expect("a ball"),
        Obstacle::new(
            "box",
            ObstacleShape::Cuboid {
                half_extents: [0.003, 0.005, 0.002],
            },
            Se3::from_rotation_translation(tilt, at),
        )
        .expect("a valid obstacle"),
        Obstacle::new(
            "hull",
            ObstacleShape::ConvexHull {
                points: vec![
                    [0.004, 0.0, 0.0],
                    [-0.003, 0.003, 0.0],
                    [-0.002, -0.004, 0.001],
                    [0.0, 0.0, 0.005],
                    [0.001, 0.001, -0.004],
                ],
            },
            Se3::from_rotation_translation(tilt, at),
        )
        .expect("a valid obstacle"),
    ]
}

/// Random points whose distance to `o` lies in (lo, hi) (m), seeded.
fn points_at(o: &Obstacle, lo: f64, hi: f64, count: usize, stream: u64) -> Vec<DVec3> {
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    rng.set_stream(stream);
    let centre = o.world_from_obstacle.translation;
    let mut out = Vec::new();
    while out.len() < count {
        let d = DVec3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        let p = centre + d.normalize() * rng.random_range(0.0..0.025);
        let rho = o.distance_to_point(p).0;
        if rho > lo && rho < hi {
            out.push(p);
        }
    }
    out
}

/// Central difference of a scalar field at p (step h, m).
fn gradient(f: impl Fn(DVec3) -> f64, p: DVec3, h: f64) -> DVec3 {
    let d = |e: DVec3| (f(p + e * h) - f(p - e * h)) / (2.0 * h);
    DVec3::new(d(DVec3::X), d(DVec3::Y), d(DVec3::Z))
}

fn relative(a: DVec3, b: DVec3) -> f64 {
    (a - b).length() / b.length().max(f64::MIN_POSITIVE)
}

#[test]
fn spec_check_33_forces_are_minus_the_gradients() {
    let o = PlannerOptions::default();
    let goal = DVec3::new(0.04, 0.05, 0.45);
    let mut worst: f64 = 0.0;
    for (i, obstacle) in obstacles().iter().enumerate() {
        // ρ < ρ₀ (and above 0.5 mm, where FIRAS is steep but finite).
        for p in points_at(obstacle, 0.5e-3, o.rho0, 50, i as u64) {
            let f_att = attractive_force(o.k_att, p, goal);
            let g_att = gradient(|x| attractive_potential(o.k_att, x, goal), p, 1e-6);
            assert!(
                relative(f_att, -g_att) <= 1e-6,
                "F_att {f_att:?} vs −∇U {g_att:?}"
            );
            let (rho, closest) = obstacle.distance_to_point(p);
            let f_rep = repulsive_force(o.eta, o.rho0, rho, (p - closest) / rho);
            let g_rep = gradient(
                |x| repulsive_potential(o.eta, o.rho0, obstacle.distance_to_point(x).0),
                p,
                1e-9,
            );
            let e = relative(f_rep, -g_rep);
            worst = worst.max(e);
            assert!(
                e <= 1e-6,
                "{}: ρ = {rho}: F_rep {f_rep:?} vs −∇U {g_rep:?}",
                obstacle.name
            );
            // The field sums exactly this term for a single obstacle.
            let field = PotentialField::new(&o, [obstacle.clone()]).unwrap();
            assert!(relative(field.evaluate(p, goal).repulsive, f_rep) < 1e-12);
        }
        // F_rep = 0 beyond ρ₀.
        for p in points_at(obstacle, o.rho0, 3.0 * o.rho0, 50, 10 + i as u64) {
            let field = PotentialField::new(&o, [obstacle.clone()]).unwrap();
            let eval = field.evaluate(p, goal);
            assert_eq!(eval.repulsive, DVec3::ZERO);
            assert_eq!(eval.tangential, DVec3::ZERO);
            assert_eq!(eval.active, 0);
        }
    }
    println!("check 33: worst relative FD error of F_rep {worst:.2e}");
    // ‖F_rep‖ is continuous at ρ₀: below 1e-9 at ρ₀ − 1e-9 (SI), and 0 at ρ₀.
    let ball = Obstacle::ball("b", DVec3::ZERO, 0.005).unwrap();
    let p = DVec3::new(0.005 + o.rho0 - 1e-9, 0.0, 0.0);
    let rho = ball.distance_to_point(p).0;
    let m = repulsive_magnitude(o.eta, o.rho0, rho);
    assert!(m > 0.0 && m < 1e-9, "‖F_rep‖ = {m:e} at ρ = {rho}");
    let field = PotentialField::new(&o, [ball]).unwrap();
    let at = field
        .evaluate(p, DVec3::new(1.0, 0.0, 0.0))
        .repulsive
        .length();
    assert!(at < 1e-9, "{at:e}");
    assert_eq!(repulsive_magnitude(o.eta, o.rho0, o.rho0), 0.0);
}

#[test]
fn spec_check_34_tangential_term() {
    let o = PlannerOptions::default();
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    rng.set_stream(34);
    for (i, obstacle) in obstacles().iter().enumerate() {
        let field = PotentialField::new(&o, [obstacle.clone()]).unwrap();
        for p in points_at(obstacle, 0.5e-3, o.rho0, 100, 20 + i as u64) {
            let goal = p + DVec3::new(
                rng.random_range(-0.05..0.05),
                rng.random_range(-0.05..0.05),
                rng.random_range(-0.05..0.05),
            );
            let eval = field.evaluate(p, goal);
            let (rho, closest) = obstacle.distance_to_point(p);
            let n = (p - closest) / rho;
            let f_tan = eval.tangential;
            let f_rep = eval.repulsive;
            assert!(
                f_tan.dot(n).abs() <= 1e-12 * f_tan.length(),
                "F_tan·n̂ = {:e}",
                f_tan.dot(n)
            );
            assert!((f_tan.length() - f_rep.length()).abs() <= 1e-12 * f_rep.length());
            // A random goal direction is never parallel to n̂: no fallback.
            let g = (goal - p).normalize();
            assert!((g - g.dot(n) * n).length() >= 1e-9);
            assert_eq!(eval.fallbacks, 0);
        }
    }
    // The fallback is used exactly when the projection of ĝ on the tangent plane vanishes.
    let n = DVec3::new(0.3, -0.4, 0.5).normalize();
    let t = n.any_orthonormal_vector();
    for (offset, expect_fallback) in [(0.0, true), (1e-10, true), (2e-9, false), (1e-3, false)] {
        let g = (-n + t * offset).normalize();
        let d = tangential_direction(g, n);
        assert_eq!(d.fallback, expect_fallback, "offset {offset:e}");
        assert!(d.direction.dot(n).abs() < 1e-15);
        if d.fallback {
            assert!((d.direction - n.cross(DVec3::Z).normalize()).length() < 1e-15);
        }
    }
    // Goal straight behind a ball: the field reports the fallback.
    let ball = Obstacle::ball("b", DVec3::ZERO, 0.005).unwrap();
    let field = PotentialField::new(&o, [ball]).unwrap();
    let eval = field.evaluate(DVec3::new(0.0, -0.008, 0.0), DVec3::new(0.0, 0.1, 0.0));
    assert_eq!((eval.active, eval.fallbacks), (1, 1));
    assert!(eval.tangential.dot(DVec3::Y).abs() < 1e-15 * eval.tangential.length());
}

#[test]
fn spec_check_35_free_space_convergence() {
    let field = PotentialField::new(&PlannerOptions::default(), []).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    rng.set_stream(35);
    for _ in 0..20 {
        let mut p = || {
            DVec3::new(
                rng.random_range(-0.3..0.3),
                rng.random_range(-0.3..0.3),
                rng.random_range(0.1..0.5),
            )
        };
        let start = Se3::from_translation(p());
        let goal = Se3::from_rotation_translation(so3::exp(DVec3::new(0.2, 0.4, 0.25)), p());
        let planned = plan(&field, &start, &goal).unwrap();
        assert_eq!(planned.report.status, PlanStatus::Converged);
        for w in planned.path.windows(2) {
            assert!(
                w[1].goal_distance <= w[0].goal_distance,
                "d_g increased at t = {}",
                w[1].time
            );
        }
        assert!(planned.report.final_goal_distance <= 0.5e-3);
    }
}

#[test]
fn spec_check_36_local_minimum_of_a_ball_on_the_line() {
    // E9's start and goal (case-study.toml), a ball of 5 mm radius on their midpoint.
    let case = load_scenario(&scenarios().join("case-study.toml")).unwrap();
    let (start, goal) = (case.start.pose, case.goal.pose);
    let ball = Obstacle::ball("ball", (start.translation + goal.translation) * 0.5, 0.005).unwrap();
    let plain = plan(
        &PotentialField::new(&PlannerOptions::without_tangential(), [ball.clone()]).unwrap(),
        &start,
        &goal,
    )
    .unwrap();
    println!(
        "check 36: plain APF {:?}, d_g = {:.2} mm",
        plain.report.status,
        plain.report.final_goal_distance * 1e3
    );
    assert_eq!(plain.report.status, PlanStatus::LocalMinimum);
    assert!(plain.report.final_goal_distance > 40e-3);
    let with_tan = plan(
        &PotentialField::new(&PlannerOptions::dissertation(), [ball.clone()]).unwrap(),
        &start,
        &goal,
    )
    .unwrap();
    let positions: Vec<DVec3> = with_tan.path.iter().map(|s| s.position).collect();
    let clearance = point_clearance(&positions, [&ball]);
    println!(
        "check 36: with F_tan {:?}, d_g = {:.3} mm, clearance {:.2} mm",
        with_tan.report.status,
        with_tan.report.final_goal_distance * 1e3,
        clearance * 1e3
    );
    assert_eq!(with_tan.report.status, PlanStatus::Converged);
    assert!(with_tan.report.final_goal_distance <= 0.5e-3);
    assert!(clearance > 0.0);
}

#[test]
fn spec_check_37_e9_planner_regression() {
    let case = load_scenario(&scenarios().join("case-study.toml")).unwrap();
    let planned = case.plan().unwrap();
    assert_eq!(planned.report.status, PlanStatus::Converged);
    let o1 = case
        .world
        .scene
        .obstacles
        .iter()
        .find(|o| o.name == "O1")
        .unwrap();
    let windows = influence_windows(&planned.path, o1, case.planner.rho0);
    assert_eq!(windows.len(), 1, "{windows:?}");
    let w = windows[0];
    println!(
        "check 37: O1 influence {:.3}–{:.3} s, box x {:.1}–{:.1}, y {:.1}–{:.1}, z {:.1}–{:.1} mm",
        w.start,
        w.end,
        w.min.x * 1e3,
        w.max.x * 1e3,
        w.min.y * 1e3,
        w.max.y * 1e3,
        w.min.z * 1e3,
        w.max.z * 1e3
    );
    assert!(
        (0.12..=0.25).contains(&w.start),
        "window starts at {}",
        w.start
    );
    assert!((0.45..=0.70).contains(&w.end), "window ends at {}", w.end);
    let positions: Vec<DVec3> = planned.path.iter().map(|s| s.position).collect();
    let clearance = point_clearance(&positions, [o1]);
    println!("check 37: clearance to O1 {:.3} mm", clearance * 1e3);
    assert!(clearance >= 2.5e-3);
    let reached = planned
        .path
        .iter()
        .find(|s| s.goal_distance <= case.goal_reached)
        .map(|s| s.time);
    println!("check 37: within 4 mm of the goal at t = {reached:?} s");
    assert!(reached.is_some_and(|t| t <= 3.5));
    // The orientation reference ends on the geodesic towards R_g, in the plane of R₀ᵀR_g.
    let last = planned.path.last().unwrap();
    let axis = so3::log(case.start.pose.rotation.transpose() * case.goal.pose.rotation);
    let left = so3::log(last.rotation.transpose() * case.goal.pose.rotation);
    assert!(left.cross(axis).length() < 1e-12 && left.dot(axis) >= 0.0);
    assert_eq!(case.start.pose.rotation, DMat3::IDENTITY);
}
