//! Experiment `dynamics` (SPEC E2 and §2.7): static torques over the 0 → 30° motion
//! (Figs. 4–5), agreement of the recursive algorithms with the global matrix form of
//! eqs. 38–39, and the errata of Chapter IV and of the Appendix equations.

use crate::figures::{Series, line_plot};
use crate::output::{write_atomic, write_json};
use crate::reproduce::{Budget, Claim, Experiment, verdict};
use modex_dynamics::{
    Data, GlobalForm, crba, generalized_gravity, rnea, rnea_without_gravity, static_torque_sweep,
};
use modex_kinematics::{JointKind, Model, jacobian_body};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::json;
use std::fmt::Write as _;
use std::path::Path;

/// Seed of the random states of the agreement check.
pub const SEED: u64 = 0;
/// Number of random states.
pub const STATES: usize = 200;

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn scale(a: &[f64]) -> f64 {
    a.iter().fold(1e-300_f64, |m, x| m.max(x.abs()))
}

/// Runs the experiment on the 7-DOF robot.
pub fn run(model: &Model, dir: &Path, budget: Budget) -> Result<Experiment, String> {
    let states = budget.pick(STATES, 20);
    let n = model.nq();
    let e = |x: modex_dynamics::DynamicsError| x.to_string();
    // E2: all revolute joints at the same angle a, prismatic joints at 0.
    let degrees: Vec<f64> = (0..=30).map(f64::from).collect();
    let angles: Vec<f64> = degrees.iter().map(|d| d.to_radians()).collect();
    let sweep = static_torque_sweep(model, &angles, 0.0).map_err(e)?;
    let mut csv = String::from("angle_deg");
    for j in &model.joints {
        let unit = if j.motion.kind() == JointKind::Prismatic {
            "N"
        } else {
            "Nm"
        };
        let _ = write!(csv, ",tau_{}_{unit}", j.name);
    }
    csv.push('\n');
    for (d, tau) in degrees.iter().zip(&sweep) {
        let _ = write!(csv, "{d}");
        for t in tau {
            let _ = write!(csv, ",{t:.17e}");
        }
        csv.push('\n');
    }
    write_atomic(&dir.join("static_torques.csv"), csv.as_bytes())?;
    let revolute: Vec<usize> = (0..n)
        .filter(|&i| model.joints[i].motion.kind() == JointKind::Revolute)
        .collect();
    let prismatic: Vec<usize> = (0..n)
        .filter(|&i| model.joints[i].motion.kind() == JointKind::Prismatic)
        .collect();
    let series = |idx: &[usize]| -> Vec<Series> {
        idx.iter()
            .map(|&i| Series {
                label: format!("joint {} ({})", i + 1, model.joints[i].name),
                points: degrees
                    .iter()
                    .zip(&sweep)
                    .map(|(d, t)| (*d, t[i]))
                    .collect(),
            })
            .collect()
    };
    line_plot(
        &dir.join("fig4_static_torques_revolute.svg"),
        "Fig. 4: static torques, all revolute joints 0 -> 30 deg",
        "joint angle a (deg)",
        "torque (N m)",
        &series(&revolute),
    )?;
    line_plot(
        &dir.join("fig4_static_forces_prismatic.svg"),
        "Fig. 4 (prismatic joints): static forces",
        "joint angle a (deg)",
        "force (N)",
        &series(&prismatic),
    )?;
    let at30 = sweep.last().cloned().unwrap_or_default();
    let joint3_largest = sweep.iter().skip(1).all(|t| {
        revolute
            .iter()
            .filter(|&&j| j != 2)
            .all(|&j| t[2].abs() > t[j].abs())
    });

    // Recursive algorithms vs the global matrix form.
    let mut data = Data::new(model);
    let mut kin = model.create_data();
    let mut rng = ChaCha8Rng::seed_from_u64(SEED);
    let (mut d_tau, mut d_m, mut d_phi, mut d_jt, mut power, mut asym) =
        (0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64, 0.0_f64);
    for _ in 0..states {
        let u: Vec<f64> = (0..n).map(|_| rng.random::<f64>()).collect();
        let q = model.configuration_from_unit(&u);
        let qd: Vec<f64> = (0..n).map(|_| rng.random_range(-1.5..1.5)).collect();
        let qdd: Vec<f64> = (0..n).map(|_| rng.random_range(-3.0..3.0)).collect();
        let g = GlobalForm::new(model, &q, &qd).map_err(e)?;
        let tau = rnea(model, &mut data, &q, &qd, &qdd).map_err(e)?.to_vec();
        d_tau = d_tau.max(
            max_abs_diff(
                &g.inverse_dynamics(&qd, &qdd, &modex_lie::Wrench::ZERO),
                &tau,
            ) / scale(&tau),
        );
        let m = crba(model, &mut data, &q).map_err(e)?.to_vec();
        let mg = g.mass_matrix();
        let mg: Vec<f64> = (0..n * n).map(|k| mg[(k / n, k % n)]).collect();
        d_m = d_m.max(max_abs_diff(&mg, &m) / scale(&m));
        let phi = generalized_gravity(model, &mut data, &q)
            .map_err(e)?
            .to_vec();
        let pg = g.gravity();
        d_phi = d_phi
            .max(max_abs_diff(&(0..n).map(|i| pg[(i, 0)]).collect::<Vec<_>>(), &phi) / scale(&phi));
        let jt = g.tool_jacobian();
        let jb = jacobian_body(model, &mut kin, &q).map_err(|x| x.to_string())?;
        for (c, col) in jb.iter().enumerate() {
            for (r, v) in col.to_vec6().0.iter().enumerate() {
                d_jt = d_jt.max((jt[(r, c)] - v).abs());
            }
        }
        // Power identity and non-skewness of the eq. 39 C (Ṁ by central differences).
        let h = 1e-6;
        let qp: Vec<f64> = q.iter().zip(&qd).map(|(q, v)| q + h * v).collect();
        let qm: Vec<f64> = q.iter().zip(&qd).map(|(q, v)| q - h * v).collect();
        let mp = crba(model, &mut data, &qp).map_err(e)?.to_vec();
        let mm = crba(model, &mut data, &qm).map_err(e)?.to_vec();
        let cg = g.coriolis_matrix();
        let nmat: Vec<f64> = (0..n * n)
            .map(|k| (mp[k] - mm[k]) / (2.0 * h) - 2.0 * cg[(k / n, k % n)])
            .collect();
        let p: f64 = (0..n)
            .map(|i| qd[i] * (0..n).map(|j| nmat[i * n + j] * qd[j]).sum::<f64>())
            .sum();
        power = power.max(p.abs());
        asym = asym.max(
            (0..n * n)
                .map(|k| (nmat[k] + nmat[(k % n) * n + k / n]).abs())
                .fold(0.0, f64::max),
        );
    }

    // Errata, shown numerically at a reference configuration.
    let q_ref: Vec<f64> = model
        .joints
        .iter()
        .map(|j| {
            if j.motion.kind() == JointKind::Revolute {
                0.5
            } else {
                0.01
            }
        })
        .collect();
    let zero = vec![0.0; n];
    let phi_ref = generalized_gravity(model, &mut data, &q_ref)
        .map_err(e)?
        .to_vec();
    let phi_without = rnea_without_gravity(model, &mut data, &q_ref, &zero, &zero)
        .map_err(e)?
        .to_vec();
    let m_ref = crba(model, &mut data, &q_ref).map_err(e)?.to_vec();
    let appendix_g: Vec<f64> = (0..n).map(|i| 9.81 * m_ref[i * n + i]).collect();
    let errata = json!([
        {"id": "D2.15", "equation": "eqs. 35-37 initialisation", "printed": "V0 = 0, dV0 = 0", "corrected": "dV0 = (0, -g)",
         "evidence": format!("with dV0 = 0 the gravity term vanishes (max |phi| = {:.1e}) while the true phi has max |phi| = {:.4} at q_ref", phi_without.iter().fold(0.0_f64, |m, x| m.max(x.abs())), scale(&phi_ref))},
        {"id": "D2.13", "equation": "joint screws S_i", "printed": "S_i = (w_i, 0) for every joint", "corrected": "prismatic S_i = (0, v_i)",
         "evidence": "prismatic joints 1 and 4 need a linear screw; the model uses (v, 0) in (v, w) order and the reference comparison with Pinocchio holds"},
        {"id": "D2.16", "equation": "eq. 37", "printed": "Ad*_{f^-1_{i+1,i}}, tau_i = S_i^T F", "corrected": "Ad*_{f^-1_{i,i+1}} F_{i+1}, tau_i = S_i^T F_i", "evidence": format!("recursive tau equals the global form to {d_tau:.1e} (relative) over {states} states")},
        {"id": "D2.17", "equation": "eq. 38", "printed": "dV = G S dV + ...", "corrected": "dV = G S qdd + G ad_{S qd} Gamma V + G P0 dV0", "evidence": format!("global M equals CRBA to {d_m:.1e}, global phi equals RNEA(q,0,0) to {d_phi:.1e}")},
        {"id": "D2.18", "equation": "eq. 39 J_t", "printed": "J_t = P_t G S", "corrected": "J_t = P_t^T G S, the tool's body Jacobian", "evidence": format!("equals the kinematic body Jacobian to {d_jt:.1e}")},
        {"id": "Appendix G(q)", "equation": "Appendix", "printed": "G(q) = [g m11 ... g m77]^T", "corrected": "phi(q) = RNEA(q, 0, 0)",
         "evidence": format!("at q_ref the printed vector is {:?}, the gravity torques are {:?}", appendix_g.iter().map(|x| (x * 1e4).round() / 1e4).collect::<Vec<_>>(), phi_ref.iter().map(|x| (x * 1e4).round() / 1e4).collect::<Vec<_>>())},
        {"id": "eq. 39 C", "equation": "C(q, qd) of eq. 39", "printed": "(used as the Coriolis matrix)", "corrected": "power identity holds, skew-symmetry does not",
         "evidence": format!("max |qd^T (Mdot - 2C) qd| = {power:.1e}, but max |N + N^T| = {asym:.3}; use the Christoffel C for passivity")},
    ]);
    let claims = vec![
        Claim::new(
            "E2-joint3",
            "joint 3 supports the largest static torque of all joints (Fig. 4)",
            verdict::under_assumptions_if(joint3_largest),
            format!(
                "upright arm, SPEC 1.4 masses, all revolute joints 0 -> 30 deg: |tau3| is the largest revolute torque at every a > 0 (tau3(30 deg) = {:.4} N m); prismatic forces ({:.2} N, {:.2} N) are not comparable",
                at30.get(2).copied().unwrap_or(f64::NAN),
                at30.first().copied().unwrap_or(f64::NAN),
                at30.get(3).copied().unwrap_or(f64::NAN)
            ),
        ),
        Claim::new(
            "eq38-39",
            "the global matrix form (eqs. 38-39) gives the equations of motion",
            // With the corrections D2.15-D2.18 (the stated assumptions) it must agree with the
            // recursive algorithms to rounding.
            verdict::under_assumptions_if(d_tau.max(d_m).max(d_phi).max(d_jt) <= 1e-9),
            format!(
                "after the corrections D2.15-D2.18: agreement with the recursive algorithms to {:.1e} (tau), {d_m:.1e} (M), {d_phi:.1e} (phi), {d_jt:.1e} (J_t)",
                d_tau
            ),
        ),
    ];
    let summary = json!({
        "experiment": "dynamics",
        "spec": ["E2", "2.7"],
        "robot": model.name,
        "seed": SEED,
        "states": states,
        "static_torque_at_30_deg": at30,
        "joint3_largest_revolute_for_all_a": joint3_largest,
        "global_vs_recursive": {"tau_rel": d_tau, "mass_matrix_rel": d_m, "gravity_rel": d_phi, "tool_jacobian_abs": d_jt},
        "eq39_coriolis": {"max_power_identity_residual": power, "max_abs_n_plus_nt": asym},
        "errata": errata,
        "figures": ["fig4_static_torques_revolute.svg", "fig4_static_forces_prismatic.svg"],
        "claims": claims,
    });
    write_json(&dir.join("summary.json"), &summary)?;
    let mut md = String::new();
    let _ = writeln!(
        md,
        "# Dynamics — static torques (E2) and the global matrix form (eqs. 38–39)\n"
    );
    let _ = writeln!(
        md,
        "## E2: all revolute joints 0 → 30°\n\n| joint | τ at 30° |\n|---|---|"
    );
    for (j, t) in model.joints.iter().zip(&at30) {
        let unit = if j.motion.kind() == JointKind::Prismatic {
            "N"
        } else {
            "N·m"
        };
        let _ = writeln!(md, "| {} | {t:.4} {unit} |", j.name);
    }
    let _ = writeln!(
        md,
        "\n![revolute](fig4_static_torques_revolute.svg)\n\n## Recursive vs global form ({states} states, seed {SEED})\n"
    );
    let _ = writeln!(
        md,
        "| quantity | max difference |\n|---|---|\n| τ (relative) | {d_tau:.2e} |\n| M (relative) | {d_m:.2e} |\n| φ (relative) | {d_phi:.2e} |\n| J_t (absolute) | {d_jt:.2e} |"
    );
    let _ = writeln!(
        md,
        "\nEq. 39's C: max |q̇ᵀ(Ṁ − 2C)q̇| = {power:.2e}, max |N + Nᵀ| = {asym:.3} (not skew).\n\n## Errata\n"
    );
    if let Some(list) = errata.as_array() {
        for x in list {
            let _ = writeln!(
                md,
                "- **{}** ({}): printed `{}`, corrected `{}` — {}",
                x["id"].as_str().unwrap_or(""),
                x["equation"].as_str().unwrap_or(""),
                x["printed"].as_str().unwrap_or(""),
                x["corrected"].as_str().unwrap_or(""),
                x["evidence"].as_str().unwrap_or("")
            );
        }
    }
    write_atomic(&dir.join("report.md"), md.as_bytes())?;
    Ok(Experiment {
        name: "dynamics".into(),
        claims,
        summary,
    })
}
