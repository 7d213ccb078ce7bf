//! The mission loop: SPEC check 21 on the E9 pipeline, missions that are not the
//! dissertation's, the bad endings (goal outside the workspace, start in collision, a diverging
//! controller) as verdicts, and the streaming and determinism contracts.

// Test helpers abort on a setup error; there is no caller to hand it to.
#![allow(clippy::unwrap_used)]

use modex_sim::mission::{EventKind, Mission, MissionFile, StepRecorder, parse_mission_file};
use modex_sim::{NoObserver, run_mission};
use std::path::{Path, PathBuf};

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fixtures")
}

fn case_study_text() -> String {
    std::fs::read_to_string(fixtures().join("scenarios/case-study.toml")).unwrap()
}

fn mission_file(text: &str) -> MissionFile {
    parse_mission_file(text, "test.toml", &fixtures().join("robots")).unwrap()
}

fn kinematic(text: &str) -> Mission {
    let f = mission_file(text);
    f.missions
        .into_iter()
        .find(|m| m.control.is_none())
        .expect("a kinematic mission")
}

/// The case study's scene with its [mission], [[controller]] and [[plant]] sections cut
/// (a kinematic mission), plus `extra` appended.
fn scene_only(extra: &str) -> String {
    let text = case_study_text();
    let cut = text.find("\n[mission]").unwrap();
    format!("{}\n{extra}", &text[..cut])
}

#[test]
fn the_case_study_file_holds_the_e9_controllers_and_plants() {
    use modex_control::{
        BelbicSmcLawAParams, BelbicSmcLawBParams, ControllerParams, LqrParams, SmcParams,
    };
    use modex_sim::mission::{DisturbanceModel, Uncertainty};
    let f = mission_file(&case_study_text());
    assert_eq!(f.missions.len(), 8, "4 controllers × 2 plants");
    let params: Vec<&ControllerParams> = f
        .missions
        .iter()
        .step_by(2)
        .map(|m| &m.control.as_ref().unwrap().params)
        .collect();
    assert_eq!(params[0], &ControllerParams::Smc(SmcParams::e9()));
    assert_eq!(
        params[1],
        &ControllerParams::BelbicSmcLawB(BelbicSmcLawBParams::e9())
    );
    assert_eq!(
        params[2],
        &ControllerParams::BelbicSmcLawA(BelbicSmcLawAParams::e9())
    );
    assert_eq!(params[3], &ControllerParams::Lqr(LqrParams::e9()));
    let plants: Vec<_> = f.missions[..2]
        .iter()
        .map(|m| m.control.as_ref().unwrap().plant.clone())
        .collect();
    assert_eq!(
        plants[0].uncertainty,
        Uncertainty::Seeded {
            fraction: 0.05,
            seed: 0
        }
    );
    assert_eq!(
        plants[1].uncertainty,
        Uncertainty::WorstCase { fraction: 0.05 }
    );
    for p in &plants {
        assert_eq!(
            p.disturbance,
            DisturbanceModel::Eq79 {
                seed: 1,
                hold: 1e-3
            }
        );
        assert_eq!(p.step, 1e-5);
    }
    assert_eq!(f.missions[0].duration, 4.0);
    assert_eq!(f.missions[0].dt, 1e-3);
}

/// SPEC check 21 on the E9 pipeline itself: the planner's timed reference (O1 known, sensing
/// on) resolved with OCA against O2, without OCA, and without O2.
#[test]
fn check_21_on_the_e9_pipeline() {
    let with = run_mission(&kinematic(&scene_only("")), &mut NoObserver).unwrap();
    let without = run_mission(
        &kinematic(&scene_only("[mission]\noca = false\n")),
        &mut NoObserver,
    )
    .unwrap();
    let text = scene_only("");
    let o2 = text.find("[[obstacles]]\nname = \"O2\"").unwrap();
    let paper = text.find("\n[paper]").unwrap();
    let free_text = format!("{}{}", &text[..o2], &text[paper..]);
    let free = run_mission(&kinematic(&free_text), &mut NoObserver).unwrap();
    // Clearance to O2: the reference configuration's smallest capsule clearance (O1 acts on
    // the tool point only, and its clearance is counted separately below).
    let o2_clearance = |run: &modex_sim::MissionRun| {
        let o2 = run
            .metrics
            .obstacles
            .iter()
            .find(|o| o.name == "O2")
            .unwrap();
        o2.min_reference_clearance.unwrap()
    };
    println!(
        "with OCA {:?}, without {:?}, free {:?}",
        with.metrics, without.metrics.min_reference_clearance, free.metrics.final_goal_error
    );
    let (c_with, c_without) = (o2_clearance(&with), o2_clearance(&without));
    assert!(
        c_with.value > c_without.value,
        "{c_with:?} vs {c_without:?}"
    );
    assert!(c_with.value >= 5e-3, "{c_with:?}");
    assert!(
        with.metrics.final_goal_error.0 <= 4e-3,
        "{:?}",
        with.metrics.final_goal_error
    );
    assert!(
        free.metrics.final_goal_error.0 <= 2e-3,
        "{:?}",
        free.metrics.final_goal_error
    );
    assert!(
        free.metrics.final_goal_error.1 <= 0.015,
        "{:?}",
        free.metrics.final_goal_error
    );
    for run in [&with, &without, &free] {
        assert!(run.metrics.worst_rate_excess <= 1e-9);
        assert!(run.metrics.within_joint_limits);
        assert_eq!(run.time, 4.0);
    }
}

