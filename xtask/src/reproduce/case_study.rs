//! Experiment `case-study` (SPEC E9): the 7-DOF case study end to end — the potential-field
//! planner with range sensing and re-planning, the OCA-IK resolver at 1 kHz turning the tool
//! reference into joint references, and SMC / BELBIC-SMC tracking them on a ±5 % plant under
//! the eq. 79 disturbances at h = 10⁻⁵ s (Figs. 22–24). It also writes the torque input of the
//! MuJoCo cross-check (`fixtures/reference/generate_mujoco_replay.py`).

use crate::figures::{Panel, Series, panels};
use crate::output::{workspace_root, write_atomic, write_json};
use crate::reproduce::{Budget, Claim, Experiment, verdict};
use modex_sim::mission::{Mission, MissionRun, RecordedStep, StepRecorder};
use modex_sim::{RunReport, RunStatus, load_mission_file, run_mission};
use rayon::prelude::*;
use serde_json::{Value, json};
use std::fmt::Write as _;
use std::path::Path;

/// The dissertation's "re-calculates quickly" window (s).
pub const COLLISION_WINDOW: (f64, f64) = (0.2, 0.5);
/// Replay length of the MuJoCo cross-check (s).
pub const REPLAY_SECONDS: f64 = 1.0;

/// One controlled mission of the case study.
struct DynamicRun {
    label: String,
    plant: String,
    run: MissionRun,
    report: RunReport,
    /// (t, ‖p_ref − p‖, ∠(R_ref, R)) at every tick: the real tool (true model at q) against
    /// the reference tool (nominal model at q_ref).
    task_error: Vec<(f64, f64, f64)>,
    /// TV of the robust input per second inside / outside the collision window, per joint.
    tv_window: Vec<(f64, f64)>,
}

fn status_text(r: &RunReport) -> String {
    match &r.status {
        RunStatus::Completed => "completed".into(),
        RunStatus::Diverged(d) => d.to_string(),
    }
}

/// A mission with every tick recorded.
fn recorded(m: &Mission) -> Result<(MissionRun, Vec<RecordedStep>), String> {
    let mut rec = StepRecorder::every(1);
    let run = run_mission(m, &mut rec).map_err(|e| e.to_string())?;
    Ok((run, rec.finish()))
}

