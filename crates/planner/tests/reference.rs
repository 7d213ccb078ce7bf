//! The timed reference: it starts and ends where it should, respects its bounds everywhere,
//! and its velocity, acceleration and angular velocity are the derivatives of its position
//! and orientation.

use glam::DVec3;
use modex_lie::so3;
use modex_planner::metrics::point_clearance;
use modex_planner::{Reference, TimingOptions, load_scenario, reference_of};
use std::path::PathBuf;

fn case_reference(timing: &TimingOptions) -> (modex_planner::Scenario, Reference) {
    let path =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../fixtures/scenarios/case-study.toml");
    let case = load_scenario(&path).expect("case-study.toml loads");
    let planned = case.plan().expect("a plan");
    let r = reference_of(
        &planned,
        &case.start.pose,
        &case.goal.pose,
        0.0,
        0.0,
        timing,
    )
    .expect("a reference");
    (case, r)
}

#[test]
fn starts_at_the_start_and_rests_at_the_goal() {
    let (case, r) = case_reference(&TimingOptions::default());
    let s0 = r.sample(r.start_time());
    assert!((s0.position - case.start.pose.translation).length() < 1e-15);
    assert_eq!(s0.velocity, DVec3::ZERO);
    let end = r.sample(r.end_time());
    assert!((end.position - case.goal.pose.translation).length() < 1e-12);
    assert!(so3::angle_between(end.rotation, case.goal.pose.rotation) < 1e-12);
    assert_eq!(
        (end.velocity, end.acceleration, end.angular_velocity),
        (DVec3::ZERO, DVec3::ZERO, DVec3::ZERO)
    );
    let later = r.sample(r.end_time() + 1.0);
    assert_eq!(later.position, end.position);
    println!(
        "reference duration {:.3} s, smoothing moved the path by ≤ {:.3} mm",
        r.duration(),
        r.max_deviation() * 1e3
    );
}

#[test]
fn bounds_hold_at_every_sample() {
    for timing in [
        TimingOptions::default(),
        TimingOptions {
            v_max: 0.2,
            a_max: 5.0,
            omega_max: 3.0,
            spacing: 0.2e-3,
            smoothing_passes: 0,
        },
        TimingOptions {
            v_max: 0.01,
            a_max: 0.01,
            omega_max: 0.05,
            spacing: 2e-3,
            smoothing_passes: 10,
        },
    ] {
        let (_, r) = case_reference(&timing);
        let (mut v, mut a, mut w) = (0.0f64, 0.0f64, 0.0f64);
        for s in r.samples(1e-4).unwrap() {
            v = v.max(s.velocity.length());
            a = a.max(s.acceleration.length());
            w = w.max(s.angular_velocity.length());
        }
        println!(
            "{timing:?}: max ‖ṗ‖ {v:.4} m/s, ‖p̈‖ {a:.4} m/s², ‖ω‖ {w:.4} rad/s, T = {:.3} s",
            r.duration()
        );
        assert!(v <= timing.v_max * (1.0 + 1e-12), "speed {v}");
        assert!(a <= timing.a_max * (1.0 + 1e-12), "acceleration {a}");
        assert!(w <= timing.omega_max * (1.0 + 1e-12), "angular rate {w}");
        // The bounds are used, not just respected: the profile is not needlessly slow.
        assert!(v > 0.5 * timing.v_max || a > 0.5 * timing.a_max || w > 0.5 * timing.omega_max);
    }
}