#[test]
fn case_study_kinematic_mission_reaches_and_streams() {
    let m = kinematic(&scene_only(""));
    let mut rec = StepRecorder::every(100);
    let run = run_mission(&m, &mut rec).unwrap();
    assert!(run.verdict.reached(), "{}", run.verdict);
    let steps = rec.finish();
    assert_eq!(steps.len(), 41, "ticks 0, 100, …, 4000");
    assert_eq!(run.ticks, 4001);
    let discovered: Vec<&str> = run
        .events
        .iter()
        .filter_map(|e| match &e.kind {
            EventKind::ObstacleDiscovered { name, .. } => Some(name.as_str()),
            _ => None,
        })
        .collect();
    assert_eq!(discovered, ["O1", "O2"]);
    assert!(
        run.events.windows(2).all(|w| w[0].time <= w[1].time),
        "events in time order"
    );
    // Deterministic: the same mission twice gives the same run, bit for bit.
    let again = run_mission(&m, &mut NoObserver).unwrap();
    assert_eq!(again, run);
}

#[test]
fn a_controlled_case_study_tracks_and_reports_the_plant() {
    let mut f = mission_file(&case_study_text());
    let mut m = f.missions.remove(0);
    m.duration = 0.3;
    let mut rec = StepRecorder::every(50);
    let run = run_mission(&m, &mut rec).unwrap();
    assert_eq!(run.controller.as_deref(), Some("smc-sign"));
    assert_eq!(run.ticks, 301);
    let tracking = run.metrics.tracking.as_ref().unwrap();
    assert!(tracking.max_position_error.value.is_finite());
    assert!(tracking.max_position_error.value < 5e-3, "{tracking:?}");
    let report = run.closed_loop.as_ref().unwrap();
    assert!(report.completed());
    assert_eq!(report.samples, 30_000);
    assert_eq!(report.robust_series[0].len(), 30_000);
    let steps = rec.finish();
    assert!(steps.iter().all(|s| s.q.is_some() && s.tau.is_some()));
    // Not reached in 0.3 s: the verdict says why, with finite numbers.
    match &run.verdict {
        modex_sim::Verdict::NotReached(modex_sim::mission::NotReached::OutOfTime {
            final_distance,
            closest_distance,
            ..
        }) => assert!(final_distance.is_finite() && closest_distance.is_finite()),
        v => panic!("{v}"),
    }
}

