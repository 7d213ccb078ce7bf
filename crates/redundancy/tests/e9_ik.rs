//! SPEC §4 check 21: the E9 OCA-IK regression on the 7-DOF robot.
//!
//! Start, goal and O2 are SPEC E9's (hard-coded in `common`: start (0, 0, 400 mm, 0, 0, 0),
//! goal (40, 50, 450 mm, 0.2, 0.4, 0.25 rad, R = R_z R_y R_x), O2 a sphere of radius 8 mm at
//! (32.8, 47.8, 305.6) mm). The task-space reference is the potential-field planner's path
//! without O1 in closed form (SPEC §2.8 defaults): the attractive field F = k_att (P_g − P_c)
//! with k_att = 1 s⁻¹ never saturates (81 mm · 1 s⁻¹ < v_max = 100 mm/s), so
//! p_d(t) = P_g + (P_0 − P_g) e^{−t}; the orientation follows the progress λ = 1 − e^{−t}
//! along the geodesic R_d = R_0 exp(λ log(R_0ᵀ R_g)). The planner itself (with O1) lives in
//! modex-planner; O1 acts on the EE point only and is not part of the IK check.

// Test helpers abort on a setup error; there is no caller to hand it to.
#![allow(clippy::unwrap_used)]

mod common;

use common::*;
use modex_kinematics::dissertation_7dof;
use modex_kinematics::scene::{Obstacle, Scene};
use modex_lie::{Se3, Twist, so3};
use modex_redundancy::{
    JointTrajectory, OcaOptions, ResolverOptions, SampledTaskReference, TaskReference, TaskSample,
    resolve,
};

const DT: f64 = 1e-3;
const DURATION: f64 = 4.0;

fn e9_reference() -> SampledTaskReference {
    let (start, goal) = (e9_start(), e9_goal());
    let axis_angle = so3::log(start.rotation.transpose() * goal.rotation);
    SampledTaskReference::from_fn(DURATION, DT, |t| {
        let decay = (-t).exp();
        let lambda = 1.0 - decay;
        let p = goal.translation + (start.translation - goal.translation) * decay;
        TaskSample {
            pose: Se3::from_rotation_translation(start.rotation * so3::exp(axis_angle * lambda), p),
            velocity: Twist::new(
                (goal.translation - p) * 1.0,
                start.rotation * axis_angle * decay,
            ),
        }
    })
    .unwrap()
}

fn run(scene: &Scene, oca: bool) -> JointTrajectory {
    let model = dissertation_7dof();
    let options = ResolverOptions {
        oca: OcaOptions {
            enabled: oca,
            ..OcaOptions::default()
        },
        ..ResolverOptions::default()
    };
    resolve(&model, scene, &e9_reference(), &[0.0; 7], DT, options).unwrap()
}

fn o2_scene() -> Scene {
    Scene {
        obstacles: vec![Obstacle::ball("O2", E9_O2_CENTRE, E9_O2_RADIUS).unwrap()],
    }
}

/// ‖p_t(q(T)) − P_g‖ and the angle between R(q(T)) and R_g: SPEC E9's "final error".
fn goal_error(traj: &JointTrajectory) -> (f64, f64) {
    let model = dissertation_7dof();
    let pose = modex_kinematics::tool_pose(&model, traj.q_at(traj.len() - 1)).unwrap();
    let goal = e9_goal();
    (
        (pose.translation - goal.translation).length(),
        so3::angle_between(pose.rotation, goal.rotation),
    )
}

fn rates_within_limits(traj: &JointTrajectory) -> f64 {
    let model = dissertation_7dof();
    let mut worst = f64::NEG_INFINITY;
    for k in 0..traj.len() {
        for (v, j) in traj.qd_at(k).iter().zip(&model.joints) {
            worst = worst.max(v.abs() - j.limits.velocity);
        }
    }
    worst
}