/// Runs E9: the missions of `fixtures/scenarios/case-study.toml` (the kinematic pipeline, then
/// each controller on each plant), i.e. what `cargo xtask run` on that file runs.
pub fn run(dir: &Path, budget: Budget) -> Result<Experiment, String> {
    let path = workspace_root().join("fixtures/scenarios/case-study.toml");
    let file = load_mission_file(&path).map_err(|e| e.to_string())?;
    let scenario = &file.scenario;
    let first = file
        .missions
        .first()
        .ok_or("case-study.toml describes no mission")?;
    let duration = first.duration;
    let h = first
        .control
        .as_ref()
        .map_or(1e-5, |c| c.plant.step * c.plant.substeps as f64);
    let dt = first.dt;
    // The kinematic pipeline alone (Fig. 22, re-plans, the IK's own errors).
    let kinematic = Mission {
        control: None,
        ..first.clone()
    };
    let (kin, kin_steps) = recorded(&kinematic)?;
    // The closed loop at h = 10 µs dominates the cost: a quick run tracks the first 0.6 s
    // (the collision window included).
    let tracked = budget.pick(duration, 0.6);
    let runs: Vec<DynamicRun> = file
        .missions
        .par_iter()
        .filter(|m| m.control.is_some())
        .map(|m| -> Result<DynamicRun, String> {
            let mut m = m.clone();
            m.duration = tracked;
            let (run, steps) = recorded(&m)?;
            let c = m.control.as_ref().ok_or("a controlled mission")?;
            let report = run
                .closed_loop
                .clone()
                .ok_or("a controlled mission reports its closed loop")?;
            let task_error = steps
                .iter()
                .filter_map(|s| s.tracking_error.map(|e| (s.time, e.0, e.1)))
                .filter(|e| e.1.is_finite())
                .collect();
            let tv_window = report
                .robust_series
                .iter()
                .map(|u| modex_sim::metrics::windowed_total_variation_rate(u, h, COLLISION_WINDOW))
                .collect();
            Ok(DynamicRun {
                label: c.label.clone(),
                plant: c.plant.label.clone(),
                run,
                report,
                task_error,
                tv_window,
            })
        })
        .collect::<Result<_, _>>()?;
    let n = scenario.model.nq();
    let find = |label: &str, plant: &str| {
        runs.iter()
            .find(|r| r.label == label && r.plant == plant)
            .ok_or_else(|| format!("no run {label} / {plant}"))
    };
    let seeded_label = "seeded ±5 %";
    let smc = find("smc-sign", seeded_label)?;
    let law_b = find("belbic-smc-law-b", seeded_label)?;
    let law_a = find("belbic-smc-law-a", seeded_label)?;
    let kin_tool_path: Vec<[f64; 3]> = kin_steps.iter().map(|s| s.reference_position).collect();
    let replans: Vec<f64> = kin
        .events
        .iter()
        .filter(|e| {
            matches!(
                e.kind,
                modex_sim::mission::EventKind::ObstacleDiscovered { .. }
            )
        })
        .map(|e| e.time)
        .fold(Vec::new(), |mut v: Vec<f64>, t| {
            if v.last() != Some(&t) {
                v.push(t);
            }
            v
        });
    let kin_min_clearance = kin
        .metrics
        .obstacles
        .iter()
        .filter(|o| o.acts_on.on_capsules())
        .filter_map(|o| o.min_reference_clearance.map(|c| c.value))
        .fold(f64::INFINITY, f64::min);
    let kin_final_error = kin.metrics.final_main_task_error;
    let seeded_plant = file
        .missions
        .iter()
        .filter_map(|m| m.control.as_ref())
        .find(|c| c.plant.label == "seeded ±5 %")
        .ok_or("case-study.toml has no plant `seeded ±5 %`")?;
    let (uncertainty, uncertainty_seed) = match seeded_plant.plant.uncertainty {
        modex_sim::mission::Uncertainty::Seeded { fraction, seed } => (fraction, seed),
        _ => return Err("the `seeded ±5 %` plant is not a seeded draw".into()),
    };
    let disturbance_seed = match seeded_plant.plant.disturbance {
        modex_sim::mission::DisturbanceModel::Eq79 { seed, .. } => seed,
        _ => return Err("the `seeded ±5 %` plant has no eq. 79 disturbance".into()),
    };
    let kin_max_active = kin.metrics.max_active_constraints;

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
                    points: kin_tool_path.iter().map(|p| mm(p, a, b)).collect(),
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
    let q0 = &first.start_q;
    write_json(
        &dir.join("mujoco_replay_input.json"),
        &json!({
            "robot": scenario.robot, "hold_s": dt, "step_s": 1e-4, "integrator": "rk4",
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
    // The real tool (true model at the plant's final q) to the goal.
    let goal_err = |r: &DynamicRun| r.run.metrics.final_goal_error.0;
    let smc_goal = goal_err(smc);
    let lb_goal = goal_err(law_b);
    let no_convergence = both_completed
        && smc_p >= 1e-4
        && lb_p >= 1e-4
        && smc_goal <= scenario.goal_reached
        && lb_goal <= scenario.goal_reached;
    let claims = vec![
        Claim::new(
            "E9-similar",
            "both controllers give similar tracking error",
            verdict::reproduced_if(similar),
            format!(
                "final tool error (true model vs reference) SMC {:.3} mm / {:.4} rad, BELBIC-SMC law B {:.3} mm / {:.4} rad (seeded ±5 % plant, eq. 79 disturbances, seed {}); law A: {}",
                1000.0 * smc_p,
                smc_r,
                1000.0 * lb_p,
                lb_r,
                disturbance_seed,
                status_text(&law_a.report)
            ),
        ),
        Claim::new(
            "E9-chatter",
            "SMC chatters at high frequency near the collision area while BELBIC-SMC chatters less and strongly adjusts its inputs during 0.2-0.5 s",
            verdict::under_assumptions_if(tv_total(law_b) < tv_total(smc)),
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
            verdict::reproduced_if(no_convergence),
            format!(
                "final tracking errors {:.3} mm (SMC) and {:.3} mm (law B); the tools end {:.2} mm (SMC) and {:.2} mm (law B) from the goal, within the {:.0} mm sphere: {} (the goal lies on the workspace boundary: the IK's own final main-task error is {:.2} mm / {:.4} rad)",
                1000.0 * smc_p,
                1000.0 * lb_p,
                1000.0 * smc_goal,
                1000.0 * lb_goal,
                1000.0 * scenario.goal_reached,
                smc_goal <= scenario.goal_reached && lb_goal <= scenario.goal_reached,
                1000.0 * kin_final_error.0,
                kin_final_error.1
            ),
        ),
        Claim::new(
            "E9-replan",
            "the robot re-plans when its sensors reveal obstacles",
            verdict::reproduced_if(!replans.is_empty()),
            format!(
                "the known scene changed at t = {} s (10 mm link sensors); OCA rows active at most {} at a time; smallest link clearance {:.2} mm",
                fmt(&replans),
                kin_max_active,
                1000.0 * kin_min_clearance
            ),
        ),
    ];
    let run_json = |r: &DynamicRun| {
        json!({
            "controller": r.label, "plant": r.plant, "status": status_text(&r.report),
            "completed": r.report.completed(),
            "final_position_error_m": final_err(r).0, "final_orientation_error_rad": final_err(r).1,
            "max_position_error_m": r.task_error.iter().map(|e| e.1).fold(0.0, f64::max),
            "verdict": r.run.verdict.to_string(), "reached": r.run.verdict.reached(),
            "joints": r.report.joints.iter().map(|m| json!({"rms_error": m.rms_error, "max_error": m.max_error, "robust_tv_rate": m.robust_tv_rate, "robust_sign_changes_rate": m.robust_sign_changes_rate, "robust_power_above_50hz": m.robust_power_above_50hz, "effort_rms": m.effort_rms})).collect::<Vec<Value>>(),
            "tv_inside_outside_window": r.tv_window,
        })
    };
    let summary = json!({
        "experiment": "case-study",
        "seed": {"uncertainty": uncertainty_seed, "disturbance": disturbance_seed},
        "scenario": "fixtures/scenarios/case-study.toml",
        "settings": {"h": h, "ik_rate_hz": 1.0 / dt, "duration_s": duration, "tracked_s": tracked, "uncertainty": uncertainty, "collision_window_s": COLLISION_WINDOW},
        "kinematic": {"replans_s": replans, "min_link_clearance_m": kin_min_clearance, "max_active_oca_rows": kin_max_active, "final_main_task_error": {"position_m": kin_final_error.0, "orientation_rad": kin_final_error.1}, "verdict": kin.verdict.to_string()},
        "runs": runs.iter().map(run_json).collect::<Vec<_>>(),
        "claims": claims,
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
        replans.len(),
        1000.0 * kin_min_clearance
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
