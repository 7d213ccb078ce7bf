//! SPEC §4 checks 15–20: the weighted DLS, its limits, the OCA rows, Table 1 activation and
//! joint-limit clamping. References are built here independently of the crate's solver:
//! stacked least squares by faer's QR, pseudoinverses by faer's SVD, rows from
//! modex-kinematics' Jacobians, all in the dissertation's mm/rad units (so the crate's
//! one-time SI conversion of the weights is checked too).

// Test helpers abort on a setup error; there is no caller to hand it to.
#![allow(clippy::unwrap_used)]

mod common;

use common::*;
use faer::Mat;
use faer::linalg::solvers::SolveLstsq;
use glam::DVec3;
use modex_kinematics::jacobian::to_rows;
use modex_kinematics::module::defaults;
use modex_kinematics::scene::{Obstacle, Scene, capsule_segment, link_obstacle_distance};
use modex_kinematics::{
    JointKind, Model, dissertation_7dof, forward_kinematics, jacobian_point, jacobian_tip,
};
use modex_lie::{Se3, Twist, so3};
use modex_redundancy::{
    JointLimits, LimitPolicy, LimitSwitches, MainTask, OcaOptions, Resolver, ResolverOptions,
    TaskSample, Wdls, WdlsWeights, oca_row,
};

/// mm per model unit of joint j: 1000 for prismatic joints (m → mm), 1 for revolute (rad).
fn joint_scale(model: &Model) -> Vec<f64> {
    model
        .joints
        .iter()
        .map(|j| match j.motion.kind() {
            JointKind::Prismatic => 1000.0,
            JointKind::Revolute => 1.0,
        })
        .collect()
}

fn lstsq(rows: &[Vec<f64>], rhs: &[f64]) -> Vec<f64> {
    let n = rows[0].len();
    let a = Mat::<f64>::from_fn(rows.len(), n, |i, j| rows[i][j]);
    let b = Mat::<f64>::from_fn(rows.len(), 1, |i, _| rhs[i]);
    let x = a.qr().solve_lstsq(&b);
    (0..n).map(|i| x[(i, 0)]).collect()
}

fn no_limits() -> LimitSwitches {
    LimitSwitches {
        joint_limit_clamping: false,
        velocity_scaling: false,
    }
}

/// A ball of radius 5 mm whose surface is `gap` from capsule `k`'s surface, beside the
/// point at fraction `t` of its axis.
fn ball_beside(model: &Model, q: &[f64], k: usize, t: f64, gap: f64, turn: f64) -> Obstacle {
    let mut data = model.create_data();
    forward_kinematics(model, &mut data, q).unwrap();
    let (a, b) = capsule_segment(model, &data, k).unwrap();
    let axis = (b - a).normalize();
    let side = axis.any_orthonormal_vector();
    let side = so3::exp(axis * turn) * side;
    let rho = 0.005;
    let centre = a + (b - a) * t + side * (model.capsules[k].radius + rho + gap);
    Obstacle::ball(format!("near{k}"), centre, rho).unwrap()
}

