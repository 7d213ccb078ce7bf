//! The velocity-level entry point: sampling, integration, differencing, the position-only
//! task, and invalid input.

// Test helpers abort on a setup error; there is no caller to hand it to.
#![allow(clippy::unwrap_used)]

mod common;

use common::*;
use glam::DVec3;
use modex_kinematics::scene::{Obstacle, Scene};
use modex_kinematics::{dissertation_7dof, tool_pose};
use modex_lie::{Se3, Twist, so3};
use modex_redundancy::{
    JointTrajectory, MainTask, RedundancyError, Resolver, ResolverOptions, SampledTaskReference,
    TaskReference, TaskSample, resolve,
};

/// A straight-line, constant-rotation-rate move from the tool pose at `q0` over `duration`.
fn line_reference(q0: &[f64], offset: DVec3, turn: DVec3, duration: f64) -> SampledTaskReference {
    let model = dissertation_7dof();
    let start = tool_pose(&model, q0).unwrap();
    SampledTaskReference::from_fn(duration, 1e-3, |t| {
        let s = t / duration;
        TaskSample {
            pose: Se3::from_rotation_translation(
                so3::exp(turn * s) * start.rotation,
                start.translation + offset * s,
            ),
            velocity: Twist::new(offset / duration, turn / duration),
        }
    })
    .unwrap()
}

fn run(reference: &SampledTaskReference, q0: &[f64], options: ResolverOptions) -> JointTrajectory {
    resolve(
        &dissertation_7dof(),
        &Scene::default(),
        reference,
        q0,
        1e-3,
        options,
    )
    .unwrap()
}

#[test]
fn samples_integrate_and_difference_consistently() {
    let model = dissertation_7dof();
    let q0 = [0.01, 0.2, 0.3, 0.01, -0.4, 0.3, 0.1];
    let reference = line_reference(
        &q0,
        DVec3::new(0.02, -0.01, 0.01),
        DVec3::new(0.0, 0.1, 0.2),
        1.0,
    );
    let traj = run(&reference, &q0, ResolverOptions::default());
    let (n, dt) = (7, traj.dt);
    assert_eq!(traj.len(), 1001);
    assert_eq!(traj.q.len(), 1001 * n);
    assert_eq!(traj.q_at(0), &q0);
    for k in 0..traj.len() {
        assert_eq!(traj.records[k].t, k as f64 * dt);
    }
    for k in 0..traj.len() - 1 {
        for j in 0..n {
            let euler = (traj.q_at(k)[j] + traj.qd_at(k)[j] * dt)
                .clamp(model.joints[j].limits.lower, model.joints[j].limits.upper);
            assert_eq!(traj.q_at(k + 1)[j], euler);
        }
    }
    for k in 1..traj.len() - 1 {
        for j in 0..n {
            let central = (traj.qd_at(k + 1)[j] - traj.qd_at(k - 1)[j]) / (2.0 * dt);
            assert_eq!(traj.qdd_at(k)[j], central);
        }
    }
    let last = traj.len() - 1;
    assert_eq!(
        traj.qdd_at(0)[2],
        (traj.qd_at(1)[2] - traj.qd_at(0)[2]) / dt
    );
    assert_eq!(
        traj.qdd_at(last)[2],
        (traj.qd_at(last)[2] - traj.qd_at(last - 1)[2]) / dt
    );
    // A reachable reference from a non-singular start is tracked closely throughout.
    let worst = traj
        .records
        .iter()
        .map(|r| r.position_error)
        .fold(0.0, f64::max);
    assert!(worst < 1e-4, "{worst}");
    assert!(
        traj.records
            .iter()
            .all(|r| r.min_clearance == f64::INFINITY)
    );
}

#[test]
fn position_only_task_tracks_the_position_and_ignores_orientation() {
    let q0 = [0.01, 0.2, 0.3, 0.01, -0.4, 0.3, 0.1];
    // The reference turns the tool by 0.6 rad; the position task does not follow it.
    let reference = line_reference(
        &q0,
        DVec3::new(0.02, 0.02, -0.01),
        DVec3::new(0.6, 0.0, 0.0),
        1.0,
    );
    let pose_task = run(&reference, &q0, ResolverOptions::default());
    let position_task = run(
        &reference,
        &q0,
        ResolverOptions {
            main_task: MainTask::Position,
            ..ResolverOptions::default()
        },
    );
    let (a, b) = (
        pose_task.records.last().unwrap(),
        position_task.records.last().unwrap(),
    );
    assert!(b.position_error < 1e-5, "{b:?}");
    assert!(a.orientation_error < 1e-3, "{a:?}");
    assert!(b.orientation_error > 0.1, "{b:?}");
}