#[test]
fn the_same_loop_runs_the_joint_reference_as_a_whole_trajectory_would() {
    // The controller between ticks sees the interpolated reference: the mission's closed loop
    // equals run_closed_loop on the kinematic mission's sampled reference, bit for bit.
    use modex_sim::{LoopOptions, Plant, SampledJointReference, run_closed_loop};
    let f = mission_file(&case_study_text());
    let mut controlled = f.missions[0].clone();
    controlled.duration = 0.05;
    let mut kin = controlled.clone();
    kin.control = None;
    let mut rec = StepRecorder::every(1);
    run_mission(&kin, &mut rec).unwrap();
    let steps = rec.finish();
    let reference = SampledJointReference::new(
        1e-3,
        steps.iter().map(|s| s.q_reference.clone()).collect(),
        steps.iter().map(|s| s.qd_reference.clone()).collect(),
        {
            // q̈ by the one stencil.
            let last = steps.len() - 1;
            (0..=last)
                .map(|k| {
                    let (a, b, span) =
                        modex_redundancy::trajectory::acceleration_stencil(k, last).unwrap();
                    (0..7)
                        .map(|j| {
                            (steps[b].qd_reference[j] - steps[a].qd_reference[j])
                                / (f64::from(span) * 1e-3)
                        })
                        .collect()
                })
                .collect()
        },
    )
    .unwrap();
    let c = controlled.control.as_ref().unwrap();
    let mission = run_mission(&controlled, &mut NoObserver).unwrap();
    let truth = modex_dynamics::perturb::perturbed_model(
        &controlled.robot_description,
        &modex_dynamics::perturb::ParameterFactors::seeded(7, 0.05, 0),
    )
    .unwrap();
    let mut plant = Plant::new(&truth, &controlled.start_q, &[0.0; 7]).unwrap();
    let mut controller = c.params.build(&controlled.model).unwrap();
    let mut options = LoopOptions::continuous(0.05);
    options.keep_robust_series = true;
    options.log_every = 100;
    options.guard.max_position = Some(50.0);
    let mut disturbance = modex_sim::CaseStudyDisturbance::new(1, 1e-3);
    let whole = run_closed_loop(
        &mut plant,
        controller.as_mut(),
        &reference,
        &mut disturbance,
        &options,
    )
    .unwrap();
    assert_eq!(mission.closed_loop.as_ref().unwrap(), &whole);
}

/// A hyper-4 chain threading a seeded rubble field, start and goal given as poses only.
#[test]
fn a_hyper_chain_threads_rubble() {
    let text = r#"
name = "hyper-4 rubble"
robot = "hyper-4"
duration_s = 6.0
[start]
q = [0.0, 0.0, 0.2, 0.0, 0.0, -0.2, 0.0, 0.0, 0.2, 0.0, 0.0, -0.2, 0.0]
[goal]
position_mm = [60.0, 20.0, 700.0]
[planner]
goal_reached_mm = 5.0
[sensors]
range_mm = 30.0
surface_of_influence_mm = 25.0
[rubble]
seed = 3
count = 6
region_min_mm = [-40.0, -40.0, 600.0]
region_max_mm = [120.0, 80.0, 760.0]
size_mm = [4.0, 8.0]
keep_out_mm = 25.0
"#;
    let f = parse_mission_file(text, "hyper.toml", Path::new(".")).unwrap();
    let run = run_mission(&f.missions[0], &mut NoObserver).unwrap();
    assert!(run.verdict.reached(), "{}", run.verdict);
    // The rubble was there to be avoided: it was sensed, and never penetrated.
    let clearance = run.metrics.min_clearance.unwrap();
    assert!(clearance.value > 0.0, "{clearance:?}");
    assert!(
        run.metrics
            .obstacles
            .iter()
            .any(|o| o.discovered_at.is_some())
    );
    let collided = run
        .events
        .iter()
        .any(|e| matches!(e.kind, EventKind::Collision { .. }));
    assert!(
        !(collided && run.verdict.reached()),
        "never reached through a collision"
    );
}

#[test]
fn a_goal_outside_the_workspace_is_a_verdict() {
    let text = scene_only("");
    let goal_q = text.find("q = [0.0290").unwrap();
    let end = goal_q + text[goal_q..].find('\n').unwrap();
    let text = format!("{}{}", &text[..goal_q], &text[end..]).replace(
        "position_mm = [40.0, 50.0, 450.0]",
        "position_mm = [40.0, 50.0, 900.0]",
    );
    let run = run_mission(&kinematic(&text), &mut NoObserver).unwrap();
    match &run.verdict {
        modex_sim::Verdict::NotReached(modex_sim::mission::NotReached::OutsideWorkspace {
            distance_from_base,
            reach,
        }) => assert!(distance_from_base > reach),
        v => panic!("{v}"),
    }
    assert!(run.metrics.final_goal_error.0.is_finite());
}

#[test]
fn a_start_in_collision_is_a_verdict_and_nothing_runs() {
    // A ball around link 1 at the home configuration, acting on the capsules.
    let text = scene_only(
        "\n[[obstacles]]\nname = \"post\"\nshape = \"ball\"\nacts_on = \"link_capsules\"\ncentre_mm = [5.0, 0.0, 100.0]\nradius_mm = 10.0\n",
    );
    let run = run_mission(&kinematic(&text), &mut NoObserver).unwrap();
    match &run.verdict {
        modex_sim::Verdict::NotReached(modex_sim::mission::NotReached::StartInCollision {
            obstacle,
            depth,
            ..
        }) => {
            assert_eq!(obstacle, "post");
            assert!(*depth > 0.0);
        }
        v => panic!("{v}"),
    }
    assert_eq!(run.ticks, 0);
}