/// The eq. 19 system in mm/rad units, stacked: rows and right-hand side, from the
/// kinematics' Jacobians and distances (not the crate's rows).
fn stacked_mm(
    model: &Model,
    scene: &Scene,
    q: &[f64],
    task: MainTask,
    command: &Twist,
    damping_mm2: f64,
) -> (Vec<Vec<f64>>, Vec<f64>, usize) {
    let s_q = joint_scale(model);
    let mut data = model.create_data();
    let jt = to_rows(jacobian_tip(model, &mut data, q).unwrap());
    let lc = 100.0;
    let mut rows = Vec::new();
    let mut rhs = Vec::new();
    let task_rows = if task == MainTask::Pose { 6 } else { 3 };
    for r in 0..task_rows {
        // J_mm = S_x J S_q⁻¹, Ẋ_mm = S_x Ẋ, then √W_x (1 for mm rows, L_c for rad rows).
        let (sx, sw) = if r < 3 { (1000.0, 1.0) } else { (1.0, lc) };
        rows.push(
            (0..model.nq())
                .map(|j| sw * sx * jt[r][j] / s_q[j])
                .collect(),
        );
        let x = if r < 3 {
            command.v[r]
        } else {
            command.w[r - 3]
        };
        rhs.push(sw * sx * x);
    }
    let oca = OcaOptions::default();
    let mut active = 0;
    for k in 0..model.capsules.len() {
        for o in 0..scene.obstacles.len() {
            let d = link_obstacle_distance(model, &data, scene, k, o).unwrap();
            if d.distance <= oca.surface_of_influence {
                let jp = jacobian_point(model, &mut data, model.capsules[k].body, d.point_link)
                    .unwrap()
                    .to_vec();
                rows.push(
                    (0..model.nq())
                        .map(|j| -1000.0 * d.normal.dot(jp[j]) / s_q[j])
                        .collect(),
                );
                rhs.push(1000.0 * -oca.gain * (oca.surface_of_influence - d.distance));
                active += 1;
            }
        }
    }
    for j in 0..model.nq() {
        let mut row = vec![0.0; model.nq()];
        row[j] = damping_mm2.sqrt();
        rows.push(row);
        rhs.push(0.0);
    }
    (rows, rhs, active)
}

fn perturbed(pose: &Se3, item: u64) -> (Se3, Twist) {
    let (u, s) = random_direction(7, item);
    let (w, s2) = random_direction(8, item);
    let target = Se3::from_rotation_translation(
        so3::exp(w * 0.02 * s2) * pose.rotation,
        pose.translation + u * 0.002 * s,
    );
    let velocity = Twist::new(u.cross(DVec3::Z) * 0.05, w * 0.2);
    (target, velocity)
}

#[test]
fn spec_check_15_dls_equals_the_stacked_least_squares_solution() {
    let mut cases = 0;
    let mut worst = [0.0_f64; 2];
    let mut forms = [0usize; 2];
    for desc in [defaults::dissertation_7dof(), defaults::hyper_chain(10)] {
        let model = Model::from_description(&desc).unwrap();
        let s_q = joint_scale(&model);
        for item in 0..24u64 {
            let q = random_q(&model, 15, item);
            let obstacles = (item % 4) as usize;
            let scene = Scene {
                obstacles: (0..obstacles)
                    .map(|i| {
                        let k = (i + item as usize) % model.capsules.len();
                        ball_beside(&model, &q, k, 0.3 + 0.2 * i as f64, 0.004, item as f64)
                    })
                    .collect(),
            };
            let task = if item % 5 == 4 {
                MainTask::Position
            } else {
                MainTask::Pose
            };
            let options = ResolverOptions {
                main_task: task,
                limits: no_limits(),
                ..ResolverOptions::default()
            };
            let mut resolver = Resolver::new(&model, &scene, options).unwrap();
            let pose = modex_kinematics::tool_pose(&model, &q).unwrap();
            let (target, velocity) = perturbed(&pose, item);
            let sample = TaskSample {
                pose: target,
                velocity,
            };
            let out = *resolver.step(&model, &scene, &q, &sample, 1e-3).unwrap();
            // Ẋ_cmd with K_p = K_o = 20 s⁻¹ (SPEC §2.6), computed here.
            let command = Twist::new(
                velocity.v + (target.translation - pose.translation) * 20.0,
                velocity.w + so3::log(target.rotation * pose.rotation.transpose()) * 20.0,
            );
            let (rows, rhs, active) = stacked_mm(&model, &scene, &q, task, &command, 1e-3);
            assert_eq!(
                out.active_constraints, active,
                "robot {} item {item}",
                model.name
            );
            forms[usize::from(task.rows() + active > model.nq())] += 1;
            let reference: Vec<f64> = lstsq(&rows, &rhs)
                .iter()
                .zip(&s_q)
                .map(|(x, s)| x / s)
                .collect();
            let got = resolver.joint_velocity();
            let scale = reference.iter().fold(1.0_f64, |m, x| m.max(x.abs()));
            let w = &mut worst[usize::from(model.nq() > 7)];
            for (a, b) in got.iter().zip(&reference) {
                *w = w.max((a - b).abs() / scale);
            }
            // SPEC check 15 (the 7-DOF defaults): 1e-9. The 31-joint chain's stacked system
            // has κ ≈ 2e5 in mm/rad units; on its worst case here (item 10) faer's QR is
            // 2.8e-9 (relative) from a 60-digit solution and this crate's solver 3.3e-10
            // (checked once with mpmath), so the two f64 solvers are compared at 2e-8.
            let tol = if model.nq() == 7 { 1e-9 } else { 2e-8 };
            assert_close(
                &format!("{} item {item}: θ̇ vs stacked LS", model.name),
                got,
                &reference,
                tol * scale,
            );
            cases += 1;
        }
    }
    println!(
        "check 15: {cases} cases (dual {}, primal {}), worst |Δθ̇|/max(1, ‖θ̇‖∞): 7-DOF {:e}, hyper-10 {:e}",
        forms[0], forms[1], worst[0], worst[1]
    );
    assert!(
        forms[0] > 0 && forms[1] > 0,
        "both normal-equation forms exercised: {forms:?}"
    );
}

