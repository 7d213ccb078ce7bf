//! Experiment `case-study` (SPEC E9): the 7-DOF case study end to end — the potential-field
//! planner with range sensing and re-planning, the OCA-IK resolver at 1 kHz turning the tool
//! reference into joint references, and SMC / BELBIC-SMC tracking them on a ±5 % plant under
//! the eq. 79 disturbances at h = 10⁻⁵ s (Figs. 22–24). It also writes the torque input of the
//! MuJoCo cross-check (`fixtures/reference/generate_mujoco_replay.py`).

use crate::figures::{Panel, Series, panels};
use crate::output::{workspace_root, write_atomic, write_json};
use crate::reproduce::{Budget, Claim, Experiment};
use modex_control::{BelbicSmcLawAParams, BelbicSmcLawBParams, ControllerParams, SmcParams};
use modex_dynamics::perturb::{ParameterFactors, perturbed_model};
use modex_kinematics::{Model, tool_pose};
use modex_lie::{Se3, Twist, so3};
use modex_planner::reference::TimingOptions;
use modex_planner::replan::Replanner;
use modex_planner::scenario::{Scenario, load_scenario};
use modex_redundancy::{OcaOptions, Resolver, ResolverOptions, TaskSample};
use modex_sim::{
    CaseStudyDisturbance, JointReference, LoopOptions, Plant, RunReport, RunStatus,
    SampledReference, run_closed_loop,
};
use rayon::prelude::*;
use serde_json::{Value, json};
use std::fmt::Write as _;
use std::path::Path;

/// IK / reference rate (s): SPEC E9's 1 kHz.
pub const DT_IK: f64 = 1e-3;
/// Plant and control step (s).
pub const H: f64 = 1e-5;
/// Seed of the ±5 % parameter draw (SPEC E9: seed 0).
pub const UNCERTAINTY_SEED: u64 = 0;
/// Seed of the eq. 79 random factors (SPEC E9: seed 1).
pub const DISTURBANCE_SEED: u64 = 1;
/// Relative parameter uncertainty.
pub const UNCERTAINTY: f64 = 0.05;
/// The dissertation's "re-calculates quickly" window (s).
pub const COLLISION_WINDOW: (f64, f64) = (0.2, 0.5);
/// Replay length of the MuJoCo cross-check (s).
pub const REPLAY_SECONDS: f64 = 1.0;

/// The joint references from the kinematic pipeline, with what happened along the way.
struct KinematicRun {
    reference: SampledReference,
    /// Desired tool positions at each tick (m).
    tool_path: Vec<[f64; 3]>,
    /// Ticks at which the known scene changed (s).
    replans: Vec<f64>,
    /// Smallest link clearance along the way (m).
    min_clearance: f64,
    /// Largest number of active OCA rows.
    max_active: usize,
    /// Main-task error at the end (m, rad).
    final_error: (f64, f64),
}