#[test]
fn resolving_twice_is_bit_identical() {
    let q0 = [0.0; 7];
    let reference = line_reference(
        &q0,
        DVec3::new(0.03, 0.04, 0.03),
        DVec3::new(0.1, 0.2, 0.1),
        0.5,
    );
    let scene = Scene {
        obstacles: vec![Obstacle::ball("O2", E9_O2_CENTRE, E9_O2_RADIUS).unwrap()],
    };
    let model = dissertation_7dof();
    let a = resolve(
        &model,
        &scene,
        &reference,
        &q0,
        1e-3,
        ResolverOptions::default(),
    )
    .unwrap();
    let b = resolve(
        &model,
        &scene,
        &reference,
        &q0,
        1e-3,
        ResolverOptions::default(),
    )
    .unwrap();
    assert!(
        a.q.iter()
            .zip(&b.q)
            .all(|(x, y)| x.to_bits() == y.to_bits())
    );
    assert!(
        a.qdd
            .iter()
            .zip(&b.qdd)
            .all(|(x, y)| x.to_bits() == y.to_bits())
    );
    assert_eq!(a.records, b.records);
}

#[test]
fn invalid_input_is_an_error() {
    let model = dissertation_7dof();
    let scene = Scene::default();
    let reference = line_reference(&[0.0; 7], DVec3::X * 0.01, DVec3::ZERO, 0.1);
    let o = ResolverOptions::default();
    let mut q = [0.0; 7];
    q[0] = 0.031;
    assert!(matches!(
        resolve(&model, &scene, &reference, &q, 1e-3, o),
        Err(RedundancyError::OutOfLimits {
            what: "q0",
            index: 0,
            ..
        })
    ));
    assert!(resolve(&model, &scene, &reference, &[0.0; 6], 1e-3, o).is_err());
    assert!(matches!(
        resolve(&model, &scene, &reference, &[0.0; 7], 0.0, o),
        Err(RedundancyError::InvalidOption { field: "dt", .. })
    ));
    struct NanReference;
    impl TaskReference for NanReference {
        fn duration(&self) -> f64 {
            0.01
        }
        fn sample(&self, t: f64) -> TaskSample {
            let mut s = TaskSample::hold(Se3::IDENTITY);
            if t > 0.005 {
                s.velocity.v.x = f64::NAN;
            }
            s
        }
    }
    assert!(matches!(
        resolve(&model, &scene, &NanReference, &[0.0; 7], 1e-3, o),
        Err(RedundancyError::InvalidReference { .. })
    ));
    // A resolver is bound to the number of obstacles it was built for.
    let mut r = Resolver::new(&model, &scene, o).unwrap();
    let two = Scene {
        obstacles: vec![Obstacle::ball("a", DVec3::X, 0.01).unwrap()],
    };
    assert!(matches!(
        r.step(&model, &two, &[0.0; 7], &reference.sample(0.0), 1e-3),
        Err(RedundancyError::SceneMismatch {
            expected: 0,
            got: 1
        })
    ));
    let bad = ResolverOptions {
        weights: modex_redundancy::WdlsWeights {
            orientation_length_mm: -1.0,
            ..Default::default()
        },
        ..o
    };
    assert!(matches!(
        Resolver::new(&model, &scene, bad),
        Err(RedundancyError::InvalidOption {
            field: "weights.orientation_length_mm",
            ..
        })
    ));
}