#[test]
fn spec_check_16_limit_case_is_the_weighted_pseudoinverse() {
    let model = dissertation_7dof();
    let s_q = joint_scale(&model);
    let scene = Scene::default();
    let options = ResolverOptions {
        weights: WdlsWeights {
            damping_mm2: 1e-12,
            ..WdlsWeights::default()
        },
        limits: no_limits(),
        ..ResolverOptions::default()
    };
    let mut resolver = Resolver::new(&model, &scene, options).unwrap();
    let mut worst: f64 = 0.0;
    let mut item = 0;
    let mut cases = 0;
    while cases < 200 {
        item += 1;
        let q = random_q(&model, 16, item);
        if q[2].abs() < 0.2 {
            continue; // non-singular only: |θ₃| ≥ 0.2 (SPEC §2.4)
        }
        let pose = modex_kinematics::tool_pose(&model, &q).unwrap();
        let (_, velocity) = perturbed(&pose, item);
        resolver.reset();
        resolver
            .step(&model, &scene, &q, &TaskSample { pose, velocity }, 1e-3)
            .unwrap();
        let (rows, rhs, _) = stacked_mm(&model, &scene, &q, MainTask::Pose, &velocity, 0.0);
        let a = Mat::<f64>::from_fn(6, 7, |i, j| rows[i][j]);
        let pinv = a.thin_svd().unwrap().pseudoinverse();
        let reference: Vec<f64> = (0..7)
            .map(|j| (0..6).map(|i| pinv[(j, i)] * rhs[i]).sum::<f64>() / s_q[j])
            .collect();
        let got = resolver.joint_velocity();
        let norm = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>().sqrt();
        let diff: Vec<f64> = got.iter().zip(&reference).map(|(a, b)| a - b).collect();
        let rel = norm(&diff) / norm(&reference);
        worst = worst.max(rel);
        assert!(
            rel <= 1e-6,
            "q = {q:?}: relative error {rel:e}\n{got:?}\n{reference:?}"
        );
        cases += 1;
    }
    println!("check 16: worst relative error {worst:e} over {cases} non-singular q");
}