#[test]
fn reference_reaches_the_goal_region_as_the_planner_does() {
    let r = e9_reference();
    assert!((r.duration() - DURATION).abs() < 1e-12);
    // SPEC E9: the EE path is within 4 mm of the goal at t ≈ 3.0 s.
    let d3 = (r.sample(3.0).pose.translation - e9_goal().translation).length();
    assert!(
        (d3 - 0.0809 * (-3.0_f64).exp()).abs() < 1e-4 && d3 < 0.0045,
        "{d3}"
    );
}

#[test]
fn spec_check_21_e9_without_obstacles() {
    let traj = run(&Scene::default(), true);
    let last = traj.records.last().unwrap();
    let (to_goal_p, to_goal_r) = goal_error(&traj);
    println!(
        "E9 without O2: error to the goal at t = 4 s {:.3} mm / {:.5} rad",
        to_goal_p * 1e3,
        to_goal_r
    );
    let peak_scale = traj
        .records
        .iter()
        .map(|r| r.velocity_scale)
        .fold(1.0, f64::max);
    println!(
        "E9 without O2: final error {:.3} mm / {:.5} rad; worst rate excess {:e}; peak velocity scale {peak_scale:.1}",
        last.position_error * 1e3,
        last.orientation_error,
        rates_within_limits(&traj)
    );
    assert!(last.t == 4.0);
    // SPEC E9's "final error" is the distance to the goal at t = 4 s (reference 1.44 mm /
    // 0.0087 rad: the planner's path itself is still 1.48 mm short of the goal then).
    assert!(
        to_goal_p <= 0.002 && to_goal_r <= 0.015,
        "{to_goal_p} {to_goal_r}"
    );
    // The reference itself is tracked: the main-task error at t = 4 s is far smaller.
    assert!(
        last.position_error <= 1e-4 && last.orientation_error <= 1e-3,
        "{last:?}"
    );
    assert!(rates_within_limits(&traj) <= 1e-9);
    // The start is singular: the rates hit their limits at the start (SPEC E9 reference).
    let first = traj.records.iter().position(|r| r.velocity_scale > 1.0);
    println!(
        "first velocity-limited step: {first:?}, scale {:?}",
        first.map(|k| traj.records[k].velocity_scale)
    );
    assert!(first.is_some_and(|k| k < 100), "{first:?}");
}

#[test]
fn spec_check_21_e9_with_o2() {
    let scene = o2_scene();
    let with = run(&scene, true);
    let without = run(&scene, false);
    let (c_with, c_without) = (with.min_clearance(), without.min_clearance());
    let last = with.records.last().unwrap();
    let (to_goal_p, to_goal_r) = goal_error(&with);
    let active_steps = with
        .records
        .iter()
        .filter(|r| r.active_constraints > 0)
        .count();
    println!(
        "E9 with O2: min clearance {:.3} mm with OCA, {:.3} mm without; error to the goal {:.3} mm / {:.5} rad; main-task error {:.3} mm / {:.5} rad ({:.3} mm without OCA); {active_steps} steps with an active row",
        c_with * 1e3,
        c_without * 1e3,
        to_goal_p * 1e3,
        to_goal_r,
        last.position_error * 1e3,
        last.orientation_error,
        without.records.last().unwrap().position_error * 1e3,
    );
    assert!(
        c_without < 0.010,
        "O2 must enter the SOI without OCA: {c_without}"
    );
    assert!(c_with > c_without);
    assert!(c_with >= 0.005, "{c_with}");
    // Final error ≤ 4 mm (reference 3.10 mm), to the goal and to the reference alike.
    assert!(to_goal_p <= 0.004, "{to_goal_p}");
    assert!(last.position_error <= 0.004, "{last:?}");
    assert!(rates_within_limits(&with) <= 1e-9);
    assert!(rates_within_limits(&without) <= 1e-9);
    let model = dissertation_7dof();
    for k in 0..with.len() {
        for (q, j) in with.q_at(k).iter().zip(&model.joints) {
            assert!(
                j.limits.contains(*q),
                "sample {k}: {q} outside {:?}",
                j.limits
            );
        }
    }
}