fn kinematic_pipeline(s: &Scenario, duration: f64) -> Result<KinematicRun, String> {
    let e = |x: &dyn std::fmt::Display| x.to_string();
    let model = &s.model;
    let n = model.nq();
    let mut replanner = Replanner::new(
        s.world.clone(),
        s.sensors,
        &s.planner,
        &TimingOptions::default(),
        &s.start.pose,
        &s.goal.pose,
    )
    .map_err(|x| e(&x))?;
    let mut data = model.create_data();
    let mut q = s.start.q.clone().unwrap_or_else(|| vec![0.0; n]);
    let options = ResolverOptions {
        oca: OcaOptions {
            enabled: true,
            surface_of_influence: s.surface_of_influence,
            ..OcaOptions::default()
        },
        ..ResolverOptions::default()
    };
    let mut scene = replanner.known_capsule_scene();
    let mut resolver = Resolver::new(model, &scene, options).map_err(|x| e(&x))?;
    let ticks = (duration / DT_IK).round() as usize;
    let (mut qs, mut qds) = (Vec::with_capacity(ticks + 1), Vec::with_capacity(ticks + 1));
    let mut tool_path = Vec::with_capacity(ticks + 1);
    let mut replans = Vec::new();
    let (mut min_clearance, mut max_active) = (f64::INFINITY, 0);
    let mut q_next = vec![0.0; n];
    let mut final_error = (f64::NAN, f64::NAN);
    for k in 0..=ticks {
        let t = k as f64 * DT_IK;
        let sensed = replanner
            .sense_and_replan(model, &mut data, &q, t)
            .map_err(|x| e(&x))?;
        if sensed.revealed > 0 {
            replans.push(t);
            let known = replanner.known_capsule_scene();
            if known.obstacles.len() != scene.obstacles.len() {
                // The resolver is sized for its scene: rebuild it (the new pairs start inactive).
                scene = known;
                resolver = Resolver::new(model, &scene, options).map_err(|x| e(&x))?;
            }
        }
        let r = replanner.reference().sample(t);
        tool_path.push(r.position.to_array());
        let target = TaskSample {
            pose: Se3::from_rotation_translation(r.rotation, r.position),
            velocity: Twist::new(r.velocity, r.angular_velocity),
        };
        let outcome = resolver
            .step(model, &scene, &q, &target, DT_IK)
            .map_err(|x| e(&x))?;
        min_clearance = min_clearance.min(outcome.min_clearance);
        max_active = max_active.max(outcome.active_constraints);
        final_error = (outcome.position_error, outcome.orientation_error);
        let qd = resolver.joint_velocity().to_vec();
        qs.push(q.clone());
        resolver
            .bounds()
            .integrate(&q, &qd, DT_IK, &mut q_next)
            .map_err(|x| e(&x))?;
        qds.push(qd);
        q.copy_from_slice(&q_next);
    }
    // q̈ by central differences of q̇ (one-sided at the ends), as SPEC E9 prescribes.
    let last = qds.len() - 1;
    let qdds: Vec<Vec<f64>> = (0..=last)
        .map(|k| {
            let (a, b, span) = match k {
                0 => (0, 1.min(last), DT_IK),
                k if k == last => (last - 1, last, DT_IK),
                k => (k - 1, k + 1, 2.0 * DT_IK),
            };
            (0..n).map(|j| (qds[b][j] - qds[a][j]) / span).collect()
        })
        .collect();
    Ok(KinematicRun {
        reference: SampledReference::new(DT_IK, qs, qds, qdds).map_err(|x| e(&x))?,
        tool_path,
        replans,
        min_clearance,
        max_active,
        final_error,
    })
}

struct DynamicRun {
    label: String,
    plant: String,
    report: RunReport,
    /// ‖p_d − p‖ and ‖log(R_d Rᵀ)‖ at each logged sample.
    task_error: Vec<(f64, f64, f64)>,
    /// TV of the robust input per second inside / outside the collision window, per joint.
    tv_window: Vec<(f64, f64)>,
}

fn controllers() -> Vec<(&'static str, ControllerParams)> {
    vec![
        ("smc-sign", ControllerParams::Smc(SmcParams::e9())),
        (
            "belbic-smc-law-b",
            ControllerParams::BelbicSmcLawB(BelbicSmcLawBParams::e9()),
        ),
        (
            "belbic-smc-law-a",
            ControllerParams::BelbicSmcLawA(BelbicSmcLawAParams::e9()),
        ),
    ]
}

