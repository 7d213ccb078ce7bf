//! Experiment E3 (SPEC §3): the kinematic tables of eqs. 10–16 — closed form vs PoE, the
//! Ad-based Jacobian vs the compact and explicit columns and finite differences, and the
//! printed entries and twists that are wrong.

use crate::output::{write_atomic, write_json};
use crate::reproduce::{Budget, Claim, Experiment, verdict};
use modex_kinematics::closed_form::{
    corrected_twists, eq11_printed_twists, eq13_entries, eq16_entries, fk_7dof,
    jacobian_space_compact,
};
use modex_kinematics::{Model, jacobian_space, tool_pose};
use modex_lie::{Twist, vee};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::json;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

/// Samples and seed of E3.
pub const SAMPLES: usize = 1000;
/// The seed of E3's random configurations.
pub const SEED: u64 = 0;

fn lengths(model: &Model) -> Result<[f64; 7], String> {
    let l: Vec<f64> = model.joints.iter().map(|j| j.length).collect();
    l.try_into()
        .map_err(|_| "E3 needs the 7-DOF robot".to_string())
}

/// Runs E3 on the 7-DOF robot and writes `summary.json` and `report.md` into `dir`.
pub fn run(model: &Model, dir: &Path, budget: Budget) -> Result<Experiment, String> {
    let samples = budget.pick(SAMPLES, 100);
    let l = lengths(model)?;
    let mut data = model.create_data();
    let mut rng = ChaCha8Rng::seed_from_u64(SEED);
    let mut max_closed_form = 0.0_f64;
    let mut max_compact = 0.0_f64;
    let mut max_fd = 0.0_f64;
    let mut entry_err: BTreeMap<&str, f64> = BTreeMap::new();
    let mut t34_residual = 0.0_f64;
    let h = 1e-6;
    for _ in 0..samples {
        let u: Vec<f64> = (0..7).map(|_| rng.random::<f64>()).collect();
        let q = model.configuration_from_unit(&u);
        let q7: [f64; 7] = q.clone().try_into().map_err(|_| "7 joints")?;
        let g = tool_pose(model, &q).map_err(|e| e.to_string())?;
        max_closed_form = max_closed_form.max(g.max_abs_diff(&fk_7dof(&l, &q7)));
        let j = jacobian_space(model, &mut data, &q)
            .map_err(|e| e.to_string())?
            .to_vec();
        for (a, b) in j.iter().zip(jacobian_space_compact(&l, &q7)) {
            max_compact = max_compact.max((*a - b).norm());
        }
        for (i, col) in j.iter().enumerate() {
            let mut qp = q.clone();
            qp[i] += h;
            let mut qm = q.clone();
            qm[i] -= h;
            let (gp, gm) = (
                tool_pose(model, &qp).map_err(|e| e.to_string())?,
                tool_pose(model, &qm).map_err(|e| e.to_string())?,
            );
            let w_hat = (gp.rotation - gm.rotation) * (0.5 / h) * g.rotation.transpose();
            let v = (gp.translation - gm.translation) * (0.5 / h) - w_hat * g.translation;
            let fd = Twist::new(v, vee(w_hat));
            max_fd = max_fd.max((fd - *col).norm() / col.norm().max(1.0));
        }
        let hom = g.to_homogeneous();
        for (name, printed, _) in eq13_entries(&l, &q7) {
            let (r, c) = (
                (name.as_bytes()[1] - b'1') as usize,
                (name.as_bytes()[2] - b'1') as usize,
            );
            let e = entry_err.entry(name).or_insert(0.0);
            *e = e.max((printed - hom[r][c]).abs());
            if name == "T34" {
                let expected = -2.0 * l[5] * q[2].sin() * q[4].cos() * q[5].sin();
                t34_residual = t34_residual.max((hom[r][c] - printed - expected).abs());
            }
        }
        for (name, printed, _) in eq16_entries(&l, &q7) {
            let (r, c) = (
                (name.as_bytes()[1] - b'1') as usize,
                (name.as_bytes()[2] - b'1') as usize,
            );
            let e = entry_err.entry(name).or_insert(0.0);
            *e = e.max((printed - j[c].to_vec6()[r]).abs());
        }
    }
    let tol = 1e-12;
    let wrong: Vec<&str> = entry_err
        .iter()
        .filter(|(_, e)| **e > tol)
        .map(|(n, _)| *n)
        .collect();
    let right: Vec<&str> = entry_err
        .iter()
        .filter(|(_, e)| **e <= tol)
        .map(|(n, _)| *n)
        .collect();
    let corrected = corrected_twists(&l);
    let twists: Vec<_> = eq11_printed_twists(&l)
        .iter()
        .zip([2usize, 5, 6])
        .map(|((name, p), i)| {
            let c = corrected[i];
            json!({
                "twist": name,
                "printed": p.to_vec6().0,
                "corrected": c.to_vec6().0,
                "printed_axis_point_m": p.w.cross(p.v).to_array(),
                "corrected_axis_point_m": c.w.cross(c.v).to_array(),
                "model_twist_equals_corrected": (model.screws_space[i] - c).norm() < 1e-15,
            })
        })
        .collect();
    // The printed twists hold if each equals the one that reproduces the closed form.
    let printed_twists_hold = eq11_printed_twists(&l)
        .iter()
        .zip([2usize, 5, 6])
        .all(|((_, p), i)| (*p - corrected[i]).norm() < 1e-12);
    let claims = vec![
        Claim::new(
            "E3-eq13",
            "eq. 13 (closed-form FK) as printed",
            verdict::reproduced_if(!wrong.iter().any(|n| n.starts_with('T'))),
            format!(
                "entries T32 and T34 differ from the PoE FK (max |printed - FK| = {:.3e}, {:.3e}); FK - printed T34 = -2 l6 s3 c5 s6 to {:.1e}",
                entry_err.get("T32").copied().unwrap_or(0.0),
                entry_err.get("T34").copied().unwrap_or(0.0),
                t34_residual
            ),
        ),
        Claim::new(
            "E3-eq16",
            "eq. 16 (spatial Jacobian) as printed",
            verdict::reproduced_if(!wrong.iter().any(|n| n.starts_with('J'))),
            format!("wrong entries: {}", wrong.iter().filter(|n| n.starts_with('J')).cloned().collect::<Vec<_>>().join(", ")),
        ),
        Claim::new(
            "E3-eq11",
            "eq. 11 twists as printed",
            verdict::reproduced_if(printed_twists_hold),
            "xi3 and xi6 have the wrong sign of v (axes below the base) and xi6 misses l3; xi7 puts L in v_z; the corrected twists reproduce the printed closed form".to_string(),
        ),
    ];
    // The errata (SPEC Appendix B), each with the number that shows it.
    let mut errata: Vec<serde_json::Value> = wrong
        .iter()
        .map(|n| {
            json!({
                "id": if n.starts_with('T') { "D2.2" } else { "D2.4" },
                "equation": format!("eq. {} entry {n}", if n.starts_with('T') { 13 } else { 16 }),
                "printed": "as printed",
                "corrected": "the PoE / Ad-based value (SPEC §2.2, §2.3)",
                "evidence": format!("max |printed − computed| = {:.3e} over {samples} random states", entry_err.get(n).copied().unwrap_or(0.0)),
            })
        })
        .collect();
    for t in &twists {
        if t["printed"] != t["corrected"] {
            errata.push(json!({
                "id": "D2.1",
                "equation": format!("eq. 11 twist {}", t["twist"].as_str().unwrap_or("")),
                "printed": t["printed"].to_string(),
                "corrected": t["corrected"].to_string(),
                "evidence": format!("printed axis point {} m, corrected {} m (on the z axis at h_i)", t["printed_axis_point_m"], t["corrected_axis_point_m"]),
            }));
        }
    }
    let summary = json!({
        "experiment": "kinematics",
        "errata": errata,
        "spec": "E3",
        "robot": model.name,
        "seed": SEED,
        "samples": samples,
        "max_abs_poe_minus_closed_form": max_closed_form,
        "max_abs_adjoint_minus_compact_jacobian": max_compact,
        "max_rel_jacobian_minus_central_fd": max_fd,
        "fd_step": h,
        "printed_entry_max_abs_error": entry_err,
        "printed_entries_wrong": wrong,
        "printed_entries_correct": right,
        "t34_residual_of_minus_2_l6_s3_c5_s6": t34_residual,
        "twists": twists,
        "claims": claims.iter().map(Claim::to_json).collect::<Vec<_>>(),
    });
    write_json(&dir.join("summary.json"), &summary)?;
    let mut md = String::new();
    let _ = writeln!(md, "# E3 — kinematic tables (eqs. 10–16)\n");
    let _ = writeln!(
        md,
        "Robot `{}`, {samples} random in-limit configurations, seed {SEED}.\n",
        model.name
    );
    let _ = writeln!(md, "| check | max error |\n|---|---|");
    let _ = writeln!(md, "| PoE vs closed form (§2.2) | {max_closed_form:.3e} |");
    let _ = writeln!(
        md,
        "| Ad-based J_s vs compact columns (§2.3) | {max_compact:.3e} |"
    );
    let _ = writeln!(
        md,
        "| J_s vs central differences (h = {h:e}, relative) | {max_fd:.3e} |"
    );
    let _ = writeln!(
        md,
        "\n## Printed entries\n\n| entry | max abs(printed − computed) | verdict |\n|---|---|---|"
    );
    for (n, e) in &entry_err {
        let _ = writeln!(
            md,
            "| {n} | {e:.3e} | {} |",
            if *e > tol { "**wrong**" } else { "correct" }
        );
    }
    let _ = writeln!(
        md,
        "\nFK − printed T34 = −2 l₆ s₃ c₅ s₆ holds to {t34_residual:.1e}.\n"
    );
    let _ = writeln!(
        md,
        "## Claims\n\n| claim | verdict | evidence |\n|---|---|---|"
    );
    for c in &claims {
        let _ = writeln!(md, "| {} | {} | {} |", c.statement, c.verdict, c.evidence);
    }
    write_atomic(&dir.join("report.md"), md.as_bytes())?;
    Ok(Experiment {
        name: "kinematics".into(),
        claims,
        summary,
    })
}