#[test]
fn rates_are_the_derivatives() {
    let (_, r) = case_reference(&TimingOptions::default());
    let knots = r.knot_times();
    let h = 1e-7;
    let (mut ev, mut ea, mut ew) = (0.0f64, 0.0f64, 0.0f64);
    // Span midpoints: the parametrisation is smooth inside a span (ü jumps at knots).
    for k in knots.windows(2).step_by(7) {
        if k[1] - k[0] < 4.0 * h {
            continue;
        }
        let t = 0.5 * (k[0] + k[1]);
        let (a, s, b) = (r.sample(t - h), r.sample(t), r.sample(t + h));
        ev = ev.max(((b.position - a.position) / (2.0 * h) - s.velocity).length());
        ea = ea.max(((b.velocity - a.velocity) / (2.0 * h) - s.acceleration).length());
        ew = ew.max(
            (so3::log(b.rotation * a.rotation.transpose()) / (2.0 * h) - s.angular_velocity)
                .length(),
        );
    }
    println!("FD errors: ṗ {ev:.2e} m/s, p̈ {ea:.2e} m/s², ω {ew:.2e} rad/s");
    // Central differences with h = 1e-7 s: truncation ~h²·(third derivative), rounding ~1e-16/h.
    assert!(ev <= 1e-7, "{ev:e}");
    assert!(ea <= 1e-6, "{ea:e}");
    assert!(ew <= 1e-7, "{ew:e}");
    // Across knots ṗ is continuous (u̇ is), so the velocity never jumps.
    for &t in knots.iter().skip(1).take(knots.len() - 2) {
        let jump = (r.sample(t + 1e-12).velocity - r.sample(t - 1e-12).velocity).length();
        assert!(jump < 1e-9, "velocity jump {jump:e} at t = {t}");
    }
}

#[test]
fn smoothing_keeps_clear_of_o1() {
    let (case, r) = case_reference(&TimingOptions::default());
    let o1: Vec<_> = case.world.point_obstacles().collect();
    let points: Vec<DVec3> = r
        .samples(1e-3)
        .unwrap()
        .iter()
        .map(|s| s.position)
        .collect();
    let c = point_clearance(&points, o1.iter().copied());
    println!(
        "reference clearance to O1 {:.3} mm (max deviation {:.3} mm)",
        c * 1e3,
        r.max_deviation() * 1e3
    );
    assert!(c >= 2.5e-3);
}

#[test]
fn start_speed_is_kept_when_the_limits_allow() {
    let points: Vec<DVec3> = (0..=100)
        .map(|i| DVec3::new(i as f64 * 1e-3, 0.0, 0.4))
        .collect();
    let timing = TimingOptions::default();
    let id = glam::DMat3::IDENTITY;
    let r = Reference::along(&points, id, points[100], id, 2.0, 0.03, &timing).unwrap();
    let s = r.sample(2.0);
    assert!(
        (s.velocity - DVec3::new(0.03, 0.0, 0.0)).length() < 1e-12,
        "{:?}",
        s.velocity
    );
    assert_eq!(r.start_time(), 2.0);
    // On a straight line the profile is the trapezoid with tangential acceleration a_max/2
    // (the other half is reserved for the curvature term A_j u̇²), 30 → 50 → 0 mm/s over 0.1 m.
    let a = 0.5 * timing.a_max;
    let (v0, v) = (0.03, timing.v_max);
    let ramps = (v - v0) / a + v / a;
    let cruise = (0.1 - (v * v - v0 * v0) / (2.0 * a) - v * v / (2.0 * a)) / v;
    let trapezoid = ramps + cruise;
    println!(
        "straight line: T = {:.4} s, trapezoid {trapezoid:.4} s",
        r.duration()
    );
    assert!((r.duration() - trapezoid).abs() <= 0.01 * trapezoid);
    // A single point is a constant reference.
    let still = Reference::along(&points[..1], id, points[0], id, 0.0, 0.0, &timing).unwrap();
    assert_eq!(still.duration(), 0.0);
    assert!((still.sample(1.0).position - points[0]).length() < 1e-15);
    // A path shorter than one resampling spacing, from rest, still ends (in finite time, at
    // its end point).
    let tiny = [points[0], points[0] + DVec3::new(1e-4, 0.0, 0.0)];
    let short = Reference::along(&tiny, id, tiny[1], id, 0.0, 0.0, &timing).unwrap();
    assert!(
        short.duration().is_finite() && short.duration() > 0.0,
        "{}",
        short.duration()
    );
    assert!((short.sample(short.end_time()).position - tiny[1]).length() < 1e-12);
}