fn track(
    label: &str,
    params: &ControllerParams,
    plant_name: &str,
    truth: &Model,
    nominal: &Model,
    reference: &SampledReference,
    duration: f64,
) -> Result<DynamicRun, String> {
    let e = |x: &dyn std::fmt::Display| x.to_string();
    let n = nominal.nq();
    let (mut q0, mut qd0, mut qdd0) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    reference.sample(0.0, &mut q0, &mut qd0, &mut qdd0);
    // SPEC E9: the plant starts at q_d(0) with zero velocity.
    let mut plant = Plant::new(truth, &q0, &vec![0.0; n]).map_err(|x| e(&x))?;
    let mut controller = params.build(nominal).map_err(|x| e(&x))?;
    let mut options = LoopOptions::continuous(duration);
    options.log_every = 100;
    options.keep_robust_series = true;
    options.guard.max_position = Some(50.0);
    let mut disturbance = CaseStudyDisturbance::new(DISTURBANCE_SEED, 1e-3);
    let report = run_closed_loop(
        &mut plant,
        controller.as_mut(),
        reference,
        &mut disturbance,
        &options,
    )
    .map_err(|x| e(&x))?;
    // Task-space errors: the real tool (true model at q) against the planned one (nominal
    // model at q_d).
    let task_error = report
        .log
        .iter()
        .filter(|row| row.q.iter().all(|v| v.is_finite() && v.abs() < 50.0))
        .map(|row| {
            let actual = tool_pose(truth, &row.q)?;
            let desired = tool_pose(nominal, &row.q_desired)?;
            Ok((
                row.time,
                (desired.translation - actual.translation).length(),
                so3::angle_between(desired.rotation, actual.rotation),
            ))
        })
        .collect::<Result<Vec<_>, modex_kinematics::KinematicsError>>()
        .map_err(|x| e(&x))?;
    let in_window = |k: usize| {
        let t = k as f64 * H;
        t >= COLLISION_WINDOW.0 && t <= COLLISION_WINDOW.1
    };
    let tv_window = report
        .robust_series
        .iter()
        .map(|s| {
            let (mut inside, mut outside, mut n_in, mut n_out) = (0.0, 0.0, 0usize, 0usize);
            for (k, w) in s.windows(2).enumerate() {
                let d = (w[1] - w[0]).abs();
                if in_window(k) {
                    inside += d;
                    n_in += 1;
                } else {
                    outside += d;
                    n_out += 1;
                }
            }
            (
                inside / (n_in.max(1) as f64 * H),
                outside / (n_out.max(1) as f64 * H),
            )
        })
        .collect();
    Ok(DynamicRun {
        label: label.into(),
        plant: plant_name.into(),
        report,
        task_error,
        tv_window,
    })
}

fn status_text(r: &RunReport) -> String {
    match &r.status {
        RunStatus::Completed => "completed".into(),
        RunStatus::Diverged(d) => d.to_string(),
    }
}