#[test]
fn options_round_trip_through_serde_with_defaults() {
    // Every option struct fills missing fields with the SPEC defaults.
    let o: ResolverOptions = serde_json::from_str(r#"{"gains": {"position": 5.0}}"#).unwrap();
    assert_eq!(o.gains.position, 5.0);
    assert_eq!(o.gains.orientation, 20.0);
    assert_eq!(o.weights.orientation_length_mm, 100.0);
    assert_eq!(o.oca.surface_of_influence, 0.010);
    assert!(serde_json::from_str::<ResolverOptions>(r#"{"gainz": {}}"#).is_err());
}

/// A ball whose surface is `gap` (m) from capsule `capsule`'s surface at `q`, on the side the
/// link's closest point faces away from the axis.
fn ball_at_gap(model: &modex_kinematics::Model, q: &[f64], capsule: usize, gap: f64) -> Obstacle {
    let mut data = model.create_data();
    modex_kinematics::forward_kinematics(model, &mut data, q).unwrap();
    let (a, b) = modex_kinematics::scene::capsule_segment(model, &data, capsule).unwrap();
    let mid = 0.5 * (a + b);
    let axis = (b - a).normalize();
    let side = axis.any_orthonormal_vector();
    let radius = 5e-3;
    let centre = mid + side * (model.capsules[capsule].radius + gap + radius);
    Obstacle::ball(format!("ball-{capsule}"), centre, radius).unwrap()
}

#[test]
fn revealing_an_obstacle_keeps_the_hysteresis_of_the_others() {
    let model = dissertation_7dof();
    let q = [0.01, 0.2, 0.3, 0.01, -0.4, 0.3, 0.1];
    let options = ResolverOptions::default();
    let (ro, h) = (options.oca.surface_of_influence, options.oca.hysteresis);
    assert!(h > 0.0, "the test needs a hysteresis band");
    let hold = TaskSample::hold(tool_pose(&model, &q).unwrap());
    // Obstacle A inside R_o activates its pair; moved into the band (R_o, R_o + h] it stays
    // active only through the hysteresis.
    let inside = Scene {
        obstacles: vec![ball_at_gap(&model, &q, 1, 0.5 * ro)],
    };
    let band = Scene {
        obstacles: vec![ball_at_gap(&model, &q, 1, ro + 0.5 * h)],
    };
    let mut resolver = Resolver::new(&model, &inside, options).unwrap();
    assert_eq!(
        resolver
            .step(&model, &inside, &q, &hold, 1e-3)
            .unwrap()
            .active_constraints,
        1
    );
    // Same obstacle identity (index 0 → 0) at its band position: still active.
    resolver.set_scene(&model, &band, &[Some(0)]).unwrap();
    assert_eq!(
        resolver
            .step(&model, &band, &q, &hold, 1e-3)
            .unwrap()
            .active_constraints,
        1
    );
    // A second obstacle is revealed far away, listed first: A's pair keeps its state.
    let far = Obstacle::ball("far", DVec3::new(1.0, 1.0, 1.0), 0.01).unwrap();
    let revealed = Scene {
        obstacles: vec![far, band.obstacles[0].clone()],
    };
    resolver
        .set_scene(&model, &revealed, &[None, Some(0)])
        .unwrap();
    let kept = *resolver.step(&model, &revealed, &q, &hold, 1e-3).unwrap();
    assert_eq!(kept.active_constraints, 1, "A stays active in the band");
    let c = model.capsules.len();
    let capsule = 1;
    assert!(resolver.activation().is_active(capsule * 2 + 1));
    assert_eq!(resolver.activation().count(), 1);
    // A resolver rebuilt for the new scene has forgotten A: in the band it is released.
    let mut rebuilt = Resolver::new(&model, &revealed, options).unwrap();
    let fresh = *rebuilt.step(&model, &revealed, &q, &hold, 1e-3).unwrap();
    assert_eq!(fresh.active_constraints, 0, "a rebuilt resolver resets A");
    assert_eq!(rebuilt.activation().as_slice().len(), c * 2);
    // By identity: the same correspondence is found from the scenes themselves.
    let mut by_identity = Resolver::new(&model, &band, options).unwrap();
    by_identity.set_scene(&model, &inside, &[Some(0)]).unwrap();
    by_identity.step(&model, &inside, &q, &hold, 1e-3).unwrap();
    by_identity.set_scene(&model, &band, &[Some(0)]).unwrap();
    by_identity
        .set_scene_from(&model, &band, &revealed)
        .unwrap();
    assert_eq!(
        by_identity
            .step(&model, &revealed, &q, &hold, 1e-3)
            .unwrap()
            .active_constraints,
        1
    );
    // A bad correspondence is an error, not a panic.
    assert!(resolver.set_scene(&model, &revealed, &[None]).is_err());
    assert!(resolver.set_scene(&model, &band, &[Some(7)]).is_err());
}