#[test]
fn spec_check_17_singular_start_is_bounded_and_finite() {
    let model = dissertation_7dof();
    let s_q = joint_scale(&model);
    let scene = Scene::default();
    let lambda = 1e-3_f64.sqrt(); // mm
    for limits in [no_limits(), LimitSwitches::default()] {
        let options = ResolverOptions {
            limits,
            ..ResolverOptions::default()
        };
        let mut resolver = Resolver::new(&model, &scene, options).unwrap();
        let mut tightest: f64 = 0.0;
        // q = 0 and the first pitch just off straight: σ_min ≈ 0.134 m · θ₃ (SPEC §2.4) equals
        // λ = 0.0316 mm near θ₃ = 2.4e-4, where the bound is closest to attained.
        for item in 0..400 {
            let mut q = [0.0; 7];
            q[2] = [0.0, 1e-5, 2.4e-4, 1e-3][item as usize % 4];
            let home = modex_kinematics::tool_pose(&model, &q).unwrap();
            let (_, velocity) = perturbed(&home, item);
            let sample = TaskSample {
                pose: home,
                velocity,
            };
            resolver.step(&model, &scene, &q, &sample, 1e-3).unwrap();
            let qd = resolver.joint_velocity();
            assert!(qd.iter().all(|x| x.is_finite()), "{qd:?}");
            let qd_mm: f64 = qd
                .iter()
                .zip(&s_q)
                .map(|(x, s)| (x * s).powi(2))
                .sum::<f64>()
                .sqrt();
            // ‖√W_x Ẋ‖ in mm/rad units: 1000·ṗ, and L_c = 100 mm times ω.
            let wx: f64 =
                (velocity.v * 1000.0).length_squared() + (velocity.w * 100.0).length_squared();
            let bound = wx.sqrt() / (2.0 * lambda);
            tightest = tightest.max(qd_mm / bound);
            assert!(
                qd_mm <= bound * (1.0 + 1e-9),
                "item {item}: {qd_mm} > {bound}"
            );
            if limits.velocity_scaling {
                for (v, j) in qd.iter().zip(&model.joints) {
                    assert!(v.abs() <= j.limits.velocity * (1.0 + 1e-12));
                }
            }
        }
        println!("check 17 ({limits:?}): largest ‖θ̇‖/bound = {tightest:.4}");
        if !limits.velocity_scaling {
            // Near σ_min = λ the bound is nearly attained: the check is sharp.
            assert!(tightest > 0.1, "{tightest}");
        }
    }
}

#[test]
fn spec_check_18_oca_row_equals_finite_differences_at_a_material_point() {
    let model = dissertation_7dof();
    let h = 1e-6;
    let mut worst: f64 = 0.0;
    for item in 0..200u64 {
        let q = random_q(&model, 18, item);
        for k in 0..model.capsules.len() {
            let obstacle = ball_beside(
                &model,
                &q,
                k,
                0.25 + 0.5 * ((item % 3) as f64 / 2.0),
                0.004,
                item as f64,
            );
            let centre = obstacle.world_from_obstacle.translation;
            let rho = 0.005;
            let scene = Scene {
                obstacles: vec![obstacle],
            };
            let mut data = model.create_data();
            forward_kinematics(&model, &mut data, &q).unwrap();
            let d = link_obstacle_distance(&model, &data, &scene, k, 0).unwrap();
            let mut row = vec![0.0; 7];
            oca_row(&model, &mut data, &d, &mut row).unwrap();
            // The material point: X_c frozen in the frame of the capsule's distal body.
            let body = model.capsules[k].body;
            let local = data.world_from_joint[body].inverse_transform_point(d.point_link);
            let r = model.capsules[k].radius;
            let neg_dc = |qq: &[f64]| {
                let mut dd = model.create_data();
                forward_kinematics(&model, &mut dd, qq).unwrap();
                let x = dd.world_from_joint[body].transform_point(local);
                -((x - centre).length() - rho - r)
            };
            for j in 0..7 {
                let (mut qp, mut qm) = (q.clone(), q.clone());
                qp[j] += h;
                qm[j] -= h;
                let fd = (neg_dc(&qp) - neg_dc(&qm)) / (2.0 * h);
                worst = worst.max((fd - row[j]).abs());
                assert!(
                    (fd - row[j]).abs() <= 1e-6,
                    "capsule {k}, joint {j}, item {item}: FD {fd} vs row {}",
                    row[j]
                );
                if j > body {
                    assert_eq!(row[j], 0.0, "columns after the distal body are zero");
                }
            }
        }
    }
    println!("check 18: worst |FD − J_c| = {worst:e}");
}