/// Runs E9.
pub fn run(dir: &Path, budget: Budget) -> Result<Experiment, String> {
    let path = workspace_root().join("fixtures/scenarios/case-study.toml");
    let scenario = load_scenario(&path).map_err(|e| e.to_string())?;
    let duration = scenario.duration.unwrap_or(4.0);
    let kin = kinematic_pipeline(&scenario, duration)?;
    // The closed loop at h = 10 µs dominates the cost: a quick run tracks the first 0.6 s
    // (the collision window included).
    let tracked = budget.pick(duration, 0.6);
    let nominal = scenario.model.clone();
    let desc = crate::robots::resolve(&scenario.robot)?;
    let n = nominal.nq();
    let seeded = perturbed_model(
        &desc,
        &ParameterFactors::seeded(n, UNCERTAINTY, UNCERTAINTY_SEED),
    )
    .map_err(|e| e.to_string())?;
    let worst = perturbed_model(&desc, &ParameterFactors::uniform(n, UNCERTAINTY))
        .map_err(|e| e.to_string())?;
    let mut jobs: Vec<(&str, ControllerParams, &str, &Model)> = Vec::new();
    for (label, params) in controllers() {
        jobs.push((label, params.clone(), "seeded ±5 %", &seeded));
        if label != "belbic-smc-law-a" {
            jobs.push((label, params, "worst case +5 %", &worst));
        }
    }
    let runs: Vec<DynamicRun> = jobs
        .par_iter()
        .map(|(label, params, plant, truth)| {
            track(
                label,
                params,
                plant,
                truth,
                &nominal,
                &kin.reference,
                tracked,
            )
        })
        .collect::<Result<_, _>>()?;
    let find = |label: &str, plant: &str| {
        runs.iter()
            .find(|r| r.label == label && r.plant == plant)
            .ok_or_else(|| format!("no run {label} / {plant}"))
    };
    let smc = find("smc-sign", "seeded ±5 %")?;
    let law_b = find("belbic-smc-law-b", "seeded ±5 %")?;
    let law_a = find("belbic-smc-law-a", "seeded ±5 %")?;

    // Fig. 22: the planned tool path (the reference the IK followed).
    let mm = |p: &[f64; 3], a: usize, b: usize| (1000.0 * p[a], 1000.0 * p[b]);
    let balls: Vec<([f64; 3], f64)> = scenario
        .world
        .point_obstacles()
        .filter_map(|o| match o.shape {
            modex_kinematics::ObstacleShape::Ball { radius } => {
                Some((o.world_from_obstacle.translation.to_array(), radius))
            }
            _ => None,
        })
        .collect();
    // Each ball's outline in the projection plane (a, b).
    let outline = |a: usize, b: usize| -> Vec<(f64, f64)> {
        balls
            .iter()
            .flat_map(|(c, r)| {
                (0..=72).map(move |k| {
                    let t = f64::from(k) * std::f64::consts::TAU / 72.0;
                    (1000.0 * (c[a] + r * t.cos()), 1000.0 * (c[b] + r * t.sin()))
                })
            })
            .collect()
    };
    let planes = [("x-y", 0, 1), ("x-z", 0, 2), ("y-z", 1, 2)];
    let axis = ["x (mm)", "y (mm)", "z (mm)"];
    let fig22: Vec<Panel> = planes
        .iter()
        .map(|&(name, a, b)| Panel {
            title: format!("tool path, {name}"),
            x_label: axis[a].into(),
            y_label: axis[b].into(),
            series: vec![
                Series {
                    label: "planned tool path".into(),
                    points: kin.tool_path.iter().map(|p| mm(p, a, b)).collect(),
                },
                Series {
                    label: "O1 (EE obstacle)".into(),
                    points: outline(a, b),
                },
            ],
            equal_axes: true,
            lines: true,
        })
        .collect();
    panels(
        &dir.join("fig22_tool_path.svg"),
        "Fig. 22: case-study tool path (potential field + tangential escape, sensing)",
        &fig22,
        3,
    )?;
    // Fig. 23: task-space errors; Fig. 24: joint errors.
    let err_series = |r: &DynamicRun, which: usize, scale: f64| Series {
        label: format!("{} ({})", r.label, r.plant),
        points: r
            .task_error
            .iter()
            .map(|e| (e.0, scale * if which == 0 { e.1 } else { e.2 }))
            .collect(),
    };
    panels(
        &dir.join("fig23_task_errors.svg"),
        "Fig. 23: tool position and orientation error (eq. 79 disturbances, ±5 % plant)",
        &[
            Panel {
                title: "position error".into(),
                x_label: "t (s)".into(),
                y_label: "|p_d - p| (mm)".into(),
                series: vec![err_series(smc, 0, 1000.0), err_series(law_b, 0, 1000.0)],
                equal_axes: false,
                lines: true,
            },
            Panel {
                title: "orientation error".into(),
                x_label: "t (s)".into(),
                y_label: "|log(R_d R^T)| (rad)".into(),
                series: vec![err_series(smc, 1, 1.0), err_series(law_b, 1, 1.0)],
                equal_axes: false,
                lines: true,
            },
        ],
        2,
    )?;
    let joint_panels = |r: &DynamicRun| -> Vec<Panel> {
        (0..n)
            .map(|j| Panel {
                title: format!("{} joint {}", r.label, j + 1),
                x_label: "t (s)".into(),
                y_label: format!(
                    "e{} ({})",
                    j + 1,
                    if j == 0 || j == 3 { "m" } else { "rad" }
                ),
                series: vec![Series {
                    label: "q_d - q".into(),
                    points: r
                        .report
                        .log
                        .iter()
                        .map(|row| (row.time, row.q_desired[j] - row.q[j]))
                        .filter(|p| p.1.is_finite() && p.1.abs() < 10.0)
                        .collect(),
                }],
                equal_axes: false,
                lines: true,
            })
            .collect()
    };
    let mut fig24 = joint_panels(law_b);
    fig24.extend(joint_panels(smc));
    panels(
        &dir.join("fig24_joint_errors.svg"),
        "Fig. 24: joint errors, (a) BELBIC-SMC law B (top), (b) SMC (bottom)",
        &fig24,
        7,
    )?;

    // The MuJoCo cross-check input: law B's net torque u − τ_d at 1 kHz for 1 s (law B's input
    // is smooth; SMC's, sampled at 1 kHz, is ±K noise that spins the open-loop arm).
    let replay_rows: Vec<Vec<f64>> = law_b
        .report
        .log
        .iter()
        .take_while(|row| row.time < REPLAY_SECONDS - 1e-12)
        .map(|row| {
            row.tau
                .iter()
                .zip(&row.disturbance)
                .map(|(u, d)| u - d)
                .collect()
        })
        .collect();
    let (mut q0, mut qd0, mut qdd0) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    kin.reference.sample(0.0, &mut q0, &mut qd0, &mut qdd0);
    write_json(
        &dir.join("mujoco_replay_input.json"),
        &json!({
            "robot": scenario.robot, "hold_s": DT_IK, "step_s": 1e-4, "integrator": "rk4",
            "q0": q0, "qd0": vec![0.0; n], "tau": replay_rows,
            "note": "net joint torques u - tau_d of the case-study BELBIC-SMC law B run (seeded plant), held for 1 ms each; replayed open loop on the nominal model",
        }),
    )?;

    // Claims.
    let final_err = |r: &DynamicRun| {
        r.task_error
            .last()
            .map_or((f64::NAN, f64::NAN), |e| (e.1, e.2))
    };
    let (smc_p, smc_r) = final_err(smc);
    let (lb_p, lb_r) = final_err(law_b);
    let similar = smc.report.completed()
        && law_b.report.completed()
        && (smc_p - lb_p).abs() < 2e-3
        && (smc_r - lb_r).abs() < 0.02;
    let tv_ratio = |r: &DynamicRun| -> Vec<f64> {
        r.tv_window
            .iter()
            .map(|(i, o)| if *o > 0.0 { i / o } else { f64::NAN })
            .collect()
    };
    let tv_total =
        |r: &DynamicRun| -> f64 { r.report.joints.iter().map(|m| m.robust_tv_rate).sum() };
    let fmt = |v: &[f64]| {
        v.iter()
            .map(|x| format!("{x:.2}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    // The claim holds when both runs complete, neither error goes to zero, and the tool sits
    // inside the 4 mm sphere about the goal with that error remaining.
    let both_completed = smc.report.completed() && law_b.report.completed();
    let goal_err = |r: &DynamicRun| -> Result<f64, String> {
        let last = r.report.log.last().ok_or("empty log")?;
        let actual = tool_pose(&seeded, &last.q).map_err(|e| e.to_string())?;
        Ok((actual.translation - scenario.goal.pose.translation).length())
    };
    let smc_goal = goal_err(smc)?;
    let lb_goal = goal_err(law_b)?;
    let no_convergence = both_completed
        && smc_p >= 1e-4
        && lb_p >= 1e-4
        && smc_goal <= scenario.goal_reached
        && lb_goal <= scenario.goal_reached;
    let claims = vec![
        Claim::new(
            "E9-similar",
            "both controllers give similar tracking error",
            if similar {
                "reproduced"
            } else {
                "not reproduced"
            },
            format!(
                "final tool error (true model vs reference) SMC {:.3} mm / {:.4} rad, BELBIC-SMC law B {:.3} mm / {:.4} rad (seeded ±5 % plant, eq. 79 disturbances, seed {DISTURBANCE_SEED}); law A: {}",
                1000.0 * smc_p,
                smc_r,
                1000.0 * lb_p,
                lb_r,
                status_text(&law_a.report)
            ),
        ),
        Claim::new(
            "E9-chatter",
            "SMC chatters at high frequency near the collision area while BELBIC-SMC chatters less and strongly adjusts its inputs during 0.2-0.5 s",
            if tv_total(law_b) < tv_total(smc) {
                "reproduced under stated assumptions"
            } else {
                "not reproduced"
            },
            format!(
                "TV of the robust input summed over joints: SMC {:.3e}/s, law B {:.3e}/s; inside/outside the 0.2-0.5 s window per joint: SMC ({}), law B ({})",
                tv_total(smc),
                tv_total(law_b),
                fmt(&tv_ratio(smc)),
                fmt(&tv_ratio(law_b))
            ),
        ),
        Claim::new(
            "E9-no-convergence",
            "neither controller converges to zero error; a constant error remains once the EE is within 4 mm of the goal",
            if no_convergence {
                "reproduced"
            } else {
                "not reproduced"
            },
            format!(
                "final tracking errors {:.3} mm (SMC) and {:.3} mm (law B); the tools end {:.2} mm (SMC) and {:.2} mm (law B) from the goal, within the {:.0} mm sphere: {} (the goal lies on the workspace boundary: the IK's own final main-task error is {:.2} mm / {:.4} rad)",
                1000.0 * smc_p,
                1000.0 * lb_p,
                1000.0 * smc_goal,
                1000.0 * lb_goal,
                1000.0 * scenario.goal_reached,
                smc_goal <= scenario.goal_reached && lb_goal <= scenario.goal_reached,
                1000.0 * kin.final_error.0,
                kin.final_error.1
            ),
        ),
        Claim::new(
            "E9-replan",
            "the robot re-plans when its sensors reveal obstacles",
            if kin.replans.is_empty() {
                "not reproduced"
            } else {
                "reproduced"
            },
            format!(
                "the known scene changed at t = {} s (10 mm link sensors); OCA rows active at most {} at a time; smallest link clearance {:.2} mm",
                fmt(&kin.replans),
                kin.max_active,
                1000.0 * kin.min_clearance
            ),
        ),
    ];
    let run_json = |r: &DynamicRun| {
        json!({
            "controller": r.label, "plant": r.plant, "status": status_text(&r.report),
            "completed": r.report.completed(),
            "final_position_error_m": final_err(r).0, "final_orientation_error_rad": final_err(r).1,
            "max_position_error_m": r.task_error.iter().map(|e| e.1).fold(0.0, f64::max),
            "joints": r.report.joints.iter().map(|m| json!({"rms_error": m.rms_error, "max_error": m.max_error, "robust_tv_rate": m.robust_tv_rate, "robust_sign_changes_rate": m.robust_sign_changes_rate, "robust_power_above_50hz": m.robust_power_above_50hz, "effort_rms": m.effort_rms})).collect::<Vec<Value>>(),
            "tv_inside_outside_window": r.tv_window,
        })
    };
    let summary = json!({
        "experiment": "case-study",
        "seed": {"uncertainty": UNCERTAINTY_SEED, "disturbance": DISTURBANCE_SEED},
        "settings": {"h": H, "ik_rate_hz": 1.0 / DT_IK, "duration_s": duration, "tracked_s": tracked, "uncertainty": UNCERTAINTY, "collision_window_s": COLLISION_WINDOW},
        "kinematic": {"replans_s": kin.replans, "min_link_clearance_m": kin.min_clearance, "max_active_oca_rows": kin.max_active, "final_main_task_error": {"position_m": kin.final_error.0, "orientation_rad": kin.final_error.1}},
        "runs": runs.iter().map(run_json).collect::<Vec<_>>(),
        "claims": claims.iter().map(Claim::to_json).collect::<Vec<_>>(),
    });
    write_json(&dir.join("summary.json"), &summary)?;
    let mut csv = String::from("controller,plant,t,position_error_m,orientation_error_rad\n");
    for r in &runs {
        for e in &r.task_error {
            let _ = writeln!(
                csv,
                "{},{},{},{:.6e},{:.6e}",
                r.label, r.plant, e.0, e.1, e.2
            );
        }
    }
    write_atomic(&dir.join("task_errors.csv"), csv.as_bytes())?;
    let mut md = format!(
        "# E9 — the 7-DOF case study\n\nPlanner + sensing + OCA-IK at 1 kHz ({} re-plans, smallest link clearance {:.2} mm), then tracking at h = 1e-5 s on ±5 % plants with the eq. 79 disturbances.\n\n| controller | plant | status | final error (mm, rad) | TV(u_robust)/s (sum) |\n|---|---|---|---|---|\n",
        kin.replans.len(),
        1000.0 * kin.min_clearance
    );
    for r in &runs {
        let (p, a) = final_err(r);
        let _ = writeln!(
            md,
            "| {} | {} | {} | {:.3}, {:.4} | {:.3e} |",
            r.label,
            r.plant,
            if r.report.completed() {
                "completed"
            } else {
                "diverged"
            },
            1000.0 * p,
            a,
            tv_total(r)
        );
    }
    write_atomic(&dir.join("report.md"), md.as_bytes())?;
    Ok(Experiment {
        name: "case-study".into(),
        claims,
        summary,
    })
}