#[test]
fn a_diverging_controller_is_a_verdict() {
    let mut f = mission_file(&case_study_text());
    // Law A on the seeded plant (SPEC Q32: it diverges).
    let mut m = f
        .missions
        .drain(..)
        .find(|m| m.control.as_ref().unwrap().label == "belbic-smc-law-a")
        .unwrap();
    m.duration = 2.0;
    let run = run_mission(&m, &mut NoObserver).unwrap();
    match &run.verdict {
        modex_sim::Verdict::NotReached(modex_sim::mission::NotReached::Diverged { divergence }) => {
            assert!(divergence.time > 0.0 && divergence.time < 2.0)
        }
        v => panic!("{v}"),
    }
    assert!(
        run.events
            .iter()
            .any(|e| matches!(e.kind, EventKind::Diverged { .. }))
    );
    let json = serde_json::to_string(&run).unwrap();
    assert!(!json.contains("NaN") && !json.contains("inf"), "{json}");
}

#[test]
fn per_obstacle_clearances_agree_with_the_smallest_and_with_the_metrics() {
    let m = kinematic(&scene_only(""));
    let mut rec = StepRecorder::every(1);
    let run = run_mission(&m, &mut rec).unwrap();
    let steps = rec.finish();
    for s in &steps {
        let smallest = s
            .obstacle_clearance
            .iter()
            .copied()
            .fold(f64::INFINITY, f64::min);
        assert_eq!(smallest, s.clearance, "at t = {}", s.time);
    }
    for (i, o) in run.metrics.obstacles.iter().enumerate() {
        let min = steps
            .iter()
            .map(|s| s.obstacle_clearance[i])
            .fold(f64::INFINITY, f64::min);
        assert_eq!(o.min_clearance.unwrap().value, min, "{}", o.name);
        assert_eq!(o.min_reference_clearance.unwrap().value, min, "{}", o.name);
    }
}