#[test]
fn oca_row_equals_the_derivative_of_the_true_distance_on_single_body_capsules() {
    // The wrist and tool capsules lie in one body each, so every point of their axis is a
    // material point of the distal body, and −d_c(q) itself is differentiated.
    let model = dissertation_7dof();
    let h = 1e-6;
    for item in 0..20u64 {
        let q = random_q(&model, 181, item);
        for k in 2..model.capsules.len() {
            assert_eq!(model.capsules[k].start.0, model.capsules[k].end.0);
            let scene = Scene {
                obstacles: vec![ball_beside(&model, &q, k, 0.5, 0.003, item as f64)],
            };
            let mut data = model.create_data();
            forward_kinematics(&model, &mut data, &q).unwrap();
            let d = link_obstacle_distance(&model, &data, &scene, k, 0).unwrap();
            let mut row = vec![0.0; 7];
            oca_row(&model, &mut data, &d, &mut row).unwrap();
            let neg_dc = |qq: &[f64]| {
                let mut dd = model.create_data();
                forward_kinematics(&model, &mut dd, qq).unwrap();
                -link_obstacle_distance(&model, &dd, &scene, k, 0)
                    .unwrap()
                    .distance
            };
            for j in 0..7 {
                let (mut qp, mut qm) = (q.clone(), q.clone());
                qp[j] += h;
                qm[j] -= h;
                let fd = (neg_dc(&qp) - neg_dc(&qm)) / (2.0 * h);
                assert!(
                    (fd - row[j]).abs() <= 1e-6,
                    "capsule {k} joint {j}: {fd} vs {}",
                    row[j]
                );
            }
        }
    }
}

#[test]
fn spec_check_19_activation_with_hysteresis_and_row_count() {
    let model = dissertation_7dof();
    let q = [0.01, 0.3, 0.4, 0.02, -0.6, 0.3, 0.2];
    let pose = modex_kinematics::tool_pose(&model, &q).unwrap();
    let sample = TaskSample::hold(pose);
    let place = |gaps: [f64; 2]| Scene {
        obstacles: vec![
            ball_beside(&model, &q, 0, 0.5, gaps[0], 0.0),
            ball_beside(&model, &q, 1, 0.6, gaps[1], 1.0),
        ],
    };
    let oca = OcaOptions::default();
    let (r_o, hy) = (oca.surface_of_influence, oca.hysteresis);
    let mut resolver =
        Resolver::new(&model, &place([0.05, 0.05]), ResolverOptions::default()).unwrap();
    let mut step = |gaps: [f64; 2]| {
        let scene = place(gaps);
        let out = *resolver.step(&model, &scene, &q, &sample, 1e-3).unwrap();
        assert_eq!(out.active_constraints, resolver.activation().count());
        (
            out.active_constraints,
            resolver.activation().as_slice().to_vec(),
        )
    };
    // All d_c > R_o + h: no rows.
    assert_eq!(step([r_o + 2.0 * hy, r_o + 2.0 * hy]).0, 0);
    // Inside the band from outside: still no rows (activation needs d_c ≤ R_o).
    assert_eq!(step([r_o + 0.5 * hy, r_o + 0.5 * hy]).0, 0);
    // Obstacle 0 reaches d_c ≤ R_o: one row, for pair (capsule 0, obstacle 0).
    let (rows, state) = step([r_o - 1e-4, r_o + 0.5 * hy]);
    assert_eq!(rows, 1);
    assert!(state[0]);
    // Back into the band: the row persists.
    assert_eq!(step([r_o + 0.5 * hy, r_o + 0.5 * hy]).0, 1);
    assert_eq!(step([r_o + hy - 1e-9, r_o + 0.5 * hy]).0, 1);
    // Both inside: two rows, one per active pair.
    assert_eq!(step([r_o - 1e-3, r_o - 2e-3]).0, 2);
    // Obstacle 0 beyond R_o + h: released; obstacle 1 in the band: kept.
    let (rows, state) = step([r_o + hy + 1e-5, r_o + 0.2 * hy]);
    assert_eq!(rows, 1);
    assert!(!state[0]);
    // Everything far: no rows.
    assert_eq!(step([0.05, 0.05]).0, 0);
    // With OCA off there are never rows, but the clearance is still reported.
    let options = ResolverOptions {
        oca: OcaOptions {
            enabled: false,
            ..OcaOptions::default()
        },
        ..ResolverOptions::default()
    };
    let scene = place([0.001, 0.001]);
    let mut off = Resolver::new(&model, &scene, options).unwrap();
    let out = *off.step(&model, &scene, &q, &sample, 1e-3).unwrap();
    assert_eq!(out.active_constraints, 0);
    assert!(
        (out.min_clearance - 0.001).abs() < 1e-9,
        "{}",
        out.min_clearance
    );
}

#[test]
fn spec_check_20_clamped_joint_gets_exactly_the_limit_velocity_and_the_rest_is_re_solved() {
    let model = dissertation_7dof();
    let bounds = JointLimits::from_model(&model);
    let mut data = model.create_data();
    let dt = 1e-3;
    // Draws whose free solution would cross the limit (the check proper), and of those the
    // ones with q₁ the only clamped joint (the re-solve compared with faer).
    let (mut crossing, mut single) = (0, 0);
    for item in 0..200u64 {
        let mut q = random_q(&model, 20, item);
        q[0] = 0.030 - 2e-6; // 2 µm below the q₁ limit
        let jt = to_rows(jacobian_tip(&model, &mut data, &q).unwrap());
        let mut wdls = Wdls::new(7, 6).unwrap();
        let metric: Vec<f64> = model
            .joints
            .iter()
            .map(|j| modex_redundancy::joint_metric(j.motion.kind()))
            .collect();
        wdls.set_metric(&metric).unwrap();
        wdls.set_damping(1e-3).unwrap();
        // Ask for 10 mm/s straight along the first joint's axis (up): q₁ must move up.
        let x = [0.0, 0.0, 0.01, 0.0, 0.0, 0.0];
        for r in 0..6 {
            wdls.push_row(&jt[r], x[r], if r < 3 { 1.0 } else { 0.01 })
                .unwrap();
        }
        let free = wdls.solve().to_vec();
        let out = wdls
            .solve_bounded(
                &bounds,
                &q,
                dt,
                LimitPolicy {
                    clamp_positions: true,
                    scale_velocities: false,
                },
            )
            .unwrap();
        let got = wdls.solution().to_vec();
        if q[0] + free[0] * dt <= 0.030 {
            continue;
        }
        crossing += 1;
        assert!(out.clamped >= 1 && wdls.clamped()[0]);
        // Exactly the velocity that reaches the limit.
        assert_eq!(got[0], (0.030 - q[0]) / dt);
        if out.clamped == 1 {
            single += 1;
            // The others: the least-squares solution with column 1 removed (faer).
            let s = [1.0, 1.0, 1.0, 0.1, 0.1, 0.1];
            let mut rows = Vec::new();
            let mut rhs = Vec::new();
            for r in 0..6 {
                rows.push((1..7).map(|j| s[r] * jt[r][j]).collect::<Vec<_>>());
                rhs.push(s[r] * (x[r] - jt[r][0] * got[0]));
            }
            for j in 1..7 {
                let mut row = vec![0.0; 6];
                row[j - 1] = (1e-3 * metric[j]).sqrt();
                rows.push(row);
                rhs.push(0.0);
            }
            let reference = lstsq(&rows, &rhs);
            assert_close("re-solved free joints", &got[1..], &reference, 1e-9);
        }
    }
    println!(
        "check 20: {crossing} of 200 draws cross the q₁ limit, {single} with q₁ alone clamped"
    );
    // Both branches must be exercised by a fair share of the draws, or the test proves nothing.
    assert!(
        crossing >= 150 && single >= 100,
        "{crossing} crossing, {single} single"
    );
}