/// A scene loaded from the project's rubble mesh and point cloud: reaches its goal or says
/// why, never through a penetration, every number finite.
#[test]
fn a_mission_among_a_mesh_and_a_point_cloud() {
    let path = fixtures().join("missions/rubble-mesh.toml");
    let f = modex_sim::load_mission_file(&path).unwrap();
    let m = &f.missions[0];
    assert!(
        m.world.scene.obstacles.len() > 2,
        "the cloud gives one ball per voxel"
    );
    assert!(
        m.world
            .scene
            .obstacles
            .iter()
            .any(|o| matches!(o.shape, modex_kinematics::ObstacleShape::TriMesh { .. }))
    );
    let run = run_mission(m, &mut NoObserver).unwrap();
    println!("{} {:?}", run.verdict, run.metrics.min_clearance);
    let collided = run
        .events
        .iter()
        .any(|e| matches!(e.kind, EventKind::Collision { .. }));
    assert!(!collided, "{:?}", run.events);
    assert!(run.verdict.reached(), "{}", run.verdict);
    let clearance = run.metrics.min_clearance.unwrap();
    assert!(clearance.value > 0.0 && clearance.value.is_finite());
    // The mesh came within the surface of influence: the sensors read it and OCA rows acted.
    let pile = run
        .metrics
        .obstacles
        .iter()
        .find(|o| o.name == "pile")
        .unwrap();
    assert!(pile.discovered_at.is_some(), "{pile:?}");
    assert!(pile.min_clearance.unwrap().value < m.resolver.oca.surface_of_influence);
    assert!(run.metrics.active_ticks > 0);
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig { cases: 6, .. Default::default() })]

    /// A random robot file of the property strategies, written to disk and named by path from a
    /// mission file: the mission reaches its (reachable) goal or says precisely why not; never
    /// "reached" through a penetration; every number it reports is finite.
    #[test]
    fn random_robot_files_run_as_missions(
        description in modex_kinematics::strategies::robot(3),
        u_start in proptest::collection::vec(0.3..0.7_f64, 64),
        u_goal in proptest::collection::vec(0.2..0.8_f64, 64),
    ) {
        let model = modex_kinematics::Model::from_description(&description).unwrap();
        let n = model.nq();
        let q0 = model.configuration_from_unit(&u_start[..n]);
        let goal = modex_kinematics::tool_pose(&model, &model.configuration_from_unit(&u_goal[..n])).unwrap();
        let dir = std::env::temp_dir().join(format!("modex-mission-prop-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("arm.toml"), modex_kinematics::to_robot_toml(&description)).unwrap();
        let g = goal.translation * 1e3;
        let far = modex_kinematics::tool_pose(&model, &q0).unwrap().translation * 1e3 + glam::DVec3::splat(2000.0);
        let text = format!(
            "name = \"random\"\nrobot = \"arm.toml\"\nduration_s = 2.0\n[start]\nq = {q0:?}\n[goal]\nposition_mm = [{}, {}, {}]\n[[obstacles]]\nname = \"far\"\nshape = \"ball\"\ncentre_mm = [{}, {}, {}]\nradius_mm = 10.0\n",
            g.x, g.y, g.z, far.x, far.y, far.z
        );
        let path = dir.join("mission.toml");
        std::fs::write(&path, text).unwrap();
        let f = modex_sim::load_mission_file(&path).unwrap();
        let run = run_mission(&f.missions[0], &mut NoObserver).unwrap();
        let collided = run.events.iter().any(|e| matches!(e.kind, EventKind::Collision { .. }));
        proptest::prop_assert!(!(collided && run.verdict.reached()));
        proptest::prop_assert!(run.metrics.final_goal_error.0.is_finite());
        proptest::prop_assert!(run.metrics.min_clearance.is_some_and(|c| c.value.is_finite()));
        let json = serde_json::to_string(&run.verdict).unwrap();
        proptest::prop_assert!(!json.contains("null"), "{}", json);
        proptest::prop_assert!(!run.verdict.to_string().contains("NaN"), "{}", run.verdict);
    }
}

/// A controller written by `controller_table` (what a tuner hands out) is read back by a
/// mission file bit for bit, for every law.
#[test]
fn a_written_controller_table_reads_back_exactly() {
    use modex_control::{
        BelbicSmcLawAParams, BelbicSmcLawBParams, ComputedTorqueParams, ControllerParams,
        LqrParams, SmcParams,
    };
    let odd = 0.1 + 0.2; // not a short decimal: the write must keep every bit
    let mut laws = [
        ControllerParams::Smc(SmcParams::e9()),
        ControllerParams::Smc(SmcParams::e9().with_boundary_layer(vec![odd; 7])),
        ControllerParams::BelbicSmcLawA(BelbicSmcLawAParams::e9()),
        ControllerParams::BelbicSmcLawB(BelbicSmcLawBParams::e9()),
        ControllerParams::ComputedTorque(ComputedTorqueParams::critically_damped(7, odd).unwrap()),
        ControllerParams::Lqr(LqrParams {
            position_weight: vec![1e6; 7],
            velocity_weight: vec![odd; 7],
            torque_weight: vec![0.04; 7],
            gain_period: 0.01,
        }),
    ];
    laws[0]
        .set_parameter("switching_gain", Some(3), odd)
        .unwrap();
    for (i, params) in laws.iter().enumerate() {
        let label = format!("tuned {i}");
        let text = scene_only(&modex_sim::controller_table(&label, params));
        let f = mission_file(&text);
        let control = f.missions[0]
            .control
            .as_ref()
            .expect("a controlled mission");
        assert_eq!(control.label, label);
        assert_eq!(&control.params, params, "law {}", params.kind());
    }
}

/// `decentralised = true` runs the law per module through the mission loop: the case study
/// with boundary-layer SMC per module tracks its reference (no divergence over 0.3 s).
#[test]
fn a_decentralised_controller_runs_a_mission() {
    let text = case_study_text().replace(
        "law = \"smc\"",
        "law = \"smc\"\ndecentralised = true\nboundary_layer = [0.05, 0.5, 0.5, 0.05, 0.5, 0.5, 0.5]",
    );
    let f = mission_file(&text);
    let mut m = f
        .missions
        .into_iter()
        .find(|m| {
            m.control.as_ref().is_some_and(|c| {
                matches!(c.params, modex_control::ControllerParams::Decentralised(_))
            })
        })
        .expect("a decentralised mission");
    m.duration = 0.3;
    let run = run_mission(&m, &mut NoObserver).unwrap();
    let cl = run.closed_loop.as_ref().expect("a controlled run");
    assert!(cl.completed(), "{:?}", cl.status);
    assert!(
        cl.joints.iter().all(|j| j.max_error < 0.05),
        "{:?}",
        cl.joints
    );
}