#[test]
fn spec_check_20_integrated_q_never_leaves_its_limits() {
    let model = dissertation_7dof();
    let scene = Scene::default();
    let mut resolver = Resolver::new(&model, &scene, ResolverOptions::default()).unwrap();
    let dt = 1e-3;
    // A goal beyond reach straight up and bent: the extensions and pitches saturate.
    let target = TaskSample::hold(Se3::from_rotation_translation(
        rpy(0.0, 1.2, 0.0),
        DVec3::new(0.25, 0.05, 0.45),
    ));
    let mut q = vec![0.0, 0.1, 0.2, 0.0, 0.1, 0.2, 0.1];
    let mut next = q.clone();
    let mut clamped_steps = 0;
    let mut clamped_per_joint = [0usize; 7];
    for _ in 0..3000 {
        resolver.step(&model, &scene, &q, &target, dt).unwrap();
        let qd = resolver.joint_velocity().to_vec();
        for (j, joint) in model.joints.iter().enumerate() {
            assert!(qd[j].abs() <= joint.limits.velocity * (1.0 + 1e-12));
            if resolver.clamped()[j] {
                clamped_per_joint[j] += 1;
                let limit = if qd[j] >= 0.0 {
                    joint.limits.upper
                } else {
                    joint.limits.lower
                };
                assert!(
                    (q[j] + qd[j] * dt - limit).abs() <= 1e-15,
                    "joint {j}: q {} + {}·dt misses {limit}",
                    q[j],
                    qd[j]
                );
            }
        }
        clamped_steps += usize::from(resolver.clamped().iter().any(|c| *c));
        resolver.bounds().integrate(&q, &qd, dt, &mut next).unwrap();
        std::mem::swap(&mut q, &mut next);
        for (x, joint) in q.iter().zip(&model.joints) {
            assert!(joint.limits.contains(*x), "{x} outside {:?}", joint.limits);
        }
    }
    println!(
        "check 20: {clamped_steps} of 3000 steps clamped a joint; per joint {clamped_per_joint:?}; final q {q:?}"
    );
    assert!(clamped_steps > 100);
    assert!(
        q[0] == 0.030 && q[3] == 0.030,
        "extensions at their upper limits: {q:?}"
    );
}

#[test]
fn a_full_system_keeps_the_nearest_pairs() {
    let model = dissertation_7dof();
    let q = [0.01, 0.3, 0.4, 0.02, -0.6, 0.3, 0.2];
    let sample = TaskSample::hold(modex_kinematics::tool_pose(&model, &q).unwrap());
    let scene = Scene {
        obstacles: vec![
            ball_beside(&model, &q, 0, 0.5, 0.006, 0.0),
            ball_beside(&model, &q, 1, 0.6, 0.002, 1.0),
        ],
    };
    let options = ResolverOptions {
        oca: OcaOptions {
            max_rows: 1,
            ..OcaOptions::default()
        },
        limits: no_limits(),
        ..ResolverOptions::default()
    };
    let mut resolver = Resolver::new(&model, &scene, options).unwrap();
    let out = *resolver.step(&model, &scene, &q, &sample, 1e-3).unwrap();
    assert_eq!(resolver.activation().count(), 2);
    assert_eq!((out.active_constraints, out.dropped_constraints), (1, 1));
    // The row kept is the nearer pair's (capsule 1, obstacle 1): its eq. 19 system matches.
    let (rows, rhs, _) = stacked_mm(
        &model,
        &Scene {
            obstacles: vec![ball_beside(&model, &q, 1, 0.6, 0.002, 1.0)],
        },
        &q,
        MainTask::Pose,
        &Twist::ZERO,
        1e-3,
    );
    let reference: Vec<f64> = lstsq(&rows, &rhs)
        .iter()
        .zip(joint_scale(&model))
        .map(|(x, s)| x / s)
        .collect();
    assert_close(
        "nearest row kept",
        resolver.joint_velocity(),
        &reference,
        1e-9,
    );
}
